//! Four f64 lanes, one state each: the values of a kernel's batched form (`NAME_x4`), which
//! evaluates a kernel on 4 states per call.
//!
//! The batched body `NAME_x4_body<L: math::Lanes>` is the scalar body with every `f64` value
//! replaced by an `L` (lane `l` holds that value for state `l`) and every operation applied
//! lane-wise. Each lane therefore runs the same IEEE operations in the same order as the scalar
//! kernel with `L`'s scalar instruction set ([`Lanes::Scalar`]), so it returns the scalar
//! kernel's result on that state to the bit:
//!
//! - [`Avx4`] (x86-64, the kernels' `avx2,fma` entry): one `__m256d`, one AVX2 instruction per
//!   operation, fused multiply-adds (`vfmadd…pd`), as the scalar [`Fma`](crate::Fma);
//! - [`Sse4`] (x86-64, the baseline entry): two `__m128d`, two SSE2 instructions per operation,
//!   `a·b + c` rounded twice, as [`Baseline`](crate::Baseline);
//! - [`Array4`] (every target): a plain `[f64; 4]` with the operations of any [`Isa`] lane by
//!   lane; [`PortableX4`] off x86-64.
//!
//! sin and cos of the inputs go through [`Lanes::sin_cos_all`] (the scalar branch-free
//! reduction over all 4·N elements, one loop the compiler vectorises); other sin, cos and
//! `sgn` lane by lane with the scalar functions; √ and |x| are vector instructions, exact as
//! the scalar ones.
//!
//! Safety: a lane type's values can only be made by its `unsafe` constructors ([`Lanes::splat`],
//! [`Lanes::load`]), whose callers promise that the CPU has the type's instructions (AVX2 and
//! FMA for [`Avx4`]; nothing beyond the target's baseline for the others). The generated entries
//! construct an [`Avx4`] only behind `dispatch::fma()`.

use crate::Isa;
use core::marker::PhantomData;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A value of 4 lanes (one state each) and the operations the batched kernels apply to it.
pub trait Lanes:
    Copy
    + Add<Output = Self>
    + Add<f64, Output = Self>
    + Sub<Output = Self>
    + Sub<f64, Output = Self>
    + Mul<Output = Self>
    + Mul<f64, Output = Self>
    + Div<Output = Self>
    + Div<f64, Output = Self>
    + Neg<Output = Self>
    + 'static
{
    /// The scalar instruction set whose results each lane reproduces to the bit.
    type Scalar: Isa;

    /// `x` in every lane.
    ///
    /// # Safety
    ///
    /// The CPU has the instructions of this type (module doc).
    unsafe fn splat(x: f64) -> Self;

    /// Lane `l` = `x[l]`.
    ///
    /// # Safety
    ///
    /// The CPU has the instructions of this type (module doc).
    unsafe fn load(x: [f64; 4]) -> Self;

    /// The lanes as an array.
    fn store(self) -> [f64; 4];

    /// `a·b + c` lane by lane, as [`Lanes::Scalar`]'s `mul_add`.
    fn mul_add(a: Self, b: Self, c: Self) -> Self;

    /// √x lane by lane.
    fn sqrt(self) -> Self;

    /// |x| lane by lane.
    fn abs(self) -> Self;

    /// `f` of each lane.
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        // SAFETY: `self` exists, so the CPU has this type's instructions.
        unsafe { Self::load(self.store().map(f)) }
    }

    /// [`Isa::sin_cos`] of each lane (one [`Isa::sin_cos_all`] over the 4 lanes, the same bits).
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = Self::Scalar::sin_cos_all(self.store());
        // SAFETY: `self` exists, so the CPU has this type's instructions.
        unsafe { (Self::load(s), Self::load(c)) }
    }

    /// [`Isa::sin_cos_all`] of every element of `x` (N values of 4 lanes each), the scalar
    /// kernels' batched sin and cos of their input angles: element by element the same bits.
    #[inline(always)]
    fn sin_cos_all<const N: usize>(x: [[f64; 4]; N]) -> ([[f64; 4]; N], [[f64; 4]; N]) {
        let (mut s, mut c) = ([[0.0; 4]; N], [[0.0; 4]; N]);
        crate::sin_cos_slices::<Self::Scalar>(
            x.as_flattened(),
            s.as_flattened_mut(),
            c.as_flattened_mut(),
        );
        (s, c)
    }
}

/// Implements `+ - * /` between two values and with an `f64` (splat) for a lane type, from
/// its binary operation on two values.
macro_rules! binary_ops {
    ($t:ty, $($gen:tt)*) => {
        binary_ops!(@one $t, Add, add, [$($gen)*]);
        binary_ops!(@one $t, Sub, sub, [$($gen)*]);
        binary_ops!(@one $t, Mul, mul, [$($gen)*]);
        binary_ops!(@one $t, Div, div, [$($gen)*]);
    };
    (@one $t:ty, $tr:ident, $f:ident, [$($gen:tt)*]) => {
        impl<$($gen)*> $tr<f64> for $t {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: f64) -> Self {
                // SAFETY: `self` exists, so the CPU has this type's instructions.
                $tr::$f(self, unsafe { <Self as Lanes>::splat(b) })
            }
        }
    };
}

/// Four lanes as a plain array, each operation lane by lane with the scalar instruction set
/// `M` (every target; what [`PortableX4`] is off x86-64).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub struct Array4<M: Isa>([f64; 4], PhantomData<M>);

impl<M: Isa> Array4<M> {
    #[inline(always)]
    fn zip(self, b: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Array4(core::array::from_fn(|l| f(self.0[l], b.0[l])), PhantomData)
    }
}

macro_rules! array_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<M: Isa> $tr for Array4<M> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: Self) -> Self {
                self.zip(b, |x, y| x $op y)
            }
        }
    };
}
array_op!(Add, add, +);
array_op!(Sub, sub, -);
array_op!(Mul, mul, *);
array_op!(Div, div, /);
binary_ops!(Array4<M>, M: Isa);

impl<M: Isa> Neg for Array4<M> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Array4(self.0.map(|x| -x), PhantomData)
    }
}

impl<M: Isa> Lanes for Array4<M> {
    type Scalar = M;
    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        Array4([x; 4], PhantomData)
    }
    #[inline(always)]
    unsafe fn load(x: [f64; 4]) -> Self {
        Array4(x, PhantomData)
    }
    #[inline(always)]
    fn store(self) -> [f64; 4] {
        self.0
    }
    #[inline(always)]
    fn mul_add(a: Self, b: Self, c: Self) -> Self {
        Array4(
            core::array::from_fn(|l| M::mul_add(a.0[l], b.0[l], c.0[l])),
            PhantomData,
        )
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Array4(self.0.map(crate::sqrt), PhantomData)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Array4(self.0.map(crate::abs), PhantomData)
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx4, Sse4};

/// The lanes of the batched kernels' entry without run-time dispatch: [`Sse4`] on x86-64
/// (SSE2 is part of every x86-64 CPU), else an [`Array4`] of [`crate::Portable`].
#[cfg(target_arch = "x86_64")]
pub type PortableX4 = Sse4;

/// The lanes of the batched kernels' entry without run-time dispatch: [`Sse4`] on x86-64
/// (SSE2 is part of every x86-64 CPU), else an [`Array4`] of [`crate::Portable`].
#[cfg(not(target_arch = "x86_64"))]
pub type PortableX4 = Array4<crate::Portable>;

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Lanes;
    use core::arch::x86_64::*;
    use core::ops::{Add, Div, Mul, Neg, Sub};

    /// Four lanes in one AVX register (`__m256d`): one AVX2 instruction per operation and
    /// `vfmadd` for `mul_add`, each lane as [`crate::Fma`]. Only for CPUs with AVX2 and FMA:
    /// its constructors are `unsafe` (module doc), and the kernels make one only in their
    /// `#[target_feature(enable = "avx2,fma")]` entry, behind `dispatch::fma()`.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx4(__m256d);

    macro_rules! avx_op {
        ($tr:ident, $f:ident, $intrinsic:ident) => {
            impl $tr for Avx4 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, b: Self) -> Self {
                    // SAFETY: an `Avx4` exists only on a CPU with AVX2 and FMA.
                    Avx4(unsafe { $intrinsic(self.0, b.0) })
                }
            }
        };
    }
    avx_op!(Add, add, _mm256_add_pd);
    avx_op!(Sub, sub, _mm256_sub_pd);
    avx_op!(Mul, mul, _mm256_mul_pd);
    avx_op!(Div, div, _mm256_div_pd);
    binary_ops!(Avx4,);

    impl Neg for Avx4 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            // SAFETY: an `Avx4` exists only on a CPU with AVX2 and FMA.
            // The sign bit flipped, as the scalar `-x`.
            Avx4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    impl Lanes for Avx4 {
        type Scalar = crate::Fma;
        #[inline(always)]
        unsafe fn splat(x: f64) -> Self {
            // SAFETY: the caller promises AVX.
            Avx4(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        unsafe fn load(x: [f64; 4]) -> Self {
            // SAFETY: the caller promises AVX; `x` is 4 readable f64.
            Avx4(unsafe { _mm256_loadu_pd(x.as_ptr()) })
        }
        #[inline(always)]
        fn store(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            // SAFETY: an `Avx4` exists only on a CPU with AVX2 and FMA; `out` holds 4 f64.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
        #[inline(always)]
        fn mul_add(a: Self, b: Self, c: Self) -> Self {
            // SAFETY: an `Avx4` exists only on a CPU with AVX2 and FMA.
            Avx4(unsafe { _mm256_fmadd_pd(a.0, b.0, c.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: an `Avx4` exists only on a CPU with AVX2 and FMA.
            Avx4(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            // SAFETY: an `Avx4` exists only on a CPU with AVX2 and FMA.
            // The sign bit cleared, as the scalar |x|.
            Avx4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
    }

    /// Four lanes in two SSE2 registers (`__m128d`): two instructions per operation, `a·b + c`
    /// rounded twice, each lane as [`crate::Baseline`]. Any x86-64 CPU.
    #[derive(Clone, Copy, Debug)]
    pub struct Sse4(__m128d, __m128d);

    macro_rules! sse_op {
        ($tr:ident, $f:ident, $intrinsic:ident) => {
            impl $tr for Sse4 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, b: Self) -> Self {
                    // SAFETY: SSE2 is part of every x86-64 CPU.
                    unsafe { Sse4($intrinsic(self.0, b.0), $intrinsic(self.1, b.1)) }
                }
            }
        };
    }
    sse_op!(Add, add, _mm_add_pd);
    sse_op!(Sub, sub, _mm_sub_pd);
    sse_op!(Mul, mul, _mm_mul_pd);
    sse_op!(Div, div, _mm_div_pd);
    binary_ops!(Sse4,);

    impl Neg for Sse4 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            // SAFETY: SSE2 is part of every x86-64 CPU.
            unsafe {
                let sign = _mm_set1_pd(-0.0);
                Sse4(_mm_xor_pd(self.0, sign), _mm_xor_pd(self.1, sign))
            }
        }
    }

    impl Lanes for Sse4 {
        type Scalar = crate::Baseline;
        #[inline(always)]
        unsafe fn splat(x: f64) -> Self {
            // SAFETY: SSE2 is part of every x86-64 CPU.
            unsafe { Sse4(_mm_set1_pd(x), _mm_set1_pd(x)) }
        }
        #[inline(always)]
        unsafe fn load(x: [f64; 4]) -> Self {
            // SAFETY: SSE2 is part of every x86-64 CPU; `x` is 4 readable f64.
            unsafe { Sse4(_mm_loadu_pd(x.as_ptr()), _mm_loadu_pd(x.as_ptr().add(2))) }
        }
        #[inline(always)]
        fn store(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            // SAFETY: SSE2 is part of every x86-64 CPU; `out` holds 4 f64.
            unsafe {
                _mm_storeu_pd(out.as_mut_ptr(), self.0);
                _mm_storeu_pd(out.as_mut_ptr().add(2), self.1);
            }
            out
        }
        #[inline(always)]
        fn mul_add(a: Self, b: Self, c: Self) -> Self {
            a * b + c
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: SSE2 is part of every x86-64 CPU.
            unsafe { Sse4(_mm_sqrt_pd(self.0), _mm_sqrt_pd(self.1)) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            // SAFETY: SSE2 is part of every x86-64 CPU.
            unsafe {
                let sign = _mm_set1_pd(-0.0);
                Sse4(_mm_andnot_pd(sign, self.0), _mm_andnot_pd(sign, self.1))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Baseline, Fma};

    const X: [[f64; 4]; 3] = [
        [0.3, -2.0, 1.0e7, f64::NAN],
        [5.5, -0.0, 1e-300, 3.0],
        [-7.25, 0.125, 2.5e3, -1.0e-3],
    ];

    /// Every operation of `L`, lane by lane, against the scalar `L::Scalar`: the same bits.
    fn lanes_are_scalars<L: Lanes>() {
        type S<L> = <L as Lanes>::Scalar;
        let bits = |v: [f64; 4]| v.map(f64::to_bits);
        let [a, b, c] = X.map(|x| unsafe { L::load(x) });
        let each = |f: &dyn Fn(f64, f64, f64) -> f64| {
            core::array::from_fn::<_, 4, _>(|l| f(X[0][l], X[1][l], X[2][l]))
        };
        let cases: [([f64; 4], [f64; 4]); 12] = [
            ((a + b).store(), each(&|x, y, _| x + y)),
            ((a - b).store(), each(&|x, y, _| x - y)),
            ((a * b).store(), each(&|x, y, _| x * y)),
            ((a / b).store(), each(&|x, y, _| x / y)),
            ((a + 1.5).store(), each(&|x, _, _| x + 1.5)),
            ((a - 1.5).store(), each(&|x, _, _| x - 1.5)),
            ((a * 0.1).store(), each(&|x, _, _| x * 0.1)),
            ((a / 3.0).store(), each(&|x, _, _| x / 3.0)),
            ((-a).store(), each(&|x, _, _| -x)),
            (
                L::mul_add(a, b, c).store(),
                each(&|x, y, z| S::<L>::mul_add(x, y, z)),
            ),
            (
                c.abs().sqrt().store(),
                each(&|_, _, z| crate::sqrt(crate::abs(z))),
            ),
            (a.map(crate::sin).store(), each(&|x, _, _| crate::sin(x))),
        ];
        for (k, (got, want)) in cases.iter().enumerate() {
            assert_eq!(bits(*got), bits(*want), "case {k}");
        }
        let (s, co) = a.sin_cos();
        for (l, &x) in X[0].iter().enumerate() {
            let (ws, wc) = S::<L>::sin_cos(x);
            assert_eq!(s.store()[l].to_bits(), ws.to_bits());
            assert_eq!(co.store()[l].to_bits(), wc.to_bits());
        }
        let (s, co) = L::sin_cos_all(X);
        for (i, x) in X.iter().enumerate() {
            for (l, &x) in x.iter().enumerate() {
                let (ws, wc) = S::<L>::sin_cos(x);
                assert_eq!(s[i][l].to_bits(), ws.to_bits(), "{x}");
                assert_eq!(co[i][l].to_bits(), wc.to_bits(), "{x}");
            }
        }
    }

    /// The fused lanes round `a·b + c` once: (1 + 2⁻³⁰)² − 1 keeps its 2⁻⁶⁰ term.
    fn fuses<L: Lanes>(fused: bool) {
        let a = 1.0 + 2f64.powi(-30);
        let got = unsafe { L::mul_add(L::splat(a), L::splat(a), L::splat(-1.0)) }.store();
        let exact = 2f64.powi(-29) + 2f64.powi(-60);
        assert_eq!(got, [if fused { exact } else { 2f64.powi(-29) }; 4]);
    }

    #[test]
    fn array_lanes_are_scalars() {
        lanes_are_scalars::<Array4<Baseline>>();
        lanes_are_scalars::<Array4<Fma>>();
        fuses::<Array4<Baseline>>(false);
        fuses::<Array4<Fma>>(true);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sse_lanes_are_scalars() {
        lanes_are_scalars::<Sse4>();
        fuses::<Sse4>(false);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx_lanes_are_scalars() {
        if !crate::dispatch::detected() {
            return;
        }
        /// SAFETY (of the call): AVX2 and FMA were detected.
        #[target_feature(enable = "avx2,fma")]
        fn run() {
            lanes_are_scalars::<Avx4>();
            fuses::<Avx4>(true);
        }
        // SAFETY: AVX2 and FMA were detected above.
        unsafe { run() }
    }
}

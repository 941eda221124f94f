//! The scalar functions the kernels `aerovdc-codegen` generates call (`math::sin_cos_all`,
//! `math::mul_add`, …): `#![no_std]`, the same in every crate that includes generated code.
//!
//! `sin`, `cos`, `sqrt` and `abs` are std's (glibc's) with the `std` feature (default) and
//! libm's without it, as in a `#![no_std]` build for a flight computer; libm's sin and cos differ
//! from glibc's in about 3 % of arguments, by at most 1 ulp. [`sin_cos`], [`sin_cos_all`] and
//! [`mul_add`] are this crate's own, the same in both builds.
//!
//! # Portable builds and FMA
//!
//! A default x86-64 build runs on every x86-64 CPU (SSE2 only), yet the kernels use AVX2 and
//! fused multiply-adds where the CPU has them: each kernel body is generic over an [`Isa`]
//! ([`Baseline`]: `a·b + c`; [`Fma`]: one rounding) and compiled twice, once inside a
//! `#[target_feature(enable = "avx2,fma")]` function, and [`dispatch::fma`] (detected once,
//! cached in an atomic) picks one per call. The two paths differ only by rounding (a fused
//! `a·b + c` is rounded once). aarch64 always has FMA: there the kernels use [`Fma`] without
//! any dispatch. [`dispatch::force_baseline`] (or `AEROVDC_BASELINE=1` in the environment)
//! makes the kernels take the baseline path, for tests and measurements.

#![cfg_attr(not(feature = "std"), no_std)]

/// `pub mod NAME { include!(concat!(env!("OUT_DIR"), "/aerovdc/NAME.rs")); }`: the module that
/// `aerovdc_codegen::build::Builder` wrote for `NAME.urdf` in this crate's build script.
#[macro_export]
macro_rules! include_robot {
    ($name:ident) => {
        pub mod $name {
            include!(concat!(
                env!("OUT_DIR"),
                "/aerovdc/",
                stringify!($name),
                ".rs"
            ));
        }
    };
}

#[cfg(feature = "std")]
mod imp {
    #[inline(always)]
    pub fn sin(x: f64) -> f64 {
        x.sin()
    }
    #[inline(always)]
    pub fn cos(x: f64) -> f64 {
        x.cos()
    }
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    #[inline(always)]
    pub fn abs(x: f64) -> f64 {
        x.abs()
    }
}

#[cfg(not(feature = "std"))]
mod imp {
    #[inline(always)]
    pub fn sin(x: f64) -> f64 {
        libm::sin(x)
    }
    #[inline(always)]
    pub fn cos(x: f64) -> f64 {
        libm::cos(x)
    }
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        libm::sqrt(x)
    }
    #[inline(always)]
    pub fn abs(x: f64) -> f64 {
        libm::fabs(x)
    }
}

/// |x|.
pub use imp::abs;
/// cos x.
pub use imp::cos;
/// sin x.
pub use imp::sin;
/// √x.
pub use imp::sqrt;

/// How a kernel body computes `a·b + c`, and with it [`sin_cos`] and [`sin_cos_all`]: the
/// instruction set a body is compiled for. The generated kernels are generic over it
/// (`fn NAME_body<M: math::Isa>(…)`, calling `M::mul_add`, `M::sin_cos`, `M::sin_cos_all`)
/// and instantiate it twice on x86-64: [`Fma`] inside a `#[target_feature(enable =
/// "avx2,fma")]` entry that [`dispatch::fma`] picks at run time, [`Portable`] otherwise.
pub trait Isa: Copy + 'static {
    /// `a·b + c`.
    fn mul_add(a: f64, b: f64, c: f64) -> f64;

    /// [`sin_cos`] with this instruction set's `mul_add`.
    #[inline(always)]
    fn sin_cos(x: f64) -> (f64, f64) {
        if reducible(x) {
            reduced_sin_cos::<Self>(x)
        } else {
            libm::sincos(x)
        }
    }

    /// [`sin_cos_all`] with this instruction set's `mul_add`.
    #[inline(always)]
    fn sin_cos_all<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
        let (mut s, mut c) = ([0.0; N], [0.0; N]);
        for ((s, c), &x) in s.iter_mut().zip(c.iter_mut()).zip(&x) {
            (*s, *c) = reduced_sin_cos::<Self>(x);
        }
        let all_reducible = x.iter().fold(true, |ok, &x| ok & reducible(x));
        if !all_reducible {
            for ((s, c), &x) in s.iter_mut().zip(c.iter_mut()).zip(&x) {
                if !reducible(x) {
                    (*s, *c) = libm::sincos(x);
                }
            }
        }
        (s, c)
    }
}

/// Any CPU of the target: `a·b + c` with two roundings (`mulsd`, `addsd` on x86-64). Never a
/// call: `f64::mul_add` without hardware FMA is libm's software `fma`, some 30 times slower.
#[derive(Clone, Copy, Debug, Default)]
pub struct Baseline;

impl Isa for Baseline {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// Fused multiply-add, `a·b + c` with one rounding: one `vfmadd` in a function compiled with
/// the `fma` target feature (the kernels' `#[target_feature(enable = "avx2,fma")]` entries, or
/// a whole build with `-C target-cpu=x86-64-v3` / `native`), one `fmadd` on aarch64.
///
/// Correct anywhere, but fast only there: elsewhere on x86-64 it is libm's software `fma`
/// (with `std`, `f64::mul_add`), which is why the kernels reach it only through
/// [`dispatch::fma`].
#[derive(Clone, Copy, Debug, Default)]
pub struct Fma;

impl Isa for Fma {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        fused(a, b, c)
    }
}

/// `a·b + c` rounded once, as LLVM's `fma` intrinsic: the instruction where the function being
/// compiled has FMA (std's `f64::mul_add` is that intrinsic).
#[cfg(feature = "std")]
#[inline(always)]
fn fused(a: f64, b: f64, c: f64) -> f64 {
    a.mul_add(b, c)
}

/// Without std (core has no `f64::mul_add` yet): the `vfmadd` intrinsic where the whole build
/// has FMA.
#[cfg(all(not(feature = "std"), target_arch = "x86_64", target_feature = "fma"))]
#[inline(always)]
fn fused(a: f64, b: f64, c: f64) -> f64 {
    use core::arch::x86_64::{_mm_cvtsd_f64, _mm_fmadd_sd, _mm_set_sd};
    // SAFETY: the `fma` target feature is enabled for the whole build (cfg above).
    unsafe { _mm_cvtsd_f64(_mm_fmadd_sd(_mm_set_sd(a), _mm_set_sd(b), _mm_set_sd(c))) }
}

/// Without std elsewhere: libm's `fma`, which is one `fmadd` instruction on aarch64 and
/// software on x86-64 without the `fma` feature (where [`dispatch::fma`] is false without std,
/// so no kernel takes this path).
#[cfg(all(
    not(feature = "std"),
    not(all(target_arch = "x86_64", target_feature = "fma"))
))]
#[inline(always)]
fn fused(a: f64, b: f64, c: f64) -> f64 {
    libm::fma(a, b, c)
}

/// The instruction set of a kernel's path without run-time dispatch, fast on every CPU of the
/// target: [`Fma`] on aarch64 (which always has it), [`Baseline`] elsewhere (on x86-64 the
/// kernels' `avx2,fma` entry covers the CPUs with FMA).
#[cfg(target_arch = "aarch64")]
pub type Portable = Fma;

/// The instruction set of a kernel's path without run-time dispatch, fast on every CPU of the
/// target: [`Fma`] on aarch64 (which always has it), [`Baseline`] elsewhere (on x86-64 the
/// kernels' `avx2,fma` entry covers the CPUs with FMA).
#[cfg(not(target_arch = "aarch64"))]
pub type Portable = Baseline;

/// The best instruction set this build can use without run-time dispatch: [`Fma`] where the
/// target has it for every CPU (aarch64, or x86-64 built with the `fma` feature), else
/// [`Baseline`]. What the free functions [`mul_add`], [`sin_cos`] and [`sin_cos_all`] use.
#[cfg(any(
    target_arch = "aarch64",
    all(target_arch = "x86_64", target_feature = "fma")
))]
pub type Native = Fma;

/// The best instruction set this build can use without run-time dispatch: [`Fma`] where the
/// target has it for every CPU (aarch64, or x86-64 built with the `fma` feature), else
/// [`Baseline`]. What the free functions [`mul_add`], [`sin_cos`] and [`sin_cos_all`] use.
#[cfg(not(any(
    target_arch = "aarch64",
    all(target_arch = "x86_64", target_feature = "fma")
)))]
pub type Native = Baseline;

/// `a·b + c` of [`Native`]: one rounding where the whole build has FMA, two elsewhere.
#[inline(always)]
pub fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    Native::mul_add(a, b, c)
}

pub mod dispatch;
pub mod lanes;

pub use lanes::{Array4, Lanes, PortableX4};
#[cfg(target_arch = "x86_64")]
pub use lanes::{Avx4, Sse4};

/// Beyond this |x| the argument reduction of [`sin_cos`] would lose bits (k·P1 must stay
/// exact: |k| < 2²⁰), so libm's full reduction takes over (as it does for NaN and ±∞).
const REDUCE_MAX: f64 = 1.0e6;
/// π/2 = P1 + P2 + P3 to about 160 bits: P1 and P2 hold 33 significant bits each.
const P1: f64 = 1.5707963267341256;
const P2: f64 = 6.077100506303966e-11;
const P3: f64 = 2.0222662487959506e-21;
/// Adding then subtracting 1.5·2⁵² rounds an |x| < 2⁵¹ to the nearest integer.
const ROUND: f64 = 6755399441055744.0;

/// (sin x, cos x) from one argument reduction, inline and branch-free for |x| ≤ 10⁶.
///
/// x = k·π/2 + r with |r| ≤ π/4 (Cody–Waite, π/2 in three parts), then the Taylor series of
/// sin r to r¹⁵ and cos r to r¹⁶ (the first omitted terms are below 7·10⁻¹⁷ relative on
/// |r| ≤ π/4), and the quadrant k mod 4 swaps and negates them. Within 2 ulp of the
/// correctly rounded values (tested against std) with either [`Isa`]; about 40 instructions,
/// against about 85 for a libm `sincos` call that the kernels' other values must be spilled
/// around. This is [`Native`]'s; the kernels call [`Isa::sin_cos`] of their instruction set.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    Native::sin_cos(x)
}

/// [`sin_cos`] of every element: the branch-free part as one loop the compiler vectorises
/// (4 lanes with AVX2, 2 with SSE2: the kernels pad `x` to a multiple of 4), then, only if some
/// element is out of range (one vectorised test), libm for those. The kernels compute the sin
/// and cos of all their input angles with one call, [`Isa::sin_cos_all`] of their instruction
/// set; this is [`Native`]'s.
#[inline(always)]
pub fn sin_cos_all<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    Native::sin_cos_all(x)
}

/// [`Isa::sin_cos_all`] on slices of one length (`x` in, `s` and `c` out), element by element
/// the same bits; for the batched kernels' 4·N angles ([`Lanes::sin_cos_all`]).
#[inline(always)]
fn sin_cos_slices<M: Isa>(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    for ((s, c), &x) in s.iter_mut().zip(c.iter_mut()).zip(x) {
        (*s, *c) = reduced_sin_cos::<M>(x);
    }
    let all_reducible = x.iter().fold(true, |ok, &x| ok & reducible(x));
    if !all_reducible {
        for ((s, c), &x) in s.iter_mut().zip(c.iter_mut()).zip(x) {
            if !reducible(x) {
                (*s, *c) = libm::sincos(x);
            }
        }
    }
}

/// |x| ≤ [`REDUCE_MAX`] (false for NaN).
#[inline(always)]
fn reducible(x: f64) -> bool {
    abs(x) <= REDUCE_MAX
}

/// The reduction and polynomials of [`sin_cos`]; meaningless (but defined) out of range.
#[inline(always)]
fn reduced_sin_cos<M: Isa>(x: f64) -> (f64, f64) {
    let mul_add = M::mul_add;
    let shifted = mul_add(x, core::f64::consts::FRAC_2_PI, ROUND);
    let quadrant = shifted.to_bits();
    let k = shifted - ROUND;
    let r = mul_add(-k, P3, mul_add(-k, P2, mul_add(-k, P1, x)));
    let r2 = r * r;
    let ps = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362880.0,
        -1.0 / 39916800.0,
        1.0 / 6227020800.0,
        -1.0 / 1307674368000.0,
    ];
    let pc = [
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40320.0,
        -1.0 / 3628800.0,
        1.0 / 479001600.0,
        -1.0 / 87178291200.0,
        1.0 / 20922789888000.0,
    ];
    let horner = |p: &[f64; 7]| p.iter().rev().fold(0.0, |acc, &c| mul_add(acc, r2, c));
    let s = mul_add(r * r2, horner(&ps), r);
    let c = mul_add(r2 * r2, horner(&pc), mul_add(-0.5, r2, 1.0));
    // k mod 4 = the low bits of the shifted sum: 1 swaps, 2 negates sin, 1 and 2 negate cos.
    let (s, c) = if quadrant & 1 == 0 { (s, c) } else { (c, s) };
    let sign = |negate: bool, v: f64| f64::from_bits(v.to_bits() ^ ((negate as u64) << 63));
    (sign(quadrant & 2 != 0, s), sign((quadrant + 1) & 2 != 0, c))
}

#[cfg(test)]
mod tests {
    use crate as math;

    /// The error of a against b in ulps of b, and of 0.5 for smaller |b|: near a zero of sin or
    /// cos the reduction's rounding is absolute (an error of 1e-17 in a value of 1e-20 is fine).
    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * b.abs().max(0.5))
    }

    /// With both instruction sets: the baseline's reduction rounds twice where the fused one
    /// rounds once, and both must stay within 2 ulp.
    #[test]
    fn sin_cos_is_within_two_ulp_of_std() {
        within_two_ulp::<math::Baseline>();
        within_two_ulp::<math::Fma>();
    }

    fn within_two_ulp<M: math::Isa>() {
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0.0_f64;
        for i in 0..400_000 {
            let span = [4.0, 100.0, 1.0e4, 1.0e6][i % 4];
            let x = (2.0 * next() - 1.0) * span;
            let (s, c) = M::sin_cos(x);
            worst = worst.max(ulps(s, x.sin())).max(ulps(c, x.cos()));
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
        // Quadrant edges, tiny arguments, and what goes to libm.
        use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
        for x in [
            0.0,
            -0.0,
            1e-300,
            FRAC_PI_4,
            FRAC_PI_2,
            PI,
            -3.0 * FRAC_PI_4,
            2.0 * PI,
        ] {
            let (s, c) = M::sin_cos(x);
            assert!(ulps(s, x.sin()) <= 2.0 && ulps(c, x.cos()) <= 2.0, "{x}");
        }
        let (s, c) = M::sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = M::sin_cos(1.0e9);
        assert!(ulps(s, 1.0e9_f64.sin()) <= 1.0 && ulps(c, 1.0e9_f64.cos()) <= 1.0);
    }

    #[test]
    fn sin_cos_all_is_sin_cos_of_each() {
        all_is_each::<math::Native>();
        all_is_each::<math::Baseline>();
        all_is_each::<math::Fma>();
    }

    fn all_is_each<M: math::Isa>() {
        let x = [0.3, -2.0, 1.0e7, f64::NAN, 5.5];
        let (s, c) = M::sin_cos_all(x);
        for i in 0..x.len() {
            let (si, ci) = M::sin_cos(x[i]);
            assert_eq!(s[i].to_bits(), si.to_bits(), "{}", x[i]);
            assert_eq!(c[i].to_bits(), ci.to_bits(), "{}", x[i]);
        }
    }

    #[test]
    fn mul_add_is_the_product_plus_the_addend() {
        assert_eq!(math::mul_add(3.0, 4.0, -5.0), 7.0);
        assert_eq!(math::mul_add(-0.5, 2.0, 1.0), 0.0);
    }

    /// The fused one rounds once: (1 + 2⁻³⁰)² − 1 keeps its 2⁻⁶⁰ term, which the product
    /// rounded on its own loses.
    #[test]
    fn fma_rounds_once_and_baseline_twice() {
        use math::Isa;
        let a = 1.0 + 2f64.powi(-30);
        let exact = 2f64.powi(-29) + 2f64.powi(-60);
        assert_eq!(math::Fma::mul_add(a, a, -1.0), exact);
        assert_eq!(math::Baseline::mul_add(a, a, -1.0), 2f64.powi(-29));
    }
}

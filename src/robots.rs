//! The kernels generated at build time: one module per `robots/NAME.urdf`, e.g.
//! `aerovdc::robots::thesis_sim_octo_arm2::inverse_dynamics`, [`ALL`] (every robot's name) and
//! [`run_kernel`] (any kernel of any robot by name, on slices).
//!
//! `build.rs` runs the compiler (`aerovdc_codegen::kernels::build_kernels` and
//! `aerovdc_codegen::emit::emit_robot`) over `robots/*.urdf` and writes
//! `$OUT_DIR/robots/NAME.rs` plus the index `$OUT_DIR/robots/all.rs` included here.
//! `aerovdc gen robots/NAME.urdf` prints the same source.

include!(concat!(env!("OUT_DIR"), "/robots/all.rs"));

/// The scalar functions the generated kernels call (`use super::math;` in each robot module).
///
/// On a host they are std's (glibc's): in a micro-benchmark of the generated kernels of
/// `thesis_sim_octo_arm2`, `transforms` (10 sin/cos pairs in 34 ops) took 78 ns with std and
/// 105 ns with libm, `inverse_dynamics` (12 pairs in 1394 ops) 234 ns and 259 ns. With the `libm`
/// feature they are libm's, as in a `#![no_std]` build for the flight controller; libm's sin and
/// cos differ from glibc's in about 3 % of arguments, by at most 1 ulp.
pub mod math {
    #[cfg(not(feature = "libm"))]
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

    #[cfg(feature = "libm")]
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
}

//! Which of its two entries a generated kernel runs on x86-64: the one compiled with
//! `#[target_feature(enable = "avx2,fma")]` (x86-64-v3: AVX2 vectors and fused multiply-adds)
//! or the baseline one (SSE2, any x86-64 CPU).
//!
//! [`fma`] is what each kernel call asks: one relaxed atomic load and a branch after the first
//! call, which detects the CPU (`is_x86_feature_detected!`, itself cached by std) and reads
//! `AEROVDC_BASELINE` from the environment (set and not `0`: the baseline entry everywhere).
//! [`force_baseline`] and [`reset`] change the choice at run time, for tests and measurements
//! of the baseline path on a machine with AVX2.
//!
//! Without `std` there is neither detection nor environment: the AVX2 entry is taken only
//! where the whole build has AVX2 and FMA (`-C target-cpu=x86-64-v3`, say). On other
//! architectures there is nothing to choose: aarch64 kernels always fuse
//! ([`crate::Portable`] is [`crate::Fma`] there), and [`fma`] is false.

#[cfg(target_arch = "x86_64")]
use core::sync::atomic::{AtomicU8, Ordering::Relaxed};

/// Not yet decided; then [`BASELINE`] or [`FMA`].
#[cfg(target_arch = "x86_64")]
const UNKNOWN: u8 = 0;
#[cfg(target_arch = "x86_64")]
const BASELINE: u8 = 1;
#[cfg(target_arch = "x86_64")]
const FMA: u8 = 2;

#[cfg(target_arch = "x86_64")]
static CHOICE: AtomicU8 = AtomicU8::new(UNKNOWN);

/// Whether the kernels take their `avx2,fma` entry: the CPU has AVX2 and FMA ([`detected`]),
/// and neither [`force_baseline`] nor `AEROVDC_BASELINE` said otherwise. Always false off
/// x86-64.
///
/// True only if the CPU has both features: a kernel calls its `#[target_feature]` entry
/// exactly when this is true.
#[inline]
pub fn fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        match CHOICE.load(Relaxed) {
            UNKNOWN => decide(),
            c => c == FMA,
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The first call's decision, stored for the next ones.
#[cfg(target_arch = "x86_64")]
#[cold]
#[inline(never)]
fn decide() -> bool {
    let fma = detected() && !baseline_requested();
    CHOICE.store(if fma { FMA } else { BASELINE }, Relaxed);
    fma
}

/// `AEROVDC_BASELINE` is set to something other than `""` or `0`.
#[cfg(all(target_arch = "x86_64", feature = "std"))]
fn baseline_requested() -> bool {
    std::env::var_os("AEROVDC_BASELINE").is_some_and(|v| !v.is_empty() && v != "0")
}

#[cfg(all(target_arch = "x86_64", not(feature = "std")))]
fn baseline_requested() -> bool {
    false
}

/// Whether this CPU has AVX2 and FMA (with `std`: detected at run time; without: whether the
/// build enables both). False off x86-64.
pub fn detected() -> bool {
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(all(target_arch = "x86_64", not(feature = "std")))]
    {
        cfg!(all(target_feature = "avx2", target_feature = "fma"))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// From now on every kernel call takes the baseline entry (`a·b + c`, SSE2), in every thread.
/// No effect off x86-64.
pub fn force_baseline() {
    #[cfg(target_arch = "x86_64")]
    CHOICE.store(BASELINE, Relaxed);
}

/// Back to the default: the next kernel call detects the CPU and reads `AEROVDC_BASELINE`
/// again.
pub fn reset() {
    #[cfg(target_arch = "x86_64")]
    CHOICE.store(UNKNOWN, Relaxed);
}

/// The path kernel calls take now, in words: `"avx2+fma"`, `"baseline"` (x86-64), or
/// `"fma"` (aarch64: always fused), `"portable"` (other targets).
pub fn describe() -> &'static str {
    if fma() {
        "avx2+fma"
    } else if cfg!(target_arch = "aarch64") {
        "fma"
    } else if cfg!(target_arch = "x86_64") {
        "baseline"
    } else {
        "portable"
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    /// Forcing and resetting (the only test of this crate that touches the choice).
    #[test]
    fn force_baseline_and_reset() {
        force_baseline();
        assert!(!fma());
        assert_eq!(describe(), "baseline");
        reset();
        assert_eq!(fma(), detected() && !baseline_requested());
    }
}

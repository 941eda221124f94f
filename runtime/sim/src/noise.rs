//! Seeded Gaussian noise for the sensors: the Box–Muller transform over ChaCha8
//! (`rand_chacha`, no `rand_distr`). Both values of each transform are used.
//!
//! Portable: ChaCha8's stream and `seed_from_u64` are specified (unlike `StdRng`, documented as
//! free to change between `rand` versions), and uniforms are formed here from the top 53 bits of
//! `next_u64`, not by a library's float conversion. The same seed gives the same samples, bit
//! for bit, on every platform and dependency version (`sim --seed`, `docs/logs.md`).

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A uniform in [0, 1) from the top 53 bits of one 64-bit draw.
fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A reproducible stream of standard normal samples.
#[derive(Clone, Debug)]
pub struct Gaussian {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Gaussian {
    pub fn new(seed: u64) -> Self {
        Gaussian {
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// One N(0, 1) sample: `√(−2 ln u1)·(cos, sin)(2π u2)` with u1 in (0, 1].
    pub fn standard(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - uniform(&mut self.rng);
        let u2 = uniform(&mut self.rng);
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// One N(0, σ²) sample; exactly 0 for σ = 0 (the stream still advances).
    pub fn sample(&mut self, sigma: f64) -> f64 {
        let z = self.standard();
        if sigma == 0.0 {
            0.0
        } else {
            sigma * z
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_variance() {
        let mut g = Gaussian::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.standard()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "var {var}");
        let mut a = Gaussian::new(3);
        let mut b = Gaussian::new(3);
        assert_eq!(a.standard(), b.standard());
    }
}

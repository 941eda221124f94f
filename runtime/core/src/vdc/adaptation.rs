//! Local adaptation law (4.3) with Zhu's projection (docs/conventions.md, "One rigid body").
//!
//! For one body α with Zhu's 13-entry parameter vector θ̂ and `s = Yᵀ·(V_r − V)` (the generated
//! kernels compute `Yᵀ·s`; this module takes the result as input), per entry i:
//!
//! ```text
//! dθ̂_i/dt = ρ_i · s_i · κ_i
//! κ_i = 0  if θ̂_i ≤ θ⁻_i and s_i ≤ 0,
//! κ_i = 0  if θ̂_i ≥ θ⁺_i and s_i ≥ 0,
//! κ_i = 1  otherwise.
//! ```
//!
//! **ρ from Γ.** (4.3) reads `dθ̂/dt = Γ⁻¹·Yᵀ(V_r − V)`, so with a diagonal Γ, `ρ_i = 1/Γ_ii`.
//! The thesis' tables, however, write `Γ_Pi = 0` (Table 11.2) and "only Γ_B0(1,1) adapts"
//! (Tables 11.3–11.4) to mean *no adaptation*; read literally, Γ_ii = 0 would be an infinite rate.
//! We follow the tables: `Γ_ii = 0` ⇒ `ρ_i = 0` ⇒ entry i is frozen ([`Adaptation::from_gamma`]).
//! [`Adaptation::from_rho`] takes ρ directly (ρ_i = 0 is also "off").
//!
//! **Integration.** [`Adaptation::step`] is explicit Euler followed by an exact clamp to
//! `[θ⁻_i, θ⁺_i]`: the projection stops outward drift at a bound, and the clamp removes the
//! one-step overshoot that plain Euler would leave. So every adapting entry is *exactly* inside its
//! bounds after every successful step.
//!
//! **Estimates that start outside their bounds** (documented choice): an adapting entry (ρ_i > 0)
//! that is outside `[θ⁻_i, θ⁺_i]` when `step` is called is moved to the nearest bound by that
//! step, and the step's [`StepReport::reentered`] mask says which entries this happened to. A
//! frozen entry (ρ_i = 0) is never touched, wherever it is. Use [`Adaptation::clamp`] to project an
//! initial estimate explicitly.
//!
//! **Bad input.** A non-finite `s_i` or a non-finite or negative `dt` leaves the whole θ̂ unchanged
//! and returns an [`AdaptationError`]; no allocation happens anywhere in this module.

// Per-entry loops index several parallel 13-arrays (θ̂, s, ρ, θ⁻, θ⁺): clearer than zips.
#![allow(clippy::needless_range_loop)]

use aerovdc_model::N_THETA;

/// Zhu's parameter vector of one body (13 entries, order of docs/conventions.md).
pub type Theta = [f64; N_THETA];

/// Why an [`Adaptation`] could not be built or a step was refused.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum AdaptationError {
    #[error("entry {index}: lower bound {lower} is above upper bound {upper} or not finite")]
    BadBounds {
        index: usize,
        lower: f64,
        upper: f64,
    },
    #[error("entry {index}: rate {value} must be finite and ≥ 0 (0 = adaptation off)")]
    BadRate { index: usize, value: f64 },
    #[error("entry {index}: s = {value} is not finite; θ̂ left unchanged")]
    NonFiniteS { index: usize, value: f64 },
    #[error("dt = {0} must be finite and ≥ 0; θ̂ left unchanged")]
    BadDt(f64),
}

/// What a successful [`Adaptation::step`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepReport {
    /// Bit i set: adapting entry i started the step outside its bounds and was moved to the
    /// nearest bound.
    pub reentered: u16,
    /// Bit i set: the projection switched entry i off (κ_i = 0) during this step.
    pub projected: u16,
}

/// The adaptation law (4.3) of one body: rates ρ and bounds θ⁻, θ⁺, all diagonal / per entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptation {
    rho: Theta,
    lower: Theta,
    upper: Theta,
}

impl Adaptation {
    /// From the diagonal of Γ of (4.3): `ρ_i = 1/Γ_ii`, and `Γ_ii = 0` means entry i does not adapt
    /// (the tables' convention, see the module doc). Γ_ii must be finite and ≥ 0.
    pub fn from_gamma(
        gamma: &Theta,
        lower: &Theta,
        upper: &Theta,
    ) -> Result<Self, AdaptationError> {
        let mut rho = [0.0; N_THETA];
        for (i, (&g, r)) in gamma.iter().zip(rho.iter_mut()).enumerate() {
            if !g.is_finite() || g < 0.0 {
                return Err(AdaptationError::BadRate { index: i, value: g });
            }
            *r = if g == 0.0 { 0.0 } else { 1.0 / g };
        }
        Self::from_rho(&rho, lower, upper)
    }

    /// From the rates ρ directly (`ρ_i = 0`: entry i does not adapt).
    pub fn from_rho(rho: &Theta, lower: &Theta, upper: &Theta) -> Result<Self, AdaptationError> {
        for i in 0..N_THETA {
            let (r, lo, hi) = (rho[i], lower[i], upper[i]);
            if !r.is_finite() || r < 0.0 {
                return Err(AdaptationError::BadRate { index: i, value: r });
            }
            if !lo.is_finite() || !hi.is_finite() || lo > hi {
                return Err(AdaptationError::BadBounds {
                    index: i,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        Ok(Adaptation {
            rho: *rho,
            lower: *lower,
            upper: *upper,
        })
    }

    pub fn rho(&self) -> &Theta {
        &self.rho
    }
    pub fn lower(&self) -> &Theta {
        &self.lower
    }
    pub fn upper(&self) -> &Theta {
        &self.upper
    }

    /// True when no entry adapts (ρ = 0 everywhere, e.g. Table 11.2's Γ_Pi = 0).
    pub fn is_off(&self) -> bool {
        self.rho.iter().all(|&r| r == 0.0)
    }

    /// Zhu's projection κ_i for the current estimate and s_i (docs/conventions.md).
    pub fn kappa(&self, i: usize, theta_i: f64, s_i: f64) -> f64 {
        if (theta_i <= self.lower[i] && s_i <= 0.0) || (theta_i >= self.upper[i] && s_i >= 0.0) {
            0.0
        } else {
            1.0
        }
    }

    /// The right-hand side of (4.3) with projection: `dθ̂_i/dt = ρ_i·s_i·κ_i`.
    /// Non-finite s gives an error and leaves `out` unchanged.
    pub fn rate(&self, theta: &Theta, s: &Theta, out: &mut Theta) -> Result<(), AdaptationError> {
        check_s(s)?;
        for i in 0..N_THETA {
            out[i] = if self.rho[i] == 0.0 {
                0.0
            } else {
                self.rho[i] * s[i] * self.kappa(i, theta[i], s[i])
            };
        }
        Ok(())
    }

    /// Project every adapting entry into its bounds; returns the mask of entries moved.
    /// Frozen entries (ρ_i = 0) are left alone.
    pub fn clamp(&self, theta: &mut Theta) -> u16 {
        let mut mask = 0u16;
        for i in 0..N_THETA {
            if self.rho[i] == 0.0 {
                continue;
            }
            let c = theta[i].clamp(self.lower[i], self.upper[i]);
            // `clamp` maps NaN to NaN: a NaN estimate goes to the lower bound.
            let c = if c.is_nan() { self.lower[i] } else { c };
            if c != theta[i] || theta[i].is_nan() {
                mask |= 1 << i;
            }
            theta[i] = c;
        }
        mask
    }

    /// One explicit-Euler step of (4.3) with projection, followed by an exact clamp to the bounds
    /// (module doc). On error θ̂ is unchanged.
    pub fn step(
        &self,
        theta: &mut Theta,
        s: &Theta,
        dt: f64,
    ) -> Result<StepReport, AdaptationError> {
        if !dt.is_finite() || dt < 0.0 {
            return Err(AdaptationError::BadDt(dt));
        }
        check_s(s)?;
        let reentered = self.clamp(theta);
        let mut projected = 0u16;
        for i in 0..N_THETA {
            if self.rho[i] == 0.0 {
                continue;
            }
            let kappa = self.kappa(i, theta[i], s[i]);
            if kappa == 0.0 {
                projected |= 1 << i;
                continue;
            }
            let next = theta[i] + dt * self.rho[i] * s[i];
            // ±∞ from an overflowing product clamps to the bound it points at.
            theta[i] = next.clamp(self.lower[i], self.upper[i]);
        }
        Ok(StepReport {
            reentered,
            projected,
        })
    }
}

fn check_s(s: &Theta) -> Result<(), AdaptationError> {
    match s.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(AdaptationError::NonFiniteS {
            index,
            value: s[index],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    fn bounds() -> (Theta, Theta) {
        let mut lo = [0.0; N_THETA];
        let mut hi = [0.0; N_THETA];
        for i in 0..N_THETA {
            lo[i] = -1.0 - i as f64 * 0.1;
            hi[i] = 2.0 + i as f64 * 0.3;
        }
        (lo, hi)
    }

    #[test]
    fn adversarial_s_keeps_theta_inside_bounds() {
        let (lo, hi) = bounds();
        let mut gamma = [0.2; N_THETA];
        gamma[0] = 1.0;
        gamma[5] = 1e-6; // very fast entry
        let ad = Adaptation::from_gamma(&gamma, &lo, &hi).unwrap();
        let mut rng = StdRng::seed_from_u64(7);
        let mut theta = [0.5; N_THETA];
        let mut refused = 0;
        for k in 0..100_000 {
            let mut s = [0.0; N_THETA];
            for x in s.iter_mut() {
                *x = match rng.random_range(0..6) {
                    0 => 1e6,
                    1 => -1e6,
                    2 => rng.random_range(-1e6..1e6),
                    3 => rng.random_range(-1.0..1.0),
                    4 => {
                        if k % 2 == 0 {
                            1e6
                        } else {
                            -1e6
                        }
                    } // sign flip every step
                    _ => 0.0,
                };
            }
            if rng.random_range(0..50) == 0 {
                s[rng.random_range(0..N_THETA)] = f64::NAN;
            }
            if rng.random_range(0..200) == 0 {
                s[rng.random_range(0..N_THETA)] = f64::INFINITY;
            }
            let dt = if rng.random_range(0..500) == 0 {
                f64::NAN
            } else {
                1e-3
            };
            let before = theta;
            match ad.step(&mut theta, &s, dt) {
                Ok(_) => {}
                Err(_) => {
                    refused += 1;
                    assert_eq!(before, theta, "a refused step must not touch θ̂");
                }
            }
            for i in 0..N_THETA {
                assert!(theta[i].is_finite());
                assert!(
                    lo[i] <= theta[i] && theta[i] <= hi[i],
                    "step {k} entry {i}: {}",
                    theta[i]
                );
            }
        }
        assert!(refused > 1000, "NaN injections were exercised ({refused})");
    }

    #[test]
    fn adaptation_off_leaves_theta_untouched() {
        let (lo, hi) = bounds();
        let ad = Adaptation::from_gamma(&[0.0; N_THETA], &lo, &hi).unwrap();
        assert!(ad.is_off());
        // Even an estimate outside the bounds is left alone when adaptation is off.
        let mut theta = [0.3; N_THETA];
        theta[2] = 100.0;
        let orig = theta;
        for _ in 0..1000 {
            ad.step(&mut theta, &[1e6; N_THETA], 1e-2).unwrap();
        }
        assert_eq!(theta, orig);

        // "Only Γ_B0(1,1) adapts" (Tables 11.3–11.4): only entry 0 moves.
        let mut gamma = [0.0; N_THETA];
        gamma[0] = 0.2;
        let ad = Adaptation::from_gamma(&gamma, &lo, &hi).unwrap();
        let mut theta = [0.3; N_THETA];
        ad.step(&mut theta, &[0.1; N_THETA], 0.01).unwrap();
        assert!((theta[0] - (0.3 + 0.01 * 0.1 / 0.2)).abs() < 1e-15);
        assert!(theta[1..].iter().all(|&t| t == 0.3));
    }

    #[test]
    fn pure_gradient_matches_analytic_integral() {
        // s(t) = cos(t), ρ = 5, far from the bounds: θ̂(T) = θ̂(0) + ρ·sin(T).
        let lo = [-1e3; N_THETA];
        let hi = [1e3; N_THETA];
        let ad = Adaptation::from_gamma(&[0.2; N_THETA], &lo, &hi).unwrap();
        let mut theta = [1.0; N_THETA];
        let (dt, n) = (1e-4, 20_000);
        for k in 0..n {
            // Midpoint sample makes Euler second-order for a time-only s.
            let t = (k as f64 + 0.5) * dt;
            ad.step(&mut theta, &[t.cos(); N_THETA], dt).unwrap();
        }
        let t_end = n as f64 * dt;
        let exact = 1.0 + 5.0 * t_end.sin();
        for &x in &theta {
            assert!((x - exact).abs() < 1e-8, "{x} vs {exact}");
        }
    }

    #[test]
    fn projection_stops_at_bound_and_releases_inward() {
        let (lo, hi) = bounds();
        let ad = Adaptation::from_rho(&[1.0; N_THETA], &lo, &hi).unwrap();
        let mut theta = [0.0; N_THETA];
        // Push up hard: lands exactly on θ⁺ and stays there.
        for _ in 0..10 {
            ad.step(&mut theta, &[1e6; N_THETA], 1.0).unwrap();
        }
        assert_eq!(theta, hi);
        let r = ad.step(&mut theta, &[1.0; N_THETA], 1.0).unwrap();
        assert_eq!(r.projected, (1 << N_THETA) - 1);
        // Inward s is not blocked.
        ad.step(&mut theta, &[-0.5; N_THETA], 1.0).unwrap();
        for i in 0..N_THETA {
            assert!((theta[i] - (hi[i] - 0.5)).abs() < 1e-12);
        }
    }

    #[test]
    fn start_outside_is_reentered_and_reported() {
        let (lo, hi) = bounds();
        let ad = Adaptation::from_rho(&[1.0; N_THETA], &lo, &hi).unwrap();
        let mut theta = [0.0; N_THETA];
        theta[3] = 50.0;
        theta[4] = -50.0;
        let r = ad.step(&mut theta, &[0.0; N_THETA], 1e-3).unwrap();
        assert_eq!(r.reentered, (1 << 3) | (1 << 4));
        assert_eq!(theta[3], hi[3]);
        assert_eq!(theta[4], lo[4]);
    }

    #[test]
    fn bad_construction_and_dt_are_errors() {
        let (lo, hi) = bounds();
        assert!(matches!(
            Adaptation::from_gamma(&[-1.0; N_THETA], &lo, &hi),
            Err(AdaptationError::BadRate { index: 0, .. })
        ));
        assert!(matches!(
            Adaptation::from_rho(&[1.0; N_THETA], &hi, &lo),
            Err(AdaptationError::BadBounds { index: 0, .. })
        ));
        let ad = Adaptation::from_rho(&[1.0; N_THETA], &lo, &hi).unwrap();
        let mut theta = [0.0; N_THETA];
        for dt in [f64::NAN, f64::INFINITY, -1e-3] {
            assert!(matches!(
                ad.step(&mut theta, &[1.0; N_THETA], dt),
                Err(AdaptationError::BadDt(_))
            ));
        }
        assert_eq!(theta, [0.0; N_THETA]);
    }

    /// Each bad rate or bound is refused on its own, at its index, with the value given:
    /// Γ_ii = +∞ (which would otherwise read as ρ_i = 0, "off") or negative, ρ_i negative or
    /// infinite, a bound that is NaN or infinite with the other one finite. Kills `||` → `&&`
    /// in the checks of `from_gamma` and `from_rho`.
    #[test]
    fn each_bad_rate_or_bound_is_refused_on_its_own() {
        let (lo, hi) = bounds();
        for g in [f64::INFINITY, -4.0, f64::NAN] {
            let mut gamma = [0.2; N_THETA];
            gamma[3] = g;
            match Adaptation::from_gamma(&gamma, &lo, &hi) {
                Err(AdaptationError::BadRate { index: 3, value }) => {
                    assert_eq!(value.to_bits(), g.to_bits(), "Γ = {g}")
                }
                other => panic!("Γ = {g}: {other:?}"),
            }
        }
        for r in [-1.0, f64::INFINITY, f64::NAN] {
            let mut rho = [1.0; N_THETA];
            rho[2] = r;
            assert!(
                matches!(
                    Adaptation::from_rho(&rho, &lo, &hi),
                    Err(AdaptationError::BadRate { index: 2, .. })
                ),
                "ρ = {r}"
            );
        }
        for (l, h) in [
            (f64::NEG_INFINITY, 1.0),
            (f64::NAN, 1.0),
            (-1.0, f64::INFINITY),
            (-1.0, f64::NAN),
        ] {
            let (mut lo, mut hi) = (lo, hi);
            lo[7] = l;
            hi[7] = h;
            assert!(
                matches!(
                    Adaptation::from_rho(&[1.0; N_THETA], &lo, &hi),
                    Err(AdaptationError::BadBounds { index: 7, .. })
                ),
                "[{l}, {h}]"
            );
        }
    }

    /// θ⁻_i = θ⁺_i is allowed: the entry is pinned at that value whatever s says.
    #[test]
    fn equal_bounds_pin_the_entry() {
        let (mut lo, mut hi) = bounds();
        lo[5] = 0.7;
        hi[5] = 0.7;
        let ad = Adaptation::from_rho(&[1.0; N_THETA], &lo, &hi).unwrap();
        let mut theta = [0.0; N_THETA];
        for s in [1e3, -1e3] {
            ad.step(&mut theta, &[s; N_THETA], 0.1).unwrap();
            assert_eq!(theta[5], 0.7);
        }
    }

    /// κ of the projection (4.3), at each bound with s pointing out, in and zero, and inside.
    #[test]
    fn kappa_switches_off_outward_motion_at_a_bound_only() {
        let (lo, hi) = bounds();
        let ad = Adaptation::from_rho(&[1.0; N_THETA], &lo, &hi).unwrap();
        let i = 4;
        let (l, h) = (lo[i], hi[i]);
        let mid = 0.5 * (l + h);
        let cases = [
            (l, -1.0, 0.0),
            (l, 0.0, 0.0),
            (l, 1.0, 1.0),
            (l - 1.0, -1.0, 0.0),
            (h, 1.0, 0.0),
            (h, 0.0, 0.0),
            (h, -1.0, 1.0),
            (h + 1.0, 1.0, 0.0),
            (mid, 1.0, 1.0),
            (mid, -1.0, 1.0),
            (mid, 0.0, 1.0),
        ];
        for (theta, s, kappa) in cases {
            assert_eq!(ad.kappa(i, theta, s), kappa, "θ̂ = {theta}, s = {s}");
        }
    }

    /// `rate` is ρ_i·s_i·κ_i entry by entry: a free entry moves at ρ·s, a frozen one (ρ = 0) and
    /// one pushed out at its bound do not; a non-finite s is refused and `out` is left alone.
    #[test]
    fn rate_is_rho_times_s_times_kappa() {
        let (lo, hi) = bounds();
        let mut rho = [0.0; N_THETA];
        for (i, r) in rho.iter_mut().enumerate() {
            *r = if i == 1 { 0.0 } else { 0.5 + i as f64 };
        }
        let ad = Adaptation::from_rho(&rho, &lo, &hi).unwrap();
        assert!(!ad.is_off());
        let mut theta = [0.25; N_THETA];
        theta[6] = hi[6];
        theta[8] = lo[8];
        let mut s = [0.0; N_THETA];
        for (i, x) in s.iter_mut().enumerate() {
            *x = 3.0 - 0.5 * i as f64;
        }
        s[6] = 2.0;
        s[8] = -2.0;
        let mut out = [f64::NAN; N_THETA];
        ad.rate(&theta, &s, &mut out).unwrap();
        for i in 0..N_THETA {
            let expected = match i {
                1 | 6 | 8 => 0.0,
                _ => rho[i] * s[i],
            };
            assert_eq!(out[i], expected, "entry {i}");
        }
        let before = out;
        s[9] = f64::NAN;
        assert!(matches!(
            ad.rate(&theta, &s, &mut out),
            Err(AdaptationError::NonFiniteS { index: 9, .. })
        ));
        assert_eq!(out.map(f64::to_bits), before.map(f64::to_bits));
    }

    /// dt = 0 is a valid step that moves nothing (only the re-entry clamp acts).
    #[test]
    fn a_zero_dt_step_is_accepted_and_moves_nothing_inside() {
        let (lo, hi) = bounds();
        let ad = Adaptation::from_rho(&[1.0; N_THETA], &lo, &hi).unwrap();
        let mut theta = [0.5; N_THETA];
        theta[2] = 40.0;
        let r = ad.step(&mut theta, &[1.0; N_THETA], 0.0).unwrap();
        assert_eq!(r.reentered, 1 << 2);
        let mut expected = [0.5; N_THETA];
        expected[2] = hi[2];
        assert_eq!(theta, expected);
    }
}

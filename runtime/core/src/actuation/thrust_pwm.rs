//! The thrust → PWM map of §11.2.1, its inverse, the ESC range and battery compensation.
//!
//! # The map (11.1) / (A.13)
//!
//! Appendix A.2 combines the rotor aerodynamics with the dc-motor circuit. With
//! `F = kT·ρ·D⁴·q̇²` (A.5), `τ_drag = (D·kQ/kT)·F` (A.7), `V_m = k_bemf·q̇ + R_m·I_m` (A.8),
//! `τ_p = k_m·I_m` (A.9) and `τ_p = τ_drag` (A.11), the motor voltage is
//! `V_m = k_bemf·q̇ + (R_m/k_m)·τ_p` ((A.10) as printed drops R_m), so
//!
//! ```text
//! V_m = (R_m·D·kQ / (k_m·kT))·F + (k_bemf / (D²·√(ρ·kT)))·√F          (A.12)
//! ```
//!
//! The ESC gives `V_m = D_pwm·V_battery` above a threshold duty cycle, hence
//!
//! ```text
//! D_pwm = γ1·F + γ2·√F + γ3                                          (11.1), (A.13)
//! ```
//!
//! with γ1, γ2 ∝ 1/V_battery and γ3 the ESC threshold. Here D_pwm is the ESC pulse width in µs
//! and F the rotor thrust in N; the thesis fit for the DJI 4114 PRO 400 KV motor is
//! γ = (−7.3, 178.5, 1007.9) ([`ThrustPwm::thesis`]).
//!
//! A fitted γ1 may be negative (the thesis' is): then (11.1) is a parabola in √F with its top at
//! `√F* = −γ2/(2·γ1)` (149.5 N, 2099 µs for the thesis fit, beyond the ESC range). Thrusts
//! above F* are treated as F*, so the map is monotone and its inverse unique.
//!
//! # Battery compensation (§11.2.2)
//!
//! The thesis blames its altitude error (< 3.5 cm) on the battery voltage sagging with eight
//! motors drawing current while γ were identified with one, and suggests "using battery voltage
//! measurements in real-time". Since γ1 and γ2 scale with 1/V_battery (A.13) and γ3 does not,
//! γ identified at V_nominal give, at a measured V_battery,
//!
//! ```text
//! D_pwm = γ3 + (V_nominal / V_battery)·(γ1·F + γ2·√F)
//! ```
//!
//! [`BatteryCompensation::ratio`] gives that factor, bounded, and 1 (no compensation) for a
//! missing or implausible reading.

#[cfg(not(feature = "std"))]
use num_traits::Float;
use thiserror::Error;

/// Why a thrust–PWM conversion was refused.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum PwmMapError {
    #[error("thrust-PWM coefficient γ{index} = {value} is not finite")]
    NonFiniteGamma { index: usize, value: f64 },
    #[error("γ2 = {0} must be > 0: the map (11.1) must increase from zero thrust")]
    NotIncreasing(f64),
    #[error("{what} = {value} is not finite")]
    NonFinite { what: &'static str, value: f64 },
    #[error("battery voltage ratio {0} must be finite and > 0")]
    BadVoltageRatio(f64),
    #[error("ESC range stop {min_us} µs, idle {idle_us} µs, max {max_us} µs: need finite stop ≤ idle < max")]
    BadEscRange {
        min_us: f64,
        idle_us: f64,
        max_us: f64,
    },
    #[error("nominal battery voltage {nominal_v} V and ratio bound {max_ratio}: need finite V > 0 and bound ≥ 1")]
    BadBattery { nominal_v: f64, max_ratio: f64 },
}

/// The thrust → PWM map (11.1): `D_pwm = γ1·F + γ2·√F + γ3` (µs, with F in N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustPwm {
    gamma: [f64; 3],
}

impl ThrustPwm {
    /// γ identified in §11.2.1 for the DJI 4114 PRO 400 KV motor with its ESC.
    pub const THESIS_GAMMA: [f64; 3] = [-7.3, 178.5, 1007.9];

    /// The map with γ1, γ2, γ3; γ2 must be > 0 so that the pulse grows with thrust.
    pub fn new(gamma1: f64, gamma2: f64, gamma3: f64) -> Result<Self, PwmMapError> {
        let gamma = [gamma1, gamma2, gamma3];
        if let Some(i) = gamma.iter().position(|g| !g.is_finite()) {
            return Err(PwmMapError::NonFiniteGamma {
                index: i + 1,
                value: gamma[i],
            });
        }
        if gamma2 <= 0.0 {
            return Err(PwmMapError::NotIncreasing(gamma2));
        }
        Ok(ThrustPwm { gamma })
    }

    /// The thesis map, γ = (−7.3, 178.5, 1007.9) (§11.2.1).
    pub fn thesis() -> Self {
        let [g1, g2, g3] = Self::THESIS_GAMMA;
        ThrustPwm {
            gamma: [g1, g2, g3],
        }
    }

    /// [γ1, γ2, γ3].
    pub fn gamma(&self) -> [f64; 3] {
        self.gamma
    }

    /// √F* at the top of the parabola when γ1 < 0; `None` when the map grows for ever.
    fn sqrt_thrust_top(&self) -> Option<f64> {
        let [g1, g2, _] = self.gamma;
        (g1 < 0.0).then(|| -g2 / (2.0 * g1))
    }

    /// F* (N), the largest thrust the map can express (γ1 < 0), or `None` (γ1 ≥ 0).
    pub fn max_thrust(&self) -> Option<f64> {
        self.sqrt_thrust_top().map(|s| s * s)
    }

    /// (11.1): the pulse width (µs) for thrust F (N). F < 0 counts as 0 and F > F* as F*.
    pub fn pwm_us(&self, thrust: f64) -> Result<f64, PwmMapError> {
        self.pwm_us_at(thrust, 1.0)
    }

    /// (11.1) with battery compensation: `γ3 + ratio·(γ1·F + γ2·√F)`, `ratio` from
    /// [`BatteryCompensation::ratio`].
    pub fn pwm_us_at(&self, thrust: f64, ratio: f64) -> Result<f64, PwmMapError> {
        if !thrust.is_finite() {
            return Err(PwmMapError::NonFinite {
                what: "thrust",
                value: thrust,
            });
        }
        check_ratio(ratio)?;
        let [g1, g2, g3] = self.gamma;
        let mut s = thrust.max(0.0).sqrt();
        if let Some(top) = self.sqrt_thrust_top() {
            s = s.min(top);
        }
        Ok(g3 + ratio * (g1 * s * s + g2 * s))
    }

    /// The inverse of (11.1): the thrust (N) a pulse (µs) gives. Pulses at or below γ3 (the
    /// ESC threshold) give 0; pulses past the top of the parabola give F*.
    pub fn thrust_n(&self, pwm_us: f64) -> Result<f64, PwmMapError> {
        self.thrust_n_at(pwm_us, 1.0)
    }

    /// The inverse of [`ThrustPwm::pwm_us_at`]. It solves `γ1·s² + γ2·s = (D − γ3)/ratio` for
    /// s = √F on the rising branch, in the cancellation-free form `s = 2y/(γ2 + √(γ2² + 4·γ1·y))`.
    pub fn thrust_n_at(&self, pwm_us: f64, ratio: f64) -> Result<f64, PwmMapError> {
        if !pwm_us.is_finite() {
            return Err(PwmMapError::NonFinite {
                what: "PWM pulse",
                value: pwm_us,
            });
        }
        check_ratio(ratio)?;
        let [g1, g2, g3] = self.gamma;
        let y = (pwm_us - g3) / ratio;
        if y <= 0.0 {
            return Ok(0.0);
        }
        let discriminant = g2 * g2 + 4.0 * g1 * y;
        let s = if discriminant <= 0.0 {
            self.sqrt_thrust_top().unwrap_or(0.0)
        } else {
            2.0 * y / (g2 + discriminant.sqrt())
        };
        let thrust = s * s;
        if thrust.is_finite() {
            Ok(thrust)
        } else {
            Err(PwmMapError::NonFinite {
                what: "thrust from PWM",
                value: thrust,
            })
        }
    }

    /// The ESC command for thrust F (N): (11.1) with battery `ratio`, clamped to the armed ESC
    /// range `[idle, max]`.
    pub fn command(
        &self,
        esc: &EscRange,
        thrust: f64,
        ratio: f64,
    ) -> Result<PwmCommand, PwmMapError> {
        Ok(esc.clamp(self.pwm_us_at(thrust, ratio)?))
    }
}

fn check_ratio(ratio: f64) -> Result<(), PwmMapError> {
    if ratio.is_finite() && ratio > 0.0 {
        Ok(())
    } else {
        Err(PwmMapError::BadVoltageRatio(ratio))
    }
}

/// The pulse range an ESC accepts (µs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EscRange {
    /// Motor stop, sent while disarmed.
    pub min_us: f64,
    /// Lowest armed command (min-throttle): keeps the motors spinning above the ESC dead band
    /// (below γ3 of (A.13) the ESC does not react).
    pub idle_us: f64,
    /// Full throttle.
    pub max_us: f64,
}

impl Default for EscRange {
    /// 1000 µs stop, 1050 µs idle, 2000 µs full: the standard RC-PWM range.
    fn default() -> Self {
        EscRange {
            min_us: 1000.0,
            idle_us: 1050.0,
            max_us: 2000.0,
        }
    }
}

/// Which end of the armed range a command was clamped to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PwmClamp {
    None,
    Idle,
    Max,
}

/// One ESC command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PwmCommand {
    /// Pulse width (µs), within the ESC range.
    pub pulse_us: f64,
    pub clamp: PwmClamp,
}

impl PwmCommand {
    /// The pulse rounded to whole µs, as MSP motor commands carry it.
    pub fn pulse_us_u16(&self) -> u16 {
        // pulse_us is finite and inside an ESC range, so the cast only rounds.
        self.pulse_us.round().clamp(0.0, u16::MAX as f64) as u16
    }
}

impl EscRange {
    /// A validated range: finite, stop ≤ idle < max.
    pub fn new(min_us: f64, idle_us: f64, max_us: f64) -> Result<Self, PwmMapError> {
        let finite = min_us.is_finite() && idle_us.is_finite() && max_us.is_finite();
        if finite && min_us <= idle_us && idle_us < max_us {
            Ok(EscRange {
                min_us,
                idle_us,
                max_us,
            })
        } else {
            Err(PwmMapError::BadEscRange {
                min_us,
                idle_us,
                max_us,
            })
        }
    }

    /// An armed command: `pulse` clamped to `[idle, max]` (a non-finite pulse gives idle).
    pub fn clamp(&self, pulse_us: f64) -> PwmCommand {
        if pulse_us.is_nan() || pulse_us < self.idle_us {
            PwmCommand {
                pulse_us: self.idle_us,
                clamp: PwmClamp::Idle,
            }
        } else if pulse_us > self.max_us {
            PwmCommand {
                pulse_us: self.max_us,
                clamp: PwmClamp::Max,
            }
        } else {
            PwmCommand {
                pulse_us,
                clamp: PwmClamp::None,
            }
        }
    }

    /// The disarmed command: motor stop.
    pub fn stop(&self) -> PwmCommand {
        PwmCommand {
            pulse_us: self.min_us,
            clamp: PwmClamp::None,
        }
    }
}

/// Battery-voltage compensation of (11.1) (§11.2.2, see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryCompensation {
    /// The battery voltage at which γ were identified (V).
    pub nominal_v: f64,
    /// The factor is kept within `[1/max_ratio, max_ratio]`, so a bad reading cannot command
    /// a wild pulse.
    pub max_ratio: f64,
}

impl BatteryCompensation {
    /// Compensation for γ identified at `nominal_v`, with the factor bounded to [1/1.5, 1.5].
    pub fn new(nominal_v: f64) -> Result<Self, PwmMapError> {
        Self::with_bound(nominal_v, 1.5)
    }

    pub fn with_bound(nominal_v: f64, max_ratio: f64) -> Result<Self, PwmMapError> {
        let ok = nominal_v.is_finite() && nominal_v > 0.0 && max_ratio.is_finite();
        if ok && max_ratio >= 1.0 {
            Ok(BatteryCompensation {
                nominal_v,
                max_ratio,
            })
        } else {
            Err(PwmMapError::BadBattery {
                nominal_v,
                max_ratio,
            })
        }
    }

    /// `V_nominal / V_measured`, the factor on `γ1·F + γ2·√F` (A.13), bounded. A missing
    /// reading (non-finite or ≤ 0 V) gives 1: no compensation.
    pub fn ratio(&self, measured_v: f64) -> f64 {
        if !(measured_v.is_finite() && measured_v > 0.0) {
            return 1.0;
        }
        (self.nominal_v / measured_v).clamp(1.0 / self.max_ratio, self.max_ratio)
    }
}

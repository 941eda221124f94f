//! The brushless dc motor of each rotor and its ESC (thesis Appendix A.2, §10.2.2, §11.2.1).
//!
//! # Motor (A.8)–(A.9), inductance ignored
//!
//! ```text
//! V_m = k_bemf·ω + R_m·I_m        (A.8)
//! τ_p = k_m·I_m                    (A.9)
//! ⇒ τ_p = k_m·(V_m − k_bemf·ω)/R_m,   V_m = k_bemf·ω + (R_m/k_m)·τ_p      ((A.10) with R_m)
//! ```
//!
//! (A.10) as printed drops R_m; the version here keeps it. ω and τ_p are in the rotor's *spin
//! sense*: `ω = s·q̇_p`, and the torque on the rotor joint is `s·τ_p`, with s = ±1 the rotor's
//! [`SpinDirection`](aerovdc_model::SpinDirection) (ccw +1, cw −1). The rotor speed
//! itself is a state of the multibody plant (the rotors are bodies), so the motor has no state
//! of its own.
//!
//! A plain ESC cannot push current back into the battery: with `regenerative = false` (the
//! default) the motor current is clamped at zero when the back-EMF exceeds the applied voltage,
//! and the rotor is slowed by its aerodynamic drag only. With `regenerative = true` the current
//! may go negative (active braking).
//!
//! # ESC: pulse width → duty cycle
//!
//! The ESC ignores pulses below its threshold γ3 (§A.2: "ESCs are usually calibrated such that
//! they do not react to duty cycles below a certain value") and maps the rest linearly to the
//! duty cycle, `duty = (D_pwm − γ3)/(D_max − γ3)` clamped to [0, 1], `V_m = duty·V_battery`.
//! With (A.12) this is (A.13), `D_pwm = γ1·F + γ2·√F + γ3`, with
//! `γ1 = S·R_m·kQ/(k_m·kT·V_b)` and `γ2 = S·k_bemf/(√kT·V_b)`, `S = D_max − γ3` (µs per unit duty)
//! ([`Esc::gammas`]).
//!
//! # Numbers (DJI S1000 with DJI 4114 PRO 400 KV motors on 6S, §10.2.2, §11.2.1)
//!
//! - `k_bemf = k_m = 60/(2π·400) = 0.023873 V·s/rad = N·m/A`: the 400 KV rating of the thesis'
//!   motor (§11.2.1); for a brushless motor the two constants are equal in SI units.
//!   Cross-check: the thesis fit γ2 = 178.5 at 22.2 V gives k_bemf = 0.0215 V·s/rad (≈ 444 KV),
//!   11 % off.
//! - `R_m = 0.25 Ω`: chosen (not in the thesis): winding plus ESC switches and wiring. With the
//!   §11.1 robot (4.318 kg, 427 rad/s hover, τ_p = 0.20 N·m, 8.4 A) hover needs V_m = 12.3 V:
//!   50 % duty on a 6S pack at 90 % charge (24.7 V at rest; 51 % with the sag under the 34 A
//!   hover current), 55 % at the nominal 22.2 V.
//! - ESC: γ3 = 1007.9 µs threshold (the thesis fit of (11.1)), full duty at 2000 µs (standard
//!   RC PWM, 1000–2000 µs).
//!
//! The thesis' fitted γ1 = −7.3 is negative, which no resistance explains; §11.2.2 attributes
//! the fit's error to the battery voltage sag during identification. The plant uses the
//! physical motor above and lets the battery (`crate::battery`) sag.

use crate::error::SimError;
use crate::prelude::*;

/// Parameters of one dc motor (A.8)–(A.9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorParams {
    /// Torque constant k_m (N·m/A).
    pub k_m: f64,
    /// Back-EMF constant k_bemf (V·s/rad).
    pub k_bemf: f64,
    /// Circuit resistance R_m (Ω).
    pub r_m: f64,
    /// True when the ESC may drive the current negative (active braking, regeneration).
    pub regenerative: bool,
}

impl MotorParams {
    /// DJI 4114 PRO 400 KV-like motor (module doc).
    pub fn dji_4114_400kv() -> Self {
        let k = 60.0 / (2.0 * core::f64::consts::PI * 400.0);
        MotorParams {
            k_m: k,
            k_bemf: k,
            r_m: 0.25,
            regenerative: false,
        }
    }

    /// Checks that every constant is finite and positive.
    pub fn validate(&self) -> Result<(), SimError> {
        for (name, v) in [
            ("k_m", self.k_m),
            ("k_bemf", self.k_bemf),
            ("R_m", self.r_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimError::BadConfig(format!(
                    "motor {name} = {v} must be finite and > 0"
                )));
            }
        }
        Ok(())
    }

    /// Motor current (A) from (A.8) at applied voltage `v_m` and spin-sense speed `omega`.
    /// Clamped at 0 for a non-regenerative ESC.
    pub fn current(&self, v_m: f64, omega: f64) -> f64 {
        let i = (v_m - self.k_bemf * omega) / self.r_m;
        if self.regenerative {
            i
        } else {
            i.max(0.0)
        }
    }

    /// Motor torque (N·m, spin sense) from (A.9) for a current.
    pub fn torque(&self, current: f64) -> f64 {
        self.k_m * current
    }

    /// The voltage that gives torque `tau` (spin sense) at speed `omega`: (A.10) with R_m,
    /// `V_m = k_bemf·ω + (R_m/k_m)·τ_p`.
    pub fn voltage_for_torque(&self, tau: f64, omega: f64) -> f64 {
        self.k_bemf * omega + self.r_m / self.k_m * tau
    }

    /// Steady-state spin speed (rad/s) at duty `duty` on a bus of `v_batt` volts for a rotor
    /// with drag coefficient `k_q` (N·m·s²), (A.6) = (A.9) (A.11):
    /// `k_m·(d·V − k_bemf·ω)/R_m = kQ·ω²`, the positive root. Zero for non-positive voltage.
    pub fn steady_speed(&self, duty: f64, v_batt: f64, k_q: f64) -> f64 {
        let v = duty * v_batt;
        if v.is_nan() || v <= 0.0 {
            return 0.0;
        }
        let a = k_q * self.r_m;
        let b = self.k_m * self.k_bemf;
        let c = self.k_m * v;
        if a <= 0.0 {
            return v / self.k_bemf;
        }
        (-b + (b * b + 4.0 * a * c).sqrt()) / (2.0 * a)
    }
}

impl Default for MotorParams {
    fn default() -> Self {
        MotorParams::dji_4114_400kv()
    }
}

/// An ESC: PWM pulse width (µs) → duty cycle, with a dead band below the threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Esc {
    /// γ3 of (A.13): pulses at or below it give zero duty (µs).
    pub threshold_us: f64,
    /// Pulse width of full duty (µs).
    pub max_us: f64,
}

impl Esc {
    /// γ3 = 1007.9 µs (thesis fit), full duty at 2000 µs.
    pub fn thesis() -> Self {
        Esc {
            threshold_us: 1007.9,
            max_us: 2000.0,
        }
    }

    /// Checks the range.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.threshold_us.is_finite()
            && self.max_us.is_finite()
            && self.max_us > self.threshold_us)
        {
            return Err(SimError::BadConfig(format!(
                "ESC range [{}, {}] µs must be finite and increasing",
                self.threshold_us, self.max_us
            )));
        }
        Ok(())
    }

    /// µs per unit duty, S of the module doc.
    pub fn span(&self) -> f64 {
        self.max_us - self.threshold_us
    }

    /// The duty cycle in [0, 1] of a pulse width. Non-finite pulses are an error.
    pub fn duty(&self, pwm_us: f64) -> Result<f64, SimError> {
        if !pwm_us.is_finite() {
            return Err(SimError::NonFinite("ESC PWM command"));
        }
        Ok(((pwm_us - self.threshold_us) / self.span()).clamp(0.0, 1.0))
    }

    /// The pulse width of a duty cycle (clamped to [0, 1]).
    pub fn pwm_for_duty(&self, duty: f64) -> f64 {
        self.threshold_us + duty.clamp(0.0, 1.0) * self.span()
    }

    /// The inverse for the rotor-torque controllers (8.5): the pulse that makes `motor` give
    /// torque `tau` (spin sense) at spin speed `omega` on a bus of `v_batt` volts: (A.10) with
    /// R_m, then `duty = V_m/V_b`. Clamped to the ESC range; an error for non-finite input or a
    /// non-positive bus voltage.
    pub fn pwm_for_torque(
        &self,
        motor: &MotorParams,
        tau: f64,
        omega: f64,
        v_batt: f64,
    ) -> Result<f64, SimError> {
        if !(tau.is_finite() && omega.is_finite()) {
            return Err(SimError::NonFinite("required rotor torque or speed"));
        }
        if !(v_batt.is_finite() && v_batt > 0.0) {
            return Err(SimError::BadConfig(format!(
                "battery voltage {v_batt} V must be finite and > 0"
            )));
        }
        Ok(self.pwm_for_duty(motor.voltage_for_torque(tau, omega) / v_batt))
    }

    /// The steady-state thrust → PWM map (A.12)–(A.13) for a rotor with coefficients `k_t`,
    /// `k_q`: `ω = √(F/kT)` (A.5), `τ_p = kQ·ω²` (A.6), (A.11), then [`Self::pwm_for_torque`].
    pub fn pwm_for_thrust(
        &self,
        motor: &MotorParams,
        k_t: f64,
        k_q: f64,
        thrust: f64,
        v_batt: f64,
    ) -> Result<f64, SimError> {
        if !thrust.is_finite() {
            return Err(SimError::NonFinite("required rotor thrust"));
        }
        if !(k_t > 0.0 && k_q >= 0.0) {
            return Err(SimError::BadConfig(format!(
                "rotor coefficients kT = {k_t}, kQ = {k_q}"
            )));
        }
        let omega = (thrust.max(0.0) / k_t).sqrt();
        self.pwm_for_torque(motor, k_q * omega * omega, omega, v_batt)
    }

    /// (γ1, γ2, γ3) of (A.13) for this ESC, `motor` and rotor at bus voltage `v_batt`.
    pub fn gammas(&self, motor: &MotorParams, k_t: f64, k_q: f64, v_batt: f64) -> [f64; 3] {
        let s = self.span();
        [
            s * motor.r_m * k_q / (motor.k_m * k_t * v_batt),
            s * motor.k_bemf / (k_t.sqrt() * v_batt),
            self.threshold_us,
        ]
    }
}

impl Default for Esc {
    fn default() -> Self {
        Esc::thesis()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_inverse_round_trips() {
        let m = MotorParams::default();
        let esc = Esc::thesis();
        let (tau, w, vb) = (0.2, 430.0, 24.0);
        let pwm = esc.pwm_for_torque(&m, tau, w, vb).unwrap();
        let d = esc.duty(pwm).unwrap();
        let i = m.current(d * vb, w);
        assert!((m.torque(i) - tau).abs() < 1e-12);
    }

    #[test]
    fn dead_band_and_errors() {
        let esc = Esc::thesis();
        assert_eq!(esc.duty(1000.0).unwrap(), 0.0);
        assert_eq!(esc.duty(2500.0).unwrap(), 1.0);
        assert!(esc.duty(f64::NAN).is_err());
        assert!(esc
            .pwm_for_torque(&MotorParams::default(), 0.1, 1.0, 0.0)
            .is_err());
    }
}

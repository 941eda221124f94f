//! A rotor-speed loop for ESCs that are driven open loop by pulses (MSP_SET_MOTOR carries no
//! rotor speed back).
//!
//! The steady-state map (A.12)–(A.13) gives the pulse that *eventually* spins a rotor at the
//! speed of its thrust. Each rotor gets there with a time constant of about 75 ms: its spin
//! inertia J against the back-EMF damping `k_m·k_bemf/R_m` and the drag slope `2·kQ·ω`
//! (Appendix A.2). A controller that assumes its thrust is applied at once then sees that lag
//! as a disturbance. The speed loop drives each rotor by
//!
//! `τ_p = kQ·ω_t² + J·(ω_t − ω)/T`  ([`speed_loop_torque`]),  `ω_t = √(F/kT)` (A.5),
//!
//! the drag torque of the target speed plus a first-order pull of time constant
//! [`SPEED_LOOP_TIME`]; the pulse for that torque at speed ω follows from (A.10)
//! (`Esc::pwm_for_torque`). The simulator can use the true ω. The flight runtime cannot, so
//! [`SpeedObserver`] integrates each rotor's spin equation (A.8)–(A.11),
//! `J·ω̇ = k_m·I_m(duty·V_b, ω) − kQ·ω²`, with the pulses actually sent and the measured battery
//! voltage (MSP_ANALOG).

use super::MAX_ROTORS;
use crate::motor::{Esc, MotorParams};
use crate::prelude::*;
use aerovdc_model::Model;

/// Time constant (s) of the speed loop.
pub const SPEED_LOOP_TIME: f64 = 0.01;

/// Longest integration step (s) of [`SpeedObserver::advance`].
const MAX_STEP: f64 = 5e-4;

/// The motor torque (N·m, spin sense) that makes a rotor at speed `omega` reach `target`
/// (rad/s, spin sense) with time constant [`SPEED_LOOP_TIME`] (module doc).
pub fn speed_loop_torque(k_q: f64, spin_inertia: f64, target: f64, omega: f64) -> f64 {
    k_q * target * target + spin_inertia * (target - omega) / SPEED_LOOP_TIME
}

/// Each rotor's spin inertia about its axis (kg·m²), in the order of `model.rotors`.
pub fn spin_inertias(model: &Model) -> Vec<f64> {
    model
        .rotors
        .iter()
        .map(|r| {
            let a = r.joint.axis;
            (a.transpose() * r.body.inertia.inertia_com * a)[(0, 0)]
        })
        .collect()
}

/// The model-based rotor-speed estimate of the flight runtime (module doc).
#[derive(Clone, Debug)]
pub struct SpeedObserver {
    m: usize,
    spin_inertia: [f64; MAX_ROTORS],
    k_q: [f64; MAX_ROTORS],
    motor: MotorParams,
    esc: Esc,
    /// Spin-sense speeds (rad/s).
    omega: [f64; MAX_ROTORS],
}

impl SpeedObserver {
    /// Rotors at rest. `None` when the model has more than [`MAX_ROTORS`] rotors.
    pub fn new(model: &Model, motor: MotorParams, esc: Esc) -> Option<Self> {
        let m = model.n_rotors();
        if m > MAX_ROTORS {
            return None;
        }
        let j = spin_inertias(model);
        let mut o = SpeedObserver {
            m,
            spin_inertia: [0.0; MAX_ROTORS],
            k_q: [0.0; MAX_ROTORS],
            motor,
            esc,
            omega: [0.0; MAX_ROTORS],
        };
        for (i, r) in model.rotors.iter().enumerate() {
            o.spin_inertia[i] = j[i];
            o.k_q[i] = r.k_drag;
        }
        Some(o)
    }

    /// Rotors at the hover speed of `model` (a mission that starts airborne).
    pub fn hovering(model: &Model, motor: MotorParams, esc: Esc) -> Option<Self> {
        let mut o = SpeedObserver::new(model, motor, esc)?;
        let thrust = model.hover_thrust_per_rotor();
        let w: Vec<f64> = model
            .rotors
            .iter()
            .map(|r| (thrust / r.k_thrust).sqrt())
            .collect();
        o.set_speeds(&w);
        Some(o)
    }

    /// Start from these spin-sense speeds.
    pub fn set_speeds(&mut self, omega: &[f64]) {
        for (o, &w) in self.omega.iter_mut().zip(omega).take(self.m) {
            *o = if w.is_finite() { w.max(0.0) } else { 0.0 };
        }
    }

    /// Spin-sense speed estimates (rad/s).
    pub fn speeds(&self) -> &[f64] {
        &self.omega[..self.m]
    }

    /// Spin inertia and drag coefficient of rotor `i`.
    pub fn rotor(&self, i: usize) -> (f64, f64) {
        (self.spin_inertia[i], self.k_q[i])
    }

    /// Integrate `dt` seconds with `pulses_us` applied on a bus of `v_batt` volts. A pulse the
    /// ESC does not accept (non-finite) or a non-finite voltage counts as no drive.
    pub fn advance(&mut self, pulses_us: &[f64], v_batt: f64, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let steps = (dt / MAX_STEP).ceil().max(1.0);
        let h = dt / steps;
        let v_b = if v_batt.is_finite() {
            v_batt.max(0.0)
        } else {
            0.0
        };
        for (i, &pulse) in pulses_us.iter().enumerate().take(self.m) {
            let duty = self.esc.duty(pulse).unwrap_or(0.0);
            let (j, k_q) = (self.spin_inertia[i], self.k_q[i]);
            if j <= 0.0 {
                // A massless rotor is always at its steady speed.
                self.omega[i] = self.motor.steady_speed(duty, v_b, k_q);
                continue;
            }
            let mut w = self.omega[i];
            for _ in 0..steps as usize {
                let tau = self.motor.torque(self.motor.current(duty * v_b, w));
                w = (w + h * (tau - k_q * w * w) / j).max(0.0);
            }
            self.omega[i] = w;
        }
    }
}

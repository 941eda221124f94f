//! From the controller's command to ESC pulses (thesis §11.2, as `aerovdc sim` does it):
//!
//! - a base-wrench controller (VDC Ch. 6–7, PID): the allocator of `runtime::actuation` gives
//!   the rotor thrusts, their speeds the targets of the speed loop of
//!   `runtime::actuation::speed_loop`, and the motor model (A.8)–(A.10) at the measured battery
//!   voltage the pulses (that voltage term is the battery compensation of §11.2.2);
//! - a rotor-torque controller (VDC Ch. 8): τ_p → pulse by the motor model (A.8)–(A.10).
//!
//! MSP carries no rotor speed, so both use the model-based estimate ([`SpeedObserver`]),
//! advanced every cycle with the pulses actually sent ([`Actuator::advance`]). The mission
//! starts airborne, so the estimate starts at the hover speeds. `aerovdc sim --esc observer`
//! runs this same chain.
//!
//! Every pulse is clamped to the ESC range (clamps counted as saturation, with the
//! allocator's own); a non-finite value anywhere is an error, so it is never sent.
//!
//! The constants it inverts, the motor's k_m, k_bemf and R_m, the ESC's threshold γ3 and full
//! duty pulse, and the pulse range (stop, idle, max), come from the hardware file
//! (`crate::hardware`, `fly --hardware FILE`), with the thesis' values as defaults. The pulses
//! are per rotor, in the URDF's rotor order; `crate::fc` puts each in its MSP_SET_MOTOR slot.

use crate::link::msp_messages::MAX_MOTORS;
use aerovdc_core::actuation::{
    speed_loop_torque, Allocator, AllocatorConfig, EscRange, PwmClamp, SpeedObserver, ThrustLimits,
    MAX_ROTORS,
};
use aerovdc_core::control::{Actuation, Command};
use aerovdc_core::motor::{Esc, MotorParams};
use aerovdc_model::Model;
use anyhow::{anyhow, Result};

/// Saturation counters.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, PartialEq, Eq)]
pub struct SaturationCounts {
    /// Cycles in which the allocator hit a thrust limit.
    pub allocation: u64,
    /// Cycles in which some pulse was clamped to the ESC range.
    pub pwm_clamped: u64,
}

/// The actuation stage.
pub struct Actuator {
    allocator: Allocator,
    esc: Esc,
    motor: MotorParams,
    range: EscRange,
    k_thrust: Vec<f64>,
    spin: Vec<f64>,
    hover_thrust: f64,
    observer: SpeedObserver,
    pub saturation: SaturationCounts,
}

impl Actuator {
    /// The stage for `model` with the motor constants `motor`, the ESC's pulse → duty map
    /// `esc` and the pulse range `range`.
    pub fn new(model: &Model, motor: MotorParams, esc: Esc, range: EscRange) -> Result<Self> {
        let limits = ThrustLimits::from_model(model)
            .ok_or_else(|| anyhow!("the robot's rotors have no max_speed: no thrust limits"))?;
        let allocator = Allocator::new(model, &AllocatorConfig::new(limits))
            .map_err(|e| anyhow!("allocator: {e}"))?;
        if model.n_rotors() > MAX_MOTORS {
            return Err(anyhow!(
                "{} rotors; MSP_SET_MOTOR carries {MAX_MOTORS}",
                model.n_rotors()
            ));
        }
        motor.validate().map_err(|e| anyhow!("motor: {e}"))?;
        esc.validate().map_err(|e| anyhow!("ESC: {e}"))?;
        let hover_thrust = model.hover_thrust_per_rotor();
        let observer = SpeedObserver::hovering(model, motor, esc)
            .ok_or_else(|| anyhow!("{} rotors exceed {MAX_ROTORS}", model.n_rotors()))?;
        Ok(Actuator {
            allocator,
            esc,
            motor,
            range,
            k_thrust: model.rotors.iter().map(|r| r.k_thrust).collect(),
            spin: model.rotors.iter().map(|r| r.direction.sign()).collect(),
            hover_thrust,
            observer,
            saturation: SaturationCounts::default(),
        })
    }

    fn m(&self) -> usize {
        self.k_thrust.len()
    }

    /// Rotor speeds (rad/s, joint sense): the model-based estimate.
    pub fn rotor_speeds(&self) -> [f64; MAX_ROTORS] {
        let mut w = [0.0; MAX_ROTORS];
        for (j, (w, &o)) in w.iter_mut().zip(self.observer.speeds()).enumerate() {
            *w = self.spin[j] * o;
        }
        w
    }

    /// Advance the rotor-speed estimate by `dt` with the pulses just sent on a `v_batt` bus.
    pub fn advance(&mut self, sent_us: &[u16; MAX_MOTORS], v_batt: f64, dt: f64) {
        let mut p = [0.0; MAX_ROTORS];
        for (p, &s) in p.iter_mut().zip(sent_us) {
            *p = f64::from(s);
        }
        let m = self.m();
        self.observer.advance(&p[..m], v_batt, dt);
    }

    /// Pulses (µs, whole) for `cmd` at battery voltage `v_batt`, with rotor speeds `speeds`.
    pub fn pwm(
        &mut self,
        cmd: &Command,
        speeds: &[f64; MAX_ROTORS],
        v_batt: f64,
    ) -> Result<[u16; MAX_MOTORS]> {
        let m = self.m();
        let mut raw = [0.0; MAX_ROTORS];
        match cmd.actuation {
            Actuation::BaseWrench => {
                let a = self
                    .allocator
                    .allocate(&cmd.base_wrench)
                    .map_err(|e| anyhow!("allocation: {e}"))?;
                if a.saturation.is_saturated() {
                    self.saturation.allocation += 1;
                }
                for (j, p) in raw.iter_mut().enumerate().take(m) {
                    let target = (a.thrusts()[j].max(0.0) / self.k_thrust[j]).sqrt();
                    let omega = self.observer.speeds()[j];
                    let (spin_inertia, k_q) = self.observer.rotor(j);
                    let tau = speed_loop_torque(k_q, spin_inertia, target, omega);
                    *p = self.esc.pwm_for_torque(&self.motor, tau, omega, v_batt)?;
                }
            }
            Actuation::RotorTorques => {
                for (j, p) in raw.iter_mut().enumerate().take(m) {
                    let s = self.spin[j];
                    *p = self.esc.pwm_for_torque(
                        &self.motor,
                        s * cmd.rotor_torques[j],
                        s * speeds[j],
                        v_batt,
                    )?;
                }
            }
        }
        self.finish(&raw[..m])
    }

    /// The same thrust `fraction` of hover on every rotor (the controlled descent).
    pub fn fixed_thrust(&mut self, fraction: f64, v_batt: f64) -> Result<[u16; MAX_MOTORS]> {
        let mut raw = [0.0; MAX_ROTORS];
        for (j, p) in raw.iter_mut().enumerate().take(self.m()) {
            *p = self.esc.pwm_for_thrust(
                &self.motor,
                self.k_thrust[j],
                self.observer.rotor(j).1,
                fraction * self.hover_thrust,
                v_batt,
            )?;
        }
        let m = self.m();
        self.finish(&raw[..m])
    }

    /// The pulse range.
    pub fn range(&self) -> EscRange {
        self.range
    }

    /// Motor stop on every output.
    pub fn stop(&mut self) -> [u16; MAX_MOTORS] {
        [self.range.stop().pulse_us_u16(); MAX_MOTORS]
    }

    fn finish(&mut self, raw: &[f64]) -> Result<[u16; MAX_MOTORS]> {
        if let Some(j) = raw.iter().position(|p| !p.is_finite()) {
            return Err(anyhow!("non-finite pulse for rotor {}", j + 1));
        }
        let stop = self.range.stop().pulse_us_u16();
        let mut out = [stop; MAX_MOTORS];
        let mut clamped = false;
        for (j, &p) in raw.iter().enumerate() {
            let c = self.range.clamp(p);
            clamped |= c.clamp != PwmClamp::None;
            out[j] = c.pulse_us_u16();
        }
        if clamped {
            self.saturation.pwm_clamped += 1;
        }
        Ok(out)
    }
}

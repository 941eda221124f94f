//! The actuation stage of a simulated flight: a controller's [`Command`] → the plant's
//! [`PlantInput`], as the flight runtime drives its ESCs. For `ClosedLoop::run`'s `actuate`.
//!
//! - a base-wrench command → thrusts by the allocator of [`aerovdc_core::actuation`] → rotor
//!   speeds → a speed-controlled ESC ([`EscMode::SpeedLoop`], [`EscMode::Observer`]: the drag
//!   torque of the target speed plus a 10 ms speed loop through the motor model (A.8)–(A.10)
//!   at the measured battery voltage) or the open-loop steady-state map (A.12)–(A.13)
//!   ([`EscMode::OpenLoop`]);
//! - a rotor-torque command → PWM from the motor model (A.8)–(A.10) at the rotor speed.
//!
//! The joint torques pass through.

use crate::plant::{PlantConfig, PlantInput};
use aerovdc_core::actuation::{
    speed_loop_torque, spin_inertias, Allocator, AllocatorConfig, SpeedObserver, ThrustLimits,
};
use aerovdc_core::control::{Actuation, Command, Measured, MAX_ROTORS};
use aerovdc_core::error::SimError;
use aerovdc_model::Model;

/// How the ESCs turn a base-wrench controller's thrusts into rotor speeds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EscMode {
    /// The speed loop of [`speed_loop_torque`] on the true rotor speeds (a speed-controlled
    /// ESC).
    #[default]
    SpeedLoop,
    /// As `aerovdc fly` drives an ESC over MSP, which returns no speed: the same loop on the
    /// model-based speed estimate advanced with the pulses sent, in whole microseconds.
    Observer,
    /// The open-loop steady-state map (A.12)–(A.13) at the measured battery voltage, in whole
    /// microseconds: the rotors follow with their ≈ 75 ms spin-up lag.
    OpenLoop,
}

/// The rotor drive of `model` on the motors and ESCs of `cfg`, called once per control period
/// `dt` (s) with the command, the measurement and the last battery voltage (V): see the module
/// doc. Fails when the rotors have no `max_speed` (no thrust limits) or the allocator cannot be
/// built; the closure fails on a non-finite allocation or PWM.
pub fn esc_drive(
    model: &Model,
    cfg: PlantConfig,
    mode: EscMode,
    dt: f64,
) -> Result<impl FnMut(&Command, &Measured, f64) -> Result<PlantInput, SimError>, SimError> {
    let limits = ThrustLimits::from_model(model).ok_or_else(|| {
        SimError::BadConfig("the robot's rotors have no max_speed: no thrust limits".into())
    })?;
    let allocator = Allocator::new(model, &AllocatorConfig::new(limits))
        .map_err(|e| SimError::BadConfig(format!("allocator: {e}")))?;
    let rotors = model.rotors.clone();
    let spin_inertia = spin_inertias(model);
    // The simulated missions start in hover, or, with a ground, at rest on it.
    let mut observer = (mode == EscMode::Observer)
        .then(|| match cfg.ground {
            None => SpeedObserver::hovering(model, cfg.motor, cfg.esc),
            Some(_) => SpeedObserver::new(model, cfg.motor, cfg.esc),
        })
        .flatten();
    let n = model.n_arm();
    Ok(
        move |cmd: &Command, meas: &Measured, v_batt: f64| -> Result<PlantInput, SimError> {
            let m = rotors.len();
            let mut pwm = [0.0; MAX_ROTORS];
            // Rotor j's spin-sense speed as the ESC drive sees it: the true one or the estimate.
            let omega_of = |j: usize| match &observer {
                Some(o) => o.speeds()[j],
                None => rotors[j].direction.sign() * meas.velocity[6 + n + j],
            };
            match cmd.actuation {
                Actuation::BaseWrench => {
                    let a = allocator
                        .allocate(&cmd.base_wrench)
                        .map_err(|_| SimError::NonFinite("allocation of the base wrench"))?;
                    for (j, r) in rotors.iter().enumerate() {
                        if mode == EscMode::OpenLoop {
                            pwm[j] = cfg.esc.pwm_for_thrust(
                                &cfg.motor,
                                r.k_thrust,
                                r.k_drag,
                                a.thrusts()[j],
                                v_batt,
                            )?;
                            continue;
                        }
                        // The speed loop, on the true speed or on the estimate.
                        let target = (a.thrusts()[j].max(0.0) / r.k_thrust).sqrt();
                        let omega = omega_of(j);
                        let tau = speed_loop_torque(r.k_drag, spin_inertia[j], target, omega);
                        pwm[j] = cfg.esc.pwm_for_torque(&cfg.motor, tau, omega, v_batt)?;
                    }
                }
                Actuation::RotorTorques => {
                    for (j, r) in rotors.iter().enumerate() {
                        // The ESC drives the motor in its spin sense: torque and speed in it.
                        let s = r.direction.sign();
                        pwm[j] = cfg.esc.pwm_for_torque(
                            &cfg.motor,
                            s * cmd.rotor_torques[j],
                            omega_of(j),
                            v_batt,
                        )?;
                    }
                }
            }
            if mode != EscMode::SpeedLoop {
                // MSP_SET_MOTOR carries whole microseconds.
                pwm[..m].iter_mut().for_each(|p| *p = p.round());
            }
            if let Some(o) = observer.as_mut() {
                o.advance(&pwm[..m], v_batt, dt);
            }
            Ok(PlantInput::pwm(&pwm[..m], &cmd.joint_torques[..n]))
        },
    )
}

//! Landing in a simulated flight: the land detector ([`aerovdc_core::land_detector`]) on what
//! the controller sees, the disarm it triggers, and the ground-truth events a run reports
//! (take-off, touchdown, detection, disarm).
//!
//! [`TouchdownMonitor::gate`] runs inside the actuation stage once per control cycle: it feeds
//! the detector the measured vertical and horizontal speed (ᴵv = R_I_B0·v_B0), the roll/pitch
//! rate |ω_xy| of B0 and the commanded collective thrust as a fraction of the hover thrust
//! ([`collective_thrust`]); once the detector reports [`LandState::Landed`] at or after the
//! landing's start the rotors are disarmed for good (pulses at the ESC's stop, 1000 µs; the arm
//! keeps its torques). [`TouchdownMonitor::observe`] sees the true state after each cycle:
//! the gear's contact, the pulses sent.

use crate::ground::Contact;
use aerovdc_core::control::{Actuation, Command, Measured, MAX_ROTORS};
use aerovdc_core::land_detector::{LandDetector, LandDetectorConfig, LandInputs, LandState};
use aerovdc_model::{rotation_zyx, Model, GRAVITY};
use nalgebra::Vector3;

/// The pulse of a stopped motor (µs).
pub const STOP_PULSE_US: f64 = 1000.0;

/// The collective thrust of a command (N): `F_z` of a base-wrench command; for a rotor-torque
/// command `Σ kT·(q̇_p^(r))²` of its required rotor speeds, or, without them, the steady-state
/// `Σ kT·τ_p/kQ` of (3.28).
pub fn collective_thrust(model: &Model, cmd: &Command) -> f64 {
    match cmd.actuation {
        Actuation::BaseWrench => cmd.base_wrench[2],
        Actuation::RotorTorques => {
            let rotors = model.rotors.iter().take(MAX_ROTORS);
            if cmd.rotor_speeds.iter().any(|w| *w != 0.0) {
                rotors
                    .zip(&cmd.rotor_speeds)
                    .map(|(r, w)| r.k_thrust * w * w)
                    .sum()
            } else {
                rotors
                    .zip(&cmd.rotor_torques)
                    .map(|(r, t)| {
                        if r.k_drag > 0.0 {
                            r.k_thrust * (r.direction.sign() * t).max(0.0) / r.k_drag
                        } else {
                            0.0
                        }
                    })
                    .sum()
            }
        }
    }
}

/// What a ground mission's run reports (times in s from the start).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TouchdownEvents {
    /// The gear lost contact (first time).
    pub takeoff: Option<f64>,
    /// The gear touched again after the take-off (first time).
    pub touchdown: Option<f64>,
    /// Vertical speed at the touchdown (m/s, negative down).
    pub touchdown_speed: Option<f64>,
    /// The detector's stages after the landing's start (first time each).
    pub ground_contact: Option<f64>,
    pub maybe_landed: Option<f64>,
    pub landed: Option<f64>,
    /// The motors were stopped.
    pub disarm: Option<f64>,
    /// The detector reported Landed while the gear was in the air after the take-off.
    pub landed_in_air: bool,
    /// Smallest rotor pulse sent while airborne and armed (µs).
    pub min_airborne_pulse_us: f64,
    /// Smallest commanded collective thrust / hover while airborne and armed.
    pub min_airborne_thrust_fraction: f64,
    /// Largest pulse after the disarm (µs; 0 before it).
    pub max_pulse_after_disarm_us: f64,
}

/// The land detector, the disarm and the events (module doc).
#[derive(Clone, Debug)]
pub struct TouchdownMonitor {
    detector: LandDetector,
    hover_thrust: f64,
    landing_start: f64,
    dt: f64,
    cycle: u64,
    state: LandState,
    thrust_fraction: f64,
    disarmed: bool,
    airborne: bool,
    events: TouchdownEvents,
    model: Model,
}

impl TouchdownMonitor {
    /// For `model` (hover thrust: its weight), a control period `dt` (s) and a landing that
    /// starts at `landing_start` (s); `None` for an invalid detector configuration.
    pub fn new(
        model: &Model,
        config: LandDetectorConfig,
        dt: f64,
        landing_start: f64,
    ) -> Option<Self> {
        let detector = LandDetector::new(config)?;
        let hover_thrust = model.total_mass() * GRAVITY;
        (dt.is_finite() && dt > 0.0 && hover_thrust > 0.0 && landing_start.is_finite()).then(|| {
            TouchdownMonitor {
                detector,
                hover_thrust,
                landing_start,
                dt,
                cycle: 0,
                state: LandState::Flying,
                thrust_fraction: 1.0,
                disarmed: false,
                airborne: false,
                events: TouchdownEvents {
                    min_airborne_pulse_us: f64::INFINITY,
                    min_airborne_thrust_fraction: f64::INFINITY,
                    ..TouchdownEvents::default()
                },
                model: model.clone(),
            }
        })
    }

    /// One control cycle's detector update (module doc); true while the motors may run.
    pub fn gate(&mut self, cmd: &Command, meas: &Measured) -> bool {
        let t = self.cycle as f64 * self.dt;
        self.cycle += 1;
        let rot = rotation_zyx(meas.euler[0], meas.euler[1], meas.euler[2]);
        let v = rot * Vector3::new(meas.velocity[0], meas.velocity[1], meas.velocity[2]);
        self.thrust_fraction = collective_thrust(&self.model, cmd) / self.hover_thrust;
        let input = LandInputs {
            vertical_speed: v.z,
            horizontal_speed: v.xy().norm(),
            angular_rate: meas.velocity[3].hypot(meas.velocity[4]),
            thrust_fraction: self.thrust_fraction,
        };
        self.state = self.detector.update(&input, self.dt);
        if t + 1e-9 >= self.landing_start {
            let e = &mut self.events;
            let first = |slot: &mut Option<f64>, reached: bool| {
                if reached && slot.is_none() {
                    *slot = Some(t);
                }
            };
            first(
                &mut e.ground_contact,
                self.state >= LandState::GroundContact,
            );
            first(&mut e.maybe_landed, self.state >= LandState::MaybeLanded);
            first(&mut e.landed, self.state == LandState::Landed);
            if self.state == LandState::Landed && !self.disarmed {
                self.disarmed = true;
                e.disarm = Some(t);
            }
        }
        if self.state == LandState::Landed && self.airborne && self.events.takeoff.is_some() {
            self.events.landed_in_air = true;
        }
        !self.disarmed
    }

    /// The true state after cycle `t` (s): the gear `contact`, the true vertical speed (m/s)
    /// and the first `pulses` sent (µs).
    pub fn observe(&mut self, t: f64, contact: &Contact, vertical_speed: f64, pulses: &[f64]) {
        let touching = contact.touching > 0;
        let e = &mut self.events;
        if !touching && e.takeoff.is_none() {
            e.takeoff = Some(t);
        }
        if touching && e.takeoff.is_some() && e.touchdown.is_none() {
            e.touchdown = Some(t);
            e.touchdown_speed = Some(vertical_speed);
        }
        self.airborne = !touching;
        let min = pulses.iter().copied().fold(f64::INFINITY, f64::min);
        let max = pulses.iter().copied().fold(0.0, f64::max);
        if self.airborne && !self.disarmed {
            e.min_airborne_pulse_us = e.min_airborne_pulse_us.min(min);
            e.min_airborne_thrust_fraction =
                e.min_airborne_thrust_fraction.min(self.thrust_fraction);
        }
        if self.disarmed {
            e.max_pulse_after_disarm_us = e.max_pulse_after_disarm_us.max(max);
        }
    }

    /// The detector's last state.
    pub fn state(&self) -> LandState {
        self.state
    }

    /// The last commanded collective thrust / hover.
    pub fn thrust_fraction(&self) -> f64 {
        self.thrust_fraction
    }

    pub fn disarmed(&self) -> bool {
        self.disarmed
    }

    pub fn events(&self) -> TouchdownEvents {
        self.events
    }
}

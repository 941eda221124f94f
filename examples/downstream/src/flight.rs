//! Flies [`GeometricComputedTorque`] in aerovdc's simulator on this crate's generated kernels:
//! the plant ([`Plant`] on `impl_robot!`'s [`QuadPick`]), the rotor drive of the flight runtime
//! ([`esc_drive`]: allocation → speed-controlled ESCs → motors on a battery) and the closed
//! loop at 340 Hz, on a mission file (`missions/reach.toml`).

use crate::controller::GeometricComputedTorque;
use crate::quad_pick::{self, N_ARM, N_DOF, N_JOINTS};
use aerovdc_core::control::{Desired, Measured};
use aerovdc_core::error::SimError;
use aerovdc_core::mission_file::MissionFile;
use aerovdc_core::missions::Mission;
use aerovdc_model::{rotation_zyx, Model};
use aerovdc_sim::{
    esc_drive, reference_ee_kinematics, ClosedLoop, EscMode, Feedback, LoopRecord, Plant,
    PlantConfig, Simulator,
};

/// This crate's robot behind aerovdc-sim's `Robot` trait.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuadPick;
aerovdc_sim::impl_robot!(quad_pick, QuadPick);

/// The largest tracking errors of a flight.
#[derive(Clone, Debug, Default)]
pub struct FlightErrors {
    /// |z − z_d| (m).
    pub altitude_m: f64,
    /// The angle of R_dᵀR (rad): the geodesic attitude error, yaw included.
    pub attitude_rad: f64,
    /// |q_i − q_i^(d)| (rad, m for the slide).
    pub joints: [f64; N_ARM],
    /// Simulated time (s).
    pub flown_s: f64,
}

fn attitude_error(truth: &Measured, desired: &Desired) -> f64 {
    let [r, p, y] = truth.euler;
    let [rd, pd, yd] = desired.base_euler.value;
    let e = rotation_zyx(rd, pd, yd).transpose() * rotation_zyx(r, p, y);
    ((e.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

/// The mission of `missions/reach.toml` (aerovdc's mission format), with the end-effector
/// kinematics of the interpreted reference.
pub fn mission(model: &Model) -> Result<Mission, SimError> {
    let file = MissionFile::parse(
        include_str!("../missions/reach.toml"),
        "missions/reach.toml",
    )?;
    Ok(Mission::from_file(&file, model, [0.0; 3])?
        .with_ee_kinematics(reference_ee_kinematics(model)))
}

/// Flies the mission from hover at the origin with perfect feedback.
pub fn fly(model: &Model) -> Result<FlightErrors, SimError> {
    let mission = mission(model)?;
    let mut controller = GeometricComputedTorque::new(model);
    let cfg = PlantConfig::default();
    let plant = Plant::<QuadPick, N_JOINTS, N_DOF>::new(QuadPick, model.clone(), cfg)?;
    let mut s0 = plant.hover_state([0.0; 3]);
    let d0 = mission.desired(0.0)?;
    s0.joints[..N_ARM].copy_from_slice(&d0.joints[..N_ARM]);
    let mut sim = Simulator::new(plant, s0)?;
    let closed = ClosedLoop::for_mission(&mission);
    let mut actuate = esc_drive(model, cfg, EscMode::SpeedLoop, 1.0 / closed.control_rate_hz)?;
    let mut errors = FlightErrors::default();
    let log = |r: &LoopRecord| {
        let (truth, d) = (&r.truth, &r.desired);
        errors.flown_s = r.t;
        errors.altitude_m = errors
            .altitude_m
            .max((truth.position[2] - d.base_position.value[2]).abs());
        errors.attitude_rad = errors.attitude_rad.max(attitude_error(truth, d));
        for (i, e) in errors.joints.iter_mut().enumerate() {
            *e = e.max((truth.joints[i] - d.joints[i]).abs());
        }
    };
    closed.run(
        &mut sim,
        &mut controller,
        &mission,
        &mut Feedback::Perfect,
        |c, m, v| actuate(c, m, v),
        log,
    )?;
    Ok(errors)
}

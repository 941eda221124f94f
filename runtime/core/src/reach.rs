//! Can Scenario IV fly a mission? A check before the run, against the arm's reach.
//!
//! In Scenario IV (§7.3 remark) the end-effector, the altitude and the attitude are controlled
//! and the base's X–Y motion is the dependent motion. With the altitude held, the thrust balances
//! gravity, so the system's centre of mass accelerates horizontally by `g·tan(tilt)` in the
//! direction of the tilt (3.36) — whatever the controller does, as long as it tracks the attitude
//! and the altitude. The base carries the arm with it, while the end-effector is held at its
//! reference. A mission that tilts the base for long enough therefore moves the base away from the
//! end-effector by more than the arm can reach, and the run ends at a stretched, singular arm
//! (thesis-11.1's roll/pitch stage, 8–10 s: the arm reaches full stretch at 9.0 s).
//!
//! The check integrates `g·tan(roll)`, `g·tan(pitch)` of the mission's attitude schedule (rotated
//! by its yaw) twice from rest, for the horizontal drift `d(t)` of the centre of mass, and refuses
//! the mission at the first t where `|d(t)| > 2·reach`: the end-effector then lies more than one
//! reach from any point the base's arm can reach from, whatever its start (the reach is the sum of
//! the link lengths from the first joint to B(n+1), so any start pose is within one reach). The
//! check only refuses what is certainly infeasible; missions whose roll and pitch come from the
//! lateral PD (§11.2) schedule no tilt and pass.

use crate::missions::Mission;
use aerovdc_model::{JointKind, Model, GRAVITY};
#[cfg(not(feature = "std"))]
use num_traits::Float;

/// The largest distance from the first joint's origin to B(n+1)'s (m), or `None` with a
/// prismatic joint (no fixed reach).
pub fn arm_reach(model: &Model) -> Option<f64> {
    if model
        .arm
        .iter()
        .any(|l| l.joint.kind != JointKind::Revolute)
    {
        return None;
    }
    let links: f64 = model
        .arm
        .iter()
        .skip(1)
        .map(|l| l.joint.origin.translation.norm())
        .sum();
    Some(links + model.end_effector.pose.translation.norm())
}

/// Why the mission is out of Scenario IV's reach: the first time the drift exceeds twice the
/// reach, and the drift then.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutOfReach {
    pub t: f64,
    pub drift_m: f64,
    pub reach_m: f64,
}

/// The check of the module doc, on the mission's schedules at `dt` (s).
pub fn scenario_iv_out_of_reach(model: &Model, mission: &Mission, dt: f64) -> Option<OutOfReach> {
    let reach = arm_reach(model)?;
    let euler = mission.euler_schedules();
    let (mut p, mut v) = ([0.0f64; 2], [0.0f64; 2]);
    let steps = (mission.duration() / dt).ceil() as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        let (roll, pitch, yaw) = (
            euler[0].eval(t).value,
            euler[1].eval(t).value,
            euler[2].eval(t).value,
        );
        // Thrust along the body z of R = Rz(ψ)·Ry(θ)·Rx(φ), scaled so that its vertical part is
        // g: a = g·(R·e3)_xy / (R·e3)_z.
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        let z = [cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr];
        if z[2] <= 1e-3 {
            return Some(OutOfReach {
                t,
                drift_m: f64::INFINITY,
                reach_m: reach,
            });
        }
        for i in 0..2 {
            v[i] += GRAVITY * z[i] / z[2] * dt;
            p[i] += v[i] * dt;
        }
        let drift = (p[0] * p[0] + p[1] * p[1]).sqrt();
        if drift > 2.0 * reach {
            return Some(OutOfReach {
                t,
                drift_m: drift,
                reach_m: reach,
            });
        }
    }
    None
}

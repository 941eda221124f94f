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

//!
//! # End-effector waypoints
//!
//! A mission file's `[end_effector]` waypoints (§11.2.3's second and third experiments,
//! [`crate::mission_file`]) give the end-effector's inertial position itself. The arm can only
//! hold it within its reach of the first joint, which the base carries:
//! [`end_effector_waypoints_problem`] samples the mission and refuses it before the run at the
//! first t where `|ᴵP_ee^(d) − ᴵP_J1^(d)| > reach` (ᴵP_J1^(d) the first joint's origin on the
//! desired base pose, whose X–Y is the start position when the lateral PD of §11.2 holds it),
//! or when the waypoints do not start at the forward kinematics of the start pose (the arm
//! starts in that pose; a mismatch is a step of the reference).

use crate::error::SimError;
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

/// What is wrong with a mission's `[end_effector]` waypoints (module doc).
#[derive(Clone, Debug, PartialEq)]
pub enum EeWaypointProblem {
    /// The waypoints at t = 0 are `distance_m` away from the forward kinematics of the start
    /// pose, `fk` (inertial, m).
    Start {
        waypoint: [f64; 3],
        fk: [f64; 3],
        distance_m: f64,
    },
    /// At `t` the end-effector reference is `distance_m` from the first joint, beyond the reach.
    OutOfReach {
        t: f64,
        distance_m: f64,
        reach_m: f64,
    },
}

impl core::fmt::Display for EeWaypointProblem {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            EeWaypointProblem::Start {
                waypoint,
                fk,
                distance_m,
            } => write!(
                f,
                "the [end_effector] waypoints start at ({:.3}, {:.3}, {:.3}) m, {:.3} m from \
                 where the start pose (the base and arm.joints at t = 0) puts the end-effector, \
                 ({:.3}, {:.3}, {:.3}) m; they must start within {START_TOLERANCE_M} m of it",
                waypoint[0], waypoint[1], waypoint[2], distance_m, fk[0], fk[1], fk[2]
            ),
            EeWaypointProblem::OutOfReach {
                t,
                distance_m,
                reach_m,
            } => write!(
                f,
                "the [end_effector] reference at t = {t:.2} s is {distance_m:.3} m from the arm's \
                 first joint on the desired base pose, beyond the arm's reach of {reach_m:.3} m"
            ),
        }
    }
}

/// How far the `[end_effector]` waypoints may start from the start pose's forward kinematics.
pub const START_TOLERANCE_M: f64 = 0.01;

/// The first problem of the mission's `[end_effector]` waypoints (module doc), sampled every
/// `dt` (s); `Ok(None)` for a mission without them or whose waypoints are fine, and for an arm
/// with a prismatic joint (no fixed reach: only the start is checked). The mission needs its
/// end-effector kinematics ([`Mission::with_ee_kinematics`]).
pub fn end_effector_waypoints_problem(
    model: &Model,
    mission: &Mission,
    dt: f64,
) -> Result<Option<EeWaypointProblem>, SimError> {
    if mission.ee_waypoints().is_none() {
        return Ok(None);
    }
    let d0 = mission.desired(0.0)?;
    let fk = mission.ee_forward_kinematics(0.0)?.value;
    let waypoint = d0.ee_position.value;
    let distance_m = dist(&waypoint, &fk);
    if distance_m > START_TOLERANCE_M {
        return Ok(Some(EeWaypointProblem::Start {
            waypoint,
            fk,
            distance_m,
        }));
    }
    let (Some(reach), Some(first)) = (arm_reach(model), model.arm.first()) else {
        return Ok(None);
    };
    let j1 = first.joint.origin.translation;
    let steps = (mission.duration() / dt).ceil() as usize;
    for k in 0..=steps {
        let t = (k as f64 * dt).min(mission.duration());
        let d = mission.desired(t)?;
        let r = rotation(&d.base_euler.value);
        let p = &d.base_position.value;
        let joint: [f64; 3] =
            core::array::from_fn(|i| p[i] + r[i][0] * j1[0] + r[i][1] * j1[1] + r[i][2] * j1[2]);
        let distance_m = dist(&d.ee_position.value, &joint);
        if distance_m > reach {
            return Ok(Some(EeWaypointProblem::OutOfReach {
                t,
                distance_m,
                reach_m: reach,
            }));
        }
    }
    Ok(None)
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// R_I_B0 = Rz(ψ)·Ry(θ)·Rx(φ) of the Z-Y-X Euler angles (roll, pitch, yaw) (Appendix A.1), rows.
fn rotation(e: &[f64; 3]) -> [[f64; 3]; 3] {
    let (sr, cr) = e[0].sin_cos();
    let (sp, cp) = e[1].sin_cos();
    let (sy, cy) = e[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

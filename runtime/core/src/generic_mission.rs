//! The `generic` mission: a mission derived from the model, for any arm (1..=`MAX_ARM` joints,
//! revolute or prismatic), 13 s.
//!
//! - 0–3 s: take-off: climb 1 m while yawing 0 → π/4, the arm at home.
//! - 3–6 s: the base hovers, the arm moves to its target pose.
//! - 6.5 s: a payload of [`PAYLOAD_FRACTION`] of the arm's mass is grasped at the end-effector
//!   (as the 0.5 kg ball of §11.1.1; none when the arm is massless).
//! - 6.5–8 s: hold. 8–11 s: the arm returns home with the payload. 11–13 s: settle.
//! - Roll and pitch references come from the outer-loop lateral PD on the start x, y, as in the
//!   missions of §11.2 ([`super::lateral`]).
//!
//! **Joint poses** (chosen, not in the thesis). With limits (lo, hi) and span hi − lo, home is 0
//! moved inside [lo + 10 %·span, hi − 10 %·span] when 0 is not; a joint without limits (URDF
//! `continuous`) is taken as ±π. The target moves from home towards the side with more room by
//! [`TARGET_FRACTION`] of that room, at most [`MAX_REVOLUTE_MOVE`] for a revolute joint; on a
//! tie successive joints alternate direction (+ for joint 1), so a chain folds rather than
//! curls. A prismatic joint without limits moves by 5 cm.

use crate::error::SimError;
use crate::prelude::*;
use crate::trajectory::Schedule;
use crate::vdc::defaults::{arm_mass, PAYLOAD_FRACTION};
use aerovdc_model::{JointKind, Model};
use core::f64::consts::PI;

/// Fraction of the room towards the farther limit that the target takes.
pub const TARGET_FRACTION: f64 = 0.4;
/// Largest revolute move from home to target (rad).
pub const MAX_REVOLUTE_MOVE: f64 = 0.8;
/// Stage boundaries (s), for the summary's phases.
pub const PHASES: [f64; 6] = [0.0, 3.0, 6.0, 8.0, 11.0, 13.0];
/// When the payload is grasped (s).
pub const GRASP_TIME: f64 = 6.5;

/// The schedules of the mission (module doc).
pub struct GenericPlan {
    pub position: [Schedule; 3],
    pub euler: [Schedule; 3],
    pub joints: Vec<Schedule>,
    pub duration: f64,
    /// (time, mass) of the grasp.
    pub grasp: Option<(f64, f64)>,
}

/// Home and target of every arm joint (module doc).
pub fn joint_poses(model: &Model) -> Vec<(f64, f64)> {
    model
        .arm
        .iter()
        .enumerate()
        .map(|(j, link)| {
            let prismatic = link.joint.kind == JointKind::Prismatic;
            let (lo, hi) = match link.joint.limits {
                Some((lo, hi)) if hi > lo => (lo, hi),
                _ if prismatic => (-0.05 / TARGET_FRACTION, 0.05 / TARGET_FRACTION),
                _ => (-PI, PI),
            };
            let margin = 0.1 * (hi - lo);
            let home = 0.0f64.clamp(lo + margin, hi - margin);
            let (up, down) = (hi - home, home - lo);
            let sign = if up > down {
                1.0
            } else if down > up {
                -1.0
            } else if j % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            let mut step = TARGET_FRACTION * up.max(down);
            if !prismatic {
                step = step.min(MAX_REVOLUTE_MOVE);
            }
            (home, home + sign * step)
        })
        .collect()
}

/// The plan of `model` starting in hover at `start` (ᴵP_B0 at t = 0).
pub fn plan(model: &Model, start: [f64; 3]) -> Result<GenericPlan, SimError> {
    let [x0, y0, z0] = start;
    let [_, t_up, t_arm, t_hold, t_back, end] = PHASES;
    let joints = joint_poses(model)
        .into_iter()
        .map(|(home, target)| {
            Schedule::new(&[
                (0.0, home),
                (t_up, home),
                (t_arm, target),
                (t_hold, target),
                (t_back, home),
            ])
        })
        .collect::<Result<Vec<_>, _>>()?;
    let payload = PAYLOAD_FRACTION * arm_mass(model);
    Ok(GenericPlan {
        position: [
            Schedule::constant(x0)?,
            Schedule::constant(y0)?,
            Schedule::new(&[(0.0, z0), (t_up, z0 + 1.0)])?,
        ],
        euler: [
            Schedule::constant(0.0)?,
            Schedule::constant(0.0)?,
            Schedule::new(&[(0.0, 0.0), (t_up, PI / 4.0)])?,
        ],
        joints,
        duration: end,
        grasp: (payload > 0.0).then_some((GRASP_TIME, payload)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerovdc_model::load_model;
    use std::path::Path;

    #[test]
    fn targets_stay_inside_the_limits_and_move() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "urdf") {
                continue;
            }
            let model = load_model(&path).unwrap();
            for ((home, target), link) in joint_poses(&model).iter().zip(&model.arm) {
                // At least 0.1 rad, or 2 cm of a prismatic joint.
                let least = match link.joint.kind {
                    JointKind::Revolute => 0.1,
                    JointKind::Prismatic => 0.02,
                };
                assert!((target - home).abs() > least, "{}", link.joint.name);
                if let Some((lo, hi)) = link.joint.limits {
                    for q in [home, target] {
                        assert!(lo <= *q && *q <= hi, "{} {q}", link.joint.name);
                    }
                }
            }
            let p = plan(&model, [0.0; 3]).unwrap();
            assert_eq!(p.joints.len(), model.n_arm());
            let (t, m) = p.grasp.unwrap();
            assert!(t > PHASES[2] && t < PHASES[3]);
            assert!((m - 0.2 * arm_mass(&model)).abs() < 1e-12);
        }
    }

    /// A prismatic joint whose limits exclude 0, and a continuous joint (taken as ±π).
    #[test]
    fn prismatic_and_unlimited_joints() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/quad_arm6.urdf");
        let text = std::fs::read_to_string(&path).unwrap().replace(
            "<joint name=\"arm_joint_3\" type=\"revolute\">\n    <parent link=\"arm_2\"/>\n    \
             <child link=\"arm_3\"/>\n    <origin xyz=\"0.16 0 0\" rpy=\"0 0 0\"/>\n    \
             <axis xyz=\"0 -1 0\"/>\n    <limit lower=\"-1.6\" upper=\"1.6\"",
            "<joint name=\"arm_joint_3\" type=\"prismatic\">\n    <parent link=\"arm_2\"/>\n    \
             <child link=\"arm_3\"/>\n    <origin xyz=\"0.16 0 0\" rpy=\"0 0 0\"/>\n    \
             <axis xyz=\"1 0 0\"/>\n    <limit lower=\"0.02\" upper=\"0.12\"",
        );
        let model = aerovdc_model::parse_model(&text, &path).unwrap();
        assert_eq!(model.arm[2].joint.kind, JointKind::Prismatic);
        let poses = joint_poses(&model);
        // Home 0 moved inside [0.02 + 0.01, 0.12 − 0.01]; target 40 % of the room above it.
        let (home, target) = poses[2];
        assert!(
            (home - 0.03).abs() < 1e-12 && (target - 0.066).abs() < 1e-12,
            "{home} {target}"
        );
        // arm_joint_6 is continuous: home 0, a tie, so the direction alternates (index 5: −),
        // capped at MAX_REVOLUTE_MOVE.
        assert_eq!(poses[5], (0.0, -MAX_REVOLUTE_MOVE));
        assert!(plan(&model, [0.0; 3]).is_ok());
        let c =
            crate::vdc::defaults::default_config(&model, crate::vdc::config::Scenario::IV, true);
        c.validate(&model, "x").unwrap();
    }
}

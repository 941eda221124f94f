//! Missions as data: the TOML format of `aerovdc sim --mission FILE`, in which the thesis
//! missions are written (`runtime/core/missions/*.toml`, compiled in).
//!
//! ```toml
//! name = "thesis-11.1"
//! description = "§11.1.1: yaw π/2 while climbing 1.5 m, grasp a 0.5 kg ball at 6 s"
//! duration = 10.0           # s
//! arm_joints = 2            # optional: the arm it is written for (checked)
//!
//! [base]                    # waypoints [t, value], quintic rest-to-rest between them
//! z = [[0.0, 0.0], [4.0, 1.5]]          # x, y, z relative to the start position (m)
//! yaw = [[0.0, 0.0], [4.0, 1.5707963267948966]]   # roll, pitch, yaw (rad); absent = 0
//!
//! [arm]
//! joints = [[0.0, [0.2, -0.4]], [4.0, [0.2, -0.4]], [6.0, [1.38, -0.95]]]  # [t, [q1..qn]]
//! lock = ["joint_1"]        # joints held at their reference by (6.8) (§11.2.3)
//!
//! [grasp]                   # the payload, a solid ball centred at B(n+1), attached at rest
//! time = 6.0
//! mass = 0.5
//! radius = 0.05             # optional (default 0: a point mass) (m)
//!
//! [release]                 # optional: let go of it
//! time = 9.0
//!
//! [lateral]                 # optional: the outer lateral PD of §11.2 on the start x, y
//! kp = 2.0                  # (s⁻²), defaults as [`LateralPdGains::default`]
//!
//! [takeoff]                 # optional: start on the ground, motors off, and take off
//! height = 1.0              # climb (m) above the resting height
//! duration = 3.0            # of the climb (s), quintic rest-to-rest
//! spinup = 1.0              # optional (default 1 s): on the ground first, rotors spinning up
//!
//! [end_effector]            # optional: the end-effector's own position reference (below)
//! x = [[0.0, 0.0], [4.0, 0.15]]         # [t, value], inertial, relative to the start position
//! z = [[0.0, -0.584], [4.0, -0.584]]    # (m); an absent axis keeps the forward kinematics
//!
//! [landing]                 # optional, needs [takeoff]: land after the waypoints
//! rate_m_s = 0.3            # descent speed (m/s)
//! depth = 0.2               # optional (default 0.2 m): the reference ends this far below the
//!                           # resting height, so the controller keeps pushing down after touchdown
//! settle = 4.0              # optional (default 4 s): on the ground after the descent's end
//! ```
//!
//! With `[takeoff]` the mission starts on the ground at the resting height (the simulator puts
//! the plant's ground under it, [`crate::takeoff_landing`]): the file's waypoints, grasp and
//! release times then count from the end of the climb (`spinup + duration`), and `base.z` is
//! relative to the take-off height (a `base.z` waypoint at t = 0 must be 0). With `[landing]`
//! the altitude descends at `rate_m_s` from where the waypoints end, after `duration`; the
//! mission lasts `spinup + takeoff duration + duration + descent + settle`.
//!
//! # `[end_effector]`: task-space waypoints (§11.2.3)
//!
//! Without it, the end-effector reference is the forward kinematics of the base and joint
//! references ([`crate::missions`]). With it, each axis it gives (`x`, `y`, `z`: inertial
//! coordinates of the end-effector's origin B(n+1), offset by the mission's start position as
//! `base.x`, `base.y`, `base.z` are) is the reference of that position row instead — value,
//! rate and acceleration of the same quintic rest-to-rest schedule as `[base]`
//! ([`crate::trajectory::Schedule`]); the axes it does not give, and the orientation rows,
//! stay the forward kinematics of the joint waypoints. This is how §11.2.3's Scenario IV
//! experiments are written: with joint 1 locked the arm is planar and the controller tracks
//! the end-effector's X and Z in the inertial frame (Table 11.4: Λ_P_B3 = diag(10, 10)), the
//! base's X–Y being dependent motion; the joint waypoints then give the locked joint's
//! reference (6.8) and the start pose only.
//!
//! Checked here: finite values, strictly increasing times within `[0, duration]`, at least one
//! waypoint, no `[takeoff]` (a ground mission's end-effector is not task-space controlled).
//! Checked before a run, where the model and the controller are known: the controller has
//! end-effector rows (VDC Scenarios II and IV, `Controller::controls_end_effector`: `aerovdc
//! sim` and `aerovdc fly` refuse Scenario I, III and the PID with such a mission rather than
//! silently ignoring the waypoints), the waypoints start
//! within 1 cm of the forward kinematics of the start pose (the arm starts there), and they
//! stay within the arm's reach of the desired base pose ([`crate::reach`]).
//!
//! ```toml
//! [end_effector]            # x, y, z (m), inertial, relative to the start position
//! x = [[0.0, 0.0], [4.0, 0.15], [20.0, 0.15], [24.0, 0.0]]
//! z = [[0.0, -0.584], [4.0, -0.584], [10.0, -0.184], [15.0, -0.184], [20.0, -0.584]]
//! # y absent: the forward kinematics of arm.joints (Table 11.4 does not control it)
//! ```
//!
//! The built-ins `thesis-11.2-IV-line` and `thesis-11.2-IV-yaw` (Figs. 11.32, 11.33) are written
//! so. Flown by VDC IV on `thesis_octo_arm3` (README, "§11.2.3's second and third Scenario IV
//! experiments"): end-effector X and Z within 0.09 mm on the perfect plant and 0.46 cm with the
//! sensor noise of Ch. 10 (`thesis_octo_arm3_estimated.toml`), base X within 0.36 and 4.5 cm;
//! the thesis' first experiment: < 1 cm, base X < 7 cm (Figs. 11.27–11.28).
//!
//! A waypoint list that is absent or empty holds 0 (the start position for x, y, z); the joint
//! waypoints give every arm joint at each time (absent: hold 0). Every error names the field.

use crate::error::SimError;
use crate::lateral::LateralPdGains;
use crate::prelude::*;
use crate::trajectory::Schedule;
use serde::Deserialize;

/// A mission file, as parsed (no model checks).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Length of the mission (s).
    pub duration: f64,
    /// The number of arm joints the mission is written for, if it is for one arm only.
    pub arm_joints: Option<usize>,
    #[serde(default)]
    pub base: BaseWaypoints,
    #[serde(default)]
    pub arm: ArmWaypoints,
    pub grasp: Option<Grasp>,
    pub release: Option<Release>,
    pub lateral: Option<LateralFile>,
    pub takeoff: Option<Takeoff>,
    pub landing: Option<Landing>,
    /// The end-effector's task-space waypoints (module doc), if the mission gives them.
    pub end_effector: Option<EndEffectorWaypoints>,
}

/// The end-effector's inertial position waypoints `[t, value]` (module doc); absent axes keep
/// the forward kinematics of the joint waypoints.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndEffectorWaypoints {
    #[serde(default)]
    pub x: Vec<(f64, f64)>,
    #[serde(default)]
    pub y: Vec<(f64, f64)>,
    #[serde(default)]
    pub z: Vec<(f64, f64)>,
}

impl EndEffectorWaypoints {
    /// The axes with their field names: `[("end_effector.x", x), ..]`.
    pub fn axes(&self) -> [(&'static str, &[(f64, f64)]); 3] {
        [
            ("end_effector.x", &self.x),
            ("end_effector.y", &self.y),
            ("end_effector.z", &self.z),
        ]
    }

    /// Finite, strictly increasing times within `[0, duration]`, at least one waypoint.
    pub fn check(&self, duration: f64) -> Result<(), SimError> {
        if self.axes().iter().all(|(_, k)| k.is_empty()) {
            return Err(bad(
                "end_effector",
                "gives no waypoints: give x, y or z (or leave the table out)",
            ));
        }
        for (field, knots) in self.axes() {
            if let Some((t, x)) = knots
                .iter()
                .find(|(t, x)| !(t.is_finite() && x.is_finite()))
            {
                return Err(bad(field, format!("waypoint [{t}, {x}] is not finite")));
            }
            if let Some(w) = knots.windows(2).find(|w| w[1].0 <= w[0].0) {
                return Err(bad(
                    field,
                    format!(
                        "times must increase strictly, got {} s then {} s",
                        w[0].0, w[1].0
                    ),
                ));
            }
            if let Some((t, _)) = knots.iter().find(|(t, _)| *t < 0.0 || *t > duration) {
                return Err(bad(
                    field,
                    format!("waypoint at t = {t} s is outside the mission's 0–{duration} s"),
                ));
            }
        }
        Ok(())
    }
}

/// Start on the ground and climb (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Takeoff {
    /// Climb (m).
    pub height: f64,
    /// Of the climb (s).
    pub duration: f64,
    /// On the ground before the climb (s).
    #[serde(default = "default_spinup")]
    pub spinup: f64,
}

/// Land after the waypoints (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Landing {
    /// Descent speed (m/s).
    pub rate_m_s: f64,
    /// How far below the resting height the reference ends (m).
    #[serde(default = "default_depth")]
    pub depth: f64,
    /// Time on the ground after the descent's end (s).
    #[serde(default = "default_settle")]
    pub settle: f64,
}

fn default_spinup() -> f64 {
    1.0
}

fn default_depth() -> f64 {
    0.2
}

fn default_settle() -> f64 {
    4.0
}

/// The base's waypoints `[t, value]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseWaypoints {
    #[serde(default)]
    pub x: Vec<(f64, f64)>,
    #[serde(default)]
    pub y: Vec<(f64, f64)>,
    #[serde(default)]
    pub z: Vec<(f64, f64)>,
    #[serde(default)]
    pub roll: Vec<(f64, f64)>,
    #[serde(default)]
    pub pitch: Vec<(f64, f64)>,
    #[serde(default)]
    pub yaw: Vec<(f64, f64)>,
}

/// The arm's waypoints `[t, [q1..qn]]` and its locked joints.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmWaypoints {
    #[serde(default)]
    pub joints: Vec<(f64, Vec<f64>)>,
    /// Joint names held at their reference (Scenario IV of §11.2.3).
    #[serde(default)]
    pub lock: Vec<String>,
}

/// The payload grasped: a solid ball centred at the origin of B(n+1), at rest (§11.1.1's ball).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grasp {
    pub time: f64,
    /// (kg).
    pub mass: f64,
    /// (m); 0 (the default): a point mass.
    #[serde(default)]
    pub radius: f64,
}

/// When the payload is let go.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Release {
    pub time: f64,
}

/// The lateral PD's gains; absent fields take [`LateralPdGains::default`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LateralFile {
    pub kp: Option<f64>,
    pub kd: Option<f64>,
    pub max_tilt: Option<f64>,
}

impl LateralFile {
    pub fn gains(&self) -> LateralPdGains {
        let d = LateralPdGains::default();
        LateralPdGains {
            kp: self.kp.unwrap_or(d.kp),
            kd: self.kd.unwrap_or(d.kd),
            max_tilt: self.max_tilt.unwrap_or(d.max_tilt),
        }
    }
}

fn bad(field: &str, why: impl core::fmt::Display) -> SimError {
    SimError::BadConfig(format!("mission field `{field}`: {why}"))
}

/// `offset` + the waypoints (holding `offset` when there are none).
pub(crate) fn schedule(
    field: &str,
    knots: &[(f64, f64)],
    offset: f64,
) -> Result<Schedule, SimError> {
    if knots.is_empty() {
        return Schedule::constant(offset);
    }
    let shifted: Vec<(f64, f64)> = knots.iter().map(|&(t, x)| (t, offset + x)).collect();
    Schedule::new(&shifted).map_err(|e| bad(field, e))
}

impl MissionFile {
    /// Parse TOML text; `source` names the text in errors.
    #[cfg(feature = "std")]
    pub fn parse(text: &str, source: &str) -> Result<Self, SimError> {
        let de = toml::Deserializer::new(text);
        let file: MissionFile = serde_path_to_error::deserialize(de).map_err(|e| {
            SimError::BadConfig(format!("{source}: {}: {}", e.path(), e.inner().message()))
        })?;
        file.check()
            .map_err(|e| SimError::BadConfig(format!("{source}: {e}")))?;
        Ok(file)
    }

    /// Checks what does not need the model: finite times and values, a positive duration, a
    /// positive payload mass, a release after the grasp.
    pub fn check(&self) -> Result<(), SimError> {
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(bad(
                "duration",
                format!("must be > 0, got {}", self.duration),
            ));
        }
        if let Some(g) = self.grasp {
            if !(g.time.is_finite() && g.mass.is_finite() && g.mass > 0.0) {
                return Err(bad("grasp", "time must be finite and mass > 0"));
            }
            if !(g.radius.is_finite() && g.radius >= 0.0) {
                return Err(bad("grasp", "radius must be finite and ≥ 0"));
            }
        }
        if let Some(r) = self.release {
            let after = self.grasp.is_some_and(|g| r.time > g.time);
            if !(r.time.is_finite() && after) {
                return Err(bad("release", "needs a grasp before it"));
            }
        }
        if let Some(t) = self.takeoff {
            let ok = t.height.is_finite()
                && t.height > 0.0
                && t.duration.is_finite()
                && t.duration > 0.0
                && t.spinup.is_finite()
                && t.spinup >= 0.0;
            if !ok {
                return Err(bad(
                    "takeoff",
                    "height and duration must be finite and > 0, spinup ≥ 0",
                ));
            }
            if self.base.z.iter().any(|&(t, z)| t <= 0.0 && z != 0.0) {
                return Err(bad(
                    "base.z",
                    "with [takeoff], z is relative to the take-off height: 0 at t = 0",
                ));
            }
        }
        if let Some(l) = self.landing {
            if self.takeoff.is_none() {
                return Err(bad("landing", "needs a [takeoff] (the ground it lands on)"));
            }
            let ok = l.rate_m_s.is_finite()
                && l.rate_m_s > 0.0
                && l.depth.is_finite()
                && l.depth >= 0.0
                && l.settle.is_finite()
                && l.settle >= 0.0;
            if !ok {
                return Err(bad(
                    "landing",
                    "rate_m_s must be finite and > 0, depth and settle ≥ 0",
                ));
            }
        }
        if let Some(ee) = &self.end_effector {
            ee.check(self.duration)?;
            if self.takeoff.is_some() {
                return Err(bad(
                    "end_effector",
                    "not supported with [takeoff]: a mission from the ground gives joint \
                     waypoints only",
                ));
            }
        }
        if let Some(l) = self.lateral {
            let g = l.gains();
            if ![g.kp, g.kd, g.max_tilt]
                .iter()
                .all(|x| x.is_finite() && *x >= 0.0)
            {
                return Err(bad("lateral", "gains must be finite and ≥ 0"));
            }
        }
        Ok(())
    }

    /// The joint schedules of an `n`-joint arm.
    pub fn joint_schedules(&self, n: usize) -> Result<Vec<Schedule>, SimError> {
        let w = &self.arm.joints;
        if let Some((t, q)) = w.iter().find(|(_, q)| q.len() != n) {
            return Err(bad(
                "arm.joints",
                format!(
                    "the waypoint at t = {t} s gives {} joints, the arm has {n}",
                    q.len()
                ),
            ));
        }
        (0..n)
            .map(|i| {
                let knots: Vec<(f64, f64)> = w.iter().map(|(t, q)| (*t, q[i])).collect();
                schedule("arm.joints", &knots, 0.0)
            })
            .collect()
    }
}

//! The built-in missions as [`Desired`] trajectories at time t, for a given model.
//!
//! All references are quintic schedules ([`crate::trajectory`]); the end-effector references are
//! the forward kinematics of the base and joint references, by the caller's
//! [`EeKinematics`] ([`Mission::with_ee_kinematics`]), so every field of [`Desired`] is
//! consistent. The base x and y references are the start position throughout (hover in place
//! for the scenarios that control the base position). There is no ground: "take-off" and
//! "landing" start and end in hover at the start altitude.
//!
//! # `thesis-11.1` (§11.1.1, the octocopter with the 2-link arm, 10 s)
//!
//! - 0–4 s: yaw 0 → π/2 while climbing 1.5 m; the arm hangs down, nearly "fully stretched
//!   pointing vertically downwards": q = (0.2, −0.4) in `robots/thesis_sim_octo_arm2.urdf`, the
//!   tip on the vertical through joint 1, 8 mm short of stretched (joint_1's origin rpy
//!   (π/2, π/2, 0) puts link 1's x axis along −z_B0, and joint_2 continues it; both axes are
//!   −y_B0, so positive q swings the tip towards +x_B0). Not the stretched q = (0, 0) itself:
//!   that is a singular pose of the end-effector rows of Scenarios II and IV (the tip cannot move
//!   vertically).
//! - 4–6 s: the base hovers, the arm moves to q = (1.378, −0.946) (chosen): the tip is 0.28 m
//!   ahead of the base centre of mass along x_B0 (after the yaw that is +Y of I) and 0.32 m below
//!   it — reachable, in front of and below the base.
//! - 6 s: the 0.5 kg ball is grasped ([`Mission::grasp_time`], [`Mission::object_mass`]).
//! - 6–8 s: hold. 8–10 s: roll and pitch 0 → π/8 each while the arm returns to (0.2, −0.4).
//!
//! The arm bends elbow-forward (q2 < 0) all along, by choice: for Scenario II, which holds the
//! base position and the tip's x, z, the roll/pitch internal dynamics are stable there and
//! unstable for elbow-back poses such as q = (0.3, 0.5) (docs/controllers.md,
//! `tests/vdc_closed_loop.rs`). The thesis gives no joint angles for this mission.
//!
//! # `thesis-11.2-I` (§11.2.2, the octocopter with the 3-DOF arm, 20 s)
//!
//! - 0–5 s: yaw 0 → π/4 while climbing 1 m, the arm at home q = (0, 0, 0) (hanging down).
//! - 5–10 s: hover; the arm moves to q = (π/6, −0.8, 0.4) (chosen: "changing all its DOFs"; the
//!   turret turns 30° and the tip reaches 0.33 m out and 0.49 m below joint 2).
//! - 10–15 s: hover; the arm retracts home. 15–20 s: yaw back to 0 while descending 1 m.
//! - Roll and pitch references come from the outer-loop lateral PD ([`crate::lateral`]) on the
//!   start x, y ([`Mission::desired_with_feedback`]); the schedules hold them at 0.
//!
//! # `thesis-11.2-IV` (§11.2.3, the 3-DOF arm with joint 1 locked, 20 s)
//!
//! - Base as in `thesis-11.2-I` (yaw π/4 and +1 m in 0–5 s, hover 5–15 s, back in 15–20 s),
//!   roll/pitch from the lateral PD.
//! - Joint 1 is locked by its reference: q1^(d) ≡ 0 with zero rate and acceleration
//!   ([`Mission::locked_joint`]).
//! - The arm folds symmetrically, q2 = a(t), q3 = −2·a(t), a: 0.3 → 0.6 rad in 0–5 s, held,
//!   back to 0.3 in 15–20 s (it starts folded: the stretched arm is a singular pose of the
//!   end-effector Z row Scenario IV controls). With the equal 0.30 m links of `thesis_octo_arm3` the tip stays on
//!   the vertical through joint 2, i.e. on the base z axis: the end-effector X reference is the
//!   start x (0 by default) throughout ("regulates its X coordinate at zero"), and its Z
//!   follows the climb plus 0.6·(cos 0.3 − cos a) = 0.078 m of folding.

use crate::control::{Desired, Measured, Ref3, MAX_ARM};
use crate::error::SimError;
use crate::lateral::{apply_lateral_pd, LateralPdGains};
use crate::prelude::*;
use crate::trajectory::{Point, Schedule};
use aerovdc_model::Model;
use core::f64::consts::PI;

/// The built-in missions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MissionKind {
    /// `thesis-11.1`.
    Thesis11_1,
    /// `thesis-11.2-I`.
    Thesis11_2I,
    /// `thesis-11.2-IV`.
    Thesis11_2IV,
    /// A mission of explicit schedules ([`Mission::from_schedules`]); not in [`Self::ALL`].
    Custom,
}

impl MissionKind {
    pub const ALL: [MissionKind; 3] = [
        MissionKind::Thesis11_1,
        MissionKind::Thesis11_2I,
        MissionKind::Thesis11_2IV,
    ];

    pub fn name(self) -> &'static str {
        match self {
            MissionKind::Thesis11_1 => "thesis-11.1",
            MissionKind::Thesis11_2I => "thesis-11.2-I",
            MissionKind::Thesis11_2IV => "thesis-11.2-IV",
            MissionKind::Custom => "custom",
        }
    }

    /// The kind of a name (`thesis-11.1`, `thesis-11.2-I`, `thesis-11.2-IV`).
    pub fn from_name(name: &str) -> Option<Self> {
        MissionKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Arm joints the mission is written for (`Custom`: 0, its schedules say).
    pub fn arm_joints(self) -> usize {
        match self {
            MissionKind::Custom => 0,
            MissionKind::Thesis11_1 => 2,
            _ => 3,
        }
    }
}

/// End-effector forward kinematics: `(ee_position, ee_euler)` with their rates and
/// accelerations, of the base and joint references of a [`Desired`]. The simulator gives the
/// interpreted reference's (`aerovdc_sim::ee_reference`), the flight loop the generated
/// `end_effector` kernel's (allocation-free).
pub type EeKinematics = Arc<dyn Fn(&Desired) -> Result<(Ref3, Ref3), SimError> + Send + Sync>;

/// A mission for one model.
#[derive(Clone)]
pub struct Mission {
    kind: MissionKind,
    name: &'static str,
    model: Model,
    position: [Schedule; 3],
    euler: [Schedule; 3],
    joints: Vec<Schedule>,
    duration: f64,
    grasp: Option<(f64, f64)>,
    lateral: Option<LateralPdGains>,
    ee: Option<EeKinematics>,
    level_ee: bool,
}

impl core::fmt::Debug for Mission {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Mission")
            .field("kind", &self.kind)
            .field("model", &self.model.name)
            .field("duration", &self.duration)
            .field("grasp", &self.grasp)
            .field("lateral", &self.lateral)
            .field("custom_ee_kinematics", &self.ee.is_some())
            .field("level_ee_reference", &self.level_ee)
            .finish()
    }
}

fn sched(knots: &[(f64, f64)]) -> Result<Schedule, SimError> {
    Schedule::new(knots)
}

impl Mission {
    /// The mission `kind` for `model`, starting in hover at `start` (ᴵP_B0 at t = 0).
    pub fn new(kind: MissionKind, model: &Model, start: [f64; 3]) -> Result<Self, SimError> {
        if kind == MissionKind::Custom {
            return Err(SimError::Mission {
                mission: kind.name(),
                why: "a custom mission is built by Mission::from_schedules".to_string(),
            });
        }
        if model.n_arm() != kind.arm_joints() {
            return Err(SimError::Mission {
                mission: kind.name(),
                why: format!(
                    "written for a {}-joint arm, robot {} has {}",
                    kind.arm_joints(),
                    model.name,
                    model.n_arm()
                ),
            });
        }
        if !start.iter().all(|x| x.is_finite()) {
            return Err(SimError::NonFinite("mission start position"));
        }
        let [x0, y0, z0] = start;
        let hover_xy = [Schedule::constant(x0)?, Schedule::constant(y0)?];
        let mission = match kind {
            MissionKind::Thesis11_1 => {
                let (q1, q2) = (1.377_785_223_932_580_7, -0.945_916_269_033_587_6);
                const H: f64 = 0.2;
                Mission {
                    kind,
                    name: kind.name(),
                    model: model.clone(),
                    position: [
                        hover_xy[0].clone(),
                        hover_xy[1].clone(),
                        sched(&[(0.0, z0), (4.0, z0 + 1.5)])?,
                    ],
                    euler: [
                        sched(&[(0.0, 0.0), (8.0, 0.0), (10.0, PI / 8.0)])?,
                        sched(&[(0.0, 0.0), (8.0, 0.0), (10.0, PI / 8.0)])?,
                        sched(&[(0.0, 0.0), (4.0, PI / 2.0)])?,
                    ],
                    joints: vec![
                        sched(&[(0.0, H), (4.0, H), (6.0, q1), (8.0, q1), (10.0, H)])?,
                        sched(&[
                            (0.0, -2.0 * H),
                            (4.0, -2.0 * H),
                            (6.0, q2),
                            (8.0, q2),
                            (10.0, -2.0 * H),
                        ])?,
                    ],
                    duration: 10.0,
                    grasp: Some((6.0, 0.5)),
                    lateral: None,
                    ee: None,
                    level_ee: false,
                }
            }
            MissionKind::Custom => unreachable!("refused above"),
            MissionKind::Thesis11_2I | MissionKind::Thesis11_2IV => {
                let z = sched(&[(0.0, z0), (5.0, z0 + 1.0), (15.0, z0 + 1.0), (20.0, z0)])?;
                let yaw = sched(&[(0.0, 0.0), (5.0, PI / 4.0), (15.0, PI / 4.0), (20.0, 0.0)])?;
                let joints = if kind == MissionKind::Thesis11_2I {
                    let target = [PI / 6.0, -0.8, 0.4];
                    target
                        .iter()
                        .map(|&q| sched(&[(0.0, 0.0), (5.0, 0.0), (10.0, q), (15.0, 0.0)]))
                        .collect::<Result<Vec<_>, _>>()?
                } else {
                    // Start and end folded at a0: the stretched arm (a = 0) is a singular pose
                    // of the end-effector Z row that Scenario IV controls.
                    let (a0, a) = (0.3, 0.6);
                    vec![
                        Schedule::constant(0.0)?,
                        sched(&[(0.0, a0), (5.0, a), (15.0, a), (20.0, a0)])?,
                        sched(&[
                            (0.0, -2.0 * a0),
                            (5.0, -2.0 * a),
                            (15.0, -2.0 * a),
                            (20.0, -2.0 * a0),
                        ])?,
                    ]
                };
                Mission {
                    kind,
                    name: kind.name(),
                    model: model.clone(),
                    position: [hover_xy[0].clone(), hover_xy[1].clone(), z],
                    euler: [Schedule::constant(0.0)?, Schedule::constant(0.0)?, yaw],
                    joints,
                    duration: 20.0,
                    grasp: None,
                    lateral: Some(LateralPdGains::default()),
                    ee: None,
                    level_ee: false,
                }
            }
        };
        Ok(mission)
    }

    /// The mission of a name, see [`MissionKind::from_name`].
    pub fn from_name(name: &str, model: &Model, start: [f64; 3]) -> Result<Self, SimError> {
        let kind = MissionKind::from_name(name).ok_or_else(|| SimError::Mission {
            mission: "unknown",
            why: format!(
                "no mission named {name:?}; known: thesis-11.1, thesis-11.2-I, thesis-11.2-IV"
            ),
        })?;
        Mission::new(kind, model, start)
    }

    /// A mission of explicit schedules for any robot: base position ᴵP_B0 and Euler angles
    /// (roll, pitch, yaw) and one schedule per arm joint (`model.n_arm()` of them), for
    /// `duration` s, named `name`; no grasp, no lateral PD (add one with
    /// [`Self::with_lateral_gains`]). Kind [`MissionKind::Custom`]. Like every mission it needs
    /// [`Self::with_ee_kinematics`] before [`Self::desired`].
    pub fn from_schedules(
        name: &'static str,
        model: &Model,
        position: [Schedule; 3],
        euler: [Schedule; 3],
        joints: Vec<Schedule>,
        duration: f64,
    ) -> Result<Self, SimError> {
        if joints.len() != model.n_arm() {
            return Err(SimError::Mission {
                mission: name,
                why: format!(
                    "{} joint schedules, robot {} has {} arm joints",
                    joints.len(),
                    model.name,
                    model.n_arm()
                ),
            });
        }
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(SimError::BadStep(duration));
        }
        Ok(Mission {
            kind: MissionKind::Custom,
            name,
            model: model.clone(),
            position,
            euler,
            joints,
            duration,
            grasp: None,
            lateral: None,
            ee: None,
            level_ee: false,
        })
    }

    /// Replaces the interpreted end-effector kinematics by `f` (e.g. a generated kernel).
    pub fn with_ee_kinematics(mut self, f: EeKinematics) -> Self {
        self.ee = Some(f);
        self
    }

    /// End-effector references from a level base (roll = pitch = 0), for controllers to which
    /// roll and pitch are dependent motion, not references (Scenarios II and III): the forward
    /// kinematics of a tilt the base will not take is not a reachable reference for them.
    pub fn with_level_ee_reference(mut self, level: bool) -> Self {
        self.level_ee = level;
        self
    }

    /// Replaces (or, with `None`, removes) the lateral PD.
    pub fn with_lateral_gains(mut self, gains: Option<LateralPdGains>) -> Self {
        self.lateral = gains;
        self
    }

    pub fn kind(&self) -> MissionKind {
        self.kind
    }

    pub fn name(&self) -> &'static str {
        self.name
    }

    /// Length of the mission (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// When the object is grasped (s), if the mission grasps one.
    pub fn grasp_time(&self) -> Option<f64> {
        self.grasp.map(|g| g.0)
    }

    /// Mass of the grasped object (kg).
    pub fn object_mass(&self) -> Option<f64> {
        self.grasp.map(|g| g.1)
    }

    /// The outer-loop lateral PD gains, for missions that use it.
    pub fn lateral_gains(&self) -> Option<LateralPdGains> {
        self.lateral
    }

    /// The arm joint locked by its reference (0-based), if any.
    pub fn locked_joint(&self) -> Option<usize> {
        (self.kind == MissionKind::Thesis11_2IV).then_some(0)
    }

    /// The open-loop references at `t` (roll and pitch from the schedules).
    pub fn desired(&self, t: f64) -> Result<Desired, SimError> {
        if !t.is_finite() {
            return Err(SimError::NonFinite("mission time"));
        }
        let ref3 = |s: &[Schedule; 3]| {
            let p: [Point; 3] = [s[0].eval(t), s[1].eval(t), s[2].eval(t)];
            Ref3 {
                value: p.map(|x| x.value),
                rate: p.map(|x| x.rate),
                accel: p.map(|x| x.accel),
            }
        };
        let mut d = Desired {
            base_position: ref3(&self.position),
            base_euler: ref3(&self.euler),
            ..Desired::default()
        };
        for (i, s) in self.joints.iter().enumerate().take(MAX_ARM) {
            let p = s.eval(t);
            d.joints[i] = p.value;
            d.joint_rates[i] = p.rate;
            d.joint_accels[i] = p.accel;
        }
        let mut base_euler = d.base_euler;
        if self.level_ee {
            for r in [
                &mut base_euler.value,
                &mut base_euler.rate,
                &mut base_euler.accel,
            ] {
                r[0] = 0.0;
                r[1] = 0.0;
            }
        }
        // The end-effector reference is the forward kinematics of the base and joint references,
        // from a level base where roll and pitch are dependent motion.
        let mut from = d;
        from.base_euler = base_euler;
        let (ee_p, ee_e) = match &self.ee {
            Some(f) => f(&from)?,
            None => {
                return Err(SimError::Mission {
                    mission: self.name,
                    why: "no end-effector kinematics was given (Mission::with_ee_kinematics)"
                        .to_string(),
                })
            }
        };
        d.ee_position = ee_p;
        d.ee_euler = ee_e;
        Ok(d)
    }

    /// The references at `t` with the lateral PD closed on `measured` (missions without one:
    /// the same as [`Self::desired`]).
    pub fn desired_with_feedback(&self, t: f64, measured: &Measured) -> Result<Desired, SimError> {
        let mut d = self.desired(t)?;
        if let Some(g) = &self.lateral {
            apply_lateral_pd(&mut d, measured, g)?;
        }
        Ok(d)
    }
}

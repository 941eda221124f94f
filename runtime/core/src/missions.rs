//! The built-in missions as [`Desired`] trajectories at time t, for a given model.
//!
//! All references are quintic schedules ([`crate::trajectory`]); the end-effector references are
//! the forward kinematics of the base and joint references, by the caller's
//! [`EeKinematics`] ([`Mission::with_ee_kinematics`]), so every field of [`Desired`] is
//! consistent — except for a mission file's `[end_effector]` waypoints
//! ([`crate::mission_file`], §11.2.3's second and third Scenario IV experiments), whose axes
//! are task-space schedules of their own ([`Mission::ee_waypoints`]). The base x and y references are the start position throughout (hover in place
//! for the scenarios that control the base position). The thesis missions and `generic` have
//! no ground: their "take-off" and "landing" start and end in hover at the start altitude. A
//! mission file with `[takeoff]` (and `[landing]`), such as `takeoff-land`, starts on the
//! ground and lands ([`crate::takeoff_landing`], [`Mission::ground_phases`]).
//!
//! # `takeoff-land` (any robot, 19 s)
//!
//! `runtime/core/missions/takeoff-land.toml`: 1 s of spin-up on the ground, a 1 m climb in
//! 3 s, 6 s of hover yawing to π/4 and back with the arm at its home pose
//! ([`crate::generic_mission::joint_poses`]), a descent at 0.3 m/s to 0.2 m below the resting
//! height (touchdown ≈ 3.8 s into it), 4 s on the ground.
//!
//! # `generic` (any robot)
//!
//! Take-off with a yaw change, an arm pose from the joint limits, a grasp of 20 % of the arm's
//! mass, return and settle: [`crate::generic_mission`].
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
//!
//! # `thesis-11.2-IV-line` (§11.2.3's second experiment, Fig. 11.32, 24 s)
//!
//! The end-effector's X and Z are `[end_effector]` waypoints ([`crate::mission_file`]); the
//! arm starts folded at q = (0, 1.0, −2.0) (tip 0.584 m below the base on its z axis), joint 1
//! locked. 0–4 s: the tip moves in X to the vertical line X = 0.15 m. 4–10 s: it moves 0.40 m
//! up the line while the base climbs 0.55 m in 4–12 s; 10–12 s: it holds the line's end point
//! while the base continues to elevate; 12–15 s: hover; 15–20 s: it sweeps the line back down
//! while the base descends; 20–24 s: back in X to home. The tip stays 0.31–0.50 m from joint 2.
//!
//! # `thesis-11.2-IV-yaw` (§11.2.3's third experiment, Fig. 11.33, 24 s)
//!
//! The same start; 0–4 s: the tip moves in X to X = 0.25 m; 5–12 s: the base yaws 0 → π/4
//! while the tip holds its inertial X and Z, so the arm extends to 0.25/cos ψ and the tip runs
//! along the inertial Y line to 0.25·tan ψ; 12–15 s: hold; 15–20 s: yaw back; 20–24 s: back in
//! X. Its `end_effector.y` waypoints (the line's Y at the rests) are not tracked (Table 11.4
//! selects X and Z): they only give the error rows a Y to compare with.

use crate::control::{Desired, Measured, Ref3, MAX_ARM};
use crate::error::SimError;
use crate::lateral::{apply_lateral_pd, LateralPdGains};
use crate::mission_file::{schedule, MissionFile};
use crate::prelude::*;
use crate::takeoff_landing::Descent;
use crate::trajectory::{Point, Schedule};
use aerovdc_model::Model;

/// The schedules of `[end_effector]`: each given axis offset by `start` as the base's are.
fn ee_waypoint_schedules(
    w: &crate::mission_file::EndEffectorWaypoints,
    start: [f64; 3],
) -> Result<[Option<Schedule>; 3], SimError> {
    let [x, y, z] = w.axes();
    let axis = |(field, knots): (&str, &[(f64, f64)]), offset: f64| {
        if knots.is_empty() {
            Ok(None)
        } else {
            schedule(field, knots, offset).map(Some)
        }
    };
    Ok([axis(x, start[0])?, axis(y, start[1])?, axis(z, start[2])?])
}

/// The built-in missions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MissionKind {
    /// `thesis-11.1`.
    Thesis11_1,
    /// `thesis-11.2-I`.
    Thesis11_2I,
    /// `thesis-11.2-IV`.
    Thesis11_2IV,
    /// `thesis-11.2-IV-line`: §11.2.3's second experiment (Fig. 11.32).
    Thesis11_2IVLine,
    /// `thesis-11.2-IV-yaw`: §11.2.3's third experiment (Fig. 11.33).
    Thesis11_2IVYaw,
    /// `generic`: any arm, derived from the model ([`crate::generic_mission`]).
    Generic,
    /// `takeoff-land`: any arm, from the ground and back ([`crate::takeoff_landing`]).
    TakeoffLand,
}

impl MissionKind {
    pub const ALL: [MissionKind; 7] = [
        MissionKind::Thesis11_1,
        MissionKind::Thesis11_2I,
        MissionKind::Thesis11_2IV,
        MissionKind::Thesis11_2IVLine,
        MissionKind::Thesis11_2IVYaw,
        MissionKind::Generic,
        MissionKind::TakeoffLand,
    ];

    pub fn name(self) -> &'static str {
        match self {
            MissionKind::Thesis11_1 => "thesis-11.1",
            MissionKind::Thesis11_2I => "thesis-11.2-I",
            MissionKind::Thesis11_2IV => "thesis-11.2-IV",
            MissionKind::Thesis11_2IVLine => "thesis-11.2-IV-line",
            MissionKind::Thesis11_2IVYaw => "thesis-11.2-IV-yaw",
            MissionKind::Generic => "generic",
            MissionKind::TakeoffLand => "takeoff-land",
        }
    }

    /// The kind of a name (`thesis-11.1`, `thesis-11.2-I`, `thesis-11.2-IV`,
    /// `thesis-11.2-IV-line`, `thesis-11.2-IV-yaw`, `generic`, `takeoff-land`).
    pub fn from_name(name: &str) -> Option<Self> {
        MissionKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The mission file of a thesis mission or `takeoff-land` (`runtime/core/missions/NAME.toml`);
    /// `None` for `generic`, which is derived from the model.
    pub fn file(self) -> Option<&'static str> {
        match self {
            MissionKind::Thesis11_1 => Some(include_str!("../missions/thesis-11.1.toml")),
            MissionKind::Thesis11_2I => Some(include_str!("../missions/thesis-11.2-I.toml")),
            MissionKind::Thesis11_2IV => Some(include_str!("../missions/thesis-11.2-IV.toml")),
            MissionKind::Thesis11_2IVLine => {
                Some(include_str!("../missions/thesis-11.2-IV-line.toml"))
            }
            MissionKind::Thesis11_2IVYaw => {
                Some(include_str!("../missions/thesis-11.2-IV-yaw.toml"))
            }
            MissionKind::TakeoffLand => Some(include_str!("../missions/takeoff-land.toml")),
            MissionKind::Generic => None,
        }
    }

    /// Arm joints the mission is written for (`None`: any number, 1..=`MAX_ARM`).
    pub fn arm_joints(self) -> Option<usize> {
        match self {
            MissionKind::Thesis11_1 => Some(2),
            MissionKind::Generic | MissionKind::TakeoffLand => None,
            _ => Some(3),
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
    name: String,
    kind: Option<MissionKind>,
    model: Model,
    position: [Schedule; 3],
    euler: [Schedule; 3],
    joints: Vec<Schedule>,
    duration: f64,
    grasp: Option<(f64, f64)>,
    /// The grasped ball's radius (m; 0: a point mass).
    object_radius: f64,
    release: Option<f64>,
    lateral: Option<LateralPdGains>,
    locked: Option<usize>,
    ee: Option<EeKinematics>,
    level_ee: bool,
    ground: Option<GroundPhases>,
    /// The `[end_effector]` waypoints, per inertial axis ([`crate::mission_file`]).
    ee_waypoints: Option<[Option<Schedule>; 3]>,
}

/// When a mission that starts on the ground takes off and lands ([`crate::takeoff_landing`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPhases {
    /// ᴵz of B0 resting on the ground at t = 0 (m).
    pub start: f64,
    /// The climb's start and end (s).
    pub takeoff: (f64, f64),
    /// The descent, if the mission lands.
    pub landing: Option<Descent>,
}

impl core::fmt::Debug for Mission {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Mission")
            .field("name", &self.name)
            .field("model", &self.model.name)
            .field("duration", &self.duration)
            .field("grasp", &self.grasp)
            .field("object_radius", &self.object_radius)
            .field("lateral", &self.lateral)
            .field("custom_ee_kinematics", &self.ee.is_some())
            .field("level_ee_reference", &self.level_ee)
            .field("ground", &self.ground)
            .field("ee_waypoints", &self.ee_waypoints.is_some())
            .finish()
    }
}

impl Mission {
    /// The built-in mission `kind` for `model`, starting in hover at `start` (ᴵP_B0 at t = 0):
    /// the thesis missions from their files (`runtime/core/missions/`), `generic` derived from
    /// the model ([`crate::generic_mission`]).
    #[cfg(feature = "std")]
    pub fn new(kind: MissionKind, model: &Model, start: [f64; 3]) -> Result<Self, SimError> {
        let n = model.n_arm();
        let why = match kind.arm_joints() {
            Some(k) if k != n => Some(format!("written for a {k}-joint arm")),
            None if !(1..=MAX_ARM).contains(&n) => Some(format!("needs 1 to {MAX_ARM} arm joints")),
            _ => None,
        };
        if let Some(why) = why {
            return Err(SimError::Mission {
                mission: kind.name().into(),
                why: format!("{why}, robot {} has {n}", model.name),
            });
        }
        let mut mission = match kind.file() {
            Some(text) => {
                let file = MissionFile::parse(text, kind.name())?;
                let mut m = Mission::from_file(&file, model, start)?;
                if kind == MissionKind::TakeoffLand {
                    // The arm at its home pose of the generic mission (inside its limits).
                    m.joints = crate::generic_mission::joint_poses(model)
                        .into_iter()
                        .map(|(home, _)| Schedule::constant(home))
                        .collect::<Result<Vec<_>, _>>()?;
                }
                m
            }
            None => {
                let p = crate::generic_mission::plan(model, start)?;
                Mission {
                    name: kind.name().into(),
                    kind: None,
                    model: model.clone(),
                    position: p.position,
                    euler: p.euler,
                    joints: p.joints,
                    duration: p.duration,
                    grasp: p.grasp,
                    object_radius: 0.0,
                    release: None,
                    lateral: Some(LateralPdGains::default()),
                    locked: None,
                    ee: None,
                    level_ee: false,
                    ground: None,
                    ee_waypoints: None,
                }
            }
        };
        mission.kind = Some(kind);
        Ok(mission)
    }

    /// The mission of a file ([`MissionFile`]) for `model`, starting in hover at `start`.
    pub fn from_file(file: &MissionFile, model: &Model, start: [f64; 3]) -> Result<Self, SimError> {
        file.check()?;
        let n = model.n_arm();
        let mission_err = |why: String| SimError::Mission {
            mission: file.name.clone(),
            why,
        };
        if let Some(k) = file.arm_joints.filter(|&k| k != n) {
            return Err(mission_err(format!(
                "written for a {k}-joint arm, robot {} has {n}",
                model.name
            )));
        }
        if n > MAX_ARM {
            return Err(mission_err(format!("{n} arm joints exceed {MAX_ARM}")));
        }
        if !start.iter().all(|x| x.is_finite()) {
            return Err(SimError::NonFinite("mission start position"));
        }
        let b = &file.base;
        let locked = match file.arm.lock.as_slice() {
            [] => None,
            [name] => Some(
                model
                    .arm
                    .iter()
                    .position(|l| &l.joint.name == name)
                    .ok_or_else(|| mission_err(format!("arm.lock: no arm joint named {name:?}")))?,
            ),
            _ => return Err(mission_err("arm.lock: at most one joint".into())),
        };
        if file.takeoff.is_some() {
            return Mission::from_ground_file(file, model, start, locked);
        }
        Ok(Mission {
            name: file.name.clone(),
            kind: None,
            model: model.clone(),
            position: [
                schedule("base.x", &b.x, start[0])?,
                schedule("base.y", &b.y, start[1])?,
                schedule("base.z", &b.z, start[2])?,
            ],
            euler: [
                schedule("base.roll", &b.roll, 0.0)?,
                schedule("base.pitch", &b.pitch, 0.0)?,
                schedule("base.yaw", &b.yaw, 0.0)?,
            ],
            joints: file.joint_schedules(n)?,
            duration: file.duration,
            grasp: file.grasp.map(|g| (g.time, g.mass)),
            object_radius: file.grasp.map_or(0.0, |g| g.radius),
            release: file.release.map(|r| r.time),
            lateral: file.lateral.map(|l| l.gains()),
            locked,
            ee: None,
            level_ee: false,
            ground: None,
            ee_waypoints: file
                .end_effector
                .as_ref()
                .map(|w| ee_waypoint_schedules(w, start))
                .transpose()?,
        })
    }

    /// A file with `[takeoff]` (and maybe `[landing]`): the time line of
    /// [`crate::takeoff_landing`], `start` being the resting position on the ground.
    fn from_ground_file(
        file: &MissionFile,
        model: &Model,
        start: [f64; 3],
        locked: Option<usize>,
    ) -> Result<Self, SimError> {
        let Some(to) = file.takeoff else {
            return Err(SimError::Mission {
                mission: file.name.clone(),
                why: "no [takeoff]".into(),
            });
        };
        let shift = to.spinup + to.duration;
        let later = |k: &[(f64, f64)]| -> Vec<(f64, f64)> {
            k.iter().map(|&(t, x)| (t + shift, x)).collect()
        };
        let b = &file.base;
        let z0 = start[2];
        let mut z: Vec<(f64, f64)> = vec![(0.0, 0.0)];
        if to.spinup > 0.0 {
            z.push((to.spinup, 0.0));
        }
        z.push((shift, to.height));
        z.extend(
            b.z.iter()
                .filter(|&&(t, _)| t > 0.0)
                .map(|&(t, x)| (t + shift, to.height + x)),
        );
        let mut joints = file.joint_schedules(model.n_arm())?;
        for j in joints.iter_mut() {
            *j = Schedule::new(&later(j.knots())).map_err(|e| SimError::Mission {
                mission: file.name.clone(),
                why: format!("arm.joints: {e}"),
            })?;
        }
        let position = [
            schedule("base.x", &later(&b.x), start[0])?,
            schedule("base.y", &later(&b.y), start[1])?,
            schedule("base.z", &z, z0)?,
        ];
        let end = shift + file.duration;
        let (landing, duration) = match file.landing {
            Some(l) => {
                let from = position[2].eval(end).value;
                let d = Descent::new(end, from, z0 - l.depth, l.rate_m_s)?;
                (Some(d), d.end() + l.settle)
            }
            None => (None, end),
        };
        Ok(Mission {
            name: file.name.clone(),
            kind: None,
            model: model.clone(),
            position,
            euler: [
                schedule("base.roll", &later(&b.roll), 0.0)?,
                schedule("base.pitch", &later(&b.pitch), 0.0)?,
                schedule("base.yaw", &later(&b.yaw), 0.0)?,
            ],
            joints,
            duration,
            grasp: file.grasp.map(|g| (g.time + shift, g.mass)),
            object_radius: file.grasp.map_or(0.0, |g| g.radius),
            release: file.release.map(|r| r.time + shift),
            lateral: file.lateral.map(|l| l.gains()),
            locked,
            ee: None,
            level_ee: false,
            ground: Some(GroundPhases {
                start: start[2],
                takeoff: (to.spinup, shift),
                landing,
            }),
            // MissionFile::check refuses [end_effector] with [takeoff].
            ee_waypoints: None,
        })
    }

    /// The mission of a name, see [`MissionKind::from_name`].
    #[cfg(feature = "std")]
    pub fn from_name(name: &str, model: &Model, start: [f64; 3]) -> Result<Self, SimError> {
        let kind = MissionKind::from_name(name).ok_or_else(|| SimError::Mission {
            mission: name.into(),
            why: format!(
                "no mission named {name:?}; known: {}",
                MissionKind::ALL.map(|k| k.name()).join(", ")
            ),
        })?;
        Mission::new(kind, model, start)
    }

    /// A built-in mission by name, or a mission file (TOML, [`MissionFile`]) by path: a
    /// `name_or_path` that ends in `.toml` or names an existing file is read as a file.
    #[cfg(feature = "std")]
    pub fn load(name_or_path: &str, model: &Model, start: [f64; 3]) -> Result<Self, SimError> {
        let path = std::path::Path::new(name_or_path);
        if name_or_path.ends_with(".toml") || path.is_file() {
            let text = std::fs::read_to_string(path).map_err(|e| SimError::Mission {
                mission: name_or_path.into(),
                why: format!("cannot read the mission file: {e}"),
            })?;
            let file = MissionFile::parse(&text, name_or_path)?;
            return Mission::from_file(&file, model, start);
        }
        Mission::from_name(name_or_path, model, start)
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

    /// The object grasped at the mission's grasp time weighs `mass` kg instead (a campaign's
    /// unknown payload, §11.1.1); 0: nothing is grasped (nor released). An error for a mission
    /// that grasps nothing, or a negative or non-finite mass.
    pub fn with_object_mass(mut self, mass: f64) -> Result<Self, SimError> {
        let bad = |why: String| SimError::Mission {
            mission: self.name.clone(),
            why,
        };
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(bad(format!(
                "payload mass {mass} kg must be finite and ≥ 0"
            )));
        }
        let Some((t, _)) = self.grasp else {
            return Err(bad(
                "grasps no object: a payload needs a mission with a [grasp]".into(),
            ));
        };
        if mass == 0.0 {
            self.grasp = None;
            self.release = None;
        } else {
            self.grasp = Some((t, mass));
        }
        Ok(self)
    }

    /// The grasped object is a solid ball of `radius` m instead (a campaign's unknown payload
    /// inertia, `2/5·m·r²`); 0: a point mass. An error for a mission that grasps nothing, or a
    /// negative or non-finite radius.
    pub fn with_object_radius(mut self, radius: f64) -> Result<Self, SimError> {
        let bad = |why: String| SimError::Mission {
            mission: self.name.clone(),
            why,
        };
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(bad(format!(
                "payload radius {radius} m must be finite and ≥ 0"
            )));
        }
        if self.grasp.is_none() && radius > 0.0 {
            return Err(bad(
                "grasps no object: a payload radius needs a mission with a [grasp]".into(),
            ));
        }
        self.object_radius = radius;
        Ok(self)
    }

    /// Replaces (or, with `None`, removes) the lateral PD.
    pub fn with_lateral_gains(mut self, gains: Option<LateralPdGains>) -> Self {
        self.lateral = gains;
        self
    }

    /// The built-in mission this is, if it is one.
    pub fn kind(&self) -> Option<MissionKind> {
        self.kind
    }

    pub fn name(&self) -> &str {
        &self.name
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

    /// Radius of the grasped ball (m; 0: a point mass).
    pub fn object_radius(&self) -> f64 {
        self.object_radius
    }

    /// The outer-loop lateral PD gains, for missions that use it.
    pub fn lateral_gains(&self) -> Option<LateralPdGains> {
        self.lateral
    }

    /// The base position schedules [x, y, z] (m, in I).
    pub fn base_schedules(&self) -> &[Schedule; 3] {
        &self.position
    }

    /// The base Euler-angle schedules [roll, pitch, yaw] (rad).
    pub fn euler_schedules(&self) -> &[Schedule; 3] {
        &self.euler
    }

    /// The arm joint schedules, one per joint.
    pub fn joint_schedules(&self) -> &[Schedule] {
        &self.joints
    }

    /// When the object is let go (s), if it is.
    pub fn release_time(&self) -> Option<f64> {
        self.release
    }

    /// The take-off and landing of a mission that starts on the ground (`None`: it starts in
    /// hover, as the thesis missions do).
    pub fn ground_phases(&self) -> Option<GroundPhases> {
        self.ground
    }

    /// The arm joint locked by its reference (0-based), if any.
    pub fn locked_joint(&self) -> Option<usize> {
        self.locked
    }

    /// The `[end_effector]` waypoint schedules per inertial axis x, y, z (offset by the start
    /// position; `None`: that axis is the forward kinematics), if the mission has them.
    pub fn ee_waypoints(&self) -> Option<&[Option<Schedule>; 3]> {
        self.ee_waypoints.as_ref()
    }

    /// The end-effector position of the forward kinematics of the base and joint references
    /// at `t` ([`Self::with_ee_kinematics`]), whatever `[end_effector]` gives: the arm's pose
    /// the joint waypoints describe.
    pub fn ee_forward_kinematics(&self, t: f64) -> Result<Ref3, SimError> {
        Ok(self.desired_fk(t)?.ee_position)
    }

    /// The open-loop references at `t` (roll and pitch from the schedules).
    pub fn desired(&self, t: f64) -> Result<Desired, SimError> {
        let mut d = self.desired_fk(t)?;
        // §11.2.3: the task-space waypoints replace the forward kinematics of the axes they give.
        if let Some(w) = &self.ee_waypoints {
            for (i, s) in w.iter().enumerate() {
                if let Some(s) = s {
                    let p = s.eval(t);
                    d.ee_position.value[i] = p.value;
                    d.ee_position.rate[i] = p.rate;
                    d.ee_position.accel[i] = p.accel;
                }
            }
        }
        Ok(d)
    }

    /// [`Self::desired`] with the end-effector reference the forward kinematics throughout.
    fn desired_fk(&self, t: f64) -> Result<Desired, SimError> {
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
        if let Some(l) = self.ground.and_then(|g| g.landing) {
            if t > l.start {
                let p = l.eval(t);
                d.base_position.value[2] = p.value;
                d.base_position.rate[2] = p.rate;
                d.base_position.accel[2] = p.accel;
            }
        }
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
                    mission: self.name.clone(),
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

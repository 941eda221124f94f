//! The ground: a plane the landing gear rests on, with penalty contact and Coulomb friction.
//! Not in the thesis (its missions start and end in hover); off by default
//! ([`crate::PlantConfig::ground`] is `None`), so nothing else changes.
//!
//! # Contact points (the landing gear)
//!
//! A fixed set of at most [`MAX_CONTACTS`] points in B0 ([`Ground::for_model`]):
//!
//! 1. From the URDF `<collision>` geometry of the base body
//!    ([`aerovdc_model::urdf::collision::base_collisions`]) when it has any: the lowest points of
//!    every shape in the level base (a box's lowest corners, a cylinder's lowest rim points at
//!    0°, 90°, 180°, 270° of its own frame, a sphere's and a capsule's lowest points), keeping
//!    those within [`LOWEST_TOLERANCE`] of the lowest of all. They are used when they span a
//!    support polygon (three points not on one line); otherwise rule 2.
//! 2. Otherwise (no robot in `robots/` has collision geometry on its base but
//!    `rotors_hex_arm2`) four skid points at azimuths 45°, 135°, 225°, 315° on a circle of
//!    [`SKID_RADIUS_FRACTION`] of the mean horizontal rotor distance from the base origin, at
//!    [`LEG_BELOW_ROTORS`] below the lowest rotor hub.
//!
//! In both cases the points are then lowered, if needed, to [`ARM_CLEARANCE`] below the lowest
//! point of the arm in its start pose (the link frames and the end-effector frame of the
//! forward kinematics (3.2)–(3.3) at the given joint angles): a manipulator's landing gear is
//! tall enough for its hanging arm.
//!
//! # Contact force, per point i at `ᴵr_i = ᴵP_B0 + R_I_B0·p_i`
//!
//! ```text
//! d_i  = −n·(ᴵr_i − o)                                  penetration (plane through o, unit normal n)
//! ᴵv_i = R_I_B0·(v_B0 + ω_B0 × p_i)                     point velocity
//! f_n  = max(0, k·d_i − c·n·ᴵv_i)   while d_i > 0       never pulling
//! v_t  = ᴵv_i − (n·ᴵv_i)·n
//! f_t  = −μ·f_n·v_t / max(|v_t|, v_s)                   Coulomb, linear below the slip speed v_s
//! ```
//!
//! and the point force `ᴵf_i = f_n·n + f_t` enters the base's generalized force (the first six
//! entries of Q in (3.36), power-conjugate to [v_B0; ω_B0]) as
//! `[F; M] += [R_I_B0ᵀ·ᴵf_i; p_i × R_I_B0ᵀ·ᴵf_i]`.
//!
//! **Defaults** ([`Ground::new`]): the stiffness per point from the total weight and a static
//! deflection of [`STATIC_DEFLECTION`] (`k = m·g/(N·δ)`), a damping ratio of [`DAMPING_RATIO`]
//! of the vertical mode (`c = ζ·2·√(k·m/N)`), μ = [`FRICTION`], v_s = [`SLIP_SPEED`]. With
//! δ = 3 mm the vertical mode is at √(g/δ) ≈ 57 rad/s, well inside RK4's stability at the
//! simulator's 0.5 ms substeps. The regularised friction cannot stick: under a tangential load
//! below μ·f_n the gear creeps at `v_s·load/(μ·f_n)` (mm/s on a few degrees of slope).

use aerovdc_core::error::SimError;
use aerovdc_model::urdf::collision::{BaseCollision, Shape};
use aerovdc_model::{BodyRef, Model, Pose, GRAVITY};
use nalgebra::{DVector, Matrix3, Vector3};

/// Most contact points.
pub const MAX_CONTACTS: usize = 8;
/// Static deflection of the gear under the whole weight (m).
pub const STATIC_DEFLECTION: f64 = 0.003;
/// Damping ratio of the vertical contact mode.
pub const DAMPING_RATIO: f64 = 0.9;
/// Coulomb friction coefficient (rubber feet on concrete ≈ 0.6).
pub const FRICTION: f64 = 0.6;
/// Slip speed below which friction is linear in the slip (m/s).
pub const SLIP_SPEED: f64 = 0.01;
/// Clearance kept between the arm's lowest point in its start pose and the ground (m).
pub const ARM_CLEARANCE: f64 = 0.05;
/// Default gear: height of the skids below the lowest rotor hub (m).
pub const LEG_BELOW_ROTORS: f64 = 0.10;
/// Default gear: skid radius as a fraction of the mean horizontal rotor distance.
pub const SKID_RADIUS_FRACTION: f64 = 0.5;
/// Collision points within this of the lowest one are contact points (m).
pub const LOWEST_TOLERANCE: f64 = 0.005;

/// Where the contact points came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GearSource {
    /// The base's `<collision>` geometry (rule 1 of the module doc).
    Collision,
    /// The default skids (rule 2).
    DefaultSkids,
}

/// The ground plane and the landing gear's contact model (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// A point of the plane in I (m); the default is the origin.
    pub origin: [f64; 3],
    /// The plane's unit normal in I, pointing out of the ground; the default is +z.
    pub normal: [f64; 3],
    /// Normal stiffness per point k (N/m).
    pub stiffness: f64,
    /// Normal damping per point c (N·s/m).
    pub damping: f64,
    /// Coulomb coefficient μ.
    pub friction: f64,
    /// Regularisation speed v_s (m/s).
    pub slip_speed: f64,
    points: [[f64; 3]; MAX_CONTACTS],
    n_points: usize,
    source: GearSource,
}

/// The contact state of one configuration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Contact {
    /// [F; M] on the base in B0 (N, N·m).
    pub wrench: [f64; 6],
    /// Σ f_n (N).
    pub normal_force: f64,
    /// Points in contact (d > 0).
    pub touching: usize,
    /// Largest penetration (m); negative: the smallest clearance.
    pub max_penetration: f64,
    /// Σ ½·k·d² over the touching points (J).
    pub spring_energy: f64,
}

impl Ground {
    /// Contact at `points` (B0, m; 1 to [`MAX_CONTACTS`]) on the horizontal plane z = 0, with
    /// the default stiffness and damping for a robot of `total_mass` (kg) and the default
    /// friction (module doc).
    pub fn new(points: &[[f64; 3]], total_mass: f64) -> Result<Self, SimError> {
        if points.is_empty() || points.len() > MAX_CONTACTS {
            return Err(SimError::BadConfig(format!(
                "ground: {} contact points, need 1 to {MAX_CONTACTS}",
                points.len()
            )));
        }
        if !points.iter().flatten().all(|x| x.is_finite()) {
            return Err(SimError::NonFinite("ground contact point"));
        }
        if !(total_mass.is_finite() && total_mass > 0.0) {
            return Err(SimError::BadConfig(format!(
                "ground: total mass {total_mass} kg must be finite and > 0"
            )));
        }
        let n = points.len() as f64;
        let k = total_mass * GRAVITY / (n * STATIC_DEFLECTION);
        let c = DAMPING_RATIO * 2.0 * (k * total_mass / n).sqrt();
        let mut p = [[0.0; 3]; MAX_CONTACTS];
        p[..points.len()].copy_from_slice(points);
        Ok(Ground {
            origin: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            stiffness: k,
            damping: c,
            friction: FRICTION,
            slip_speed: SLIP_SPEED,
            points: p,
            n_points: points.len(),
            source: GearSource::Collision,
        })
    }

    /// The gear of `model` (module doc, rules 1 and 2) for the arm in `arm_pose` (rad or m, one
    /// per arm joint), from the base's collision shapes `collisions` (may be empty).
    pub fn for_model(
        model: &Model,
        arm_pose: &[f64],
        collisions: &[BaseCollision],
    ) -> Result<Self, SimError> {
        if arm_pose.len() != model.n_arm() {
            return Err(SimError::DimensionMismatch {
                what: "ground: arm start pose",
                expected: model.n_arm(),
                got: arm_pose.len(),
            });
        }
        if !arm_pose.iter().all(|q| q.is_finite()) {
            return Err(SimError::NonFinite("ground: arm start pose"));
        }
        let (mut points, source) = match collision_points(collisions) {
            Some(p) => (p, GearSource::Collision),
            None => (default_skids(model)?, GearSource::DefaultSkids),
        };
        let floor = arm_lowest_z(model, arm_pose) - ARM_CLEARANCE;
        let lowest = points.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        if floor < lowest {
            let drop = lowest - floor;
            points.iter_mut().for_each(|p| p[2] -= drop);
        }
        let mut g = Ground::new(&points, model.total_mass())?;
        g.source = source;
        Ok(g)
    }

    /// The plane through `origin` with unit normal `normal` (normalised here; e.g. a slope).
    pub fn with_plane(mut self, origin: [f64; 3], normal: [f64; 3]) -> Result<Self, SimError> {
        let n = Vector3::from(normal);
        let len = n.norm();
        if !(origin.iter().all(|x| x.is_finite()) && len.is_finite() && len > 1e-9) {
            return Err(SimError::BadConfig(format!(
                "ground plane through {origin:?} with normal {normal:?}"
            )));
        }
        self.origin = origin;
        self.normal = (n / len).into();
        Ok(self)
    }

    /// Checks every parameter (finite, k > 0, c ≥ 0, μ ≥ 0, v_s > 0, a unit normal).
    pub fn validate(&self) -> Result<(), SimError> {
        let n = Vector3::from(self.normal);
        let ok = self.stiffness.is_finite()
            && self.stiffness > 0.0
            && self.damping.is_finite()
            && self.damping >= 0.0
            && self.friction.is_finite()
            && self.friction >= 0.0
            && self.slip_speed.is_finite()
            && self.slip_speed > 0.0
            && self.origin.iter().all(|x| x.is_finite())
            && (n.norm() - 1.0).abs() < 1e-9
            && (1..=MAX_CONTACTS).contains(&self.n_points)
            && self.points().iter().flatten().all(|x| x.is_finite());
        if ok {
            Ok(())
        } else {
            Err(SimError::BadConfig(format!("ground {self:?}")))
        }
    }

    /// The contact points in B0 (m).
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points[..self.n_points]
    }

    /// Where the points came from.
    pub fn source(&self) -> GearSource {
        self.source
    }

    /// ᴵz of B0 resting level on a horizontal ground: the lowest point on the plane, sunk by the
    /// static deflection of the default stiffness (m·g/(N·k)).
    pub fn resting_height(&self, total_mass: f64) -> f64 {
        let lowest = self
            .points()
            .iter()
            .map(|p| p[2])
            .fold(f64::INFINITY, f64::min);
        let sink = total_mass * GRAVITY / (self.n_points as f64 * self.stiffness);
        self.origin[2] - lowest - sink
    }

    /// The horizontal ground moved so that a level B0 rests at ᴵz = `z` ([`Self::resting_height`]).
    pub fn placed_under(mut self, z: f64, total_mass: f64) -> Result<Self, SimError> {
        if !z.is_finite() {
            return Err(SimError::NonFinite("ground: resting height"));
        }
        self.normal = [0.0, 0.0, 1.0];
        self.origin = [0.0, 0.0, 0.0];
        self.origin[2] = z - self.resting_height(total_mass);
        Ok(self)
    }

    /// The smallest height of a gear point above the plane at base pose (`position`,
    /// `euler`) (m; negative: penetrating).
    pub fn gear_height(&self, position: [f64; 3], euler: [f64; 3]) -> f64 {
        let rot = aerovdc_model::rotation_zyx(euler[0], euler[1], euler[2]);
        let n = Vector3::from(self.normal);
        let o = Vector3::from(self.origin);
        let p0 = Vector3::from(position);
        self.points()
            .iter()
            .map(|p| n.dot(&(p0 + rot * Vector3::from(*p) - o)))
            .fold(f64::INFINITY, f64::min)
    }

    /// The contact wrench and state at base pose (`position`, `rot` = R_I_B0) and base twist
    /// `twist` = [v_B0; ω_B0] (module doc).
    pub fn contact(&self, position: &[f64; 3], rot: &Matrix3<f64>, twist: &[f64]) -> Contact {
        let n = Vector3::from(self.normal);
        let o = Vector3::from(self.origin);
        let p0 = Vector3::from(*position);
        let (v, w) = match twist {
            [a, b, c, d, e, f, ..] => (Vector3::new(*a, *b, *c), Vector3::new(*d, *e, *f)),
            _ => (Vector3::zeros(), Vector3::zeros()),
        };
        let mut out = Contact {
            max_penetration: f64::NEG_INFINITY,
            ..Contact::default()
        };
        for p in self.points() {
            let p = Vector3::from(*p);
            let depth = -n.dot(&(p0 + rot * p - o));
            out.max_penetration = out.max_penetration.max(depth);
            if depth <= 0.0 {
                continue;
            }
            let vi = rot * (v + w.cross(&p));
            let vn = n.dot(&vi);
            let fn_ = (self.stiffness * depth - self.damping * vn).max(0.0);
            let vt = vi - vn * n;
            let ft = -self.friction * fn_ / vt.norm().max(self.slip_speed) * vt;
            let f_b = rot.transpose() * (fn_ * n + ft);
            let m_b = p.cross(&f_b);
            let w = [f_b.x, f_b.y, f_b.z, m_b.x, m_b.y, m_b.z];
            out.wrench.iter_mut().zip(w).for_each(|(a, b)| *a += b);
            out.normal_force += fn_;
            out.touching += 1;
            out.spring_energy += 0.5 * self.stiffness * depth * depth;
        }
        out
    }
}

/// The lowest points of the collision shapes (rule 1), or `None` when they do not span a
/// support polygon.
fn collision_points(collisions: &[BaseCollision]) -> Option<Vec<[f64; 3]>> {
    let mut all: Vec<Vector3<f64>> = Vec::new();
    for c in collisions {
        all.extend(lowest_of_shape(&c.pose, &c.shape));
    }
    let lowest = all.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let mut pts: Vec<Vector3<f64>> = all
        .into_iter()
        .filter(|p| p.z <= lowest + LOWEST_TOLERANCE)
        .collect();
    pts.sort_by(|a, b| a.z.total_cmp(&b.z));
    // Duplicates (shared corners) removed, at most MAX_CONTACTS.
    let mut unique: Vec<Vector3<f64>> = Vec::new();
    for p in pts {
        if unique.len() < MAX_CONTACTS && unique.iter().all(|q| (p - q).norm() > 1e-6) {
            unique.push(p);
        }
    }
    let spans = unique.iter().enumerate().any(|(i, a)| {
        unique.iter().enumerate().skip(i + 1).any(|(j, b)| {
            unique.iter().skip(j + 1).any(|c| {
                let (u, v) = (b - a, c - a);
                (u.x * v.y - u.y * v.x).abs() > 1e-6
            })
        })
    });
    spans.then(|| unique.iter().map(|p| [p.x, p.y, p.z]).collect())
}

/// The candidate lowest points of one shape in B0 (the base level).
fn lowest_of_shape(pose: &Pose, shape: &Shape) -> Vec<Vector3<f64>> {
    let at = |x: f64, y: f64, z: f64| pose.translation + pose.rotation * Vector3::new(x, y, z);
    let candidates: Vec<Vector3<f64>> = match *shape {
        Shape::Box { size } => {
            let [a, b, c] = size.map(|s| 0.5 * s);
            let mut v = Vec::with_capacity(8);
            for sx in [-a, a] {
                for sy in [-b, b] {
                    for sz in [-c, c] {
                        v.push(at(sx, sy, sz));
                    }
                }
            }
            v
        }
        Shape::Cylinder { radius, length } => {
            let h = 0.5 * length;
            let mut v = Vec::with_capacity(8);
            for (cx, cy) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)] {
                for z in [-h, h] {
                    v.push(at(radius * cx, radius * cy, z));
                }
            }
            v
        }
        Shape::Capsule { radius, length } => {
            let h = 0.5 * length;
            vec![
                at(0.0, 0.0, -h) - Vector3::new(0.0, 0.0, radius),
                at(0.0, 0.0, h) - Vector3::new(0.0, 0.0, radius),
            ]
        }
        Shape::Sphere { radius } => vec![at(0.0, 0.0, 0.0) - Vector3::new(0.0, 0.0, radius)],
    };
    let lowest = candidates.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    candidates
        .into_iter()
        .filter(|p| p.z <= lowest + LOWEST_TOLERANCE)
        .collect()
}

/// Rule 2 of the module doc.
fn default_skids(model: &Model) -> Result<Vec<[f64; 3]>, SimError> {
    if model.rotors.is_empty() {
        return Err(SimError::BadConfig(
            "ground: a model without rotors has no default landing gear".into(),
        ));
    }
    let hubs: Vec<Vector3<f64>> = model
        .rotors
        .iter()
        .map(|r| r.joint.origin.translation)
        .collect();
    let radius =
        SKID_RADIUS_FRACTION * hubs.iter().map(|h| h.xy().norm()).sum::<f64>() / hubs.len() as f64;
    let z = hubs.iter().map(|h| h.z).fold(f64::INFINITY, f64::min) - LEG_BELOW_ROTORS;
    if !(radius.is_finite() && radius > 1e-3 && z.is_finite()) {
        return Err(SimError::BadConfig(format!(
            "ground: default skids of radius {radius} m at z = {z} m"
        )));
    }
    Ok((0..4)
        .map(|k| {
            let a = core::f64::consts::FRAC_PI_4 * (1 + 2 * k) as f64;
            [radius * a.cos(), radius * a.sin(), z]
        })
        .collect())
}

/// The lowest z in B0 of the arm in `arm_pose`: every link frame on an arm body and the
/// end-effector frame (+∞ without an arm).
pub fn arm_lowest_z(model: &Model, arm_pose: &[f64]) -> f64 {
    let n = model.n_arm();
    let mut q = DVector::zeros(n + model.n_rotors());
    for (d, s) in q.iter_mut().zip(arm_pose) {
        *d = *s;
    }
    let poses = crate::reference::poses_in_base(model, &q);
    let mut lowest = f64::INFINITY;
    for body in poses.iter().skip(1).take(n) {
        lowest = lowest.min(body.translation.z);
    }
    for f in &model.frames {
        if let BodyRef::Arm(i) = f.body {
            if let Some(body) = poses.get(1 + i) {
                lowest = lowest.min(body.compose(&f.pose).translation.z);
            }
        }
    }
    if n > 0 {
        lowest = lowest.min(poses[n].compose(&model.end_effector.pose).translation.z);
    }
    lowest
}

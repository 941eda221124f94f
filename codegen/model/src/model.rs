//! The robot model: a multirotor base B0, a serial arm B1..Bn, the end-effector / held-object
//! frame B(n+1) and rotors P1..Pm (thesis §3.1.1–3.1.2, Fig. 3.1).
//!
//! A [`Model`] is built by the URDF front-end ([`crate::urdf`]) after fixed joints have been
//! merged, and is the only thing the compiler and the interpreted reference see. Every frame
//! follows `docs/conventions.md` (a copy of the design card): twists are `[v; ω]` expressed in
//! the body's own frame, and each body frame sits at the joint that drives that body.

use alloc::string::String;
use alloc::vec::Vec;
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3};

/// Gravity magnitude (m/s²), along −Z of the inertial frame (conventions, "Frames").
pub const GRAVITY: f64 = 9.81;

/// Number of entries of Zhu's parameter vector θ (conventions, "One rigid body").
pub const N_THETA: usize = 13;

/// A rigid transform: the pose of a child frame in a parent frame, `p_parent = R·p_child + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Orientation of the child frame in the parent frame (R in (3.9)).
    pub rotation: Matrix3<f64>,
    /// Position of the child frame's origin in the parent frame (r in (3.9)).
    pub translation: Vector3<f64>,
}

impl Pose {
    pub fn identity() -> Self {
        Pose {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// URDF `<origin xyz rpy>`: `R = Rz(yaw)·Ry(pitch)·Rx(roll)`, the same order as the thesis'
    /// Euler angles (§3.1.2 remark). Rotation entries within 1e-14 of 0 or ±1 are snapped
    /// to it: `rpy = π/2` gives cos = 6e-17 in floating point, and an exact zero lets the
    /// compiler fold every product it enters.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let snap = |x: f64| {
            if x.abs() < 1e-14 {
                0.0
            } else if (x.abs() - 1.0).abs() < 1e-14 {
                x.signum()
            } else {
                x
            }
        };
        Pose {
            rotation: rotation_zyx(rpy[0], rpy[1], rpy[2]).map(snap),
            translation: Vector3::from(xyz),
        }
    }

    /// `self ∘ child`: the pose of a grandchild frame given `child`, its pose in `self`'s child frame.
    pub fn compose(&self, child: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * child.rotation,
            translation: self.translation + self.rotation * child.translation,
        }
    }

    /// The pose of the parent frame in the child frame.
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.transpose();
        Pose {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// The generalized transformation U of (3.9): `[[R, 0], [S(r)·R, R]]`, with R and r of this
    /// pose. Then `V_child = Uᵀ·V_parent` (3.8) and `F_parent = U·F_child`.
    pub fn u_matrix(&self) -> Matrix6<f64> {
        let r = self.rotation;
        let sr = skew(&self.translation) * r;
        let mut u = Matrix6::zeros();
        u.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        u.fixed_view_mut::<3, 3>(3, 0).copy_from(&sr);
        u.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        u
    }
}

/// `Rz(yaw)·Ry(pitch)·Rx(roll)` (Appendix A.1).
pub fn rotation_zyx(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(roll, pitch, yaw).matrix()
}

/// The skew (cross-product) matrix S(x), so that `S(x)·y = x × y`.
pub fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// Mass properties of one rigid body, expressed in the body's frame α (which need not be at the
/// centre of mass, thesis §3.2.2 remark).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// m (kg).
    pub mass: f64,
    /// r: the centre of mass in α (m).
    pub com: Vector3<f64>,
    /// Ic: the inertia matrix about the centre of mass, with α's axes (kg·m²).
    pub inertia_com: Matrix3<f64>,
}

impl Inertia {
    pub fn zero() -> Self {
        Inertia {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }

    /// The same body seen from a parent frame, given `pose` = this body frame's pose in the parent.
    /// The centroidal inertia rotates as `R·Ic·Rᵀ` (conventions, "URDF input").
    pub fn expressed_in_parent(&self, pose: &Pose) -> Inertia {
        Inertia {
            mass: self.mass,
            com: pose.rotation * self.com + pose.translation,
            inertia_com: pose.rotation * self.inertia_com * pose.rotation.transpose(),
        }
    }

    /// The inertia of two bodies welded together, both expressed in the same frame
    /// (parallel-axis theorem). Used to merge fixed joints.
    pub fn combined(&self, other: &Inertia) -> Inertia {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Inertia::zero();
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &Inertia| {
            let d = b.com - com;
            b.inertia_com + b.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Inertia {
            mass,
            com,
            inertia_com: shift(self) + shift(other),
        }
    }

    /// Zhu's 13-entry parameter vector θ in the order of the conventions:
    /// `[m, m·rx, m·ry, m·rz, m·rx², m·ry², m·rz², m·rx·ry − Ic12, m·rx·rz − Ic13,
    ///   m·ry·rz − Ic23, Ic11, Ic22, Ic33]` ((3.22), \[20\]).
    pub fn theta(&self) -> [f64; N_THETA] {
        let m = self.mass;
        let r = self.com;
        let ic = self.inertia_com;
        [
            m,
            m * r.x,
            m * r.y,
            m * r.z,
            m * r.x * r.x,
            m * r.y * r.y,
            m * r.z * r.z,
            m * r.x * r.y - ic[(0, 1)],
            m * r.x * r.z - ic[(0, 2)],
            m * r.y * r.z - ic[(1, 2)],
            ic[(0, 0)],
            ic[(1, 1)],
            ic[(2, 2)],
        ]
    }
}

/// Kind of a movable joint. URDF `continuous` is a revolute joint without limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Contributes `[0; a]·q̇` to the child twist.
    Revolute,
    /// Contributes `[a; 0]·q̇` to the child twist.
    Prismatic,
}

/// One movable joint between a parent body and the child body it drives.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// URDF joint name (the key of `eval`'s `joints` map).
    pub name: String,
    pub kind: JointKind,
    /// Pose of the joint frame (= child body frame at q = 0) in the parent body frame.
    pub origin: Pose,
    /// Unit joint axis, in the joint (child) frame.
    pub axis: Vector3<f64>,
    /// Position limits (lower, upper), when the URDF gives them.
    pub limits: Option<(f64, f64)>,
    /// Effort limit (N or N·m), when the URDF gives a positive one.
    pub effort_limit: Option<f64>,
    /// Velocity limit (m/s or rad/s), when the URDF gives a positive one.
    pub velocity_limit: Option<f64>,
}

impl Joint {
    /// Pose of the child body frame in the parent body frame at joint position `q`.
    pub fn pose(&self, q: f64) -> Pose {
        let motion = match self.kind {
            JointKind::Revolute => Pose {
                rotation: *Rotation3::new(self.axis * q).matrix(),
                translation: Vector3::zeros(),
            },
            JointKind::Prismatic => Pose {
                rotation: Matrix3::identity(),
                translation: self.axis * q,
            },
        };
        self.origin.compose(&motion)
    }

    /// The joint's motion subspace in the child frame: the `z` of (3.11) generalised to any axis.
    pub fn motion_axis(&self) -> nalgebra::Vector6<f64> {
        let a = self.axis;
        match self.kind {
            JointKind::Revolute => nalgebra::Vector6::new(0.0, 0.0, 0.0, a.x, a.y, a.z),
            JointKind::Prismatic => nalgebra::Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
        }
    }
}

/// A rigid body after fixed joints are merged into it.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// The URDF link whose frame is this body's frame.
    pub link: String,
    /// Mass properties in this body's frame, merged links included.
    pub inertia: Inertia,
    /// Links welded into this body by fixed joints (not including `link`).
    pub merged_links: Vec<String>,
}

/// Arm link B_i (i = 1..n): the joint that drives it, from B_(i−1), and its body.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmLink {
    pub joint: Joint,
    pub body: Body,
}

/// Spin sense of a rotor at positive thrust: the sign of q̇ in hover.
/// RotorS `turningDirection`: ccw = +1, cw = −1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpinDirection {
    Ccw,
    Cw,
}

impl SpinDirection {
    pub fn sign(self) -> f64 {
        match self {
            SpinDirection::Ccw => 1.0,
            SpinDirection::Cw => -1.0,
        }
    }
}

/// Rotor P_i: a revolute joint on the base and a spinning body, with its aerodynamics (3.28).
#[derive(Clone, Debug, PartialEq)]
pub struct Rotor {
    /// The rotor joint; its origin is in B0 and its axis is the thrust direction.
    pub joint: Joint,
    pub body: Body,
    /// kT = kT·ρ·D⁴ of (3.28) (N·s²): thrust `kT·q̇²` along the axis.
    pub k_thrust: f64,
    /// kQ = kQ·ρ·D⁵ of (3.28) (N·m·s²): drag torque `−kQ·sgn(q̇)·q̇²` about the axis.
    pub k_drag: f64,
    pub direction: SpinDirection,
    /// Maximum rotor speed (rad/s), when known.
    pub max_speed: Option<f64>,
    /// First-order motor time constants (s), speeding up and slowing down, when known.
    pub time_constant_up: Option<f64>,
    pub time_constant_down: Option<f64>,
}

impl Rotor {
    /// Thrust direction in B0 (unit vector).
    pub fn thrust_axis_in_base(&self) -> Vector3<f64> {
        self.joint.origin.rotation * self.joint.axis
    }
}

/// Where a named frame is attached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyRef {
    Base,
    /// Arm link B_(i+1) (0-based index into `Model::arm`).
    Arm(usize),
    /// Rotor P_(i+1) (0-based index into `Model::rotors`).
    Rotor(usize),
}

/// A URDF link frame that stays addressable after its body was merged (an `ee` frame, a camera).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub name: String,
    pub body: BodyRef,
    /// Pose of the frame in the body frame.
    pub pose: Pose,
}

/// The end-effector / held-object frame B(n+1), fixed to the last arm link (or to B0 when the
/// arm has no joints).
#[derive(Clone, Debug, PartialEq)]
pub struct EndEffector {
    /// URDF link whose frame is B(n+1).
    pub link: String,
    /// Pose of B(n+1) in B_n.
    pub pose: Pose,
    /// Mass properties of the held object in B(n+1): the URDF end-effector link's own inertia
    /// and anything welded to it. Zero when the URDF gives none (3.23).
    pub object: Inertia,
}

/// A validated multirotor-with-arm model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// URDF `<robot name>`.
    pub name: String,
    /// The file the model was read from, as given (a label: no path is opened through it).
    pub source: String,
    /// B0: the URDF root link's frame.
    pub base: Body,
    /// B1..Bn, from the base outwards.
    pub arm: Vec<ArmLink>,
    /// B(n+1).
    pub end_effector: EndEffector,
    /// P1..Pm.
    pub rotors: Vec<Rotor>,
    /// Every URDF link frame by name, for lookup after merging.
    pub frames: Vec<Frame>,
}

impl Model {
    /// n: number of arm joints.
    pub fn n_arm(&self) -> usize {
        self.arm.len()
    }

    /// m: number of rotors.
    pub fn n_rotors(&self) -> usize {
        self.rotors.len()
    }

    /// N_d = 6 + n + m degrees of freedom (§3.1.2).
    pub fn n_dof(&self) -> usize {
        6 + self.n_arm() + self.n_rotors()
    }

    /// N_b = n + m + 2 bodies (§3.1.2): base, arm links, object and rotors.
    pub fn n_bodies(&self) -> usize {
        self.n_arm() + self.n_rotors() + 2
    }

    /// Total mass of every body, held object included (kg).
    pub fn total_mass(&self) -> f64 {
        self.base.inertia.mass
            + self.arm.iter().map(|l| l.body.inertia.mass).sum::<f64>()
            + self.rotors.iter().map(|r| r.body.inertia.mass).sum::<f64>()
            + self.end_effector.object.mass
    }

    /// Every movable joint name: the arm joints in chain order, then the rotor joints.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.arm
            .iter()
            .map(|l| l.joint.name.as_str())
            .chain(self.rotors.iter().map(|r| r.joint.name.as_str()))
    }

    /// Thrust each rotor must give to hold the whole system in hover with thrust along +Z (N).
    pub fn hover_thrust_per_rotor(&self) -> f64 {
        self.total_mass() * GRAVITY / self.n_rotors().max(1) as f64
    }

    /// The rotor allocation matrix (6 × m): column i is the wrench at B0, in B0, per newton of
    /// thrust of rotor i: `[t; p × t − s·(kQ/kT)·t]`, with t the thrust axis, p the rotor
    /// position and s the spin sign in hover ((3.28) mapped through U (3.9), as in (3.31)).
    pub fn allocation_matrix(&self) -> nalgebra::DMatrix<f64> {
        let mut a = nalgebra::DMatrix::zeros(6, self.n_rotors());
        for (i, rotor) in self.rotors.iter().enumerate() {
            let t = rotor.thrust_axis_in_base();
            let p = rotor.joint.origin.translation;
            let moment = p.cross(&t) - rotor.direction.sign() * (rotor.k_drag / rotor.k_thrust) * t;
            a.fixed_view_mut::<3, 1>(0, i).copy_from(&t);
            a.fixed_view_mut::<3, 1>(3, i).copy_from(&moment);
        }
        a
    }

    /// Rank of the allocation matrix (4 for a conventional multirotor).
    pub fn allocation_rank(&self) -> usize {
        let a = self.allocation_matrix();
        if a.ncols() == 0 {
            return 0;
        }
        let svd = a.svd(false, false);
        let smax = svd.singular_values.max();
        svd.rank(1e-9 * smax.max(1e-300))
    }

    /// The base's inertia with the rotors welded on at q_p = 0: the single rigid UAV of
    /// chapters 6–7 (§6.1.2), for controllers and kernels that do not treat rotors as bodies.
    pub fn lumped_base_inertia(&self) -> Inertia {
        self.rotors.iter().fold(self.base.inertia, |acc, r| {
            acc.combined(&r.body.inertia.expressed_in_parent(&r.joint.origin))
        })
    }

    /// Looks up a named frame.
    pub fn frame(&self, name: &str) -> Option<&Frame> {
        self.frames.iter().find(|f| f.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combined_inertia_of_two_point_masses_is_the_dumbbell() {
        let a = Inertia {
            mass: 1.0,
            com: Vector3::new(1.0, 0.0, 0.0),
            inertia_com: Matrix3::zeros(),
        };
        let b = Inertia {
            com: Vector3::new(-1.0, 0.0, 0.0),
            ..a
        };
        let c = a.combined(&b);
        assert_eq!(c.mass, 2.0);
        assert!(c.com.norm() < 1e-15);
        assert!(
            (c.inertia_com - Matrix3::from_diagonal(&Vector3::new(0.0, 2.0, 2.0))).norm() < 1e-15
        );
    }

    #[test]
    fn rpy_matches_zyx_order() {
        let r = rotation_zyx(0.3, -0.2, 1.1);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), -0.2);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.1);
        assert!((r - (rz * ry * rx).matrix()).norm() < 1e-15);
    }

    #[test]
    fn u_maps_twists_like_the_relative_velocity_equation() {
        // (3.6)-(3.8): v_β = Rᵀ(v_γ + ω_γ × r), ω_β = Rᵀ ω_γ.
        let pose = Pose::from_xyz_rpy([0.1, -0.4, 0.25], [0.2, 0.7, -1.0]);
        let v = Vector3::new(0.3, -0.1, 0.5);
        let w = Vector3::new(-0.7, 0.2, 1.3);
        let twist = nalgebra::Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        let out = pose.u_matrix().transpose() * twist;
        let rt = pose.rotation.transpose();
        let v_expected = rt * (v + w.cross(&pose.translation));
        let w_expected = rt * w;
        assert!((out.fixed_rows::<3>(0) - v_expected).norm() < 1e-14);
        assert!((out.fixed_rows::<3>(3) - w_expected).norm() < 1e-14);
    }
}

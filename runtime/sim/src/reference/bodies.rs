//! The body list of the system in the order of the overall twist vector 𝒱_e (3.12):
//!
//! | index            | body                       | parent | driven by                 |
//! |------------------|----------------------------|--------|---------------------------|
//! | 0                | B0, the base               | —      | V_B0 (columns 0..6 of 𝒱)  |
//! | 1..=n            | B1..Bn, the arm links      | i − 1  | q̇_m,i (column 6 + i − 1)  |
//! | n + 1            | B(n+1), the held object    | n      | nothing (fixed to B_n)    |
//! | n + 2..n + 1 + m | P1..Pm, the rotors         | 0      | q̇_p,j (column 6 + n + j − 1) |
//!
//! (with n = 0 the object's parent is B0, index 0). A parent always has a smaller index than
//! its child, so a forward pass visits parents first and a reverse pass children first.

use aerovdc_model::{Inertia, Joint, Model, Pose};
use nalgebra::{DVector, Vector6};

/// What a body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// B0.
    Base,
    /// Arm link B_(i+1) (0-based index into `Model::arm`).
    Link(usize),
    /// B(n+1), the end-effector / held object.
    Object,
    /// Rotor P_(j+1) (0-based index into `Model::rotors`).
    Rotor(usize),
}

/// How a body's frame is attached to its parent's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attachment<'a> {
    /// B0: the floating base, no parent.
    Root,
    /// A movable joint; `index` is its position in `State::joint_positions` (arm joints first,
    /// then rotors), so its velocity is column `6 + index` of 𝒱 (3.10).
    Joint { joint: &'a Joint, index: usize },
    /// A constant pose in the parent (the object frame, `EndEffector::pose`).
    Fixed(Pose),
}

/// One body of the list (3.12).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodySpec<'a> {
    pub kind: BodyKind,
    /// Index of the parent body in the list; `None` for B0.
    pub parent: Option<usize>,
    pub attachment: Attachment<'a>,
    /// Mass properties in the body's own frame.
    pub inertia: Inertia,
}

impl BodySpec<'_> {
    /// Pose of this body's frame in its parent's frame at joint positions `q` (arm then rotors).
    /// Its `u_matrix()` is U of (3.9), `U_child^parent`. B0 gets the identity.
    pub fn pose_in_parent(&self, q: &DVector<f64>) -> Pose {
        match self.attachment {
            Attachment::Root => Pose::identity(),
            Attachment::Joint { joint, index } => joint.pose(q[index]),
            Attachment::Fixed(pose) => pose,
        }
    }

    /// The column of 𝒱 (3.10) whose joint drives this body relative to its parent
    /// (None for B0 and the object).
    pub fn velocity_column(&self) -> Option<usize> {
        match self.attachment {
            Attachment::Joint { index, .. } => Some(6 + index),
            _ => None,
        }
    }

    /// The joint motion axis s (the z, z′ of (3.11), any axis), in this body's frame.
    pub fn motion_axis(&self) -> Option<Vector6<f64>> {
        match self.attachment {
            Attachment::Joint { joint, .. } => Some(joint.motion_axis()),
            _ => None,
        }
    }
}

/// Index of the object B(n+1) in the body list.
pub fn object_index(model: &Model) -> usize {
    model.n_arm() + 1
}

/// Index of rotor P_(j+1) (0-based `j`) in the body list.
pub fn rotor_index(model: &Model, j: usize) -> usize {
    model.n_arm() + 2 + j
}

/// The N_b = n + m + 2 bodies in the order of (3.12).
pub fn bodies(model: &Model) -> Vec<BodySpec<'_>> {
    let n = model.n_arm();
    let mut list = Vec::with_capacity(model.n_bodies());
    list.push(BodySpec {
        kind: BodyKind::Base,
        parent: None,
        attachment: Attachment::Root,
        inertia: model.base.inertia,
    });
    for (i, link) in model.arm.iter().enumerate() {
        list.push(BodySpec {
            kind: BodyKind::Link(i),
            parent: Some(i),
            attachment: Attachment::Joint {
                joint: &link.joint,
                index: i,
            },
            inertia: link.body.inertia,
        });
    }
    list.push(BodySpec {
        kind: BodyKind::Object,
        parent: Some(n),
        attachment: Attachment::Fixed(model.end_effector.pose),
        inertia: model.end_effector.object,
    });
    for (j, rotor) in model.rotors.iter().enumerate() {
        list.push(BodySpec {
            kind: BodyKind::Rotor(j),
            parent: Some(0),
            attachment: Attachment::Joint {
                joint: &rotor.joint,
                index: n + j,
            },
            inertia: rotor.body.inertia,
        });
    }
    list
}

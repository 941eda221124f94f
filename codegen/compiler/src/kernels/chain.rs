//! The bodies of the model in the thesis order of (3.12) — B0, B1..Bn, B(n+1), P1..Pm — with
//! their symbolic poses in their parents, and the forward propagation of twists (3.11) and twist
//! rates (3.18) that every kernel shares.

use super::spatial::{motion_axis, Spatial, Transform};
use crate::model::{Inertia, Joint, Model};
use crate::sym::{section, var, Expr};

/// Input groups every kernel reads (the arguments of the generated functions).
pub mod inputs {
    /// Joint positions `[q_m; q_p]`, length n + m.
    pub const Q: &str = "q";
    /// Generalized velocity 𝒱 = `[V_B0; q̇_m; q̇_p]` (3.10), length N_d.
    pub const V: &str = "v";
    /// Its time derivative 𝒱̇ (3.17), length N_d.
    pub const A: &str = "a";
    /// Base Euler angles E = [roll, pitch, yaw].
    pub const EULER: &str = "euler";
    /// Poses of B1..Bn, B(n+1), P1..Pm in their parents, 12 per body (R row-major, then r): the
    /// output of the `transforms` kernel.
    pub const POSES: &str = "poses";
}

/// What kind of body, for section labels of the generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Base,
    Link,
    Object,
    Rotor,
}

/// One body with its symbolic attachment.
pub struct ChainBody<'m> {
    pub kind: Kind,
    pub name: String,
    pub parent: Option<usize>,
    /// Pose in the parent frame (constant for the object).
    pub transform: Option<Transform>,
    /// The driving joint and its column in 𝒱 (6 + j), if any.
    pub joint: Option<(&'m Joint, usize)>,
    pub inertia: Inertia,
}

impl ChainBody<'_> {
    /// Section label of this body's block in the generated code, e.g. `Link 'link_1'`.
    pub fn label(&self, phase: &str) -> String {
        let kind = match self.kind {
            Kind::Base => "Base",
            Kind::Link => "Link",
            Kind::Object => "Object",
            Kind::Rotor => "Rotor",
        };
        format!("{kind} '{}' ({phase})", self.name)
    }
}

/// The body list with symbolic joint transforms. With `with_rotors`, rotors are bodies P1..Pm
/// (chapters 3 and 8); without, they are lumped into the base (chapters 6–7) and the
/// generalized velocity is `[V_B0; q̇_m]` (6.1).
pub fn bodies(model: &Model, with_rotors: bool) -> Vec<ChainBody<'_>> {
    let n = model.n_arm();
    let mut out = vec![ChainBody {
        kind: Kind::Base,
        name: model.base.link.clone(),
        parent: None,
        transform: None,
        joint: None,
        inertia: if with_rotors {
            model.base.inertia
        } else {
            model.lumped_base_inertia()
        },
    }];
    section("Joint transforms U (3.9)");
    for (i, link) in model.arm.iter().enumerate() {
        out.push(ChainBody {
            kind: Kind::Link,
            name: link.body.link.clone(),
            parent: Some(i),
            transform: Some(Transform::joint(&link.joint, var(inputs::Q, i))),
            joint: Some((&link.joint, 6 + i)),
            inertia: link.body.inertia,
        });
    }
    out.push(ChainBody {
        kind: Kind::Object,
        name: model.end_effector.link.clone(),
        parent: Some(n),
        transform: Some(Transform::fixed(&model.end_effector.pose)),
        joint: None,
        inertia: model.end_effector.object,
    });
    if with_rotors {
        for (j, rotor) in model.rotors.iter().enumerate() {
            out.push(ChainBody {
                kind: Kind::Rotor,
                name: rotor.body.link.clone(),
                parent: Some(0),
                transform: Some(Transform::joint(&rotor.joint, var(inputs::Q, n + j))),
                joint: Some((&rotor.joint, 6 + n + j)),
                inertia: rotor.body.inertia,
            });
        }
    }
    out
}

/// `bodies` with every transform U (3.9) read from the [`inputs::POSES`] input (body k ≥ 1 is
/// slot k − 1 of the `transforms` kernel's output, for both chains: the lumped chain is a prefix
/// of the rotor chain) instead of computed from q (see [`super::spatial::Transform::given`]).
pub fn with_given_poses(mut bodies: Vec<ChainBody<'_>>) -> Vec<ChainBody<'_>> {
    for (k, b) in bodies.iter_mut().enumerate().skip(1) {
        b.transform = b
            .transform
            .as_ref()
            .map(|t| t.given(inputs::POSES, 12 * (k - 1)));
    }
    bodies
}

/// Forward propagation (3.11) of twists and (3.18) of twist rates:
/// `V_child = Uᵀ·V_parent + s·q̇`, `V̇_child = Uᵀ·V̇_parent + s·q̈ + crm(V_child)·s·q̇`.
/// `rate` of `None` skips the rates. `qd`/`qdd` give q̇ and q̈ of a 𝒱 column.
pub fn propagate(
    bodies: &[ChainBody],
    base_twist: Spatial,
    base_rate: Option<Spatial>,
    qd: &dyn Fn(usize) -> Expr,
    qdd: &dyn Fn(usize) -> Expr,
) -> (Vec<Spatial>, Vec<Spatial>) {
    let mut twists = vec![base_twist];
    let mut rates = vec![base_rate.unwrap_or_else(Spatial::zero)];
    for b in &bodies[1..] {
        section(b.label("forward"));
        let parent = b.parent.expect("only the base has no parent");
        let u = b
            .transform
            .as_ref()
            .expect("non-base bodies have a transform");
        let mut v = u.twist_to_child(&twists[parent]);
        let mut a = if base_rate.is_some() {
            u.twist_to_child(&rates[parent])
        } else {
            Spatial::zero()
        };
        if let Some((joint, col)) = b.joint {
            let s = motion_axis(joint);
            v = v.add(&s.scale(qd(col)));
            if base_rate.is_some() {
                a = a
                    .add(&s.scale(qdd(col)))
                    .add(&v.cross_motion(&s).scale(qd(col)));
            }
        }
        twists.push(v);
        rates.push(a);
    }
    (twists, rates)
}

/// The inputs most kernels read, with their standard documentation.
pub trait StandardInputs {
    /// `euler` (3): the base Euler angles.
    fn euler_input(self) -> Self;
    /// `q` (n + m): the joint positions, arm then rotors.
    fn joint_positions_input(self, model: &Model) -> Self;
}

impl StandardInputs for crate::kernel::Kernel {
    fn euler_input(self) -> Self {
        self.input(
            inputs::EULER,
            3,
            "base Euler angles [roll, pitch, yaw] (rad)",
        )
    }

    fn joint_positions_input(self, model: &Model) -> Self {
        self.input(
            inputs::Q,
            model.n_arm() + model.n_rotors(),
            "joint positions [q_m; q_p]",
        )
    }
}

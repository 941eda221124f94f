//! The two recursions of VDC around the local control laws (4.1): the forward propagation of
//! required motion (§4.2) and the backward propagation of required forces (§4.4).
//!
//! ## Required motion, (6.12)–(6.14), (8.2)–(8.3) and their time derivative
//!
//! `V_c^(r) = Uᵀ(q)·V_p^(r) + s·q̇^(r)` (no joint term for the object). Its time derivative, the
//! `𝒥_e·𝒱̇^(r) + 𝒥̇_e·𝒱^(r)` of (6.23)/(8.9), is
//! `V̇_c^(r) = Uᵀ·V̇_p^(r) + s·q̈^(r) + crm(V_c^(r))·s·q̇`, with the *measured* q̇ in the last term:
//! it comes from `dUᵀ/dt = −crm(s·q̇)·Uᵀ`, and 𝒥̇_e depends on q and q̇ only. (Feeding 𝒱^(r) and
//! 𝒱̇^(r) to the plain twist kernel would put q̇^(r) there instead, which is not the derivative.)
//! The `required_motion` kernels output what `regressor_products` reads, measured twists
//! included. They take the base Euler angles and add gravity as an upward acceleration of the
//! base, `V̇_B0^(r) + [g_B0; 0]`: since `Uᵀ·[g; 0] = [Rᵀ·g; 0]` (3.8) and the joint and crm terms
//! do not involve it, every body's rate comes out as `V̇_α^(r) + [g_α; 0]`, which is what the
//! regressor (3.22) reads (`M_α·[g_α; 0] = G_α`). The attitude and joint trigonometry behind
//! g_α is so computed once per cycle, not again in every regressor body.
//!
//! ## Required forces
//!
//! - Rotors lumped into the base (chapters 6–7), (6.18)–(6.19):
//!   `F_B(n+1)^(r) = F*_B(n+1)^(r)`, `F_Bi^(r) = F*_Bi^(r) + U_B(i+1)^Bi·F_B(i+1)^(r)`;
//!   outputs `F_B0 = F_B0^(r)` and `τ_m,i = zᵀ·F_Bi^(r)`.
//! - Rotors as bodies (chapter 8), (8.4)–(8.5): additionally `F_Pi^(r) = F*_Pi^(r) − F_Pi^aero`
//!   and `F_B0^(r) = F*_B0^(r) + U_B1^B0·F_B1^(r) + Σ U_Pi^B0·F_Pi^(r)`; outputs the rotor motor
//!   torques `τ_p,i = z′ᵀ·F_Pi^(r)` besides τ_m, and `F_B0^(r)`, which the constraint (8.6)
//!   makes zero (the controller can monitor it).
//!
//! The aerodynamic wrench (3.28) is computed inside from the rotor speeds the caller passes
//! (measured q̇_p or the required q̇_p^(r): the thesis leaves it to the implementation), with the
//! model's kT, kQ and rotor axes folded in as constants.
//!
//! The U of (6.18)/(8.4) are built from the body poses the caller passes, the output of the
//! `transforms` kernel (R, r of (3.9), computed once per cycle), not from q: no trigonometry is
//! left in the recursion ([`with_given_poses`]).

use super::chain::StandardInputs;
use super::chain::{bodies, inputs, propagate, with_given_poses, ChainBody};
use super::dynamics::rotor_aero_wrench;
use super::inverse_dynamics::{backward, generalized_force, gravity_in_base};
use super::regressor::names as body_names;
use super::spatial::{add, motion_axis, Spatial, V3};
use crate::kernel::Kernel;
use crate::model::Model;
use crate::sym::{section, var, Expr};

/// Input and output names of the required-wrench kernels.
pub mod names {
    /// Required net wrenches `F*_α^(r)` (4.1), 6 per body in the order of (3.12).
    pub const NET: &str = "f_star";
    /// Rotor speeds used for the aerodynamic wrench (3.28), m entries.
    pub const ROTOR_SPEED: &str = "rotor_speed";
    /// Output `[F_B0^(r); τ_m]` or `[F_B0^(r); τ_m; τ_p]`.
    pub const TAU: &str = "tau";
    /// Required generalized velocity 𝒱^(r) (6.7)/(8.1).
    pub const VR: &str = "vr";
    /// Its time derivative 𝒱̇^(r).
    pub const DVR: &str = "dvr";
}

/// Required twists `V_α^(r)` and their rates `V̇_α^(r)` of every body of `chain` from
/// 𝒱^(r) `vr`, 𝒱̇^(r) `dvr` and the measured 𝒱 `v` (module doc); `gravity` (g_B0), if given, is
/// added to the base rate's linear part and so reaches every body as `g_α`.
pub fn required_motion(
    chain: &[ChainBody],
    vr: &dyn Fn(usize) -> Expr,
    dvr: &dyn Fn(usize) -> Expr,
    v: &dyn Fn(usize) -> Expr,
    gravity: Option<V3>,
) -> (Vec<Spatial>, Vec<Spatial>) {
    let six = |f: &dyn Fn(usize) -> Expr| Spatial::from_slice(&(0..6).map(f).collect::<Vec<_>>());
    let (required, _) = propagate(chain, six(vr), None, vr, vr);
    let mut base_rate = six(dvr);
    if let Some(g) = gravity {
        base_rate.lin = add(&base_rate.lin, &g);
    }
    let mut rates = vec![base_rate];
    for (k, b) in chain.iter().enumerate().skip(1) {
        section(b.label("required rate (6.14), (8.3)"));
        let parent = b.parent.expect("non-base");
        let u = b.transform.as_ref().expect("non-base");
        let mut a = u.twist_to_child(&rates[parent]);
        if let Some((joint, col)) = b.joint {
            let s = motion_axis(joint);
            a = a
                .add(&s.scale(dvr(col)))
                .add(&required[k].cross_motion(&s).scale(v(col)));
        }
        rates.push(a);
    }
    (required, rates)
}

fn flat(xs: &[Spatial]) -> Vec<Expr> {
    xs.iter().flat_map(|s| s.to_vec()).collect()
}

fn required_motion_kernel(model: &Model, with_rotors: bool) -> Kernel {
    let chain = bodies(model, with_rotors);
    let n_dof = if with_rotors {
        model.n_dof()
    } else {
        6 + model.n_arm()
    };
    let v = |c| var(inputs::V, c);
    let vr = |c| var(names::VR, c);
    let dvr = |c| var(names::DVR, c);
    let six = |f: &dyn Fn(usize) -> Expr| Spatial::from_slice(&(0..6).map(f).collect::<Vec<_>>());
    let (twists, _) = propagate(&chain, six(&v), None, &v, &v);
    section("Base 'gravity'");
    let (required, rates) = required_motion(&chain, &vr, &dvr, &v, Some(gravity_in_base()));
    let (name, doc, velocity) = if with_rotors {
        (
            "required_motion_rotors",
            "Required motion of every body with the rotors as bodies (B0, B1..Bn, B(n+1), \
             P1..Pm): required twists (8.2)-(8.3), their time derivative 𝒥_e·d𝒱^(r)/dt + \
             d𝒥_e/dt·𝒱^(r) (8.9) with gravity [g_α; 0] added, and the measured twists (3.11); the \
             inputs of regressor_products and regressor_products_rotors.",
            "[V_B0; q̇_m; q̇_p] (3.10)",
        )
    } else {
        (
            "required_motion",
            "Required motion of every body with the rotors lumped into the base (B0, B1..Bn, \
             B(n+1)): required twists (6.12)-(6.14), their time derivative 𝒥_e·d𝒱^(r)/dt + \
             d𝒥_e/dt·𝒱^(r) (6.23) with gravity [g_α; 0] added, and the measured twists; the \
             inputs of regressor_products.",
            "[V_B0; q̇_m] (6.1)",
        )
    };
    Kernel::new(name, doc)
        .input(
            inputs::EULER,
            3,
            "base Euler angles [roll, pitch, yaw] (rad), for g_α",
        )
        .joint_positions_input(model)
        .input(
            inputs::V,
            n_dof,
            &format!("measured generalized velocity 𝒱 = {velocity}, V_B0 in B0"),
        )
        .input(
            names::VR,
            n_dof,
            &format!("required generalized velocity 𝒱^(r), layout {velocity}"),
        )
        .input(names::DVR, n_dof, "its time derivative d𝒱^(r)/dt")
        .output(
            body_names::TWISTS,
            flat(&twists),
            "measured twists V_α, 6 per body in the order of (3.12)",
        )
        .output(
            body_names::REQUIRED_TWISTS,
            flat(&required),
            "required twists V_α^(r), 6 per body",
        )
        .output(
            body_names::REQUIRED_RATES,
            flat(&rates),
            "required twist rates with gravity dV_α^(r)/dt + [g_α; 0], 6 per body",
        )
}

/// `required_motion`: rotors lumped (chapters 6–7).
pub fn motion_kernel(model: &Model) -> Kernel {
    required_motion_kernel(model, false)
}

/// `required_motion_rotors`: rotors as bodies (chapter 8).
pub fn rotor_motion_kernel(model: &Model) -> Kernel {
    required_motion_kernel(model, true)
}

/// The required interaction wrenches `F_α^(r)` of every body, (6.18) / (8.4): the net wrenches
/// `f_star` (one per body of `chain`), the rotors' minus `aero` (one per rotor, in order), moved
/// to the parents by U, children first.
pub fn required_interaction_wrenches(
    chain: &[ChainBody],
    mut f_star: Vec<Spatial>,
    aero: &[Spatial],
) -> Vec<Spatial> {
    let rotors = chain
        .iter()
        .enumerate()
        .filter(|(_, b)| b.kind == super::chain::Kind::Rotor);
    for ((k, b), fa) in rotors.zip(aero) {
        section(b.label("aerodynamics (3.28), (8.4)"));
        f_star[k] = Spatial {
            lin: super::spatial::sub(&f_star[k].lin, &fa.lin),
            ang: super::spatial::sub(&f_star[k].ang, &fa.ang),
        };
    }
    backward(chain, f_star)
}

/// The aerodynamic wrenches (3.28) of all rotors at the `rotor_speed` inputs.
pub fn aero_wrenches(model: &Model) -> Vec<Spatial> {
    (0..model.n_rotors())
        .map(|j| rotor_aero_wrench(model, j, var(names::ROTOR_SPEED, j)))
        .collect()
}

fn net_inputs(count: usize) -> Vec<Spatial> {
    (0..count)
        .map(|k| {
            Spatial::from_slice(
                &(0..6)
                    .map(|i| var(names::NET, 6 * k + i))
                    .collect::<Vec<_>>(),
            )
        })
        .collect()
}

/// The `poses` input of the required-wrench kernels: the `transforms` output of every body
/// B1..Bn, B(n+1), P1..Pm (both kernels take the whole array; the lumped one reads B1..B(n+1)).
fn poses_input(kernel: Kernel, model: &Model) -> Kernel {
    kernel.input(
        inputs::POSES,
        12 * (model.n_bodies() - 1),
        "poses of B1..Bn, B(n+1), P1..Pm in their parents, 12 per body (R row-major, then r): \
         the output of the transforms kernel",
    )
}

/// `required_wrench`: (6.18)–(6.19), rotors lumped into the base.
pub fn kernel(model: &Model) -> Kernel {
    let chain = with_given_poses(bodies(model, false));
    let count = chain.len();
    let f = required_interaction_wrenches(&chain, net_inputs(count), &[]);
    section("Control inputs (6.19)");
    let tau = generalized_force(&chain, &f, 6 + model.n_arm());
    poses_input(
        Kernel::new(
            "required_wrench",
            "Required force propagation of VDC with the rotors lumped into the base: backward \
             recursion (6.18) of the required net wrenches from the object to the base, control \
             inputs (6.19); U (3.9) from the given body poses.",
        ),
        model,
    )
    .input(
        names::NET,
        6 * count,
        "required net wrenches F*_α^(r) (4.1) of B0 (lumped), B1..Bn, B(n+1), 6 each, in α",
    )
    .output(
        names::TAU,
        tau,
        "[F_B0^(r) (required base wrench at B0 in B0); τ_m] (6.19)",
    )
}

/// `required_wrench_rotors`: (8.4)–(8.5), rotors as bodies.
pub fn rotor_kernel(model: &Model) -> Kernel {
    let chain = with_given_poses(bodies(model, true));
    let count = chain.len();
    let aero = aero_wrenches(model);
    let f = required_interaction_wrenches(&chain, net_inputs(count), &aero);
    section("Control inputs (8.5)");
    let tau = generalized_force(&chain, &f, model.n_dof());
    poses_input(
        Kernel::new(
            "required_wrench_rotors",
            "Required force propagation of VDC with the rotors as bodies: backward recursion \
             (8.4) with the aerodynamic wrenches (3.28), control inputs (8.5): arm torques τ_m \
             and rotor motor torques τ_p; F_B0^(r) is what the constraint (8.6) sets to zero; U \
             (3.9) from the given body poses.",
        ),
        model,
    )
    .input(
        names::NET,
        6 * count,
        "required net wrenches F*_α^(r) (4.1) of B0, B1..Bn, B(n+1), P1..Pm, 6 each, in α",
    )
    .input(
        names::ROTOR_SPEED,
        model.n_rotors(),
        "rotor speeds for the aerodynamic wrenches (3.28) (rad/s)",
    )
    .output(
        names::TAU,
        tau,
        "[F_B0^(r) (residual base wrench, zero under (8.6)); τ_m; τ_p] (8.4)-(8.5)",
    )
}

//! Rigid-body inverse dynamics of the whole system, rotors as bodies: the backward recursion
//! (3.23)–(3.32) after the forward propagation (3.11), (3.18). Outputs the generalized force
//! `[F_B0; τ_m; τ_p]` that realises 𝒱̇ — the quantity `aerovdc eval` and Pinocchio's `rnea`
//! return.
//!
//! Gravity enters as an upward acceleration of the base, `V̇_B0 + [g_B0; 0]`: since
//! `Uᵀ·[g; 0] = [Rᵀg; 0]`, every body then sees `V̇_α + [g_α; 0]`, and `M_α·[g_α; 0]` is its G_α.
//! Each body's net wrench uses the spatial form `F* = I·V̇ + crf(V)·I·V`, which equals
//! `M·V̇ + C(ω)·V` of (3.21) when the twist is the actual one.

use super::chain::StandardInputs;
use super::chain::{bodies, inputs, propagate, ChainBody};
use super::rotor_split;
use super::spatial::{add, cross, m3, mat_vec, motion_axis, scale, sub, v3, Spatial, V3};
use crate::kernel::Kernel;
use crate::model::{Inertia, Model, GRAVITY};
use crate::sym::{constant, section, var, Expr};
use nalgebra::Matrix3;

/// g_B0 = R_I_B0ᵀ·[0, 0, +g] in terms of the Euler angles (conventions: pointing up).
pub fn gravity_in_base() -> V3 {
    let (r, p) = (var(inputs::EULER, 0), var(inputs::EULER, 1));
    // Third row of R_I_B0 = Rz(ψ)·Ry(θ)·Rx(φ): [−sin θ, cos θ sin φ, cos θ cos φ].
    [
        -(p.sin()) * GRAVITY,
        p.cos() * r.sin() * GRAVITY,
        p.cos() * r.cos() * GRAVITY,
    ]
}

/// `F* = I·V̇ + crf(V)·I·V` with `I = [[m, −S(h)], [S(h), I_o]]`, h = m·r, I_o the inertia about
/// the frame origin.
pub fn net_wrench(inertia: &Inertia, v: &Spatial, a: &Spatial) -> Spatial {
    let m = constant(inertia.mass);
    let h = v3(&(inertia.com * inertia.mass));
    let r = inertia.com;
    let i_o: Matrix3<f64> =
        inertia.inertia_com + inertia.mass * (Matrix3::identity() * r.dot(&r) - r * r.transpose());
    let i_o = m3(&i_o);
    // Momentum I·V.
    let p_lin = sub(&scale(m, &v.lin), &cross(&h, &v.ang));
    let p_ang = add(&cross(&h, &v.lin), &mat_vec(&i_o, &v.ang));
    // I·V̇
    let ia_lin = sub(&scale(m, &a.lin), &cross(&h, &a.ang));
    let ia_ang = add(&cross(&h, &a.lin), &mat_vec(&i_o, &a.ang));
    // crf(V)·p = [ω × p_l; v × p_l + ω × p_a]
    Spatial {
        lin: add(&ia_lin, &cross(&v.ang, &p_lin)),
        ang: add(
            &add(&ia_ang, &cross(&v.lin, &p_lin)),
            &cross(&v.ang, &p_ang),
        ),
    }
}

/// Backward recursion (3.24), (3.26), (3.29) without aerodynamics, (3.31): each body's
/// interaction wrench is its net wrench plus its children's, moved by U.
pub fn backward(bodies: &[ChainBody], net: Vec<Spatial>) -> Vec<Spatial> {
    let mut f = net;
    for k in (1..bodies.len()).rev() {
        let b = &bodies[k];
        section(b.label("backward"));
        let parent = b.parent.expect("non-base");
        let moved = b
            .transform
            .as_ref()
            .expect("non-base")
            .wrench_to_parent(&f[k]);
        f[parent] = f[parent].add(&moved);
    }
    f
}

/// Joint efforts (3.32): `τ = sᵀ·F` at each driven body, after `F_B0`.
pub fn generalized_force(bodies: &[ChainBody], f: &[Spatial], n_dof: usize) -> Vec<Expr> {
    let mut out = vec![constant(0.0); n_dof];
    out[..6].copy_from_slice(&f[0].to_vec());
    for (k, b) in bodies.iter().enumerate() {
        if let Some((joint, col)) = b.joint {
            out[col] = motion_axis(joint).dot(&f[k]);
        }
    }
    out
}

/// The recursive Newton–Euler pass over the rotor-body chain for given symbolic base twist
/// and rate, joint rates `qd(col)` and accelerations `qdd(col)` (columns of 𝒱), with or
/// without gravity: the generalized force of (3.31)–(3.32).
pub fn rnea(
    model: &Model,
    base_v: Spatial,
    base_a: Spatial,
    qd: &dyn Fn(usize) -> Expr,
    qdd: &dyn Fn(usize) -> Expr,
    gravity: bool,
) -> Vec<Expr> {
    let bodies = bodies(model, true);
    let f = joint_wrenches(&bodies, base_v, base_a, qd, qdd, gravity);
    section("Generalized force (3.31)-(3.32)");
    generalized_force(&bodies, &f, model.n_dof())
}

/// The forward recursion (3.11), (3.18) of `bodies` from the base's twist and acceleration (with
/// gravity as a base acceleration, if asked), each body's net wrench (3.21), and the backward
/// recursion to the joint wrenches (3.23)–(3.30): what [`rnea`] and [`rnea_split`] share.
fn joint_wrenches(
    bodies: &[ChainBody],
    base_v: Spatial,
    mut base_a: Spatial,
    qd: &dyn Fn(usize) -> Expr,
    qdd: &dyn Fn(usize) -> Expr,
    gravity: bool,
) -> Vec<Spatial> {
    if gravity {
        section("Base 'gravity'");
        base_a.lin = add(&base_a.lin, &gravity_in_base());
    }
    let (twists, rates) = propagate(bodies, base_v, Some(base_a), qd, qdd);
    let net: Vec<Spatial> = bodies
        .iter()
        .enumerate()
        .map(|(k, b)| {
            section(b.label("net wrench (3.21)"));
            net_wrench(&b.inertia, &twists[k], &rates[k])
        })
        .collect();
    backward(bodies, net)
}

/// [`rnea`] with the rotors that [`rotor_split::split`] accepts taken out of the recursion: their
/// constant part is welded into the base and their angle enters only through the spin moment
/// (module doc of [`rotor_split`]). Equal to [`rnea`] (the parity tests pin it at 1e-12); rotors
/// that do not qualify stay bodies.
pub fn rnea_split(
    model: &Model,
    base_v: Spatial,
    base_a: Spatial,
    qd: &dyn Fn(usize) -> Expr,
    qdd: &dyn Fn(usize) -> Expr,
    gravity: bool,
) -> Vec<Expr> {
    let split = rotor_split::split_all(model);
    let n = model.n_arm();
    let mut bodies = bodies(model, true);
    bodies[0].inertia = rotor_split::lumped_base(model, &split);
    let first_rotor = n + 2;
    let mut keep = 0;
    bodies.retain(|_| {
        let k = keep;
        keep += 1;
        k < first_rotor || split[k - first_rotor].is_none()
    });
    // Gravity enters the base's linear acceleration only: its angular one is α_B0 as given.
    let (omega_b, alpha_b) = (base_v.ang, base_a.ang);
    let mut f = joint_wrenches(&bodies, base_v, base_a, qd, qdd, gravity);
    let mut spin_tau = Vec::new();
    let split_rotors: Vec<&rotor_split::SplitRotor> = split.iter().flatten().collect();
    if !split_rotors.is_empty() {
        section("Rotors (axial moments, rotor_split)");
        let col = |j: usize| 6 + n + j;
        let axial =
            rotor_split::axial_moments(&split_rotors, &omega_b, &|j| qd(col(j)), &|j| qdd(col(j)));
        f[0].ang = add(&f[0].ang, &axial);
    }
    for r in &split_rotors {
        let rotor = &model.rotors[r.index];
        section(format!("Rotor '{}' (spin moment)", rotor.body.link));
        let col = 6 + n + r.index;
        let q = var(inputs::Q, n + r.index);
        let (moment, tau) = r.spin_moment(&omega_b, &alpha_b, q, qd(col), qdd(col));
        f[0].ang = add(&f[0].ang, &moment);
        spin_tau.push((col, tau));
    }
    section("Generalized force (3.31)-(3.32)");
    let mut out = generalized_force(&bodies, &f, model.n_dof());
    for (col, tau) in spin_tau {
        out[col] = tau;
    }
    out
}

/// The base twist (or rate) as the first six entries of an input group.
pub fn base_spatial(group: &str) -> Spatial {
    Spatial::from_slice(&(0..6).map(|k| var(group, k)).collect::<Vec<_>>())
}

pub fn kernel(model: &Model) -> Kernel {
    let tau = rnea_split(
        model,
        base_spatial(inputs::V),
        base_spatial(inputs::A),
        &|c| var(inputs::V, c),
        &|c| var(inputs::A, c),
        true,
    );
    Kernel::new(
        "inverse_dynamics",
        "Rigid-body inverse dynamics, rotors as bodies, no aerodynamics: forward propagation \
         (3.11), (3.18); net wrenches (3.21); backward recursion (3.23)-(3.31); efforts (3.32).",
    )
    .euler_input()
    .joint_positions_input(model)
    .input(
        inputs::V,
        model.n_dof(),
        "generalized velocity [V_B0; q̇_m; q̇_p] (3.10), V_B0 in B0",
    )
    .input(inputs::A, model.n_dof(), "its time derivative (3.17)")
    .output(
        "tau",
        tau,
        "[F_B0 (wrench at B0 in B0); τ_m; τ_p] (3.31)-(3.32)",
    )
}

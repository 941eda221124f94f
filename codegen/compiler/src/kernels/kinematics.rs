//! Kinematic kernels: joint transforms U (3.9), twist and twist-rate propagation (3.11), (3.18),
//! (6.12), (8.2), the end-effector pose with its Jacobian 𝒥 (7.4), (8.14) and 𝒥̇, and the
//! Euler-rate matrix G (3.16) with G⁻¹ and Ġ.

use super::chain::StandardInputs;
use super::chain::{bodies, inputs, propagate, ChainBody};
use super::inverse_dynamics::base_spatial;
use super::spatial::{add, mat_vec, Spatial, Transform, M3, V3};
use crate::kernel::Kernel;
use crate::model::Model;
use crate::sym::{constant, section, time_derivatives, var, Expr, Var};

fn flat(m: &M3) -> Vec<Expr> {
    m.iter().flatten().copied().collect()
}

/// `transforms`: pose (R row-major, then r) of every body in its parent, for B1..Bn, B(n+1),
/// P1..Pm — the R and r of U (3.9).
pub fn transforms(model: &Model) -> Kernel {
    let bs = bodies(model, true);
    let mut out = Vec::new();
    for b in &bs[1..] {
        section(b.label("transform"));
        let t = b.transform.as_ref().expect("non-base");
        out.extend(flat(&t.rotation()));
        out.extend(t.translation());
    }
    Kernel::new(
        "transforms",
        "Joint transforms U (3.9): for each body B1..Bn, B(n+1), P1..Pm its orientation R \
         (row-major) and origin r in the parent frame, 12 numbers per body.",
    )
    .joint_positions_input(model)
    .output(inputs::POSES, out, "12 per body: R (row-major), r")
}

fn twist_kernel(model: &Model, with_rotors: bool) -> Kernel {
    let bs = bodies(model, with_rotors);
    let nv = if with_rotors {
        model.n_dof()
    } else {
        6 + model.n_arm()
    };
    let (v, a) = propagate(
        &bs,
        base_spatial(inputs::V),
        Some(base_spatial(inputs::A)),
        &|c| var(inputs::V, c),
        &|c| var(inputs::A, c),
    );
    let (name, which) = if with_rotors {
        ("twists", "B0, B1..Bn, B(n+1), P1..Pm (3.11), (3.18), (8.2)")
    } else {
        (
            "twists_lumped",
            "B0, B1..Bn, B(n+1), rotors lumped into B0 (6.12) and its rate",
        )
    };
    Kernel::new(
        name,
        &format!(
            "Twists V_α = Uᵀ·V_parent + s·q̇ and rates V̇_α = Uᵀ·V̇_parent + s·q̈ + crm(V_α)·s·q̇ of \
             {which}; the same kernel propagates required twists (feed 𝒱^(r), 𝒱̇^(r))."
        ),
    )
    .joint_positions_input(model)
    .input(inputs::V, nv, "generalized (required) velocity")
    .input(inputs::A, nv, "its time derivative")
    .output(
        "twists",
        v.iter().flat_map(|s| s.to_vec()).collect(),
        "6 per body, in each body's frame",
    )
    .output(
        "rates",
        a.iter().flat_map(|s| s.to_vec()).collect(),
        "6 per body",
    )
}

pub fn twists(model: &Model) -> Kernel {
    twist_kernel(model, true)
}

pub fn twists_lumped(model: &Model) -> Kernel {
    twist_kernel(model, false)
}

/// `R_I_B0 = Rz(ψ)·Ry(θ)·Rx(φ)` from the Euler-angle inputs.
pub fn base_rotation() -> M3 {
    let (r, p, y) = (
        var(inputs::EULER, 0),
        var(inputs::EULER, 1),
        var(inputs::EULER, 2),
    );
    let (cr, sr, cp, sp, cy, sy) = (r.cos(), r.sin(), p.cos(), p.sin(), y.cos(), y.sin());
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

fn mat_mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

/// The pose of B(n+1) in B0, composed along the arm.
fn end_effector_in_base(bs: &[ChainBody]) -> (M3, V3) {
    let object = bs
        .iter()
        .position(|b| b.kind == super::chain::Kind::Object)
        .expect("object");
    let mut chain = vec![object];
    while let Some(p) = bs[*chain.last().unwrap()].parent {
        if p == 0 {
            break;
        }
        chain.push(p);
    }
    let ident: M3 =
        std::array::from_fn(|i| std::array::from_fn(|j| constant(if i == j { 1.0 } else { 0.0 })));
    let (mut r, mut p) = (ident, [constant(0.0); 3]);
    for &k in chain.iter().rev() {
        let t: &Transform = bs[k].transform.as_ref().expect("non-base");
        p = add(&p, &mat_vec(&r, &t.translation()));
        r = mat_mul(&r, &t.rotation());
    }
    (r, p)
}

/// `end_effector`: ᴵP_B(n+1), R_I_B(n+1), 𝒥 of (7.4) (B(n+1)'s twist per unit generalized
/// velocity, in B(n+1), for 𝒱 = [V_B0; q̇_m]) and 𝒥̇ = d𝒥/dt, the latter by symbolic time
/// differentiation (q_i → q̇_i). The rotor columns of (8.14) are zero and omitted.
pub fn end_effector(model: &Model) -> Kernel {
    let n = model.n_arm();
    let nv = 6 + n;
    let bs = bodies(model, false);
    section("End-effector pose (3.2)-(3.3)");
    let (r_b, p_b) = end_effector_in_base(&bs);
    let r_ib = base_rotation();
    let base_p: V3 = std::array::from_fn(|k| var("position", k));
    let position = add(&base_p, &mat_vec(&r_ib, &p_b));
    let rotation = mat_mul(&r_ib, &r_b);
    // Column k of 𝒥: the end-effector twist when 𝒱 = e_k.
    let object = n + 1;
    let mut jac = vec![constant(0.0); 6 * nv];
    for k in 0..nv {
        section(format!("Jacobian column {k} (7.4)"));
        let unit = |c: usize| constant(if c == k { 1.0 } else { 0.0 });
        let base_v = Spatial::from_slice(&(0..6).map(unit).collect::<Vec<_>>());
        let (tw, _) = propagate(&bs, base_v, None, &unit, &unit);
        for (row, x) in tw[object].to_vec().into_iter().enumerate() {
            jac[row * nv + k] = x;
        }
    }
    section("Jacobian rate");
    let rate = |v: &Var| (v.group == inputs::Q).then(|| var(inputs::V, 6 + v.index));
    let jac_dot = time_derivatives(&jac, &rate);
    Kernel::new(
        "end_effector",
        "End-effector frame B(n+1): position in I, orientation R_I_B(n+1) (row-major), Jacobian 𝒥 \
         of (7.4)/(8.14) (6 × (6+n), row-major, twist in B(n+1)) and its time derivative.",
    )
    .input("position", 3, "base position ᴵP_B0 (m)")
    .euler_input()
    .joint_positions_input(model)
    .input(inputs::V, nv, "[V_B0; q̇_m] (6.1), for 𝒥̇")
    .output("position_out", position.to_vec(), "ᴵP_B(n+1)")
    .output("rotation", flat(&rotation), "R_I_B(n+1), row-major")
    .output("jacobian", jac, "𝒥, 6 × (6+n), row-major")
    .output("jacobian_dot", jac_dot, "𝒥̇, 6 × (6+n), row-major")
}

/// `euler_rates`: G(E) of (3.16) with ω_B0 = G·Ė, its inverse (which exists for |pitch| < π/2)
/// and Ġ by symbolic time differentiation.
pub fn euler_rates(_model: &Model) -> Kernel {
    section("Euler-rate matrix G (3.16)");
    let (r, p) = (var(inputs::EULER, 0), var(inputs::EULER, 1));
    let (cr, sr, cp, sp) = (r.cos(), r.sin(), p.cos(), p.sin());
    let zero = constant(0.0);
    let one = constant(1.0);
    let g = vec![one, zero, -sp, zero, cr, cp * sr, zero, -sr, cr * cp];
    // G⁻¹ = [[1, sφ·tθ, cφ·tθ], [0, cφ, −sφ], [0, sφ/cθ, cφ/cθ]].
    let tp = sp / cp;
    let g_inv = vec![one, sr * tp, cr * tp, zero, cr, -sr, zero, sr / cp, cr / cp];
    let rate = |v: &Var| (v.group == inputs::EULER).then(|| var("euler_dot", v.index));
    let g_dot = time_derivatives(&g, &rate);
    Kernel::new(
        "euler_rates",
        "G(E) of (3.16) (ω_B0 = G·Ė), G⁻¹ and Ġ, each 3 × 3 row-major. G⁻¹ is singular at pitch ±π/2.",
    )
    .input(inputs::EULER, 3, "Euler angles [roll, pitch, yaw] (rad)")
    .input("euler_dot", 3, "their rates (rad/s)")
    .output("g", g, "G")
    .output("g_inv", g_inv, "G⁻¹")
    .output("g_dot", g_dot, "Ġ")
}

/// `allocation`: the rotor allocation matrix (6 × m, row-major), the wrench at B0 per newton of
/// each rotor's thrust (see [`Model::allocation_matrix`]); constant, so it compiles to literals.
pub fn allocation(model: &Model) -> Kernel {
    section("Rotor allocation");
    let a = model.allocation_matrix();
    let out = (0..6)
        .flat_map(|r| (0..model.n_rotors()).map(move |c| (r, c)))
        .map(|(r, c)| constant(a[(r, c)]))
        .collect();
    Kernel::new(
        "allocation",
        "Rotor allocation matrix: column i is the wrench [t; p × t − s·(kQ/kT)·t] at B0 per newton \
         of thrust of rotor i ((3.28) moved by U (3.9)).",
    )
    .output("allocation", out, "6 × m, row-major")
}

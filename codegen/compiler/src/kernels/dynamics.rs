//! The plant's equations of motion (3.36)–(3.37): `𝓜·𝒱̇ + 𝒞·𝒱 + 𝒢 = [F_B0; τ_m; τ_p]`.
//!
//! - `mass_matrix_by_columns`: 𝓜 = 𝒥_eᵀ·𝓜_e·𝒥_e, column k being the inverse dynamics of a
//!   unit acceleration 𝒱̇ = e_k at rest without gravity (the symbolic engine folds the unit
//!   vector). The generated `mass_matrix` is [`super::crba::mass_matrix`]; this one is the
//!   straightforward construction its tests compare against.
//! - `bias_forces`: 𝒞·𝒱 + 𝒢 = inverse dynamics at 𝒱̇ = 0 (rigid part, no aerodynamics), by
//!   [`super::inverse_dynamics::rnea_split`].
//! - `rotor_aero_forces`: the generalized force of the rotor aerodynamics (3.28) — the
//!   `−𝒞^aero·𝒱` term of (3.37) — so that `𝓜·𝒱̇ = τ + aero − bias`.

use super::chain::inputs;
use super::chain::StandardInputs;
use super::inverse_dynamics::{base_spatial, rnea, rnea_split};
use super::spatial::{v3, Spatial, Transform};
use crate::kernel::Kernel;
use crate::model::Model;
use crate::sym::{constant, section, var, Expr};

pub fn mass_matrix_by_columns(model: &Model) -> Kernel {
    let nd = model.n_dof();
    let zero = |_: usize| constant(0.0);
    let mut m = vec![constant(0.0); nd * nd];
    for k in 0..nd {
        section(format!("Mass matrix column {k}"));
        let unit = |c: usize| constant(if c == k { 1.0 } else { 0.0 });
        let base_a = Spatial::from_slice(&(0..6).map(unit).collect::<Vec<_>>());
        let col = rnea(model, Spatial::zero(), base_a, &zero, &unit, false);
        for r in k..nd {
            m[r * nd + k] = col[r];
            m[k * nd + r] = col[r];
        }
    }
    Kernel::new(
        "mass_matrix",
        "Generalized mass matrix 𝓜 = 𝒥_eᵀ𝓜_e𝒥_e of (3.37), rotors as bodies, row-major N_d × N_d.",
    )
    .joint_positions_input(model)
    .output("mass", m, "𝓜, row-major, symmetric positive definite")
}

pub fn bias_forces(model: &Model) -> Kernel {
    let zero = |_: usize| constant(0.0);
    let bias = rnea_split(
        model,
        base_spatial(inputs::V),
        Spatial::zero(),
        &|c| var(inputs::V, c),
        &zero,
        true,
    );
    Kernel::new(
        "bias_forces",
        "Bias 𝒞·𝒱 + 𝒢 of (3.36)-(3.37) without aerodynamics: inverse dynamics at zero acceleration.",
    )
    .euler_input()
    .joint_positions_input(model)
    .input(inputs::V, model.n_dof(), "generalized velocity [V_B0; q̇_m; q̇_p] (3.10)")
    .output("bias", bias, "𝒞·𝒱 + 𝒢, length N_d")
    .batched()
}

/// The aerodynamic wrench (3.28) of rotor j on its rotor body at P_j: thrust `kT·q̇²` along the
/// axis and drag torque `−kQ·q̇·|q̇|` about it.
pub fn rotor_aero_wrench(model: &Model, j: usize, qd: Expr) -> Spatial {
    let rotor = &model.rotors[j];
    let a = v3(&rotor.joint.axis);
    let thrust = constant(rotor.k_thrust) * qd * qd;
    let drag = -(constant(rotor.k_drag) * qd * qd.abs());
    Spatial {
        lin: a.map(|x| x * thrust),
        ang: a.map(|x| x * drag),
    }
}

pub fn rotor_aero_forces(model: &Model) -> Kernel {
    let n = model.n_arm();
    let nd = model.n_dof();
    let mut out = vec![constant(0.0); nd];
    let mut base = Spatial::zero();
    for (j, rotor) in model.rotors.iter().enumerate() {
        section(format!("Rotor '{}' (aerodynamics (3.28))", rotor.body.link));
        let qd = var(inputs::V, 6 + n + j);
        let w = rotor_aero_wrench(model, j, qd);
        let u = Transform::joint(&rotor.joint, var(inputs::Q, n + j));
        base = base.add(&u.wrench_to_parent(&w));
        // τ_p picks the axial moment, which is the same in every rotation about the axis.
        out[6 + n + j] = super::spatial::dot(&v3(&rotor.joint.axis), &w.ang);
    }
    section("Generalized force (3.31)-(3.32)");
    out[..6].copy_from_slice(&base.to_vec());
    Kernel::new(
        "rotor_aero_forces",
        "Generalized force of the rotor aerodynamic wrenches (3.28) moved to B0 by U (3.31) and \
         projected on the rotor axes (3.32): the −𝒞^aero·𝒱 term of (3.37).",
    )
    .joint_positions_input(model)
    .input(
        inputs::V,
        nd,
        "generalized velocity [V_B0; q̇_m; q̇_p] (3.10)",
    )
    .output("aero", out, "generalized aerodynamic force, length N_d")
    .batched()
}

//! Forward dynamics of §3.2.5: `𝓜·𝒱̇ + 𝒞·𝒱 + 𝒢 = [F_B0; τ_m; τ_p]` (3.36) with
//! `𝓜 = 𝒥_eᵀ·𝓜_e·𝒥_e` (3.37), solved for 𝒱̇ by Cholesky.
//!
//! The bias `𝒞·𝒱 + 𝒢` (aerodynamics included when asked, the −𝒞^aero of (3.37)) is the inverse
//! dynamics at zero acceleration.

use super::bodies::bodies;
use super::error::ReferenceError;
use super::inverse_dynamics::inverse_dynamics;
use super::kinematics::generalized_jacobian;
use super::rigid_body::mass_matrix;
use crate::State;
use aerovdc_model::Model;
use nalgebra::{DMatrix, DVector};

/// The stacked body inertia `𝓜_e = diag(M_B0, …, M_B(n+1), M_P1, …, M_Pm)` of (3.35).
pub fn stacked_mass_matrix(model: &Model) -> DMatrix<f64> {
    let list = bodies(model);
    let mut me = DMatrix::zeros(6 * list.len(), 6 * list.len());
    for (k, b) in list.iter().enumerate() {
        me.view_mut((6 * k, 6 * k), (6, 6))
            .copy_from(&mass_matrix(&b.inertia));
    }
    me
}

/// The generalized mass matrix `𝓜 = 𝒥_eᵀ·𝓜_e·𝒥_e` of (3.37), N_d × N_d, symmetrised.
pub fn generalized_mass_matrix(model: &Model, joint_positions: &DVector<f64>) -> DMatrix<f64> {
    let j = generalized_jacobian(model, joint_positions);
    let m = j.transpose() * stacked_mass_matrix(model) * &j;
    (&m + m.transpose()) * 0.5
}

/// `𝒞·𝒱 + 𝒢` of (3.36)–(3.37): inverse dynamics at 𝒱̇ = 0 (rotor aerodynamics included when
/// `aero`).
///
/// # Panics
/// If `state` does not have the model's sizes.
pub fn bias_forces(model: &Model, state: &State, aero: bool) -> DVector<f64> {
    inverse_dynamics(model, state, &DVector::zeros(model.n_dof()), aero)
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), ReferenceError> {
    if got == expected {
        Ok(())
    } else {
        Err(ReferenceError::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}

fn check_finite<'a>(
    what: &'static str,
    mut values: impl Iterator<Item = &'a f64>,
) -> Result<(), ReferenceError> {
    if values.all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ReferenceError::NonFinite { what })
    }
}

/// Forward dynamics: solves (3.36) `𝓜·𝒱̇ = Q − (𝒞·𝒱 + 𝒢)` for 𝒱̇ = `[V̇_B0; q̈_m; q̈_p]`, where
/// `generalized_force` Q = `[external base wrench at B0 in B0; τ_m; τ_p]` (zero base wrench in free
/// flight). Returns an error, never panics, on wrong sizes, non-finite input or a mass matrix
/// that is not positive definite.
pub fn forward_dynamics(
    model: &Model,
    state: &State,
    generalized_force: &DVector<f64>,
    aero: bool,
) -> Result<DVector<f64>, ReferenceError> {
    let nd = model.n_dof();
    let nj = model.n_arm() + model.n_rotors();
    check_len("generalized force", generalized_force.len(), nd)?;
    check_len("velocity", state.velocity.len(), nd)?;
    check_len("joint positions", state.joint_positions.len(), nj)?;
    check_finite("generalized force", generalized_force.iter())?;
    check_finite("velocity", state.velocity.iter())?;
    check_finite("joint positions", state.joint_positions.iter())?;
    check_finite("base position", state.base_position.iter())?;
    check_finite("base Euler angles", state.base_euler.iter())?;

    let m = generalized_mass_matrix(model, &state.joint_positions);
    check_finite("generalized mass matrix", m.iter())?;
    let bias = bias_forces(model, state, aero);
    check_finite("bias forces", bias.iter())?;
    let chol = m
        .cholesky()
        .ok_or(ReferenceError::MassMatrixNotPositiveDefinite)?;
    let acc = chol.solve(&(generalized_force - bias));
    check_finite("acceleration", acc.iter())?;
    Ok(acc)
}

//! Reference twins of the VDC kernels (chapters 4, 6 and 8), written plainly with the
//! reference's own matrices so that they are an independent route to the same numbers:
//!
//! - required motion: `𝒱_e^(r) = 𝒥_e·𝒱^(r)` (6.14)/(8.3) and `𝒱̇_e^(r) = 𝒥_e·𝒱̇^(r) + 𝒥̇_e·𝒱^(r)`
//!   (the time derivative; 𝒥̇_e uses the measured q̇), with the measured `𝒱_e = 𝒥_e·𝒱`;
//! - per-body products `Y_α·θ̂_α` (4.2) and `Y_αᵀ·s_α` (4.3) with the hand-typed regressor of
//!   [`super::rigid_body::regressor`];
//! - the required-force recursion (6.18)–(6.19) and (8.4)–(8.5) with the U matrices of given
//!   poses in the parents (those of [`super::kinematics::poses_in_parent`]);
//! - the constraint matrices (6.26) and (8.11) by their matrix formulas,
//!   `𝒜 = 𝓤_B0·M̂_e·𝒥_e`, `ℬ = 𝓤_P^B0·𝓕_p^aero − 𝓤_B0·[M̂_e𝒥̇_e𝒱^(r) + Ĉ_e𝒥_e𝒱^(r) + Ĝ_e +
//!   𝒦_e𝒥_e(𝒱^(r) − 𝒱)]`, all six rows (the caller selects rows; 𝓛 keeps rows 0 and 1).
//!
//! M̂_α, Ĉ_α and Ĝ_α of an estimate θ̂_α (any 13-vector, not necessarily physical) are read off
//! the regressor: `M̂·x = Y(0, 0, x, 0)·θ̂`, `Ĉ(ω)·u = Y(ω, u, 0, 0)·θ̂`, `Ĝ = Y(0, 0, 0, g)·θ̂`.
//!
//! [`Chain::Lumped`] is the chain B0, B1..Bn, B(n+1) with 𝒱 = [V_B0; q̇_m] (6.1);
//! [`Chain::Rotors`] adds P1..Pm with 𝒱 = [V_B0; q̇_m; q̇_p] (3.10). Body lists are in the order
//! of (3.12).

use super::bodies::{bodies, BodyKind};
use super::inverse_dynamics::rotor_aero_wrench;
use super::kinematics::{generalized_jacobian, generalized_jacobian_dot, poses_in_base};
use super::rigid_body::{regressor, Regressor};
use crate::State;
use aerovdc_model::{Model, Pose, N_THETA};
use nalgebra::{DMatrix, DVector, Matrix6, SVector, Vector3, Vector6};

/// Which body chain: rotors lumped into the base (chapters 6–7) or rotors as bodies (chapter 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Chain {
    Lumped,
    Rotors,
}

impl Chain {
    /// Number of bodies: n + 2, or n + 2 + m.
    pub fn n_bodies(self, model: &Model) -> usize {
        match self {
            Chain::Lumped => model.n_arm() + 2,
            Chain::Rotors => model.n_bodies(),
        }
    }

    /// Length of 𝒱: n + 6, or N_d.
    pub fn n_dof(self, model: &Model) -> usize {
        match self {
            Chain::Lumped => model.n_arm() + 6,
            Chain::Rotors => model.n_dof(),
        }
    }
}

fn ang(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(3).into_owned()
}

/// `velocity` (of the chain's length) padded with zeros to N_d.
fn padded(model: &Model, velocity: &DVector<f64>) -> DVector<f64> {
    let mut out = DVector::zeros(model.n_dof());
    out.rows_mut(0, velocity.len()).copy_from(velocity);
    out
}

/// 𝒥_e and 𝒥̇_e of the chain (6.3)/(3.14), from `q` = [q_m; q_p] and the measured 𝒱.
pub fn jacobians(
    model: &Model,
    chain: Chain,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (rows, cols) = (6 * chain.n_bodies(model), chain.n_dof(model));
    let j = generalized_jacobian(model, q);
    let jd = generalized_jacobian_dot(model, q, &padded(model, v));
    (
        j.view((0, 0), (rows, cols)).into_owned(),
        jd.view((0, 0), (rows, cols)).into_owned(),
    )
}

fn split(x: &DVector<f64>) -> Vec<Vector6<f64>> {
    (0..x.len() / 6)
        .map(|k| x.fixed_rows::<6>(6 * k).into_owned())
        .collect()
}

/// Per-body twists `𝒥_e·x` (measured for x = 𝒱, required (6.14)/(8.3) for x = 𝒱^(r)).
pub fn body_twists(
    model: &Model,
    chain: Chain,
    q: &DVector<f64>,
    x: &DVector<f64>,
) -> Vec<Vector6<f64>> {
    let (j, _) = jacobians(model, chain, q, x);
    split(&(j * x))
}

/// Per-body required twist rates `𝒥_e·𝒱̇^(r) + 𝒥̇_e(q, q̇)·𝒱^(r)`, the time derivative of (6.14).
pub fn required_twist_rates(
    model: &Model,
    chain: Chain,
    q: &DVector<f64>,
    v: &DVector<f64>,
    vr: &DVector<f64>,
    dvr: &DVector<f64>,
) -> Vec<Vector6<f64>> {
    let (j, jd) = jacobians(model, chain, q, v);
    split(&(j * dvr + jd * vr))
}

/// `Y·θ̂` (4.2) of one body.
pub fn regressor_product(
    omega: &Vector3<f64>,
    v_r: &Vector6<f64>,
    v_r_dot: &Vector6<f64>,
    g_alpha: &Vector3<f64>,
    theta: &[f64; N_THETA],
) -> Vector6<f64> {
    regressor(omega, v_r, v_r_dot, g_alpha) * SVector::<f64, N_THETA>::from_column_slice(theta)
}

/// `Yᵀ·s` (4.3) of one body, `s = V^(r) − V`.
pub fn regressor_transpose_product(
    omega: &Vector3<f64>,
    v_r: &Vector6<f64>,
    v_r_dot: &Vector6<f64>,
    g_alpha: &Vector3<f64>,
    s: &Vector6<f64>,
) -> SVector<f64, N_THETA> {
    let y: Regressor = regressor(omega, v_r, v_r_dot, g_alpha);
    y.transpose() * s
}

/// M̂ of an estimate θ̂, column by column: `M̂·e_k = Y(0, 0, e_k, 0)·θ̂`.
pub fn mass_matrix_of_theta(theta: &[f64; N_THETA]) -> Matrix6<f64> {
    let z3 = Vector3::zeros();
    let z6 = Vector6::zeros();
    Matrix6::from_fn(|i, k| {
        let e = Vector6::from_fn(|r, _| if r == k { 1.0 } else { 0.0 });
        regressor_product(&z3, &z6, &e, &z3, theta)[i]
    })
}

/// The required interaction wrenches and control inputs: (6.18)–(6.19) for
/// [`Chain::Lumped`] (`[F_B0^(r); τ_m]`), (8.4)–(8.5) for [`Chain::Rotors`]
/// (`[F_B0^(r); τ_m; τ_p]`, rotor wrenches minus the aerodynamic wrench at `rotor_speed`).
/// `poses` holds every body's pose in its parent in the order of (3.12) (B0's is not read), as
/// [`super::kinematics::poses_in_parent`] returns them.
///
/// # Panics
/// If `f_star` or `poses` has fewer entries than the chain has bodies.
pub fn required_wrench_recursion(
    model: &Model,
    chain: Chain,
    poses: &[Pose],
    f_star: &[Vector6<f64>],
    rotor_speed: &DVector<f64>,
) -> DVector<f64> {
    let list = bodies(model);
    let nb = chain.n_bodies(model);
    let mut f: Vec<Vector6<f64>> = f_star[..nb].to_vec();
    for k in (0..nb).rev() {
        let b = &list[k];
        if let BodyKind::Rotor(j) = b.kind {
            f[k] -= rotor_aero_wrench(&model.rotors[j], rotor_speed[j]);
        }
        if let Some(p) = b.parent {
            let moved = poses[k].u_matrix() * f[k];
            f[p] += moved;
        }
    }
    let mut out = DVector::zeros(chain.n_dof(model));
    out.fixed_rows_mut::<6>(0).copy_from(&f[0]);
    for (k, b) in list.iter().enumerate().take(nb) {
        if let (Some(s), Some(col)) = (b.motion_axis(), b.velocity_column()) {
            out[col] = s.dot(&f[k]);
        }
    }
    out
}

/// 𝓤_B0 of (6.21)/(8.7): `[I, U_B1^B0, …, U_B(n+1)^B0 (, U_P1^B0, …)]`, 6 × 6·N_b.
pub fn base_transformation(model: &Model, chain: Chain, q: &DVector<f64>) -> DMatrix<f64> {
    let nb = chain.n_bodies(model);
    let poses = poses_in_base(model, q);
    let mut u = DMatrix::zeros(6, 6 * nb);
    for (k, pose) in poses.iter().enumerate().take(nb) {
        u.view_mut((0, 6 * k), (6, 6)).copy_from(&pose.u_matrix());
    }
    u
}

/// `(𝒜, ℬ)` of (6.26) / (8.11), all six rows of F_B0^(r): `𝒜·𝒱̇^(r) − ℬ = F_B0^(r)`.
/// `state` gives q, the Euler angles (for g_α) and the measured 𝒱 (its first
/// `chain.n_dof(model)` entries are read); `theta` and `gains` (diagonal K_α) hold one entry per
/// body of the chain; `rotor_speed` feeds (3.28) for [`Chain::Rotors`].
pub fn constraint_matrices(
    model: &Model,
    chain: Chain,
    state: &State,
    vr: &DVector<f64>,
    theta: &[[f64; N_THETA]],
    gains: &[Vector6<f64>],
    rotor_speed: &DVector<f64>,
) -> (DMatrix<f64>, DVector<f64>) {
    let nb = chain.n_bodies(model);
    let nd = chain.n_dof(model);
    let q = &state.joint_positions;
    let v = state.velocity.rows(0, nd).into_owned();
    let (j, jd) = jacobians(model, chain, q, &v);
    let g = super::kinematics::gravity_in_bodies(model, state);
    let twists = split(&(&j * &v));
    let required = split(&(&j * vr));
    let jd_vr = split(&(&jd * vr));

    let mut m_e = DMatrix::zeros(6 * nb, 6 * nb);
    let mut rest = DVector::zeros(6 * nb);
    let z3 = Vector3::zeros();
    let z6 = Vector6::zeros();
    for k in 0..nb {
        let m = mass_matrix_of_theta(&theta[k]);
        m_e.view_mut((6 * k, 6 * k), (6, 6)).copy_from(&m);
        let coriolis = regressor_product(&ang(&twists[k]), &required[k], &z6, &z3, &theta[k]);
        let gravity = regressor_product(&z3, &z6, &z6, &g[k], &theta[k]);
        let feedback = gains[k].component_mul(&(required[k] - twists[k]));
        let r = m * jd_vr[k] + coriolis + gravity + feedback;
        rest.fixed_rows_mut::<6>(6 * k).copy_from(&r);
    }
    let u = base_transformation(model, chain, q);
    let a = &u * &m_e * &j;
    let mut b = -(&u * rest);
    if chain == Chain::Rotors {
        let list = bodies(model);
        let poses = poses_in_base(model, q);
        for (k, body) in list.iter().enumerate() {
            if let BodyKind::Rotor(jr) = body.kind {
                let aero =
                    poses[k].u_matrix() * rotor_aero_wrench(&model.rotors[jr], rotor_speed[jr]);
                b += DVector::from_column_slice(aero.as_slice());
            }
        }
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::rigid_body::{mass_matrix, theta};
    use aerovdc_model::Inertia;
    use nalgebra::Matrix3;

    #[test]
    fn mass_matrix_of_true_theta_is_the_mass_matrix() {
        let b = Inertia {
            mass: 1.7,
            com: Vector3::new(0.12, -0.31, 0.07),
            inertia_com: Matrix3::new(0.05, 0.004, -0.002, 0.004, 0.07, 0.003, -0.002, 0.003, 0.09),
        };
        let t: [f64; N_THETA] = theta(&b).into();
        let m = mass_matrix_of_theta(&t);
        assert!((m - mass_matrix(&b)).norm() < 1e-14);
    }
}

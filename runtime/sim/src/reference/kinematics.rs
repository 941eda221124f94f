//! Velocity analysis of §3.1.3: the U matrices (3.9), forward twist propagation (3.11), the
//! generalized Jacobian 𝒥_e (3.13)–(3.14), its time derivative and the twist rates (3.18),
//! the bodies' poses and orientations in the inertial frame, and the end-effector pose
//! (3.2)–(3.3).
//!
//! Every twist `V_α = [v; ω]` is expressed in α; its rate `V̇_α` is the component-by-component
//! time derivative of that body-frame vector (conventions, "Frames").

use super::bodies::{bodies, object_index};
use aerovdc_model::{skew, Model, Pose, GRAVITY};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

/// The motion cross-product matrix in linear-first ordering:
/// `crm([v; ω]) = [[S(ω), S(v)], [0, S(ω)]]`, so that `crm(V)·W` is the derivative of W carried
/// by a frame moving with twist V.
pub fn crm(v: &Vector6<f64>) -> Matrix6<f64> {
    let sv = skew(&v.fixed_rows::<3>(0).into_owned());
    let sw = skew(&v.fixed_rows::<3>(3).into_owned());
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&sw);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&sv);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&sw);
    m
}

/// Pose of every body's frame in its parent's frame (B0: identity), in the order of (3.12).
pub fn poses_in_parent(model: &Model, joint_positions: &DVector<f64>) -> Vec<Pose> {
    bodies(model)
        .iter()
        .map(|b| b.pose_in_parent(joint_positions))
        .collect()
}

/// `U_α^parent(α)` of (3.9) for every body (B0: identity), in the order of (3.12).
pub fn u_matrices(model: &Model, joint_positions: &DVector<f64>) -> Vec<Matrix6<f64>> {
    poses_in_parent(model, joint_positions)
        .iter()
        .map(Pose::u_matrix)
        .collect()
}

/// Pose of every body's frame in B0 (B0: identity), by composing parent poses (3.2)–(3.3).
pub fn poses_in_base(model: &Model, joint_positions: &DVector<f64>) -> Vec<Pose> {
    let list = bodies(model);
    let mut out: Vec<Pose> = Vec::with_capacity(list.len());
    for b in &list {
        let local = b.pose_in_parent(joint_positions);
        let pose = match b.parent {
            None => Pose::identity(),
            Some(p) => out[p].compose(&local),
        };
        out.push(pose);
    }
    out
}

/// Pose of B0 in the inertial frame I: `R_I_B0 = Rz·Ry·Rx` of the Euler angles, `ᴵP_B0`.
pub fn base_pose(state: &crate::State) -> Pose {
    Pose {
        rotation: state.base_rotation(),
        translation: state.base_position,
    }
}

/// Pose of every body's frame in the inertial frame I, in the order of (3.12).
pub fn poses_in_inertial(model: &Model, state: &crate::State) -> Vec<Pose> {
    let base = base_pose(state);
    poses_in_base(model, &state.joint_positions)
        .iter()
        .map(|p| base.compose(p))
        .collect()
}

/// `R_I_α`: orientation of every body frame in the inertial frame.
pub fn orientations_in_inertial(model: &Model, state: &crate::State) -> Vec<Matrix3<f64>> {
    poses_in_inertial(model, state)
        .iter()
        .map(|p| p.rotation)
        .collect()
}

/// `g_α = R_I_αᵀ·[0, 0, +9.81]` for every body: the "upward" gravity vector of G_α
/// (conventions, "One rigid body").
pub fn gravity_in_bodies(model: &Model, state: &crate::State) -> Vec<Vector3<f64>> {
    let up = Vector3::new(0.0, 0.0, GRAVITY);
    orientations_in_inertial(model, state)
        .iter()
        .map(|r| r.transpose() * up)
        .collect()
}

/// Pose of the end-effector / object frame B(n+1) in I (the task-space parameters of §3.1.2).
pub fn end_effector_pose(model: &Model, state: &crate::State) -> Pose {
    poses_in_inertial(model, state)[object_index(model)]
}

/// Forward twist propagation (3.11):
/// `V_child = U_childᵀ·V_parent + s·q̇` (no joint term for the object), `V_B0` from 𝒱.
pub fn twists(model: &Model, state: &crate::State) -> Vec<Vector6<f64>> {
    let q = &state.joint_positions;
    let list = bodies(model);
    let mut out: Vec<Vector6<f64>> = Vec::with_capacity(list.len());
    for b in &list {
        let v = match b.parent {
            None => state.base_twist(),
            Some(p) => {
                let mut v = b.pose_in_parent(q).u_matrix().transpose() * out[p];
                if let (Some(s), Some(col)) = (b.motion_axis(), b.velocity_column()) {
                    v += s * state.velocity[col];
                }
                v
            }
        };
        out.push(v);
    }
    out
}

/// Forward twist-rate propagation, the time derivative of (3.11) (its stacked form is (3.18)):
/// `V̇_child = U_childᵀ·V̇_parent + s·q̈ + crm(V_child)·s·q̇`, `V̇_B0` from 𝒱̇ (3.17).
pub fn twist_rates(model: &Model, state: &crate::State, accel: &DVector<f64>) -> Vec<Vector6<f64>> {
    let q = &state.joint_positions;
    let list = bodies(model);
    let v = twists(model, state);
    let mut out: Vec<Vector6<f64>> = Vec::with_capacity(list.len());
    for (k, b) in list.iter().enumerate() {
        let a = match b.parent {
            None => accel.fixed_rows::<6>(0).into_owned(),
            Some(p) => {
                let mut a = b.pose_in_parent(q).u_matrix().transpose() * out[p];
                if let (Some(s), Some(col)) = (b.motion_axis(), b.velocity_column()) {
                    a += s * accel[col] + crm(&v[k]) * s * state.velocity[col];
                }
                a
            }
        };
        out.push(a);
    }
    out
}

/// Stacks per-body 6-vectors into one vector of length 6·N_b (the layout of (3.12)/(3.33)).
pub fn stack(vs: &[Vector6<f64>]) -> DVector<f64> {
    let mut out = DVector::zeros(6 * vs.len());
    for (k, v) in vs.iter().enumerate() {
        out.fixed_rows_mut::<6>(6 * k).copy_from(v);
    }
    out
}

/// The generalized Jacobian 𝒥_e of (3.14), 6N_b × N_d, with `𝒱_e = 𝒥_e·𝒱` (3.13).
/// Block row α is built like (3.11): `J_B0 = [I₆ 0]`, `J_child = U_childᵀ·J_parent + s·e_colᵀ`.
/// Everything is in body frames, so 𝒥_e depends on the joint positions only.
pub fn generalized_jacobian(model: &Model, joint_positions: &DVector<f64>) -> DMatrix<f64> {
    let list = bodies(model);
    let nd = model.n_dof();
    let mut j = DMatrix::zeros(6 * list.len(), nd);
    for i in 0..6 {
        j[(i, i)] = 1.0;
    }
    for (k, b) in list.iter().enumerate() {
        let Some(p) = b.parent else { continue };
        let ut = b.pose_in_parent(joint_positions).u_matrix().transpose();
        let block = ut * j.rows(6 * p, 6);
        j.rows_mut(6 * k, 6).copy_from(&block);
        if let (Some(s), Some(col)) = (b.motion_axis(), b.velocity_column()) {
            for r in 0..6 {
                j[(6 * k + r, col)] += s[r];
            }
        }
    }
    j
}

/// 𝒥̇_e, the time derivative of (3.14) along the motion, so that `𝒱̇_e = 𝒥̇_e·𝒱 + 𝒥_e·𝒱̇`
/// (3.18). With `d/dt U_childᵀ = −crm(s·q̇)·U_childᵀ`:
/// `J̇_child = U_childᵀ·J̇_parent − crm(s·q̇)·U_childᵀ·J_parent`, `J̇_B0 = 0`.
/// Only the joint velocities (entries 6.. of `velocity`) enter.
pub fn generalized_jacobian_dot(
    model: &Model,
    joint_positions: &DVector<f64>,
    velocity: &DVector<f64>,
) -> DMatrix<f64> {
    let list = bodies(model);
    let j = generalized_jacobian(model, joint_positions);
    let mut jd = DMatrix::zeros(j.nrows(), j.ncols());
    for (k, b) in list.iter().enumerate() {
        let Some(p) = b.parent else { continue };
        let ut = b.pose_in_parent(joint_positions).u_matrix().transpose();
        let mut block = ut * jd.rows(6 * p, 6);
        if let (Some(s), Some(col)) = (b.motion_axis(), b.velocity_column()) {
            block -= crm(&(s * velocity[col])) * ut * j.rows(6 * p, 6);
        }
        jd.rows_mut(6 * k, 6).copy_from(&block);
    }
    jd
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crm_is_the_twist_cross_product() {
        // crm(V)·W = [ω×w_v + v×w_ω; ω×w_ω].
        let v = Vector6::new(0.3, -1.0, 0.2, 0.5, 0.7, -0.4);
        let w = Vector6::new(-0.1, 0.9, 0.4, 1.2, -0.3, 0.8);
        let (vl, va) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
        let (wl, wa) = (w.fixed_rows::<3>(0), w.fixed_rows::<3>(3));
        let lin = va.cross(&wl) + vl.cross(&wa);
        let ang = va.cross(&wa);
        let out = crm(&v) * w;
        assert!((out.fixed_rows::<3>(0) - lin).norm() < 1e-15);
        assert!((out.fixed_rows::<3>(3) - ang).norm() < 1e-15);
    }
}

//! The end-effector desired pose from the desired base and joint motion, so that
//! `Desired.ee_position` / `ee_euler` (value, rate, acceleration) are exactly consistent with
//! the base and joint references (the task-space parameters of §3.1.2, (3.13)–(3.18)).
//!
//! From `(ᴵP_B0, Ṗ, P̈)`, `(E, Ė, Ë)` and `(q_m, q̇_m, q̈_m)` (rotors at rest, they do not move
//! B(n+1)):
//!
//! ```text
//! v_B0 = Rᵀ·Ṗ,  ω_B0 = G(E)·Ė,  v̇_B0 = Rᵀ·P̈ − ω_B0 × v_B0,  ω̇_B0 = Ġ·Ė + G·Ë    (3.16)
//! V_ee = 𝒥_ee·𝒱,  V̇_ee = 𝒥̇_ee·𝒱 + 𝒥_ee·𝒱̇                                    (3.13), (3.18)
//! ᴵṖ_ee = R_ee·v_ee,  ᴵP̈_ee = R_ee·(ω_ee × v_ee + v̇_ee)
//! Ė_ee = G(E_ee)⁻¹·ω_ee,  Ë_ee = G(E_ee)⁻¹·(ω̇_ee − Ġ(E_ee, Ė_ee)·Ė_ee)
//! ```
//!
//! with E_ee the Z-Y-X angles of R_I_B(n+1). Where those angles are singular (|cos Θ_ee| <
//! 1e-6, e.g. the §11.1 arm's end-effector frame, whose x axis points straight down at home),
//! the Euler rates do not exist: then `ee_euler.rate` and `.accel` are zero and only
//! `ee_euler.value` is meaningful. The thesis' arms control the end-effector position only
//! (§11.1.2, §11.2.3).

use crate::reference::{
    euler_rate_matrix, euler_rate_matrix_dot, euler_rate_matrix_inverse, generalized_jacobian,
    generalized_jacobian_dot, object_index, poses_in_inertial,
};
use crate::State;
use aerovdc_core::control::{Desired, Ref3, MAX_ARM};
use aerovdc_core::error::SimError;
use aerovdc_core::euler::euler_zyx;
use aerovdc_core::missions::{EeKinematics, Mission};
use aerovdc_model::{rotation_zyx, Model};
use nalgebra::{DVector, Vector3};
use std::sync::Arc;

/// Below this |cos pitch| the end-effector Euler rates are reported as zero.
pub const EE_EULER_SINGULAR: f64 = 1e-6;

fn v3(x: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}

/// The end-effector position and Euler references `(ee_position, ee_euler)` of the desired base
/// motion and the first n joints `q`, `qd`, `qdd`.
pub fn end_effector_reference(
    model: &Model,
    base_position: &Ref3,
    base_euler: &Ref3,
    q: &[f64; MAX_ARM],
    qd: &[f64; MAX_ARM],
    qdd: &[f64; MAX_ARM],
) -> Result<(Ref3, Ref3), SimError> {
    let n = model.n_arm();
    let nd = model.n_dof();
    if n > MAX_ARM {
        return Err(SimError::DimensionMismatch {
            what: "arm joints (at most MAX_ARM)",
            expected: MAX_ARM,
            got: n,
        });
    }
    let inputs = base_position
        .value
        .iter()
        .chain(&base_position.rate)
        .chain(&base_position.accel)
        .chain(&base_euler.value)
        .chain(&base_euler.rate)
        .chain(&base_euler.accel)
        .chain(&q[..n])
        .chain(&qd[..n])
        .chain(&qdd[..n]);
    if !inputs.into_iter().all(|x| x.is_finite()) {
        return Err(SimError::NonFinite("desired base or joint trajectory"));
    }
    let e = v3(&base_euler.value);
    let ed = v3(&base_euler.rate);
    let r = rotation_zyx(e.x, e.y, e.z);
    let g = euler_rate_matrix(&e);
    let v = r.transpose() * v3(&base_position.rate);
    let w = g * ed;
    let vd = r.transpose() * v3(&base_position.accel) - w.cross(&v);
    let wd = euler_rate_matrix_dot(&e, &ed) * ed + g * v3(&base_euler.accel);

    let mut joints = DVector::zeros(model.n_arm() + model.n_rotors());
    let mut vel = DVector::zeros(nd);
    let mut acc = DVector::zeros(nd);
    for k in 0..3 {
        vel[k] = v[k];
        vel[3 + k] = w[k];
        acc[k] = vd[k];
        acc[3 + k] = wd[k];
    }
    for i in 0..n {
        joints[i] = q[i];
        vel[6 + i] = qd[i];
        acc[6 + i] = qdd[i];
    }
    let state = State {
        base_position: v3(&base_position.value),
        base_euler: e,
        joint_positions: joints,
        velocity: vel,
    };
    let k = object_index(model);
    let pose = poses_in_inertial(model, &state)[k];
    let jac = generalized_jacobian(model, &state.joint_positions);
    let jac_dot = generalized_jacobian_dot(model, &state.joint_positions, &state.velocity);
    let twist = jac.rows(6 * k, 6) * &state.velocity;
    let twist_dot = jac_dot.rows(6 * k, 6) * &state.velocity + jac.rows(6 * k, 6) * &acc;
    let v_ee = Vector3::new(twist[0], twist[1], twist[2]);
    let w_ee = Vector3::new(twist[3], twist[4], twist[5]);
    let vd_ee = Vector3::new(twist_dot[0], twist_dot[1], twist_dot[2]);
    let wd_ee = Vector3::new(twist_dot[3], twist_dot[4], twist_dot[5]);
    let r_ee = pose.rotation;

    let position = Ref3 {
        value: pose.translation.into(),
        rate: (r_ee * v_ee).into(),
        accel: (r_ee * (w_ee.cross(&v_ee) + vd_ee)).into(),
    };
    let e_ee = euler_zyx(&r_ee);
    let mut euler = Ref3 {
        value: e_ee,
        ..Ref3::default()
    };
    let ev = v3(&e_ee);
    if ev.y.cos().abs() >= EE_EULER_SINGULAR {
        if let Some(g_inv) = euler_rate_matrix_inverse(&ev) {
            let e_dot = g_inv * w_ee;
            let e_ddot = g_inv * (wd_ee - euler_rate_matrix_dot(&ev, &e_dot) * e_dot);
            euler.rate = e_dot.into();
            euler.accel = e_ddot.into();
        }
    }
    let all = position
        .value
        .iter()
        .chain(&position.rate)
        .chain(&position.accel)
        .chain(&euler.value)
        .chain(&euler.rate)
        .chain(&euler.accel);
    if !all.into_iter().all(|x| x.is_finite()) {
        return Err(SimError::NonFinite("end-effector reference"));
    }
    Ok((position, euler))
}

/// The missions' end-effector kinematics on the interpreted reference of `model` (it allocates:
/// for the simulator; the flight loop uses the generated `end_effector` kernel).
pub fn reference_ee_kinematics(model: &Model) -> EeKinematics {
    let model = model.clone();
    Arc::new(move |d: &Desired| {
        end_effector_reference(
            &model,
            &d.base_position,
            &d.base_euler,
            &d.joints,
            &d.joint_rates,
            &d.joint_accels,
        )
    })
}

/// The built-in mission or mission file `name_or_path` ([`Mission::load`]) for `model`,
/// starting at `start`, with the reference's end-effector kinematics.
pub fn mission(name_or_path: &str, model: &Model, start: [f64; 3]) -> Result<Mission, SimError> {
    Ok(Mission::load(name_or_path, model, start)?
        .with_ee_kinematics(reference_ee_kinematics(model)))
}

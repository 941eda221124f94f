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
    generalized_jacobian, generalized_jacobian_dot, object_index, poses_in_inertial,
};
use crate::State;
use aerovdc_core::control::{Desired, Ref3, MAX_ARM};
use aerovdc_core::ee_kinematics::{base_twist, references_from_twist};
use aerovdc_core::error::SimError;
use aerovdc_core::missions::{EeKinematics, Mission};
use aerovdc_model::Model;
use nalgebra::{DVector, Vector3};
use std::sync::Arc;

pub use aerovdc_core::ee_kinematics::EE_EULER_SINGULAR;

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
    let (base, base_rate) = base_twist(base_position, base_euler);
    let mut joints = DVector::zeros(model.n_arm() + model.n_rotors());
    let mut vel = DVector::zeros(nd);
    let mut acc = DVector::zeros(nd);
    for k in 0..6 {
        vel[k] = base[k];
        acc[k] = base_rate[k];
    }
    for i in 0..n {
        joints[i] = q[i];
        vel[6 + i] = qd[i];
        acc[6 + i] = qdd[i];
    }
    let state = State {
        base_position: v3(&base_position.value),
        base_euler: v3(&base_euler.value),
        joint_positions: joints,
        velocity: vel,
    };
    let k = object_index(model);
    let pose = poses_in_inertial(model, &state)[k];
    let jac = generalized_jacobian(model, &state.joint_positions);
    let jac_dot = generalized_jacobian_dot(model, &state.joint_positions, &state.velocity);
    let twist = jac.rows(6 * k, 6) * &state.velocity;
    let twist_dot = jac_dot.rows(6 * k, 6) * &state.velocity + jac.rows(6 * k, 6) * &acc;
    let twist: [f64; 6] = std::array::from_fn(|i| twist[i]);
    let twist_dot: [f64; 6] = std::array::from_fn(|i| twist_dot[i]);
    references_from_twist(pose.translation.into(), &pose.rotation, &twist, &twist_dot)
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

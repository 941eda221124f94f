//! The `aerovdc eval` JSON interface (docs/conventions.md, "The eval interface"): states in,
//! inverse dynamics (3.31)–(3.32) out. The names are fixed because outside checks call it.

use crate::robots::RobotInfo;
use aerovdc_model::Model;
use aerovdc_sim::State;
use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One joint's position, rate and acceleration.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JointState {
    pub q: f64,
    pub qd: f64,
    pub qdd: f64,
}

/// One state of the `states` array.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StateJson {
    pub base_position: [f64; 3],
    pub base_euler_zyx: [f64; 3],
    pub base_twist: [f64; 6],
    pub base_twist_dot: [f64; 6],
    #[serde(default)]
    pub joints: BTreeMap<String, JointState>,
}

/// The input document.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StatesJson {
    pub states: Vec<StateJson>,
}

/// One result: F_B0 and τ by joint name, in the model's joint order.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ResultJson {
    pub base_wrench: [f64; 6],
    pub joint_effort: serde_json::Map<String, serde_json::Value>,
}

/// The output document.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ResultsJson {
    pub results: Vec<ResultJson>,
}

/// An input that does not fit the model.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EvalError {
    #[error("the generated robot has no kernel '{0}' with the expected signature")]
    NoKernel(String),
    #[error("state {index}: joint '{joint}' of the model is missing from \"joints\"")]
    MissingJoint { index: usize, joint: String },
    #[error("state {index}: \"joints\" names '{joint}', which is not a movable joint of robot '{robot}' (movable joints: {known})")]
    UnknownJoint {
        index: usize,
        joint: String,
        robot: String,
        known: String,
    },
}

/// One state as flat arrays: E, [q_m; q_p], 𝒱 (3.10) and 𝒱̇ (3.17), joints in model order.
#[derive(Clone, Debug, PartialEq)]
pub struct FlatState {
    pub euler: [f64; 3],
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

impl StateJson {
    /// The state in the joint order `names`; every movable joint must be given, and no other.
    pub fn flatten(
        &self,
        names: &[&str],
        robot: &str,
        index: usize,
    ) -> Result<FlatState, EvalError> {
        if let Some(unknown) = self.joints.keys().find(|k| !names.contains(&k.as_str())) {
            return Err(EvalError::UnknownJoint {
                index,
                joint: unknown.clone(),
                robot: robot.to_string(),
                known: names.join(", "),
            });
        }
        let mut flat = FlatState {
            euler: self.base_euler_zyx,
            q: Vec::with_capacity(names.len()),
            v: self.base_twist.to_vec(),
            a: self.base_twist_dot.to_vec(),
        };
        for name in names {
            let js = self
                .joints
                .get(*name)
                .ok_or_else(|| EvalError::MissingJoint {
                    index,
                    joint: name.to_string(),
                })?;
            flat.q.push(js.q);
            flat.v.push(js.qd);
            flat.a.push(js.qdd);
        }
        Ok(flat)
    }

    /// The state and the generalized acceleration 𝒱̇ (3.17) in model order.
    pub fn to_state(
        &self,
        model: &Model,
        index: usize,
    ) -> Result<(State, DVector<f64>), EvalError> {
        let names: Vec<&str> = model.joint_names().collect();
        let flat = self.flatten(&names, &model.name, index)?;
        let state = State {
            base_position: Vector3::from(self.base_position),
            base_euler: Vector3::from(flat.euler),
            joint_positions: DVector::from_vec(flat.q),
            velocity: DVector::from_vec(flat.v),
        };
        Ok((state, DVector::from_vec(flat.a)))
    }
}

impl ResultJson {
    /// Packs a generalized force [F_B0; τ_m; τ_p] by joint name.
    pub fn from_generalized_force<'a>(names: impl Iterator<Item = &'a str>, force: &[f64]) -> Self {
        let mut base_wrench = [0.0; 6];
        base_wrench.copy_from_slice(&force[..6]);
        let joint_effort = names
            .enumerate()
            .map(|(j, name)| (name.to_string(), serde_json::Value::from(force[6 + j])))
            .collect();
        ResultJson {
            base_wrench,
            joint_effort,
        }
    }
}

/// Evaluates the interpreted reference's inverse dynamics for every state.
pub fn eval_reference(
    model: &Model,
    input: &StatesJson,
    aero: bool,
) -> Result<ResultsJson, EvalError> {
    let results = input
        .states
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (state, accel) = s.to_state(model, i)?;
            let force = aerovdc_sim::reference::inverse_dynamics(model, &state, &accel, aero);
            Ok(ResultJson::from_generalized_force(
                model.joint_names(),
                force.as_slice(),
            ))
        })
        .collect::<Result<_, _>>()?;
    Ok(ResultsJson { results })
}

/// Evaluates the generated `inverse_dynamics` kernel of a compiled-in robot for every state;
/// with `aero`, subtracts the generated `rotor_aero_forces` ((3.28) as in the reference).
pub fn eval_generated(
    robot: &RobotInfo,
    input: &StatesJson,
    aero: bool,
) -> Result<ResultsJson, EvalError> {
    let kernel =
        |name: &str| (robot.kernel_fn)(name).ok_or_else(|| EvalError::NoKernel(name.to_string()));
    let inverse = kernel("inverse_dynamics")?;
    let aero_forces = kernel("rotor_aero_forces")?;
    let mut results = Vec::with_capacity(input.states.len());
    for (i, s) in input.states.iter().enumerate() {
        let flat = s.flatten(robot.joint_names, robot.module, i)?;
        let mut tau = vec![0.0; robot.n_dof];
        if !inverse(&[&flat.euler, &flat.q, &flat.v, &flat.a], &mut [&mut tau]) {
            return Err(EvalError::NoKernel("inverse_dynamics".into()));
        }
        if aero {
            let mut f = vec![0.0; robot.n_dof];
            if !aero_forces(&[&flat.q, &flat.v], &mut [&mut f]) {
                return Err(EvalError::NoKernel("rotor_aero_forces".into()));
            }
            tau.iter_mut().zip(&f).for_each(|(t, f)| *t -= f);
        }
        results.push(ResultJson::from_generalized_force(
            robot.joint_names.iter().copied(),
            &tau,
        ));
    }
    Ok(ResultsJson { results })
}

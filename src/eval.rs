//! The `aerovdc eval` JSON interface (docs/conventions.md, "The eval interface"): states in,
//! inverse dynamics (3.31)–(3.32) out. The names are fixed because outside checks call it.

use crate::codegen::Model;
use crate::runtime::State;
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

impl StateJson {
    /// The state and the generalized acceleration 𝒱̇ (3.17) in model order.
    pub fn to_state(
        &self,
        model: &Model,
        index: usize,
    ) -> Result<(State, DVector<f64>), EvalError> {
        let names: Vec<&str> = model.joint_names().collect();
        if let Some(unknown) = self.joints.keys().find(|k| !names.contains(&k.as_str())) {
            return Err(EvalError::UnknownJoint {
                index,
                joint: unknown.clone(),
                robot: model.name.clone(),
                known: names.join(", "),
            });
        }
        let n_dof = model.n_dof();
        let mut state = State::rest(model);
        let mut accel = DVector::zeros(n_dof);
        state.base_position = Vector3::from(self.base_position);
        state.base_euler = Vector3::from(self.base_euler_zyx);
        for k in 0..6 {
            state.velocity[k] = self.base_twist[k];
            accel[k] = self.base_twist_dot[k];
        }
        for (j, name) in names.iter().enumerate() {
            let js = self
                .joints
                .get(*name)
                .ok_or_else(|| EvalError::MissingJoint {
                    index,
                    joint: name.to_string(),
                })?;
            state.joint_positions[j] = js.q;
            state.velocity[6 + j] = js.qd;
            accel[6 + j] = js.qdd;
        }
        Ok((state, accel))
    }
}

impl ResultJson {
    /// Packs a generalized force [F_B0; τ_m; τ_p] by joint name.
    pub fn from_generalized_force(model: &Model, force: &DVector<f64>) -> Self {
        let mut base_wrench = [0.0; 6];
        base_wrench.copy_from_slice(&force.as_slice()[..6]);
        let joint_effort = model
            .joint_names()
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
            let force = crate::runtime::reference::inverse_dynamics(model, &state, &accel, aero);
            Ok(ResultJson::from_generalized_force(model, &force))
        })
        .collect::<Result<_, _>>()?;
    Ok(ResultsJson { results })
}

//! Errors of the simulator: every failure is reported, never a panic and never a silent NaN.

use crate::control::ControlError;
use crate::prelude::*;
use thiserror::Error;

/// Why a simulation step (or a simulator object's construction) failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A configuration value is out of range (the message says which and why).
    #[error("bad configuration: {0}")]
    BadConfig(String),
    /// The model's sizes do not match the plant's const sizes or a capacity of `control`.
    #[error("{what} is {got}, expected {expected}")]
    DimensionMismatch {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A state, input or intermediate value is NaN or infinite.
    #[error("{0} is not finite (NaN or infinite)")]
    NonFinite(&'static str),
    /// The (possibly object-augmented) mass matrix failed its Cholesky factorisation.
    #[error("the generalized mass matrix (3.37) is not positive definite")]
    SingularMassMatrix,
    /// |cos pitch| ≈ 0: the Euler-rate matrix G (3.16) of the base is singular.
    #[error("base pitch reached the Euler-angle singularity (3.16): pitch = {0} rad")]
    GimbalLock(f64),
    /// A duration or time step is not finite and positive.
    #[error("time step {0} s must be finite and > 0")]
    BadStep(f64),
    /// The controller refused to produce a command.
    #[error("controller: {0}")]
    Control(#[from] ControlError),
    /// A mission was asked for a model it does not fit.
    #[error("mission {mission}: {why}")]
    Mission { mission: String, why: String },
}

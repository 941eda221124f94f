//! Errors of the interpreted reference.

use thiserror::Error;

/// Why a reference computation could not produce a result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ReferenceError {
    /// A vector has the wrong length for the model.
    #[error("{what} has length {got}, expected {expected}")]
    DimensionMismatch {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// An input (or an intermediate quantity computed from it) is NaN or infinite.
    #[error("{what} is not finite (NaN or infinite)")]
    NonFinite { what: &'static str },
    /// The generalized mass matrix 𝓜 of (3.37) failed its Cholesky factorisation.
    #[error("the generalized mass matrix (3.37) is not positive definite (check the model's masses and inertias)")]
    MassMatrixNotPositiveDefinite,
}

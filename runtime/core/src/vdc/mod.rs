//! Pieces of the Virtual Decomposition Controller (thesis Ch. 4, 6–8).
//!
//! - [`adaptation`]: the local adaptation law (4.3) with Zhu's projection.
//! - [`config`]: the controller configuration `robots/NAME.toml` (gains of Tables 11.2–11.4).
//! - [`defaults`]: a configuration derived from the model, for robots without one.

pub mod adaptation;
pub mod config;
pub mod controller;
pub mod defaults;
pub mod dense;
pub mod kernels;
pub mod split;
pub mod task;

pub use controller::{Diagnostics, Vdc, VdcError};
pub use kernels::{GeneratedKernels, KernelId, VdcKernels};

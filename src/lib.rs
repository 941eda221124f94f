//! aerovdc: a compiler and runtime for Virtual Decomposition Control of under-actuated aerial
//! manipulators (a multirotor carrying a serial arm).
//!
//! - [`codegen`]: URDF front-end and robot model (and the symbolic compiler);
//! - [`runtime`]: the interpreted reference dynamics (and controllers, simulator, flight loop);
//! - [`eval`]: the stable `aerovdc eval` JSON interface of `docs/conventions.md`;
//! - [`robots`]: the kernels generated at build time for every `robots/*.urdf`;
//! - [`generate`]: `aerovdc gen`, the same generated source printed for any URDF.

pub use aerovdc_codegen as codegen;
pub use aerovdc_runtime as runtime;

pub mod bench;
pub mod check;
pub mod controllers;
pub mod eval;
pub mod flight;
pub mod generate;
pub mod plot;
#[macro_use]
pub mod robots;
pub mod hil;
pub mod sim;
pub mod twins;

//! The symbolic compiler of aerovdc: a validated [`Model`] (from `aerovdc-model`) → expression
//! DAGs of every per-cycle quantity VDC needs ([`kernels`]) → unrolled, allocation-free Rust
//! ([`emit`]).
//!
//! - [`sym`]: the hash-consed DAG with folding, d/dθ and d/dt, interpreter, op counts;
//! - [`kernels`]: one builder per quantity family, citing the thesis;
//! - [`emit`]: DAG → Rust tokens (quote), checked by syn, formatted by prettyplease;
//! - [`build`]: the API for a downstream crate's `build.rs` (in the manner of prost-build).

pub mod build;
pub mod emit;
pub mod kernel;
pub mod kernels;
pub mod sym;

/// The model crate's types, under the path the compiler's modules use.
pub mod model {
    pub use aerovdc_model::*;
}
pub use aerovdc_model::{load_model, parse_model, urdf, Model, UrdfError, UrdfErrorKind};

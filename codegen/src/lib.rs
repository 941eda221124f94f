//! aerovdc code generator: URDF front-end, robot model and (later) the symbolic compiler.

pub mod emit;
pub mod kernel;
pub mod kernels;
pub mod model;
pub mod sym;
pub mod urdf;

pub use model::Model;
pub use urdf::{load_model, parse_model, UrdfError, UrdfErrorKind};

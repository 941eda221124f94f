//! `codegen::kernels`: one builder per quantity family, each citing its thesis equations. Each
//! builds symbolic outputs in the DAG of [`crate::sym`]; [`crate::emit`] turns them into Rust.

pub mod chain;
pub mod inverse_dynamics;
pub mod spatial;

use crate::kernel::Kernel;
use crate::model::Model;

/// Every kernel of a robot, built in one fresh DAG (so they share nothing by accident but the
/// constants of the model).
pub fn build_kernels(model: &Model) -> Vec<Kernel> {
    crate::sym::reset();
    vec![inverse_dynamics::kernel(model)]
}

//! `codegen::sym`: the symbolic core of the compiler.
//!
//! - [`graph`]: a hash-consed expression DAG over f64 with constant folding and algebraic
//!   identities applied as nodes are built; equal sub-expressions are shared (CSE);
//! - [`ops`]: arithmetic on handles, so kernels read like the equations;
//! - [`diff`]: partial derivatives and time derivatives by the chain rule;
//! - [`mod@eval`]: a numeric interpreter of the DAG (for the compiler's own tests);
//! - [`count`]: dead-code removal (what the outputs need) and operation counts.
//!
//! The graph lives in a thread-local arena: call [`reset`] before building a new set of kernels.

pub mod count;
pub mod diff;
pub mod eval;
pub mod graph;
pub mod ops;

pub use count::{fused_products, op_counts, schedule, OpCounts};
pub use diff::{partial, partials, time_derivatives};
pub use eval::eval;
pub use graph::{
    as_const, constant, len, node, reset, section, snapshot, var, with_snapshot, Expr, Node,
    Snapshot, Var,
};
pub use ops::sum;

#[cfg(test)]
mod tests;

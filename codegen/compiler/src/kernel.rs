//! A kernel: one straight-line function the compiler emits, described by its symbolic outputs.
//!
//! Generated signature: `pub fn NAME(in_1: &[f64; N1], …, out_1: &mut [f64; M1], …)`. Input
//! variables are the DAG's `Var { group, index }` nodes and are read as `group[index]`; each
//! output group is written element by element.
//!
//! A *loop-form* kernel ([`Kernel::repeated`]) describes one slot of `repeat` identical ones:
//! its DAG, inputs and outputs are those of slot 0, emitted once as `NAME_slot`, and `NAME`
//! takes `repeat` slots back to back in every array and loops over them. This is the rolled
//! alternative to unrolling every body (`regressor_products` against
//! `regressor_products_loop`).
//!
//! A *batched* kernel ([`Kernel::batched`]) is also emitted as `NAME_x4`, which evaluates it on
//! 4 states per call: every array element becomes `[f64; 4]`, lane `l` of each holding state
//! `l`, and every operation runs on the 4 lanes at once (one AVX2 instruction, or two SSE2
//! ones), each lane to the bit what `NAME` returns for its state. For the plant kernels the
//! simulator calls at every RK4 stage, and campaigns that step 4 plants in lockstep.

use crate::sym::{Expr, Snapshot};

/// An input array of the generated function.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// Argument name; also the `group` of the DAG variables read from it.
    pub name: String,
    pub len: usize,
    /// What it holds, with units and order (goes into the doc comment).
    pub doc: String,
}

/// An output array of the generated function.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    pub name: String,
    pub exprs: Vec<Expr>,
    pub doc: String,
}

/// One kernel.
#[derive(Clone, Debug, PartialEq)]
pub struct Kernel {
    /// Function name, e.g. `inverse_dynamics`.
    pub name: String,
    /// What it computes, citing the thesis' equations (goes into the doc comment and header).
    pub doc: String,
    pub inputs: Vec<Input>,
    pub outputs: Vec<Output>,
    /// The DAG the outputs live in (set by [`Kernel::build`]).
    pub graph: Option<Snapshot>,
    /// Slots the emitted function loops over (1: straight-line; module doc).
    pub repeat: usize,
    /// Whether the emitter also writes the batched form `NAME_x4` (module doc).
    pub batched: bool,
}

impl Kernel {
    pub fn new(name: &str, doc: &str) -> Self {
        Kernel {
            name: name.to_string(),
            doc: doc.to_string(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            graph: None,
            repeat: 1,
            batched: false,
        }
    }

    /// The loop form over `repeat` slots of what this kernel computes for one (module doc).
    pub fn repeated(mut self, repeat: usize) -> Self {
        self.repeat = repeat.max(1);
        self
    }

    /// Also emits the batched form `NAME_x4`: 4 states per call, one per SIMD lane (module
    /// doc). Straight-line kernels only (the emitter ignores it for the loop form).
    pub fn batched(mut self) -> Self {
        self.batched = true;
        self
    }

    /// Builds a kernel in a fresh DAG and keeps a snapshot of it.
    pub fn build(builder: impl FnOnce() -> Kernel) -> Kernel {
        crate::sym::reset();
        let mut k = builder();
        k.graph = Some(crate::sym::snapshot());
        k
    }

    /// Runs `f` with this kernel's DAG as the current graph (for evaluation and emission).
    pub fn with_graph<R>(&self, f: impl FnOnce() -> R) -> R {
        match &self.graph {
            Some(g) => crate::sym::with_snapshot(g, f),
            None => f(),
        }
    }

    pub fn input(mut self, name: &str, len: usize, doc: &str) -> Self {
        self.inputs.push(Input {
            name: name.to_string(),
            len,
            doc: doc.to_string(),
        });
        self
    }

    pub fn output(mut self, name: &str, exprs: Vec<Expr>, doc: &str) -> Self {
        self.outputs.push(Output {
            name: name.to_string(),
            exprs,
            doc: doc.to_string(),
        });
        self
    }

    /// Every output expression, in order.
    pub fn all_outputs(&self) -> Vec<Expr> {
        self.outputs
            .iter()
            .flat_map(|o| o.exprs.iter().copied())
            .collect()
    }
}

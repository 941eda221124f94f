//! Dead-code removal and operation counts: which nodes a set of outputs needs, in the order
//! they are emitted, and what they cost.

use super::eval::children;
use super::graph::{node, Expr, Node, GRAPH};
use std::collections::HashMap;
use std::fmt;

/// Operation counts of the emitted code. A negation that feeds an addition is emitted as a
/// subtraction and counted as one `add`. `fused` counts the additions emitted as one fused
/// multiply-add with a product (see [`fused_products`]); they stay counted in `add` and `mul`,
/// so `total` is the DAG's operation count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    pub fused: usize,
    pub add: usize,
    pub mul: usize,
    pub div: usize,
    pub neg: usize,
    pub sin: usize,
    pub cos: usize,
    pub sqrt: usize,
    pub abs: usize,
    pub sign: usize,
}

impl OpCounts {
    /// The line that says how many add/mul pairs are fused, if any.
    pub fn fused_note(&self) -> Option<String> {
        (self.fused > 0).then(|| {
            format!(
                "{} add/mul pairs emitted as fused multiply-adds",
                self.fused
            )
        })
    }

    pub fn total(&self) -> usize {
        self.add
            + self.mul
            + self.div
            + self.neg
            + self.sin
            + self.cos
            + self.sqrt
            + self.abs
            + self.sign
    }
}

impl std::ops::Mul<usize> for OpCounts {
    type Output = OpCounts;
    /// The counts of `n` copies.
    fn mul(self, n: usize) -> OpCounts {
        OpCounts {
            fused: self.fused * n,
            add: self.add * n,
            mul: self.mul * n,
            div: self.div * n,
            neg: self.neg * n,
            sin: self.sin * n,
            cos: self.cos * n,
            sqrt: self.sqrt * n,
            abs: self.abs * n,
            sign: self.sign * n,
        }
    }
}

impl std::ops::AddAssign for OpCounts {
    fn add_assign(&mut self, o: OpCounts) {
        self.fused += o.fused;
        self.add += o.add;
        self.mul += o.mul;
        self.div += o.div;
        self.neg += o.neg;
        self.sin += o.sin;
        self.cos += o.cos;
        self.sqrt += o.sqrt;
        self.abs += o.abs;
        self.sign += o.sign;
    }
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ops: {} add/sub, {} mul, {} div, {} neg, {} sin, {} cos, {} sqrt, {} abs, {} sgn",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.neg,
            self.sin,
            self.cos,
            self.sqrt,
            self.abs,
            self.sign
        )
    }
}

/// The operand an emitted `Add` really reads: `a + (−x)` reads x (it becomes `a − x`).
pub fn add_operands(a: Expr, b: Expr) -> (Expr, Expr, bool) {
    match (node(a), node(b)) {
        (_, Node::Neg(x)) => (a, x, true),
        (Node::Neg(x), _) => (b, x, true),
        _ => (a, b, false),
    }
}

/// The nodes that need a `let` binding for `outputs` (constants and variables are inlined),
/// in id order, which is a topological order. Everything else is dead code.
pub fn schedule(outputs: &[Expr]) -> Vec<Expr> {
    let nodes: Vec<Node> = GRAPH.with(|g| g.borrow().nodes.clone());
    let top = outputs.iter().map(|e| e.id()).max().map_or(0, |m| m + 1);
    let mut needed = vec![false; top];
    for e in outputs {
        needed[e.id()] = true;
    }
    for i in (0..top).rev() {
        if !needed[i] {
            continue;
        }
        for c in reads(&nodes[i]) {
            needed[c.id()] = true;
        }
    }
    (0..top)
        .filter(|&i| needed[i] && !matches!(nodes[i], Node::Const(_) | Node::Var(_)))
        .map(|i| Expr(i as u32))
        .collect()
}

/// The operands the emitted code of a node reads.
fn reads(n: &Node) -> Vec<Expr> {
    match *n {
        Node::Add(a, b) => {
            let (x, y, _) = add_operands(a, b);
            vec![x, y]
        }
        ref n => children(n),
    }
}

/// The fused multiply-adds of the emitted code: for each addition `x ± y` one of whose operands
/// is a product that nothing else reads (no other node, no output), that product. Such an
/// addition is emitted as `math::mul_add(a, b, c)`, `a·b + c` with one rounding (one
/// instruction where the target has FMA), and its product is not emitted on its own.
pub fn fused_products(outputs: &[Expr]) -> HashMap<Expr, Expr> {
    let scheduled = schedule(outputs);
    let mut uses: HashMap<Expr, usize> = HashMap::new();
    for &e in outputs {
        // An output is stored, so its value is needed on its own.
        *uses.entry(e).or_default() += 2;
    }
    for &e in &scheduled {
        for c in reads(&node(e)) {
            *uses.entry(c).or_default() += 1;
        }
    }
    let single_product = |m: Expr| matches!(node(m), Node::Mul(..)) && uses[&m] == 1;
    let mut fused = HashMap::new();
    for &e in &scheduled {
        if let Node::Add(a, b) = node(e) {
            let (x, y, _) = add_operands(a, b);
            if let Some(m) = [y, x].into_iter().find(|&m| single_product(m)) {
                fused.insert(e, m);
            }
        }
    }
    fused
}

/// Operation counts of the code that computes `outputs`.
pub fn op_counts(outputs: &[Expr]) -> OpCounts {
    let mut c = OpCounts::default();
    for e in schedule(outputs) {
        match node(e) {
            Node::Add(..) => c.add += 1,
            Node::Mul(..) => c.mul += 1,
            Node::Div(..) => c.div += 1,
            Node::Neg(..) => c.neg += 1,
            Node::Sin(..) => c.sin += 1,
            Node::Cos(..) => c.cos += 1,
            Node::Sqrt(..) => c.sqrt += 1,
            Node::Abs(..) => c.abs += 1,
            Node::Sign(..) => c.sign += 1,
            Node::Const(_) | Node::Var(_) => {}
        }
    }
    c.fused = fused_products(outputs).len();
    c
}

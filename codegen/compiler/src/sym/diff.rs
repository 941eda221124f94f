//! Symbolic differentiation: partial derivatives (the regressor Y = ∂(M·V̇_r + C·V_r + G)/∂θ,
//! (3.22)) and time derivatives by the chain rule (q → q̇, q̇ → q̈, θ̂ constant or not as asked).

use super::graph::{constant, node, var_info, Expr, Node, Var};
use std::collections::HashMap;

/// Differentiates through the DAG with a memo, given the derivative of each variable.
struct Differentiator<'a> {
    leaf: &'a dyn Fn(&Var) -> Expr,
    memo: HashMap<Expr, Expr>,
}

impl Differentiator<'_> {
    fn d(&mut self, e: Expr) -> Expr {
        if let Some(&r) = self.memo.get(&e) {
            return r;
        }
        let r = match node(e) {
            Node::Const(_) => constant(0.0),
            Node::Var(v) => (self.leaf)(&var_info(v)),
            Node::Add(a, b) => self.d(a) + self.d(b),
            Node::Mul(a, b) => self.d(a) * b + a * self.d(b),
            Node::Div(a, b) => {
                let (da, db) = (self.d(a), self.d(b));
                da / b - a * db / (b * b)
            }
            Node::Neg(a) => -self.d(a),
            Node::Sin(a) => a.cos() * self.d(a),
            Node::Cos(a) => -(a.sin() * self.d(a)),
            Node::Sqrt(a) => self.d(a) / (2.0 * e),
            Node::Abs(a) => a.sign() * self.d(a),
            // Zero almost everywhere.
            Node::Sign(_) => constant(0.0),
        };
        self.memo.insert(e, r);
        r
    }
}

/// ∂e/∂x for an input variable x.
pub fn partial(e: Expr, x: Expr) -> Expr {
    let Node::Var(target) = node(x) else {
        panic!("partial: the second argument must be a variable");
    };
    let target = var_info(target);
    let leaf = move |v: &Var| constant(if *v == target { 1.0 } else { 0.0 });
    Differentiator {
        leaf: &leaf,
        memo: HashMap::new(),
    }
    .d(e)
}

/// ∂eᵢ/∂x for many expressions, sharing one memo.
pub fn partials(es: &[Expr], x: Expr) -> Vec<Expr> {
    let Node::Var(target) = node(x) else {
        panic!("partials: the second argument must be a variable");
    };
    let target = var_info(target);
    let leaf = move |v: &Var| constant(if *v == target { 1.0 } else { 0.0 });
    let mut d = Differentiator {
        leaf: &leaf,
        memo: HashMap::new(),
    };
    es.iter().map(|&e| d.d(e)).collect()
}

/// d/dt of many expressions. `rate` gives the time derivative of each variable, or `None`
/// when the variable is constant in time (a parameter, or θ̂ with adaptation off).
pub fn time_derivatives(es: &[Expr], rate: &dyn Fn(&Var) -> Option<Expr>) -> Vec<Expr> {
    let leaf = |v: &Var| rate(v).unwrap_or_else(|| constant(0.0));
    let mut d = Differentiator {
        leaf: &leaf,
        memo: HashMap::new(),
    };
    es.iter().map(|&e| d.d(e)).collect()
}

//! Numeric evaluation of the DAG: the interpreter the compiler's own tests use to check
//! simplification and differentiation before any code is emitted.

use super::graph::{signum0, Expr, Node, Var, GRAPH};

/// Evaluates `outputs` with variable values from `value`.
pub fn eval(outputs: &[Expr], value: &dyn Fn(&Var) -> f64) -> Vec<f64> {
    GRAPH.with(|g| {
        let g = g.borrow();
        let top = outputs.iter().map(|e| e.id()).max().map_or(0, |m| m + 1);
        let mut needed = vec![false; top];
        for e in outputs {
            needed[e.id()] = true;
        }
        for i in (0..top).rev() {
            if needed[i] {
                for c in children(&g.nodes[i]) {
                    needed[c.id()] = true;
                }
            }
        }
        let mut val = vec![0.0; top];
        for i in 0..top {
            if !needed[i] {
                continue;
            }
            let v = |e: Expr| val[e.id()];
            val[i] = match g.nodes[i] {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Var(k) => value(&g.vars[k as usize]),
                Node::Add(a, b) => v(a) + v(b),
                Node::Mul(a, b) => v(a) * v(b),
                Node::Div(a, b) => v(a) / v(b),
                Node::Neg(a) => -v(a),
                Node::Sin(a) => v(a).sin(),
                Node::Cos(a) => v(a).cos(),
                Node::Sqrt(a) => v(a).sqrt(),
                Node::Abs(a) => v(a).abs(),
                Node::Sign(a) => signum0(v(a)),
            };
        }
        outputs.iter().map(|e| val[e.id()]).collect()
    })
}

/// The operands of a node.
pub fn children(n: &Node) -> Vec<Expr> {
    match *n {
        Node::Const(_) | Node::Var(_) => vec![],
        Node::Add(a, b) | Node::Mul(a, b) | Node::Div(a, b) => vec![a, b],
        Node::Neg(a)
        | Node::Sin(a)
        | Node::Cos(a)
        | Node::Sqrt(a)
        | Node::Abs(a)
        | Node::Sign(a) => {
            vec![a]
        }
    }
}

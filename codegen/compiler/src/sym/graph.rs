//! The expression DAG: hash-consed nodes in one arena per thread, simplified as they are built.
//!
//! Every node is created through [`intern`], which first applies constant folding and the
//! algebraic identities (x·0, x·1, x+0, −(−x), …) and then looks the node up, so equal
//! sub-expressions are shared: common-subexpression elimination is a side effect of building.
//! Children always have smaller ids than their parents, so id order is a topological order.

use std::cell::RefCell;
use std::collections::HashMap;

/// A handle to a node of the current thread's graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Expr(pub(crate) u32);

impl Expr {
    pub fn id(self) -> usize {
        self.0 as usize
    }
}

/// An input variable: element `index` of input group `group` (emitted as `group[index]`).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Var {
    pub group: String,
    pub index: usize,
}

/// One node. Constants are stored by their bits so that nodes can be hashed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    Const(u64),
    Var(u32),
    Add(Expr, Expr),
    Mul(Expr, Expr),
    Div(Expr, Expr),
    Neg(Expr),
    Sin(Expr),
    Cos(Expr),
    Sqrt(Expr),
    Abs(Expr),
    /// sgn(x): −1, 0 or +1.
    Sign(Expr),
}

#[derive(Clone, Default)]
pub(crate) struct Graph {
    pub(crate) nodes: Vec<Node>,
    /// Section (per-body block) label of each node: the label current when it was created.
    pub(crate) section_of: Vec<u32>,
    pub(crate) sections: Vec<String>,
    index: HashMap<Node, Expr>,
    pub(crate) vars: Vec<Var>,
    var_index: HashMap<Var, u32>,
    current_section: u32,
}

thread_local! {
    pub(crate) static GRAPH: RefCell<Graph> = RefCell::new(Graph::fresh());
}

impl Graph {
    fn fresh() -> Self {
        Graph {
            sections: vec![String::new()],
            ..Default::default()
        }
    }
}

/// A frozen copy of a graph, kept by a kernel so that its handles stay valid after the
/// thread's graph is reset for the next kernel.
#[derive(Clone)]
pub struct Snapshot(std::rc::Rc<Graph>);

impl std::fmt::Debug for Snapshot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Snapshot({} nodes)", self.0.nodes.len())
    }
}

impl PartialEq for Snapshot {
    fn eq(&self, other: &Self) -> bool {
        std::rc::Rc::ptr_eq(&self.0, &other.0)
    }
}

/// Freezes the current graph.
pub fn snapshot() -> Snapshot {
    GRAPH.with(|g| Snapshot(std::rc::Rc::new(g.borrow().clone())))
}

/// Runs `f` with `snapshot` as the thread's graph (new nodes `f` creates are discarded), then
/// restores the previous graph.
pub fn with_snapshot<R>(snapshot: &Snapshot, f: impl FnOnce() -> R) -> R {
    let saved = GRAPH.with(|g| std::mem::replace(&mut *g.borrow_mut(), (*snapshot.0).clone()));
    let out = f();
    GRAPH.with(|g| *g.borrow_mut() = saved);
    out
}

/// Starts a new, empty graph on this thread. Handles from the old graph become invalid.
pub fn reset() {
    GRAPH.with(|g| *g.borrow_mut() = Graph::fresh());
}

/// Labels the nodes created from now on (a per-body block of the generated code, say
/// `Link 'link_1'`). Nodes that already exist keep their first label.
pub fn section(label: impl Into<String>) {
    let label = label.into();
    GRAPH.with(|g| {
        let mut g = g.borrow_mut();
        let id = match g.sections.iter().position(|s| *s == label) {
            Some(i) => i,
            None => {
                g.sections.push(label);
                g.sections.len() - 1
            }
        };
        g.current_section = id as u32;
    });
}

/// The node behind a handle.
pub fn node(e: Expr) -> Node {
    GRAPH.with(|g| g.borrow().nodes[e.id()])
}

/// The variable behind a `Node::Var` index.
pub fn var_info(index: u32) -> Var {
    GRAPH.with(|g| g.borrow().vars[index as usize].clone())
}

/// Number of nodes in the graph.
pub fn len() -> usize {
    GRAPH.with(|g| g.borrow().nodes.len())
}

/// The constant value of `e`, if it is a constant.
pub fn as_const(e: Expr) -> Option<f64> {
    match node(e) {
        Node::Const(bits) => Some(f64::from_bits(bits)),
        _ => None,
    }
}

fn raw(n: Node) -> Expr {
    GRAPH.with(|g| {
        let mut g = g.borrow_mut();
        if let Some(&e) = g.index.get(&n) {
            return e;
        }
        let e = Expr(g.nodes.len() as u32);
        g.nodes.push(n);
        let s = g.current_section;
        g.section_of.push(s);
        g.index.insert(n, e);
        e
    })
}

/// A constant. `-0.0` is stored as `0.0`.
pub fn constant(v: f64) -> Expr {
    let v = if v == 0.0 { 0.0 } else { v };
    raw(Node::Const(v.to_bits()))
}

/// The input variable `group[index]`; the same name always gives the same handle.
pub fn var(group: &str, index: usize) -> Expr {
    let v = Var {
        group: group.to_string(),
        index,
    };
    let id = GRAPH.with(|g| {
        let mut g = g.borrow_mut();
        if let Some(&i) = g.var_index.get(&v) {
            return i;
        }
        let i = g.vars.len() as u32;
        g.vars.push(v.clone());
        g.var_index.insert(v, i);
        i
    });
    raw(Node::Var(id))
}

/// Operand order of commutative nodes: a constant first, else the older node first.
fn canonical(a: Expr, b: Expr) -> (Expr, Expr) {
    match (as_const(a), as_const(b)) {
        (None, Some(_)) => (b, a),
        (Some(_), None) => (a, b),
        _ => (a.min(b), a.max(b)),
    }
}

/// sgn(x) as the DAG means it: −1, 0 or +1 (0 for ±0 and NaN, unlike `f64::signum`).
pub fn signum0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Interns a node after simplification.
pub fn intern(n: Node) -> Expr {
    use Node::*;
    let c = as_const;
    match n {
        Add(a, b) => match (c(a), c(b)) {
            (Some(x), Some(y)) => constant(x + y),
            (Some(0.0), _) => b,
            (_, Some(0.0)) => a,
            _ => match (node(a), node(b)) {
                (Neg(x), _) if x == b => constant(0.0),
                (_, Neg(y)) if y == a => constant(0.0),
                // (−x) + (−y) = −(x + y)
                (Neg(x), Neg(y)) => intern(Neg(intern(Add(x, y)))),
                _ => raw(Add(canonical(a, b).0, canonical(a, b).1)),
            },
        },
        Mul(a, b) => match (c(a), c(b)) {
            (Some(x), Some(y)) => constant(x * y),
            (Some(0.0), _) | (_, Some(0.0)) => constant(0.0),
            (Some(1.0), _) => b,
            (_, Some(1.0)) => a,
            (Some(-1.0), _) => intern(Neg(b)),
            (_, Some(-1.0)) => intern(Neg(a)),
            _ => match (node(a), node(b)) {
                // Signs move outwards so that they can become subtractions.
                (Neg(x), Neg(y)) => intern(Mul(x, y)),
                (Neg(x), _) => intern(Neg(intern(Mul(x, b)))),
                (_, Neg(y)) => intern(Neg(intern(Mul(a, y)))),
                // c1·(c2·x) = (c1·c2)·x
                (Const(_), Mul(p, q)) if c(p).is_some() => intern(Mul(intern(Mul(a, p)), q)),
                (Mul(p, q), Const(_)) if c(p).is_some() => intern(Mul(intern(Mul(b, p)), q)),
                _ => raw(Mul(canonical(a, b).0, canonical(a, b).1)),
            },
        },
        Div(a, b) => match (c(a), c(b)) {
            (Some(x), Some(y)) => constant(x / y),
            (Some(0.0), _) => constant(0.0),
            (_, Some(1.0)) => a,
            (_, Some(-1.0)) => intern(Neg(a)),
            _ => match (node(a), node(b)) {
                (Neg(x), _) => intern(Neg(intern(Div(x, b)))),
                (_, Neg(y)) => intern(Neg(intern(Div(a, y)))),
                _ => raw(Div(a, b)),
            },
        },
        Neg(a) => match (c(a), node(a)) {
            (Some(x), _) => constant(-x),
            (_, Neg(x)) => x,
            _ => raw(Neg(a)),
        },
        Sin(a) => match (c(a), node(a)) {
            (Some(x), _) => constant(x.sin()),
            (_, Neg(x)) => intern(Neg(intern(Sin(x)))),
            _ => raw(Sin(a)),
        },
        Cos(a) => match (c(a), node(a)) {
            (Some(x), _) => constant(x.cos()),
            (_, Neg(x)) => intern(Cos(x)),
            _ => raw(Cos(a)),
        },
        Sqrt(a) => match c(a) {
            Some(x) => constant(x.sqrt()),
            None => raw(Sqrt(a)),
        },
        Abs(a) => match (c(a), node(a)) {
            (Some(x), _) => constant(x.abs()),
            (_, Neg(x)) => intern(Abs(x)),
            (_, Abs(_)) => a,
            _ => raw(Abs(a)),
        },
        Sign(a) => match (c(a), node(a)) {
            (Some(x), _) => constant(signum0(x)),
            (_, Neg(x)) => intern(Neg(intern(Sign(x)))),
            _ => raw(Sign(a)),
        },
        Const(_) | Var(_) => raw(n),
    }
}

//! Tests of the symbolic core against plain f64 arithmetic and finite differences.

use super::*;

fn at(x: f64, y: f64) -> impl Fn(&Var) -> f64 {
    move |v: &Var| if v.group == "x" { x } else { y }
}

#[test]
fn identities_and_folding() {
    reset();
    let x = var("x", 0);
    assert_eq!(x * 0.0, constant(0.0));
    assert_eq!(x * 1.0, x);
    assert_eq!(x + 0.0, x);
    assert_eq!(-(-x), x);
    assert_eq!(x - x, constant(0.0));
    assert_eq!(constant(2.0) * 3.0 + 1.0, constant(7.0));
    assert_eq!(x / 1.0, x);
    assert_eq!((-x) * (-x), x * x);
    assert_eq!(2.0 * (3.0 * x), 6.0 * x);
    assert_eq!((-x).cos(), x.cos());
    assert_eq!((-x).sin(), -(x.sin()));
}

#[test]
fn hash_consing_shares_subexpressions() {
    reset();
    let (x, y) = (var("x", 0), var("y", 0));
    let a = x * y + x.sin();
    let before = len();
    let b = y * x + x.sin();
    assert_eq!(a, b, "commutative operands are canonicalised");
    assert_eq!(len(), before, "no new node");
    // sin(x) appears once in the emitted schedule even when used many times.
    let outs = [x.sin() * y, x.sin() + y, x.sin() * x.sin()];
    let sins = schedule(&outs)
        .into_iter()
        .filter(|e| matches!(node(*e), Node::Sin(_)))
        .count();
    assert_eq!(sins, 1);
}

#[test]
fn dead_code_is_not_scheduled_and_subtractions_are_fused() {
    reset();
    let (x, y) = (var("x", 0), var("y", 0));
    let _unused = x.cos() * y.sqrt();
    let out = x * y - y.sin();
    let counts = op_counts(&[out]);
    assert_eq!(counts.add, 1);
    assert_eq!(counts.mul, 1);
    assert_eq!(counts.sin, 1);
    assert_eq!(counts.neg, 0, "a − b needs no negation");
    assert_eq!(counts.cos + counts.sqrt, 0, "dead code removed");
}

#[test]
fn evaluation_matches_f64() {
    reset();
    let (x, y) = (var("x", 0), var("y", 0));
    let e = (x * y + 3.0).sqrt() / (1.0 + x.cos().abs()) - y.sign() * x.sin();
    let got = eval(&[e], &at(0.7, -1.3))[0];
    let (xv, yv): (f64, f64) = (0.7, -1.3);
    let expected = (xv * yv + 3.0).sqrt() / (1.0 + xv.cos().abs()) - yv.signum() * xv.sin();
    assert!((got - expected).abs() < 1e-15);
}

#[test]
fn partial_derivatives_match_finite_differences() {
    reset();
    let (x, y) = (var("x", 0), var("y", 0));
    let e = (x * y).sin() * x.sqrt() / (2.0 + y.cos()) + x * x.abs();
    let dx = partial(e, x);
    let dy = partial(e, y);
    let h = 1e-6;
    for &(xv, yv) in &[(0.3, 0.4), (1.7, -2.0), (0.9, 5.0)] {
        let f = |a: f64, b: f64| eval(&[e], &at(a, b))[0];
        let fd_x = (f(xv + h, yv) - f(xv - h, yv)) / (2.0 * h);
        let fd_y = (f(xv, yv + h) - f(xv, yv - h)) / (2.0 * h);
        let d = eval(&[dx, dy], &at(xv, yv));
        assert!((d[0] - fd_x).abs() < 1e-7, "{} vs {fd_x}", d[0]);
        assert!((d[1] - fd_y).abs() < 1e-7, "{} vs {fd_y}", d[1]);
    }
}

#[test]
fn time_derivative_follows_the_chain_rule() {
    reset();
    // d/dt [sin(q)·q̇] = cos(q)·q̇² + sin(q)·q̈, with θ constant.
    let (q, qd, qdd, theta) = (var("q", 0), var("qd", 0), var("qdd", 0), var("theta", 0));
    let e = q.sin() * qd * theta;
    let rate = |v: &Var| match v.group.as_str() {
        "q" => Some(var("qd", v.index)),
        "qd" => Some(var("qdd", v.index)),
        _ => None,
    };
    let de = time_derivatives(&[e], &rate)[0];
    let expected = (q.cos() * qd * qd + q.sin() * qdd) * theta;
    let value = |v: &Var| match v.group.as_str() {
        "q" => 0.4,
        "qd" => -1.1,
        "qdd" => 2.5,
        _ => 0.8,
    };
    let got = eval(&[de, expected], &value);
    assert!((got[0] - got[1]).abs() < 1e-15);
}

/// `len` counts the nodes built, shared ones once; `reset` empties the graph and handles start
/// again from 0.
#[test]
fn len_counts_shared_nodes_once_and_reset_empties_the_graph() {
    reset();
    assert_eq!(len(), 0);
    let (x, y) = (var("x", 0), var("y", 0));
    let _ = x * y;
    assert_eq!(len(), 3, "x, y and x·y");
    let _ = y * x;
    let _ = x.sin();
    assert_eq!(len(), 4, "y·x is x·y; sin(x) is new");
    reset();
    assert_eq!(len(), 0);
    assert_eq!(var("y", 0).id(), 0);
}

/// A snapshot equals its clones only (another snapshot of the same graph is another graph)
/// and says how many nodes it froze.
#[test]
fn snapshots_compare_by_identity_and_show_their_size() {
    reset();
    let x = var("x", 0);
    let _ = x.cos();
    let s = snapshot();
    assert_eq!(format!("{s:?}"), "Snapshot(2 nodes)");
    assert_eq!(s, s.clone());
    assert_ne!(s, snapshot());
}

/// The identities hold with the constant on either side: 0 + x, x·c and c·x fold alike, so
/// c₁·(x·c₂) = (c₁·c₂)·x whichever side x·c₂ was written with its constant.
#[test]
fn identities_hold_with_the_constant_on_either_side() {
    reset();
    let x = var("x", 0);
    assert_eq!(0.0 + x, x);
    assert_eq!(x + 0.0, x);
    assert_eq!(0.0 * x, constant(0.0));
    assert_eq!(1.0 * x, x);
    assert_eq!(2.0 * (x * 3.0), 6.0 * x);
    assert_eq!((x * 3.0) * 2.0, 6.0 * x);
    assert_eq!(x * 3.0, 3.0 * x);
}

/// sgn as the DAG means it (−1, 0, +1, and 0 for ±0 and NaN), in constant folding and in the
/// interpreter alike.
#[test]
fn sign_is_zero_at_zero_and_nan() {
    for (v, s) in [
        (2.5, 1.0),
        (-0.1, -1.0),
        (0.0, 0.0),
        (-0.0, 0.0),
        (f64::NAN, 0.0),
    ] {
        assert_eq!(graph::signum0(v).to_bits(), f64::to_bits(s), "sgn({v})");
        reset();
        assert_eq!(as_const(constant(v).sign()), Some(s));
        let x = var("x", 0);
        assert_eq!(eval(&[x.sign()], &|_: &Var| v), [s]);
    }
}

/// Every rule of `intern` gives the simplified node itself, not just an equal value (the
/// interpreter cannot tell them apart; the operation counts and the emitted code can): sums and
/// products with 0, ±1 and negated operands, quotients, and constant folding of every unary
/// node.
#[test]
fn each_simplification_rule_builds_the_simplified_node() {
    reset();
    let (x, y) = (var("x", 0), var("y", 0));
    // Sums.
    assert_eq!(-x + x, constant(0.0));
    assert_eq!(x + -x, constant(0.0));
    assert_eq!((-x) + (-y), -(x + y));
    // Products.
    assert_eq!(-1.0 * x, -x);
    assert_eq!(x * -1.0, -x);
    assert_eq!((-x) * y, -(x * y));
    assert_eq!(x * (-y), -(x * y));
    assert_eq!((-x) * (-y), x * y);
    assert_eq!(node(2.0 * (x * y)), Node::Mul(constant(2.0), x * y));
    assert_eq!(node((x * y) * 2.0), Node::Mul(constant(2.0), x * y));
    // Quotients.
    assert_eq!(constant(7.0) / 2.0, constant(3.5));
    assert_eq!(0.0 / x, constant(0.0));
    assert_eq!(x / -1.0, -x);
    assert_eq!((-x) / y, -(x / y));
    assert_eq!(x / (-y), -(x / y));
    // Unary nodes: constants fold, signs move out (or vanish), |·| is idempotent.
    let c = 0.8;
    assert_eq!(-constant(c), constant(-c));
    assert_eq!(constant(c).sin(), constant(c.sin()));
    assert_eq!(constant(c).cos(), constant(c.cos()));
    assert_eq!(constant(c).sqrt(), constant(c.sqrt()));
    assert_eq!(constant(-c).abs(), constant(c));
    assert_eq!((-x).abs(), x.abs());
    assert_eq!(x.abs().abs(), x.abs());
    assert_eq!(constant(-c).sign(), constant(-1.0));
    assert_eq!((-x).sign(), -(x.sign()));
}

/// `square`, `sum` and `+=` build x·x, the sum of the terms (0 for none) and a + b, checked by
/// value and by node.
#[test]
fn square_sum_and_add_assign_build_what_they_say() {
    reset();
    let (x, y) = (var("x", 0), var("y", 0));
    assert_eq!(x.square(), x * x);
    assert_eq!(sum([]), constant(0.0));
    assert_eq!(sum([x]), x);
    assert_eq!(sum([x, y, x]), (x + y) + x);
    let mut acc = x;
    acc += y;
    assert_eq!(acc, x + y);
    let got = eval(
        &[(x + 3.0).square(), sum([x, y, 2.0.into()]), acc],
        &at(1.5, -4.0),
    );
    assert_eq!(got, [20.25, -0.5, -2.5]);
}

/// `OpCounts` adds its fields up (fused pairs excluded: they stay counted in add and mul),
/// scales, accumulates and prints field by field; `op_counts` puts each node kind in its own
/// field. Distinct powers of two make every field's contribution visible.
#[test]
fn op_counts_count_each_kind_once_and_add_up() {
    let c = OpCounts {
        fused: 100,
        add: 1,
        mul: 2,
        div: 4,
        neg: 8,
        sin: 16,
        cos: 32,
        sqrt: 64,
        abs: 128,
        sign: 256,
    };
    assert_eq!(c.total(), 511);
    let mut d = c * 3;
    assert_eq!(
        d,
        OpCounts {
            fused: 300,
            add: 3,
            mul: 6,
            div: 12,
            neg: 24,
            sin: 48,
            cos: 96,
            sqrt: 192,
            abs: 384,
            sign: 768,
        }
    );
    d += c;
    assert_eq!(d, c * 4);
    assert_eq!(
        c.to_string(),
        "511 ops: 1 add/sub, 2 mul, 4 div, 8 neg, 16 sin, 32 cos, 64 sqrt, 128 abs, 256 sgn"
    );
    assert_eq!(
        c.fused_note().as_deref(),
        Some("100 add/mul pairs emitted as fused multiply-adds")
    );
    assert_eq!(OpCounts::default().fused_note(), None);

    reset();
    let (x, y) = (var("x", 0), var("y", 0));
    let outs = [x / y, -(x.sin()), x.cos().sqrt(), y.abs().sign(), x * y + y];
    let one = OpCounts {
        fused: 1,
        add: 1,
        mul: 1,
        div: 1,
        neg: 1,
        sin: 1,
        cos: 1,
        sqrt: 1,
        abs: 1,
        sign: 1,
    };
    assert_eq!(op_counts(&outs), one);
}

/// An addition reads through a negated operand on either side (it is emitted as a subtraction),
/// and a product that is also an output is stored, so it is not fused into the addition that
/// reads it.
#[test]
fn subtractions_read_through_either_operand_and_outputs_are_not_fused() {
    reset();
    let (x, y) = (var("x", 0), var("y", 0));
    let n = -(x.sin());
    let later = y.cos();
    let c = op_counts(&[n + later]);
    assert_eq!(
        (c.add, c.neg, c.sin, c.cos),
        (1, 0, 1, 1),
        "cos(y) − sin(x)"
    );
    let c = op_counts(&[later + n]);
    assert_eq!((c.add, c.neg), (1, 0));
    let p = x * y;
    let s = p + y.sin();
    assert_eq!(op_counts(&[s]).fused, 1);
    assert_eq!(op_counts(&[p, s]).fused, 0, "x·y is stored as an output");
    assert_eq!(op_counts(&[p, s]).mul, 1);
}

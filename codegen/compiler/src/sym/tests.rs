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

//! Arithmetic on [`Expr`] handles, so kernels read like the thesis' equations.

use super::graph::{constant, intern, Expr, Node};
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

impl Expr {
    pub fn sin(self) -> Expr {
        intern(Node::Sin(self))
    }
    pub fn cos(self) -> Expr {
        intern(Node::Cos(self))
    }
    pub fn sqrt(self) -> Expr {
        intern(Node::Sqrt(self))
    }
    pub fn abs(self) -> Expr {
        intern(Node::Abs(self))
    }
    pub fn sign(self) -> Expr {
        intern(Node::Sign(self))
    }
    pub fn square(self) -> Expr {
        self * self
    }
}

impl From<f64> for Expr {
    fn from(v: f64) -> Expr {
        constant(v)
    }
}

/// Sum of many terms (0 for none).
pub fn sum(terms: impl IntoIterator<Item = Expr>) -> Expr {
    terms.into_iter().fold(constant(0.0), |a, b| a + b)
}

macro_rules! binary {
    ($trait:ident, $method:ident, $body:expr) => {
        impl $trait for Expr {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                let f: fn(Expr, Expr) -> Expr = $body;
                f(self, rhs)
            }
        }
        impl $trait<f64> for Expr {
            type Output = Expr;
            fn $method(self, rhs: f64) -> Expr {
                self.$method(constant(rhs))
            }
        }
        impl $trait<Expr> for f64 {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                constant(self).$method(rhs)
            }
        }
    };
}

binary!(Add, add, |a, b| intern(Node::Add(a, b)));
binary!(Sub, sub, |a, b| intern(Node::Add(a, intern(Node::Neg(b)))));
binary!(Mul, mul, |a, b| intern(Node::Mul(a, b)));
binary!(Div, div, |a, b| intern(Node::Div(a, b)));

impl Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        intern(Node::Neg(self))
    }
}

impl AddAssign for Expr {
    fn add_assign(&mut self, rhs: Expr) {
        *self = *self + rhs;
    }
}

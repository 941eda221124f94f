//! Smooth reference trajectories ("All the designed trajectories are smooth polynomials",
//! §11.2.2): quintic rest-to-rest segments and piecewise schedules of waypoints.
//!
//! A quintic from x0 at t0 to x1 at t1 with zero velocity and acceleration at both ends:
//!
//! ```text
//! τ = (t − t0)/T,  s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,  x = x0 + Δ·s,  ẋ = Δ·s′/T,  ẍ = Δ·s″/T²
//! ```
//!
//! with T = t1 − t0, Δ = x1 − x0; it holds x0 before t0 and x1 after t1. A [`Schedule`] of
//! waypoints (t_k, x_k) is a chain of such segments, so value, rate and acceleration are
//! continuous everywhere (the jerk is not, at the waypoints).

use crate::error::SimError;
use crate::prelude::*;

/// Value and its first two time derivatives at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point {
    pub value: f64,
    pub rate: f64,
    pub accel: f64,
}

/// One rest-to-rest quintic segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quintic {
    pub t0: f64,
    pub t1: f64,
    pub x0: f64,
    pub x1: f64,
}

impl Quintic {
    /// A segment with `t1 > t0`, all finite.
    pub fn new(t0: f64, t1: f64, x0: f64, x1: f64) -> Result<Self, SimError> {
        if !([t0, t1, x0, x1].iter().all(|v| v.is_finite()) && t1 > t0) {
            return Err(SimError::BadConfig(format!(
                "quintic from ({t0}, {x0}) to ({t1}, {x1}): finite, t1 > t0"
            )));
        }
        Ok(Quintic { t0, t1, x0, x1 })
    }

    /// Value, rate and acceleration at `t` (held constant outside [t0, t1]).
    pub fn eval(&self, t: f64) -> Point {
        let duration = self.t1 - self.t0;
        let tau = ((t - self.t0) / duration).clamp(0.0, 1.0);
        let d = self.x1 - self.x0;
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let s1 = 30.0 * t2 * (1.0 - tau) * (1.0 - tau);
        let s2 = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau);
        Point {
            value: self.x0 + d * s,
            rate: d * s1 / duration,
            accel: d * s2 / (duration * duration),
        }
    }
}

/// A piecewise schedule: rest-to-rest quintics between consecutive waypoints.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    knots: Vec<(f64, f64)>,
}

impl Schedule {
    /// Waypoints `(t_k, x_k)` with strictly increasing times (at least one).
    pub fn new(knots: &[(f64, f64)]) -> Result<Self, SimError> {
        if knots.is_empty() {
            return Err(SimError::BadConfig("a schedule needs a waypoint".into()));
        }
        if !knots.iter().all(|(t, x)| t.is_finite() && x.is_finite()) {
            return Err(SimError::BadConfig(format!(
                "schedule waypoints {knots:?} must be finite"
            )));
        }
        if knots.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err(SimError::BadConfig(format!(
                "schedule times {knots:?} must increase strictly"
            )));
        }
        Ok(Schedule {
            knots: knots.to_vec(),
        })
    }

    /// A constant.
    pub fn constant(x: f64) -> Result<Self, SimError> {
        Schedule::new(&[(0.0, x)])
    }

    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
    }

    /// Value, rate and acceleration at `t`.
    pub fn eval(&self, t: f64) -> Point {
        let first = self.knots[0];
        if t <= first.0 || self.knots.len() == 1 {
            return Point {
                value: first.1,
                ..Point::default()
            };
        }
        for w in self.knots.windows(2) {
            let ((t0, x0), (t1, x1)) = (w[0], w[1]);
            if t <= t1 {
                return Quintic { t0, t1, x0, x1 }.eval(t);
            }
        }
        Point {
            value: self.knots[self.knots.len() - 1].1,
            ..Point::default()
        }
    }
}

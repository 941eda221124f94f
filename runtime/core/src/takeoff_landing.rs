//! The ground phases of a mission that starts and ends on the ground (mission-file sections
//! `[takeoff]` and `[landing]`, [`crate::mission_file`]). Not in the thesis, whose missions
//! start and end in hover.
//!
//! Time line: `[0, spinup]` on the ground (the rotors spin up, the altitude reference is the
//! resting height); `[spinup, spinup + duration]` the climb by `height` (quintic rest-to-rest,
//! [`crate::trajectory`]); then the file's own waypoints, their times shifted by
//! `spinup + duration` and the altitude relative to the take-off height; then the landing:
//! the altitude reference descends at `rate_m_s` ([`Descent`]) to `depth` below the resting
//! height, so that after touchdown the controller keeps pushing down and its thrust falls
//! (what PX4's land detector waits for, [`crate::land_detector`]); `settle` seconds after the
//! descent's end the mission ends.

use crate::error::SimError;
use crate::prelude::*;
use crate::trajectory::Point;

/// Smoothing time of the descent's speed changes (s).
pub const DESCENT_RAMP: f64 = 1.0;

/// A straight descent from `from` to `to` (< `from`) starting at `start`: the speed rises to
/// `rate` over [`DESCENT_RAMP`] (`3τ² − 2τ³`, so the acceleration is continuous), holds, and
/// falls back to 0 on arrival. Shorter descents use a shorter ramp and never reach `rate`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Descent {
    pub start: f64,
    pub from: f64,
    pub to: f64,
    pub rate: f64,
    ramp: f64,
    total: f64,
}

impl Descent {
    pub fn new(start: f64, from: f64, to: f64, rate: f64) -> Result<Self, SimError> {
        let dist = from - to;
        if !([start, from, to].iter().all(|x| x.is_finite())
            && rate.is_finite()
            && rate > 0.0
            && dist >= 0.0)
        {
            return Err(SimError::BadConfig(format!(
                "descent from {from} m to {to} m at {rate} m/s from t = {start} s"
            )));
        }
        let ramp = DESCENT_RAMP.min(dist / rate);
        let total = if dist > 0.0 {
            2.0 * ramp + (dist - rate * ramp) / rate
        } else {
            0.0
        };
        Ok(Descent {
            start,
            from,
            to,
            rate,
            ramp,
            total,
        })
    }

    /// Length of the descent (s).
    pub fn duration(&self) -> f64 {
        self.total
    }

    /// When it arrives (s).
    pub fn end(&self) -> f64 {
        self.start + self.total
    }

    /// The altitude reference at `t` (before the start: `from`; after the end: `to`).
    pub fn eval(&self, t: f64) -> Point {
        let (v, tr, total) = (self.rate, self.ramp, self.total);
        let s = t - self.start;
        let hold = |value| Point {
            value,
            rate: 0.0,
            accel: 0.0,
        };
        if s <= 0.0 || total <= 0.0 {
            return hold(self.from);
        }
        if s >= total {
            return hold(self.to);
        }
        // Distance, speed and its derivative along the descent.
        let ramp_up = |tau: f64| {
            (
                v * tr * (tau.powi(3) - 0.5 * tau.powi(4)),
                v * (3.0 * tau * tau - 2.0 * tau.powi(3)),
                v * (6.0 * tau - 6.0 * tau * tau) / tr,
            )
        };
        let (d, speed, acc) = if s < tr {
            ramp_up(s / tr)
        } else if s <= total - tr {
            (0.5 * v * tr + v * (s - tr), v, 0.0)
        } else {
            let (d, sp, a) = ramp_up((total - s) / tr);
            (self.from - self.to - d, sp, -a)
        };
        Point {
            value: self.from - d,
            rate: -speed,
            accel: -acc,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descent_is_smooth_and_arrives() {
        for (from, to, rate) in [(1.2, -0.2, 0.3), (0.1, 0.0, 0.5), (1.0, 1.0, 0.3)] {
            let d = Descent::new(2.0, from, to, rate).unwrap();
            let h = 1e-6;
            let mut t = 1.9;
            while t < d.end() + 0.1 {
                let (a, b, c) = (d.eval(t - h), d.eval(t), d.eval(t + h));
                assert!(
                    ((c.value - a.value) / (2.0 * h) - b.rate).abs() < 1e-6,
                    "{t}"
                );
                assert!(
                    ((c.rate - a.rate) / (2.0 * h) - b.accel).abs() < 1e-4,
                    "{t}"
                );
                assert!(b.rate <= 1e-12 && -b.rate <= rate + 1e-12);
                t += 0.0137;
            }
            assert_eq!(d.eval(d.end() + 1.0).value, to);
            assert_eq!(d.eval(0.0).value, from);
        }
        let d = Descent::new(0.0, 1.3, -0.2, 0.3).unwrap();
        assert!((d.duration() - (1.5 / 0.3 + 1.0)).abs() < 1e-12);
        assert!(Descent::new(0.0, 0.0, 1.0, 0.3).is_err());
        assert!(Descent::new(0.0, 1.0, 0.0, 0.0).is_err());
    }
}

//! The references `fly` builds itself, around the mission: the take-off before it, the landing
//! after it, and the fail-safe descent. All hold the horizontal position and yaw where the
//! manoeuvre began, level the base, and move the joints to a pose by a quintic (the mission's
//! start pose: the stow pose of the arm). The end-effector references are the kinematics of
//! these, as in the missions, so every scenario's controller can fly them. No heap.
//!
//! - **Take-off:** z by a quintic from the armed height up by `height` in `duration`.
//! - **Descent** (landing and fail-safe): the vertical speed ramps to `rate` in
//!   [`RAMP_S`], then z falls at `rate` until touchdown; below the ground the reference keeps
//!   falling, so that the position loop lowers the thrust and the land detector sees it.

use aerovdc_core::control::{Desired, Ref3, MAX_ARM};
use aerovdc_core::missions::EeKinematics;
use aerovdc_core::trajectory::Quintic;
use aerovdc_core::SimError;

/// Time for the descent rate to ramp up (s).
pub const RAMP_S: f64 = 1.0;

/// The vertical part of a manoeuvre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Vertical {
    /// Up by `height` (m) in `duration` (s).
    Climb { height: f64, duration: f64 },
    /// Down at `rate` (m/s, > 0), from the vertical speed `from_speed` (m/s) at the start: a
    /// descent begun while climbing first brakes the climb (without mocap the controller sees
    /// only the reference's velocity, so the reference must start from the real one).
    Descend { rate: f64, from_speed: f64 },
}

/// One manoeuvre from time `t0`.
#[derive(Clone)]
pub struct Maneuver {
    t0: f64,
    start: [f64; 3],
    yaw: f64,
    vertical: Vertical,
    joints: [Option<Quintic>; MAX_ARM],
    n_arm: usize,
    ee: EeKinematics,
}

impl Maneuver {
    /// From `start` (position) and `yaw` at `t0`, joints from `q0` to `q1` in `joint_s`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        t0: f64,
        start: [f64; 3],
        yaw: f64,
        vertical: Vertical,
        q0: &[f64],
        q1: &[f64],
        joint_s: f64,
        ee: EeKinematics,
    ) -> Result<Self, SimError> {
        let n_arm = q0.len().min(q1.len()).min(MAX_ARM);
        let mut joints = [None; MAX_ARM];
        for j in 0..n_arm {
            joints[j] = Some(Quintic::new(t0, t0 + joint_s.max(1e-3), q0[j], q1[j])?);
        }
        let ok = match vertical {
            Vertical::Climb { height, duration } => {
                height.is_finite() && duration.is_finite() && duration > 0.0
            }
            Vertical::Descend { rate, from_speed } => {
                rate.is_finite() && rate > 0.0 && from_speed.is_finite()
            }
        };
        if !ok || !start.iter().chain([&yaw, &t0]).all(|x| x.is_finite()) {
            return Err(SimError::BadConfig(format!(
                "manoeuvre {vertical:?} from {start:?}, yaw {yaw}: not finite or not positive"
            )));
        }
        Ok(Maneuver {
            t0,
            start,
            yaw,
            vertical,
            joints,
            n_arm,
            ee,
        })
    }

    /// When it began (s).
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// Where it began.
    pub fn start(&self) -> [f64; 3] {
        self.start
    }

    /// When the vertical part is done (a climb's end; a descent never is).
    pub fn end(&self) -> f64 {
        match self.vertical {
            Vertical::Climb { duration, .. } => self.t0 + duration,
            Vertical::Descend { .. } => f64::INFINITY,
        }
    }

    /// The references at `t`.
    pub fn desired(&self, t: f64) -> Result<Desired, SimError> {
        let tau = (t - self.t0).max(0.0);
        let (z, vz, az) = match self.vertical {
            Vertical::Climb { height, duration } => {
                let p = Quintic::new(0.0, duration, 0.0, height)?.eval(tau);
                (p.value, p.rate, p.accel)
            }
            Vertical::Descend {
                rate,
                from_speed: v0,
            } => {
                // The speed ramps linearly from v0 to −rate in RAMP_S, then stays.
                let a = (-rate - v0) / RAMP_S;
                if tau < RAMP_S {
                    (v0 * tau + a * tau * tau / 2.0, v0 + a * tau, a)
                } else {
                    let ramp = v0 * RAMP_S + a * RAMP_S * RAMP_S / 2.0;
                    (ramp - rate * (tau - RAMP_S), -rate, 0.0)
                }
            }
        };
        let mut d = Desired {
            base_position: Ref3 {
                value: [self.start[0], self.start[1], self.start[2] + z],
                rate: [0.0, 0.0, vz],
                accel: [0.0, 0.0, az],
            },
            base_euler: Ref3 {
                value: [0.0, 0.0, self.yaw],
                ..Ref3::default()
            },
            ..Desired::default()
        };
        for j in 0..self.n_arm {
            if let Some(q) = &self.joints[j] {
                let p = q.eval(t);
                d.joints[j] = p.value;
                d.joint_rates[j] = p.rate;
                d.joint_accels[j] = p.accel;
            }
        }
        let (p, e) = (self.ee)(&d)?;
        d.ee_position = p;
        d.ee_euler = e;
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn ee() -> EeKinematics {
        Arc::new(|d: &Desired| Ok((d.base_position, d.base_euler)))
    }

    #[test]
    fn a_climb_rises_by_its_height_and_a_descent_falls_at_its_rate() {
        let up = Maneuver::new(
            2.0,
            [1.0, 2.0, 0.1],
            0.3,
            Vertical::Climb {
                height: 1.0,
                duration: 4.0,
            },
            &[0.0, 1.0],
            &[0.5, 1.0],
            2.0,
            ee(),
        )
        .unwrap();
        let a = up.desired(2.0).unwrap();
        let b = up.desired(6.0).unwrap();
        assert_eq!(a.base_position.value, [1.0, 2.0, 0.1]);
        assert!((b.base_position.value[2] - 1.1).abs() < 1e-12);
        assert_eq!(b.base_euler.value, [0.0, 0.0, 0.3]);
        assert!((b.joints[0] - 0.5).abs() < 1e-12 && (a.joints[0]).abs() < 1e-12);
        assert_eq!(up.end(), 6.0);

        let down = Maneuver::new(
            0.0,
            [0.0; 3],
            0.0,
            Vertical::Descend {
                rate: 0.4,
                from_speed: 0.0,
            },
            &[],
            &[],
            1.0,
            ee(),
        )
        .unwrap();
        let c = down.desired(3.0).unwrap();
        assert!((c.base_position.rate[2] + 0.4).abs() < 1e-12);
        assert!((c.base_position.value[2] + 0.4 * 2.5).abs() < 1e-12);
        // The ramp is continuous in position and speed.
        let (x, y) = (
            down.desired(RAMP_S - 1e-9).unwrap(),
            down.desired(RAMP_S).unwrap(),
        );
        assert!((x.base_position.value[2] - y.base_position.value[2]).abs() < 1e-8);
        assert!((x.base_position.rate[2] - y.base_position.rate[2]).abs() < 1e-8);
        // Begun while climbing at 0.5 m/s: the reference starts at that speed.
        let braking = Maneuver::new(
            0.0,
            [0.0; 3],
            0.0,
            Vertical::Descend {
                rate: 0.4,
                from_speed: 0.5,
            },
            &[],
            &[],
            1.0,
            ee(),
        )
        .unwrap();
        assert!((braking.desired(0.0).unwrap().base_position.rate[2] - 0.5).abs() < 1e-12);
        assert!((braking.desired(2.0).unwrap().base_position.rate[2] + 0.4).abs() < 1e-12);
    }

    #[test]
    fn bad_manoeuvres_are_refused() {
        let bad = Vertical::Descend {
            rate: -1.0,
            from_speed: 0.0,
        };
        assert!(Maneuver::new(0.0, [0.0; 3], 0.0, bad, &[], &[], 1.0, ee()).is_err());
        let nan = Vertical::Climb {
            height: f64::NAN,
            duration: 1.0,
        };
        assert!(Maneuver::new(0.0, [0.0; 3], 0.0, nan, &[], &[], 1.0, ee()).is_err());
    }
}

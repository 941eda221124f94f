//! Touchdown detection for `fly`'s landings, in the manner of PX4's multicopter land detector:
//! every criterion held for a time before "landed" is declared, so that a single quiet cycle in
//! the air never disarms.
//!
//! The criteria, each with its `fly` option default:
//!
//! | criterion | default |
//! |---|---|
//! | vertical speed, from mocap | \|v_z\| < 0.15 m/s |
//! | horizontal speed | < 0.3 m/s |
//! | body rates | < 0.35 rad/s |
//! | collective thrust (rotor-speed estimate) | < 40 % of hover |
//! | all of them held | 0.5 s |
//!
//! In the air, thrust below 40 % of hover accelerates the aircraft downward at more than 0.6 g,
//! which breaks the speed criterion within the hold time: a landing reference that keeps
//! descending below the ground (`crate::maneuver`) lowers the thrust only once the ground
//! holds the aircraft.

/// The thresholds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TouchdownConfig {
    pub max_vertical_speed: f64,
    pub max_horizontal_speed: f64,
    pub max_body_rate: f64,
    pub max_thrust_fraction: f64,
    pub hold_s: f64,
}

impl Default for TouchdownConfig {
    fn default() -> Self {
        TouchdownConfig {
            max_vertical_speed: 0.15,
            max_horizontal_speed: 0.3,
            max_body_rate: 0.35,
            max_thrust_fraction: 0.4,
            hold_s: 0.5,
        }
    }
}

/// One cycle's inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TouchdownInput {
    pub vertical_speed: f64,
    pub horizontal_speed: f64,
    pub body_rate: f64,
    pub thrust_fraction: f64,
}

/// The detector: [`Touchdown::update`] returns true once every criterion held for `hold_s`.
#[derive(Clone, Copy, Debug)]
pub struct Touchdown {
    config: TouchdownConfig,
    held_s: f64,
}

impl Touchdown {
    pub fn new(config: TouchdownConfig) -> Self {
        Touchdown {
            config,
            held_s: 0.0,
        }
    }

    /// Feeds one cycle of `dt` seconds. Non-finite inputs reset the hold.
    pub fn update(&mut self, x: &TouchdownInput, dt: f64) -> bool {
        let c = &self.config;
        let quiet = x.vertical_speed.abs() < c.max_vertical_speed
            && x.horizontal_speed < c.max_horizontal_speed
            && x.body_rate < c.max_body_rate
            && x.thrust_fraction < c.max_thrust_fraction;
        if quiet && dt.is_finite() && dt > 0.0 {
            self.held_s += dt;
        } else {
            self.held_s = 0.0;
        }
        self.held_s + 1e-9 >= c.hold_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const QUIET: TouchdownInput = TouchdownInput {
        vertical_speed: 0.02,
        horizontal_speed: 0.01,
        body_rate: 0.05,
        thrust_fraction: 0.2,
    };

    #[test]
    fn every_criterion_must_hold_for_the_hold_time() {
        let dt: f64 = 1.0 / 340.0;
        let mut d = Touchdown::new(TouchdownConfig::default());
        let cycles = (0.5 / dt).ceil() as usize;
        for _ in 0..cycles - 1 {
            assert!(!d.update(&QUIET, dt));
        }
        assert!(d.update(&QUIET, dt));
        let breaks = [
            TouchdownInput {
                vertical_speed: -0.3,
                ..QUIET
            },
            TouchdownInput {
                horizontal_speed: 0.5,
                ..QUIET
            },
            TouchdownInput {
                body_rate: 1.0,
                ..QUIET
            },
            TouchdownInput {
                thrust_fraction: 0.9,
                ..QUIET
            },
            TouchdownInput {
                vertical_speed: f64::NAN,
                ..QUIET
            },
        ];
        for b in breaks {
            let mut d = Touchdown::new(TouchdownConfig::default());
            for k in 0..3 * cycles {
                // One loud cycle in every hold time: never landed.
                let x = if k % (cycles / 2) == 0 { b } else { QUIET };
                assert!(!d.update(&x, dt), "{b:?}");
            }
        }
    }
}

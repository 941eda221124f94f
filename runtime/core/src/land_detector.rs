//! Touchdown detection in the manner of PX4's multicopter land detector
//! (`src/modules/land_detector/MulticopterLandDetector.cpp`): three stages, each a condition
//! that must hold for a third of the trigger time, left at once when a condition fails. Not in
//! the thesis, whose missions end in hover.
//!
//! | stage | condition (all of) | held for |
//! |---|---|---|
//! | [`LandState::GroundContact`] | \|v_z\| ≤ `vertical_speed_max`, \|v_xy\| ≤ `horizontal_speed_max`, thrust ≤ `ground_contact_thrust` | `trigger_time`/3 |
//! | [`LandState::MaybeLanded`] | ground contact, thrust ≤ `maybe_landed_thrust`, \|ω_xy\| ≤ `rotation_max` | `trigger_time`/3 |
//! | [`LandState::Landed`] | maybe landed | `trigger_time`/3 |
//!
//! Once maybe landed, the vertical speed and rotation limits widen by `widening` (PX4: 2.5),
//! as the estimates are noisy on the ground. The thrust is the commanded collective thrust as a
//! fraction of the hover thrust (PX4 measures it within [min, hover] throttle; with a minimum
//! of 0 the two agree). Non-finite inputs count as movement; a non-finite or negative `dt`
//! advances no timer.
//!
//! Defaults ([`LandDetectorConfig::default`]) are PX4's: `LNDMC_Z_VEL_MAX` 0.25 m/s,
//! `LNDMC_XY_VEL_MAX` 1.5 m/s, `LNDMC_ROT_MAX` 20 °/s, `LNDMC_TRIG_TIME` 1 s, low thrust
//! 0.3 and minimal thrust 0.1 of hover.
//!
//! Pure, `no_std`, no allocation: a few floats of state, one [`LandDetector::update`] per
//! control cycle.

#[allow(unused_imports)]
use crate::prelude::*;

/// The detector's output, in order of increasing confidence.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub enum LandState {
    #[default]
    Flying,
    GroundContact,
    MaybeLanded,
    Landed,
}

/// Thresholds (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LandDetectorConfig {
    /// Largest |vertical speed| on the ground (m/s).
    pub vertical_speed_max: f64,
    /// Largest horizontal speed on the ground (m/s).
    pub horizontal_speed_max: f64,
    /// Largest roll/pitch rate norm once in ground contact (rad/s).
    pub rotation_max: f64,
    /// Low thrust of ground contact, fraction of hover.
    pub ground_contact_thrust: f64,
    /// Minimal thrust of maybe-landed, fraction of hover.
    pub maybe_landed_thrust: f64,
    /// The three stages together (s); each is held for a third of it.
    pub trigger_time: f64,
    /// Factor on the vertical speed and rotation limits once maybe landed.
    pub widening: f64,
}

impl Default for LandDetectorConfig {
    fn default() -> Self {
        LandDetectorConfig {
            vertical_speed_max: 0.25,
            horizontal_speed_max: 1.5,
            rotation_max: 20.0 * core::f64::consts::PI / 180.0,
            ground_contact_thrust: 0.3,
            maybe_landed_thrust: 0.1,
            trigger_time: 1.0,
            widening: 2.5,
        }
    }
}

impl LandDetectorConfig {
    /// True when every threshold is finite and ≥ 0, the trigger time > 0, the widening ≥ 1.
    pub fn is_valid(&self) -> bool {
        let nonneg = [
            self.vertical_speed_max,
            self.horizontal_speed_max,
            self.rotation_max,
            self.ground_contact_thrust,
            self.maybe_landed_thrust,
        ]
        .iter()
        .all(|x| x.is_finite() && *x >= 0.0);
        nonneg
            && self.trigger_time.is_finite()
            && self.trigger_time > 0.0
            && self.widening.is_finite()
            && self.widening >= 1.0
    }
}

/// One cycle's inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LandInputs {
    /// Vertical velocity (m/s, either sign).
    pub vertical_speed: f64,
    /// Horizontal speed |v_xy| (m/s).
    pub horizontal_speed: f64,
    /// Roll/pitch rate norm |ω_xy| (rad/s).
    pub angular_rate: f64,
    /// Commanded collective thrust / hover thrust.
    pub thrust_fraction: f64,
}

/// A condition that becomes true after holding for a time and false at once (PX4's
/// `systemlib::Hysteresis` with no delay from true to false).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Hold {
    held: f64,
    state: bool,
}

impl Hold {
    fn update(&mut self, condition: bool, dt: f64, needed: f64) -> bool {
        if condition {
            self.held += dt;
            if self.held >= needed - 1e-12 {
                self.state = true;
            }
        } else {
            *self = Hold::default();
        }
        self.state
    }
}

/// The detector (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LandDetector {
    config: LandDetectorConfig,
    ground_contact: Hold,
    maybe_landed: Hold,
    landed: Hold,
}

impl LandDetector {
    /// Starts [`LandState::Flying`]; `None` for an invalid configuration.
    pub fn new(config: LandDetectorConfig) -> Option<Self> {
        config.is_valid().then_some(LandDetector {
            config,
            ground_contact: Hold::default(),
            maybe_landed: Hold::default(),
            landed: Hold::default(),
        })
    }

    pub fn config(&self) -> &LandDetectorConfig {
        &self.config
    }

    /// The current state.
    pub fn state(&self) -> LandState {
        if self.landed.state {
            LandState::Landed
        } else if self.maybe_landed.state {
            LandState::MaybeLanded
        } else if self.ground_contact.state {
            LandState::GroundContact
        } else {
            LandState::Flying
        }
    }

    /// Back to [`LandState::Flying`] with every timer cleared.
    pub fn reset(&mut self) {
        self.ground_contact = Hold::default();
        self.maybe_landed = Hold::default();
        self.landed = Hold::default();
    }

    /// One cycle of `dt` seconds.
    pub fn update(&mut self, input: &LandInputs, dt: f64) -> LandState {
        let c = &self.config;
        let dt = if dt.is_finite() && dt > 0.0 { dt } else { 0.0 };
        let stage = c.trigger_time / 3.0;
        let wide = if self.maybe_landed.state {
            c.widening
        } else {
            1.0
        };
        let within = |x: f64, max: f64| x.is_finite() && x.abs() <= max;
        let thrust = input.thrust_fraction;
        let low = |max: f64| thrust.is_finite() && thrust <= max;
        let still = within(input.vertical_speed, c.vertical_speed_max * wide)
            && within(input.horizontal_speed, c.horizontal_speed_max);
        let gc_condition = still && low(c.ground_contact_thrust);
        let gc = self.ground_contact.update(gc_condition, dt, stage);
        let ml_condition =
            gc && low(c.maybe_landed_thrust) && within(input.angular_rate, c.rotation_max * wide);
        let ml = self.maybe_landed.update(ml_condition, dt, stage);
        self.landed.update(ml, dt, stage);
        self.state()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1.0 / 340.0;

    fn landed_input() -> LandInputs {
        LandInputs {
            vertical_speed: 0.0,
            horizontal_speed: 0.0,
            angular_rate: 0.0,
            thrust_fraction: 0.05,
        }
    }

    /// Runs `input` for `secs` from a fresh detector; the state at the end and when each
    /// stage was first reached.
    fn run(input: LandInputs, secs: f64) -> (LandState, [Option<f64>; 3]) {
        let mut d = LandDetector::new(LandDetectorConfig::default()).unwrap();
        let mut first = [None; 3];
        let mut s = LandState::Flying;
        for k in 1..=(secs / DT).round() as usize {
            s = d.update(&input, DT);
            let t = k as f64 * DT;
            for (i, stage) in [
                LandState::GroundContact,
                LandState::MaybeLanded,
                LandState::Landed,
            ]
            .iter()
            .enumerate()
            {
                if s >= *stage && first[i].is_none() {
                    first[i] = Some(t);
                }
            }
        }
        (s, first)
    }

    #[test]
    fn table_of_inputs_and_states() {
        let base = landed_input();
        let with = |f: &dyn Fn(&mut LandInputs)| {
            let mut i = base;
            f(&mut i);
            i
        };
        let cases: [(&str, LandInputs, LandState); 12] = [
            ("still, idle thrust", base, LandState::Landed),
            (
                "zero thrust",
                with(&|i| i.thrust_fraction = 0.0),
                LandState::Landed,
            ),
            (
                "negative thrust counts as zero",
                with(&|i| i.thrust_fraction = -0.2),
                LandState::Landed,
            ),
            (
                "hover thrust",
                with(&|i| i.thrust_fraction = 1.0),
                LandState::Flying,
            ),
            (
                "low but not minimal thrust",
                with(&|i| i.thrust_fraction = 0.2),
                LandState::GroundContact,
            ),
            (
                "descending at 0.5 m/s",
                with(&|i| i.vertical_speed = -0.5),
                LandState::Flying,
            ),
            (
                "climbing at 0.3 m/s",
                with(&|i| i.vertical_speed = 0.3),
                LandState::Flying,
            ),
            (
                "sliding at 2 m/s",
                with(&|i| i.horizontal_speed = 2.0),
                LandState::Flying,
            ),
            (
                "rocking at 30 °/s",
                with(&|i| i.angular_rate = 0.52),
                LandState::GroundContact,
            ),
            (
                "slow vertical 0.2 m/s",
                with(&|i| i.vertical_speed = 0.2),
                LandState::Landed,
            ),
            (
                "NaN speed",
                with(&|i| i.vertical_speed = f64::NAN),
                LandState::Flying,
            ),
            (
                "NaN thrust",
                with(&|i| i.thrust_fraction = f64::NAN),
                LandState::Flying,
            ),
        ];
        for (what, input, expected) in cases {
            assert_eq!(run(input, 2.0).0, expected, "{what}");
        }
    }

    #[test]
    fn each_stage_takes_a_third_of_the_trigger_time() {
        let (_, first) = run(landed_input(), 2.0);
        let third = 1.0 / 3.0;
        for (i, t) in first.iter().enumerate() {
            let t = t.unwrap();
            let expected = (i + 1) as f64 * third;
            assert!(
                (t - expected).abs() <= DT + 1e-9,
                "stage {i}: {t} vs {expected}"
            );
        }
    }

    #[test]
    fn leaves_at_once_and_widens_once_maybe_landed() {
        let mut d = LandDetector::new(LandDetectorConfig::default()).unwrap();
        for _ in 0..340 {
            d.update(&landed_input(), DT);
        }
        assert_eq!(d.state(), LandState::Landed);
        // 0.4 m/s vertical: beyond 0.25, inside 2.5 × 0.25 once maybe landed: stays.
        let mut bumped = landed_input();
        bumped.vertical_speed = 0.4;
        assert_eq!(d.update(&bumped, DT), LandState::Landed);
        // Take-off thrust: flying at once.
        let mut up = landed_input();
        up.thrust_fraction = 1.2;
        assert_eq!(d.update(&up, DT), LandState::Flying);
        // From flying, 0.4 m/s is movement.
        for _ in 0..340 {
            d.update(&bumped, DT);
        }
        assert_eq!(d.state(), LandState::Flying);
        d.reset();
        assert_eq!(d.state(), LandState::Flying);
    }

    #[test]
    fn bad_configurations_and_steps() {
        let bad = [
            LandDetectorConfig {
                trigger_time: 0.0,
                ..Default::default()
            },
            LandDetectorConfig {
                vertical_speed_max: f64::NAN,
                ..Default::default()
            },
            LandDetectorConfig {
                widening: 0.5,
                ..Default::default()
            },
        ];
        for c in bad {
            assert!(LandDetector::new(c).is_none(), "{c:?}");
        }
        let mut d = LandDetector::new(LandDetectorConfig::default()).unwrap();
        for dt in [f64::NAN, -1.0, f64::INFINITY] {
            for _ in 0..1000 {
                d.update(&landed_input(), dt);
            }
            assert_eq!(d.state(), LandState::Flying);
        }
    }
}

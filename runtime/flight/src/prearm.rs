//! Pre-arm checks (in the manner of ArduPilot's `ARMING_CHECK` and PX4's preflight checks):
//! `fly` arms only when every check passes at the moment of the arm command, and reports each
//! failing one by name (`PREARM check=NAME ...` on standard output).
//!
//! | check | passes when |
//! |---|---|
//! | `imu_stream`, `mocap_stream`, `arm_stream` | the stream's rate over the last second ≥ 80 % of nominal |
//! | `attitude_agreement` | mocap roll and pitch within `--prearm-attitude-tol` (0.1 rad) of the flight controller's |
//! | `battery` | the voltage is known and ≥ `--min-battery-v` |
//! | `at_rest` | speed < 0.1 m/s and body rates < 0.1 rad/s |
//! | `level` | roll and pitch within 0.2 rad of level |
//! | `start_yaw` | yaw within 0.3 rad of the mission's start yaw |
//! | `joints_at_start` | every joint within 0.2 rad of the mission's start pose |
//! | `configuration` | a dry run of the controller on the current measurement and the first reference gives a finite command |
//!
//! Pure: the caller measures, [`check`] judges.

// `!(x <= limit)` on purpose: a NaN fails the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::failsafe::Detail;
use aerovdc_core::control::MAX_ARM;
use aerovdc_core::vdc::task::wrap;

/// The limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrearmLimits {
    pub min_rate_fraction: f64,
    pub attitude_tolerance: f64,
    pub min_battery_v: f64,
    pub max_speed: f64,
    pub max_body_rate: f64,
    pub max_tilt: f64,
    pub max_yaw_error: f64,
    pub max_joint_error: f64,
}

impl Default for PrearmLimits {
    fn default() -> Self {
        PrearmLimits {
            min_rate_fraction: 0.8,
            attitude_tolerance: 0.1,
            min_battery_v: 0.0,
            max_speed: 0.1,
            max_body_rate: 0.1,
            max_tilt: 0.2,
            max_yaw_error: 0.3,
            max_joint_error: 0.2,
        }
    }
}

/// A stream's measured and nominal rate (Hz).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rate {
    pub measured: f64,
    pub nominal: f64,
}

/// What the checks look at.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PrearmInputs {
    pub imu: Rate,
    pub mocap: Rate,
    pub arm: Rate,
    /// `[roll, pitch, yaw]` of the flight controller and of mocap.
    pub fc_attitude: [f64; 3],
    pub mocap_attitude: [f64; 3],
    pub battery_v: Option<f64>,
    pub speed: f64,
    pub body_rate: f64,
    pub start_yaw: f64,
    pub joints: [f64; MAX_ARM],
    pub start_joints: [f64; MAX_ARM],
    pub n_arm: usize,
    /// Whether the configuration dry run gave a finite command.
    pub configuration_ok: bool,
}

/// One failing check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Failure {
    pub check: &'static str,
    pub detail: Detail,
}

/// Every failing check, in the table's order (empty: ready to arm).
pub fn check(x: &PrearmInputs, l: &PrearmLimits) -> Vec<Failure> {
    let mut out = Vec::new();
    let mut fail = |check: &'static str, what: &'static str, value: f64, limit: f64| {
        out.push(Failure {
            check,
            detail: Detail::new(what, value, limit),
        })
    };
    for (name, r) in [
        ("imu_stream", x.imu),
        ("mocap_stream", x.mocap),
        ("arm_stream", x.arm),
    ] {
        let need = l.min_rate_fraction * r.nominal;
        if !(r.measured >= need) {
            fail(name, "rate Hz below", r.measured, need);
        }
    }
    let disagree = (0..2)
        .map(|k| wrap(x.fc_attitude[k] - x.mocap_attitude[k]).abs())
        .fold(0.0, f64::max);
    if !(disagree <= l.attitude_tolerance) {
        fail(
            "attitude_agreement",
            "|mocap − fc| roll/pitch rad",
            disagree,
            l.attitude_tolerance,
        );
    }
    match x.battery_v {
        Some(v) if v >= l.min_battery_v => {}
        v => fail(
            "battery",
            "battery V below",
            v.unwrap_or(f64::NAN),
            l.min_battery_v,
        ),
    }
    if !(x.speed < l.max_speed) {
        fail("at_rest", "speed m/s", x.speed, l.max_speed);
    }
    if !(x.body_rate < l.max_body_rate) {
        fail("at_rest", "body rate rad/s", x.body_rate, l.max_body_rate);
    }
    let tilt = x.fc_attitude[0].abs().max(x.fc_attitude[1].abs());
    if !(tilt < l.max_tilt) {
        fail("level", "tilt rad", tilt, l.max_tilt);
    }
    let yaw = wrap(x.mocap_attitude[2] - x.start_yaw).abs();
    if !(yaw < l.max_yaw_error) {
        fail("start_yaw", "|yaw − start| rad", yaw, l.max_yaw_error);
    }
    let joint = (0..x.n_arm.min(MAX_ARM))
        .map(|j| (x.joints[j] - x.start_joints[j]).abs())
        .fold(
            0.0,
            |a: f64, b| if b.is_nan() { f64::NAN } else { a.max(b) },
        );
    if !(joint < l.max_joint_error) {
        fail(
            "joints_at_start",
            "|q − start| rad",
            joint,
            l.max_joint_error,
        );
    }
    if !x.configuration_ok {
        out.push(Failure {
            check: "configuration",
            detail: Detail::text("the controller's dry run gave a non-finite or no command"),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ready() -> PrearmInputs {
        let rate = |hz| Rate {
            measured: hz,
            nominal: hz,
        };
        PrearmInputs {
            imu: rate(340.0),
            mocap: rate(120.0),
            arm: rate(200.0),
            battery_v: Some(24.0),
            n_arm: 2,
            configuration_ok: true,
            ..PrearmInputs::default()
        }
    }

    #[test]
    fn each_failing_check_is_reported_by_name() {
        let limits = PrearmLimits {
            min_battery_v: 21.0,
            ..PrearmLimits::default()
        };
        assert!(check(&ready(), &limits).is_empty());
        type Spoil = fn(&mut PrearmInputs);
        let cases: [(&str, Spoil); 10] = [
            ("imu_stream", |x| x.imu.measured = 100.0),
            ("mocap_stream", |x| x.mocap.measured = f64::NAN),
            ("arm_stream", |x| x.arm.measured = 0.0),
            ("attitude_agreement", |x| x.mocap_attitude[1] = 0.2),
            ("battery", |x| x.battery_v = Some(20.0)),
            ("at_rest", |x| x.speed = 0.5),
            ("level", |x| {
                x.fc_attitude[0] = 0.3;
                x.mocap_attitude[0] = 0.3
            }),
            ("start_yaw", |x| x.mocap_attitude[2] = 1.0),
            ("joints_at_start", |x| x.joints[1] = 0.5),
            ("configuration", |x| x.configuration_ok = false),
        ];
        for (name, spoil) in cases {
            let mut x = ready();
            spoil(&mut x);
            let f = check(&x, &limits);
            assert_eq!(f.len(), 1, "{name}: {f:?}");
            assert_eq!(f[0].check, name);
        }
        let mut x = ready();
        x.battery_v = None;
        assert_eq!(check(&x, &limits)[0].check, "battery");
    }
}

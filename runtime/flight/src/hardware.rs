//! The airframe's hardware file (`fly --hardware FILE`, `aerovdc init-hardware` prints the
//! defaults with comments): the motor, ESC and battery constants the actuation stage inverts,
//! the arm encoders' scale, the rotor → MSP_SET_MOTOR slot map, the flight controller's frame
//! and MSP request schedule, and the bench motor test. Every key is optional; a missing key
//! takes the default below (the thesis' DJI S1000 with 4114 PRO 400 KV motors on 6S, the
//! 5000-count encoders, Betaflight's conventions). Unknown keys are errors.
//!
//! | key | default | used by |
//! |---|---|---|
//! | `motor.k_m` (N·m/A), `motor.k_bemf` (V·s/rad), `motor.r_m` (Ω), `motor.regenerative` | 0.023873, 0.023873, 0.25, false | the motor model (A.8)–(A.10) of `actuate.rs` (`aerovdc_core::motor::MotorParams`) |
//! | `esc.stop_us`, `esc.idle_us`, `esc.max_us` | 1000, 1050, 2000 | the pulse range (`aerovdc_core::actuation::EscRange`): stop while disarmed, the armed minimum, full |
//! | `esc.threshold_us`, `esc.full_duty_us` | 1007.9, 2000 | the ESC's pulse → duty map (γ3 of (A.13), `aerovdc_core::motor::Esc`) |
//! | `battery.nominal_v` | 22.2 | the bus voltage assumed until MSP_ANALOG answers (6S nominal) |
//! | `encoder.counts_per_rev`, `gear_ratio`, `reversed`, `zero_counts` | 5000, 1, false, 0 | counts → joint angle (`link::JointEncoder`), every joint |
//! | `motors.slots` | [1, …, 8] | rotor j → MSP_SET_MOTOR slot (`motor_slots.rs`) |
//! | `fc_frame.*` | Betaflight | firmware frame → B0 (`fc_frame.rs`) |
//! | `msp.gyro_lsb_per_dps` | 16.4 | MSP_RAW_IMU gyro scale (±2000 °/s) |
//! | `msp.version` | "v1" | the requests' MSP version (the replies come back in it) |
//! | `msp.attitude_every`, `raw_imu_every`, `analog_every` | 1, 1, 1 | request each every N cycles (`fc.rs`) |
//! | `motor_test.pulse_us`, `seconds`, `pause_s`, `rate_hz` | 1100, 2, 1, 50 | `aerovdc motor-test` |

use crate::fc_frame::{FcFrame, FcFrameError, FrameMap};
use crate::link::{JointEncoder, JointEncoderError, MspVersion};
use crate::motor_slots::{SlotMap, SlotMapError};
use aerovdc_core::actuation::EscRange;
use aerovdc_core::motor::{Esc, MotorParams};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[motor]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorConfig {
    pub k_m: f64,
    pub k_bemf: f64,
    pub r_m: f64,
    pub regenerative: bool,
}

impl Default for MotorConfig {
    fn default() -> Self {
        let m = MotorParams::default();
        MotorConfig {
            k_m: m.k_m,
            k_bemf: m.k_bemf,
            r_m: m.r_m,
            regenerative: m.regenerative,
        }
    }
}

/// `[esc]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EscConfig {
    pub stop_us: f64,
    pub idle_us: f64,
    pub max_us: f64,
    pub threshold_us: f64,
    pub full_duty_us: f64,
}

impl Default for EscConfig {
    fn default() -> Self {
        let (r, e) = (EscRange::default(), Esc::thesis());
        EscConfig {
            stop_us: r.min_us,
            idle_us: r.idle_us,
            max_us: r.max_us,
            threshold_us: e.threshold_us,
            full_duty_us: e.max_us,
        }
    }
}

/// `[battery]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BatteryConfig {
    pub nominal_v: f64,
}

impl Default for BatteryConfig {
    fn default() -> Self {
        BatteryConfig { nominal_v: 22.2 }
    }
}

/// `[encoder]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EncoderConfig {
    pub counts_per_rev: f64,
    pub gear_ratio: f64,
    pub reversed: bool,
    pub zero_counts: i64,
}

impl Default for EncoderConfig {
    fn default() -> Self {
        EncoderConfig {
            counts_per_rev: crate::link::joint_encoder::THESIS_COUNTS_PER_REV,
            gear_ratio: 1.0,
            reversed: false,
            zero_counts: 0,
        }
    }
}

/// `[motors]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorsConfig {
    pub slots: Vec<usize>,
}

impl Default for MotorsConfig {
    fn default() -> Self {
        MotorsConfig {
            slots: (1..=8).collect(),
        }
    }
}

/// `[msp]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MspConfig {
    pub gyro_lsb_per_dps: f64,
    /// "v1" or "v2".
    pub version: String,
    pub attitude_every: u32,
    pub raw_imu_every: u32,
    pub analog_every: u32,
}

impl Default for MspConfig {
    fn default() -> Self {
        MspConfig {
            gyro_lsb_per_dps: 16.4,
            version: "v1".into(),
            attitude_every: 1,
            raw_imu_every: 1,
            analog_every: 1,
        }
    }
}

/// `[motor_test]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorTestConfig {
    /// The pulse each motor gets in turn (µs): just above the ESC's start.
    pub pulse_us: f64,
    /// How long each motor spins (s).
    pub seconds: f64,
    /// Stop between two motors (s).
    pub pause_s: f64,
    /// MSP_SET_MOTOR rate during the test (Hz).
    pub rate_hz: f64,
}

impl Default for MotorTestConfig {
    fn default() -> Self {
        MotorTestConfig {
            pulse_us: 1100.0,
            seconds: 2.0,
            pause_s: 1.0,
            rate_hz: 50.0,
        }
    }
}

/// The whole file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Hardware {
    pub motor: MotorConfig,
    pub esc: EscConfig,
    pub battery: BatteryConfig,
    pub encoder: EncoderConfig,
    pub motors: MotorsConfig,
    pub fc_frame: FcFrame,
    pub msp: MspConfig,
    pub motor_test: MotorTestConfig,
}

/// Errors of the hardware file.
#[derive(Debug, thiserror::Error)]
pub enum HardwareError {
    #[error("reading {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Parse {
        path: String,
        source: toml::de::Error,
    },
    #[error("motor: {0}")]
    Motor(String),
    #[error("esc: {0}")]
    Esc(String),
    #[error("battery.nominal_v = {0}: must be finite and positive")]
    Battery(f64),
    #[error("encoder: {0}")]
    Encoder(#[from] JointEncoderError),
    #[error("motors.slots: {0}")]
    Slots(#[from] SlotMapError),
    #[error("{0}")]
    Frame(#[from] FcFrameError),
    #[error("msp.version = {0:?}: expected \"v1\" or \"v2\"")]
    Version(String),
    #[error("msp.{0} = 0: a request is sent every N ≥ 1 cycles")]
    Every(&'static str),
    #[error("motor_test: {0}")]
    MotorTest(String),
}

/// When each telemetry request is sent: every N cycles (N ≥ 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MspSchedule {
    pub attitude_every: u32,
    pub raw_imu_every: u32,
    pub analog_every: u32,
}

impl Default for MspSchedule {
    fn default() -> Self {
        MspSchedule {
            attitude_every: 1,
            raw_imu_every: 1,
            analog_every: 1,
        }
    }
}

impl MspSchedule {
    /// MSP commands per second at `rate_hz`, MSP_SET_MOTOR included.
    pub fn commands_per_second(&self, rate_hz: f64) -> f64 {
        rate_hz
            * (1.0
                + 1.0 / f64::from(self.attitude_every)
                + 1.0 / f64::from(self.raw_imu_every)
                + 1.0 / f64::from(self.analog_every))
    }
}

/// The file, validated for a robot with `rotors` rotors.
#[derive(Clone, Debug)]
pub struct HardwareSetup {
    pub motor: MotorParams,
    pub esc: Esc,
    pub range: EscRange,
    pub nominal_vbat: f64,
    pub encoder: JointEncoder,
    pub slots: SlotMap,
    pub frame: FrameMap,
    pub version: MspVersion,
    pub schedule: MspSchedule,
    pub motor_test: MotorTestConfig,
}

impl Hardware {
    /// Reads and parses a hardware file (validate with [`Hardware::setup`]).
    pub fn load(path: &Path) -> Result<Self, HardwareError> {
        let text = std::fs::read_to_string(path).map_err(|source| HardwareError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, HardwareError> {
        toml::from_str(text).map_err(|source| HardwareError::Parse {
            path: origin.to_string(),
            source,
        })
    }

    /// Validates everything for `rotors` rotors.
    pub fn setup(&self, rotors: usize) -> Result<HardwareSetup, HardwareError> {
        let m = &self.motor;
        let motor = MotorParams {
            k_m: m.k_m,
            k_bemf: m.k_bemf,
            r_m: m.r_m,
            regenerative: m.regenerative,
        };
        motor
            .validate()
            .map_err(|e| HardwareError::Motor(e.to_string()))?;
        let e = &self.esc;
        let range = EscRange::new(e.stop_us, e.idle_us, e.max_us)
            .map_err(|err| HardwareError::Esc(err.to_string()))?;
        let esc = Esc {
            threshold_us: e.threshold_us,
            max_us: e.full_duty_us,
        };
        esc.validate()
            .map_err(|err| HardwareError::Esc(err.to_string()))?;
        if !(e.stop_us >= 0.0 && e.max_us <= f64::from(u16::MAX)) {
            return Err(HardwareError::Esc(format!(
                "pulses [{}, {}] µs do not fit MSP's u16",
                e.stop_us, e.max_us
            )));
        }
        let v = self.battery.nominal_v;
        if !(v.is_finite() && v > 0.0) {
            return Err(HardwareError::Battery(v));
        }
        let c = &self.encoder;
        let encoder =
            JointEncoder::new(c.counts_per_rev, c.gear_ratio, c.reversed)?.with_zero(c.zero_counts);
        let slots = SlotMap::new(&self.motors.slots, rotors)?;
        let frame = self.fc_frame.map(self.msp.gyro_lsb_per_dps)?;
        let version = match self.msp.version.as_str() {
            "v1" | "V1" => MspVersion::V1,
            "v2" | "V2" => MspVersion::V2,
            other => return Err(HardwareError::Version(other.into())),
        };
        for (name, n) in [
            ("attitude_every", self.msp.attitude_every),
            ("raw_imu_every", self.msp.raw_imu_every),
            ("analog_every", self.msp.analog_every),
        ] {
            if n == 0 {
                return Err(HardwareError::Every(name));
            }
        }
        let t = &self.motor_test;
        let finite_pos = |x: f64| x.is_finite() && x > 0.0;
        if !(finite_pos(t.seconds)
            && t.pause_s.is_finite()
            && t.pause_s >= 0.0
            && finite_pos(t.rate_hz)
            && t.rate_hz <= 1000.0)
        {
            return Err(HardwareError::MotorTest(format!(
                "seconds {} (> 0), pause_s {} (≥ 0), rate_hz {} (0 < rate ≤ 1000)",
                t.seconds, t.pause_s, t.rate_hz
            )));
        }
        if !(t.pulse_us.is_finite() && t.pulse_us >= e.stop_us && t.pulse_us <= e.max_us) {
            return Err(HardwareError::MotorTest(format!(
                "pulse_us {} is outside the ESC range [{}, {}] µs",
                t.pulse_us, e.stop_us, e.max_us
            )));
        }
        Ok(HardwareSetup {
            motor,
            esc,
            range,
            nominal_vbat: v,
            encoder,
            slots,
            frame,
            version,
            schedule: MspSchedule {
                attitude_every: self.msp.attitude_every,
                raw_imu_every: self.msp.raw_imu_every,
                analog_every: self.msp.analog_every,
            },
            motor_test: self.motor_test.clone(),
        })
    }
}

/// The defaults as a commented hardware file (`aerovdc init-hardware`).
pub fn default_toml() -> String {
    let h = Hardware::default();
    let (m, e, c, s, t) = (&h.motor, &h.esc, &h.encoder, &h.msp, &h.motor_test);
    format!(
        r#"# aerovdc hardware file: `aerovdc fly --hardware FILE`, `aerovdc motor-test --hardware FILE`.
# Every key is optional (a missing key takes the value shown); docs/flight.md explains each.

[motor]
# The rotor motors (thesis A.8-A.10): DJI 4114 PRO 400 KV, k = 60/(2*pi*400).
k_m = {k_m}          # torque constant, N*m/A
k_bemf = {k_bemf}       # back-EMF constant, V*s/rad
r_m = {r_m}                  # winding + ESC + wiring resistance, ohm
regenerative = {regen}       # the ESC brakes actively (negative current)

[esc]
stop_us = {stop}            # motor stop, sent while disarmed and on every exit
idle_us = {idle}            # lowest armed pulse (min-throttle)
max_us = {max}             # full throttle
threshold_us = {thr}       # gamma3 of (A.13): the ESC ignores pulses below it
full_duty_us = {full}       # pulse of full duty

[battery]
nominal_v = {vbat}           # assumed until MSP_ANALOG answers (6S nominal)

[encoder]
# q = sign * 2*pi * (counts - zero_counts) / (counts_per_rev * gear_ratio), every arm joint.
counts_per_rev = {cpr}
gear_ratio = {gear}
reversed = {rev}
zero_counts = {zero}

[motors]
# MSP_SET_MOTOR slot (1-based, the firmware's motor number) of each rotor, in the URDF's rotor
# order (`aerovdc check`). Confirm on the bench, propellers off: `aerovdc motor-test`.
slots = {slots:?}

[fc_frame]
# The flight controller's frame F -> B0 (defaults: Betaflight: X forward, Y left, Z up; roll
# and pitch right-handed, i.e. roll right and nose down positive; heading clockwise from north).
gyro_axes = ["x", "y", "z"]  # MSP_RAW_IMU gyro component of F's x, y, z; "-y" flips one
roll_sign = 1
pitch_sign = 1
heading = "clockwise"        # or "counter-clockwise"
heading_of_i_x_deg = 0       # the heading reported when F's x points along I's x axis
mount_roll_deg = 0           # the board on the airframe: F = B0 turned by yaw, pitch, roll
mount_pitch_deg = 0
mount_yaw_deg = 0

[msp]
gyro_lsb_per_dps = {lsb}      # MSP_RAW_IMU gyro scale (16.4 for +-2000 deg/s)
version = "{ver}"              # requests in MSP v1 or v2
# Requests per cycle: each every N cycles. With MSP_SET_MOTOR every cycle, the firmware must
# serve rate * (1 + 1/attitude_every + 1/raw_imu_every + 1/analog_every) commands per second
# (1360/s at 340 Hz with these defaults): docs/flight.md, "Firmware settings".
attitude_every = {ae}
raw_imu_every = {ie}
analog_every = {ne}

[motor_test]
# `aerovdc motor-test`, PROPELLERS OFF: each rotor in turn at pulse_us for `seconds`.
pulse_us = {tp}
seconds = {ts}
pause_s = {tpause}
rate_hz = {trate}
"#,
        k_m = m.k_m,
        k_bemf = m.k_bemf,
        r_m = m.r_m,
        regen = m.regenerative,
        stop = e.stop_us,
        idle = e.idle_us,
        max = e.max_us,
        thr = e.threshold_us,
        full = e.full_duty_us,
        vbat = h.battery.nominal_v,
        cpr = c.counts_per_rev,
        gear = c.gear_ratio,
        rev = c.reversed,
        zero = c.zero_counts,
        slots = h.motors.slots,
        lsb = s.gyro_lsb_per_dps,
        ver = s.version,
        ae = s.attitude_every,
        ie = s.raw_imu_every,
        ne = s.analog_every,
        tp = t.pulse_us,
        ts = t.seconds,
        tpause = t.pause_s,
        trate = t.rate_hz,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_commented_defaults_parse_to_the_defaults() {
        let h = Hardware::parse(&default_toml(), "defaults").unwrap();
        // Floats printed with Rust's shortest round-trip form parse back exactly.
        assert_eq!(h, Hardware::default());
        let s = h.setup(8).unwrap();
        assert_eq!(s.range, EscRange::default());
        assert_eq!(s.esc, Esc::thesis());
        assert_eq!(s.motor, MotorParams::default());
        assert_eq!(s.slots, SlotMap::identity(8));
        assert_eq!(Hardware::parse("", "empty").unwrap(), Hardware::default());
    }

    #[test]
    fn keys_override_and_bad_values_are_errors() {
        let h = Hardware::parse(
            "[esc]\nidle_us = 1100\n[motors]\nslots = [2, 1, 3, 4]\n[encoder]\ngear_ratio = 3.5\nreversed = true\n",
            "t",
        )
        .unwrap();
        let s = h.setup(4).unwrap();
        assert_eq!(s.range.idle_us, 1100.0);
        assert_eq!(s.slots.slot_of(0), 2);
        assert!(s.encoder.radians_per_count() < 0.0);
        let err = |text: &str, rotors| {
            Hardware::parse(text, "t")
                .and_then(|h| h.setup(rotors))
                .unwrap_err()
                .to_string()
        };
        assert!(err("[motor]\nkm = 1\n", 8).contains("unknown field"));
        assert!(err("[motor]\nr_m = -1\n", 8).starts_with("motor:"));
        assert!(err("[esc]\nidle_us = 900\n", 8).starts_with("esc:"));
        assert!(err("[motors]\nslots = [1, 1]\n", 2).starts_with("motors.slots"));
        assert!(err("[motors]\nslots = [1, 2]\n", 4).starts_with("motors.slots"));
        assert!(err("[msp]\nversion = \"v3\"\n", 8).contains("v3"));
        assert!(err("[msp]\nanalog_every = 0\n", 8).contains("analog_every"));
        assert!(err("[encoder]\ncounts_per_rev = 0\n", 8).starts_with("encoder"));
        assert!(err("[motor_test]\npulse_us = 2500\n", 8).starts_with("motor_test"));
        assert!(err("[fc_frame]\nroll_sign = 2\n", 8).contains("roll_sign"));
    }

    #[test]
    fn the_default_schedule_needs_1360_commands_per_second_at_340_hz() {
        let s = MspSchedule::default();
        assert_eq!(s.commands_per_second(340.0), 1360.0);
        let slow_battery = MspSchedule {
            analog_every: 68,
            ..s
        };
        assert_eq!(slow_battery.commands_per_second(340.0), 1025.0);
    }
}

//! The emulated flight controller (thesis §10.2.2, §10.3.3): an MSP responder on a pty master.
//! It answers MSP_ATTITUDE, MSP_RAW_IMU and MSP_ANALOG from the simulated plant, applies
//! MSP_SET_MOTOR pulses to the plant's ESCs, and, like the thesis' firmware (§10.4), **cuts the
//! motors 100 ms after the last MSP_SET_MOTOR** (latched until the emulator restarts). Stock
//! firmware has no such cut: `hil --no-motor-cut` disables it, so that tests show `fly` stops
//! the motors on every exit path by itself.

use super::corrupt::CorruptIo;
use aerovdc_flight::arm::StreamSummary;
use aerovdc_flight::link::msp_messages::{self, MAX_MOTORS};
use aerovdc_flight::link::{
    Analog, Attitude, Direction, Link, MspFrame, MspFraming, MspMessage, MspVersion, RawImu,
    SetMotor,
};
use serde::Serialize;
use std::fs::File;

/// What the plant looks like to the flight controller's sensors.
#[derive(Clone, Copy, Debug, Default)]
pub struct FcView {
    pub euler: [f64; 3],
    /// ω_B0 (rad/s).
    pub gyro: [f64; 3],
    pub vbat: f64,
}

/// One motor cut.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct MotorCut {
    pub mono_ns: u64,
    /// Time since the last MSP_SET_MOTOR (ms).
    pub after_last_ms: f64,
}

/// Counters.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct FcEmuStats {
    pub stream: StreamSummary,
    pub attitude_answered: u64,
    pub raw_imu_answered: u64,
    pub analog_answered: u64,
    pub set_motor_applied: u64,
    /// SET_MOTOR frames with a pulse outside [800, 2200] µs: refused.
    pub set_motor_refused: u64,
    /// Valid frames in our own direction ('>' or '!'), e.g. after a flipped direction bit.
    pub wrong_direction: u64,
    pub unknown_commands: u64,
    pub bad_messages: u64,
    pub write_errors: u64,
    pub read_errors: u64,
    pub motor_cuts: Vec<MotorCut>,
}

/// The emulated flight controller.
pub struct FcEmulator {
    link: Link<CorruptIo<File>, MspFraming>,
    frames: Vec<MspFrame>,
    gyro_lsb_per_dps: f64,
    /// The motor cut after this long without MSP_SET_MOTOR; `None`: no cut (stock firmware).
    pub timeout_ns: Option<u64>,
    pub pwm: [f64; MAX_MOTORS],
    pub stop_us: f64,
    pub last_command_ns: Option<u64>,
    pub cut: bool,
    pub stats: FcEmuStats,
}

fn i16_sat(x: f64) -> i16 {
    if x.is_nan() {
        0
    } else {
        x.round().clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
    }
}

impl FcEmulator {
    pub fn new(io: CorruptIo<File>, gyro_lsb_per_dps: f64, stop_us: f64) -> Self {
        FcEmulator {
            link: Link::new(io, MspFraming::default()),
            frames: Vec::new(),
            gyro_lsb_per_dps,
            timeout_ns: Some(100_000_000),
            pwm: [stop_us; MAX_MOTORS],
            stop_us,
            last_command_ns: None,
            cut: false,
            stats: FcEmuStats::default(),
        }
    }

    /// Reads requests, answers them from `view`, applies motor commands; then the motor cut.
    pub fn service(&mut self, now: u64, view: &FcView) {
        self.frames.clear();
        for _ in 0..8 {
            let before = self.link.stats().bytes_received;
            if self.link.poll(&mut self.frames).is_err() {
                self.stats.read_errors += 1;
                break;
            }
            if self.link.stats().bytes_received == before {
                break;
            }
        }
        let frames = std::mem::take(&mut self.frames);
        for f in &frames {
            if f.direction != Direction::Request {
                self.stats.wrong_direction += 1;
                continue;
            }
            let reply = match f.command {
                msp_messages::MSP_ATTITUDE => {
                    self.stats.attitude_answered += 1;
                    let deg = view.euler.map(f64::to_degrees);
                    Some(
                        Attitude {
                            roll_decideg: i16_sat(deg[0] * 10.0),
                            pitch_decideg: i16_sat(deg[1] * 10.0),
                            yaw_deg: i16_sat(deg[2]),
                        }
                        .to_frame(MspVersion::V1, Direction::Response),
                    )
                }
                msp_messages::MSP_RAW_IMU => {
                    self.stats.raw_imu_answered += 1;
                    let g = view
                        .gyro
                        .map(|w| i16_sat(w.to_degrees() * self.gyro_lsb_per_dps));
                    Some(
                        RawImu {
                            acc: [0, 0, 512],
                            gyro: g,
                            mag: [0; 3],
                        }
                        .to_frame(MspVersion::V1, Direction::Response),
                    )
                }
                msp_messages::MSP_ANALOG => {
                    self.stats.analog_answered += 1;
                    let v = if view.vbat.is_finite() {
                        view.vbat
                    } else {
                        0.0
                    };
                    Some(
                        Analog {
                            vbat_decivolt: (v * 10.0).round().clamp(0.0, 255.0) as u8,
                            mah_drawn: 0,
                            rssi: 0,
                            amperage_centiamp: 0,
                            vbat_centivolt: Some((v * 100.0).round().clamp(0.0, 65535.0) as u16),
                        }
                        .to_frame(MspVersion::V1, Direction::Response),
                    )
                }
                msp_messages::MSP_SET_MOTOR => match SetMotor::from_frame(f) {
                    Ok(s) if s.pwm.iter().all(|&p| (800..=2200).contains(&p)) => {
                        self.stats.set_motor_applied += 1;
                        self.last_command_ns = Some(now);
                        if !self.cut {
                            for (d, &p) in self.pwm.iter_mut().zip(&s.pwm) {
                                *d = f64::from(p);
                            }
                        }
                        Some(MspFrame {
                            version: MspVersion::V1,
                            direction: Direction::Response,
                            flag: 0,
                            command: msp_messages::MSP_SET_MOTOR,
                            payload: Vec::new(),
                        })
                    }
                    Ok(_) => {
                        self.stats.set_motor_refused += 1;
                        None
                    }
                    Err(_) => {
                        self.stats.bad_messages += 1;
                        None
                    }
                },
                _ => {
                    self.stats.unknown_commands += 1;
                    None
                }
            };
            if let Some(r) = reply {
                if self.link.send(&r).is_err() {
                    self.stats.write_errors += 1;
                }
            }
        }
        self.frames = frames;
        if let Some(last) = self.last_command_ns {
            let age = now.saturating_sub(last);
            if !self.cut && self.timeout_ns.is_some_and(|limit| age > limit) {
                self.cut = true;
                self.pwm = [self.stop_us; MAX_MOTORS];
                let cut = MotorCut {
                    mono_ns: now,
                    after_last_ms: age as f64 * 1e-6,
                };
                self.stats.motor_cuts.push(cut);
                crate::hil::say(&format!(
                    "MOTOR_CUT mono_ns={now} after_last_ms={:.2}",
                    cut.after_last_ms
                ));
            }
        }
    }

    /// True once a command with some pulse above `threshold_us` arrived (the plant starts).
    pub fn armed(&self, threshold_us: f64) -> bool {
        self.last_command_ns.is_some() && self.pwm.iter().any(|&p| p > threshold_us)
    }

    pub fn final_stats(&self) -> FcEmuStats {
        FcEmuStats {
            stream: self.link.stats().into(),
            ..self.stats.clone()
        }
    }

    pub fn injected(&self) -> super::corrupt::Injected {
        self.link.get_ref().corrupter.injected
    }
}

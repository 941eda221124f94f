//! The flight-controller link of the main thread (thesis §10.3.3): MSP over USB serial. Every
//! cycle the main thread sends MSP_SET_MOTOR with the eight ESC pulses, then requests
//! MSP_ATTITUDE (108), MSP_RAW_IMU (102) and MSP_ANALOG (110), the battery; the answers arrive
//! during the cycle and are read at the start of the next one. The battery is read every cycle
//! because the rotor-speed estimate of the actuation stage (`flight::actuate`) integrates the
//! motors at the bus voltage, which sags by volts within tens of milliseconds under load:
//! polled at 20 Hz instead, the stale voltage biases the estimate and the speed loop pushes the
//! ESCs into saturation (measured against `aerovdc hil`: errors 2–5× the simulation's, against
//! 1.2–1.6× when polled every cycle). The replies add 13 bytes per cycle; with MSP_ATTITUDE and
//! MSP_RAW_IMU that is about 19 kB/s at 340 Hz, which needs the USB virtual serial port of the
//! flight controller (as in §10.3.3) or a UART at ≥ 230400 baud.
//!
//! The flight controller's own fail-safe, cutting the motors 100 ms after the last
//! MSP_SET_MOTOR (§10.4), is a firmware setting (`docs/flight.md`); this side keeps well inside
//! it by commanding every cycle.

use super::arm::{is_quiet, poll_all, StreamSummary};
use crate::link::msp_messages::MAX_MOTORS;
use crate::link::{msp_messages, Link};
use crate::link::{
    Analog, Attitude, Direction, LinkError, MspFrame, MspFraming, MspMessage, MspVersion, RawImu,
    SetMotor,
};
use crate::rt::clock::now_ns;
use serde::Serialize;
use std::io::{Read, Write};

/// The flight controller's telemetry, with receipt times (ns, CLOCK_MONOTONIC).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FcTelemetry {
    /// `[roll, pitch, yaw]` (rad) and when it arrived.
    pub attitude: Option<([f64; 3], u64)>,
    /// ω_B0 (rad/s) and when it arrived.
    pub gyro: Option<([f64; 3], u64)>,
    /// Battery voltage (V) and when it arrived.
    pub vbat: Option<(f64, u64)>,
}

/// Counters of the link.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
pub struct FcStats {
    pub stream: StreamSummary,
    pub attitude: u64,
    pub raw_imu: u64,
    pub analog: u64,
    pub set_motor_acks: u64,
    pub set_motor_sent: u64,
    /// Valid frames in our own direction ('<'), e.g. a response whose direction bit flipped.
    pub wrong_direction: u64,
    /// '!' replies.
    pub error_replies: u64,
    /// Valid frames whose payload did not decode, or unknown commands.
    pub bad_messages: u64,
    /// Writes that timed out (the other side not reading); the frame is dropped.
    pub write_timeouts: u64,
}

/// The MSP link to the flight controller.
pub struct FcLink<T> {
    link: Link<T, MspFraming>,
    frames: Vec<MspFrame>,
    /// Gyro LSB per °/s of MSP_RAW_IMU.
    gyro_lsb_per_dps: f64,
    pub telemetry: FcTelemetry,
    stats: FcStats,
}

impl<T: Read + Write> FcLink<T> {
    pub fn new(io: T, gyro_lsb_per_dps: f64) -> Self {
        FcLink {
            link: Link::new(io, MspFraming::default()),
            frames: Vec::new(),
            gyro_lsb_per_dps,
            telemetry: FcTelemetry::default(),
            stats: FcStats::default(),
        }
    }

    /// Reads what has arrived and updates the telemetry. An error is a lost link.
    pub fn poll(&mut self) -> Result<(), LinkError> {
        self.frames.clear();
        poll_all(&mut self.link, &mut self.frames)?;
        let now = now_ns();
        for f in self.frames.drain(..) {
            match f.direction {
                Direction::Request => {
                    self.stats.wrong_direction += 1;
                    continue;
                }
                Direction::Error => {
                    self.stats.error_replies += 1;
                    continue;
                }
                Direction::Response => {}
            }
            match f.command {
                msp_messages::MSP_ATTITUDE => match Attitude::from_frame(&f) {
                    Ok(a) => {
                        self.stats.attitude += 1;
                        self.telemetry.attitude = Some((a.radians(), now));
                    }
                    Err(_) => self.stats.bad_messages += 1,
                },
                msp_messages::MSP_RAW_IMU => match RawImu::from_frame(&f) {
                    Ok(r) => {
                        self.stats.raw_imu += 1;
                        let k = std::f64::consts::PI / 180.0 / self.gyro_lsb_per_dps;
                        self.telemetry.gyro = Some((r.gyro.map(|g| f64::from(g) * k), now));
                    }
                    Err(_) => self.stats.bad_messages += 1,
                },
                msp_messages::MSP_ANALOG => match Analog::from_frame(&f) {
                    Ok(a) => {
                        self.stats.analog += 1;
                        self.telemetry.vbat = Some((a.vbat_volts(), now));
                    }
                    Err(_) => self.stats.bad_messages += 1,
                },
                msp_messages::MSP_SET_MOTOR => self.stats.set_motor_acks += 1,
                _ => self.stats.bad_messages += 1,
            }
        }
        Ok(())
    }

    fn send(&mut self, frame: &MspFrame) -> Result<(), LinkError> {
        match self.link.send(frame) {
            Err(LinkError::Io(e)) if is_quiet(&e) => {
                self.stats.write_timeouts += 1;
                Ok(())
            }
            other => other,
        }
    }

    /// Sends MSP_SET_MOTOR with `pwm` (µs) and this cycle's telemetry requests.
    pub fn command(&mut self, pwm: &[u16; MAX_MOTORS]) -> Result<(), LinkError> {
        let frame = SetMotor { pwm: *pwm }.to_frame(MspVersion::V1, Direction::Request);
        self.send(&frame)?;
        self.stats.set_motor_sent += 1;
        self.request()
    }

    /// Sends the telemetry requests only (before arming).
    pub fn request(&mut self) -> Result<(), LinkError> {
        self.send(&MspFrame::request(
            MspVersion::V1,
            msp_messages::MSP_ATTITUDE,
        ))?;
        self.send(&MspFrame::request(
            MspVersion::V1,
            msp_messages::MSP_RAW_IMU,
        ))?;
        self.send(&MspFrame::request(MspVersion::V1, msp_messages::MSP_ANALOG))
    }

    pub fn stats(&self) -> FcStats {
        FcStats {
            stream: self.link.stats().into(),
            ..self.stats
        }
    }
}

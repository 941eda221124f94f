//! The emulated flight controller (thesis §10.2.2, §10.3.3): an MSP responder on a pty master
//! that behaves like Betaflight (betaflight/betaflight at 301d01a, 2026-08: `src/main/msp/msp.c`,
//! `msp_serial.c`, `flight/imu.c`; read for facts, nothing copied), except that it applies
//! MSP_SET_MOTOR while armed and, like the thesis' firmware (§10.4), **cuts the motors 100 ms
//! after the last MSP_SET_MOTOR** (latched until the emulator restarts; `hil --no-motor-cut`
//! disables it, as stock firmware has no such cut).
//!
//! - Every request gets a reply in the request's own version (v1 `$M`, v2 `$X`): `>` with the
//!   payload, or `!` with an empty payload for an unknown command or a refused one (Betaflight's
//!   `MSP_RESULT_ERROR`), never silence.
//! - MSP_ATTITUDE in Betaflight's board frame F (X forward, Y left, Z up): roll and pitch of F
//!   in decidegrees, the heading (−ψ) wrapped into 0..3599 decidegrees then truncated to whole
//!   degrees, as `imuUpdateEulerAngles` and `DECIDEGREES_TO_DEGREES` do; the emulator's north is
//!   I's x axis. F is B0 turned by `board_yaw_deg` (`hil --fc-board-yaw-deg`, the board mounted
//!   turned on the airframe).
//! - MSP_RAW_IMU: the accelerometer (1 g = 2048, F's axes), the gyro in F's axes at the gyro
//!   scale, no magnetometer.
//! - MSP_ANALOG: Betaflight's 9 bytes, the 0.01 V voltage last.
//! - MSP_MOTOR: the 8 slots' outputs (µs), 0 for slots beyond the motor count.
//! - MSP_SET_MOTOR: fewer than 2 bytes per motor is refused (`!`); otherwise acknowledged and
//!   each motor's value constrained to [1000, 2000] µs (Betaflight's DShot conversion,
//!   `dshotConvertFromExternal`), counted when clamped. Slot k drives the rotor the wiring
//!   (`hil --motor-slots`) gives it.
//! - The identity and status commands a configurator or YAMSPy asks first ([`super::fc_info`]).
//! - The MSP task: Betaflight's serial task runs at `serial_update_rate_hz` (100 by default,
//!   100–2000) and handles **one command per run** ("process one command at a time so as not
//!   to block", `mspProcessPacket`). `hil --msp-rate-hz R --msp-commands-per-run K` models that:
//!   at most K commands every 1/R s, the rest waiting in a receive queue of
//!   [`RX_QUEUE_FRAMES`] frames (beyond it the pty fills and the sender's writes time out).
//!   Without `--msp-rate-hz` every command is served on the emulator's next 1 ms tick.

use super::corrupt::CorruptIo;
use super::fc_info;
use aerovdc_flight::arm::StreamSummary;
use aerovdc_flight::link::msp_messages::{self, MAX_MOTORS};
use aerovdc_flight::link::{
    Analog, Attitude, Direction, Link, MspFrame, MspFraming, MspMessage, MspVersion, RawImu,
    SetMotor,
};
use aerovdc_flight::motor_slots::SlotMap;
use aerovdc_model::rotation_zyx;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use std::collections::VecDeque;
use std::f64::consts::PI;
use std::fs::File;

/// Frames the emulated firmware holds before it stops reading the pty.
pub const RX_QUEUE_FRAMES: usize = 64;
/// Betaflight's external motor range (PWM_RANGE_MIN/MAX).
const MOTOR_RANGE: (u16, u16) = (1000, 2000);
/// Accelerometer LSB per g (an MPU-6000 at ±16 g).
const ACC_1G: f64 = 2048.0;

/// What the plant looks like to the flight controller's sensors.
#[derive(Clone, Copy, Debug, Default)]
pub struct FcView {
    /// B0's ZYX Euler angles in I.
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
    pub motor_answered: u64,
    pub info_answered: u64,
    pub set_motor_applied: u64,
    /// SET_MOTOR frames with some value outside [1000, 2000] µs: applied constrained.
    pub set_motor_clamped: u64,
    /// SET_MOTOR frames shorter than 2 bytes per motor: refused with '!'.
    pub set_motor_refused: u64,
    /// Unknown commands, answered with '!'.
    pub unknown_commands: u64,
    /// Replies sent as v2 (to v2 requests).
    pub v2_replies: u64,
    /// Valid frames in our own direction ('>' or '!'), e.g. after a flipped direction bit.
    pub wrong_direction: u64,
    pub write_errors: u64,
    pub read_errors: u64,
    /// MSP task runs, and the most requests waiting at once.
    pub msp_runs: u64,
    pub rx_queue_max: u64,
    /// The largest output each slot was given (µs), and the outputs at the end.
    pub slot_max_us: [u16; MAX_MOTORS],
    pub slot_final_us: [u16; MAX_MOTORS],
    pub motor_cuts: Vec<MotorCut>,
}

/// How the emulated firmware is set up.
#[derive(Clone, Copy, Debug)]
pub struct FcEmuConfig {
    /// MSP_RAW_IMU gyro LSB per °/s.
    pub gyro_lsb_per_dps: f64,
    /// The motor stop pulse (µs).
    pub stop_us: f64,
    /// Motors (the firmware's motor count): the robot's rotors.
    pub motors: usize,
    /// The ESC wiring: which slot drives each rotor.
    pub slots: SlotMap,
    /// The board on the airframe (yaw, degrees).
    pub board_yaw_deg: f64,
    /// MSP task runs per second, `None`: every command at once.
    pub msp_rate_hz: Option<f64>,
    pub commands_per_run: usize,
    /// The motor cut after this long without MSP_SET_MOTOR; `None`: no cut (stock firmware).
    pub timeout_ns: Option<u64>,
}

/// The emulated flight controller.
pub struct FcEmulator {
    link: Link<CorruptIo<File>, MspFraming>,
    frames: Vec<MspFrame>,
    queue: VecDeque<MspFrame>,
    config: FcEmuConfig,
    /// R_B0_F.
    board: Matrix3<f64>,
    /// The slots' outputs (µs).
    slot_pwm: [f64; MAX_MOTORS],
    /// Each rotor's pulse (µs), through the wiring.
    pub pwm: [f64; MAX_MOTORS],
    pub last_command_ns: Option<u64>,
    pub cut: bool,
    first_ns: Option<u64>,
    pub stats: FcEmuStats,
    payload: Vec<u8>,
}

fn i16_sat(x: f64) -> i16 {
    if x.is_nan() {
        0
    } else {
        x.round().clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
    }
}

/// MSP_ATTITUDE as Betaflight computes it from its rotation matrix `r` (body F → earth NWU):
/// roll = atan2(r_UY, r_UZ), pitch = π/2 − acos(−r_UX), yaw = −atan2(r_WX, r_NX), all in
/// decidegrees rounded, yaw +3600 when negative, sent in whole degrees (integer division).
pub fn betaflight_attitude(r: &Matrix3<f64>) -> Attitude {
    let k = 1800.0 / PI;
    let roll = (r[(2, 1)].atan2(r[(2, 2)]) * k).round();
    let pitch = ((0.5 * PI - (-r[(2, 0)]).clamp(-1.0, 1.0).acos()) * k).round();
    let mut yaw = (-(r[(1, 0)].atan2(r[(0, 0)])) * k).round() as i32;
    if yaw < 0 {
        yaw += 3600;
    }
    Attitude {
        roll_decideg: i16_sat(roll),
        pitch_decideg: i16_sat(pitch),
        yaw_deg: (yaw / 10) as i16,
    }
}

impl FcEmulator {
    pub fn new(io: CorruptIo<File>, config: FcEmuConfig) -> Self {
        let stop = config.stop_us;
        FcEmulator {
            link: Link::new(io, MspFraming::default()),
            frames: Vec::new(),
            queue: VecDeque::with_capacity(RX_QUEUE_FRAMES * 2),
            board: rotation_zyx(0.0, 0.0, config.board_yaw_deg.to_radians()),
            config,
            slot_pwm: [stop; MAX_MOTORS],
            pwm: [stop; MAX_MOTORS],
            last_command_ns: None,
            cut: false,
            first_ns: None,
            stats: FcEmuStats::default(),
            payload: Vec::with_capacity(128),
        }
    }

    /// Reads requests into the receive queue, serves what the MSP task may this tick, applies
    /// motor commands; then the motor cut.
    pub fn service(&mut self, now: u64, view: &FcView) {
        if self.queue.len() < RX_QUEUE_FRAMES {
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
            self.queue.extend(self.frames.drain(..));
        }
        self.stats.rx_queue_max = self.stats.rx_queue_max.max(self.queue.len() as u64);
        let budget = match self.config.msp_rate_hz {
            None => usize::MAX,
            Some(rate) => {
                let first = *self.first_ns.get_or_insert(now);
                // The runs due by now, first at 0: after a late tick of the emulator they are
                // all made up (the firmware would have run meanwhile), each on what had arrived.
                let due = ((now - first) as f64 * 1e-9 * rate) as u64 + 1;
                let runs = due.saturating_sub(self.stats.msp_runs);
                self.stats.msp_runs = self.stats.msp_runs.max(due);
                (runs as usize).saturating_mul(self.config.commands_per_run)
            }
        };
        for _ in 0..budget {
            let Some(f) = self.queue.pop_front() else {
                break;
            };
            self.serve(&f, now, view);
        }
        if let Some(last) = self.last_command_ns {
            let age = now.saturating_sub(last);
            if !self.cut && self.config.timeout_ns.is_some_and(|limit| age > limit) {
                self.cut = true;
                self.slot_pwm = [self.config.stop_us; MAX_MOTORS];
                self.pwm = [self.config.stop_us; MAX_MOTORS];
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

    /// Answers one request.
    fn serve(&mut self, f: &MspFrame, now: u64, view: &FcView) {
        if f.direction != Direction::Request {
            self.stats.wrong_direction += 1;
            return;
        }
        let mut payload = std::mem::take(&mut self.payload);
        payload.clear();
        let ok = self.answer(f, now, view, &mut payload);
        let reply = MspFrame {
            version: f.version,
            direction: if ok {
                Direction::Response
            } else {
                Direction::Error
            },
            flag: 0,
            command: f.command,
            payload: if ok { payload.clone() } else { Vec::new() },
        };
        self.payload = payload;
        if f.version == MspVersion::V2 {
            self.stats.v2_replies += 1;
        }
        if self.link.send(&reply).is_err() {
            self.stats.write_errors += 1;
        }
    }

    /// The reply's payload into `out`; false for an error reply.
    fn answer(&mut self, f: &MspFrame, now: u64, view: &FcView, out: &mut Vec<u8>) -> bool {
        let r_i_f = rotation_zyx(view.euler[0], view.euler[1], view.euler[2]) * self.board;
        match f.command {
            msp_messages::MSP_ATTITUDE => {
                self.stats.attitude_answered += 1;
                betaflight_attitude(&r_i_f).encode_payload(out);
            }
            msp_messages::MSP_RAW_IMU => {
                self.stats.raw_imu_answered += 1;
                let k = self.config.gyro_lsb_per_dps;
                let w = self.board.transpose() * Vector3::from(view.gyro);
                let up = r_i_f.transpose() * Vector3::z();
                RawImu {
                    acc: [up.x, up.y, up.z].map(|a| i16_sat(a * ACC_1G)),
                    gyro: [w.x, w.y, w.z].map(|w| i16_sat(w.to_degrees() * k)),
                    mag: [0; 3],
                }
                .encode_payload(out);
            }
            msp_messages::MSP_ANALOG => {
                self.stats.analog_answered += 1;
                let v = if view.vbat.is_finite() {
                    view.vbat
                } else {
                    0.0
                };
                Analog {
                    vbat_decivolt: (v * 10.0).round().clamp(0.0, 255.0) as u8,
                    mah_drawn: 0,
                    rssi: 0,
                    amperage_centiamp: 0,
                    vbat_centivolt: Some((v * 100.0).round().clamp(0.0, 65535.0) as u16),
                }
                .encode_payload(out);
            }
            msp_messages::MSP_MOTOR => {
                self.stats.motor_answered += 1;
                for (i, &p) in self.slot_pwm.iter().enumerate() {
                    let v = if i < self.config.motors {
                        p.round() as u16
                    } else {
                        0
                    };
                    out.extend_from_slice(&v.to_le_bytes());
                }
            }
            msp_messages::MSP_SET_MOTOR => {
                let motors = self.config.motors.min(MAX_MOTORS);
                if f.payload.len() < 2 * motors {
                    self.stats.set_motor_refused += 1;
                    return false;
                }
                let mut padded = [0u8; 2 * MAX_MOTORS];
                let n = f.payload.len().min(2 * MAX_MOTORS);
                padded[..n].copy_from_slice(&f.payload[..n]);
                let Ok(s) = SetMotor::decode(&padded) else {
                    self.stats.set_motor_refused += 1;
                    return false;
                };
                self.stats.set_motor_applied += 1;
                self.last_command_ns = Some(now);
                let (lo, hi) = MOTOR_RANGE;
                if s.pwm[..motors].iter().any(|p| !(lo..=hi).contains(p)) {
                    self.stats.set_motor_clamped += 1;
                }
                if !self.cut {
                    for (d, &p) in self.slot_pwm.iter_mut().zip(&s.pwm).take(motors) {
                        *d = f64::from(p.clamp(lo, hi));
                    }
                    for (m, &p) in self.stats.slot_max_us.iter_mut().zip(&self.slot_pwm) {
                        *m = (*m).max(p as u16);
                    }
                    self.pwm = self
                        .config
                        .slots
                        .to_rotors(&self.slot_pwm, self.config.stop_us);
                }
            }
            c => {
                if fc_info::payload(c, out).is_some() {
                    self.stats.info_answered += 1;
                } else {
                    self.stats.unknown_commands += 1;
                    return false;
                }
            }
        }
        true
    }

    /// True once a command with some pulse above `threshold_us` arrived (the plant starts).
    pub fn armed(&self, threshold_us: f64) -> bool {
        self.last_command_ns.is_some() && self.pwm.iter().any(|&p| p > threshold_us)
    }

    pub fn final_stats(&self) -> FcEmuStats {
        FcEmuStats {
            stream: self.link.stats().into(),
            slot_final_us: self.slot_pwm.map(|p| p as u16),
            ..self.stats.clone()
        }
    }

    pub fn injected(&self) -> super::corrupt::Injected {
        self.link.get_ref().corrupter.injected
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heading_is_clockwise_wrapped_and_truncated_like_betaflight() {
        // ψ = +95.1° (counter-clockwise) is heading 264.9°, sent as 264; the old emulator sent
        // ψ itself, unwrapped (−951° after turns).
        let a = betaflight_attitude(&rotation_zyx(0.0, 0.0, 95.1f64.to_radians()));
        assert_eq!(a.yaw_deg, 264);
        let a = betaflight_attitude(&rotation_zyx(0.0, 0.0, (-951f64).to_radians()));
        assert!((0..360).contains(&a.yaw_deg));
        assert_eq!(a.yaw_deg, 231);
        let a = betaflight_attitude(&rotation_zyx(0.1, -0.2, 0.0));
        assert_eq!(
            (a.roll_decideg, a.pitch_decideg),
            (
                i16_sat(0.1f64.to_degrees() * 10.0),
                i16_sat(-0.2f64.to_degrees() * 10.0)
            )
        );
    }
}

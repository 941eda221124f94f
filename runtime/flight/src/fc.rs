//! The flight-controller link of the main thread (thesis §10.3.3): MSP over USB serial. Every
//! cycle the main thread sends MSP_SET_MOTOR with the eight ESC pulses (each rotor's in its
//! slot, [`crate::motor_slots`]), then the telemetry requests of the cycle's schedule
//! ([`MspSchedule`]: by default MSP_ATTITUDE (108), MSP_RAW_IMU (102) and MSP_ANALOG (110) every
//! cycle), all in one write from a fixed buffer (no allocation on the send path). The answers
//! arrive during the cycle and are read at the start of the next one; they are mapped from the
//! firmware's frame into B0 ([`crate::fc_frame`]) and stamped with the send time of the request
//! they answer ([`crate::fc_requests`]), so a firmware that falls behind shows as stale data.
//!
//! The battery is read every cycle by default because the rotor-speed estimate of the
//! actuation stage (`flight::actuate`) integrates the motors at the bus voltage (MSP_ANALOG's
//! `u16` voltage in 0.01 V when present, Betaflight ≥ 4.0, else its `u8` in 0.1 V), which sags
//! by volts within tens of milliseconds under load: polled at 20 Hz instead, the stale voltage
//! biases the estimate and the speed loop pushes the ESCs into saturation (measured against
//! `aerovdc hil`: errors 2–5× the simulation's, against 1.2–1.6× when polled every cycle). With
//! MSP_ATTITUDE and MSP_RAW_IMU the replies are about 19 kB/s at 340 Hz, and the firmware must
//! serve 1360 commands/s (`docs/flight.md`, "Firmware settings": stock Betaflight serves one
//! command per MSP task run, 100 runs/s by default).
//!
//! The flight controller's own fail-safe, cutting the motors 100 ms after the last
//! MSP_SET_MOTOR (§10.4), is a firmware setting (`docs/flight.md`); this side keeps well inside
//! it by commanding every cycle.

use super::arm::{is_quiet, poll_all, StreamSummary};
use crate::fc_frame::FrameMap;
use crate::fc_requests::Outstanding;
use crate::hardware::MspSchedule;
use crate::link::msp_messages::MAX_MOTORS;
use crate::link::{encode_to_slice, msp_messages, Link, MspHeader};
use crate::link::{
    Analog, Attitude, Direction, LinkError, MspFrame, MspFraming, MspMessage, MspVersion, RawImu,
    SetMotor,
};
use crate::motor_slots::SlotMap;
use crate::rt::clock::now_ns;
use serde::Serialize;
use std::io::{Read, Write};

/// The flight controller's telemetry in B0, each with the send time (ns, CLOCK_MONOTONIC) of
/// the request it answers: no sample is younger than that.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FcTelemetry {
    /// B0's `[roll, pitch, yaw]` (rad).
    pub attitude: Option<([f64; 3], u64)>,
    /// ω_B0 (rad/s).
    pub gyro: Option<([f64; 3], u64)>,
    /// Battery voltage (V).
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
    /// Requests a later reply skipped (the request or its reply lost).
    pub unanswered: u64,
    /// Requests still outstanding at the end.
    pub outstanding: u64,
    /// Longest time from a request to its reply (µs), and the mean.
    pub round_trip_max_us: u64,
    pub round_trip_mean_us: u64,
}

/// What the link needs to know of the hardware (`crate::hardware`).
#[derive(Clone, Copy, Debug)]
pub struct FcConfig {
    pub frame: FrameMap,
    pub slots: SlotMap,
    pub schedule: MspSchedule,
    /// The requests' version (the firmware answers in it).
    pub version: MspVersion,
    /// The pulse of the slots no rotor uses (µs).
    pub stop_us: u16,
}

/// MSP_SET_MOTOR (22 bytes in v1, 25 in v2) and three requests (6 or 9 bytes each).
const OUT_BYTES: usize = 64;

/// The MSP link to the flight controller.
pub struct FcLink<T> {
    link: Link<T, MspFraming>,
    frames: Vec<MspFrame>,
    config: FcConfig,
    pub telemetry: FcTelemetry,
    stats: FcStats,
    outstanding: Outstanding,
    round_trip_sum_us: u64,
    round_trips: u64,
    /// Cycles of requests sent (the schedule's phase).
    cycle: u64,
    out: [u8; OUT_BYTES],
}

impl<T: Read + Write> FcLink<T> {
    pub fn new(io: T, config: FcConfig) -> Self {
        FcLink {
            link: Link::new(io, MspFraming::default()),
            frames: Vec::with_capacity(64),
            config,
            telemetry: FcTelemetry::default(),
            stats: FcStats::default(),
            outstanding: Outstanding::default(),
            round_trip_sum_us: 0,
            round_trips: 0,
            cycle: 0,
            out: [0; OUT_BYTES],
        }
    }

    /// The send time of the request `command` answers, and the round trip.
    fn answered(&mut self, command: u16, now: u64) -> u64 {
        match self.outstanding.answered(command) {
            Some(sent) => {
                let us = now.saturating_sub(sent) / 1000;
                self.stats.round_trip_max_us = self.stats.round_trip_max_us.max(us);
                self.round_trip_sum_us += us;
                self.round_trips += 1;
                sent
            }
            // Unsolicited: as old as now at least.
            None => now,
        }
    }

    /// Reads what has arrived and updates the telemetry. An error is a lost link.
    pub fn poll(&mut self) -> Result<(), LinkError> {
        self.frames.clear();
        poll_all(&mut self.link, &mut self.frames)?;
        let now = now_ns();
        let mut frames = std::mem::take(&mut self.frames);
        for f in frames.drain(..) {
            match f.direction {
                Direction::Request => {
                    self.stats.wrong_direction += 1;
                    continue;
                }
                Direction::Error => {
                    self.stats.error_replies += 1;
                    self.answered(f.command, now);
                    continue;
                }
                Direction::Response => {}
            }
            let sent = self.answered(f.command, now);
            match f.command {
                msp_messages::MSP_ATTITUDE => match Attitude::from_frame(&f) {
                    Ok(a) => {
                        self.stats.attitude += 1;
                        let e =
                            self.config
                                .frame
                                .attitude(a.roll_decideg, a.pitch_decideg, a.yaw_deg);
                        self.telemetry.attitude = Some((e, sent));
                    }
                    Err(_) => self.stats.bad_messages += 1,
                },
                msp_messages::MSP_RAW_IMU => match RawImu::from_frame(&f) {
                    Ok(r) => {
                        self.stats.raw_imu += 1;
                        self.telemetry.gyro = Some((self.config.frame.gyro(r.gyro), sent));
                    }
                    Err(_) => self.stats.bad_messages += 1,
                },
                msp_messages::MSP_ANALOG => match Analog::from_frame(&f) {
                    Ok(a) => {
                        self.stats.analog += 1;
                        self.telemetry.vbat = Some((a.vbat_volts(), sent));
                    }
                    Err(_) => self.stats.bad_messages += 1,
                },
                msp_messages::MSP_SET_MOTOR => self.stats.set_motor_acks += 1,
                _ => self.stats.bad_messages += 1,
            }
        }
        self.frames = frames;
        Ok(())
    }

    /// Appends one frame to the cycle's buffer at `at`; returns the new end.
    fn put(&mut self, at: usize, command: u16, payload: &[u8]) -> usize {
        let header = MspHeader::request(self.config.version, command);
        // OUT_BYTES holds the largest cycle (MSP_SET_MOTOR and three requests in v2: 61 bytes),
        // and every command is below 256, so this cannot fail; were it to, the frame is left
        // out and counted.
        match encode_to_slice(header, payload, &mut self.out[at..]) {
            Ok(n) => at + n,
            Err(_) => {
                self.stats.bad_messages += 1;
                at
            }
        }
    }

    /// Writes the cycle's buffer and records the requests in it.
    fn flush(&mut self, len: usize, commands: &[u16]) -> Result<(), LinkError> {
        let sent = now_ns();
        match self.link.get_mut().write_all(&self.out[..len]) {
            Err(e) if is_quiet(&e) => {
                self.stats.write_timeouts += 1;
                Ok(())
            }
            Err(e) => Err(e.into()),
            Ok(()) => {
                for &c in commands {
                    self.outstanding.sent(c, sent);
                }
                Ok(())
            }
        }
    }

    /// Sends MSP_SET_MOTOR with each rotor's pulse `pwm[j]` (µs) in its slot, and this cycle's
    /// telemetry requests.
    pub fn command(&mut self, pwm: &[u16; MAX_MOTORS]) -> Result<(), LinkError> {
        let slots = self.config.slots.to_slots(pwm, self.config.stop_us);
        let payload = SetMotor { pwm: slots }.payload_bytes();
        let at = self.put(0, msp_messages::MSP_SET_MOTOR, &payload);
        let mut commands = [msp_messages::MSP_SET_MOTOR; 4];
        let (at, n) = self.requests(at, &mut commands[1..]);
        self.flush(at, &commands[..1 + n])?;
        self.stats.set_motor_sent += 1;
        Ok(())
    }

    /// Sends the telemetry requests only (before arming).
    pub fn request(&mut self) -> Result<(), LinkError> {
        let mut commands = [0u16; 3];
        let (at, n) = self.requests(0, &mut commands);
        if n == 0 {
            return Ok(());
        }
        self.flush(at, &commands[..n])
    }

    /// The cycle's requests after `at`: their end, and how many (written to `commands`).
    fn requests(&mut self, mut at: usize, commands: &mut [u16]) -> (usize, usize) {
        let s = self.config.schedule;
        let c = self.cycle;
        self.cycle += 1;
        let mut n = 0;
        for (every, command) in [
            (s.attitude_every, msp_messages::MSP_ATTITUDE),
            (s.raw_imu_every, msp_messages::MSP_RAW_IMU),
            (s.analog_every, msp_messages::MSP_ANALOG),
        ] {
            if c.is_multiple_of(u64::from(every.max(1))) && n < commands.len() {
                at = self.put(at, command, &[]);
                commands[n] = command;
                n += 1;
            }
        }
        (at, n)
    }

    pub fn stats(&self) -> FcStats {
        FcStats {
            stream: self.link.stats().into(),
            unanswered: self.outstanding.unanswered,
            outstanding: self.outstanding.len() as u64,
            round_trip_mean_us: self
                .round_trip_sum_us
                .checked_div(self.round_trips)
                .unwrap_or(0),
            ..self.stats
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fc_frame::FcFrame;
    use crate::link::{MspParser, StreamParser};
    use std::collections::VecDeque;

    /// The flight controller's side of an in-memory line.
    #[derive(Default)]
    struct Line {
        to_fc: Vec<u8>,
        from_fc: VecDeque<u8>,
    }

    impl Read for Line {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            if self.from_fc.is_empty() {
                return Err(std::io::ErrorKind::WouldBlock.into());
            }
            let n = buf.len().min(self.from_fc.len());
            for b in buf.iter_mut().take(n) {
                *b = self.from_fc.pop_front().unwrap_or(0);
            }
            Ok(n)
        }
    }

    impl Write for Line {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.to_fc.extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn config(version: MspVersion, schedule: MspSchedule) -> FcConfig {
        FcConfig {
            frame: FcFrame::default().map(16.4).unwrap(),
            slots: SlotMap::new(&[2, 1, 3, 4], 4).unwrap(),
            schedule,
            version,
            stop_us: 1000,
        }
    }

    fn sent(link: &mut FcLink<Line>) -> Vec<MspFrame> {
        let bytes = std::mem::take(&mut link.link.get_mut().to_fc);
        let mut p: MspParser = StreamParser::new(MspFraming::default());
        p.feed(&bytes).map(|f| f.unwrap()).collect()
    }

    fn reply(link: &mut FcLink<Line>, version: MspVersion, command: u16, payload: Vec<u8>) {
        let f = MspFrame {
            version,
            direction: Direction::Response,
            flag: 0,
            command,
            payload,
        };
        link.link.get_mut().from_fc.extend(f.encode().unwrap());
    }

    #[test]
    fn a_cycle_is_set_motor_in_slots_then_the_schedule_in_one_write() {
        for version in [MspVersion::V1, MspVersion::V2] {
            let schedule = MspSchedule {
                analog_every: 3,
                ..MspSchedule::default()
            };
            let mut fc = FcLink::new(Line::default(), config(version, schedule));
            let pwm = [1100, 1200, 1300, 1400, 0, 0, 0, 0];
            fc.command(&pwm).unwrap();
            let f = sent(&mut fc);
            let ids: Vec<u16> = f.iter().map(|f| f.command).collect();
            assert_eq!(ids, [214, 108, 102, 110]);
            assert!(f.iter().all(|f| f.version == version));
            let s = SetMotor::from_frame(&f[0]).unwrap();
            assert_eq!(s.pwm, [1200, 1100, 1300, 1400, 1000, 1000, 1000, 1000]);
            // The battery every third cycle.
            fc.command(&pwm).unwrap();
            let ids: Vec<u16> = sent(&mut fc).iter().map(|f| f.command).collect();
            assert_eq!(ids, [214, 108, 102]);
        }
    }

    #[test]
    fn replies_are_mapped_into_b0_and_stamped_with_their_requests_time() {
        let mut fc = FcLink::new(
            Line::default(),
            config(MspVersion::V1, MspSchedule::default()),
        );
        fc.request().unwrap();
        let t0 = now_ns();
        let _ = sent(&mut fc);
        // Betaflight's heading 90 (east, a right turn) is ψ = −90°; its gyro z is B0's.
        let att = Attitude {
            roll_decideg: 100,
            pitch_decideg: -50,
            yaw_deg: 90,
        };
        reply(&mut fc, MspVersion::V1, 108, att.payload());
        let imu = RawImu {
            acc: [0, 0, 2048],
            gyro: [0, 0, 164],
            mag: [0; 3],
        };
        reply(&mut fc, MspVersion::V1, 102, imu.payload());
        std::thread::sleep(std::time::Duration::from_millis(5));
        fc.poll().unwrap();
        let (a, at) = fc.telemetry.attitude.unwrap();
        assert!((a[0] - 10f64.to_radians()).abs() < 1e-9);
        assert!((a[1] + 5f64.to_radians()).abs() < 1e-9);
        assert!((a[2] + 90f64.to_radians()).abs() < 1e-9);
        let (g, gt) = fc.telemetry.gyro.unwrap();
        assert!((g[2] - 10f64.to_radians()).abs() < 1e-9);
        // Stamped when requested (before t0), not when read (5 ms later).
        assert!(at <= t0 && gt <= t0, "{at} {gt} {t0}");
        let s = fc.stats();
        assert_eq!(
            (s.attitude, s.raw_imu, s.unanswered, s.outstanding),
            (1, 1, 0, 1)
        );
        assert!(s.round_trip_max_us >= 5000);
    }
}

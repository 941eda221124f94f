//! The emulated arm MCU (thesis §10.2.3, §10.3.2) on a pty master: applies JointCommand torques
//! to the plant's joints, streams EncoderCounts (5000 counts per revolution by default) at
//! 200 Hz, and disables the drivers (zero torque) 100 ms after the last valid command, as
//! `docs/links.md` asks of the firmware.

use super::corrupt::CorruptIo;
use aerovdc_core::control::MAX_ARM;
use aerovdc_flight::arm::StreamSummary;
use aerovdc_flight::link::{
    ArmFrame, ArmFraming, ArmMessage, EncoderCounts, JointEncoder, JointMode, Link,
};
use serde::Serialize;
use std::fs::File;

/// Counters.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct ArmEmuStats {
    pub stream: StreamSummary,
    pub commands_applied: u64,
    /// Valid frames whose message did not decode or had the wrong joint count.
    pub bad_messages: u64,
    /// Valid messages other than joint commands.
    pub other_messages: u64,
    pub encoder_messages_sent: u64,
    pub write_errors: u64,
    pub read_errors: u64,
    pub driver_timeouts: u64,
}

/// The emulated MCU.
pub struct ArmEmulator {
    link: Link<CorruptIo<File>, ArmFraming>,
    frames: Vec<ArmFrame>,
    n: usize,
    encoder: JointEncoder,
    pub torques: [f64; MAX_ARM],
    last_command_ns: Option<u64>,
    timed_out: bool,
    seq: u16,
    pub stats: ArmEmuStats,
}

impl ArmEmulator {
    pub fn new(io: CorruptIo<File>, n: usize, encoder: JointEncoder) -> Self {
        ArmEmulator {
            link: Link::new(io, ArmFraming::default()),
            frames: Vec::new(),
            n,
            encoder,
            torques: [0.0; MAX_ARM],
            last_command_ns: None,
            timed_out: false,
            seq: 0,
            stats: ArmEmuStats::default(),
        }
    }

    /// Reads and applies commands; the driver timeout.
    pub fn service(&mut self, now: u64) {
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
        for f in &self.frames {
            match ArmMessage::from_frame(f) {
                Ok(ArmMessage::JointCommand(c)) if c.values.len() == self.n => {
                    self.stats.commands_applied += 1;
                    self.last_command_ns = Some(now);
                    self.timed_out = false;
                    for (d, &v) in self.torques.iter_mut().zip(&c.values) {
                        *d = if c.mode == JointMode::Torque {
                            f64::from(v)
                        } else {
                            0.0
                        };
                    }
                }
                Ok(ArmMessage::JointCommand(_)) | Err(_) => self.stats.bad_messages += 1,
                Ok(_) => self.stats.other_messages += 1,
            }
        }
        if let Some(last) = self.last_command_ns {
            if !self.timed_out && now.saturating_sub(last) > 100_000_000 {
                self.timed_out = true;
                self.stats.driver_timeouts += 1;
                self.torques = [0.0; MAX_ARM];
            }
        }
    }

    /// Sends the encoder counts of `joints`, latched at `t_us`.
    pub fn send_encoders(&mut self, joints: &[f64], t_us: u64) {
        let counts = joints[..self.n]
            .iter()
            .map(|&q| self.encoder.counts(q))
            .collect();
        let msg = ArmMessage::EncoderCounts(EncoderCounts {
            seq: self.seq,
            timestamp_us: t_us as u32,
            counts,
        });
        self.seq = self.seq.wrapping_add(1);
        match msg.to_frame() {
            Ok(f) => match self.link.send(&f) {
                Ok(()) => self.stats.encoder_messages_sent += 1,
                Err(_) => self.stats.write_errors += 1,
            },
            Err(_) => self.stats.write_errors += 1,
        }
    }

    pub fn final_stats(&self) -> ArmEmuStats {
        ArmEmuStats {
            stream: self.link.stats().into(),
            ..self.stats.clone()
        }
    }

    pub fn injected(&self) -> super::corrupt::Injected {
        self.link.get_ref().corrupter.injected
    }
}

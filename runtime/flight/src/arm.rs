//! The robotic-arm thread (thesis §10.3.2): at 200 Hz it sends the newest joint torques to the
//! arm MCU (`JointCommand`) and publishes the newest encoder counts as joint angles, stamped
//! with the MCU's clock for differentiation.
//!
//! A read or write error other than a timeout means the link is lost (the pty was closed, the
//! USB cable pulled): the thread sets `lost`, records why, and ends. A fault message of the MCU
//! (driver or encoder) sets `fault`, which the main loop turns into the `arm_fault` trigger.
//! Other rejected frames and messages are counted, never acted on.
//!
//! **Stale commands.** The thread sends the drivers a torque only while the newest command of
//! the main thread is younger than `max_command_age` (`fly --arm-command-timeout-ms`, default
//! 20 ms); after that it sends "disabled" (the drivers off) until a fresh command arrives. A
//! stalled main loop thus never leaves the arm pushing its last torque.

use crate::link::arm_messages::{
    decode_encoder_counts, joint_command_frame, MAX_JOINTS, TYPE_ENCODER_COUNTS,
};
use crate::link::{ArmFraming, ArmMessage, JointEncoder, JointMode, Link, StreamStats};
use crate::rt::{LatestReader, LatestWriter, RateTimer};
use aerovdc_core::control::MAX_ARM;
use serde::Serialize;
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// The joint command the main thread publishes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmCommand {
    /// Torque mode when true, drivers disabled otherwise (fail-safe).
    pub enabled: bool,
    pub torques: [f64; MAX_ARM],
}

/// One encoder reading as joint angles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmSample {
    /// The MCU's latch time (s), unwrapped from its u32 µs counter.
    pub t: f64,
    pub joints: [f64; MAX_ARM],
}

/// What the thread saw.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct ArmStats {
    pub stream: StreamSummary,
    pub encoder_messages: u64,
    /// Valid frames whose message did not decode, or with the wrong joint count.
    pub bad_messages: u64,
    /// Valid messages other than encoder counts (heartbeats, faults, echoed commands).
    pub other_messages: u64,
    pub faults: u64,
    pub commands_sent: u64,
    /// Cycles the newest command was older than the limit: the drivers were disabled.
    pub stale_commands: u64,
    /// Writes that timed out (the MCU side not reading).
    pub write_timeouts: u64,
    /// Missing encoder sequence numbers.
    pub seq_gaps: u64,
    pub lost: Option<String>,
}

/// [`StreamStats`] as JSON.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
pub struct StreamSummary {
    pub bytes_received: u64,
    pub bytes_in_frames: u64,
    pub bytes_discarded: u64,
    pub frames: u64,
    pub bad_header: u64,
    pub oversize: u64,
    pub checksum: u64,
    pub rejected: u64,
}

impl From<StreamStats> for StreamSummary {
    fn from(s: StreamStats) -> Self {
        StreamSummary {
            bytes_received: s.bytes_received,
            bytes_in_frames: s.bytes_in_frames,
            bytes_discarded: s.bytes_discarded,
            frames: s.frames,
            bad_header: s.bad_header,
            oversize: s.oversize,
            checksum: s.checksum,
            rejected: s.rejected(),
        }
    }
}

/// Whether an I/O error is only "nothing yet".
pub fn is_quiet(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock
            | std::io::ErrorKind::TimedOut
            | std::io::ErrorKind::Interrupted
    )
}

/// The thread's fixed inputs.
pub struct ArmThread {
    pub n_arm: usize,
    pub encoder: JointEncoder,
    pub rate_hz: f64,
    /// Commands older than this disable the drivers (ns).
    pub max_command_age_ns: u64,
}

/// Flags the arm thread raises for the main loop.
#[derive(Clone, Default)]
pub struct ArmFlags {
    /// The link is lost (the thread ended).
    pub lost: Arc<AtomicBool>,
    /// The MCU reported a fault.
    pub fault: Arc<AtomicBool>,
}

impl ArmThread {
    /// Starts the thread on `io`; it runs until `stop` is set or the link is lost (then `lost`
    /// is set and `why` says so).
    pub fn spawn<T: Read + Write + Send + 'static>(
        self,
        io: T,
        mut commands: LatestReader<ArmCommand>,
        mut out: LatestWriter<ArmSample>,
        stop: Arc<AtomicBool>,
        flags: ArmFlags,
        live: Arc<Mutex<StreamStats>>,
    ) -> std::io::Result<JoinHandle<ArmStats>> {
        let mut timer =
            RateTimer::new(self.rate_hz).map_err(|e| std::io::Error::other(e.to_string()))?;
        std::thread::Builder::new()
            .name("arm".into())
            .spawn(move || {
                let mut link = Link::new(io, ArmFraming::default());
                let mut stats = ArmStats::default();
                let mut frames = Vec::new();
                let mut seq: u16 = 0;
                let mut clock: Option<(u32, f64)> = None;
                let mut counts = [0i32; MAX_JOINTS];
                let mut last_seq: Option<u16> = None;
                let n = self.n_arm;
                crate::rt::alloc_count::watch_this_thread(Some(
                    crate::rt::alloc_count::Watched::Arm,
                ));
                while !stop.load(Ordering::Relaxed) {
                    timer.wait();
                    frames.clear();
                    if let Err(e) = poll_all(&mut link, &mut frames) {
                        stats.lost = Some(format!("arm link read: {e}"));
                        break;
                    }
                    for f in &frames {
                        if f.msg_type == TYPE_ENCODER_COUNTS {
                            match decode_encoder_counts(f, &mut counts) {
                                Ok((s, ts, k)) if k == n => {
                                    stats.encoder_messages += 1;
                                    if let Some(prev) = last_seq {
                                        let gap = s.wrapping_sub(prev).wrapping_sub(1);
                                        if gap < u16::MAX / 2 {
                                            stats.seq_gaps += u64::from(gap);
                                        }
                                    }
                                    last_seq = Some(s);
                                    let t = match clock {
                                        None => 0.0,
                                        Some((us, t)) => t + f64::from(ts.wrapping_sub(us)) * 1e-6,
                                    };
                                    clock = Some((ts, t));
                                    let mut sample = ArmSample {
                                        t,
                                        ..ArmSample::default()
                                    };
                                    for (q, &k) in sample.joints.iter_mut().zip(&counts[..n]) {
                                        *q = self.encoder.radians(k);
                                    }
                                    out.publish(sample);
                                }
                                _ => stats.bad_messages += 1,
                            }
                            continue;
                        }
                        match ArmMessage::from_frame(f) {
                            Ok(ArmMessage::Fault(_)) => {
                                stats.faults += 1;
                                flags.fault.store(true, Ordering::SeqCst);
                            }
                            Ok(_) => stats.other_messages += 1,
                            Err(_) => stats.bad_messages += 1,
                        }
                    }
                    if let Ok(mut l) = live.lock() {
                        *l = link.stats();
                    }
                    let now = crate::rt::clock::now_ns();
                    let cmd = match commands.read() {
                        Some(c) if c.age_ns(now) <= self.max_command_age_ns => c.value,
                        Some(_) => {
                            stats.stale_commands += 1;
                            ArmCommand::default()
                        }
                        None => ArmCommand::default(),
                    };
                    let mut values = [0f32; MAX_ARM];
                    for (v, &x) in values.iter_mut().zip(&cmd.torques[..n]) {
                        *v = x as f32;
                    }
                    let finite = values[..n].iter().all(|v| v.is_finite());
                    let mode = if cmd.enabled && finite {
                        JointMode::Torque
                    } else {
                        JointMode::Disabled
                    };
                    if !finite {
                        values = [0.0; MAX_ARM];
                    }
                    let Ok(frame) = joint_command_frame(seq, mode, &values[..n]) else {
                        stats.bad_messages += 1;
                        continue;
                    };
                    seq = seq.wrapping_add(1);
                    match link.send(&frame) {
                        Ok(()) => stats.commands_sent += 1,
                        Err(crate::link::LinkError::Io(e)) if is_quiet(&e) => {
                            stats.write_timeouts += 1
                        }
                        Err(e) => {
                            stats.lost = Some(format!("arm link write: {e}"));
                            break;
                        }
                    }
                }
                if stats.lost.is_some() {
                    flags.lost.store(true, Ordering::SeqCst);
                }
                stats.stream = link.stats().into();
                stats
            })
    }
}

/// Reads until the port has nothing more (at most 8 reads).
pub fn poll_all<T: Read + Write, P: crate::link::Framing>(
    link: &mut Link<T, P>,
    frames: &mut Vec<P::Frame>,
) -> Result<(), crate::link::LinkError>
where
    P::Error: std::fmt::Display,
{
    for _ in 0..8 {
        let before = link.stats().bytes_received;
        link.poll(frames)?;
        if link.stats().bytes_received == before {
            break;
        }
    }
    Ok(())
}

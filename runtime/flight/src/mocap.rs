//! The motion-capture thread (thesis §10.3.1): receives poses over UDP at 120 Hz and publishes
//! the newest one through [`mod@crate::rt::latest`] for the main thread to read.
//!
//! Two formats: the project's "AVP1" datagram (`link::simple_pose`, default) and OptiTrack
//! NatNet frame-of-data packets (`link::natnet`, bitstream 3.0, one rigid body). Every datagram
//! that does not decode, and every pose flagged invalid, is counted and dropped.

use crate::link::natnet::{self, NatNetVersion};
use crate::link::{quat_to_euler_zyx, SimplePose};
use crate::rt::LatestWriter;
use serde::Serialize;
use std::net::UdpSocket;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// Which datagrams arrive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MocapFormat {
    Avp1,
    /// NatNet 3.0, the rigid body with this streaming id.
    NatNet {
        rigid_body: i32,
    },
}

/// One pose, in the project's frames (Z up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MocapSample {
    /// The sender's time stamp (s), for differentiation.
    pub t: f64,
    pub position: [f64; 3],
    /// `[roll, pitch, yaw]` (ZYX) of the streamed quaternion.
    pub euler: [f64; 3],
}

/// What the thread saw.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
pub struct MocapStats {
    pub datagrams: u64,
    pub poses: u64,
    /// Datagrams that did not decode (length, magic, CRC, non-finite, NatNet layout).
    pub rejected: u64,
    /// Poses marked invalid (tracking lost), or whose quaternion is degenerate.
    pub invalid: u64,
    /// Socket errors other than the read timeout.
    pub socket_errors: u64,
}

/// Decodes one datagram; `Err(true)` for a decode error, `Err(false)` for an invalid pose.
fn decode(bytes: &[u8], format: MocapFormat) -> Result<MocapSample, bool> {
    let (t, position, quat, valid) = match format {
        MocapFormat::Avp1 => {
            let p = SimplePose::decode(bytes).map_err(|_| true)?;
            (p.t, p.position, p.quat_wxyz, p.valid)
        }
        MocapFormat::NatNet { rigid_body } => {
            let f = natnet::decode(bytes, NatNetVersion::V3_0).map_err(|_| true)?;
            let b = f
                .rigid_bodies
                .iter()
                .find(|b| b.id == rigid_body)
                .ok_or(false)?;
            let t = crate::rt::clock::now_ns() as f64 * 1e-9;
            (t, b.position_f64(), b.quat_wxyz(), b.tracking_valid())
        }
    };
    if !valid {
        return Err(false);
    }
    let euler = quat_to_euler_zyx(quat).ok_or(false)?;
    Ok(MocapSample { t, position, euler })
}

/// Starts the thread on `socket` (bound by the caller); it runs until `stop` is set and
/// returns its counters.
pub fn spawn(
    socket: UdpSocket,
    format: MocapFormat,
    mut out: LatestWriter<MocapSample>,
    stop: Arc<AtomicBool>,
) -> std::io::Result<JoinHandle<MocapStats>> {
    socket.set_read_timeout(Some(Duration::from_millis(10)))?;
    std::thread::Builder::new()
        .name("mocap".into())
        .spawn(move || {
            let mut stats = MocapStats::default();
            let mut buf = [0u8; 2048];
            while !stop.load(Ordering::Relaxed) {
                let n = match socket.recv(&mut buf) {
                    Ok(n) => n,
                    Err(e)
                        if matches!(
                            e.kind(),
                            std::io::ErrorKind::WouldBlock
                                | std::io::ErrorKind::TimedOut
                                | std::io::ErrorKind::Interrupted
                        ) =>
                    {
                        continue
                    }
                    Err(_) => {
                        stats.socket_errors += 1;
                        std::thread::sleep(Duration::from_millis(1));
                        continue;
                    }
                };
                stats.datagrams += 1;
                match decode(&buf[..n], format) {
                    Ok(sample) => {
                        stats.poses += 1;
                        out.publish(sample);
                    }
                    Err(true) => stats.rejected += 1,
                    Err(false) => stats.invalid += 1,
                }
            }
            stats
        })
}

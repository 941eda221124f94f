//! The emulated motion-capture stream (thesis §10.2.1, §10.3.1): the plant's base pose as AVP1
//! datagrams (or NatNet 3.0 frames, rigid body 1) over loopback UDP at 120 Hz.

use super::corrupt::Corrupter;
use aerovdc_flight::link::natnet::{self, NatNetFrame, NatNetVersion, RigidBody};
use aerovdc_flight::link::SimplePose;
use serde::Serialize;
use std::net::{SocketAddr, UdpSocket};

/// Counters.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
pub struct MocapEmuStats {
    pub sent: u64,
    pub corrupted: u64,
    pub garbage_datagrams: u64,
    pub send_errors: u64,
}

/// `[w, x, y, z]` of `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn quat_from_euler_zyx(e: [f64; 3]) -> [f64; 4] {
    let (sr, cr) = (0.5 * e[0]).sin_cos();
    let (sp, cp) = (0.5 * e[1]).sin_cos();
    let (sy, cy) = (0.5 * e[2]).sin_cos();
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
}

/// The sender.
pub struct MocapSender {
    socket: UdpSocket,
    target: SocketAddr,
    natnet: bool,
    seq: u32,
    corrupter: Corrupter,
    pub stats: MocapEmuStats,
}

impl MocapSender {
    pub fn new(target: SocketAddr, natnet: bool, corrupter: Corrupter) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(("127.0.0.1", 0))?;
        Ok(MocapSender {
            socket,
            target,
            natnet,
            seq: 0,
            corrupter,
            stats: MocapEmuStats::default(),
        })
    }

    /// Sends one pose at time `t` (s).
    pub fn send(&mut self, t: f64, position: [f64; 3], euler: [f64; 3]) {
        let q = quat_from_euler_zyx(euler);
        let bytes = if self.natnet {
            let body = RigidBody {
                id: 1,
                position: position.map(|x| x as f32),
                orientation_xyzw: [q[1], q[2], q[3], q[0]].map(|x| x as f32),
                mean_marker_error: 0.0,
                params: 1,
            };
            let frame = NatNetFrame {
                frame_number: self.seq as i32,
                rigid_bodies: vec![body],
            };
            natnet::encode(&frame, t, NatNetVersion::V3_0).ok()
        } else {
            SimplePose {
                seq: self.seq,
                t,
                position,
                quat_wxyz: q,
                valid: true,
            }
            .encode()
            .ok()
            .map(|b| b.to_vec())
        };
        self.seq = self.seq.wrapping_add(1);
        let Some(mut bytes) = bytes else {
            self.stats.send_errors += 1;
            return;
        };
        let garbage = self.corrupter.garbage();
        if !garbage.is_empty() && self.socket.send_to(&garbage, self.target).is_ok() {
            self.stats.garbage_datagrams += 1;
        }
        if self.corrupter.flip(&mut bytes) {
            self.stats.corrupted += 1;
        }
        match self.socket.send_to(&bytes, self.target) {
            Ok(_) => self.stats.sent += 1,
            Err(_) => self.stats.send_errors += 1,
        }
    }
}

//! The emulated motion-capture stream (thesis §10.2.1, §10.3.1): the plant's base pose as AVP1
//! datagrams, or as NatNet frames of data of a chosen bitstream (3.0–4.4) in Motive's Y-up
//! frame (or Z up), at 120 Hz, to a unicast address or a multicast group (sent from `from`;
//! 127.0.0.1 keeps multicast on loopback).
//!
//! For NatNet it also answers what a Motive server answers on its command port: NAT_CONNECT
//! with NAT_SERVERINFO (its bitstream version) and NAT_REQUEST_MODELDEF with the one rigid
//! body's description (its name and streaming id), on the same socket the frames leave from,
//! so `fly --mocap-server` can point at `from`.

use super::corrupt::Corrupter;
use aerovdc_flight::link::natnet::{self, NatNetFrame, NatNetVersion, RigidBody};
use aerovdc_flight::link::natnet_command as cmd;
use aerovdc_flight::link::{udp, z_up_to_y_up_position, z_up_to_y_up_quat, SimplePose};
use aerovdc_flight::mocap::UpAxis;
use serde::Serialize;
use std::net::{SocketAddr, UdpSocket};

/// Counters.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
pub struct MocapEmuStats {
    pub sent: u64,
    pub corrupted: u64,
    pub garbage_datagrams: u64,
    pub send_errors: u64,
    /// NAT_CONNECT and NAT_REQUEST_MODELDEF answered.
    pub commands_answered: u64,
    /// Frames sent with the injected position jump.
    pub jumps_injected: u64,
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

/// What the stream carries.
#[derive(Clone, Debug, PartialEq)]
pub enum MocapStream {
    Avp1,
    NatNet {
        version: NatNetVersion,
        up: UpAxis,
        rigid_body_id: i32,
        rigid_body_name: String,
    },
}

/// The sender.
pub struct MocapSender {
    socket: UdpSocket,
    target: SocketAddr,
    stream: MocapStream,
    seq: u32,
    corrupter: Corrupter,
    pub stats: MocapEmuStats,
}

impl MocapSender {
    /// A sender from `from` (port 0: any) to `target`.
    pub fn new(
        from: SocketAddr,
        target: SocketAddr,
        stream: MocapStream,
        corrupter: Corrupter,
    ) -> std::io::Result<Self> {
        let socket = udp::sender(from, target)?;
        socket.set_nonblocking(true)?;
        Ok(MocapSender {
            socket,
            target,
            stream,
            seq: 0,
            corrupter,
            stats: MocapEmuStats::default(),
        })
    }

    /// The address the datagrams leave from (the emulated server's command address).
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Answers the commands that have arrived (NatNet only; never blocks).
    pub fn service(&mut self) {
        let MocapStream::NatNet {
            version,
            rigid_body_id,
            rigid_body_name,
            ..
        } = &self.stream
        else {
            return;
        };
        let mut buf = [0u8; 1024];
        while let Ok((n, from)) = self.socket.recv_from(&mut buf) {
            let reply = match natnet::message_id(&buf[..n]) {
                Some(cmd::NAT_CONNECT) => Some(cmd::encode_server_info(
                    "aerovdc hil",
                    *version,
                    self.target.port(),
                    match self.target {
                        SocketAddr::V4(a) if a.ip().is_multicast() => Some(*a.ip()),
                        _ => None,
                    },
                )),
                Some(cmd::NAT_REQUEST_MODELDEF) => Some(cmd::encode_rigid_body_descriptions(
                    &[(*rigid_body_id, rigid_body_name.as_str())],
                    *version,
                )),
                _ => None,
            };
            if let Some(reply) = reply {
                if self.socket.send_to(&reply, from).is_ok() {
                    self.stats.commands_answered += 1;
                }
            }
        }
    }

    /// Sends one pose at time `t` (s), in the project's Z-up frame; `offset` (m) is added to
    /// the position (the injected jump).
    pub fn send(&mut self, t: f64, position: [f64; 3], euler: [f64; 3], offset: [f64; 3]) {
        let q = quat_from_euler_zyx(euler);
        let position = [0, 1, 2].map(|k| position[k] + offset[k]);
        if offset != [0.0; 3] {
            self.stats.jumps_injected += 1;
        }
        let bytes = match &self.stream {
            MocapStream::NatNet {
                version,
                up,
                rigid_body_id,
                ..
            } => {
                let (p, q) = match up {
                    UpAxis::Y => (z_up_to_y_up_position(position), z_up_to_y_up_quat(q)),
                    UpAxis::Z => (position, q),
                };
                let body = RigidBody {
                    id: *rigid_body_id,
                    position: p.map(|x| x as f32),
                    orientation_xyzw: [q[1], q[2], q[3], q[0]].map(|x| x as f32),
                    mean_marker_error: 0.0,
                    params: 1,
                };
                let frame = NatNetFrame {
                    frame_number: self.seq as i32,
                    rigid_bodies: vec![body],
                };
                natnet::encode(&frame, t, *version).ok()
            }
            MocapStream::Avp1 => SimplePose {
                seq: self.seq,
                t,
                position,
                quat_wxyz: q,
                valid: true,
            }
            .encode()
            .ok()
            .map(|b| b.to_vec()),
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

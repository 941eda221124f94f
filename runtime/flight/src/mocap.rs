//! The motion-capture thread (thesis §10.3.1): receives poses over UDP at 120 Hz and publishes
//! the newest good one through [`mod@crate::rt::latest`] for the main thread to read.
//!
//! Two formats: the project's "AVP1" datagram (`link::simple_pose`, default, already Z up) and
//! OptiTrack NatNet frames of data (`link::natnet`, bitstreams 3.0–4.4). For NatNet:
//!
//! - **Version**: `natnet_version`, or asked of the server (`server`, its command port 1510)
//!   with NAT_CONNECT until NAT_SERVERINFO answers; frames before that are counted `waiting`.
//! - **Rigid body**: by streaming id, or by name, resolved from the server's data descriptions
//!   (NAT_REQUEST_MODELDEF → NAT_MODELDEF), asked again when a frame says the tracked models
//!   changed.
//! - **Addressing** ([`open`]): unicast on `bind:port`, or a multicast `group` joined on
//!   `interface` (the socket then binds 0.0.0.0 unless `bind` says otherwise, with
//!   `SO_REUSEADDR` so that other clients on the host share the port).
//! - **Sources**: datagrams from addresses outside `sources` (or, without a list, other than the
//!   server's, when one is set) are dropped and counted `foreign_source`.
//! - **Axes**: `up` Y (Motive's default) is converted to the project's Z-up frame
//!   ([`crate::link::mocap_axes`]); Z is taken as it is.
//!
//! Sanity rules, in order, each counted and none latching: a frame that does not decode
//! (`rejected`); the body missing (`missing_body`) or not tracked, or a degenerate quaternion
//! (`invalid`); a non-finite number (`nonfinite`); a frame number (NatNet) or time stamp
//! (AVP1) not newer than the last one (`stale`; after [`RESYNC_AFTER`] in a row the sender is
//! taken to have restarted, `resyncs`); a position more than `max_jump_m` from the last
//! published pose (`jumps`). A dropped datagram leaves the previous good pose in place; the
//! main loop's staleness timeout handles a loss that persists.
//!
//! The thread receives into one 64 KiB buffer allocated when it starts and does not allocate
//! per datagram.

use crate::link::natnet::{self, NatNetVersion};
use crate::link::natnet_command::{self as cmd, NAT_MODELDEF, NAT_SERVERINFO};
use crate::link::{mocap_axes, quat_to_euler_zyx, SimplePose};
use crate::rt::clock::now_ns;
use crate::rt::LatestWriter;
use serde::Serialize;
use std::io;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, SocketAddrV4, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// Bytes of the receive buffer: the largest UDP datagram fits.
pub const RECV_BUFFER: usize = 65536;
/// Consecutive stale frames after which the sender is taken to have restarted its numbering.
pub const RESYNC_AFTER: u32 = 120;
/// How often a request to the server is repeated until it answers (ns).
const REQUEST_PERIOD_NS: u64 = 500_000_000;
/// How often a unicast client sends NAT_KEEPALIVE (ns).
const KEEPALIVE_PERIOD_NS: u64 = 1_000_000_000;

/// Which datagrams arrive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MocapFormat {
    Avp1,
    NatNet,
}

/// The up axis of the NatNet stream (Motive's Streaming → Up Axis).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum UpAxis {
    Y,
    Z,
}

/// Which NatNet rigid body is the aircraft.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RigidBodySelect {
    Id(i32),
    /// Resolved from the server's data descriptions.
    Name(String),
}

/// An allowed sender: an address, and optionally its port.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SourceFilter {
    pub ip: IpAddr,
    pub port: Option<u16>,
}

impl SourceFilter {
    pub fn allows(&self, from: SocketAddr) -> bool {
        self.ip == from.ip() && self.port.is_none_or(|p| p == from.port())
    }
}

impl std::str::FromStr for SourceFilter {
    type Err = String;

    /// `IP` or `IP:PORT`.
    fn from_str(s: &str) -> Result<Self, String> {
        if let Ok(ip) = s.parse::<IpAddr>() {
            return Ok(SourceFilter { ip, port: None });
        }
        s.parse::<SocketAddr>()
            .map(|a| SourceFilter {
                ip: a.ip(),
                port: Some(a.port()),
            })
            .map_err(|_| format!("{s:?} is not an address: expected IP or IP:PORT"))
    }
}

/// Everything the mocap link is told.
#[derive(Clone, Debug, PartialEq)]
pub struct MocapOptions {
    pub format: MocapFormat,
    /// The data port (1511 for Motive).
    pub port: u16,
    /// The local address to bind; default 127.0.0.1 (falling back to 0.0.0.0) for unicast,
    /// 0.0.0.0 for multicast.
    pub bind: Option<Ipv4Addr>,
    /// The multicast group to join (Motive: 239.255.42.99); `None`: unicast.
    pub group: Option<Ipv4Addr>,
    /// The interface to join the group on (0.0.0.0: the kernel's choice).
    pub interface: Ipv4Addr,
    /// Allowed senders; empty: the server's address if one is set, else any.
    pub sources: Vec<SourceFilter>,
    /// The NatNet server's command address (port 1510), asked for the version and names.
    pub server: Option<SocketAddr>,
    /// The bitstream version; `None`: asked of `server`.
    pub natnet_version: Option<NatNetVersion>,
    pub rigid_body: RigidBodySelect,
    pub up: UpAxis,
    /// Largest accepted position change between consecutive published poses (m).
    pub max_jump_m: f64,
}

impl Default for MocapOptions {
    fn default() -> Self {
        MocapOptions {
            format: MocapFormat::Avp1,
            port: cmd::DATA_PORT,
            bind: None,
            group: None,
            interface: Ipv4Addr::UNSPECIFIED,
            sources: Vec::new(),
            server: None,
            natnet_version: None,
            rigid_body: RigidBodySelect::Id(1),
            up: UpAxis::Y,
            max_jump_m: 0.5,
        }
    }
}

/// Errors of [`MocapOptions::validate`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MocapOptionsError {
    #[error("NatNet needs the bitstream version: --natnet-version X.Y, or --mocap-server ADDR to ask it")]
    NoVersion,
    #[error("--rigid-body-name needs --mocap-server ADDR: names come from the server's data descriptions")]
    NameWithoutServer,
    #[error("the rigid body name is empty")]
    EmptyName,
    #[error("--mocap-max-jump {0}: must be a finite number of metres above 0")]
    BadJump(f64),
    #[error("--mocap-group {0}: not a multicast address (224.0.0.0/4)")]
    NotMulticast(Ipv4Addr),
}

impl MocapOptions {
    /// Checks the combination before anything is opened.
    pub fn validate(&self) -> Result<(), MocapOptionsError> {
        if !(self.max_jump_m.is_finite() && self.max_jump_m > 0.0) {
            return Err(MocapOptionsError::BadJump(self.max_jump_m));
        }
        if let Some(g) = self.group {
            if !g.is_multicast() {
                return Err(MocapOptionsError::NotMulticast(g));
            }
        }
        if self.format == MocapFormat::NatNet {
            if self.natnet_version.is_none() && self.server.is_none() {
                return Err(MocapOptionsError::NoVersion);
            }
            if let RigidBodySelect::Name(n) = &self.rigid_body {
                if n.is_empty() {
                    return Err(MocapOptionsError::EmptyName);
                }
                if self.server.is_none() {
                    return Err(MocapOptionsError::NameWithoutServer);
                }
            }
        }
        Ok(())
    }
}

/// Opens the receiving socket: bound, and joined to the multicast group if there is one.
pub fn open(opts: &MocapOptions) -> io::Result<UdpSocket> {
    let Some(group) = opts.group else {
        // Unicast: a plain bind, so that a second receiver on the port is an error, not a
        // silent split of the stream.
        return match opts.bind {
            Some(ip) => UdpSocket::bind((ip, opts.port)),
            None => UdpSocket::bind((Ipv4Addr::LOCALHOST, opts.port))
                .or_else(|_| UdpSocket::bind((Ipv4Addr::UNSPECIFIED, opts.port))),
        };
    };
    let ip = opts.bind.unwrap_or(Ipv4Addr::UNSPECIFIED);
    let socket = crate::link::udp::bind_reuse(SocketAddrV4::new(ip, opts.port))?;
    socket.join_multicast_v4(&group, &opts.interface)?;
    Ok(socket)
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
    /// Poses published.
    pub poses: u64,
    /// Datagrams that did not decode (length, magic, CRC, non-finite AVP1, NatNet layout).
    pub rejected: u64,
    /// Poses marked invalid (tracking lost), or whose quaternion is degenerate.
    pub invalid: u64,
    /// Socket errors other than the read timeout.
    pub socket_errors: u64,
    /// Datagrams from a sender outside the allowed sources.
    pub foreign_source: u64,
    /// Frames not newer than the last (frame number, or AVP1 time stamp).
    pub stale: u64,
    /// Times the sender's numbering restarted (after `RESYNC_AFTER` stale frames in a row).
    pub resyncs: u64,
    /// Poses more than `max_jump_m` from the last published one.
    pub jumps: u64,
    /// NatNet poses or time stamps that are not finite.
    pub nonfinite: u64,
    /// NatNet frames without the selected rigid body.
    pub missing_body: u64,
    /// NatNet frames before the version or the rigid body's id was known.
    pub waiting: u64,
    /// Other NatNet messages (server info, data descriptions, ...).
    pub other_messages: u64,
    /// Datagrams that filled the whole receive buffer (possibly truncated), dropped.
    pub oversize: u64,
    /// Requests sent to the server (NAT_CONNECT, NAT_REQUEST_MODELDEF, NAT_KEEPALIVE).
    pub requests_sent: u64,
    /// The bitstream decoded (given, or the server's).
    pub natnet_version: Option<NatNetVersion>,
    /// The streaming id of the rigid body (given, or resolved from its name).
    pub rigid_body_id: Option<i32>,
}

/// A request the receiver wants sent to the server.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Request {
    Connect,
    ModelDef,
    KeepAlive,
}

/// The receiving state machine, apart from the socket (for tests).
pub struct Receiver {
    opts: MocapOptions,
    version: Option<NatNetVersion>,
    body: Option<i32>,
    want_modeldef: bool,
    last_frame: Option<i64>,
    last_t: Option<f64>,
    last_position: Option<[f64; 3]>,
    stale_run: u32,
    next_request_ns: u64,
    next_keepalive_ns: u64,
    pub stats: MocapStats,
}

impl Receiver {
    pub fn new(opts: MocapOptions) -> Receiver {
        let body = match opts.rigid_body {
            RigidBodySelect::Id(id) => Some(id),
            RigidBodySelect::Name(_) => None,
        };
        let version = opts.natnet_version;
        Receiver {
            want_modeldef: body.is_none(),
            version,
            body,
            last_frame: None,
            last_t: None,
            last_position: None,
            stale_run: 0,
            next_request_ns: 0,
            next_keepalive_ns: 0,
            stats: MocapStats {
                natnet_version: version.filter(|_| opts.format == MocapFormat::NatNet),
                rigid_body_id: body.filter(|_| opts.format == MocapFormat::NatNet),
                ..Default::default()
            },
            opts,
        }
    }

    /// Whether a datagram from `from` is allowed.
    pub fn allows(&self, from: SocketAddr) -> bool {
        if !self.opts.sources.is_empty() {
            return self.opts.sources.iter().any(|s| s.allows(from));
        }
        match self.opts.server {
            Some(server) => server.ip() == from.ip(),
            None => true,
        }
    }

    /// The request due at `now` (ns), if any.
    pub fn due_request(&mut self, now: u64) -> Option<Request> {
        if self.opts.format != MocapFormat::NatNet {
            return None;
        }
        self.opts.server?;
        if now >= self.next_request_ns {
            let r = if self.version.is_none() {
                Some(Request::Connect)
            } else if self.want_modeldef {
                Some(Request::ModelDef)
            } else {
                None
            };
            if r.is_some() {
                self.next_request_ns = now + REQUEST_PERIOD_NS;
                self.next_keepalive_ns = now + KEEPALIVE_PERIOD_NS;
                return r;
            }
        }
        if self.opts.group.is_none() && now >= self.next_keepalive_ns {
            self.next_keepalive_ns = now + KEEPALIVE_PERIOD_NS;
            return Some(Request::KeepAlive);
        }
        None
    }

    /// Handles one datagram from `from`; returns the pose to publish.
    pub fn handle(&mut self, bytes: &[u8], from: SocketAddr) -> Option<MocapSample> {
        self.stats.datagrams += 1;
        if !self.allows(from) {
            self.stats.foreign_source += 1;
            return None;
        }
        match self.opts.format {
            MocapFormat::Avp1 => self.avp1(bytes),
            MocapFormat::NatNet => self.natnet(bytes),
        }
    }

    fn avp1(&mut self, bytes: &[u8]) -> Option<MocapSample> {
        let Ok(p) = SimplePose::decode(bytes) else {
            self.stats.rejected += 1;
            return None;
        };
        if !p.valid {
            self.stats.invalid += 1;
            return None;
        }
        let Some(euler) = quat_to_euler_zyx(p.quat_wxyz) else {
            self.stats.invalid += 1;
            return None;
        };
        let newer = self.last_t.is_none_or(|last| p.t > last);
        if !self.order(newer) {
            return None;
        }
        self.last_t = Some(p.t);
        self.accept(MocapSample {
            t: p.t,
            position: p.position,
            euler,
        })
    }

    fn natnet(&mut self, bytes: &[u8]) -> Option<MocapSample> {
        match natnet::message_id(bytes) {
            Some(natnet::NAT_FRAMEOFDATA) => {}
            Some(NAT_SERVERINFO) => {
                self.stats.other_messages += 1;
                if let Ok(info) = cmd::decode_server_info(bytes) {
                    if self.version.is_none() && info.natnet.is_supported() {
                        self.version = Some(info.natnet);
                        self.stats.natnet_version = Some(info.natnet);
                        self.next_request_ns = 0;
                        crate::mocap::say_resolved("natnet_version", &info.natnet.to_string());
                    }
                }
                return None;
            }
            Some(NAT_MODELDEF) => {
                self.stats.other_messages += 1;
                if let (Some(v), RigidBodySelect::Name(name)) =
                    (self.version, &self.opts.rigid_body)
                {
                    if let Ok(Some(id)) = cmd::find_rigid_body(bytes, v, name) {
                        if self.body != Some(id) {
                            say_resolved("rigid_body", &format!("{name}={id}"));
                        }
                        self.body = Some(id);
                        self.stats.rigid_body_id = Some(id);
                        self.want_modeldef = false;
                    }
                }
                return None;
            }
            _ => {
                self.stats.other_messages += 1;
                return None;
            }
        }
        let Some(version) = self.version else {
            self.stats.waiting += 1;
            return None;
        };
        let frame = match natnet::decode_frame(bytes, version) {
            Ok(f) => f,
            Err(_) => {
                self.stats.rejected += 1;
                return None;
            }
        };
        if frame.params & 0x02 != 0 && matches!(self.opts.rigid_body, RigidBodySelect::Name(_)) {
            // The tracked models changed: ask for the names again (the id stays until then).
            self.want_modeldef = true;
        }
        let Some(id) = self.body else {
            self.stats.waiting += 1;
            return None;
        };
        let Some(body) = frame.rigid_body(id) else {
            self.stats.missing_body += 1;
            return None;
        };
        if !body.tracking_valid() {
            self.stats.invalid += 1;
            return None;
        }
        if !(body.is_finite() && frame.timestamp.is_finite()) {
            self.stats.nonfinite += 1;
            return None;
        }
        let (position, quat) = match self.opts.up {
            UpAxis::Y => (
                mocap_axes::y_up_to_z_up_position(body.position_f64()),
                mocap_axes::y_up_to_z_up_quat(body.quat_wxyz()),
            ),
            UpAxis::Z => (body.position_f64(), body.quat_wxyz()),
        };
        let Some(euler) = quat_to_euler_zyx(quat) else {
            self.stats.invalid += 1;
            return None;
        };
        let number = i64::from(frame.frame_number);
        let newer = self.last_frame.is_none_or(|last| number > last);
        if !self.order(newer) {
            return None;
        }
        self.last_frame = Some(number);
        self.accept(MocapSample {
            t: frame.timestamp,
            position,
            euler,
        })
    }

    /// The ordering rule: `false` (counted stale) for an old frame, until `RESYNC_AFTER` in a
    /// row.
    fn order(&mut self, newer: bool) -> bool {
        if newer {
            self.stale_run = 0;
            return true;
        }
        self.stale_run += 1;
        if self.stale_run >= RESYNC_AFTER {
            self.stale_run = 0;
            self.stats.resyncs += 1;
            self.last_position = None;
            return true;
        }
        self.stats.stale += 1;
        false
    }

    /// The jump rule, then publication.
    fn accept(&mut self, s: MocapSample) -> Option<MocapSample> {
        if let Some(last) = self.last_position {
            let d = (0..3)
                .map(|k| (s.position[k] - last[k]).powi(2))
                .sum::<f64>();
            if d.is_nan() || d.sqrt() > self.opts.max_jump_m {
                self.stats.jumps += 1;
                return None;
            }
        }
        self.last_position = Some(s.position);
        self.stats.poses += 1;
        Some(s)
    }
}

/// Prints one `MOCAP key=value` line (once per resolution, not per datagram).
fn say_resolved(key: &str, value: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "MOCAP {key}={value}");
    let _ = out.flush();
}

/// Starts the thread on `socket` (from [`open`]); it runs until `stop` is set and returns its
/// counters.
pub fn spawn(
    socket: UdpSocket,
    opts: MocapOptions,
    mut out: LatestWriter<MocapSample>,
    stop: Arc<AtomicBool>,
) -> io::Result<JoinHandle<MocapStats>> {
    socket.set_read_timeout(Some(Duration::from_millis(10)))?;
    let server = opts.server;
    std::thread::Builder::new()
        .name("mocap".into())
        .spawn(move || {
            let mut rx = Receiver::new(opts);
            let mut buf = vec![0u8; RECV_BUFFER].into_boxed_slice();
            let connect = cmd::connect(NatNetVersion::NEWEST);
            let modeldef = cmd::request(cmd::NAT_REQUEST_MODELDEF);
            let keepalive = cmd::request(cmd::NAT_KEEPALIVE);
            crate::rt::alloc_count::watch_this_thread(Some(crate::rt::alloc_count::Watched::Mocap));
            while !stop.load(Ordering::Relaxed) {
                if let (Some(server), Some(r)) = (server, rx.due_request(now_ns())) {
                    let bytes: &[u8] = match r {
                        Request::Connect => &connect,
                        Request::ModelDef => &modeldef,
                        Request::KeepAlive => &keepalive,
                    };
                    match socket.send_to(bytes, server) {
                        Ok(_) => rx.stats.requests_sent += 1,
                        Err(_) => rx.stats.socket_errors += 1,
                    }
                }
                let (n, from) = match socket.recv_from(&mut buf) {
                    Ok(got) => got,
                    Err(e)
                        if matches!(
                            e.kind(),
                            io::ErrorKind::WouldBlock
                                | io::ErrorKind::TimedOut
                                | io::ErrorKind::Interrupted
                        ) =>
                    {
                        continue
                    }
                    Err(_) => {
                        rx.stats.socket_errors += 1;
                        std::thread::sleep(Duration::from_millis(1));
                        continue;
                    }
                };
                if n >= buf.len() {
                    rx.stats.datagrams += 1;
                    rx.stats.oversize += 1;
                    continue;
                }
                if let Some(sample) = rx.handle(&buf[..n], from) {
                    out.publish(sample);
                }
            }
            rx.stats
        })
}

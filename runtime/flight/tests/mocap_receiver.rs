//! The mocap thread's rules on datagrams (`mocap::Receiver`): the source filter, the version
//! and rigid-body name asked of the server, the stale, jump and non-finite rules with their
//! counters, the Y-up conversion; that handling a frame does not allocate; and `mocap::open`
//! receiving a multicast stream on loopback.

use aerovdc_flight::link::natnet::{self, NatNetFrame, NatNetVersion, RigidBody};
use aerovdc_flight::link::natnet_command as cmd;
use aerovdc_flight::link::udp;
use aerovdc_flight::mocap::{
    self, MocapFormat, MocapOptions, MocapOptionsError, Receiver, RigidBodySelect, SourceFilter,
    UpAxis,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::net::{Ipv4Addr, SocketAddr};
use std::time::Duration;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// `System`, counting this thread's allocations while `COUNTING`.
struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = COUNTING.try_with(|on| {
            if on.get() {
                let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
            }
        });
        // SAFETY: forwarded unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const MOTIVE: &str = "127.0.0.1:1510";

fn from(s: &str) -> SocketAddr {
    s.parse().unwrap()
}

fn natnet_opts(version: Option<NatNetVersion>) -> MocapOptions {
    MocapOptions {
        format: MocapFormat::NatNet,
        natnet_version: version,
        sources: vec!["127.0.0.1".parse().unwrap()],
        rigid_body: RigidBodySelect::Id(3),
        ..Default::default()
    }
}

/// A frame with body 3 at `p` (Motive's frame) and body 8 elsewhere.
fn frame(number: i32, p: [f32; 3], version: NatNetVersion) -> Vec<u8> {
    let body = |id, position| RigidBody {
        id,
        position,
        orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
        mean_marker_error: 0.0,
        params: 1,
    };
    natnet::encode(
        &NatNetFrame {
            frame_number: number,
            rigid_bodies: vec![body(8, [9.0, 9.0, 9.0]), body(3, p)],
        },
        f64::from(number) / 120.0,
        version,
    )
    .unwrap()
}

#[test]
fn y_up_poses_arrive_z_up_and_z_up_as_they_are() {
    let v = NatNetVersion::V4_1;
    let mut rx = Receiver::new(natnet_opts(Some(v)));
    let s = rx
        .handle(&frame(1, [1.5, 1.0, -0.5], v), from(MOTIVE))
        .unwrap();
    // (x, y, z)_Zup = (x, −z, y)_Yup: one metre up, half a metre along +y.
    assert_eq!(s.position, [1.5, 0.5, 1.0]);
    assert_eq!(s.euler, [0.0, 0.0, 0.0]);
    assert_eq!(s.t, 1.0 / 120.0);
    let mut z = Receiver::new(MocapOptions {
        up: UpAxis::Z,
        ..natnet_opts(Some(v))
    });
    let s = z
        .handle(&frame(1, [1.5, 1.0, -0.5], v), from(MOTIVE))
        .unwrap();
    assert_eq!(s.position, [1.5, 1.0, -0.5]);
}

#[test]
fn a_spoofed_sender_is_rejected_and_counted() {
    let v = NatNetVersion::V3_1;
    let mut rx = Receiver::new(natnet_opts(Some(v)));
    assert!(rx
        .handle(&frame(1, [0.0; 3], v), from("127.0.0.2:1511"))
        .is_none());
    assert!(rx
        .handle(&frame(2, [0.0; 3], v), from("10.1.2.3:50000"))
        .is_none());
    assert!(rx
        .handle(&frame(3, [0.0; 3], v), from("127.0.0.1:50000"))
        .is_some());
    assert_eq!(rx.stats.foreign_source, 2);
    assert_eq!(rx.stats.poses, 1);
    // With a port in the filter, the port must match too.
    let mut rx = Receiver::new(MocapOptions {
        sources: vec!["127.0.0.1:1511".parse().unwrap()],
        ..natnet_opts(Some(v))
    });
    assert!(rx
        .handle(&frame(1, [0.0; 3], v), from("127.0.0.1:1512"))
        .is_none());
    assert!(rx
        .handle(&frame(2, [0.0; 3], v), from("127.0.0.1:1511"))
        .is_some());
    // Without a list, the server's address is the only source.
    let mut rx = Receiver::new(MocapOptions {
        sources: vec![],
        server: Some(from("127.0.0.5:1510")),
        ..natnet_opts(Some(v))
    });
    assert!(rx
        .handle(&frame(1, [0.0; 3], v), from("127.0.0.1:1511"))
        .is_none());
    assert!(rx
        .handle(&frame(2, [0.0; 3], v), from("127.0.0.5:1511"))
        .is_some());
    assert!("not an address".parse::<SourceFilter>().is_err());
}

#[test]
fn old_frames_jumps_and_non_finite_poses_are_dropped_and_counted() {
    let v = NatNetVersion::V4_0;
    let mut rx = Receiver::new(natnet_opts(Some(v)));
    let m = from(MOTIVE);
    assert!(rx.handle(&frame(10, [0.0, 1.0, 0.0], v), m).is_some());
    // Older and repeated frame numbers.
    assert!(rx.handle(&frame(9, [0.0, 1.0, 0.0], v), m).is_none());
    assert!(rx.handle(&frame(10, [0.0, 1.0, 0.0], v), m).is_none());
    assert_eq!(rx.stats.stale, 2);
    // A 0.6 m jump in one frame, then the body back where it was: the jump alone is dropped.
    assert!(rx.handle(&frame(11, [0.6, 1.0, 0.0], v), m).is_none());
    assert_eq!(rx.stats.jumps, 1);
    let s = rx.handle(&frame(12, [0.01, 1.0, 0.0], v), m).unwrap();
    assert!((s.position[0] - 0.01).abs() < 1e-6);
    // Non-finite numbers.
    assert!(rx.handle(&frame(13, [f32::NAN, 1.0, 0.0], v), m).is_none());
    assert!(rx
        .handle(&frame(14, [f32::INFINITY, 1.0, 0.0], v), m)
        .is_none());
    assert_eq!(rx.stats.nonfinite, 2);
    // A frame without body 3, an untracked body 3, garbage.
    let lone = natnet::encode(
        &NatNetFrame {
            frame_number: 15,
            rigid_bodies: vec![],
        },
        0.0,
        v,
    )
    .unwrap();
    assert!(rx.handle(&lone, m).is_none());
    assert_eq!(rx.stats.missing_body, 1);
    assert!(rx.handle(&[7, 0, 3, 0, 1, 2, 3], m).is_none());
    assert_eq!(rx.stats.rejected, 1);
    // None of it latched: the next good frame is published.
    assert!(rx.handle(&frame(20, [0.02, 1.0, 0.0], v), m).is_some());
    assert_eq!(rx.stats.poses, 3);
}

#[test]
fn a_restarted_sender_is_followed_after_a_second_of_old_frame_numbers() {
    let v = NatNetVersion::V4_1;
    let mut rx = Receiver::new(natnet_opts(Some(v)));
    let m = from(MOTIVE);
    assert!(rx.handle(&frame(100_000, [0.0; 3], v), m).is_some());
    let mut published = 0;
    for k in 0..(mocap::RESYNC_AFTER as i32 + 10) {
        published += usize::from(rx.handle(&frame(k, [0.0; 3], v), m).is_some());
    }
    assert_eq!(rx.stats.resyncs, 1);
    assert_eq!(rx.stats.stale, u64::from(mocap::RESYNC_AFTER) - 1);
    assert_eq!(published, 11);
}

#[test]
fn the_version_and_the_rigid_body_come_from_the_server() {
    let server = from(MOTIVE);
    let mut rx = Receiver::new(MocapOptions {
        natnet_version: None,
        server: Some(server),
        rigid_body: RigidBodySelect::Name("drone".into()),
        sources: vec![],
        ..natnet_opts(None)
    });
    let v = NatNetVersion::V4_2;
    assert_eq!(rx.due_request(0), Some(mocap::Request::Connect));
    assert_eq!(rx.due_request(1), None);
    assert!(rx.handle(&frame(1, [0.0; 3], v), server).is_none());
    assert_eq!(rx.stats.waiting, 1);
    rx.handle(&cmd::encode_server_info("Motive", v, 1511, None), server);
    assert_eq!(rx.stats.natnet_version, Some(v));
    assert_eq!(rx.due_request(2), Some(mocap::Request::ModelDef));
    assert!(rx.handle(&frame(2, [0.0; 3], v), server).is_none());
    assert_eq!(rx.stats.waiting, 2);
    rx.handle(
        &cmd::encode_rigid_body_descriptions(&[(8, "payload"), (3, "drone")], v),
        server,
    );
    assert_eq!(rx.stats.rigid_body_id, Some(3));
    assert!(rx.handle(&frame(3, [0.0; 3], v), server).is_some());
    // Unicast: keep-alives once a second from then on.
    assert_eq!(
        rx.due_request(2_000_000_000),
        Some(mocap::Request::KeepAlive)
    );
    assert_eq!(rx.due_request(2_100_000_000), None);
}

#[test]
fn handling_a_frame_does_not_allocate() {
    let v = NatNetVersion::V4_1;
    let frames: Vec<Vec<u8>> = (1..=1000)
        .map(|k| frame(k, [0.001 * k as f32, 1.0, 0.0], v))
        .collect();
    let mut rx = Receiver::new(natnet_opts(Some(v)));
    let m = from(MOTIVE);
    COUNTING.with(|c| c.set(true));
    let mut published = 0;
    for f in &frames {
        published += usize::from(rx.handle(f, m).is_some());
        let _ = rx.handle(&f[..f.len() - 9], m);
    }
    COUNTING.with(|c| c.set(false));
    assert_eq!(published, 1000);
    assert_eq!(ALLOCATIONS.with(|n| n.get()), 0);
}

#[test]
fn options_are_validated() {
    let mut o = natnet_opts(None);
    assert_eq!(o.validate(), Err(MocapOptionsError::NoVersion));
    o.natnet_version = Some(NatNetVersion::V4_1);
    assert_eq!(o.validate(), Ok(()));
    o.rigid_body = RigidBodySelect::Name("drone".into());
    assert_eq!(o.validate(), Err(MocapOptionsError::NameWithoutServer));
    o.rigid_body = RigidBodySelect::Id(1);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        o.max_jump_m = bad;
        assert!(matches!(o.validate(), Err(MocapOptionsError::BadJump(_))));
    }
    o.max_jump_m = 0.5;
    o.group = Some(Ipv4Addr::new(10, 0, 0, 1));
    assert!(matches!(
        o.validate(),
        Err(MocapOptionsError::NotMulticast(_))
    ));
}

#[test]
fn open_joins_a_multicast_group_on_loopback() {
    let port = std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let opts = MocapOptions {
        port,
        group: Some(cmd::DEFAULT_MULTICAST_GROUP),
        interface: Ipv4Addr::LOCALHOST,
        ..natnet_opts(Some(NatNetVersion::V4_1))
    };
    let rx = mocap::open(&opts).unwrap();
    rx.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    let to = SocketAddr::from((cmd::DEFAULT_MULTICAST_GROUP, port));
    let tx = udp::sender(from("127.0.0.1:0"), to).unwrap();
    tx.send_to(b"hello", to).unwrap();
    let mut buf = [0u8; 16];
    let (n, src) = rx.recv_from(&mut buf).unwrap();
    assert_eq!(&buf[..n], b"hello");
    assert_eq!(src.ip(), Ipv4Addr::LOCALHOST);
    // A second client on the same host shares the port.
    let again = mocap::open(&opts).unwrap();
    drop(again);
}

//! Mocap as real systems send it, end to end: `aerovdc fly` against `aerovdc hil` streaming
//! NatNet 4.x to a multicast group on loopback (the version and the rigid body's id asked of
//! the emulated server, or given), a spoofed sender on another loopback address rejected and
//! counted, and a single-frame pose jump dropped and counted without a fail-safe. The runs are
//! serialised (one real-time pair at a time on a small machine). They test the mocap rules, not
//! the timing (`tests/hil.rs` does): the staleness timeout and the emulated motor cut are 400 ms
//! here, so that a stall of a loaded host (seen: 0.1–0.6 s while other builds ran) does not end
//! a flight; a pose the rules should have dropped still would, through the 0.5 m
//! position-deviation fail-safe.

#[path = "common/hil_proc.rs"]
mod hil_proc;

use aerovdc_flight::link::natnet::{self, NatNetFrame, NatNetVersion, RigidBody};
use hil_proc::{free_udp_port, hil_stats, summary, tmp, word, Proc};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

static SERIAL: Mutex<()> = Mutex::new(());
const GROUP: &str = "239.255.42.99";

/// Starts the emulator streaming to `to` with `extra`; returns it, the ports file and the
/// address its mocap datagrams leave from.
fn start_hil(dir: &Path, to: &str, extra: &[&str]) -> (Proc, PathBuf, String) {
    let ports = dir.join("ports.json");
    let mut args = vec![
        "hil",
        "--robot",
        "thesis_octo_arm3",
        "--ports",
        ports.to_str().unwrap(),
        "--mocap-to",
        to,
        "--mocap-from",
        "127.0.0.1:0",
        "--duration",
        "40",
        "--motor-cut-ms",
        "400",
        "--ground",
    ];
    args.extend_from_slice(extra);
    let mut hil = Proc::spawn(&args);
    let line = hil.wait_for("HIL_PORTS", Duration::from_secs(20));
    let from = word(&line, "mocap_from").to_string();
    (hil, ports, from)
}

/// Flies `--duration` seconds of the PID mission with `extra`; returns the exit code, the
/// lines, the summary and the emulator's counters.
fn fly(
    dir: &Path,
    hil: Proc,
    ports: &Path,
    extra: &[&str],
) -> (Option<i32>, Vec<String>, Value, Value) {
    let out = dir.join("fly");
    let mut args = vec![
        "fly",
        "--robot",
        "thesis_octo_arm3",
        "--ports",
        ports.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--scenario",
        "pid",
        "--mocap",
        "natnet",
        "--timeout-ms",
        "400",
        "--arming",
        "auto",
    ];
    args.extend_from_slice(extra);
    let fly = Proc::spawn(&args);
    // Take-off (5 s), the mission, the landing.
    let (code, lines) = fly.finish(Duration::from_secs(60));
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    let s = summary(dir);
    (code, lines, s, hil_stats(&hl))
}

fn n(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("not a count: {v}"))
}

/// NatNet 4.1 to 239.255.42.99 with the version and the rigid body's id (by its name) asked
/// of the emulated server over the command channel, then NatNet 4.4 with both given: each
/// flight completes on the multicast stream.
#[test]
fn natnet_4x_over_multicast_flies() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for (stream, ask) in [("4.1", true), ("4.4", false)] {
        let dir = tmp(&format!("mcast-{stream}"));
        let port = free_udp_port().to_string();
        let to = format!("{GROUP}:{port}");
        let (hil, ports, from) = start_hil(
            &dir,
            &to,
            &[
                "--natnet-version",
                stream,
                "--rigid-body",
                "7",
                "--rigid-body-name",
                "drone",
            ],
        );
        let mut args = vec![
            "--duration",
            "3",
            "--mocap-group",
            "--mocap-interface",
            "127.0.0.1",
            "--mocap-source",
            "127.0.0.1",
        ];
        if ask {
            args.extend_from_slice(&["--mocap-server", &from, "--rigid-body-name", "drone"]);
        } else {
            args.extend_from_slice(&["--natnet-version", stream, "--rigid-body", "7"]);
        }
        let (code, lines, s, h) = fly(&dir, hil, &ports, &args);
        assert_eq!(code, Some(0), "fly: {lines:?}");
        assert_eq!(s["outcome"], "complete", "{s}");
        let m = &s["mocap"];
        println!(
            "NatNet {stream} multicast (asked: {ask}): {m}; hil {}",
            h["mocap"]
        );
        assert!(n(&m["poses"]) >= 330, "{m}");
        for k in [
            "rejected",
            "invalid",
            "foreign_source",
            "jumps",
            "nonfinite",
            "missing_body",
        ] {
            assert_eq!(n(&m[k]), 0, "{k}: {m}");
        }
        let v: NatNetVersion = stream.parse().unwrap();
        assert_eq!(m["natnet_version"]["major"], v.major, "{m}");
        assert_eq!(m["natnet_version"]["minor"], v.minor, "{m}");
        assert_eq!(m["rigid_body_id"], 7, "{m}");
        if ask {
            assert!(n(&h["mocap"]["commands_answered"]) >= 2, "{h}");
            assert!(
                lines.iter().any(|l| l == "MOCAP rigid_body=drone=7"),
                "{lines:?}"
            );
        }
        assert!(
            s["max_abs_error"]["altitude_m"].as_f64().unwrap() < 0.1,
            "{s}"
        );
    }
}

/// Frames forged from 127.0.0.2 (body 1 five metres off, frame numbers far ahead) while only
/// 127.0.0.1 is allowed: every one is dropped and counted, and the flight does not notice.
#[test]
fn a_spoofed_sender_is_rejected_and_counted() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("spoof");
    let port = free_udp_port();
    let to = format!("127.0.0.1:{port}");
    let (hil, ports, _) = start_hil(&dir, &to, &["--natnet-version", "4.1"]);
    let stop = Arc::new(AtomicBool::new(false));
    let spoofer = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let socket = std::net::UdpSocket::bind("127.0.0.2:0").expect("bind 127.0.0.2");
            let mut sent = 0u64;
            while !stop.load(Ordering::Relaxed) {
                let frame = NatNetFrame {
                    frame_number: 1_000_000 + sent as i32,
                    rigid_bodies: vec![RigidBody {
                        id: 1,
                        position: [5.0, 1.0, 5.0],
                        orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
                        mean_marker_error: 0.0,
                        params: 1,
                    }],
                };
                let bytes = natnet::encode(&frame, sent as f64, NatNetVersion::V4_1).unwrap();
                if socket.send_to(&bytes, ("127.0.0.1", port)).is_ok() {
                    sent += 1;
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            sent
        })
    };
    let (code, lines, s, _) = fly(
        &dir,
        hil,
        &ports,
        &[
            "--duration",
            "3",
            "--natnet-version",
            "4.1",
            "--mocap-source",
            "127.0.0.1",
        ],
    );
    stop.store(true, Ordering::Relaxed);
    let sent = spoofer.join().unwrap();
    assert_eq!(code, Some(0), "fly: {lines:?}");
    assert_eq!(s["outcome"], "complete", "{s}");
    let m = &s["mocap"];
    println!("spoofer sent {sent}; fly: {m}");
    assert!(n(&m["foreign_source"]) >= 300, "{m}");
    assert!(n(&m["foreign_source"]) <= sent, "{m}");
    assert_eq!(n(&m["stale"]), 0, "{m}");
    assert_eq!(n(&m["jumps"]), 0, "{m}");
    assert!(n(&m["poses"]) >= 330, "{m}");
    assert!(s["failsafe"].is_null(), "{s}");
    assert!(
        s["max_abs_error"]["base_xy_drift_m"].as_f64().unwrap() < 0.1,
        "{s}"
    );
}

/// One pose 1 m off in the middle of the flight: dropped and counted, the flight completes
/// with no fail-safe and its errors stay those of a normal flight.
#[test]
fn a_pose_jump_is_rejected_and_counted_without_a_failsafe() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("jump");
    let to = format!("127.0.0.1:{}", free_udp_port());
    let (hil, ports, _) = start_hil(
        &dir,
        &to,
        &[
            "--natnet-version",
            "4.0",
            "--mocap-jump-at",
            "3.0",
            "--mocap-jump-m",
            "1.0",
        ],
    );
    let (code, lines, s, h) = fly(
        &dir,
        hil,
        &ports,
        &["--duration", "4", "--natnet-version", "4.0"],
    );
    assert_eq!(code, Some(0), "fly: {lines:?}");
    assert_eq!(s["outcome"], "complete", "{s}");
    assert!(s["failsafe"].is_null(), "{s}");
    let m = &s["mocap"];
    println!("jump: fly {m}; hil {}", h["mocap"]);
    assert_eq!(n(&h["mocap"]["jumps_injected"]), 1, "{h}");
    assert_eq!(n(&m["jumps"]), 1, "{m}");
    assert_eq!(n(&m["rejected"]), 0, "{m}");
    assert!(
        s["max_abs_error"]["base_xy_drift_m"].as_f64().unwrap() < 0.1,
        "{s}"
    );
}

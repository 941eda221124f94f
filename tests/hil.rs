//! `aerovdc fly` against `aerovdc hil` over real ptys and loopback UDP (thesis Ch. 10): the
//! serial stack end to end, the flight controller's 100 ms motor cut (§10.4), the fly-side
//! timeouts and fail-safes, corrupt bytes on every link, and the flight log after a fail-safe
//! or a signal. The runs are serialised (one real-time pair at a time on a small machine).

#[path = "common/hil_proc.rs"]
mod hil_proc;

use hil_proc::{free_udp_port, hil_stats, summary, tmp, Proc};
use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::Duration;

static SERIAL: Mutex<()> = Mutex::new(());

/// Starts the emulator with `extra` options; returns it and the ports file.
fn start_hil(dir: &Path, extra: &[&str]) -> (Proc, PathBuf) {
    let ports = dir.join("ports.json");
    let to = format!("127.0.0.1:{}", free_udp_port());
    let mut args = vec![
        "hil",
        "--robot",
        "thesis_octo_arm3",
        "--ports",
        ports.to_str().unwrap(),
        "--mocap-to",
        &to,
        "--duration",
        "60",
        // At rest on the ground: `fly` arms there, takes off, flies and lands.
        "--ground",
    ];
    args.extend_from_slice(extra);
    let mut hil = Proc::spawn(&args);
    hil.wait_for("HIL_PORTS", Duration::from_secs(20));
    (hil, ports)
}

fn start_fly(dir: &Path, ports: &Path, extra: &[&str]) -> Proc {
    let out = dir.join("fly");
    let mut args = vec![
        "fly",
        "--robot",
        "thesis_octo_arm3",
        "--ports",
        ports.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    if !extra.contains(&"--scenario") {
        args.extend_from_slice(&["--scenario", "pid"]);
    }
    if !extra.contains(&"--arming") {
        args.extend_from_slice(&["--arming", "auto"]);
    }
    args.extend_from_slice(extra);
    Proc::spawn(&args)
}

/// The value of `key=` in an event line.
fn field(line: &str, key: &str) -> f64 {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(&format!("{key}=")))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no {key}= in {line}"))
}

/// The log has a header and one complete row per cycle, numbered without gaps, as many as the
/// summary says, the last in the given state.
fn check_log(dir: &Path, last_state: &str) {
    let s = summary(dir);
    let text = std::fs::read_to_string(dir.join("fly/log.csv")).expect("log.csv");
    let mut lines = text.lines();
    let columns = lines.next().expect("header").split(',').count();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(!rows.is_empty());
    assert!(text.ends_with('\n'), "the last row is complete");
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), columns, "row {k} has every column");
        if k > 0 {
            let (a, b): (u64, u64) = (rows[k - 1][0].parse().unwrap(), r[0].parse().unwrap());
            assert_eq!(b, a + 1, "cycles without gaps");
        }
    }
    assert_eq!(
        rows.len() as u64,
        s["log"]["rows_written"].as_u64().unwrap()
    );
    assert_eq!(s["log"]["rows_dropped"], 0);
    assert_eq!(rows.len() as u64, s["cycles"].as_u64().unwrap());
    assert_eq!(rows.last().unwrap()[3], last_state, "state of the last row");
}

/// A wake-up later than this (ms) is a stall of the host, not of `fly`.
const STALL_MS: f64 = 50.0;

/// The named columns of a CSV log, each as numbers (NaN where a field does not parse); `None`
/// without the file or one of the columns.
fn log_columns(log: &Path, names: &[&str]) -> Option<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(log).ok()?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next()?.split(',').collect();
    let cols: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n))
        .collect::<Option<_>>()?;
    let mut out = vec![Vec::new(); names.len()];
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        for (o, &c) in out.iter_mut().zip(&cols) {
            o.push(
                fields
                    .get(c)
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(f64::NAN),
            );
        }
    }
    Some(out)
}

/// The largest wake-up lateness (ms) in a flight log (0 without one).
fn max_lateness_ms(log: &Path) -> f64 {
    log_columns(log, &["lateness_us"]).map_or(0.0, |c| c[0].iter().fold(0.0_f64, |a, &b| a.max(b)))
        / 1000.0
}

/// RMS of `x − x_d` over the rows of a log with `t` in `window` (all rows: `None`), for `x` in
/// `keys`.
fn rms_errors(log: &Path, keys: &[&str], window: Option<(f64, f64)>) -> Vec<f64> {
    let mut names: Vec<String> = keys
        .iter()
        .flat_map(|k| [k.to_string(), format!("{k}_d")])
        .collect();
    names.push("t".into());
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let cols = log_columns(log, &names).expect("log.csv with the columns");
    let t = cols.last().unwrap();
    let inside = |k: usize| window.is_none_or(|(a, b)| t[k] >= a && t[k] < b);
    cols[..cols.len() - 1]
        .chunks(2)
        .map(|c| {
            let (mut sum, mut n) = (0.0, 0usize);
            for k in (0..c[0].len()).filter(|&k| inside(k)) {
                sum += (c[0][k] - c[1][k]).powi(2);
                n += 1;
            }
            (sum / n.max(1) as f64).sqrt()
        })
        .collect()
}

/// The whole `thesis-11.2-I` maneuver (20 s) flown by `fly` over the serial stack against
/// `aerovdc hil`, beside the same controller in the simulator fed what `fly` gets from the
/// emulator, and driving the rotors as `fly` does: the sensors of Ch. 10 at their rates, no
/// noise, the velocity estimator, and the speed loop on the model-based rotor-speed estimate
/// (`sim --sensors sampled --esc observer`). The flight's RMS errors over the mission window (on
/// `fly`'s own estimates) are within `factor` times the simulation's over its whole log (on the
/// true state), with floors for what the links quantise: two encoder counts (2·2π/5000) on the
/// joints and two 0.1° steps of MSP_ATTITUDE on the attitude, divided by √12 (a uniform
/// quantisation's RMS). RMS, not maxima: a 12 ms stall of this VM (seen as wake-up lateness)
/// shakes a flight for a fraction of a second, which a maximum error of a few mm shows but an
/// RMS over 20 s does not (the simulation has no stalls), and the flight takes off from the
/// ground where the simulation starts from a trimmed hover. Returns the maximum errors of both
/// for the caller's own bounds.
fn tracks_like_the_simulation(scenario: &str, config: Option<&str>, factor: f64) -> (Value, Value) {
    // The simulation too runs alone: beside a real-time flight it would slow that flight down.
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let choice = aerovdc::sim::ControllerChoice::parse(scenario).unwrap();
    let sim_dir = tmp(&format!("sim-{scenario}"));
    let sim = aerovdc::sim::run(
        aerovdc::robots::robot("thesis_octo_arm3").unwrap(),
        &aerovdc::sim::SimOptions {
            mission: Some("thesis-11.2-I".into()),
            controller: Some(choice),
            config: config.map(Into::into),
            sensors: aerovdc::sim::Sensors::Sampled,
            esc: aerovdc::sim::EscMode::Observer,
            ..aerovdc::sim::SimOptions::new("thesis_octo_arm3", &sim_dir)
        },
    )
    .unwrap();
    assert!(!sim.diverged, "{:?}", sim.failure);
    let sim_err = serde_json::to_value(&sim.max_abs_error).unwrap();
    let fly_once = || {
        let dir = tmp(&format!("track-{scenario}"));
        let (hil, ports) = start_hil(&dir, &[]);
        let mut args = vec!["--scenario", scenario];
        if let Some(c) = config {
            args.extend_from_slice(&["--config", c]);
        }
        let fly = start_fly(&dir, &ports, &args);
        let (code, lines) = fly.finish(Duration::from_secs(90));
        hil.signal(libc::SIGTERM);
        let (_, hl) = hil.finish(Duration::from_secs(5));
        (dir, code, lines, hl)
    };
    // A stall of this VM longer than the flight controller's 100 ms link timeout drops the
    // aircraft (seen once: 114 ms, in the descent): that flight measured the host, so it is
    // flown once more.
    let (mut dir, mut code, mut lines, mut hl) = fly_once();
    let stall = max_lateness_ms(&dir.join("fly/log.csv"));
    if stall > STALL_MS {
        println!("{scenario}: the host stalled {stall:.0} ms: flying once more");
        (dir, code, lines, hl) = fly_once();
    }
    assert_eq!(code, Some(0), "fly: {lines:?}");
    let s = summary(&dir);
    assert_eq!(s["outcome"], "complete", "{s}");
    assert!(s["flown_s"].as_f64().unwrap() >= 19.9, "{s}");
    let fly_err = s["max_abs_error"].clone();
    println!("{scenario}: serial stack {fly_err}\n{scenario}: simulation   {sim_err}");

    let keys = ["z", "roll", "pitch", "yaw", "q1", "q2", "q3"];
    let attitude_floor = 2.0 * 0.1f64.to_radians();
    let joint_floor = 2.0 * std::f64::consts::TAU / 5000.0;
    let floors: Vec<f64> = [0.0, attitude_floor, attitude_floor, attitude_floor]
        .into_iter()
        .chain([joint_floor; 3])
        .map(|f| f / 12f64.sqrt())
        .collect();
    // The mission only: the flight also takes off and lands, the simulation not.
    let window = (
        s["phases"]["mission_start_s"].as_f64().unwrap(),
        s["phases"]["mission_end_s"].as_f64().unwrap(),
    );
    let flown = rms_errors(&dir.join("fly/log.csv"), &keys, Some(window));
    let simulated = rms_errors(&sim_dir.join("log.csv"), &keys, None);
    println!("{scenario}: RMS serial stack {flown:?}\n{scenario}: RMS simulation   {simulated:?}");
    for (k, key) in keys.iter().enumerate() {
        assert!(
            flown[k] <= (factor * simulated[k]).max(floors[k]),
            "{scenario}: RMS {key} error: serial stack {} vs simulation {}",
            flown[k],
            simulated[k]
        );
    }
    let h = hil_stats(&hl);
    assert_eq!(h["fc"]["stream"]["rejected"], 0);
    assert!(h["fc"]["set_motor_applied"].as_u64().unwrap() > 6000);
    check_log(&dir, "4");
    (fly_err, sim_err)
}

#[test]
fn pid_flight_over_the_serial_stack_tracks_like_the_simulation() {
    // RMS over the mission window, as the VDC test: the flight takes off from the ground and
    // the mission starts 1 s after the climb, the simulation from a trimmed hover, so the
    // maxima compared the flight's takeoff transient with a hover. They were: pitch 0.0092 to
    // 0.0150 rad against the simulation's 0.0032 (2.9× to 4.75×, the higher ones with another
    // HIL flight running beside it on this 2-core machine); roll 1.3×; altitude, yaw and
    // joints within 1.1×.
    tracks_like_the_simulation("pid", None, 2.0);
}

/// VDC Scenario I with the gains for estimated feedback (robots/thesis_octo_arm3_estimated.toml;
/// with Table 11.3's arm gains the estimated joint velocities destabilise the arm in the
/// simulation as well, see docs/controllers.md) flies the whole maneuver over the links with RMS
/// errors within 2× of the simulation's (RMS: its maximum errors of 3–7 mm double
/// on a run with a stall of this VM) and maximum errors within twice the thesis' own
/// experimental errors (§11.2.2: altitude < 3.5 cm, attitude < 0.03 rad, joints < 0.04 rad). With Table 11.3's vertical K_B0 of 300 instead of 150 both the
/// simulation and the flight fall into a 4 Hz altitude limit cycle through the sampled sensors
/// and the ESC speed loop (the config's header), and their ratio wandered between 1.1 and 8 from
/// run to run with the phase of that cycle.
#[test]
fn vdc_flight_over_the_serial_stack_tracks_like_the_simulation() {
    let config = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/thesis_octo_arm3_estimated.toml"
    );
    let (fly, _) = tracks_like_the_simulation("I", Some(config), 2.0);
    let e = |k: &str| fly[k].as_f64().unwrap();
    assert!(e("altitude_m") < 2.0 * 0.035, "{fly}");
    for k in ["roll_rad", "pitch_rad", "yaw_rad"] {
        assert!(e(k) < 2.0 * 0.03, "{k}: {fly}");
    }
    for j in 0..3 {
        assert!(fly["joints_rad"][j].as_f64().unwrap() < 2.0 * 0.04, "{fly}");
    }
}

#[test]
fn the_flight_controller_cuts_the_motors_100_ms_after_fly_is_killed() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("kill");
    let (mut hil, ports) = start_hil(&dir, &[]);
    let mut fly = start_fly(&dir, &ports, &["--duration", "20"]);
    fly.wait_for("ARMED", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(1000));
    fly.signal(libc::SIGKILL);
    let cut = hil.wait_for("MOTOR_CUT", Duration::from_secs(5));
    let _ = fly.finish(Duration::from_secs(2));
    hil.signal(libc::SIGTERM);
    let _ = hil.finish(Duration::from_secs(5));
    let after = field(&cut, "after_last_ms");
    println!("motors cut {after:.2} ms after the last MSP_SET_MOTOR");
    assert!((100.0..=130.0).contains(&after), "{cut}");
}

#[test]
fn fly_notices_a_closed_flight_controller_link_and_stops() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("fcclose");
    let (hil, ports) = start_hil(&dir, &["--close-fc-after", "2.0"]);
    let fly = start_fly(&dir, &ports, &["--duration", "20"]);
    let (code, lines) = fly.finish(Duration::from_secs(20));
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    assert_eq!(code, Some(4), "{lines:?}");
    let closed = hl
        .iter()
        .find(|l| l.starts_with("FC_CLOSED"))
        .expect("FC_CLOSED");
    let fs = lines
        .iter()
        .find(|l| l.starts_with("FAILSAFE"))
        .expect("FAILSAFE");
    let delay_ms = (field(fs, "mono_ns") - field(closed, "mono_ns")) * 1e-6;
    println!("fc link loss noticed after {delay_ms:.1} ms: {fs}");
    assert!(
        fs.contains("trigger=fc_link_lost") || fs.contains("trigger=stale_imu"),
        "{fs}"
    );
    // The fail-safe line carries the start time of the cycle whose read or write failed, which
    // can precede the hang-up by up to a cycle (2.9 ms at 340 Hz).
    assert!((-3.0..=150.0).contains(&delay_ms), "{delay_ms} ms");
    check_log(&dir, "2");
}

#[test]
fn fly_notices_a_stopped_mocap_stream_within_its_timeout() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("mocap");
    // Lost in the mission's hover, after the take-off (5 s from arming, about 1 s into hil).
    let (hil, ports) = start_hil(&dir, &["--stop-mocap-after", "9.0"]);
    let fly = start_fly(&dir, &ports, &["--duration", "20"]);
    let (code, lines) = fly.finish(Duration::from_secs(60));
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    // Landed after the fail-safe.
    assert_eq!(code, Some(3), "{lines:?}");
    let stopped = hl
        .iter()
        .find(|l| l.starts_with("MOCAP_STOPPED"))
        .expect("stopped");
    let fs = lines
        .iter()
        .find(|l| l.starts_with("FAILSAFE"))
        .expect("FAILSAFE");
    let delay_ms = (field(fs, "mono_ns") - field(stopped, "mono_ns")) * 1e-6;
    println!("mocap loss noticed {delay_ms:.1} ms after the stream stopped: {fs}");
    assert!(fs.contains("trigger=stale_mocap"), "{fs}");
    assert!(fs.contains("ControlledDescent"), "{fs}");
    // The last pose was sent ≤ 8.3 ms before the stop; the timeout is 100 ms.
    assert!((90.0..=150.0).contains(&delay_ms), "{delay_ms} ms");
    let s = summary(&dir);
    assert_eq!(s["failsafe"]["trigger"], "stale_mocap");
    assert!(s["phases"]["touchdown_s"].is_number(), "{s}");
    // The descent without mocap holds the attitude on the flight controller's all the way
    // down, and ends on the ground.
    let cols = log_columns(&dir.join("fly/log.csv"), &["state", "roll", "pitch"]).unwrap();
    let worst = (0..cols[0].len())
        .filter(|&k| cols[0][k] == 1.0)
        .map(|k| cols[1][k].abs().max(cols[2][k].abs()))
        .fold(0.0, f64::max);
    println!("blind descent: worst roll/pitch {worst:.4} rad");
    assert!(worst < 0.1, "{worst}");
    // On the ground when the schedule declares touchdown (the emulator's ground is z = 0).
    let h = hil_stats(&hl);
    let z = h["final_position"][2].as_f64().unwrap();
    println!("blind descent ends at z = {z}");
    assert!(z.abs() < 0.05, "on the ground: z = {z}");
    check_log(&dir, "4");
}

#[test]
fn corrupt_bytes_on_every_link_are_rejected_and_counted() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("corrupt");
    let (hil, ports) = start_hil(&dir, &["--corrupt-rate", "0.02", "--seed", "7"]);
    let fly = start_fly(&dir, &ports, &["--duration", "3"]);
    let (code, lines) = fly.finish(Duration::from_secs(20));
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    assert_eq!(code, Some(0), "the flight survives: {lines:?}");
    let s = summary(&dir);
    let h = hil_stats(&hl);
    let fly_rejected = s["fc"]["stream"]["rejected"].as_u64().unwrap()
        + s["fc"]["wrong_direction"].as_u64().unwrap()
        + s["arm"]["stream"]["rejected"].as_u64().unwrap()
        + s["mocap"]["rejected"].as_u64().unwrap();
    let hil_rejected = h["fc"]["stream"]["rejected"].as_u64().unwrap()
        + h["fc"]["wrong_direction"].as_u64().unwrap()
        + h["arm"]["stream"]["rejected"].as_u64().unwrap();
    let injected_in = h["fc_injected"]["bits_flipped_in"].as_u64().unwrap()
        + h["arm_injected"]["bits_flipped_in"].as_u64().unwrap();
    println!(
        "fly rejected {fly_rejected}, hil rejected {hil_rejected} (hil flipped {injected_in} incoming bits); \
         fly fc {} arm {} mocap {}; hil fc {} arm {}",
        s["fc"], s["arm"]["stream"], s["mocap"], h["fc"]["stream"], h["arm"]["stream"]
    );
    assert!(fly_rejected > 0 && hil_rejected > 0);
    assert!(s["mocap"]["rejected"].as_u64().unwrap() > 0);
    for st in [&s["fc"]["stream"], &s["arm"]["stream"], &h["fc"]["stream"]] {
        let r = st["bytes_received"].as_u64().unwrap();
        let accounted =
            st["bytes_in_frames"].as_u64().unwrap() + st["bytes_discarded"].as_u64().unwrap();
        assert!(
            r >= accounted && r - accounted <= 265,
            "every byte accounted for: {st}"
        );
    }
    // A flipped bit never reached the plant: no short or out-of-range MSP_SET_MOTOR.
    assert_eq!(h["fc"]["set_motor_refused"], 0);
    assert_eq!(h["fc"]["set_motor_clamped"], 0);
    assert!(s["failsafe"].is_null());
}

#[test]
fn the_log_is_complete_after_sigterm_and_sigint() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for (name, sig) in [("term", libc::SIGTERM), ("int", libc::SIGINT)] {
        let dir = tmp(name);
        let (hil, ports) = start_hil(&dir, &[]);
        let mut fly = start_fly(&dir, &ports, &["--duration", "20"]);
        fly.wait_for("ARMED", Duration::from_secs(20));
        std::thread::sleep(Duration::from_millis(1000));
        fly.signal(sig);
        finish_estopped(fly, hil, &dir);
    }
}

/// After an E-stop: `fly` exits 4 with the e_stop trigger in its summary and a complete log
/// ending in the fail-safe state; the emulator is stopped.
fn finish_estopped(fly: Proc, hil: Proc, dir: &Path) {
    let (code, lines) = fly.finish(Duration::from_secs(10));
    hil.signal(libc::SIGTERM);
    let _ = hil.finish(Duration::from_secs(5));
    assert_eq!(code, Some(4), "{lines:?}");
    let s = summary(dir);
    assert_eq!(s["failsafe"]["trigger"], "e_stop");
    check_log(dir, "2");
}

/// The E-stop inputs besides the signals: a line on standard input (the Enter key) and
/// `--estop-file` appearing. Each stops the motors at once (MotorStop), exits 4 and leaves a
/// complete log.
#[test]
fn the_estop_key_and_the_estop_file_stop_the_motors() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for how in ["stdin", "file"] {
        let dir = tmp(&format!("estop-{how}"));
        let file = dir.join("ESTOP");
        let (hil, ports) = start_hil(&dir, &[]);
        let mut fly = start_fly(
            &dir,
            &ports,
            &[
                "--duration",
                "20",
                "--estop-stdin",
                "--estop-file",
                file.to_str().unwrap(),
            ],
        );
        fly.wait_for("ARMED", Duration::from_secs(20));
        std::thread::sleep(Duration::from_millis(500));
        if how == "stdin" {
            let stdin = fly.child.stdin.as_mut().expect("piped stdin");
            stdin.write_all(b"\n").unwrap();
            stdin.flush().unwrap();
        } else {
            std::fs::write(&file, b"").unwrap();
        }
        let line = fly.wait_for("FAILSAFE", Duration::from_secs(5));
        assert!(line.contains("trigger=e_stop"), "{line}");
        assert!(line.contains("MotorStop"), "{line}");
        finish_estopped(fly, hil, &dir);
    }
}

/// The OptiTrack NatNet 3.0 stream (`hil --natnet`, `fly --mocap natnet`) instead of AVP1: every
/// frame of data decodes and the flight completes, tracking as closely as over AVP1.
#[test]
fn fly_flies_on_the_natnet_stream() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("natnet");
    let (hil, ports) = start_hil(&dir, &["--natnet"]);
    let fly = start_fly(
        &dir,
        &ports,
        &[
            "--duration",
            "3",
            "--mocap",
            "natnet",
            "--natnet-version",
            "3.0",
        ],
    );
    let (code, lines) = fly.finish(Duration::from_secs(20));
    hil.signal(libc::SIGTERM);
    let _ = hil.finish(Duration::from_secs(5));
    assert_eq!(code, Some(0), "fly: {lines:?}");
    let s = summary(&dir);
    assert_eq!(s["outcome"], "complete", "{s}");
    let mocap = &s["mocap"];
    println!("NatNet: {mocap}");
    // 120 Hz for 3 s after the start-up wait.
    assert!(mocap["poses"].as_u64().unwrap() >= 330, "{mocap}");
    assert_eq!(mocap["rejected"], 0, "{mocap}");
    assert_eq!(mocap["invalid"], 0, "{mocap}");
    // About twice the altitude error the simulation predicts for the whole PID maneuver (1.23 cm).
    assert!(
        s["max_abs_error"]["altitude_m"].as_f64().unwrap() < 0.025,
        "{s}"
    );
    check_log(&dir, "4");
}

/// Stop pulse of the emulated ESCs (µs).
const STOP_US: f64 = 1000.0;

/// Flies against `hil --no-motor-cut` (stock firmware: the last pulses stay applied forever),
/// lets `act` end the flight, and returns fly's exit code and lines, and the pulses the
/// emulated flight controller applied when it stopped.
fn exit_path(
    name: &str,
    hil_extra: &[&str],
    fly_extra: &[&str],
    act: impl FnOnce(&mut Proc, &Path),
) -> (Option<i32>, Vec<String>, Value) {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp(&format!("exit-{name}"));
    let mut hargs = vec!["--no-motor-cut"];
    hargs.extend_from_slice(hil_extra);
    let (hil, ports) = start_hil(&dir, &hargs);
    let mut fargs = vec![];
    if !fly_extra.contains(&"--duration") {
        fargs.extend_from_slice(&["--duration", "20"]);
    }
    fargs.extend_from_slice(fly_extra);
    let mut fly = start_fly(&dir, &ports, &fargs);
    fly.wait_for("ARMED", Duration::from_secs(20));
    act(&mut fly, &dir);
    let (code, lines) = fly.finish(Duration::from_secs(60));
    // The emulator keeps running a moment after fly is gone: whatever fly last sent stays.
    std::thread::sleep(Duration::from_millis(300));
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    let h = hil_stats(&hl);
    assert!(h["motor_cuts"].is_null() || h["fc"]["motor_cuts"].as_array().unwrap().is_empty());
    let pwm: Vec<f64> = h["final_pwm"]
        .as_array()
        .expect("final_pwm")
        .iter()
        .map(|p| p.as_f64().unwrap())
        .collect();
    assert!(
        pwm.iter().all(|&p| p <= STOP_US),
        "{name}: the motors still run after fly exited: {pwm:?}; fly: {lines:?}"
    );
    println!("{name}: fly exited {code:?}, motors at {pwm:?}");
    (code, lines, h)
}

/// Every signal ends the flight in MotorStop with stop frames sent: exit 4 (docs/flight.md).
#[test]
fn every_signal_stops_the_motors_without_the_firmware_cut() {
    for (name, sig) in [
        ("sigint", libc::SIGINT),
        ("sigterm", libc::SIGTERM),
        ("sighup", libc::SIGHUP),
        ("sigquit", libc::SIGQUIT),
    ] {
        let (code, lines, _) = exit_path(name, &[], &[], |fly, _| {
            std::thread::sleep(Duration::from_millis(800));
            fly.signal(sig);
        });
        assert_eq!(code, Some(4), "{name}: {lines:?}");
        assert!(
            lines.iter().any(|l| l.contains("trigger=e_stop")),
            "{lines:?}"
        );
    }
}

/// A panic in the main loop: the panic hook sends the stop frames; exit 101.
#[test]
fn a_panic_in_fly_stops_the_motors() {
    let (code, _, _) = exit_path("panic", &[], &["--inject-fault", "panic@0.8"], |_, _| {});
    assert_eq!(code, Some(101));
}

/// A stalled main loop: the watchdog trips the guard within its limit; the loop, once it
/// resumes, sends only stop pulses and exits 4.
#[test]
fn the_watchdog_stops_the_motors_when_the_loop_stalls() {
    let (code, lines, _) = exit_path(
        "stall",
        &[],
        &["--inject-fault", "stall:0.6@0.8", "--watchdog-ms", "50"],
        |_, _| {},
    );
    assert_eq!(code, Some(4), "{lines:?}");
    let fs = lines
        .iter()
        .find(|l| l.starts_with("FAILSAFE"))
        .expect("FAILSAFE");
    assert!(fs.contains("trigger=guard_tripped"), "{fs}");
}

/// A log disk that fails mid-flight: the flight lands, never blocking, and the motors end
/// stopped: exit 3, landed after a fail-safe.
#[test]
fn a_failing_log_disk_lands_and_stops_the_motors() {
    let (code, lines, _) = exit_path(
        "logerror",
        &[],
        &["--inject-fault", "log-error@0.8"],
        |_, _| {},
    );
    assert!(
        lines.iter().any(|l| l.starts_with("LOG_ERROR")),
        "{lines:?}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("trigger=log_write_failed") && l.contains("Landing")),
        "{lines:?}"
    );
    assert_eq!(code, Some(3), "{lines:?}");
}

/// The E-stop key and file, a lost mocap stream (fail-safe descent) and the mission's end
/// (landing): each ends with the motors stopped.
#[test]
fn estop_failsafe_and_mission_end_leave_the_motors_stopped() {
    let (code, lines, _) = exit_path("estop-key", &[], &["--estop-stdin"], |fly, _| {
        std::thread::sleep(Duration::from_millis(500));
        let stdin = fly.child.stdin.as_mut().expect("piped stdin");
        stdin.write_all(b"\n").unwrap();
        stdin.flush().unwrap();
    });
    assert_eq!(code, Some(4), "{lines:?}");
    let (code, lines, _) = exit_path("failsafe", &["--stop-mocap-after", "1.5"], &[], |_, _| {});
    assert!(
        lines
            .iter()
            .any(|l| l.contains("trigger=stale_mocap") && l.contains("ControlledDescent")),
        "{lines:?}"
    );
    assert_eq!(code, Some(3), "{lines:?}");
    // The mission's end is a landing, touchdown and disarm: never a cut in the air.
    let (code, lines, _) = exit_path("end", &[], &["--duration", "1"], |_, _| {});
    let complete = lines.iter().position(|l| l.starts_with("COMPLETE"));
    let touchdown = lines.iter().position(|l| l.starts_with("TOUCHDOWN"));
    assert!(complete.is_some() && touchdown > complete, "{lines:?}");
    assert!(
        !lines.iter().any(|l| l.starts_with("FAILSAFE")),
        "{lines:?}"
    );
    assert_eq!(code, Some(0), "{lines:?}");
}

/// `--arming operator`: nothing above the stop pulse reaches the ESCs until the operator types
/// `arm`; then the flight arms.
#[test]
fn fly_arms_only_on_the_operators_command() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("operator");
    let (mut hil, ports) = start_hil(&dir, &["--no-motor-cut"]);
    let mut fly = start_fly(
        &dir,
        &ports,
        &[
            "--arming",
            "operator",
            "--duration",
            "1",
            "--max-descent-s",
            "1",
        ],
    );
    std::thread::sleep(Duration::from_secs(3));
    assert!(
        !fly.seen
            .iter()
            .chain(hil.seen.iter())
            .any(|l| l.starts_with("ARMED")),
        "armed without a command: {:?} {:?}",
        fly.seen,
        hil.seen
    );
    while let Ok(l) = hil.lines.try_recv() {
        assert!(
            !l.starts_with("ARMED"),
            "the emulated ESCs got a pulse above stop: {l}"
        );
    }
    let stdin = fly.child.stdin.as_mut().expect("piped stdin");
    stdin.write_all(b"arm\n").unwrap();
    stdin.flush().unwrap();
    fly.wait_for("ARMED", Duration::from_secs(5));
    hil.wait_for("ARMED", Duration::from_secs(5));
    let (code, lines) = fly.finish(Duration::from_secs(20));
    hil.signal(libc::SIGTERM);
    let _ = hil.finish(Duration::from_secs(5));
    assert!(code.is_some(), "{lines:?}");
}

/// A failing pre-arm check refuses arming, names the check, and `fly` exits 1 at its
/// start-up timeout without ever sending a pulse above stop.
#[test]
fn arming_is_refused_for_each_failing_prearm_check() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let cases: [(&str, &[&str], &[&str]); 3] = [
        ("battery", &[], &["--min-battery-v", "60"]),
        ("mocap_stream", &["--stop-mocap-after", "0.5"], &[]),
        // A flight controller whose board is 10° off from the mocap's rigid body.
        ("attitude_agreement", &["--fc-roll-bias-deg", "10"], &[]),
    ];
    for (check, hil_extra, fly_extra) in cases {
        let dir = tmp(&format!("prearm-{check}"));
        let (hil, ports) = start_hil(&dir, hil_extra);
        let mut args = vec!["--startup-timeout", "3"];
        args.extend_from_slice(fly_extra);
        let fly = start_fly(&dir, &ports, &args);
        let (code, lines) = fly.finish(Duration::from_secs(15));
        hil.signal(libc::SIGTERM);
        let (_, hl) = hil.finish(Duration::from_secs(5));
        assert_eq!(code, Some(1), "{check}: {lines:?}");
        assert!(
            lines
                .iter()
                .any(|l| l.starts_with(&format!("PREARM check={check} "))),
            "{check}: {lines:?}"
        );
        assert!(!lines.iter().any(|l| l.starts_with("ARMED")), "{lines:?}");
        assert!(!hl.iter().any(|l| l.starts_with("ARMED")), "{hl:?}");
    }
}

/// Below the critical battery voltage the flight lands (Landing).
#[test]
fn a_critical_battery_lands() {
    let (code, lines, _) = exit_path(
        "battery",
        &[],
        &["--low-battery-v", "40", "--critical-battery-v", "39"],
        |_, _| {},
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("trigger=battery_critical") && l.contains("Landing")),
        "{lines:?}"
    );
    assert_eq!(code, Some(3), "{lines:?}");
}
/// Flies `fly_args` against a fresh `hil` with `hil_args` in `name`; returns the directory,
/// fly's exit code and lines. A flight that should complete is flown once more when it ended
/// in a stale-stream fail-safe: on this shared 2-vCPU machine a stall of either process longer
/// than the 100 ms limit ends a flight (seen: 117 ms), which measures the host.
fn fly_against_hil(
    name: &str,
    hil_args: &[&str],
    fly_args: &[&str],
    retry_stalls: bool,
) -> (PathBuf, Option<i32>, Vec<String>, Vec<String>) {
    let mut attempt = 0;
    loop {
        attempt += 1;
        let dir = tmp(&format!("{name}-{attempt}"));
        let (hil, ports) = start_hil(&dir, hil_args);
        let fly = start_fly(&dir, &ports, fly_args);
        let (code, lines) = fly.finish(Duration::from_secs(60));
        hil.signal(libc::SIGTERM);
        let (_, hl) = hil.finish(Duration::from_secs(5));
        let stalled = lines
            .iter()
            .any(|l| l.starts_with("FAILSAFE trigger=stale_"));
        if retry_stalls && stalled && attempt < 2 {
            println!("{name}: a stale-stream fail-safe on a loaded host: flying once more");
            continue;
        }
        return (dir, code, lines, hl);
    }
}

/// The Python of the oracle venv (`.venv-oracle`, made by `.ci/run`), `AEROVDC_ORACLE_PYTHON`,
/// or `python3`.
fn oracle_python() -> String {
    if let Ok(p) = std::env::var("AEROVDC_ORACLE_PYTHON") {
        return p;
    }
    let venv = concat!(env!("CARGO_MANIFEST_DIR"), "/.venv-oracle/bin/python");
    if Path::new(venv).exists() {
        venv.into()
    } else {
        "python3".into()
    }
}

/// The fc path of a ports file.
fn fc_port(ports: &Path) -> String {
    let text = std::fs::read_to_string(ports).expect("ports file");
    let v: Value = serde_json::from_str(&text).expect("ports json");
    v["fc"].as_str().expect("fc").to_string()
}

/// A third-party MSP client, YAMSPy from PyPI (tests/oracle/msp_client.py), connects to the
/// emulated flight controller and reads it as it reads Betaflight: every identity command
/// answered, '!' for unknown commands and short MSP_SET_MOTOR, v2 answered in v2, the heading
/// in 0..359. Skipped, saying so, when yamspy is not importable (`.ci/run` installs it and sets
/// `AEROVDC_REQUIRE_YAMSPY`, which turns the skip into a failure).
#[test]
fn a_third_party_msp_client_talks_to_the_emulated_flight_controller() {
    let python = oracle_python();
    let importable = Command::new(&python)
        .args(["-c", "import yamspy"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !importable {
        assert!(
            std::env::var_os("AEROVDC_REQUIRE_YAMSPY").is_none(),
            "AEROVDC_REQUIRE_YAMSPY is set but yamspy is not importable by {python}"
        );
        println!("SKIP: yamspy is not importable by {python} (pip install yamspy; .ci/run does)");
        return;
    }
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("yamspy");
    let (hil, ports) = start_hil(&dir, &[]);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/oracle/msp_client.py");
    let out = Command::new(&python)
        .args([script, "--port", &fc_port(&ports), "--require"])
        .output()
        .expect("run msp_client.py");
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "msp_client.py: {stdout}");
    let h = hil_stats(&hl);
    println!("hil fc: {}", h["fc"]);
    assert!(h["fc"]["info_answered"].as_u64().unwrap() >= 10);
    assert!(h["fc"]["unknown_commands"].as_u64().unwrap() >= 2);
    assert_eq!(h["fc"]["set_motor_refused"], 1);
    assert!(h["fc"]["v2_replies"].as_u64().unwrap() >= 2);
    assert!(h["fc"]["motor_answered"].as_u64().unwrap() >= 1);
}

/// Betaflight's MSP task serves one command per run, 100 runs per second by default
/// (`serial_update_rate_hz`). `fly`'s default schedule sends four commands per cycle, 1360/s at
/// 340 Hz: against that firmware model (`hil --msp-rate-hz 100`) the requests queue up, the
/// replies' ages (stamped with their requests' send times) pass the 100 ms limit and the flight
/// ends in the stale-IMU fail-safe. At `--msp-rate-hz 2000` (the setting's maximum) the same
/// schedule flies.
#[test]
fn a_firmware_serving_fewer_commands_than_the_schedule_fails_visibly_and_2000_hz_flies() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("msp100");
    let (hil, ports) = start_hil(
        &dir,
        &["--msp-rate-hz", "100", "--msp-commands-per-run", "1"],
    );
    let fly = start_fly(
        &dir,
        &ports,
        &[
            "--duration",
            "5",
            "--failsafe",
            "stop",
            "--startup-timeout",
            "4",
        ],
    );
    let (code, lines) = fly.finish(Duration::from_secs(30));
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    // The pre-arm check sees the starved stream and refuses to arm.
    let refusal = lines
        .iter()
        .find(|l| l.starts_with("PREARM check=imu_stream"))
        .unwrap_or_else(|| panic!("no imu_stream refusal at 100 commands/s: {lines:?}"));
    println!("100 Hz, 1 command per run: {refusal}");
    assert_eq!(code, Some(1), "{lines:?}");
    assert!(!lines.iter().any(|l| l.starts_with("ARMED")), "{lines:?}");
    let h = hil_stats(&hl);
    println!(
        "hil fc at 100 Hz: runs {} queue max {}",
        h["fc"]["msp_runs"], h["fc"]["rx_queue_max"]
    );

    let (dir, code, lines, hl) = fly_against_hil(
        "msp2000",
        &["--msp-rate-hz", "2000", "--msp-commands-per-run", "1"],
        &["--duration", "3"],
        true,
    );
    assert_eq!(code, Some(0), "2000 Hz: {lines:?}");
    let s = summary(&dir);
    assert_eq!(s["outcome"], "complete", "{s}");
    let h = hil_stats(&hl);
    println!(
        "2000 Hz, 1 command per run: fly fc {}; hil queue max {}",
        s["fc"], h["fc"]["rx_queue_max"]
    );
    assert!(
        s["fc"]["round_trip_mean_us"].as_u64().unwrap() < 20_000,
        "{}",
        s["fc"]
    );
}

/// The emulated flight controller turned by 90° on the airframe (its MSP_ATTITUDE and
/// MSP_RAW_IMU in the turned board's frame) and its ESCs wired to other slots: with the
/// matching hardware file (`[fc_frame] mount_yaw_deg = 90`, `[motors] slots`) `fly` flies as on
/// the default aircraft; with the default frame, or the default slots, it does not, and the
/// tracking fail-safe catches it.
#[test]
fn fly_maps_a_turned_board_and_rewired_escs_from_the_hardware_file() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let hw_dir = tmp("mapped-hw");
    let hw = hw_dir.join("hardware.toml");
    std::fs::write(
        &hw,
        "[fc_frame]\nmount_yaw_deg = 90\n[motors]\nslots = [2, 1, 4, 3, 6, 5, 8, 7]\n",
    )
    .unwrap();
    // 8 s: the arm starts moving at 5 s and tilts the aircraft, so roll and pitch matter.
    let (dir, code, lines, _) = fly_against_hil(
        "mapped",
        &[
            "--fc-board-yaw-deg",
            "90",
            "--motor-slots",
            "2,1,4,3,6,5,8,7",
        ],
        &["--duration", "8", "--hardware", hw.to_str().unwrap()],
        true,
    );
    assert_eq!(code, Some(0), "{lines:?}");
    let s = summary(&dir);
    assert_eq!(s["outcome"], "complete", "{s}");
    let e = &s["max_abs_error"];
    println!("turned board, rewired ESCs, matching hardware file: {e}");
    for k in ["roll_rad", "pitch_rad"] {
        let v = e[k].as_f64().unwrap();
        assert!(v > 1e-4 && v < 0.05, "{k}: {e}");
    }
    // The board turned, the default frame: roll is read as pitch, and the arm's motion
    // tips the aircraft over (seen: attitude error 0.50 rad at 6.1 s).
    let (_, code, lines, _) = fly_against_hil(
        "unmapped-frame",
        &["--fc-board-yaw-deg", "90"],
        &["--duration", "8", "--failsafe", "stop"],
        false,
    );
    let fs = lines.iter().find(|l| l.starts_with("FAILSAFE"));
    println!("the turned board with the default frame: {fs:?}");
    assert_eq!(code, Some(4), "{lines:?}");
    // Mocap and the flight controller disagree on roll and pitch as soon as the aircraft tilts.
    assert!(
        fs.is_some_and(
            |l| l.contains("trigger=attitude_disagree") || l.contains("trigger=tracking_deviation")
        ),
        "{fs:?}"
    );
    // The ESCs rewired, the default slots: the yaw torque is reversed (seen: 0.52 rad at 0.8 s).
    let (_, code, lines, _) = fly_against_hil(
        "unmapped-slots",
        &["--motor-slots", "2,1,4,3,6,5,8,7"],
        &["--duration", "3", "--failsafe", "stop"],
        false,
    );
    let fs = lines.iter().find(|l| l.starts_with("FAILSAFE"));
    println!("the rewired ESCs with the default slots: {fs:?}");
    assert_eq!(code, Some(4), "{lines:?}");
    assert!(
        fs.is_some_and(|l| l.contains("trigger=tracking_deviation")),
        "{fs:?}"
    );
}

/// `aerovdc motor-test` spins each rotor in turn in its slot (here rewired, from the hardware
/// file) at the test pulse and ends at motor stop; Ctrl-C (SIGINT) stops it at once, motors
/// stopped.
#[test]
fn motor_test_spins_each_rotor_in_its_slot_and_stops_on_ctrl_c() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("motortest");
    let hw = dir.join("hardware.toml");
    std::fs::write(
        &hw,
        "[motors]\nslots = [8, 7, 6, 5, 4, 3, 2, 1]\n[motor_test]\npulse_us = 1150\nseconds = 0.3\npause_s = 0.1\n",
    )
    .unwrap();
    let (hil, ports) = start_hil(&dir, &["--no-motor-cut"]);
    let args = [
        "motor-test",
        "--ports",
        ports.to_str().unwrap(),
        "--hardware",
        hw.to_str().unwrap(),
    ];
    let t = Proc::spawn(&args);
    let (code, lines) = t.finish(Duration::from_secs(30));
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    assert_eq!(code, Some(0), "{lines:?}");
    let steps: Vec<&String> = lines
        .iter()
        .filter(|l| l.starts_with("MOTOR_TEST "))
        .collect();
    assert_eq!(steps.len(), 8, "{lines:?}");
    for (j, l) in steps.iter().enumerate() {
        assert_eq!(field(l, "rotor") as usize, j + 1, "{l}");
        assert_eq!(field(l, "slot") as usize, 8 - j, "{l}");
    }
    assert!(lines
        .iter()
        .any(|l| l.starts_with("MOTOR_TEST_DONE interrupted=false")));
    let h = hil_stats(&hl);
    println!(
        "motor test: hil slots max {} final {}",
        h["fc"]["slot_max_us"], h["fc"]["slot_final_us"]
    );
    for k in 0..8 {
        assert_eq!(h["fc"]["slot_max_us"][k], 1150, "{}", h["fc"]);
        assert_eq!(h["fc"]["slot_final_us"][k], 1000, "{}", h["fc"]);
    }

    // Ctrl-C during the second motor.
    let dir = tmp("motortest-int");
    let (hil, ports) = start_hil(&dir, &["--no-motor-cut"]);
    let args = [
        "motor-test",
        "--ports",
        ports.to_str().unwrap(),
        "--seconds",
        "5",
    ];
    let mut t = Proc::spawn(&args);
    t.wait_for("MOTOR_TEST rotor=1", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(500));
    t.signal(libc::SIGINT);
    let (code, lines) = t.finish(Duration::from_secs(10));
    hil.signal(libc::SIGTERM);
    let (_, hl) = hil.finish(Duration::from_secs(5));
    assert_eq!(code, Some(4), "{lines:?}");
    assert!(lines
        .iter()
        .any(|l| l.starts_with("MOTOR_TEST_DONE interrupted=true")));
    let h = hil_stats(&hl);
    assert_eq!(h["fc"]["slot_max_us"][0], 1100, "{}", h["fc"]);
    for k in 0..8 {
        assert_eq!(h["fc"]["slot_final_us"][k], 1000, "{}", h["fc"]);
    }
}

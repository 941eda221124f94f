//! The logs of `docs/logs.md`: every MCAP channel read back with the `mcap` crate's reader and
//! checked against the CSV of the same run (counts, times, values, bit for bit), for `sim` and
//! for `fly`'s log-writer thread; the same seed gives the same files, byte for byte.

use aerovdc_log::schema::{columns, Layout, Row, Topic};
use aerovdc_log::SCHEMA_VERSION;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_aerovdc");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aerovdc-logs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 1.5 s mission for the default robot: climb 0.2 m while the arm moves.
fn short_mission(dir: &Path) -> PathBuf {
    let p = dir.join("short.toml");
    std::fs::write(
        &p,
        r#"name = "short"
description = "a short climb with an arm motion (tests/logs.rs)"
duration = 1.5
arm_joints = 2

[base]
z = [[0.0, 0.0], [1.5, 0.2]]
yaw = [[0.0, 0.0], [1.5, 0.3]]

[arm]
joints = [[0.0, [0.2, -0.4]], [1.5, [0.5, -0.6]]]
"#,
    )
    .unwrap();
    p
}

/// `aerovdc sim` on the short mission, with extra arguments.
fn sim(out: &Path, mission: &Path, extra: &[&str]) {
    let st = Command::new(BIN)
        .args(["sim", "--log", "both"])
        .args(extra)
        .arg("--mission")
        .arg(mission)
        .arg("--out")
        .arg(out)
        .status()
        .unwrap();
    assert!(st.success());
}

/// The CSV: header and rows of cells.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// A flat JSON object of numbers and nulls, numbers parsed by Rust (exact, unlike a
/// best-effort JSON float parser): name → value, null as NaN.
fn flat_json(body: &str) -> Vec<(String, f64)> {
    let inner = body
        .strip_prefix('{')
        .and_then(|b| b.strip_suffix('}'))
        .expect("an object");
    inner
        .split(',')
        .map(|kv| {
            let (k, v) = kv.split_once(':').expect("key:value");
            let k = k.trim_matches('"').to_string();
            let v = if v == "null" {
                f64::NAN
            } else {
                v.parse::<f64>().expect("a number")
            };
            (k, v)
        })
        .collect()
}

/// A CSV cell as a number (NaN and inf as Rust prints them).
fn cell(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("cell {s}"))
}

/// The same bits, or both not finite (JSON's null).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (!a.is_finite() && !b.is_finite())
}

/// What the MCAP file holds, by topic: (sequence, log time, body).
type Messages = BTreeMap<String, Vec<(u32, u64, String)>>;

fn read_mcap(path: &Path) -> (Messages, BTreeMap<String, String>) {
    let bytes = std::fs::read(path).unwrap();
    let mut by_topic = Messages::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, "json");
        assert_eq!(m.log_time, m.publish_time);
        by_topic.entry(m.channel.topic.clone()).or_default().push((
            m.sequence,
            m.log_time,
            String::from_utf8(m.data.to_vec()).unwrap(),
        ));
    }
    let summary = mcap::read::Summary::read(&bytes)
        .unwrap()
        .expect("a summary");
    let mut about = BTreeMap::new();
    for idx in &summary.metadata_indexes {
        let md = mcap::read::metadata(&bytes, idx).unwrap();
        if md.name == "aerovdc" {
            about = md.metadata;
        }
    }
    (by_topic, about)
}

/// Every channel of `mcap` against the CSV `csv`; returns the message count.
fn check_against_csv(mcap: &Path, csv: &Path, links: usize) -> usize {
    let (header, rows) = read_csv(csv);
    let (by_topic, about) = read_mcap(mcap);
    assert_eq!(about["schema_version"], SCHEMA_VERSION.to_string());
    let mut topics: Vec<&str> = Topic::ALL.iter().map(|t| t.name()).collect();
    topics.push("/tf");
    topics.sort();
    assert_eq!(
        by_topic.keys().map(String::as_str).collect::<Vec<_>>(),
        topics
    );
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (t_col, cycle_col) = (col("t"), col("cycle"));
    let mut seen = vec![0usize; header.len()];
    let mut total = 0;
    for (topic, msgs) in &by_topic {
        assert_eq!(msgs.len(), rows.len(), "{topic}: one message per CSV row");
        total += msgs.len();
        for (k, (seq, time, body)) in msgs.iter().enumerate() {
            let row = &rows[k];
            assert_eq!(
                u64::from(*seq),
                cell(&row[cycle_col]) as u64,
                "{topic} sequence"
            );
            let t = cell(&row[t_col]);
            assert_eq!(*time, (t * 1e9).round() as u64, "{topic} log time, row {k}");
            if topic == "/tf" {
                let v: serde_json::Value = serde_json::from_str(body).unwrap();
                let tf = v["transforms"].as_array().unwrap();
                assert_eq!(tf.len(), links, "every link's frame");
                assert_eq!(tf[0]["parent_frame_id"], "world");
                for (axis, name) in ["x", "y", "z"].iter().zip(["x", "y", "z"]) {
                    let a = tf[0]["translation"][axis].as_f64().unwrap();
                    let b = cell(&row[col(name)]);
                    assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "world→B0 {axis}");
                }
                let q = &tf[0]["rotation"];
                let norm: f64 = ["x", "y", "z", "w"]
                    .iter()
                    .map(|c| q[c].as_f64().unwrap().powi(2))
                    .sum();
                assert!((norm - 1.0).abs() < 1e-12);
                assert_eq!(
                    tf[0]["timestamp"]["nsec"].as_u64().unwrap(),
                    time % 1_000_000_000
                );
                continue;
            }
            for (name, v) in flat_json(body) {
                let c = col(&name);
                seen[c] += 1;
                assert!(
                    same(v, cell(&row[c])),
                    "{topic} {name} row {k}: mcap {v} csv {}",
                    row[c]
                );
            }
        }
    }
    for (c, n) in seen.iter().enumerate() {
        assert_eq!(*n, rows.len(), "column {} in exactly one topic", header[c]);
    }
    total
}

/// The links of the default robot's URDF: one frame transform each (world → base included).
fn urdf_links() -> usize {
    let info = aerovdc::robots::robot("thesis_sim_octo_arm2").unwrap();
    info.urdf.matches("<link ").count()
}

#[test]
fn sim_mcap_channels_match_the_csv_and_the_seed_reproduces_the_logs() {
    let dir = tmp("sim");
    let mission = short_mission(&dir);
    let (a, b, c, d) = (dir.join("a"), dir.join("b"), dir.join("c"), dir.join("d"));
    // VDC on the true state (its internals logged); the PID on noisy sensors, whose noise the
    // seed decides (VDC on noisy sensors diverges in 0.15 s, on main too).
    sim(&a, &mission, &["--seed", "7"]);
    let noisy = |seed: &'static str| ["--scenario", "pid", "--sensors", "noisy", "--seed", seed];
    sim(&b, &mission, &noisy("7"));
    sim(&c, &mission, &noisy("7"));
    sim(&d, &mission, &noisy("8"));

    // The schema's columns, for the default robot (n = 2, m = 8).
    let (header, rows) = read_csv(&a.join("log.csv"));
    let names: Vec<String> = columns(&Layout::new(2, 8))
        .into_iter()
        .map(|c| c.name)
        .collect();
    assert_eq!(header, names);
    assert_eq!(rows.len(), 1500, "1.5 s at 1 kHz");
    let messages = check_against_csv(&a.join("log.mcap"), &a.join("log.csv"), urdf_links());
    assert_eq!(messages, 9 * 1500);
    check_against_csv(&b.join("log.mcap"), &b.join("log.csv"), urdf_links());
    let bytes = std::fs::metadata(a.join("log.mcap")).unwrap().len();
    eprintln!(
        "log.mcap: {messages} messages on 9 channels, {:.2} MB per simulated second; log.csv {:.2} MB/s",
        bytes as f64 / 1.5e6,
        std::fs::metadata(a.join("log.csv")).unwrap().len() as f64 / 1.5e6
    );

    // Same seed, same bytes; another seed, another log.
    for f in ["log.csv", "log.mcap", "summary.json"] {
        let (x, y) = (
            std::fs::read(b.join(f)).unwrap(),
            std::fs::read(c.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs between two runs with seed 7");
    }
    for f in ["log.csv", "log.mcap"] {
        assert_ne!(
            std::fs::read(b.join(f)).unwrap(),
            std::fs::read(d.join(f)).unwrap(),
            "seeds 7 and 8 gave the same {f}"
        );
    }

    // summary.json records what ran.
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["schema_version"], SCHEMA_VERSION);
    assert_eq!(s["seed"], 7);
    assert_eq!(s["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(s["log"], "both");
    assert!(s["run"]["mission_file"]
        .as_str()
        .unwrap()
        .contains("tests/logs.rs"));
    assert!(s["run"]["config_toml"].as_str().unwrap().contains("[gains"));
    assert!(s["run"]["robot_urdf"].as_str().unwrap().ends_with(".urdf"));
    // The controller's internals are logged: V of (9.7) ≥ 0, θ̂ of the base near its mass.
    let lyap = header.iter().position(|h| h == "lyapunov").unwrap();
    assert!(rows.iter().all(|r| cell(&r[lyap]) >= 0.0));
    let m0 = header.iter().position(|h| h == "theta_B0_m").unwrap();
    assert!(cell(&rows[0][m0]) > 0.1);
    let age = header.iter().position(|h| h == "mocap_age_ms").unwrap();
    assert!(rows[100..].iter().all(|r| cell(&r[age]) < 20.0));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn fly_log_writer_thread_writes_the_same_rows_to_csv_and_mcap() {
    use aerovdc_flight::log::{spawn_outputs, Header, Outputs};
    let info = aerovdc::robots::robot("thesis_sim_octo_arm2").unwrap();
    let model = info.model().unwrap();
    let kernels = aerovdc::controllers::generated_kernels(info).unwrap();
    let kin = aerovdc_log::Kinematics::new(
        &model,
        Box::new(kernels) as Box<dyn aerovdc_core::vdc::VdcKernels + Send>,
        aerovdc_core::control::Actuation::RotorTorques,
    )
    .unwrap();
    let dir = tmp("fly");
    let outputs = Outputs {
        csv: Some(Box::new(
            std::fs::File::create(dir.join("log.csv")).unwrap(),
        )),
        mcap: Some((
            std::fs::File::create(dir.join("log.mcap")).unwrap(),
            BTreeMap::from([("schema_version".into(), SCHEMA_VERSION.to_string())]),
        )),
        kinematics: Some(kin),
    };
    let header = Header {
        robot: "r".into(),
        mission: "m".into(),
        controller: "c".into(),
        rate_hz: 340.0,
    };
    let (mut tx, h) = spawn_outputs(outputs, Layout::new(2, 8), header).unwrap();
    let n = 340;
    for c in 0..n {
        let t = c as f64 / 340.0;
        let mut row = Row {
            cycle: c,
            t,
            mono_ns: 1_000_000_000 + (t * 1e9) as u64,
            base: [0.1 * t, 0.0, 1.0 + t, 0.01, -0.02, t],
            ..Row::default()
        };
        row.joints[..2].copy_from_slice(&[0.2 + t, -0.4]);
        row.rotor_speeds_r[..8].fill(600.0 + t);
        tx.row(row);
    }
    let stats = tx.finish(h);
    assert_eq!(stats.rows_written, n);
    assert_eq!(stats.mcap_messages, 9 * n);
    let messages = check_against_csv(&dir.join("log.mcap"), &dir.join("log.csv"), urdf_links());
    assert_eq!(messages as u64, 9 * n);
    std::fs::remove_dir_all(dir).ok();
}

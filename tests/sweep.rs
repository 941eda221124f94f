//! `aerovdc sweep` (docs/campaigns.md), through the binary, on a short mission (3 s, a grasp at
//! 1 s) so that the whole file flies a few dozen seconds of simulation: the shards' merged
//! table is the unsharded one byte for byte, a failed run is a row, a bad spec is an error with
//! its line, and the Slurm job array runs for real where a Slurm cluster answers (else SKIP).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn aerovdc(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerovdc"))
        .args(args)
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .expect("run aerovdc")
}

fn ok(o: &Output) -> String {
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "failed:\n{out}\n{err}");
    out.into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aerovdc-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 3 s hover of the thesis robot that grasps the payload at 1 s.
const MISSION: &str = r#"name = "short-grasp"
duration = 3.0
arm_joints = 2
[base]
z = [[0.0, 0.0], [3.0, 0.3]]
[arm]
joints = [[0.0, [0.2, -0.4]], [3.0, [0.2, -0.4]]]
[grasp]
time = 1.0
mass = 0.5
"#;

/// 2 draws of the model error for: 2 controllers × 2 payloads, one configuration that is
/// refused (k.base < 0), the PID on noisy sensors with 2 seeds: 14 runs.
const SPEC: &str = r#"name = "short"
[defaults]
robot = "thesis_sim_octo_arm2"
mission = "mission.toml"
[[grid]]
controller = ["I", "pid"]
payload_kg = [0.0, 0.8]
[[grid]]
controller = ["I"]
"k.base" = [-1.0]
[[grid]]
controller = ["pid"]
sensors = ["noisy"]
seed = [1, 2]
[random]
draws = 2
seed = 3
[random.params]
mass_scale = { uniform = [0.9, 1.1] }
k_thrust_scale = { normal = [1.0, 0.02] }
"#;

fn campaign(name: &str) -> PathBuf {
    let d = tmp(name);
    std::fs::write(d.join("mission.toml"), MISSION).unwrap();
    std::fs::write(d.join("spec.toml"), SPEC).unwrap();
    d
}

#[test]
fn merged_shards_are_the_unsharded_table_and_failures_are_rows() {
    let d = campaign("shards");
    let whole = ok(&aerovdc(
        &["sweep", "spec.toml", "--out", "whole", "--jobs", "2"],
        &d,
    ));
    assert!(whole.contains("sims/s per core"), "{whole}");
    for i in 0..3 {
        let shard = format!("{i}/3");
        ok(&aerovdc(
            &["sweep", "spec.toml", "--out", "parts", "--shard", &shard],
            &d,
        ));
    }
    let parts: Vec<String> = (0..3)
        .map(|i| format!("parts/results-shard-{i}-of-3.csv"))
        .collect();
    let mut merge = vec!["sweep", "merge", "spec.toml", "--out", "merged"];
    merge.extend(parts.iter().map(String::as_str));
    ok(&aerovdc(&merge, &d));
    let a = std::fs::read_to_string(d.join("whole/results.csv")).unwrap();
    let b = std::fs::read_to_string(d.join("merged/results.csv")).unwrap();
    assert_eq!(a, b, "merged shards differ from the unsharded run");

    let table = aerovdc::sweep::table::parse_csv(&a).unwrap();
    assert_eq!(table.len(), 1 + 14, "{a}");
    let col = |name: &str| table[0].iter().position(|h| h == name).unwrap();
    let (div, fail, pay, ctl, kb) = (
        col("diverged"),
        col("failure"),
        col("param.payload_kg"),
        col("param.controller"),
        col("param.k.base"),
    );
    let alt = col("max_abs_error.altitude_m");
    col("phases.0-3s.max_abs_error.ee_position_m");
    col("max_abs_error.joints_rad.2");
    let rows = &table[1..];
    assert!(rows.iter().enumerate().all(|(i, r)| r[0] == i.to_string()));
    // The refused configuration: a row, diverged, with its reason.
    let (refused, flown): (Vec<_>, Vec<_>) = rows.iter().partition(|r| r[kb] == "-1");
    assert_eq!(refused.len(), 2, "{a}");
    for r in refused {
        assert_eq!(r[div], "true");
        assert!(r[fail].contains("positive"), "{r:?}");
    }
    // The others flew, and the payload shows in the altitude error of the VDC and the PID.
    for r in &flown {
        assert_eq!(r[div], "false", "{r:?}");
    }
    let err = |c: &str, p: &str| -> f64 {
        flown
            .iter()
            .filter(|r| r[ctl] == c && r[pay] == p)
            .map(|r| r[alt].parse::<f64>().unwrap())
            .fold(0.0, f64::max)
    };
    for c in ["I", "pid"] {
        assert!(err(c, "0.8") > err(c, "0"), "{c}: {a}");
    }
    assert!(d.join("whole/error_vs_payload.png").is_file());
    assert!(d.join("whole/spread_vs_payload.png").is_file());
    assert!(d.join("merged/error_vs_payload.png").is_file());
    let timing = std::fs::read_to_string(d.join("whole/timing.json")).unwrap();
    assert!(timing.contains("\"threads\": 2"), "{timing}");

    // A missing shard and a shard given twice are errors.
    let missing = aerovdc(
        &[
            "sweep",
            "merge",
            "spec.toml",
            "--out",
            "m2",
            &parts[0],
            &parts[1],
        ],
        &d,
    );
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("missing"));
    let twice = aerovdc(
        &[
            "sweep",
            "merge",
            "spec.toml",
            "--out",
            "m3",
            &parts[0],
            &parts[0],
            &parts[1],
            &parts[2],
        ],
        &d,
    );
    assert!(String::from_utf8_lossy(&twice.stderr).contains("two tables"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_spec_is_an_error_with_its_line_not_a_panic() {
    let d = tmp("bad");
    let cases = [
        (
            "[defaults]\nrobot = \"nope\"\nmission = \"thesis-11.1\"\n",
            "not compiled in",
        ),
        (
            "[defaults]\nrobot = \"thesis_sim_octo_arm2\"\nmission = \"thesis-11.1\"\n\
             [[grid]]\npayload_kg = { from = 0, to = 1, steps = 0 }\n",
            "spec.toml:5",
        ),
        (
            "[defaults]\nrobot = \"thesis_sim_octo_arm2\"\nmission = \"thesis-11.1\"\n\
             [[grid]]\nmas_scale = [1.0]\n",
            "unknown parameter `mas_scale`",
        ),
        (
            "[defaults]\nrobot = \"thesis_sim_octo_arm2\"\nmission = \"nowhere\"\n",
            "mission nowhere",
        ),
        (
            "[defaults]\nrobot = \"thesis_sim_octo_arm2\"\nmission = \"thesis-11.2-I\"\n",
            "arm",
        ),
        (
            "[defaults]\nrobot = \"thesis_sim_octo_arm2\"\n[grid]\n",
            "spec.toml:3",
        ),
    ];
    for (text, expect) in cases {
        std::fs::write(d.join("spec.toml"), text).unwrap();
        let o = aerovdc(&["sweep", "spec.toml", "--out", "out"], &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{text}\n{err}");
        assert!(
            err.contains(expect),
            "{text}: expected `{expect}` in\n{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `scripts/slurm/sweep.sbatch` as a job array on a real Slurm, where one answers (`sinfo`);
/// otherwise a SKIP line. `.ci/run` starts a one-node Slurm (scripts/slurm/one-node.sh) where
/// Debian's slurm-wlm installs.
#[test]
fn the_slurm_job_array_matches_the_unsharded_run() {
    let answers = Command::new("sinfo")
        .arg("-h")
        .output()
        .is_ok_and(|o| o.status.success());
    if !answers {
        println!("SKIP: no Slurm cluster answers (`sinfo` fails); the job array is not tested");
        return;
    }
    let d = campaign("slurm");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm/sweep.sbatch");
    let bin = env!("CARGO_BIN_EXE_aerovdc");
    let o = Command::new("bash")
        .arg(script.with_file_name("submit.sh"))
        .args(["spec.toml", "slurm-out", "3", "--wait"])
        .env("AEROVDC", bin)
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    ok(&aerovdc(&["sweep", "spec.toml", "--out", "whole"], &d));
    let a = std::fs::read_to_string(d.join("whole/results.csv")).unwrap();
    let b = std::fs::read_to_string(d.join("slurm-out/results.csv")).unwrap();
    assert_eq!(
        a, b,
        "the job array's merged table differs from the unsharded run"
    );
    let _ = std::fs::remove_dir_all(&d);
}

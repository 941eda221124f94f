//! End-to-end tests of the `aerovdc` binary: `check` on every robot and on bad files, `eval`
//! on the JSON interface, including a physical hover check of `--aero`.

use serde_json::{json, Value};
use std::path::Path;
mod common;
use common::{aerovdc, text};

#[test]
fn check_summarises_every_robot() {
    for entry in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("robots")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "urdf") {
            continue;
        }
        let out = aerovdc(&["check", path.to_str().unwrap()]);
        let stdout = text(&out.stdout);
        assert!(
            out.status.success(),
            "{}: {}",
            path.display(),
            text(&out.stderr)
        );
        for needle in [
            "valid",
            "N_d = 6 + n + m",
            "total mass",
            "hover thrust per rotor",
            "rank 4",
            "under-actuation: 2 DOF",
            "6 DOF with rotors as bodies",
        ] {
            assert!(
                stdout.contains(needle),
                "{}: '{needle}' missing:\n{stdout}",
                path.display()
            );
        }
    }
}

#[test]
fn check_thesis_robot_numbers() {
    let out = aerovdc(&["check", "robots/thesis_sim_octo_arm2.urdf"]);
    let stdout = text(&out.stdout);
    // Table 11.1: 2.930 + 0.59 + 0.550 + 8 × 0.031 = 4.318 kg; N_d = 6 + 2 + 8.
    assert!(stdout.contains("total mass: 4.3180 kg"), "{stdout}");
    assert!(
        stdout.contains("N_d = 6 + n + m = 6 + 2 + 8 = 16"),
        "{stdout}"
    );
    // 4.318 · 9.81 / 8 = 5.2949 N per rotor.
    assert!(
        stdout.contains("hover thrust per rotor: 5.2949 N"),
        "{stdout}"
    );
}

#[test]
fn check_rejects_a_bad_file_with_its_name() {
    let dir = std::env::temp_dir().join(format!("aerovdc-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/thesis_sim_octo_arm2.urdf"),
    )
    .unwrap();
    let bad = good.replacen("<mass value=\"0.55\"/>", "<mass value=\"-0.55\"/>", 1);
    assert_ne!(good, bad, "the robot file changed: update this test");
    let path = dir.join("negative_mass.urdf");
    std::fs::write(&path, bad).unwrap();
    let out = aerovdc(&["check", path.to_str().unwrap()]);
    let stderr = text(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("negative_mass.urdf"), "{stderr}");
    assert!(
        stderr.contains("link_2") && stderr.contains("mass"),
        "{stderr}"
    );
    let out = aerovdc(&["check", "/nonexistent/robot.urdf"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("/nonexistent/robot.urdf"));
}

fn hover_states(speed: f64) -> Value {
    let mut joints = serde_json::Map::new();
    for j in ["joint_1", "joint_2"] {
        joints.insert(j.into(), json!({"q": 0.0, "qd": 0.0, "qdd": 0.0}));
    }
    for i in 1..=8 {
        // Odd rotors are ccw (q̇ > 0), even ones cw.
        let sign = if i % 2 == 1 { 1.0 } else { -1.0 };
        joints.insert(
            format!("rotor_{i}_joint"),
            json!({"q": 0.3 * i as f64, "qd": sign * speed, "qdd": 0.0}),
        );
    }
    json!({"states": [{
        "base_position": [0.0, 0.0, 1.0],
        "base_euler_zyx": [0.0, 0.0, 0.7],
        "base_twist": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        "base_twist_dot": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        "joints": joints
    }]})
}

fn eval(states: &Value, extra: &[&str]) -> Result<Value, String> {
    // One file per call: the tests run in parallel threads of one process.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!(
        "aerovdc-states-{}-{}.json",
        std::process::id(),
        call
    ));
    std::fs::write(&path, states.to_string()).unwrap();
    let mut args = vec![
        "eval",
        "--urdf",
        "robots/thesis_sim_octo_arm2.urdf",
        "--states",
        path.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = aerovdc(&args);
    if out.status.success() {
        Ok(serde_json::from_slice(&out.stdout).unwrap())
    } else {
        Err(text(&out.stderr))
    }
}

#[test]
fn eval_aero_balances_weight_at_hover() {
    // Hover speed: 8 · kT · ω² = m · g with kT = 2.9e-5, m = 4.318 kg.
    let speed = (4.318_f64 * 9.81 / (8.0 * 2.9e-5)).sqrt();
    let rigid = eval(&hover_states(speed), &[]).unwrap();
    let aero = eval(&hover_states(speed), &["--aero"]).unwrap();
    let fz_rigid = rigid["results"][0]["base_wrench"][2].as_f64().unwrap();
    let w_aero = &aero["results"][0]["base_wrench"];
    // Without aerodynamics the base must carry the whole weight (3.31) …
    assert!((fz_rigid - 4.318 * 9.81).abs() < 1e-9, "{fz_rigid}");
    // … with it, thrust carries the weight and the alternating drag torques cancel.
    for k in 0..6 {
        assert!(w_aero[k].as_f64().unwrap().abs() < 1e-9, "{w_aero}");
    }
    // Each motor must supply the drag torque kQ·ω² in its spin direction (3.32).
    let tau = aero["results"][0]["joint_effort"]["rotor_1_joint"]
        .as_f64()
        .unwrap();
    assert!((tau - 1.1e-6 * speed * speed).abs() < 1e-12, "{tau}");
    let tau = aero["results"][0]["joint_effort"]["rotor_2_joint"]
        .as_f64()
        .unwrap();
    assert!((tau + 1.1e-6 * speed * speed).abs() < 1e-12, "{tau}");
    // Joint efforts are reported in the model's joint order.
    let keys: Vec<&String> = aero["results"][0]["joint_effort"]
        .as_object()
        .unwrap()
        .keys()
        .collect();
    assert_eq!(keys[0], "joint_1");
    assert_eq!(keys[2], "rotor_1_joint");
}

#[test]
fn eval_rejects_missing_and_unknown_joints() {
    let mut states = hover_states(400.0);
    states["states"][0]["joints"]
        .as_object_mut()
        .unwrap()
        .remove("joint_2");
    let err = eval(&states, &[]).unwrap_err();
    assert!(err.contains("joint_2") && err.contains("missing"), "{err}");
    let mut states = hover_states(400.0);
    states["states"][0]["joints"]["elbow"] = json!({"q": 0.0, "qd": 0.0, "qdd": 0.0});
    let err = eval(&states, &[]).unwrap_err();
    assert!(err.contains("'elbow'"), "{err}");
    let mut states = hover_states(400.0);
    states["states"][0]["base_twist"] = json!([0.0, 1.0]);
    assert!(eval(&states, &[]).is_err());
}

/// `bench --json` prints the documented object: per kernel the generated and reference medians
/// and the generated p99, and for a whole controller step also its steady-state median. Timings
/// are only checked to be positive and finite (speed is measured by benches, not tests).
#[test]
fn bench_json_has_the_documented_keys() {
    for (kernel, steady) in [("transforms", false), ("vdc_step_II_rotors", true)] {
        let out = aerovdc(&[
            "bench",
            "--robot",
            "thesis_octo_arm3",
            "--kernel",
            kernel,
            "--json",
            "--budget-ms",
            "20",
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        let k = &v["kernels"][kernel];
        let mut keys = vec!["generated_ns", "generated_p99_ns", "reference_ns"];
        if steady {
            keys.push("generated_steady_ns");
        } else {
            assert!(k.get("generated_steady_ns").is_none(), "{v}");
        }
        for key in keys {
            let x = k[key].as_f64().unwrap_or(f64::NAN);
            assert!(x.is_finite() && x > 0.0, "{kernel}: {key} = {x}");
        }
    }
}

//! Any URDF from the command line, without a rebuild (`--urdf`): `sim` on the interpreted
//! reference gives the compiled path's results to 1e-9 on a built-in robot; `check` takes it;
//! `fly` refuses it with the command that compiles the robot in; the configuration is found at
//! run time (a TOML beside the URDF, or `--config`).

mod common;
use common::{aerovdc, text};
use std::path::Path;

/// Every numeric cell of two `log.csv` files: the largest difference relative to max(1, |a|).
fn max_relative_difference(a: &Path, b: &Path) -> (f64, String) {
    let (a, b) = (
        std::fs::read_to_string(a).unwrap(),
        std::fs::read_to_string(b).unwrap(),
    );
    let (mut la, mut lb) = (a.lines(), b.lines());
    let header: Vec<&str> = la.next().unwrap().split(',').collect();
    assert_eq!(
        la.clone().count(),
        lb.clone().count() - 1,
        "row counts differ"
    );
    assert_eq!(header.join(","), lb.next().unwrap(), "headers differ");
    let mut worst = (0.0, String::new());
    for (ra, rb) in la.zip(lb) {
        for ((x, y), name) in ra.split(',').zip(rb.split(',')).zip(&header) {
            if let (Ok(x), Ok(y)) = (x.parse::<f64>(), y.parse::<f64>()) {
                // Both NaN (a quantity the controller does not have) is agreement.
                let d = match x.is_nan() && y.is_nan() {
                    true => 0.0,
                    false => (x - y).abs() / x.abs().max(1.0),
                };
                if d > worst.0 || d.is_nan() {
                    worst = (d, name.to_string());
                }
            }
        }
    }
    worst
}

#[test]
fn sim_on_a_urdf_equals_the_compiled_robot() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_urdf_sim");
    let (compiled, interpreted) = (dir.join("compiled"), dir.join("interpreted"));
    let out = aerovdc(&["sim", "--out", compiled.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = aerovdc(&[
        "sim",
        "--urdf",
        "robots/thesis_sim_octo_arm2.urdf",
        "--out",
        interpreted.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("interpreted reference"));
    let (d, column) =
        max_relative_difference(&compiled.join("log.csv"), &interpreted.join("log.csv"));
    println!("largest relative difference over the whole log: {d:.2e} ({column})");
    assert!(d <= 1e-9, "{column}: {d:e}");
}

#[test]
fn check_takes_urdf_as_a_flag_too() {
    for args in [
        ["check", "robots/quad_arm6.urdf"].as_slice(),
        ["check", "--urdf", "robots/quad_arm6.urdf"].as_slice(),
    ] {
        let out = aerovdc(args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert!(text(&out.stdout).contains("quad_arm6"));
    }
}

#[test]
fn fly_refuses_a_urdf_and_says_how_to_compile_it() {
    let out = aerovdc(&["fly", "--urdf", "robots/quad_arm6.urdf"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(err.contains("generated kernels only"), "{err}");
    assert!(err.contains("cargo install --path ."), "{err}");
    assert!(err.contains("--robot quad_arm6"), "{err}");
}

#[test]
fn a_bad_urdf_is_the_front_ends_error() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_urdf_bad");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, "<robot name=\"x\"><link name=\"a\"/>").unwrap();
    for cmd in ["check", "sim", "hil"] {
        let out = aerovdc(&[cmd, "--urdf", bad.to_str().unwrap()]);
        assert!(!out.status.success(), "{cmd}");
        assert!(
            text(&out.stderr).contains("bad.urdf"),
            "{cmd}: {}",
            text(&out.stderr)
        );
    }
}

#[test]
fn sim_flies_a_mission_file() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_mission_file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("reach.toml");
    std::fs::write(
        &file,
        "name = \"reach\"\nduration = 6.0\n[base]\nz = [[0.0, 0.0], [2.0, 0.5]]\n\
         [arm]\njoints = [[0.0, [0.2, -0.4]], [2.0, [0.2, -0.4]], [4.0, [0.5, -0.8]]]\n\
         [grasp]\ntime = 4.5\nmass = 0.2\n[release]\ntime = 5.5\n",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = aerovdc(&[
        "sim",
        "--mission",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let summary = std::fs::read_to_string(out_dir.join("summary.json")).unwrap();
    assert!(summary.contains("\"mission\": \"reach\""), "{summary}");
    assert!(summary.contains("\"diverged\": false"), "{summary}");
    // A file written for another arm is refused, naming why.
    std::fs::write(&file, "name = \"r\"\nduration = 2.0\narm_joints = 3\n").unwrap();
    let out = aerovdc(&[
        "sim",
        "--mission",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("3-joint arm"),
        "{}",
        text(&out.stderr)
    );
}

/// No path of the build machine is compiled into the binary, and it runs from any directory
/// (the built-in robots' configurations are compiled in as text).
#[test]
fn the_binary_needs_no_build_path() {
    let bin = std::fs::read(env!("CARGO_BIN_EXE_aerovdc")).unwrap();
    let root = env!("CARGO_MANIFEST_DIR").as_bytes();
    assert!(
        !bin.windows(root.len()).any(|w| w == root),
        "the binary contains {}",
        env!("CARGO_MANIFEST_DIR")
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("elsewhere");
    std::fs::create_dir_all(&dir).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_aerovdc"))
        .args(["sim", "--robot", "thesis_octo_arm3", "--out", "o"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("robots/thesis_octo_arm3.toml (built in)"));
}

//! The default build runs on an x86-64 CPU without AVX2 (an Atom or Celeron companion
//! computer): the `aerovdc` binary under `qemu-x86_64 -cpu Nehalem` (SSE4.2, no AVX, no FMA),
//! where an AVX or FMA instruction outside the kernels' dispatched `avx2,fma` entries would
//! die of SIGILL. It checks a model and calls kernels (`bench --calls`): inverse dynamics of
//! every robot and every kernel of thesis_octo_arm3. Each checksum must be the one of the
//! baseline entry run natively (`AEROVDC_BASELINE=1`) to the bit: the same code, so the same
//! result.
//!
//! Skipped (passes, saying so) where `qemu-x86_64` is not installed (Debian: `apt-get install
//! qemu-user`) or the host is not x86-64.

use aerovdc::robots::{robot, ALL};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_aerovdc");

fn qemu_available() -> bool {
    cfg!(target_arch = "x86_64")
        && Command::new("qemu-x86_64")
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `aerovdc ARGS` under `qemu-x86_64 -cpu CPU`, or natively with `AEROVDC_BASELINE=1` for
/// `cpu = None`.
fn run(cpu: Option<&str>, args: &[&str]) -> Output {
    let mut c = match cpu {
        Some(cpu) => {
            let mut c = Command::new("qemu-x86_64");
            c.args(["-cpu", cpu, BIN]).env_remove("AEROVDC_BASELINE");
            c
        }
        None => {
            let mut c = Command::new(BIN);
            c.env("AEROVDC_BASELINE", "1");
            c
        }
    };
    c.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("start aerovdc")
}

/// The `checksum …` line of `bench --calls`.
fn checksum(cpu: Option<&str>, robot: &str, kernel: &str) -> String {
    let args = [
        "bench", "--robot", robot, "--kernel", kernel, "--calls", "300",
    ];
    let out = run(cpu, &args);
    assert!(
        out.status.success(),
        "{cpu:?} {robot} {kernel}: {} {}",
        out.status,
        text(&out.stderr)
    );
    let stdout = text(&out.stdout);
    assert!(stdout.contains("checksum"), "{stdout}");
    stdout
}

#[test]
fn runs_without_avx2_and_matches_the_baseline_entry() {
    if !qemu_available() {
        eprintln!("skipped: qemu-x86_64 is not installed (apt-get install qemu-user)");
        return;
    }
    let cpu = Some("Nehalem");
    let out = run(cpu, &["check", "robots/thesis_octo_arm3.urdf"]);
    assert!(
        out.status.success(),
        "{}: {}",
        out.status,
        text(&out.stderr)
    );
    assert!(text(&out.stdout).contains("valid"), "{}", text(&out.stdout));

    let mut calls: Vec<(&str, &str)> = ALL.iter().map(|&r| (r, "inverse_dynamics")).collect();
    let arm3 = robot("thesis_octo_arm3").expect("built in");
    calls.extend(arm3.signatures.iter().map(|s| ("thesis_octo_arm3", s.0)));
    for (robot, kernel) in calls {
        let emulated = checksum(cpu, robot, kernel);
        let native = checksum(None, robot, kernel);
        assert_eq!(emulated, native, "{robot} {kernel}");
    }
}

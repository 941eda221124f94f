//! The default build runs on an x86-64 CPU without AVX2 (an Atom or Celeron companion
//! computer): the `aerovdc` binary under `qemu-x86_64 -cpu Nehalem` (SSE4.2, no AVX, no FMA),
//! where an AVX or FMA instruction outside the kernels' dispatched `avx2,fma` entries would
//! die of SIGILL. It checks a model and calls kernels (`bench --calls`): inverse dynamics of
//! every robot and every kernel of thesis_octo_arm3. Each checksum must be the one of the
//! baseline entry run natively (`AEROVDC_BASELINE=1`): to the bit for inverse dynamics (the same
//! code, whose only sin and cos are aerovdc-math's), to 1e-12 relative for the other kernels,
//! whose other sin and cos are glibc's, which picks an FMA variant of its own on a CPU with FMA.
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

/// The checksum of `bench --calls`.
fn checksum(cpu: Option<&str>, robot: &str, kernel: &str) -> f64 {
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
    let value = stdout.split("checksum ").nth(1).map(|v| v.trim().parse());
    let Some(Ok(value)) = value else {
        panic!("{robot} {kernel}: no checksum in {stdout:?}")
    };
    value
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
        if kernel == "inverse_dynamics" {
            assert_eq!(emulated.to_bits(), native.to_bits(), "{robot} {kernel}");
        } else {
            let error = (emulated - native).abs() / native.abs().max(1.0);
            assert!(
                error < 1e-12,
                "{robot} {kernel}: {emulated} against {native}"
            );
        }
    }
}

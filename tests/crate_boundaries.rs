//! The crate graph holds the architecture (README, "Layout"): `cargo tree` of what each crate
//! links (normal edges, proc macros excluded: they run in the compiler, not in the binary).
//!
//! - `aerovdc-flight` links neither the compiler nor the URDF front-end nor the simulator;
//! - `aerovdc-core` without its `std` feature enables `std` in no dependency;
//! - `aerovdc-model` without `urdf` links no XML or URDF parser.

use std::process::Command;

/// `cargo tree` lines `name vX features` of what `package` links, with extra arguments.
fn linked(package: &str, extra: &[&str]) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "tree",
            "--offline",
            "-p",
            package,
            "-e",
            "normal,no-proc-macro",
        ])
        .args(["--prefix", "none", "-f", "{p} [{f}]"])
        .args(extra)
        .output()
        .expect("run cargo tree");
    assert!(
        out.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let lines: Vec<String> = text.lines().map(str::to_string).collect();
    assert!(
        lines.len() > 1,
        "cargo tree printed nothing useful:\n{text}"
    );
    lines
}

fn name(line: &str) -> &str {
    line.split_whitespace().next().unwrap_or("")
}

#[test]
fn flight_links_neither_the_compiler_nor_urdf_nor_the_simulator() {
    let lines = linked("aerovdc-flight", &[]);
    let forbidden = [
        "syn",
        "quote",
        "proc-macro2",
        "prettyplease",
        "urdf-rs",
        "roxmltree",
        "aerovdc-codegen",
        "aerovdc-sim",
    ];
    for l in &lines {
        assert!(!forbidden.contains(&name(l)), "aerovdc-flight links {l}");
    }
    assert!(lines.iter().any(|l| name(l) == "aerovdc-core"), "{lines:?}");
}

#[test]
fn core_without_std_enables_std_nowhere() {
    let lines = linked("aerovdc-core", &["--no-default-features"]);
    for l in &lines {
        let features = l.rsplit_once('[').map_or("", |(_, f)| f);
        assert!(
            !features.split([',', ']']).any(|f| f == "std"),
            "aerovdc-core without std links {l}"
        );
        assert!(
            !["toml", "rand", "urdf-rs", "syn"].contains(&name(l)),
            "{l}"
        );
    }
}

#[test]
fn model_without_urdf_links_no_parser() {
    let lines = linked("aerovdc-model", &["--no-default-features"]);
    for l in &lines {
        assert!(
            !["urdf-rs", "roxmltree", "syn", "quote"].contains(&name(l)),
            "{l}"
        );
    }
}

//! The generated kernels and the controllers build under `#![no_std]`: a throw-away crate in
//! `CARGO_TARGET_TMPDIR` whose `#![no_std]` lib.rs includes every `robots/*.urdf` module as the
//! build API writes it for a downstream crate (`aerovdc_codegen::build::Builder`, math from
//! `aerovdc-math`), and which depends on `aerovdc-math` and `aerovdc-core` without their `std`
//! features, is built by cargo with `RUSTFLAGS=-D warnings`: the build must succeed and print
//! no warning. Core has no `f64::sin`, so a kernel calling std math would not build.
//!
//! The build is offline, at the versions of this workspace's Cargo.lock (copied), and falls
//! back to an online build when the local registry cache lacks a crate.

use aerovdc_codegen::build::Builder;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn generated_kernels_and_core_build_under_no_std_without_warnings() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("no_std_kernels");
    let manifest = format!(
        "[package]\nname = \"aerovdc-no-std-kernels\"\nversion = \"0.0.0\"\n\
         edition = \"2021\"\npublish = false\n\n[dependencies]\n\
         aerovdc-math = {{ path = {math:?}, default-features = false }}\n\
         aerovdc-core = {{ path = {core:?}, default-features = false }}\n\n\
         # Not a member of the aerovdc workspace this folder sits in.\n[workspace]\n",
        math = format!("{root}/runtime/math"),
        core = format!("{root}/runtime/core"),
    );
    write(&dir.join("Cargo.toml"), &manifest);
    std::fs::copy(format!("{root}/Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    let robots = Builder::new()
        .urdf_dir(format!("{root}/robots"))
        .out_dir(dir.join("gen"))
        .cargo_directives(false)
        .compile()
        .expect("compile robots/");
    assert!(!robots.is_empty());
    let mut lib = String::from(
        "//! Every generated robot module of aerovdc, and the controllers, under `#![no_std]`.\n\
         #![no_std]\n\npub use aerovdc_core;\n",
    );
    for r in &robots {
        lib.push_str(&format!(
            "\n/// Generated from {}.\npub mod {} {{\n    include!({:?});\n}}\n",
            r.urdf.display(),
            r.module,
            r.path.display().to_string()
        ));
    }
    write(&dir.join("src/lib.rs"), &lib);

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let build = |offline: bool| {
        let mut c = Command::new(&cargo);
        c.current_dir(&dir)
            .args(["build", "--quiet"])
            .env("CARGO_TARGET_DIR", dir.join("target"))
            .env("RUSTFLAGS", "-D warnings")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env_remove("RUSTC_WRAPPER")
            .env_remove("CARGO_BUILD_TARGET");
        if offline {
            c.arg("--offline");
        }
        c.output().expect("run cargo")
    };
    let start = Instant::now();
    let mut out = build(true);
    if !out.status.success() && String::from_utf8_lossy(&out.stderr).contains("offline") {
        println!("a dependency is not in the local registry cache; building online");
        out = build(false);
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!(
        "no_std build of {} robot modules and aerovdc-core: {:?}, {:.1} s",
        robots.len(),
        out.status,
        start.elapsed().as_secs_f64()
    );
    assert!(out.status.success(), "no_std build failed:\n{stderr}");
    assert!(
        !stderr.contains("warning"),
        "no_std build printed warnings:\n{stderr}"
    );
}

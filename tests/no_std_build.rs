//! The generated kernels build under `#![no_std]`: a throw-away crate in `CARGO_TARGET_TMPDIR`
//! whose `#![no_std]` lib.rs includes every `GENERATED_DIR/robots/NAME.rs` of this build (the
//! files behind `aerovdc::robots::NAME`) as `mod NAME`, next to the `mod math` of
//! `src/robots.rs` with its `libm` half selected (what the `libm` feature builds; the std half
//! is cfg'd out), is built by cargo with `RUSTFLAGS=-D warnings`: the build must succeed and
//! print no warning. Core has no `f64::sin`, so a kernel calling std math would not build.
//!
//! The build is offline (libm 0.2 at the version of this workspace's Cargo.lock, from the local
//! registry cache) and falls back to an online build when the cache lacks it.

use aerovdc::robots::{ALL, GENERATED_DIR};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// libm's `[[package]]` entry of the workspace's Cargo.lock (pins the version the main crate's
/// `libm` feature uses).
fn libm_lock_entry() -> String {
    let lock = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.lock"))
        .expect("Cargo.lock");
    let entry = lock
        .split("[[package]]")
        .find(|p| p.trim_start().starts_with("name = \"libm\""))
        .expect("libm in Cargo.lock");
    format!("[[package]]\n{}\n", entry.trim())
}

/// The `math` module of `src/robots.rs` with its `libm` half selected (what the main crate's
/// `libm` feature builds), so the shim offers exactly the functions the kernels may call.
fn libm_math_module() -> String {
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/src/robots.rs"))
        .expect("src/robots.rs");
    let start = src
        .find("\npub mod math {\n")
        .expect("`pub mod math` in src/robots.rs")
        + 1;
    let len = src[start..].find("\n}\n").expect("end of `mod math`") + 3;
    let module = src[start..start + len]
        .replace("#[cfg(not(feature = \"libm\"))]", "#[cfg(any())]")
        .replace("#[cfg(feature = \"libm\")]", "#[cfg(all())]");
    assert!(
        module.contains("libm::"),
        "no libm implementation in:\n{module}"
    );
    format!("/// The scalar functions of the generated kernels (src/robots.rs, libm).\n{module}")
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn generated_kernels_build_under_no_std_without_warnings() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("no_std_kernels");
    let manifest = "[package]\nname = \"aerovdc-no-std-kernels\"\nversion = \"0.0.0\"\n\
                    edition = \"2021\"\npublish = false\n\n[dependencies]\nlibm = \"0.2\"\n\n\
                    # Not a member of the aerovdc workspace this folder sits in.\n[workspace]\n";
    write(&dir.join("Cargo.toml"), manifest);
    write(
        &dir.join("Cargo.lock"),
        &format!(
            "version = 4\n\n[[package]]\nname = \"aerovdc-no-std-kernels\"\nversion = \"0.0.0\"\n\
             dependencies = [\n \"libm\",\n]\n\n{}",
            libm_lock_entry()
        ),
    );
    let mut lib = format!(
        "//! Every generated robot module of aerovdc, under `#![no_std]`.\n#![no_std]\n\n{}",
        libm_math_module()
    );
    assert!(!ALL.is_empty());
    for name in ALL {
        let file = Path::new(GENERATED_DIR).join(format!("robots/{name}.rs"));
        assert!(file.is_file(), "{} is missing", file.display());
        lib.push_str(&format!(
            "\n/// Generated from robots/{name}.urdf.\npub mod {name} {{\n    include!({:?});\n}}\n",
            file.display().to_string()
        ));
    }
    write(&dir.join("src/lib.rs"), &lib);

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let build = |offline: bool| {
        let mut c = Command::new(&cargo);
        c.current_dir(&dir)
            .args(["build", "--locked", "--quiet"])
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
        println!("libm is not in the local registry cache; building online");
        out = build(false);
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!(
        "no_std build of {} robot modules: {:?}, {:.1} s",
        ALL.len(),
        out.status,
        start.elapsed().as_secs_f64()
    );
    assert!(out.status.success(), "no_std build failed:\n{stderr}");
    assert!(
        !stderr.contains("warning"),
        "no_std build printed warnings:\n{stderr}"
    );
}

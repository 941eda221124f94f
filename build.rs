//! Runs the compiler over every `robots/*.urdf` (sorted): URDF → model → kernels → Rust, written
//! to `$OUT_DIR/robots/NAME.rs`, plus the index `$OUT_DIR/robots/all.rs` that `src/robots.rs`
//! includes. A URDF the front-end rejects fails the build with the front-end's message.

use aerovdc_codegen::emit::{emit_index, emit_robot, is_module_name};
use aerovdc_codegen::kernels::build_kernels;
use aerovdc_codegen::load_model;
use std::path::{Path, PathBuf};

fn main() {
    if let Err(message) = run() {
        for line in message.lines() {
            println!("cargo::error={line}");
        }
        eprintln!("error: {message}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    println!("cargo::rerun-if-changed=robots");
    println!("cargo::rerun-if-changed=codegen/src");
    println!("cargo::rerun-if-changed=build.rs");

    let out_dir = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| format!("OUT_DIR: {e}"))?);
    let out = out_dir.join("robots");
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;

    // Relative paths: the build script runs in the package root, and the generated header and
    // `SOURCE` then name `robots/NAME.urdf` on every machine.
    let mut urdfs: Vec<PathBuf> = std::fs::read_dir("robots")
        .map_err(|e| format!("cannot read the robots/ folder: {e}"))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        .collect();
    urdfs.sort();

    let mut names = Vec::new();
    for urdf in &urdfs {
        println!("cargo::rerun-if-changed={}", urdf.display());
        let name = urdf
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default()
            .to_string();
        if !is_module_name(&name) {
            return Err(format!(
                "{}: the file name `{name}` must be a Rust identifier (letters, digits and `_`, \
                 not starting with a digit, not a keyword), since it names the module \
                 aerovdc::robots::{name}",
                urdf.display()
            ));
        }
        let model = load_model(urdf).map_err(|e| e.to_string())?;
        let kernels = build_kernels(&model);
        let source =
            emit_robot(&model, &kernels).map_err(|e| format!("{}: {e}", urdf.display()))?;
        write_if_changed(&out.join(format!("{name}.rs")), &source)?;
        names.push(name);
    }
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    write_if_changed(&out.join("all.rs"), &emit_index(&names))
}

/// Writes `text` unless the file already holds it (keeps mtimes, and so rebuilds, quiet).
fn write_if_changed(path: &Path, text: &str) -> Result<(), String> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return Ok(());
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

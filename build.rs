//! Runs the compiler over every `robots/*.urdf` (sorted) through the build API
//! (`aerovdc_codegen::build`), writing `$OUT_DIR/aerovdc/NAME.rs`, plus the index
//! `$OUT_DIR/aerovdc/all.rs` that `src/robots.rs` includes. A URDF the front-end rejects fails
//! the build with the front-end's message.

use aerovdc_codegen::build::{write_if_changed, Builder};
use aerovdc_codegen::emit::emit_index;
use std::path::PathBuf;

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
    println!("cargo::rerun-if-changed=build.rs");
    // Relative paths: the build script runs in the package root, and the generated header and
    // `SOURCE` then name `robots/NAME.urdf` on every machine.
    let robots = Builder::new()
        .urdf_dir("robots")
        .math_path("super::math")
        .compile()
        .map_err(|e| e.to_string())?;
    let names: Vec<&str> = robots.iter().map(|r| r.module.as_str()).collect();
    let out = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| format!("OUT_DIR: {e}"))?);
    write_if_changed(&out.join("aerovdc").join("all.rs"), &emit_index(&names))
        .map_err(|e| e.to_string())?;
    // The built-in robots' controller configurations (robots/NAME.toml), compiled in as text:
    // the last place `aerovdc` looks for one before the model's defaults (README).
    let mut configs = String::from(
        "/// `(module, robots/MODULE.toml text)` of every built-in robot that has one.\n\
         pub const CONFIGS: &[(&str, &str)] = &[\n",
    );
    for name in &names {
        // A TOML added later is noticed through the robots/ folder the builder watches (a
        // rerun-if-changed on a missing file would rebuild every time).
        let toml = std::path::Path::new("robots").join(format!("{name}.toml"));
        if toml.is_file() {
            println!("cargo::rerun-if-changed={}", toml.display());
            let abs =
                std::fs::canonicalize(&toml).map_err(|e| format!("{}: {e}", toml.display()))?;
            configs.push_str(&format!(
                "    ({name:?}, include_str!({:?})),\n",
                abs.display().to_string()
            ));
        }
    }
    configs.push_str("];\n");
    write_if_changed(&out.join("aerovdc").join("configs.rs"), &configs).map_err(|e| e.to_string())
}

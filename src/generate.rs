//! `aerovdc gen`: the Rust the compiler makes for a robot (the very text `build.rs` writes into
//! `$OUT_DIR/aerovdc/`), and a table of the kernels' operation counts.

use crate::codegen::emit::{
    batched_name, emit_kernel_source, emit_robot_with, has_batched_form, kernel_counts, EmitError,
};
use crate::codegen::kernel::Kernel;
use crate::codegen::kernels::build_kernels;
use crate::codegen::{load_model, UrdfError};
use std::fmt::Write;
use std::path::Path;

/// What `aerovdc gen` prints: the source (stdout) and the op-count table (stderr).
pub struct Generated {
    pub source: String,
    pub table: String,
}

/// Why `aerovdc gen` failed.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    #[error("{}: {err}", path.display())]
    Emit {
        path: std::path::PathBuf,
        err: EmitError,
    },
}

/// Generates the robot module of `urdf` (its math from `math_path`, as the build API writes
/// it), or only the function of kernel `only`.
pub fn generate(
    urdf: &Path,
    only: Option<&str>,
    math_path: &str,
) -> Result<Generated, GenerateError> {
    let model = load_model(urdf)?;
    let kernels = build_kernels(&model);
    let emit_err = |err| GenerateError::Emit {
        path: urdf.to_path_buf(),
        err,
    };
    let (source, shown): (String, Vec<&Kernel>) = match only {
        None => (
            emit_robot_with(&model, &kernels, math_path).map_err(emit_err)?,
            kernels.iter().collect(),
        ),
        Some(name) => {
            let Some(k) = kernels.iter().find(|k| k.name == name) else {
                let available: Vec<&str> = kernels.iter().map(|k| k.name.as_str()).collect();
                return Err(emit_err(EmitError::NoSuchKernel {
                    name: name.to_string(),
                    available: available.join(", "),
                }));
            };
            (emit_kernel_source(k).map_err(emit_err)?, vec![k])
        }
    };
    Ok(Generated {
        table: table(&model.name, &shown),
        source,
    })
}

/// The op-count table: one row per kernel.
pub fn table(robot: &str, kernels: &[&Kernel]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "robot '{robot}': {} kernel(s)", kernels.len());
    let _ = writeln!(
        s,
        "{:<28} {:>8} {:>8} {:>8} {:>6} {:>6} {:>5} {:>5} {:>5} {:>5} {:>5} {:>6}",
        "kernel",
        "total",
        "add/sub",
        "mul",
        "div",
        "neg",
        "sin",
        "cos",
        "sqrt",
        "abs",
        "sgn",
        "fused"
    );
    let rows = kernels.iter().flat_map(|k| {
        let batched = has_batched_form(k).then(|| (batched_name(k), k));
        [Some((k.name.clone(), k)), batched].into_iter().flatten()
    });
    for (name, k) in rows {
        let c = kernel_counts(k);
        let _ = writeln!(
            s,
            "{:<28} {:>8} {:>8} {:>8} {:>6} {:>6} {:>5} {:>5} {:>5} {:>5} {:>5} {:>6}",
            name,
            c.total(),
            c.add,
            c.mul,
            c.div,
            c.neg,
            c.sin,
            c.cos,
            c.sqrt,
            c.abs,
            c.sign,
            c.fused
        );
    }
    let _ = writeln!(
        s,
        "(fused: add/mul pairs emitted as one multiply-add, counted in add/sub and mul too)"
    );
    if kernels.iter().any(|k| has_batched_form(k)) {
        let _ = writeln!(
            s,
            "(NAME_x4: the batched form, 4 states per call; each op one 4-lane vector op)"
        );
    }
    s
}

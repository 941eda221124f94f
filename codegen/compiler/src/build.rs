//! The build API: compile URDF descriptions into Rust modules from a downstream crate's
//! `build.rs`, in the manner of prost-build.
//!
//! In the `build.rs` of a crate that depends on `aerovdc-math` (and build-depends on this
//! crate):
//!
//! ```no_run
//! if let Err(e) = aerovdc_codegen::build::Builder::new()
//!     .urdf("urdf/my_hexarotor.urdf")
//!     .compile()
//! {
//!     panic!("{e}"); // the URDF front-end's message, naming file and link or joint
//! }
//! ```
//!
//! and in the crate: `aerovdc_math::include_robot!(my_hexarotor);`, or by hand
//! `pub mod my_hexarotor { include!(concat!(env!("OUT_DIR"), "/aerovdc/my_hexarotor.rs")); }`.
//!
//! Each module is self-contained: its constants (`N_ARM`, `N_ROTORS`, `N_DOF`, `JOINT_NAMES`,
//! joint and rotor index constants), every kernel as a plain function over fixed-size arrays,
//! and `use aerovdc_math as math;` for the scalar functions (the no_std crate
//! `aerovdc-math`; [`Builder::math_path`] names another). The builder prints
//! `cargo:rerun-if-changed` for every URDF and folder it reads.

use crate::emit::{emit_robot_with, is_module_name, EmitError};
use crate::kernels::build_kernels;
use aerovdc_model::{load_model, Model, UrdfError};
use std::path::{Path, PathBuf};

/// Why a build failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The URDF front-end rejected a file (its message names the file and the link or joint).
    #[error("{0}")]
    Urdf(#[from] UrdfError),
    /// The compiler could not emit a robot's code.
    #[error("{file}: {error}")]
    Emit { file: PathBuf, error: EmitError },
    /// A file name cannot name a Rust module.
    #[error(
        "{0}: the file name must be a Rust identifier (letters, digits and `_`, not starting \
         with a digit, not a keyword), since it names the generated module"
    )]
    ModuleName(PathBuf),
    /// Two URDF files would generate the same module.
    #[error("{0} and {1} would both generate module `{2}`")]
    DuplicateModule(PathBuf, PathBuf, String),
    /// Reading a folder or writing a file failed.
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// No output folder: not run by cargo (no `OUT_DIR`) and none given.
    #[error("no output folder: set Builder::out_dir, or run from a build script (OUT_DIR)")]
    NoOutDir,
}

/// One compiled robot.
#[derive(Clone, Debug)]
pub struct GeneratedRobot {
    /// The module name: the URDF file stem.
    pub module: String,
    /// The URDF it came from.
    pub urdf: PathBuf,
    /// The written file, `OUT/aerovdc/MODULE.rs`.
    pub path: PathBuf,
    /// The validated model.
    pub model: Model,
}

/// Compiles URDF files into one Rust module each. See the [module documentation](self).
#[derive(Clone, Debug)]
pub struct Builder {
    urdfs: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    math_path: String,
    cargo_directives: bool,
}

impl Default for Builder {
    fn default() -> Self {
        Builder::new()
    }
}

impl Builder {
    pub fn new() -> Self {
        Builder {
            urdfs: Vec::new(),
            dirs: Vec::new(),
            out_dir: None,
            math_path: "aerovdc_math".into(),
            cargo_directives: true,
        }
    }

    /// Adds one URDF file; its stem names the module.
    pub fn urdf(mut self, path: impl AsRef<Path>) -> Self {
        self.urdfs.push(path.as_ref().to_path_buf());
        self
    }

    /// Adds every `*.urdf` in a folder (not recursive), in sorted order.
    pub fn urdf_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.dirs.push(dir.as_ref().to_path_buf());
        self
    }

    /// Where to write (default `$OUT_DIR`); files go to `DIR/aerovdc/MODULE.rs`.
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// The path the generated modules take `math` from (default `aerovdc_math`; e.g.
    /// `crate::math` for a crate that provides its own).
    pub fn math_path(mut self, path: &str) -> Self {
        self.math_path = path.to_string();
        self
    }

    /// Whether to print `cargo:rerun-if-changed` lines (default on; off outside build scripts).
    pub fn cargo_directives(mut self, on: bool) -> Self {
        self.cargo_directives = on;
        self
    }

    /// The URDF files this builder reads, folders expanded, sorted within each folder.
    pub fn files(&self) -> Result<Vec<PathBuf>, BuildError> {
        let mut files = self.urdfs.clone();
        for dir in &self.dirs {
            let io = |error| BuildError::Io {
                path: dir.clone(),
                error,
            };
            let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(io)?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
                .collect();
            found.sort();
            files.extend(found);
        }
        Ok(files)
    }

    /// Compiles every URDF and writes its module; returns what was written.
    pub fn compile(self) -> Result<Vec<GeneratedRobot>, BuildError> {
        let out = match &self.out_dir {
            Some(d) => d.clone(),
            None => PathBuf::from(std::env::var_os("OUT_DIR").ok_or(BuildError::NoOutDir)?),
        }
        .join("aerovdc");
        std::fs::create_dir_all(&out).map_err(|error| BuildError::Io {
            path: out.clone(),
            error,
        })?;
        if self.cargo_directives {
            for dir in &self.dirs {
                println!("cargo:rerun-if-changed={}", dir.display());
            }
        }
        let mut robots: Vec<GeneratedRobot> = Vec::new();
        for urdf in self.files()? {
            if self.cargo_directives {
                println!("cargo:rerun-if-changed={}", urdf.display());
            }
            let module = module_name(&urdf)?;
            if let Some(other) = robots.iter().find(|r| r.module == module) {
                return Err(BuildError::DuplicateModule(
                    other.urdf.clone(),
                    urdf,
                    module,
                ));
            }
            let (model, source) = compile_urdf(&urdf, &self.math_path)?;
            let path = out.join(format!("{module}.rs"));
            write_if_changed(&path, &source)?;
            robots.push(GeneratedRobot {
                module,
                urdf,
                path,
                model,
            });
        }
        Ok(robots)
    }
}

/// The module name of a URDF file: its stem, if that is a Rust identifier.
pub fn module_name(urdf: &Path) -> Result<String, BuildError> {
    let name = urdf
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or_default()
        .to_string();
    if is_module_name(&name) {
        Ok(name)
    } else {
        Err(BuildError::ModuleName(urdf.to_path_buf()))
    }
}

/// One URDF → its validated model and the source of its module, taking `math` from
/// `math_path`.
pub fn compile_urdf(urdf: &Path, math_path: &str) -> Result<(Model, String), BuildError> {
    let model = load_model(urdf)?;
    let kernels = build_kernels(&model);
    let source =
        emit_robot_with(&model, &kernels, math_path).map_err(|error| BuildError::Emit {
            file: urdf.to_path_buf(),
            error,
        })?;
    Ok((model, source))
}

/// Writes `text` unless the file already holds it (keeps mtimes, and so rebuilds, quiet).
pub fn write_if_changed(path: &Path, text: &str) -> Result<(), BuildError> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return Ok(());
    }
    std::fs::write(path, text).map_err(|error| BuildError::Io {
        path: path.to_path_buf(),
        error,
    })
}

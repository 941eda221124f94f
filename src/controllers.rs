//! The VDC controllers of [`aerovdc_core::vdc`] on a built-in robot: the generated kernels
//! ([`generated`]) or their interpreted reference twins ([`reference()`]), with the robot's
//! configuration as found at run time ([`find_config`]), or the gains derived from the model
//! when it has none.

use crate::robots::RobotInfo;
use aerovdc_core::control::Dims;
use aerovdc_core::vdc::config::{Controller as Config, ControllerConfig, Scenario};
use aerovdc_core::vdc::defaults::default_config;
use aerovdc_core::vdc::{GeneratedKernels, KernelId, Vdc, VdcKernels};
use aerovdc_model::Model;
use aerovdc_sim::twins::{reference_kernel, Twin};
use anyhow::{anyhow, Context, Result};
use std::path::{Path, PathBuf};

/// Sizes of a built-in robot.
pub fn dims(info: &RobotInfo) -> Dims {
    Dims {
        n_arm: info.n_arm,
        n_rotors: info.n_rotors,
    }
}

/// The generated kernels of `info`.
pub fn generated_kernels(info: &RobotInfo) -> Result<GeneratedKernels> {
    GeneratedKernels::new(dims(info), |name| (info.kernel_fn)(name))
        .map_err(|k| anyhow!("robot {} has no generated kernel {k}", info.module))
}

/// The interpreted reference twins of the same kernels (for parity tests; they allocate).
pub struct ReferenceKernels<'m> {
    dims: Dims,
    twins: Vec<Twin<'m>>,
}

impl<'m> ReferenceKernels<'m> {
    pub fn new(model: &'m Model) -> Result<Self> {
        let twins = KernelId::ALL
            .iter()
            .map(|id| {
                reference_kernel(model, id.name())
                    .ok_or_else(|| anyhow!("no reference twin of {}", id.name()))
            })
            .collect::<Result<_>>()?;
        Ok(ReferenceKernels {
            dims: Dims {
                n_arm: model.n_arm(),
                n_rotors: model.n_rotors(),
            },
            twins,
        })
    }
}

impl VdcKernels for ReferenceKernels<'_> {
    fn dims(&self) -> Dims {
        self.dims
    }
    fn call(&self, id: KernelId, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> bool {
        (self.twins[id.index()])(inputs, outputs)
    }
}

/// Where a robot's controller configuration comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigSource {
    /// A file: `--config`, `$AEROVDC_CONFIG_DIR/NAME.toml`, `./robots/NAME.toml` or
    /// `NAME.toml` beside the URDF.
    File(PathBuf),
    /// The `robots/NAME.toml` of a built-in robot, compiled into the binary.
    BuiltIn { module: String, text: &'static str },
    /// None found: the gains the model gives by the rule of `aerovdc_core::vdc::defaults`.
    Defaults,
}

impl std::fmt::Display for ConfigSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConfigSource::File(p) => write!(f, "{}", p.display()),
            ConfigSource::BuiltIn { module, .. } => write!(f, "robots/{module}.toml (built in)"),
            ConfigSource::Defaults => write!(
                f,
                "the gains derived from the model (aerovdc_core::vdc::defaults; \
                 `aerovdc init-config` writes them as a file)"
            ),
        }
    }
}

/// The configuration of robot `module` (a URDF file stem), found at run time in this order:
///
/// 1. `explicit` (`--config FILE`);
/// 2. `$AEROVDC_CONFIG_DIR/MODULE.toml`;
/// 3. `robots/MODULE.toml` in the current directory;
/// 4. `MODULE.toml` beside the URDF (`urdf_dir`, for `--urdf`);
/// 5. the built-in robot's `robots/MODULE.toml`, compiled in;
/// 6. the gains derived from the model (`aerovdc_core::vdc::defaults`).
///
/// No path of the build machine is involved.
pub fn find_config(module: &str, urdf_dir: Option<&Path>, explicit: Option<&Path>) -> ConfigSource {
    if let Some(p) = explicit {
        return ConfigSource::File(p.to_path_buf());
    }
    let file = format!("{module}.toml");
    let mut candidates = Vec::new();
    if let Some(dir) = std::env::var_os("AEROVDC_CONFIG_DIR") {
        candidates.push(PathBuf::from(dir).join(&file));
    }
    candidates.push(Path::new("robots").join(&file));
    if let Some(dir) = urdf_dir {
        candidates.push(dir.join(&file));
    }
    if let Some(p) = candidates.into_iter().find(|p| p.is_file()) {
        return ConfigSource::File(p);
    }
    match crate::robots::CONFIGS.iter().find(|(m, _)| *m == module) {
        Some((m, text)) => ConfigSource::BuiltIn {
            module: m.to_string(),
            text,
        },
        None => ConfigSource::Defaults,
    }
}

/// The configuration of `source` for `model`, optionally with another scenario or rotor form,
/// validated.
pub fn load_config(
    source: &ConfigSource,
    model: &Model,
    scenario: Option<Scenario>,
    rotor_dynamics: Option<bool>,
) -> Result<Config> {
    load_config_with(source, model, scenario, rotor_dynamics, |_| Ok(()))
}

/// [`load_config`] with `edit` applied before the validation (a campaign's gains,
/// [`crate::variation::Variation::apply_to_config`]).
pub fn load_config_with(
    source: &ConfigSource,
    model: &Model,
    scenario: Option<Scenario>,
    rotor_dynamics: Option<bool>,
    edit: impl FnOnce(&mut ControllerConfig) -> Result<()>,
) -> Result<Config> {
    let mut c = match source {
        ConfigSource::File(path) => ControllerConfig::load(path).map_err(|e| anyhow!("{e}"))?,
        ConfigSource::BuiltIn { text, .. } => {
            ControllerConfig::parse(text, source.to_string()).map_err(|e| anyhow!("{e}"))?
        }
        ConfigSource::Defaults => default_config(
            model,
            scenario.unwrap_or(Scenario::I),
            rotor_dynamics.unwrap_or(false),
        ),
    };
    if let Some(s) = scenario {
        c.scenario = s;
    }
    if let Some(r) = rotor_dynamics {
        c.rotor_dynamics = r;
    }
    edit(&mut c)?;
    c.validate(model, source).map_err(|e| anyhow!("{e}"))
}

/// The configuration of a built-in robot (search order of [`find_config`]).
pub fn config(
    info: &RobotInfo,
    model: &Model,
    scenario: Option<Scenario>,
    rotor_dynamics: Option<bool>,
) -> Result<Config> {
    let source = find_config(info.module, None, None);
    load_config(&source, model, scenario, rotor_dynamics)
}

/// A VDC controller on the generated kernels of `info`, configured by `robots/NAME.toml`.
pub fn generated(
    info: &RobotInfo,
    model: &Model,
    scenario: Option<Scenario>,
    rotor_dynamics: Option<bool>,
) -> Result<Vdc<GeneratedKernels>> {
    generated_with(info, model, None, scenario, rotor_dynamics)
}

/// The same with another configuration file (`None`: `robots/NAME.toml`).
pub fn generated_with(
    info: &RobotInfo,
    model: &Model,
    config_file: Option<&Path>,
    scenario: Option<Scenario>,
    rotor_dynamics: Option<bool>,
) -> Result<Vdc<GeneratedKernels>> {
    let source = find_config(info.module, None, config_file);
    let c = load_config(&source, model, scenario, rotor_dynamics)?;
    Vdc::new(generated_kernels(info)?, model, &c).context("building the controller")
}

/// The same controller on the reference twins.
pub fn reference<'m>(
    info: &RobotInfo,
    model: &'m Model,
    scenario: Option<Scenario>,
    rotor_dynamics: Option<bool>,
) -> Result<Vdc<ReferenceKernels<'m>>> {
    let c = config(info, model, scenario, rotor_dynamics)?;
    Vdc::new(ReferenceKernels::new(model)?, model, &c).context("building the controller")
}

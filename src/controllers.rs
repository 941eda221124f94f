//! The VDC controllers of [`aerovdc_runtime::vdc`] on a built-in robot: the generated kernels
//! ([`generated`]) or their interpreted reference twins ([`reference`]), with the robot's
//! `robots/NAME.toml` configuration.

use crate::robots::RobotInfo;
use crate::twins::{reference_kernel, Twin};
use aerovdc_codegen::Model;
use aerovdc_runtime::control::Dims;
use aerovdc_runtime::vdc::config::{Controller as Config, ControllerConfig, Scenario};
use aerovdc_runtime::vdc::{GeneratedKernels, KernelId, Vdc, VdcKernels};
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

/// `robots/NAME.toml` beside the robot's URDF.
pub fn config_path(info: &RobotInfo) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(format!("{}.toml", info.module))
}

/// The robot's configuration, optionally with another scenario or rotor form, validated
/// against `model`.
pub fn config(
    info: &RobotInfo,
    model: &Model,
    scenario: Option<Scenario>,
    rotor_dynamics: Option<bool>,
) -> Result<Config> {
    config_from(&config_path(info), model, scenario, rotor_dynamics)
}

/// A configuration file (`robots/NAME.toml` format) for `model`, optionally with another scenario
/// or rotor form.
pub fn config_from(
    path: &Path,
    model: &Model,
    scenario: Option<Scenario>,
    rotor_dynamics: Option<bool>,
) -> Result<Config> {
    let mut c = ControllerConfig::load(path).map_err(|e| anyhow!("{e}"))?;
    if let Some(s) = scenario {
        c.scenario = s;
    }
    if let Some(r) = rotor_dynamics {
        c.rotor_dynamics = r;
    }
    c.validate(model, path).map_err(|e| anyhow!("{e}"))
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
    let path = config_file.map_or_else(|| config_path(info), Path::to_path_buf);
    let c = config_from(&path, model, scenario, rotor_dynamics)?;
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

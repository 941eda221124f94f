//! The robot `aerovdc sim` flies: compiled in (its generated kernels, for the plant and the
//! controller) or any URDF given on the command line, which runs on the interpreted reference
//! (`aerovdc_sim::reference` for the plant, the reference twins for the controller) without a
//! rebuild — correct, and about 100–200× slower per controller step (README, "Any URDF").

/// Calls `$f::<NJ, {NJ + 6}>(args)` for the joint count `$nj` in 5..=20 (n + m for an arm of
/// 1–8 joints on 4–12 rotors), `None` otherwise: the const sizes of the plant for a URDF that
/// is not compiled in.
macro_rules! with_joint_count {
    ($nj:expr, $f:ident $(, $arg:expr)* $(,)?) => {
        match $nj {
            5 => Some($f::<5, 11>($($arg),*)),
            6 => Some($f::<6, 12>($($arg),*)),
            7 => Some($f::<7, 13>($($arg),*)),
            8 => Some($f::<8, 14>($($arg),*)),
            9 => Some($f::<9, 15>($($arg),*)),
            10 => Some($f::<10, 16>($($arg),*)),
            11 => Some($f::<11, 17>($($arg),*)),
            12 => Some($f::<12, 18>($($arg),*)),
            13 => Some($f::<13, 19>($($arg),*)),
            14 => Some($f::<14, 20>($($arg),*)),
            15 => Some($f::<15, 21>($($arg),*)),
            16 => Some($f::<16, 22>($($arg),*)),
            17 => Some($f::<17, 23>($($arg),*)),
            18 => Some($f::<18, 24>($($arg),*)),
            19 => Some($f::<19, 25>($($arg),*)),
            20 => Some($f::<20, 26>($($arg),*)),
            _ => None,
        }
    };
}

use crate::controllers::{self, ConfigSource, ReferenceKernels};
use crate::robots::RobotInfo;
use aerovdc_core::vdc::config::{Controller as Config, Scenario};
use aerovdc_core::vdc::{Vdc, VdcKernels};
use aerovdc_model::Model;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// A compiled-in robot or a URDF.
#[derive(Clone, Copy, Debug)]
pub enum SimRobot {
    Compiled(&'static RobotInfo),
    /// The model of a URDF file (kept for the whole run: the reference twins borrow it).
    Interpreted {
        model: &'static Model,
        urdf: &'static Path,
    },
}

impl SimRobot {
    /// A URDF, loaded and validated.
    pub fn from_urdf(urdf: &Path) -> Result<Self> {
        let model = aerovdc_model::load_model(urdf)?;
        Ok(SimRobot::Interpreted {
            model: Box::leak(Box::new(model)),
            urdf: Box::leak(urdf.to_path_buf().into_boxed_path()),
        })
    }

    /// The module name (compiled in) or the URDF file stem.
    pub fn module(&self) -> String {
        match self {
            SimRobot::Compiled(info) => info.module.to_string(),
            SimRobot::Interpreted { urdf, .. } => urdf
                .file_stem()
                .map_or_else(|| "robot".into(), |s| s.to_string_lossy().into_owned()),
        }
    }

    pub fn model(&self) -> Result<Model> {
        match self {
            SimRobot::Compiled(info) => Ok(info.model()?),
            SimRobot::Interpreted { model, .. } => Ok((*model).clone()),
        }
    }

    /// Where its configuration comes from ([`controllers::find_config`]).
    pub fn config_source(&self, explicit: Option<&Path>) -> ConfigSource {
        let dir = match self {
            SimRobot::Compiled(_) => None,
            SimRobot::Interpreted { urdf, .. } => urdf.parent().map(PathBuf::from),
        };
        controllers::find_config(&self.module(), dir.as_deref(), explicit)
    }

    /// The kernels its controller runs on: generated, or the reference twins.
    pub fn kernels(&self) -> Result<Box<dyn VdcKernels>> {
        match self {
            SimRobot::Compiled(info) => Ok(Box::new(controllers::generated_kernels(info)?)),
            SimRobot::Interpreted { model, .. } => Ok(Box::new(ReferenceKernels::new(model)?)),
        }
    }

    /// A VDC controller on [`Self::kernels`].
    pub fn vdc(&self, model: &Model, config: &Config) -> Result<Vdc<Box<dyn VdcKernels>>> {
        Vdc::new(self.kernels()?, model, config).context("building the controller")
    }

    /// 𝓜 (3.37) at q = 0 (the PID's gain design).
    pub fn mass_matrix_at_zero(&self) -> nalgebra::DMatrix<f64> {
        match self {
            SimRobot::Compiled(info) => crate::fly::mass_matrix_at_zero(info),
            SimRobot::Interpreted { model, .. } => aerovdc_sim::reference::generalized_mass_matrix(
                model,
                &nalgebra::DVector::zeros(model.n_arm() + model.n_rotors()),
            ),
        }
    }

    /// The configuration for `model`, optionally with another scenario or rotor form.
    pub fn config(
        &self,
        model: &Model,
        explicit: Option<&Path>,
        scenario: Option<Scenario>,
        rotor_dynamics: Option<bool>,
    ) -> Result<(ConfigSource, Config)> {
        let source = self.config_source(explicit);
        let config = controllers::load_config(&source, model, scenario, rotor_dynamics)?;
        Ok((source, config))
    }

    /// [`Self::config`] with a campaign's gains and adaptation switch
    /// ([`crate::variation::Variation::apply_to_config`]).
    pub fn config_varied(
        &self,
        model: &Model,
        explicit: Option<&Path>,
        scenario: Option<Scenario>,
        rotor_dynamics: Option<bool>,
        var: &crate::variation::Variation,
    ) -> Result<(ConfigSource, Config)> {
        let source = self.config_source(explicit);
        let config =
            controllers::load_config_with(&source, model, scenario, rotor_dynamics, |c| {
                var.apply_to_config(c)
            })?;
        Ok((source, config))
    }
}

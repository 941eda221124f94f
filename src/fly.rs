//! `aerovdc fly` on a compiled-in robot: the [`FlightRobot`] of `aerovdc-flight` built from the
//! robot's generated kernels — its controller and the missions' end-effector kinematics. A
//! robot that is not compiled in cannot fly (no interpreted, allocating path on hardware).

use crate::robots::RobotInfo;
use aerovdc_core::control::Controller;
use aerovdc_core::ee_kinematics::kernel_ee_kinematics;
use aerovdc_core::pid::{PidController, PidLoopGains};
use aerovdc_core::vdc::config::Scenario;
use aerovdc_flight::FlightRobot;
use aerovdc_model::Model;
use anyhow::{anyhow, bail, Result};
use std::path::Path;

/// The controller `fly` is asked for: `None` the configuration's scenario, `"pid"` the PID
/// baseline with gains for estimated feedback, else a VDC scenario `I`..`IV`.
pub fn controller_for(
    info: &'static RobotInfo,
    model: &Model,
    controller: Option<&str>,
    config: Option<&Path>,
    rotor_dynamics: Option<bool>,
) -> Result<Box<dyn Controller>> {
    let scenario = match controller {
        None => None,
        Some("pid") | Some("PID") => {
            let gains = PidLoopGains::for_estimated_feedback(model, &mass_matrix_at_zero(info))
                .map_err(|e| anyhow!("PID: {e}"))?;
            return Ok(Box::new(
                PidController::new(model, gains).map_err(|e| anyhow!("PID: {e}"))?,
            ));
        }
        Some("I") => Some(Scenario::I),
        Some("II") => Some(Scenario::II),
        Some("III") => Some(Scenario::III),
        Some("IV") => Some(Scenario::IV),
        Some(s) => bail!("--scenario {s}: expected I, II, III, IV or pid"),
    };
    // The gains derived from the model are checked in the simulator with true-state feedback
    // only (tests/default_gains.rs): a real flight needs a configuration someone chose.
    if crate::controllers::find_config(info.module, None, config)
        == crate::controllers::ConfigSource::Defaults
    {
        bail!(
            "no configuration for {} (--config, $AEROVDC_CONFIG_DIR or ./robots/{}.toml): \
             `aerovdc init-config` writes the gains derived from the model (checked in \
             simulation with perfect feedback only) for you to review and pass with --config",
            info.module,
            info.module
        );
    }
    Ok(Box::new(crate::controllers::generated_with(
        info,
        model,
        config,
        scenario,
        rotor_dynamics,
    )?))
}

/// 𝓜 (3.37) at q = 0 by the generated `mass_matrix` kernel (the PID's gain design).
pub fn mass_matrix_at_zero(info: &RobotInfo) -> nalgebra::DMatrix<f64> {
    let nd = info.n_dof;
    let q = vec![0.0; info.n_arm + info.n_rotors];
    let mut m = vec![0.0; nd * nd];
    let ok = (info.kernel_fn)("mass_matrix").is_some_and(|f| f(&[&q], &mut [&mut m]));
    debug_assert!(ok, "every generated robot has mass_matrix");
    nalgebra::DMatrix::from_row_slice(nd, nd, &m)
}

/// The robot `fly` flies: everything on the generated kernels of `info`.
pub fn flight_robot(
    info: &'static RobotInfo,
    controller: Option<&str>,
    config: Option<&Path>,
    rotor_dynamics: Option<bool>,
) -> Result<FlightRobot> {
    let model = info.model()?;
    let controller = controller_for(info, &model, controller, config, rotor_dynamics)?;
    let ee = kernel_ee_kinematics(crate::controllers::generated_kernels(info)?);
    Ok(FlightRobot {
        name: info.module.to_string(),
        model,
        controller,
        ee,
        kernels: Box::new(crate::controllers::generated_kernels(info)?),
    })
}

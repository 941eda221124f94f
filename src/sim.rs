//! `aerovdc sim`: a built-in mission flown by a controller on the simulated plant (thesis §11.1),
//! with a CSV log, PNG plots mirroring the thesis figures, `summary.json` and a table of the
//! maximum errors beside the thesis' numbers.
//!
//! The plant is [`aerovdc_sim`] on the generated dynamics of the robot (or, for a URDF that is
//! not compiled in, on the interpreted reference): rotors as
//! spinning bodies, dc motors behind ESCs on a sagging battery, RK4 at ≥ 2 kHz behind the
//! controller's zero-order hold. The actuation stage is the flight runtime's:
//!
//! - a base-wrench controller (VDC without rotor dynamics, PID) → thrusts by the allocator of
//!   [`aerovdc_core::actuation`] → rotor speeds → a speed-controlled ESC (the drag torque of
//!   the target speed plus a 10 ms speed loop, through the motor model (A.8)–(A.10) at the
//!   measured battery voltage). With the open-loop steady-state map (A.12)–(A.13) instead, the
//!   rotors' ≈ 75 ms spin-up lag (rotor inertia against the motor's back-EMF damping) is left to
//!   controllers that assume the thrust is applied at once;
//! - a rotor-torque controller (VDC, Ch. 8) → PWM from the motor model (A.8)–(A.10) at the
//!   measured rotor speed.

use crate::controllers::ConfigSource;
use crate::plot::{self, Figure, Panel, Series};
use crate::robots::RobotInfo;
pub use crate::sim_robot::SimRobot;
use crate::thesis_figures::{self, ThesisFigures};
use crate::variation::Variation;
use aerovdc_core::control::{Actuation, Controller, Measured, MAX_ARM, MAX_ROTORS};
use aerovdc_core::land_detector::LandDetectorConfig;
use aerovdc_core::pid::PidController;
use aerovdc_core::pid::PidLoopGains;
use aerovdc_core::vdc::config::Scenario;
use aerovdc_core::vdc::{KernelId, VdcKernels};
use aerovdc_log::{Kinematics, Layout, LogFormat, Row, SCHEMA_VERSION};
use aerovdc_model::Model;
use aerovdc_sim::touchdown::STOP_PULSE_US;
use aerovdc_sim::{
    ClosedLoop, EstimatorConfig, Feedback, LoopRecord, Plant, PlantConfig, SensorConfig, Simulator,
};
use aerovdc_sim::{ReferenceRobot, Robot, RotorDrive, TouchdownMonitor};
use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Which controller flies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerChoice {
    Vdc(Scenario),
    /// The decoupled per-DOF PID of §11.1.2.
    Pid,
}

impl ControllerChoice {
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "I" => ControllerChoice::Vdc(Scenario::I),
            "II" => ControllerChoice::Vdc(Scenario::II),
            "III" => ControllerChoice::Vdc(Scenario::III),
            "IV" => ControllerChoice::Vdc(Scenario::IV),
            "pid" | "PID" => ControllerChoice::Pid,
            _ => return None,
        })
    }
}

/// What to simulate.
#[derive(Clone, Debug)]
pub struct SimOptions {
    pub robot: String,
    /// Default: `thesis-11.1` for a 2-joint arm, `thesis-11.2-I` otherwise.
    pub mission: Option<String>,
    /// Default: the scenario of `robots/NAME.toml`.
    pub controller: Option<ControllerChoice>,
    /// Default: `rotor_dynamics` of `robots/NAME.toml`.
    pub rotor_dynamics: Option<bool>,
    /// A controller configuration instead of `robots/NAME.toml`.
    pub config: Option<PathBuf>,
    /// What the controller is fed.
    pub sensors: Sensors,
    /// How the ESCs of a base-wrench controller turn thrusts into rotor speeds.
    pub esc: EscMode,
    /// The seed of the sensor noise (`SensorConfig::seed`).
    pub seed: u64,
    /// Which log files (`docs/logs.md`).
    pub log: LogFormat,
    pub out: PathBuf,
    pub progress: bool,
}

impl SimOptions {
    /// `robot`'s default mission and controller on perfect sensors, seed 1, `log.csv` in `out`,
    /// no progress bar; change fields with `SimOptions { field, ..SimOptions::new(robot, out) }`.
    pub fn new(robot: impl Into<String>, out: impl Into<PathBuf>) -> Self {
        SimOptions {
            robot: robot.into(),
            mission: None,
            controller: None,
            rotor_dynamics: None,
            config: None,
            sensors: Sensors::Perfect,
            esc: EscMode::SpeedLoop,
            seed: 1,
            log: LogFormat::Csv,
            out: out.into(),
            progress: false,
        }
    }
}

/// The feedback of a simulated flight.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Sensors {
    /// The true state, every control cycle.
    #[default]
    Perfect,
    /// The sensors of Ch. 10 at their rates (mocap 120 Hz, IMU 340 Hz, 5000-count encoders at
    /// 200 Hz) without noise, with the latencies of `fly`'s links (`SensorConfig::links`), and the
    /// velocity estimator: what `fly` gets from `aerovdc hil`.
    Sampled,
    /// As `sampled`, with the noise and latency of Ch. 10.
    Noisy,
}

/// The rotor drive (module doc), [`aerovdc_sim::EscMode`] with the CLI's names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum EscMode {
    /// The speed loop of `runtime::actuation::speed_loop` on the true rotor speeds (a
    /// speed-controlled ESC).
    #[default]
    SpeedLoop,
    /// As `aerovdc fly` drives an ESC over MSP, which returns no speed: the same loop on the
    /// model-based speed estimate advanced with the pulses sent, in whole microseconds.
    Observer,
    /// The open-loop steady-state map (A.12)–(A.13) at the measured battery voltage, in whole
    /// microseconds: the rotors follow with their ≈ 75 ms spin-up lag.
    OpenLoop,
}

/// Maximum absolute errors over a time window (`summary.json`).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Errors {
    pub altitude_m: f64,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
    pub joints_rad: Vec<f64>,
    /// |ᴵP_ee − ᴵP_ee^(d)|, the end-effector reference being the forward kinematics of the
    /// desired base and joint motion.
    pub ee_position_m: f64,
    /// |(x, y) − (x, y)^(d)| of the base.
    pub base_xy_drift_m: f64,
    /// |ᴵP_ee − ᴵP_ee^(d)| per inertial axis X, Y, Z (§11.2.3 reports X and Z, Fig. 11.27).
    pub ee_xyz_m: [f64; 3],
    /// |x − x^(d)|, |y − y^(d)| of the base (§11.2.3's "UAV position error in the X
    /// direction", Fig. 11.28).
    pub base_xy_m: [f64; 2],
}

/// The absolute errors of one record (the fields of [`Errors`], fixed-size: a record allocates
/// nothing).
#[derive(Clone, Copy, Debug)]
struct ErrorSample {
    altitude_m: f64,
    roll_rad: f64,
    pitch_rad: f64,
    yaw_rad: f64,
    /// The first n entries are the joints'.
    joints_rad: [f64; MAX_ARM],
    ee_position_m: f64,
    base_xy_drift_m: f64,
    ee_xyz_m: [f64; 3],
    base_xy_m: [f64; 2],
}

impl Errors {
    /// The maxima so far and `e`'s (`self.joints_rad` holds the n joints).
    fn update(&mut self, e: &ErrorSample) {
        let max = |a: &mut f64, b: f64| *a = a.max(b);
        max(&mut self.altitude_m, e.altitude_m);
        max(&mut self.roll_rad, e.roll_rad);
        max(&mut self.pitch_rad, e.pitch_rad);
        max(&mut self.yaw_rad, e.yaw_rad);
        max(&mut self.ee_position_m, e.ee_position_m);
        max(&mut self.base_xy_drift_m, e.base_xy_drift_m);
        for (a, b) in self.ee_xyz_m.iter_mut().zip(e.ee_xyz_m) {
            max(a, b);
        }
        for (a, b) in self.base_xy_m.iter_mut().zip(e.base_xy_m) {
            max(a, b);
        }
        for (a, b) in self.joints_rad.iter_mut().zip(&e.joints_rad) {
            max(a, *b);
        }
    }
}

/// One mission phase of `summary.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Phase {
    pub name: String,
    pub start_s: f64,
    pub end_s: f64,
    pub max_abs_error: Errors,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    /// The log schema of `log.csv` / `log.mcap` (`docs/logs.md`).
    pub schema_version: u32,
    /// The version of aerovdc that ran.
    pub version: String,
    /// The seed of the sensor noise.
    pub seed: u64,
    pub log: LogFormat,
    pub robot: String,
    pub mission: String,
    pub controller: String,
    pub rotor_dynamics: bool,
    pub sensors: Sensors,
    pub esc: EscMode,
    pub control_rate_hz: f64,
    pub duration_s: f64,
    /// Simulated time actually flown (less than `duration_s` when the run diverged).
    pub flown_s: f64,
    pub diverged: bool,
    /// Why the run stopped early, when it did.
    pub failure: Option<String>,
    pub max_abs_error: Errors,
    pub phases: Vec<Phase>,
    /// Take-off, touchdown and disarm of a mission that starts on the ground (absent for the
    /// missions that start in hover).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundReport>,
    /// The quantities of Figs. 11.6–11.7 in their own time windows ([`crate::thesis_figures`]),
    /// for `thesis-11.1` runs that reached 8 s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thesis_figures: Option<ThesisFigures>,
    /// What ran, to run it again: the robot, the mission and the controller configuration.
    pub run: RunRecord,
}

/// The inputs of a run (`summary.json`'s `run`).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct RunRecord {
    /// The robot's URDF (as given), its sizes and mass.
    pub robot_urdf: String,
    pub n_arm: usize,
    pub n_rotors: usize,
    pub mass_kg: f64,
    /// The mission as asked (a built-in name or a file), with the file's text.
    pub mission_arg: String,
    pub mission_file: Option<String>,
    pub mission_duration_s: f64,
    /// Where the controller configuration came from, and the configuration in effect as TOML.
    pub config_source: String,
    pub config_toml: String,
}

/// The ground part of `summary.json` ([`aerovdc_sim::touchdown`]); times in s.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct GroundReport {
    /// `collision` (the base's URDF collision geometry) or `default-skids`.
    pub gear: String,
    /// The contact points in B0 (m).
    pub gear_points: Vec<[f64; 3]>,
    pub takeoff_s: Option<f64>,
    pub touchdown_s: Option<f64>,
    /// Vertical speed at the touchdown (m/s, negative down).
    pub touchdown_speed_m_s: Option<f64>,
    pub landing_start_s: f64,
    pub ground_contact_s: Option<f64>,
    pub maybe_landed_s: Option<f64>,
    pub landed_s: Option<f64>,
    pub disarm_s: Option<f64>,
    /// The detector said Landed while the gear was in the air.
    pub landed_in_air: bool,
    /// Smallest rotor pulse while airborne and armed (µs); the ESC's threshold is 1007.9 µs.
    pub min_airborne_pulse_us: f64,
    /// Smallest commanded collective thrust / hover while airborne and armed.
    pub min_airborne_thrust_fraction: f64,
    /// Largest rotor pulse after the disarm (µs).
    pub max_pulse_after_disarm_us: f64,
    /// Base height above its resting height at the end (m).
    pub final_height_m: f64,
}

/// The phases of a built-in mission (their §11 stages): (name, start, end).
pub fn phases_of(mission: &str, duration: f64) -> Vec<(String, f64, f64)> {
    let whole = [0.0, duration];
    let cuts: &[f64] = match mission {
        "thesis-11.1" => &[0.0, 4.0, 6.0, 8.0, 10.0],
        "generic" => &aerovdc_core::generic_mission::PHASES,
        "thesis-11.2-I" | "thesis-11.2-IV" => &[0.0, 5.0, 10.0, 15.0, 20.0],
        // Fig. 11.32's stages: approach, up the line, hold the end point, hover, down, home.
        "thesis-11.2-IV-line" => &[0.0, 4.0, 10.0, 12.0, 15.0, 20.0, 24.0],
        // Fig. 11.33's: approach, yaw to 45°, hold, yaw back, home.
        "thesis-11.2-IV-yaw" => &[0.0, 5.0, 12.0, 15.0, 20.0, 24.0],
        // A mission file: one phase.
        _ => &whole,
    };
    cuts.windows(2)
        .filter(|w| w[0] < duration)
        .map(|w| (format!("{}-{} s", w[0], w[1]), w[0], w[1].min(duration)))
        .collect()
}

/// Everything logged per control cycle, for the CSV and the plots.
#[derive(Clone, Debug, Default)]
struct Trace {
    t: Vec<f64>,
    /// [z, roll, pitch, yaw] actual and desired.
    base: Vec<[f64; 4]>,
    base_d: Vec<[f64; 4]>,
    xy: Vec<[f64; 2]>,
    xy_d: Vec<[f64; 2]>,
    joints: Vec<[f64; MAX_ARM]>,
    joints_d: Vec<[f64; MAX_ARM]>,
    ee: Vec<[f64; 3]>,
    ee_d: Vec<[f64; 3]>,
    joint_torques: Vec<[f64; MAX_ARM]>,
    rotor_torques: Vec<[f64; MAX_ROTORS]>,
    rotor_speeds: Vec<[f64; MAX_ROTORS]>,
    thrust_cmd: Vec<f64>,
    battery_v: Vec<f64>,
    errors: Vec<ErrorSample>,
    /// Ground missions: [gear height above the ground, land state 0–3, armed, thrust/hover].
    ground: Vec<[f64; 4]>,
}

impl Trace {
    /// Room for `records` records, so that a run never reallocates (nor copies) its trace.
    fn with_capacity(records: usize) -> Self {
        fn v<T>(records: usize) -> Vec<T> {
            Vec::with_capacity(records.min(1 << 20))
        }
        Trace {
            t: v(records),
            base: v(records),
            base_d: v(records),
            xy: v(records),
            xy_d: v(records),
            joints: v(records),
            joints_d: v(records),
            ee: v(records),
            ee_d: v(records),
            joint_torques: v(records),
            rotor_torques: v(records),
            rotor_speeds: v(records),
            thrust_cmd: v(records),
            battery_v: v(records),
            errors: v(records),
            ground: Vec::new(),
        }
    }
}

fn wrap(x: f64) -> f64 {
    aerovdc_core::vdc::task::wrap(x)
}

/// End-effector position of a measurement through the `end_effector` kernel.
fn ee_position(kernels: &dyn VdcKernels, m: &Measured) -> Result<[f64; 3]> {
    let dims = kernels.dims();
    let nl = dims.n_lumped();
    let nj = dims.n_arm + dims.n_rotors;
    let (mut p, mut r) = ([0.0; 3], [0.0; 9]);
    let (mut j, mut jd) = ([0.0; 6 * (6 + MAX_ARM)], [0.0; 6 * (6 + MAX_ARM)]);
    if !kernels.call(
        KernelId::EndEffector,
        &[&m.position, &m.euler, &m.joints[..nj], &m.velocity[..nl]],
        &mut [&mut p, &mut r, &mut j[..6 * nl], &mut jd[..6 * nl]],
    ) {
        bail!("end_effector refused its inputs");
    }
    Ok(p)
}

/// The ground of `robot` for the arm in `arm_pose` (`aerovdc_sim::ground`: the gear from the
/// base's URDF collision geometry or the default skids, clear of the arm), placed so that a
/// level B0 rests at ᴵz = 0.
pub fn ground_for(
    robot: &SimRobot,
    model: &Model,
    arm_pose: &[f64],
) -> Result<aerovdc_sim::Ground> {
    let text = match robot {
        SimRobot::Compiled(info) => info.urdf.to_string(),
        SimRobot::Interpreted { urdf, .. } => {
            std::fs::read_to_string(urdf).with_context(|| format!("reading {}", urdf.display()))?
        }
    };
    let shapes = aerovdc_model::urdf::collision::base_collisions(&text, model)
        .map_err(|e| anyhow!("{}: collision geometry: {e}", robot.module()))?;
    aerovdc_sim::Ground::for_model(model, arm_pose, &shapes)
        .and_then(|g| g.placed_under(0.0, model.total_mass()))
        .map_err(|e| anyhow!("ground: {e}"))
}

/// Runs the simulation of a built-in robot and writes the outputs into `opts.out`.
pub fn run(info: &'static RobotInfo, opts: &SimOptions) -> Result<Summary> {
    run_on(SimRobot::Compiled(info), opts)
}

/// Runs the simulation of a compiled-in robot or a URDF and writes the outputs into `opts.out`.
pub fn run_on(robot: SimRobot, opts: &SimOptions) -> Result<Summary> {
    run_varied(robot, opts, &Variation::default(), true)
}

/// [`run_on`] with what a campaign varies ([`crate::variation`]); `artifacts`: write `log.csv`,
/// the plots and `summary.json` into `opts.out` (a campaign keeps only the [`Summary`]).
pub fn run_varied(
    robot: SimRobot,
    opts: &SimOptions,
    var: &Variation,
    artifacts: bool,
) -> Result<Summary> {
    let v = (var, artifacts);
    match robot {
        SimRobot::Compiled(info) => with_robot!(info.module, run_compiled, robot, opts, v)
            .ok_or_else(|| anyhow!("robot {} is not compiled in", info.module))?,
        SimRobot::Interpreted { model, .. } => {
            let nj = model.n_arm() + model.n_rotors();
            with_joint_count!(nj, run_interpreted, robot, model, opts, v).ok_or_else(|| {
                anyhow!(
                    "{}: {nj} joints (arm + rotors); the interpreted path supports 5 to 20",
                    robot.module()
                )
            })?
        }
    }
}

fn run_compiled<R: Robot<NJ, ND> + Default, const NJ: usize, const ND: usize>(
    robot: SimRobot,
    opts: &SimOptions,
    v: (&Variation, bool),
) -> Result<Summary> {
    run_robot::<R, NJ, ND>(R::default(), robot, opts, v)
}

fn run_interpreted<const NJ: usize, const ND: usize>(
    robot: SimRobot,
    model: &Model,
    opts: &SimOptions,
    v: (&Variation, bool),
) -> Result<Summary> {
    let plant_robot = ReferenceRobot::<NJ, ND>::new(model.clone())?;
    run_robot::<ReferenceRobot<NJ, ND>, NJ, ND>(plant_robot, robot, opts, v)
}

fn run_robot<R: Robot<NJ, ND>, const NJ: usize, const ND: usize>(
    plant_robot: R,
    robot: SimRobot,
    opts: &SimOptions,
    (var, artifacts): (&Variation, bool),
) -> Result<Summary> {
    // The plant's (true) model, and the controller's (crate::variation: perturbed by a campaign).
    let model = robot.model()?;
    var.model_errors.validate()?;
    let ctrl_model = var.model_errors.apply(&model);
    let module = robot.module();
    let ee_kernels = robot.kernels()?;
    let sc = match opts.controller {
        Some(ControllerChoice::Vdc(sc)) => Some(sc),
        _ => None,
    };
    let (config_source, config) = robot.config_varied(
        &ctrl_model,
        opts.config.as_deref(),
        sc,
        opts.rotor_dynamics,
        var,
    )?;
    if artifacts {
        eprintln!("controller configuration: {config_source}");
    }
    // The thesis missions for the robots configured for them, else the generic one.
    let mission_name =
        opts.mission
            .clone()
            .unwrap_or_else(|| match (&config_source, model.n_arm()) {
                (ConfigSource::Defaults, _) => "generic".into(),
                (_, 2) => "thesis-11.1".into(),
                _ => "thesis-11.2-I".into(),
            });
    let mission = aerovdc_sim::mission(&mission_name, &model, [0.0; 3])
        .map_err(|e| anyhow!("mission {mission_name} on {module}: {e}"))?;
    // `AEROVDC_DENSE_FD=1`: the simulator as it was before the generated forward dynamics (the
    // dense Cholesky solve of (3.36), the interpreted kinematics of the held object and of the
    // mission's end-effector references), to compare the two (`benches/sim_speed.rs`).
    let as_before = std::env::var_os("AEROVDC_DENSE_FD").is_some_and(|v| v == "1");
    // A compiled robot's end-effector references come from its generated `end_effector` kernel,
    // as in `fly` (the interpreted reference allocates at every control cycle).
    let mission = match &robot {
        SimRobot::Compiled(info) if !as_before => {
            mission.with_ee_kinematics(aerovdc_core::ee_kinematics::kernel_ee_kinematics(
                crate::controllers::generated_kernels(info)?,
            ))
        }
        _ => mission,
    };
    let mission = match var.payload_kg {
        None => mission,
        Some(kg) => mission
            .with_object_mass(kg)
            .map_err(|e| anyhow!("payload: {e}"))?,
    };
    let mission = match var.payload_radius_m {
        None => mission,
        Some(r) => mission
            .with_object_radius(r)
            .map_err(|e| anyhow!("payload: {e}"))?,
    };
    // A mission file's own name from here on.
    let mission_name = mission.name().to_string();
    let choice = opts
        .controller
        .unwrap_or(ControllerChoice::Vdc(config.config.scenario));
    // §11.2.3: `[end_effector]` waypoints are task-space references; a controller without
    // end-effector rows would ignore them, so such a mission is refused for it.
    let controls_ee = matches!(
        choice,
        ControllerChoice::Vdc(Scenario::II) | ControllerChoice::Vdc(Scenario::IV)
    );
    if mission.ee_waypoints().is_some() {
        if !controls_ee {
            bail!(
                "{mission_name} gives [end_effector] waypoints, task-space references that only \
                 VDC Scenarios II and IV track (their end-effector rows, §7, §11.2.3); {} has no \
                 end-effector rows and would ignore them. Fly --scenario IV (or II)",
                match choice {
                    ControllerChoice::Vdc(sc) => format!("VDC Scenario {sc:?}"),
                    ControllerChoice::Pid => "the PID".to_string(),
                }
            );
        }
        let problem = aerovdc_core::reach::end_effector_waypoints_problem(&model, &mission, 1e-2)
            .map_err(|e| anyhow!("mission {mission_name}: {e}"))?;
        if let Some(p) = problem {
            bail!("{mission_name} cannot be flown on {module}: {p} (aerovdc_core::reach)");
        }
    }
    if choice == ControllerChoice::Vdc(Scenario::IV) {
        if let Some(o) = aerovdc_core::reach::scenario_iv_out_of_reach(&model, &mission, 1e-3) {
            bail!(
                "Scenario IV cannot fly {mission_name} on {module}: its base's X–Y motion is \
                 dependent, and the mission's roll/pitch schedule accelerates it by g·tan(tilt) \
                 away from the held end-effector, {:.2} m by t = {:.2} s, more than twice the \
                 arm's reach of {:.2} m (aerovdc_core::reach). Fly Scenario I or II on it, or a \
                 mission without the tilt",
                o.drift_m,
                o.t,
                o.reach_m
            );
        }
    }
    // A mission from the ground flies VDC in its lumped form unless told otherwise: the
    // rotor-dynamics controllers of Ch. 8 integrate the required rotor speeds from the measured
    // ones and neither spin a rotor up from rest nor idle it on the ground.
    let on_ground = mission.ground_phases().is_some();
    let rotor_dynamics_choice = match opts.rotor_dynamics {
        None if on_ground => Some(false),
        Some(true) if on_ground => {
            eprintln!(
                "warning: {mission_name} starts on the ground; the rotor-dynamics VDC does not \
                 spin the rotors up from rest"
            );
            Some(true)
        }
        other => other,
    };
    let rate = config.config.control_rate_hz;
    let mut config_toml = aerovdc_core::vdc::defaults::to_commented_toml(&config.config, &model);
    let mut controller: Box<dyn Controller> = match choice {
        ControllerChoice::Vdc(sc) => {
            let (_, config) = robot.config_varied(
                &ctrl_model,
                opts.config.as_deref(),
                Some(sc),
                rotor_dynamics_choice,
                var,
            )?;
            config_toml =
                aerovdc_core::vdc::defaults::to_commented_toml(&config.config, &ctrl_model);
            Box::new(robot.vdc(&ctrl_model, &config)?)
        }
        ControllerChoice::Pid => {
            let m0 = if var.model_errors.is_exact() {
                robot.mass_matrix_at_zero()
            } else {
                aerovdc_sim::reference::generalized_mass_matrix(
                    &ctrl_model,
                    &nalgebra::DVector::zeros(model.n_arm() + model.n_rotors()),
                )
            };
            let gains = if opts.sensors != Sensors::Perfect {
                PidLoopGains::for_estimated_feedback(&ctrl_model, &m0)
            } else {
                PidLoopGains::from_model(&ctrl_model, &m0)
            }
            .map_err(|e| anyhow!("PID: {e}"))?;
            Box::new(PidController::new(&ctrl_model, gains).map_err(|e| anyhow!("PID: {e}"))?)
        }
    };
    let mission = mission.with_level_ee_reference(!controller.tracks_roll_pitch());
    let rotor_dynamics = controller.actuation() == Actuation::RotorTorques;
    let controller_name = controller.name().to_string();

    let d0 = mission
        .desired(0.0)
        .map_err(|e| anyhow!("mission {mission_name}: {e}"))?;
    let mut plant_cfg = PlantConfig {
        dense_mass_solve: as_before,
        ..PlantConfig::default()
    };
    if let Some(soc) = var.battery_soc {
        plant_cfg.battery.initial_soc = soc;
    }
    // A mission that starts on the ground gets one, under B0 resting at z = 0 with the arm in
    // its start pose (aerovdc_sim::ground).
    let ground_phases = mission.ground_phases();
    if ground_phases.is_some() {
        plant_cfg.ground = Some(ground_for(&robot, &model, &d0.joints[..model.n_arm()])?);
    }
    let plant =
        Plant::new(plant_robot, model.clone(), plant_cfg).map_err(|e| anyhow!("plant: {e}"))?;
    let mut s0 = plant.hover_state([0.0; 3]);
    // The arm starts where the mission's references start.
    s0.joints[..model.n_arm()].copy_from_slice(&d0.joints[..model.n_arm()]);
    // On the ground the motors are off, the rotors at rest; in hover they start ...
    if ground_phases.is_none() {
        // ... with the rotors trimmed for a level hover in that pose (equal thrusts are one only
        // when the centre of mass is on the thrust axis).
        let trim = aerovdc_sim::trim::trimmed_rotor_speeds(&model, &d0.joints[..model.n_arm()])
            .map_err(|e| anyhow!("{e}"))?;
        s0.velocity[6 + model.n_arm()..6 + model.n_arm() + model.n_rotors()].copy_from_slice(&trim);
    }
    let mut sim = Simulator::new(plant, s0).map_err(|e| anyhow!("simulator: {e}"))?;
    let sensor_cfg = match opts.sensors {
        Sensors::Perfect => None,
        Sensors::Sampled => Some(SensorConfig::links()),
        Sensors::Noisy => Some(SensorConfig::thesis_noisy()),
    }
    .map(|c| SensorConfig {
        seed: opts.seed,
        ..c
    });
    let mut feedback = match sensor_cfg {
        Some(cfg) => Feedback::estimated(
            cfg,
            EstimatorConfig::default(),
            model.n_arm(),
            model.n_rotors(),
            &s0,
        )
        .map_err(|e| anyhow!("sensors: {e}"))?,
        None => Feedback::Perfect,
    };
    let mut actuate = aerovdc_sim::esc_drive(&ctrl_model, plant_cfg, opts.esc.into(), 1.0 / rate)
        .map_err(|e| anyhow!("actuation: {e}"))?;
    // Landing: the land detector on what the controller sees, the disarm after Landed.
    let monitor = match ground_phases {
        Some(g) => Some(std::cell::RefCell::new(
            TouchdownMonitor::new(
                &ctrl_model,
                LandDetectorConfig::default(),
                1.0 / rate,
                g.landing.map_or(f64::INFINITY, |l| l.start),
            )
            .ok_or_else(|| anyhow!("land detector"))?,
        )),
        None => None,
    };
    let ground = plant_cfg.ground;
    let closed = ClosedLoop {
        control_rate_hz: rate,
        duration: mission.duration(),
    };
    let steps = (closed.duration * rate).round() as u64;
    let bar = if opts.progress {
        indicatif::ProgressBar::new(steps).with_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {msg} [{bar:30}] {pos}/{len} cycles ({eta})",
            )
            .expect("a valid template"),
        )
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_message(format!("{mission_name} · {controller_name}"));

    let mut trace = Trace::with_capacity(steps as usize + 2);
    let mut log_error: Option<anyhow::Error> = None;
    let n = model.n_arm();
    let m = model.n_rotors();
    if artifacts {
        std::fs::create_dir_all(&opts.out)
            .with_context(|| format!("creating {}", opts.out.display()))?;
    }
    let about = BTreeMap::from([
        ("schema_version".to_string(), SCHEMA_VERSION.to_string()),
        ("command".to_string(), "sim".to_string()),
        ("robot".to_string(), module.clone()),
        ("mission".to_string(), mission_name.clone()),
        ("controller".to_string(), controller_name.clone()),
        ("seed".to_string(), opts.seed.to_string()),
        ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
    ]);
    // A campaign's runs (`artifacts` off) keep only their summary.
    let mut logs = if artifacts {
        Some(crate::sim_log::SimLogs::create(
            &opts.out,
            opts.log,
            Layout::new(n, m),
            Kinematics::new(&model, robot.kernels()?, controller.actuation())
                .map_err(|e| anyhow!("log kinematics: {e}"))?,
            about,
        )?)
    } else {
        None
    };
    let mut cycle = 0u64;
    let mut record = |r: &LoopRecord| {
        if log_error.is_some() {
            return;
        }
        if let Err(e) = push(&mut trace, ee_kernels.as_ref(), r, n, m) {
            log_error = Some(e);
        }
        let state = match &monitor {
            Some(mon) if mon.borrow().disarmed() => LANDED,
            _ => FLYING,
        };
        if let Some(Err(e)) = logs
            .as_mut()
            .map(|l| l.write(log_row(r, cycle, state, n, m)))
        {
            log_error = Some(e);
        }
        cycle += 1;
        if let (Some(mon), Some(g)) = (&monitor, &ground) {
            let x = &r.truth;
            let rot = aerovdc_model::rotation_zyx(x.euler[0], x.euler[1], x.euler[2]);
            let contact = g.contact(&x.position, &rot, &x.velocity[..6]);
            let vz = (rot * nalgebra::Vector3::new(x.velocity[0], x.velocity[1], x.velocity[2])).z;
            let pulses = match &r.input.rotors {
                RotorDrive::Pwm(p) => p[..m].to_vec(),
                RotorDrive::Torque(_) => vec![],
            };
            let mut mon = mon.borrow_mut();
            mon.observe(r.t, &contact, vz, &pulses);
            trace.ground.push([
                g.gear_height(x.position, x.euler),
                mon.state() as u8 as f64,
                f64::from(u8::from(!mon.disarmed())),
                mon.thrust_fraction(),
            ]);
        }
        bar.inc(1);
    };
    // Without files nothing reads the energy diagnostics (log columns only).
    controller.set_diagnostics(artifacts);
    let result = closed.run(
        &mut sim,
        controller.as_mut(),
        &mission,
        &mut feedback,
        |cmd, meas, v| {
            let mut input = actuate(cmd, meas, v)?;
            if let Some(mon) = &monitor {
                if !mon.borrow_mut().gate(cmd, meas) {
                    if let RotorDrive::Pwm(p) = &mut input.rotors {
                        p.iter_mut().for_each(|x| *x = STOP_PULSE_US);
                    }
                }
            }
            Ok(input)
        },
        &mut record,
    );
    bar.finish_and_clear();
    if let Some(e) = log_error {
        return Err(e);
    }
    if let Some(logs) = logs {
        logs.finish()?;
    }
    let failure = match &result {
        Ok(()) => None,
        Err(e) => Some(e.to_string()),
    };
    let flown = trace.t.last().copied().unwrap_or(0.0);
    // Diverged: the run stopped, or the controlled attitude or altitude was lost (an
    // uncontrolled base drift of Scenario I or the PID is a result, not a divergence).
    let diverged = failure.is_some()
        || trace.errors.iter().any(|e| {
            !(e.altitude_m < 1.0
                && e.roll_rad.max(e.pitch_rad) < 1.0
                && e.ee_position_m.is_finite())
        });

    let mut total = Errors {
        joints_rad: vec![0.0; n],
        ..Default::default()
    };
    let mut phases: Vec<Phase> = phases_of(&mission_name, closed.duration)
        .into_iter()
        .map(|(name, a, b)| Phase {
            name,
            start_s: a,
            end_s: b,
            max_abs_error: Errors {
                joints_rad: vec![0.0; n],
                ..Default::default()
            },
        })
        .collect();
    for (t, e) in trace.t.iter().zip(&trace.errors) {
        total.update(e);
        for p in phases.iter_mut() {
            if *t >= p.start_s && *t <= p.end_s {
                p.max_abs_error.update(e);
            }
        }
    }
    let ground_report = match (&monitor, &ground, ground_phases) {
        (Some(mon), Some(g), Some(gp)) => {
            let e = mon.borrow().events();
            let s = sim.state();
            Some(GroundReport {
                gear: match g.source() {
                    aerovdc_sim::GearSource::Collision => "collision".into(),
                    aerovdc_sim::GearSource::DefaultSkids => "default-skids".into(),
                },
                gear_points: g.points().to_vec(),
                takeoff_s: e.takeoff,
                touchdown_s: e.touchdown,
                touchdown_speed_m_s: e.touchdown_speed,
                landing_start_s: gp.landing.map_or(f64::INFINITY, |l| l.start),
                ground_contact_s: e.ground_contact,
                maybe_landed_s: e.maybe_landed,
                landed_s: e.landed,
                disarm_s: e.disarm,
                landed_in_air: e.landed_in_air,
                min_airborne_pulse_us: e.min_airborne_pulse_us,
                min_airborne_thrust_fraction: e.min_airborne_thrust_fraction,
                max_pulse_after_disarm_us: e.max_pulse_after_disarm_us,
                final_height_m: s.position[2] - gp.start,
            })
        }
        _ => None,
    };
    let mission_arg = opts.mission.clone().unwrap_or_else(|| mission_name.clone());
    let run = RunRecord {
        robot_urdf: model.source.clone(),
        n_arm: n,
        n_rotors: m,
        mass_kg: model.total_mass(),
        mission_file: std::fs::read_to_string(&mission_arg).ok(),
        mission_arg,
        mission_duration_s: closed.duration,
        config_source: config_source.to_string(),
        config_toml,
    };
    let summary = Summary {
        schema_version: SCHEMA_VERSION,
        version: env!("CARGO_PKG_VERSION").to_string(),
        seed: opts.seed,
        log: opts.log,
        run,
        robot: module.clone(),
        mission: mission_name.clone(),
        controller: controller_name,
        rotor_dynamics,
        sensors: opts.sensors,
        esc: opts.esc,
        control_rate_hz: rate,
        duration_s: closed.duration,
        flown_s: flown,
        diverged,
        failure,
        max_abs_error: total,
        phases,
        ground: ground_report,
        thesis_figures: (mission_name == "thesis-11.1" && !diverged)
            .then(|| {
                thesis_figures::measure(&thesis_figures::Samples {
                    t: &trace.t,
                    base_xy: &trace.xy,
                    ee: &trace.ee,
                    ee_d: &trace.ee_d,
                })
            })
            .flatten(),
    };
    if !artifacts {
        return Ok(summary);
    }
    if !trace.ground.is_empty() {
        write_ground_csv(&trace, &opts.out.join("ground.csv"))?;
    }
    write_plots(&trace, &summary, n, m, &opts.out)?;
    let json = serde_json::to_string_pretty(&summary)?;
    std::fs::write(opts.out.join("summary.json"), json + "\n")
        .with_context(|| format!("writing {}", opts.out.join("summary.json").display()))?;
    Ok(summary)
}

impl From<EscMode> for aerovdc_sim::EscMode {
    fn from(e: EscMode) -> Self {
        match e {
            EscMode::SpeedLoop => aerovdc_sim::EscMode::SpeedLoop,
            EscMode::Observer => aerovdc_sim::EscMode::Observer,
            EscMode::OpenLoop => aerovdc_sim::EscMode::OpenLoop,
        }
    }
}

fn push(
    trace: &mut Trace,
    kernels: &dyn VdcKernels,
    r: &LoopRecord,
    n: usize,
    m: usize,
) -> Result<()> {
    let x = &r.truth;
    let d = &r.desired;
    let ee = ee_position(kernels, x)?;
    let ee_d = d.ee_position.value;
    let e = ErrorSample {
        altitude_m: (x.position[2] - d.base_position.value[2]).abs(),
        roll_rad: wrap(x.euler[0] - d.base_euler.value[0]).abs(),
        pitch_rad: wrap(x.euler[1] - d.base_euler.value[1]).abs(),
        yaw_rad: wrap(x.euler[2] - d.base_euler.value[2]).abs(),
        joints_rad: std::array::from_fn(|j| {
            if j < n {
                (x.joints[j] - d.joints[j]).abs()
            } else {
                0.0
            }
        }),
        ee_position_m: ((0..3).map(|i| (ee[i] - ee_d[i]).powi(2)).sum::<f64>()).sqrt(),
        base_xy_drift_m: ((x.position[0] - d.base_position.value[0]).powi(2)
            + (x.position[1] - d.base_position.value[1]).powi(2))
        .sqrt(),
        ee_xyz_m: std::array::from_fn(|i| (ee[i] - ee_d[i]).abs()),
        base_xy_m: std::array::from_fn(|i| (x.position[i] - d.base_position.value[i]).abs()),
    };
    trace.t.push(r.t);
    trace
        .base
        .push([x.position[2], x.euler[0], x.euler[1], x.euler[2]]);
    trace.base_d.push([
        d.base_position.value[2],
        d.base_euler.value[0],
        d.base_euler.value[1],
        d.base_euler.value[2],
    ]);
    trace.xy.push([x.position[0], x.position[1]]);
    trace
        .xy_d
        .push([d.base_position.value[0], d.base_position.value[1]]);
    trace.joints.push(first(&x.joints, n));
    trace.joints_d.push(first(&d.joints, n));
    trace.ee.push(ee);
    trace.ee_d.push(ee_d);
    trace.joint_torques.push(first(&r.command.joint_torques, n));
    trace
        .rotor_torques
        .push(first(&r.electrical.rotor_torques, m));
    trace.rotor_speeds.push(first(&x.velocity[6 + n..], m));
    trace.thrust_cmd.push(r.command.base_wrench[2]);
    trace.battery_v.push(r.electrical.battery_voltage);
    trace.errors.push(e);
    Ok(())
}

/// The first `n` of `x` in a fixed array (zeros after).
fn first<const N: usize>(x: &[f64], n: usize) -> [f64; N] {
    std::array::from_fn(|i| if i < n { x[i] } else { 0.0 })
}

/// The fail-safe state codes of `docs/flight.md` the simulator uses: flying, and landed once
/// the land detector disarmed.
const FLYING: u8 = 0;
const LANDED: u8 = 4;

/// The log row of one cycle: the true state (what `fly` logs is its estimate), the references,
/// the command, the controller's internals and the sensor ages.
fn log_row(r: &LoopRecord, cycle: u64, state: u8, n: usize, m: usize) -> Row {
    let x = &r.truth;
    let d = &r.desired;
    let mut row = Row {
        cycle,
        t: r.t,
        mono_ns: (r.t * 1e9).round() as u64,
        state,
        base: [
            x.position[0],
            x.position[1],
            x.position[2],
            x.euler[0],
            x.euler[1],
            x.euler[2],
        ],
        base_d: [
            d.base_position.value[0],
            d.base_position.value[1],
            d.base_position.value[2],
            d.base_euler.value[0],
            d.base_euler.value[1],
            d.base_euler.value[2],
        ],
        joints_d: d.joints,
        wrench: r.command.base_wrench,
        joint_torques: r.command.joint_torques,
        rotor_torques: r.command.rotor_torques,
        rotor_speeds_r: r.command.rotor_speeds,
        vbat: r.electrical.battery_voltage,
        internals: *r.internals,
        ages_ms: r.ages_ms,
        ..Row::default()
    };
    row.joints[..n].copy_from_slice(&x.joints[..n]);
    row.twist.copy_from_slice(&x.velocity[..6]);
    row.joint_rates[..n].copy_from_slice(&x.velocity[6..6 + n]);
    row.rotor_speeds[..m].copy_from_slice(&x.velocity[6 + n..6 + n + m]);
    match &r.input.rotors {
        RotorDrive::Pwm(p) => row.pulses[..m].copy_from_slice(&p[..m]),
        RotorDrive::Torque(_) => row.pulses[..m].fill(f64::NAN),
    }
    row
}

/// `ground.csv` of a ground mission: the gear's height, the land detector and the disarm.
fn write_ground_csv(trace: &Trace, path: &Path) -> Result<()> {
    use std::fmt::Write;
    let mut s = String::from("t,z,gear_height,land_state,armed,thrust_over_hover\n");
    for (k, g) in trace.ground.iter().enumerate() {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            trace.t[k], trace.base[k][0], g[0], g[1], g[2], g[3]
        );
    }
    std::fs::write(path, s).with_context(|| format!("writing {}", path.display()))
}

fn series(name: &str, t: &[f64], y: impl Iterator<Item = f64>) -> Series {
    Series {
        name: name.to_string(),
        t: t.to_vec(),
        y: y.collect(),
    }
}

/// The thesis-style figures: 11.3 (tracking errors), 11.4 (actuation), 11.5 (rotor speeds),
/// 11.6 (base position / XY drift), 11.7 (end-effector error).
fn write_plots(trace: &Trace, s: &Summary, n: usize, m: usize, dir: &Path) -> Result<()> {
    let t = &trace.t;
    let markers: Vec<(f64, String)> = s
        .phases
        .iter()
        .skip(1)
        .map(|p| (p.start_s, String::new()))
        .collect();
    let title = |what: &str| format!("{what} — {} · {} · {}", s.robot, s.mission, s.controller);
    let e = &trace.errors;
    let mut joints_panel = Panel {
        y_label: "joint error (rad)".into(),
        series: vec![],
        bands: vec![0.02, -0.02],
    };
    for j in 0..n {
        joints_panel.series.push(series(
            &format!("q{}", j + 1),
            t,
            (0..t.len()).map(|k| trace.joints[k][j] - trace.joints_d[k][j]),
        ));
    }
    let figures = vec![
        Figure {
            file_name: "tracking_errors.png".into(),
            title: title("Tracking errors (cf. Fig. 11.3)"),
            x_label: "t (s)".into(),
            panels: vec![
                Panel {
                    y_label: "altitude error (m)".into(),
                    series: vec![series(
                        "z",
                        t,
                        (0..t.len()).map(|k| trace.base[k][0] - trace.base_d[k][0]),
                    )],
                    bands: vec![0.015, -0.015],
                },
                Panel {
                    y_label: "attitude error (rad)".into(),
                    series: ["roll", "pitch", "yaw"]
                        .iter()
                        .enumerate()
                        .map(|(i, name)| {
                            series(
                                name,
                                t,
                                (0..t.len())
                                    .map(|k| wrap(trace.base[k][i + 1] - trace.base_d[k][i + 1])),
                            )
                        })
                        .collect(),
                    bands: vec![0.015, -0.015],
                },
                joints_panel,
            ],
            markers: markers.clone(),
        },
        Figure {
            file_name: "actuation.png".into(),
            title: title("Actuation torques (cf. Fig. 11.4)"),
            x_label: "t (s)".into(),
            panels: vec![
                Panel {
                    y_label: "rotor motor torque (N·m)".into(),
                    series: (0..m)
                        .map(|i| {
                            series(
                                &format!("P{}", i + 1),
                                t,
                                trace.rotor_torques.iter().map(|r| r[i]),
                            )
                        })
                        .collect(),
                    bands: vec![],
                },
                Panel {
                    y_label: "joint torque (N·m)".into(),
                    series: (0..n)
                        .map(|j| {
                            series(
                                &format!("τ{}", j + 1),
                                t,
                                trace.joint_torques.iter().map(|r| r[j]),
                            )
                        })
                        .collect(),
                    bands: vec![],
                },
            ],
            markers: markers.clone(),
        },
        Figure {
            file_name: "rotor_speeds.png".into(),
            title: title("Rotor speeds (cf. Fig. 11.5)"),
            x_label: "t (s)".into(),
            panels: vec![Panel {
                y_label: "rotor speed (rad/s)".into(),
                series: (0..m)
                    .map(|i| {
                        series(
                            &format!("P{}", i + 1),
                            t,
                            trace.rotor_speeds.iter().map(|r| r[i]),
                        )
                    })
                    .collect(),
                bands: vec![],
            }],
            markers: markers.clone(),
        },
        Figure {
            file_name: "base_position.png".into(),
            title: title("Base position (cf. Fig. 11.6)"),
            x_label: "t (s)".into(),
            panels: vec![
                Panel {
                    y_label: "x, y (m)".into(),
                    series: vec![
                        series("x", t, trace.xy.iter().map(|p| p[0])),
                        series("y", t, trace.xy.iter().map(|p| p[1])),
                    ],
                    bands: vec![],
                },
                Panel {
                    y_label: "XY drift (m)".into(),
                    series: vec![series(
                        "|xy − xy_d|",
                        t,
                        e.iter().map(|e| e.base_xy_drift_m),
                    )],
                    bands: vec![0.01],
                },
            ],
            markers: markers.clone(),
        },
        Figure {
            file_name: "end_effector_error.png".into(),
            title: title("End-effector position error (cf. Fig. 11.7)"),
            x_label: "t (s)".into(),
            panels: vec![Panel {
                y_label: "ee error (m)".into(),
                series: ["X", "Y", "Z"]
                    .iter()
                    .enumerate()
                    .map(|(i, name)| {
                        series(
                            name,
                            t,
                            (0..t.len()).map(|k| trace.ee[k][i] - trace.ee_d[k][i]),
                        )
                    })
                    .collect(),
                bands: vec![0.01, -0.01],
            }],
            markers,
        },
    ];
    for f in &figures {
        plot::write_png(f, dir).map_err(|e| anyhow!("plot {}: {e}", f.file_name))?;
    }
    plot::write_xy_png(
        "base_xy.png",
        &title("Base XY track"),
        "x (m)",
        "y (m)",
        &[(
            "base".to_string(),
            trace.xy.iter().map(|p| p[0]).collect(),
            trace.xy.iter().map(|p| p[1]).collect(),
        )],
        dir,
    )
    .map_err(|e| anyhow!("plot base_xy.png: {e}"))?;
    Ok(())
}

/// The rows common to every mission: the maximum errors of the controlled coordinates.
const ERROR_ROWS: [&str; 5] = [
    "altitude (m)",
    "roll (rad)",
    "pitch (rad)",
    "yaw (rad)",
    "joints (rad)",
];

/// The thesis' own numbers for the table: (what, value, source), per mission; the first five
/// rows are [`ERROR_ROWS`], the rest those of [`extra_rows`].
fn thesis_numbers(s: &Summary) -> Vec<(&'static str, String, &'static str)> {
    let pid = s.controller == "pid";
    let ii = s.controller == "vdc-II" || s.controller == "vdc-II-rotors";
    let untabled = |source: &'static str| {
        ERROR_ROWS
            .into_iter()
            .map(move |what| (what, "—".to_string(), source))
    };
    match s.mission.as_str() {
        "thesis-11.1" => vec![
            (
                "altitude (m)",
                "< 0.015".into(),
                "§11.1.1, Fig. 11.3 (VDC I)",
            ),
            ("roll (rad)", "< 0.015".into(), "§11.1.1, Fig. 11.3"),
            ("pitch (rad)", "< 0.015".into(), "§11.1.1, Fig. 11.3"),
            ("yaw (rad)", "< 0.015".into(), "§11.1.1, Fig. 11.3"),
            ("joints (rad)", "< 0.02".into(), "§11.1.1, Fig. 11.3"),
            (
                "base Y movement 4–6 s (m)",
                if ii {
                    "0 (\"perfectly remains in its place\")".into()
                } else {
                    "≈ 0.04 (VDC I and PID)".into()
                },
                "§11.1.2, Fig. 11.6",
            ),
            (
                "ee Y, Z vs ref 6–8 s (m)",
                if pid {
                    "> 0.10, > 0.03".into()
                } else {
                    "≈ 0, ≈ 0 (both VDC)".into()
                },
                "§11.1.2, Fig. 11.7",
            ),
            (
                "ee Y, Z moved 6–8 s (m)",
                if pid {
                    "> 0.10, > 0.03".into()
                } else {
                    "≈ 0, ≈ 0 (both VDC)".into()
                },
                "§11.1.2, Fig. 11.7 (from 6 s)",
            ),
        ],
        "thesis-11.2-I" => vec![
            (
                "altitude (m)",
                "< 0.035".into(),
                "§11.2.2, Fig. 11.10 (experiment)",
            ),
            ("roll (rad)", "< 0.02".into(), "§11.2.2, Fig. 11.12"),
            ("pitch (rad)", "< 0.02".into(), "§11.2.2, Fig. 11.13"),
            ("yaw (rad)", "< 0.03".into(), "§11.2.2, Fig. 11.11"),
            (
                "joints (rad)",
                "< 0.015, 0.015, 0.04".into(),
                "§11.2.2, Figs. 11.14–11.16",
            ),
            ("base XY drift (m)", "—".into(), "(lateral PD, §11.2)"),
            ("ee position (m)", "—".into(), ""),
        ],
        "generic" => untabled("(generic mission, not in the thesis)")
            .chain([
                ("base XY drift (m)", "—".into(), "(lateral PD, §11.2)"),
                ("ee position (m)", "—".into(), ""),
            ])
            .collect(),
        // §11.2.3: the numbers are the first experiment's (Figs. 11.21–11.28); the thesis gives
        // none for the second and third (Figs. 11.32–11.33, snapshots only).
        m if m.starts_with("thesis-11.2-IV") => {
            let first = m == "thesis-11.2-IV";
            let (alt, ee_src) = if first {
                ("< 0.04", "§11.2.3, Fig. 11.27")
            } else if m.ends_with("-line") {
                ("(1st exp.: < 0.04)", "§11.2.3, Fig. 11.32 (no numbers)")
            } else {
                ("(1st exp.: < 0.04)", "§11.2.3, Fig. 11.33 (no numbers)")
            };
            let cite = |a: &'static str, b: &'static str| if first { a } else { b };
            vec![
                ("altitude (m)", alt.into(), cite("§11.2.3, Fig. 11.21", "")),
                (
                    "roll (rad)",
                    cite("< 0.02", "(1st exp.: < 0.02)").into(),
                    cite("§11.2.3, Fig. 11.23", ""),
                ),
                (
                    "pitch (rad)",
                    cite("< 0.02", "(1st exp.: < 0.02)").into(),
                    cite("§11.2.3, Fig. 11.24", ""),
                ),
                (
                    "yaw (rad)",
                    cite("< 0.03", "(1st exp.: < 0.03)").into(),
                    cite("§11.2.3, Fig. 11.22", ""),
                ),
                ("joints (rad)", "joint 1 locked".into(), "§11.2.3"),
                (
                    "base X (m)",
                    cite("< 0.07", "(1st exp.: < 0.07)").into(),
                    cite("§11.2.3, Fig. 11.28", ""),
                ),
                (
                    "ee X, Y, Z (m)",
                    if m.ends_with("-yaw") {
                        "< 0.01 (1st), Y not controlled".into()
                    } else {
                        cite("< 0.01, —, < 0.01", "(1st exp.: < 0.01, —, < 0.01)").into()
                    },
                    ee_src,
                ),
            ]
        }
        _ => vec![
            ("altitude (m)", "—".into(), "(a mission file)"),
            ("roll (rad)", "—".into(), ""),
            ("pitch (rad)", "—".into(), ""),
            ("yaw (rad)", "—".into(), ""),
            ("joints (rad)", "—".into(), ""),
            ("base XY drift (m)", "—".into(), ""),
            ("ee position (m)", "—".into(), ""),
        ],
    }
}

/// This run's values of the rows after [`ERROR_ROWS`]: the Fig. 11.6–11.7 quantities for
/// `thesis-11.1`, the base X and the end-effector's X, Y, Z errors for the §11.2.3 missions
/// (Figs. 11.27–11.28), else the base XY drift and the end-effector error over the whole
/// mission.
fn extra_rows(s: &Summary) -> Vec<String> {
    let pair = |x: [f64; 2]| format!("{:.4}, {:.4}", x[0], x[1]);
    if s.mission.starts_with("thesis-11.2-IV") {
        let e = &s.max_abs_error;
        return vec![
            format!("{:.4}", e.base_xy_m[0]),
            format!(
                "{:.4}, {:.4}, {:.4}",
                e.ee_xyz_m[0], e.ee_xyz_m[1], e.ee_xyz_m[2]
            ),
        ];
    }
    match &s.thesis_figures {
        Some(f) => vec![
            format!("{:.4}", f.fig_11_6_base_y_movement_4_6_s_m),
            pair(f.fig_11_7_ee_error_6_8_s_m),
            pair(f.fig_11_7_ee_movement_6_8_s_m),
        ],
        None => vec![
            format!("{:.4}", s.max_abs_error.base_xy_drift_m),
            format!("{:.4}", s.max_abs_error.ee_position_m),
        ],
    }
}

/// The table printed after a run: maximum errors beside the thesis' numbers.
pub fn table(s: &Summary) -> String {
    use std::fmt::Write;
    let e = &s.max_abs_error;
    let mut ours = vec![
        format!("{:.4}", e.altitude_m),
        format!("{:.4}", e.roll_rad),
        format!("{:.4}", e.pitch_rad),
        format!("{:.4}", e.yaw_rad),
        e.joints_rad
            .iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(", "),
    ];
    ours.extend(extra_rows(s));
    let mut out = format!(
        "{} · {} · {}{} · {:.0} Hz{}\n",
        s.robot,
        s.mission,
        s.controller,
        if s.rotor_dynamics {
            " (rotor dynamics)"
        } else {
            ""
        },
        s.control_rate_hz,
        match s.sensors {
            Sensors::Perfect => "",
            Sensors::Sampled => " · sampled sensors, estimated velocities",
            Sensors::Noisy => " · sensor noise on",
        }
    );
    if s.diverged {
        let _ = writeln!(
            out,
            "DIVERGED after {:.3} s: {}",
            s.flown_s,
            s.failure
                .as_deref()
                .unwrap_or("altitude error above 1 m or attitude error above 1 rad")
        );
    }
    let _ = writeln!(
        out,
        "{:<26} {:>22}   {:<36} source",
        "max |error|", "this run", "thesis"
    );
    // A diverged run's maxima are those of the divergence, not of the controller.
    let diverged = format!("diverged at {:.2} s", s.flown_s);
    for (k, (what, thesis, source)) in thesis_numbers(s).into_iter().enumerate() {
        let ours = match ours.get(k) {
            _ if s.diverged => diverged.as_str(),
            Some(x) => x.as_str(),
            None => "—",
        };
        let _ = writeln!(out, "{what:<26} {ours:>22}   {thesis:<36} {source}");
    }
    out
}

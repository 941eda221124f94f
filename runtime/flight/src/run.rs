//! `aerovdc fly`: the main thread of the flight runtime (thesis §10.3.3). It runs at the IMU
//! rate on a [`RateTimer`] (absolute deadlines, sleep then spin), reads the flight controller's
//! telemetry and the latest mocap and encoder samples, runs the estimator, the mission and the
//! controller, and sends the ESC pulses every cycle; the mocap (§10.3.1), arm (§10.3.2),
//! watchdog and log-writer threads run beside it.
//!
//! A flight: **disarmed** (stop pulses, streams measured, pre-arm checks, [`crate::prearm`])
//! → the operator's arm command → **take-off** ([`crate::maneuver`]) → the **mission** →
//! **landing** → touchdown (`aerovdc_core::land_detector`) → **disarmed on the ground**. The fail-safes
//! and their escalation are [`crate::failsafe`]; the exits, [`crate::guard`]. After arming the
//! loop does no blocking I/O: log rows and events go to the writer thread ([`crate::log`]).

// `!(x <= limit)` on purpose: a NaN fails the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::actuate::{Actuator, SaturationCounts};
use crate::arm::{ArmCommand, ArmFlags, ArmSample, ArmStats, ArmThread};
use crate::estimate::{is_finite, Estimate, EstimateConfig};
use crate::failsafe::{
    reaction, Cause, Detail, FailAction, FailSafe, FlightState, Input, Reaction, Trigger,
};
use crate::fc::{FcConfig, FcLink, FcStats};
use crate::guard::{self, MotorGuard};
use crate::inject::{FailingDisk, Fault, FaultKind};
use crate::link::{open_serial, Direction, MspMessage, MspVersion, SetMotor, StreamStats};
use crate::log::{self, say, Event, LogStats, Row};
use crate::maneuver::{Maneuver, Vertical};
use crate::mocap::{self, MocapOptions, MocapSample, MocapStats};
use crate::prearm::{self, PrearmInputs, PrearmLimits, Rate};
use crate::rt::alloc_count::{self, AllocationCounts, Watched};
use crate::rt::clock::now_ns;
use crate::rt::{
    apply_realtime, latest, LatencyHistogram, LatencySummary, RateTimer, RealtimeRequest,
};
use crate::signals;
use crate::watchdog::{Heartbeat, Watchdog, WatchdogReport};
use aerovdc_core::control::{Command, Controller, Measured, MAX_ARM};
use aerovdc_core::land_detector::{LandDetector, LandDetectorConfig, LandInputs, LandState};
use aerovdc_core::missions::{EeKinematics, Mission};
use aerovdc_core::vdc::task::wrap;
use aerovdc_core::vdc::VdcKernels;
use aerovdc_log::{LogFormat, SCHEMA_VERSION};
use aerovdc_model::Model;
use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Where the links are (`aerovdc hil --ports FILE` writes this).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Ports {
    pub fc: String,
    pub arm: String,
    pub mocap_port: u16,
}

/// The robot a flight flies, built by the caller on generated kernels only (the CLI from a
/// compiled-in robot; a user's crate from its own): real hardware never runs on the
/// interpreted, allocating reference.
pub struct FlightRobot {
    /// The name the log and summary carry (the generated module's).
    pub name: String,
    pub model: Model,
    /// The controller, on the robot's generated kernels.
    pub controller: Box<dyn Controller>,
    /// The missions' end-effector kinematics, on the generated `end_effector` kernel
    /// (allocation-free).
    pub ee: EeKinematics,
    /// The generated kernels, for the log writer's frames and derived columns (off the loop).
    pub kernels: Box<dyn VdcKernels + Send>,
}

/// How the flight is armed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArmMode {
    /// The operator types `arm` (and Enter) on standard input.
    Operator,
    /// As soon as every pre-arm check passes (`fly --arm`, for scripted tests).
    Auto,
}

/// Everything `aerovdc fly` is told. [`FlyOptions::validate`] checks every number.
#[derive(Clone, Debug)]
pub struct FlyOptions {
    /// A built-in mission name; default `thesis-11.1` for a 2-joint arm, else `thesis-11.2-I`.
    pub mission: Option<String>,
    pub ports: Ports,
    pub baud: u32,
    /// The mocap link: format, addressing, sources, rigid body, axes, sanity limits.
    pub mocap: MocapOptions,
    pub rate_hz: f64,
    pub spin_us: f64,
    /// Fly only the first seconds of the mission (then land).
    pub duration: Option<f64>,
    /// Per-stream staleness limit (s).
    pub timeout_s: f64,
    /// How long to wait for the streams and the arm command (s).
    pub startup_timeout_s: f64,
    pub arm: ArmMode,
    pub prearm: PrearmLimits,
    pub max_position_error: f64,
    pub max_attitude_error: f64,
    pub max_joint_error: f64,
    pub fail_action: FailAction,
    /// Take-off: climb this high (m) in `takeoff_s` before the mission; 0: the mission starts
    /// where the aircraft was armed (already in the air, e.g. a hover start in `hil`).
    pub takeoff_height: f64,
    pub takeoff_s: f64,
    /// Descent rates of the landing and of the fail-safe descent (m/s).
    pub landing_rate: f64,
    pub descent_rate: f64,
    /// A landing or descent not on the ground by then (s) ends in MotorStop.
    pub max_descent_s: f64,
    /// The land detector's thresholds (PX4's defaults).
    pub touchdown: LandDetectorConfig,
    /// Battery: warn below `low`, land below `critical` (V); readings older than
    /// `battery_timeout_s` are the `stale_battery` trigger.
    pub low_battery_v: f64,
    pub critical_battery_v: f64,
    pub battery_timeout_s: f64,
    /// In flight, mocap and flight-controller roll/pitch disagreeing by more than this (rad)
    /// for 0.5 s is the `attitude_disagree` trigger.
    pub attitude_disagree_rad: f64,
    /// Motor stop is held this long before exiting (s).
    pub stop_hold_s: f64,
    /// The watchdog's stall limit (s).
    pub watchdog_s: f64,
    /// The arm thread disables the drivers when its newest command is older (s).
    pub arm_command_timeout_s: f64,
    pub out: PathBuf,
    /// Which log files: `log.csv`, `log.mcap` or both (`docs/logs.md`).
    pub log: LogFormat,
    pub realtime: bool,
    pub estop_file: Option<PathBuf>,
    /// Read standard input: `arm`, and any other line as the E-stop.
    pub estop_stdin: bool,
    /// The hardware file (`crate::hardware`): motor, ESC, battery and encoder constants, slot
    /// map, the flight controller's frame and request schedule.
    pub hardware: crate::hardware::Hardware,
    /// A fault to inject (tests).
    pub inject: Option<Fault>,
}

impl FlyOptions {
    /// Every number finite and in range; the error names the option.
    pub fn validate(&self) -> Result<()> {
        let checks: [(&str, f64, f64, f64); 20] = [
            ("--rate", self.rate_hz, 1.0, 1000.0),
            ("--spin-us", self.spin_us, 0.0, 5000.0),
            ("--timeout-ms", self.timeout_s * 1e3, 1.0, 10_000.0),
            ("--startup-timeout", self.startup_timeout_s, 0.1, 3600.0),
            ("--max-position-error", self.max_position_error, 1e-3, 100.0),
            ("--max-attitude-error", self.max_attitude_error, 1e-3, 3.2),
            ("--max-joint-error", self.max_joint_error, 1e-3, 10.0),
            ("--takeoff-height", self.takeoff_height, 0.0, 20.0),
            ("--takeoff-s", self.takeoff_s, 0.5, 60.0),
            ("--landing-rate", self.landing_rate, 0.05, 2.0),
            ("--descent-rate", self.descent_rate, 0.05, 2.0),
            ("--max-descent-s", self.max_descent_s, 1.0, 600.0),
            ("--low-battery-v", self.low_battery_v, 0.0, 100.0),
            ("--critical-battery-v", self.critical_battery_v, 0.0, 100.0),
            ("--battery-timeout", self.battery_timeout_s, 0.05, 60.0),
            ("--attitude-disagree", self.attitude_disagree_rad, 1e-3, 3.2),
            ("--stop-hold", self.stop_hold_s, 0.0, 60.0),
            ("--watchdog-ms", self.watchdog_s * 1e3, 5.0, 10_000.0),
            (
                "--arm-command-timeout-ms",
                self.arm_command_timeout_s * 1e3,
                1.0,
                10_000.0,
            ),
            ("--min-battery-v", self.prearm.min_battery_v, 0.0, 100.0),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && v >= lo && v <= hi) {
                bail!("{name} {v}: must be a number in [{lo}, {hi}]");
            }
        }
        if let Some(d) = self.duration {
            if !(d.is_finite() && d > 0.0) {
                bail!("--duration {d}: must be a number > 0");
            }
        }
        if self.critical_battery_v > self.low_battery_v {
            bail!(
                "--critical-battery-v {} is above --low-battery-v {}",
                self.critical_battery_v,
                self.low_battery_v
            );
        }
        if self.watchdog_s * self.rate_hz < 3.0 {
            bail!(
                "--watchdog-ms {}: must cover at least 3 cycles at {} Hz",
                self.watchdog_s * 1e3,
                self.rate_hz
            );
        }
        Ok(())
    }
}

/// Maximum |measured − desired| over the cycles flown in normal state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Tracking {
    altitude_m: f64,
    roll_rad: f64,
    pitch_rad: f64,
    yaw_rad: f64,
    joints_rad: [f64; MAX_ARM],
    base_xy_drift_m: f64,
}

/// `Tracking` in `summary.json`.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct TrackingJson {
    pub altitude_m: f64,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
    pub joints_rad: Vec<f64>,
    pub base_xy_drift_m: f64,
}

impl Tracking {
    fn json(&self, n: usize) -> TrackingJson {
        TrackingJson {
            altitude_m: self.altitude_m,
            roll_rad: self.roll_rad,
            pitch_rad: self.pitch_rad,
            yaw_rad: self.yaw_rad,
            joints_rad: self.joints_rad[..n].to_vec(),
            base_xy_drift_m: self.base_xy_drift_m,
        }
    }
}

/// Times of the flight's phases (s after arming).
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Phases {
    pub mission_start_s: Option<f64>,
    pub mission_end_s: Option<f64>,
    pub landing_s: Option<f64>,
    pub descent_s: Option<f64>,
    pub touchdown_s: Option<f64>,
    pub motor_stop_s: Option<f64>,
}

/// `summary.json` of a flight.
#[derive(Clone, Debug, Serialize)]
pub struct FlySummary {
    /// The log schema of `log.csv` / `log.mcap` (`docs/logs.md`).
    pub schema_version: u32,
    /// The version of aerovdc that flew.
    pub version: String,
    pub robot: String,
    pub mission: String,
    pub controller: String,
    pub rate_hz: f64,
    /// CLOCK_MONOTONIC (ns) of t = 0 (the arming cycle): the log's time origin.
    pub t0_mono_ns: u64,
    pub cycles: u64,
    pub flown_s: f64,
    pub deadline_misses: u64,
    pub skipped_deadlines: u64,
    /// `complete` (landed and disarmed after the mission), `landed` (after a fail-safe),
    /// `failsafe: TRIGGER` (ended in MotorStop), `stopped`.
    pub outcome: String,
    pub failsafe: Option<Cause>,
    pub final_state: FlightState,
    pub phases: Phases,
    pub max_abs_error: TrackingJson,
    pub saturation: SaturationCounts,
    pub nonfinite_commands: u64,
    pub fc: FcStats,
    pub arm: ArmStats,
    pub mocap: MocapStats,
    pub log: LogStats,
    pub watchdog: WatchdogReport,
    /// Stop frames the guard sent (its `Drop` adds more after this summary).
    pub guard_stop_frames: u64,
    pub allocations: AllocationCounts,
    pub wake_lateness: LatencySummaryJson,
    pub cycle_compute: LatencySummaryJson,
    pub realtime: Option<String>,
}

/// [`LatencySummary`] in µs, for JSON.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct LatencySummaryJson {
    pub count: u64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub p999_us: f64,
    pub max_us: f64,
}

impl From<LatencySummary> for LatencySummaryJson {
    fn from(s: LatencySummary) -> Self {
        LatencySummaryJson {
            count: s.count,
            p50_us: s.p50_ns as f64 / 1e3,
            p99_us: s.p99_ns as f64 / 1e3,
            p999_us: s.p999_ns as f64 / 1e3,
            max_us: s.max_ns as f64 / 1e3,
        }
    }
}

/// The triggers of one cycle, without allocation.
struct Triggers {
    list: [(Trigger, Detail); 24],
    len: usize,
}

impl Triggers {
    fn new() -> Self {
        Triggers {
            list: [(Trigger::EStop, Detail::default()); 24],
            len: 0,
        }
    }
    fn push(&mut self, t: Trigger, d: Detail) {
        if self.len < self.list.len() {
            self.list[self.len] = (t, d);
            self.len += 1;
        }
    }
    fn iter(&self) -> impl Iterator<Item = &(Trigger, Detail)> {
        self.list[..self.len].iter()
    }
    fn any_stop(&self) -> bool {
        self.iter()
            .any(|(t, _)| reaction(*t, FailAction::Descent) == Reaction::Stop)
    }
}

/// Samples published since sequence `*last` (then `*last = seq`); the first one seen counts
/// as one, whatever came before the loop started.
fn samples_since(last: &mut u64, seq: u64) -> u64 {
    let n = if *last == 0 {
        u64::from(seq != 0)
    } else {
        seq.wrapping_sub(*last)
    };
    *last = seq;
    n
}

/// Counts new samples over one-second windows (the pre-arm stream rates).
#[derive(Clone, Copy, Debug, Default)]
struct RateMeter {
    since_ns: u64,
    count: u64,
    hz: f64,
}

impl RateMeter {
    fn tick(&mut self, new: u64, now: u64) {
        if self.since_ns == 0 {
            self.since_ns = now;
        }
        self.count += new;
        let span = now.saturating_sub(self.since_ns);
        if span >= 1_000_000_000 {
            self.hz = self.count as f64 / (span as f64 * 1e-9);
            self.since_ns = now;
            self.count = 0;
        }
    }
}

/// Vertical and horizontal speed in I, from the body-frame velocity and ZYX Euler angles.
fn inertial_speeds(m: &Measured) -> (f64, f64) {
    let [r, p, _] = m.euler;
    let v = [m.velocity[0], m.velocity[1], m.velocity[2]];
    let vz = -p.sin() * v[0] + r.sin() * p.cos() * v[1] + r.cos() * p.cos() * v[2];
    let total = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (vz, (total * total - vz * vz).max(0.0).sqrt())
}

fn body_rate(m: &Measured) -> f64 {
    (m.velocity[3].powi(2) + m.velocity[4].powi(2) + m.velocity[5].powi(2)).sqrt()
}

/// Flies; returns the summary (also written to `out/summary.json`). Whatever ends it, the
/// motor guard has sent the stop frames before this returns (module [`crate::guard`]).
pub fn run(robot: FlightRobot, opts: &FlyOptions) -> Result<FlySummary> {
    opts.validate()?;
    let FlightRobot {
        name: robot_name,
        model,
        mut controller,
        ee,
        kernels,
    } = robot;
    let (n, m) = (model.n_arm(), model.n_rotors());
    if n > MAX_ARM {
        bail!("{n} joints exceed the capacity {MAX_ARM}");
    }
    let mission_name = opts.mission.clone().unwrap_or_else(|| {
        if n == 2 {
            "thesis-11.1".into()
        } else {
            "thesis-11.2-I".into()
        }
    });
    let hw = opts
        .hardware
        .setup(m)
        .map_err(|e| anyhow!("hardware: {e}"))?;
    let mut actuator = Actuator::new(&model, hw.motor, hw.esc, hw.range)?;
    let mut estimate = Estimate::new(EstimateConfig::default(), n).map_err(|e| anyhow!("{e}"))?;
    let encoder = hw.encoder;
    signals::install().context("installing the signal handlers")?;
    guard::install_panic_hook();
    if opts.estop_stdin {
        signals::watch_stdin();
    }
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;

    // Links. The guard exists from the moment the flight-controller port is open.
    let fc_port = open_serial(&opts.ports.fc, opts.baud, Duration::ZERO)?;
    let stop_frame = SetMotor {
        pwm: actuator.stop(),
    }
    .to_frame(MspVersion::V1, Direction::Request)
    .encode()
    .map_err(|e| anyhow!("encoding the stop frame: {e}"))?;
    let guard = MotorGuard::new(
        Box::new(
            fc_port
                .try_clone()
                .context("a second handle of the flight-controller port for the motor guard")?
                // The guard may wait for room in the port's buffer; the loop never does.
                .with_timeout(Duration::from_millis(20)),
        ),
        stop_frame,
    );
    let arm_port = open_serial(&opts.ports.arm, opts.baud, Duration::ZERO)?;
    let socket = mocap::open(&opts.mocap)
        .with_context(|| format!("opening the mocap UDP port {}", opts.mocap.port))?;
    let fc_config = FcConfig {
        frame: hw.frame,
        slots: hw.slots,
        schedule: hw.schedule,
        version: hw.version,
        stop_us: hw.range.stop().pulse_us_u16(),
    };
    let mut fc = FcLink::new(fc_port, fc_config);
    let stop = Arc::new(AtomicBool::new(false));
    let arm_flags = ArmFlags::default();
    let (mocap_w, mut mocap_r) = latest::<MocapSample>();
    let (arm_w, mut arm_r) = latest::<ArmSample>();
    let (mut cmd_w, cmd_r) = latest::<ArmCommand>();
    let mocap_thread = mocap::spawn(socket, opts.mocap.clone(), mocap_w, stop.clone())?;
    let arm_thread = ArmThread {
        n_arm: n,
        encoder,
        rate_hz: 200.0,
        max_command_age_ns: (opts.arm_command_timeout_s * 1e9) as u64,
    }
    .spawn(
        arm_port,
        cmd_r,
        arm_w,
        stop.clone(),
        arm_flags.clone(),
        Arc::new(Mutex::new(StreamStats::default())),
    )?;
    let heartbeat = Heartbeat::default();
    let watchdog = Watchdog::new(Duration::from_secs_f64(opts.watchdog_s)).spawn(
        heartbeat.clone(),
        guard.handle(),
        stop.clone(),
    )?;
    let realtime = opts.realtime.then(|| {
        let r = apply_realtime(&RealtimeRequest::flight(80)).to_string();
        say(&format!("realtime: {r}"));
        r
    });
    let mut timer = RateTimer::new(opts.rate_hz)
        .and_then(|t| t.with_spin_margin_us(opts.spin_us))
        .map_err(|e| anyhow!("{e}"))?;
    let timeout_ns = (opts.timeout_s * 1e9) as u64;
    let dt = 1.0 / opts.rate_hz;

    // Disarmed: stop pulses every cycle, the streams measured, the pre-arm checks judged on
    // the operator's arm command (or as soon as they pass, with --arm).
    let started = now_ns();
    let mut rates = [RateMeter::default(); 3];
    let (mut seq_mocap, mut seq_arm, mut seq_imu) = (0u64, 0u64, 0u64);
    let mut last_mocap_sample: Option<MocapSample> = None;
    let mut reported: Vec<&'static str> = Vec::new();
    let mut pwm_stop = actuator.stop();
    let level_ee = !controller.tracks_roll_pitch();
    let controls_ee = controller.controls_end_effector();
    let controller_name = controller.name().to_string();
    let load_mission = |start: [f64; 3]| -> Result<Mission> {
        let mission = Mission::load(&mission_name, &model, start)
            .map_err(|e| anyhow!("mission {mission_name}: {e}"))?
            .with_ee_kinematics(ee.clone())
            .with_level_ee_reference(level_ee);
        // §11.2.3: [end_effector] waypoints are task-space references, refused (as by `sim`)
        // for a controller without end-effector rows, and checked against the arm's reach.
        if mission.ee_waypoints().is_some() {
            if !controls_ee {
                bail!(
                    "{mission_name} gives [end_effector] waypoints, which only VDC Scenarios \
                     II and IV track; {controller_name} would ignore them"
                );
            }
            let problem =
                aerovdc_core::reach::end_effector_waypoints_problem(&model, &mission, 1e-2)
                    .map_err(|e| anyhow!("mission {mission_name}: {e}"))?;
            if let Some(p) = problem {
                bail!("mission {mission_name}: {p}");
            }
        }
        Ok(mission)
    };
    let mut probe: Option<Mission> = None;
    let (mission, measured0) = loop {
        let tick = timer.wait();
        let now = tick.start_ns;
        fc.poll().context("flight-controller link before arming")?;
        fc.command(&pwm_stop)
            .context("flight-controller link before arming")?;
        let tel = fc.telemetry;
        // Samples since the last cycle, from the sequence numbers: a stream as fast as the loop
        // may deliver two samples in one cycle and none in the next.
        let imu_new = samples_since(&mut seq_imu, fc.stats().attitude);
        if let (Some(a), Some(g)) = (tel.attitude, tel.gyro) {
            estimate.imu(a.0, g.0);
        }
        let mut mocap_new = 0;
        if let Some(s) = mocap_r.read() {
            if s.sequence != seq_mocap {
                mocap_new = samples_since(&mut seq_mocap, s.sequence);
                estimate.mocap(&s.value);
                last_mocap_sample = Some(s.value);
            }
        }
        let mut arm_new = 0;
        if let Some(s) = arm_r.read() {
            if s.sequence != seq_arm {
                arm_new = samples_since(&mut seq_arm, s.sequence);
                estimate.arm(&s.value);
            }
        }
        for (r, new) in rates.iter_mut().zip([imu_new, mocap_new, arm_new]) {
            r.tick(new, now);
        }
        if signals::stop_requested() || signals::stdin_requested() {
            bail!(
                "stopped by {} before arming",
                signals::signal_name().unwrap_or("the operator")
            );
        }
        if now - started > (opts.startup_timeout_s * 1e9) as u64 {
            bail!(
                "not armed within {} s of start-up (pre-arm: {})",
                opts.startup_timeout_s,
                if reported.is_empty() {
                    "no arm command".to_string()
                } else {
                    reported.join(", ")
                }
            );
        }
        let wants = match opts.arm {
            ArmMode::Auto => true,
            ArmMode::Operator => signals::arm_requested(),
        };
        let (Some(mo), true) = (last_mocap_sample, tel.attitude.is_some() && seq_arm > 0) else {
            continue;
        };
        // The stream rates need one full window.
        if !wants || now - started < 1_100_000_000 {
            continue;
        }
        let speeds = actuator.rotor_speeds();
        let measured = estimate.measured(&speeds[..m]);
        let mut start = measured.position;
        start[2] += opts.takeoff_height;
        // Parsed once for the checks; the mission flown starts where the aircraft is armed.
        if probe.is_none() {
            probe = Some(load_mission(start)?);
        }
        let Some(mission) = probe.as_ref() else {
            continue;
        };
        let first = mission.desired(0.0);
        let configuration_ok = first.as_ref().is_ok_and(|d| {
            controller.reset(&measured);
            controller
                .step(0.0, dt, &measured, d)
                .is_ok_and(|c| c.is_finite())
        });
        let d0 = first.unwrap_or_default();
        let inputs = PrearmInputs {
            imu: Rate {
                measured: rates[0].hz,
                nominal: opts.rate_hz,
            },
            mocap: Rate {
                measured: rates[1].hz,
                nominal: EstimateConfig::default().mocap_rate_hz,
            },
            arm: Rate {
                measured: rates[2].hz,
                nominal: 200.0,
            },
            fc_attitude: tel.attitude.map(|a| a.0).unwrap_or([f64::NAN; 3]),
            mocap_attitude: mo.euler,
            battery_v: tel.vbat.map(|v| v.0),
            speed: (measured.velocity[..3].iter().map(|v| v * v).sum::<f64>()).sqrt(),
            body_rate: body_rate(&measured),
            start_yaw: d0.base_euler.value[2],
            joints: measured.joints[..MAX_ARM]
                .try_into()
                .unwrap_or([0.0; MAX_ARM]),
            start_joints: d0.joints,
            n_arm: n,
            configuration_ok,
        };
        let failures = prearm::check(&inputs, &opts.prearm);
        if failures.is_empty() {
            break (load_mission(start)?, measured);
        }
        let names: Vec<&'static str> = failures.iter().map(|f| f.check).collect();
        if names != reported {
            for f in &failures {
                say(&format!("PREARM check={} detail={}", f.check, f.detail));
            }
            reported = names;
        }
        if opts.arm == ArmMode::Operator {
            say("ARM_REFUSED: fix the checks above, then type arm again");
            signals::clear_arm_request();
        }
    };
    let d_start = mission
        .desired(0.0)
        .map_err(|e| anyhow!("mission {mission_name}: {e}"))?;
    let takeoff = (opts.takeoff_height > 0.0)
        .then(|| {
            Maneuver::new(
                0.0,
                measured0.position,
                d_start.base_euler.value[2],
                Vertical::Climb {
                    height: opts.takeoff_height,
                    duration: opts.takeoff_s,
                },
                &measured0.joints[..n],
                &d_start.joints[..n],
                opts.takeoff_s,
                ee.clone(),
            )
        })
        .transpose()
        .map_err(|e| anyhow!("take-off: {e}"))?;
    // The mission starts one second after the climb.
    let t_mission = takeoff.as_ref().map_or(0.0, |k| k.end() + 1.0);
    let mission_duration = opts
        .duration
        .unwrap_or(f64::INFINITY)
        .min(mission.duration());
    let ground_z = measured0.position[2];
    let inject_log = Arc::new(AtomicBool::new(false));
    controller.reset(&measured0);
    let (mut log, log_thread) = {
        let header = log::Header {
            robot: robot_name.clone(),
            mission: mission_name.clone(),
            controller: controller.name().to_string(),
            rate_hz: opts.rate_hz,
        };
        let path = opts.out.join("log.csv");
        let csv: Option<Box<dyn std::io::Write + Send>> = if !opts.log.csv() {
            None
        } else {
            let file = std::fs::File::create(&path)
                .with_context(|| format!("creating {}", path.display()))?;
            Some(match opts.inject.map(|f| f.kind) {
                Some(FaultKind::LogError) => Box::new(FailingDisk {
                    inner: file,
                    fail: inject_log.clone(),
                }),
                _ => Box::new(file),
            })
        };
        let mcap = if opts.log.mcap() {
            let p = opts.out.join("log.mcap");
            let file =
                std::fs::File::create(&p).with_context(|| format!("creating {}", p.display()))?;
            let about = BTreeMap::from([
                ("schema_version".to_string(), SCHEMA_VERSION.to_string()),
                ("command".to_string(), "fly".to_string()),
                ("robot".to_string(), robot_name.clone()),
                ("mission".to_string(), mission_name.clone()),
                ("controller".to_string(), controller.name().to_string()),
                ("rate_hz".to_string(), opts.rate_hz.to_string()),
                ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
            ]);
            Some((file, about))
        } else {
            None
        };
        let kinematics = aerovdc_log::Kinematics::new(&model, kernels, controller.actuation())
            .map_err(|e| anyhow!("log kinematics: {e}"))?;
        let outputs = log::Outputs {
            csv,
            mcap,
            kinematics: Some(kinematics),
        };
        log::spawn_outputs(outputs, aerovdc_log::Layout::new(n, m), header)
            .with_context(|| format!("creating the log in {}", opts.out.display()))?
    };

    let mut failsafe = FailSafe::new(opts.fail_action);
    let mut tracking = Tracking::default();
    let mut compute = LatencyHistogram::new();
    let mut nonfinite = 0u64;
    let mut fc_lost = false;
    let mut phases = Phases::default();
    let mut maneuver: Option<Maneuver> = None;
    let new_detector = || {
        LandDetector::new(opts.touchdown)
            .ok_or_else(|| anyhow!("land detector: thresholds not finite and ≥ 0"))
    };
    let mut touchdown = new_detector()?;
    let mut disagree_s = 0.0;
    let mut low_battery_warned = false;
    let mut injected = false;
    let mut timer_cycles = 0u64;
    let mut cycle = 0u64;
    let mut t;
    timer.reset();
    let t0 = now_ns();
    failsafe.apply(Input::Arm, Detail::text("arm"), 0.0, t0, 0);
    log.event(Event::Armed { mono_ns: t0 });
    alloc_count::watch_this_thread(Some(Watched::Main));
    alloc_count::set_counting(true);
    // The pulses last sent, the battery voltage then, and the time the rotor-speed estimate has
    // been advanced to under them: it follows the time they were actually applied (late cycles
    // included), at most 100 ms per step.
    let mut last_sent: Option<([u16; 8], f64, u64)> = None;
    let advance_to = |actuator: &mut Actuator, last: &mut Option<([u16; 8], f64, u64)>, ns: u64| {
        if let Some((p, v, at)) = last {
            actuator.advance(p, *v, (ns.saturating_sub(*at) as f64 * 1e-9).min(0.1));
            *at = (*at).max(ns);
        }
    };
    loop {
        let tick = timer.wait();
        timer_cycles += 1;
        let now = tick.start_ns;
        heartbeat.beat(now);
        t = (now - t0) as f64 * 1e-9;
        if let Some(f) = opts.inject.filter(|f| !injected && t >= f.at_s) {
            injected = true;
            match f.kind {
                FaultKind::Panic => {
                    panic!("injected fault: panic in the main loop at t = {t:.3} s")
                }
                FaultKind::Stall(s) => std::thread::sleep(Duration::from_secs_f64(s)),
                FaultKind::LogError => inject_log.store(true, Ordering::Relaxed),
            }
        }
        advance_to(&mut actuator, &mut last_sent, now);
        let mut triggers = Triggers::new();
        failsafe.begin_cycle();

        if !fc_lost {
            if let Err(_e) = fc.poll() {
                fc_lost = true;
                triggers.push(Trigger::FcLinkLost, Detail::text("read error"));
            }
        }
        let mut ages = [f64::NAN; 3];
        if let Some(s) = mocap_r.read() {
            if s.sequence != seq_mocap {
                seq_mocap = s.sequence;
                estimate.mocap(&s.value);
                last_mocap_sample = Some(s.value);
            }
            ages[1] = s.age_ns(now) as f64 * 1e-6;
        }
        if let Some(s) = arm_r.read() {
            if s.sequence != seq_arm {
                seq_arm = s.sequence;
                estimate.arm(&s.value);
            }
            ages[2] = s.age_ns(now) as f64 * 1e-6;
        }
        let tel = fc.telemetry;
        if let (Some(a), Some(g)) = (tel.attitude, tel.gyro) {
            estimate.imu(a.0, g.0);
            ages[0] = now.saturating_sub(a.1.min(g.1)) as f64 * 1e-6;
        }
        let limit_ms = timeout_ns as f64 * 1e-6;
        let mocap_fresh = ages[1] <= limit_ms;
        for (k, (trigger, what)) in [
            (Trigger::StaleImu, "imu age ms"),
            (Trigger::StaleMocap, "mocap age ms"),
            (Trigger::StaleArm, "encoder age ms"),
        ]
        .into_iter()
        .enumerate()
        {
            if !(ages[k] <= limit_ms) {
                triggers.push(trigger, Detail::new(what, ages[k], limit_ms));
            }
        }
        if arm_flags.lost.load(Ordering::SeqCst) {
            triggers.push(
                Trigger::ArmLinkLost,
                Detail::text("arm link read/write error"),
            );
        }
        if arm_flags.fault.load(Ordering::SeqCst) {
            triggers.push(
                Trigger::ArmFault,
                Detail::text("the arm MCU reported a fault"),
            );
        }
        if signals::stop_requested() {
            let s = signals::signal_name().unwrap_or("signal");
            triggers.push(Trigger::EStop, Detail::text(s));
        }
        if let Some(f) = &opts.estop_file {
            if cycle.is_multiple_of(17) && f.exists() {
                triggers.push(Trigger::EStop, Detail::text("E-stop file"));
            }
        }
        if signals::stdin_requested() {
            triggers.push(Trigger::EStop, Detail::text("line on standard input"));
        }
        if guard.tripped().is_some() {
            triggers.push(Trigger::GuardTripped, Detail::text("panic or watchdog"));
        }
        if log.failed() {
            triggers.push(Trigger::LogWriteFailed, Detail::text("log write error"));
        }
        let vbat = match tel.vbat {
            Some((v, at)) => {
                let age = now.saturating_sub(at) as f64 * 1e-9;
                if age > opts.battery_timeout_s {
                    triggers.push(
                        Trigger::StaleBattery,
                        Detail::new("battery age s", age, opts.battery_timeout_s),
                    );
                }
                if v < opts.critical_battery_v {
                    triggers.push(
                        Trigger::BatteryCritical,
                        Detail::new("battery V below", v, opts.critical_battery_v),
                    );
                } else if v < opts.low_battery_v && !low_battery_warned {
                    low_battery_warned = true;
                    log.event(Event::Warning {
                        detail: Detail::new("battery low V", v, opts.low_battery_v),
                        t,
                        mono_ns: now,
                    });
                }
                v
            }
            None => hw.nominal_vbat,
        };
        if let (Some(a), Some(mo), true) = (tel.attitude, last_mocap_sample, mocap_fresh) {
            let d = (0..2)
                .map(|k| wrap(a.0[k] - mo.euler[k]).abs())
                .fold(0.0, f64::max);
            disagree_s = if d > opts.attitude_disagree_rad {
                disagree_s + dt
            } else {
                0.0
            };
            if disagree_s >= 0.5 {
                triggers.push(
                    Trigger::AttitudeDisagree,
                    Detail::new("|mocap − fc| roll/pitch rad", d, opts.attitude_disagree_rad),
                );
            }
        }

        let speeds = actuator.rotor_speeds();
        let mut measured = estimate.measured(&speeds[..m]);
        let state = failsafe.state;
        let descending = matches!(
            state,
            FlightState::Landing { .. } | FlightState::ControlledDescent { .. }
        );
        let desired = match (&maneuver, state) {
            (Some(k), _) if descending => k.desired(t),
            (_, FlightState::Flying) => match &takeoff {
                Some(k) if t < t_mission => k.desired(t),
                _ => mission
                    .desired_with_feedback((t - t_mission).min(mission.duration()), &measured),
            },
            _ => mission.desired(0.0),
        };
        // The fail-safe descent without fresh mocap: the controller holds the position where
        // the descent began, fed that position as its measurement, so that it holds attitude
        // on the flight controller's and gives hover thrust; a thrust schedule on its
        // collective then descends (docs/flight.md).
        let blind = matches!(state, FlightState::ControlledDescent { .. }) && !mocap_fresh;
        let mut thrust_scale = 1.0;
        let mut desired = desired;
        if let (true, Ok(d), Some(k)) = (blind, desired.as_mut(), &maneuver) {
            d.base_position = aerovdc_core::control::Ref3 {
                value: k.start(),
                ..Default::default()
            };
            measured.position = k.start();
            measured.velocity[..3].fill(0.0);
            let tau = t - k.t0();
            thrust_scale = blind_thrust_scale(tau, k.start()[2] - ground_z, opts.descent_rate);
        }
        let mut command = Command::zero(controller.actuation());
        let mut pwm = pwm_stop;
        if state.is_armed() && !triggers.any_stop() && guard.tripped().is_none() {
            match step(
                controller.as_mut(),
                &mut actuator,
                t,
                dt,
                &measured,
                &desired,
                &speeds,
                vbat,
                thrust_scale,
            ) {
                Ok((c, p)) => {
                    if state == FlightState::Flying && t >= t_mission {
                        let errs = errors(
                            &measured,
                            desired.as_ref().unwrap_or(&Default::default()),
                            n,
                        );
                        match beyond(&errs, opts, n) {
                            Some(why) => triggers.push(Trigger::TrackingDeviation, why),
                            None => update(&mut tracking, &errs, n),
                        }
                    }
                    command = c;
                    pwm = p;
                }
                Err(_) => {
                    nonfinite += 1;
                    triggers.push(
                        Trigger::NonFinite,
                        Detail::text("measurement, reference or command"),
                    );
                }
            }
        }
        for &(trigger, detail) in triggers.iter() {
            if failsafe.apply(Input::Trigger(trigger), detail, t, now, cycle) {
                log.event(Event::Failsafe {
                    trigger,
                    detail,
                    state: failsafe.state,
                    t,
                    mono_ns: now,
                    cycle,
                });
            }
        }
        if failsafe.state == FlightState::Flying && t - t_mission >= mission_duration {
            failsafe.apply(
                Input::MissionEnd,
                Detail::text("mission end"),
                t,
                now,
                cycle,
            );
            phases.mission_end_s = Some(t);
            log.event(Event::Complete { t, mono_ns: now });
        }
        if phases.mission_start_s.is_none() && t >= t_mission {
            phases.mission_start_s = Some(t);
        }
        // A state change into a descent starts its manoeuvre from here.
        let new_state = failsafe.state;
        if std::mem::discriminant(&new_state) != std::mem::discriminant(&state) {
            let rate = match new_state {
                FlightState::Landing { .. } => {
                    phases.landing_s = Some(t);
                    Some(opts.landing_rate)
                }
                FlightState::ControlledDescent { .. } => {
                    phases.descent_s = Some(t);
                    Some(opts.descent_rate)
                }
                FlightState::MotorStop { .. } => {
                    phases.motor_stop_s = Some(t);
                    None
                }
                _ => None,
            };
            if let Some(rate) = rate {
                let from = match &desired {
                    Ok(d) if !mocap_fresh => d.base_position.value,
                    _ => measured.position,
                };
                // The vertical speed now: the reference's if mocap is stale, else the estimate's.
                let from_speed = match &desired {
                    Ok(d) if !mocap_fresh => d.base_position.rate[2],
                    _ => inertial_speeds(&measured).0,
                };
                maneuver = Maneuver::new(
                    t,
                    from,
                    measured.euler[2],
                    Vertical::Descend { rate, from_speed },
                    &measured.joints[..n],
                    &d_start.joints[..n],
                    2.0,
                    ee.clone(),
                )
                .ok();
                touchdown.reset();
                if maneuver.is_none() {
                    failsafe.apply(
                        Input::Trigger(Trigger::NonFinite),
                        Detail::text("descent reference"),
                        t,
                        now,
                        cycle,
                    );
                }
            }
        }
        // Touchdown, or a descent that never reaches the ground.
        match failsafe.state {
            FlightState::Landing { since_ns } | FlightState::ControlledDescent { since_ns } => {
                let (vz, vh) = inertial_speeds(&measured);
                let thrust = thrust_fraction(&model, &actuator.rotor_speeds());
                let x = LandInputs {
                    vertical_speed: if mocap_fresh { vz } else { 0.0 },
                    horizontal_speed: if mocap_fresh { vh } else { 0.0 },
                    angular_rate: measured.velocity[3].hypot(measured.velocity[4]),
                    thrust_fraction: thrust,
                };
                // The height where the descent began (the faked position falls with the
                // reference).
                let below = maneuver.as_ref().map_or(0.0, |k| k.start()[2]) - ground_z;
                let blind_done = blind
                    && (t - (since_ns.saturating_sub(t0) as f64 * 1e-9))
                        > blind_descent_s(below, opts.descent_rate);
                if touchdown.update(&x, dt) == LandState::Landed || blind_done {
                    failsafe.apply(Input::Touchdown, Detail::text("touchdown"), t, now, cycle);
                    phases.touchdown_s = Some(t);
                    log.event(Event::Touchdown { t, mono_ns: now });
                } else if now.saturating_sub(since_ns) as f64 * 1e-9 > opts.max_descent_s {
                    let detail = Detail::new("descent s", opts.max_descent_s, opts.max_descent_s);
                    if failsafe.apply(
                        Input::Trigger(Trigger::DescentTimeout),
                        detail,
                        t,
                        now,
                        cycle,
                    ) {
                        phases.motor_stop_s = Some(t);
                        log.event(Event::Failsafe {
                            trigger: Trigger::DescentTimeout,
                            detail,
                            state: failsafe.state,
                            t,
                            mono_ns: now,
                            cycle,
                        });
                    }
                }
            }
            _ => {}
        }
        let armed = failsafe.state.is_armed() && guard.tripped().is_none();
        if !armed {
            pwm = actuator.stop();
        }
        if !fc_lost {
            if let Err(_e) = fc.command(&pwm) {
                fc_lost = true;
                let detail = Detail::text("write error");
                if failsafe.apply(Input::Trigger(Trigger::FcLinkLost), detail, t, now, cycle) {
                    log.event(Event::Failsafe {
                        trigger: Trigger::FcLinkLost,
                        detail,
                        state: failsafe.state,
                        t,
                        mono_ns: now,
                        cycle,
                    });
                }
                pwm = actuator.stop();
            }
        }
        pwm_stop = actuator.stop();
        // Until now the previous pulses were applied; from now on these.
        let sent_ns = now_ns();
        advance_to(&mut actuator, &mut last_sent, sent_ns);
        last_sent = Some((pwm, vbat, sent_ns));
        cmd_w.publish(ArmCommand {
            enabled: armed,
            torques: if armed {
                command.joint_torques
            } else {
                [0.0; MAX_ARM]
            },
        });
        let d = desired.unwrap_or_default();
        let compute_ns = now_ns().saturating_sub(now);
        compute.record(compute_ns);
        let mut row = Row {
            cycle,
            t,
            mono_ns: now,
            state: failsafe.state.code(),
            lateness_us: tick.lateness_ns as f64 * 1e-3,
            compute_us: compute_ns as f64 * 1e-3,
            base: [
                measured.position[0],
                measured.position[1],
                measured.position[2],
                measured.euler[0],
                measured.euler[1],
                measured.euler[2],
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
            wrench: command.base_wrench,
            joint_torques: command.joint_torques,
            rotor_torques: command.rotor_torques,
            rotor_speeds: speeds,
            rotor_speeds_r: command.rotor_speeds,
            vbat,
            ages_ms: ages,
            ..Row::default()
        };
        row.joints.copy_from_slice(&measured.joints[..MAX_ARM]);
        row.twist.copy_from_slice(&measured.velocity[..6]);
        row.joint_rates[..n].copy_from_slice(&measured.velocity[6..6 + n]);
        for (p, &u) in row.pulses.iter_mut().zip(&pwm) {
            *p = f64::from(u);
        }
        controller.internals(&mut row.internals);
        log.row(row);
        cycle += 1;
        let held_for = match failsafe.state {
            FlightState::MotorStop { since_ns } | FlightState::Landed { since_ns } => {
                Some(now.saturating_sub(since_ns))
            }
            _ => None,
        };
        if fc_lost || held_for.is_some_and(|s| s as f64 * 1e-9 >= opts.stop_hold_s) {
            break;
        }
    }
    heartbeat.disarm();
    alloc_count::set_counting(false);
    alloc_count::watch_this_thread(None);
    let allocations = AllocationCounts::now();

    // Motors are stopped (or the link is gone): the guard sends its frames once more on drop.
    guard.stop_motors();
    stop.store(true, Ordering::SeqCst);
    let arm = arm_thread.join().unwrap_or_default();
    let mocap = mocap_thread.join().unwrap_or_default();
    let watchdog = watchdog.join().unwrap_or_default();
    let log = log.finish(log_thread);
    timer
        .lateness()
        .write_csv(opts.out.join("wake_lateness.csv"))
        .context("writing wake_lateness.csv")?;
    compute
        .write_csv(opts.out.join("cycle_latency.csv"))
        .context("writing cycle_latency.csv")?;
    let outcome = match (&failsafe.state, &failsafe.cause, phases.mission_end_s) {
        (FlightState::Landed { .. }, None, Some(_)) => "complete".to_string(),
        (FlightState::Landed { .. }, Some(_), _) => "landed".to_string(),
        (_, Some(c), _) => format!("failsafe: {}", c.trigger.name()),
        _ => "stopped".to_string(),
    };
    let summary = FlySummary {
        schema_version: SCHEMA_VERSION,
        version: env!("CARGO_PKG_VERSION").to_string(),
        robot: robot_name,
        mission: mission_name,
        controller: controller.name().to_string(),
        rate_hz: opts.rate_hz,
        t0_mono_ns: t0,
        cycles: timer_cycles,
        flown_s: t,
        deadline_misses: timer.misses(),
        skipped_deadlines: timer.skipped(),
        outcome,
        failsafe: failsafe.cause,
        final_state: failsafe.state,
        phases,
        max_abs_error: tracking.json(n),
        saturation: actuator.saturation,
        nonfinite_commands: nonfinite,
        fc: fc.stats(),
        arm,
        mocap,
        log,
        watchdog,
        guard_stop_frames: guard.frames_sent(),
        allocations,
        wake_lateness: timer.lateness().summary().into(),
        cycle_compute: compute.summary().into(),
        realtime,
    };
    std::fs::write(
        opts.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)? + "\n",
    )
    .context("writing summary.json")?;
    Ok(summary)
}

/// Time to accelerate to the blind descent's rate (s).
const BLIND_ACCEL_S: f64 = 0.5;

/// When a blind descent from `height` at `rate` reaches the ground (s after its start).
fn blind_ground_s(height: f64, rate: f64) -> f64 {
    BLIND_ACCEL_S + (height - rate * BLIND_ACCEL_S / 2.0).max(0.0) / rate
}

/// The thrust schedule of a descent without mocap, as a factor on the hover thrust the
/// controller holds: `1 − rate/(g·0.5 s)` for 0.5 s (down to `rate`), then 1 (a constant
/// fall at `rate`; drag neglected) until 1 s after the expected ground contact, then down to
/// 0.2 within a second, on the ground.
fn blind_thrust_scale(tau: f64, height: f64, rate: f64) -> f64 {
    let on_ground = blind_ground_s(height, rate) + 1.0;
    if tau < BLIND_ACCEL_S {
        1.0 - rate / (aerovdc_model::GRAVITY * BLIND_ACCEL_S)
    } else if tau < on_ground {
        1.0
    } else {
        (1.0 - 0.8 * (tau - on_ground)).max(0.2)
    }
}

/// How long a descent without mocap lasts: its schedule, then half a second at low thrust (s).
fn blind_descent_s(height: f64, rate: f64) -> f64 {
    blind_ground_s(height, rate) + 2.5
}

/// The collective thrust as a fraction of hover, from the rotor-speed estimate.
fn thrust_fraction(model: &Model, speeds: &[f64]) -> f64 {
    let hover = model.hover_thrust_per_rotor() * model.n_rotors() as f64;
    let thrust: f64 = model
        .rotors
        .iter()
        .zip(speeds)
        .map(|(r, w)| r.k_thrust * w * w)
        .sum();
    thrust / hover
}

#[allow(clippy::too_many_arguments)]
fn step(
    controller: &mut dyn Controller,
    actuator: &mut Actuator,
    t: f64,
    dt: f64,
    measured: &Measured,
    desired: &Result<aerovdc_core::control::Desired, aerovdc_core::SimError>,
    speeds: &[f64; aerovdc_core::control::MAX_ROTORS],
    vbat: f64,
    thrust_scale: f64,
) -> Result<(Command, [u16; 8]), &'static str> {
    if !is_finite(measured) {
        return Err("non-finite measurement");
    }
    let desired = desired.as_ref().map_err(|_| "reference")?;
    let c = controller
        .step(t, dt, measured, desired)
        .map_err(|_| "controller")?;
    if !c.is_finite() {
        return Err("non-finite controller command");
    }
    let mut scaled = c;
    if thrust_scale != 1.0 {
        // The collective: the base force along B0's z, or every rotor's torque (thrust and drag
        // torque both go with the speed squared).
        scaled.base_wrench[2] *= thrust_scale;
        for tau in &mut scaled.rotor_torques {
            *tau *= thrust_scale;
        }
    }
    let p = actuator
        .pwm(&scaled, speeds, vbat)
        .map_err(|_| "actuation")?;
    Ok((c, p))
}

fn errors(m: &Measured, d: &aerovdc_core::control::Desired, n: usize) -> Tracking {
    let mut joints_rad = [0.0; MAX_ARM];
    for ((e, q), q_d) in joints_rad.iter_mut().zip(&m.joints).zip(&d.joints).take(n) {
        *e = (q - q_d).abs();
    }
    Tracking {
        altitude_m: (m.position[2] - d.base_position.value[2]).abs(),
        roll_rad: wrap(m.euler[0] - d.base_euler.value[0]).abs(),
        pitch_rad: wrap(m.euler[1] - d.base_euler.value[1]).abs(),
        yaw_rad: wrap(m.euler[2] - d.base_euler.value[2]).abs(),
        joints_rad,
        base_xy_drift_m: (m.position[0] - d.base_position.value[0])
            .hypot(m.position[1] - d.base_position.value[1]),
    }
}

fn beyond(e: &Tracking, o: &FlyOptions, n: usize) -> Option<Detail> {
    let pos = e.altitude_m.max(e.base_xy_drift_m);
    let att = e.roll_rad.max(e.pitch_rad).max(e.yaw_rad);
    let joint = e.joints_rad[..n].iter().copied().fold(0.0, f64::max);
    if !(pos <= o.max_position_error) {
        Some(Detail::new("position error m", pos, o.max_position_error))
    } else if !(att <= o.max_attitude_error) {
        Some(Detail::new("attitude error rad", att, o.max_attitude_error))
    } else if !(joint <= o.max_joint_error) {
        Some(Detail::new("joint error rad", joint, o.max_joint_error))
    } else {
        None
    }
}

fn update(t: &mut Tracking, e: &Tracking, n: usize) {
    t.altitude_m = t.altitude_m.max(e.altitude_m);
    t.roll_rad = t.roll_rad.max(e.roll_rad);
    t.pitch_rad = t.pitch_rad.max(e.pitch_rad);
    t.yaw_rad = t.yaw_rad.max(e.yaw_rad);
    t.base_xy_drift_m = t.base_xy_drift_m.max(e.base_xy_drift_m);
    for j in 0..n {
        t.joints_rad[j] = t.joints_rad[j].max(e.joints_rad[j]);
    }
}

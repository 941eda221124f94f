//! `aerovdc fly`: the main thread of the flight runtime (thesis §10.3.3). It runs at the IMU
//! rate on a [`RateTimer`] (absolute deadlines, sleep then spin), reads the flight controller's
//! telemetry and the latest mocap and encoder samples, runs the estimator, the mission and the
//! controller, and sends the ESC pulses every cycle; the mocap (§10.3.1) and arm (§10.3.2)
//! threads run beside it. The fail-safes of §10.4 are in [`super::failsafe`].

use super::actuate::{Actuator, SaturationCounts};
use super::arm::{ArmCommand, ArmSample, ArmStats, ArmThread};
use super::estimate::{is_finite, Estimate, EstimateConfig};
use super::failsafe::{Cause, FailAction, FailSafe, FlightState, Trigger};
use super::fc::{FcLink, FcStats};
use super::log::{FlightLog, Row};
use super::mocap::{self, MocapOptions, MocapSample, MocapStats};
use super::signals;
use crate::link::{open_serial, JointEncoder, StreamStats};
use crate::rt::clock::now_ns;
use crate::rt::{
    apply_realtime, latest, LatencyHistogram, LatencySummary, RateTimer, RealtimeRequest,
};
use aerovdc_core::actuation::EscRange;
use aerovdc_core::control::{Actuation, Command, Controller, Measured, MAX_ARM};
use aerovdc_core::missions::{EeKinematics, Mission};
use aerovdc_core::vdc::task::wrap;
use aerovdc_model::Model;
use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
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
}

/// Everything `aerovdc fly` is told.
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
    /// Fly only the first seconds of the mission.
    pub duration: Option<f64>,
    /// Per-stream staleness limit (s).
    pub timeout_s: f64,
    pub startup_timeout_s: f64,
    pub max_position_error: f64,
    pub max_attitude_error: f64,
    pub max_joint_error: f64,
    pub fail_action: FailAction,
    pub descent_s: f64,
    pub descent_fraction: f64,
    /// Motor stop is held this long before exiting.
    pub stop_hold_s: f64,
    pub out: PathBuf,
    pub realtime: bool,
    pub estop_file: Option<PathBuf>,
    /// E-stop on a line on standard input (also when stdin is a terminal).
    pub estop_stdin: bool,
    pub gyro_lsb_per_dps: f64,
    pub encoder_counts_per_rev: f64,
}

/// Maximum |measured − desired| over the cycles flown in normal state.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Tracking {
    pub altitude_m: f64,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
    pub joints_rad: Vec<f64>,
    pub base_xy_drift_m: f64,
}

/// `summary.json` of a flight.
#[derive(Clone, Debug, Serialize)]
pub struct FlySummary {
    pub robot: String,
    pub mission: String,
    pub controller: String,
    pub rate_hz: f64,
    pub cycles: u64,
    pub log_rows: u64,
    pub flown_s: f64,
    pub deadline_misses: u64,
    pub skipped_deadlines: u64,
    pub outcome: String,
    pub failsafe: Option<Cause>,
    pub final_state: FlightState,
    pub max_abs_error: Tracking,
    pub saturation: SaturationCounts,
    pub nonfinite_commands: u64,
    pub fc: FcStats,
    pub arm: ArmStats,
    pub mocap: MocapStats,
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

fn say(line: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

/// Flies; returns the summary (also written to `out/summary.json`). The flight ended by a
/// fail-safe or E-stop when `summary.failsafe` is set.
pub fn run(robot: FlightRobot, opts: &FlyOptions) -> Result<FlySummary> {
    let FlightRobot {
        name: robot_name,
        model,
        mut controller,
        ee,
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
    let rotor_torques = controller.actuation() == Actuation::RotorTorques;
    let mut actuator = Actuator::new(&model, EscRange::default())?;
    let mut estimate = Estimate::new(EstimateConfig::default(), n).map_err(|e| anyhow!("{e}"))?;
    let encoder = JointEncoder::new(opts.encoder_counts_per_rev, 1.0, false)
        .map_err(|e| anyhow!("encoder: {e}"))?;
    signals::install().context("installing the SIGINT/SIGTERM handler")?;
    if opts.estop_stdin {
        signals::watch_stdin();
    }
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;

    // Links.
    let fc_port = open_serial(&opts.ports.fc, opts.baud, Duration::ZERO)?;
    let arm_port = open_serial(&opts.ports.arm, opts.baud, Duration::ZERO)?;
    let socket = mocap::open(&opts.mocap)
        .with_context(|| format!("opening the mocap UDP port {}", opts.mocap.port))?;
    let mut fc = FcLink::new(fc_port, opts.gyro_lsb_per_dps);
    let stop = Arc::new(AtomicBool::new(false));
    let arm_lost = Arc::new(AtomicBool::new(false));
    let (mocap_w, mut mocap_r) = latest::<MocapSample>();
    let (arm_w, mut arm_r) = latest::<ArmSample>();
    let (mut cmd_w, cmd_r) = latest::<ArmCommand>();
    let mocap_thread = mocap::spawn(socket, opts.mocap.clone(), mocap_w, stop.clone())?;
    let arm_thread = ArmThread {
        n_arm: n,
        encoder,
        rate_hz: 200.0,
    }
    .spawn(
        arm_port,
        cmd_r,
        arm_w,
        stop.clone(),
        arm_lost.clone(),
        Arc::new(Mutex::new(StreamStats::default())),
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

    // Start-up: wait for every stream before arming.
    let started = now_ns();
    let mut cycle = 0u64;
    let (first_mocap, first_arm) = loop {
        timer.wait();
        fc.poll()
            .context("flight-controller link during start-up")?;
        fc.request()
            .context("flight-controller link during start-up")?;
        cycle += 1;
        let t = fc.telemetry;
        if let (Some(a), Some(g), Some(mo), Some(ar)) =
            (t.attitude, t.gyro, mocap_r.read(), arm_r.read())
        {
            estimate.imu(a.0, g.0);
            break (mo, ar);
        }
        if signals::stop_requested() {
            stop.store(true, Ordering::SeqCst);
            bail!(
                "stopped by {} before arming",
                signals::signal_name().unwrap_or("signal")
            );
        }
        if now_ns() - started > (opts.startup_timeout_s * 1e9) as u64 {
            stop.store(true, Ordering::SeqCst);
            bail!(
                "no data within {} s of start-up: attitude {}, gyro {}, mocap {}, encoders {}",
                opts.startup_timeout_s,
                t.attitude.is_some(),
                t.gyro.is_some(),
                mocap_r.read().is_some(),
                arm_r.read().is_some()
            );
        }
    };
    estimate.mocap(&first_mocap.value);
    estimate.arm(&first_arm.value);
    let speeds0 = actuator.rotor_speeds();
    let measured0 = estimate.measured(&speeds0[..m]);
    let mission = Mission::load(&mission_name, &model, measured0.position)
        .map_err(|e| anyhow!("mission {mission_name}: {e}"))?
        .with_ee_kinematics(ee)
        .with_level_ee_reference(!controller.tracks_roll_pitch());
    let duration = opts
        .duration
        .unwrap_or(f64::INFINITY)
        .min(mission.duration());
    controller.reset(&measured0);
    let mut log = FlightLog::create(&opts.out.join("log.csv"), n, m)?;
    say(&format!(
        "ARMED robot={} mission={mission_name} controller={} rate={} Hz mono_ns={}",
        robot_name,
        controller.name(),
        opts.rate_hz,
        now_ns()
    ));

    let mut failsafe = FailSafe::new(opts.fail_action, opts.descent_s);
    let mut tracking = Tracking {
        joints_rad: vec![0.0; n],
        ..Default::default()
    };
    let mut compute = LatencyHistogram::new();
    let mut nonfinite = 0u64;
    let (mut last_mocap, mut last_arm) = (first_mocap.sequence, first_arm.sequence);
    let mut fc_lost = false;
    let mut complete = false;
    let mut timer_cycles = 0u64;
    let mut t;
    timer.reset();
    let t0 = now_ns();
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
        t = (now - t0) as f64 * 1e-9;
        // Advance the estimate to the start of this cycle under the pulses last sent (the rest,
        // to this cycle's send, follows before it).
        advance_to(&mut actuator, &mut last_sent, now);
        let mut triggers: Vec<(Trigger, String)> = Vec::new();

        if !fc_lost {
            if let Err(e) = fc.poll() {
                fc_lost = true;
                triggers.push((Trigger::FcLinkLost, format!("read: {e}")));
            }
        }
        let mut ages = [f64::NAN; 3];
        if let Some(s) = mocap_r.read() {
            if s.sequence != last_mocap {
                last_mocap = s.sequence;
                estimate.mocap(&s.value);
            }
            ages[1] = s.age_ns(now) as f64 * 1e-6;
        }
        if let Some(s) = arm_r.read() {
            if s.sequence != last_arm {
                last_arm = s.sequence;
                estimate.arm(&s.value);
            }
            ages[2] = s.age_ns(now) as f64 * 1e-6;
        }
        let tel = fc.telemetry;
        if let (Some(a), Some(g)) = (tel.attitude, tel.gyro) {
            estimate.imu(a.0, g.0);
            ages[0] = now.saturating_sub(a.1.min(g.1)) as f64 * 1e-6;
        }
        for (k, trigger) in [Trigger::StaleImu, Trigger::StaleMocap, Trigger::StaleArm]
            .into_iter()
            .enumerate()
        {
            if ages[k] * 1e6 > timeout_ns as f64 {
                triggers.push((trigger, format!("newest sample {:.1} ms old", ages[k])));
            }
        }
        if arm_lost.load(Ordering::SeqCst) {
            triggers.push((Trigger::ArmLinkLost, "arm link read/write error".into()));
        }
        if signals::stop_requested() {
            let s = signals::signal_name().unwrap_or("signal");
            triggers.push((Trigger::EStop, s.into()));
        }
        if let Some(f) = &opts.estop_file {
            if cycle.is_multiple_of(17) && f.exists() {
                triggers.push((Trigger::EStop, format!("file {}", f.display())));
            }
        }
        if signals::stdin_requested() {
            triggers.push((Trigger::EStop, "line on standard input".into()));
        }

        let vbat = tel.vbat.map(|v| v.0).unwrap_or(NOMINAL_VBAT);
        let speeds = actuator.rotor_speeds();
        let measured = estimate.measured(&speeds[..m]);
        let desired = mission.desired_with_feedback(t.min(mission.duration()), &measured);
        let mut command = Command::zero(controller.actuation());
        let mut pwm = actuator.stop();
        if failsafe.state == FlightState::Normal && triggers.is_empty() {
            match step(
                controller.as_mut(),
                &mut actuator,
                t,
                dt,
                &measured,
                &desired,
                &speeds,
                vbat,
            ) {
                Ok((c, p)) => {
                    let errs = errors(
                        &measured,
                        desired.as_ref().unwrap_or(&Default::default()),
                        n,
                    );
                    if let Some(why) = beyond(&errs, opts) {
                        triggers.push((Trigger::TrackingDeviation, why));
                    } else {
                        update(&mut tracking, &errs);
                        command = c;
                        pwm = p;
                    }
                }
                Err(e) => {
                    nonfinite += 1;
                    triggers.push((Trigger::NonFinite, format!("{e:#}")));
                }
            }
        }
        for (trigger, detail) in triggers {
            let name = serde_json::to_string(&trigger).unwrap_or_default();
            if failsafe.trigger(trigger, detail.clone(), t, now, cycle) {
                say(&format!(
                    "FAILSAFE trigger={} state={:?} t={t:.4} mono_ns={now} cycle={cycle} detail={detail}",
                    name.trim_matches('"'),
                    failsafe.state
                ));
            }
        }
        if failsafe.state == FlightState::Normal && t >= duration {
            complete = true;
            failsafe.state = FlightState::MotorStop { since_ns: now };
            say(&format!("COMPLETE t={t:.4} mono_ns={now}"));
        }
        failsafe.tick(now);
        let enabled = failsafe.state == FlightState::Normal;
        if let FlightState::ControlledDescent { .. } = failsafe.state {
            pwm = match actuator.fixed_thrust(opts.descent_fraction, vbat) {
                Ok(p) => p,
                Err(_) => actuator.stop(),
            };
        }
        if let FlightState::MotorStop { .. } = failsafe.state {
            pwm = actuator.stop();
        }
        if !fc_lost {
            if let Err(e) = fc.command(&pwm) {
                fc_lost = true;
                let detail = format!("write: {e}");
                if failsafe.trigger(Trigger::FcLinkLost, detail.clone(), t, now, cycle) {
                    say(&format!(
                        "FAILSAFE trigger=fc_link_lost state={:?} t={t:.4} mono_ns={now} cycle={cycle} detail={detail}",
                        failsafe.state
                    ));
                }
                pwm = actuator.stop();
            }
        }
        // Until now the previous pulses were applied; from now on these.
        let sent_ns = now_ns();
        advance_to(&mut actuator, &mut last_sent, sent_ns);
        last_sent = Some((pwm, vbat, sent_ns));
        cmd_w.publish(ArmCommand {
            enabled,
            torques: if enabled {
                command.joint_torques
            } else {
                [0.0; MAX_ARM]
            },
        });
        let d = desired.clone().unwrap_or_default();
        let compute_ns = now_ns().saturating_sub(now);
        compute.record(compute_ns);
        let torques = command.joint_torques;
        log.write(&Row {
            cycle,
            t,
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
            joints: &measured.joints[..n],
            joints_d: &d.joints[..n],
            joint_torques: &torques[..n],
            pwm: &pwm[..m],
            vbat,
            ages_ms: ages,
        })
        .context("writing the flight log")?;
        cycle += 1;
        let stopped_for = match failsafe.state {
            FlightState::MotorStop { since_ns } => Some(now.saturating_sub(since_ns)),
            _ => None,
        };
        if fc_lost || stopped_for.is_some_and(|s| s as f64 * 1e-9 >= opts.stop_hold_s) {
            break;
        }
    }

    stop.store(true, Ordering::SeqCst);
    let arm = arm_thread.join().unwrap_or_default();
    let mocap = mocap_thread.join().unwrap_or_default();
    timer
        .lateness()
        .write_csv(opts.out.join("wake_lateness.csv"))
        .context("writing wake_lateness.csv")?;
    compute
        .write_csv(opts.out.join("cycle_latency.csv"))
        .context("writing cycle_latency.csv")?;
    let summary = FlySummary {
        robot: robot_name.clone(),
        mission: mission_name,
        controller: controller.name().to_string(),
        rate_hz: opts.rate_hz,
        cycles: timer_cycles,
        log_rows: log.rows,
        flown_s: t,
        deadline_misses: timer.misses(),
        skipped_deadlines: timer.skipped(),
        outcome: match (&failsafe.cause, complete) {
            (Some(c), _) => format!("failsafe: {:?}", c.trigger),
            (None, true) => "complete".into(),
            (None, false) => "stopped".into(),
        },
        failsafe: failsafe.cause.clone(),
        final_state: failsafe.state,
        max_abs_error: tracking,
        saturation: actuator.saturation,
        nonfinite_commands: nonfinite,
        fc: fc.stats(),
        arm,
        mocap,
        wake_lateness: timer.lateness().summary().into(),
        cycle_compute: compute.summary().into(),
        realtime,
    };
    let _ = rotor_torques;
    std::fs::write(
        opts.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)? + "\n",
    )
    .context("writing summary.json")?;
    Ok(summary)
}

/// The battery voltage assumed until MSP_ANALOG answers (6S nominal, V).
const NOMINAL_VBAT: f64 = 22.2;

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
) -> Result<(Command, [u16; 8])> {
    if !is_finite(measured) {
        bail!("non-finite measurement");
    }
    let desired = desired.as_ref().map_err(|e| anyhow!("desired: {e}"))?;
    let c = controller
        .step(t, dt, measured, desired)
        .map_err(|e| anyhow!("controller: {e}"))?;
    if !c.is_finite() {
        bail!("non-finite controller command");
    }
    let p = actuator.pwm(&c, speeds, vbat)?;
    Ok((c, p))
}

fn errors(m: &Measured, d: &aerovdc_core::control::Desired, n: usize) -> Tracking {
    Tracking {
        altitude_m: (m.position[2] - d.base_position.value[2]).abs(),
        roll_rad: wrap(m.euler[0] - d.base_euler.value[0]).abs(),
        pitch_rad: wrap(m.euler[1] - d.base_euler.value[1]).abs(),
        yaw_rad: wrap(m.euler[2] - d.base_euler.value[2]).abs(),
        joints_rad: (0..n).map(|j| (m.joints[j] - d.joints[j]).abs()).collect(),
        base_xy_drift_m: (m.position[0] - d.base_position.value[0])
            .hypot(m.position[1] - d.base_position.value[1]),
    }
}

fn beyond(e: &Tracking, o: &FlyOptions) -> Option<String> {
    let pos = e.altitude_m.max(e.base_xy_drift_m);
    let att = e.roll_rad.max(e.pitch_rad).max(e.yaw_rad);
    let joint = e.joints_rad.iter().copied().fold(0.0, f64::max);
    if pos.is_nan() || pos > o.max_position_error {
        Some(format!(
            "position error {pos:.3} m > {} m",
            o.max_position_error
        ))
    } else if att.is_nan() || att > o.max_attitude_error {
        Some(format!(
            "attitude error {att:.3} rad > {} rad",
            o.max_attitude_error
        ))
    } else if joint.is_nan() || joint > o.max_joint_error {
        Some(format!(
            "joint error {joint:.3} rad > {} rad",
            o.max_joint_error
        ))
    } else {
        None
    }
}

fn update(t: &mut Tracking, e: &Tracking) {
    t.altitude_m = t.altitude_m.max(e.altitude_m);
    t.roll_rad = t.roll_rad.max(e.roll_rad);
    t.pitch_rad = t.pitch_rad.max(e.pitch_rad);
    t.yaw_rad = t.yaw_rad.max(e.yaw_rad);
    t.base_xy_drift_m = t.base_xy_drift_m.max(e.base_xy_drift_m);
    for (a, b) in t.joints_rad.iter_mut().zip(&e.joints_rad) {
        *a = a.max(*b);
    }
}

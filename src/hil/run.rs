//! The emulator's real-time loop: a 1 kHz [`RateTimer`] drives everything in one thread.
//! Each tick services the flight-controller and arm links, steps the plant by the real time
//! elapsed (RK4 substeps of `sim::Simulator`), streams encoder counts every 5 ms and mocap
//! poses every 1/120 s. The plant holds its initial hover until the first MSP_SET_MOTOR with a
//! pulse above the ESC threshold ("armed"); with `--ground` it rests on the ground instead
//! (`aerovdc_sim::ground`, motors off) and runs from the first tick.
//!
//! Events are printed as lines (`HIL_PORTS`, `ARMED`, `MOTOR_CUT`, `MOCAP_STOPPED`, `MOCAP_JUMP`,
//! `FC_CLOSED`), and the counters as one `HIL_STATS {json}` line at exit (SIGINT, SIGTERM or
//! `--duration`).

use super::arm::{ArmEmuStats, ArmEmulator};
use super::corrupt::{CorruptIo, Corrupter, Injected};
use super::fc::{FcEmuConfig, FcEmuStats, FcEmulator, FcView};
use super::mocap::{MocapEmuStats, MocapSender, MocapStream};
use super::pty::open_pty;
use super::say;
use crate::robots::RobotInfo;
use crate::sim_robot::SimRobot;
use aerovdc_core::control::MAX_ARM;
use aerovdc_flight::link::JointEncoder;
use aerovdc_flight::motor_slots::SlotMap;
use aerovdc_flight::rt::clock::now_ns;
use aerovdc_flight::rt::RateTimer;
use aerovdc_flight::{signals, Ports};
use aerovdc_model::Model;
use aerovdc_sim::ReferenceRobot;
use aerovdc_sim::Robot;
use aerovdc_sim::{Plant, PlantConfig, PlantInput, Simulator};
use anyhow::{anyhow, Context, Result};
use serde::Serialize;
use std::net::SocketAddr;
use std::path::PathBuf;

/// What `aerovdc hil` is told.
#[derive(Clone, Debug)]
pub struct HilOptions {
    pub robot: String,
    /// Where the mocap datagrams go (`fly --mocap-port`): an address, or a multicast group.
    pub mocap_to: SocketAddr,
    /// Where they leave from (and the emulated NatNet server's command address).
    pub mocap_from: SocketAddr,
    /// AVP1, or NatNet of a bitstream version, up axis and rigid body.
    pub mocap_stream: MocapStream,
    /// Send one pose this far off (m, along x) at this time (s): a jump `fly` must drop.
    pub mocap_jump: Option<(f64, f64)>,
    /// Write the port paths here as JSON ([`Ports`]).
    pub ports_file: Option<PathBuf>,
    pub duration: Option<f64>,
    pub corrupt_rate: f64,
    pub seed: u64,
    pub stop_mocap_after: Option<f64>,
    pub close_fc_after: Option<f64>,
    pub gyro_lsb_per_dps: f64,
    pub encoder_counts_per_rev: f64,
    /// The emulated firmware's motor cut after this long without MSP_SET_MOTOR (ms); `None`:
    /// no cut, as in stock firmware.
    pub motor_cut_ms: Option<f64>,
    /// Added to the roll and pitch the flight controller reports (rad): a misaligned board.
    pub fc_attitude_bias_rad: [f64; 2],
    /// The emulated firmware's MSP task rate (runs/s); `None`: every command at once.
    pub msp_rate_hz: Option<f64>,
    /// Commands served per MSP task run (Betaflight: 1).
    pub msp_commands_per_run: usize,
    /// The flight-controller board turned on the airframe by this yaw (degrees).
    pub fc_board_yaw_deg: f64,
    /// The ESC wiring: the MSP_SET_MOTOR slot (1-based) of each rotor; empty: 1, 2, …
    pub motor_slots: Vec<usize>,
    /// Start at rest on the ground (landing gear and ground contact, `aerovdc_sim::ground`)
    /// instead of hovering frozen until armed.
    pub ground: bool,
}

#[derive(Serialize)]
struct HilStats {
    sim_time_s: f64,
    armed: bool,
    plant_error: Option<String>,
    final_position: [f64; 3],
    final_euler: [f64; 3],
    /// The pulses applied when the emulator stopped (µs).
    final_pwm: [f64; 8],
    fc: FcEmuStats,
    fc_injected: Injected,
    arm: ArmEmuStats,
    arm_injected: Injected,
    mocap: MocapEmuStats,
    timer_misses: u64,
}

/// Runs until SIGINT/SIGTERM or `duration`.
pub fn run(info: &'static RobotInfo, opts: &HilOptions) -> Result<()> {
    run_on(SimRobot::Compiled(info), opts)
}

/// The same for a compiled-in robot or a URDF (whose plant runs on the interpreted reference).
pub fn run_on(robot: SimRobot, opts: &HilOptions) -> Result<()> {
    match robot {
        SimRobot::Compiled(info) => with_robot!(info.module, run_compiled, robot, opts)
            .ok_or_else(|| anyhow!("robot {} is not compiled in", info.module))?,
        SimRobot::Interpreted { model, .. } => {
            let nj = model.n_arm() + model.n_rotors();
            with_joint_count!(nj, run_interpreted, robot, model, opts).ok_or_else(|| {
                anyhow!("{nj} joints (arm + rotors); the interpreted path supports 5 to 20")
            })?
        }
    }
}

fn run_compiled<R: Robot<NJ, ND> + Default, const NJ: usize, const ND: usize>(
    robot: SimRobot,
    opts: &HilOptions,
) -> Result<()> {
    let model = robot.model()?;
    let ground = hil_ground(&robot, &model, opts)?;
    run_robot::<R, NJ, ND>(R::default(), model, ground, opts)
}

/// The ground of `--ground`, the arm at zero.
fn hil_ground(
    robot: &SimRobot,
    model: &Model,
    opts: &HilOptions,
) -> Result<Option<aerovdc_sim::Ground>> {
    opts.ground
        .then(|| crate::sim::ground_for(robot, model, &vec![0.0; model.n_arm()]))
        .transpose()
}

fn run_interpreted<const NJ: usize, const ND: usize>(
    robot: SimRobot,
    model: &Model,
    opts: &HilOptions,
) -> Result<()> {
    let plant_robot = ReferenceRobot::<NJ, ND>::new(model.clone())?;
    let ground = hil_ground(&robot, model, opts)?;
    run_robot::<ReferenceRobot<NJ, ND>, NJ, ND>(plant_robot, model.clone(), ground, opts)
}

fn run_robot<R: Robot<NJ, ND>, const NJ: usize, const ND: usize>(
    plant_robot: R,
    model: Model,
    ground: Option<aerovdc_sim::Ground>,
    opts: &HilOptions,
) -> Result<()> {
    let (n, m) = (model.n_arm(), model.n_rotors());
    let cfg = PlantConfig {
        ground,
        ..PlantConfig::default()
    };
    let plant = Plant::new(plant_robot, model.clone(), cfg).map_err(|e| anyhow!("plant: {e}"))?;
    let s0 = match ground {
        Some(_) => aerovdc_sim::PlantState::rest([0.0; 3]),
        None => plant.hover_state([0.0; 3]),
    };
    let mut sim = Simulator::new(plant, s0).map_err(|e| anyhow!("simulator: {e}"))?;
    signals::install().context("installing the signal handler")?;

    let fc_pty = open_pty().context("openpty for the flight controller")?;
    let arm_pty = open_pty().context("openpty for the arm MCU")?;
    let ports = Ports {
        fc: fc_pty.slave_path.clone(),
        arm: arm_pty.slave_path.clone(),
        mocap_port: opts.mocap_to.port(),
    };
    let corrupter = |k: u64| Corrupter::new(opts.corrupt_rate, opts.seed.wrapping_add(k));
    let slots = if opts.motor_slots.is_empty() {
        SlotMap::identity(m)
    } else {
        SlotMap::new(&opts.motor_slots, m).map_err(|e| anyhow!("--motor-slots: {e}"))?
    };
    if let Some(r) = opts.msp_rate_hz {
        if !(r.is_finite() && r > 0.0) || opts.msp_commands_per_run == 0 {
            return Err(anyhow!(
                "--msp-rate-hz {r} and --msp-commands-per-run {} must be positive",
                opts.msp_commands_per_run
            ));
        }
    }
    let mut fc = Some(FcEmulator::new(
        CorruptIo {
            inner: fc_pty.master,
            corrupter: corrupter(1),
        },
        FcEmuConfig {
            gyro_lsb_per_dps: opts.gyro_lsb_per_dps,
            stop_us: 1000.0,
            motors: m,
            slots,
            board_yaw_deg: opts.fc_board_yaw_deg,
            msp_rate_hz: opts.msp_rate_hz,
            commands_per_run: opts.msp_commands_per_run,
            timeout_ns: opts.motor_cut_ms.map(|ms| (ms.max(0.0) * 1e6) as u64),
        },
    ));
    let _fc_slave = fc_pty.slave;
    let encoder = JointEncoder::new(opts.encoder_counts_per_rev, 1.0, false)
        .map_err(|e| anyhow!("encoder: {e}"))?;
    let mut arm = ArmEmulator::new(
        CorruptIo {
            inner: arm_pty.master,
            corrupter: corrupter(2),
        },
        n,
        encoder,
    );
    let _arm_slave = arm_pty.slave;
    let mut mocap = MocapSender::new(
        opts.mocap_from,
        opts.mocap_to,
        opts.mocap_stream.clone(),
        corrupter(3),
    )
    .with_context(|| format!("mocap socket from {} to {}", opts.mocap_from, opts.mocap_to))?;
    let mocap_from = mocap.local_addr()?;
    if let Some(path) = &opts.ports_file {
        std::fs::write(path, serde_json::to_string(&ports)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    say(&format!(
        "HIL_PORTS fc={} arm={} mocap={} mocap_from={mocap_from}",
        ports.fc, ports.arm, opts.mocap_to
    ));
    let mut jump_pending = opts.mocap_jump;

    let dt = 1e-3;
    let mut timer = RateTimer::new(1000.0).map_err(|e| anyhow!("{e}"))?;
    let start = now_ns();
    let mut armed = false;
    let mut plant_error: Option<String> = None;
    let mut next_mocap = 0.0;
    let mut next_encoder = 0.0;
    let mut fc_stats: Option<(FcEmuStats, Injected)> = None;
    let mut mocap_stopped = false;
    let mut last_pwm = [1000.0; 8];
    loop {
        let tick = timer.wait();
        let now = tick.start_ns;
        let wall = (now - start) as f64 * 1e-9;
        if signals::stop_requested() || opts.duration.is_some_and(|d| wall >= d) {
            break;
        }
        let s = *sim.state();
        let electrical_v = |pwm: &[f64]| {
            sim.plant()
                .electrical(sim.state(), &PlantInput::pwm(pwm, &[]))
                .map(|e| e.battery_voltage)
                .unwrap_or(f64::NAN)
        };
        if let Some(f) = fc.as_mut() {
            let view = FcView {
                euler: [
                    s.euler[0] + opts.fc_attitude_bias_rad[0],
                    s.euler[1] + opts.fc_attitude_bias_rad[1],
                    s.euler[2],
                ],
                gyro: [s.velocity[3], s.velocity[4], s.velocity[5]],
                vbat: electrical_v(&f.pwm[..m]),
            };
            f.service(now, &view);
            if !armed && f.armed(cfg.esc.threshold_us) {
                armed = true;
                say(&format!("ARMED mono_ns={now}"));
            }
        }
        if let (Some(after), Some(f)) = (opts.close_fc_after, fc.as_ref()) {
            if wall >= after {
                fc_stats = Some((f.final_stats(), f.injected()));
                // Stamped before the close: `fly` may see the hang-up within microseconds.
                let closing = now_ns();
                fc = None;
                say(&format!("FC_CLOSED mono_ns={closing}"));
            }
        }
        arm.service(now);
        mocap.service();
        // A closed link leaves the firmware applying the last pulses, unless it cuts them.
        let pwm = match (&fc, opts.motor_cut_ms) {
            (Some(f), _) => f.pwm,
            (None, None) => last_pwm,
            (None, Some(_)) => [1000.0; 8],
        };
        last_pwm = pwm;
        if (armed || ground.is_some()) && plant_error.is_none() {
            let mut torques = [0.0; MAX_ARM];
            torques[..n].copy_from_slice(&arm.torques[..n]);
            let input = PlantInput::pwm(&pwm[..m], &torques[..n]);
            let span = (dt * (1 + tick.skipped) as f64).min(0.02);
            if let Err(e) = sim.advance(&input, span, |_, _| {}) {
                say(&format!("PLANT_ERROR {e}"));
                plant_error = Some(e.to_string());
            }
        }
        let s = *sim.state();
        if wall >= next_encoder {
            next_encoder += 0.005;
            if next_encoder < wall {
                next_encoder = wall + 0.005;
            }
            arm.send_encoders(&s.joints[..n], (wall * 1e6) as u64);
        }
        let mocap_on = opts.stop_mocap_after.is_none_or(|a| wall < a);
        if !mocap_on && !mocap_stopped {
            mocap_stopped = true;
            say(&format!("MOCAP_STOPPED mono_ns={now}"));
        }
        if mocap_on && wall >= next_mocap {
            next_mocap += 1.0 / 120.0;
            if next_mocap < wall {
                next_mocap = wall + 1.0 / 120.0;
            }
            let mut offset = [0.0; 3];
            if let Some((at, metres)) = jump_pending {
                if wall >= at {
                    offset[0] = metres;
                    jump_pending = None;
                    say(&format!("MOCAP_JUMP m={metres} mono_ns={now}"));
                }
            }
            mocap.send(wall, s.position, s.euler, offset);
        }
    }
    let (fc_final, fc_injected) = match (fc.as_ref(), fc_stats) {
        (Some(f), _) => (f.final_stats(), f.injected()),
        (None, Some(s)) => s,
        (None, None) => (FcEmuStats::default(), Injected::default()),
    };
    let s = sim.state();
    let stats = HilStats {
        sim_time_s: sim.time(),
        armed,
        plant_error,
        final_position: s.position,
        final_euler: s.euler,
        final_pwm: last_pwm,
        fc: fc_final,
        fc_injected,
        arm: arm.final_stats(),
        arm_injected: arm.injected(),
        mocap: mocap.stats,
        timer_misses: timer.misses(),
    };
    say(&format!("HIL_STATS {}", serde_json::to_string(&stats)?));
    Ok(())
}

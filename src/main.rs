//! The `aerovdc` command line.

use aerovdc::eval::{eval_generated, eval_reference, StatesJson};
use aerovdc_model::load_model;
use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Counts the allocations of `fly`'s real-time threads (`summary.json` `allocations`).
#[global_allocator]
static ALLOCATOR: aerovdc_flight::rt::alloc_count::CountingAlloc =
    aerovdc_flight::rt::alloc_count::CountingAlloc;

#[derive(Parser)]
#[command(
    name = "aerovdc",
    version,
    about = "Virtual Decomposition Control compiler and runtime for aerial manipulators"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a URDF and print its bodies, DOFs, rotors, mass, hover thrust and under-actuation.
    Check {
        /// The URDF file (or `--urdf FILE`, as the other commands take it).
        #[arg(required_unless_present = "urdf_flag")]
        urdf: Option<PathBuf>,
        #[arg(long = "urdf", id = "urdf_flag", conflicts_with = "urdf")]
        urdf_flag: Option<PathBuf>,
    },
    /// Inverse dynamics (3.31)-(3.32) for a list of states, as JSON (docs/conventions.md).
    Eval {
        /// Evaluate the interpreted reference model of this URDF.
        #[arg(long, conflicts_with = "robot", required_unless_present = "robot")]
        urdf: Option<PathBuf>,
        /// Evaluate the generated code of robots/NAME.urdf, compiled in.
        #[arg(long)]
        robot: Option<String>,
        /// States file (JSON): {"states": [...]}.
        #[arg(long)]
        states: PathBuf,
        /// Add the rotor aerodynamic wrenches of (3.28).
        #[arg(long)]
        aero: bool,
    },
    /// Per-call latency of each generated kernel beside its interpreted twin, in one run.
    Bench {
        /// A compiled-in robot (robots/NAME.urdf).
        #[arg(long, default_value = "thesis_sim_octo_arm2")]
        robot: String,
        /// Only this kernel (default: every kernel).
        #[arg(long)]
        kernel: Option<String>,
        /// Print one JSON object {"kernels": {NAME: {"generated_ns", "generated_p99_ns", "reference_ns", ...}}}.
        #[arg(long)]
        json: bool,
        /// Measuring time per kernel and implementation, in milliseconds.
        #[arg(long, default_value_t = 300)]
        budget_ms: u64,
        /// Instead of timing, call the generated kernel this many times (for callgrind).
        #[arg(long, requires = "kernel")]
        calls: Option<u64>,
        /// --calls: call the kernel's batched form `NAME_x4` instead (4 states per call).
        #[arg(long, requires = "calls")]
        batched: bool,
        /// Measure the fixed-rate loop instead (§10.3.3): lateness percentiles of empty cycles.
        #[arg(long = "loop")]
        loop_mode: bool,
        /// --loop: the rate (Hz).
        #[arg(long, default_value_t = 340.0)]
        rate: f64,
        /// --loop: cycles to run.
        #[arg(long, default_value_t = 3400)]
        cycles: usize,
        /// --loop: busy-wait this long before each deadline (µs).
        #[arg(long, default_value_t = aerovdc_flight::rt::DEFAULT_SPIN_MARGIN_US)]
        spin_us: f64,
        /// --loop: ask for SCHED_FIFO and mlockall first (refusals are reported, not fatal).
        #[arg(long)]
        realtime: bool,
    },
    /// The flight runtime (thesis Ch. 10): fly a mission over the serial links of a real
    /// aircraft or of `aerovdc hil` (docs/flight.md).
    Fly(Box<FlyArgs>),
    /// Emulate the flight controller, the arm MCU and the mocap over ptys and UDP, backed by
    /// the simulated plant in real time (docs/flight.md).
    Hil(Box<HilArgs>),
    /// PROPELLERS OFF: spin each rotor in turn at a low pulse over MSP_SET_MOTOR, to confirm
    /// the rotor → motor slot map and the spin directions on the bench (docs/flight.md).
    MotorTest(MotorTestArgs),
    /// Print (or write) the hardware file `fly --hardware` reads, with its defaults and comments.
    InitHardware {
        /// Write the file here instead of printing it.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Fit the thrust → PWM map (11.1) to a CSV of (pwm_us, thrust_n) samples.
    IdentifyThrust {
        /// The CSV file.
        csv: PathBuf,
    },
    /// Fly a built-in mission on the simulated plant (thesis §11.1): CSV log, PNG plots,
    /// summary.json and a table of maximum errors beside the thesis' numbers.
    Sim {
        /// A compiled-in robot (robots/NAME.urdf).
        #[arg(long, default_value = "thesis_sim_octo_arm2")]
        robot: String,
        /// Any URDF instead, without a rebuild: plant and controller on the interpreted
        /// reference (correct, and much slower than a compiled-in robot).
        #[arg(long, conflicts_with = "robot")]
        urdf: Option<PathBuf>,
        #[command(flatten)]
        flight: MissionArgs,
        /// The controller's feedback: the true state, the sensors of Ch. 10 at their rates with
        /// the velocity estimator, or those with noise and latency too.
        #[arg(long, value_enum, default_value = "perfect")]
        sensors: aerovdc::sim::Sensors,
        /// The rotor drive: a speed-controlled ESC on the true speeds, the same speed loop on the
        /// model-based speed estimate as `aerovdc fly` drives it, or the open-loop thrust → PWM
        /// map.
        #[arg(long, value_enum, default_value = "speed-loop")]
        esc: aerovdc::sim::EscMode,
        /// Shorthand for --sensors noisy.
        #[arg(long, conflicts_with = "sensors")]
        noise: bool,
        /// The seed of the sensor noise: the same seed gives the same logs, bit for bit
        /// (docs/logs.md).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The log files: log.csv, log.mcap (Foxglove, PlotJuggler) or both (docs/logs.md).
        #[arg(long, default_value = "csv")]
        log: aerovdc_log::LogFormat,
        /// Output directory.
        #[arg(long, default_value = "sim-out")]
        out: PathBuf,
    },
    /// Run a campaign of simulations (docs/campaigns.md): grids or random draws of payloads,
    /// model errors, seeds, battery states and gains; one results table, figures.
    Sweep(SweepArgs),
    /// Print (or write) a controller configuration derived from a URDF's model, as a commented
    /// TOML in the format of robots/NAME.toml (aerovdc_core::vdc::defaults).
    InitConfig {
        /// The URDF file.
        urdf: PathBuf,
        /// I, II, III or IV.
        #[arg(long, default_value = "I")]
        scenario: String,
        /// With the rotors as bodies (Ch. 8) instead of lumped into the base (Ch. 6–7).
        #[arg(long)]
        rotor_dynamics: bool,
        /// Write the file here instead of printing it.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print the Rust the compiler generates for a URDF (stdout) and its op counts (stderr).
    Gen {
        /// The URDF file.
        urdf: PathBuf,
        /// Print only this kernel's function.
        #[arg(long)]
        kernel: Option<String>,
        /// The path the module takes its math from (`super::math` is what this repository's
        /// build compiles in).
        #[arg(long, default_value = "aerovdc_math")]
        math: String,
    },
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Bench {
            loop_mode: true,
            rate,
            cycles,
            spin_us,
            realtime,
            ..
        } => {
            if realtime {
                let request = aerovdc_flight::rt::RealtimeRequest::flight(80);
                println!("{}", aerovdc_flight::rt::apply_realtime(&request));
            }
            let report = aerovdc_flight::rt::measure_loop(rate, cycles, spin_us)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            println!("{report}");
        }
        Command::Fly(args) => return fly(*args),
        Command::MotorTest(args) => return motor_test(args),
        Command::InitHardware { out } => {
            let text = aerovdc_flight::hardware::default_toml();
            match out {
                Some(path) => {
                    std::fs::write(&path, &text)
                        .with_context(|| format!("writing {}", path.display()))?;
                    println!("wrote {}", path.display());
                }
                None => print!("{text}"),
            }
        }
        Command::Hil(args) => {
            let target = match &args.urdf {
                Some(path) => aerovdc::sim::SimRobot::from_urdf(path)?,
                None => aerovdc::sim::SimRobot::Compiled(find_robot(&args.robot)?),
            };
            aerovdc::hil::run_on(target, &args.options()?)?;
        }
        Command::IdentifyThrust { csv } => {
            let id = aerovdc_flight::thrust_fit::identify_from_csv(&csv)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            println!("{id}");
        }
        Command::Sim {
            robot,
            urdf,
            flight,
            sensors,
            esc,
            noise,
            seed,
            log,
            out,
        } => {
            let target = match &urdf {
                Some(path) => {
                    eprintln!(
                        "{}: not compiled in; plant and controller on the interpreted reference",
                        path.display()
                    );
                    aerovdc::sim::SimRobot::from_urdf(path)?
                }
                None => aerovdc::sim::SimRobot::Compiled(find_robot(&robot)?),
            };
            let controller = flight
                .scenario
                .as_deref()
                .map(|s| {
                    aerovdc::sim::ControllerChoice::parse(s).ok_or_else(|| {
                        anyhow::anyhow!("--scenario {s}: expected I, II, III, IV or pid")
                    })
                })
                .transpose()?;
            let opts = aerovdc::sim::SimOptions {
                robot,
                mission: flight.mission.clone(),
                controller,
                rotor_dynamics: flight.rotor_form(),
                config: flight.config.clone(),
                sensors: if noise {
                    aerovdc::sim::Sensors::Noisy
                } else {
                    sensors
                },
                esc,
                seed,
                log,
                out: out.clone(),
                progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
            };
            let summary = aerovdc::sim::run_on(target, &opts)?;
            print!("{}", aerovdc::sim::table(&summary));
            println!(
                "wrote {}/{{{}summary.json, *.png}}",
                out.display(),
                log_files(log)
            );
            if summary.diverged {
                anyhow::bail!("the run diverged");
            }
        }
        Command::Sweep(args) => sweep(args)?,
        Command::InitConfig {
            urdf,
            scenario,
            rotor_dynamics,
            out,
        } => {
            use aerovdc_core::vdc::config::Scenario;
            use aerovdc_core::vdc::defaults::{default_config, to_commented_toml};
            let model = load_model(&urdf)?;
            let scenario = match scenario.as_str() {
                "I" => Scenario::I,
                "II" => Scenario::II,
                "III" => Scenario::III,
                "IV" => Scenario::IV,
                other => anyhow::bail!("--scenario {other}: expected I, II, III or IV"),
            };
            let config = default_config(&model, scenario, rotor_dynamics);
            config
                .clone()
                .validate(&model, urdf.display())
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let text = to_commented_toml(&config, &model);
            match out {
                Some(path) => {
                    std::fs::write(&path, &text)
                        .with_context(|| format!("writing {}", path.display()))?;
                    println!("wrote {}", path.display());
                }
                None => print!("{text}"),
            }
        }
        Command::Check { urdf, urdf_flag } => {
            let urdf = urdf.or(urdf_flag).expect("clap requires one");
            let model = load_model(&urdf)?;
            print!("{}", aerovdc::check::summary(&model));
        }
        Command::Eval {
            urdf,
            robot,
            states,
            aero,
        } => {
            let text = std::fs::read_to_string(&states)
                .with_context(|| format!("cannot read states file {}", states.display()))?;
            let input: StatesJson = serde_json::from_str(&text)
                .with_context(|| format!("{}: not a valid states document", states.display()))?;
            let results = match (urdf, robot) {
                (Some(urdf), _) => eval_reference(&load_model(&urdf)?, &input, aero),
                (None, Some(name)) => eval_generated(find_robot(&name)?, &input, aero),
                (None, None) => unreachable!("clap requires --urdf or --robot"),
            }
            .with_context(|| format!("{}", states.display()))?;
            println!("{}", serde_json::to_string(&results)?);
        }
        Command::Bench {
            robot,
            kernel,
            calls: Some(calls),
            batched,
            ..
        } => {
            let info = find_robot(&robot)?;
            let kernel = kernel.as_deref().unwrap_or("inverse_dynamics");
            let run = if batched {
                aerovdc::bench::run_batched_calls
            } else {
                aerovdc::bench::run_calls
            };
            let sum = run(info, &info.model()?, kernel, calls).map_err(anyhow::Error::msg)?;
            let form = if batched { "_x4" } else { "" };
            println!("{calls} calls of {kernel}{form}: checksum {sum:e}");
        }
        Command::Bench {
            robot,
            kernel,
            json,
            budget_ms,
            calls: None,
            ..
        } => run_bench(&robot, kernel.as_deref(), json, budget_ms)?,
        Command::Gen { urdf, kernel, math } => {
            let generated = aerovdc::generate::generate(&urdf, kernel.as_deref(), &math)?;
            print!("{}", generated.source);
            eprint!("{}", generated.table);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `aerovdc sweep SPEC.toml` and `aerovdc sweep merge SPEC.toml SHARD.csv…`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// The campaign file (docs/campaigns.md).
    #[arg(required = true)]
    spec: Option<PathBuf>,
    /// Output directory: results.csv (or results-shard-I-of-N.csv), timing.json, figures.
    #[arg(long, default_value = "sweep-out")]
    out: PathBuf,
    /// Run only shard I of N (0 ≤ I < N): the runs whose id ≡ I (mod N).
    #[arg(long)]
    shard: Option<aerovdc::sweep::Shard>,
    /// Threads (default: RAYON_NUM_THREADS, else one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Also write every run's `aerovdc sim` outputs into OUT/runs/ID/.
    #[arg(long)]
    keep_runs: bool,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join the shards' tables of a campaign into OUT/results.csv (the unsharded table) and
    /// draw its figures.
    Merge {
        /// The campaign file the shards ran.
        spec: PathBuf,
        /// The shards' tables.
        #[arg(required = true)]
        tables: Vec<PathBuf>,
        #[arg(long, default_value = "sweep-out")]
        out: PathBuf,
    },
}

fn sweep(args: SweepArgs) -> Result<()> {
    use aerovdc::sweep::{self, Shard, Spec};
    if let Some(SweepCommand::Merge { spec, tables, out }) = args.merge {
        let spec = Spec::load(&spec)?;
        let (table, plots) = sweep::merge(&spec, &out, &tables)?;
        println!("wrote {} ({} runs)", table.display(), spec.runs.len());
        for p in plots {
            println!("wrote {}", p.display());
        }
        return Ok(());
    }
    let spec = Spec::load(&args.spec.expect("clap requires SPEC"))?;
    let shard = args.shard.unwrap_or(Shard::ALL);
    let opts = sweep::RunOptions {
        shard,
        jobs: args.jobs,
        progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
        keep_runs: args.keep_runs.then(|| args.out.clone()),
    };
    let mine = spec.runs.iter().filter(|r| shard.takes(r.id)).count();
    eprintln!(
        "{}: {} runs{}",
        spec.name,
        spec.runs.len(),
        if shard == Shard::ALL {
            String::new()
        } else {
            format!(", {mine} of them in shard {shard}")
        }
    );
    let report = sweep::sweep(&spec, &args.out, &opts)?;
    let t = &report.timing;
    println!(
        "{} runs ({} diverged or failed) in {:.1} s on {} threads: {:.2} sims/s per core of \
         CPU time ({:.1} simulated s/s), {:.2} sims/s per core of wall time",
        t.runs,
        t.diverged,
        t.wall_s,
        t.threads,
        t.sims_per_s_per_core,
        t.simulated_s_per_s_per_core,
        t.sims_per_s_per_core_wall
    );
    println!("wrote {}", report.table.display());
    for p in &report.plots {
        println!("wrote {}", p.display());
    }
    Ok(())
}

fn find_robot(robot: &str) -> Result<&'static aerovdc::robots::RobotInfo> {
    aerovdc::robots::robot(robot).with_context(|| {
        format!(
            "no compiled-in robot '{robot}' (built in: {})",
            aerovdc::robots::ALL.join(", ")
        )
    })
}

fn run_bench(robot: &str, kernel: Option<&str>, json: bool, budget_ms: u64) -> Result<()> {
    let info = find_robot(robot)?;
    let model = info.model()?;
    let names: Vec<String> = match kernel {
        Some(k) => vec![k.to_string()],
        None => info
            .kernels
            .iter()
            .map(|(name, _)| name.to_string())
            .chain(aerovdc::bench::controller_step_names())
            .collect(),
    };
    let options = aerovdc::bench::BenchOptions {
        budget: std::time::Duration::from_millis(budget_ms),
        ..Default::default()
    };
    let bar = indicatif::ProgressBar::new(names.len() as u64).with_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .expect("a valid template"),
    );
    let mut timings = Vec::new();
    for name in names {
        bar.set_message(name.clone());
        let t = match aerovdc::bench::parse_controller_step(&name) {
            Some((scenario, rotors)) => {
                aerovdc::bench::time_controller(info, &model, scenario, rotors, options)
            }
            None => aerovdc::bench::time_kernel(info, &model, &name, options),
        }
        .map_err(anyhow::Error::msg)?;
        timings.push((name, t));
        bar.inc(1);
    }
    bar.finish_and_clear();
    if json {
        let kernels: serde_json::Map<String, serde_json::Value> = timings
            .iter()
            .map(|(name, t)| {
                (
                    name.clone(),
                    serde_json::to_value(t).expect("plain numbers"),
                )
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({ "robot": robot, "kernels": kernels })
        );
    } else {
        print!("{}", aerovdc::bench::table(robot, &timings));
    }
    Ok(())
}

/// The mission and controller of `sim` and `fly`.
#[derive(clap::Args)]
struct MissionArgs {
    /// thesis-11.1, thesis-11.2-I, thesis-11.2-IV, thesis-11.2-IV-line, thesis-11.2-IV-yaw,
    /// generic, takeoff-land, or a mission file (default: generic for a robot without a
    /// configuration, else thesis-11.1 for a 2-joint arm, thesis-11.2-I otherwise).
    #[arg(long)]
    mission: Option<String>,
    /// I, II, III, IV (VDC) or pid (default: the scenario of robots/NAME.toml; I without one).
    #[arg(long)]
    scenario: Option<String>,
    /// VDC with the rotors as bodies (Ch. 8) (default: rotor_dynamics of robots/NAME.toml).
    #[arg(long, conflicts_with = "lumped")]
    rotor_dynamics: bool,
    /// VDC with the rotors lumped into the base (Ch. 6–7).
    #[arg(long)]
    lumped: bool,
    /// Controller configuration (format of robots/NAME.toml) instead of robots/NAME.toml.
    #[arg(long)]
    config: Option<PathBuf>,
}

impl MissionArgs {
    /// `Some(true)` for --rotor-dynamics, `Some(false)` for --lumped, else the TOML's.
    fn rotor_form(&self) -> Option<bool> {
        match (self.rotor_dynamics, self.lumped) {
            (true, _) => Some(true),
            (_, true) => Some(false),
            _ => None,
        }
    }
}

/// `aerovdc fly` (docs/flight.md).
#[derive(clap::Args)]
struct FlyArgs {
    /// A compiled-in robot (robots/NAME.urdf).
    #[arg(long, default_value = "thesis_octo_arm3")]
    robot: String,
    /// Refused: hardware flies generated kernels only (the error says how to compile it in).
    #[arg(long, conflicts_with = "robot")]
    urdf: Option<PathBuf>,
    #[command(flatten)]
    flight: MissionArgs,
    /// The JSON file `aerovdc hil --ports` wrote (instead of --fc, --arm, --mocap-port).
    #[arg(long)]
    ports: Option<PathBuf>,
    /// Serial port of the flight controller.
    #[arg(long, required_unless_present_any = ["ports", "urdf"])]
    fc: Option<String>,
    /// Serial port of the arm MCU.
    #[arg(long, required_unless_present_any = ["ports", "urdf"])]
    arm: Option<String>,
    /// UDP port the mocap poses arrive on (Motive's data port: 1511).
    #[arg(long, default_value_t = 1511)]
    mocap_port: u16,
    #[command(flatten)]
    mocap: MocapArgs,
    #[arg(long, default_value_t = 115200)]
    baud: u32,
    /// Main loop rate (Hz): the IMU rate, up to 1000.
    #[arg(long, default_value_t = 340.0)]
    rate: f64,
    /// Busy-wait before each deadline (µs).
    #[arg(long, default_value_t = 100.0)]
    spin_us: f64,
    /// Fly only the first S seconds of the mission.
    #[arg(long)]
    duration: Option<f64>,
    /// Staleness limit of every sensor stream (ms).
    #[arg(long, default_value_t = 100.0)]
    timeout_ms: f64,
    /// How long to wait for every stream before arming (s).
    #[arg(long, default_value_t = 5.0)]
    startup_timeout: f64,
    /// Fail-safe when |position − desired| exceeds this (m).
    #[arg(long, default_value_t = 0.5)]
    max_position_error: f64,
    /// Fail-safe when an attitude error exceeds this (rad).
    #[arg(long, default_value_t = 0.5)]
    max_attitude_error: f64,
    /// Fail-safe when a joint error exceeds this (rad).
    #[arg(long, default_value_t = 1.0)]
    max_joint_error: f64,
    /// What the descend-class fail-safes do (docs/flight.md, escalation table).
    #[arg(long, value_enum, default_value_t = FailsafeArg::Descent)]
    failsafe: FailsafeArg,
    /// How the flight is armed: the operator types `arm` on standard input, or (`--arming
    /// auto`, scripted tests) as soon as every pre-arm check passes.
    #[arg(long, value_enum, default_value_t = ArmArg::Operator)]
    arming: ArmArg,
    /// Pre-arm: the battery voltage needed to arm (V).
    #[arg(long, default_value_t = 0.0)]
    min_battery_v: f64,
    /// Pre-arm: mocap and flight-controller roll/pitch must agree within this (rad).
    #[arg(long, default_value_t = 0.1)]
    prearm_attitude_tol: f64,
    /// Pre-arm: joints within this of the mission's start pose (rad).
    #[arg(long, default_value_t = 0.2)]
    prearm_joint_tol: f64,
    /// Take-off: climb this high before the mission (m); 0 starts the mission where armed.
    #[arg(long, default_value_t = 1.0)]
    takeoff_height: f64,
    /// Take-off duration (s).
    #[arg(long, default_value_t = 4.0)]
    takeoff_s: f64,
    /// Descent rate of the landing after the mission (m/s).
    #[arg(long, default_value_t = 0.3)]
    landing_rate: f64,
    /// Descent rate of the fail-safe descent (m/s).
    #[arg(long, default_value_t = 0.5)]
    descent_rate: f64,
    /// A landing or descent not on the ground after this long stops the motors (s).
    #[arg(long, default_value_t = 30.0)]
    max_descent_s: f64,
    /// Warn below this battery voltage (V).
    #[arg(long, default_value_t = 0.0)]
    low_battery_v: f64,
    /// Land below this battery voltage (V).
    #[arg(long, default_value_t = 0.0)]
    critical_battery_v: f64,
    /// Battery readings older than this are the stale_battery fail-safe (s).
    #[arg(long, default_value_t = 1.0)]
    battery_timeout: f64,
    /// In flight, mocap and flight-controller roll/pitch disagreeing by more than this for
    /// 0.5 s is a fail-safe (rad).
    #[arg(long, default_value_t = 0.2)]
    attitude_disagree: f64,
    /// Motor stop (or the landed state) is held this long before exiting (s).
    #[arg(long, default_value_t = 0.1)]
    stop_hold: f64,
    /// The watchdog stops the motors when the main loop stalls this long (ms).
    #[arg(long, default_value_t = 50.0)]
    watchdog_ms: f64,
    /// The arm drivers are disabled when the newest torque command is older than this (ms).
    #[arg(long, default_value_t = 20.0)]
    arm_command_timeout_ms: f64,
    /// Test only: inject a fault, `panic@S`, `stall[:D]@S` or `log-error@S` (S s after arming).
    #[arg(long, hide = true)]
    inject_fault: Option<aerovdc_flight::inject::Fault>,
    /// SCHED_FIFO and mlockall (refusals are reported, not fatal).
    #[arg(long)]
    realtime: bool,
    /// E-stop as soon as this file exists.
    #[arg(long)]
    estop_file: Option<PathBuf>,
    /// Read standard input: `arm` arms, any other line (the Enter key) is the E-stop. Always
    /// on when stdin is a terminal, and with `--arming operator`.
    #[arg(long)]
    estop_stdin: bool,
    /// The hardware file (`aerovdc init-hardware` prints the defaults): motor, ESC, battery and
    /// encoder constants, the motor slot map, the flight controller's frame, the MSP schedule.
    #[arg(long)]
    hardware: Option<PathBuf>,
    /// MSP_RAW_IMU gyro scale (LSB per °/s); overrides msp.gyro_lsb_per_dps (default 16.4).
    #[arg(long)]
    gyro_lsb_per_dps: Option<f64>,
    /// Encoder counts per joint revolution; overrides encoder.counts_per_rev (default 5000).
    #[arg(long)]
    encoder_counts: Option<f64>,
    /// The log files: log.csv, log.mcap (written by the log-writer thread) or both
    /// (docs/logs.md).
    #[arg(long, default_value = "csv")]
    log: aerovdc_log::LogFormat,
    /// Output directory: log.csv, summary.json, cycle_latency.csv, wake_lateness.csv.
    #[arg(long, default_value = "fly-out")]
    out: PathBuf,
}

/// `log.csv, log.mcap, ` as `--log` writes them.
fn log_files(log: aerovdc_log::LogFormat) -> String {
    let mut s = String::new();
    if log.csv() {
        s.push_str("log.csv, ");
    }
    if log.mcap() {
        s.push_str("log.mcap, ");
    }
    s
}

/// `aerovdc hil` (docs/flight.md).
#[derive(clap::Args)]
struct HilArgs {
    /// A compiled-in robot (robots/NAME.urdf).
    #[arg(long, default_value = "thesis_octo_arm3")]
    robot: String,
    /// Any URDF instead: the emulated aircraft's plant on the interpreted reference.
    #[arg(long, conflicts_with = "robot")]
    urdf: Option<PathBuf>,
    /// Where to send the mocap datagrams: an address, or a multicast group such as
    /// 239.255.42.99:1511 (sent by the interface of --mocap-from).
    #[arg(long, default_value = "127.0.0.1:1511")]
    mocap_to: std::net::SocketAddr,
    /// Where the mocap datagrams leave from; for NatNet also the emulated server's command
    /// address (`fly --mocap-server`).
    #[arg(long, default_value = "127.0.0.1:0")]
    mocap_from: std::net::SocketAddr,
    /// Stream NatNet frames of data instead of AVP1.
    #[arg(long)]
    natnet: bool,
    /// The NatNet bitstream version streamed (3.0 to 4.4); implies --natnet.
    #[arg(long, value_name = "X.Y")]
    natnet_version: Option<aerovdc_flight::link::NatNetVersion>,
    /// The NatNet stream's up axis (Motive streams Y up by default).
    #[arg(long, value_enum, default_value = "y")]
    mocap_up: UpArg,
    /// The NatNet rigid body's streaming id.
    #[arg(long, default_value_t = 1)]
    rigid_body: i32,
    /// The NatNet rigid body's name, in the data descriptions the emulator answers with.
    #[arg(long, default_value = "aerovdc")]
    rigid_body_name: String,
    /// Send one pose --mocap-jump-m off (along x) at S seconds: a jump `fly` must drop.
    #[arg(long, value_name = "S")]
    mocap_jump_at: Option<f64>,
    /// The size of that jump (m).
    #[arg(long, default_value_t = 1.0)]
    mocap_jump_m: f64,
    /// Write {"fc", "arm", "mocap_port"} here as JSON.
    #[arg(long)]
    ports: Option<PathBuf>,
    /// Exit after S seconds.
    #[arg(long)]
    duration: Option<f64>,
    /// Corrupt each serial read/write and each datagram with this probability.
    #[arg(long, default_value_t = 0.0)]
    corrupt_rate: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Stop the mocap stream after S seconds.
    #[arg(long)]
    stop_mocap_after: Option<f64>,
    /// Close the flight controller's pty after S seconds.
    #[arg(long)]
    close_fc_after: Option<f64>,
    /// MSP_RAW_IMU gyro scale (LSB per °/s).
    #[arg(long, default_value_t = 16.4)]
    gyro_lsb_per_dps: f64,
    /// Encoder counts per joint revolution.
    #[arg(long, default_value_t = 5000.0)]
    encoder_counts: f64,
    /// The emulated firmware cuts the motors this long after the last MSP_SET_MOTOR (ms).
    #[arg(long, default_value_t = 100.0)]
    motor_cut_ms: f64,
    /// No motor cut at all, as in stock Betaflight/MultiWii: `fly` alone must stop the motors.
    #[arg(long)]
    no_motor_cut: bool,
    /// Add this to the roll the flight controller reports (°): a misaligned board.
    #[arg(long, default_value_t = 0.0)]
    fc_roll_bias_deg: f64,
    /// The emulated firmware's MSP task rate (Betaflight's serial_update_rate_hz: 100 by
    /// default, 100–2000); without it every command is served on the next 1 ms tick.
    #[arg(long)]
    msp_rate_hz: Option<f64>,
    /// Commands the MSP task serves per run (Betaflight: 1).
    #[arg(long, default_value_t = 1)]
    msp_commands_per_run: usize,
    /// The flight-controller board turned on the airframe by this yaw (degrees, counter-
    /// clockwise from above): its MSP_ATTITUDE and MSP_RAW_IMU are in the board's frame.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    fc_board_yaw_deg: f64,
    /// The ESC wiring: the MSP_SET_MOTOR slot of each rotor, comma-separated (default 1,2,…).
    #[arg(long, value_delimiter = ',')]
    motor_slots: Vec<usize>,
    /// Start at rest on the ground (landing gear, ground contact), motors off, the plant running
    /// from the first tick: for take-off and landing with `fly`.
    #[arg(long)]
    ground: bool,
}

/// `aerovdc motor-test` (docs/flight.md).
#[derive(clap::Args)]
struct MotorTestArgs {
    /// A compiled-in robot (robots/NAME.urdf): its rotors, in order.
    #[arg(long, default_value = "thesis_octo_arm3")]
    robot: String,
    /// Serial port of the flight controller.
    #[arg(long, required_unless_present = "ports")]
    fc: Option<String>,
    /// The JSON file `aerovdc hil --ports` wrote (its "fc").
    #[arg(long)]
    ports: Option<PathBuf>,
    #[arg(long, default_value_t = 115200)]
    baud: u32,
    /// The hardware file: the slot map, the ESC stop pulse and `[motor_test]`.
    #[arg(long)]
    hardware: Option<PathBuf>,
    /// Only this rotor (1-based).
    #[arg(long)]
    rotor: Option<usize>,
    /// The test pulse (µs); overrides motor_test.pulse_us (default 1100).
    #[arg(long)]
    pulse_us: Option<f64>,
    /// Seconds per motor; overrides motor_test.seconds (default 2).
    #[arg(long)]
    seconds: Option<f64>,
    /// Stop between motors (s); overrides motor_test.pause_s (default 1).
    #[arg(long)]
    pause_s: Option<f64>,
}

impl HilArgs {
    fn options(&self) -> Result<aerovdc::hil::HilOptions> {
        use aerovdc::hil::mocap::MocapStream;
        if let Some(at) = self.mocap_jump_at {
            if !(at.is_finite() && at >= 0.0) {
                anyhow::bail!("--mocap-jump-at {at}: must be a finite time in seconds, 0 or more");
            }
        }
        if !self.mocap_jump_m.is_finite() {
            anyhow::bail!("--mocap-jump-m {}: must be finite", self.mocap_jump_m);
        }
        let mocap_stream = if self.natnet || self.natnet_version.is_some() {
            MocapStream::NatNet {
                version: self
                    .natnet_version
                    .unwrap_or(aerovdc_flight::link::NatNetVersion::V3_0),
                up: self.mocap_up.into(),
                rigid_body_id: self.rigid_body,
                rigid_body_name: self.rigid_body_name.clone(),
            }
        } else {
            MocapStream::Avp1
        };
        Ok(aerovdc::hil::HilOptions {
            robot: self.robot.clone(),
            mocap_to: self.mocap_to,
            mocap_from: self.mocap_from,
            mocap_stream,
            mocap_jump: self.mocap_jump_at.map(|at| (at, self.mocap_jump_m)),
            ports_file: self.ports.clone(),
            duration: self.duration,
            corrupt_rate: self.corrupt_rate,
            seed: self.seed,
            stop_mocap_after: self.stop_mocap_after,
            close_fc_after: self.close_fc_after,
            gyro_lsb_per_dps: self.gyro_lsb_per_dps,
            encoder_counts_per_rev: self.encoder_counts,
            motor_cut_ms: (!self.no_motor_cut).then_some(self.motor_cut_ms),
            fc_attitude_bias_rad: [self.fc_roll_bias_deg.to_radians(), 0.0],
            msp_rate_hz: self.msp_rate_hz,
            msp_commands_per_run: self.msp_commands_per_run,
            fc_board_yaw_deg: self.fc_board_yaw_deg,
            motor_slots: self.motor_slots.clone(),
            ground: self.ground,
        })
    }
}

/// `--mocap`: the pose datagrams `fly` receives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum MocapFormatArg {
    /// The project's AVP1 datagram (already Z up).
    Avp1,
    /// OptiTrack NatNet frames of data (bitstream 3.0 to 4.4).
    Natnet,
}

/// `--mocap-up`: the up axis of a NatNet stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum UpArg {
    /// Motive's default: converted to the project's Z up.
    Y,
    /// Motive's Streaming → Up Axis set to Z: taken as it is.
    Z,
}

impl From<UpArg> for aerovdc_flight::mocap::UpAxis {
    fn from(u: UpArg) -> Self {
        match u {
            UpArg::Y => aerovdc_flight::mocap::UpAxis::Y,
            UpArg::Z => aerovdc_flight::mocap::UpAxis::Z,
        }
    }
}

/// `--failsafe`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum FailsafeArg {
    /// Controlled descent, then touchdown and disarm.
    Descent,
    /// Motor stop.
    Stop,
}

/// `--arming`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum ArmArg {
    Operator,
    Auto,
}

/// Exit codes of `fly` (docs/flight.md): 0 mission complete and landed, 1 an error (the
/// motors were stopped), 2 a usage error (clap), 3 landed after a fail-safe, 4 ended in
/// MotorStop (E-stop, signal, lost flight-controller link, watchdog, descent timeout). A
/// panic exits with 101, after the panic hook stopped the motors.
mod exit {
    pub const LANDED_AFTER_FAILSAFE: u8 = 3;
    pub const MOTOR_STOP: u8 = 4;
}

/// A NatNet server's command address: `IP` (port 1510) or `IP:PORT`.
fn parse_server(s: &str) -> Result<std::net::SocketAddr, String> {
    if let Ok(ip) = s.parse::<std::net::IpAddr>() {
        return Ok((ip, aerovdc_flight::link::natnet_command::COMMAND_PORT).into());
    }
    s.parse()
        .map_err(|_| format!("{s:?} is not an address: expected IP or IP:PORT"))
}

/// The mocap options of `fly` (docs/flight.md, "Mocap").
#[derive(clap::Args)]
struct MocapArgs {
    /// The pose datagrams received.
    #[arg(long = "mocap", value_enum, default_value = "avp1")]
    format: MocapFormatArg,
    /// The NatNet bitstream version (3.0 to 4.4); without it, asked of --mocap-server.
    #[arg(long, value_name = "X.Y")]
    natnet_version: Option<aerovdc_flight::link::NatNetVersion>,
    /// The NatNet server's command address (IP, port 1510, or IP:PORT): asked for the version
    /// (NAT_CONNECT) and the rigid bodies' names (NAT_REQUEST_MODELDEF).
    #[arg(long, value_name = "ADDR", value_parser = parse_server)]
    mocap_server: Option<std::net::SocketAddr>,
    /// Receive by multicast: join this group (alone: Motive's 239.255.42.99).
    #[arg(long, value_name = "GROUP", num_args = 0..=1, default_missing_value = "239.255.42.99")]
    mocap_group: Option<std::net::Ipv4Addr>,
    /// The interface to join the group on (0.0.0.0: the kernel's choice; 127.0.0.1 for a
    /// sender on this host).
    #[arg(long, value_name = "IP", default_value = "0.0.0.0")]
    mocap_interface: std::net::Ipv4Addr,
    /// The local address to bind (default 127.0.0.1 for unicast, 0.0.0.0 for multicast).
    #[arg(long, value_name = "IP")]
    mocap_bind: Option<std::net::Ipv4Addr>,
    /// An allowed sender, IP or IP:PORT (repeatable); others are dropped and counted. Without
    /// it: the --mocap-server's address if given, else any.
    #[arg(long = "mocap-source", value_name = "ADDR")]
    mocap_sources: Vec<aerovdc_flight::mocap::SourceFilter>,
    /// The NatNet rigid body's streaming id.
    #[arg(long, default_value_t = 1, conflicts_with = "rigid_body_name")]
    rigid_body: i32,
    /// The NatNet rigid body by name, from the server's data descriptions (needs
    /// --mocap-server).
    #[arg(long)]
    rigid_body_name: Option<String>,
    /// The NatNet stream's up axis (Motive streams Y up by default).
    #[arg(long, value_enum, default_value = "y")]
    mocap_up: UpArg,
    /// Poses more than this far (m) from the last good one are dropped and counted.
    #[arg(long, value_name = "M", default_value_t = 0.5)]
    mocap_max_jump: f64,
}

impl MocapArgs {
    fn options(&self, port: u16) -> Result<aerovdc_flight::mocap::MocapOptions> {
        use aerovdc_flight::mocap::{MocapFormat, MocapOptions, RigidBodySelect};
        let opts = MocapOptions {
            format: match self.format {
                MocapFormatArg::Avp1 => MocapFormat::Avp1,
                MocapFormatArg::Natnet => MocapFormat::NatNet,
            },
            port,
            bind: self.mocap_bind,
            group: self.mocap_group,
            interface: self.mocap_interface,
            sources: self.mocap_sources.clone(),
            server: self.mocap_server,
            natnet_version: self.natnet_version,
            rigid_body: match &self.rigid_body_name {
                Some(name) => RigidBodySelect::Name(name.clone()),
                None => RigidBodySelect::Id(self.rigid_body),
            },
            up: self.mocap_up.into(),
            max_jump_m: self.mocap_max_jump,
        };
        opts.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(opts)
    }
}

fn fly(a: FlyArgs) -> Result<ExitCode> {
    use aerovdc_flight::failsafe::FailAction;
    if let Some(urdf) = &a.urdf {
        aerovdc_model::load_model(urdf)?;
        let stem = urdf
            .file_stem()
            .map_or_else(|| "NAME".into(), |s| s.to_string_lossy());
        anyhow::bail!(
            "fly flies generated kernels only, never the interpreted reference: compile the robot \
             in with `cp {} robots/{stem}.urdf && cargo install --path .` (or build your own \
             binary on aerovdc-flight, README \"Adding your own robot\"), then `aerovdc fly \
             --robot {stem}`",
            urdf.display()
        );
    }
    let info = find_robot(&a.robot)?;
    let ports = match &a.ports {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("{}: not a ports file", path.display()))?
        }
        None => aerovdc_flight::Ports {
            fc: a.fc.clone().unwrap_or_default(),
            arm: a.arm.clone().unwrap_or_default(),
            mocap_port: a.mocap_port,
        },
    };
    let mut hardware = load_hardware(a.hardware.as_deref())?;
    if let Some(g) = a.gyro_lsb_per_dps {
        hardware.msp.gyro_lsb_per_dps = g;
    }
    if let Some(c) = a.encoder_counts {
        hardware.encoder.counts_per_rev = c;
    }
    let robot = aerovdc::fly::flight_robot(
        info,
        a.flight.scenario.as_deref(),
        a.flight.config.as_deref(),
        a.flight.rotor_form(),
    )?;
    let mocap = a.mocap.options(ports.mocap_port)?;
    let opts = aerovdc_flight::FlyOptions {
        mission: a.flight.mission,
        ports,
        baud: a.baud,
        mocap,
        rate_hz: a.rate,
        spin_us: a.spin_us,
        duration: a.duration,
        timeout_s: a.timeout_ms * 1e-3,
        startup_timeout_s: a.startup_timeout,
        max_position_error: a.max_position_error,
        max_attitude_error: a.max_attitude_error,
        max_joint_error: a.max_joint_error,
        fail_action: match a.failsafe {
            FailsafeArg::Descent => FailAction::Descent,
            FailsafeArg::Stop => FailAction::Stop,
        },
        arm: match a.arming {
            ArmArg::Operator => aerovdc_flight::ArmMode::Operator,
            ArmArg::Auto => aerovdc_flight::ArmMode::Auto,
        },
        prearm: aerovdc_flight::prearm::PrearmLimits {
            min_battery_v: a.min_battery_v,
            attitude_tolerance: a.prearm_attitude_tol,
            max_joint_error: a.prearm_joint_tol,
            ..Default::default()
        },
        takeoff_height: a.takeoff_height,
        takeoff_s: a.takeoff_s,
        landing_rate: a.landing_rate,
        descent_rate: a.descent_rate,
        max_descent_s: a.max_descent_s,
        touchdown: Default::default(),
        low_battery_v: a.low_battery_v,
        critical_battery_v: a.critical_battery_v,
        battery_timeout_s: a.battery_timeout,
        attitude_disagree_rad: a.attitude_disagree,
        stop_hold_s: a.stop_hold,
        watchdog_s: a.watchdog_ms * 1e-3,
        arm_command_timeout_s: a.arm_command_timeout_ms * 1e-3,
        inject: a.inject_fault,
        out: a.out,
        log: a.log,
        realtime: a.realtime,
        estop_file: a.estop_file,
        estop_stdin: a.estop_stdin
            || a.arming == ArmArg::Operator
            || std::io::IsTerminal::is_terminal(&std::io::stdin()),
        hardware,
    };
    let s = aerovdc_flight::run(robot, &opts)?;
    println!(
        "{} · {} · {} · {} cycles at {} Hz, {} deadline misses · {}",
        s.robot, s.mission, s.controller, s.cycles, s.rate_hz, s.deadline_misses, s.outcome
    );
    println!(
        "cycle compute: p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
        s.cycle_compute.p50_us, s.cycle_compute.p99_us, s.cycle_compute.max_us
    );
    println!(
        "links: fc {} frames, {} rejected; arm {} frames, {} rejected; mocap {} poses, {} rejected",
        s.fc.stream.frames,
        s.fc.stream.rejected,
        s.arm.stream.frames,
        s.arm.stream.rejected,
        s.mocap.poses,
        s.mocap.rejected
    );
    println!(
        "wrote {}/{{{}summary.json, cycle_latency.csv, wake_lateness.csv}}",
        opts.out.display(),
        log_files(opts.log)
    );
    Ok(match s.final_state {
        aerovdc_flight::failsafe::FlightState::Landed { .. } if s.failsafe.is_none() => {
            ExitCode::SUCCESS
        }
        aerovdc_flight::failsafe::FlightState::Landed { .. } => {
            ExitCode::from(exit::LANDED_AFTER_FAILSAFE)
        }
        _ => ExitCode::from(exit::MOTOR_STOP),
    })
}

/// The hardware file, or the defaults without one.
fn load_hardware(path: Option<&std::path::Path>) -> Result<aerovdc_flight::hardware::Hardware> {
    match path {
        Some(p) => Ok(aerovdc_flight::hardware::Hardware::load(p)?),
        None => Ok(aerovdc_flight::hardware::Hardware::default()),
    }
}

fn motor_test(a: MotorTestArgs) -> Result<ExitCode> {
    let info = find_robot(&a.robot)?;
    let model = info.model()?;
    let mut hardware = load_hardware(a.hardware.as_deref())?;
    let t = &mut hardware.motor_test;
    t.pulse_us = a.pulse_us.unwrap_or(t.pulse_us);
    t.seconds = a.seconds.unwrap_or(t.seconds);
    t.pause_s = a.pause_s.unwrap_or(t.pause_s);
    let setup = hardware
        .setup(model.n_rotors())
        .map_err(|e| anyhow::anyhow!("hardware: {e}"))?;
    let fc_port = match (&a.fc, &a.ports) {
        (Some(fc), _) => fc.clone(),
        (None, Some(path)) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            let ports: aerovdc_flight::Ports = serde_json::from_str(&text)
                .with_context(|| format!("{}: not a ports file", path.display()))?;
            ports.fc
        }
        (None, None) => unreachable!("clap requires --fc or --ports"),
    };
    eprintln!(
        "motor test on {fc_port}: PROPELLERS OFF. {} rotors of {}, {} µs for {} s each; Ctrl-C \
         or Enter stops the motors",
        model.n_rotors(),
        a.robot,
        setup.motor_test.pulse_us,
        setup.motor_test.seconds
    );
    let summary = aerovdc_flight::motor_test::run(&aerovdc_flight::motor_test::MotorTestOptions {
        fc_port,
        baud: a.baud,
        rotors: model.n_rotors(),
        only: a.rotor,
        hardware: setup,
        stop_on_stdin: std::io::IsTerminal::is_terminal(&std::io::stdin()),
    })?;
    println!("{}", serde_json::to_string(&summary)?);
    Ok(if summary.interrupted {
        ExitCode::from(exit::MOTOR_STOP)
    } else {
        ExitCode::SUCCESS
    })
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

//! The `aerovdc` command line.

use aerovdc::codegen::load_model;
use aerovdc::eval::{eval_generated, eval_reference, StatesJson};
use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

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
        /// The URDF file.
        urdf: PathBuf,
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
    },
    /// Fly a built-in mission on the simulated plant (thesis §11.1): CSV log, PNG plots,
    /// summary.json and a table of maximum errors beside the thesis' numbers.
    Sim {
        /// A compiled-in robot (robots/NAME.urdf).
        #[arg(long, default_value = "thesis_sim_octo_arm2")]
        robot: String,
        /// thesis-11.1, thesis-11.2-I or thesis-11.2-IV (default: thesis-11.1 for a 2-joint
        /// arm, thesis-11.2-I otherwise).
        #[arg(long)]
        mission: Option<String>,
        /// I, II, III, IV (VDC) or pid (default: the scenario of robots/NAME.toml).
        #[arg(long)]
        scenario: Option<String>,
        /// VDC with the rotors as bodies (Ch. 8) (default: rotor_dynamics of robots/NAME.toml).
        #[arg(long, conflicts_with = "lumped")]
        rotor_dynamics: bool,
        /// VDC with the rotors lumped into the base (Ch. 6–7).
        #[arg(long)]
        lumped: bool,
        /// Sensors with noise and latency and the velocity estimator (Ch. 10) instead of the
        /// true state.
        #[arg(long)]
        noise: bool,
        /// Output directory.
        #[arg(long, default_value = "sim-out")]
        out: PathBuf,
    },
    /// Print the Rust the compiler generates for a URDF (stdout) and its op counts (stderr).
    Gen {
        /// The URDF file.
        urdf: PathBuf,
        /// Print only this kernel's function.
        #[arg(long)]
        kernel: Option<String>,
    },
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Sim {
            robot,
            mission,
            scenario,
            rotor_dynamics,
            lumped,
            noise,
            out,
        } => {
            let info = find_robot(&robot)?;
            let controller = scenario
                .map(|s| {
                    aerovdc::sim::ControllerChoice::parse(&s).ok_or_else(|| {
                        anyhow::anyhow!("--scenario {s}: expected I, II, III, IV or pid")
                    })
                })
                .transpose()?;
            let opts = aerovdc::sim::SimOptions {
                robot,
                mission,
                controller,
                rotor_dynamics: match (rotor_dynamics, lumped) {
                    (true, _) => Some(true),
                    (_, true) => Some(false),
                    _ => None,
                },
                noise,
                out: out.clone(),
                progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
            };
            let summary = aerovdc::sim::run(info, &opts)?;
            print!("{}", aerovdc::sim::table(&summary));
            println!("wrote {}/{{log.csv, summary.json, *.png}}", out.display());
            if summary.diverged {
                anyhow::bail!("the run diverged");
            }
        }
        Command::Check { urdf } => {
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
            ..
        } => {
            let info = find_robot(&robot)?;
            let kernel = kernel.as_deref().unwrap_or("inverse_dynamics");
            let sum = aerovdc::bench::run_calls(info, &info.model()?, kernel, calls)
                .map_err(anyhow::Error::msg)?;
            println!("{calls} calls of {kernel}: checksum {sum:e}");
        }
        Command::Bench {
            robot,
            kernel,
            json,
            budget_ms,
            calls: None,
        } => run_bench(&robot, kernel.as_deref(), json, budget_ms)?,
        Command::Gen { urdf, kernel } => {
            let generated = aerovdc::generate::generate(&urdf, kernel.as_deref())?;
            print!("{}", generated.source);
            eprint!("{}", generated.table);
        }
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

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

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
                (None, Some(name)) => {
                    let robot = aerovdc::robots::robot(&name).with_context(|| {
                        format!(
                            "no compiled-in robot '{name}' (built in: {})",
                            aerovdc::robots::ALL.join(", ")
                        )
                    })?;
                    eval_generated(robot, &input, aero)
                }
                (None, None) => unreachable!("clap requires --urdf or --robot"),
            }
            .with_context(|| format!("{}", states.display()))?;
            println!("{}", serde_json::to_string(&results)?);
        }
        Command::Gen { urdf, kernel } => {
            let generated = aerovdc::generate::generate(&urdf, kernel.as_deref())?;
            print!("{}", generated.source);
            eprint!("{}", generated.table);
        }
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

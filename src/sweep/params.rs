//! The parameters a campaign varies (docs/campaigns.md), their values, and how one run's
//! values become an `aerovdc sim` run: [`crate::sim::SimOptions`] and a
//! [`crate::variation::Variation`].

use crate::sim::{ControllerChoice, EscMode, Sensors, SimOptions};
use crate::variation::{ModelErrors, Variation, GAIN_KEYS};
use clap::ValueEnum;
use std::path::{Path, PathBuf};

/// One parameter; the order of the variants is the order of the table's columns.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Param {
    /// A compiled-in robot (`robots/NAME.urdf`) or a URDF file (relative to the spec).
    Robot,
    /// A built-in mission (`thesis-11.1`, …) or a mission file.
    Mission,
    /// `I`, `II`, `III`, `IV` (VDC, §6–7) or `pid` (§11.1.2).
    Controller,
    /// VDC with the rotors as bodies (Ch. 8) or lumped into the base.
    RotorDynamics,
    /// `perfect`, `sampled` or `noisy` (Ch. 10).
    Sensors,
    /// `speed-loop`, `observer` or `open-loop`.
    Esc,
    /// The sensor noise's seed.
    Seed,
    /// Whether the VDC adapts its parameters (false: every Γ = 0).
    Adaptation,
    /// The unknown payload of §11.1.1 (kg).
    PayloadKg,
    /// Its radius (m): a solid ball, inertia 2/5·m·r².
    PayloadRadiusM,
    MassScale,
    InertiaScale,
    KThrustScale,
    KDragScale,
    /// The battery's state of charge at t = 0.
    BatterySoc,
    /// A gain by its configuration key ([`GAIN_KEYS`]).
    Gain(String),
}

/// The type of a parameter's values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Str,
    Bool,
    Int,
    Float,
}

impl Kind {
    pub fn describe(self) -> &'static str {
        match self {
            Kind::Str => "a string",
            Kind::Bool => "true or false",
            Kind::Int => "an integer",
            Kind::Float => "a number",
        }
    }
}

/// One value of a parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Str(String),
    Bool(bool),
    Int(i64),
    Float(f64),
}

impl std::fmt::Display for Value {
    /// As the table writes it (a float in Rust's shortest round-trip form).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Str(s) => write!(f, "{s}"),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{x}"),
        }
    }
}

const NAMED: [(&str, Param); 15] = [
    ("robot", Param::Robot),
    ("mission", Param::Mission),
    ("controller", Param::Controller),
    ("rotor_dynamics", Param::RotorDynamics),
    ("sensors", Param::Sensors),
    ("esc", Param::Esc),
    ("seed", Param::Seed),
    ("adaptation", Param::Adaptation),
    ("payload_kg", Param::PayloadKg),
    ("payload_radius_m", Param::PayloadRadiusM),
    ("mass_scale", Param::MassScale),
    ("inertia_scale", Param::InertiaScale),
    ("k_thrust_scale", Param::KThrustScale),
    ("k_drag_scale", Param::KDragScale),
    ("battery_soc", Param::BatterySoc),
];

impl Param {
    /// The parameter of a spec key, or why not.
    pub fn parse(key: &str) -> Result<Param, String> {
        if let Some((_, p)) = NAMED.iter().find(|(n, _)| *n == key) {
            return Ok(p.clone());
        }
        if GAIN_KEYS.contains(&key) {
            return Ok(Param::Gain(key.to_string()));
        }
        Err(format!(
            "unknown parameter `{key}`; expected one of {}, or a gain: {} (quoted, e.g. \
             \"gains.lambda_z\" = [5.0, 10.0])",
            NAMED.map(|(n, _)| n).join(", "),
            GAIN_KEYS.join(", ")
        ))
    }

    /// Its key in the spec and its column in the table.
    pub fn name(&self) -> String {
        match self {
            Param::Gain(k) => k.clone(),
            p => NAMED
                .iter()
                .find(|(_, q)| q == p)
                .map(|(n, _)| n.to_string())
                .expect("every parameter is named"),
        }
    }

    pub fn kind(&self) -> Kind {
        match self {
            Param::Robot | Param::Mission | Param::Controller | Param::Sensors | Param::Esc => {
                Kind::Str
            }
            Param::RotorDynamics | Param::Adaptation => Kind::Bool,
            Param::Seed => Kind::Int,
            _ => Kind::Float,
        }
    }

    /// A spec value of this parameter, checked.
    pub fn value(&self, v: &toml::Value) -> Result<Value, String> {
        let got = || format!("{} is {}, got {v}", self.name(), self.kind().describe());
        let value = match (self.kind(), v) {
            (Kind::Str, toml::Value::String(s)) => Value::Str(s.clone()),
            (Kind::Bool, toml::Value::Boolean(b)) => Value::Bool(*b),
            (Kind::Int, toml::Value::Integer(i)) => Value::Int(*i),
            (Kind::Float, toml::Value::Float(x)) => Value::Float(*x),
            (Kind::Float, toml::Value::Integer(i)) => Value::Float(*i as f64),
            _ => return Err(got()),
        };
        self.check(&value)?;
        Ok(value)
    }

    /// The range rules of each parameter.
    fn check(&self, v: &Value) -> Result<(), String> {
        let name = self.name();
        match (self, v) {
            (Param::Controller, Value::Str(s)) if ControllerChoice::parse(s).is_none() => {
                Err(format!("controller `{s}`: expected I, II, III, IV or pid"))
            }
            (Param::Sensors, Value::Str(s)) if Sensors::from_str(s, false).is_err() => {
                Err(format!("sensors `{s}`: expected perfect, sampled or noisy"))
            }
            (Param::Esc, Value::Str(s)) if EscMode::from_str(s, false).is_err() => Err(format!(
                "esc `{s}`: expected speed-loop, observer or open-loop"
            )),
            (Param::Seed, Value::Int(i)) if *i < 0 => Err(format!("seed {i} must be ≥ 0")),
            (Param::PayloadKg, Value::Float(x)) if !(x.is_finite() && *x >= 0.0) => {
                Err(format!("payload_kg = {x} must be finite and ≥ 0"))
            }
            (Param::PayloadRadiusM, Value::Float(x)) if !(x.is_finite() && *x >= 0.0) => {
                Err(format!("payload_radius_m = {x} must be finite and ≥ 0"))
            }
            (Param::BatterySoc, Value::Float(x)) if !(0.0..=1.0).contains(x) => {
                Err(format!("battery_soc = {x} must be in [0, 1]"))
            }
            (
                Param::MassScale | Param::InertiaScale | Param::KThrustScale | Param::KDragScale,
                Value::Float(x),
            ) if !(x.is_finite() && *x > 0.0) => Err(format!(
                "{name} = {x}: a scale factor must be finite and > 0"
            )),
            (Param::Gain(_), Value::Float(x)) if !x.is_finite() => {
                Err(format!("{name} = {x} must be finite"))
            }
            _ => Ok(()),
        }
    }
}

/// The `aerovdc sim` run of one campaign run's values: its robot (as written), options and
/// variation. `config`: the campaign's controller configuration; `dir`: the spec's directory.
pub fn sim_run(
    values: &[(Param, Value)],
    config: Option<&Path>,
    dir: &Path,
    out: PathBuf,
) -> (String, SimOptions, Variation) {
    let mut robot = String::new();
    let mut opts = SimOptions {
        config: config.map(Path::to_path_buf),
        ..SimOptions::new(String::new(), out)
    };
    let mut var = Variation::default();
    let mut errors = ModelErrors::default();
    for (p, v) in values {
        match (p, v) {
            (Param::Robot, Value::Str(s)) => robot = s.clone(),
            (Param::Mission, Value::Str(s)) => {
                // A mission file relative to the spec; a built-in mission by name.
                let file = dir.join(s);
                opts.mission = Some(if s.ends_with(".toml") && file.is_file() {
                    file.display().to_string()
                } else {
                    s.clone()
                });
            }
            (Param::Controller, Value::Str(s)) => opts.controller = ControllerChoice::parse(s),
            (Param::RotorDynamics, Value::Bool(b)) => opts.rotor_dynamics = Some(*b),
            (Param::Sensors, Value::Str(s)) => {
                opts.sensors = Sensors::from_str(s, false).unwrap_or_default()
            }
            (Param::Esc, Value::Str(s)) => {
                opts.esc = EscMode::from_str(s, false).unwrap_or_default()
            }
            (Param::Seed, Value::Int(i)) => opts.seed = *i as u64,
            (Param::Adaptation, Value::Bool(b)) => var.adaptation = Some(*b),
            (Param::PayloadKg, Value::Float(x)) => var.payload_kg = Some(*x),
            (Param::PayloadRadiusM, Value::Float(x)) => var.payload_radius_m = Some(*x),
            (Param::MassScale, Value::Float(x)) => errors.mass_scale = *x,
            (Param::InertiaScale, Value::Float(x)) => errors.inertia_scale = *x,
            (Param::KThrustScale, Value::Float(x)) => errors.k_thrust_scale = *x,
            (Param::KDragScale, Value::Float(x)) => errors.k_drag_scale = *x,
            (Param::BatterySoc, Value::Float(x)) => var.battery_soc = Some(*x),
            (Param::Gain(k), Value::Float(x)) => var.gains.push((k.clone(), *x)),
            // Param::value checked the kinds.
            _ => {}
        }
    }
    var.model_errors = errors;
    opts.robot = robot.clone();
    (robot, opts, var)
}

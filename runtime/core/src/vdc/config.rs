//! Controller configuration `robots/NAME.toml` (gains named as in thesis Ch. 6–8, Tables 11.2–11.4).
//!
//! ```toml
//! scenario = "I"            # "I" | "II" | "III" | "IV" (thesis §5.3)
//! rotor_dynamics = true     # Ch. 8 (rotor bodies P_i in the control) or Ch. 6–7 (without)
//! control_rate_hz = 1000.0
//!
//! [gains]
//! lambda_qm = [4.0, 2.0]    # Λ_qm (6.8), one per arm joint      — Scenarios I, III
//! lambda_e = [2.0, 2.0, 2.0]# Λ_E_B0 (6.9)                       — Scenarios I, IV
//! lambda_z = 10.0           # λ_z (6.10)                         — Scenarios I, IV
//! lambda_p_b0 = [2.0, 2.0, 8.0] # Λ_P_B0 (7.7)                   — Scenarios II, III
//! lambda_psi = 1.0          # λ_Ψ (7.8)                          — Scenarios II, III
//! lambda_p_ee = [4.0, 2.0, 10.0] # Λ_P_B(n+1) (7.2), x y z       — Scenarios II, IV
//! lambda_e_ee = [1.0, 1.0, 1.0]  # Λ_E_B(n+1) (7.2), roll pitch yaw — Scenarios II, IV
//! pitch_to_ee_z = -4.0      # c, NOT in the thesis: damps II's internal dynamics — Scenario II
//!
//! [k]                       # K_α of (4.1), 6 diagonal entries, or one number for c·I6
//! base = [10.0, 10.0, 10.0, 2.0, 2.0, 2.0]
//! links = [2.0, 2.0]        # one per arm link B1..Bn (number or 6-list each)
//! object = 3.0              # B(n+1)
//! rotors = 0.01             # every P_i; required iff rotor_dynamics
//!
//! [gamma]                   # Γ_α of (4.3), 13 diagonal entries or one number; 0 = off
//! base = 1.0
//! links = [0.2, 0.2]
//! object = 0.2
//! rotors = 0.0
//!
//! [bounds]                  # θ± = θ_URDF ± max(relative·|θ_URDF|, absolute), per entry
//! relative = 0.5
//! absolute = 0.01
//! [bounds.override.object]  # explicit θ⁻/θ⁺ of one body: base, link1..linkn, object, rotors
//! lower = [...13...]
//! upper = [...13...]
//!
//! [end_effector]            # Scenarios II/IV: which ee directions are controlled
//! select = ["x", "z"]       # of x y z roll pitch yaw; default all six
//! frame = "heading"         # position rows in I (default) or in I turned by the base yaw
//! lock = ["joint_1"]        # arm joints held at their reference by (6.8) (§11.2.3)
//! ```
//!
//! Gains a scenario does not use may be given (they are checked) or left out. Every error names
//! the file and the dotted key, e.g.
//! `robots/x.toml: gains.lambda_qm: expected 2 entries (one per arm joint), got 3`.

// Per-entry loops index several parallel 13-arrays (θ̂, s, ρ, θ⁻, θ⁺): clearer than zips.
#![allow(clippy::needless_range_loop)]

use super::adaptation::{Adaptation, Theta};
use crate::prelude::*;
use aerovdc_model::Model;
use aerovdc_model::{Inertia, N_THETA};
use alloc::collections::BTreeMap;
use core::fmt;
use serde::Deserialize;
#[cfg(feature = "std")]
use std::path::Path;

/// The control scenario of thesis §5.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum Scenario {
    /// UAV altitude and orientation, arm joint positions (Ch. 6).
    I,
    /// UAV position and yaw, end-effector pose (Ch. 7).
    II,
    /// UAV position and yaw, arm joint positions (§6 remark).
    III,
    /// UAV altitude and orientation, end-effector pose (§7 remark, §11.2.3).
    IV,
}

impl Scenario {
    fn controls_ee(self) -> bool {
        matches!(self, Scenario::II | Scenario::IV)
    }
    fn controls_joints(self) -> bool {
        matches!(self, Scenario::I | Scenario::III)
    }
    fn controls_altitude_attitude(self) -> bool {
        matches!(self, Scenario::I | Scenario::IV)
    }
}

/// A diagonal matrix: one number `c` (c·I) or the list of diagonal entries.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Diag {
    Scalar(f64),
    Entries(Vec<f64>),
}

impl Diag {
    fn expand<const N: usize>(&self) -> Option<[f64; N]> {
        match self {
            Diag::Scalar(c) => Some([*c; N]),
            Diag::Entries(v) => v.as_slice().try_into().ok(),
        }
    }
    fn len(&self) -> usize {
        match self {
            Diag::Scalar(_) => 1,
            Diag::Entries(v) => v.len(),
        }
    }
}

/// The gains of Ch. 6–7 by the thesis' names (module doc).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    pub lambda_qm: Option<Vec<f64>>,
    pub lambda_e: Option<Vec<f64>>,
    pub lambda_z: Option<f64>,
    pub lambda_p_b0: Option<Vec<f64>>,
    pub lambda_psi: Option<f64>,
    pub lambda_p_ee: Option<Vec<f64>>,
    pub lambda_e_ee: Option<Vec<f64>>,
    /// c (m/s per rad), NOT in the thesis: Scenario II adds `c·θ` (base pitch) to the
    /// end-effector z row's required velocity and `c·θ̇` to its rate ([`super::task`]), which
    /// damps II's internal roll/pitch dynamics. 0 (the default) is the thesis' design.
    pub pitch_to_ee_z: Option<f64>,
}

/// One diagonal matrix per body: base, each arm link, the object B(n+1), and all rotors.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerBody {
    pub base: Diag,
    pub links: Vec<Diag>,
    pub object: Diag,
    pub rotors: Option<Diag>,
}

/// Explicit θ⁻/θ⁺ of one body.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsOverride {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// Parameter bounds: a relative default around the URDF θ and per-body overrides.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsConfig {
    #[serde(default = "default_relative")]
    pub relative: f64,
    #[serde(default = "default_absolute")]
    pub absolute: f64,
    #[serde(default, rename = "override")]
    pub overrides: BTreeMap<String, BoundsOverride>,
}

fn default_relative() -> f64 {
    0.5
}
fn default_absolute() -> f64 {
    1e-3
}

impl Default for BoundsConfig {
    fn default() -> Self {
        BoundsConfig {
            relative: default_relative(),
            absolute: default_absolute(),
            overrides: BTreeMap::new(),
        }
    }
}

/// A controllable end-effector direction in B(n+1) (x y z, roll pitch yaw).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EeDirection {
    X,
    Y,
    Z,
    Roll,
    Pitch,
    Yaw,
}

impl EeDirection {
    fn index(self) -> usize {
        self as usize
    }
}

/// The frame whose x, y, z the end-effector position rows select.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EeFrame {
    /// The inertial frame I (§11.2.3 selects its X and Z).
    #[default]
    Inertial,
    /// I turned about its z axis by the desired base yaw ψ^(d): x is the base's heading in the
    /// horizontal plane. A planar arm reaches along x_B0, so while the base yaws (the first stage
    /// of §11.1.1 turns it by π/2) only this frame keeps the selected rows on the arm's reach.
    Heading,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndEffectorConfig {
    /// Controlled directions; `None` means all six.
    pub select: Option<Vec<EeDirection>>,
    /// The frame of the position directions x, y, z (`select`).
    #[serde(default)]
    pub frame: EeFrame,
    /// Arm joints held at their reference by (6.8) instead of taking part in the redundancy
    /// resolution (7.12) (§11.2.3: "the first joint locked"), by URDF joint name.
    #[serde(default)]
    pub lock: Vec<String>,
}

/// The file as written (see the module doc).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    pub scenario: Scenario,
    pub rotor_dynamics: bool,
    pub control_rate_hz: f64,
    pub gains: Gains,
    pub k: PerBody,
    pub gamma: PerBody,
    #[serde(default)]
    pub bounds: BoundsConfig,
    #[serde(default)]
    pub end_effector: EndEffectorConfig,
}

/// A configuration error: the file, the dotted key, and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// The file (or other source) the configuration came from, as given.
    pub file: String,
    pub key: String,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}: {}", self.file, self.key, self.message)
    }
}

impl core::error::Error for ConfigError {}

/// The per-body quantities of one body after validation.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyControl {
    /// "base", "link1".."linkn", "object", "rotor1".."rotorm".
    pub name: String,
    /// K_α diagonal of (4.1).
    pub k: [f64; 6],
    /// Γ_α diagonal of (4.3) (0 = off).
    pub gamma: Theta,
    /// θ̂(0): the URDF θ (for B0 without rotor dynamics: the base with its rotors lumped).
    pub theta0: Theta,
    /// Adaptation law with ρ = 1/Γ and the bounds θ⁻/θ⁺.
    pub adaptation: Adaptation,
}

/// A configuration validated against a [`Model`].
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    pub config: ControllerConfig,
    /// Bodies in the order base, B1..Bn, B(n+1), then P1..Pm when `rotor_dynamics`.
    pub bodies: Vec<BodyControl>,
    /// Controlled end-effector directions (x y z roll pitch yaw); all false outside II/IV.
    pub ee_mask: [bool; 6],
    /// Arm joints held by (6.8) in II/IV (`end_effector.lock`); all false otherwise.
    pub locked: Vec<bool>,
}

impl ControllerConfig {
    /// Read and parse `path` (no model checks).
    #[cfg(feature = "std")]
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            file: path.display().to_string(),
            key: "(file)".into(),
            message: e.to_string(),
        })?;
        Self::parse(&text, path)
    }

    /// Parse TOML text; `path` is only used in errors.
    #[cfg(feature = "std")]
    pub fn parse(text: &str, path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        let de = toml::Deserializer::new(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let key = e.path().to_string();
            let inner = e.into_inner();
            let mut message = inner.message().to_string();
            if let Some(span) = inner.span() {
                let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                message = format!("{message} (line {line})");
            }
            ConfigError {
                file: path.as_ref().display().to_string(),
                key: if key == "." {
                    "(top level)".into()
                } else {
                    key
                },
                message,
            }
        })
    }

    /// Check against `model` and expand every per-body quantity; `source` (the file's path, or
    /// "defaults") names the configuration in errors.
    pub fn validate(
        self,
        model: &Model,
        source: impl core::fmt::Display,
    ) -> Result<Controller, ConfigError> {
        let file = source.to_string();
        let err = |key: &str, message: String| ConfigError {
            file: file.clone(),
            key: key.to_string(),
            message,
        };
        let n = model.n_arm();
        let m = model.n_rotors();
        let sc = self.scenario;

        if !(self.control_rate_hz.is_finite() && self.control_rate_hz > 0.0) {
            return Err(err(
                "control_rate_hz",
                format!("must be positive, got {}", self.control_rate_hz),
            ));
        }

        // Gains (Ch. 6–7). `need` = the scenario uses it.
        let g = &self.gains;
        let vec_gain = |key: &str, v: &Option<Vec<f64>>, len: usize, what: &str, need: bool| match v
        {
            None if need => Err(err(
                key,
                format!("required by Scenario {sc:?}, missing ({len} entries, {what})"),
            )),
            None => Ok(()),
            Some(v) if v.len() != len => Err(err(
                key,
                format!("expected {len} entries ({what}), got {}", v.len()),
            )),
            Some(v) => match v.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
                Some(i) => Err(err(
                    key,
                    format!("entry {i} must be positive, got {}", v[i]),
                )),
                None => Ok(()),
            },
        };
        let scalar_gain = |key: &str, v: Option<f64>, need: bool| match v {
            None if need => Err(err(key, format!("required by Scenario {sc:?}, missing"))),
            Some(x) if !(x.is_finite() && x > 0.0) => {
                Err(err(key, format!("must be positive, got {x}")))
            }
            _ => Ok(()),
        };
        vec_gain(
            "gains.lambda_qm",
            &g.lambda_qm,
            n,
            "one per arm joint",
            sc.controls_joints(),
        )?;
        let aa = sc.controls_altitude_attitude();
        vec_gain("gains.lambda_e", &g.lambda_e, 3, "roll, pitch, yaw", aa)?;
        scalar_gain("gains.lambda_z", g.lambda_z, aa)?;
        vec_gain("gains.lambda_p_b0", &g.lambda_p_b0, 3, "x, y, z", !aa)?;
        scalar_gain("gains.lambda_psi", g.lambda_psi, !aa)?;

        // End-effector selection (Scenarios II/IV, §11.2.3).
        let mut ee_mask = [false; 6];
        // Outside II/IV a selection is checked but unused (ee_mask stays all false), so one file
        // can hold both scenarios' settings (Tables 11.3–11.4).
        if let Some(sel) = &self.end_effector.select {
            if sel.is_empty() {
                return Err(err("end_effector.select", "is empty".into()));
            }
            for d in sel {
                if ee_mask[d.index()] {
                    return Err(err("end_effector.select", format!("{d:?} listed twice")));
                }
                ee_mask[d.index()] = true;
            }
        } else {
            ee_mask = [true; 6];
        }
        if !sc.controls_ee() {
            ee_mask = [false; 6];
        }
        let n_ee = ee_mask.iter().filter(|&&b| b).count();
        if n_ee > n {
            return Err(err(
                "end_effector.select",
                format!(
                    "Scenario {sc:?} controls {n_ee} end-effector directions{} but the arm has {n} joints; \
                     select at most {n} of x, y, z, roll, pitch, yaw",
                    if self.end_effector.select.is_none() { " (all six by default)" } else { "" }
                ),
            ));
        }
        // Locked joints (II/IV): known arm joints, each once, rows within the arm's freedom, a
        // positive Λ_qm entry.
        let arm_names: Vec<&str> = model.joint_names().take(n).collect();
        let mut locked = vec![false; n];
        for (i, name) in self.end_effector.lock.iter().enumerate() {
            let key = format!("end_effector.lock[{i}]");
            let Some(j) = arm_names.iter().position(|a| a == name) else {
                return Err(err(
                    &key,
                    format!(
                        "no arm joint '{name}' (arm joints: {})",
                        arm_names.join(", ")
                    ),
                ));
            };
            if locked[j] {
                return Err(err(&key, format!("'{name}' listed twice")));
            }
            locked[j] = true;
        }
        if !sc.controls_ee() {
            locked = vec![false; n];
        }
        let n_locked = locked.iter().filter(|&&b| b).count();
        if n_ee + n_locked > n {
            return Err(err(
                "end_effector.lock",
                format!(
                    "{n_ee} end-effector directions and {n_locked} locked joints need more than \
                     the arm's {n} joints"
                ),
            ));
        }
        if n_locked > 0 {
            match &g.lambda_qm {
                Some(v) if v.len() == n => {
                    if let Some(j) =
                        (0..n).find(|&j| locked[j] && !(v[j].is_finite() && v[j] > 0.0))
                    {
                        return Err(err(
                            "gains.lambda_qm",
                            format!(
                                "entry {j} must be positive: joint '{}' is locked",
                                arm_names[j]
                            ),
                        ));
                    }
                }
                _ => {
                    return Err(err(
                        "gains.lambda_qm",
                        format!("required by end_effector.lock ({n} entries, one per arm joint)"),
                    ))
                }
            }
        }
        // ee gains: entries of selected directions must be positive, others ≥ 0 (ignored).
        let ee_gain = |key: &str, v: &Option<Vec<f64>>, offset: usize, what: &str| {
            let need = ee_mask[offset..offset + 3].iter().any(|&b| b);
            match v {
                None if need => Err(err(
                    key,
                    format!("required by Scenario {sc:?} with this end_effector.select, missing (3 entries, {what})"),
                )),
                None => Ok(()),
                Some(v) if v.len() != 3 => {
                    Err(err(key, format!("expected 3 entries ({what}), got {}", v.len())))
                }
                Some(v) => {
                    for (i, &x) in v.iter().enumerate() {
                        let sel = ee_mask[offset + i];
                        if !x.is_finite() || x < 0.0 || (sel && x == 0.0) {
                            return Err(err(
                                key,
                                format!(
                                    "entry {i} must be {} (direction {}), got {x}",
                                    if sel { "positive" } else { "≥ 0" },
                                    if sel { "selected" } else { "not selected" }
                                ),
                            ));
                        }
                    }
                    Ok(())
                }
            }
        };
        ee_gain("gains.lambda_p_ee", &g.lambda_p_ee, 0, "x, y, z")?;
        ee_gain("gains.lambda_e_ee", &g.lambda_e_ee, 3, "roll, pitch, yaw")?;
        if let Some(c) = g.pitch_to_ee_z {
            if !c.is_finite() {
                return Err(err(
                    "gains.pitch_to_ee_z",
                    format!("must be finite, got {c}"),
                ));
            }
            if c != 0.0 && sc == Scenario::II && !ee_mask[2] {
                return Err(err(
                    "gains.pitch_to_ee_z",
                    "acts on the end-effector z row, which end_effector.select leaves out".into(),
                ));
            }
        }

        // Per-body K, Γ and bounds.
        if self.k.links.len() != n {
            return Err(err(
                "k.links",
                format!(
                    "expected {n} entries (one per arm link), got {}",
                    self.k.links.len()
                ),
            ));
        }
        if self.gamma.links.len() != n {
            return Err(err(
                "gamma.links",
                format!(
                    "expected {n} entries (one per arm link), got {}",
                    self.gamma.links.len()
                ),
            ));
        }
        if self.rotor_dynamics && m > 0 {
            for (key, v) in [
                ("k.rotors", &self.k.rotors),
                ("gamma.rotors", &self.gamma.rotors),
            ] {
                if v.is_none() {
                    return Err(err(
                        key,
                        "required when rotor_dynamics = true, missing".into(),
                    ));
                }
            }
        }
        let b = &self.bounds;
        if !(b.relative.is_finite() && b.relative >= 0.0) {
            return Err(err(
                "bounds.relative",
                format!("must be ≥ 0, got {}", b.relative),
            ));
        }
        if !(b.absolute.is_finite() && b.absolute >= 0.0) {
            return Err(err(
                "bounds.absolute",
                format!("must be ≥ 0, got {}", b.absolute),
            ));
        }
        let mut names: Vec<String> = vec!["base".into()];
        names.extend((1..=n).map(|i| format!("link{i}")));
        names.push("object".into());
        names.push("rotors".into());
        if let Some(bad) = b.overrides.keys().find(|k| !names.contains(k)) {
            return Err(err(
                &format!("bounds.override.{bad}"),
                format!("unknown body; expected one of {}", names.join(", ")),
            ));
        }

        let mut bodies = Vec::new();
        let mut add = |name: String,
                       group: &str,
                       kd: &Diag,
                       kkey: String,
                       gd: &Diag,
                       gkey: String,
                       inertia: &Inertia|
         -> Result<(), ConfigError> {
            let k: [f64; 6] = kd.expand().ok_or_else(|| {
                err(
                    &kkey,
                    format!("expected 6 entries or one number, got {}", kd.len()),
                )
            })?;
            if let Some(i) = k.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(err(
                    &kkey,
                    format!("entry {i} must be positive, got {}", k[i]),
                ));
            }
            let gamma: Theta = gd.expand().ok_or_else(|| {
                err(
                    &gkey,
                    format!("expected 13 entries or one number, got {}", gd.len()),
                )
            })?;
            if let Some(i) = gamma.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(err(
                    &gkey,
                    format!("entry {i} must be ≥ 0 (0 = off), got {}", gamma[i]),
                ));
            }
            let theta0 = inertia.theta();
            let (lower, upper) = match b.overrides.get(group) {
                Some(o) => {
                    let key = format!("bounds.override.{group}");
                    let lo: Theta = o.lower.as_slice().try_into().map_err(|_| {
                        err(
                            &format!("{key}.lower"),
                            format!("expected {N_THETA} entries, got {}", o.lower.len()),
                        )
                    })?;
                    let hi: Theta = o.upper.as_slice().try_into().map_err(|_| {
                        err(
                            &format!("{key}.upper"),
                            format!("expected {N_THETA} entries, got {}", o.upper.len()),
                        )
                    })?;
                    for i in 0..N_THETA {
                        if !(lo[i].is_finite() && hi[i].is_finite() && lo[i] <= hi[i]) {
                            return Err(err(
                                &key,
                                format!(
                                    "entry {i}: lower {} must be ≤ upper {} (both finite)",
                                    lo[i], hi[i]
                                ),
                            ));
                        }
                    }
                    (lo, hi)
                }
                None => {
                    let mut lo = [0.0; N_THETA];
                    let mut hi = [0.0; N_THETA];
                    for i in 0..N_THETA {
                        let w = (b.relative * theta0[i].abs()).max(b.absolute);
                        lo[i] = theta0[i] - w;
                        hi[i] = theta0[i] + w;
                    }
                    (lo, hi)
                }
            };
            let adaptation = Adaptation::from_gamma(&gamma, &lower, &upper)
                .map_err(|e| err(&gkey, e.to_string()))?;
            bodies.push(BodyControl {
                name,
                k,
                gamma,
                theta0,
                adaptation,
            });
            Ok(())
        };
        add(
            "base".into(),
            "base",
            &self.k.base,
            "k.base".into(),
            &self.gamma.base,
            "gamma.base".into(),
            // Rotors lumped into the base (Ch. 6–7): B0 is the base with its rotors.
            &if self.rotor_dynamics {
                model.base.inertia
            } else {
                model.lumped_base_inertia()
            },
        )?;
        for (i, link) in model.arm.iter().enumerate() {
            let name = format!("link{}", i + 1);
            add(
                name.clone(),
                &name,
                &self.k.links[i],
                format!("k.links[{i}]"),
                &self.gamma.links[i],
                format!("gamma.links[{i}]"),
                &link.body.inertia,
            )?;
        }
        add(
            "object".into(),
            "object",
            &self.k.object,
            "k.object".into(),
            &self.gamma.object,
            "gamma.object".into(),
            &model.end_effector.object,
        )?;
        if self.rotor_dynamics {
            if let (Some(kd), Some(gd)) = (&self.k.rotors, &self.gamma.rotors) {
                for (i, r) in model.rotors.iter().enumerate() {
                    add(
                        format!("rotor{}", i + 1),
                        "rotors",
                        kd,
                        "k.rotors".into(),
                        gd,
                        "gamma.rotors".into(),
                        &r.body.inertia,
                    )?;
                }
            }
        }
        Ok(Controller {
            config: self,
            bodies,
            ee_mask,
            locked,
        })
    }
}

/// Load `path` and validate it against `model`.
#[cfg(feature = "std")]
pub fn load_controller(path: impl AsRef<Path>, model: &Model) -> Result<Controller, ConfigError> {
    let path = path.as_ref();
    ControllerConfig::load(path)?.validate(model, path.display())
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerovdc_model::load_model;
    use std::path::{Path, PathBuf};

    fn robots() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
    }

    fn model(name: &str) -> Model {
        load_model(robots().join(format!("{name}.urdf"))).unwrap()
    }

    #[test]
    fn shipped_configs_load_and_validate() {
        for name in ["thesis_sim_octo_arm2", "thesis_octo_arm3"] {
            let m = model(name);
            let c = load_controller(robots().join(format!("{name}.toml")), &m)
                .unwrap_or_else(|e| panic!("{e}"));
            let expect = m.n_arm()
                + 2
                + if c.config.rotor_dynamics {
                    m.n_rotors()
                } else {
                    0
                };
            assert_eq!(c.bodies.len(), expect, "{name}");
            for b in &c.bodies {
                for i in 0..N_THETA {
                    let (lo, hi) = (b.adaptation.lower()[i], b.adaptation.upper()[i]);
                    assert!(
                        lo <= b.theta0[i] && b.theta0[i] <= hi,
                        "{name} {} θ{i}",
                        b.name
                    );
                }
            }
        }
        // Table 11.2: Γ_B0 = I13 (ρ = 1), Γ_Pi = 0 (off).
        let m = model("thesis_sim_octo_arm2");
        let c = load_controller(robots().join("thesis_sim_octo_arm2.toml"), &m).unwrap();
        assert_eq!(c.bodies[0].adaptation.rho(), &[1.0; N_THETA]);
        assert_eq!(c.bodies[0].k, [10.0, 10.0, 10.0, 2.0, 2.0, 2.0]);
        assert!(c.bodies.last().unwrap().adaptation.is_off());
        // Tables 11.3–11.4: only Γ_B0(1,1) = 0.2 adapts.
        let m = model("thesis_octo_arm3");
        let c = load_controller(robots().join("thesis_octo_arm3.toml"), &m).unwrap();
        let mut rho = [0.0; N_THETA];
        rho[0] = 5.0;
        assert_eq!(c.bodies[0].adaptation.rho(), &rho);
        assert!(c.bodies[1..].iter().all(|b| b.adaptation.is_off()));
    }

    const BASE: &str = r#"
scenario = "I"
rotor_dynamics = false
control_rate_hz = 500.0
[gains]
lambda_qm = [4.0, 2.0]
lambda_e = [2.0, 2.0, 2.0]
lambda_z = 10.0
[k]
base = 1.0
links = [2.0, 2.0]
object = 3.0
[gamma]
base = 1.0
links = [0.2, 0.2]
object = 0.0
"#;

    fn check(text: &str, key: &str, needle: &str) {
        let m = model("thesis_sim_octo_arm2");
        let file = "robots/x.toml";
        let e = ControllerConfig::parse(text, file)
            .and_then(|c| c.validate(&m, file))
            .expect_err("must fail");
        let s = e.to_string();
        assert_eq!(e.key, key, "{s}");
        assert!(s.starts_with("robots/x.toml: "), "{s}");
        assert!(s.contains(needle), "{s}");
    }

    #[test]
    fn base_text_is_valid() {
        let m = model("thesis_sim_octo_arm2");
        ControllerConfig::parse(BASE, "x")
            .unwrap()
            .validate(&m, "x")
            .unwrap();
    }

    #[test]
    fn each_error_names_the_key() {
        // Size.
        check(
            &BASE.replace("lambda_qm = [4.0, 2.0]", "lambda_qm = [4.0, 2.0, 1.0]"),
            "gains.lambda_qm",
            "gains.lambda_qm: expected 2 entries (one per arm joint), got 3",
        );
        check(
            &BASE.replace("links = [2.0, 2.0]", "links = [2.0]"),
            "k.links",
            "expected 2",
        );
        check(
            &BASE.replace(
                "base = 1.0\nlinks = [0.2",
                "base = [1.0, 2.0]\nlinks = [0.2",
            ),
            "gamma.base",
            "13 entries",
        );
        // Positivity.
        check(
            &BASE.replace("lambda_z = 10.0", "lambda_z = -1.0"),
            "gains.lambda_z",
            "positive",
        );
        check(
            &BASE.replace("object = 3.0", "object = 0.0"),
            "k.object",
            "positive",
        );
        check(
            &BASE.replace("links = [0.2, 0.2]", "links = [0.2, -0.2]"),
            "gamma.links[1]",
            "≥ 0",
        );
        check(&BASE.replace("500.0", "0.0"), "control_rate_hz", "positive");
        // Missing for the scenario.
        check(
            &BASE.replace("lambda_z = 10.0\n", ""),
            "gains.lambda_z",
            "required by Scenario I",
        );
        check(
            &BASE.replace("rotor_dynamics = false", "rotor_dynamics = true"),
            "k.rotors",
            "rotor_dynamics",
        );
        // Unknown keys, top level and nested.
        check(&format!("foo = 1\n{BASE}"), "foo", "unknown field");
        check(
            &BASE.replace("lambda_z = 10.0", "lambda_z = 10.0\nlambda_zz = 1.0"),
            "gains.lambda_zz",
            "unknown field",
        );
        // Bad scenario value and bad type.
        check(
            &BASE.replace("\"I\"", "\"V\""),
            "scenario",
            "unknown variant",
        );
        check(
            &BASE.replace("rotor_dynamics = false", "rotor_dynamics = 3"),
            "rotor_dynamics",
            "",
        );
        // Bounds.
        let ordered = format!(
            "{BASE}[bounds.override.base]\nlower = {:?}\nupper = {:?}\n",
            [1.0; 13], [0.0; 13]
        );
        check(
            &ordered,
            "bounds.override.base",
            "entry 0: lower 1 must be ≤ upper 0",
        );
        check(
            &format!("{BASE}[bounds.override.link7]\nlower = []\nupper = []\n"),
            "bounds.override.link7",
            "unknown body",
        );
        check(
            &format!("{BASE}[bounds.override.object]\nlower = [0.0]\nupper = []\n"),
            "bounds.override.object.lower",
            "expected 13",
        );
        check(
            &format!("{BASE}[bounds]\nrelative = -0.5\n"),
            "bounds.relative",
            "≥ 0",
        );
        // Scenario II on a 2-joint arm without an ee selection.
        let s2 = BASE.replace("\"I\"", "\"II\"").replace(
            "lambda_z = 10.0",
            "lambda_z = 10.0\nlambda_p_b0 = [2.0, 2.0, 8.0]\nlambda_psi = 1.0\nlambda_p_ee = [4.0, 2.0, 10.0]\nlambda_e_ee = [1.0, 1.0, 1.0]",
        );
        check(&s2, "end_effector.select", "arm has 2 joints");
        check(
            &format!("{s2}[end_effector]\nselect = [\"x\", \"y\", \"z\"]\n"),
            "end_effector.select",
            "at most 2",
        );
        check(
            &format!("{s2}[end_effector]\nselect = [\"x\", \"up\"]\n"),
            "end_effector.select[1]",
            "unknown variant",
        );
        let ok = format!("{s2}[end_effector]\nselect = [\"y\", \"z\"]\n");
        let m = model("thesis_sim_octo_arm2");
        let c = ControllerConfig::parse(&ok, "x")
            .unwrap()
            .validate(&m, "x")
            .unwrap();
        assert_eq!(c.ee_mask, [false, true, true, false, false, false]);
        // A selected direction needs a positive gain.
        check(
            &ok.replace(
                "lambda_p_ee = [4.0, 2.0, 10.0]",
                "lambda_p_ee = [4.0, 0.0, 10.0]",
            ),
            "gains.lambda_p_ee",
            "entry 1 must be positive",
        );
        // The damping of II's internal dynamics acts on the z row: finite, and z selected.
        let xy = format!("{s2}[end_effector]\nselect = [\"x\", \"y\"]\n");
        let damped = |text: &str, c: &str| {
            text.replace(
                "lambda_psi = 1.0",
                &format!("lambda_psi = 1.0\npitch_to_ee_z = {c}"),
            )
        };
        check(&damped(&xy, "-4.0"), "gains.pitch_to_ee_z", "leaves out");
        check(&damped(&ok, "nan"), "gains.pitch_to_ee_z", "must be finite");
        ControllerConfig::parse(&damped(&ok, "-4.0"), "x")
            .unwrap()
            .validate(&m, "x")
            .unwrap();
        // Locked joints (§11.2.3): known names, once each, within the arm's freedom.
        let one = format!("{s2}[end_effector]\nselect = [\"z\"]\nlock = [\"joint_1\"]\n");
        let c = ControllerConfig::parse(&one, "x")
            .unwrap()
            .validate(&m, "x")
            .unwrap();
        assert_eq!(c.locked, vec![true, false]);
        check(
            &one.replace("lock = [\"joint_1\"]", "lock = [\"elbow\"]"),
            "end_effector.lock[0]",
            "no arm joint 'elbow'",
        );
        check(
            &one.replace("lock = [\"joint_1\"]", "lock = [\"joint_1\", \"joint_1\"]"),
            "end_effector.lock[1]",
            "listed twice",
        );
        check(
            &one.replace("select = [\"z\"]", "select = [\"x\", \"z\"]"),
            "end_effector.lock",
            "need more than the arm's 2 joints",
        );
    }
}

//! Default controller configuration derived from the model, for robots without a hand-tuned
//! `robots/NAME.toml` (the thesis robots keep theirs: Tables 11.2–11.4).
//!
//! Every number comes from the URDF by the rules below and a handful of robot-independent
//! constants (`pub const` here). None of them is in the thesis, which tunes each robot by hand;
//! the rules follow the structure of the control law instead.
//!
//! # Velocity loops: K_α of (4.1)
//!
//! The local control `F*_α = Y_α·θ̂_α + K_α·(V_α^(r) − V_α)` (4.1) makes the velocity error of
//! each body decay like `M_α·ṡ = −K_α·s` (the dissipative term of the Lyapunov derivative of
//! Theorem 1 / (9.7)). Choosing
//!
//! ```text
//! K_α = ω_α · diag(m, m, m, I_o,xx, I_o,yy, I_o,zz),   I_o = Ic + m·(|r|²·1 − r·rᵀ)
//! ```
//!
//! (m, r, Ic of the body in its own frame, the frame of (3.22)) gives every body, and so every
//! joint (the joint damping is the sum of the outboard bodies' K projected through the chain,
//! as the joint inertia is the sum of their M), roughly the velocity-loop bandwidth ω_α:
//!
//! - the base B0 (and the rotors P_i of Ch. 8, (8.5)): [`BASE_BANDWIDTH`], since its wrench
//!   comes through the rotors' speed loops and spin-up (≈ 10 ms);
//! - the arm links B1..Bn and the object B(n+1): [`ARM_BANDWIDTH`] = 0.1 × the control rate,
//!   since the joint torques act at once. ω·dt = 0.1 leaves a factor 20 to the sampled loop's
//!   limit K·dt/M < 2, enough for the diagonal K's over-estimate of a slender link's inertia
//!   about its centre of mass (≤ 7×). The arm needs it: before the adaptation has learnt a
//!   grasped payload at lever r, the joint sags by about g/(ω·λ·r) whatever its mass.
//!
//! The lumped base B0 of Ch. 6–7 uses the base with its rotors welded on (§6.1.2), the same
//! inertia the controller adapts. A body whose URDF mass is zero (the end-effector object
//! B(n+1), (3.23)) is sized as the expected payload ([`PAYLOAD_FRACTION`] of the arm's mass);
//! every angular entry gets `m·(1 cm)²` added so a point mass on an axis still has a positive K.
//! The rotors share one K (the file format's), from rotor 1's inertia.
//!
//! # Task rows: Λ of (6.8)–(6.10), (7.1)–(7.2), (7.7)–(7.8)
//!
//! The required velocities `V^(r) = V^(d) + Λ·(x^(d) − x)` make the position error decay at Λ
//! once the velocity loop has converged, a cascade: Λ must be well below ω. Every row gets
//! `λ = ω / `[`CASCADE_RATIO`] of the bodies it moves: the joint rows Λ_qm (6.8) the arm's ω,
//! the base rows Λ_E_B0 (6.9), λ_z (6.10), λ_Ψ (7.8) and the end-effector rows Λ_P_B(n+1),
//! Λ_E_B(n+1) (7.2) (which move the whole robot in II) the base's. The base x, y of Scenarios
//! II/III (7.7), which the base reaches only by tilting (under-actuation), get a quarter of that,
//! the ratio of Table 11.2's Λ_P_B0 = diag(2, 2, 8). II's extra damping `pitch_to_ee_z` (not in
//! the thesis) depends on the arm's geometry and stays 0 (the thesis' design).
//!
//! # Adaptation: Γ of (4.3)
//!
//! A mass error Δm of a body is a force Δm·g that the velocity loop holds with `s = Δm·g/K_lin`;
//! (4.3) `dθ̂/dt = Γ⁻¹·Yᵀ·s` with a regressor entry ≈ g then removes it with the time constant
//! `T = K_lin·Γ_mm/g²`. Likewise a first-moment error Δ(m·r) is a torque g·Δ(m·r) held by K_ang.
//! So, per body,
//!
//! ```text
//! Γ_mm = g²·T / K_lin,      Γ_(m·r_i) = g²·T / K_ang,i′   (K_ang,i′: mean of the two angular
//!                                                           entries about the axes ⟂ i)
//! ```
//!
//! with one adaptation time T = [`ADAPTATION_TIME`] for everything: Γ is scaled to each
//! parameter's own units and magnitude through K. The pair (velocity error, parameter error)
//! is then an oscillator `M·ṡ = −K·s − g·θ̃`, `θ̃̇ = g·s/Γ` of damping ratio `√(ω·T)/2`: T =
//! 2/ω_base keeps it ≥ 0.71 for every body. (Table 11.2's object, K_B3 = 3, Γ_B3 = 0.2, has T ≈
//! 6 ms: the thesis too learns a grasped ball within tens of milliseconds.) Only these four
//! gravity-visible entries adapt (m, m·rx, m·ry, m·rz: what a grasped payload changes, (3.22));
//! the second moments and inertias are barely excited by the missions' accelerations and stay
//! at the URDF values (Γ = 0, as Tables 11.3–11.4 do for all entries but the base mass). Rotors do
//! not adapt (Table 11.2: Γ_Pi = 0).
//!
//! # Bounds of Zhu's projection (4.3)
//!
//! θ± = θ_URDF ± max(50 %·|θ_URDF|, 1e-3) as in the shipped files, except the object B(n+1),
//! whose URDF θ is the empty gripper: its mass may grow to the arm's mass (the payload capacity
//! assumed), its first moments to ± that mass times ℓ and its second moments to that mass times
//! ℓ², ℓ a quarter of the distance from the last joint to the end-effector frame (at least 1 cm):
//! an object held at the tip, smaller than the last link.
//!
//! Every K, Γ and bound is rounded to 4 significant digits (a readable file).
//!
//! # Rate and end-effector rows
//!
//! 1 kHz ([`CONTROL_RATE_HZ`], as `robots/thesis_sim_octo_arm2.toml`). Scenarios II/IV control
//! as many end-effector directions as the arm has joints: x y z for n ≥ 3, x z in the heading
//! frame for a planar 2-joint arm (§11.1.2), z for n = 1; for n ≥ 6 also roll, pitch and yaw,
//! unless the end-effector frame is pitched by more than 60° at q = 0: the Euler-angle rows
//! (7.2) are singular at pitch ±90° (G(E) of (3.16)).

use super::config::{
    BoundsConfig, BoundsOverride, ControllerConfig, Diag, EeDirection, EeFrame, EndEffectorConfig,
    Gains, PerBody, Scenario,
};
use crate::prelude::*;
use aerovdc_model::{Inertia, Model, GRAVITY, N_THETA};
use core::fmt::Write;

/// The control rate (Hz).
pub const CONTROL_RATE_HZ: f64 = 1000.0;
/// ω of the base and rotors (rad/s): below the rotors' speed loops (≈ 100 rad/s for a 10 ms
/// ESC loop).
pub const BASE_BANDWIDTH: f64 = 40.0;
/// ω of the arm links and the object (rad/s): ω·dt = 0.1 at [`CONTROL_RATE_HZ`].
pub const ARM_BANDWIDTH: f64 = 0.1 * CONTROL_RATE_HZ;
/// ω / λ: how much faster the velocity loops are than the task rows.
pub const CASCADE_RATIO: f64 = 4.0;
/// T (s): time constant of the adaptation of the masses and first moments, 2/ω_base.
pub const ADAPTATION_TIME: f64 = 2.0 / BASE_BANDWIDTH;
/// The expected payload, as a fraction of the arm's mass (sizes K of the object B(n+1)).
pub const PAYLOAD_FRACTION: f64 = 0.2;
/// Radius added to every body's rotational inertia (m), so K_ang > 0.
const MIN_RADIUS: f64 = 0.01;

/// Mass of the arm links B1..Bn (kg).
pub fn arm_mass(model: &Model) -> f64 {
    model.arm.iter().map(|l| l.body.inertia.mass).sum()
}

/// The mass that sizes a body's K: its own, or the payload for a massless body.
fn sizing_mass(model: &Model, inertia: &Inertia) -> f64 {
    if inertia.mass > 0.0 {
        inertia.mass
    } else {
        // A massless arm: at least 1 % of the whole robot.
        (PAYLOAD_FRACTION * arm_mass(model)).max(0.01 * model.total_mass())
    }
}

/// K_α = ω·diag(m, m, m, I_o) (module doc).
fn k_of(model: &Model, inertia: &Inertia, w: f64) -> [f64; 6] {
    let m = sizing_mass(model, inertia);
    let r = if inertia.mass > 0.0 {
        inertia.com
    } else {
        nalgebra::Vector3::zeros()
    };
    let io = |i: usize| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        inertia.inertia_com[(i, i)] + m * (r[j] * r[j] + r[k] * r[k] + MIN_RADIUS * MIN_RADIUS)
    };
    round_all([w * m, w * m, w * m, w * io(0), w * io(1), w * io(2)])
}

/// `x` to 4 significant digits, so the TOML reads well and still parses back exactly.
fn round4(x: f64) -> f64 {
    format!("{x:.3e}").parse().unwrap_or(x)
}

fn round_all<const N: usize>(v: [f64; N]) -> [f64; N] {
    v.map(round4)
}

/// Γ of the masses and first moments, 0 elsewhere (module doc).
fn gamma_of(k: &[f64; 6]) -> Vec<f64> {
    let gt = GRAVITY * GRAVITY * ADAPTATION_TIME;
    let mut g = vec![0.0; N_THETA];
    g[0] = round4(gt / k[0]);
    for i in 0..3 {
        let k_perp = 0.5 * (k[3 + (i + 1) % 3] + k[3 + (i + 2) % 3]);
        g[1 + i] = round4(gt / k_perp);
    }
    g
}

/// Pitch (ZYX Euler angles) of the end-effector frame in B0 with every arm joint at 0.
fn ee_pitch_at_zero(model: &Model) -> f64 {
    let pose = model
        .arm
        .iter()
        .fold(aerovdc_model::Pose::identity(), |p, l| {
            p.compose(&l.joint.pose(0.0))
        })
        .compose(&model.end_effector.pose);
    (-pose.rotation[(2, 0)]).clamp(-1.0, 1.0).asin()
}

/// The default configuration of `model` (module doc).
pub fn default_config(model: &Model, scenario: Scenario, rotor_dynamics: bool) -> ControllerConfig {
    let n = model.n_arm();
    let lambda = BASE_BANDWIDTH / CASCADE_RATIO;
    let lambda_arm = ARM_BANDWIDTH / CASCADE_RATIO;
    let base_inertia = if rotor_dynamics {
        model.base.inertia
    } else {
        model.lumped_base_inertia()
    };
    let k_base = k_of(model, &base_inertia, BASE_BANDWIDTH);
    let k_links: Vec<[f64; 6]> = model
        .arm
        .iter()
        .map(|l| k_of(model, &l.body.inertia, ARM_BANDWIDTH))
        .collect();
    let k_object = k_of(model, &model.end_effector.object, ARM_BANDWIDTH);
    let k_rotor = model
        .rotors
        .first()
        .map(|r| k_of(model, &r.body.inertia, BASE_BANDWIDTH));

    let position = vec![EeDirection::X, EeDirection::Y, EeDirection::Z];
    let (select, frame) = match n {
        0 | 1 => (vec![EeDirection::Z], EeFrame::Inertial),
        2 => (vec![EeDirection::X, EeDirection::Z], EeFrame::Heading),
        6.. if ee_pitch_at_zero(model).cos() > 0.5 => (
            [
                position,
                vec![EeDirection::Roll, EeDirection::Pitch, EeDirection::Yaw],
            ]
            .concat(),
            EeFrame::Inertial,
        ),
        _ => (position, EeFrame::Inertial),
    };

    // Object bounds: capacity = the arm's mass, size ℓ (module doc).
    let capacity = arm_mass(model).max(sizing_mass(model, &model.end_effector.object));
    let ell = (model.end_effector.pose.translation.norm() / 4.0).max(MIN_RADIUS);
    let capacity = round4(capacity);
    let (c1, c2) = (round4(capacity * ell), round4(capacity * ell * ell));
    let mut overrides = alloc::collections::BTreeMap::new();
    overrides.insert(
        "object".to_string(),
        BoundsOverride {
            lower: vec![
                0.0, -c1, -c1, -c1, 0.0, 0.0, 0.0, -c2, -c2, -c2, 0.0, 0.0, 0.0,
            ],
            upper: vec![capacity, c1, c1, c1, c2, c2, c2, c2, c2, c2, c2, c2, c2],
        },
    );

    let entries = |k: &[f64; 6]| Diag::Entries(k.to_vec());
    ControllerConfig {
        scenario,
        rotor_dynamics,
        control_rate_hz: CONTROL_RATE_HZ,
        gains: Gains {
            lambda_qm: Some(vec![lambda_arm; n]),
            lambda_e: Some(vec![lambda; 3]),
            lambda_z: Some(lambda),
            lambda_p_b0: Some(vec![lambda / 4.0, lambda / 4.0, lambda]),
            lambda_psi: Some(lambda),
            lambda_p_ee: Some(vec![lambda; 3]),
            lambda_e_ee: Some(vec![lambda; 3]),
            pitch_to_ee_z: None,
        },
        k: PerBody {
            base: entries(&k_base),
            links: k_links.iter().map(entries).collect(),
            object: entries(&k_object),
            rotors: k_rotor.as_ref().map(entries),
        },
        gamma: PerBody {
            base: Diag::Entries(gamma_of(&k_base)),
            links: k_links.iter().map(|k| Diag::Entries(gamma_of(k))).collect(),
            object: Diag::Entries(gamma_of(&k_object)),
            rotors: k_rotor.map(|_| Diag::Scalar(0.0)),
        },
        bounds: BoundsConfig {
            relative: 0.5,
            absolute: 1e-3,
            overrides,
        },
        end_effector: EndEffectorConfig {
            select: Some(select),
            frame,
            lock: vec![],
        },
    }
}

/// A TOML number that parses back to exactly `x` (Rust's shortest round-trip form).
fn num(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'E', 'i', 'N']) {
        s
    } else {
        format!("{s}.0")
    }
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", items.join(", "))
}

fn diag(d: &Diag) -> String {
    match d {
        Diag::Scalar(c) => num(*c),
        Diag::Entries(v) => list(v),
    }
}

fn scenario_name(s: Scenario) -> &'static str {
    match s {
        Scenario::I => "I",
        Scenario::II => "II",
        Scenario::III => "III",
        Scenario::IV => "IV",
    }
}

fn direction_name(d: EeDirection) -> &'static str {
    match d {
        EeDirection::X => "x",
        EeDirection::Y => "y",
        EeDirection::Z => "z",
        EeDirection::Roll => "roll",
        EeDirection::Pitch => "pitch",
        EeDirection::Yaw => "yaw",
    }
}

/// `config` as a commented `robots/NAME.toml` (format: [`super::config`]) that parses back to
/// the same configuration ([`ControllerConfig::parse`]). The comments name the thesis' symbols and
/// the bodies of `model`.
pub fn to_commented_toml(config: &ControllerConfig, model: &Model) -> String {
    let mut s = String::new();
    let c = config;
    let _ = writeln!(
        s,
        "# Controller configuration for {} ({}), derived from the model by\n\
         # runtime/src/vdc/defaults.rs (NOT thesis values: rules from the structure of the control law,\n\
         # see that file). Format: runtime/src/vdc/config.rs. Bodies: B0 base, B1–B{n} links,\n\
         # B{} = B(n+1) object, P1–P{} rotors.\n",
        model.name,
        model.source,
        model.n_arm() + 1,
        model.n_rotors(),
        n = model.n_arm(),
    );
    let _ = writeln!(
        s,
        "scenario = \"{}\"  # thesis §5.3: I, II, III or IV",
        scenario_name(c.scenario)
    );
    let _ = writeln!(
        s,
        "rotor_dynamics = {}  # true: rotors as bodies (Ch. 8); false: lumped into the base (Ch. 6–7)",
        c.rotor_dynamics
    );
    let _ = writeln!(s, "control_rate_hz = {}\n", num(c.control_rate_hz));

    let g = &c.gains;
    let _ = writeln!(s, "[gains]  # task-row bandwidths (1/s)");
    let vec_line = |s: &mut String, key: &str, v: &Option<Vec<f64>>, what: &str| {
        if let Some(v) = v {
            let _ = writeln!(s, "{key} = {}  # {what}", list(v));
        }
    };
    let scalar_line = |s: &mut String, key: &str, v: Option<f64>, what: &str| {
        if let Some(v) = v {
            let _ = writeln!(s, "{key} = {}  # {what}", num(v));
        }
    };
    vec_line(
        &mut s,
        "lambda_qm",
        &g.lambda_qm,
        "Λ_qm (6.8), one per arm joint (Scenarios I, III)",
    );
    vec_line(
        &mut s,
        "lambda_e",
        &g.lambda_e,
        "Λ_E_B0 (6.9), roll pitch yaw (I, IV)",
    );
    scalar_line(&mut s, "lambda_z", g.lambda_z, "λ_z (6.10) (I, IV)");
    vec_line(
        &mut s,
        "lambda_p_b0",
        &g.lambda_p_b0,
        "Λ_P_B0 (7.7), x y z (II, III)",
    );
    scalar_line(&mut s, "lambda_psi", g.lambda_psi, "λ_Ψ (7.8) (II, III)");
    vec_line(
        &mut s,
        "lambda_p_ee",
        &g.lambda_p_ee,
        "Λ_P_B(n+1) (7.2), x y z (II, IV)",
    );
    vec_line(
        &mut s,
        "lambda_e_ee",
        &g.lambda_e_ee,
        "Λ_E_B(n+1) (7.2), roll pitch yaw (II, IV)",
    );
    scalar_line(
        &mut s,
        "pitch_to_ee_z",
        g.pitch_to_ee_z,
        "NOT in the thesis: damping of II's internal dynamics",
    );

    let names: Vec<&str> = model.arm.iter().map(|l| l.body.link.as_str()).collect();
    let per_body = |s: &mut String, title: &str, p: &PerBody, units: &str| {
        let _ = writeln!(s, "\n[{title}]  # {units}");
        let _ = writeln!(s, "base = {}  # B0 {}", diag(&p.base), model.base.link);
        let _ = writeln!(s, "links = [");
        for (i, d) in p.links.iter().enumerate() {
            let _ = writeln!(
                s,
                "  {},  # B{} {}",
                diag(d),
                i + 1,
                names.get(i).copied().unwrap_or("")
            );
        }
        let _ = writeln!(s, "]");
        let _ = writeln!(
            s,
            "object = {}  # B{} {}",
            diag(&p.object),
            model.n_arm() + 1,
            model.end_effector.link
        );
        if let Some(r) = &p.rotors {
            let _ = writeln!(s, "rotors = {}  # every P_i", diag(r));
        }
    };
    per_body(
        &mut s,
        "k",
        &c.k,
        "K_α of (4.1): vx vy vz (N·s/m), ωx ωy ωz (N·m·s/rad), in each body's frame",
    );
    per_body(
        &mut s,
        "gamma",
        &c.gamma,
        "Γ_α of (4.3), 13 entries in the order of θ (3.22): m, m·r (3), m·r² (3), cross (3), Ic (3); 0 = off",
    );

    let b = &c.bounds;
    let _ = writeln!(
        s,
        "\n[bounds]  # θ± = θ_URDF ± max(relative·|θ_URDF|, absolute), per entry"
    );
    let _ = writeln!(s, "relative = {}", num(b.relative));
    let _ = writeln!(s, "absolute = {}", num(b.absolute));
    for (body, o) in &b.overrides {
        let _ = writeln!(
            s,
            "\n[bounds.override.{body}]  # explicit θ⁻, θ⁺ (13 entries each)"
        );
        let _ = writeln!(s, "lower = {}", list(&o.lower));
        let _ = writeln!(s, "upper = {}", list(&o.upper));
    }

    let e = &c.end_effector;
    let _ = writeln!(
        s,
        "\n[end_effector]  # Scenarios II/IV: the controlled end-effector directions"
    );
    if let Some(sel) = &e.select {
        let items: Vec<String> = sel
            .iter()
            .map(|d| format!("\"{}\"", direction_name(*d)))
            .collect();
        let _ = writeln!(s, "select = [{}]", items.join(", "));
    }
    let _ = writeln!(
        s,
        "frame = \"{}\"  # inertial, or heading (I turned by the desired yaw)",
        match e.frame {
            EeFrame::Inertial => "inertial",
            EeFrame::Heading => "heading",
        }
    );
    let items: Vec<String> = e.lock.iter().map(|j| format!("{j:?}")).collect();
    let _ = writeln!(
        s,
        "lock = [{}]  # arm joints held by (6.8) in II/IV",
        items.join(", ")
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerovdc_model::load_model;
    use std::path::Path;

    fn models() -> Vec<Model> {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
            .collect();
        paths.sort();
        paths.iter().map(|p| load_model(p).unwrap()).collect()
    }

    const ALL: [Scenario; 4] = [Scenario::I, Scenario::II, Scenario::III, Scenario::IV];

    /// Every scenario and form validates on every robot, and the TOML parses back to the same
    /// configuration (and validates to the same controller).
    #[test]
    fn defaults_validate_and_round_trip() {
        for model in models() {
            for sc in ALL {
                for rotors in [false, true] {
                    let c = default_config(&model, sc, rotors);
                    let v = c
                        .clone()
                        .validate(&model, "defaults")
                        .unwrap_or_else(|e| panic!("{} {sc:?} rotors={rotors}: {e}", model.name));
                    let text = to_commented_toml(&c, &model);
                    let back = ControllerConfig::parse(&text, "defaults.toml")
                        .unwrap_or_else(|e| panic!("{}: {e}\n{text}", model.name));
                    assert_eq!(back, c, "{}\n{text}", model.name);
                    assert_eq!(back.validate(&model, "x").unwrap(), v);
                }
            }
        }
    }

    /// The rules: K = ω·m (linear entries), Γ of the mass = g²T/K, the object admits a payload
    /// of the arm's mass, and the controller's θ̂(0) lies inside the bounds.
    #[test]
    fn the_rules_hold() {
        for model in models() {
            let c = default_config(&model, Scenario::I, false)
                .validate(&model, "x")
                .unwrap();
            for (b, link) in c.bodies[1..].iter().zip(&model.arm) {
                let m = link.body.inertia.mass;
                // 4 significant digits.
                assert!((b.k[0] - ARM_BANDWIDTH * m).abs() <= 5e-4 * b.k[0]);
                let gamma = GRAVITY * GRAVITY * ADAPTATION_TIME / b.k[0];
                assert!((b.gamma[0] - gamma).abs() <= 5e-4 * gamma, "{}", b.name);
                assert!(b.gamma[4..].iter().all(|&g| g == 0.0));
            }
            let object = &c.bodies[model.n_arm() + 1];
            assert!(
                (object.adaptation.upper()[0] - arm_mass(&model)).abs() <= 5e-4 * arm_mass(&model)
            );
            assert!(object.k.iter().all(|&k| k > 0.0));
            for b in &c.bodies {
                for i in 0..N_THETA {
                    let (lo, hi) = (b.adaptation.lower()[i], b.adaptation.upper()[i]);
                    assert!(lo <= b.theta0[i] && b.theta0[i] <= hi, "{} θ{i}", b.name);
                }
            }
        }
    }
}

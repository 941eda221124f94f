//! The eight VDC controllers (Scenarios I–IV × rotors lumped / as bodies) in closed loop with
//! a perfect plant: the generated dynamics of the controller's own model, exact initial state
//! (issue 4, tests).

mod common;
#[path = "common/perfect_plant.rs"]
mod perfect_plant;

use aerovdc::controllers;
use aerovdc::robots::{robot, RobotInfo};
use aerovdc_core::control::{Controller, Desired};
use aerovdc_core::vdc::config::Scenario;
use aerovdc_core::vdc::controller::Diagnostics;
use perfect_plant::Plant;

const DT: f64 = 1e-3;
const Q0: [f64; 2] = [0.3, 0.5];

/// `a·(1 − cos ωt)` and its two derivatives: a reference that starts at rest.
fn ramp(t: f64, a: f64, w: f64) -> (f64, f64, f64) {
    (
        a * (1.0 - (w * t).cos()),
        a * w * (w * t).sin(),
        a * w * w * (w * t).cos(),
    )
}

/// References of every scenario: altitude, roll and yaw, base x, joints, end-effector x and z.
fn desired(t: f64, amp: f64, p_ee0: [f64; 3]) -> Desired {
    let mut d = Desired::default();
    let set = |r: &mut aerovdc_core::control::Ref3, i: usize, (x, v, a): (f64, f64, f64)| {
        r.value[i] += x;
        r.rate[i] = v;
        r.accel[i] = a;
    };
    set(&mut d.base_position, 2, ramp(t, 0.3 * amp, 1.0));
    set(&mut d.base_position, 0, ramp(t, 0.1 * amp, 0.7));
    set(&mut d.base_euler, 2, ramp(t, 0.4 * amp, 0.8));
    set(&mut d.base_euler, 0, ramp(t, 0.05 * amp, 1.3));
    for (j, q0) in Q0.iter().enumerate() {
        let (x, v, a) = ramp(t, 0.2 * amp, 1.1 + 0.1 * j as f64);
        d.joints[j] = q0 + x;
        d.joint_rates[j] = v;
        d.joint_accels[j] = a;
    }
    d.ee_position.value = p_ee0;
    set(&mut d.ee_position, 0, ramp(t, 0.02 * amp, 1.0));
    set(&mut d.ee_position, 2, ramp(t, 0.02 * amp, 1.0));
    d
}

/// The controller of `sc` from `robots/thesis_sim_octo_arm2.toml`, IV with its end-effector x, z
/// in the inertial frame. The file selects the heading frame, which turns with the desired yaw,
/// for Scenario II's mission; these references hold the tip at inertial targets while the base
/// yaws, and IV cannot move its base to follow targets that turn with it (its base position is
/// dependent motion).
fn perfect_controller(
    info: &RobotInfo,
    model: &aerovdc_model::Model,
    sc: Scenario,
    rotors: Option<bool>,
) -> anyhow::Result<aerovdc_core::vdc::Vdc<aerovdc_core::vdc::GeneratedKernels>> {
    if sc != Scenario::IV {
        return controllers::generated(info, model, Some(sc), rotors);
    }
    let text = std::fs::read_to_string(format!("robots/{}.toml", info.module))?;
    let path =
        std::env::temp_dir().join(format!("aerovdc-iv-inertial-{}.toml", std::process::id()));
    std::fs::write(
        &path,
        text.replace("frame = \"heading\"", "frame = \"inertial\""),
    )?;
    controllers::generated_with(info, model, Some(&path), Some(sc), rotors)
}

fn end_effector(info: &RobotInfo, p: &Plant) -> [f64; 3] {
    let nl = 6 + info.n_arm;
    let (mut pos, mut r) = ([0.0; 3], [0.0; 9]);
    let (mut j, mut jd) = (vec![0.0; 6 * nl], vec![0.0; 6 * nl]);
    let f = (info.kernel_fn)("end_effector").unwrap();
    assert!(f(
        &[&p.position, &p.euler, &p.q, &p.v[..nl]],
        &mut [&mut pos, &mut r, &mut j, &mut jd]
    ));
    pos
}

/// The plant at rest with the arm at Q0 and the rotors at the speeds the controller requires
/// at t = 0 (the exact initial state of a perfect plant).
fn initial_plant(info: &'static RobotInfo, c: &mut dyn Controller) -> Plant {
    let model = info.model().unwrap();
    let mut plant = Plant::at_rest(info);
    plant.q[..2].copy_from_slice(&Q0);
    let hover = (model.hover_thrust_per_rotor() / model.rotors[0].k_thrust).sqrt();
    for (i, r) in model.rotors.iter().enumerate() {
        plant.v[8 + i] = r.direction.sign() * hover;
    }
    let p_ee0 = end_effector(info, &plant);
    for _ in 0..20 {
        c.reset(&plant.measured());
        let cmd = c
            .step(0.0, DT, &plant.measured(), &desired(0.0, 0.0, p_ee0))
            .unwrap();
        plant.v[8..16].copy_from_slice(&cmd.rotor_speeds[..8]);
        if cmd.rotor_speeds[0] == 0.0 {
            break;
        }
    }
    c.reset(&plant.measured());
    plant
}

struct Run {
    /// Largest tracking error of the scenario's controlled coordinates (m or rad).
    error: f64,
}

fn fly(
    info: &'static RobotInfo,
    c: &mut dyn Controller,
    sc: Scenario,
    amp: f64,
    steps: usize,
) -> Run {
    let mut plant = initial_plant(info, c);
    c.reset(&plant.measured());
    let p_ee0 = end_effector(info, &plant);
    let mut run = Run { error: 0.0 };
    for k in 0..steps {
        let t = k as f64 * DT;
        let d = desired(t, amp, p_ee0);
        let m = plant.measured();
        let cmd = c
            .step(t, DT, &m, &d)
            .unwrap_or_else(|e| panic!("{sc:?}: {e} at t = {t}"));
        plant.step(&cmd, DT);
        let ee = end_effector(info, &plant);
        let e = match sc {
            Scenario::I => (plant.position[2] - d.base_position.value[2])
                .abs()
                .max((plant.euler[0] - d.base_euler.value[0]).abs())
                .max((plant.euler[2] - d.base_euler.value[2]).abs())
                .max((plant.q[0] - d.joints[0]).abs()),
            Scenario::III => (plant.position[0] - d.base_position.value[0])
                .abs()
                .max((plant.position[2] - d.base_position.value[2]).abs())
                .max((plant.euler[2] - d.base_euler.value[2]).abs())
                .max((plant.q[1] - d.joints[1]).abs()),
            Scenario::II | Scenario::IV => (ee[0] - d.ee_position.value[0])
                .abs()
                .max((ee[2] - d.ee_position.value[2]).abs()),
        };
        run.error = run.error.max(e);
    }
    run
}

fn diagnostics_of<K: aerovdc_core::vdc::VdcKernels>(c: &aerovdc_core::vdc::Vdc<K>) -> (f64, f64) {
    let d = c.diagnostics();
    (
        d.unactuated_wrench / d.wrench_scale.max(1.0),
        d.virtual_power.abs() / d.virtual_power_scale.max(1.0),
    )
}

/// The tracking error of every row a scenario controls (m, rad): I altitude, attitude and
/// joints (Ch. 6); III base position, yaw and joints (§6.4 remark); IV the end-effector's x and
/// z, altitude and attitude (§7.3 remark).
fn row_errors(info: &RobotInfo, sc: Scenario, p: &Plant, d: &Desired) -> Vec<(&'static str, f64)> {
    let pos = |i: usize| (p.position[i] - d.base_position.value[i]).abs();
    let att = |i: usize| (p.euler[i] - d.base_euler.value[i]).abs();
    let joint = |j: usize| (p.q[j] - d.joints[j]).abs();
    match sc {
        Scenario::I => vec![
            ("altitude", pos(2)),
            ("roll", att(0)),
            ("pitch", att(1)),
            ("yaw", att(2)),
            ("q1", joint(0)),
            ("q2", joint(1)),
        ],
        Scenario::III => vec![
            ("x", pos(0)),
            ("y", pos(1)),
            ("z", pos(2)),
            ("yaw", att(2)),
            ("q1", joint(0)),
            ("q2", joint(1)),
        ],
        Scenario::II | Scenario::IV => {
            let ee = end_effector(info, p);
            vec![
                ("ee_x", (ee[0] - d.ee_position.value[0]).abs()),
                ("ee_z", (ee[2] - d.ee_position.value[2]).abs()),
                ("altitude", pos(2)),
                ("roll", att(0)),
                ("pitch", att(1)),
                ("yaw", att(2)),
            ]
        }
    }
}

/// The references of the perfect-plant runs: IV keeps the altitude, since the arm (0.2 + 0.2 m,
/// 1.25 cm short of stretched at Q0) cannot follow a 30 cm climb with the end-effector held.
fn desired_for(sc: Scenario, t: f64, p_ee0: [f64; 3]) -> Desired {
    let mut d = desired(t, 1.0, p_ee0);
    if sc == Scenario::IV {
        d.base_position = Default::default();
    }
    d
}

/// I, III and IV in both forms track every controlled row to within 10× of the worst row
/// measured for that case (m, rad; measured 2.8e-6 to 6.5e-6, and 4.2e-5 on III's q1 with rotor
/// dynamics): the zero-order hold at 1 kHz is the only model error
/// (`tracking_error_is_the_zero_order_hold_only`). The unactuated required wrench and the
/// Lemma 2 sum stay at rounding level. II: see
/// `scenario_ii_tracks_where_its_internal_dynamics_are_stable`.
#[test]
fn perfect_plant_tracks_and_constraints_hold() {
    let bound = |sc: Scenario, rotors: bool| match (sc, rotors) {
        (Scenario::I, false) => 4e-5,
        (Scenario::III, false) => 7e-5,
        (Scenario::IV, false) => 3e-5,
        (Scenario::I, true) => 5e-5,
        (Scenario::III, true) => 4.5e-4,
        _ => 4e-5,
    };
    let info = robot("thesis_sim_octo_arm2").unwrap();
    let model = info.model().unwrap();
    for rotors in [false, true] {
        for sc in [Scenario::I, Scenario::III, Scenario::IV] {
            let mut c = perfect_controller(info, &model, sc, Some(rotors)).unwrap();
            let mut worst = (0.0f64, 0.0f64);
            let mut plant = initial_plant(info, &mut c);
            let mut c = perfect_controller(info, &model, sc, Some(rotors)).unwrap();
            c.reset(&plant.measured());
            let p_ee0 = end_effector(info, &plant);
            let mut rows: Vec<(&str, f64)> = Vec::new();
            for k in 0..2000 {
                let t = k as f64 * DT;
                let cmd = c
                    .step(t, DT, &plant.measured(), &desired_for(sc, t, p_ee0))
                    .unwrap();
                let (u, v) = diagnostics_of(&c);
                worst = (worst.0.max(u), worst.1.max(v));
                plant.step(&cmd, DT);
                // Compare with the references at the time the plant has reached.
                let e = row_errors(info, sc, &plant, &desired_for(sc, t + DT, p_ee0));
                if rows.is_empty() {
                    rows = e;
                } else {
                    for (r, (_, x)) in rows.iter_mut().zip(e) {
                        r.1 = r.1.max(x);
                    }
                }
            }
            println!(
                "{sc:?} rotors={rotors}: {}; unactuated {:.1e}, Lemma 2 {:.1e}",
                rows.iter()
                    .map(|(n, x)| format!("{n} {x:.1e}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                worst.0,
                worst.1
            );
            for (name, x) in &rows {
                assert!(
                    *x < bound(sc, rotors),
                    "{sc:?} rotors={rotors}: {name} error {x}"
                );
            }
            assert!(
                worst.0 < 1e-9,
                "{sc:?} rotors={rotors}: unactuated wrench {}",
                worst.0
            );
            assert!(
                worst.1 < 1e-9,
                "{sc:?} rotors={rotors}: Lemma 2 sum {}",
                worst.1
            );
        }
    }
}

/// At rest with zero error the controllers produce exactly the hover and stay there: the
/// closed loop reproduces the equilibrium to rounding level.
#[test]
fn hover_at_rest_is_exact() {
    let info = robot("thesis_sim_octo_arm2").unwrap();
    let model = info.model().unwrap();
    for rotors in [false, true] {
        for sc in [Scenario::I, Scenario::III, Scenario::IV] {
            let mut c = controllers::generated(info, &model, Some(sc), Some(rotors)).unwrap();
            let run = fly(info, &mut c, sc, 0.0, 500);
            let tol = if rotors { 1e-6 } else { 1e-12 };
            assert!(
                run.error < tol,
                "{sc:?} rotors={rotors}: hover drift {}",
                run.error
            );
        }
    }
}

/// Generated and reference controllers agree to 1e-9 along a closed-loop run (the reference
/// controller is fed the generated run's measurements).
#[test]
fn generated_and_reference_controllers_agree() {
    let info = robot("thesis_sim_octo_arm2").unwrap();
    let model = info.model().unwrap();
    for rotors in [false, true] {
        for sc in [Scenario::I, Scenario::II, Scenario::III, Scenario::IV] {
            let mut g = controllers::generated(info, &model, Some(sc), Some(rotors)).unwrap();
            let mut plant = initial_plant(info, &mut g);
            let mut g = controllers::generated(info, &model, Some(sc), Some(rotors)).unwrap();
            let mut r = controllers::reference(info, &model, Some(sc), Some(rotors)).unwrap();
            g.reset(&plant.measured());
            let p_ee0 = end_effector(info, &plant);
            r.reset(&plant.measured());
            let mut worst = 0.0f64;
            // II and IV amplify rounding differences (see below): compare a short run.
            let steps = if matches!(sc, Scenario::I | Scenario::III) {
                60
            } else {
                8
            };
            for k in 0..steps {
                let t = k as f64 * DT;
                let d = desired(t, 0.2, p_ee0);
                let m = plant.measured();
                let a = g.step(t, DT, &m, &d).unwrap();
                let b = r.step(t, DT, &m, &d).unwrap();
                let pairs = a
                    .base_wrench
                    .iter()
                    .zip(&b.base_wrench)
                    .chain(a.joint_torques.iter().zip(&b.joint_torques))
                    .chain(a.rotor_torques.iter().zip(&b.rotor_torques))
                    .chain(a.rotor_speeds.iter().zip(&b.rotor_speeds));
                for (x, y) in pairs {
                    worst = worst.max((x - y).abs() / y.abs().max(1.0));
                }
                plant.step(&a, DT);
            }
            println!("{sc:?} rotors={rotors}: generated vs reference {worst:.1e}");
            assert!(worst < 1e-9, "{sc:?} rotors={rotors}: {worst}");
        }
    }
}

/// References for Scenario II around the arm pose `q0`: the base position and yaw of
/// [`desired`] (roll and pitch are II's dependent motion, so none), joint motion around `q0`, and
/// end-effector references that are the forward kinematics of those (reachable by construction).
fn desired_ii(model: &aerovdc_model::Model, q0: [f64; 2], t: f64, amp: f64) -> Desired {
    let mut d = desired(t, amp, [0.0; 3]);
    d.base_euler.value[0] = 0.0;
    d.base_euler.rate[0] = 0.0;
    d.base_euler.accel[0] = 0.0;
    for j in 0..2 {
        d.joints[j] += q0[j] - Q0[j];
    }
    let (p, e) = aerovdc_sim::end_effector_reference(
        model,
        &d.base_position,
        &d.base_euler,
        &d.joints,
        &d.joint_rates,
        &d.joint_accels,
    )
    .unwrap();
    d.ee_position = p;
    d.ee_euler = e;
    d
}

/// How a Scenario II run failed.
#[derive(Debug)]
enum IiFailure {
    /// The base left the 1 m box around its reference at t (s), every step having succeeded.
    Diverged(f64),
    /// A step returned an error.
    Error(f64, String),
}

impl std::fmt::Display for IiFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            IiFailure::Diverged(t) => write!(f, "diverged at t = {t:.3} s"),
            IiFailure::Error(t, e) => write!(f, "step failed at t = {t:.3} s: {e}"),
        }
    }
}

/// Flies Scenario II on the perfect plant from rest at `q0` for `steps` cycles; returns the
/// largest heading-frame end-effector x, z error and the constraint diagnostics, or how the run
/// failed.
/// `thesis` selects the thesis' design, `gains.pitch_to_ee_z` = 0, instead of the config's
/// damping of the internal dynamics.
fn fly_ii(
    rotors: bool,
    thesis: bool,
    q0: [f64; 2],
    amp: f64,
    steps: usize,
) -> Result<(f64, (f64, f64)), IiFailure> {
    fly_ii_with(rotors, thesis, q0, amp, steps, DT, None)
}

/// [`fly_ii`] at the step `dt`; with `track`, θ̂ starts off ([`perturbed_theta`]) and (9.7) is
/// recorded.
fn fly_ii_with(
    rotors: bool,
    thesis: bool,
    q0: [f64; 2],
    amp: f64,
    steps: usize,
    dt: f64,
    mut track: Option<&mut LyapunovTrack>,
) -> Result<(f64, (f64, f64)), IiFailure> {
    let info = robot("thesis_sim_octo_arm2").unwrap();
    let model = info.model().unwrap();
    let mut c = if thesis {
        let text = std::fs::read_to_string(format!("robots/{}.toml", info.module)).unwrap();
        assert!(text.contains("pitch_to_ee_z = -4.0"));
        let path =
            std::env::temp_dir().join(format!("aerovdc-ii-thesis-{}.toml", std::process::id()));
        std::fs::write(
            &path,
            text.replace("pitch_to_ee_z = -4.0", "pitch_to_ee_z = 0.0"),
        )
        .unwrap();
        controllers::generated_with(info, &model, Some(&path), Some(Scenario::II), Some(rotors))
    } else {
        controllers::generated(info, &model, Some(Scenario::II), Some(rotors))
    }
    .unwrap();
    let mut plant = Plant::at_rest(info);
    plant.q[..2].copy_from_slice(&q0);
    let hover = (model.hover_thrust_per_rotor() / model.rotors[0].k_thrust).sqrt();
    for (i, r) in model.rotors.iter().enumerate() {
        plant.v[8 + i] = r.direction.sign() * hover;
    }
    for _ in 0..20 {
        c.reset(&plant.measured());
        let cmd = c
            .step(
                0.0,
                dt,
                &plant.measured(),
                &desired_ii(&model, q0, 0.0, amp),
            )
            .map_err(|e| IiFailure::Error(0.0, e.to_string()))?;
        plant.v[8..16].copy_from_slice(&cmd.rotor_speeds[..8]);
        if cmd.rotor_speeds[0] == 0.0 {
            break;
        }
    }
    c.reset(&plant.measured());
    if track.is_some() {
        assert!(c.set_theta(&perturbed_theta(c.theta())));
    }
    let (mut error, mut worst) = (0.0f64, (0.0f64, 0.0f64));
    for k in 0..steps {
        let t = k as f64 * dt;
        let cmd = c
            .step(t, dt, &plant.measured(), &desired_ii(&model, q0, t, amp))
            .map_err(|e| IiFailure::Error(t, e.to_string()))?;
        let (u, v) = diagnostics_of(&c);
        worst = (worst.0.max(u), worst.1.max(v));
        if let Some(tr) = track.as_deref_mut() {
            tr.observe(c.diagnostics(), dt);
        }
        plant.step(&cmd, dt);
        if !plant.position.iter().all(|x| x.abs() < 1.0) {
            return Err(IiFailure::Diverged(t));
        }
        let e = heading_error(
            &end_effector(info, &plant),
            &desired_ii(&model, q0, t + dt, amp),
        );
        error = error.max(e[0].abs()).max(e[2].abs());
    }
    Ok((error, worst))
}

/// The end-effector position error in the heading frame (I turned by the desired yaw), the frame
/// whose x and z `robots/thesis_sim_octo_arm2.toml` selects (`end_effector.frame`).
fn heading_error(ee: &[f64; 3], d: &Desired) -> [f64; 3] {
    let (s, c) = d.base_euler.value[2].sin_cos();
    let e: [f64; 3] = core::array::from_fn(|i| ee[i] - d.ee_position.value[i]);
    [c * e[0] + s * e[1], -s * e[0] + c * e[1], e[2]]
}

/// Scenario II in both forms on the 2-link arm, climbing, translating and yawing with the
/// end-effector's heading-frame x, z held to the forward kinematics of the references.
///
/// - The thesis' design (`gains.pitch_to_ee_z` = 0) tracks at the elbow-forward poses of
///   `thesis-11.1` (hanging and at the ball) to 1e-3 m (3e-6 to 8e-6 m measured), with the constraints
///   and the Lemma 2 sum at rounding level. At an elbow-back pose, q = (0.3, 0.5), the same hover
///   diverges: holding the base and the tip leaves roll/pitch internal dynamics that are unstable
///   there (docs/controllers.md). If a change stabilises it, this test says so.
/// - With the config's damping (−4 m/s per rad), the tip gives way vertically with the base
///   pitch: within 5 mm, the constraints and the Lemma 2 sum still at rounding level.
#[test]
fn scenario_ii_tracks_where_its_internal_dynamics_are_stable() {
    for thesis in [true, false] {
        for rotors in [false, true] {
            for q0 in [[0.2, -0.4], [1.378, -0.946]] {
                let (error, worst) = fly_ii(rotors, thesis, q0, 0.5, 3000).unwrap_or_else(|f| {
                    panic!("II thesis={thesis} rotors={rotors} at {q0:?}: {f}")
                });
                println!(
                    "II thesis={thesis} rotors={rotors} q0={q0:?}: ee error {error:.2e}, \
                     unactuated {:.1e}, Lemma 2 {:.1e}",
                    worst.0, worst.1
                );
                let bound = if thesis { 1e-3 } else { 5e-3 };
                assert!(
                    error < bound,
                    "II thesis={thesis} rotors={rotors} at {q0:?}: {error}"
                );
                assert!(worst.0 < 1e-9, "unactuated wrench {}", worst.0);
                assert!(worst.1 < 1e-9, "Lemma 2 {}", worst.1);
            }
        }
    }
    // Unstable internal dynamics: every step succeeds while the base drifts away.
    let elbow_back = fly_ii(false, true, [0.3, 0.5], 0.0, 3000);
    if let Err(f) = &elbow_back {
        println!("II elbow-back hover: {f}");
    }
    assert!(
        matches!(elbow_back, Err(IiFailure::Diverged(t)) if t > 0.1),
        "Scenario II at the elbow-back hover should diverge by drifting away, every step \
         succeeding (if it now holds, update the notes and tests): {elbow_back:?}"
    );
}

/// Singular and bad inputs: pitch at ±90° is a clear error, an arm at a singular pose (fully
/// stretched) takes the damped fallback with a finite command, and non-finite measurements or
/// references are refused — never a NaN command.
#[test]
fn singular_and_bad_inputs() {
    use aerovdc_core::control::{ControlError, Measured};
    let info = robot("thesis_octo_arm3").unwrap();
    let model = info.model().unwrap();
    let hover = (model.hover_thrust_per_rotor() / model.rotors[0].k_thrust).sqrt();
    let mut x = Measured::default();
    for (i, r) in model.rotors.iter().enumerate() {
        x.velocity[9 + i] = r.direction.sign() * hover;
    }
    for rotors in [false, true] {
        for sc in [Scenario::I, Scenario::II, Scenario::III, Scenario::IV] {
            let mk = || controllers::generated(info, &model, Some(sc), Some(rotors)).unwrap();
            // Pitch at 90°.
            let mut y = x;
            y.euler[1] = std::f64::consts::FRAC_PI_2 - 1e-6;
            let mut c = mk();
            assert!(matches!(
                c.step(0.0, DT, &y, &Desired::default()),
                Err(ControlError::Singular(_))
            ));
            // NaN in a measurement and in a reference.
            let mut y = x;
            y.velocity[4] = f64::NAN;
            assert!(matches!(
                mk().step(0.0, DT, &y, &Desired::default()),
                Err(ControlError::BadMeasurement(_))
            ));
            let mut d = Desired::default();
            d.joints[1] = f64::INFINITY;
            assert!(matches!(
                mk().step(0.0, DT, &x, &d),
                Err(ControlError::BadDesired(_))
            ));
            assert!(matches!(
                mk().step(0.0, 0.0, &x, &Desired::default()),
                Err(ControlError::BadDt(_))
            ));
            // The arm stretched straight down (q = 0) is a singular pose of the end-effector
            // rows: damped, finite.
            let mut c = mk();
            let cmd = c.step(0.0, DT, &x, &Desired::default()).unwrap();
            assert!(cmd.is_finite());
            if matches!(sc, Scenario::II | Scenario::IV) {
                assert!(
                    c.diagnostics().damped,
                    "{sc:?} rotors={rotors}: expected damping"
                );
            } else {
                assert!(!c.diagnostics().damped, "{sc:?} rotors={rotors}");
            }
        }
    }
}

/// The perfect-plant tracking error is the sampling error of the zero-order hold only: halving
/// the control period halves it (first order), so the controllers track the continuous-time
/// references exactly in the limit. Scenario I and IV, lumped, 1 s of the combined motion.
#[test]
fn tracking_error_is_the_zero_order_hold_only() {
    let info = robot("thesis_sim_octo_arm2").unwrap();
    let model = info.model().unwrap();
    for sc in [Scenario::I, Scenario::IV] {
        let error_at = |dt: f64| {
            let mut c = perfect_controller(info, &model, sc, Some(false)).unwrap();
            let mut plant = initial_plant(info, &mut c);
            let mut c = perfect_controller(info, &model, sc, Some(false)).unwrap();
            c.reset(&plant.measured());
            let p_ee0 = end_effector(info, &plant);
            let mut error = 0.0f64;
            let steps = (1.0 / dt).round() as usize;
            for k in 0..steps {
                let t = k as f64 * dt;
                let mut d = desired(t, 1.0, p_ee0);
                if sc == Scenario::IV {
                    d.base_position = Default::default();
                }
                let cmd = c.step(t, dt, &plant.measured(), &d).unwrap();
                plant.step(&cmd, dt);
                let d = desired(t + dt, 1.0, p_ee0);
                error = error.max(if sc == Scenario::I {
                    (plant.position[2] - d.base_position.value[2]).abs()
                } else {
                    (end_effector(info, &plant)[2] - d.ee_position.value[2]).abs()
                });
            }
            error
        };
        let (e1, e2) = (error_at(1e-3), error_at(5e-4));
        println!(
            "{sc:?}: error {e1:.3e} at 1 ms, {e2:.3e} at 0.5 ms, ratio {:.2}",
            e1 / e2
        );
        assert!(
            (1.8..2.2).contains(&(e1 / e2)),
            "{sc:?}: not first order: {e1} {e2}"
        );
    }
}

/// θ̂ of the base and the links 5 % off the plant's (the URDF's) in mass and first moments,
/// within the projection's bounds.
fn perturbed_theta(theta: &[f64]) -> Vec<f64> {
    let mut t = theta.to_vec();
    for b in 0..3 {
        for i in 0..4 {
            t[13 * b + i] *= 1.05;
        }
    }
    t
}

/// The Lyapunov function (9.7) along a run: its first and last values and the largest rise
/// from one cycle to the next.
#[derive(Debug, Default)]
struct LyapunovTrack {
    first: Option<f64>,
    last: f64,
    worst_rise: f64,
    /// Most negative drag part of `aero_mismatch_power`, 0 if never negative (docs/controllers.md,
    /// "Chapter 8 as built").
    min_aero_drag: f64,
    /// ∫ max(−aero_mismatch_power, 0) dt: what the rotor form's extra term puts into V (J).
    aero_injected: f64,
}

impl LyapunovTrack {
    fn observe(&mut self, d: &Diagnostics, dt: f64) {
        let v = d.lyapunov;
        self.min_aero_drag = self
            .min_aero_drag
            .min(d.aero_mismatch_power - d.aero_mismatch_thrust_power);
        self.aero_injected += (-d.aero_mismatch_power).max(0.0) * dt;
        assert!(v.is_finite() && v >= 0.0, "V = {v}");
        if self.first.is_none() {
            self.first = Some(v);
        } else {
            self.worst_rise = self.worst_rise.max(v - self.last);
        }
        self.last = v;
    }
}

/// I, III or IV on the perfect plant for 1 s at the step `dt`, θ̂ off, (9.7) recorded.
fn lyapunov_run(info: &'static RobotInfo, sc: Scenario, rotors: bool, dt: f64) -> LyapunovTrack {
    let model = info.model().unwrap();
    let mut c = perfect_controller(info, &model, sc, Some(rotors)).unwrap();
    let mut plant = initial_plant(info, &mut c);
    let mut c = perfect_controller(info, &model, sc, Some(rotors)).unwrap();
    assert!(c.set_theta(&perturbed_theta(c.theta())));
    c.reset(&plant.measured());
    let p_ee0 = end_effector(info, &plant);
    let mut track = LyapunovTrack::default();
    for k in 0..(1.0 / dt).round() as usize {
        let t = k as f64 * dt;
        let cmd = c
            .step(t, dt, &plant.measured(), &desired_for(sc, t, p_ee0))
            .unwrap();
        track.observe(c.diagnostics(), dt);
        plant.step(&cmd, dt);
    }
    track
}

/// Chapter 9 (Theorem 1): with adaptation on and θ̂ 5 % off, the Lyapunov function (9.7),
/// `Σ ½Ṽᵀ·M·Ṽ + ½θ̃ᵀΓ⁻¹θ̃`, does not increase along the perfect-plant runs of every scenario,
/// lumped and with rotor dynamics. Sampled at 1 kHz it falls over the run, and what it rises
/// from one cycle to the next is the zero-order hold's, not the control law's: the largest rise
/// falls at least 3× when the step is halved (O(Δt²); measured 3.7–8.8×), and stays below 2e-3
/// of V(0) at 1 kHz (measured 4e-5 lumped, 4.6e-4 to 8.1e-4 with rotor dynamics). (With θ̂ 10 %
/// off, II leaves the 1 m box within 0.3 s, also with `pitch_to_ee_z`.)
#[test]
fn the_lyapunov_function_does_not_increase() {
    let info = robot("thesis_sim_octo_arm2").unwrap();
    for rotors in [false, true] {
        for sc in [Scenario::I, Scenario::II, Scenario::III, Scenario::IV] {
            let run = |dt: f64| {
                if sc == Scenario::II {
                    let mut track = LyapunovTrack::default();
                    let steps = (1.0 / dt).round() as usize;
                    fly_ii_with(rotors, false, [0.2, -0.4], 0.5, steps, dt, Some(&mut track))
                        .unwrap();
                    track
                } else {
                    lyapunov_run(info, sc, rotors, dt)
                }
            };
            let (a, b) = (run(DT), run(DT / 2.0));
            let v0 = a.first.unwrap();
            let ratio = a.worst_rise / b.worst_rise.max(1e-300);
            println!(
                "{sc:?} rotors={rotors}: V(0) {v0:.4e}, V(1 s) {:.4e}; largest rise per cycle \
                 {:.2e} of V(0) at 1 kHz, {ratio:.2}× less at 2 kHz",
                a.last,
                a.worst_rise / v0
            );
            assert!(
                a.last < 0.95 * v0,
                "{sc:?} rotors={rotors}: V does not fall"
            );
            assert!(a.worst_rise < 2e-3 * v0, "{sc:?} rotors={rotors}: {a:?}");
            assert!(
                a.worst_rise < 1e-12 * v0 || ratio > 3.0,
                "{sc:?} rotors={rotors}: the rise is not the hold's: {ratio}"
            );
            // Ch. 8 forms: the aerodynamic mismatch's drag part dissipates, and what its
            // thrust part injects stays far below V (docs/controllers.md).
            println!(
                "  aero mismatch: most negative drag part {:.2e} W, injected {:.2e} J ({:.1e} of V(0))",
                a.min_aero_drag,
                a.aero_injected,
                a.aero_injected / v0
            );
            assert!(a.min_aero_drag >= -1e-9, "{sc:?} rotors={rotors}: {a:?}");
            assert!(a.aero_injected < 1e-3 * v0, "{sc:?} rotors={rotors}: {a:?}");
        }
    }
}

/// `Controller::set_diagnostics(false)` (what a campaign's runs use) leaves every command the
/// same to the bit and only the energy diagnostics (9.7), (9.4) unset; what the controller
/// reports of a step (name, `internals`, 𝒱^(r), the rotor-speed Newton's iterations) is what it
/// computed.
#[test]
fn diagnostics_off_changes_no_command() {
    let info = robot("thesis_sim_octo_arm2").unwrap();
    let model = info.model().unwrap();
    for rotors in [false, true] {
        let mut on = perfect_controller(info, &model, Scenario::I, Some(rotors)).unwrap();
        let mut plant = initial_plant(info, &mut on);
        let mut off = perfect_controller(info, &model, Scenario::I, Some(rotors)).unwrap();
        off.set_diagnostics(false);
        let name = if rotors { "vdc-I-rotors" } else { "vdc-I" };
        assert_eq!((on.name(), off.name()), (name, name));
        let mut newton_max = 0;
        let m0 = plant.measured();
        on.reset(&m0);
        off.reset(&m0);
        let p_ee0 = end_effector(info, &plant);
        for k in 0..200 {
            let t = k as f64 * DT;
            let d = desired_for(Scenario::I, t, p_ee0);
            let m = plant.measured();
            let a = on.step(t, DT, &m, &d).unwrap();
            let b = off.step(t, DT, &m, &d).unwrap();
            assert_eq!(a, b, "rotors={rotors} t={t}");
            let (da, db) = (on.diagnostics(), off.diagnostics());
            assert!(da.lyapunov.is_finite() && da.virtual_power.is_finite());
            assert!(db.lyapunov.is_nan() && db.virtual_power.is_nan());
            assert_eq!(da.newton_iterations, db.newton_iterations);
            let mut reported = aerovdc_core::control::Internals::default();
            on.internals(&mut reported);
            assert_eq!(reported.lyapunov.to_bits(), da.lyapunov.to_bits());
            assert_eq!(reported.lemma2.to_bits(), da.virtual_power.to_bits());
            assert_eq!(
                reported.aero_mismatch_thrust.to_bits(),
                da.aero_mismatch_thrust_power.to_bits()
            );
            // 𝒱^(r) tracks the measured 𝒱 on the perfect plant (the rotor speeds to 2 %), and
            // its rate is finite, over every coordinate.
            let nd = 6 + info.n_arm + if rotors { info.n_rotors } else { 0 };
            let (vr, dvr) = on.required_velocity();
            assert!(vr.len() >= nd && dvr.len() >= nd);
            for i in 0..nd {
                let tol = 0.5 + 0.02 * m.velocity[i].abs();
                assert!(
                    (vr[i] - m.velocity[i]).abs() < tol,
                    "𝒱^(r)[{i}] at t={t}: {} against {}",
                    vr[i],
                    m.velocity[i]
                );
                assert!(dvr[i].is_finite());
            }
            if rotors {
                newton_max = newton_max.max(da.newton_iterations);
            }
            plant.step(&a, DT);
        }
        println!("rotors={rotors}: at most {newton_max} Newton iterations per step");
        // The rotor-speed Newton of the Ch. 8 form converges in at most 3 (measured 3); a
        // wrong Jacobian or update still converges, but slower.
        if rotors {
            assert!(
                (1..=3).contains(&newton_max),
                "{newton_max} Newton iterations"
            );
        }
    }
}

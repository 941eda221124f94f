//! The PID baseline of §11.1.2 flies the `thesis-11.1` mission on `thesis_sim_octo_arm2`
//! through the whole plant: allocation (a local pseudo-inverse of the 4 actuated rows of the
//! allocation matrix), the steady-state thrust → PWM map (A.12)–(A.13) at the measured battery
//! voltage, ESCs, dc motors, the sagging battery, rotors as bodies, the 0.5 kg ball at 6 s.

use aerovdc_core::control::{Command, Controller, Desired, Measured};
use aerovdc_core::missions::Mission;
use aerovdc_core::missions::MissionKind;
use aerovdc_core::pid::PidController;
use aerovdc_core::pid::PidLoopGains;
use aerovdc_core::SimError;
use aerovdc_model::Model;
use aerovdc_sim::ReferenceRobot;
use aerovdc_sim::{
    ClosedLoop, EstimatorConfig, Feedback, Plant, PlantConfig, PlantInput, SensorConfig, Simulator,
};
use nalgebra::{DMatrix, DVector};

const NJ: usize = 10;
const ND: usize = 16;

fn model() -> Model {
    aerovdc_model::load_model(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/thesis_sim_octo_arm2.urdf"
    ))
    .expect("robot loads")
}

/// Base wrench [F_z, M_x, M_y, M_z] → rotor thrusts by the pseudo-inverse of the 4 actuated
/// rows of the allocation matrix, clamped at 0.
fn allocator(model: &Model) -> impl Fn(&Command) -> Vec<f64> {
    let a = model.allocation_matrix();
    let m = a.ncols();
    let a4 = DMatrix::from_fn(4, m, |r, c| a[(r + 2, c)]);
    let pinv = a4.transpose() * (&a4 * a4.transpose()).try_inverse().expect("rank 4");
    move |cmd: &Command| {
        let w = DVector::from_column_slice(&cmd.base_wrench[2..6]);
        (&pinv * w).iter().map(|t| t.max(0.0)).collect()
    }
}

/// Max |error| per stage [0–4, 4–6, 6–8, 8–10 s] of [z, roll, pitch, yaw, q1, q2], and the base
/// xy drift in 4–6 s and 4–8 s.
struct Flight {
    worst: [[f64; 6]; 4],
    drift: (f64, f64),
}

fn fly(noisy: bool) -> Flight {
    let model = model();
    let cfg = PlantConfig::default();
    let plant = Plant::new(
        ReferenceRobot::<NJ, ND>::new(model.clone()).unwrap(),
        model.clone(),
        cfg,
    )
    .unwrap();
    let mission = Mission::new(MissionKind::Thesis11_1, &model, [0.0; 3])
        .unwrap()
        .with_ee_kinematics(aerovdc_sim::reference_ee_kinematics(&model));
    // The arm starts where the mission's references start.
    let mut s0 = plant.hover_state([0.0; 3]);
    let d0 = mission.desired(0.0).unwrap();
    s0.joints[..model.n_arm()].copy_from_slice(&d0.joints[..model.n_arm()]);
    let mut sim = Simulator::new(plant, s0).unwrap();
    let m0 = aerovdc_sim::reference::generalized_mass_matrix(
        &model,
        &nalgebra::DVector::zeros(model.n_arm() + model.n_rotors()),
    );
    let gains = if noisy {
        PidLoopGains::for_estimated_feedback(&model, &m0)
    } else {
        PidLoopGains::from_model(&model, &m0)
    }
    .unwrap();
    let mut pid = PidController::new(&model, gains).unwrap();
    let g = pid.gains();
    println!(
        "PID gains: altitude {:?}\n roll {:?}\n pitch {:?}\n yaw {:?}\n q1 {:?}\n q2 {:?}",
        g.altitude, g.roll, g.pitch, g.yaw, g.joints[0], g.joints[1]
    );
    let alloc = allocator(&model);
    let rotors = model.rotors.clone();
    let actuate = |cmd: &Command, _m: &Measured, v_batt: f64| -> Result<PlantInput, SimError> {
        let thrusts = alloc(cmd);
        let mut pwm = [0.0; 8];
        for (j, r) in rotors.iter().enumerate() {
            pwm[j] = cfg
                .esc
                .pwm_for_thrust(&cfg.motor, r.k_thrust, r.k_drag, thrusts[j], v_batt)?;
        }
        Ok(PlantInput::pwm(&pwm, &cmd.joint_torques[..2]))
    };
    // Max |error| of altitude, roll, pitch, yaw, q1, q2, per stage: [0–4, 4–6, 6–8, 8–10].
    let mut worst = [[0.0f64; 6]; 4];
    // Max xy drift in 4–6 s and 4–8 s, min V_b, max battery current.
    let mut stats = (0.0f64, 0.0f64, f64::MAX, 0.0f64);
    let mut hold_xy: Option<[f64; 2]> = None;
    let mut log = |r: &aerovdc_sim::LoopRecord| {
        let stage = match r.t {
            t if t < 4.0 => 0,
            t if t < 6.0 => 1,
            t if t < 8.0 => 2,
            _ => 3,
        };
        let d: &Desired = &r.desired;
        let e = [
            d.base_position.value[2] - r.truth.position[2],
            d.base_euler.value[0] - r.truth.euler[0],
            d.base_euler.value[1] - r.truth.euler[1],
            d.base_euler.value[2] - r.truth.euler[2],
            d.joints[0] - r.truth.joints[0],
            d.joints[1] - r.truth.joints[1],
        ];
        for k in 0..6 {
            worst[stage][k] = worst[stage][k].max(e[k].abs());
        }
        if (4.0..8.0).contains(&r.t) {
            let xy = *hold_xy.get_or_insert([r.truth.position[0], r.truth.position[1]]);
            let drift = (r.truth.position[0] - xy[0]).hypot(r.truth.position[1] - xy[1]);
            if r.t < 6.0 {
                stats.0 = stats.0.max(drift);
            }
            stats.1 = stats.1.max(drift);
        }
        stats.2 = stats.2.min(r.electrical.battery_voltage);
        stats.3 = stats.3.max(r.electrical.battery_current);
    };
    let run = ClosedLoop::for_mission(&mission);
    let mut feedback = if noisy {
        Feedback::estimated(
            SensorConfig::thesis_noisy(),
            EstimatorConfig::default(),
            2,
            8,
            &s0,
        )
        .unwrap()
    } else {
        Feedback::Perfect
    };
    run.run(
        &mut sim,
        &mut pid,
        &mission,
        &mut feedback,
        actuate,
        &mut log,
    )
    .expect("the mission is flown without a simulation error");
    assert!((sim.time() - 10.0).abs() < 1e-9);
    assert_eq!(sim.plant().held().map(|h| h.mass), Some(0.5));
    let names = ["z", "roll", "pitch", "yaw", "q1", "q2"];
    for (s, w) in worst.iter().enumerate() {
        let line: Vec<String> = names
            .iter()
            .zip(w)
            .map(|(n, x)| format!("{n} {x:.4}"))
            .collect();
        println!(
            "PID (noisy {noisy}) stage {s}: max |error| {}",
            line.join(", ")
        );
    }
    println!(
        "PID (noisy {noisy}): base xy drift {:.3} m in 4–6 s, {:.3} m in 4–8 s; battery min {:.2} V, max current {:.1} A; {}",
        stats.0,
        stats.1,
        stats.2,
        stats.3,
        pid.name()
    );
    assert!(sim.state().is_finite());
    Flight {
        worst,
        drift: (stats.0, stats.1),
    }
}

#[test]
fn pid_flies_thesis_11_1() {
    let f = fly(false);
    for w in &f.worst {
        assert!(w[0] < 0.1, "altitude error {}", w[0]);
        assert!(w[1].max(w[2]).max(w[3]) < 0.1, "attitude error {w:?}");
        assert!(w[4].max(w[5]) < 0.2, "joint error {w:?}");
    }
    // The base drifts while the arm reaches out (thesis Fig. 11.6: 4 cm for PID and VDC-I).
    assert!(f.drift.0 < 0.15, "drift {:?}", f.drift);
}

#[test]
fn pid_flies_thesis_11_1_on_noisy_delayed_sensors() {
    // Sensors at the thesis' rates with noise and latency, the velocity estimator, the softer
    // joint loops of `PidLoopGains::for_estimated_feedback` (the arm sags under the ball).
    let f = fly(true);
    for w in &f.worst {
        assert!(w[0] < 0.15, "altitude error {}", w[0]);
        assert!(w[1].max(w[2]).max(w[3]) < 0.1, "attitude error {w:?}");
        assert!(w[4].max(w[5]) < 1.5, "joint error {w:?}");
    }
    assert!(f.drift.0 < 0.15, "drift {:?}", f.drift);
}

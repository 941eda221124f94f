//! References (`sim::trajectory`, `sim::missions`, `sim::ee_reference`, `sim::lateral`):
//! quintic boundary conditions, continuity and consistency of every mission's references,
//! the end-effector references against forward kinematics, the lateral PD.

use aerovdc_core::control::{Desired, Measured, Ref3};
use aerovdc_core::lateral::lateral_pd;
use aerovdc_core::lateral::LateralPdGains;
use aerovdc_core::missions::Mission;
use aerovdc_core::missions::MissionKind;
use aerovdc_core::trajectory::Quintic;
use aerovdc_core::trajectory::Schedule;
use aerovdc_model::Model;
use aerovdc_sim::reference::end_effector_pose;
use aerovdc_sim::State;
use nalgebra::{DVector, Vector3};
use std::f64::consts::PI;

fn load(name: &str) -> Model {
    aerovdc_model::load_model(format!(
        "{}/../../robots/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("robot loads")
}

fn model_for(kind: MissionKind) -> Model {
    match kind {
        MissionKind::Thesis11_1 => load("thesis_sim_octo_arm2"),
        _ => load("thesis_octo_arm3"),
    }
}

#[test]
fn quintic_boundary_conditions() {
    let q = Quintic::new(1.0, 3.0, -0.5, 2.0).unwrap();
    let a = q.eval(1.0);
    let b = q.eval(3.0);
    assert_eq!((a.value, a.rate, a.accel), (-0.5, 0.0, 0.0));
    assert!((b.value - 2.0).abs() < 1e-15 && b.rate.abs() < 1e-15 && b.accel.abs() < 1e-14);
    assert!((q.eval(2.0).value - 0.75).abs() < 1e-15);
    assert_eq!(q.eval(0.0).value, -0.5);
    assert_eq!(q.eval(9.0).value, 2.0);
    // Derivatives by central differences.
    let h = 1e-5;
    for t in [1.2, 1.7, 2.4, 2.9] {
        let fd_rate = (q.eval(t + h).value - q.eval(t - h).value) / (2.0 * h);
        let fd_acc = (q.eval(t + h).rate - q.eval(t - h).rate) / (2.0 * h);
        assert!((fd_rate - q.eval(t).rate).abs() < 1e-8);
        assert!((fd_acc - q.eval(t).accel).abs() < 1e-7);
    }
    assert!(Quintic::new(1.0, 1.0, 0.0, 1.0).is_err());
    assert!(Quintic::new(0.0, 1.0, f64::NAN, 1.0).is_err());
    assert!(Schedule::new(&[(0.0, 1.0), (0.0, 2.0)]).is_err());
    assert!(Schedule::new(&[]).is_err());
}

#[test]
fn schedules_are_continuous_at_waypoints() {
    let s = Schedule::new(&[(0.0, 0.0), (1.0, 2.0), (1.5, 2.0), (3.0, -1.0)]).unwrap();
    for tk in [1.0, 1.5] {
        let (a, b) = (s.eval(tk - 1e-9), s.eval(tk + 1e-9));
        assert!((a.value - b.value).abs() < 1e-8);
        assert!((a.rate - b.rate).abs() < 1e-6);
        assert!((a.accel - b.accel).abs() < 1e-5);
    }
}

/// All value/rate/accel triples of a Desired: base, joints, end-effector position.
fn triples(d: &Desired, n: usize, with_ee_euler: bool) -> Vec<(f64, f64, f64)> {
    let mut out = vec![];
    let mut push = |r: &Ref3| {
        for k in 0..3 {
            out.push((r.value[k], r.rate[k], r.accel[k]));
        }
    };
    push(&d.base_position);
    push(&d.base_euler);
    push(&d.ee_position);
    if with_ee_euler {
        push(&d.ee_euler);
    }
    for i in 0..n {
        out.push((d.joints[i], d.joint_rates[i], d.joint_accels[i]));
    }
    out
}

#[test]
fn missions_are_continuous_and_consistent() {
    for kind in MissionKind::ALL {
        let model = model_for(kind);
        let n = model.n_arm();
        let m = Mission::new(kind, &model, [0.5, -1.0, 0.2])
            .unwrap()
            .with_ee_kinematics(aerovdc_sim::reference_ee_kinematics(&model));
        // The §11.1 arm's end-effector frame sits at the ZYX singularity (x axis down).
        let ee_euler = kind != MissionKind::Thesis11_1;
        let h = 1e-5;
        let mut worst: (f64, f64) = (0.0, 0.0);
        let mut t = -0.05;
        while t < m.duration() + 0.05 {
            let d0 = triples(&m.desired(t - h).unwrap(), n, ee_euler);
            let d1 = triples(&m.desired(t).unwrap(), n, ee_euler);
            let d2 = triples(&m.desired(t + h).unwrap(), n, ee_euler);
            for k in 0..d1.len() {
                let fd_rate = (d2[k].0 - d0[k].0) / (2.0 * h);
                let fd_acc = (d2[k].1 - d0[k].1) / (2.0 * h);
                worst.0 = worst.0.max((fd_rate - d1[k].1).abs());
                worst.1 = worst.1.max((fd_acc - d1[k].2).abs());
            }
            t += 0.0173;
        }
        println!(
            "{}: max |d/dt value − rate| {:.1e}, |d/dt rate − accel| {:.1e}",
            m.name(),
            worst.0,
            worst.1
        );
        assert!(worst.0 < 1e-6 && worst.1 < 1e-4, "{worst:?}");
        // Continuity at every waypoint time (no jumps anywhere).
        for tk in [0.0, 4.0, 5.0, 6.0, 8.0, 10.0, 15.0, 20.0] {
            let a = triples(&m.desired(tk - 1e-9).unwrap(), n, ee_euler);
            let b = triples(&m.desired(tk + 1e-9).unwrap(), n, ee_euler);
            for (x, y) in a.iter().zip(&b) {
                assert!((x.0 - y.0).abs() < 1e-7 && (x.1 - y.1).abs() < 1e-6);
                assert!((x.2 - y.2).abs() < 1e-4, "{} accel jump at {tk}", m.name());
            }
        }
    }
}

#[test]
fn ee_reference_is_forward_kinematics() {
    for kind in MissionKind::ALL {
        let model = model_for(kind);
        let m = Mission::new(kind, &model, [0.0, 0.0, 0.0])
            .unwrap()
            .with_ee_kinematics(aerovdc_sim::reference_ee_kinematics(&model));
        for t in [0.0, 3.3, 5.5, 7.0, 9.1, 12.0, 17.5] {
            let d = m.desired(t).unwrap();
            let mut q = DVector::zeros(model.n_arm() + model.n_rotors());
            for i in 0..model.n_arm() {
                q[i] = d.joints[i];
            }
            let s = State {
                base_position: Vector3::from(d.base_position.value),
                base_euler: Vector3::from(d.base_euler.value),
                joint_positions: q,
                velocity: DVector::zeros(model.n_dof()),
            };
            let p = end_effector_pose(&model, &s).translation;
            // §11.2.3's [end_effector] waypoints replace the axes they give; the forward
            // kinematics is still there for the others (and the start check).
            let fk = m.ee_forward_kinematics(t).unwrap().value;
            assert!((p - Vector3::from(fk)).norm() < 1e-12);
            for i in 0..3 {
                if m.ee_waypoints().is_none_or(|w| w[i].is_none()) {
                    assert!((p[i] - d.ee_position.value[i]).abs() < 1e-12);
                }
            }
        }
    }
}

#[test]
fn thesis_11_1_stages() {
    let model = model_for(MissionKind::Thesis11_1);
    let m = Mission::new(MissionKind::Thesis11_1, &model, [0.0; 3])
        .unwrap()
        .with_ee_kinematics(aerovdc_sim::reference_ee_kinematics(&model));
    assert_eq!(m.grasp_time(), Some(6.0));
    assert_eq!(m.object_mass(), Some(0.5));
    assert_eq!(m.duration(), 10.0);
    // 0–4 s: the arm hangs at q = (0.2, −0.4), the tip on the vertical through joint 1, 0.1 +
    // 2·0.2·cos(0.2) m below the centre of mass (to 1e-9: the URDF writes π/2 as 1.570796327).
    let d = m.desired(2.0).unwrap();
    let below = Vector3::from(d.base_position.value) - Vector3::from(d.ee_position.value);
    let drop = 0.1 + 0.4 * 0.2f64.cos();
    assert!(
        (below - Vector3::new(0.0, 0.0, drop)).norm() < 1e-9,
        "{below:?}"
    );
    // At 4 s: 1.5 m up, yawed by π/2.
    let d = m.desired(4.0).unwrap();
    assert!((d.base_position.value[2] - 1.5).abs() < 1e-12);
    assert!((d.base_euler.value[2] - PI / 2.0).abs() < 1e-12);
    // At the grasp: the ball 0.28 m ahead along x_B0 = +Y of I, 0.32 m below, arm at rest.
    let d = m.desired(6.0).unwrap();
    let ee = Vector3::from(d.ee_position.value);
    let expect = Vector3::new(0.0, 0.28, 1.5 - 0.32);
    assert!((ee - expect).norm() < 1e-9, "{ee:?} vs {expect:?}");
    assert!(Vector3::from(d.ee_position.rate).norm() < 1e-12);
    // End: roll and pitch π/8, arm back at its hanging pose.
    let d = m.desired(10.0).unwrap();
    assert!((d.base_euler.value[0] - PI / 8.0).abs() < 1e-12);
    assert!((d.base_euler.value[1] - PI / 8.0).abs() < 1e-12);
    assert!((d.joints[0] - 0.2).abs() < 1e-12 && (d.joints[1] + 0.4).abs() < 1e-12);
    // Wrong arm.
    assert!(Mission::new(MissionKind::Thesis11_1, &load("thesis_octo_arm3"), [0.0; 3]).is_err());
    assert!(Mission::from_name("thesis-9", &model, [0.0; 3]).is_err());
    assert_eq!(
        Mission::from_name("thesis-11.1", &model, [0.0; 3])
            .unwrap()
            .kind(),
        Some(MissionKind::Thesis11_1)
    );
}

#[test]
fn thesis_11_2_iv_locks_joint_1_and_regulates_ee_x() {
    let model = model_for(MissionKind::Thesis11_2IV);
    let m = Mission::new(MissionKind::Thesis11_2IV, &model, [0.0, 0.0, 0.0])
        .unwrap()
        .with_ee_kinematics(aerovdc_sim::reference_ee_kinematics(&model));
    assert_eq!(m.locked_joint(), Some(0));
    let mut z_min = f64::MAX;
    let mut z_max = f64::MIN;
    let mut t = 0.0;
    while t <= 20.0 {
        let d = m.desired(t).unwrap();
        assert_eq!(
            (d.joints[0], d.joint_rates[0], d.joint_accels[0]),
            (0.0, 0.0, 0.0)
        );
        assert!((d.joints[2] + 2.0 * d.joints[1]).abs() < 1e-12);
        let p = d.ee_position;
        assert!(p.value[0].abs() < 1e-12 && p.rate[0].abs() < 1e-12 && p.accel[0].abs() < 1e-12);
        z_min = z_min.min(p.value[2]);
        z_max = z_max.max(p.value[2]);
        t += 0.05;
    }
    let rise = z_max - z_min;
    println!("11.2-IV: ee Z from {z_min:.3} to {z_max:.3} m");
    assert!((rise - (1.0 + 0.6 * (0.3f64.cos() - 0.6f64.cos()))).abs() < 1e-9);
}

#[test]
fn lateral_pd_tilts_towards_the_target() {
    let g = LateralPdGains::default();
    // 0.1 m too far in +x at yaw 0: pitch negative tilts the thrust towards −x.
    let (roll, pitch) =
        lateral_pd([0.0, 0.0], [0.0, 0.0], [0.1, 0.0], [0.0, 0.0], 0.0, &g).unwrap();
    assert!(pitch < 0.0 && roll.abs() < 1e-15);
    // Too far in +y at yaw 0: positive roll tilts the thrust towards −y.
    let (roll, pitch) =
        lateral_pd([0.0, 0.0], [0.0, 0.0], [0.0, 0.1], [0.0, 0.0], 0.0, &g).unwrap();
    assert!(roll > 0.0 && pitch.abs() < 1e-15);
    // At yaw π/2 the body x axis is +Y of I: a +y error is corrected by pitch.
    let (roll, pitch) =
        lateral_pd([0.0, 0.0], [0.0, 0.0], [0.0, 0.1], [0.0, 0.0], PI / 2.0, &g).unwrap();
    assert!(pitch < 0.0 && roll.abs() < 1e-12);
    // Saturation and errors.
    let (roll, pitch) =
        lateral_pd([0.0, 0.0], [0.0, 0.0], [50.0, 50.0], [0.0, 0.0], 0.3, &g).unwrap();
    assert!((roll.hypot(pitch) - g.max_tilt).abs() < 1e-12);
    assert!(lateral_pd([f64::NAN, 0.0], [0.0; 2], [0.0; 2], [0.0; 2], 0.0, &g).is_err());
    // Missions of §11.2 close it on the measurement.
    let model = model_for(MissionKind::Thesis11_2I);
    let m = Mission::new(MissionKind::Thesis11_2I, &model, [0.0; 3])
        .unwrap()
        .with_ee_kinematics(aerovdc_sim::reference_ee_kinematics(&model));
    let meas = Measured {
        position: [0.2, 0.0, 0.0],
        ..Measured::default()
    };
    let d = m.desired_with_feedback(1.0, &meas).unwrap();
    assert!(d.base_euler.value[1] < 0.0);
    assert_eq!(m.desired(1.0).unwrap().base_euler.value[1], 0.0);
}

//! Missions as data: the thesis missions, now files (`runtime/core/missions/*.toml`), give the
//! references the code that wrote them by hand gave (rebuilt here from the same constants),
//! bit for bit; bad files get errors that name the field.

use aerovdc_core::mission_file::MissionFile;
use aerovdc_core::missions::{Mission, MissionKind};
use aerovdc_core::trajectory::Schedule;
use aerovdc_model::{load_model, Model};
use std::f64::consts::PI;

fn robot(name: &str) -> Model {
    load_model(format!(
        "{}/../../robots/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn sched(k: &[(f64, f64)]) -> Schedule {
    Schedule::new(k).unwrap()
}

/// The schedules of the hand-written missions of the previous version, from its constants:
/// base [x, y, z], Euler [roll, pitch, yaw], joints.
fn hand_written(
    kind: MissionKind,
    [x0, y0, z0]: [f64; 3],
) -> ([Schedule; 3], [Schedule; 3], Vec<Schedule>) {
    let c = |x| Schedule::constant(x).unwrap();
    match kind {
        MissionKind::Thesis11_1 => {
            let (q1, q2) = (1.377_785_223_932_580_7, -0.945_916_269_033_587_6);
            const H: f64 = 0.2;
            (
                [c(x0), c(y0), sched(&[(0.0, z0), (4.0, z0 + 1.5)])],
                [
                    sched(&[(0.0, 0.0), (8.0, 0.0), (10.0, PI / 8.0)]),
                    sched(&[(0.0, 0.0), (8.0, 0.0), (10.0, PI / 8.0)]),
                    sched(&[(0.0, 0.0), (4.0, PI / 2.0)]),
                ],
                vec![
                    sched(&[(0.0, H), (4.0, H), (6.0, q1), (8.0, q1), (10.0, H)]),
                    sched(&[
                        (0.0, -2.0 * H),
                        (4.0, -2.0 * H),
                        (6.0, q2),
                        (8.0, q2),
                        (10.0, -2.0 * H),
                    ]),
                ],
            )
        }
        _ => {
            let z = sched(&[(0.0, z0), (5.0, z0 + 1.0), (15.0, z0 + 1.0), (20.0, z0)]);
            let yaw = sched(&[(0.0, 0.0), (5.0, PI / 4.0), (15.0, PI / 4.0), (20.0, 0.0)]);
            let joints = if kind == MissionKind::Thesis11_2I {
                [PI / 6.0, -0.8, 0.4]
                    .iter()
                    .map(|&q| sched(&[(0.0, 0.0), (5.0, 0.0), (10.0, q), (15.0, 0.0)]))
                    .collect()
            } else {
                let (a0, a) = (0.3, 0.6);
                vec![
                    c(0.0),
                    sched(&[(0.0, a0), (5.0, a), (15.0, a), (20.0, a0)]),
                    sched(&[
                        (0.0, -2.0 * a0),
                        (5.0, -2.0 * a),
                        (15.0, -2.0 * a),
                        (20.0, -2.0 * a0),
                    ]),
                ]
            };
            ([c(x0), c(y0), z], [c(0.0), c(0.0), yaw], joints)
        }
    }
}

#[test]
fn thesis_mission_files_give_the_hand_written_references_bit_for_bit() {
    let start = [0.5, -1.25, 0.2];
    for kind in [
        MissionKind::Thesis11_1,
        MissionKind::Thesis11_2I,
        MissionKind::Thesis11_2IV,
    ] {
        let model = robot(if kind == MissionKind::Thesis11_1 {
            "thesis_sim_octo_arm2"
        } else {
            "thesis_octo_arm3"
        });
        let m = Mission::new(kind, &model, start).unwrap();
        let (p, e, q) = hand_written(kind, start);
        let dur = m.duration();
        assert_eq!(
            dur,
            if kind == MissionKind::Thesis11_1 {
                10.0
            } else {
                20.0
            }
        );
        for k in 0..=4000 {
            let t = -0.5 + (dur + 1.0) * k as f64 / 4000.0;
            // The schedules desired() evaluates (it also needs end-effector kinematics).
            for i in 0..3 {
                assert_eq!(
                    m.base_schedules()[i].eval(t),
                    p[i].eval(t),
                    "{kind:?} base {i} t={t}"
                );
                assert_eq!(
                    m.euler_schedules()[i].eval(t),
                    e[i].eval(t),
                    "{kind:?} euler {i} t={t}"
                );
            }
            for (j, s) in q.iter().enumerate() {
                assert_eq!(
                    m.joint_schedules()[j].eval(t),
                    s.eval(t),
                    "{kind:?} joint {j} t={t}"
                );
            }
        }
        let grasp = (m.grasp_time(), m.object_mass());
        assert_eq!(
            grasp,
            if kind == MissionKind::Thesis11_1 {
                (Some(6.0), Some(0.5))
            } else {
                (None, None)
            }
        );
        assert_eq!(m.lateral_gains().is_some(), kind != MissionKind::Thesis11_1);
        assert_eq!(
            m.locked_joint(),
            (kind == MissionKind::Thesis11_2IV).then_some(0)
        );
    }
}

#[test]
fn a_mission_file_for_any_arm() {
    let model = robot("quad_arm6");
    let text = r#"
        name = "reach"
        duration = 6.0
        [base]
        z = [[0.0, 0.0], [2.0, 1.0]]
        yaw = [[0.0, 0.0], [2.0, 0.5]]
        [arm]
        joints = [[0.0, [0, 0, 0, 0, 0, 0]], [4.0, [0.3, 0.2, -0.2, 0.1, 0.2, 0.0]]]
        [grasp]
        time = 4.5
        mass = 0.1
        radius = 0.04
        [release]
        time = 5.5
    "#;
    let file = MissionFile::parse(text, "reach.toml").unwrap();
    let m = Mission::from_file(&file, &model, [0.0, 0.0, 1.0]).unwrap();
    assert_eq!(m.name(), "reach");
    assert_eq!((m.grasp_time(), m.release_time()), (Some(4.5), Some(5.5)));
    assert_eq!((m.object_mass(), m.object_radius()), (Some(0.1), 0.04));
    assert_eq!(m.joint_schedules()[1].eval(10.0).value, 0.2);
    assert_eq!(m.base_schedules()[2].eval(10.0).value, 2.0);
}

#[test]
fn bad_mission_files_name_the_field() {
    let model = robot("quad_arm6");
    let cases = [
        ("name = \"x\"\nduration = 5.0\nspeed = 3\n", "speed"),
        ("name = \"x\"\nduration = -1.0\n", "duration"),
        (
            "name = \"x\"\nduration = 5.0\n[base]\nz = [[0.0, 0.0], [0.0, 1.0]]\n",
            "base.z",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[arm]\njoints = [[0.0, [0.1, 0.2]]]\n",
            "arm.joints",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[arm]\nlock = [\"elbow\"]\n",
            "arm.lock",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[release]\ntime = 1.0\n",
            "release",
        ),
        (
            "name = \"x\"\nduration = 5.0\narm_joints = 2\n",
            "2-joint arm",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[grasp]\ntime = 1.0\nmass = 0.0\n",
            "grasp",
        ),
        // [end_effector] (§11.2.3's task-space waypoints).
        (
            "name = \"x\"\nduration = 5.0\n[end_effector]\nx = [[0.0, 0.0], [0.0, 1.0]]\n",
            "end_effector.x",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[end_effector]\nz = [[0.0, 0.0], [6.0, 1.0]]\n",
            "end_effector.z",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[end_effector]\ny = [[0.0, 0.0], [2.0, inf]]\n",
            "end_effector.y",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[end_effector]\nz = [[-1.0, 0.0]]\n",
            "end_effector.z",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[end_effector]\n",
            "end_effector",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[end_effector]\nroll = [[0.0, 0.0]]\n",
            "end_effector",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[takeoff]\nheight = 1.0\nduration = 2.0\n\
             [end_effector]\nz = [[0.0, 0.0]]\n",
            "end_effector",
        ),
        (
            "name = \"x\"\nduration = 5.0\n[grasp]\ntime = 1.0\nmass = 0.5\nradius = -0.1\n",
            "grasp",
        ),
    ];
    for (text, field) in cases {
        let err = MissionFile::parse(text, "bad.toml")
            .and_then(|f| Mission::from_file(&f, &model, [0.0; 3]))
            .expect_err(text)
            .to_string();
        assert!(err.contains(field), "{text:?}: {err}");
    }
}

/// `[takeoff]` and `[landing]`: the ground time line of `takeoff-land`, and their errors.
#[test]
fn takeoff_and_landing_sections() {
    let model = robot("thesis_octo_arm3");
    let m = Mission::new(MissionKind::TakeoffLand, &model, [0.1, 0.2, 0.9]).unwrap();
    let g = m.ground_phases().unwrap();
    assert_eq!(g.takeoff, (1.0, 4.0));
    let l = g.landing.unwrap();
    assert_eq!(l.start, 10.0);
    assert!((l.from - 1.9).abs() < 1e-12 && (l.to - 0.7).abs() < 1e-12);
    assert!((m.duration() - (10.0 + 1.2 / 0.3 + 1.0 + 4.0)).abs() < 1e-12);
    let z = |t: f64| m.base_schedules()[2].eval(t).value;
    assert_eq!((z(0.0), z(1.0)), (0.9, 0.9));
    assert!((z(4.0) - 1.9).abs() < 1e-12);
    assert!((m.euler_schedules()[2].eval(7.0).value - PI / 4.0).abs() < 1e-12);
    // Hover missions are untouched.
    for kind in [MissionKind::Thesis11_1, MissionKind::Thesis11_2I] {
        let model = robot(if kind == MissionKind::Thesis11_1 {
            "thesis_sim_octo_arm2"
        } else {
            "thesis_octo_arm3"
        });
        assert!(Mission::new(kind, &model, [0.0; 3])
            .unwrap()
            .ground_phases()
            .is_none());
    }
    let bad = [
        ("name = \"x\"\nduration = 1.0\n[landing]\nrate_m_s = 0.3\n", "landing"),
        ("name = \"x\"\nduration = 1.0\n[takeoff]\nheight = -1.0\nduration = 2.0\n", "takeoff"),
        (
            "name = \"x\"\nduration = 1.0\n[takeoff]\nheight = 1.0\nduration = 2.0\n[landing]\nrate_m_s = 0.0\n",
            "landing",
        ),
        (
            "name = \"x\"\nduration = 1.0\n[takeoff]\nheight = 1.0\nduration = 2.0\n[base]\nz = [[0.0, 0.5]]\n",
            "base.z",
        ),
    ];
    for (text, field) in bad {
        let e = MissionFile::parse(text, "t").unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}

/// §11.2.3's second and third experiments: `[end_effector]` waypoints replace the forward
/// kinematics of the axes they give, offset by the start position; the others stay FK.
#[test]
fn end_effector_waypoints_are_the_task_space_reference() {
    use aerovdc_core::control::Ref3;
    use std::sync::Arc;
    let model = robot("thesis_octo_arm3");
    let text = r#"
        name = "ee"
        duration = 6.0
        [arm]
        joints = [[0.0, [0.0, 1.0, -2.0]]]
        lock = ["joint_1"]
        [end_effector]
        x = [[0.0, 0.0], [4.0, 0.15]]
        z = [[0.0, -0.5], [2.0, -0.5], [5.0, -0.2]]
    "#;
    let file = MissionFile::parse(text, "ee.toml").unwrap();
    let start = [0.5, -1.25, 0.2];
    // A stand-in for the forward kinematics: a fixed pose.
    let fk = Ref3 {
        value: [7.0, 8.0, 9.0],
        rate: [0.1, 0.2, 0.3],
        accel: [0.4, 0.5, 0.6],
    };
    let m = Mission::from_file(&file, &model, start)
        .unwrap()
        .with_ee_kinematics(Arc::new(move |_| Ok((fk, Ref3::default()))));
    let w = m.ee_waypoints().expect("waypoints");
    assert!(w[1].is_none());
    let (x, z) = (
        sched(&[(0.0, 0.5 + 0.0), (4.0, 0.5 + 0.15)]),
        sched(&[(0.0, 0.2 - 0.5), (2.0, 0.2 - 0.5), (5.0, 0.2 - 0.2)]),
    );
    for k in 0..=120 {
        let t = -0.5 + 7.0 * k as f64 / 120.0;
        let d = m.desired(t).unwrap();
        let p = &d.ee_position;
        let (px, pz) = (x.eval(t), z.eval(t));
        assert_eq!(
            (p.value[0], p.rate[0], p.accel[0]),
            (px.value, px.rate, px.accel)
        );
        assert_eq!(
            (p.value[2], p.rate[2], p.accel[2]),
            (pz.value, pz.rate, pz.accel)
        );
        // y is not given: the forward kinematics.
        assert_eq!((p.value[1], p.rate[1], p.accel[1]), (8.0, 0.2, 0.5));
        assert_eq!(m.ee_forward_kinematics(t).unwrap(), fk);
    }
    // The built-ins written with it.
    for (kind, axes) in [
        (MissionKind::Thesis11_2IVLine, [true, false, true]),
        (MissionKind::Thesis11_2IVYaw, [true, true, true]),
    ] {
        let m = Mission::new(kind, &model, [0.0; 3]).unwrap();
        let w = m.ee_waypoints().expect("waypoints");
        assert_eq!(w.each_ref().map(|s| s.is_some()), axes, "{kind:?}");
        assert_eq!(m.duration(), 24.0);
        assert_eq!(m.locked_joint(), Some(0));
        assert!(m.lateral_gains().is_some());
    }
    // Without the table: none.
    let m = Mission::new(MissionKind::Thesis11_2IV, &model, [0.0; 3]).unwrap();
    assert!(m.ee_waypoints().is_none());
}

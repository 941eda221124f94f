//! Acceptance of the simulated thesis missions (issue 5), on `summary.json` values, noise off.
//! Each run flies the whole mission through the plant of `aerovdc_sim` (rotors as
//! spinning bodies, dc motors behind ESCs, a sagging battery, the 0.5 kg ball grasped at 6 s).

use aerovdc::robots::robot;
use aerovdc::sim::{run, ControllerChoice, SimOptions, Summary};
use aerovdc_core::vdc::config::Scenario;

fn fly(robot_name: &str, mission: &str, c: ControllerChoice, rotors: Option<bool>) -> Summary {
    let out = std::env::temp_dir().join(format!(
        "aerovdc-acceptance-{}-{robot_name}-{mission}-{c:?}-{rotors:?}",
        std::process::id()
    ));
    let opts = SimOptions {
        mission: Some(mission.into()),
        controller: Some(c),
        rotor_dynamics: rotors,
        ..SimOptions::new(robot_name, &out)
    };
    let s = run(robot(robot_name).unwrap(), &opts).unwrap();
    for f in [
        "summary.json",
        "log.csv",
        "tracking_errors.png",
        "end_effector_error.png",
    ] {
        assert!(out.join(f).exists(), "{f} written");
    }
    let _ = std::fs::remove_dir_all(&out);
    s
}

fn phase_max(s: &Summary, from: f64, to: f64, f: impl Fn(&aerovdc::sim::Errors) -> f64) -> f64 {
    s.phases
        .iter()
        .filter(|p| p.start_s >= from && p.end_s <= to)
        .map(|p| f(&p.max_abs_error))
        .fold(0.0, f64::max)
}

/// §11.1.1 (Fig. 11.3): VDC Scenario I, rotor dynamics in the control (Table 11.2's setting):
/// altitude < 1.5 cm, attitude < 0.015 rad, joints < 0.02 rad over the whole mission, grasp
/// transient included. Also without rotor dynamics.
#[test]
fn thesis_11_1_scenario_i_tracks_as_in_the_thesis() {
    for rotors in [true, false] {
        let s = fly(
            "thesis_sim_octo_arm2",
            "thesis-11.1",
            ControllerChoice::Vdc(Scenario::I),
            Some(rotors),
        );
        let e = &s.max_abs_error;
        println!("rotors={rotors}: {e:?}");
        assert!(!s.diverged, "{:?}", s.failure);
        assert!(e.altitude_m < 0.015, "altitude {}", e.altitude_m);
        for (what, x) in [
            ("roll", e.roll_rad),
            ("pitch", e.pitch_rad),
            ("yaw", e.yaw_rad),
        ] {
            assert!(x < 0.015, "{what} {x}");
        }
        for (j, x) in e.joints_rad.iter().enumerate() {
            assert!(*x < 0.02, "joint {} {x}", j + 1);
        }
        // The base x, y are not controlled in Scenario I: it drifts while the arm reaches
        // (§11.1.2, Fig. 11.6: about 4 cm).
        let drift = phase_max(&s, 4.0, 8.0, |e| e.base_xy_drift_m);
        assert!(drift > 0.01, "Scenario I drift {drift}");
    }
}

/// §11.1.2 (Fig. 11.7): the PID baseline's end-effector error exceeds 5 cm while the ball is
/// held (6–8 s).
#[test]
fn pid_baseline_loses_the_end_effector() {
    let s = fly(
        "thesis_sim_octo_arm2",
        "thesis-11.1",
        ControllerChoice::Pid,
        None,
    );
    let ee = phase_max(&s, 6.0, 8.0, |e| e.ee_position_m);
    println!("PID: ee 6–8 s {ee}, {:?}", s.max_abs_error);
    // Loses it by lagging, not by diverging: the run is whole and the errors finite.
    assert!(!s.diverged, "{:?}", s.failure);
    assert!(ee > 0.05, "PID ee error {ee}");
    assert!(ee < 1.0, "PID ee error {ee}");
}

/// Scenario II holds the base and the end-effector: on the 3-DOF arm (thesis_octo_arm3,
/// §11.2.3's mission) the base stays within 1 cm of its reference and the end-effector within
/// 1 cm, in both forms.
#[test]
fn scenario_ii_holds_base_and_end_effector_on_the_3_dof_arm() {
    for rotors in [true, false] {
        let s = fly(
            "thesis_octo_arm3",
            "thesis-11.2-IV",
            ControllerChoice::Vdc(Scenario::II),
            Some(rotors),
        );
        println!("II rotors={rotors}: {:?}", s.max_abs_error);
        assert!(!s.diverged, "rotors={rotors}: {:?}", s.failure);
        assert!(s.max_abs_error.base_xy_drift_m < 0.01, "rotors={rotors}");
        assert!(s.max_abs_error.ee_position_m < 0.01, "rotors={rotors}");
    }
}

/// §11.1.2 (Figs. 11.6–11.7): VDC Scenario II keeps the base within 1 cm of its reference while
/// the arm reaches and holds the ball (4–8 s), where Scenario I drifts (the test above), and the
/// end-effector within 1 cm while the ball is held (6–8 s), where the PID loses it; both forms,
/// over the whole mission without divergence. This needs the config's damping of II's internal
/// dynamics (`gains.pitch_to_ee_z`, NOT in the thesis): with the thesis' design II diverges on
/// this plant (docs/controllers.md).
#[test]
fn thesis_11_1_scenario_ii_holds_base_and_end_effector() {
    for rotors in [true, false] {
        let s = fly(
            "thesis_sim_octo_arm2",
            "thesis-11.1",
            ControllerChoice::Vdc(Scenario::II),
            Some(rotors),
        );
        assert!(!s.diverged, "rotors={rotors}: {:?}", s.failure);
        let drift = phase_max(&s, 4.0, 8.0, |e| e.base_xy_drift_m);
        let ee = phase_max(&s, 6.0, 8.0, |e| e.ee_position_m);
        println!("II rotors={rotors}: base drift 4–8 s {drift}, ee 6–8 s {ee}");
        assert!(drift < 0.01, "rotors={rotors}: base drift {drift}");
        assert!(ee < 0.01, "rotors={rotors}: end-effector {ee}");
    }
}

/// All eight VDC variants fly their mission without divergence: I, II and III on thesis-11.1
/// (II: the test above), IV on thesis-11.2-IV (§11.2.3), both forms each; and I on
/// thesis-11.2-I (§11.2.2), every row within the experiment's errors.
#[test]
fn vdc_variants_fly_their_missions() {
    let cases = [
        ("thesis_sim_octo_arm2", "thesis-11.1", Scenario::III),
        ("thesis_octo_arm3", "thesis-11.2-IV", Scenario::IV),
        ("thesis_octo_arm3", "thesis-11.2-I", Scenario::I),
    ];
    for (robot_name, mission, sc) in cases {
        for rotors in [false, true] {
            let s = fly(robot_name, mission, ControllerChoice::Vdc(sc), Some(rotors));
            println!(
                "{robot_name} {mission} {sc:?} rotors={rotors}: {:?}",
                s.max_abs_error
            );
            assert!(!s.diverged, "{sc:?} rotors={rotors}: {:?}", s.failure);
            assert!(s.max_abs_error.altitude_m < 0.05);
            if sc == Scenario::I {
                // §11.2.2 (Figs. 11.10–11.16): every row within the experiment's errors.
                let e = &s.max_abs_error;
                let rows = [
                    ("altitude", e.altitude_m, 0.035),
                    ("roll", e.roll_rad, 0.02),
                    ("pitch", e.pitch_rad, 0.02),
                    ("yaw", e.yaw_rad, 0.03),
                    ("joint 1", e.joints_rad[0], 0.015),
                    ("joint 2", e.joints_rad[1], 0.015),
                    ("joint 3", e.joints_rad[2], 0.04),
                ];
                for (what, x, thesis) in rows {
                    assert!(x < thesis, "I rotors={rotors}: {what} {x} ≥ {thesis}");
                }
            } else {
                // III holds the base position, IV the end-effector.
                let held = if sc == Scenario::III {
                    s.max_abs_error.base_xy_drift_m
                } else {
                    s.max_abs_error.ee_position_m
                };
                assert!(held < 0.01, "{sc:?} rotors={rotors}: {held}");
            }
        }
    }
}

/// §11.2.3's second and third Scenario IV experiments (Figs. 11.32–11.33), the end-effector's
/// X–Z given by `[end_effector]` waypoints: VDC IV flies both in both forms, every row within
/// about 10× of the perfect-plant maxima measured when they were written (README, results),
/// and the end-effector X and Z within the first experiment's 1 cm (Fig. 11.27) by far. The
/// yaw mission's Y is not controlled (Table 11.4 selects X, Z): its row holds the 2.3 cm by which
/// the quintic y waypoints differ from the line's 0.25·tan ψ(t) during the yaw, and the holds at
/// 45° are within 0.6 mm of the line's point.
#[test]
fn thesis_11_2_iv_line_and_yaw_track_the_end_effector() {
    // (mission, [altitude, roll, pitch, yaw, base X, ee X, ee Y, ee Z] bounds): measured maxima
    // of both forms (line: 2.6e-5 m, 1e-16, 2.2e-4, 2e-16 rad, 2.0 mm, 4.7e-5, 0, 1.3e-5 m;
    // yaw: 2.6e-5 m, 1.1e-4, 4.2e-4, 3.0e-3 rad, 3.6 mm, 8.7e-5, 2.32e-2, 1.3e-5 m), ×10 and
    // rounded up, with a floor of 1e-4 for the rows at round-off.
    let cases = [
        (
            "thesis-11.2-IV-line",
            [3e-4, 1e-4, 3e-3, 1e-4, 0.02, 5e-4, 1e-4, 2e-4],
        ),
        (
            "thesis-11.2-IV-yaw",
            [3e-4, 2e-3, 5e-3, 0.03, 0.04, 1e-3, 0.03, 2e-4],
        ),
    ];
    let rows = [
        "altitude", "roll", "pitch", "yaw", "base X", "ee X", "ee Y", "ee Z",
    ];
    for (mission, bounds) in cases {
        for rotors in [false, true] {
            let s = fly(
                "thesis_octo_arm3",
                mission,
                ControllerChoice::Vdc(Scenario::IV),
                Some(rotors),
            );
            let e = &s.max_abs_error;
            println!("{mission} rotors={rotors}: {e:?}");
            assert!(!s.diverged, "{mission} rotors={rotors}: {:?}", s.failure);
            let got = [
                e.altitude_m,
                e.roll_rad,
                e.pitch_rad,
                e.yaw_rad,
                e.base_xy_m[0],
                e.ee_xyz_m[0],
                e.ee_xyz_m[1],
                e.ee_xyz_m[2],
            ];
            for ((what, x), bound) in rows.iter().zip(got).zip(bounds) {
                assert!(x < bound, "{mission} rotors={rotors}: {what} {x} ≥ {bound}");
            }
            // The thesis' end-effector bound (first experiment, Fig. 11.27), X and Z.
            assert!(e.ee_xyz_m[0].max(e.ee_xyz_m[2]) < 0.01);
            if mission.ends_with("-yaw") {
                // On the line at 45° (12–15 s): Y = 0.25·tan 45° = 0.25 m.
                let hold = phase_max(&s, 12.0, 15.0, |e| e.ee_xyz_m[1]);
                assert!(hold < 0.006, "rotors={rotors}: ee Y at 45° {hold}");
            }
        }
    }
}

/// Redundancy (issue 14.3): `quad_arm6` under Scenario II with its derived configuration
/// controls the end-effector's x, y, z (`[end_effector] select`) and the base's x, y, z, yaw:
/// 7 task rows for 6 + 6 − 2 = 10 independent velocities, so (7.12) runs the minimum-norm
/// pseudo-inverse of a 7 × 10 L_v and d(L_v†)/dt, with a 3-dimensional null space. The flight
/// tracks the end-effector, and the null-space motion (the joints' distance from the mission's
/// joint waypoints, which II does not track) stays bounded. Measured: end-effector 2.0 mm,
/// joints ≤ 0.80 rad, base 0.1 mm.
#[test]
fn scenario_ii_resolves_a_redundant_arm_through_the_pseudo_inverse() {
    let info = robot("quad_arm6").unwrap();
    let model = info.model().unwrap();
    let cfg = aerovdc_core::vdc::defaults::default_config(&model, Scenario::II, false);
    let n_ee = cfg.end_effector.select.as_ref().map_or(6, |s| s.len());
    assert!(
        n_ee + 4 < 6 + model.n_arm() - 2,
        "not redundant: {n_ee} ee rows"
    );
    let s = fly(
        "quad_arm6",
        "generic",
        ControllerChoice::Vdc(Scenario::II),
        Some(false),
    );
    let e = &s.max_abs_error;
    println!("{e:?}");
    assert!(!s.diverged, "{:?}", s.failure);
    assert!(e.ee_position_m < 0.01, "end-effector {}", e.ee_position_m);
    assert!(e.altitude_m < 1e-3, "altitude {}", e.altitude_m);
    let worst_joint = e.joints_rad.iter().copied().fold(0.0, f64::max);
    assert!(worst_joint < 1.2, "null-space motion {worst_joint} rad");
}

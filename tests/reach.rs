//! `aerovdc_core::reach`: Scenario IV is refused, before the run, a mission whose tilt carries
//! the base out of the arm's reach (thesis-11.1's roll/pitch stage), and flies the others.

use aerovdc::robots::robot;
use aerovdc::sim::{run, ControllerChoice, SimOptions};
use aerovdc_core::missions::{Mission, MissionKind};
use aerovdc_core::reach::{arm_reach, scenario_iv_out_of_reach};
use aerovdc_core::vdc::config::Scenario;

#[test]
fn the_reach_is_the_links_from_the_first_joint_to_the_end_effector() {
    // thesis_sim_octo_arm2: two 0.2 m links; thesis_octo_arm3: the turret, then two 0.30 m.
    let r2 = arm_reach(&robot("thesis_sim_octo_arm2").unwrap().model().unwrap()).unwrap();
    let r3 = arm_reach(&robot("thesis_octo_arm3").unwrap().model().unwrap()).unwrap();
    println!("reach: {r2} m, {r3} m");
    assert!((r2 - 0.4).abs() < 1e-9, "{r2}");
    assert!((0.6..0.7).contains(&r3), "{r3}");
}

#[test]
fn only_the_tilting_mission_is_out_of_reach() {
    for info in aerovdc::robots::ROBOTS {
        let model = info.model().unwrap();
        for kind in MissionKind::ALL {
            let Ok(mission) = Mission::new(kind, &model, [0.0; 3]) else {
                continue;
            };
            let out = scenario_iv_out_of_reach(&model, &mission, 1e-3);
            println!("{} {}: {out:?}", info.module, mission.name());
            if kind == MissionKind::Thesis11_1 {
                // The roll/pitch stage starts at 8 s; the 2-link arm stretched at 9.0 s in the
                // run that diverged, the check refuses at twice its reach.
                let o = out.expect("thesis-11.1 tilts by π/8 with the base X–Y dependent");
                assert!((8.5..10.0).contains(&o.t), "{o:?}");
            } else {
                assert!(out.is_none(), "{}: {out:?}", mission.name());
            }
        }
    }
}

#[test]
fn sim_refuses_scenario_iv_on_thesis_11_1_before_flying() {
    let out = std::env::temp_dir().join(format!("aerovdc-reach-{}", std::process::id()));
    let opts = SimOptions {
        mission: Some("thesis-11.1".into()),
        controller: Some(ControllerChoice::Vdc(Scenario::IV)),
        ..SimOptions::new("thesis_sim_octo_arm2", &out)
    };
    let e = run(robot("thesis_sim_octo_arm2").unwrap(), &opts).unwrap_err();
    let msg = format!("{e:#}");
    println!("{msg}");
    assert!(msg.contains("Scenario IV cannot fly thesis-11.1"), "{msg}");
    assert!(msg.contains("reach"), "{msg}");
    assert!(!out.join("summary.json").exists(), "refused before the run");
}

/// A mission file with `[end_effector]` waypoints, in a temporary directory.
fn ee_mission(tag: &str, end_effector: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("aerovdc-ee-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ee.toml");
    let text = format!(
        "name = \"ee-{tag}\"\nduration = 6.0\narm_joints = 3\n\
         [arm]\njoints = [[0.0, [0.0, 1.0, -2.0]]]\nlock = [\"joint_1\"]\n\
         [end_effector]\n{end_effector}\n[lateral]\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn refusal(path: &std::path::Path, sc: ControllerChoice) -> String {
    let out = path.parent().unwrap().join("out");
    let opts = SimOptions {
        mission: Some(path.to_string_lossy().into_owned()),
        controller: Some(sc),
        ..SimOptions::new("thesis_octo_arm3", &out)
    };
    let e = run(robot("thesis_octo_arm3").unwrap(), &opts).unwrap_err();
    assert!(!out.join("summary.json").exists(), "refused before the run");
    format!("{e:#}")
}

/// §11.2.3's task-space waypoints: refused before the run out of the arm's reach of the desired
/// base pose, away from the start pose, or for a controller without end-effector rows.
#[test]
fn end_effector_waypoints_are_checked_before_the_run() {
    // The start pose q = (0, 1, −2) puts the tip 0.584 m below the base on its z axis.
    let z0 = -0.5841813835208838;
    let far = ee_mission(
        "far",
        &format!("x = [[0.0, 0.0], [4.0, 0.7]]\nz = [[0.0, {z0}]]"),
    );
    let msg = refusal(&far, ControllerChoice::Vdc(Scenario::IV));
    println!("{msg}");
    assert!(msg.contains("beyond the arm's reach"), "{msg}");
    let off = ee_mission("off", "x = [[0.0, 0.1]]\nz = [[0.0, -0.58]]");
    let msg = refusal(&off, ControllerChoice::Vdc(Scenario::IV));
    println!("{msg}");
    assert!(msg.contains("start pose"), "{msg}");
    let ok = ee_mission(
        "ok",
        &format!("x = [[0.0, 0.0], [4.0, 0.15]]\nz = [[0.0, {z0}]]"),
    );
    for sc in [
        ControllerChoice::Vdc(Scenario::I),
        ControllerChoice::Vdc(Scenario::III),
        ControllerChoice::Pid,
    ] {
        let msg = refusal(&ok, sc);
        println!("{msg}");
        assert!(
            msg.contains("[end_effector]") && msg.contains("Scenarios II and IV"),
            "{msg}"
        );
    }
    // The built-ins pass.
    let model = robot("thesis_octo_arm3").unwrap().model().unwrap();
    for kind in [MissionKind::Thesis11_2IVLine, MissionKind::Thesis11_2IVYaw] {
        let m = aerovdc_sim::mission(kind.name(), &model, [0.0; 3]).unwrap();
        let p = aerovdc_core::reach::end_effector_waypoints_problem(&model, &m, 1e-2).unwrap();
        assert!(p.is_none(), "{}: {p:?}", kind.name());
    }
    for p in [far, off, ok] {
        let _ = std::fs::remove_dir_all(p.parent().unwrap());
    }
}

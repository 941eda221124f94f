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

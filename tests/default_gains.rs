//! Robots nobody tuned fly (issue 12): VDC Scenario I with the gains derived from the model
//! (`runtime/src/vdc/defaults.rs`, no hand-tuned TOML), in both forms (rotor dynamics and
//! lumped), flies the `generic` mission (take-off with a yaw change, an arm pose from the joint
//! limits, a grasp of 20 % of the arm's mass, return) on every built-in robot within 2 cm of
//! altitude, 0.02 rad of attitude and 0.03 rad of every joint, without divergence.

mod common;

use aerovdc::controllers::{find_config, load_config, ConfigSource};
use aerovdc::robots::{robot, ALL};
use aerovdc::sim::{run, ControllerChoice, SimOptions};
use aerovdc_core::vdc::config::{ControllerConfig, Scenario};
use aerovdc_core::vdc::defaults::{default_config, to_commented_toml};

#[test]
fn every_robot_flies_the_generic_mission_with_default_gains() {
    let dir = std::env::temp_dir().join(format!("aerovdc-default-gains-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut failures = Vec::new();
    for name in ALL {
        let info = robot(name).unwrap();
        let model = info.model().unwrap();
        for rotors in [true, false] {
            // The defaults go through the commented TOML a user would edit.
            let config = dir.join(format!("{name}-{rotors}.toml"));
            let text = to_commented_toml(&default_config(&model, Scenario::I, rotors), &model);
            std::fs::write(&config, text).unwrap();
            let out = dir.join(format!("{name}-{rotors}"));
            let opts = SimOptions {
                mission: Some("generic".into()),
                controller: Some(ControllerChoice::Vdc(Scenario::I)),
                rotor_dynamics: Some(rotors),
                config: Some(config),
                ..SimOptions::new(*name, out)
            };
            let s = run(info, &opts).unwrap();
            let e = &s.max_abs_error;
            let worst_joint = e.joints_rad.iter().copied().fold(0.0, f64::max);
            let attitude = e.roll_rad.max(e.pitch_rad).max(e.yaw_rad);
            println!(
                "{name} rotors={rotors}: altitude {:.4} m, roll {:.4}, pitch {:.4}, yaw {:.4} rad, \
                 joints {:?} rad, flown {} of {} s",
                e.altitude_m, e.roll_rad, e.pitch_rad, e.yaw_rad, e.joints_rad, s.flown_s, s.duration_s
            );
            let ok = !s.diverged
                && s.flown_s > s.duration_s - 0.01
                && e.altitude_m < 0.02
                && attitude < 0.02
                && worst_joint < 0.03;
            if !ok {
                failures.push(format!(
                    "{name} rotors={rotors}: diverged {} ({:?}), altitude {}, attitude {attitude}, \
                     joint {worst_joint}",
                    s.diverged, s.failure, e.altitude_m
                ));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Without `robots/NAME.toml`, the controllers use exactly the defaults.
#[test]
fn robots_without_a_file_fall_back_to_the_defaults() {
    let mut fell_back = 0;
    for name in ALL {
        let info = robot(name).unwrap();
        let model = info.model().unwrap();
        let source = find_config(name, None, None);
        if std::path::Path::new(&format!("robots/{name}.toml")).exists() {
            assert!(matches!(source, ConfigSource::File(_)), "{name}");
            continue;
        }
        assert_eq!(source, ConfigSource::Defaults, "{name}");
        assert!(source.to_string().contains("derived from the model"));
        for rotors in [false, true] {
            let want = default_config(&model, Scenario::I, rotors)
                .validate(&model, &source)
                .unwrap();
            assert_eq!(
                load_config(&source, &model, None, Some(rotors)).unwrap(),
                want
            );
        }
        fell_back += 1;
    }
    assert!(
        fell_back > 0,
        "no built-in robot without a robots/NAME.toml"
    );
}

/// `aerovdc init-config` prints the defaults as a TOML that parses back to them.
#[test]
fn init_config_prints_the_defaults() {
    let out = common::aerovdc(&[
        "init-config",
        "robots/quad_arm6.urdf",
        "--scenario",
        "IV",
        "--rotor-dynamics",
    ]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let text = common::text(&out.stdout);
    let parsed = ControllerConfig::parse(&text, "stdout").unwrap();
    let model = aerovdc_model::load_model("robots/quad_arm6.urdf").unwrap();
    assert_eq!(parsed, default_config(&model, Scenario::IV, true));
    let bad = common::aerovdc(&["init-config", "robots/quad_arm6.urdf", "--scenario", "V"]);
    assert!(!bad.status.success());
    assert!(common::text(&bad.stderr).contains("expected I, II, III or IV"));
}

/// `aerovdc sim` on a robot without `robots/NAME.toml` says it uses the defaults, flies the
/// generic mission with them, and does not fail on the missing file.
#[test]
fn sim_without_a_file_uses_the_defaults_and_says_so() {
    let name = ALL
        .iter()
        .find(|n| !std::path::Path::new(&format!("robots/{n}.toml")).exists())
        .expect("a built-in robot without robots/NAME.toml");
    let out_dir = std::env::temp_dir().join(format!("aerovdc-default-sim-{}", std::process::id()));
    let out = common::aerovdc(&["sim", "--robot", name, "--out", out_dir.to_str().unwrap()]);
    let _ = std::fs::remove_dir_all(&out_dir);
    let (stdout, stderr) = (common::text(&out.stdout), common::text(&out.stderr));
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(stderr.contains("derived from the model"), "{stderr}");
    assert!(
        stdout.contains(&format!("{name} · generic · vdc-I")),
        "{stdout}"
    );
}

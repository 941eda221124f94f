//! `aerovdc sim --mission takeoff-land`: from the ground, take off, fly, land, detect the
//! touchdown (aerovdc_core::land_detector) and disarm, on the plant with ground contact
//! (aerovdc_sim::ground). Asserted on `summary.json` and `ground.csv`: the base leaves the
//! ground and lands; the detector fires only after the touchdown, with the gear within 2 cm of
//! the ground, never in the air; the disarm follows it; the rotors were never below the ESC
//! threshold while airborne; after the disarm every pulse is the stop pulse.

use aerovdc::robots::robot;
use aerovdc::sim::{run, SimOptions, Summary};

fn fly(robot_name: &str) -> (Summary, Vec<[f64; 6]>) {
    let out = std::env::temp_dir().join(format!(
        "aerovdc-ground-{}-{robot_name}",
        std::process::id()
    ));
    let opts = SimOptions {
        mission: Some("takeoff-land".into()),
        ..SimOptions::new(robot_name, &out)
    };
    let s = run(robot(robot_name).unwrap(), &opts).unwrap();
    let csv = std::fs::read_to_string(out.join("ground.csv")).unwrap();
    let rows = csv
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4], v[5]]
        })
        .collect();
    let _ = std::fs::remove_dir_all(&out);
    (s, rows)
}

#[test]
fn takes_off_lands_detects_the_touchdown_and_disarms() {
    for name in ["thesis_sim_octo_arm2", "thesis_octo_arm3"] {
        let (s, rows) = fly(name);
        assert!(!s.diverged, "{name}: {:?}", s.failure);
        let g = s.ground.clone().expect("a ground report");
        let takeoff = g.takeoff_s.expect("leaves the ground");
        let touchdown = g.touchdown_s.expect("lands");
        let landed = g.landed_s.expect("the detector fires");
        let disarm = g.disarm_s.expect("disarms");
        let speed = g.touchdown_speed_m_s.unwrap();
        println!(
            "{name}: take-off {takeoff:.3} s, touchdown {touchdown:.3} s at {speed:.3} m/s, \
             ground contact {:?}, maybe landed {:?}, landed {landed:.3} s (latency {:.3} s), \
             disarm {disarm:.3} s, min airborne pulse {:.1} µs, thrust/hover {:.3}, final height \
             {:.4} m",
            g.ground_contact_s,
            g.maybe_landed_s,
            landed - touchdown,
            g.min_airborne_pulse_us,
            g.min_airborne_thrust_fraction,
            g.final_height_m
        );
        assert!(
            takeoff > 0.5 && takeoff < 3.0,
            "{name}: take-off at {takeoff}"
        );
        assert!(
            touchdown > g.landing_start_s,
            "{name}: touchdown {touchdown}"
        );
        assert!(
            speed < 0.0 && speed > -0.5,
            "{name}: touchdown speed {speed}"
        );
        assert!(landed > touchdown && landed < touchdown + 3.0, "{name}");
        assert!(disarm >= landed && disarm < landed + 0.01, "{name}");
        assert!(!g.landed_in_air, "{name}");
        // The rotors never stopped while airborne (the ESC threshold is 1007.9 µs) and the
        // collective thrust stayed well above the detector's thresholds.
        assert!(
            g.min_airborne_pulse_us > 1050.0,
            "{name}: {}",
            g.min_airborne_pulse_us
        );
        assert!(g.min_airborne_thrust_fraction > 0.5, "{name}");
        assert_eq!(g.max_pulse_after_disarm_us, 1000.0, "{name}");
        assert!(
            g.final_height_m.abs() < 0.02,
            "{name}: {}",
            g.final_height_m
        );
        // ground.csv: t, z, gear height, land state, armed, thrust/hover.
        let mut flew_high = false;
        for r in &rows {
            flew_high |= r[2] > 0.9;
            if r[3] >= 3.0 {
                assert!(
                    r[2] < 0.02,
                    "{name}: Landed at t = {} with the gear {} m up",
                    r[0],
                    r[2]
                );
            }
            if r[0] < disarm - 1e-9 {
                assert_eq!(r[4], 1.0, "{name}: disarmed early at {}", r[0]);
            } else {
                assert_eq!(r[4], 0.0, "{name}: armed after the disarm at {}", r[0]);
                assert!(r[2] < 0.02, "{name}: disarmed in the air at {}", r[0]);
            }
        }
        assert!(flew_high, "{name}: never climbed the 1 m");
    }
}

//! The ground (`sim::ground`): the landing gear of every robot, resting with the motors off, a
//! drop from 0.2 m, friction on a slope, the simulator's step.

use aerovdc_model::urdf::collision::base_collisions;
use aerovdc_model::{rotation_zyx, Model};
use aerovdc_sim::ground::{arm_lowest_z, ARM_CLEARANCE};
use aerovdc_sim::ReferenceRobot;
use aerovdc_sim::{GearSource, Ground, Plant, PlantConfig, PlantInput, PlantState, Simulator};

const NJ: usize = 10;
const ND: usize = 16;
type Sim2 = Simulator<ReferenceRobot<NJ, ND>, NJ, ND>;

fn model(name: &str) -> (Model, String) {
    let path = format!("{}/../../robots/{name}.urdf", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    (aerovdc_model::parse_model(&text, &path).unwrap(), text)
}

fn octo() -> Model {
    model("thesis_sim_octo_arm2").0
}

/// The octocopter with its arm hanging (q = 0) on the default gear, `height` above resting,
/// motors off.
fn on_ground(ground: Ground, height: f64) -> (Sim2, PlantState<NJ, ND>) {
    let m = octo();
    let z = ground.resting_height(m.total_mass()) + height;
    let cfg = PlantConfig {
        ground: Some(ground),
        ..PlantConfig::default()
    };
    let robot = ReferenceRobot::<NJ, ND>::new(m.clone()).unwrap();
    let plant = Plant::new(robot, m, cfg).unwrap();
    let s0 = PlantState::rest([0.0, 0.0, z]);
    (Simulator::new(plant, s0).unwrap(), s0)
}

fn off() -> PlantInput {
    PlantInput::torques(&[], &[])
}

fn total_energy(sim: &Sim2) -> f64 {
    let s = sim.state();
    let e = sim.plant().energy(s).unwrap();
    e.kinetic + e.potential + sim.plant().contact(s).unwrap().spring_energy
}

#[test]
fn every_robot_gets_a_gear_clear_of_its_arm() {
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "urdf") {
            continue;
        }
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        let (m, text) = model(&name);
        let shapes = base_collisions(&text, &m).unwrap();
        let q = vec![0.0; m.n_arm()];
        let g = Ground::for_model(&m, &q, &shapes).unwrap();
        let expected = if name == "rotors_hex_arm2" {
            GearSource::Collision
        } else {
            GearSource::DefaultSkids
        };
        assert_eq!(g.source(), expected, "{name}");
        let gear = g
            .points()
            .iter()
            .map(|p| p[2])
            .fold(f64::INFINITY, f64::min);
        let arm = arm_lowest_z(&m, &q);
        assert!(gear <= arm - ARM_CLEARANCE + 1e-12, "{name}: {gear} {arm}");
        assert!(g.points().len() >= 3, "{name}");
        eprintln!(
            "{name}: {:?} gear {:?}, arm lowest {arm:.3} m, k {:.0} N/m c {:.1} N·s/m",
            g.source(),
            g.points(),
            g.stiffness,
            g.damping
        );
    }
    // rotors_hex_arm2: the 0.1 m box's four bottom corners, lowered under the hanging arm.
    let (m, text) = model("rotors_hex_arm2");
    let g = Ground::for_model(&m, &[0.0, 0.0], &base_collisions(&text, &m).unwrap()).unwrap();
    let mut xy: Vec<[f64; 2]> = g.points().iter().map(|p| [p[0], p[1]]).collect();
    xy.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(
        xy,
        vec![[-0.05, -0.05], [-0.05, 0.05], [0.05, -0.05], [0.05, 0.05]]
    );
}

#[test]
fn resting_with_the_motors_off_is_an_equilibrium() {
    let m = octo();
    let g = Ground::for_model(&m, &[0.0, 0.0], &[]).unwrap();
    let (mut sim, s0) = on_ground(g, 0.0);
    let mut worst_v: f64 = 0.0;
    let mut worst_dz: f64 = 0.0;
    sim.advance(&off(), 3.0, |_, s| {
        worst_v = worst_v.max(s.velocity[..6].iter().fold(0.0f64, |a, v| a.max(v.abs())));
        worst_dz = worst_dz.max((s.position[2] - s0.position[2]).abs());
    })
    .unwrap();
    let s = sim.state();
    let drift = ((s.position[0] - s0.position[0]).powi(2)
        + (s.position[1] - s0.position[1]).powi(2))
    .sqrt();
    eprintln!("rest: xy drift {drift:.2e} m, |dz| ≤ {worst_dz:.2e} m, |v| ≤ {worst_v:.2e}");
    assert!(drift < 1e-4, "drift {drift}");
    assert!(worst_dz < 5e-4, "bounce {worst_dz}");
    assert!(worst_v < 5e-3, "velocity {worst_v}");
    let c = sim.plant().contact(s).unwrap();
    assert_eq!(c.touching, 4);
    let weight = m.total_mass() * aerovdc_model::GRAVITY;
    assert!((c.normal_force - weight).abs() < 1e-3 * weight, "{c:?}");
}

#[test]
fn a_drop_from_20_cm_settles_and_dissipates() {
    let m = octo();
    let g = Ground::for_model(&m, &[0.0, 0.0], &[]).unwrap();
    let (mut sim, _) = on_ground(g, 0.2);
    let rest = g.resting_height(m.total_mass());
    let e0 = total_energy(&sim);
    let mut energy = vec![(0.0, e0)];
    let mut touchdown: Option<(f64, f64)> = None;
    let mut rebound: f64 = 0.0;
    let mut z_min = f64::INFINITY;
    let mut settled_at = None;
    for _ in 0..(4.0 * 340.0) as usize {
        sim.advance(&off(), 1.0 / 340.0, |_, _| {}).unwrap();
        let s = *sim.state();
        let t = sim.time();
        let c = sim.plant().contact(&s).unwrap();
        if touchdown.is_none() && c.touching > 0 {
            touchdown = Some((t, s.velocity[2]));
        }
        if touchdown.is_some() {
            z_min = z_min.min(s.position[2]);
            rebound = rebound.max(s.position[2] - rest);
        }
        let settled = (s.position[2] - rest).abs() < 1e-3 && s.velocity[2].abs() < 1e-3;
        match (settled, settled_at) {
            (true, None) => settled_at = Some(t),
            (false, Some(_)) => settled_at = None,
            _ => {}
        }
        energy.push((t, total_energy(&sim)));
    }
    let (t_td, v_td) = touchdown.unwrap();
    let settled_at = settled_at.expect("settles");
    // Energy never grows (beyond integration error) and the drop's m·g·h is dissipated.
    let mgh = m.total_mass() * aerovdc_model::GRAVITY * 0.2;
    for w in energy.windows(2) {
        assert!(w[1].1 <= w[0].1 + 1e-4 * mgh, "energy grew at {} s", w[1].0);
    }
    let lost = e0 - energy.last().unwrap().1;
    eprintln!(
        "drop: touchdown at {t_td:.3} s at {v_td:.3} m/s, deepest {:.1} mm below rest, \
         rebound {:.1} mm, settled (±1 mm, 1 mm/s) at {settled_at:.3} s, dissipated {lost:.3} J of {mgh:.3}",
        (rest - z_min) * 1e3,
        rebound * 1e3
    );
    assert!((lost - mgh).abs() < 0.05 * mgh);
    assert!(rebound < 0.005, "rebound {rebound}");
    assert!(settled_at - t_td < 1.0, "settle {settled_at}");
}

/// On a slope of `deg` degrees: (displacement along x by `t1`, mean speed from `t1` to `t2`).
fn slide_on_slope(deg: f64, t1: f64, t2: f64) -> (f64, f64) {
    let m = octo();
    let a = deg.to_radians();
    let normal = [-a.sin(), 0.0, a.cos()];
    let g = Ground::for_model(&m, &[0.0, 0.0], &[])
        .unwrap()
        .with_plane([0.0; 3], normal)
        .unwrap();
    let (mut sim, _) = on_ground(g, 0.0);
    // Base aligned with the slope: R·e_z = n for pitch −a, resting along the normal.
    let h = g.resting_height(m.total_mass());
    let mut s0 = PlantState::<NJ, ND>::rest([normal[0] * h, 0.0, normal[2] * h]);
    s0.euler = [0.0, -a, 0.0];
    assert!(
        (rotation_zyx(0.0, -a, 0.0) * nalgebra::Vector3::z() - nalgebra::Vector3::from(normal))
            .norm()
            < 1e-12
    );
    let robot = sim.plant().robot().clone();
    let cfg = *sim.plant().config();
    let plant = Plant::new(robot, m, cfg).unwrap();
    sim = Simulator::new(plant, s0).unwrap();
    let x = |sim: &Sim2| sim.state().position[0];
    // The arm held by a joint PD.
    let run = |sim: &mut Sim2, secs: f64| {
        for _ in 0..(secs * 340.0) as usize {
            let s = sim.state();
            let tau: Vec<f64> = (0..2)
                .map(|i| -2.0 * s.joints[i] - 0.1 * s.velocity[6 + i])
                .collect();
            sim.advance(&PlantInput::torques(&[], &tau), 1.0 / 340.0, |_, _| {})
                .unwrap();
        }
    };
    let x0 = x(&sim);
    run(&mut sim, t1);
    let x1 = x(&sim);
    run(&mut sim, t2 - t1);
    let speed = (x(&sim) - x1).abs() / (t2 - t1);
    ((x1 - x0).abs(), speed)
}

#[test]
fn friction_holds_on_a_gentle_slope_and_lets_go_on_a_steep_one() {
    let (shift, creep) = slide_on_slope(5.0, 1.0, 3.0);
    eprintln!(
        "5° slope: moved {:.2} mm in 1 s, then creeps at {:.2} mm/s",
        shift * 1e3,
        creep * 1e3
    );
    // tan 5° / μ = 0.15: the regularised friction creeps at ≈ 0.15·v_s = 1.5 mm/s.
    assert!(creep < 3e-3, "creep {creep}");
    // tan 35° = 0.70 > μ: it slides (and, on its tall legs, soon tips over).
    let (_, slide) = slide_on_slope(35.0, 0.1, 0.3);
    eprintln!("35° slope: slides at {slide:.3} m/s");
    assert!(slide > 0.2, "slide {slide}");
}

#[test]
fn the_drop_is_the_same_at_half_the_step() {
    let m = octo();
    let g = Ground::for_model(&m, &[0.0, 0.0], &[]).unwrap();
    let mut finals = vec![];
    for step in [
        aerovdc_sim::simulator::DEFAULT_MAX_STEP,
        0.5 * aerovdc_sim::simulator::DEFAULT_MAX_STEP,
    ] {
        let (sim, _) = on_ground(g, 0.2);
        let mut sim = sim.with_max_step(step).unwrap();
        let mut zs = vec![];
        for _ in 0..340 {
            sim.advance(&off(), 1.0 / 340.0, |_, _| {}).unwrap();
            zs.push(sim.state().position[2]);
        }
        finals.push(zs);
    }
    let worst = finals[0]
        .iter()
        .zip(&finals[1])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    eprintln!("drop, step vs half step: max |Δz| {worst:.2e} m");
    assert!(worst < 1e-4, "{worst}");
}

#[test]
fn bad_grounds_are_errors() {
    assert!(Ground::new(&[], 1.0).is_err());
    assert!(Ground::new(&[[0.0; 3]; 9], 1.0).is_err());
    assert!(Ground::new(&[[f64::NAN, 0.0, 0.0]], 1.0).is_err());
    assert!(Ground::new(&[[0.0; 3]], 0.0).is_err());
    let g = Ground::new(&[[0.0; 3]], 1.0).unwrap();
    assert!(g.with_plane([0.0; 3], [0.0; 3]).is_err());
    let mut bad = g;
    bad.slip_speed = 0.0;
    let robot = ReferenceRobot::<NJ, ND>::new(octo()).unwrap();
    let cfg = PlantConfig {
        ground: Some(bad),
        ..PlantConfig::default()
    };
    assert!(Plant::new(robot, octo(), cfg).is_err());
    assert!(Ground::for_model(&octo(), &[0.0], &[]).is_err());
}

//! The multibody plant (`sim::plant`, `sim::simulator`) on the interpreted reference robot:
//! energy conservation of the free plant, hover equilibrium, the held object against an
//! equivalent model, the grasp impact, substeps and error paths.

use aerovdc_core::SimError;
use aerovdc_model::{Inertia, Model};
use aerovdc_sim::ReferenceRobot;
use aerovdc_sim::{BaseDrag, HeldObject, Plant, PlantConfig, PlantInput, PlantState, Simulator};
use nalgebra::{Matrix3, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const NJ: usize = 10;
const ND: usize = 16;
type Sim2 = Plant<ReferenceRobot<NJ, ND>, NJ, ND>;

fn model() -> Model {
    aerovdc_model::load_model(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/thesis_sim_octo_arm2.urdf"
    ))
    .expect("robot loads")
}

fn plant(model: Model, config: PlantConfig) -> Sim2 {
    let robot = ReferenceRobot::<NJ, ND>::new(model.clone()).unwrap();
    Plant::new(robot, model, config).unwrap()
}

fn random_state(rng: &mut StdRng, rotor_speed: f64) -> PlantState<NJ, ND> {
    let mut s = PlantState::<NJ, ND>::rest([0.1, -0.2, 1.0]);
    s.euler = [0.2, -0.3, 1.0];
    for q in s.joints.iter_mut() {
        *q = rng.random_range(-1.0..1.0);
    }
    for (i, v) in s.velocity.iter_mut().enumerate() {
        *v = if i >= 6 + 2 {
            rng.random_range(-rotor_speed..rotor_speed)
        } else {
            rng.random_range(-0.8..0.8)
        };
    }
    s
}

fn zero_input() -> PlantInput {
    PlantInput::torques(&[], &[])
}

#[test]
fn free_plant_conserves_energy() {
    let mut rng = StdRng::seed_from_u64(11);
    // Gravity off, aero off: kinetic energy alone is conserved.
    let cfg = PlantConfig {
        gravity: false,
        rotor_aero: false,
        ..PlantConfig::default()
    };
    let p = plant(model(), cfg);
    let s0 = random_state(&mut rng, 60.0);
    let mut sim = Simulator::new(p, s0).unwrap();
    let e0 = sim.plant().energy(&s0).unwrap().kinetic;
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        sim.advance(&zero_input(), 0.1, |_, _| {}).unwrap();
        let e = sim.plant().energy(sim.state()).unwrap().kinetic;
        worst = worst.max(((e - e0) / e0).abs());
    }
    println!("free plant, gravity off, 2 s at 2 kHz: KE {e0:.6} J, max relative drift {worst:.3e}");
    assert!(worst < 1e-8, "relative KE drift {worst}");

    // Gravity on: kinetic + potential.
    let p = plant(
        model(),
        PlantConfig {
            rotor_aero: false,
            ..PlantConfig::default()
        },
    );
    let mut sim = Simulator::new(p, s0).unwrap();
    let total = |sim: &Simulator<ReferenceRobot<NJ, ND>, NJ, ND>| {
        let e = sim.plant().energy(sim.state()).unwrap();
        e.kinetic + e.potential
    };
    let t0 = total(&sim);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        sim.advance(&zero_input(), 0.1, |_, _| {}).unwrap();
        worst = worst.max((total(&sim) - t0).abs());
    }
    println!("free fall with gravity, 2 s: max |Δ(KE + PE)| = {worst:.3e} J");
    assert!(worst < 1e-6, "energy drift {worst} J");
}

#[test]
fn hover_with_drag_balancing_torques_stays_put() {
    let p = plant(model(), PlantConfig::default());
    let s0 = p.hover_state([0.0, 0.0, 2.0]);
    let m = p.model().clone();
    let mut torques = [0.0; 8];
    for (j, r) in m.rotors.iter().enumerate() {
        let w = s0.velocity[8 + j];
        torques[j] = r.k_drag * w * w.abs();
    }
    let mut sim = Simulator::new(p, s0).unwrap();
    sim.advance(&PlantInput::torques(&torques, &[0.0, 0.0]), 2.0, |_, _| {})
        .unwrap();
    let s = sim.state();
    let dp = (Vector3::from(s.position) - Vector3::from(s0.position)).norm();
    let de = Vector3::from(s.euler).norm();
    let dw = (0..8)
        .map(|j| (s.velocity[8 + j] - s0.velocity[8 + j]).abs())
        .fold(0.0, f64::max);
    println!("hover 2 s: |Δp| = {dp:.2e} m, |ΔE| = {de:.2e} rad, max |Δω_rotor| = {dw:.2e} rad/s");
    assert!(dp < 1e-9 && de < 1e-9 && dw < 1e-9);
}

#[test]
fn held_object_equals_a_model_with_that_mass_at_the_end_effector() {
    // A point mass, and a 6 cm ball (inertia 2/5·m·r² about every axis).
    for radius in [0.0, 0.06] {
        held_object_equals_the_model_with_it(HeldObject { mass: 0.5, radius });
    }
}

fn held_object_equals_the_model_with_it(object: HeldObject) {
    let base = model();
    let mut heavy = base.clone();
    heavy.end_effector.object = Inertia {
        mass: object.mass,
        com: Vector3::zeros(),
        inertia_com: Matrix3::identity() * object.inertia(),
    };
    let mut rng = StdRng::seed_from_u64(5);
    for gravity in [true, false] {
        let cfg = PlantConfig {
            gravity,
            base_drag: BaseDrag {
                linear: [0.3, 0.2, 0.4],
                quadratic: [0.05, 0.05, 0.1],
                angular: [0.01, 0.02, 0.03],
            },
            ..PlantConfig::default()
        };
        let mut with_object = plant(base.clone(), cfg);
        let reference = plant(heavy.clone(), cfg);
        for _ in 0..5 {
            let mut s = random_state(&mut rng, 600.0);
            let input =
                PlantInput::torques(&[0.2, -0.1, 0.3, 0.0, 0.1, -0.2, 0.05, 0.0], &[0.4, -0.3]);
            with_object.release();
            with_object.grasp(&mut s, object).unwrap();
            let a = with_object.accelerations(&s, &input).unwrap();
            let b = reference.accelerations(&s, &input).unwrap();
            let err = (a - b).amax() / b.amax().max(1.0);
            assert!(err < 1e-10, "{object:?} gravity {gravity}: {err}");
            let ea = with_object.energy(&s).unwrap();
            let eb = reference.energy(&s).unwrap();
            assert!((ea.kinetic - eb.kinetic).abs() < 1e-9 * eb.kinetic.abs().max(1.0));
            assert!((ea.potential - eb.potential).abs() < 1e-9 * eb.potential.abs().max(1.0));
        }
    }
}

#[test]
fn grasp_is_an_inelastic_impact_conserving_momentum() {
    let mut rng = StdRng::seed_from_u64(8);
    let mut p = plant(model(), PlantConfig::default());
    let mut s = random_state(&mut rng, 400.0);
    let before = p.mass_matrix(&s) * nalgebra::SVector::<f64, ND>::from(s.velocity);
    let ke0 = p.energy(&s).unwrap().kinetic;
    p.grasp(&mut s, HeldObject::point(0.5)).unwrap();
    let after = p.mass_matrix(&s) * nalgebra::SVector::<f64, ND>::from(s.velocity);
    assert!((after - before).amax() < 1e-9 * before.amax());
    // An inelastic impact loses kinetic energy.
    assert!(p.energy(&s).unwrap().kinetic <= ke0);
    assert_eq!(p.held().map(|h| h.mass), Some(0.5));
}

#[test]
fn simulator_substeps_and_grasp_timing() {
    let p = plant(model(), PlantConfig::default());
    let s0 = p.hover_state([0.0; 3]);
    let mut sim = Simulator::new(p, s0).unwrap();
    sim.schedule_grasp(0.0042, HeldObject::point(0.5)).unwrap();
    let mut times = vec![];
    let dt = 1.0 / 340.0;
    sim.advance(&zero_input(), dt, |t, _| times.push(t))
        .unwrap();
    assert_eq!(times.len(), 6, "340 Hz period in substeps ≤ 0.5 ms");
    assert!((times[5] - dt).abs() < 1e-15);
    assert!(sim.plant().held().is_none());
    sim.advance(&zero_input(), dt, |_, _| {}).unwrap();
    assert_eq!(sim.plant().held().map(|h| h.mass), Some(0.5));
    assert!((sim.time() - 2.0 * dt).abs() < 1e-15);
}

#[test]
fn errors_not_panics() {
    let p = plant(model(), PlantConfig::default());
    let s0 = p.hover_state([0.0; 3]);
    // Non-finite input.
    let bad = PlantInput::torques(&[f64::NAN], &[]);
    assert!(matches!(
        p.rk4_step(&s0, &bad, 1e-3),
        Err(SimError::NonFinite(_))
    ));
    let bad = PlantInput::pwm(&[f64::INFINITY], &[]);
    assert!(p.rk4_step(&s0, &bad, 1e-3).is_err());
    // Gimbal lock.
    let mut s = s0;
    s.euler[1] = std::f64::consts::FRAC_PI_2;
    assert!(matches!(
        p.derivative(&s, &zero_input()),
        Err(SimError::GimbalLock(_))
    ));
    // Non-finite state, bad step.
    let mut s = s0;
    s.velocity[3] = f64::NAN;
    assert!(p.derivative(&s, &zero_input()).is_err());
    assert!(matches!(
        p.rk4_step(&s0, &zero_input(), 0.0),
        Err(SimError::BadStep(_))
    ));
    // Wrong sizes.
    let robot = ReferenceRobot::<NJ, ND>::new(model()).unwrap();
    let other = aerovdc_model::load_model(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/thesis_octo_arm3.urdf"
    ))
    .unwrap();
    assert!(matches!(
        Plant::new(robot, other, PlantConfig::default()),
        Err(SimError::DimensionMismatch { .. })
    ));
    // Bad configuration.
    let robot = ReferenceRobot::<NJ, ND>::new(model()).unwrap();
    let mut cfg = PlantConfig::default();
    cfg.base_drag.linear[0] = -1.0;
    assert!(matches!(
        Plant::new(robot, model(), cfg),
        Err(SimError::BadConfig(_))
    ));
}

//! The `Robot` trait: every generated robot against the interpreted `ReferenceRobot` through
//! the same generic code, including forward dynamics with aerodynamics.

mod common;
use common::rel;

use aerovdc::robots;
use aerovdc_sim::{reference, ReferenceRobot, Robot};
use nalgebra::SVector;
use rand::{Rng, SeedableRng};

fn worst<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| rel(*x, *y))
        .fold(0.0, f64::max)
}

/// Generic over the trait: the controller and the plant are written this way.
fn compare<const NJ: usize, const ND: usize>(generated: &impl Robot<NJ, ND>, module: &str) {
    let model = robots::robot(module).unwrap().model().unwrap();
    let reference = ReferenceRobot::<NJ, ND>::new(model.clone()).unwrap();
    assert_eq!(generated.name(), reference.name());
    let n = model.n_arm();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut err: f64 = 0.0;
    for _ in 0..200 {
        let euler = [
            rng.random_range(-1.2..1.2),
            rng.random_range(-1.2..1.2),
            rng.random_range(-3.0..3.0),
        ];
        let q: [f64; NJ] = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
        let v: [f64; ND] = std::array::from_fn(|k| {
            rng.random_range(-1.0..1.0) * if k >= 6 + n { 600.0 } else { 2.0 }
        });
        let a: [f64; ND] = std::array::from_fn(|_| rng.random_range(-5.0..5.0));
        err = err.max(worst(
            &generated.inverse_dynamics(&euler, &q, &v, &a),
            &reference.inverse_dynamics(&euler, &q, &v, &a),
        ));
        err = err.max(worst(
            &generated.bias_forces(&euler, &q, &v),
            &reference.bias_forces(&euler, &q, &v),
        ));
        err = err.max(worst(
            &generated.rotor_aero_forces(&q, &v),
            &reference.rotor_aero_forces(&q, &v),
        ));
        let (mg, mr) = (generated.mass_matrix(&q), reference.mass_matrix(&q));
        err = err.max(
            mg.iter()
                .zip(mr.iter())
                .map(|(x, y)| rel(*x, *y))
                .fold(0.0, f64::max),
        );
        // The generated solve (forward_dynamics kernel: sparse LᵀDL) against the dense Cholesky
        // of the generated 𝓜, on rhs = 𝓜·a: relative 1e-12.
        let rhs = mg * SVector::<f64, ND>::from(a);
        let sparse = generated.solve_mass(&q, &rhs).unwrap();
        let dense = aerovdc_sim::dense_solve_mass(generated, &q, &rhs).unwrap();
        err = err.max(worst(&sparse, &dense));
        // The held object's Jacobians (the generated end_effector kernel) against the reference.
        let (r_ee, j, jd) = generated.end_effector_jacobians(&euler, &q, &v).unwrap();
        let st = aerovdc_sim::State {
            base_position: nalgebra::Vector3::zeros(),
            base_euler: nalgebra::Vector3::from(euler),
            joint_positions: nalgebra::DVector::from_column_slice(&q),
            velocity: nalgebra::DVector::from_column_slice(&v),
        };
        let k = reference::object_index(&model);
        let jr = reference::generalized_jacobian(&model, &st.joint_positions);
        let jdr = reference::generalized_jacobian_dot(&model, &st.joint_positions, &st.velocity);
        let rr = reference::poses_in_inertial(&model, &st)[k].rotation;
        for (a, b) in r_ee.iter().zip(rr.iter()) {
            err = err.max(rel(*a, *b));
        }
        for r in 0..6 {
            for c in 0..ND {
                err = err.max(rel(j[(r, c)], jr[(6 * k + r, c)]));
                err = err.max(rel(jd[(r, c)], jdr[(6 * k + r, c)]));
            }
        }
        let force = SVector::<f64, ND>::from_fn(|k, _| {
            rng.random_range(-10.0..10.0) * if k < 6 { 5.0 } else { 0.1 }
        });
        let fg = generated
            .forward_dynamics(&euler, &q, &v, &force, true)
            .unwrap();
        let fr = reference
            .forward_dynamics(&euler, &q, &v, &force, true)
            .unwrap();
        err = err.max(worst(&fg, &fr) * 1e-3); // through a solve: compare at 1e-9
                                               // forward(inverse(a)) = a through the generated robot.
        let tau = generated.inverse_dynamics(&euler, &q, &v, &a);
        let back = generated
            .forward_dynamics(&euler, &q, &v, &tau, false)
            .unwrap();
        assert!(
            worst(&back, &SVector::from(a)) < 1e-8,
            "{module}: forward(inverse(a)) ≠ a"
        );
    }
    println!("{module}: worst {err:.2e}");
    assert!(err < 1e-12, "{module}: {err:e}");
}

#[test]
fn generated_robots_match_the_reference_through_the_trait() {
    compare(&robots::thesis_sim_octo_arm2::Robot, "thesis_sim_octo_arm2");
    compare(&robots::thesis_octo_arm3::Robot, "thesis_octo_arm3");
    compare(&robots::quad_arm6::Robot, "quad_arm6");
    compare(&robots::rotors_hex_arm2::Robot, "rotors_hex_arm2");
    compare(&robots::hex_arm6::Robot, "hex_arm6");
    compare(&robots::x8_arm3::Robot, "x8_arm3");
    // A robot added to robots/ must be added above.
    assert_eq!(
        robots::ALL.len(),
        6,
        "update this test for the new robot(s): {:?}",
        robots::ALL
    );
}

/// The plant's accelerations with a held object (a point mass, and a 6 cm ball): the generated
/// path (`forward_dynamics_held`, 𝓜 + UᵀU in one sparse LᵀDL, the object's Jacobians from
/// `end_effector`) against the dense one (`dense_mass_solve`: 𝓜' by the interpreted
/// kinematics, dense Cholesky), on random states.
fn held_object<R: Robot<NJ, ND> + Default, const NJ: usize, const ND: usize>(module: &str) {
    for radius in [0.0, 0.06] {
        held_object_of::<R, NJ, ND>(module, aerovdc_sim::HeldObject { mass: 0.5, radius });
    }
}

fn held_object_of<R: Robot<NJ, ND> + Default, const NJ: usize, const ND: usize>(
    module: &str,
    object: aerovdc_sim::HeldObject,
) {
    use aerovdc_sim::{Plant, PlantConfig, PlantInput};
    let model = robots::robot(module).unwrap().model().unwrap();
    let n = model.n_arm();
    let plant = |dense: bool| {
        let cfg = PlantConfig {
            dense_mass_solve: dense,
            ..PlantConfig::default()
        };
        let mut p = Plant::new(R::default(), model.clone(), cfg).unwrap();
        let mut s = p.hover_state([0.0; 3]);
        p.grasp(&mut s, object).unwrap();
        p
    };
    let (fast, dense) = (plant(false), plant(true));
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let mut err: f64 = 0.0;
    for _ in 0..50 {
        let mut s = fast.hover_state([0.0; 3]);
        s.euler = [
            rng.random_range(-0.8..0.8),
            rng.random_range(-0.8..0.8),
            1.0,
        ];
        for (k, q) in s.joints.iter_mut().enumerate() {
            *q = rng.random_range(if k < n { -1.5..1.5 } else { -3.0..3.0 });
        }
        for k in 0..6 + n {
            s.velocity[k] = rng.random_range(-1.0..1.0);
        }
        let tau: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let rotors: Vec<f64> = (0..model.n_rotors())
            .map(|_| rng.random_range(-0.05..0.05))
            .collect();
        let input = PlantInput::torques(&rotors, &tau);
        let a = fast.accelerations(&s, &input).unwrap();
        let b = dense.accelerations(&s, &input).unwrap();
        err = err.max(worst(&a, &b));
    }
    println!("{module} held {object:?}: worst {err:.2e}");
    assert!(err < 1e-10, "{module} {object:?}: {err:e}");
}

#[test]
fn held_object_generated_path_matches_dense() {
    use robots::{thesis_octo_arm3 as a3, thesis_sim_octo_arm2 as a2};
    held_object::<a2::Robot, { a2::N_JOINTS }, { a2::N_DOF }>("thesis_sim_octo_arm2");
    held_object::<a3::Robot, { a3::N_JOINTS }, { a3::N_DOF }>("thesis_octo_arm3");
}

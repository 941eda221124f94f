//! Each structure rule of the dynamics kernels against the plain construction it replaces, in
//! the same DAG, on pseudo-random inputs, to 1e-12: the CRBA `mass_matrix` against one RNEA per
//! column, and `rnea_split` (rotors split into a welded constant part and a spin moment) against
//! `rnea` with every rotor a body. The models are the built-in robots with one feature changed,
//! so that each rule and each fallback is taken.

use super::chain::inputs;
use super::crba;
use super::dynamics::mass_matrix_by_columns;
use super::inverse_dynamics::{base_spatial, rnea, rnea_split};
use super::rotor_split::split;
use crate::model::{JointKind, Model, Pose};
use crate::sym::{constant, eval, op_counts, reset, var, Expr, Var};
use nalgebra::{Matrix3, Vector3};

fn robot(name: &str) -> Model {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots");
    crate::load_model(format!("{dir}/{name}.urdf")).unwrap()
}

/// A deterministic pseudo-random input: positions in ±3 rad, base rates in ±2, rotor speeds
/// and accelerations in the hundreds and thousands (as in the parity tests).
fn value(model: &Model, seed: u64) -> impl Fn(&Var) -> f64 + '_ {
    move |v: &Var| {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add((v.index as u64).wrapping_mul(1442695040888963407))
            .wrapping_add((v.group.len() as u64).wrapping_mul(0x9E3779B97F4A7C15));
        x ^= x >> 29;
        x = x.wrapping_mul(0xBF58476D1CE4E5B9);
        x ^= x >> 32;
        let u = (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
        let rotor = v.index >= 6 + model.n_arm();
        match v.group.as_str() {
            inputs::V if rotor => 800.0 * u,
            inputs::A if rotor => 2000.0 * u,
            inputs::Q | inputs::EULER => 3.0 * u,
            _ => 2.0 * u,
        }
    }
}

fn worst(model: &Model, a: &[Expr], b: &[Expr]) -> f64 {
    let mut w: f64 = 0.0;
    for seed in 1..=20 {
        let f = value(model, seed);
        let (x, y) = (eval(a, &f), eval(b, &f));
        for (p, q) in x.iter().zip(&y) {
            w = w.max((p - q).abs() / q.abs().max(1.0));
        }
    }
    w
}

/// Checks both rules on `model`; returns (CRBA ops, by-columns ops).
fn check(model: &Model) -> (usize, usize) {
    reset();
    let crba = crba::mass_matrix(model).all_outputs();
    let columns = mass_matrix_by_columns(model).all_outputs();
    let w = worst(model, &crba, &columns);
    assert!(w < 1e-12, "{} mass matrix: {w:e}", model.name);
    let v = || base_spatial(inputs::V);
    let qd = |c: usize| var(inputs::V, c);
    let qdd = |c: usize| var(inputs::A, c);
    let zero = |_: usize| constant(0.0);
    let fast = rnea_split(model, v(), base_spatial(inputs::A), &qd, &qdd, true);
    let plain = rnea(model, v(), base_spatial(inputs::A), &qd, &qdd, true);
    let w = worst(model, &fast, &plain);
    assert!(w < 1e-12, "{} inverse dynamics: {w:e}", model.name);
    let fast = rnea_split(
        model,
        v(),
        super::spatial::Spatial::zero(),
        &qd,
        &zero,
        true,
    );
    let plain = rnea(
        model,
        v(),
        super::spatial::Spatial::zero(),
        &qd,
        &zero,
        true,
    );
    let w = worst(model, &fast, &plain);
    assert!(w < 1e-12, "{} bias forces: {w:e}", model.name);
    (op_counts(&crba).total(), op_counts(&columns).total())
}

#[test]
fn built_in_robots_take_the_split_and_match() {
    for name in ["thesis_sim_octo_arm2", "x8_arm3", "quad_arm6"] {
        let model = robot(name);
        assert!((0..model.n_rotors()).all(|j| split(&model, j).is_some()));
        let (crba, columns) = check(&model);
        assert!(
            crba * 3 < columns,
            "{name}: CRBA {crba} ops, columns {columns}"
        );
    }
}

/// An axisymmetric rotor (a disc): Δ vanishes and its angle drops out of everything.
#[test]
fn axisymmetric_rotors() {
    let mut model = robot("thesis_sim_octo_arm2");
    for r in &mut model.rotors {
        let i = &mut r.body.inertia.inertia_com;
        i[(0, 0)] = i[(1, 1)];
    }
    let r = split(&model, 0).unwrap();
    assert_eq!((r.d, r.e), (0.0, 0.0));
    check(&model);
    reset();
    let m = crba::mass_matrix(&model).all_outputs();
    let rotor_angle = var(inputs::Q, model.n_arm());
    assert!(
        !crate::sym::schedule(&m).iter().any(|&e| crate::sym::node(e)
            == crate::sym::Node::Sin(rotor_angle)
            || crate::sym::node(e) == crate::sym::Node::Cos(rotor_angle))
    );
}

/// Rotor inertias with a product of inertia in the blade plane (e ≠ 0), axes −z and x, and a
/// rotated joint frame: still split, still exact.
#[test]
fn rotated_rotor_frames_and_axes() {
    let mut model = robot("thesis_sim_octo_arm2");
    model.rotors[0].body.inertia.inertia_com[(0, 1)] = 3e-5;
    model.rotors[0].body.inertia.inertia_com[(1, 0)] = 3e-5;
    model.rotors[1].joint.axis = Vector3::new(0.0, 0.0, -1.0);
    model.rotors[2].joint.axis = Vector3::new(1.0, 0.0, 0.0);
    model.rotors[2].body.inertia.com = Vector3::new(0.01, 0.0, 0.0);
    model.rotors[3].joint.origin = Pose::from_xyz_rpy([0.3, -0.2, 0.05], [0.3, -0.2, 0.7]);
    model.rotors[4].joint.origin =
        Pose::from_xyz_rpy([0.3, 0.2, 0.05], [std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
    assert!((0..5).all(|j| split(&model, j).is_some()));
    check(&model);
}

/// Rotors that do not qualify stay bodies of the general recursion: a tilted axis, a centre of
/// mass off the axis, an axis that is not principal.
#[test]
fn rotors_that_do_not_split() {
    let mut model = robot("thesis_sim_octo_arm2");
    model.rotors[0].joint.axis = Vector3::new(0.1, 0.0, 1.0).normalize();
    model.rotors[1].body.inertia.com = Vector3::new(0.01, 0.0, 0.0);
    model.rotors[2].body.inertia.inertia_com[(0, 2)] = 2e-5;
    model.rotors[2].body.inertia.inertia_com[(2, 0)] = 2e-5;
    for j in 0..3 {
        assert!(split(&model, j).is_none(), "rotor {j}");
    }
    assert!(split(&model, 3).is_some());
    check(&model);
}

/// Arm joints about tilted axes, rotated origins and a prismatic joint: the general rotation
/// of the composite inertia.
#[test]
fn tilted_and_prismatic_arm_joints() {
    let mut model = robot("thesis_octo_arm3");
    model.arm[0].joint.axis = Vector3::new(0.2, -0.3, 1.0).normalize();
    model.arm[1].joint.origin = Pose::from_xyz_rpy([0.05, 0.02, -0.1], [0.4, 0.1, -0.3]);
    model.arm[2].joint.kind = JointKind::Prismatic;
    model.arm[2].joint.axis = Vector3::new(0.0, 0.6, -0.8);
    model.arm[1].body.inertia.inertia_com +=
        Matrix3::new(0.0, 1e-4, 2e-4, 1e-4, 0.0, -1e-4, 2e-4, -1e-4, 0.0);
    model.end_effector.object.mass = 0.3;
    model.end_effector.object.com = Vector3::new(0.01, 0.02, -0.03);
    check(&model);
}

/// A rotor-only robot (no arm) and a robot with a massive object on the end effector.
#[test]
fn no_arm_and_heavy_object() {
    let mut model = robot("x8_arm3");
    model.end_effector.object.mass = 0.5;
    model.end_effector.object.inertia_com = Matrix3::from_diagonal(&Vector3::new(1e-3, 2e-3, 3e-3));
    check(&model);
    let mut bare = robot("x8_arm3");
    bare.end_effector.pose = bare.arm[0].joint.origin;
    bare.end_effector.link = bare.base.link.clone();
    bare.arm.clear();
    bare.end_effector.object.mass = 0.2;
    check(&bare);
}

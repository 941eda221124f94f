//! The compiler's symbolic kernels, evaluated by the DAG interpreter (before any code is
//! emitted), against the interpreted reference on random states of every robot.

use aerovdc::codegen::kernels::build_kernels;
use aerovdc::codegen::sym::{eval, Var};
use aerovdc::codegen::{load_model, Model};
use aerovdc::runtime::reference;
use aerovdc::runtime::State;
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};

fn robots() -> Vec<Model> {
    let mut paths: Vec<_> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/robots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .collect();
    paths.sort();
    paths.iter().map(|p| load_model(p).unwrap()).collect()
}

/// A random state: attitude within ±1.2 rad, rotors at hundreds of rad/s.
pub fn random_state(model: &Model, rng: &mut impl Rng) -> (State, DVector<f64>) {
    let n = model.n_arm();
    let mut s = State::rest(model);
    s.base_position = Vector3::from_fn(|_, _| rng.random_range(-2.0..2.0));
    s.base_euler = Vector3::new(
        rng.random_range(-1.2..1.2),
        rng.random_range(-1.2..1.2),
        rng.random_range(-3.1..3.1),
    );
    for j in 0..s.joint_positions.len() {
        s.joint_positions[j] = rng.random_range(-3.0..3.0);
    }
    let mut a = DVector::zeros(model.n_dof());
    for k in 0..model.n_dof() {
        let rotor = k >= 6 + n;
        let (v, acc) = if rotor { (800.0, 2000.0) } else { (2.0, 5.0) };
        s.velocity[k] = rng.random_range(-v..v);
        a[k] = rng.random_range(-acc..acc);
    }
    (s, a)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

#[test]
fn inverse_dynamics_dag_matches_reference() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(42);
    for model in robots() {
        let kernels = build_kernels(&model);
        let id = kernels
            .iter()
            .find(|k| k.name == "inverse_dynamics")
            .unwrap();
        let outputs = id.all_outputs();
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            let (s, a) = random_state(&model, &mut rng);
            let value = |v: &Var| match v.group.as_str() {
                "euler" => s.base_euler[v.index],
                "q" => s.joint_positions[v.index],
                "v" => s.velocity[v.index],
                "a" => a[v.index],
                g => panic!("unexpected input {g}"),
            };
            let got = eval(&outputs, &value);
            let want = reference::inverse_dynamics(&model, &s, &a, false);
            for k in 0..model.n_dof() {
                worst = worst.max(rel(got[k], want[k]));
            }
        }
        println!(
            "{}: {} ops, worst {worst:.2e}",
            model.name,
            aerovdc::codegen::sym::op_counts(&outputs)
        );
        assert!(worst < 1e-12, "{}: {worst:e}", model.name);
    }
}

//! Helpers shared by the parity tests: the built-in robots, random states, error metrics.
#![allow(dead_code)]

use aerovdc_model::{load_model, Model};
use aerovdc_sim::State;
use nalgebra::{DVector, Vector3};
use rand::Rng;
use std::process::{Command, Output};

/// Runs the `aerovdc` binary in the package root.
pub fn aerovdc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerovdc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run aerovdc")
}

/// Output bytes as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Every `robots/*.urdf`, sorted by file name.
pub fn robots() -> Vec<Model> {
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

/// |a − b| / max(1, |b|).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// The worst [`rel`] over two equally long vectors.
pub fn worst(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    got.iter()
        .zip(want)
        .map(|(g, w)| rel(*g, *w))
        .fold(0.0, f64::max)
}

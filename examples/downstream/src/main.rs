//! A downstream crate of aerovdc: its own URDF, its kernels generated twice — by its `build.rs`
//! (the build API) and by the `robot!` macro — and checked against the interpreted reference.
//!
//! Then it flies a controller of its own, [`controller::GeometricComputedTorque`] (geometric
//! SO(3) attitude, altitude, computed-torque arm on the generated kernels), through aerovdc's
//! public controller interface in aerovdc's simulator ([`flight`]).
//!
//! Run: `cargo run --release` in this folder. It prints the largest relative difference of the
//! generated inverse dynamics from the reference over 1000 random states and exits non-zero
//! above 1e-12, then the largest tracking errors of the flight and exits non-zero above 5 cm of
//! altitude, 0.05 rad of attitude or 0.05 of any joint (rad, m for the slide).

use aerovdc_sim::reference::inverse_dynamics;
use aerovdc_sim::State;
use nalgebra::{DVector, Vector3};

mod controller;
mod flight;

// The module `build.rs` wrote.
aerovdc_math::include_robot!(quad_pick);

/// The same robot through the proc macro.
mod quad_pick_macro {
    aerovdc_macros::robot!("urdf/quad_pick.urdf");
}

/// A small deterministic generator (xorshift), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        2.0 * ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
}

fn main() {
    let model =
        aerovdc_model::load_model(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/quad_pick.urdf"))
            .expect("the example's URDF loads");
    use quad_pick::{N_ARM, N_DOF, N_JOINTS, N_ROTORS};
    assert_eq!((N_ARM, N_ROTORS), (model.n_arm(), model.n_rotors()));
    println!(
        "{}: n = {N_ARM} arm joints, m = {N_ROTORS} rotors, N_d = {N_DOF}; joints {:?}",
        quad_pick::NAME,
        quad_pick::JOINT_NAMES
    );
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut worst = 0.0_f64;
    for _ in 0..1000 {
        let euler = [0.5 * rng.next(), 0.5 * rng.next(), 3.0 * rng.next()];
        let q: [f64; N_JOINTS] = std::array::from_fn(|_| rng.next());
        let v: [f64; N_DOF] = std::array::from_fn(|i| {
            if i >= 6 + N_ARM {
                600.0 * rng.next()
            } else {
                rng.next()
            }
        });
        let a: [f64; N_DOF] = std::array::from_fn(|_| 2.0 * rng.next());
        let (mut tau, mut tau_macro) = ([0.0; N_DOF], [0.0; N_DOF]);
        quad_pick::inverse_dynamics(&euler, &q, &v, &a, &mut tau);
        quad_pick_macro::inverse_dynamics(&euler, &q, &v, &a, &mut tau_macro);
        assert_eq!(tau, tau_macro, "build.rs and robot! generate the same code");
        let state = State {
            base_position: Vector3::zeros(),
            base_euler: Vector3::from(euler),
            joint_positions: DVector::from_column_slice(&q),
            velocity: DVector::from_column_slice(&v),
        };
        let reference = inverse_dynamics(&model, &state, &DVector::from_column_slice(&a), false);
        let scale = reference.amax().max(1.0);
        let diff = (DVector::from_column_slice(&tau) - &reference).amax() / scale;
        worst = worst.max(diff);
    }
    println!("inverse dynamics, generated vs reference, 1000 random states: max relative difference {worst:.2e}");
    if worst.is_nan() || worst > 1e-12 {
        eprintln!("FAIL: above 1e-12");
        std::process::exit(1);
    }
    println!("OK (≤ 1e-12)");

    let e = match flight::fly(&model) {
        Ok(e) => e,
        Err(err) => {
            eprintln!("FAIL: the flight stopped: {err}");
            std::process::exit(1);
        }
    };
    println!(
        "flight (geometric-computed-torque, {:.1} s): max |altitude error| {:.4} m, attitude {:.4} rad, joints {:.4?}",
        e.flown_s, e.altitude_m, e.attitude_rad, e.joints
    );
    let worst_joint = e.joints.iter().fold(0.0_f64, |a, &b| a.max(b));
    if !(e.altitude_m < 0.05 && e.attitude_rad < 0.05 && worst_joint < 0.05) {
        eprintln!("FAIL: above 5 cm altitude, 0.05 rad attitude or 0.05 joint error");
        std::process::exit(1);
    }
    println!("OK (altitude < 0.05 m, attitude < 0.05 rad, joints < 0.05)");
}

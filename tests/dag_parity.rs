//! The compiler's symbolic kernels, evaluated by the DAG interpreter (before any code is
//! emitted), against the interpreted reference on random states of every robot: through the
//! kernels' reference twins (`aerovdc_sim::twins`, shared with `tests/generated_parity.rs`), plus
//! a finite-difference check of 𝒥̇ and the Euler-rate matrices near the pitch singularity.

mod common;
use common::{random_state, robots, worst};

use aerovdc::codegen::kernel::Kernel;
use aerovdc::codegen::kernels::build_kernels;
use aerovdc::codegen::sym::{eval, op_counts, Var};
use aerovdc_sim::reference;
use aerovdc_sim::twins;
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};

/// Evaluates `kernel`'s outputs on flat inputs (in argument order) with the DAG interpreter.
fn eval_kernel(kernel: &Kernel, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let value = |v: &Var| {
        let i = kernel.inputs.iter().position(|x| x.name == v.group);
        inputs[i.unwrap_or_else(|| panic!("unexpected input {}", v.group))][v.index]
    };
    let all = kernel.with_graph(|| eval(&kernel.all_outputs(), &value));
    let mut at = 0;
    kernel
        .outputs
        .iter()
        .map(|o| {
            at += o.exprs.len();
            all[at - o.exprs.len()..at].to_vec()
        })
        .collect()
}

/// Kernel `name`'s DAG against its reference twin (`aerovdc_sim::twins`, which holds the mapping
/// of every input and output to the reference) on 50 random inputs per robot; relative error
/// `|got − want| / max(1, |want|)` below 1e-12.
fn parity(name: &str) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(42);
    for model in robots() {
        let kernels = build_kernels(&model);
        let kernel = kernels.iter().find(|k| k.name == name).unwrap();
        let twin = twins::reference_kernel(&model, name).unwrap();
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            let inputs = twins::random_inputs(&model, name, &mut rng);
            let ins: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
            let want = twins::call(&model, name, &twin, &ins).unwrap();
            let got = eval_kernel(kernel, &inputs);
            worst = worst.max(twins::worst_error(&model, name, &ins, &got, &want));
        }
        let ops = kernel.with_graph(|| op_counts(&kernel.all_outputs()));
        println!("{name} {}: {ops}, worst {worst:.2e}", model.name);
        assert!(worst < 1e-12, "{name} {}: {worst:e}", model.name);
    }
}

#[test]
fn inverse_dynamics_dag_matches_reference() {
    parity("inverse_dynamics");
}

#[test]
fn mass_matrix_dag_matches_reference() {
    parity("mass_matrix");
}

/// The sparse LᵀDL solve against the reference 𝓜's dense Cholesky solve (the twin).
#[test]
fn forward_dynamics_dag_matches_reference() {
    parity("forward_dynamics");
}

/// 𝓜 + UᵀU (a held body) by the same sparse LᵀDL against the reference's dense Cholesky.
#[test]
fn forward_dynamics_held_dag_matches_reference() {
    parity("forward_dynamics_held");
}

#[test]
fn bias_forces_dag_matches_reference() {
    parity("bias_forces");
}

#[test]
fn rotor_aero_forces_dag_matches_reference() {
    parity("rotor_aero_forces");
}

#[test]
fn twists_dag_match_reference() {
    parity("twists");
    parity("twists_lumped");
}

#[test]
fn transforms_dag_match_reference() {
    parity("transforms");
}

#[test]
fn allocation_dag_matches_reference() {
    parity("allocation");
}

#[test]
fn end_effector_dag_matches_reference() {
    // Pose, 𝒥 and 𝒥̇ against the twin (reference pose and generalized Jacobian rows of B(n+1)
    // and of its derivative); besides, 𝒥 against the reference directly and 𝒥̇ against a
    // central finite difference of the reference 𝒥 along q + q̇·t.
    parity("end_effector");
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for model in robots() {
        let kernels = build_kernels(&model);
        let k = kernels.iter().find(|k| k.name == "end_effector").unwrap();
        let n = model.n_arm();
        let nv = 6 + n;
        let obj = reference::object_index(&model);
        let mut worst_all: f64 = 0.0;
        for _ in 0..50 {
            let (s, _) = random_state(&model, &mut rng);
            let value = |v: &Var| match v.group.as_str() {
                "position" => s.base_position[v.index],
                "euler" => s.base_euler[v.index],
                "q" => s.joint_positions[v.index],
                "v" => s.velocity[v.index],
                g => panic!("{g}"),
            };
            let got = k.with_graph(|| eval(&k.all_outputs(), &value));
            let pose = reference::end_effector_pose(&model, &s);
            let mut want: Vec<f64> = pose.translation.iter().copied().collect();
            want.extend(pose.rotation.transpose().iter().copied());
            let jac_at = |q: &DVector<f64>| {
                let j = reference::generalized_jacobian(&model, q);
                let mut out = vec![0.0; 6 * nv];
                for r in 0..6 {
                    for c in 0..nv {
                        out[r * nv + c] = j[(6 * obj + r, c)];
                    }
                }
                out
            };
            want.extend(jac_at(&s.joint_positions));
            let h = 1e-6;
            let qd = s.velocity.rows(6, s.joint_positions.len()).into_owned();
            let (jp, jm) = (
                jac_at(&(&s.joint_positions + &qd * h)),
                jac_at(&(&s.joint_positions - &qd * h)),
            );
            let fd: Vec<f64> = jp
                .iter()
                .zip(&jm)
                .map(|(p, m)| (p - m) / (2.0 * h))
                .collect();
            let exact = want.len();
            worst_all = worst_all.max(worst(&got[..exact], &want));
            // Finite differences: rotor speeds do not enter 𝒥 (rotor columns are omitted).
            let fd_err = got[exact..]
                .iter()
                .zip(&fd)
                .map(|(g, w)| (g - w).abs() / w.abs().max(1.0))
                .fold(0.0, f64::max);
            assert!(
                fd_err < 1e-6,
                "{}: 𝒥̇ vs finite differences {fd_err:e}",
                model.name
            );
        }
        assert!(worst_all < 1e-12, "{}: {worst_all:e}", model.name);
    }
}

#[test]
fn euler_rates_dag_match_reference() {
    let model = &robots()[0];
    let kernels = build_kernels(model);
    let k = kernels.iter().find(|k| k.name == "euler_rates").unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    for _ in 0..200 {
        let e = Vector3::new(
            rng.random_range(-1.5..1.5),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        );
        let ed = Vector3::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
        );
        let value = |v: &Var| {
            if v.group == "euler" {
                e[v.index]
            } else {
                ed[v.index]
            }
        };
        let got = k.with_graph(|| eval(&k.all_outputs(), &value));
        let g = reference::euler_rate_matrix(&e).transpose();
        let gi = reference::euler_rate_matrix_inverse(&e)
            .unwrap()
            .transpose();
        let gd = reference::euler_rate_matrix_dot(&e, &ed).transpose();
        let want: Vec<f64> = g
            .iter()
            .chain(gi.iter())
            .chain(gd.iter())
            .copied()
            .collect();
        assert!(worst(&got, &want) < 1e-12, "{e:?}: {}", worst(&got, &want));
    }
}

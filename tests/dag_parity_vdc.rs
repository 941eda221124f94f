//! The VDC kernels (required motion, regressor products, required-force recursion, constraint
//! matrices), evaluated by the DAG interpreter, against their reference twins (`aerovdc_sim::twins`
//! over `reference::vdc_terms`) on random controller inputs of every robot; plus consistency
//! checks that tie them to the reference inverse dynamics and to each other.

mod common;
use common::{robots, worst};

use aerovdc::codegen::kernel::Kernel;
use aerovdc::codegen::kernels::build_kernels;
use aerovdc::codegen::sym::{eval, op_counts, Var};
use aerovdc_model::Model;
use aerovdc_model::{Inertia, N_THETA};
use aerovdc_sim::reference::{self, Chain};
use aerovdc_sim::twins;
use aerovdc_sim::State;
use nalgebra::{DVector, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use std::collections::HashMap;

const STATES: usize = 200;
const TOL: f64 = 1e-12;

/// One random controller situation: measured state, 𝒱̇, required 𝒱^(r) and 𝒱̇^(r), estimates,
/// gains, rotor speeds and required net wrenches, over all N_b bodies / N_d entries (the
/// lumped chain reads the leading parts).
#[derive(Clone)]
struct Case {
    s: State,
    a: DVector<f64>,
    vr: DVector<f64>,
    dvr: DVector<f64>,
    theta: Vec<[f64; N_THETA]>,
    gains: Vec<Vector6<f64>>,
    rotor_speed: DVector<f64>,
    f_star: Vec<Vector6<f64>>,
}

fn body_inertias(model: &Model) -> Vec<Inertia> {
    let mut out = vec![model.base.inertia];
    out.extend(model.arm.iter().map(|l| l.body.inertia));
    out.push(model.end_effector.object);
    out.extend(model.rotors.iter().map(|r| r.body.inertia));
    out
}

/// Attitude within ±1.2 rad, rotors at hundreds of rad/s, θ̂ = θ perturbed by ±30 % and
/// offset, required motion = measured motion plus noise.
fn random_case(model: &Model, rng: &mut impl Rng) -> Case {
    let n = model.n_arm();
    let nd = model.n_dof();
    let (s, a) = common::random_state(model, rng);
    let mut vr = DVector::zeros(nd);
    let mut dvr = DVector::zeros(nd);
    for k in 0..nd {
        let rotor = k >= 6 + n;
        let (v, acc) = if rotor { (800.0, 2000.0) } else { (2.0, 5.0) };
        vr[k] = s.velocity[k] + rng.random_range(-0.1 * v..0.1 * v);
        dvr[k] = rng.random_range(-acc..acc);
    }
    let theta = body_inertias(model)
        .iter()
        .map(|b| {
            let t = b.theta();
            std::array::from_fn(|i| {
                t[i] * rng.random_range(0.7..1.3) + rng.random_range(-0.01..0.01)
            })
        })
        .collect();
    let gains = (0..model.n_bodies())
        .map(|_| Vector6::from_fn(|_, _| rng.random_range(0.0..50.0)))
        .collect();
    let rotor_speed = DVector::from_fn(model.n_rotors(), |_, _| rng.random_range(-800.0..800.0));
    let f_star = (0..model.n_bodies())
        .map(|_| Vector6::from_fn(|_, _| rng.random_range(-20.0..20.0)))
        .collect();
    Case {
        s,
        a,
        vr,
        dvr,
        theta,
        gains,
        rotor_speed,
        f_star,
    }
}

fn cases(model: &Model, seed: u64) -> Vec<Case> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..STATES).map(|_| random_case(model, &mut rng)).collect()
}

fn flat6(xs: &[Vector6<f64>]) -> Vec<f64> {
    xs.iter().flat_map(|x| x.iter().copied()).collect()
}

/// Input arrays by name.
type Inputs = HashMap<&'static str, Vec<f64>>;

/// Evaluates every output group of `kernel` (in the current graph) on `inputs`.
fn run(kernel: &Kernel, inputs: &Inputs) -> HashMap<String, Vec<f64>> {
    for i in &kernel.inputs {
        let given = inputs
            .get(i.name.as_str())
            .unwrap_or_else(|| panic!("{}: no input {}", kernel.name, i.name));
        assert_eq!(given.len(), i.len, "{}: length of {}", kernel.name, i.name);
    }
    let value = |v: &Var| inputs[v.group.as_str()][v.index];
    let all = eval(&kernel.all_outputs(), &value);
    let mut out = HashMap::new();
    let mut at = 0;
    for o in &kernel.outputs {
        out.insert(o.name.clone(), all[at..at + o.exprs.len()].to_vec());
        at += o.exprs.len();
    }
    out
}

/// The common kernel inputs of a case for `chain`.
fn inputs(model: &Model, chain: Chain, c: &Case) -> Inputs {
    let nd = chain.n_dof(model);
    let nb = chain.n_bodies(model);
    let mut m = Inputs::new();
    m.insert("euler", c.s.base_euler.iter().copied().collect());
    m.insert("q", c.s.joint_positions.iter().copied().collect());
    m.insert("v", c.s.velocity.as_slice()[..nd].to_vec());
    m.insert("vr", c.vr.as_slice()[..nd].to_vec());
    m.insert("dvr", c.dvr.as_slice()[..nd].to_vec());
    m.insert("theta", c.theta[..nb].iter().flatten().copied().collect());
    m.insert("k", flat6(&c.gains[..nb]));
    m.insert("rotor_speed", c.rotor_speed.iter().copied().collect());
    m.insert("f_star", flat6(&c.f_star[..nb]));
    m
}

/// Builds the robot's kernels, runs `check` (worst relative error of one case) on every case
/// with the DAG of the kernels current, and asserts the tolerance.
fn parity(name: &str, seed: u64, check: &dyn Fn(&Model, &Kernel, &Case) -> f64) {
    for model in robots() {
        let kernels = build_kernels(&model);
        let kernel = kernels
            .iter()
            .find(|k| k.name == name)
            .unwrap_or_else(|| panic!("no kernel {name}"));
        let cs = cases(&model, seed);
        let (worst, ops) = kernel.with_graph(|| {
            let w = cs
                .iter()
                .map(|c| check(&model, kernel, c))
                .fold(0.0, f64::max);
            (w, op_counts(&kernel.all_outputs()))
        });
        println!("{name} {}: {ops}, worst {worst:.2e}", model.name);
        assert!(worst < TOL, "{name} {}: {worst:e}", model.name);
    }
}

/// Per-body measured twists, required twists and required rates with gravity
/// `V̇_α^(r) + [g_α; 0]` (the outputs of the `required_motion` kernels).
type Motion = (Vec<Vector6<f64>>, Vec<Vector6<f64>>, Vec<Vector6<f64>>);

/// The reference's [`Motion`].
fn reference_motion(model: &Model, chain: Chain, c: &Case) -> Motion {
    let nd = chain.n_dof(model);
    let q = &c.s.joint_positions;
    let v = c.s.velocity.rows(0, nd).into_owned();
    let vr = c.vr.rows(0, nd).into_owned();
    let dvr = c.dvr.rows(0, nd).into_owned();
    let g = reference::gravity_in_bodies(model, &c.s);
    let rates = reference::required_twist_rates(model, chain, q, &v, &vr, &dvr)
        .iter()
        .zip(&g)
        .map(|(a, g)| {
            let mut a = *a;
            let lin = a.fixed_rows::<3>(0) + g;
            a.fixed_rows_mut::<3>(0).copy_from(&lin);
            a
        })
        .collect();
    (
        reference::body_twists(model, chain, q, &v),
        reference::body_twists(model, chain, q, &vr),
        rates,
    )
}

/// Kernel `name`'s DAG against its reference twin (`aerovdc_sim::twins`, which maps every input
/// and output to `reference::vdc_terms`) on `STATES` random controller inputs per robot, with
/// the twins' scale-aware metric `|got − want| / max(1, |want|, scale)` (`twins::error_scales`:
/// the size of the cancelling rotor terms of Y·θ̂, Yᵀ·s and of ℬ of the rotor constraints; 1
/// elsewhere).
fn twin_parity(name: &str, seed: u64) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    for model in robots() {
        let kernels = build_kernels(&model);
        let kernel = kernels.iter().find(|k| k.name == name).unwrap();
        let twin = twins::reference_kernel(&model, name).unwrap();
        let mut worst: f64 = 0.0;
        for _ in 0..STATES {
            let x = twins::random_inputs(&model, name, &mut rng);
            let ins: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
            let want = twins::call(&model, name, &twin, &ins).unwrap();
            let value = |v: &Var| {
                let i = kernel
                    .inputs
                    .iter()
                    .position(|x| x.name == v.group)
                    .unwrap();
                x[i][v.index]
            };
            let all = kernel.with_graph(|| eval(&kernel.all_outputs(), &value));
            let mut at = 0;
            let got: Vec<Vec<f64>> = kernel
                .outputs
                .iter()
                .map(|o| {
                    at += o.exprs.len();
                    all[at - o.exprs.len()..at].to_vec()
                })
                .collect();
            worst = worst.max(twins::worst_error(&model, name, &ins, &got, &want));
        }
        let ops = kernel.with_graph(|| op_counts(&kernel.all_outputs()));
        println!("{name} {}: {ops}, worst {worst:.2e}", model.name);
        assert!(worst < TOL, "{name} {}: {worst:e}", model.name);
    }
}

#[test]
fn required_motion_dag_matches_reference() {
    twin_parity("required_motion", 1);
    twin_parity("required_motion_rotors", 1);
}

/// The reference Y·θ̂ and Yᵀ·s of bodies `range` of the full body list.
fn reference_products(
    model: &Model,
    c: &Case,
    range: std::ops::Range<usize>,
) -> (Vec<f64>, Vec<f64>, Inputs) {
    let (v, vr, ar) = reference_motion(model, Chain::Rotors, c);
    let no_g = Vector3::zeros(); // in the rates
    let (mut yt, mut ys) = (Vec::new(), Vec::new());
    for k in range.clone() {
        let omega = v[k].fixed_rows::<3>(3).into_owned();
        yt.extend(reference::regressor_product(&omega, &vr[k], &ar[k], &no_g, &c.theta[k]).iter());
        let s = vr[k] - v[k];
        ys.extend(reference::regressor_transpose_product(&omega, &vr[k], &ar[k], &no_g, &s).iter());
    }
    let mut inp = inputs(model, Chain::Rotors, c);
    inp.insert("v_body", flat6(&v[range.clone()]));
    inp.insert("vr_body", flat6(&vr[range.clone()]));
    inp.insert("ar_body", flat6(&ar[range.clone()]));
    inp.insert("theta", c.theta[range].iter().flatten().copied().collect());
    (yt, ys, inp)
}

#[test]
fn regressor_products_dag_match_reference() {
    twin_parity("regressor_products", 2);
    // Rotor spin (hundreds of rad/s) makes Y's entries differences of terms of size |ω|·|V_r| that
    // cancel (ω_z·w_z − ω·w, say), so the rotors are compared relative to the size of the terms
    // summed, `(|ω|·|V_r| + |V̇_r| + g)·|x|` with x = θ̂ or s, as well as to max(1, |value|)
    // (`twins::error_scales`).
    twin_parity("regressor_products_rotors", 3);
}

#[test]
fn regressor_times_true_theta_is_the_rigid_body_dynamics() {
    // Y·θ with the true θ is M·V̇_r + C(ω)·V_r + G of the conventions (reference rigid_body).
    parity("regressor_products", 4, &|m, k, c| {
        let inertias = body_inertias(m);
        let c2 = Case {
            theta: inertias.iter().map(Inertia::theta).collect(),
            ..c.clone()
        };
        let range = 0..m.n_arm() + 2;
        let (_, _, inp) = reference_products(m, &c2, range.clone());
        let got = run(k, &inp);
        // The rates carry [g_α; 0], so M·(V̇_r + [g; 0]) = M·V̇_r + G.
        let (v, vr, ar) = reference_motion(m, Chain::Rotors, &c2);
        let want: Vec<f64> = range
            .flat_map(|b| {
                let omega = v[b].fixed_rows::<3>(3).into_owned();
                let i = &inertias[b];
                let x = reference::mass_matrix(i) * ar[b]
                    + reference::coriolis_matrix(i, &omega) * vr[b];
                x.iter().copied().collect::<Vec<_>>()
            })
            .collect();
        worst(&got["y_theta"], &want)
    });
}

#[test]
fn required_wrench_dag_matches_reference() {
    twin_parity("required_wrench", 5);
    twin_parity("required_wrench_rotors", 5);
}

#[test]
fn constraint_matrices_dag_match_reference() {
    for name in [
        "constraint_matrices",
        "constraint_matrices_full",
        "constraint_matrices_rotors",
    ] {
        twin_parity(name, 6);
    }
}

/// Evaluates kernel `name` of `kernels` on `inputs`.
fn run_named(kernels: &[Kernel], name: &str, inputs: &Inputs) -> HashMap<String, Vec<f64>> {
    let k = kernels.iter().find(|k| k.name == name).unwrap();
    run(k, inputs)
}

/// The controller's pipeline of kernels: transforms and required motion (with gravity) → Y·θ̂
/// (+ K·s) → backward recursion at the transforms' poses.
/// Returns `[F_B0^(r); τ]`, the constraint matrices' `𝒜·𝒱̇^(r) − ℬ` (all six rows) and the size
/// of the terms of that difference, `Σ_j |𝒜_rj·𝒱̇_j^(r)| + |ℬ_r|`.
fn pipeline(
    kernels: &[Kernel],
    m: &Model,
    chain: Chain,
    c: &Case,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let rotors = chain == Chain::Rotors;
    let sfx = if rotors { "_rotors" } else { "" };
    let mut inp = inputs(m, chain, c);
    let motion = run_named(kernels, &format!("required_motion{sfx}"), &inp);
    let nb = chain.n_bodies(m);
    let split = m.n_arm() + 2;
    let slice = |x: &[f64], r: std::ops::Range<usize>, w: usize| x[w * r.start..w * r.end].to_vec();
    let mut y_theta = Vec::new();
    let mut families = vec![("regressor_products", 0..split)];
    if rotors {
        families.push(("regressor_products_rotors", split..nb));
    }
    for (name, r) in families {
        let mut pi = inp.clone();
        for key in ["v_body", "vr_body", "ar_body"] {
            pi.insert(key, slice(&motion[key], r.clone(), 6));
        }
        pi.insert("theta", slice(&inp["theta"], r.clone(), N_THETA));
        y_theta.extend(run_named(kernels, name, &pi)["y_theta"].clone());
    }
    // F*_α = Y_α·θ̂_α + K_α·(V_α^(r) − V_α) (4.1).
    let f_star: Vec<f64> = (0..6 * nb)
        .map(|i| y_theta[i] + inp["k"][i] * (motion["vr_body"][i] - motion["v_body"][i]))
        .collect();
    inp.insert("f_star", f_star);
    let poses = run_named(kernels, "transforms", &inp)["poses"].clone();
    inp.insert("poses", poses);
    let tau = run_named(kernels, &format!("required_wrench{sfx}"), &inp)["tau"].clone();
    let name = if rotors {
        "constraint_matrices_rotors"
    } else {
        "constraint_matrices_full"
    };
    let con = run_named(kernels, name, &inp);
    let nd = chain.n_dof(m);
    let residual = (0..6)
        .map(|r| {
            (0..nd)
                .map(|j| con["a_con"][r * nd + j] * inp["dvr"][j])
                .sum::<f64>()
                - con["b_con"][r]
        })
        .collect();
    let size = (0..6)
        .map(|r| {
            (0..nd)
                .map(|j| (con["a_con"][r * nd + j] * inp["dvr"][j]).abs())
                .sum::<f64>()
                + con["b_con"][r].abs()
        })
        .collect();
    (tau, residual, size)
}

#[test]
fn constraint_matrices_reproduce_the_required_base_wrench() {
    // 𝒜·𝒱̇^(r) − ℬ = F_B0^(r) of the pipeline, for any θ̂, K, 𝒱^(r), 𝒱̇^(r). The residual is a
    // difference of terms (rotor accelerations of thousands of rad/s² against their
    // compensation in ℬ), so it is compared relative to the size of those terms.
    for model in robots() {
        let kernels = build_kernels(&model);
        let cs = cases(&model, 7);
        for chain in [Chain::Lumped, Chain::Rotors] {
            let worst = kernels[0].with_graph(|| {
                cs.iter()
                    .map(|c| {
                        let (tau, residual, size) = pipeline(&kernels, &model, chain, c);
                        (0..6)
                            .map(|r| {
                                (tau[r] - residual[r]).abs() / size[r].max(tau[r].abs()).max(1.0)
                            })
                            .fold(0.0, f64::max)
                    })
                    .fold(0.0, f64::max)
            });
            println!(
                "{} {chain:?}: A·dvr − B vs F_B0^(r), worst {worst:.2e}",
                model.name
            );
            assert!(worst < TOL, "{} {chain:?}: {worst:e}", model.name);
        }
    }
}

#[test]
fn pipeline_with_true_parameters_is_inverse_dynamics() {
    // θ̂ = θ, 𝒱^(r) = 𝒱, 𝒱̇^(r) = 𝒱̇, K = 0: the required wrenches are the inverse dynamics.
    // Lumped chain: rotors at rest at q_p = 0 (the lumped base welds them on there; spinning
    // rotors would add gyroscopic terms the lumped model ignores). Rotor chain: rotors spinning,
    // aerodynamics at the actual speeds.
    for model in robots() {
        let kernels = build_kernels(&model);
        let n = model.n_arm();
        let cs = cases(&model, 8);
        let mut inertias = body_inertias(&model);
        let (mut w_lumped, mut w_rotors): (f64, f64) = (0.0, 0.0);
        kernels[0].with_graph(|| {
            for c in &cs {
                let mut c = c.clone();
                c.vr = c.s.velocity.clone();
                c.dvr = c.a.clone();
                c.gains.iter_mut().for_each(|k| *k = Vector6::zeros());
                // Rotor chain.
                inertias[0] = model.base.inertia;
                c.theta = inertias.iter().map(Inertia::theta).collect();
                c.rotor_speed = c.s.velocity.rows(6 + n, model.n_rotors()).into_owned();
                let (tau, _, _) = pipeline(&kernels, &model, Chain::Rotors, &c);
                let want = reference::inverse_dynamics(&model, &c.s, &c.a, true);
                w_rotors = w_rotors.max(worst(&tau, want.as_slice()));
                // Lumped chain, rotors at rest.
                inertias[0] = model.lumped_base_inertia();
                c.theta = inertias.iter().map(Inertia::theta).collect();
                for j in 0..model.n_rotors() {
                    c.s.joint_positions[n + j] = 0.0;
                    c.s.velocity[6 + n + j] = 0.0;
                    c.a[6 + n + j] = 0.0;
                }
                let (tau, _, _) = pipeline(&kernels, &model, Chain::Lumped, &c);
                let want = reference::inverse_dynamics(&model, &c.s, &c.a, false);
                w_lumped = w_lumped.max(worst(&tau, &want.as_slice()[..6 + n]));
            }
        });
        println!(
            "{}: lumped {w_lumped:.2e}, rotors {w_rotors:.2e}",
            model.name
        );
        assert!(w_lumped < TOL && w_rotors < TOL, "{}", model.name);
    }
}

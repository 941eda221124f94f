//! The reference twin of every generated kernel, behind the generated code's uniform slice
//! interface (`KernelFn`: inputs and outputs in argument order, false on a slice count or length
//! mismatch), and realistic random inputs for each kernel.
//!
//! A twin decodes the flat inputs into the interpreted reference's types
//! ([`crate::reference`], nalgebra, sizes at run time), computes the outputs there —
//! never through the compiler's DAG — and flattens them in the generated layout. Each kernel's
//! argument meanings are documented in the generated file (`aerovdc gen URDF`) and its builder in
//! `codegen/src/kernels/`; the decoding below is the single place that maps them to the reference:
//!
//! | kernel | reference route |
//! |---|---|
//! | `inverse_dynamics`, `bias_forces` | `inverse_dynamics` / `bias_forces`, no aerodynamics |
//! | `mass_matrix` | `generalized_mass_matrix` (row-major) |
//! | `forward_dynamics` | `generalized_mass_matrix`, nalgebra's dense Cholesky, one solve |
//! | `rotor_aero_forces` | `𝒥_eᵀ·[0; …; F_P1^aero; …]` with `rotor_aero_wrench` (3.28) |
//! | `transforms` | `poses_in_parent` of B1..Bn, B(n+1), P1..Pm: R row-major, r |
//! | `twists`, `twists_lumped` | `twists`, `twist_rates` (lumped: rotor entries zero, n+2 bodies) |
//! | `end_effector` | `end_effector_pose`; rows of B(n+1) of `generalized_jacobian(_dot)` |
//! | `euler_rates` | `euler_rate_matrix`, `_inverse`, `_dot` |
//! | `allocation` | `U_Pi^B0·F_Pi^aero / kT` at the hover spin sign, q = 0 |
//! | `required_motion(_rotors)` | `body_twists`, `required_twist_rates` (`vdc_terms`) + `[g_α; 0]` of `gravity_in_bodies` |
//! | `regressor_products(_rotors)` | `regressor_product`, `regressor_transpose_product` (gravity is in the rates) |
//! | `required_wrench(_rotors)` | `required_wrench_recursion` at the poses decoded like `transforms`' |
//! | `constraint_matrices(_full, _rotors)` | `constraint_matrices` (rows fx, fy; all six; all six) |
//!
//! [`random_inputs`] draws one realistic controller situation (attitude within ±1.2 rad, arm
//! joints within their limits at moderate rates, rotors spinning at hundreds of rad/s in their
//! hover sense, θ̂ near the true θ, positive gains) and derives a kernel's inputs from it; the
//! per-body motion, pose and wrench inputs of the VDC kernels are computed from that situation by
//! the reference (so they are consistent, as in the controller: the rates with gravity of
//! `regressor_products` are `required_motion`'s, the poses of `required_wrench` are
//! `transforms`' for the same q). [`error_scales`] gives the size of
//! the terms behind each output entry where their cancellation is inherent (the rotors'
//! regressor products).

use crate::reference::{self, Chain};
use crate::State;
use aerovdc_model::{Inertia, JointKind, Model, Pose, N_THETA};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use rand::Rng;

/// A kernel behind the uniform slice interface of the generated `KernelFn` (inputs and outputs
/// in argument order; false when a slice count or length does not match).
pub type SliceKernel<'m> = dyn Fn(&[&[f64]], &mut [&mut [f64]]) -> bool + 'm;

/// Four lane-major input sets (`sets[l][arg][i]`, as [`random_inputs`] makes them) in the
/// layout of the generated batched kernels `NAME_x4` (`[arg][i][l]`, one state per lane).
pub fn interleave(sets: &[Vec<Vec<f64>>; 4]) -> Vec<Vec<[f64; 4]>> {
    (0..sets[0].len())
        .map(|a| {
            (0..sets[0][a].len())
                .map(|i| core::array::from_fn(|l| sets[l][a][i]))
                .collect()
        })
        .collect()
}

/// A kernel's reference twin.
pub type Twin<'m> = Box<SliceKernel<'m>>;

/// Every kernel the compiler emits for a robot (the names of each generated `SIGNATURES`).
pub const KERNELS: &[&str] = &[
    "inverse_dynamics",
    "mass_matrix",
    "forward_dynamics",
    "forward_dynamics_held",
    "bias_forces",
    "rotor_aero_forces",
    "transforms",
    "twists",
    "twists_lumped",
    "end_effector",
    "euler_rates",
    "allocation",
    "required_motion",
    "required_motion_rotors",
    "regressor_products",
    "regressor_products_rotors",
    "regressor_products_loop",
    "regressor_products_rotors_loop",
    "required_wrench",
    "required_wrench_rotors",
    "constraint_matrices",
    "constraint_matrices_full",
    "constraint_matrices_rotors",
];

/// The kernel a loop-form kernel is the rolled version of (`NAME_loop` → `NAME`, same inputs and
/// outputs); every other name is its own.
pub fn canonical(kernel: &str) -> &str {
    kernel.strip_suffix("_loop").unwrap_or(kernel)
}

/// Sizes of a model, named as in the generated headers.
#[derive(Clone, Copy)]
struct Sizes {
    /// n + m joint positions.
    nj: usize,
    /// N_d = 6 + n + m.
    nd: usize,
    /// 6 + n, the lumped chain's 𝒱.
    nl: usize,
    /// N_b = n + 2 + m bodies.
    nb: usize,
    /// n + 2 bodies of the lumped chain.
    nbl: usize,
    /// m rotors.
    m: usize,
}

impl Sizes {
    fn of(model: &Model) -> Self {
        let (n, m) = (model.n_arm(), model.n_rotors());
        Sizes {
            nj: n + m,
            nd: 6 + n + m,
            nl: 6 + n,
            nb: n + 2 + m,
            nbl: n + 2,
            m,
        }
    }
}

/// The input and output array lengths the twin of `kernel` expects for `model` (the generated
/// `SIGNATURES` entry, computed independently), or `None` for an unknown kernel.
pub fn signature(model: &Model, kernel: &str) -> Option<(Vec<usize>, Vec<usize>)> {
    let kernel = canonical(kernel);
    let Sizes {
        nj,
        nd,
        nl,
        nb,
        nbl,
        m,
    } = Sizes::of(model);
    let t = N_THETA;
    let (i, o): (Vec<usize>, Vec<usize>) = match kernel {
        "inverse_dynamics" => (vec![3, nj, nd, nd], vec![nd]),
        "mass_matrix" => (vec![nj], vec![nd * nd]),
        "forward_dynamics" => (vec![nj, nd], vec![nd]),
        "forward_dynamics_held" => (vec![nj, 6 * nl, nd], vec![nd]),
        "bias_forces" => (vec![3, nj, nd], vec![nd]),
        "rotor_aero_forces" => (vec![nj, nd], vec![nd]),
        "transforms" => (vec![nj], vec![12 * (nb - 1)]),
        "twists" => (vec![nj, nd, nd], vec![6 * nb, 6 * nb]),
        "twists_lumped" => (vec![nj, nl, nl], vec![6 * nbl, 6 * nbl]),
        "end_effector" => (vec![3, 3, nj, nl], vec![3, 9, 6 * nl, 6 * nl]),
        "euler_rates" => (vec![3, 3], vec![9, 9, 9]),
        "allocation" => (vec![], vec![6 * m]),
        "required_motion" => (vec![3, nj, nl, nl, nl], vec![6 * nbl; 3]),
        "required_motion_rotors" => (vec![3, nj, nd, nd, nd], vec![6 * nb; 3]),
        "regressor_products" => (
            vec![6 * nbl, 6 * nbl, 6 * nbl, t * nbl],
            vec![6 * nbl, t * nbl],
        ),
        "regressor_products_rotors" => (vec![6 * m, 6 * m, 6 * m, t * m], vec![6 * m, t * m]),
        "required_wrench" => (vec![12 * (nb - 1), 6 * nbl], vec![nl]),
        "required_wrench_rotors" => (vec![12 * (nb - 1), 6 * nb, m], vec![nd]),
        "constraint_matrices" => (vec![3, nj, nl, nl, t * nbl, 6 * nbl], vec![2 * nl, 2]),
        "constraint_matrices_full" => (vec![3, nj, nl, nl, t * nbl, 6 * nbl], vec![6 * nl, 6]),
        "constraint_matrices_rotors" => (
            vec![3, nj, nd, nd, t * nb, 6 * nb, m],
            vec![6 * nd, 6, 6 * m],
        ),
        _ => return None,
    };
    Some((i, o))
}

fn dvec(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

fn vec3(x: &[f64]) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}

/// Per-body 6-vectors of a flat array, 6 per body.
fn sixes(x: &[f64]) -> Vec<Vector6<f64>> {
    x.chunks_exact(6).map(Vector6::from_column_slice).collect()
}

/// Per-body θ̂ of a flat array, 13 per body.
fn thetas(x: &[f64]) -> Vec<[f64; N_THETA]> {
    x.chunks_exact(N_THETA)
        .map(|c| std::array::from_fn(|i| c[i]))
        .collect()
}

fn flat6(xs: &[Vector6<f64>]) -> Vec<f64> {
    xs.iter().flat_map(|x| x.iter().copied()).collect()
}

/// A dense matrix's entries, row-major.
/// 𝓜(q) + UᵀU of the reference, U given over the base and arm columns (row-major, 6 rows).
fn held_mass(model: &Model, q: &[f64], u: &[f64]) -> DMatrix<f64> {
    let (nd, nl) = (6 + model.n_arm() + model.n_rotors(), 6 + model.n_arm());
    let u = DMatrix::from_fn(6, nd, |r, c| if c < nl { u[r * nl + c] } else { 0.0 });
    reference::generalized_mass_matrix(model, &dvec(q)) + u.transpose() * u
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

/// The poses of B1..Bn, B(n+1), P1..Pm in their parents, flat in the layout of the `transforms`
/// kernel: 12 per body, R row-major, then r.
fn flat_poses(model: &Model, q: &[f64]) -> Vec<f64> {
    reference::poses_in_parent(model, &dvec(q))[1..]
        .iter()
        .flat_map(|p| {
            let r = p.rotation.transpose(); // column-major Rᵀ = row-major R
            r.iter()
                .copied()
                .chain(p.translation.iter().copied())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The inverse of [`flat_poses`], with B0's identity pose in front (the order of (3.12)).
fn poses_of_flat(x: &[f64]) -> Vec<Pose> {
    std::iter::once(Pose::identity())
        .chain(x.chunks_exact(12).map(|c| Pose {
            rotation: Matrix3::from_row_slice(&c[..9]),
            translation: vec3(&c[9..]),
        }))
        .collect()
}

/// Per-body rates with gravity, `V̇_α + [g_α; 0]`, g_α of the attitude `euler` and `q`.
fn with_gravity(
    model: &Model,
    euler: &[f64],
    q: &[f64],
    mut rates: Vec<Vector6<f64>>,
) -> Vec<Vector6<f64>> {
    let g = reference::gravity_in_bodies(model, &state(model, euler, q, &[]));
    for (a, g) in rates.iter_mut().zip(&g) {
        let lin = a.fixed_rows::<3>(0) + g;
        a.fixed_rows_mut::<3>(0).copy_from(&lin);
    }
    rates
}

/// A state from the kernels' Euler angles, joint positions and (possibly shorter) velocity,
/// zero-padded to N_d.
fn state(model: &Model, euler: &[f64], q: &[f64], v: &[f64]) -> State {
    let mut s = State::rest(model);
    s.base_euler = vec3(euler);
    s.joint_positions = dvec(q);
    s.velocity.rows_mut(0, v.len()).copy_from_slice(v);
    s
}

/// `x` zero-padded to N_d.
fn padded(model: &Model, x: &[f64]) -> DVector<f64> {
    let mut out = DVector::zeros(model.n_dof());
    out.rows_mut(0, x.len()).copy_from_slice(x);
    out
}

fn chain_of(kernel: &str) -> Chain {
    if kernel.ends_with("_rotors") || kernel == "twists" {
        Chain::Rotors
    } else {
        Chain::Lumped
    }
}

/// Computes `kernel`'s outputs (flattened, in argument order) from its inputs with the reference.
fn compute(model: &Model, kernel: &str, x: &[&[f64]]) -> Vec<Vec<f64>> {
    let kernel = canonical(kernel);
    let sz = Sizes::of(model);
    let n = model.n_arm();
    let object = reference::object_index(model);
    match kernel {
        "inverse_dynamics" => {
            let s = state(model, x[0], x[1], x[2]);
            vec![reference::inverse_dynamics(model, &s, &dvec(x[3]), false)
                .as_slice()
                .to_vec()]
        }
        "mass_matrix" => vec![row_major(&reference::generalized_mass_matrix(
            model,
            &dvec(x[0]),
        ))],
        "forward_dynamics" => {
            // The dense path: 𝓜 of the reference, its Cholesky factor, one solve.
            let m = reference::generalized_mass_matrix(model, &dvec(x[0]));
            let accel = m
                .cholesky()
                .map(|c| c.solve(&dvec(x[1])))
                .unwrap_or_else(|| DVector::from_element(sz.nd, f64::NAN));
            vec![accel.as_slice().to_vec()]
        }
        "forward_dynamics_held" => {
            // The dense path: 𝓜 + UᵀU with U zero in the rotor columns, its Cholesky factor.
            let m = held_mass(model, x[0], x[1]);
            let accel = m
                .cholesky()
                .map(|c| c.solve(&dvec(x[2])))
                .unwrap_or_else(|| DVector::from_element(sz.nd, f64::NAN));
            vec![accel.as_slice().to_vec()]
        }
        "bias_forces" => {
            let s = state(model, x[0], x[1], x[2]);
            vec![reference::bias_forces(model, &s, false).as_slice().to_vec()]
        }
        "rotor_aero_forces" => {
            // The aerodynamic wrenches (3.28), applied to the rotor bodies, as a generalized
            // force: 𝒥_eᵀ·𝓕^aero (the virtual-power dual of 𝒱_e = 𝒥_e·𝒱).
            let q = dvec(x[0]);
            let mut f = DVector::zeros(6 * sz.nb);
            for (j, rotor) in model.rotors.iter().enumerate() {
                let k = reference::rotor_index(model, j);
                let w = reference::rotor_aero_wrench(rotor, x[1][6 + n + j]);
                f.fixed_rows_mut::<6>(6 * k).copy_from(&w);
            }
            let j = reference::generalized_jacobian(model, &q);
            vec![(j.transpose() * f).as_slice().to_vec()]
        }
        "transforms" => vec![flat_poses(model, x[0])],
        "twists" | "twists_lumped" => {
            let bodies = if kernel == "twists" { sz.nb } else { sz.nbl };
            let s = state(model, &[0.0; 3], x[0], x[1]);
            let a = padded(model, x[2]);
            let v = reference::twists(model, &s);
            let r = reference::twist_rates(model, &s, &a);
            vec![flat6(&v[..bodies]), flat6(&r[..bodies])]
        }
        "end_effector" => {
            let mut s = state(model, x[1], x[2], x[3]);
            s.base_position = vec3(x[0]);
            let pose = reference::end_effector_pose(model, &s);
            let rows = |m: &DMatrix<f64>| -> Vec<f64> {
                (0..6)
                    .flat_map(|r| (0..sz.nl).map(move |c| (r, c)))
                    .map(|(r, c)| m[(6 * object + r, c)])
                    .collect()
            };
            let j = reference::generalized_jacobian(model, &s.joint_positions);
            let jd = reference::generalized_jacobian_dot(model, &s.joint_positions, &s.velocity);
            vec![
                pose.translation.as_slice().to_vec(),
                pose.rotation.transpose().as_slice().to_vec(),
                rows(&j),
                rows(&jd),
            ]
        }
        "euler_rates" => {
            let (e, ed) = (vec3(x[0]), vec3(x[1]));
            let g = reference::euler_rate_matrix(&e).transpose();
            let gi = reference::euler_rate_matrix_inverse(&e)
                .map(|m| m.transpose().as_slice().to_vec())
                .unwrap_or_else(|| vec![f64::NAN; 9]);
            let gd = reference::euler_rate_matrix_dot(&e, &ed).transpose();
            vec![g.as_slice().to_vec(), gi, gd.as_slice().to_vec()]
        }
        "allocation" => {
            // Column i: rotor i's aerodynamic wrench (3.28) per newton of thrust at its hover
            // spin sense, moved to B0 by U (3.9). The rotor angle does not matter (q = 0).
            let poses = reference::poses_in_base(model, &DVector::zeros(sz.nj));
            let mut a = DMatrix::zeros(6, sz.m);
            for (j, rotor) in model.rotors.iter().enumerate() {
                let w = reference::rotor_aero_wrench(rotor, rotor.direction.sign());
                let col = poses[reference::rotor_index(model, j)].u_matrix() * w / rotor.k_thrust;
                a.column_mut(j).copy_from(&col);
            }
            vec![row_major(&a)]
        }
        "required_motion" | "required_motion_rotors" => {
            let chain = chain_of(kernel);
            let q = dvec(x[1]);
            let (v, vr, dvr) = (dvec(x[2]), dvec(x[3]), dvec(x[4]));
            let rates = reference::required_twist_rates(model, chain, &q, &v, &vr, &dvr);
            vec![
                flat6(&reference::body_twists(model, chain, &q, &v)),
                flat6(&reference::body_twists(model, chain, &q, &vr)),
                flat6(&with_gravity(model, x[0], x[1], rates)),
            ]
        }
        "regressor_products" | "regressor_products_rotors" => {
            // The rates carry [g_α; 0] already: Y(ω, V_r, V̇_r + [g; 0], 0) = Y(ω, V_r, V̇_r, g).
            let (v, vr, ar, theta) = (sixes(x[0]), sixes(x[1]), sixes(x[2]), thetas(x[3]));
            let no_g = Vector3::zeros();
            let (mut yt, mut ys) = (Vec::new(), Vec::new());
            for k in 0..v.len() {
                let omega = v[k].fixed_rows::<3>(3).into_owned();
                yt.extend(
                    reference::regressor_product(&omega, &vr[k], &ar[k], &no_g, &theta[k]).iter(),
                );
                let sk = vr[k] - v[k];
                ys.extend(
                    reference::regressor_transpose_product(&omega, &vr[k], &ar[k], &no_g, &sk)
                        .iter(),
                );
            }
            vec![yt, ys]
        }
        "required_wrench" | "required_wrench_rotors" => {
            let chain = chain_of(kernel);
            let speed = if chain == Chain::Rotors {
                dvec(x[2])
            } else {
                DVector::zeros(sz.m)
            };
            let tau = reference::required_wrench_recursion(
                model,
                chain,
                &poses_of_flat(x[0]),
                &sixes(x[1]),
                &speed,
            );
            vec![tau.as_slice().to_vec()]
        }
        "constraint_matrices" | "constraint_matrices_full" | "constraint_matrices_rotors" => {
            let chain = chain_of(kernel);
            let nd = chain.n_dof(model);
            let s = state(model, x[0], x[1], x[2]);
            let speed = if chain == Chain::Rotors {
                dvec(x[6])
            } else {
                DVector::zeros(sz.m)
            };
            let matrices = |vr: &DVector<f64>| {
                reference::constraint_matrices(
                    model,
                    chain,
                    &s,
                    vr,
                    &thetas(x[4]),
                    &sixes(x[5]),
                    &speed,
                )
            };
            let (a, b) = matrices(&dvec(x[3]));
            let rows: Vec<usize> = if kernel == "constraint_matrices" {
                vec![0, 1]
            } else {
                (0..6).collect()
            };
            let a_rows = rows
                .iter()
                .flat_map(|&r| (0..nd).map(move |c| (r, c)))
                .map(|(r, c)| a[(r, c)])
                .collect();
            let mut out = vec![a_rows, rows.iter().map(|&r| b[r]).collect()];
            if kernel == "constraint_matrices_rotors" {
                // ∂ℬ/∂q̇_p^(r): ℬ is affine in 𝒱^(r), so a central difference is exact up to
                // rounding (step B_SPEED_STEP rad/s).
                let columns: Vec<DVector<f64>> = (0..sz.m)
                    .map(|i| {
                        let mut hi = dvec(x[3]);
                        let mut lo = hi.clone();
                        hi[nd - sz.m + i] += B_SPEED_STEP;
                        lo[nd - sz.m + i] -= B_SPEED_STEP;
                        (matrices(&hi).1 - matrices(&lo).1) / (2.0 * B_SPEED_STEP)
                    })
                    .collect();
                out.push(
                    (0..6)
                        .flat_map(|r| columns.iter().map(move |c| c[r]))
                        .collect(),
                );
            }
            out
        }
        _ => unreachable!("kernel {kernel} has a signature but no twin"),
    }
}

/// The reference twin of kernel `kernel` of `model` behind the generated slice interface, or
/// `None` for a kernel this module does not know. Like the generated wrapper it returns false
/// (writing nothing) when the slice counts or lengths do not match [`signature`].
pub fn reference_kernel<'m>(model: &'m Model, kernel: &str) -> Option<Twin<'m>> {
    let (ins, outs) = signature(model, kernel)?;
    let kernel = kernel.to_string();
    Some(Box::new(
        move |inputs: &[&[f64]], outputs: &mut [&mut [f64]]| {
            let shape_ok = inputs.len() == ins.len()
                && outputs.len() == outs.len()
                && inputs.iter().zip(&ins).all(|(x, &l)| x.len() == l)
                && outputs.iter().zip(&outs).all(|(x, &l)| x.len() == l);
            if !shape_ok {
                return false;
            }
            for (out, value) in outputs.iter_mut().zip(compute(model, &kernel, inputs)) {
                out.copy_from_slice(&value);
            }
            true
        },
    ))
}

/// Step of the central difference of ℬ in the rotor speeds (rad/s).
const B_SPEED_STEP: f64 = 8.0;

/// One random controller situation over the whole robot (every N_d entry, every N_b body).
struct Situation {
    position: Vector3<f64>,
    euler: Vector3<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    vr: Vec<f64>,
    dvr: Vec<f64>,
    /// θ̂ of B0 (true base, for the rotor chain), B1..Bn, B(n+1), P1..Pm.
    theta: Vec<[f64; N_THETA]>,
    /// θ̂ of the lumped base B0 (rotors welded on), for the lumped chain.
    theta_lumped_base: [f64; N_THETA],
    gains: Vec<Vector6<f64>>,
}

fn noisy_theta(t: [f64; N_THETA], rng: &mut impl Rng) -> [f64; N_THETA] {
    std::array::from_fn(|i| t[i] * rng.random_range(0.7..1.3) + rng.random_range(-0.01..0.01))
}

fn situation(model: &Model, rng: &mut impl Rng) -> Situation {
    let n = model.n_arm();
    let nd = model.n_dof();
    let position = Vector3::from_fn(|_, _| rng.random_range(-2.0..2.0));
    let euler = Vector3::new(
        rng.random_range(-1.2..1.2),
        rng.random_range(-1.2..1.2),
        rng.random_range(-3.1..3.1),
    );
    let mut q = Vec::with_capacity(n + model.n_rotors());
    for link in &model.arm {
        let default = match link.joint.kind {
            JointKind::Revolute => (-3.0, 3.0),
            JointKind::Prismatic => (-0.3, 0.3),
        };
        let (lo, hi) = link.joint.limits.unwrap_or(default);
        q.push(if hi > lo {
            rng.random_range(lo..hi)
        } else {
            lo
        });
    }
    for _ in &model.rotors {
        q.push(rng.random_range(-3.1..3.1));
    }
    let mut v = vec![0.0; nd];
    let mut a = vec![0.0; nd];
    let mut vr = vec![0.0; nd];
    let mut dvr = vec![0.0; nd];
    for k in 0..nd {
        let (speed, accel) = if k >= 6 + n {
            // Rotors spin at hundreds of rad/s in their hover sense (one in ten the other way,
            // which exercises the sgn(q̇) of the drag torque).
            let rotor = &model.rotors[k - 6 - n];
            let sense = if rng.random_bool(0.9) { 1.0 } else { -1.0 };
            v[k] = sense * rotor.direction.sign() * rng.random_range(100.0..800.0);
            (80.0, 2000.0)
        } else {
            v[k] = rng.random_range(-2.0..2.0);
            (0.2, 5.0)
        };
        a[k] = rng.random_range(-accel..accel);
        vr[k] = v[k] + rng.random_range(-speed..speed);
        dvr[k] = rng.random_range(-accel..accel);
    }
    let mut inertias: Vec<Inertia> = vec![model.base.inertia];
    inertias.extend(model.arm.iter().map(|l| l.body.inertia));
    inertias.push(model.end_effector.object);
    inertias.extend(model.rotors.iter().map(|r| r.body.inertia));
    let theta = inertias
        .iter()
        .map(|b| noisy_theta(b.theta(), rng))
        .collect();
    let theta_lumped_base = noisy_theta(model.lumped_base_inertia().theta(), rng);
    let gains = (0..model.n_bodies())
        .map(|_| Vector6::from_fn(|_, _| rng.random_range(1.0..50.0)))
        .collect();
    Situation {
        position,
        euler,
        q,
        v,
        a,
        vr,
        dvr,
        theta,
        theta_lumped_base,
        gains,
    }
}

impl Situation {
    /// θ̂ of the chain's bodies.
    fn chain_theta(&self, model: &Model, chain: Chain) -> Vec<[f64; N_THETA]> {
        let mut t = self.theta[..chain.n_bodies(model)].to_vec();
        if chain == Chain::Lumped {
            t[0] = self.theta_lumped_base;
        }
        t
    }

    fn rotor_speed(&self, model: &Model) -> Vec<f64> {
        self.v[6 + model.n_arm()..].to_vec()
    }

    /// The reference's per-body measured twists, required twists and required rates with
    /// gravity `V̇_α^(r) + [g_α; 0]` (what the `required_motion` kernels output).
    fn motion(&self, model: &Model, chain: Chain) -> [Vec<Vector6<f64>>; 3] {
        let nd = chain.n_dof(model);
        let q = dvec(&self.q);
        let (v, vr, dvr) = (
            dvec(&self.v[..nd]),
            dvec(&self.vr[..nd]),
            dvec(&self.dvr[..nd]),
        );
        [
            reference::body_twists(model, chain, &q, &v),
            reference::body_twists(model, chain, &q, &vr),
            with_gravity(
                model,
                self.euler.as_slice(),
                &self.q,
                reference::required_twist_rates(model, chain, &q, &v, &vr, &dvr),
            ),
        ]
    }

    /// The required net wrenches of the controller, `F*_α = Y_α·θ̂_α + K_α·(V_α^(r) − V_α)` (4.1).
    fn f_star(&self, model: &Model, chain: Chain) -> Vec<f64> {
        let [v, vr, ar] = self.motion(model, chain);
        let theta = self.chain_theta(model, chain);
        let no_g = Vector3::zeros(); // in the rates
        let f: Vec<Vector6<f64>> = (0..chain.n_bodies(model))
            .map(|k| {
                let omega = v[k].fixed_rows::<3>(3).into_owned();
                reference::regressor_product(&omega, &vr[k], &ar[k], &no_g, &theta[k])
                    + self.gains[k].component_mul(&(vr[k] - v[k]))
            })
            .collect();
        flat6(&f)
    }
}

/// Realistic random inputs of `kernel` for `model`, in argument order (see the module doc).
///
/// # Panics
/// For a kernel not in [`KERNELS`].
pub fn random_inputs(model: &Model, kernel: &str, rng: &mut impl Rng) -> Vec<Vec<f64>> {
    let kernel = canonical(kernel);
    let s = situation(model, rng);
    let nl = 6 + model.n_arm();
    let euler = s.euler.as_slice().to_vec();
    let q = s.q.clone();
    let theta_flat = |t: Vec<[f64; N_THETA]>| -> Vec<f64> { t.iter().flatten().copied().collect() };
    let gains = |nb: usize| flat6(&s.gains[..nb]);
    match kernel {
        "inverse_dynamics" => vec![euler, q, s.v.clone(), s.a.clone()],
        "mass_matrix" | "transforms" => vec![q],
        // rhs = 𝓜·𝒱̇ for the situation's 𝒱̇, so that the solution is of the size of 𝒱̇.
        "forward_dynamics" => {
            let m = reference::generalized_mass_matrix(model, &dvec(&q));
            let rhs = m * dvec(&s.a);
            vec![q, rhs.as_slice().to_vec()]
        }
        "forward_dynamics_held" => {
            // U = [√m·J_v; √i·J_ω] of a ball of 0.1–1 kg and radius 0–0.1 m at the origin of
            // B(n+1), J the reference's generalized Jacobian of that frame (3.12).
            let (mass, radius): (f64, f64) =
                (rng.random_range(0.1..1.0), rng.random_range(0.0..0.1));
            let w = [mass.sqrt(), (0.4 * mass * radius * radius).sqrt()];
            let j = reference::generalized_jacobian(model, &dvec(&q));
            let k = 6 * reference::object_index(model);
            let u: Vec<f64> = (0..6 * nl)
                .map(|e| w[e / nl / 3] * j[(k + e / nl, e % nl)])
                .collect();
            let rhs = held_mass(model, &q, &u) * dvec(&s.a);
            vec![q, u, rhs.as_slice().to_vec()]
        }
        "bias_forces" => vec![euler, q, s.v.clone()],
        "rotor_aero_forces" => vec![q, s.v.clone()],
        "twists" => vec![q, s.vr.clone(), s.dvr.clone()],
        "twists_lumped" => vec![q, s.vr[..nl].to_vec(), s.dvr[..nl].to_vec()],
        "end_effector" => vec![s.position.as_slice().to_vec(), euler, q, s.v[..nl].to_vec()],
        "euler_rates" => {
            let rates = (0..3).map(|_| rng.random_range(-2.0..2.0)).collect();
            vec![euler, rates]
        }
        "allocation" => vec![],
        "required_motion" | "required_motion_rotors" => {
            let nd = chain_of(kernel).n_dof(model);
            vec![
                euler,
                q,
                s.v[..nd].to_vec(),
                s.vr[..nd].to_vec(),
                s.dvr[..nd].to_vec(),
            ]
        }
        "regressor_products" | "regressor_products_rotors" => {
            let (chain, range) = if kernel == "regressor_products" {
                (Chain::Lumped, 0..model.n_arm() + 2)
            } else {
                (Chain::Rotors, model.n_arm() + 2..model.n_bodies())
            };
            let [v, vr, ar] = s.motion(model, chain);
            let theta = s.chain_theta(model, chain)[range.clone()].to_vec();
            vec![
                flat6(&v[range.clone()]),
                flat6(&vr[range.clone()]),
                flat6(&ar[range]),
                theta_flat(theta),
            ]
        }
        "required_wrench" => vec![flat_poses(model, &q), s.f_star(model, Chain::Lumped)],
        "required_wrench_rotors" => vec![
            flat_poses(model, &q),
            s.f_star(model, Chain::Rotors),
            s.rotor_speed(model),
        ],
        "constraint_matrices" | "constraint_matrices_full" | "constraint_matrices_rotors" => {
            let chain = chain_of(kernel);
            let (nd, nb) = (chain.n_dof(model), chain.n_bodies(model));
            let mut x = vec![
                euler,
                q,
                s.v[..nd].to_vec(),
                s.vr[..nd].to_vec(),
                theta_flat(s.chain_theta(model, chain)),
                gains(nb),
            ];
            if chain == Chain::Rotors {
                x.push(s.rotor_speed(model));
            }
            x
        }
        _ => panic!("random_inputs: unknown kernel {kernel}"),
    }
}

/// For each output entry of `kernel` on `inputs`, the size of the terms whose sum it is, where
/// their cancellation is inherent; 1 elsewhere. Compare `|got − want| / max(1, |want|, scale)`.
///
/// `regressor_products_rotors`: rotor spin (hundreds of rad/s) makes the
/// entries of Y_α differences of terms of size |ω|·|V^(r)| that cancel (ω_z·w_z − ω·w, say), so
/// an entry of Y·θ̂ is the sum of terms up to `(|ω|·|V^(r)| + |V̇^(r)| + g)·|θ̂|` and one of Yᵀ·s
/// of terms up to `(|ω|·|V^(r)| + |V̇^(r)| + g)·|s|` (max norms per body), s = V^(r) − V (the
/// rate input carries g already; adding g again keeps the scale of the gravity-free rate). Two
/// correct evaluations in different operation orders then differ by ~1e-16 of that size, which
/// can exceed 1e-12 of the result. (The scale of `tests/dag_parity_vdc.rs`.)
///
/// `constraint_matrices_rotors`: ℬ (output 1), whose rows sum the rotors' gyroscopic wrenches
/// and thrusts against the rest (see `rotor_constraint_b_scale`).
///
/// # Panics
/// If `inputs` do not match [`signature`].
pub fn error_scales(model: &Model, kernel: &str, inputs: &[&[f64]]) -> Vec<Vec<f64>> {
    let kernel = canonical(kernel);
    let (ins, outs) = signature(model, kernel).expect("known kernel");
    assert_eq!(inputs.len(), ins.len(), "{kernel}: input count");
    let mut scales: Vec<Vec<f64>> = outs.iter().map(|&l| vec![1.0; l]).collect();
    if kernel == "regressor_products_rotors" {
        let (v, vr, ar, theta) = (
            sixes(inputs[0]),
            sixes(inputs[1]),
            sixes(inputs[2]),
            thetas(inputs[3]),
        );
        let amax = |x: &[f64]| x.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
        for k in 0..v.len() {
            let term =
                amax(&v[k].as_slice()[3..]) * vr[k].amax() + ar[k].amax() + aerovdc_model::GRAVITY;
            let theta_size = amax(&theta[k]);
            let s_size = (vr[k] - v[k]).amax();
            scales[0][6 * k..6 * k + 6].fill(term * theta_size);
            scales[1][N_THETA * k..N_THETA * (k + 1)].fill(term * s_size);
        }
    }
    if kernel == "forward_dynamics_held" {
        // A solve's rounding is normwise, κ(𝓜')·ε·‖𝒱̇‖: a tip mass on a 6-joint arm makes
        // 𝓜' worse conditioned than 𝓜, so the small entries are judged against ‖𝒱̇‖∞.
        let accel = held_mass(model, inputs[0], inputs[1])
            .cholesky()
            .map(|c| c.solve(&dvec(inputs[2])).amax())
            .unwrap_or(1.0);
        scales[0].fill(accel);
    }
    if kernel == "constraint_matrices_rotors" {
        scales[1] = rotor_constraint_b_scale(model, inputs);
        // The central difference of ℬ divides its rounding by the step.
        let m = model.n_rotors();
        for r in 0..6 {
            let row = scales[1][r] / B_SPEED_STEP;
            scales[2][r * m..(r + 1) * m].fill(row);
        }
    }
    scales
}

/// The worst error of `got` against `want` (outputs of `kernel` on `inputs`, in argument order):
/// `max |got − want| / max(1, |want|, scale)` over every entry, with the scales of
/// [`error_scales`]; infinite when exactly one of a pair is NaN.
///
/// # Panics
/// If the output counts or lengths differ from [`signature`].
pub fn worst_error(
    model: &Model,
    kernel: &str,
    inputs: &[&[f64]],
    got: &[Vec<f64>],
    want: &[Vec<f64>],
) -> f64 {
    let scales = error_scales(model, kernel, inputs);
    assert_eq!(got.len(), scales.len(), "{kernel}: output count");
    assert_eq!(want.len(), scales.len(), "{kernel}: output count");
    let mut worst: f64 = 0.0;
    for ((g, w), sc) in got.iter().zip(want).zip(&scales) {
        assert_eq!(
            (g.len(), w.len()),
            (sc.len(), sc.len()),
            "{kernel}: output length"
        );
        for ((&g, &w), &sc) in g.iter().zip(w).zip(sc) {
            if g == w || (g.is_nan() && w.is_nan()) {
                continue;
            }
            let e = (g - w).abs() / w.abs().max(1.0).max(sc);
            worst = worst.max(if e.is_nan() { f64::INFINITY } else { e });
        }
    }
    worst
}

/// Runs a slice-interface kernel (generated or twin) on `inputs` into fresh output arrays of
/// `kernel`'s [`signature`]; `None` when it refuses the slices.
pub fn call(
    model: &Model,
    kernel: &str,
    f: &SliceKernel,
    inputs: &[&[f64]],
) -> Option<Vec<Vec<f64>>> {
    let (_, outs) = signature(model, kernel)?;
    let mut bufs: Vec<Vec<f64>> = outs.iter().map(|&l| vec![f64::NAN; l]).collect();
    let mut slices: Vec<&mut [f64]> = bufs.iter_mut().map(Vec::as_mut_slice).collect();
    f(inputs, &mut slices).then_some(bufs)
}

/// Row sizes of the terms of ℬ of `constraint_matrices_rotors` (8.11): `Σ_α |U_α^B0|·size_α`
/// (entry-wise absolute values), with the size of body α's wrench terms
/// `size_α = (|ω_α|·|V_α^(r)| + |𝒥̇_α·𝒱^(r)| + g)·|θ̂_α| + |K_α|·|V_α^(r) − V_α| + |F_α^aero|`
/// (max norms). The spinning rotors' gyroscopic wrenches (|ω|·|V^(r)| ≈ 800² rad²/s²) and
/// thrusts (kT·q̇², several N each) cancel against each other and the base's weight in ℬ, so ℬ
/// is often a small difference of terms of tens of N.
fn rotor_constraint_b_scale(model: &Model, x: &[&[f64]]) -> Vec<f64> {
    let q = dvec(x[1]);
    let (v, vr) = (dvec(x[2]), dvec(x[3]));
    let (theta, gains) = (thetas(x[4]), sixes(x[5]));
    let (j, jd) = reference::jacobians(model, Chain::Rotors, &q, &v);
    let (twists, required, jd_vr) = (
        sixes((&j * &v).as_slice()),
        sixes((&j * &vr).as_slice()),
        sixes((&jd * &vr).as_slice()),
    );
    let poses = reference::poses_in_base(model, &q);
    let amax = |x: &[f64]| x.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    let list = reference::bodies(model);
    let mut rows = vec![0.0; 6];
    for (k, body) in list.iter().enumerate() {
        let omega = amax(&twists[k].as_slice()[3..]);
        let mut size = (omega * required[k].amax() + jd_vr[k].amax() + aerovdc_model::GRAVITY)
            * amax(&theta[k])
            + gains[k].amax() * (required[k] - twists[k]).amax();
        if let reference::BodyKind::Rotor(r) = body.kind {
            size += reference::rotor_aero_wrench(&model.rotors[r], x[6][r]).amax();
        }
        let u = poses[k].u_matrix();
        for (r, row) in rows.iter_mut().enumerate() {
            *row += (0..6).map(|i| u[(r, i)].abs()).sum::<f64>() * size;
        }
    }
    rows
}

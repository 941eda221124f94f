//! The split of the task rows into independent and dependent columns, (7.5)–(7.14):
//! `𝒱_v = P·(y − L_u·𝒱_u)`, `𝒱̇_v = w − M·𝒱̇_u` with `P = L_v†`, `M = P·L_u`,
//! `w = Ṗ·(y − L_u·𝒱_u) + P·(ẏ − L̇_u·𝒱_u)`.
//!
//! **Singularity-robust inverse.** `P = L_vᵀ·A⁻¹` with `A = S + μ²·I`, `S = L_v·L_vᵀ`: the right
//! pseudo-inverse of (7.12) when μ = 0. The thesis does not treat singular poses, but its own
//! §11.1 mission starts with the arm "fully stretched pointing vertically downwards", where a
//! 2-link arm cannot move its end-effector vertically: the end-effector z row and the base z row
//! of Scenario II coincide and S is singular; just off that pose the undamped inverse turns any
//! difference of the two rows' required velocities into unbounded joint rates. So, in the manner
//! of Nakamura–Hanafusa and Chiaverini, μ² grows smoothly as the smallest eigenvalue λ of S
//! falls below a threshold ε:
//!
//! `μ² = μ₀²·(1 − λ/ε)²` for λ < ε, else 0 (ε = [`SR_EPS`]·s, μ₀² = [`SR_MU2`]·s, s the largest
//! diagonal entry of S),
//!
//! which is C¹ in λ. λ and its unit eigenvector u come from inverse iteration on the Cholesky
//! factor, warm-started from the previous cycle ([`SplitState`]); `λ̇ = uᵀ·Ṡ·u` with
//! `Ṡ = L̇_v·L_vᵀ + L_v·L̇_vᵀ`, and `ṡ = Ṡ_ii` at the largest diagonal entry. Then
//! `Ȧ = Ṡ + d(μ²)/dt·I`, and the exact derivative
//! `Ṗ = L̇_vᵀ·A⁻¹ − P·Ȧ·A⁻¹` keeps `𝒱̇_v` the time derivative of `𝒱_v` also while damped. Away
//! from singular poses μ = 0 and nothing changes.

use super::dense;
use super::task::{TaskRows, MAX_COLS, MAX_ROWS};
use crate::control::ControlError;
#[cfg(not(feature = "std"))]
use num_traits::Float;

/// Damping starts when the smallest eigenvalue of S falls below this fraction of its scale.
pub const SR_EPS: f64 = 1e-6;
/// The damping μ² at an exactly singular S, as a fraction of its scale.
pub const SR_MU2: f64 = 1e-6;
/// Inverse-iteration steps per cycle (warm-started, the eigenvalue is isolated when it matters).
const INVERSE_ITERATIONS: usize = 1;

/// What the split carries from one cycle to the next: the eigenvector estimate of λ_min(S).
#[derive(Clone, Copy, Debug)]
pub struct SplitState {
    u: [f64; MAX_ROWS],
}

impl Default for SplitState {
    /// Unequal entries: a start orthogonal to the sought eigenvector is unlikely (an all-ones
    /// start is orthogonal to the difference of two coinciding rows).
    fn default() -> Self {
        SplitState {
            u: core::array::from_fn(|i| (i + 1) as f64),
        }
    }
}

/// One cycle's split (module doc).
pub struct Split {
    pub ni: usize,
    /// The independent columns, in order.
    pub ind: [usize; MAX_COLS],
    /// 𝒱_v and w.
    pub vv: [f64; MAX_COLS],
    pub wv: [f64; MAX_COLS],
    /// M = P·L_u, ni × 2 row-major.
    pub m: [f64; MAX_COLS * 2],
    /// The damping μ² used (0 away from singular poses).
    pub mu2: f64,
    /// λ_min(S) / scale(S): the conditioning of the independent rows.
    pub conditioning: f64,
}

impl Split {
    pub fn new(
        rows: &TaskRows,
        dep: [usize; 2],
        vu: &[f64; 2],
        state: &mut SplitState,
    ) -> Result<Self, ControlError> {
        let nl = rows.cols;
        let mut ind = [0usize; MAX_COLS];
        let mut ni = 0;
        for c in 0..nl {
            if c != dep[0] && c != dep[1] {
                ind[ni] = c;
                ni += 1;
            }
        }
        let nr = rows.rows;
        let (mut lv, mut lvd) = ([0.0; MAX_ROWS * MAX_COLS], [0.0; MAX_ROWS * MAX_COLS]);
        let (mut lu, mut lud) = ([[0.0; MAX_ROWS]; 2], [[0.0; MAX_ROWS]; 2]);
        for i in 0..nr {
            for (k, &c) in ind[..ni].iter().enumerate() {
                lv[i * ni + k] = rows.l[i * nl + c];
                lvd[i * ni + k] = rows.l_dot[i * nl + c];
            }
            for k in 0..2 {
                lu[k][i] = rows.l[i * nl + dep[k]];
                lud[k][i] = rows.l_dot[i * nl + dep[k]];
            }
        }
        // out = Lᵀ·x, row by row of L (contiguous), each entry summed over i in order.
        let lvt_times = |x: &[f64], l: &[f64], out: &mut [f64; MAX_COLS]| {
            let out = &mut out[..ni];
            out.fill(0.0);
            for (row, &xi) in l.chunks_exact(ni.max(1)).take(nr).zip(x) {
                for (o, &r) in out.iter_mut().zip(row) {
                    *o += r * xi;
                }
            }
        };

        // S = L_v·L_vᵀ, its scale and its Cholesky factor, in place in `a` (a hair of damping
        // only when S is singular to rounding: then the eigenvalue estimate below is ≈ 0 and μ²
        // takes over). S is formed again only in the rare damped case, so nothing is copied.
        let mut a = [0.0; MAX_ROWS * MAX_ROWS];
        let factor_with = |a: &mut [f64; MAX_ROWS * MAX_ROWS], mu2: f64, scale: f64| {
            dense::gram(&lv, a, nr, ni);
            for i in 0..nr {
                a[i * nr + i] += mu2;
            }
            dense::cholesky(a, nr, 1e-14 * scale)
        };
        dense::gram(&lv, &mut a, nr, ni);
        let scale = (0..nr).map(|i| a[i * nr + i]).fold(0.0, f64::max);
        if !scale.is_finite() || scale <= 0.0 || a[..nr * nr].iter().any(|x| !x.is_finite()) {
            return Err(ControlError::Singular("L_v·L_vᵀ is zero or not finite"));
        }
        if !dense::cholesky(&mut a, nr, 1e-14 * scale) && !factor_with(&mut a, 1e-12 * scale, scale)
        {
            return Err(ControlError::Singular("L_v·L_vᵀ is not factorisable"));
        }

        // λ_min(S) and u by inverse iteration, λ = uᵀ·S·u.
        let mut u = state.u;
        for _ in 0..INVERSE_ITERATIONS {
            dense::cholesky_solve(&a, nr, &mut u[..nr]);
            normalise(&mut u[..nr]);
        }
        if u[..nr].iter().any(|x| !x.is_finite()) {
            u = SplitState::default().u;
            normalise(&mut u[..nr]);
        }
        state.u = u;
        let (mut lvt_u, mut lvdt_u) = ([0.0; MAX_COLS], [0.0; MAX_COLS]);
        lvt_times(&u, &lv, &mut lvt_u);
        lvt_times(&u, &lvd, &mut lvdt_u);
        let lambda: f64 = (0..ni).map(|k| lvt_u[k] * lvt_u[k]).sum();
        // λ̇ = uᵀ·Ṡ·u = 2·(L̇_vᵀu)·(L_vᵀu).
        let lambda_dot: f64 = 2.0 * (0..ni).map(|k| lvdt_u[k] * lvt_u[k]).sum::<f64>();
        let (eps, mu0) = (SR_EPS * scale, SR_MU2 * scale);
        let (mu2, mu2_dot) = if lambda < eps {
            // The scale moves with the pose too: ṡ = Ṡ_ii = 2·L̇_v,i·L_v,i at the largest
            // diagonal entry i, and d(λ/ε)/dt = (λ̇ − λ·ṡ/s)/ε.
            let i = (0..nr)
                .max_by(|&p, &q| a_diag(&lv, p, ni).total_cmp(&a_diag(&lv, q, ni)))
                .unwrap_or(0);
            let scale_dot: f64 = 2.0
                * (0..ni)
                    .map(|k| lvd[i * ni + k] * lv[i * ni + k])
                    .sum::<f64>();
            let x = 1.0 - lambda / eps;
            let ratio_dot = (lambda_dot - lambda * scale_dot / scale) / eps;
            (
                mu0 * x * x,
                SR_MU2 * scale_dot * x * x - 2.0 * mu0 * x * ratio_dot,
            )
        } else {
            (0.0, 0.0)
        };
        if mu2 > 0.0 && !factor_with(&mut a, mu2, scale) {
            return Err(ControlError::Singular(
                "L_v·L_vᵀ + μ²·I is not factorisable",
            ));
        }

        // e = y − L_u·𝒱_u, c = ẏ − L̇_u·𝒱_u.
        let mut e = [0.0; MAX_ROWS];
        let mut c = [0.0; MAX_ROWS];
        for i in 0..nr {
            e[i] = rows.y[i] - lu[0][i] * vu[0] - lu[1][i] * vu[1];
            c[i] = rows.y_dot[i] - lud[0][i] * vu[0] - lud[1][i] * vu[1];
        }
        // 𝒱_v = L_vᵀ·x with x = A⁻¹·e.
        let mut x = e;
        dense::cholesky_solve(&a, nr, &mut x[..nr]);
        let mut vv = [0.0; MAX_COLS];
        lvt_times(&x, &lv, &mut vv);
        // w = Ṗ·e + P·c = u₂ + L_vᵀ·A⁻¹·(c − L̇_v·𝒱_v − L_v·u₂ − d(μ²)/dt·x), u₂ = L̇_vᵀ·x.
        let mut u2 = [0.0; MAX_COLS];
        lvt_times(&x, &lvd, &mut u2);
        let (mut t1, mut t2) = ([0.0; MAX_ROWS], [0.0; MAX_ROWS]);
        dense::mul_vec(&lvd, &vv, &mut t1, nr, ni);
        dense::mul_vec(&lv, &u2, &mut t2, nr, ni);
        let mut z = [0.0; MAX_ROWS];
        for i in 0..nr {
            z[i] = c[i] - t1[i] - t2[i] - mu2_dot * x[i];
        }
        dense::cholesky_solve(&a, nr, &mut z[..nr]);
        let mut wv = [0.0; MAX_COLS];
        lvt_times(&z, &lv, &mut wv);
        for k in 0..ni {
            wv[k] += u2[k];
        }
        // M = P·L_u, column by column.
        let mut m = [0.0; MAX_COLS * 2];
        for (col, l) in lu.iter().enumerate() {
            let mut x = *l;
            dense::cholesky_solve(&a, nr, &mut x[..nr]);
            let mut out = [0.0; MAX_COLS];
            lvt_times(&x, &lv, &mut out);
            for k in 0..ni {
                m[2 * k + col] = out[k];
            }
        }
        Ok(Split {
            ni,
            ind,
            vv,
            wv,
            m,
            mu2,
            conditioning: lambda / scale,
        })
    }
}

/// S_ii = |L_v,i|², the i-th diagonal entry of S = L_v·L_vᵀ.
fn a_diag(lv: &[f64], i: usize, ni: usize) -> f64 {
    lv[i * ni..(i + 1) * ni].iter().map(|x| x * x).sum()
}

fn normalise(u: &mut [f64]) {
    let norm = u.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 {
        u.iter_mut().for_each(|x| *x /= norm);
    }
}

/// The split against an independent computation (nalgebra's SVD) and its time derivative
/// against central finite differences, on random redundant rows (more independent columns than
/// task rows, so that P = L_v† is a true minimum-norm pseudo-inverse with a null space).
#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    const DEP: [usize; 2] = [0, 2];
    const VU: [f64; 2] = [0.3, -0.7];

    /// Rows moving in time: `L(t) = L0 + t·L1 + t²·L2`, `y(t) = y0 + t·y1 + t²·y2`.
    struct Moving {
        nr: usize,
        nl: usize,
        l: [Vec<f64>; 3],
        y: [Vec<f64>; 3],
    }

    impl Moving {
        fn random(rng: &mut StdRng, nr: usize, nl: usize) -> Self {
            let mut v =
                |n: usize, s: f64| (0..n).map(|_| s * rng.random_range(-1.0..1.0)).collect();
            Moving {
                nr,
                nl,
                l: [v(nr * nl, 1.0), v(nr * nl, 0.5), v(nr * nl, 0.2)],
                y: [v(nr, 1.0), v(nr, 0.5), v(nr, 0.2)],
            }
        }

        fn rows(&self, t: f64) -> TaskRows {
            let mut r = TaskRows {
                rows: self.nr,
                cols: self.nl,
                l: [0.0; MAX_ROWS * MAX_COLS],
                l_dot: [0.0; MAX_ROWS * MAX_COLS],
                y: [0.0; MAX_ROWS],
                y_dot: [0.0; MAX_ROWS],
            };
            let [l0, l1, l2] = &self.l;
            for k in 0..self.nr * self.nl {
                r.l[k] = l0[k] + t * l1[k] + t * t * l2[k];
                r.l_dot[k] = l1[k] + 2.0 * t * l2[k];
            }
            let [y0, y1, y2] = &self.y;
            for i in 0..self.nr {
                r.y[i] = y0[i] + t * y1[i] + t * t * y2[i];
                r.y_dot[i] = y1[i] + 2.0 * t * y2[i];
            }
            r
        }
    }

    /// L_v (independent columns) and L_u (the dependent ones) as matrices.
    fn blocks(r: &TaskRows) -> (DMatrix<f64>, DMatrix<f64>) {
        let ind: Vec<usize> = (0..r.cols).filter(|c| !DEP.contains(c)).collect();
        let lv = DMatrix::from_fn(r.rows, ind.len(), |i, k| r.l[i * r.cols + ind[k]]);
        let lu = DMatrix::from_fn(r.rows, 2, |i, k| r.l[i * r.cols + DEP[k]]);
        (lv, lu)
    }

    /// A state converged to the eigenvector of λ_min(S) at these rows.
    fn converged(r: &TaskRows) -> SplitState {
        let mut s = SplitState::default();
        for _ in 0..200 {
            Split::new(r, DEP, &VU, &mut s).unwrap();
        }
        s
    }

    fn split_at(m: &Moving, t: f64, state: &SplitState) -> Split {
        Split::new(&m.rows(t), DEP, &VU, &mut state.clone()).unwrap()
    }

    fn rel(a: &[f64], b: &[f64]) -> f64 {
        let d = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt();
        d / b.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300)
    }

    /// w against the central difference of 𝒱_v (𝒱_u is held constant, so 𝒱̇_v = w).
    fn check_derivative(m: &Moving, t: f64, h: f64, tol: f64) -> (f64, Split) {
        let state = converged(&m.rows(t));
        let s = split_at(m, t, &state);
        let (p, q) = (split_at(m, t + h, &state), split_at(m, t - h, &state));
        let fd: Vec<f64> = (0..s.ni).map(|k| (p.vv[k] - q.vv[k]) / (2.0 * h)).collect();
        let e = rel(&s.wv[..s.ni], &fd);
        assert!(
            e < tol,
            "w against the finite difference: relative error {e:e} (μ² = {})",
            s.mu2
        );
        (e, s)
    }

    #[test]
    fn pseudo_inverse_matches_the_svd_on_redundant_rows() {
        let mut rng = StdRng::seed_from_u64(7);
        for (nr, nl) in [(4, 8), (6, 10), (5, 12), (6, 8)] {
            let m = Moving::random(&mut rng, nr, nl);
            let r = m.rows(0.0);
            let s = Split::new(&r, DEP, &VU, &mut SplitState::default()).unwrap();
            assert_eq!((s.ni, s.mu2), (nl - 2, 0.0));
            let (lv, lu) = blocks(&r);
            let pinv = lv.clone().svd(true, true).pseudo_inverse(1e-12).unwrap();
            let e = DVector::from_column_slice(&r.y[..nr]) - &lu * DVector::from_column_slice(&VU);
            let vv = &pinv * e;
            assert!(
                rel(&s.vv[..s.ni], vv.as_slice()) < 1e-12,
                "𝒱_v = L_v†·(y − L_u·𝒱_u)"
            );
            let mm = &pinv * &lu;
            for k in 0..s.ni {
                for c in 0..2 {
                    assert!((s.m[2 * k + c] - mm[(k, c)]).abs() < 1e-12, "M = L_v†·L_u");
                }
            }
            // Minimum norm: the rows are met exactly and 𝒱_v has no null-space component.
            let res = &lv * DVector::from_column_slice(&s.vv[..s.ni])
                + &lu * DVector::from_column_slice(&VU)
                - DVector::from_column_slice(&r.y[..nr]);
            assert!(res.norm() < 1e-12, "L·𝒱 = y: residual {}", res.norm());
            let svd = lv.svd(false, true);
            let vt = svd.v_t.unwrap();
            for j in nr..vt.nrows() {
                let along: f64 = (0..s.ni).map(|k| vt[(j, k)] * s.vv[k]).sum();
                assert!(along.abs() < 1e-12, "null-space component {along}");
            }
        }
    }

    #[test]
    fn its_time_derivative_matches_a_central_difference() {
        let mut rng = StdRng::seed_from_u64(11);
        for (nr, nl) in [(4, 8), (6, 10), (6, 8)] {
            let m = Moving::random(&mut rng, nr, nl);
            let (e, s) = check_derivative(&m, 0.1, 1e-5, 1e-6);
            assert_eq!(s.mu2, 0.0);
            println!("{nr}×{}: d(L_v†)/dt relative error {e:e}", nl - 2);
        }
    }

    /// Two task rows that nearly coincide: λ_min(S) below ε, so μ² > 0.
    fn near_singular(seed: u64, delta: f64) -> Moving {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut m = Moving::random(&mut rng, 5, 9);
        for l in &mut m.l {
            for c in 0..m.nl {
                l[m.nl + c] = l[c] + delta * l[m.nl + c];
            }
        }
        m
    }

    #[test]
    fn the_damped_inverse_near_a_singularity_is_bounded_and_exact_in_its_derivative() {
        // λ/scale ≈ δ²: 3e-4 → ≈ 1e-7, below SR_EPS = 1e-6.
        let m = near_singular(3, 3e-4);
        let r = m.rows(0.1);
        let s = Split::new(&r, DEP, &VU, &mut converged(&r)).unwrap();
        assert!(
            s.mu2 > 0.0 && s.conditioning < SR_EPS,
            "damped: {} {}",
            s.mu2,
            s.conditioning
        );
        // The damped least-squares inverse, from the μ² it reports.
        let (lv, lu) = blocks(&r);
        let a = &lv * lv.transpose() + DMatrix::identity(r.rows, r.rows) * s.mu2;
        let e = DVector::from_column_slice(&r.y[..r.rows]) - &lu * DVector::from_column_slice(&VU);
        let vv = lv.transpose() * a.lu().solve(&e).unwrap();
        assert!(
            rel(&s.vv[..s.ni], vv.as_slice()) < 1e-8,
            "𝒱_v = L_vᵀ(S + μ²I)⁻¹e"
        );
        // Bounded where the undamped pseudo-inverse is not.
        let pinv = lv.svd(true, true).pseudo_inverse(1e-14).unwrap();
        let undamped = (&pinv * &e).norm();
        let damped = DVector::from_column_slice(&s.vv[..s.ni]).norm();
        println!("near-singular: |𝒱_v| damped {damped:.3}, undamped {undamped:.3}");
        assert!(damped < 0.1 * undamped, "{damped} against {undamped}");
        // w stays the time derivative of 𝒱_v while μ² varies with the pose.
        let (err, s) = check_derivative(&m, 0.1, 1e-4, 1e-6);
        println!("damped: d𝒱_v/dt relative error {err:e}, μ² = {:e}", s.mu2);
    }

    #[test]
    fn an_exactly_singular_pose_is_damped_to_finite_values() {
        let m = near_singular(5, 0.0);
        let r = m.rows(0.0);
        let s = Split::new(&r, DEP, &VU, &mut converged(&r)).unwrap();
        let (lv, _) = blocks(&r);
        let scale = (&lv * lv.transpose()).diagonal().max();
        assert!(s.conditioning < 1e-12, "{}", s.conditioning);
        assert!(
            (s.mu2 / (SR_MU2 * scale) - 1.0).abs() < 1e-6,
            "μ² = μ₀² at λ = 0: {}",
            s.mu2
        );
        assert!(s.vv[..s.ni]
            .iter()
            .chain(&s.wv[..s.ni])
            .all(|x| x.is_finite()));
    }

    /// The inverse iteration's normalisation leaves a zero vector zero (no 0/0), and makes any
    /// other unit length (a mutant `norm >= 0` survived the closed-loop tests).
    #[test]
    fn normalise_keeps_a_zero_vector_finite() {
        let mut z = [0.0; 3];
        normalise(&mut z);
        assert_eq!(z, [0.0; 3]);
        let mut u = [3.0, 0.0, 4.0];
        normalise(&mut u);
        assert_eq!(u, [0.6, 0.0, 0.8]);
    }
}

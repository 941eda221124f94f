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
//! `Ṡ = L̇_v·L_vᵀ + L_v·L̇_vᵀ`. Then `Ȧ = Ṡ + d(μ²)/dt·I`, and the exact derivative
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
        let lvt_times = |x: &[f64], l: &[f64], out: &mut [f64; MAX_COLS]| {
            for k in 0..ni {
                out[k] = (0..nr).map(|i| l[i * ni + k] * x[i]).sum();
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
            let x = 1.0 - lambda / eps;
            (mu0 * x * x, -2.0 * mu0 * x * lambda_dot / eps)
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

fn normalise(u: &mut [f64]) {
    let norm = u.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 {
        u.iter_mut().for_each(|x| *x /= norm);
    }
}

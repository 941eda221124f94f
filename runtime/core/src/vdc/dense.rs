//! Small dense linear algebra on caller-owned row-major slices, for the controller step: no
//! allocation, sizes at run time (they depend on the robot), bounded by the capacities of
//! [`crate::control`].
//!
//! The right pseudo-inverse of (7.12), `P = Lᵀ·(L·Lᵀ)⁻¹`, goes through a Cholesky factor of the
//! small Gram matrix `S = L·Lᵀ` (at most 10 × 10); its damping near singular poses is
//! [`super::split`]'s. [`cholesky_damped`] serves the rotor-speed Newton step, whose 4 × 4
//! normal matrix gets a fixed `λ²·I` when it is rank deficient.

#[cfg(not(feature = "std"))]
use num_traits::Float;

/// `x·y` of two equally long slices, summed in order.
#[inline(always)]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// The Gram matrix `out (m×m) = a·aᵀ` of a (m×k), both triangles (each product once).
pub fn gram(a: &[f64], out: &mut [f64], m: usize, k: usize) {
    for i in 0..m {
        let ri = &a[i * k..(i + 1) * k];
        for j in 0..=i {
            let x = dot(ri, &a[j * k..(j + 1) * k]);
            out[i * m + j] = x;
            out[j * m + i] = x;
        }
    }
}

/// `out (m) = a (m×n) · x (n)`.
pub fn mul_vec(a: &[f64], x: &[f64], out: &mut [f64], m: usize, n: usize) {
    for i in 0..m {
        let mut s = 0.0;
        for j in 0..n {
            s += a[i * n + j] * x[j];
        }
        out[i] = s;
    }
}

/// In-place Cholesky `S = L·Lᵀ` of the n×n (n ≤ 16) symmetric positive definite `s`, both
/// triangles given (overwritten with the factor, in the form of [`cholesky`]).
/// If a pivot falls below `tol·max|diag|`, `damping·max|diag|` is added to the diagonal of the
/// original matrix and the factorisation repeated (once); the return value is the λ² used (0 when
/// undamped), or `None` when S is not finite or still not factorisable.
pub fn cholesky_damped(s: &mut [f64], n: usize, tol: f64, damping: f64) -> Option<f64> {
    let scale = (0..n).map(|i| s[i * n + i].abs()).fold(0.0, f64::max);
    if !scale.is_finite() || scale == 0.0 {
        return None;
    }
    // A failed [`cholesky`] has overwritten the lower triangle and the diagonal only (it mirrors L
    // into the upper triangle once it succeeds): S is restored from its upper
    // triangle and the saved diagonal.
    let mut diag = [0.0; 16];
    for i in 0..n {
        diag[i] = s[i * n + i];
    }
    if cholesky(s, n, tol * scale) {
        return Some(0.0);
    }
    let lambda2 = damping * scale;
    for i in 0..n {
        for j in 0..i {
            s[i * n + j] = s[j * n + i];
        }
        s[i * n + i] = diag[i] + lambda2;
    }
    cholesky(s, n, 0.0).then_some(lambda2)
}

/// In-place Cholesky `S = L·Lᵀ` of the n×n symmetric `s` (lower triangle and diagonal read);
/// on success `s` holds the factor in the form [`cholesky_solve`] reads: L below the diagonal,
/// Lᵀ above it, 1/L_ii on it. False when a pivot is not above `min_pivot` or not finite.
pub fn cholesky(s: &mut [f64], n: usize, min_pivot: f64) -> bool {
    for j in 0..n {
        let (top, rest) = s.split_at_mut((j + 1) * n);
        let row_j = &mut top[j * n..];
        let d = row_j[j] - dot(&row_j[..j], &row_j[..j]);
        if d.is_nan() || d <= min_pivot || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        row_j[j] = d;
        let lj = &row_j[..j];
        for i in j + 1..n {
            let row_i = &mut rest[(i - j - 1) * n..(i - j) * n];
            row_i[j] = (row_i[j] - dot(&row_i[..j], lj)) / d;
        }
    }
    // Lᵀ into the upper triangle, so that the back substitution reads rows, and 1/L_ii on the
    // diagonal, so that it multiplies (a chain of divisions is the slow part at these sizes).
    for i in 0..n {
        for j in 0..i {
            s[j * n + i] = s[i * n + j];
        }
        s[i * n + i] = 1.0 / s[i * n + i];
    }
    true
}

/// Solve `L·Lᵀ·x = b` in place for one right-hand side, with the factor from [`cholesky`] or
/// [`cholesky_damped`] (L below the diagonal, Lᵀ above it, 1/L_ii on it).
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    let b = &mut b[..n];
    for i in 0..n {
        let row = &l[i * n..(i + 1) * n];
        let (done, rest) = b.split_at_mut(i);
        rest[0] = (rest[0] - dot(&row[..i], done)) * row[i];
    }
    for i in (0..n).rev() {
        let row = &l[i * n..(i + 1) * n];
        let (head, done) = b.split_at_mut(i + 1);
        head[i] = (head[i] - dot(&row[i + 1..], done)) * row[i];
    }
}

/// Solve the 2×2 system `a·x = b`; `None` when |det| ≤ tol·‖a‖².
pub fn solve2(a: [[f64; 2]; 2], b: [f64; 2], tol: f64) -> Option<[f64; 2]> {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let norm = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    if det.is_nan() || det.abs() <= tol * norm * norm {
        return None;
    }
    Some([
        (b[0] * a[1][1] - a[0][1] * b[1]) / det,
        (a[0][0] * b[1] - a[1][0] * b[0]) / det,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_and_damps() {
        // S = [[4, 2], [2, 3]], b = [2, 1] → x = [0.5, 0].
        let mut s = [4.0, 2.0, 2.0, 3.0];
        assert_eq!(cholesky_damped(&mut s, 2, 1e-12, 1e-6), Some(0.0));
        let mut b = [2.0, 1.0];
        cholesky_solve(&s, 2, &mut b);
        assert!((b[0] - 0.5).abs() < 1e-15 && b[1].abs() < 1e-15);
        // A rank-1 S gets damped, never NaN.
        let mut s = [1.0, 1.0, 1.0, 1.0];
        let l2 = cholesky_damped(&mut s, 2, 1e-9, 1e-6).unwrap();
        assert!(l2 > 0.0);
        let mut b = [1.0, 1.0];
        cholesky_solve(&s, 2, &mut b);
        assert!(b.iter().all(|x| x.is_finite()));
        let mut s = [f64::NAN, 0.0, 0.0, 1.0];
        assert_eq!(cholesky_damped(&mut s, 2, 1e-9, 1e-6), None);
    }

    #[test]
    fn products_and_solve2() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]; // 2×3
        let mut out = [0.0; 4];
        gram(&a, &mut out, 2, 3);
        assert_eq!(out, [14.0, 32.0, 32.0, 77.0]);
        let x = solve2([[2.0, 1.0], [1.0, 3.0]], [3.0, 5.0], 1e-12).unwrap();
        assert!((x[0] - 0.8).abs() < 1e-15 && (x[1] - 1.4).abs() < 1e-15);
        assert_eq!(solve2([[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0], 1e-12), None);
    }

    /// `S·x` for an n×n row-major `s`.
    fn apply(s: &[f64], x: &[f64], n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (0..n).map(|j| s[i * n + j] * x[j]).sum())
            .collect()
    }

    /// A rank-2 3×3 S = aᵀa + bᵀb, its largest diagonal entry last: the third pivot fails, and
    /// the solve uses the factor of S + λ²·I, λ² = damping·max|diag|, with S restored from
    /// the entries the failed attempt overwrote.
    #[test]
    fn a_failed_pivot_damps_the_original_matrix() {
        let (a, b) = ([1.0, 0.5, 2.0], [-0.5, 1.5, 3.0]);
        let s0: [f64; 9] = core::array::from_fn(|k| {
            let (i, j) = (k / 3, k % 3);
            a[i] * a[j] + b[i] * b[j]
        });
        assert_eq!([s0[0], s0[4], s0[8]], [1.25, 2.5, 13.0]);
        let mut s = s0;
        let l2 = cholesky_damped(&mut s, 3, 1e-9, 0.1).unwrap();
        assert_eq!(l2, 0.1 * 13.0);
        let rhs = [1.0, -2.0, 0.5];
        let mut x = rhs;
        cholesky_solve(&s, 3, &mut x);
        let mut damped = s0;
        for i in 0..3 {
            damped[i * 3 + i] += l2;
        }
        let r = apply(&damped, &x, 3);
        for i in 0..3 {
            assert!((r[i] - rhs[i]).abs() < 1e-12, "{r:?} vs {rhs:?}");
        }
    }

    /// The pivot threshold is `tol·max|diag|`: with max|diag| = 4 and tol = 10⁻³, a last pivot
    /// of 2·10⁻³ is damped (λ² = 0.1·4) and one of 8·10⁻³ is not.
    #[test]
    fn the_pivot_threshold_scales_with_the_largest_diagonal_entry() {
        for (pivot, l2) in [(2e-3, 0.4), (8e-3, 0.0)] {
            let mut s = [4.0, 2.0, 2.0, 1.0 + pivot];
            assert_eq!(cholesky_damped(&mut s, 2, 1e-3, 0.1), Some(l2), "{pivot}");
            let mut x = [1.0, 1.0];
            cholesky_solve(&s, 2, &mut x);
            let r = apply(&[4.0 + l2, 2.0, 2.0, 1.0 + pivot + l2], &x, 2);
            assert!(
                r.iter().all(|ri| (ri - 1.0).abs() < 1e-12),
                "{pivot}: {r:?}"
            );
        }
    }

    /// `solve2`'s singularity test is relative, |det| ≤ tol·‖a‖²: a matrix and the same matrix
    /// scaled by 10⁻³ or 10³ are refused or solved alike.
    #[test]
    fn solve2_refuses_by_a_relative_determinant() {
        for scale in [1e-3, 1.0, 1e3] {
            // det/‖a‖² = δ/(4 + δ)²: 6·10⁻⁹ and 6·10⁻⁵ against tol = 10⁻⁶.
            for (delta, solvable) in [(1e-7, false), (1e-3, true)] {
                let a = [[scale, 2.0 * scale], [2.0 * scale, (4.0 + delta) * scale]];
                let x = solve2(a, [scale, scale], 1e-6);
                assert_eq!(x.is_some(), solvable, "{scale}, {delta}");
                if let Some(x) = x {
                    for row in a {
                        let r = (row[0] * x[0] + row[1] * x[1]) / scale;
                        assert!((r - 1.0).abs() < 1e-9, "{scale}: {r}");
                    }
                }
            }
        }
    }
}

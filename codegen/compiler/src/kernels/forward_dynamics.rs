//! Forward dynamics of the plant (3.36): `𝓜·𝒱̇ = rhs`, with `rhs = [F_B0; τ_m; τ_p] − 𝒞·𝒱 − 𝒢`
//! (+ the aerodynamics (3.28) and whatever else the caller adds), solved in the DAG by a sparse
//! LᵀDL factorization of the CRBA mass matrix ([`super::crba::mass_exprs`]).
//!
//! The factorization is Featherstone's LTDL (*Rigid Body Dynamics Algorithms*, §6.5, "sparse
//! factorization exploiting branch-induced sparsity"): `𝓜 = Lᵀ·D·L`, L unit lower triangular
//! with the sparsity of the tree's degree-of-freedom parent array λ, D diagonal. With the DOFs in
//! the order of (3.10) — the base's six as a chain (λ(k) = k − 1), then the arm joints as a chain
//! on the base, then the rotors, each a leaf on the base (λ = 5) — every parent has a smaller
//! index than its children, so eliminating from the last DOF to the first creates no fill-in:
//!
//! ```text
//! for k = N_d−1 … 0:   D_k = H_kk
//!     for i in λ*(k):  a = H_ki / H_kk;  H_ij −= a·H_kj for j in {i} ∪ λ*(i);  L_ki = a
//! ```
//!
//! (λ*(k): the ancestors of k). Then `𝒱̇ = L⁻¹·D⁻¹·L⁻ᵀ·rhs` by one back and one forward
//! substitution along the same ancestor lists.
//!
//! What the generation-time pattern buys: a rotor touches only its ancestors' rows, that is the
//! base block (never the arm), and a split rotor's column `[0; λ·R0·a]` and diagonal λ are
//! constants ([`super::rotor_split`]), so its whole elimination folds to constants added to the
//! base's angular block (`addc` sums them before the symbols), and its substitutions cost three
//! fused multiply-adds each way and one product by the constant 1/λ. What is left symbolic is the
//! dense (6 + n)-square block of the base and the arm.
//!
//! The pattern is checked on the symbolic 𝓜 (every entry outside it a constant zero); if it
//! ever failed, the dense order λ(k) = k − 1 is used, which is correct for any 𝓜.

use super::chain::StandardInputs;
use super::crba::{addc, mass_exprs};
use crate::kernel::Kernel;
use crate::model::Model;
use crate::sym::{as_const, constant, section, var, Expr};

/// Name of the input holding the right-hand side `𝓜·𝒱̇`.
pub const RHS: &str = "rhs";

/// The degree-of-freedom parent array λ of (3.10)'s order: the base's six DOFs as a chain,
/// the arm joints as a chain on the last base DOF, each rotor a leaf on the last base DOF.
pub fn dof_parents(model: &Model) -> Vec<Option<usize>> {
    let n = model.n_arm();
    (0..model.n_dof())
        .map(|k| match k {
            0 => None,
            1..=6 => Some(k - 1),
            _ if k < 6 + n => Some(k - 1),
            _ => Some(5),
        })
        .collect()
}

/// The ancestors of `k` under `parents`, nearest first.
fn ancestors(parents: &[Option<usize>], k: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut at = parents[k];
    while let Some(i) = at {
        out.push(i);
        at = parents[i];
    }
    out
}

/// Whether every entry of the lower triangle of `h` outside the pattern of `parents` is a
/// constant zero (then the factorization along `parents` creates no fill-in).
fn pattern_holds(h: &[Expr], nd: usize, parents: &[Option<usize>]) -> bool {
    (0..nd).all(|k| {
        let anc = ancestors(parents, k);
        (0..k).all(|i| anc.contains(&i) || as_const(h[k * nd + i]) == Some(0.0))
    })
}

/// Section label of DOF k's block.
fn label(model: &Model, k: usize) -> String {
    let n = model.n_arm();
    if k < 6 {
        "Base".to_string()
    } else if k < 6 + n {
        format!("Link '{}'", model.arm[k - 6].body.link)
    } else {
        format!("Rotor '{}'", model.rotors[k - 6 - n].body.link)
    }
}

/// `𝒱̇ = 𝓜⁻¹·rhs` as expressions of `q` (inside 𝓜) and `rhs` (module doc).
pub fn solve_exprs(model: &Model, rhs: &[Expr]) -> Vec<Expr> {
    solve_exprs_with(model, mass_exprs(model), rhs)
}

/// `𝒱̇ = (𝓜 + UᵀU)⁻¹·rhs` with `u` the rows of U over the first 6 + n DOFs (base and arm),
/// row-major, `u.len()` a multiple of 6 + n. UᵀU adds to the dense base-and-arm block only,
/// so the factorization keeps the pattern of 𝓜 (module doc).
pub fn solve_exprs_added(model: &Model, u: &[Expr], rhs: &[Expr]) -> Vec<Expr> {
    let (nd, nl) = (model.n_dof(), 6 + model.n_arm());
    assert_eq!(u.len() % nl, 0, "U has 6 + n columns");
    let mut h = mass_exprs(model);
    section("Held object (𝓜 + UᵀU, base and arm block)".to_string());
    for k in 0..nl {
        for i in 0..=k {
            for row in u.chunks(nl) {
                h[k * nd + i] = addc(h[k * nd + i], row[k] * row[i]);
            }
        }
    }
    solve_exprs_with(model, h, rhs)
}

/// The LᵀDL solve of the symmetric `h` (row-major N_d², lower triangle read) for `rhs`.
fn solve_exprs_with(model: &Model, h: Vec<Expr>, rhs: &[Expr]) -> Vec<Expr> {
    let nd = model.n_dof();
    let mut parents = dof_parents(model);
    if !pattern_holds(&h, nd, &parents) {
        parents = (0..nd).map(|k| k.checked_sub(1)).collect();
    }
    let anc: Vec<Vec<usize>> = (0..nd).map(|k| ancestors(&parents, k)).collect();

    // Lower triangle, w[k][i] for i ≤ k; overwritten by L (below the diagonal).
    let mut w: Vec<Vec<Expr>> = (0..nd)
        .map(|k| (0..=k).map(|i| h[k * nd + i]).collect())
        .collect();
    let mut inv_d = vec![constant(0.0); nd];
    for k in (0..nd).rev() {
        section(format!("{} (LᵀDL factorization)", label(model, k)));
        inv_d[k] = 1.0 / w[k][k];
        for (p, &i) in anc[k].iter().enumerate() {
            let a = w[k][i] * inv_d[k];
            // H_ij −= a·H_kj for j = i and i's ancestors (those of k after i).
            for &j in std::iter::once(&i).chain(&anc[k][p + 1..]) {
                w[i][j] = addc(w[i][j], -(a * w[k][j]));
            }
            w[k][i] = a;
        }
    }

    // Lᵀ·z = rhs from the leaves, then D, then L·𝒱̇ = y from the base.
    let mut z = rhs.to_vec();
    for k in (0..nd).rev() {
        section(format!("{} (back substitution)", label(model, k)));
        for &i in &anc[k] {
            z[i] = addc(z[i], -(w[k][i] * z[k]));
        }
    }
    let mut x: Vec<Expr> = Vec::with_capacity(nd);
    for k in 0..nd {
        section(format!("{} (forward substitution)", label(model, k)));
        let mut xk = z[k] * inv_d[k];
        for &i in &anc[k] {
            xk = addc(xk, -(w[k][i] * x[i]));
        }
        x.push(xk);
    }
    x
}

pub fn kernel(model: &Model) -> Kernel {
    let nd = model.n_dof();
    let rhs: Vec<Expr> = (0..nd).map(|k| var(RHS, k)).collect();
    let accel = solve_exprs(model, &rhs);
    Kernel::new(
        "forward_dynamics",
        "Forward dynamics of (3.36): 𝒱̇ = 𝓜⁻¹·rhs, 𝓜 of (3.37) by CRBA, factorized as LᵀDL with \
         the tree's branch-induced sparsity (Featherstone, RBDA §6.5; rotors are leaves on the \
         base).",
    )
    .joint_positions_input(model)
    .input(
        RHS,
        nd,
        "𝓜·𝒱̇ = [F_B0; τ_m; τ_p] − 𝒞·𝒱 − 𝒢 (+ aerodynamics), length N_d",
    )
    .output("accel", accel, "𝒱̇ = [V̇_B0; q̈_m; q̈_p] (3.17), length N_d")
    .batched()
}

/// Name of the input holding the rows of U in [`held_kernel`].
pub const U: &str = "u";

/// Rows of U in [`held_kernel`]: a body's linear and angular rows (√m·J_v, √i·J_ω).
pub const U_ROWS: usize = 6;

/// Forward dynamics with a body held by the last arm link (the simulator's grasped object):
/// `𝒱̇ = (𝓜 + UᵀU)⁻¹·rhs`, U of [`U_ROWS`] × (6 + n), in one factorization where the
/// Woodbury identity on [`kernel`] would take seven solves.
pub fn held_kernel(model: &Model) -> Kernel {
    let (nd, nl) = (model.n_dof(), 6 + model.n_arm());
    let u: Vec<Expr> = (0..U_ROWS * nl).map(|k| var(U, k)).collect();
    let rhs: Vec<Expr> = (0..nd).map(|k| var(RHS, k)).collect();
    let accel = solve_exprs_added(model, &u, &rhs);
    Kernel::new(
        "forward_dynamics_held",
        "Forward dynamics of (3.36) with a held body: 𝒱̇ = (𝓜 + UᵀU)⁻¹·rhs, UᵀU added to \
         the base-and-arm block of the CRBA 𝓜 before the same sparse LᵀDL.",
    )
    .joint_positions_input(model)
    .input(
        U,
        U_ROWS * nl,
        "U, 6 × (6 + n) row-major: the held body's rows √m·J_v and √i·J_ω over the base and \
         arm DOFs (its Jacobian has no rotor columns)",
    )
    .input(
        RHS,
        nd,
        "the right-hand side as for forward_dynamics, length N_d",
    )
    .output("accel", accel, "𝒱̇ = [V̇_B0; q̈_m; q̈_p] (3.17), length N_d")
}

//! The second-order nonholonomic constraints of VDC as linear equations in the required
//! generalized acceleration 𝒱̇^(r): `𝒜·𝒱̇^(r) = ℬ`.
//!
//! - Rotors lumped (chapter 6): (6.20) `F_x,B0^(r) = F_y,B0^(r) = 0` gives (6.24)–(6.26),
//!   `𝒜 = 𝓛·𝓤_B0·M̂_e·𝒥_e` (2 × (n+6)),
//!   `ℬ = −𝓛·𝓤_B0·[M̂_e·𝒥̇_e·𝒱^(r) + Ĉ_e·𝒥_e·𝒱^(r) + Ĝ_e + 𝒦_e·𝒥_e·(𝒱^(r) − 𝒱)]`.
//!   Scenario I solves these rows for `d/dt v_x,y^(r)`; Scenario III solves the *same* rows for
//!   the roll and pitch rates (§6.4, last paragraph), so the controller picks columns, not rows.
//! - Rotors as bodies (chapter 8): (8.6) `F_B0^(r) = 0` in all six directions gives (8.10)–(8.11),
//!   `𝒜 = 𝓤_B0·M̂_e·𝒥_e` (6 × N_d), `ℬ = 𝓤_P^B0·𝓕_p^aero − 𝓤_B0·[…]`.
//!
//! Route. `F_B0^(r)` ([`base_required_wrench`]) is affine in 𝒱̇^(r). It is built symbolically
//! through the same chain the controller runs — required-velocity propagation (6.12)/(8.2) and
//! its time derivative, local control laws `F*_α = Y_α·θ̂_α + K_α·(V_α^(r) − V_α)` (4.1) with the
//! linear-in-θ dynamics of [`super::regressor`], the backward recursion (6.18)/(8.4).
//!
//! - `ℬ = −F_B0^(r)|_(𝒱̇^(r) = 0)`: that builder with constant zeros for 𝒱̇^(r).
//! - `𝒜 = ∂F_B0^(r)/∂𝒱̇^(r)` is computed by composite inertias, the first block row of the
//!   composite-rigid-body algorithm written for M̂(θ̂): the base columns are the composite M̂ of
//!   the system at B0, the column of joint j is `U_Bj^B0·M̂ᶜ_j·s_j`. The unit test checks it
//!   against [`crate::sym::partials`] of the recursion with 𝒱̇^(r) as variables, which costs
//!   3–5 times more operations.
//!
//! So `𝒜·𝒱̇^(r) − ℬ = F_B0^(r)` whatever θ̂ and K (the `dag_parity_vdc` tests check it too).
//!
//! Required rates are those of [`super::vdc::required_motion`] (measured q̇ in the 𝒥̇_e term);
//! a controller that feeds `regressor_products` from the `required_motion` kernels is
//! consistent with 𝒜 and ℬ.
//!
//! Gains: `K_α` is diagonal, 6 entries per body, as in every gain table of the thesis
//! (Tables 11.2–11.4).

use super::chain::StandardInputs;
use super::chain::{bodies, inputs, propagate};
use super::inverse_dynamics::gravity_in_base;
use super::regressor::{dynamics, inertia_about_origin, theta_vars, Theta};
use super::spatial::{
    add, cross, dot, mat_vec, motion_axis, scale, sub, Spatial, Transform, M3, V3,
};
use super::vdc::{aero_wrenches, required_interaction_wrenches, required_motion};
use crate::kernel::Kernel;
use crate::model::{Model, N_THETA};
use crate::sym::{constant, partials, section, var, Expr};

/// Input and output names of the constraint kernels.
pub mod names {
    /// Required generalized velocity 𝒱^(r) (6.7)/(8.1).
    pub const VR: &str = super::super::vdc::names::VR;
    /// Parameter estimates θ̂_α, 13 per body.
    pub const THETA: &str = super::super::regressor::names::THETA;
    /// Diagonal gains K_α, 6 per body.
    pub const GAINS: &str = "k";
    /// Rotor speeds for the aerodynamic wrenches (3.28).
    pub const ROTOR_SPEED: &str = super::super::vdc::names::ROTOR_SPEED;
    /// 𝒱̇^(r) as variables (the unit test differentiates by them); not an input of these kernels.
    pub const DVR: &str = super::super::vdc::names::DVR;
    /// Output 𝒜, row-major.
    pub const A: &str = "a_con";
    /// Output ℬ.
    pub const B: &str = "b_con";
    /// Output ∂ℬ/∂q̇_p^(r) of the rotor kernel.
    pub const B_SPEED: &str = "b_speed";
}

/// `F_B0^(r)` of (6.22) / (8.8) as a function of 𝒱̇^(r) `dvr`, all other quantities read from the
/// kernel inputs.
pub fn base_required_wrench(
    model: &Model,
    with_rotors: bool,
    dvr: &dyn Fn(usize) -> Expr,
) -> Spatial {
    let chain = bodies(model, with_rotors);
    let v = |c| var(inputs::V, c);
    let vr = |c| var(names::VR, c);
    let (twists, _) = propagate(
        &chain,
        Spatial::from_slice(&(0..6).map(v).collect::<Vec<_>>()),
        None,
        &v,
        &v,
    );
    let (required, rates) = required_motion(&chain, &vr, dvr, &v, Some(gravity_in_base()));
    let net: Vec<Spatial> = chain
        .iter()
        .enumerate()
        .map(|(k, b)| {
            section(b.label("local control law (4.1)"));
            let theta = theta_vars(names::THETA, k);
            let gain = |i| var(names::GAINS, 6 * k + i);
            let s_lin = sub(&required[k].lin, &twists[k].lin);
            let s_ang = sub(&required[k].ang, &twists[k].ang);
            let feedback = Spatial {
                lin: std::array::from_fn(|i| gain(i) * s_lin[i]),
                ang: std::array::from_fn(|i| gain(3 + i) * s_ang[i]),
            };
            dynamics(&theta, &twists[k].ang, &required[k], &rates[k]).add(&feedback)
        })
        .collect();
    let aero = if with_rotors {
        aero_wrenches(model)
    } else {
        Vec::new()
    };
    required_interaction_wrenches(&chain, net, &aero)[0]
}

/// A spatial inertia `[[m·I, −S(h)], [S(h), I_o]]` (linear-first), the form of M̂(θ̂):
/// `m = θ1`, `h = (θ2, θ3, θ4)`, `I_o = I_o(θ)`. Any θ̂, physical or not, has this form, and so
/// has the congruence `U·M̂·Uᵀ`.
#[derive(Clone, Copy)]
struct SpatialInertia {
    m: Expr,
    h: V3,
    /// Symmetric; only `i ≤ j` entries are computed, the others mirror them.
    i_o: M3,
}

impl SpatialInertia {
    fn of_theta(t: &Theta) -> Self {
        SpatialInertia {
            m: t[0],
            h: [t[1], t[2], t[3]],
            i_o: inertia_about_origin(t),
        }
    }

    fn add(&self, o: &SpatialInertia) -> Self {
        SpatialInertia {
            m: self.m + o.m,
            h: add(&self.h, &o.h),
            i_o: std::array::from_fn(|i| std::array::from_fn(|j| self.i_o[i][j] + o.i_o[i][j])),
        }
    }

    /// `M·x`.
    fn times(&self, x: &Spatial) -> Spatial {
        Spatial {
            lin: sub(&scale(self.m, &x.lin), &cross(&self.h, &x.ang)),
            ang: add(&cross(&self.h, &x.lin), &mat_vec(&self.i_o, &x.ang)),
        }
    }

    /// `U·M·Uᵀ`: the same body seen from the parent frame (parallel-axis theorem with a first
    /// moment): `h' = R·h + m·p`,
    /// `I_o' = R·I_o·Rᵀ + m·(|p|²·I − p·pᵀ) + 2(p·Rh)·I − p·(Rh)ᵀ − (Rh)·pᵀ`.
    fn seen_from_parent(&self, u: &Transform) -> Self {
        let p = u.translation();
        let rh = u.to_parent(&self.h);
        // R·I_o·Rᵀ = R·(R·I_o)ᵀ: columns of R·I_o, then R times its rows.
        let cols: Vec<V3> = (0..3)
            .map(|j| u.to_parent(&[self.i_o[0][j], self.i_o[1][j], self.i_o[2][j]]))
            .collect();
        let rows: Vec<V3> = (0..3)
            .map(|i| u.to_parent(&[cols[0][i], cols[1][i], cols[2][i]]))
            .collect();
        let pp = dot(&p, &p);
        let prh = dot(&p, &rh);
        let mut i_o = [[constant(0.0); 3]; 3];
        for i in 0..3 {
            for j in i..3 {
                let diag = if i == j {
                    self.m * pp + 2.0 * prh
                } else {
                    constant(0.0)
                };
                let x = rows[j][i] + diag - self.m * (p[i] * p[j]) - p[i] * rh[j] - rh[i] * p[j];
                i_o[i][j] = x;
                i_o[j][i] = x;
            }
        }
        SpatialInertia {
            m: self.m,
            h: add(&rh, &scale(self.m, &p)),
            i_o,
        }
    }
}

/// 𝒜 = 𝓤_B0·M̂_e·𝒥_e by composite inertias (the CRBA's first block row): base columns are the
/// composite M̂ of the whole system at B0, the column of joint j is `U_Bj^B0·M̂ᶜ_j·s_j` with
/// M̂ᶜ_j the composite of j's subtree in j. Rows 0..6, columns 0..n_dof, row-major.
fn composite_a(model: &Model, with_rotors: bool) -> Vec<Vec<Expr>> {
    let chain = bodies(model, with_rotors);
    let n_dof = if with_rotors {
        model.n_dof()
    } else {
        6 + model.n_arm()
    };
    let mut ic: Vec<SpatialInertia> = (0..chain.len())
        .map(|k| SpatialInertia::of_theta(&theta_vars(names::THETA, k)))
        .collect();
    for k in (1..chain.len()).rev() {
        section(chain[k].label("composite inertia"));
        let p = chain[k].parent.expect("non-base");
        let moved = ic[k].seen_from_parent(chain[k].transform.as_ref().expect("non-base"));
        ic[p] = ic[p].add(&moved);
    }
    let mut cols = vec![vec![constant(0.0); 6]; n_dof];
    for (c, col) in cols.iter_mut().enumerate().take(6) {
        let e = Spatial::from_slice(
            &(0..6)
                .map(|i| constant(if i == c { 1.0 } else { 0.0 }))
                .collect::<Vec<_>>(),
        );
        *col = ic[0].times(&e).to_vec();
    }
    for (k, b) in chain.iter().enumerate() {
        let Some((joint, c)) = b.joint else { continue };
        section(b.label("constraint column"));
        let mut w = ic[k].times(&motion_axis(joint));
        let mut at = k;
        while let Some(p) = chain[at].parent {
            w = chain[at]
                .transform
                .as_ref()
                .expect("non-base")
                .wrench_to_parent(&w);
            at = p;
        }
        cols[c] = w.to_vec();
    }
    (0..6)
        .map(|r| cols.iter().map(|col| col[r]).collect())
        .collect()
}

/// `(𝒜, ℬ)` restricted to `rows` of F_B0 (0..3 force, 3..6 moment), 𝒜 row-major.
fn matrices(model: &Model, with_rotors: bool, rows: &[usize]) -> (Vec<Expr>, Vec<Expr>) {
    let a_rows = composite_a(model, with_rotors);
    let a = rows
        .iter()
        .flat_map(|&r| a_rows[r].iter().copied())
        .collect();
    let zero = base_required_wrench(model, with_rotors, &|_| constant(0.0)).to_vec();
    section("Constraint vector B (6.26), (8.11)");
    let b = rows.iter().map(|&r| -zero[r]).collect();
    (a, b)
}

fn constraint_kernel(
    model: &Model,
    with_rotors: bool,
    rows: &[usize],
    name: &str,
    doc: &str,
) -> Kernel {
    let n_bodies = bodies(model, with_rotors).len();
    let n_dof = if with_rotors {
        model.n_dof()
    } else {
        6 + model.n_arm()
    };
    let (a, b) = matrices(model, with_rotors, rows);
    let velocity = if with_rotors {
        "[V_B0; q̇_m; q̇_p] (3.10)"
    } else {
        "[V_B0; q̇_m] (6.1)"
    };
    let row_names = rows
        .iter()
        .map(|&r| ["fx", "fy", "fz", "mx", "my", "mz"][r])
        .collect::<Vec<_>>()
        .join(", ");
    let mut k = Kernel::new(name, doc)
        .euler_input()
        .joint_positions_input(model)
        .input(
            inputs::V,
            n_dof,
            &format!("measured generalized velocity 𝒱 = {velocity}, V_B0 in B0"),
        )
        .input(
            names::VR,
            n_dof,
            &format!("required generalized velocity 𝒱^(r), same layout as 𝒱 = {velocity}"),
        )
        .input(
            names::THETA,
            N_THETA * n_bodies,
            "parameter estimates θ̂_α, 13 per body in the order of (3.12)",
        )
        .input(
            names::GAINS,
            6 * n_bodies,
            "diagonal gains K_α of (4.1), 6 per body in the order of (3.12)",
        );
    if with_rotors {
        k = k.input(
            names::ROTOR_SPEED,
            model.n_rotors(),
            "rotor speeds for the aerodynamic wrenches (3.28) (rad/s)",
        );
    }
    let b_speed = with_rotors.then(|| {
        section("∂ℬ/∂q̇_p^(r) (8.11): the rotor-speed Newton step of the controller");
        let nl = 6 + model.n_arm();
        let columns: Vec<Vec<Expr>> = (0..model.n_rotors())
            .map(|i| partials(&b, var(names::VR, nl + i)))
            .collect();
        (0..rows.len())
            .flat_map(|r| columns.iter().map(move |c| c[r]))
            .collect::<Vec<Expr>>()
    });
    let k = k
        .output(
            names::A,
            a,
            &format!(
            "𝒜, {} × {n_dof} row-major, rows [{row_names}] of F_B0^(r), columns the entries of \
             d𝒱^(r)/dt",
            rows.len()
        ),
        )
        .output(
            names::B,
            b,
            &format!("ℬ, rows [{row_names}]: 𝒜·d𝒱^(r)/dt − ℬ = F_B0^(r) on those rows"),
        );
    match b_speed {
        Some(bs) => k.output(
            names::B_SPEED,
            bs,
            "∂ℬ/∂q̇_p^(r), 6 × m row-major: how ℬ changes with the required rotor speeds in 𝒱^(r) \
             (ℬ is affine in them; the aerodynamic wrench of the rotor_speed input is not \
             included)",
        ),
        None => k,
    }
}

/// `constraint_matrices`: (6.25)–(6.26), rotors lumped, rows x and y of F_B0^(r).
pub fn kernel(model: &Model) -> Kernel {
    constraint_kernel(
        model,
        false,
        &[0, 1],
        "constraint_matrices",
        "Second-order nonholonomic constraints with the rotors lumped into the base: (6.20) \
         F_x,B0^(r) = F_y,B0^(r) = 0 as A·d𝒱^(r)/dt = B, (6.24)-(6.26); A = ∂F_B0^(r)/∂(d𝒱^(r)/dt) \
         by symbolic differentiation, B = −F_B0^(r) at d𝒱^(r)/dt = 0.",
    )
}

/// `constraint_matrices_full`: all six rows of F_B0^(r), rotors lumped (for controllers that
/// constrain other directions).
pub fn full_kernel(model: &Model) -> Kernel {
    constraint_kernel(
        model,
        false,
        &[0, 1, 2, 3, 4, 5],
        "constraint_matrices_full",
        "F_B0^(r) = A·d𝒱^(r)/dt − B in all six rows, rotors lumped into the base ((6.22)-(6.26) \
         without the row selection 𝓛).",
    )
}

/// `constraint_matrices_rotors`: (8.10)–(8.11), rotors as bodies, all six rows (8.6).
pub fn rotor_kernel(model: &Model) -> Kernel {
    constraint_kernel(
        model,
        true,
        &[0, 1, 2, 3, 4, 5],
        "constraint_matrices_rotors",
        "Second-order nonholonomic constraints with the rotors as bodies: (8.6) F_B0^(r) = 0 as \
         A·d𝒱^(r)/dt = B, (8.8)-(8.11), aerodynamic wrenches (3.28) included in B.",
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::{eval, op_counts, partials, reset, Var};

    /// The composite-inertia 𝒜 is the Jacobian ∂F_B0^(r)/∂𝒱̇^(r) of the symbolic recursion,
    /// and 3–5 times cheaper.
    #[test]
    fn composite_a_is_the_derivative_of_the_base_wrench() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots");
        for robot in ["quad_arm6", "thesis_sim_octo_arm2"] {
            let model = crate::load_model(format!("{dir}/{robot}.urdf")).unwrap();
            for with_rotors in [false, true] {
                reset();
                let n_dof = if with_rotors {
                    model.n_dof()
                } else {
                    6 + model.n_arm()
                };
                let f = base_required_wrench(&model, with_rotors, &|c| var(names::DVR, c)).to_vec();
                let columns: Vec<Vec<Expr>> = (0..n_dof)
                    .map(|c| partials(&f, var(names::DVR, c)))
                    .collect();
                let by_diff: Vec<Expr> = (0..6)
                    .flat_map(|r| columns.iter().map(move |col| col[r]))
                    .collect();
                let composite: Vec<Expr> = composite_a(&model, with_rotors).concat();
                let value = |v: &Var| ((v.index * 7 + v.group.len() * 3) % 11) as f64 * 0.1 - 0.4;
                let (x, y) = (eval(&by_diff, &value), eval(&composite, &value));
                let diff = x
                    .iter()
                    .zip(&y)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(diff < 1e-12, "{robot} rotors {with_rotors}: {diff:e}");
                let (cd, cc) = (op_counts(&by_diff).total(), op_counts(&composite).total());
                assert!(
                    cc < cd,
                    "{robot} rotors {with_rotors}: composite {cc} ops, derivative {cd}"
                );
            }
        }
    }
}

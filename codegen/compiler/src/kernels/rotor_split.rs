//! Rotors split into a constant body and a spin term, so that their angles drop out of the
//! base-side dynamics (issue 16).
//!
//! A rotor P_j spinning about a frame axis `a = σ·e_k` of its joint frame, with its centre of
//! mass on the axis and `a` a principal axis of its inertia, has the rotational inertia (about
//! its centre of mass, in the joint frame at angle q)
//!
//! ```text
//! I(q) = Ī + Δ(q),   Ī = I_perp·(1 − a·aᵀ) + λ·a·aᵀ   (axisymmetric, constant),
//! Δ(q) = d'·(e_u·e_uᵀ − e_v·e_vᵀ) + e'·(e_u·e_vᵀ + e_v·e_uᵀ),
//! d' = d·cos 2q − σ·e·sin 2q,   e' = σ·d·sin 2q + e·cos 2q,
//! ```
//!
//! (cos 2q = 1 − 2·sin² q, sin 2q = 2·cos q·sin q in the generated code) with (u, v, k) cyclic, `d = (I_uu − I_vv)/2`, `e = I_uv` of the rotor's inertia at q = 0 and
//! λ = I_kk its axial inertia. A two-blade propeller has `d ≠ 0` (its inertia is not
//! axisymmetric); a disc has `d = e = 0` and Δ vanishes.
//!
//! - The constant part Ī (mass, centre of mass, Ī) does not depend on q: it is welded into the
//!   base at generation time ([`lumped_base`]).
//! - What is left of the rotor's wrench (3.21) on the base, with V_J = the base twist seen in
//!   the joint frame J, is a pure moment (the linear terms of Ī cancel, Δ has no mass):
//!
//! ```text
//! n_j = λ·(a·q̈ + q̇·ω_J × a) + Δ(q)·α' + ω_r × (Δ(q)·ω_J),
//! α' = α_J + q̇·ω_J × a,   ω_r = ω_J + a·q̇,
//! τ_p = λ·(a·α_J + q̈) + a·(ω_r × Δ(q)·ω_J)      (the rotor's row of (3.32)),
//! ```
//!
//!   the gyroscopic moment `λ·q̇·ω × a` of Featherstone's rotor example (RBDA §9.5) plus the
//!   blade terms of Δ. The base gets `R0·n_j` ([`SplitRotor::spin_moment`] for the blade
//!   terms, [`axial_moments`] for the axial ones, summed over rotors of the same axis first).
//! - In the mass matrix (3.37) the rotor's column is the constant `[0; λ·R0·a]` and its
//!   composite inertia adds `R0·Δ(q)·R0ᵀ` to the base block ([`delta_sum_in_base`]); rotors of
//!   the same kind (geometry and blade inertia) share it, of `Σ sin² q_j` and `Σ cos q_j·sin q_j`.
//!
//! A rotor that does not meet the conditions (tilted axis, off-axis centre of mass, axis not
//! principal) returns `None` from [`split`] and stays a body of the general recursion.

// Index loops over symmetric 3×3 matrices read like the formulas.
#![allow(clippy::needless_range_loop)]

use super::spatial::{add, cross, dot, m3, mat_t_vec, mat_vec, scale, V3};
use crate::model::{Inertia, JointKind, Model};
use crate::sym::{constant, Expr};
use nalgebra::{Matrix3, Vector3};

/// A rotor that meets the conditions of the module doc.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitRotor {
    /// Index j into `Model::rotors`.
    pub index: usize,
    /// The joint axis is `sign·e_axis` in the joint frame.
    pub axis: usize,
    pub sign: f64,
    /// Orientation R0 of the joint frame in B0.
    pub r0: Matrix3<f64>,
    /// λ: the inertia about the spin axis.
    pub axial: f64,
    /// d and e of Δ at q = 0 (module doc).
    pub d: f64,
    pub e: f64,
    /// The constant part (mass, centre of mass and Ī) in B0.
    pub mean: Inertia,
}

/// Relative tolerance of the conditions (entries compared with the largest one).
const TOL: f64 = 1e-12;

/// The split of rotor `j`, if its axis is a frame axis, its centre of mass lies on the axis and
/// the axis is a principal axis of its inertia (up to `TOL`).
pub fn split(model: &Model, j: usize) -> Option<SplitRotor> {
    let rotor = &model.rotors[j];
    let joint = &rotor.joint;
    if joint.kind != JointKind::Revolute {
        return None;
    }
    let a = joint.axis;
    let k = (0..3).find(|&k| a[k].abs() == 1.0)?;
    if (0..3).any(|i| i != k && a[i] != 0.0) {
        return None;
    }
    let (u, v) = ((k + 1) % 3, (k + 2) % 3);
    let body = &rotor.body.inertia;
    let ic = body.inertia_com;
    let scale_i = ic.abs().max().max(f64::MIN_POSITIVE);
    let scale_c = body.com.abs().max().max(1.0);
    let off_axis = body.com[u].abs().max(body.com[v].abs());
    let coupling = ic[(u, k)].abs().max(ic[(v, k)].abs());
    if off_axis > TOL * scale_c || coupling > TOL * scale_i {
        return None;
    }
    let d = 0.5 * (ic[(u, u)] - ic[(v, v)]);
    let e = ic[(u, v)];
    let perp = 0.5 * (ic[(u, u)] + ic[(v, v)]);
    let mut mean_com = Matrix3::zeros();
    mean_com[(u, u)] = perp;
    mean_com[(v, v)] = perp;
    mean_com[(k, k)] = ic[(k, k)];
    let mut com = Vector3::zeros();
    com[k] = body.com[k];
    let mean = Inertia {
        mass: body.mass,
        com,
        inertia_com: mean_com,
    }
    .expressed_in_parent(&joint.origin);
    Some(SplitRotor {
        index: j,
        axis: k,
        sign: a[k],
        r0: joint.origin.rotation,
        axial: ic[(k, k)],
        d,
        e,
        mean,
    })
}

/// [`split`] of every rotor, in order.
pub fn split_all(model: &Model) -> Vec<Option<SplitRotor>> {
    (0..model.n_rotors()).map(|j| split(model, j)).collect()
}

/// The base with the constant parts of the split rotors welded in (parallel-axis theorem).
/// Entries that cancel to rounding residue (the centre of mass of a symmetric rotor ring, say,
/// 1e-18 m from the axis) are set to zero, so that they fold: a change far below the parity
/// tolerance.
pub fn lumped_base(model: &Model, split: &[Option<SplitRotor>]) -> Inertia {
    let parts: Vec<&Inertia> = std::iter::once(&model.base.inertia)
        .chain(split.iter().flatten().map(|r| &r.mean))
        .collect();
    let mut out = parts
        .iter()
        .skip(1)
        .fold(*parts[0], |acc, r| acc.combined(r));
    if out.mass <= 0.0 {
        return out;
    }
    let reach = parts.iter().map(|p| p.mass * p.com.norm()).sum::<f64>() / out.mass;
    out.com = out
        .com
        .map(|c| if c.abs() <= 1e-14 * reach { 0.0 } else { c });
    let scale = out.inertia_com.abs().max();
    out.inertia_com = out
        .inertia_com
        .map(|x| if x.abs() <= 1e-14 * scale { 0.0 } else { x });
    out
}

impl SplitRotor {
    /// The unit axis a in the joint frame.
    pub fn axis_vector(&self) -> Vector3<f64> {
        let mut a = Vector3::zeros();
        a[self.axis] = self.sign;
        a
    }

    /// (d', e') of the sum of Δ over `count` rotors of this kind from `Σ sin² q` and
    /// `Σ cos q·sin q`: with `cos 2q = 1 − 2·sin² q` and `sin 2q = 2·cos q·sin q` (module doc),
    /// `d' = d − 2d·sin² q − 2σe·cos q sin q`, `e' = e − 2e·sin² q + 2σd·cos q sin q`. Written
    /// with the sin and cos of q itself, so that they come from the kernel's one vectorised
    /// sin/cos call of all input angles.
    fn delta_coefficients(&self, count: f64, s2: Expr, cs: Expr) -> (Expr, Expr) {
        let (d, e, s) = (self.d, self.e, self.sign);
        (
            constant(count * d) - (2.0 * d) * s2 - (2.0 * s * e) * cs,
            constant(count * e) - (2.0 * e) * s2 + (2.0 * s * d) * cs,
        )
    }

    /// Δ as a symmetric matrix in the joint frame from its coefficients.
    fn delta_matrix(&self, dp: Expr, ep: Expr) -> [[Expr; 3]; 3] {
        let (u, v) = ((self.axis + 1) % 3, (self.axis + 2) % 3);
        let mut m = [[constant(0.0); 3]; 3];
        m[u][u] = dp;
        m[v][v] = -dp;
        m[u][v] = ep;
        m[v][u] = ep;
        m
    }

    /// Δ(q) in the joint frame.
    pub fn delta(&self, q: Expr) -> [[Expr; 3]; 3] {
        let (s, c) = (q.sin(), q.cos());
        let (dp, ep) = self.delta_coefficients(1.0, s * s, c * s);
        self.delta_matrix(dp, ep)
    }

    /// Same rotor geometry and Δ: rotors whose Δ terms can be summed before they are scaled.
    fn same_kind(&self, o: &SplitRotor) -> bool {
        self.axis == o.axis
            && self.sign == o.sign
            && self.r0 == o.r0
            && self.d == o.d
            && self.e == o.e
    }

    /// The blade part of the rotor's moment on the base, `R0·(Δ·α' + ω_r × Δ·ω_J)`, and its
    /// effort τ_p (module doc), given the base angular velocity and acceleration in B0 and the
    /// rotor's q, q̇, q̈. The axial part `λ·R0·(a·q̈ + q̇·ω_J × a)` is [`axial_moments`].
    pub fn spin_moment(
        &self,
        omega_b: &V3,
        alpha_b: &V3,
        q: Expr,
        qd: Expr,
        qdd: Expr,
    ) -> (V3, Expr) {
        let r0 = m3(&self.r0);
        let a = super::spatial::v3(&self.axis_vector());
        let w = mat_t_vec(&r0, omega_b);
        let al = mat_t_vec(&r0, alpha_b);
        let mut tau = constant(self.axial) * (dot(&a, &al) + qdd);
        let mut n = [constant(0.0); 3];
        if self.d != 0.0 || self.e != 0.0 {
            let delta = self.delta(q);
            let alpha_p = add(&al, &scale(qd, &cross(&w, &a)));
            let dw = mat_vec(&delta, &w);
            let w_r = add(&w, &scale(qd, &a));
            let gyro = cross(&w_r, &dw);
            n = add(&mat_vec(&delta, &alpha_p), &gyro);
            tau += dot(&a, &gyro);
        }
        (mat_vec(&r0, &n), tau)
    }

    /// `b = λ·R0·a`: the rotor's axial inertia along its axis, in B0.
    fn axial_in_base(&self) -> Vector3<f64> {
        self.r0 * self.axis_vector() * self.axial
    }
}

/// `Σ_j λ_j·R0_j·(a_j·q̈_j + q̇_j·ω_J × a_j) = Σ_j (b_j·q̈_j + q̇_j·ω_B0 × b_j)` with
/// `b_j = λ_j·R0_j·a_j`: the axial (gyroscopic) moments of the split rotors on the base
/// (Featherstone, RBDA §9.5). Rotors with the same b share one product, of `Σ q̇_j` and `Σ q̈_j`.
pub fn axial_moments(
    rotors: &[&SplitRotor],
    omega_b: &V3,
    qd: &dyn Fn(usize) -> Expr,
    qdd: &dyn Fn(usize) -> Expr,
) -> V3 {
    let mut groups: Vec<(Vector3<f64>, Expr, Expr)> = Vec::new();
    for r in rotors {
        let b = r.axial_in_base();
        let (v, a) = (qd(r.index), qdd(r.index));
        match groups.iter_mut().find(|g| g.0 == b) {
            Some(g) => {
                g.1 += v;
                g.2 += a;
            }
            None => groups.push((b, v, a)),
        }
    }
    let mut out = [constant(0.0); 3];
    for (b, sum_qd, sum_qdd) in groups {
        let b = super::spatial::v3(&b);
        out = add(
            &out,
            &add(&scale(sum_qdd, &b), &scale(sum_qd, &cross(omega_b, &b))),
        );
    }
    out
}

/// `Σ_j R0_j·Δ_j(q_j)·R0_jᵀ` over the split rotors, in B0: rotors of the same kind share one
/// Δ, of `Σ sin² q_j` and `Σ cos q_j·sin q_j`.
pub fn delta_sum_in_base(rotors: &[&SplitRotor], q: &dyn Fn(usize) -> Expr) -> [[Expr; 3]; 3] {
    // (rotor, count, Σ sin² q, Σ cos q·sin q) per kind.
    let mut groups: Vec<(&SplitRotor, f64, Expr, Expr)> = Vec::new();
    for r in rotors.iter().filter(|r| r.d != 0.0 || r.e != 0.0) {
        let qj = q(r.index);
        let (s, c) = (qj.sin(), qj.cos());
        let (s2, cs) = (s * s, c * s);
        match groups.iter_mut().find(|g| g.0.same_kind(r)) {
            Some(g) => {
                g.1 += 1.0;
                g.2 += s2;
                g.3 += cs;
            }
            None => groups.push((r, 1.0, s2, cs)),
        }
    }
    let mut out = [[constant(0.0); 3]; 3];
    for (r, count, s2, cs) in groups {
        let (dp, ep) = r.delta_coefficients(count, s2, cs);
        let local = r.delta_matrix(dp, ep);
        let r0 = m3(&r.r0);
        // R0·Δ·R0ᵀ, upper triangle, mirrored.
        let t: [[Expr; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                (0..3).fold(constant(0.0), |acc, l| acc + r0[i][l] * local[l][j])
            })
        });
        for i in 0..3 {
            for j in i..3 {
                let x = (0..3).fold(constant(0.0), |acc, l| acc + t[i][l] * r0[j][l]);
                out[i][j] += x;
                out[j][i] = out[i][j];
            }
        }
    }
    out
}

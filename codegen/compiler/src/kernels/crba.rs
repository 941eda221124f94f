//! The generalized mass matrix 𝓜 of (3.36)–(3.37) by the composite-rigid-body algorithm
//! (Featherstone, *Rigid Body Dynamics Algorithms*, §6.2, Table 6.2, with the floating base of
//! §9.3): composite inertias from the leaves to the base, then each joint's column
//! `F = I_c,i·s_i` moved along the path to the base.
//!
//! - `H_ii = s_iᵀ·F`; for each ancestor j on the path, `H_ji = s_jᵀ·F` after F is moved to B_j by
//!   U (3.26); at the base, the base–joint block is F itself; the 6×6 base block is I_c,0.
//! - Each entry is computed once, in the lower triangle, and mirrored.
//! - Composite inertias are kept as the 10 numbers of a rigid body (m, h = m·c, the symmetric
//!   inertia I_o about the frame origin) and moved with the parallel-axis theorem; a joint about a
//!   frame axis rotates I_o by the 2×2 formulas of `rotate_about_frame_axis`.
//! - Rotors that [`rotor_split`] accepts contribute constants (their column `[0; λ·R0·a]` and
//!   their axisymmetric part welded into the base) and the 2q terms of Δ to the base block; the
//!   others are bodies of the recursion.
//! - The robot's constants (the end-effector object on the last link, the base and the welded
//!   rotors) are summed at generation time.

// Index loops over symmetric 3×3 matrices read like the formulas.
#![allow(clippy::needless_range_loop)]

use super::chain::{inputs, StandardInputs};
use super::rotor_split::{self, SplitRotor};
use super::spatial::{cross, m3, mat_vec, motion_axis, v3, Spatial, Transform, M3, V3};
use crate::kernel::Kernel;
use crate::model::{Inertia, Joint, JointKind, Model, Pose};
use crate::sym::{as_const, constant, node, section, var, Expr, Node};

/// `e` as (non-constant part, constant part), for sums that fold their constants.
fn split_const(e: Expr) -> (Option<Expr>, f64) {
    if let Some(c) = as_const(e) {
        return (None, c);
    }
    match node(e) {
        Node::Add(a, b) => match (as_const(a), as_const(b)) {
            (Some(c), None) => (Some(b), c),
            (None, Some(c)) => (Some(a), c),
            _ => (Some(e), 0.0),
        },
        Node::Neg(x) => {
            let (s, c) = split_const(x);
            (s.map(|s| -s), -c)
        }
        _ => (Some(e), 0.0),
    }
}

/// `a + b` with the constant parts of both added first (the DAG folds constants only when both
/// operands are constants).
pub(crate) fn addc(a: Expr, b: Expr) -> Expr {
    let (sa, ca) = split_const(a);
    let (sb, cb) = split_const(b);
    let sym = match (sa, sb) {
        (Some(x), Some(y)) => Some(x + y),
        (x, None) => x,
        (None, y) => y,
    };
    match sym {
        Some(s) => s + constant(ca + cb),
        None => constant(ca + cb),
    }
}

pub(crate) fn subc(a: Expr, b: Expr) -> Expr {
    addc(a, -b)
}

/// A rigid body's inertia as symbols: mass m (a constant), first moment h = m·c and the
/// symmetric rotational inertia I_o about the frame origin (stored in full, computed once).
#[derive(Clone, Copy, Debug)]
struct SymInertia {
    m: f64,
    h: V3,
    io: M3,
}

impl SymInertia {
    fn constant(i: &Inertia) -> Self {
        let r = i.com;
        let io = i.inertia_com
            + i.mass * (nalgebra::Matrix3::identity() * r.dot(&r) - r * r.transpose());
        SymInertia {
            m: i.mass,
            h: v3(&(r * i.mass)),
            io: m3(&io),
        }
    }

    fn add(&self, o: &SymInertia) -> SymInertia {
        let mut io = self.io;
        for i in 0..3 {
            for j in i..3 {
                io[i][j] = addc(self.io[i][j], o.io[i][j]);
                io[j][i] = io[i][j];
            }
        }
        SymInertia {
            m: self.m + o.m,
            h: std::array::from_fn(|i| addc(self.h[i], o.h[i])),
            io,
        }
    }

    /// `I·s` for a motion vector s: `[m·s_v − h × s_ω; h × s_v + I_o·s_ω]`.
    fn times(&self, s: &Spatial) -> Spatial {
        let hw = cross(&self.h, &s.ang);
        let hv = cross(&self.h, &s.lin);
        let iw = mat_vec(&self.io, &s.ang);
        Spatial {
            lin: std::array::from_fn(|i| self.m * s.lin[i] - hw[i]),
            ang: std::array::from_fn(|i| hv[i] + iw[i]),
        }
    }

    /// The same body seen from the parent frame, the child frame having orientation R (given as
    /// a function that rotates I_o and h) and origin p in the parent: `h' = R·h + m·p`,
    /// `I_o' = R·I_o·Rᵀ + 2(h_r·p)·1 − p·h_rᵀ − h_r·pᵀ + m·(|p|²·1 − p·pᵀ)`.
    fn moved(&self, rotated: (M3, V3), p: &V3) -> SymInertia {
        let (ir, hr) = rotated;
        let m = self.m;
        let mut io = ir;
        for i in 0..3 {
            for j in i..3 {
                let mut x = ir[i][j];
                if i == j {
                    // 2·(h_r·p − h_i·p_i) + m·(|p|² − p_i²)
                    for l in (0..3).filter(|&l| l != i) {
                        x = addc(x, 2.0 * (p[l] * hr[l]));
                        x = addc(x, m * (p[l] * p[l]));
                    }
                } else {
                    x = subc(x, p[i] * hr[j]);
                    x = subc(x, hr[i] * p[j]);
                    x = subc(x, m * (p[i] * p[j]));
                }
                io[i][j] = x;
                io[j][i] = x;
            }
        }
        SymInertia {
            m,
            h: std::array::from_fn(|i| addc(hr[i], m * p[i])),
            io,
        }
    }

    /// Moved through a fixed pose.
    fn through_pose(&self, pose: &Pose) -> SymInertia {
        let r = m3(&pose.rotation);
        self.moved(
            (rotate_const(&r, &self.io), mat_vec(&r, &self.h)),
            &v3(&pose.translation),
        )
    }

    /// Moved through joint `joint` at position q (3.9): `R = R0·R_joint(q)`.
    fn through_joint(&self, joint: &Joint, q: Expr) -> SymInertia {
        let r0 = m3(&joint.origin.rotation);
        let (io, h, p) = match joint.kind {
            JointKind::Revolute => {
                let (io, h) = match frame_axis(&joint.axis) {
                    Some((k, sign)) => {
                        let (c, s) = (q.cos(), q.sin());
                        let s = if sign < 0.0 { -s } else { s };
                        (
                            rotate_about_frame_axis(&self.io, k, c, s),
                            rotate_vec_about_frame_axis(&self.h, k, c, s),
                        )
                    }
                    None => {
                        let rj = super::spatial::axis_rotation(&joint.axis, q.cos(), q.sin());
                        (rotate_const(&rj, &self.io), mat_vec(&rj, &self.h))
                    }
                };
                (io, h, v3(&joint.origin.translation))
            }
            JointKind::Prismatic => {
                let a = joint.origin.rotation * joint.axis;
                let p0 = joint.origin.translation;
                let p = std::array::from_fn(|i| constant(p0[i]) + constant(a[i]) * q);
                (self.io, self.h, p)
            }
        };
        self.moved((rotate_const(&r0, &io), mat_vec(&r0, &h)), &p)
    }
}

/// `(k, ±1)` when `axis = ±e_k` exactly.
fn frame_axis(axis: &nalgebra::Vector3<f64>) -> Option<(usize, f64)> {
    let k = (0..3).find(|&k| axis[k].abs() == 1.0)?;
    (0..3)
        .all(|i| i == k || axis[i] == 0.0)
        .then_some((k, axis[k]))
}

/// `R·I·Rᵀ` for a symmetric I (upper triangle computed, mirrored); R's constants fold.
fn rotate_const(r: &M3, io: &M3) -> M3 {
    let t: M3 = std::array::from_fn(|i| {
        std::array::from_fn(|j| (0..3).fold(constant(0.0), |a, l| a + r[i][l] * io[l][j]))
    });
    let mut out = *io;
    for i in 0..3 {
        for j in i..3 {
            out[i][j] = (0..3).fold(constant(0.0), |a, l| a + t[i][l] * r[j][l]);
            out[j][i] = out[i][j];
        }
    }
    out
}

/// `R·x` for the rotation by (cos, sin) = (c, s) about e_k.
fn rotate_vec_about_frame_axis(x: &V3, k: usize, c: Expr, s: Expr) -> V3 {
    let (u, v) = ((k + 1) % 3, (k + 2) % 3);
    let mut out = *x;
    out[u] = c * x[u] - s * x[v];
    out[v] = s * x[u] + c * x[v];
    out
}

/// `R·I·Rᵀ` for the rotation by (cos, sin) = (c, s) about e_k, (u, v, k) cyclic:
/// `I'_uu = I_uu + X`, `I'_vv = I_vv − X` with `X = (I_vv − I_uu)·s² − 2cs·I_uv`,
/// `I'_uv = I_uv − 2s²·I_uv − cs·(I_vv − I_uu)`, `I'_uk = c·I_uk − s·I_vk`,
/// `I'_vk = s·I_uk + c·I_vk`, `I'_kk = I_kk`.
fn rotate_about_frame_axis(io: &M3, k: usize, c: Expr, s: Expr) -> M3 {
    let (u, v) = ((k + 1) % 3, (k + 2) % 3);
    let s2 = s * s;
    let cs = c * s;
    let (iuu, ivv, iuv) = (io[u][u], io[v][v], io[u][v]);
    let delta = subc(ivv, iuu);
    let x = delta * s2 - iuv * (2.0 * cs);
    let mut out = *io;
    out[u][u] = addc(iuu, x);
    out[v][v] = subc(ivv, x);
    let uv = subc(subc(iuv, iuv * (2.0 * s2)), delta * cs);
    out[u][v] = uv;
    out[v][u] = uv;
    let uk = c * io[u][k] - s * io[v][k];
    let vk = s * io[u][k] + c * io[v][k];
    out[u][k] = uk;
    out[k][u] = uk;
    out[v][k] = vk;
    out[k][v] = vk;
    out
}

/// How a body of the recursion hangs on its parent.
enum Attach<'m> {
    Joint(&'m Joint, Expr, usize),
    Fixed(&'m Pose),
}

struct TreeBody<'m> {
    name: String,
    parent: usize,
    attach: Attach<'m>,
    inertia: Inertia,
}

pub fn mass_matrix(model: &Model) -> Kernel {
    Kernel::new(
        "mass_matrix",
        "Generalized mass matrix 𝓜 = 𝒥_eᵀ𝓜_e𝒥_e of (3.37), rotors as bodies, row-major N_d × N_d, \
         by the composite-rigid-body algorithm (Featherstone, RBDA Table 6.2).",
    )
    .joint_positions_input(model)
    .output(
        "mass",
        mass_exprs(model),
        "𝓜, row-major, symmetric positive definite",
    )
}

/// The entries of 𝓜 (row-major, N_d × N_d, symmetric: the upper triangle is the same handles),
/// built in the current DAG by the composite-rigid-body algorithm (module doc).
pub fn mass_exprs(model: &Model) -> Vec<Expr> {
    let n = model.n_arm();
    let nd = model.n_dof();
    let split = rotor_split::split_all(model);
    // Bodies 1.. of the recursion: the arm, the object, the rotors that are not split. Body 0 is
    // the base with the split rotors' constant parts welded in.
    let mut tree: Vec<TreeBody> = Vec::new();
    for (i, link) in model.arm.iter().enumerate() {
        tree.push(TreeBody {
            name: format!("Link '{}'", link.body.link),
            parent: i,
            attach: Attach::Joint(&link.joint, var(inputs::Q, i), 6 + i),
            inertia: link.body.inertia,
        });
    }
    // The object is welded to the last link (or the base), at generation time.
    let mut object = Some(model.end_effector.object);
    if n > 0 && model.end_effector.object.mass > 0.0 {
        let welded = model
            .end_effector
            .object
            .expressed_in_parent(&model.end_effector.pose);
        tree[n - 1].inertia = tree[n - 1].inertia.combined(&welded);
        object = None;
    }
    if let Some(obj) = object.filter(|o| o.mass > 0.0) {
        tree.push(TreeBody {
            name: format!("Object '{}'", model.end_effector.link),
            parent: n,
            attach: Attach::Fixed(&model.end_effector.pose),
            inertia: obj,
        });
    }
    for (j, rotor) in model.rotors.iter().enumerate() {
        if split[j].is_none() {
            tree.push(TreeBody {
                name: format!("Rotor '{}'", rotor.body.link),
                parent: 0,
                attach: Attach::Joint(&rotor.joint, var(inputs::Q, n + j), 6 + n + j),
                inertia: rotor.body.inertia,
            });
        }
    }
    let nb = tree.len() + 1;
    let parent = |b: usize| tree[b - 1].parent;

    // Composite inertias I_c from the leaves to the base.
    let base = rotor_split::lumped_base(model, &split);
    let mut ic: Vec<SymInertia> = std::iter::once(SymInertia::constant(&base))
        .chain(tree.iter().map(|b| SymInertia::constant(&b.inertia)))
        .collect();
    for b in (1..nb).rev() {
        let tb = &tree[b - 1];
        section(format!("{} (composite inertia)", tb.name));
        let moved = match &tb.attach {
            Attach::Joint(joint, q, _) => ic[b].through_joint(joint, *q),
            Attach::Fixed(pose) => ic[b].through_pose(pose),
        };
        let p = tb.parent;
        ic[p] = ic[p].add(&moved);
    }
    let split_rotors: Vec<&SplitRotor> = split.iter().flatten().collect();
    if split_rotors.iter().any(|r| r.d != 0.0 || r.e != 0.0) {
        section("Rotors (blade inertia, rotor_split)");
        let delta = rotor_split::delta_sum_in_base(&split_rotors, &|j| var(inputs::Q, n + j));
        for i in 0..3 {
            for j in i..3 {
                ic[0].io[i][j] = addc(ic[0].io[i][j], delta[i][j]);
                ic[0].io[j][i] = ic[0].io[i][j];
            }
        }
    }

    let mut m = vec![constant(0.0); nd * nd];
    let mut set = |r: usize, c: usize, x: Expr| {
        m[r * nd + c] = x;
        m[c * nd + r] = x;
    };
    // Base block: [[m·1, −S(h)], [S(h), I_o]].
    section("Base block (composite inertia of the whole system)");
    let c0 = ic[0];
    for i in 0..3 {
        set(i, i, constant(c0.m));
        for j in 0..=i {
            set(3 + i, 3 + j, c0.io[i][j]);
        }
    }
    let h = c0.h;
    let sh = [
        [constant(0.0), -h[2], h[1]],
        [h[2], constant(0.0), -h[0]],
        [-h[1], h[0], constant(0.0)],
    ];
    for i in 0..3 {
        for j in 0..3 {
            set(3 + i, j, sh[i][j]);
        }
    }
    // Joint columns.
    for b in (1..nb).rev() {
        let Attach::Joint(joint, q, col) = tree[b - 1].attach else {
            continue;
        };
        section(format!("{} (column {col})", tree[b - 1].name));
        let s = motion_axis(joint);
        let mut f = ic[b].times(&s);
        set(col, col, s.dot(&f));
        let mut at = b;
        let mut transform = Transform::joint(joint, q);
        loop {
            f = transform.wrench_to_parent(&f);
            let up = parent(at);
            if up == 0 {
                break;
            }
            let tb = &tree[up - 1];
            match &tb.attach {
                Attach::Joint(j, qj, c) => {
                    set(*c, col, motion_axis(j).dot(&f));
                    transform = Transform::joint(j, *qj);
                }
                Attach::Fixed(pose) => transform = Transform::fixed(pose),
            }
            at = up;
        }
        for (i, x) in f.to_vec().into_iter().enumerate() {
            set(col, i, x);
        }
    }
    // Split rotors: the constant column [0; λ·R0·a] and λ on the diagonal.
    for r in &split_rotors {
        let col = 6 + n + r.index;
        let axis = r.r0 * r.axis_vector() * r.axial;
        for i in 0..3 {
            set(col, 3 + i, constant(axis[i]));
        }
        set(col, col, constant(r.axial));
    }
    m
}

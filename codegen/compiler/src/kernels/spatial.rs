//! Symbolic spatial algebra: 3-vectors, 3×3 matrices, twists and wrenches of [`Expr`], and the
//! generalized transformation U (3.9) of a joint, so kernels read like the thesis' recursions.
//!
//! Constant model data enters as constants, so zeros and ones of a robot's geometry fold away
//! while the DAG is built.

use crate::model::{Joint, JointKind, Pose};
use crate::sym::{as_const, constant, var, Expr};
use nalgebra::{Matrix3, Vector3};

pub type V3 = [Expr; 3];
pub type M3 = [[Expr; 3]; 3];

pub fn zero3() -> V3 {
    [constant(0.0); 3]
}

pub fn v3(v: &Vector3<f64>) -> V3 {
    [constant(v.x), constant(v.y), constant(v.z)]
}

pub fn m3(m: &Matrix3<f64>) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| constant(m[(i, j)])))
}

pub fn add(a: &V3, b: &V3) -> V3 {
    std::array::from_fn(|i| a[i] + b[i])
}

pub fn sub(a: &V3, b: &V3) -> V3 {
    std::array::from_fn(|i| a[i] - b[i])
}

pub fn scale(k: Expr, a: &V3) -> V3 {
    std::array::from_fn(|i| k * a[i])
}

pub fn neg(a: &V3) -> V3 {
    std::array::from_fn(|i| -a[i])
}

pub fn dot(a: &V3, b: &V3) -> Expr {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `m·v`.
pub fn mat_vec(m: &M3, v: &V3) -> V3 {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

/// `mᵀ·v`.
pub fn mat_t_vec(m: &M3, v: &V3) -> V3 {
    std::array::from_fn(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}

/// A twist `[v; ω]` or a wrench `[f; n]` (linear part first, conventions "Frames").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spatial {
    pub lin: V3,
    pub ang: V3,
}

impl Spatial {
    pub fn zero() -> Self {
        Spatial {
            lin: zero3(),
            ang: zero3(),
        }
    }

    pub fn from_slice(x: &[Expr]) -> Self {
        Spatial {
            lin: [x[0], x[1], x[2]],
            ang: [x[3], x[4], x[5]],
        }
    }

    pub fn to_vec(self) -> Vec<Expr> {
        self.lin.iter().chain(self.ang.iter()).copied().collect()
    }

    pub fn add(&self, o: &Spatial) -> Spatial {
        Spatial {
            lin: add(&self.lin, &o.lin),
            ang: add(&self.ang, &o.ang),
        }
    }

    pub fn scale(&self, k: Expr) -> Spatial {
        Spatial {
            lin: scale(k, &self.lin),
            ang: scale(k, &self.ang),
        }
    }

    pub fn dot(&self, o: &Spatial) -> Expr {
        dot(&self.lin, &o.lin) + dot(&self.ang, &o.ang)
    }

    /// The motion cross product `crm(V)·x`, `crm([v; ω]) = [[S(ω), S(v)], [0, S(ω)]]`.
    pub fn cross_motion(&self, x: &Spatial) -> Spatial {
        Spatial {
            lin: add(&cross(&self.ang, &x.lin), &cross(&self.lin, &x.ang)),
            ang: cross(&self.ang, &x.ang),
        }
    }
}

/// The pose of a child frame in its parent as symbols: `R = R0·R_joint(q)`, `r = r0 + R0·a·q`
/// (prismatic), with the constant origin `(R0, r0)` kept apart so that it folds.
#[derive(Clone, Copy, Debug)]
pub struct Transform {
    r0: M3,
    /// The joint rotation R_joint (identity for fixed and prismatic joints).
    rj: M3,
    /// Origin of the child in the parent frame.
    p: V3,
}

/// Rotation by angle (cos c, sin s) about the constant unit axis a (Rodrigues), written so that
/// a constant axis folds exactly: `R_ij = a_i·a_j + c·(δ_ij − a_i·a_j) + s·[S(a)]_ij`.
pub fn axis_rotation(a: &Vector3<f64>, c: Expr, s: Expr) -> M3 {
    let sa = crate::model::skew(a);
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let aa = a[i] * a[j];
            let delta = if i == j { 1.0 } else { 0.0 };
            constant(aa) + c * (delta - aa) + s * sa[(i, j)]
        })
    })
}

fn identity3() -> M3 {
    m3(&Matrix3::identity())
}

impl Transform {
    pub fn fixed(pose: &Pose) -> Self {
        Transform {
            r0: m3(&pose.rotation),
            rj: identity3(),
            p: v3(&pose.translation),
        }
    }

    /// The joint's pose at position `q` (3.9), with `cos q` and `sin q` computed once.
    pub fn joint(joint: &Joint, q: Expr) -> Self {
        let r0 = m3(&joint.origin.rotation);
        match joint.kind {
            JointKind::Revolute => Transform {
                r0,
                rj: axis_rotation(&joint.axis, q.cos(), q.sin()),
                p: v3(&joint.origin.translation),
            },
            JointKind::Prismatic => Transform {
                r0,
                rj: identity3(),
                p: add(
                    &v3(&joint.origin.translation),
                    &scale(q, &mat_vec(&r0, &v3(&joint.axis))),
                ),
            },
        }
    }

    /// `Rᵀ·x`, child coordinates of a parent-frame vector.
    pub fn to_child(&self, x: &V3) -> V3 {
        mat_t_vec(&self.rj, &mat_t_vec(&self.r0, x))
    }

    /// `R·x`, parent coordinates of a child-frame vector.
    pub fn to_parent(&self, x: &V3) -> V3 {
        mat_vec(&self.r0, &mat_vec(&self.rj, x))
    }

    /// `Uᵀ·V` (3.8): the parent's twist seen at the child frame, `[Rᵀ(v + ω × r); Rᵀω]`.
    pub fn twist_to_child(&self, v: &Spatial) -> Spatial {
        Spatial {
            lin: self.to_child(&add(&v.lin, &cross(&v.ang, &self.p))),
            ang: self.to_child(&v.ang),
        }
    }

    /// `U·F` (3.26): the child's wrench moved to the parent frame, `[R f; r × R f + R n]`.
    pub fn wrench_to_parent(&self, f: &Spatial) -> Spatial {
        let rf = self.to_parent(&f.lin);
        Spatial {
            lin: rf,
            ang: add(&cross(&self.p, &rf), &self.to_parent(&f.ang)),
        }
    }

    /// The rotation R as a matrix (for poses and Jacobians).
    pub fn rotation(&self) -> M3 {
        let mut out = [[constant(0.0); 3]; 3];
        for (i, row) in out.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..3)
                    .map(|k| self.r0[i][k] * self.rj[k][j])
                    .fold(constant(0.0), |a, b| a + b);
            }
        }
        out
    }

    pub fn translation(&self) -> V3 {
        self.p
    }

    /// The same pose with its R and r read from the flat input `group` at `offset`, in the
    /// layout of the `transforms` kernel (R row-major, then r: 12 numbers), for kernels that
    /// receive the poses computed once per control cycle instead of recomputing `cos q`, `sin q`.
    /// Entries that are model constants (the zeros and ones of a joint about a frame axis, the
    /// whole pose of a fixed joint) stay constants, as they are in the `transforms` output, so
    /// they still fold; the others become inputs.
    pub fn given(&self, group: &str, offset: usize) -> Transform {
        let read = |e: Expr, i: usize| {
            if as_const(e).is_some() {
                e
            } else {
                var(group, offset + i)
            }
        };
        let r = self.rotation();
        Transform {
            r0: std::array::from_fn(|i| std::array::from_fn(|j| read(r[i][j], 3 * i + j))),
            rj: identity3(),
            p: std::array::from_fn(|i| read(self.p[i], 9 + i)),
        }
    }
}

/// The joint's motion axis `s` of (3.11), generalised to any axis: `[0; a]` revolute, `[a; 0]`
/// prismatic.
pub fn motion_axis(joint: &Joint) -> Spatial {
    match joint.kind {
        JointKind::Revolute => Spatial {
            lin: zero3(),
            ang: v3(&joint.axis),
        },
        JointKind::Prismatic => Spatial {
            lin: v3(&joint.axis),
            ang: zero3(),
        },
    }
}

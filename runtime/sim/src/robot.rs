//! The robot trait: what a controller or the plant asks of a robot each cycle, with sizes fixed
//! at compile time. Every generated robot (`aerovdc::robots::NAME::Robot`) implements it, and so
//! does [`ReferenceRobot`], the interpreted twin over a [`Model`], so that code written against
//! the trait runs on both and the two can be compared.
//!
//! `NJ = n + m` joints (arm then rotors), `ND = 6 + n + m` generalized velocities (3.10).
//! All methods are allocation-free for generated robots.

use crate::reference::{self, ReferenceError};
use crate::State;
use aerovdc_model::Model;
use nalgebra::{DVector, Matrix3, SMatrix, SVector, Vector3};

/// Generalized vector of length ND.
pub type Generalized<const ND: usize> = SVector<f64, ND>;

/// `(R_I_B(n+1), 𝒥, 𝒥̇)` of the end-effector frame B(n+1): its orientation in I and the rows of
/// B(n+1) of the generalized Jacobian (3.12) and its rate, 6 × ND each, twist in B(n+1) (zero in
/// the rotor columns).
pub type EndEffectorJacobians<const ND: usize> =
    (Matrix3<f64>, SMatrix<f64, 6, ND>, SMatrix<f64, 6, ND>);

/// Kernels of one robot (rotors as bodies).
pub trait Robot<const NJ: usize, const ND: usize> {
    /// The robot's name (the URDF file stem for generated robots).
    fn name(&self) -> &str;

    /// Rigid-body inverse dynamics (3.23)–(3.32): `[F_B0; τ_m; τ_p]` realising `a` = 𝒱̇.
    fn inverse_dynamics(
        &self,
        euler: &[f64; 3],
        q: &[f64; NJ],
        v: &[f64; ND],
        a: &[f64; ND],
    ) -> Generalized<ND>;

    /// 𝒞·𝒱 + 𝒢 of (3.36)–(3.37), no aerodynamics.
    fn bias_forces(&self, euler: &[f64; 3], q: &[f64; NJ], v: &[f64; ND]) -> Generalized<ND>;

    /// The generalized force of the rotor aerodynamics (3.28).
    fn rotor_aero_forces(&self, q: &[f64; NJ], v: &[f64; ND]) -> Generalized<ND>;

    /// 𝓜 of (3.37).
    fn mass_matrix(&self, q: &[f64; NJ]) -> SMatrix<f64, ND, ND>;

    /// [`EndEffectorJacobians`] at attitude `euler`, `q` and 𝒱, what the plant's held object
    /// needs; `None` (the default): the plant computes them with the interpreted reference.
    /// Generated robots answer with their `end_effector` kernel.
    fn end_effector_jacobians(
        &self,
        _euler: &[f64; 3],
        _q: &[f64; NJ],
        _v: &[f64; ND],
    ) -> Option<EndEffectorJacobians<ND>> {
        None
    }

    /// `𝒱̇ = 𝓜(q)⁻¹·rhs`, the solve of (3.36). By default the dense path: [`Robot::mass_matrix`]
    /// and nalgebra's Cholesky, `None` if 𝓜 is not positive definite. Generated robots
    /// override it with their `forward_dynamics` kernel (CRBA and a sparse LᵀDL of 𝓜 in one
    /// straight-line function, no dense factorization); `None` then only for a non-finite
    /// result.
    fn solve_mass(&self, q: &[f64; NJ], rhs: &Generalized<ND>) -> Option<Generalized<ND>> {
        dense_solve_mass(self, q, rhs)
    }

    /// Whether the `_x4` methods below run batched kernels (one call for 4 states, which any
    /// value of the type computes alike, as for a generated robot, whose type is the robot),
    /// so that 4 plants of this robot can share them ([`crate::Plant::rk4_step_x4`]). False by
    /// default: the defaults are 4 scalar calls on `self`.
    fn batched(&self) -> bool {
        false
    }

    /// [`Robot::bias_forces`] of 4 states at once. By default 4 calls; generated robots
    /// override it with their batched `bias_forces_x4` kernel (one state per SIMD lane), whose
    /// every lane is the scalar result to the bit.
    fn bias_forces_x4(
        &self,
        euler: &[[f64; 3]; 4],
        q: &[[f64; NJ]; 4],
        v: &[[f64; ND]; 4],
    ) -> [Generalized<ND>; 4] {
        core::array::from_fn(|l| self.bias_forces(&euler[l], &q[l], &v[l]))
    }

    /// [`Robot::rotor_aero_forces`] of 4 states at once (generated robots: `rotor_aero_forces_x4`,
    /// as [`Robot::bias_forces_x4`]).
    fn rotor_aero_forces_x4(&self, q: &[[f64; NJ]; 4], v: &[[f64; ND]; 4]) -> [Generalized<ND>; 4] {
        core::array::from_fn(|l| self.rotor_aero_forces(&q[l], &v[l]))
    }

    /// [`Robot::solve_mass`] of 4 states and right-hand sides at once (generated robots:
    /// `forward_dynamics_x4`, as [`Robot::bias_forces_x4`]; `None` for a lane whose result is
    /// not finite).
    fn solve_mass_x4(
        &self,
        q: &[[f64; NJ]; 4],
        rhs: &[Generalized<ND>; 4],
    ) -> [Option<Generalized<ND>>; 4] {
        core::array::from_fn(|l| self.solve_mass(&q[l], &rhs[l]))
    }

    /// `𝒱̇ = (𝓜(q) + UᵀU)⁻¹·rhs`: (3.36) with a body held by the arm, U its rows
    /// `[√m·R_I_B(n+1)·J_v; √i·J_ω]` (the plant's grasped object). By default the dense path
    /// ([`dense_solve_mass_held`]). Generated robots override it with their
    /// `forward_dynamics_held` kernel (UᵀU added to 𝓜's base-and-arm block before the sparse
    /// LᵀDL, one factorization) when U is zero in the rotor columns, as a body on the arm's
    /// Jacobian always is, and take the dense path otherwise.
    fn solve_mass_held(
        &self,
        q: &[f64; NJ],
        u: &SMatrix<f64, 6, ND>,
        rhs: &Generalized<ND>,
    ) -> Option<Generalized<ND>> {
        dense_solve_mass_held(self, q, u, rhs)
    }

    /// Forward dynamics of (3.36): `𝒱̇ = 𝓜⁻¹(force + aero − bias)` by [`Robot::solve_mass`],
    /// with the aerodynamics (3.28) when `aero`. `None` if 𝓜 is not positive definite.
    fn forward_dynamics(
        &self,
        euler: &[f64; 3],
        q: &[f64; NJ],
        v: &[f64; ND],
        force: &Generalized<ND>,
        aero: bool,
    ) -> Option<Generalized<ND>> {
        let mut rhs = force - self.bias_forces(euler, q, v);
        if aero {
            rhs += self.rotor_aero_forces(q, v);
        }
        self.solve_mass(q, &rhs)
    }
}

/// The dense solve of (3.36): `𝓜(q)⁻¹·rhs` by nalgebra's Cholesky of [`Robot::mass_matrix`]
/// (what [`Robot::solve_mass`] does unless a robot overrides it; kept for comparisons).
pub fn dense_solve_mass<R: Robot<NJ, ND> + ?Sized, const NJ: usize, const ND: usize>(
    robot: &R,
    q: &[f64; NJ],
    rhs: &Generalized<ND>,
) -> Option<Generalized<ND>> {
    robot.mass_matrix(q).cholesky().map(|c| c.solve(rhs))
}

/// The dense solve of (3.36) with a held body: `(𝓜(q) + UᵀU)⁻¹·rhs` by nalgebra's Cholesky
/// (what [`Robot::solve_mass_held`] does unless a robot overrides it).
pub fn dense_solve_mass_held<R: Robot<NJ, ND> + ?Sized, const NJ: usize, const ND: usize>(
    robot: &R,
    q: &[f64; NJ],
    u: &SMatrix<f64, 6, ND>,
    rhs: &Generalized<ND>,
) -> Option<Generalized<ND>> {
    (robot.mass_matrix(q) + u.transpose() * u)
        .cholesky()
        .map(|c| c.solve(rhs))
}

/// The interpreted reference behind the [`Robot`] trait.
#[derive(Clone, Debug)]
pub struct ReferenceRobot<const NJ: usize, const ND: usize> {
    model: Model,
}

impl<const NJ: usize, const ND: usize> ReferenceRobot<NJ, ND> {
    /// Wraps a model whose sizes are NJ and ND.
    pub fn new(model: Model) -> Result<Self, ReferenceError> {
        let nj = model.n_arm() + model.n_rotors();
        if nj != NJ {
            return Err(ReferenceError::DimensionMismatch {
                what: "joints (NJ)",
                expected: nj,
                got: NJ,
            });
        }
        if model.n_dof() != ND {
            return Err(ReferenceError::DimensionMismatch {
                what: "generalized velocities (ND)",
                expected: model.n_dof(),
                got: ND,
            });
        }
        Ok(ReferenceRobot { model })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    fn state(&self, euler: &[f64; 3], q: &[f64; NJ], v: &[f64; ND]) -> State {
        State {
            base_position: Vector3::zeros(),
            base_euler: Vector3::from(*euler),
            joint_positions: DVector::from_column_slice(q),
            velocity: DVector::from_column_slice(v),
        }
    }
}

fn fixed<const ND: usize>(x: &DVector<f64>) -> Generalized<ND> {
    Generalized::<ND>::from_column_slice(x.as_slice())
}

impl<const NJ: usize, const ND: usize> Robot<NJ, ND> for ReferenceRobot<NJ, ND> {
    fn name(&self) -> &str {
        &self.model.name
    }

    fn inverse_dynamics(
        &self,
        euler: &[f64; 3],
        q: &[f64; NJ],
        v: &[f64; ND],
        a: &[f64; ND],
    ) -> Generalized<ND> {
        let s = self.state(euler, q, v);
        fixed(&reference::inverse_dynamics(
            &self.model,
            &s,
            &DVector::from_column_slice(a),
            false,
        ))
    }

    fn bias_forces(&self, euler: &[f64; 3], q: &[f64; NJ], v: &[f64; ND]) -> Generalized<ND> {
        fixed(&reference::bias_forces(
            &self.model,
            &self.state(euler, q, v),
            false,
        ))
    }

    fn rotor_aero_forces(&self, q: &[f64; NJ], v: &[f64; ND]) -> Generalized<ND> {
        // The aerodynamic part is what --aero subtracts from the rigid inverse dynamics.
        let s = self.state(&[0.0; 3], q, v);
        let rigid = reference::bias_forces(&self.model, &s, false);
        let aero = reference::bias_forces(&self.model, &s, true);
        fixed(&(rigid - aero))
    }

    fn mass_matrix(&self, q: &[f64; NJ]) -> SMatrix<f64, ND, ND> {
        let m = reference::generalized_mass_matrix(&self.model, &DVector::from_column_slice(q));
        SMatrix::<f64, ND, ND>::from_fn(|r, c| m[(r, c)])
    }
}

/// Implements [`Robot`] for a generated robot module (the build API's, `include_robot!`'s or
/// `robot!`'s output), so that the plant and the simulator run on its kernels:
///
/// - `impl_robot!(module, Type)` implements it for `Type` (a unit struct of the caller's);
/// - `impl_robot!(module)` for `module::Robot` (the root crate's generated index declares one).
///
/// `module` is an identifier in scope (e.g. `aerovdc_math::include_robot!(quad_pick);` then
/// `impl_robot!(quad_pick, QuadPick);`). The caller needs no nalgebra of its own.
#[macro_export]
macro_rules! impl_robot {
    ($m:ident) => {
        $crate::impl_robot!($m, $m::Robot);
    };
    ($m:ident, $ty:ty) => {
        impl $crate::Robot<{ $m::N_JOINTS }, { $m::N_DOF }> for $ty {
            fn name(&self) -> &str {
                $m::NAME
            }

            fn inverse_dynamics(
                &self,
                euler: &[f64; 3],
                q: &[f64; $m::N_JOINTS],
                v: &[f64; $m::N_DOF],
                a: &[f64; $m::N_DOF],
            ) -> $crate::nalgebra::SVector<f64, { $m::N_DOF }> {
                let mut tau = [0.0; $m::N_DOF];
                $m::inverse_dynamics(euler, q, v, a, &mut tau);
                tau.into()
            }

            fn bias_forces(
                &self,
                euler: &[f64; 3],
                q: &[f64; $m::N_JOINTS],
                v: &[f64; $m::N_DOF],
            ) -> $crate::nalgebra::SVector<f64, { $m::N_DOF }> {
                let mut out = [0.0; $m::N_DOF];
                $m::bias_forces(euler, q, v, &mut out);
                out.into()
            }

            fn rotor_aero_forces(
                &self,
                q: &[f64; $m::N_JOINTS],
                v: &[f64; $m::N_DOF],
            ) -> $crate::nalgebra::SVector<f64, { $m::N_DOF }> {
                let mut out = [0.0; $m::N_DOF];
                $m::rotor_aero_forces(q, v, &mut out);
                out.into()
            }

            fn mass_matrix(
                &self,
                q: &[f64; $m::N_JOINTS],
            ) -> $crate::nalgebra::SMatrix<f64, { $m::N_DOF }, { $m::N_DOF }> {
                let mut m = [0.0; $m::N_DOF * $m::N_DOF];
                $m::mass_matrix(q, &mut m);
                $crate::nalgebra::SMatrix::from_row_slice(&m)
            }

            fn end_effector_jacobians(
                &self,
                euler: &[f64; 3],
                q: &[f64; $m::N_JOINTS],
                v: &[f64; $m::N_DOF],
            ) -> Option<$crate::robot::EndEffectorJacobians<{ $m::N_DOF }>> {
                const NL: usize = 6 + $m::N_ARM;
                let vl: [f64; NL] = ::core::array::from_fn(|i| v[i]);
                let (mut p, mut r) = ([0.0; 3], [0.0; 9]);
                let (mut j, mut jd) = ([0.0; 6 * NL], [0.0; 6 * NL]);
                $m::end_effector(&[0.0; 3], euler, q, &vl, &mut p, &mut r, &mut j, &mut jd);
                let rows = |x: &[f64; 6 * NL]| {
                    let mut out = $crate::nalgebra::SMatrix::<f64, 6, { $m::N_DOF }>::zeros();
                    for c in 0..NL {
                        for row in 0..6 {
                            out[(row, c)] = x[row * NL + c];
                        }
                    }
                    out
                };
                Some((
                    $crate::nalgebra::Matrix3::from_row_slice(&r),
                    rows(&j),
                    rows(&jd),
                ))
            }

            fn solve_mass(
                &self,
                q: &[f64; $m::N_JOINTS],
                rhs: &$crate::nalgebra::SVector<f64, { $m::N_DOF }>,
            ) -> Option<$crate::nalgebra::SVector<f64, { $m::N_DOF }>> {
                let mut accel = [0.0; $m::N_DOF];
                $m::forward_dynamics(q, &rhs.data.0[0], &mut accel);
                accel.iter().all(|x| x.is_finite()).then(|| accel.into())
            }

            fn batched(&self) -> bool {
                true
            }

            fn bias_forces_x4(
                &self,
                euler: &[[f64; 3]; 4],
                q: &[[f64; $m::N_JOINTS]; 4],
                v: &[[f64; $m::N_DOF]; 4],
            ) -> [$crate::nalgebra::SVector<f64, { $m::N_DOF }>; 4] {
                use $crate::robot::{from_lanes, to_lanes};
                let mut out = [[0.0; 4]; $m::N_DOF];
                $m::bias_forces_x4(&to_lanes(euler), &to_lanes(q), &to_lanes(v), &mut out);
                from_lanes(&out).map(Into::into)
            }

            fn rotor_aero_forces_x4(
                &self,
                q: &[[f64; $m::N_JOINTS]; 4],
                v: &[[f64; $m::N_DOF]; 4],
            ) -> [$crate::nalgebra::SVector<f64, { $m::N_DOF }>; 4] {
                use $crate::robot::{from_lanes, to_lanes};
                let mut out = [[0.0; 4]; $m::N_DOF];
                $m::rotor_aero_forces_x4(&to_lanes(q), &to_lanes(v), &mut out);
                from_lanes(&out).map(Into::into)
            }

            fn solve_mass_x4(
                &self,
                q: &[[f64; $m::N_JOINTS]; 4],
                rhs: &[$crate::nalgebra::SVector<f64, { $m::N_DOF }>; 4],
            ) -> [Option<$crate::nalgebra::SVector<f64, { $m::N_DOF }>>; 4] {
                use $crate::robot::{from_lanes, to_lanes};
                let rhs = rhs.map(|r| r.data.0[0]);
                let mut accel = [[0.0; 4]; $m::N_DOF];
                $m::forward_dynamics_x4(&to_lanes(q), &to_lanes(&rhs), &mut accel);
                from_lanes(&accel).map(|a| a.iter().all(|x| x.is_finite()).then(|| a.into()))
            }

            fn solve_mass_held(
                &self,
                q: &[f64; $m::N_JOINTS],
                u: &$crate::nalgebra::SMatrix<f64, 6, { $m::N_DOF }>,
                rhs: &$crate::nalgebra::SVector<f64, { $m::N_DOF }>,
            ) -> Option<$crate::nalgebra::SVector<f64, { $m::N_DOF }>> {
                const NL: usize = 6 + $m::N_ARM;
                if u.columns(NL, $m::N_DOF - NL).iter().any(|x| *x != 0.0) {
                    return $crate::robot::dense_solve_mass_held(self, q, u, rhs);
                }
                let mut ul = [0.0; 6 * NL];
                for r in 0..6 {
                    for c in 0..NL {
                        ul[r * NL + c] = u[(r, c)];
                    }
                }
                let mut accel = [0.0; $m::N_DOF];
                $m::forward_dynamics_held(q, &ul, &rhs.data.0[0], &mut accel);
                accel.iter().all(|x| x.is_finite()).then(|| accel.into())
            }
        }
    };
}

/// 4 arrays (one per state) as the batched kernels' layout: element `i` holds the 4 states'
/// `x[l][i]` (`impl_robot!`'s batched methods).
#[inline]
pub fn to_lanes<const N: usize>(x: &[[f64; N]; 4]) -> [[f64; 4]; N] {
    core::array::from_fn(|i| [x[0][i], x[1][i], x[2][i], x[3][i]])
}

/// The inverse of [`to_lanes`]: the 4 states' arrays back from the lanes.
#[inline]
pub fn from_lanes<const N: usize>(x: &[[f64; 4]; N]) -> [[f64; N]; 4] {
    core::array::from_fn(|l| core::array::from_fn(|i| x[i][l]))
}

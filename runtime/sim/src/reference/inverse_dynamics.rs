//! Inverse dynamics by the backward force recursion of §3.2.4, (3.23)–(3.32).
//!
//! 1. Net wrench of every body (3.23), (3.25), (3.27), (3.30): `F*_α = M_α·V̇_α + C_α(ω_α)·V_α + G_α`.
//! 2. Backward propagation: object `F_B(n+1) = F*_B(n+1)` (3.24); links
//!    `F_Bi = F*_Bi + U_B(i+1)^Bi·F_B(i+1)` (3.26); rotors `F_Pi = F*_Pi − F_Pi^aero` (3.29);
//!    base `F_B0 = F*_B0 + U_B1^B0·F_B1 + Σ U_Pi^B0·F_Pi` (3.31).
//! 3. Joint efforts `τ = sᵀ·F` (3.32), s the joint's motion axis.
//!
//! The result matches Pinocchio's `rnea` with a free-flyer root: base twist in B0, its
//! component-wise derivative as acceleration, gravity along −Z, base wrench about B0's origin in
//! B0.

use super::bodies::{bodies, BodyKind};
use super::kinematics::{gravity_in_bodies, twist_rates, twists};
use super::rigid_body::net_wrench;
use crate::State;
use aerovdc_model::{Model, Rotor};
use nalgebra::{DVector, Vector6};

/// The aerodynamic wrench of a rotor in its own frame P (3.28), generalised to the rotor joint
/// axis a: thrust `kT·q̇²` along a and drag torque `−kQ·sgn(q̇)·q̇²` about a.
pub fn rotor_aero_wrench(rotor: &Rotor, qdot: f64) -> Vector6<f64> {
    let a = rotor.joint.axis;
    let thrust = rotor.k_thrust * qdot * qdot;
    let torque = -rotor.k_drag * qdot * qdot.abs();
    let f = a * thrust;
    let n = a * torque;
    Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z)
}

/// The interaction wrench `F_α` of every body, in the order of (3.12): `F_B0` of (3.31) for
/// the base, the wrench its parent exerts on it at α's origin for the others ((3.24), (3.26),
/// (3.29)). `aero` subtracts the rotor wrenches (3.28).
///
/// # Panics
/// If `state` or `accel` do not have the model's sizes.
pub fn interaction_wrenches(
    model: &Model,
    state: &State,
    accel: &DVector<f64>,
    aero: bool,
) -> Vec<Vector6<f64>> {
    assert_eq!(accel.len(), model.n_dof(), "acceleration length");
    assert_eq!(state.velocity.len(), model.n_dof(), "velocity length");
    assert_eq!(
        state.joint_positions.len(),
        model.n_arm() + model.n_rotors(),
        "joint position length"
    );
    let list = bodies(model);
    let v = twists(model, state);
    let a = twist_rates(model, state, accel);
    let g = gravity_in_bodies(model, state);
    let q = &state.joint_positions;

    // Step i: net wrenches.
    let mut f: Vec<Vector6<f64>> = list
        .iter()
        .enumerate()
        .map(|(k, b)| net_wrench(&b.inertia, &v[k], &a[k], &g[k]))
        .collect();
    // Step ii: children before parents (every parent index is smaller than its child's).
    for k in (0..list.len()).rev() {
        let b = &list[k];
        if aero {
            if let BodyKind::Rotor(j) = b.kind {
                let col = b.velocity_column().expect("rotors are driven by a joint");
                f[k] -= rotor_aero_wrench(&model.rotors[j], state.velocity[col]);
            }
        }
        if let Some(p) = b.parent {
            let to_parent = b.pose_in_parent(q).u_matrix() * f[k];
            f[p] += to_parent;
        }
    }
    f
}

/// Inverse dynamics (3.23)–(3.32): the generalized force `[F_B0; τ_m; τ_p]` (length N_d) that
/// realises the acceleration 𝒱̇ `accel` = `[V̇_B0; q̈_m; q̈_p]` (3.17) in `state`. With `aero` the
/// rotor wrenches (3.28) help, so `F_B0` is the external base wrench still needed (zero for a
/// feasible flight, (3.36)).
///
/// # Panics
/// If `state` or `accel` do not have the model's sizes.
pub fn inverse_dynamics(
    model: &Model,
    state: &State,
    accel: &DVector<f64>,
    aero: bool,
) -> DVector<f64> {
    let f = interaction_wrenches(model, state, accel, aero);
    let mut out = DVector::zeros(model.n_dof());
    out.fixed_rows_mut::<6>(0).copy_from(&f[0]);
    for (k, b) in bodies(model).iter().enumerate() {
        if let (Some(s), Some(col)) = (b.motion_axis(), b.velocity_column()) {
            out[col] = s.dot(&f[k]);
        }
    }
    out
}

//! The missions' end-effector references on the generated `end_effector` kernel: the forward
//! kinematics of the desired base and joint motion (§3.1.2, (3.13)–(3.18)), allocation-free,
//! for the flight loop (the simulator may use the interpreted reference instead).
//!
//! From `(ᴵP_B0, Ṗ, P̈)`, `(E, Ė, Ë)` and `(q_m, q̇_m, q̈_m)` (rotors at rest):
//!
//! ```text
//! v_B0 = Rᵀ·Ṗ,  ω_B0 = G(E)·Ė,  v̇_B0 = Rᵀ·P̈ − ω_B0 × v_B0,  ω̇_B0 = Ġ·Ė + G·Ë    (3.16)
//! V_ee = 𝒥·𝒱,  V̇_ee = 𝒥̇·𝒱 + 𝒥·𝒱̇                                               (7.4), (3.18)
//! ᴵṖ_ee = R_ee·v_ee,  ᴵP̈_ee = R_ee·(ω_ee × v_ee + v̇_ee)
//! Ė_ee = G(E_ee)⁻¹·ω_ee,  Ë_ee = G(E_ee)⁻¹·(ω̇_ee − Ġ(E_ee, Ė_ee)·Ė_ee)
//! ```
//!
//! Where the end-effector Euler angles are singular (|cos Θ_ee| < [`EE_EULER_SINGULAR`]) the
//! Euler rates are reported as zero, and only the angles are meaningful.

use crate::control::{Desired, Ref3, MAX_ARM, MAX_ROTORS};
use crate::euler::{
    euler_rate_matrix, euler_rate_matrix_dot, euler_rate_matrix_inverse, euler_zyx,
};
use crate::missions::EeKinematics;
use crate::prelude::*;
use crate::vdc::{KernelId, VdcKernels};
use crate::SimError;
use aerovdc_model::rotation_zyx;
use nalgebra::{Matrix3, Vector3};

/// Below this |cos pitch| the end-effector Euler rates are reported as zero.
pub const EE_EULER_SINGULAR: f64 = 1e-6;

/// Largest 6 + n.
const MAX_LUMPED: usize = 6 + MAX_ARM;

fn v3(x: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}

/// `(ee_position, ee_euler)` with rates and accelerations of the base and joint references of
/// `d`, by the `end_effector` kernel of `kernels`. No heap.
pub fn end_effector_reference<K: VdcKernels>(
    kernels: &K,
    d: &Desired,
) -> Result<(Ref3, Ref3), SimError> {
    let dims = kernels.dims();
    let (n, m) = (dims.n_arm, dims.n_rotors);
    if n > MAX_ARM || m > MAX_ROTORS {
        return Err(SimError::DimensionMismatch {
            what: "arm joints (at most MAX_ARM)",
            expected: MAX_ARM,
            got: n,
        });
    }
    let nl = 6 + n;
    let finite = [d.base_position, d.base_euler]
        .iter()
        .flat_map(|r| r.value.iter().chain(&r.rate).chain(&r.accel))
        .chain(&d.joints[..n])
        .chain(&d.joint_rates[..n])
        .chain(&d.joint_accels[..n])
        .all(|x| x.is_finite());
    if !finite {
        return Err(SimError::NonFinite("desired base or joint trajectory"));
    }
    let (base, base_rate) = base_twist(&d.base_position, &d.base_euler);
    let mut q = [0.0; MAX_ARM + MAX_ROTORS];
    q[..n].copy_from_slice(&d.joints[..n]);
    let (mut vel, mut acc) = ([0.0; MAX_LUMPED], [0.0; MAX_LUMPED]);
    vel[..6].copy_from_slice(&base);
    acc[..6].copy_from_slice(&base_rate);
    vel[6..nl].copy_from_slice(&d.joint_rates[..n]);
    acc[6..nl].copy_from_slice(&d.joint_accels[..n]);

    let (mut p_ee, mut r_ee) = ([0.0; 3], [0.0; 9]);
    let (mut jac, mut jac_dot) = ([0.0; 6 * MAX_LUMPED], [0.0; 6 * MAX_LUMPED]);
    let ok = kernels.call(
        KernelId::EndEffector,
        &[
            &d.base_position.value,
            &d.base_euler.value,
            &q[..n + m],
            &vel[..nl],
        ],
        &mut [
            &mut p_ee,
            &mut r_ee,
            &mut jac[..6 * nl],
            &mut jac_dot[..6 * nl],
        ],
    );
    if !ok {
        return Err(SimError::DimensionMismatch {
            what: "the end_effector kernel's argument sizes",
            expected: nl,
            got: 0,
        });
    }
    let (mut twist, mut twist_dot) = ([0.0; 6], [0.0; 6]);
    for i in 0..6 {
        for c in 0..nl {
            twist[i] += jac[i * nl + c] * vel[c];
            twist_dot[i] += jac_dot[i * nl + c] * vel[c] + jac[i * nl + c] * acc[c];
        }
    }
    references_from_twist(p_ee, &Matrix3::from_row_slice(&r_ee), &twist, &twist_dot)
}

/// B0's twist `[v; ω]` and its rate `[v̇; ω̇]`, both in B0, of the desired base motion:
/// `v = Rᵀ·Ṗ`, `ω = G(E)·Ė`, `v̇ = Rᵀ·P̈ − ω × v`, `ω̇ = Ġ·Ė + G·Ë` (3.16).
pub fn base_twist(base_position: &Ref3, base_euler: &Ref3) -> ([f64; 6], [f64; 6]) {
    let e = v3(&base_euler.value);
    let ed = v3(&base_euler.rate);
    let r = rotation_zyx(e.x, e.y, e.z);
    let g = euler_rate_matrix(&e);
    let v = r.transpose() * v3(&base_position.rate);
    let w = g * ed;
    let vd = r.transpose() * v3(&base_position.accel) - w.cross(&v);
    let wd = euler_rate_matrix_dot(&e, &ed) * ed + g * v3(&base_euler.accel);
    let (mut twist, mut rate) = ([0.0; 6], [0.0; 6]);
    for k in 0..3 {
        (twist[k], twist[3 + k]) = (v[k], w[k]);
        (rate[k], rate[3 + k]) = (vd[k], wd[k]);
    }
    (twist, rate)
}

/// `(ee_position, ee_euler)` with rates and accelerations of B(n+1) at `p_ee` (in I) with
/// orientation `r_ee` (R_I_B(n+1)), twist `twist` and twist rate `twist_dot` (both in B(n+1)):
/// `ᴵṖ = R·v`, `ᴵP̈ = R·(ω × v + v̇)`, `Ė = G⁻¹·ω`, `Ë = G⁻¹·(ω̇ − Ġ·Ė)`; the Euler rates are
/// zero where the angles are singular (module doc).
pub fn references_from_twist(
    p_ee: [f64; 3],
    r_ee: &Matrix3<f64>,
    twist: &[f64; 6],
    twist_dot: &[f64; 6],
) -> Result<(Ref3, Ref3), SimError> {
    let v_ee = Vector3::new(twist[0], twist[1], twist[2]);
    let w_ee = Vector3::new(twist[3], twist[4], twist[5]);
    let vd_ee = Vector3::new(twist_dot[0], twist_dot[1], twist_dot[2]);
    let wd_ee = Vector3::new(twist_dot[3], twist_dot[4], twist_dot[5]);
    let position = Ref3 {
        value: p_ee,
        rate: (r_ee * v_ee).into(),
        accel: (r_ee * (w_ee.cross(&v_ee) + vd_ee)).into(),
    };
    let e_ee = euler_zyx(r_ee);
    let mut euler = Ref3 {
        value: e_ee,
        ..Ref3::default()
    };
    let ev = v3(&e_ee);
    if ev.y.cos().abs() >= EE_EULER_SINGULAR {
        if let Some(g_inv) = euler_rate_matrix_inverse(&ev) {
            let e_dot = g_inv * w_ee;
            euler.rate = e_dot.into();
            euler.accel = (g_inv * (wd_ee - euler_rate_matrix_dot(&ev, &e_dot) * e_dot)).into();
        }
    }
    let finite = [position, euler].iter().all(|r| {
        r.value
            .iter()
            .chain(&r.rate)
            .chain(&r.accel)
            .all(|x| x.is_finite())
    });
    if !finite {
        return Err(SimError::NonFinite("end-effector reference"));
    }
    Ok((position, euler))
}

/// [`end_effector_reference`] on `kernels`, as a mission's [`EeKinematics`].
pub fn kernel_ee_kinematics<K: VdcKernels + Send + Sync + 'static>(kernels: K) -> EeKinematics {
    Arc::new(move |d: &Desired| end_effector_reference(&kernels, d))
}

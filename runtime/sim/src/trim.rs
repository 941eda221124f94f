//! A trimmed hover: the rotor speeds that hold the robot level and at rest in a given arm pose.
//!
//! [`super::plant::Plant::hover_state`] spins every rotor at the mean hover thrust, which is an
//! equilibrium only when the whole robot's centre of mass lies on the thrust axis through B0 (the
//! thesis robots with their arms hanging down). An arm that starts reaching out (a generic robot
//! at its home pose) puts the centre of mass off that axis, and equal thrusts then leave the
//! arm's weight moment to be built up by the rotors' spin-up lag at t = 0. Here the rotors
//! instead carry the weight W = m_total·g at the centre of mass c (in B0, base level):
//! `F_B0 = [0, 0, W, c_y·W, −c_x·W, 0]`, the moment of (0, 0, W) at c about B0's origin, by the
//! allocator of the flight runtime (the same least-squares map as the actuation stage; thrust
//! along z_B0, the drag torques of (3.28) in the yaw row).

use crate::reference::{bodies, poses_in_base};
use aerovdc_core::actuation::{Allocator, AllocatorConfig, ThrustLimits};
use aerovdc_core::SimError;
use aerovdc_model::{Model, GRAVITY};
use nalgebra::{DVector, Vector3};

/// The centre of mass of the whole robot in B0 (m) and its mass (kg), arm joints at `q_arm`,
/// rotors at 0.
pub fn centre_of_mass(model: &Model, q_arm: &[f64]) -> (Vector3<f64>, f64) {
    let mut q = DVector::zeros(model.n_arm() + model.n_rotors());
    for (qi, v) in q.iter_mut().zip(q_arm) {
        *qi = *v;
    }
    let poses = poses_in_base(model, &q);
    let (mut sum, mut mass) = (Vector3::zeros(), 0.0);
    for (b, pose) in bodies(model).iter().zip(&poses) {
        let m = b.inertia.mass;
        sum += m * (pose.rotation * b.inertia.com + pose.translation);
        mass += m;
    }
    (if mass > 0.0 { sum / mass } else { sum }, mass)
}

/// Signed rotor speeds (rad/s, the plant's convention: the spin direction's sign) of a level
/// hover at rest with the arm at `q_arm` (module doc).
pub fn trimmed_rotor_speeds(model: &Model, q_arm: &[f64]) -> Result<Vec<f64>, SimError> {
    let (c, mass) = centre_of_mass(model, q_arm);
    let w = mass * GRAVITY;
    let wrench = [0.0, 0.0, w, c.y * w, -c.x * w, 0.0];
    let bad = |e: String| SimError::Mission {
        mission: "trim".into(),
        why: e,
    };
    let limits = ThrustLimits::from_model(model)
        .ok_or_else(|| bad("the rotors have no max_speed: no thrust limits".into()))?;
    let allocation = Allocator::new(model, &AllocatorConfig::new(limits))
        .and_then(|a| a.allocate(&wrench))
        .map_err(|e| bad(e.to_string()))?;
    Ok(model
        .rotors
        .iter()
        .zip(allocation.thrusts())
        .map(|(r, &t)| r.direction.sign() * (t.max(0.0) / r.k_thrust).sqrt())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerovdc_model::load_model;
    use std::path::Path;

    /// The trimmed thrusts carry the weight with no moment about the centre of mass; with equal
    /// thrusts a reaching arm would leave one.
    #[test]
    fn trimmed_thrusts_balance_the_weight_at_the_centre_of_mass() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/quad_arm6.urdf");
        let model = load_model(path).unwrap();
        let q = [0.0, 0.7, -0.5, 0.0, 0.3, 0.0];
        let speeds = trimmed_rotor_speeds(&model, &q).unwrap();
        let (c, mass) = centre_of_mass(&model, &q);
        let (mut f, mut m) = (0.0, Vector3::zeros());
        for (r, w) in model.rotors.iter().zip(&speeds) {
            let t = r.k_thrust * w * w;
            f += t;
            m += (r.joint.origin.translation - c).cross(&Vector3::new(0.0, 0.0, t));
        }
        let weight = mass * GRAVITY;
        assert!((f - weight).abs() < 1e-9 * weight, "{f} vs {weight}");
        assert!(
            m.x.abs() < 1e-9 * weight && m.y.abs() < 1e-9 * weight,
            "{m:?}"
        );
        assert!(
            c.x.abs() > 1e-3,
            "the pose must put the centre of mass off axis: {c:?}"
        );
    }
}

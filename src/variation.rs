//! What a campaign (`aerovdc sweep`, docs/campaigns.md) changes in one `aerovdc sim` run beyond
//! [`crate::sim::SimOptions`]: the unknown payload of §11.1.1, the error of the controller's
//! model against the plant's, the battery's state of charge, and the controller's gains.
//!
//! # Which model is perturbed
//!
//! The plant always runs the true model: for a compiled-in robot its generated dynamics are
//! fixed at build time, for a URDF it is the interpreted reference of that URDF. The
//! [`ModelErrors`] are applied to the **controller's copy** of the model, everything that stands
//! for the flight software's knowledge of the robot: the VDC's initial parameter estimates θ̂₀
//! (3.22) and their bounds (the configuration's `validate`), the rotor constants kT and kQ of
//! (3.28) in the VDC, the thrust allocator and the ESC drive, the PID's gain design (§11.1.2) and
//! the land detector's hover thrust. The VDC kernels are kinematic (transforms, regressors,
//! constraint matrices: no inertial parameter is compiled into them), so the perturbed θ̂₀ and
//! kT/kQ are all the controller knows of the dynamics. The geometry (joint origins, axes, the
//! rotor positions) is not perturbed.

use aerovdc_core::vdc::config::{ControllerConfig, Diag};
use aerovdc_model::Model;
use anyhow::{bail, Result};
use serde::Serialize;

/// Scale factors of the controller's model against the plant's (module doc); 1 = exact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ModelErrors {
    /// Every body's mass m (the centres of mass are kept).
    pub mass_scale: f64,
    /// Every body's inertia about its centre of mass, Ic.
    pub inertia_scale: f64,
    /// Every rotor's thrust constant kT of (3.28).
    pub k_thrust_scale: f64,
    /// Every rotor's drag-torque constant kQ of (3.28).
    pub k_drag_scale: f64,
}

impl Default for ModelErrors {
    fn default() -> Self {
        ModelErrors {
            mass_scale: 1.0,
            inertia_scale: 1.0,
            k_thrust_scale: 1.0,
            k_drag_scale: 1.0,
        }
    }
}

impl ModelErrors {
    /// No error at all (the controller's model is the plant's).
    pub fn is_exact(&self) -> bool {
        *self == ModelErrors::default()
    }

    /// Checks that every factor is finite and positive.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("mass_scale", self.mass_scale),
            ("inertia_scale", self.inertia_scale),
            ("k_thrust_scale", self.k_thrust_scale),
            ("k_drag_scale", self.k_drag_scale),
        ] {
            if !(v.is_finite() && v > 0.0) {
                bail!("{name} = {v}: a model scale factor must be finite and > 0");
            }
        }
        Ok(())
    }

    /// The controller's copy of `truth`: masses, inertias, kT and kQ scaled.
    pub fn apply(&self, truth: &Model) -> Model {
        let mut m = truth.clone();
        let scale = |i: &mut aerovdc_model::Inertia| {
            i.mass *= self.mass_scale;
            i.inertia_com *= self.inertia_scale;
        };
        scale(&mut m.base.inertia);
        for link in &mut m.arm {
            scale(&mut link.body.inertia);
        }
        scale(&mut m.end_effector.object);
        for r in &mut m.rotors {
            scale(&mut r.body.inertia);
            r.k_thrust *= self.k_thrust_scale;
            r.k_drag *= self.k_drag_scale;
        }
        m
    }
}

/// One controller gain set by its configuration key (`robots/NAME.toml`, thesis Table 11.2):
/// `gains.lambda_*`, `gains.pitch_to_ee_z`, `k.base|links|object|rotors` or
/// `gamma.base|links|object|rotors`. A single number sets every diagonal entry (and every link).
pub const GAIN_KEYS: [&str; 16] = [
    "gains.lambda_qm",
    "gains.lambda_e",
    "gains.lambda_z",
    "gains.lambda_p_b0",
    "gains.lambda_psi",
    "gains.lambda_p_ee",
    "gains.lambda_e_ee",
    "gains.pitch_to_ee_z",
    "k.base",
    "k.links",
    "k.object",
    "k.rotors",
    "gamma.base",
    "gamma.links",
    "gamma.object",
    "gamma.rotors",
];

/// Everything of one run that [`crate::sim::SimOptions`] does not say (module doc).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Variation {
    /// The mass of the object grasped (§11.1.1: "an unknown 0.5 kg ball"), instead of the
    /// mission's; 0: none is grasped.
    pub payload_kg: Option<f64>,
    /// The grasped object's radius (m), instead of the mission's: a solid ball of inertia
    /// `2/5·m·r²` about its centre at B(n+1); 0: a point mass.
    pub payload_radius_m: Option<f64>,
    /// The controller's model against the plant's.
    pub model_errors: ModelErrors,
    /// The battery's state of charge at t = 0, in [0, 1] (default: the plant's 0.9).
    pub battery_soc: Option<f64>,
    /// `false`: every Γ of the VDC is 0, no parameter adapts (§5, Table 11.2 Γ = 0).
    pub adaptation: Option<bool>,
    /// Gains by key ([`GAIN_KEYS`]), applied in order, before `adaptation`.
    pub gains: Vec<(String, f64)>,
}

impl Variation {
    /// Applies the gains and `adaptation` to a VDC configuration (before its validation).
    pub fn apply_to_config(&self, c: &mut ControllerConfig) -> Result<()> {
        for (key, v) in &self.gains {
            let vec = |old: &Option<Vec<f64>>| Some(vec![*v; old.as_ref().map_or(1, Vec::len)]);
            let g = &mut c.gains;
            match key.as_str() {
                "gains.lambda_qm" => g.lambda_qm = vec(&g.lambda_qm),
                "gains.lambda_e" => g.lambda_e = vec(&g.lambda_e),
                "gains.lambda_z" => g.lambda_z = Some(*v),
                "gains.lambda_p_b0" => g.lambda_p_b0 = vec(&g.lambda_p_b0),
                "gains.lambda_psi" => g.lambda_psi = Some(*v),
                "gains.lambda_p_ee" => g.lambda_p_ee = vec(&g.lambda_p_ee),
                "gains.lambda_e_ee" => g.lambda_e_ee = vec(&g.lambda_e_ee),
                "gains.pitch_to_ee_z" => g.pitch_to_ee_z = Some(*v),
                "k.base" => c.k.base = Diag::Scalar(*v),
                "k.links" => c.k.links.iter_mut().for_each(|d| *d = Diag::Scalar(*v)),
                "k.object" => c.k.object = Diag::Scalar(*v),
                "k.rotors" => c.k.rotors = Some(Diag::Scalar(*v)),
                "gamma.base" => c.gamma.base = Diag::Scalar(*v),
                "gamma.links" => c.gamma.links.iter_mut().for_each(|d| *d = Diag::Scalar(*v)),
                "gamma.object" => c.gamma.object = Diag::Scalar(*v),
                "gamma.rotors" => c.gamma.rotors = Some(Diag::Scalar(*v)),
                other => bail!(
                    "unknown gain `{other}`; expected one of {}",
                    GAIN_KEYS.join(", ")
                ),
            }
        }
        if self.adaptation == Some(false) {
            let off = &mut c.gamma;
            off.base = Diag::Scalar(0.0);
            off.links.iter_mut().for_each(|d| *d = Diag::Scalar(0.0));
            off.object = Diag::Scalar(0.0);
            if off.rotors.is_some() {
                off.rotors = Some(Diag::Scalar(0.0));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_errors_scale_the_controllers_copy_only() {
        let truth = crate::robots::model("thesis_sim_octo_arm2").unwrap();
        let e = ModelErrors {
            mass_scale: 1.2,
            inertia_scale: 0.5,
            k_thrust_scale: 0.9,
            k_drag_scale: 1.1,
        };
        let c = e.apply(&truth);
        assert!((c.base.inertia.mass - 1.2 * truth.base.inertia.mass).abs() < 1e-12);
        assert!((c.total_mass() - 1.2 * truth.total_mass()).abs() < 1e-9);
        let (a, b) = (c.arm[0].body.inertia, truth.arm[0].body.inertia);
        assert!((a.inertia_com - 0.5 * b.inertia_com).norm() < 1e-15);
        assert_eq!(a.com, b.com);
        assert!((c.rotors[3].k_thrust - 0.9 * truth.rotors[3].k_thrust).abs() < 1e-15);
        assert!((c.rotors[3].k_drag - 1.1 * truth.rotors[3].k_drag).abs() < 1e-15);
        assert!(ModelErrors::default().is_exact());
        assert!(ModelErrors {
            mass_scale: 0.0,
            ..e
        }
        .validate()
        .is_err());
    }

    #[test]
    fn adaptation_off_and_gains_reach_the_validated_configuration() {
        let info = crate::robots::robot("thesis_sim_octo_arm2").unwrap();
        let model = info.model().unwrap();
        let source = crate::controllers::find_config(info.module, None, None);
        let load = |v: &Variation| {
            crate::controllers::load_config_with(&source, &model, None, None, |c| {
                v.apply_to_config(c)
            })
        };
        let on = load(&Variation::default()).unwrap();
        assert!(!on.bodies[0].adaptation.is_off());
        let off = load(&Variation {
            adaptation: Some(false),
            gains: vec![("k.base".into(), 7.0), ("gains.lambda_e".into(), 3.0)],
            ..Default::default()
        })
        .unwrap();
        assert!(off.bodies.iter().all(|b| b.adaptation.is_off()));
        assert_eq!(off.bodies[0].k, [7.0; 6]);
        assert_eq!(off.config.gains.lambda_e, Some(vec![3.0; 3]));
        let bad = Variation {
            gains: vec![("k.base".into(), -1.0)],
            ..Default::default()
        };
        assert!(format!("{:#}", load(&bad).unwrap_err()).contains("k.base"));
    }
}

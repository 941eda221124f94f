//! Numeric checks on single links and joints: finite numbers, positive masses, physically
//! valid inertias (positive definite, triangle inequality), non-zero axes.

use super::error::UrdfErrorKind;
use crate::model::{Inertia, Pose};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Relative tolerance of the triangle inequality on principal moments.
const TRIANGLE_TOLERANCE: f64 = 1e-9;

pub fn finite(subject: &str, field: &str, values: &[f64]) -> Result<(), UrdfErrorKind> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(UrdfErrorKind::NonFinite {
            subject: subject.to_string(),
            field: field.to_string(),
        })
    }
}

/// A URDF `<origin>` as a pose, after checking its numbers.
pub fn origin(subject: &str, o: &urdf_rs::Pose) -> Result<Pose, UrdfErrorKind> {
    finite(subject, "origin xyz", &o.xyz.0)?;
    finite(subject, "origin rpy", &o.rpy.0)?;
    Ok(Pose::from_xyz_rpy(o.xyz.0, o.rpy.0))
}

/// The link's mass properties in the link frame, if it has an `<inertial>` element.
/// An inertial `origin rpy` rotates the inertia: `I_link = R·I·Rᵀ`.
pub fn link_inertia(
    link: &urdf_rs::Link,
    has_inertial: bool,
) -> Result<Option<Inertia>, UrdfErrorKind> {
    if !has_inertial {
        return Ok(None);
    }
    let subject = format!("link '{}'", link.name);
    let inertial = &link.inertial;
    let pose = origin(&subject, &inertial.origin)?;
    let i = &inertial.inertia;
    finite(&subject, "mass", &[inertial.mass.value])?;
    finite(
        &subject,
        "inertia",
        &[i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz],
    )?;
    let mass = inertial.mass.value;
    if mass <= 0.0 {
        return Err(UrdfErrorKind::BadMass {
            link: link.name.clone(),
            mass,
        });
    }
    let inertia = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    check_inertia(&link.name, &inertia)?;
    Ok(Some(Inertia {
        mass,
        com: pose.translation,
        inertia_com: pose.rotation * inertia * pose.rotation.transpose(),
    }))
}

/// Positive definite, and each principal moment at most the sum of the other two.
pub fn check_inertia(link: &str, inertia: &Matrix3<f64>) -> Result<(), UrdfErrorKind> {
    let eig = SymmetricEigen::new(*inertia).eigenvalues;
    let mut p = [eig[0], eig[1], eig[2]];
    p.sort_by(f64::total_cmp);
    let bad = |reason: String| UrdfErrorKind::BadInertia {
        link: link.to_string(),
        reason,
    };
    if p[0] <= 0.0 {
        return Err(bad(format!(
            "is not positive definite (principal moments {:.6e}, {:.6e}, {:.6e})",
            p[0], p[1], p[2]
        )));
    }
    if p[2] > (p[0] + p[1]) * (1.0 + TRIANGLE_TOLERANCE) {
        return Err(bad(format!(
            "breaks the triangle inequality: principal moment {:.6e} exceeds {:.6e} + {:.6e}",
            p[2], p[0], p[1]
        )));
    }
    Ok(())
}

/// The joint axis as a unit vector.
pub fn axis(joint: &urdf_rs::Joint) -> Result<Vector3<f64>, UrdfErrorKind> {
    finite(
        &format!("joint '{}'", joint.name),
        "axis",
        &joint.axis.xyz.0,
    )?;
    let a = Vector3::from(joint.axis.xyz.0);
    let norm = a.norm();
    if norm < 1e-12 {
        return Err(UrdfErrorKind::ZeroAxis(joint.name.clone()));
    }
    Ok(a / norm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_rod_within_tolerance_passes_and_impossible_body_fails() {
        let rod = Matrix3::from_diagonal(&Vector3::new(1e-6, 0.5, 0.5));
        assert!(check_inertia("rod", &rod).is_ok());
        let impossible = Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.3));
        assert!(matches!(
            check_inertia("x", &impossible),
            Err(UrdfErrorKind::BadInertia { .. })
        ));
        let indefinite = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(check_inertia("x", &indefinite).is_err());
    }
}

//! The `<collision>` geometry of the base body, for the simulator's ground contact
//! (`aerovdc_sim::ground`): every `<collision>` element of the links merged into the base
//! (the root link and every link welded to it by fixed joints), as primitive shapes posed in
//! the base frame B0. Meshes are skipped (no vertices are read); a capsule is kept as its
//! cylinder with hemispherical caps.

use super::error::UrdfErrorKind;
use super::validate;
use crate::model::{BodyRef, Model, Pose};

/// A primitive collision shape in its own frame (URDF conventions: box and cylinder centred on
/// the origin, the cylinder's axis along z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Edge lengths along x, y, z (m).
    Box {
        size: [f64; 3],
    },
    /// Radius and length along z (m).
    Cylinder {
        radius: f64,
        length: f64,
    },
    /// A cylinder of `length` along z with hemispherical caps of `radius` (m).
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
}

/// One collision element of the base body.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseCollision {
    /// The URDF link it belongs to.
    pub link: String,
    /// The shape's frame in B0 (the link's pose in the base composed with the element's
    /// `<origin>`).
    pub pose: Pose,
    pub shape: Shape,
}

/// The collision shapes of `model`'s base body in the URDF `text` the model was read from.
/// Errors: unparsable URDF, non-finite or negative dimensions.
pub fn base_collisions(text: &str, model: &Model) -> Result<Vec<BaseCollision>, UrdfErrorKind> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfErrorKind::Parse(e.to_string()))?;
    let mut out = Vec::new();
    for link in &robot.links {
        let Some(frame) = model
            .frames
            .iter()
            .find(|f| f.name == link.name && f.body == BodyRef::Base)
        else {
            continue;
        };
        for c in &link.collision {
            let subject = format!("collision of link '{}'", link.name);
            let origin = validate::origin(&subject, &c.origin)?;
            let dims = |v: &[f64]| -> Result<(), UrdfErrorKind> {
                validate::finite(&subject, "geometry", v)?;
                if v.iter().any(|x| *x < 0.0) {
                    return Err(UrdfErrorKind::Parse(format!(
                        "{subject}: negative geometry dimension"
                    )));
                }
                Ok(())
            };
            use urdf_rs::Geometry as G;
            let shape = match &c.geometry {
                G::Box { size } => {
                    dims(&size.0)?;
                    Shape::Box { size: size.0 }
                }
                G::Cylinder { radius, length } => {
                    dims(&[*radius, *length])?;
                    Shape::Cylinder {
                        radius: *radius,
                        length: *length,
                    }
                }
                G::Capsule { radius, length } => {
                    dims(&[*radius, *length])?;
                    Shape::Capsule {
                        radius: *radius,
                        length: *length,
                    }
                }
                G::Sphere { radius } => {
                    dims(&[*radius])?;
                    Shape::Sphere { radius: *radius }
                }
                G::Mesh { .. } => continue,
            };
            out.push(BaseCollision {
                link: link.name.clone(),
                pose: frame.pose.compose(&origin),
                shape,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn firefly_base_box_and_no_rotor_cylinders() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../robots/rotors_hex_arm2.urdf"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let model = crate::parse_model(&text, path).unwrap();
        let c = base_collisions(&text, &model).unwrap();
        assert_eq!(c.len(), 1, "{c:?}");
        assert_eq!(c[0].link, "base_link_inertia");
        assert_eq!(
            c[0].shape,
            Shape::Box {
                size: [0.1, 0.1, 0.16]
            }
        );
        assert!(c[0].pose.translation.norm() < 1e-12);
    }

    #[test]
    fn robots_without_collision_geometry_give_none() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../robots/thesis_sim_octo_arm2.urdf"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let model = crate::parse_model(&text, path).unwrap();
        assert!(base_collisions(&text, &model).unwrap().is_empty());
    }
}

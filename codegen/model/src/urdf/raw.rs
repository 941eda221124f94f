//! The raw-XML pass over a URDF file (roxmltree), for what urdf-rs does not keep:
//!
//! - which links have an `<inertial>` element at all (urdf-rs fills in zeros);
//! - which joints give explicit `lower`/`upper` limits (to spot RotorS' locked revolute joints);
//! - rotors declared by RotorS / PX4 `<gazebo><plugin>` motor-model blocks
//!   (`jointName`, `turningDirection`, `motorConstant`, `momentConstant`, `maxRotVelocity`,
//!   `timeConstantUp`, `timeConstantDown`, `motorNumber`);
//! - the project's own `<aerovdc>` extension element (see the README, "URDF extension").

use super::error::UrdfErrorKind;
use crate::model::SpinDirection;
use std::collections::{HashMap, HashSet};

/// Where a rotor declaration came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RotorSource {
    Gazebo,
    Extension,
}

/// One rotor declaration; missing fields are `None`.
#[derive(Clone, Debug, PartialEq)]
pub struct RotorDecl {
    pub joint: String,
    pub source: RotorSource,
    pub k_thrust: Option<f64>,
    pub k_drag: Option<f64>,
    /// RotorS `momentConstant` = kQ/kT (m).
    pub moment_constant: Option<f64>,
    pub direction: Option<SpinDirection>,
    pub max_speed: Option<f64>,
    pub time_constant_up: Option<f64>,
    pub time_constant_down: Option<f64>,
    pub motor_number: Option<i64>,
}

impl RotorDecl {
    fn new(joint: String, source: RotorSource) -> Self {
        RotorDecl {
            joint,
            source,
            k_thrust: None,
            k_drag: None,
            moment_constant: None,
            direction: None,
            max_speed: None,
            time_constant_up: None,
            time_constant_down: None,
            motor_number: None,
        }
    }

    /// Fields of `over` replace those of `self` where `over` has them.
    pub fn overridden_by(mut self, over: &RotorDecl) -> RotorDecl {
        macro_rules! take {
            ($($f:ident),*) => { $( if over.$f.is_some() { self.$f = over.$f; } )* };
        }
        take!(
            k_thrust,
            k_drag,
            moment_constant,
            direction,
            max_speed,
            time_constant_up,
            time_constant_down,
            motor_number
        );
        if over.k_drag.is_some() {
            self.moment_constant = None;
        }
        self.source = over.source;
        self
    }
}

/// Everything the raw pass extracts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawInfo {
    pub links_with_inertial: HashSet<String>,
    /// Joint name → (explicit lower, explicit upper).
    pub explicit_limits: HashMap<String, (Option<f64>, Option<f64>)>,
    /// Rotor declarations in file order (gazebo blocks and extension entries, unmerged).
    pub rotors: Vec<RotorDecl>,
    pub end_effector: Option<String>,
}

/// Runs the raw pass. Errors are XML syntax errors or malformed extension / plugin values.
pub fn scan(text: &str) -> Result<RawInfo, UrdfErrorKind> {
    let doc = roxmltree::Document::parse(text).map_err(|e| UrdfErrorKind::Xml(e.to_string()))?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(UrdfErrorKind::Parse(format!(
            "the root element is <{}>, not <robot>",
            robot.tag_name().name()
        )));
    }
    let mut info = RawInfo::default();
    for node in robot.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" if node.children().any(|c| c.has_tag_name("inertial")) => {
                if let Some(name) = node.attribute("name") {
                    info.links_with_inertial.insert(name.to_string());
                }
            }
            "joint" => {
                if let (Some(name), Some(limit)) = (
                    node.attribute("name"),
                    node.children().find(|c| c.has_tag_name("limit")),
                ) {
                    let num = |a| limit.attribute(a).and_then(|v: &str| v.trim().parse().ok());
                    info.explicit_limits
                        .insert(name.to_string(), (num("lower"), num("upper")));
                }
            }
            "gazebo" => {
                for plugin in node.children().filter(|c| c.has_tag_name("plugin")) {
                    if is_motor_model(&plugin) {
                        info.rotors.push(gazebo_rotor(&plugin)?);
                    }
                }
            }
            "aerovdc" => scan_extension(&node, &mut info)?,
            _ => {}
        }
    }
    Ok(info)
}

fn is_motor_model(plugin: &roxmltree::Node) -> bool {
    plugin
        .attribute("filename")
        .is_some_and(|f| f.contains("motor_model"))
        || plugin.children().any(|c| c.has_tag_name("motorConstant"))
}

fn parse_direction(value: &str) -> Option<SpinDirection> {
    match value.trim().to_ascii_lowercase().as_str() {
        "ccw" | "1" | "+1" | "1.0" => Some(SpinDirection::Ccw),
        "cw" | "-1" | "-1.0" => Some(SpinDirection::Cw),
        _ => None,
    }
}

fn gazebo_rotor(plugin: &roxmltree::Node) -> Result<RotorDecl, UrdfErrorKind> {
    let text = |tag: &str| {
        plugin
            .children()
            .find(|c| c.has_tag_name(tag))
            .map(|c| c.text().unwrap_or("").trim().to_string())
    };
    let plugin_name = plugin.attribute("name").unwrap_or("?");
    let joint = text("jointName").filter(|j| !j.is_empty()).ok_or_else(|| {
        UrdfErrorKind::Extension(format!(
            "gazebo motor-model plugin '{plugin_name}' has no <jointName>"
        ))
    })?;
    let mut decl = RotorDecl::new(joint.clone(), RotorSource::Gazebo);
    let number = |tag: &str| -> Result<Option<f64>, UrdfErrorKind> {
        match text(tag) {
            None => Ok(None),
            Some(v) => v.parse::<f64>().map(Some).map_err(|_| bad(&joint, tag, &v)),
        }
    };
    decl.k_thrust = number("motorConstant")?;
    decl.moment_constant = number("momentConstant")?;
    decl.max_speed = number("maxRotVelocity")?;
    decl.time_constant_up = number("timeConstantUp")?;
    decl.time_constant_down = number("timeConstantDown")?;
    decl.motor_number = match text("motorNumber") {
        None => None,
        Some(v) => Some(v.parse().map_err(|_| bad(&joint, "motorNumber", &v))?),
    };
    decl.direction = match text("turningDirection") {
        None => None,
        Some(v) => Some(parse_direction(&v).ok_or_else(|| bad(&joint, "turningDirection", &v))?),
    };
    Ok(decl)
}

fn bad(joint: &str, field: &str, value: &str) -> UrdfErrorKind {
    UrdfErrorKind::BadRotorParameter {
        joint: joint.to_string(),
        field: field.to_string(),
        reason: format!("'{value}' is not a valid value"),
    }
}

const ROTOR_ATTRIBUTES: [&str; 7] = [
    "joint",
    "kT",
    "kQ",
    "direction",
    "max_speed",
    "time_constant_up",
    "time_constant_down",
];

fn scan_extension(node: &roxmltree::Node, info: &mut RawInfo) -> Result<(), UrdfErrorKind> {
    for child in node.children().filter(|c| c.is_element()) {
        match child.tag_name().name() {
            "end_effector" => {
                let link = child.attribute("link").ok_or_else(|| {
                    UrdfErrorKind::Extension("<end_effector> needs a link=\"...\" attribute".into())
                })?;
                if info.end_effector.replace(link.to_string()).is_some() {
                    return Err(UrdfErrorKind::Extension(
                        "<end_effector> is given more than once".into(),
                    ));
                }
            }
            "rotor" => {
                for attr in child.attributes() {
                    if !ROTOR_ATTRIBUTES.contains(&attr.name()) {
                        return Err(UrdfErrorKind::Extension(format!(
                            "<rotor> has unknown attribute '{}' (known: {})",
                            attr.name(),
                            ROTOR_ATTRIBUTES.join(", ")
                        )));
                    }
                }
                let joint = child.attribute("joint").ok_or_else(|| {
                    UrdfErrorKind::Extension("<rotor> needs a joint=\"...\" attribute".into())
                })?;
                let mut decl = RotorDecl::new(joint.to_string(), RotorSource::Extension);
                let number = |a: &str| -> Result<Option<f64>, UrdfErrorKind> {
                    match child.attribute(a) {
                        None => Ok(None),
                        Some(v) => v.trim().parse().map(Some).map_err(|_| bad(joint, a, v)),
                    }
                };
                decl.k_thrust = number("kT")?;
                decl.k_drag = number("kQ")?;
                decl.max_speed = number("max_speed")?;
                decl.time_constant_up = number("time_constant_up")?;
                decl.time_constant_down = number("time_constant_down")?;
                decl.direction = match child.attribute("direction") {
                    None => None,
                    Some(v) => Some(parse_direction(v).ok_or_else(|| bad(joint, "direction", v))?),
                };
                info.rotors.push(decl);
            }
            other => {
                return Err(UrdfErrorKind::Extension(format!(
                    "unknown element <{other}> (known: <end_effector>, <rotor>)"
                )))
            }
        }
    }
    Ok(())
}

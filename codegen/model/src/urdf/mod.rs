//! URDF front-end: file → validated [`Model`] (conventions, "URDF input").
//!
//! 1. urdf-rs reads links and joints; the raw-XML pass ([`raw`]) reads what urdf-rs drops
//!    (rotor motor-model blocks, the `<aerovdc>` extension, which elements were present).
//! 2. The tree is checked: one root, no cycle, every joint's links defined, one parent per link.
//! 3. Joints are classified: rotor (declared), fixed (`fixed`, or a revolute joint whose explicit
//!    limits are equal, as RotorS mounts its sensors), or arm (every other movable joint).
//! 4. Fixed joints are merged: each link is owned by the nearest body (the root, or the child of
//!    a movable joint) and its inertia is moved into that body's frame.
//! 5. The arm must be one serial chain from the base; rotors must hang on the base; the
//!    end-effector frame B(n+1) is declared or is the last arm link's unique leaf.

pub mod collision;
pub mod error;
pub mod raw;
pub mod validate;

pub use error::{UrdfError, UrdfErrorKind};

use crate::model::{
    ArmLink, Body, BodyRef, EndEffector, Frame, Inertia, Joint, JointKind, Model, Pose, Rotor,
};
use raw::{RawInfo, RotorDecl};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// Parallel-axis tolerance for rotor thrust directions (cosine of the angle).
const PARALLEL_COS: f64 = 1.0 - 1e-9;

/// Reads and validates a URDF file.
pub fn load_model(path: impl AsRef<Path>) -> Result<Model, UrdfError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| UrdfError {
        file: path.to_path_buf(),
        kind: UrdfErrorKind::Io(e.to_string()),
    })?;
    parse_model(&text, path)
}

/// Validates URDF text; `path` is used for error messages and recorded in the model.
pub fn parse_model(text: &str, path: impl AsRef<Path>) -> Result<Model, UrdfError> {
    let path = path.as_ref();
    build(text, path).map_err(|kind| UrdfError {
        file: path.to_path_buf(),
        kind,
    })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Class {
    Fixed,
    Arm,
    Rotor,
}

/// The link tree with classified joints.
struct Tree<'a> {
    links: HashMap<&'a str, &'a urdf_rs::Link>,
    /// Child joints of each link, in file order.
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    root: &'a str,
    class: HashMap<&'a str, Class>,
    /// Fixed joints (and locked revolute joints) with their constant pose.
    fixed_pose: HashMap<&'a str, Pose>,
}

/// Where a link ended up: the body link that owns it and its pose in that body's frame.
#[derive(Clone, Copy)]
struct Owner<'a> {
    body: &'a str,
    pose: Pose,
}

fn build(text: &str, path: &Path) -> Result<Model, UrdfErrorKind> {
    let raw = raw::scan(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfErrorKind::Parse(e.to_string()))?;
    let tree = topology(&robot, &raw)?;
    let owners = owners(&tree)?;

    // Arm chain: from the base, follow the one arm joint whose parent body is the current body.
    let body_of = |link: &str| owners[link].body;
    let mut arm_joints: Vec<&urdf_rs::Joint> = Vec::new();
    let mut current = tree.root;
    loop {
        let next: Vec<&urdf_rs::Joint> = robot
            .joints
            .iter()
            .filter(|j| {
                tree.class[j.name.as_str()] == Class::Arm && body_of(&j.parent.link) == current
            })
            .collect();
        match next.as_slice() {
            [] => break,
            [j] => {
                arm_joints.push(j);
                current = &j.child.link;
            }
            many => {
                return Err(UrdfErrorKind::ArmNotSerial {
                    link: current.to_string(),
                    joints: names(many.iter().map(|j| j.name.as_str())),
                })
            }
        }
    }
    for j in &robot.joints {
        if tree.class[j.name.as_str()] == Class::Arm && !arm_joints.iter().any(|a| a.name == j.name)
        {
            return Err(UrdfErrorKind::BadJoint {
                joint: j.name.clone(),
                reason: format!(
                    "it is not on the arm chain from the base (it hangs on body '{}'); \
                     only the base carries rotors and one serial arm",
                    body_of(&j.parent.link)
                ),
            });
        }
    }
    let last_body = current;

    let ee_link = end_effector_link(&tree, &owners, &raw, last_body)?;
    // Links welded to the end-effector link (it included) form the held object B(n+1).
    let object_links: HashSet<&str> = if ee_link == last_body {
        HashSet::new()
    } else {
        subtree(&tree, ee_link)
    };
    let ee_pose = owners[ee_link].pose;

    // Inertia of each body and of the object, merged over fixed joints.
    let mut body_inertia: HashMap<&str, Inertia> = HashMap::new();
    let mut object = Inertia::zero();
    let mut merged: HashMap<&str, Vec<String>> = HashMap::new();
    for link in &robot.links {
        let name = link.name.as_str();
        let owner = owners[name];
        if name != owner.body {
            merged
                .entry(owner.body)
                .or_default()
                .push(link.name.clone());
        }
        let Some(inertia) = validate::link_inertia(link, raw.links_with_inertial.contains(name))?
        else {
            continue;
        };
        if object_links.contains(name) {
            let pose = ee_pose.inverse().compose(&owner.pose);
            object = object.combined(&inertia.expressed_in_parent(&pose));
        } else {
            let acc = body_inertia.entry(owner.body).or_insert_with(Inertia::zero);
            *acc = acc.combined(&inertia.expressed_in_parent(&owner.pose));
        }
    }
    let body = |link: &str| -> Result<Body, UrdfErrorKind> {
        let inertia = body_inertia
            .get(link)
            .copied()
            .unwrap_or_else(Inertia::zero);
        if inertia.mass <= 0.0 {
            return Err(UrdfErrorKind::NoInertia(link.to_string()));
        }
        let mut merged_links = merged.get(link).cloned().unwrap_or_default();
        merged_links.retain(|l| !object_links.contains(l.as_str()));
        Ok(Body {
            link: link.to_string(),
            inertia,
            merged_links,
        })
    };

    let base = body(tree.root)?;
    let mut arm = Vec::new();
    for j in &arm_joints {
        arm.push(ArmLink {
            joint: movable_joint(j, &owners, &raw)?,
            body: body(&j.child.link)?,
        });
    }
    let rotors = rotors(&robot, &tree, &owners, &raw, &body)?;

    let body_ref = |body_link: &str| -> BodyRef {
        if let Some(i) = arm_joints.iter().position(|j| j.child.link == body_link) {
            BodyRef::Arm(i)
        } else if let Some(i) = rotors.iter().position(|r| r.body.link == body_link) {
            BodyRef::Rotor(i)
        } else {
            BodyRef::Base
        }
    };
    let frames = robot
        .links
        .iter()
        .map(|l| {
            let owner = owners[l.name.as_str()];
            Frame {
                name: l.name.clone(),
                body: body_ref(owner.body),
                pose: owner.pose,
            }
        })
        .collect();

    Ok(Model {
        name: robot.name.clone(),
        source: path.display().to_string(),
        base,
        arm,
        end_effector: EndEffector {
            link: ee_link.to_string(),
            pose: ee_pose,
            object,
        },
        rotors,
        frames,
    })
}

fn names<'a>(it: impl Iterator<Item = &'a str>) -> String {
    it.map(|s| format!("'{s}'")).collect::<Vec<_>>().join(", ")
}

/// Checks names and structure; classifies joints.
fn topology<'a>(robot: &'a urdf_rs::Robot, raw: &RawInfo) -> Result<Tree<'a>, UrdfErrorKind> {
    if robot.links.is_empty() {
        return Err(UrdfErrorKind::NoLinks);
    }
    let mut links = HashMap::new();
    for l in &robot.links {
        if links.insert(l.name.as_str(), l).is_some() {
            return Err(UrdfErrorKind::DuplicateLink(l.name.clone()));
        }
    }
    let rotor_names: HashSet<&str> = raw.rotors.iter().map(|r| r.joint.as_str()).collect();
    let mut seen_joints = HashSet::new();
    let mut parent_of: HashMap<&str, &str> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    let mut class = HashMap::new();
    let mut fixed_pose = HashMap::new();
    for j in &robot.joints {
        let name = j.name.as_str();
        if !seen_joints.insert(name) {
            return Err(UrdfErrorKind::DuplicateJoint(j.name.clone()));
        }
        for link in [&j.parent.link, &j.child.link] {
            if !links.contains_key(link.as_str()) {
                return Err(UrdfErrorKind::MissingLink {
                    joint: j.name.clone(),
                    link: link.clone(),
                });
            }
        }
        if let Some(other) = parent_of.insert(j.child.link.as_str(), name) {
            return Err(UrdfErrorKind::SeveralParents {
                link: j.child.link.clone(),
                joints: names([other, name].into_iter()),
            });
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
        let origin = validate::origin(&format!("joint '{name}'"), &j.origin)?;
        let explicit = raw
            .explicit_limits
            .get(name)
            .copied()
            .unwrap_or((None, None));
        use urdf_rs::JointType as T;
        let c = match j.joint_type {
            T::Fixed => {
                fixed_pose.insert(name, origin);
                Class::Fixed
            }
            T::Revolute | T::Continuous | T::Prismatic => {
                let axis = validate::axis(j)?;
                if rotor_names.contains(name) {
                    Class::Rotor
                } else if let (T::Revolute, (Some(lo), Some(hi))) = (&j.joint_type, explicit) {
                    validate::finite(&format!("joint '{name}'"), "limit", &[lo, hi])?;
                    if lo > hi {
                        return Err(UrdfErrorKind::BadJoint {
                            joint: j.name.clone(),
                            reason: format!("lower limit {lo} exceeds upper limit {hi}"),
                        });
                    }
                    if lo == hi {
                        // A locked revolute joint (RotorS mounts sensors this way): fixed at q = lo.
                        let lock = Joint {
                            name: j.name.clone(),
                            kind: JointKind::Revolute,
                            origin,
                            axis,
                            limits: None,
                            effort_limit: None,
                            velocity_limit: None,
                        };
                        fixed_pose.insert(name, lock.pose(lo));
                        Class::Fixed
                    } else {
                        Class::Arm
                    }
                } else {
                    Class::Arm
                }
            }
            ref other => {
                return Err(UrdfErrorKind::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                })
            }
        };
        class.insert(name, c);
    }
    for r in &raw.rotors {
        if !seen_joints.contains(r.joint.as_str()) {
            return Err(UrdfErrorKind::RotorJointNotFound {
                joint: r.joint.clone(),
            });
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_of.contains_key(l))
        .collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => {
            return Err(UrdfErrorKind::Cycle(robot.links[0].name.clone()));
        }
        many => return Err(UrdfErrorKind::SeveralRoots(names(many.iter().copied()))),
    };
    Ok(Tree {
        links,
        children,
        root,
        class,
        fixed_pose,
    })
}

/// Walks the tree from the root and finds the owning body of every link. A link the walk
/// never reaches sits on a cycle.
fn owners<'a>(tree: &Tree<'a>) -> Result<HashMap<&'a str, Owner<'a>>, UrdfErrorKind> {
    let mut owners = HashMap::new();
    owners.insert(
        tree.root,
        Owner {
            body: tree.root,
            pose: Pose::identity(),
        },
    );
    let mut stack = vec![tree.root];
    while let Some(link) = stack.pop() {
        let here = owners[link];
        for j in tree.children.get(link).into_iter().flatten() {
            let child = j.child.link.as_str();
            let owner = match tree.fixed_pose.get(j.name.as_str()) {
                Some(pose) => Owner {
                    body: here.body,
                    pose: here.pose.compose(pose),
                },
                None => Owner {
                    body: child,
                    pose: Pose::identity(),
                },
            };
            if owners.insert(child, owner).is_some() {
                return Err(UrdfErrorKind::Cycle(child.to_string()));
            }
            stack.push(child);
        }
    }
    if let Some(lost) = tree.links.keys().find(|l| !owners.contains_key(*l)) {
        return Err(UrdfErrorKind::Cycle(lost.to_string()));
    }
    Ok(owners)
}

/// `link` and every link below it.
fn subtree<'a>(tree: &Tree<'a>, link: &'a str) -> HashSet<&'a str> {
    let mut out = HashSet::new();
    let mut stack = vec![link];
    while let Some(l) = stack.pop() {
        out.insert(l);
        for j in tree.children.get(l).into_iter().flatten() {
            stack.push(j.child.link.as_str());
        }
    }
    out
}

/// The end-effector link: declared, or the unique leaf welded to the last arm link, or the
/// base itself when there is no arm.
fn end_effector_link<'a>(
    tree: &Tree<'a>,
    owners: &HashMap<&'a str, Owner<'a>>,
    raw: &RawInfo,
    last_body: &'a str,
) -> Result<&'a str, UrdfErrorKind> {
    if let Some(declared) = &raw.end_effector {
        let (&link, _) = tree
            .links
            .get_key_value(declared.as_str())
            .ok_or_else(|| UrdfErrorKind::EndEffectorNotFound(declared.clone()))?;
        if owners[link].body != last_body {
            return Err(UrdfErrorKind::EndEffectorNotOnArm {
                link: declared.clone(),
                last: last_body.to_string(),
            });
        }
        return Ok(link);
    }
    if last_body == tree.root {
        return Ok(tree.root);
    }
    let mut leaves: Vec<&str> = subtree(tree, last_body)
        .into_iter()
        .filter(|l| tree.children.get(l).is_none_or(|c| c.is_empty()))
        .collect();
    leaves.sort();
    match leaves.as_slice() {
        [leaf] => Ok(leaf),
        _ => Err(UrdfErrorKind::EndEffectorAmbiguous {
            last: last_body.to_string(),
            leaves: names(leaves.iter().copied()),
        }),
    }
}

/// An arm or rotor joint, with its origin moved into the parent body's frame.
fn movable_joint(
    j: &urdf_rs::Joint,
    owners: &HashMap<&str, Owner>,
    raw: &RawInfo,
) -> Result<Joint, UrdfErrorKind> {
    let subject = format!("joint '{}'", j.name);
    let origin = validate::origin(&subject, &j.origin)?;
    let parent = owners[j.parent.link.as_str()].pose;
    let kind = match j.joint_type {
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        _ => JointKind::Revolute,
    };
    let limits = match (
        j.joint_type.clone(),
        raw.explicit_limits.get(j.name.as_str()),
    ) {
        (urdf_rs::JointType::Continuous, _) => None,
        (_, Some((Some(lo), Some(hi)))) => {
            validate::finite(&subject, "limit", &[*lo, *hi])?;
            if lo > hi {
                return Err(UrdfErrorKind::BadJoint {
                    joint: j.name.clone(),
                    reason: format!("lower limit {lo} exceeds upper limit {hi}"),
                });
            }
            Some((*lo, *hi))
        }
        _ => None,
    };
    let positive = |v: f64| (v.is_finite() && v > 0.0).then_some(v);
    Ok(Joint {
        name: j.name.clone(),
        kind,
        origin: parent.compose(&origin),
        axis: validate::axis(j)?,
        limits,
        effort_limit: positive(j.limit.effort),
        velocity_limit: positive(j.limit.velocity),
    })
}

/// Rotors from their declarations: merged (extension over gazebo), checked, ordered by
/// `motorNumber` when every declaration has one, else in file order.
fn rotors(
    robot: &urdf_rs::Robot,
    tree: &Tree,
    owners: &HashMap<&str, Owner>,
    raw: &RawInfo,
    body: &dyn Fn(&str) -> Result<Body, UrdfErrorKind>,
) -> Result<Vec<Rotor>, UrdfErrorKind> {
    let mut decls: Vec<RotorDecl> = Vec::new();
    for d in &raw.rotors {
        match decls.iter_mut().find(|e| e.joint == d.joint) {
            Some(existing) if existing.source == d.source => {
                return Err(UrdfErrorKind::RotorDeclaredTwice {
                    joint: d.joint.clone(),
                    how: format!("{:?}", d.source).to_lowercase(),
                })
            }
            Some(existing) => *existing = existing.clone().overridden_by(d),
            None => decls.push(d.clone()),
        }
    }
    if decls.iter().all(|d| d.motor_number.is_some()) {
        decls.sort_by_key(|d| d.motor_number);
    }
    let mut out: Vec<Rotor> = Vec::new();
    for d in &decls {
        let j = robot
            .joints
            .iter()
            .find(|j| j.name == d.joint)
            .expect("checked in topology");
        let bad = |field: &str, reason: &str| UrdfErrorKind::BadRotorParameter {
            joint: d.joint.clone(),
            field: field.to_string(),
            reason: reason.to_string(),
        };
        if !matches!(
            j.joint_type,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous
        ) {
            return Err(UrdfErrorKind::RotorNotRevolute {
                joint: d.joint.clone(),
                kind: format!("{:?}", j.joint_type).to_lowercase(),
            });
        }
        let parent_body = owners[j.parent.link.as_str()].body;
        if parent_body != tree.root {
            return Err(UrdfErrorKind::RotorNotOnBase {
                joint: d.joint.clone(),
                base: tree.root.to_string(),
                parent: parent_body.to_string(),
            });
        }
        let k_thrust = d
            .k_thrust
            .ok_or_else(|| bad("kT (motorConstant)", "is missing"))?;
        if !(k_thrust.is_finite() && k_thrust > 0.0) {
            return Err(bad(
                "kT (motorConstant)",
                &format!("{k_thrust} must be positive"),
            ));
        }
        let k_drag = match (d.k_drag, d.moment_constant) {
            (Some(kq), _) => kq,
            (None, Some(c)) => c * k_thrust,
            (None, None) => return Err(bad("kQ (momentConstant)", "is missing")),
        };
        if !(k_drag.is_finite() && k_drag >= 0.0) {
            return Err(bad(
                "kQ (momentConstant)",
                &format!("{k_drag} must be zero or positive"),
            ));
        }
        let direction = d
            .direction
            .ok_or_else(|| bad("direction (turningDirection)", "is missing"))?;
        for (field, value) in [
            ("max_speed (maxRotVelocity)", d.max_speed),
            ("time_constant_up", d.time_constant_up),
            ("time_constant_down", d.time_constant_down),
        ] {
            if let Some(v) = value {
                if !(v.is_finite() && v > 0.0) {
                    return Err(bad(field, &format!("{v} must be positive")));
                }
            }
        }
        let mut joint = movable_joint(j, owners, raw)?;
        joint.limits = None;
        let rotor = Rotor {
            joint,
            body: body(&j.child.link)?,
            k_thrust,
            k_drag,
            direction,
            max_speed: d.max_speed,
            time_constant_up: d.time_constant_up,
            time_constant_down: d.time_constant_down,
        };
        if let Some(first) = out.first() {
            let (a, b) = (first.thrust_axis_in_base(), rotor.thrust_axis_in_base());
            if a.dot(&b) < PARALLEL_COS {
                return Err(UrdfErrorKind::RotorAxesNotParallel {
                    joint: d.joint.clone(),
                    axis: b.into(),
                    first: a.into(),
                });
            }
        }
        out.push(rotor);
    }
    if out.len() < 4 {
        return Err(UrdfErrorKind::TooFewRotors { found: out.len() });
    }
    Ok(out)
}

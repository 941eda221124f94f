//! Front-end errors. Every error names the file and, where there is one, the link or joint.

use std::fmt;
use std::path::PathBuf;

/// An invalid or unsupported URDF, with the file it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfError {
    pub file: PathBuf,
    pub kind: UrdfErrorKind,
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.file.display(), self.kind)
    }
}

impl std::error::Error for UrdfError {}

/// What is wrong with the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfErrorKind {
    #[error("cannot read file: {0}")]
    Io(String),
    #[error("malformed XML: {0}")]
    Xml(String),
    #[error("not a valid URDF: {0}")]
    Parse(String),
    #[error("the robot has no links")]
    NoLinks,
    #[error("link '{0}' is defined more than once")]
    DuplicateLink(String),
    #[error("joint '{0}' is defined more than once")]
    DuplicateJoint(String),
    #[error("joint '{joint}' refers to link '{link}', which is not defined")]
    MissingLink { joint: String, link: String },
    #[error("link '{link}' is the child of several joints: {joints}")]
    SeveralParents { link: String, joints: String },
    #[error("several root links ({0}); a multirotor with an arm has exactly one root, the base")]
    SeveralRoots(String),
    #[error("no root link: the joints form a cycle through link '{0}'")]
    Cycle(String),
    #[error("{subject}: {field} is not a finite number")]
    NonFinite { subject: String, field: String },
    #[error("link '{0}' is moved by a joint but has no inertial data (no <inertial> in it or in links fixed to it)")]
    NoInertia(String),
    #[error("link '{link}': mass {mass} is not positive")]
    BadMass { link: String, mass: f64 },
    #[error("link '{link}': inertia {reason}")]
    BadInertia { link: String, reason: String },
    #[error("joint '{0}': the axis is zero")]
    ZeroAxis(String),
    #[error("joint '{joint}': type '{kind}' is not supported (revolute, continuous, prismatic and fixed are)")]
    UnsupportedJoint { joint: String, kind: String },
    #[error("joint '{joint}': {reason}")]
    BadJoint { joint: String, reason: String },
    #[error("{found} rotor(s) found; at least 4 are needed (declare them with <gazebo> motor_model plugins or <aerovdc><rotor>)")]
    TooFewRotors { found: usize },
    #[error("rotor joint '{joint}' is declared but no such joint exists")]
    RotorJointNotFound { joint: String },
    #[error("rotor joint '{joint}' is declared twice in the same way ({how})")]
    RotorDeclaredTwice { joint: String, how: String },
    #[error("rotor joint '{joint}' must be a revolute or continuous joint, not {kind}")]
    RotorNotRevolute { joint: String, kind: String },
    #[error("rotor joint '{joint}' must be attached to the base '{base}', but its parent body is '{parent}'")]
    RotorNotOnBase {
        joint: String,
        base: String,
        parent: String,
    },
    #[error("rotor joint '{joint}': {field} {reason}")]
    BadRotorParameter {
        joint: String,
        field: String,
        reason: String,
    },
    #[error("rotor joint '{joint}': its thrust axis {axis:?} (in the base frame) is not parallel to the first rotor's {first:?}, and the thesis assumes parallel thrust (§3.1.1)")]
    RotorAxesNotParallel {
        joint: String,
        axis: [f64; 3],
        first: [f64; 3],
    },
    #[error("the arm is not a serial chain: link '{link}' carries several arm joints ({joints}); if some are rotors, declare them with a <gazebo> motor_model plugin or <aerovdc><rotor>")]
    ArmNotSerial { link: String, joints: String },
    #[error("end-effector link '{0}' does not exist")]
    EndEffectorNotFound(String),
    #[error("end-effector link '{link}' is not fixed to the last arm link '{last}'")]
    EndEffectorNotOnArm { link: String, last: String },
    #[error("the end-effector link is ambiguous: the last arm link '{last}' has several leaves ({leaves}); declare one with <aerovdc><end_effector link=\"...\"/></aerovdc>")]
    EndEffectorAmbiguous { last: String, leaves: String },
    #[error("<aerovdc> extension: {0}")]
    Extension(String),
}

//! The typed error of the robot model: every variant carries the offending names and values.

use std::path::PathBuf;

/// Why a URDF could not become a [`crate::Model`], or why a model call got bad input.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("cannot read URDF file {path}: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot parse URDF {origin}: {message}")]
    Parse { origin: String, message: String },
    #[error(
        "URDF {origin}: joint `{joint}` has type {joint_type}, but only revolute, continuous and fixed joints are supported"
    )]
    UnsupportedJoint {
        origin: String,
        joint: String,
        joint_type: String,
    },
    #[error("URDF {origin}: joint `{joint}` names link `{link}`, which is not defined")]
    UnknownLink {
        origin: String,
        joint: String,
        link: String,
    },
    #[error(
        "URDF {origin}: expected exactly one root link (a link that is no joint's child), found {roots:?}"
    )]
    Root { origin: String, roots: Vec<String> },
    #[error("URDF {origin}: link `{link}` is the child of more than one joint ({joints:?})")]
    MultipleParents {
        origin: String,
        link: String,
        joints: Vec<String>,
    },
    #[error(
        "URDF {origin}: the moving joints do not form a serial chain: link `{link}` carries the moving joints {joints:?} (a branching tree is not supported)"
    )]
    BranchingTree {
        origin: String,
        link: String,
        joints: Vec<String>,
    },
    #[error(
        "URDF {origin}: the links {links:?} cannot be reached from the root (a cycle in the joints?)"
    )]
    Unreachable { origin: String, links: Vec<String> },
    #[error(
        "URDF {origin}: the body moved by joint `{joint}` (link `{link}` and the links fixed to it) has no inertial: its total mass is {mass} kg, expected > 0"
    )]
    MissingInertial {
        origin: String,
        joint: String,
        link: String,
        mass: f64,
    },
    #[error("URDF {origin}: link `{link}` has an invalid inertial: {what}")]
    BadInertial {
        origin: String,
        link: String,
        what: String,
    },
    #[error("URDF {origin}: joint `{joint}` has an invalid {field} = {value}: expected {expected}")]
    BadJointValue {
        origin: String,
        joint: String,
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    #[error("URDF {origin}: the model has no moving joint")]
    NoJoints { origin: String },
    #[error("{what} has {found} entries, but the model has {expected} joints")]
    Dimension {
        what: &'static str,
        found: usize,
        expected: usize,
    },
    #[error("the armature of joint {index} is {value}, expected a finite value >= 0")]
    BadArmature { index: usize, value: f64 },
    #[error("the inertia matrix is not positive definite at q = {q:?} (pivot {pivot} = {value})")]
    NotPositiveDefinite {
        q: Vec<f64>,
        pivot: usize,
        value: f64,
    },
}

//! The typed error of the robot model: every variant carries the offending names and values.

use std::path::PathBuf;

/// Why a URDF could not become a [`crate::Model`], or why a model call got bad input.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The URDF text is not valid URDF XML.
    #[error("cannot parse URDF {origin}: {source}")]
    Parse {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The underlying error.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// The text is not well-formed XML, at a place the XML checker could name (found when the
    /// URDF parser, which names none, has refused the text).
    #[error("cannot parse URDF {origin}: line {line}, column {column}: {source}")]
    Xml {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The line, 1-based.
        line: u32,
        /// The column, 1-based.
        column: u32,
        /// The XML checker's error (its text ends with the position as line:column).
        #[source]
        source: roxmltree::Error,
    },
    /// The text is XML that urdf-rs cannot read, at a place found by the rules it reads by (a
    /// required attribute or child missing, a value that is not a number or a vector of the
    /// right length).
    #[error("cannot parse URDF {origin}: line {line}, column {column}: {what} ({source})")]
    UrdfDefect {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The line, 1-based.
        line: u32,
        /// The column, 1-based.
        column: u32,
        /// What is wrong there, naming the element and the attribute or child.
        what: String,
        /// urdf-rs's error.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// The XML nests deeper than any URDF (and than the XML parser's stack allows).
    #[error(
        "cannot parse URDF {origin}: elements nest {depth} deep at line {line}; expected at most {limit} (a URDF nests about six deep)"
    )]
    TooDeep {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The depth reached.
        depth: usize,
        /// The line, 1-based.
        line: usize,
        /// The deepest nesting accepted.
        limit: usize,
    },
    #[error(
        "URDF {origin}: joint `{joint}` has type {joint_type}, but only revolute, continuous, prismatic and fixed joints are supported (the root link is fixed to the world: floating and planar bases are out of scope)"
    )]
    /// A joint type the model does not support.
    UnsupportedJoint {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The joint's name.
        joint: String,
        /// The URDF joint type found.
        joint_type: String,
    },
    /// A joint names a link that does not exist.
    #[error("URDF {origin}: joint `{joint}` names link `{link}`, which is not defined")]
    UnknownLink {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The joint's name.
        joint: String,
        /// The link's name.
        link: String,
    },
    #[error(
        "URDF {origin}: expected exactly one root link (a link that is no joint's child), found {}",
        if roots.is_empty() { "none (the URDF defines no link, or its joints form a loop)".to_string() } else { format!("{roots:?}") }
    )]
    /// Not exactly one root link.
    Root {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The root links found.
        roots: Vec<String>,
    },
    /// A link is the child of two joints.
    #[error("URDF {origin}: link `{link}` is the child of more than one joint ({joints:?})")]
    MultipleParents {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The link's name.
        link: String,
        /// The joints concerned.
        joints: Vec<String>,
    },
    #[error(
        "URDF {origin}: the links {links:?} cannot be reached from the root (a cycle in the joints?)"
    )]
    /// Links that the root does not reach.
    Unreachable {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The links concerned.
        links: Vec<String>,
    },
    #[error(
        "URDF {origin}: the body moved by joint `{joint}` (link `{link}` and the links fixed to it) and every body below it have no inertial: their total mass is {mass} kg, expected > 0 (lock the joint if it only carries frames or massless fingers; for a kinematic URDF, whose links have geometry but no <inertial>, --inertia-from-geometry DENSITY or `inertia_from_geometry` in a scenario's [model] table estimates them from their shapes)"
    )]
    /// A moving body without mass, and no mass below it either (a negative or non-finite
    /// mass is reported here too).
    MissingInertial {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The joint's name.
        joint: String,
        /// The link's name.
        link: String,
        /// The total mass found, kg.
        mass: f64,
    },
    /// A link's inertia could not be estimated from its geometry
    /// ([`crate::UrdfOptions::inertia_from_geometry`]): a mesh that cannot be found, read or
    /// decoded, or that encloses no volume. `link` is empty when no one link is concerned.
    #[error("URDF {origin}: inertia from geometry{}: {what}", if link.is_empty() { String::new() } else { format!(" of link `{link}`") })]
    GeometryInertia {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The link's name, or empty.
        link: String,
        /// What is wrong.
        what: String,
    },
    /// Two links or two joints with one name (urdfdom refuses such a file too).
    #[error("URDF {origin}: two {what}s are named `{name}` (expected every {what} name once)")]
    DuplicateName {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// "link" or "joint".
        what: &'static str,
        /// The name given twice.
        name: String,
    },
    /// An inertial that no physical body has.
    #[error("URDF {origin}: link `{link}` has an invalid inertial: {what}")]
    BadInertial {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The link's name.
        link: String,
        /// What is wrong.
        what: String,
    },
    /// A lock names a joint that mimics another, without its leader's lock putting it there:
    /// its position is its leader's to set.
    #[error(
        "{origin}: joint `{joint}` cannot be locked at {value}: it mimics `{leader}`, {} (lock `{leader}`, and `{joint}` is locked where it puts it)",
        match placed {
            Some(p) => format!("whose lock puts it at {p}"),
            None => "which is not locked".to_string(),
        }
    )]
    LockedMimic {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The mimic joint named.
        joint: String,
        /// The coordinate's joint it follows.
        leader: String,
        /// The position asked for (rad or m).
        value: f64,
        /// Where the leader's lock puts it, if the leader is locked.
        placed: Option<f64>,
    },
    /// A joint attribute out of range.
    #[error("URDF {origin}: joint `{joint}` has an invalid {field} = {value}: expected {expected}")]
    BadJointValue {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
        /// The joint's name.
        joint: String,
        /// The field or attribute.
        field: &'static str,
        /// The offending value.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// No moving joint.
    #[error("URDF {origin}: the model has no moving joint")]
    NoJoints {
        /// Where the model came from (a file path or `"<string>"`).
        origin: String,
    },
    /// A vector of the wrong length.
    #[error("{what} has {found} entries, but the model has {expected} joints")]
    Dimension {
        /// What is wrong.
        what: &'static str,
        /// How many entries were given.
        found: usize,
        /// What was expected.
        expected: usize,
    },
    /// A negative or non-finite armature.
    #[error("the armature of joint {} is {value:e}, expected a value in [0, 1e6] kg m^2", index + 1)]
    BadArmature {
        /// The joint index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A negative or non-finite damping.
    #[error("the damping of joint {} is {value:e}, expected a value in [0, 1e6] N m s/rad", index + 1)]
    BadDamping {
        /// The joint index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A non-finite gravity vector.
    #[error("gravity {gravity:?} m/s^2: expected finite numbers")]
    BadGravity {
        /// The gravity vector given.
        gravity: [f64; 3],
    },
    /// A Data made for a model of another size.
    #[error(
        "the Data has {data} joints, but the model has {model}: make it with Data::new(&model)"
    )]
    DataMismatch {
        /// The joint count of the Data.
        data: usize,
        /// The joint count of the model.
        model: usize,
    },
    /// A model bound came out infinite or NaN (a model whose numbers overflow).
    #[error(
        "{origin}: a model bound is {value} at q = {q:?}: the model's masses, inertias or lengths overflow"
    )]
    NonFiniteBounds {
        /// Where the model came from.
        origin: String,
        /// The state at which it happened.
        q: Vec<f64>,
        /// The offending value.
        value: f64,
    },
    /// A joint to lock that the model does not have.
    #[error(
        "{origin}: cannot lock joint `{joint}`: the model has no moving joint of that name (its joints: {known:?})"
    )]
    UnknownJoint {
        /// Where the model came from.
        origin: String,
        /// The name asked for.
        joint: String,
        /// The moving joints the model has.
        known: Vec<String>,
    },
    /// Locks that leave no joint moving.
    #[error("{origin}: the {locked} locks leave no moving joint: unlock at least one")]
    LockedAll {
        /// Where the model came from.
        origin: String,
        /// How many locks were given.
        locked: usize,
    },
    /// One joint locked twice (two `--lock` of one name, or two keys of one table).
    #[error(
        "{origin}: joint `{joint}` is locked twice, at {first} and at {second}: lock each joint once"
    )]
    LockedTwice {
        /// Where the model came from.
        origin: String,
        /// The joint's name.
        joint: String,
        /// The first lock's position.
        first: f64,
        /// The second's.
        second: f64,
    },
    /// A lock position outside the joint's range, or not finite.
    #[error(
        "{origin}: cannot lock joint `{joint}` at {value} {unit}: expected a finite position in its range [{lower}, {upper}]"
    )]
    BadLockPosition {
        /// Where the model came from.
        origin: String,
        /// The joint's name.
        joint: String,
        /// The position asked for.
        value: f64,
        /// The joint's range.
        lower: f64,
        /// The joint's range.
        upper: f64,
        /// "rad" or "m".
        unit: &'static str,
    },
    /// H(q) is not positive definite (a degenerate model or state).
    #[error("the inertia matrix is not positive definite at q = {q:?} (pivot {pivot} = {value})")]
    NotPositiveDefinite {
        /// Joint positions at the time, rad.
        q: Vec<f64>,
        /// The pivot at which the factorisation failed.
        pivot: usize,
        /// The offending value.
        value: f64,
    },
}

//! The robot model: a fixed-base kinematic tree of revolute and prismatic joints between rigid
//! bodies, built from a URDF by [`Model::from_urdf_file`] or by hand with [`Model::new`]. The model is the one source of
//! truth for every constant the algorithms read (placements, axes, inertias, damping, armature,
//! gravity); the per-call memory lives in [`crate::Data`], which holds no model constant.

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

use crate::axis::Axis;
use crate::error::ModelError;
use crate::geometry::LinkShape;
use crate::mimic::Coupling;
pub use crate::mimic::Mimic;
use crate::physical_range::{MAX_DAMPING, MAX_LENGTH, within};
use crate::rigid_body::RigidBodyInertia;
use crate::warning::ModelWarning;

/// Standard gravity (m/s^2); a URDF model's gravity is `-STANDARD_GRAVITY` along the base's z.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// How a joint moves its body: a rotation about its axis or a translation along it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum JointKind {
    /// Rotation by q (rad) about the axis; a URDF `revolute` or `continuous` joint. Its
    /// velocity is in rad/s and its effort is a torque, N m.
    Revolute,
    /// Translation by q (m) along the axis; a URDF `prismatic` joint. Its velocity is in m/s
    /// and its effort is a force, N.
    Prismatic,
}

impl JointKind {
    /// The SI unit of this joint's position.
    pub fn position_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        }
    }

    /// The SI unit of this joint's effort.
    pub fn effort_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "N m",
            JointKind::Prismatic => "N",
        }
    }
}

/// The limits of one joint, as the URDF gives them (SI units: rad for a revolute joint, m for
/// a prismatic one, and their rates).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower end of the range (rad or m); `-inf` for a continuous joint.
    pub lower: f64,
    /// Upper end of the range (rad or m); `+inf` for a continuous joint.
    pub upper: f64,
    /// Rated speed (rad/s or m/s); infinite when the URDF gives none.
    pub velocity: f64,
    /// Rated effort (N m or N); infinite when the URDF gives none.
    pub effort: f64,
    /// Rated acceleration (rad/s^2 or m/s^2), the ROS 2 `acceleration` attribute; infinite
    /// when absent.
    pub acceleration: f64,
}

impl JointLimits {
    /// No limit on anything: a continuous joint without ratings.
    pub fn unlimited() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
            acceleration: f64::INFINITY,
        }
    }
}

impl JointLimits {
    /// Whether the range is a proper interval `lower < upper` of finite numbers (a continuous
    /// joint's range is not finite; a zero-width range `lower = upper` is degenerate).
    pub fn has_finite_range(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite() && self.lower < self.upper
    }
}

/// One moving joint and the rigid body it moves.
///
/// Frames: the body's frame is the URDF child link's frame. At q = 0 it is `parent_from_joint`
/// in the parent body's frame (the URDF joint origin, composed with any fixed joints merged
/// between the parent body and this joint); at q it is `parent_from_joint * Rot(axis, q)` for a
/// revolute joint and `parent_from_joint * Trans(axis q)` for a prismatic one.
#[derive(Clone, Debug)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// The URDF link whose frame is this body's frame.
    pub link: String,
    /// Rotation or translation.
    pub kind: JointKind,
    /// The body this joint's body hangs from: `None` for the base, `Some(k)` for the body of
    /// joint k, with k smaller than this joint's index (the joints are in topological order).
    pub parent: Option<usize>,
    /// This joint's frame in its parent body's frame at q = 0.
    pub parent_from_joint: Isometry3<f64>,
    /// The joint axis in the joint's (and body's) frame.
    pub axis: Unit<Vector3<f64>>,
    /// The body moved by this joint, with every link fixed to it merged in, in the body frame.
    pub inertia: RigidBodyInertia,
    /// Viscous friction coefficient (N m s/rad, or N s/m for a prismatic joint) from the
    /// URDF's `<dynamics damping>`.
    pub damping: f64,
    /// Rotor inertia reflected at the joint (kg m^2, or kg for a prismatic joint), added to
    /// H's diagonal. Zero from a URDF.
    pub armature: f64,
    /// Range and ratings.
    pub limits: JointLimits,
    /// `Some` for a joint whose position follows another joint's (URDF `<mimic>`): it is no
    /// coordinate of its own ([`Model::dof`] does not count it).
    pub mimic: Option<Mimic>,
}

/// A URDF link and the body it is rigidly attached to, for kinematics and viewing.
#[derive(Clone, Debug)]
pub struct LinkFrame {
    /// The URDF link name.
    pub name: String,
    /// The moving body (joint index) the link is fixed to, or `None` for the base.
    pub body: Option<usize>,
    /// The link's frame in that body's frame.
    pub body_from_link: Isometry3<f64>,
}

/// The constants of one joint and its body, in the layout the kernels read; derived from the
/// joints whenever they change, never edited on their own.
#[derive(Clone, Debug)]
pub(crate) struct JointConstants {
    pub(crate) placement_rot: Matrix3<f64>,
    pub(crate) placement_rot_is_identity: bool,
    pub(crate) placement_pos: Vector3<f64>,
    pub(crate) axis: Vector3<f64>,
    pub(crate) axis_kind: Axis,
    pub(crate) prismatic: bool,
    /// The parent body's index, or `None` for the base.
    pub(crate) parent: Option<usize>,
    pub(crate) mass: f64,
    pub(crate) com: Vector3<f64>,
    pub(crate) inertia_com: Matrix3<f64>,
    pub(crate) armature: f64,
    pub(crate) damping: f64,
}

impl JointConstants {
    fn of(joint: &Joint) -> Self {
        let placement_rot = *joint
            .parent_from_joint
            .rotation
            .to_rotation_matrix()
            .matrix();
        Self {
            placement_rot,
            placement_rot_is_identity: placement_rot == Matrix3::identity(),
            placement_pos: joint.parent_from_joint.translation.vector,
            axis: joint.axis.into_inner(),
            axis_kind: Axis::of(&joint.axis),
            prismatic: joint.kind == JointKind::Prismatic,
            parent: joint.parent,
            mass: joint.inertia.mass,
            com: joint.inertia.com,
            inertia_com: joint.inertia.inertia_com,
            armature: joint.armature,
            damping: joint.damping,
        }
    }
}

/// A rigid-body tree with a fixed base: every joint's body hangs from the base or from an
/// earlier joint's body (a serial chain is the tree whose joint k hangs from joint k - 1).
///
/// Read-only once built, except through the setters, which keep the kernels' constants in step
/// with the joints.
#[derive(Clone, Debug)]
pub struct Model {
    name: String,
    origin: String,
    base_link: String,
    joints: Vec<Joint>,
    links: Vec<LinkFrame>,
    shapes: Vec<LinkShape>,
    gravity: Vector3<f64>,
    constants: Vec<JointConstants>,
    /// For every body, the joints that move it (its ancestors and itself), ascending.
    supports: Vec<Vec<usize>>,
    /// Whether every joint hangs from the one before.
    chain: bool,
    /// The independent coordinates and how every joint follows them, when some joint mimics
    /// another; `None` when every joint is a coordinate.
    coupling: Option<Box<Coupling>>,
    warnings: Vec<ModelWarning>,
}

impl Model {
    /// A model from its parts. `origin` names where it came from in error messages (a file
    /// path, or `"<string>"`). The joints are in topological order: a joint's `parent` is the
    /// base or an earlier joint. Every link names its body by joint index.
    ///
    /// Checks: at least one joint; parents before children; every body has a finite mass >= 0
    /// and a finite inertia, and some mass at or below every joint; finite placements and a finite non-zero axis (normalised by `Unit`); damping
    /// and armature in [0, [`MAX_DAMPING`]], joint placements within [`MAX_LENGTH`]; links and shapes name existing bodies and links; gravity
    /// finite.
    pub fn new(
        name: impl Into<String>,
        origin: impl Into<String>,
        base_link: impl Into<String>,
        joints: Vec<Joint>,
        links: Vec<LinkFrame>,
        shapes: Vec<LinkShape>,
        gravity: Vector3<f64>,
    ) -> Result<Self, ModelError> {
        let origin = origin.into();
        if joints.is_empty() {
            return Err(ModelError::NoJoints { origin });
        }
        let bad = |joint: &Joint, field: &'static str, value: String, expected: &str| {
            ModelError::BadJointValue {
                origin: origin.clone(),
                joint: joint.name.clone(),
                field,
                value,
                expected: expected.to_string(),
            }
        };
        for (k, joint) in joints.iter().enumerate() {
            if let Some(parent) = joint.parent
                && parent >= k
            {
                return Err(bad(
                    joint,
                    "parent",
                    parent.to_string(),
                    "the index of an earlier joint (joints in topological order)",
                ));
            }
            let p = &joint.parent_from_joint;
            let finite_pose = p.translation.vector.iter().all(|v| within(*v, MAX_LENGTH))
                && p.rotation.coords.iter().all(|v| v.is_finite());
            if !finite_pose {
                return Err(bad(
                    joint,
                    "origin",
                    format!("{p:?}"),
                    &format!("finite numbers, coordinates of magnitude at most {MAX_LENGTH:e} m"),
                ));
            }
            let axis = joint.axis.into_inner();
            if !axis.iter().all(|v| v.is_finite()) || (axis.norm() - 1.0).abs() > 1e-9 {
                return Err(bad(
                    joint,
                    "axis",
                    format!("{:?}", axis.as_slice()),
                    "a finite unit vector",
                ));
            }
            let i = &joint.inertia;
            if !(i.mass.is_finite() && i.mass >= 0.0) {
                return Err(ModelError::MissingInertial {
                    origin: origin.clone(),
                    joint: joint.name.clone(),
                    link: joint.link.clone(),
                    mass: i.mass,
                });
            }
            if !(i.com.iter().chain(i.inertia_com.iter())).all(|v| v.is_finite()) {
                return Err(ModelError::BadInertial {
                    origin: origin.clone(),
                    link: joint.link.clone(),
                    what: "a centre of mass or inertia value is not a finite number".into(),
                });
            }
            for (field, value) in [
                ("dynamics damping", joint.damping),
                ("armature", joint.armature),
            ] {
                if !(0.0..=MAX_DAMPING).contains(&value) {
                    return Err(bad(
                        joint,
                        field,
                        format!("{value:e}"),
                        &format!("a value in [0, {MAX_DAMPING:e}]"),
                    ));
                }
            }
        }
        // A massless body is accepted when something below it has mass (the virtual links of a
        // hip or wrist decomposed into revolute joints, as humanoid descriptions give them): H
        // stays positive definite whenever the mass below turns with each joint. A joint with
        // no mass at or below it would give H a zero row.
        let mut subtree_mass: Vec<f64> = joints.iter().map(|j| j.inertia.mass).collect();
        for k in (0..joints.len()).rev() {
            if let Some(parent) = joints[k].parent {
                subtree_mass[parent] += subtree_mass[k];
            }
        }
        // With mimic joints, H's row of a coordinate gathers every joint that follows it: the
        // coordinate needs mass below one of them.
        let coupling = Coupling::of(&joints, &origin)?.map(Box::new);
        let massless = match &coupling {
            None => (0..joints.len()).find(|&k| !(subtree_mass[k] > 0.0)),
            Some(c) => c.leaders.iter().copied().find(|&leader| {
                (0..joints.len())
                    .filter(|&k| c.leaders[c.coordinate[k]] == leader)
                    .all(|k| !(subtree_mass[k] > 0.0))
            }),
        };
        if let Some(k) = massless {
            return Err(ModelError::MissingInertial {
                origin: origin.clone(),
                joint: joints[k].name.clone(),
                link: joints[k].link.clone(),
                mass: subtree_mass[k],
            });
        }
        for link in &links {
            if let Some(b) = link.body
                && b >= joints.len()
            {
                return Err(ModelError::Dimension {
                    what: "a link's body index",
                    found: b,
                    expected: joints.len(),
                });
            }
        }
        for shape in &shapes {
            if shape.link >= links.len() {
                return Err(ModelError::Dimension {
                    what: "a shape's link index",
                    found: shape.link,
                    expected: links.len(),
                });
            }
        }
        if !gravity.iter().all(|v| v.is_finite()) {
            return Err(ModelError::BadGravity {
                gravity: gravity.into(),
            });
        }
        let constants = joints.iter().map(JointConstants::of).collect();
        let mut supports: Vec<Vec<usize>> = Vec::with_capacity(joints.len());
        for (k, joint) in joints.iter().enumerate() {
            let mut support = joint.parent.map_or_else(Vec::new, |p| supports[p].clone());
            support.push(k);
            supports.push(support);
        }
        let chain = joints
            .iter()
            .enumerate()
            .all(|(k, j)| j.parent == k.checked_sub(1));
        let warnings = joints
            .iter()
            .filter(|j| j.limits.lower.is_finite() && j.limits.lower == j.limits.upper)
            .map(|j| ModelWarning::EmptyRange {
                origin: origin.clone(),
                joint: j.name.clone(),
                lower: j.limits.lower,
                upper: j.limits.upper,
                unit: j.kind.position_unit(),
            })
            .collect();
        Ok(Self {
            name: name.into(),
            origin,
            base_link: base_link.into(),
            joints,
            links,
            shapes,
            gravity,
            constants,
            supports,
            chain,
            coupling,
            warnings,
        })
    }

    /// The robot's name (the URDF `<robot name>`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Where the model came from (a file path or `"<string>"`), for error messages.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The root link, fixed to the world at the identity.
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// The joints of the model's coordinates (q, dq, tau and every per-joint input are over
    /// these), in topological order: every moving joint but those that mimic another. A joint
    /// that others follow carries their damping and armature reduced to its coordinate
    /// (d + sum of multiplier^2 d over its followers).
    pub fn joints(&self) -> &[Joint] {
        match &self.coupling {
            Some(c) => &c.joints,
            None => &self.joints,
        }
    }

    /// Every moving joint, mimic joints included, in topological order: the bodies of the
    /// kinematic tree (a link's [`LinkFrame::body`] and a joint's `parent` index these). Equal
    /// to [`Model::joints`] when no joint mimics another.
    pub fn tree_joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Whether some joint mimics another (its position a function of another's).
    pub fn has_mimic(&self) -> bool {
        self.coupling.is_some()
    }

    /// For every moving joint (as [`Model::tree_joints`]), the coordinate it follows, its
    /// multiplier and its offset: joint k is at `multiplier q[coordinate] + offset`. A
    /// coordinate's own joint has multiplier 1 and offset 0.
    pub fn tree_coordinates(&self) -> Vec<(usize, f64, f64)> {
        match &self.coupling {
            Some(c) => (0..self.joints.len())
                .map(|k| (c.coordinate[k], c.multiplier[k], c.offset[k]))
                .collect(),
            None => (0..self.joints.len()).map(|k| (k, 1.0, 0.0)).collect(),
        }
    }

    /// The index among [`Model::tree_joints`] of coordinate `coordinate`'s joint.
    pub fn tree_index(&self, coordinate: usize) -> usize {
        match &self.coupling {
            Some(c) => c.leaders[coordinate],
            None => coordinate,
        }
    }

    pub(crate) fn coupling(&self) -> Option<&Coupling> {
        self.coupling.as_deref()
    }

    /// Every URDF link, in file order.
    pub fn links(&self) -> &[LinkFrame] {
        &self.links
    }

    /// Visual and collision shapes of every link.
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }

    /// Gravity in the world (= base) frame, m/s^2.
    pub fn world_gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// What the model accepted but a user should hear about (empty ranges, balanced inertias).
    pub fn warnings(&self) -> &[ModelWarning] {
        &self.warnings
    }

    /// Adds a warning that [`Model::new`] cannot see from the joints (the URDF loader's).
    pub(crate) fn add_warning(&mut self, warning: ModelWarning) {
        self.warnings.push(warning);
    }

    /// The number of coordinates: the moving joints but those that mimic another.
    pub fn dof(&self) -> usize {
        self.joints().len()
    }

    /// Whether every joint hangs from the one before it (a serial chain, the paper's case).
    pub fn is_chain(&self) -> bool {
        self.chain
    }

    /// The joints that move body `k`: its ancestors and itself, ascending (a column of the
    /// body's Jacobian is zero for every other joint).
    pub fn support(&self, k: usize) -> &[usize] {
        &self.supports[k]
    }

    /// The viscous friction matrix D (diagonal), as its diagonal, N m s/rad (N s/m for a
    /// prismatic joint).
    pub fn damping(&self) -> Vec<f64> {
        self.joints().iter().map(|j| j.damping).collect()
    }

    /// Sets the rotor inertia of every coordinate (kg m^2): an optional model term that no
    /// URDF carries. A coordinate's joint takes the value and the joints that mimic it none, so
    /// that the reduced diagonal is `armature`.
    pub fn set_armature(&mut self, armature: &[f64]) -> Result<(), ModelError> {
        self.check_len("armature", armature.len())?;
        for (index, &value) in armature.iter().enumerate() {
            if !(0.0..=MAX_DAMPING).contains(&value) {
                return Err(ModelError::BadArmature { index, value });
            }
        }
        self.set_per_coordinate(armature, |joint, c, a| {
            joint.armature = a;
            c.armature = a;
        });
        Ok(())
    }

    /// Sets every coordinate's viscous damping (N m s/rad, N s/m for a prismatic joint). A
    /// coordinate's joint takes the value and the joints that mimic it none, so that the
    /// reduced D is `damping`.
    pub fn set_damping(&mut self, damping: &[f64]) -> Result<(), ModelError> {
        self.check_len("damping", damping.len())?;
        for (index, &value) in damping.iter().enumerate() {
            if !(0.0..=MAX_DAMPING).contains(&value) {
                return Err(ModelError::BadDamping { index, value });
            }
        }
        self.set_per_coordinate(damping, |joint, c, d| {
            joint.damping = d;
            c.damping = d;
        });
        Ok(())
    }

    /// `set(joint, constants, value)` on every moving joint, with a coordinate's joint given
    /// `values[coordinate]` and a mimic joint 0; the coupling's reduced joints follow.
    fn set_per_coordinate(
        &mut self,
        values: &[f64],
        set: impl Fn(&mut Joint, &mut JointConstants, f64),
    ) {
        let leaders: Vec<Option<usize>> = match &self.coupling {
            Some(c) => (0..self.joints.len())
                .map(|k| (c.leaders[c.coordinate[k]] == k).then_some(c.coordinate[k]))
                .collect(),
            None => (0..self.joints.len()).map(Some).collect(),
        };
        for ((joint, c), leader) in self.joints.iter_mut().zip(&mut self.constants).zip(leaders) {
            set(joint, c, leader.map_or(0.0, |i| values[i]));
        }
        if let Some(coupling) = &mut self.coupling {
            coupling.reduce_joints(&self.joints);
        }
    }

    /// Sets gravity in the world frame, m/s^2.
    pub fn set_gravity(&mut self, gravity: Vector3<f64>) -> Result<(), ModelError> {
        if !gravity.iter().all(|v| v.is_finite()) {
            return Err(ModelError::BadGravity {
                gravity: gravity.into(),
            });
        }
        self.gravity = gravity;
        Ok(())
    }

    /// Index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    pub(crate) fn constants(&self) -> &[JointConstants] {
        &self.constants
    }

    pub(crate) fn check_len(&self, what: &'static str, found: usize) -> Result<(), ModelError> {
        if found == self.dof() {
            Ok(())
        } else {
            Err(ModelError::Dimension {
                what,
                found,
                expected: self.dof(),
            })
        }
    }

    /// Checks that `data` was made for a model of this size.
    pub(crate) fn check_data(&self, data: &crate::Data) -> Result<(), ModelError> {
        let same_tree = match &data.tree {
            Some(tree) => self.has_mimic() && tree.data.dof() == self.joints.len(),
            None => !self.has_mimic(),
        };
        if data.dof() == self.dof() && same_tree {
            Ok(())
        } else {
            // Same coordinates but another tree: name the moving joints (mimic ones included).
            let (data, model) = if data.dof() == self.dof() {
                (data.bodies().len(), self.joints.len())
            } else {
                (data.dof(), self.dof())
            };
            Err(ModelError::DataMismatch { data, model })
        }
    }
}

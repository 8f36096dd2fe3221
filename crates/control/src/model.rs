//! The robot model: a serial chain of revolute joints between rigid bodies, built from a URDF
//! by [`crate::urdf_import`]. Immutable; the per-call scratch memory lives in [`crate::Data`].

use nalgebra::{Isometry3, Unit, Vector3};

use crate::error::ModelError;
use crate::rigid_body::RigidBodyInertia;

/// Standard gravity (m/s^2); the model's gravity is `-STANDARD_GRAVITY` along the base's z.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The limits of one joint, as the URDF gives them (SI units, radians).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Range (rad); infinite for a continuous joint.
    pub lower: f64,
    pub upper: f64,
    /// Rated speed (rad/s); infinite when the URDF gives none.
    pub velocity: f64,
    /// Rated effort (N m); infinite when the URDF gives none.
    pub effort: f64,
    /// Rated acceleration (rad/s^2), the ROS 2 `acceleration` attribute; infinite when absent.
    pub acceleration: f64,
}

/// One moving joint and the rigid body it moves.
///
/// Frames: the body's frame is the URDF child link's frame. At q = 0 it is `placement` in the
/// parent body's frame (the URDF joint origin, composed with any fixed joints merged between the
/// parent body and this joint); at q it is `placement * Rot(axis, q)`.
#[derive(Clone, Debug)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// The URDF link whose frame is this body's frame.
    pub link: String,
    /// `parent_from_joint` at q = 0: this joint's frame in its parent body's frame (the
    /// parent of the first joint is the base).
    pub parent_from_joint: Isometry3<f64>,
    /// The joint axis in the joint's (and body's) frame.
    pub axis: Unit<Vector3<f64>>,
    /// The body moved by this joint, with every link fixed to it merged in, in the body frame.
    pub inertia: RigidBodyInertia,
    /// Viscous friction coefficient (N m s/rad) from the URDF's `<dynamics damping>`.
    pub damping: f64,
    /// Rotor inertia reflected at the joint (kg m^2), added to H's diagonal. Zero from a URDF.
    pub armature: f64,
    pub limits: JointLimits,
}

/// A URDF link and the body it is rigidly attached to, for kinematics and viewing.
#[derive(Clone, Debug)]
pub struct LinkFrame {
    pub name: String,
    /// The moving body (joint index) the link is fixed to, or `None` for the base.
    pub body: Option<usize>,
    /// The link's frame in that body's frame.
    pub body_from_link: Isometry3<f64>,
}

/// A serial-chain rigid-body model.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    /// Where the model came from (a file path or "<string>"), for error messages.
    pub origin: String,
    /// The root link, fixed to the world at the identity.
    pub base_link: String,
    pub joints: Vec<Joint>,
    /// Every URDF link, in file order.
    pub links: Vec<LinkFrame>,
    /// Visual and collision shapes of every link.
    pub shapes: Vec<LinkShape>,
    /// Gravity in the world (= base) frame, m/s^2.
    pub gravity: Vector3<f64>,
}

impl Model {
    /// The number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The viscous friction matrix D (diagonal), as its diagonal.
    pub fn damping(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.damping).collect()
    }

    /// Sets the rotor inertia of every joint (kg m^2): an optional model term that no URDF
    /// carries.
    pub fn set_armature(&mut self, armature: &[f64]) -> Result<(), ModelError> {
        self.check_len("armature", armature.len())?;
        for (index, &value) in armature.iter().enumerate() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ModelError::BadArmature { index, value });
            }
        }
        for (joint, &a) in self.joints.iter_mut().zip(armature) {
            joint.armature = a;
        }
        Ok(())
    }

    /// Sets every joint's damping (N m s/rad).
    pub fn set_damping(&mut self, damping: &[f64]) -> Result<(), ModelError> {
        self.check_len("damping", damping.len())?;
        for (joint, &d) in self.joints.iter_mut().zip(damping) {
            joint.damping = d;
        }
        Ok(())
    }

    /// Index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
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
}

/// A primitive or mesh shape of a URDF `<visual>` or `<collision>`.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Full extents along x, y, z (m).
    Box {
        size: Vector3<f64>,
    },
    /// Along the shape frame's z.
    Cylinder {
        radius: f64,
        length: f64,
    },
    /// Along the shape frame's z; `length` is that of the cylindrical part.
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    Mesh {
        filename: String,
        scale: Vector3<f64>,
    },
}

/// Whether a shape came from `<visual>` or `<collision>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeRole {
    Visual,
    Collision,
}

/// One shape attached to a link.
#[derive(Clone, Debug)]
pub struct LinkShape {
    /// Index into [`Model::links`].
    pub link: usize,
    pub role: ShapeRole,
    pub link_from_shape: Isometry3<f64>,
    pub geometry: Geometry,
    /// RGBA colour of a visual's material, when the URDF gives one.
    pub rgba: Option<[f64; 4]>,
}

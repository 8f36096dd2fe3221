//! The visual and collision shapes of a URDF's links, as the model keeps them for viewing and
//! for the colliders of a physics plant. They enter the dynamics only where a link has no
//! `<inertial>` and the inertia from geometry was asked for ([`crate::geometry_inertia`]).

use nalgebra::{Isometry3, Vector3};

/// A primitive or mesh shape of a URDF `<visual>` or `<collision>`.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Full extents along x, y, z (m).
    Box {
        /// Full extents along x, y, z, m.
        size: Vector3<f64>,
    },
    /// A cylinder along the shape frame's z, centred on its origin.
    Cylinder {
        /// m.
        radius: f64,
        /// m.
        length: f64,
    },
    /// A capsule along the shape frame's z, centred on its origin.
    Capsule {
        /// m.
        radius: f64,
        /// The length of the cylindrical part, m.
        length: f64,
    },
    /// A sphere centred on the shape frame's origin.
    Sphere {
        /// m.
        radius: f64,
    },
    /// A mesh file, as the URDF names it (a `package://`, `file://` or relative path).
    Mesh {
        /// The URDF's `filename`, unresolved.
        filename: String,
        /// Scale along x, y, z.
        scale: Vector3<f64>,
    },
}

/// Whether a shape came from `<visual>` or `<collision>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeRole {
    /// A `<visual>`: drawn, never simulated.
    Visual,
    /// A `<collision>`: a collider's shape.
    Collision,
}

/// One shape attached to a link.
#[derive(Clone, Debug)]
pub struct LinkShape {
    /// Index into [`crate::Model::links`].
    pub link: usize,
    /// Visual or collision.
    pub role: ShapeRole,
    /// The shape's frame in its link's frame (the URDF `<origin>`).
    pub link_from_shape: Isometry3<f64>,
    /// What the shape is.
    pub geometry: Geometry,
    /// RGBA colour of a visual's material, when the URDF gives one.
    pub rgba: Option<[f64; 4]>,
}

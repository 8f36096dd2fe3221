//! Rigid-body inertia: mass, centre of mass and rotational inertia about the centre of mass.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

/// The inertia of one rigid body, expressed in some frame F: mass `mass` (kg), centre of mass
/// `com` (m, in F) and inertia tensor `inertia_com` about the centre of mass, with F's axes
/// (kg m^2).
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBodyInertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in F, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, F's axes, kg m^2.
    pub inertia_com: Matrix3<f64>,
}

impl RigidBodyInertia {
    /// A body with no mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }

    /// The body with mass and inertia multiplied by `factor` (a uniform solid's are linear in
    /// its density); the centre of mass stays.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            mass: self.mass * factor,
            com: self.com,
            inertia_com: self.inertia_com * factor,
        }
    }

    /// The same body expressed in frame P, given `p_from_f`.
    pub fn transformed(&self, p_from_f: &Isometry3<f64>) -> Self {
        let r = p_from_f.rotation.to_rotation_matrix();
        let r = r.matrix();
        Self {
            mass: self.mass,
            com: p_from_f.transform_point(&Point3::from(self.com)).coords,
            inertia_com: r * self.inertia_com * r.transpose(),
        }
    }

    /// The composite of two bodies expressed in the same frame (parallel-axis theorem).
    pub fn combined(&self, other: &Self) -> Self {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Self::zero();
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &Self| {
            let d = b.com - com;
            b.inertia_com + b.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
        };
        Self {
            mass,
            com,
            inertia_com: shift(self) + shift(other),
        }
    }

    /// The inertia tensor about the frame's origin.
    pub fn inertia_origin(&self) -> Matrix3<f64> {
        let c = self.com;
        self.inertia_com + self.mass * (Matrix3::identity() * c.norm_squared() - c * c.transpose())
    }
}

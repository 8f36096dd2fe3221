//! Conversions between nalgebra (the core's math) and glam (rapier's math).

use rapier3d_f64::prelude::{Pose, Vector};

pub(crate) fn vec3(v: &nalgebra::Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn na_vec3(v: Vector) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn pose(iso: &nalgebra::Isometry3<f64>) -> Pose {
    Pose::from(*iso)
}

pub(crate) fn na_isometry(p: &Pose) -> nalgebra::Isometry3<f64> {
    nalgebra::Isometry3::from(*p)
}

pub(crate) fn mat3(m: &nalgebra::Matrix3<f64>) -> rapier3d_f64::math::Matrix {
    rapier3d_f64::math::Matrix::from_cols(
        Vector::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
        Vector::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
        Vector::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
    )
}

//! Forward kinematics: the pose of every body and link, and the joint axes, in the world.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::data::Data;
use crate::error::ModelError;
use crate::model::Model;

/// A joint axis, with the coordinate axes singled out so that their rotations cost less.
#[derive(Clone, Copy, Debug)]
pub(crate) enum AxisKind {
    X(f64),
    Y(f64),
    Z(f64),
    General,
}

impl AxisKind {
    pub(crate) fn of(axis: &Vector3<f64>) -> Self {
        let unit = |v: f64| v.abs() == 1.0;
        if unit(axis.x) && axis.y == 0.0 && axis.z == 0.0 {
            AxisKind::X(axis.x)
        } else if unit(axis.y) && axis.x == 0.0 && axis.z == 0.0 {
            AxisKind::Y(axis.y)
        } else if unit(axis.z) && axis.x == 0.0 && axis.y == 0.0 {
            AxisKind::Z(axis.z)
        } else {
            AxisKind::General
        }
    }
}

/// Rotation by `angle` about the unit vector `axis`.
#[inline]
pub(crate) fn joint_rotation(kind: AxisKind, axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    match kind {
        AxisKind::X(sign) => {
            let (s, c) = crate::trig::sin_cos(sign * angle);
            Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
        }
        AxisKind::Y(sign) => {
            let (s, c) = crate::trig::sin_cos(sign * angle);
            Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
        }
        AxisKind::Z(sign) => {
            let (s, c) = crate::trig::sin_cos(sign * angle);
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
        }
        AxisKind::General => axis_angle(axis, angle),
    }
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues' formula).
#[inline]
pub(crate) fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = crate::trig::sin_cos(angle);
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

impl Model {
    /// Computes every body's pose (`data.world_from_body_*`), the world joint axes and the
    /// world centres of mass at `q`.
    pub fn forward_kinematics(&self, data: &mut Data, q: &[f64]) -> Result<(), ModelError> {
        self.check_len("q", q.len())?;
        forward_kinematics_unchecked(data, q);
        Ok(())
    }

    /// `world_from_link` for every URDF link, after [`Model::forward_kinematics`].
    pub fn world_from_links(&self, data: &Data) -> Vec<Isometry3<f64>> {
        self.links
            .iter()
            .map(|link| {
                let world_from_body = match link.body {
                    None => Isometry3::identity(),
                    Some(k) => Isometry3::from_parts(
                        Translation3::from(data.world_from_body_pos[k]),
                        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                            data.world_from_body_rot[k],
                        )),
                    ),
                };
                world_from_body * link.body_from_link
            })
            .collect()
    }
}

/// The joint placements composed with the joint rotations: `parent_from_body_*` only.
#[inline]
pub(crate) fn local_kinematics_unchecked(data: &mut Data, q: &[f64]) {
    for i in 0..data.n {
        let joint = joint_rotation(data.axis_kind[i], &data.axis[i], q[i]);
        data.parent_from_body_rot[i] = if data.placement_rot_is_identity[i] {
            joint
        } else {
            data.placement_rot[i] * joint
        };
        data.parent_from_body_pos[i] = data.placement_pos[i];
    }
}

pub(crate) fn forward_kinematics_unchecked(data: &mut Data, q: &[f64]) {
    local_kinematics_unchecked(data, q);
    let mut rot_prev = Matrix3::identity();
    let mut pos_prev = Vector3::zeros();
    for i in 0..data.n {
        let r = data.parent_from_body_rot[i];
        let p = data.parent_from_body_pos[i];
        let pos = pos_prev + rot_prev * p;
        let rot = rot_prev * r;
        data.world_axis[i] = rot * data.axis[i];
        data.world_com[i] = pos + rot * data.com[i];
        data.world_from_body_rot[i] = rot;
        data.world_from_body_pos[i] = pos;
        rot_prev = rot;
        pos_prev = pos;
    }
}

//! Forward kinematics: the pose of every body and link, and the joint axes, in the world.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::data::Data;
use crate::error::ModelError;
use crate::model::Model;

/// Rotation by `angle` about the unit vector `axis` (Rodrigues' formula).
#[inline]
pub(crate) fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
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

pub(crate) fn forward_kinematics_unchecked(data: &mut Data, q: &[f64]) {
    let mut rot_prev = Matrix3::identity();
    let mut pos_prev = Vector3::zeros();
    for i in 0..data.n {
        let r = data.placement_rot[i] * axis_angle(&data.axis[i], q[i]);
        let p = data.placement_pos[i];
        data.parent_from_body_rot[i] = r;
        data.parent_from_body_pos[i] = p;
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

//! Forward kinematics: the pose of every body and link, and the joint axes, in the world.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::axis::Axis;
use crate::data::{BodyKinematics, Data};
use crate::error::ModelError;
use crate::model::{JointConstants, Model};
use crate::trig::sin_cos;

/// Rotation by `angle` about the unit vector `axis`.
#[inline]
pub(crate) fn joint_rotation(axis: &Axis, angle: f64) -> Matrix3<f64> {
    match *axis {
        Axis::X(sign) => {
            let (s, c) = sin_cos(sign * angle);
            Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
        }
        Axis::Y(sign) => {
            let (s, c) = sin_cos(sign * angle);
            Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
        }
        Axis::Z(sign) => {
            let (s, c) = sin_cos(sign * angle);
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
        }
        Axis::General(a) => axis_angle(&a, angle),
    }
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues' formula).
#[inline]
pub(crate) fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = sin_cos(angle);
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
    /// Computes every body's pose, joint axis, centre of mass and world inertia at `q`
    /// (`data.bodies`).
    pub fn forward_kinematics(&self, data: &mut Data, q: &[f64]) -> Result<(), ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            c.expand_positions(q, t.q.as_mut_slice());
            forward_kinematics_unchecked(self, &mut t.data, t.q.as_slice());
            return Ok(());
        }
        forward_kinematics_unchecked(self, data, q);
        Ok(())
    }

    /// `world_from_link` for every URDF link, after [`Model::forward_kinematics`] on `data`.
    pub fn world_from_links(&self, data: &Data) -> Result<Vec<Isometry3<f64>>, ModelError> {
        self.check_data(data)?;
        let bodies = data.bodies();
        Ok(self
            .links()
            .iter()
            .map(|link| {
                let world_from_body = match link.body {
                    None => Isometry3::identity(),
                    Some(k) => Isometry3::from_parts(
                        Translation3::from(bodies[k].world_from_body_pos),
                        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                            bodies[k].world_from_body_rot,
                        )),
                    ),
                };
                world_from_body * link.body_from_link
            })
            .collect())
    }
}

/// `rot * Rot(axis, angle)` for a coordinate axis, as a rotation of two columns of `rot`
/// (12 flops instead of a full product); `None` for a general axis.
#[inline(always)]
fn post_rotate(rot: &Matrix3<f64>, axis: &Axis, angle: f64) -> Option<Matrix3<f64>> {
    // Rot about x mixes columns (1, 2), about y (2, 0), about z (0, 1): for the plane (a, b),
    // the new columns are a' = c a + s b and b' = -s a + c b.
    let (a, b, sign) = match *axis {
        Axis::X(sign) => (1, 2, sign),
        Axis::Y(sign) => (2, 0, sign),
        Axis::Z(sign) => (0, 1, sign),
        Axis::General(_) => return None,
    };
    let (s, c) = sin_cos(sign * angle);
    let mut out = *rot;
    let (col_a, col_b) = (rot.column(a), rot.column(b));
    out.set_column(a, &(col_a * c + col_b * s));
    out.set_column(b, &(col_b * c - col_a * s));
    Some(out)
}

/// `rot * inertia * rot^T` for a symmetric `inertia`, computing the six distinct entries.
#[inline]
pub(crate) fn rotate_symmetric(rot: &Matrix3<f64>, inertia: &Matrix3<f64>) -> Matrix3<f64> {
    let a = rot * inertia;
    let e = |i: usize, j: usize| {
        a[(i, 0)] * rot[(j, 0)] + a[(i, 1)] * rot[(j, 1)] + a[(i, 2)] * rot[(j, 2)]
    };
    let (xx, yy, zz, xy, xz, yz) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2));
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// The kinematics pass every algorithm starts with: world pose, axis, COM and inertia of
/// every body. A revolute body's frame is its parent's frame times the placement and the joint
/// rotation; a prismatic body's frame is the placement shifted by q along the axis.
pub(crate) fn forward_kinematics_unchecked(model: &Model, data: &mut Data, q: &[f64]) {
    let constants = model.constants();
    if model.is_chain() {
        // Every body's parent is the one before: its pose stays in registers.
        let mut parent = (Matrix3::identity(), Vector3::zeros());
        for ((c, b), &qi) in constants.iter().zip(data.bodies.iter_mut()).zip(q) {
            parent = body_pose(c, &parent.0, &parent.1, qi);
            write_body(b, c, parent.0, parent.1);
        }
    } else {
        for (i, (c, &qi)) in constants.iter().zip(q).enumerate() {
            let (rot, pos) = match c.parent {
                None => body_pose(c, &Matrix3::identity(), &Vector3::zeros(), qi),
                Some(p) => {
                    let b = &data.bodies[p];
                    body_pose(c, &b.world_from_body_rot, &b.world_from_body_pos, qi)
                }
            };
            write_body(&mut data.bodies[i], c, rot, pos);
        }
    }
}

/// A body's world rotation and origin from its parent's and its joint position.
#[inline(always)]
fn body_pose(
    c: &JointConstants,
    rot_parent: &Matrix3<f64>,
    pos_parent: &Vector3<f64>,
    qi: f64,
) -> (Matrix3<f64>, Vector3<f64>) {
    let pos = pos_parent + rot_parent * c.placement_pos;
    if c.prismatic {
        let rot = if c.placement_rot_is_identity {
            *rot_parent
        } else {
            rot_parent * c.placement_rot
        };
        let pos = pos + rot * (c.axis * qi);
        (rot, pos)
    } else {
        let fast = if c.placement_rot_is_identity {
            post_rotate(rot_parent, &c.axis_kind, qi)
        } else {
            None
        };
        let rot = fast.unwrap_or_else(|| {
            let joint = joint_rotation(&c.axis_kind, qi);
            rot_parent * (c.placement_rot * joint)
        });
        (rot, pos)
    }
}

#[inline(always)]
fn write_body(b: &mut BodyKinematics, c: &JointConstants, rot: Matrix3<f64>, pos: Vector3<f64>) {
    b.world_axis = rot * c.axis;
    b.world_com = pos + rot * c.com;
    b.world_inertia_com = rotate_symmetric(&rot, &c.inertia_com);
    b.world_from_body_rot = rot;
    b.world_from_body_pos = pos;
}

//! The joint-space inertia matrix H(q) by the composite-rigid-body algorithm, in the world frame.
//!
//! For the subtree of body i (composite mass M, first moment h = sum m c, inertia J about the
//! world origin), a unit rate of a revolute joint i (axis z_i through o_i) gives the linear
//! momentum L = z_i x (h - M o_i) and the angular momentum about the origin
//! K = J z_i - h x (z_i x o_i); a unit rate of a prismatic joint i gives L = M z_i, K = h x z_i.
//! For every joint j that supports body i, H_ji is the generalised momentum of joint j:
//! z_j . (K - o_j x L) for a revolute j, z_j . L for a prismatic j. H_ji = 0 for every other j.

use nalgebra::Matrix3;

use crate::data::Data;
use crate::error::ModelError;
use crate::kinematics::forward_kinematics_unchecked;
use crate::model::Model;

impl Model {
    /// H(q), symmetric, armature on its diagonal; the result is `data.h`.
    pub fn crba<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
    ) -> Result<&'d nalgebra::DMatrix<f64>, ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        forward_kinematics_unchecked(self, data, q);
        crba_unchecked(self, data);
        Ok(&data.h)
    }
}

/// CRBA after `forward_kinematics_unchecked`; writes `data.h`.
pub(crate) fn crba_unchecked(model: &Model, data: &mut Data) {
    let n = data.n;
    let constants = model.constants();
    let dynamics = &mut data.scratch.dynamics;
    for (d, (b, c)) in dynamics.iter_mut().zip(data.bodies.iter().zip(constants)) {
        let com = b.world_com;
        d.comp_mass = c.mass;
        d.comp_first = com * c.mass;
        // Parallel-axis shift to the world origin: m (|c|^2 I - c c^T).
        d.comp_inertia = b.world_inertia_com
            + (Matrix3::identity() * com.norm_squared() - com * com.transpose()) * c.mass;
    }
    // Composites, children (higher indices) into parents.
    for i in (0..n).rev() {
        if let Some(p) = constants[i].parent {
            let (m, h, j) = {
                let d = &dynamics[i];
                (d.comp_mass, d.comp_first, d.comp_inertia)
            };
            let d = &mut dynamics[p];
            d.comp_mass += m;
            d.comp_first += h;
            d.comp_inertia += j;
        }
    }
    data.h.fill(0.0);
    for i in 0..n {
        let z = data.bodies[i].world_axis;
        let o = data.bodies[i].world_from_body_pos;
        let d = &dynamics[i];
        let (m, h, j) = (d.comp_mass, d.comp_first, d.comp_inertia);
        let (lin, ang) = if constants[i].prismatic {
            (z * m, h.cross(&z))
        } else {
            (z.cross(&(h - o * m)), j * z - h.cross(&z.cross(&o)))
        };
        for &jj in model.support(i) {
            let bj = &data.bodies[jj];
            let v = if constants[jj].prismatic {
                bj.world_axis.dot(&lin)
            } else {
                bj.world_axis
                    .dot(&(ang - bj.world_from_body_pos.cross(&lin)))
            };
            data.h[(jj, i)] = v;
            data.h[(i, jj)] = v;
        }
        data.h[(i, i)] += constants[i].armature;
    }
}

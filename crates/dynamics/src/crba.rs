//! The joint-space inertia matrix H(q) by the composite-rigid-body algorithm, in the world frame.
//!
//! For the subtree of bodies i..n (composite mass M, first moment h = sum m c, inertia J about
//! the world origin), a unit rate of joint i (axis z_i through o_i) gives the linear momentum
//! L = z_i x (h - M o_i) and the angular momentum about the origin K = J z_i - h x (z_i x o_i).
//! For j <= i, H_ji = z_j . (K - o_j x L): the moment of that momentum about joint j's axis.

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
    let mut mass = 0.0;
    let mut first = nalgebra::Vector3::zeros();
    let mut inertia = Matrix3::zeros();
    for i in (0..n).rev() {
        let b = &data.bodies[i];
        let c = b.world_com;
        let m = constants[i].mass;
        mass += m;
        first += c * m;
        // Parallel-axis shift to the world origin: m (|c|^2 I - c c^T).
        inertia +=
            b.world_inertia_com + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        let d = &mut data.scratch.dynamics[i];
        d.comp_mass = mass;
        d.comp_first = first;
        d.comp_inertia = inertia;
    }
    for i in 0..n {
        let z = data.bodies[i].world_axis;
        let o = data.bodies[i].world_from_body_pos;
        let d = &data.scratch.dynamics[i];
        let (m, h, j) = (d.comp_mass, d.comp_first, d.comp_inertia);
        let lin = z.cross(&(h - o * m));
        let ang = j * z - h.cross(&z.cross(&o));
        for jj in 0..=i {
            let bj = &data.bodies[jj];
            let v = bj
                .world_axis
                .dot(&(ang - bj.world_from_body_pos.cross(&lin)));
            data.h[(jj, i)] = v;
            data.h[(i, jj)] = v;
        }
        data.h[(i, i)] += constants[i].armature;
    }
}

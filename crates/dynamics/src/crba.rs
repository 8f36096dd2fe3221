//! The joint-space inertia matrix H(q) by the composite-rigid-body algorithm, in the world frame.
//!
//! For the subtree of body i (composite mass M, first moment h = sum m c, inertia J about the
//! world origin), a unit rate of a revolute joint i (axis z_i through o_i) gives the linear
//! momentum L = z_i x (h - M o_i) and the angular momentum about the origin
//! K = J z_i - h x (z_i x o_i); a unit rate of a prismatic joint i gives L = M z_i, K = h x z_i.
//! For every joint j that supports body i, H_ji is the generalised momentum of joint j:
//! z_j . (K - o_j x L) for a revolute j, z_j . L for a prismatic j. H_ji = 0 for every other j.

use nalgebra::{Matrix3, Vector3};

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
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            c.expand_positions(q, t.q.as_mut_slice());
            forward_kinematics_unchecked(self, &mut t.data, t.q.as_slice());
            crba_unchecked(self, &mut t.data);
            c.project_matrix(&t.data.h, &mut data.h);
            return Ok(&data.h);
        }
        forward_kinematics_unchecked(self, data, q);
        crba_unchecked(self, data);
        Ok(&data.h)
    }

    /// The eigenvalues of H(q) (H itself is left in `data.h`), or an error when H is not
    /// finite: nalgebra's eigen-solver has no iteration cap, so it never sees such a matrix.
    pub fn inertia_eigenvalues(
        &self,
        data: &mut Data,
        q: &[f64],
    ) -> Result<nalgebra::DVector<f64>, ModelError> {
        let h = self.crba(data, q)?;
        if let Some(&value) = h.iter().find(|v| !v.is_finite()) {
            return Err(ModelError::NonFiniteBounds {
                origin: self.origin().to_string(),
                q: q.to_vec(),
                value,
            });
        }
        Ok(h.clone().symmetric_eigenvalues())
    }
}

/// CRBA after `forward_kinematics_unchecked`; writes `data.h`.
pub(crate) fn crba_unchecked(model: &Model, data: &mut Data) {
    if model.is_chain() {
        crba_tree::<true>(model, data);
    } else {
        crba_tree::<false>(model, data);
    }
}

/// The CRBA over the tree; with `CHAIN` the composites are running sums from the tip and every
/// entry of H is written (no zeros to clear).
fn crba_tree<const CHAIN: bool>(model: &Model, data: &mut Data) {
    let n = data.n;
    let constants = model.constants();
    let dynamics = &mut data.scratch.dynamics;
    let (mut mass, mut first, mut inertia) = (0.0, Vector3::zeros(), Matrix3::zeros());
    if !CHAIN {
        // Children add into these records before their parent is reached.
        for d in dynamics.iter_mut() {
            d.comp_mass = 0.0;
            d.comp_first = Vector3::zeros();
            d.comp_inertia = Matrix3::zeros();
        }
    }
    for i in (0..n).rev() {
        let (b, c) = (&data.bodies[i], &constants[i]);
        let com = b.world_com;
        // Parallel-axis shift to the world origin: m (|c|^2 I - c c^T).
        let own = b.world_inertia_com
            + (Matrix3::identity() * com.norm_squared() - com * com.transpose()) * c.mass;
        if CHAIN {
            mass += c.mass;
            first += com * c.mass;
            inertia += own;
        } else {
            // The children (higher indices) have added theirs already.
            let d = &dynamics[i];
            mass = d.comp_mass + c.mass;
            first = d.comp_first + com * c.mass;
            inertia = d.comp_inertia + own;
        }
        let d = &mut dynamics[i];
        d.comp_mass = mass;
        d.comp_first = first;
        d.comp_inertia = inertia;
        if !CHAIN && let Some(p) = c.parent {
            let d = &mut dynamics[p];
            d.comp_mass += mass;
            d.comp_first += first;
            d.comp_inertia += inertia;
        }
    }
    if !CHAIN {
        data.h.as_mut_slice().fill(0.0);
    }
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
        let entry = |jj: usize| {
            let bj = &data.bodies[jj];
            if constants[jj].prismatic {
                bj.world_axis.dot(&lin)
            } else {
                bj.world_axis
                    .dot(&(ang - bj.world_from_body_pos.cross(&lin)))
            }
        };
        if CHAIN {
            for jj in 0..=i {
                let v = entry(jj);
                data.h[(jj, i)] = v;
                data.h[(i, jj)] = v;
            }
        } else {
            for &jj in model.support(i) {
                let v = entry(jj);
                data.h[(jj, i)] = v;
                data.h[(i, jj)] = v;
            }
        }
        data.h[(i, i)] += constants[i].armature;
    }
}

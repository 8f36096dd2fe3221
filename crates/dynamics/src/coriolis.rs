//! The Coriolis/centrifugal matrix C(q, dq) from the Christoffel symbols of the first kind
//! (the C of the paper's Property 2.2), and the partial derivatives dH/dq_k it is built from.
//!
//! dH/dq_k is exact (no finite differences): H = sum_b m_b Jv_b^T Jv_b + Jw_b^T I_b Jw_b over the
//! joints that support body b. A revolute joint's columns are Jv = z x (c_b - o), Jw = z; a
//! prismatic joint's are Jv = z, Jw = 0. The columns of joints distal to k turn rigidly with a
//! revolute joint k (derivative z_k x .) and do not change with a prismatic one, while the
//! columns of joints at or proximal to k see only the motion of the body's centre of mass.

use nalgebra::Matrix3;

use crate::data::Data;
use crate::error::ModelError;
use crate::model::Model;

#[inline]
fn skew(v: &nalgebra::Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Model {
    /// dH/dq_k for every k; the results are `data.dh_dq[k]`.
    pub fn inertia_derivatives<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
    ) -> Result<&'d [nalgebra::DMatrix<f64>], ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            c.expand_positions(q, t.q.as_mut_slice());
            crate::kinematics::forward_kinematics_unchecked(self, &mut t.data, t.q.as_slice());
            inertia_derivatives_unchecked(self, &mut t.data);
            c.project_derivatives(&t.data.dh_dq, &mut t.square, &mut data.dh_dq);
            return Ok(&data.dh_dq);
        }
        crate::kinematics::forward_kinematics_unchecked(self, data, q);
        inertia_derivatives_unchecked(self, data);
        Ok(&data.dh_dq)
    }

    /// C(q, dq) with C_ij = sum_k Gamma_ijk dq_k and
    /// Gamma_ijk = (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i) / 2; the result is `data.c`.
    pub fn coriolis_matrix<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
        dq: &[f64],
    ) -> Result<&'d nalgebra::DMatrix<f64>, ModelError> {
        self.check_len("dq", dq.len())?;
        self.inertia_derivatives(data, q)?;
        let n = data.n;
        for i in 0..n {
            for j in 0..n {
                let mut c = 0.0;
                for (k, &dqk) in dq.iter().enumerate() {
                    c += 0.5
                        * (data.dh_dq[k][(i, j)] + data.dh_dq[j][(i, k)] - data.dh_dq[i][(j, k)])
                        * dqk;
                }
                data.c[(i, j)] = c;
            }
        }
        Ok(&data.c)
    }
}

fn inertia_derivatives_unchecked(model: &Model, data: &mut Data) {
    let n = data.n;
    let constants = model.constants();
    let dynamics = &mut data.scratch.dynamics;
    let bodies = &data.bodies;
    for d in data.dh_dq.iter_mut() {
        d.as_mut_slice().fill(0.0);
    }
    let zero = nalgebra::Vector3::zeros();
    for b in 0..n {
        let support = model.support(b);
        let cb = bodies[b].world_com;
        let i_b = bodies[b].world_inertia_com;
        let m = constants[b].mass;
        for &i in support {
            let zi = bodies[i].world_axis;
            let d = &mut dynamics[i];
            if constants[i].prismatic {
                d.jac_v = zi;
                d.jac_w = zero;
            } else {
                d.jac_v = zi.cross(&(cb - bodies[i].world_from_body_pos));
                d.jac_w = zi;
            }
        }
        for &k in support {
            let zk = bodies[k].world_axis;
            let k_prismatic = constants[k].prismatic;
            let di_b = if k_prismatic {
                Matrix3::zeros()
            } else {
                skew(&zk) * i_b - i_b * skew(&zk)
            };
            let jac_v_k = dynamics[k].jac_v;
            for &i in support {
                let d = &mut dynamics[i];
                if k < i {
                    // Joint k is proximal to i: the columns turn with it, or only translate.
                    if k_prismatic {
                        d.djac_v = zero;
                        d.djac_w = zero;
                    } else {
                        d.djac_v = zk.cross(&d.jac_v);
                        d.djac_w = zk.cross(&d.jac_w);
                    }
                } else {
                    // Joint i is at or proximal to k: only the centre of mass moves.
                    d.djac_v = d.jac_w.cross(&jac_v_k);
                    d.djac_w = zero;
                }
            }
            let dh = &mut data.dh_dq[k];
            for &i in support {
                let di = &dynamics[i];
                // Row i of the products with I_b, shared by every j.
                let ib_djw = i_b * di.djac_w;
                let ib_w = i_b * di.jac_w;
                let dib_w = di_b.transpose() * di.jac_w;
                for &j in support {
                    let dj = &dynamics[j];
                    dh[(i, j)] += m * (di.djac_v.dot(&dj.jac_v) + di.jac_v.dot(&dj.djac_v))
                        + ib_djw.dot(&dj.jac_w)
                        + ib_w.dot(&dj.djac_w)
                        + dib_w.dot(&dj.jac_w);
                }
            }
        }
    }
}

impl Model {
    /// C(q, x) y for the Christoffel C, without forming C: the Christoffel symbols are
    /// symmetric in their last two indices, so C(q, x) y is the symmetric bilinear form whose
    /// quadratic form c(v) = C(q, v) v is the RNEA's velocity product. By polarisation,
    /// C(q, x) y = (c(x + y) - c(x - y)) / 4. Two RNEA passes; the result is `data.tau`.
    pub fn coriolis_product<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
        x: &[f64],
        y: &[f64],
    ) -> Result<&'d [f64], ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        self.check_len("x", x.len())?;
        self.check_len("y", y.len())?;
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            // C(q, x) y = G^T C_tree(q_tree, G x) G y: the polarisation on the tree.
            c.expand_positions(q, t.q.as_mut_slice());
            c.expand_rates(x, t.dq.as_mut_slice());
            c.expand_rates(y, t.ddq.as_mut_slice());
            crate::kinematics::forward_kinematics_unchecked(self, &mut t.data, t.q.as_slice());
            coriolis_product_unchecked(self, &mut t.data, t.dq.as_slice(), t.ddq.as_slice());
            c.project(t.data.tau.as_slice(), data.tau.as_mut_slice());
            return Ok(data.tau.as_slice());
        }
        crate::kinematics::forward_kinematics_unchecked(self, data, q);
        coriolis_product_unchecked(self, data, x, y);
        Ok(data.tau.as_slice())
    }
}

/// C(q, x) y into `data.tau`, after the kinematics pass at q.
fn coriolis_product_unchecked(model: &Model, data: &mut Data, x: &[f64], y: &[f64]) {
    let n = data.n;
    let mut sum = std::mem::take(&mut data.scratch.sum);
    let mut diff = std::mem::take(&mut data.scratch.diff);
    for i in 0..n {
        sum[i] = x[i] + y[i];
        diff[i] = x[i] - y[i];
    }
    crate::rnea::rnea_unchecked(model, data, sum.as_slice(), None, false);
    sum.copy_from(&data.tau);
    crate::rnea::rnea_unchecked(model, data, diff.as_slice(), None, false);
    for i in 0..n {
        data.tau[i] = 0.25 * (sum[i] - data.tau[i]);
    }
    data.scratch.sum = sum;
    data.scratch.diff = diff;
}

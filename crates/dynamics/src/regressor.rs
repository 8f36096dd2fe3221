//! The joint-torque regressor: the rigid-body dynamics are linear in each body's ten inertial
//! parameters (W. Khalil and E. Dombre, "Modeling, Identification and Control of Robots",
//! 2002, ch. 12; C. G. Atkeson, C. H. An and J. M. Hollerbach, "Estimation of inertial
//! parameters of manipulator loads and links", IJRR 5(3), 1986), so
//!
//! ```text
//!     H(q) ddq + C(q, dq) dq + g(q) = Y(q, dq, ddq) pi
//! ```
//!
//! with pi the [`Model::inertial_parameters`] (n x 1 of 10 per body: m, m c, and the inertia
//! about the body's origin, in the body frame) and Y an n x 10n matrix. Y is built from the
//! RNEA's forward pass (each body's angular velocity and acceleration and its origin's
//! acceleration, gravity as a base acceleration): a body's wrench about its origin is linear
//! in its parameters, and a joint's torque is the axis component of the wrenches of the bodies
//! it moves. Armature (rotor inertia on H's diagonal) and friction are not inertial parameters
//! of a body and are not in Y: the RNEA's torque is Y pi + armature ddq.
//!
//! [`Model::slotine_li_regressor`] is the regressor of Slotine and Li's adaptive law,
//! Y(q, dq, dq_r, ddq_r) pi = H(q) ddq_r + C(q, dq) dq_r + g(q), with C the Christoffel-symbol
//! Coriolis matrix (the one for which dH/dt - 2C is skew-symmetric), by polarisation of the
//! quadratic velocity term as [`Model::coriolis_product`] does: C(q, x) y = (c(x + y) -
//! c(x - y)) / 4, c(v) = C(q, v) v.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::data::Data;
use crate::error::ModelError;
use crate::kinematics::forward_kinematics_unchecked;
use crate::model::Model;
use crate::rnea::body_motions;

/// Inertial parameters per body: m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz
/// (the inertia about the body frame's origin, body axes).
pub const PARAMETERS_PER_BODY: usize = 10;

/// The six symmetric basis matrices of the inertia parameters, in their order.
const INERTIA_BASIS: [[(usize, usize); 2]; 6] = [
    [(0, 0), (0, 0)],
    [(0, 1), (1, 0)],
    [(0, 2), (2, 0)],
    [(1, 1), (1, 1)],
    [(1, 2), (2, 1)],
    [(2, 2), (2, 2)],
];

impl Model {
    /// pi: every body's ten inertial parameters ([`PARAMETERS_PER_BODY`]), body 0 first,
    /// 10 n_tree entries (kg, kg m, kg m^2), one body per moving joint ([`Model::tree_joints`],
    /// mimic joints included).
    pub fn inertial_parameters(&self) -> DVector<f64> {
        let mut pi = DVector::zeros(PARAMETERS_PER_BODY * self.tree_joints().len());
        for (i, joint) in self.tree_joints().iter().enumerate() {
            let body = &joint.inertia;
            let first = body.com * body.mass;
            let io = body.inertia_origin();
            let values = [
                body.mass,
                first.x,
                first.y,
                first.z,
                io[(0, 0)],
                io[(0, 1)],
                io[(0, 2)],
                io[(1, 1)],
                io[(1, 2)],
                io[(2, 2)],
            ];
            pi.rows_mut(PARAMETERS_PER_BODY * i, PARAMETERS_PER_BODY)
                .copy_from_slice(&values);
        }
        pi
    }

    /// Y(q, dq, ddq), n x 10 n_tree, with Y pi = H(q) ddq + C(q, dq) dq + g(q) (the RNEA without the
    /// armature term); the result is `data`'s regressor.
    pub fn regressor<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
        dq: &[f64],
        ddq: &[f64],
    ) -> Result<&'d DMatrix<f64>, ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        self.check_len("dq", dq.len())?;
        self.check_len("ddq", ddq.len())?;
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            c.expand_positions(q, t.q.as_mut_slice());
            c.expand_rates(dq, t.dq.as_mut_slice());
            c.expand_rates(ddq, t.ddq.as_mut_slice());
            let tree = &mut t.data;
            forward_kinematics_unchecked(self, tree, t.q.as_slice());
            tree.regressor.fill(0.0);
            body_motions(self, tree, t.dq.as_slice(), Some(t.ddq.as_slice()), true);
            accumulate(self, tree, 1.0);
            c.project_rows(&tree.regressor, &mut data.regressor);
            return Ok(&data.regressor);
        }
        forward_kinematics_unchecked(self, data, q);
        data.regressor.fill(0.0);
        body_motions(self, data, dq, Some(ddq), true);
        accumulate(self, data, 1.0);
        Ok(&data.regressor)
    }

    /// Y(q, dq, dq_r, ddq_r), n x 10 n_tree, with Y pi = H(q) ddq_r + C(q, dq) dq_r + g(q) and C the
    /// Christoffel-symbol Coriolis matrix (Slotine and Li's adaptive law); the result is
    /// `data`'s regressor.
    pub fn slotine_li_regressor<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
        dq: &[f64],
        dq_r: &[f64],
        ddq_r: &[f64],
    ) -> Result<&'d DMatrix<f64>, ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        self.check_len("dq", dq.len())?;
        self.check_len("dq_r", dq_r.len())?;
        self.check_len("ddq_r", ddq_r.len())?;
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            c.expand_positions(q, t.q.as_mut_slice());
            c.expand_rates(dq, t.dq.as_mut_slice());
            c.expand_rates(dq_r, t.rate.as_mut_slice());
            c.expand_rates(ddq_r, t.ddq.as_mut_slice());
            let tree = &mut t.data;
            forward_kinematics_unchecked(self, tree, t.q.as_slice());
            slotine_li_unchecked(
                self,
                tree,
                t.dq.as_slice(),
                t.rate.as_slice(),
                t.ddq.as_slice(),
            );
            c.project_rows(&tree.regressor, &mut data.regressor);
            return Ok(&data.regressor);
        }
        forward_kinematics_unchecked(self, data, q);
        slotine_li_unchecked(self, data, dq, dq_r, ddq_r);
        Ok(&data.regressor)
    }
}

/// Slotine and Li's regressor into `data.regressor`, after the kinematics pass at q.
fn slotine_li_unchecked(model: &Model, data: &mut Data, dq: &[f64], dq_r: &[f64], ddq_r: &[f64]) {
    data.regressor.fill(0.0);
    let zeros = std::mem::take(&mut data.scratch.zeros);
    let mut sum = std::mem::take(&mut data.scratch.sum);
    let mut diff = std::mem::take(&mut data.scratch.diff);
    // H ddq_r + g.
    body_motions(model, data, zeros.as_slice(), Some(ddq_r), true);
    accumulate(model, data, 1.0);
    // C(q, dq) dq_r = (c(dq + dq_r) - c(dq - dq_r)) / 4, c without gravity.
    for i in 0..data.n {
        sum[i] = dq[i] + dq_r[i];
        diff[i] = dq[i] - dq_r[i];
    }
    for (v, scale) in [(sum.as_slice(), 0.25), (diff.as_slice(), -0.25)] {
        body_motions(model, data, v, None, false);
        accumulate(model, data, scale);
    }
    data.scratch.zeros = zeros;
    data.scratch.sum = sum;
    data.scratch.diff = diff;
}

/// Adds `scale` times the regressor of the motion in `data`'s body records (from
/// [`body_motions`]) to `data.regressor`.
fn accumulate(model: &Model, data: &mut Data, scale: f64) {
    let dynamics = &data.scratch.dynamics;
    for i in 0..data.n {
        let b = &data.bodies[i];
        let d = &dynamics[i];
        let (w, dw, a) = (d.w, d.dw, d.a);
        let r = &b.world_from_body_rot;
        // Force and moment about the body's origin per unit of each parameter.
        let mut columns = [(Vector3::zeros(), Vector3::zeros()); PARAMETERS_PER_BODY];
        columns[0] = (a, Vector3::zeros());
        for k in 0..3 {
            let c = r.column(k).into_owned();
            columns[1 + k] = (dw.cross(&c) + w.cross(&w.cross(&c)), c.cross(&a));
        }
        for (k, pairs) in INERTIA_BASIS.iter().enumerate() {
            let mut e = Matrix3::zeros();
            for &(row, col) in pairs {
                e[(row, col)] = 1.0;
            }
            let iw = r * e * r.transpose();
            columns[4 + k] = (Vector3::zeros(), iw * dw + w.cross(&(iw * w)));
        }
        for &j in model.support(i) {
            let joint = &data.bodies[j];
            let lever = b.world_from_body_pos - joint.world_from_body_pos;
            let prismatic = model.constants()[j].prismatic;
            for (k, (f, n)) in columns.iter().enumerate() {
                let t = if prismatic {
                    joint.world_axis.dot(f)
                } else {
                    joint.world_axis.dot(&(n + lever.cross(f)))
                };
                data.regressor[(j, PARAMETERS_PER_BODY * i + k)] += scale * t;
            }
        }
    }
}

//! Inverse dynamics by the recursive Newton-Euler algorithm (Luh, Walker and Paul), in body
//! frames: tau = H(q) ddq + C(q, dq) dq + g(q) (+ armature ddq). Friction D dq is not part of it.

use nalgebra::Vector3;

use crate::data::Data;
use crate::error::ModelError;
use crate::model::Model;

impl Model {
    /// Joint torques that produce `ddq` at (`q`, `dq`) in gravity; the result is `data.tau`.
    pub fn rnea<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
        dq: &[f64],
        ddq: &[f64],
    ) -> Result<&'d [f64], ModelError> {
        self.check_len("q", q.len())?;
        self.check_len("dq", dq.len())?;
        self.check_len("ddq", ddq.len())?;
        crate::kinematics::local_kinematics_unchecked(data, q);
        rnea_unchecked(data, dq, ddq, true);
        Ok(data.tau.as_slice())
    }

    /// The gravity torques g(q); the result is `data.g`.
    pub fn gravity<'d>(&self, data: &'d mut Data, q: &[f64]) -> Result<&'d [f64], ModelError> {
        self.check_len("q", q.len())?;
        crate::kinematics::local_kinematics_unchecked(data, q);
        let zeros = std::mem::take(&mut data.zeros);
        rnea_unchecked(data, zeros.as_slice(), zeros.as_slice(), true);
        data.zeros = zeros;
        data.g.copy_from(&data.tau);
        Ok(data.g.as_slice())
    }

    /// The bias C(q, dq) dq + g(q) (the torques at zero acceleration); the result is `data.tau`.
    pub fn bias<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
        dq: &[f64],
    ) -> Result<&'d [f64], ModelError> {
        self.check_len("q", q.len())?;
        self.check_len("dq", dq.len())?;
        crate::kinematics::local_kinematics_unchecked(data, q);
        let zeros = std::mem::take(&mut data.zeros);
        rnea_unchecked(data, dq, zeros.as_slice(), true);
        data.zeros = zeros;
        Ok(data.tau.as_slice())
    }
}

/// RNEA after `local_kinematics_unchecked(data, q)`; writes `data.tau`.
pub(crate) fn rnea_unchecked(data: &mut Data, dq: &[f64], ddq: &[f64], with_gravity: bool) {
    let n = data.n;
    let mut w_prev = Vector3::zeros();
    let mut dw_prev = Vector3::zeros();
    // A fixed base accelerating upward at g is equivalent to gravity acting on every body.
    let mut a_prev = if with_gravity {
        -data.gravity
    } else {
        Vector3::zeros()
    };
    for i in 0..n {
        let r = &data.parent_from_body_rot[i];
        let p = data.parent_from_body_pos[i];
        let axis = data.axis[i];
        let w_in = r.tr_mul(&w_prev);
        let w = w_in + axis * dq[i];
        let dw = r.tr_mul(&dw_prev) + axis * ddq[i] + w_in.cross(&(axis * dq[i]));
        let a = r.tr_mul(&(a_prev + dw_prev.cross(&p) + w_prev.cross(&w_prev.cross(&p))));
        let c = data.com[i];
        let a_com = a + dw.cross(&c) + w.cross(&w.cross(&c));
        let i_c = data.inertia_com[i];
        data.force[i] = a_com * data.mass[i];
        data.moment[i] = i_c * dw + w.cross(&(i_c * w));
        data.omega[i] = w;
        data.domega[i] = dw;
        data.acc[i] = a;
        w_prev = w;
        dw_prev = dw;
        a_prev = a;
    }
    let mut f_child = Vector3::zeros();
    let mut n_child = Vector3::zeros();
    for i in (0..n).rev() {
        // f_child, n_child: the wrench the child body exerts... expressed in this body's frame.
        let f = data.force[i] + f_child;
        let m = data.moment[i] + data.com[i].cross(&data.force[i]) + n_child;
        data.tau[i] = data.axis[i].dot(&m) + data.armature[i] * ddq[i];
        // Express in the parent frame, moments about the parent's origin.
        let r = data.parent_from_body_rot[i];
        let p = data.parent_from_body_pos[i];
        f_child = r * f;
        n_child = r * m + p.cross(&f_child);
    }
}

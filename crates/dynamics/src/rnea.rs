//! Inverse dynamics by the recursive Newton-Euler algorithm (Luh, Walker and Paul), with every
//! quantity in the world frame (so that the kinematics pass's world axes, centres of mass and
//! inertias serve it and the CRBA alike): tau = H(q) ddq + C(q, dq) dq + g(q) (+ armature ddq).
//! Friction D dq is not part of it.

use nalgebra::Vector3;

use crate::data::Data;
use crate::error::ModelError;
use crate::kinematics::forward_kinematics_unchecked;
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
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        self.check_len("dq", dq.len())?;
        self.check_len("ddq", ddq.len())?;
        forward_kinematics_unchecked(self, data, q);
        rnea_unchecked(self, data, dq, Some(ddq), true);
        Ok(data.tau.as_slice())
    }

    /// The gravity torques g(q); the result is `data.g`.
    pub fn gravity<'d>(&self, data: &'d mut Data, q: &[f64]) -> Result<&'d [f64], ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        forward_kinematics_unchecked(self, data, q);
        let zeros = std::mem::take(&mut data.scratch.zeros);
        rnea_unchecked(self, data, zeros.as_slice(), None, true);
        data.scratch.zeros = zeros;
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
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        self.check_len("dq", dq.len())?;
        forward_kinematics_unchecked(self, data, q);
        rnea_unchecked(self, data, dq, None, true);
        Ok(data.tau.as_slice())
    }
}

/// RNEA after `forward_kinematics_unchecked(data, q)`, with `ddq = None` meaning zero;
/// writes `data.tau`.
pub(crate) fn rnea_unchecked(
    model: &Model,
    data: &mut Data,
    dq: &[f64],
    ddq: Option<&[f64]>,
    with_gravity: bool,
) {
    let constants = model.constants();
    let mut w = Vector3::zeros();
    let mut dw = Vector3::zeros();
    // A fixed base accelerating upward at g is equivalent to gravity acting on every body.
    let mut a = if with_gravity {
        -model.world_gravity()
    } else {
        Vector3::zeros()
    };
    let mut o_prev = Vector3::zeros();
    for (i, (b, d)) in data
        .bodies
        .iter()
        .zip(data.scratch.dynamics.iter_mut())
        .enumerate()
    {
        // Acceleration of this body's origin, a point of the parent body.
        let lever = b.world_from_body_pos - o_prev;
        a += dw.cross(&lever) + w.cross(&w.cross(&lever));
        let wz = b.world_axis * dq[i];
        dw += w.cross(&wz);
        if let Some(ddq) = ddq {
            dw += b.world_axis * ddq[i];
        }
        w += wz;
        let r = b.world_com - b.world_from_body_pos;
        let a_com = a + dw.cross(&r) + w.cross(&w.cross(&r));
        let iw = &b.world_inertia_com;
        d.force = a_com * constants[i].mass;
        d.moment = iw * dw + w.cross(&(iw * w));
        o_prev = b.world_from_body_pos;
    }
    // Backward: the wrench each body transmits to its parent, moments about its own origin.
    let mut f = Vector3::zeros();
    let mut m = Vector3::zeros();
    let mut o_child = Vector3::zeros();
    for i in (0..data.n).rev() {
        let b = &data.bodies[i];
        let d = &data.scratch.dynamics[i];
        let o = b.world_from_body_pos;
        m = d.moment + (b.world_com - o).cross(&d.force) + m + (o_child - o).cross(&f);
        f += d.force;
        let armature = match ddq {
            Some(ddq) => constants[i].armature * ddq[i],
            None => 0.0,
        };
        data.tau[i] = b.world_axis.dot(&m) + armature;
        o_child = o;
    }
}

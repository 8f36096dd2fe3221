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
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            c.expand_positions(q, t.q.as_mut_slice());
            c.expand_rates(dq, t.dq.as_mut_slice());
            c.expand_rates(ddq, t.ddq.as_mut_slice());
            forward_kinematics_unchecked(self, &mut t.data, t.q.as_slice());
            rnea_unchecked(
                self,
                &mut t.data,
                t.dq.as_slice(),
                Some(t.ddq.as_slice()),
                true,
            );
            c.project(t.data.tau.as_slice(), data.tau.as_mut_slice());
            return Ok(data.tau.as_slice());
        }
        forward_kinematics_unchecked(self, data, q);
        rnea_unchecked(self, data, dq, Some(ddq), true);
        Ok(data.tau.as_slice())
    }

    /// The gravity torques g(q); the result is `data.g`.
    pub fn gravity<'d>(&self, data: &'d mut Data, q: &[f64]) -> Result<&'d [f64], ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            c.expand_positions(q, t.q.as_mut_slice());
            t.dq.fill(0.0);
            forward_kinematics_unchecked(self, &mut t.data, t.q.as_slice());
            rnea_unchecked(self, &mut t.data, t.dq.as_slice(), None, true);
            c.project(t.data.tau.as_slice(), data.g.as_mut_slice());
            return Ok(data.g.as_slice());
        }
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
        if let (Some(c), Some(t)) = (self.coupling(), data.tree.as_deref_mut()) {
            c.expand_positions(q, t.q.as_mut_slice());
            c.expand_rates(dq, t.dq.as_mut_slice());
            forward_kinematics_unchecked(self, &mut t.data, t.q.as_slice());
            rnea_unchecked(self, &mut t.data, t.dq.as_slice(), None, true);
            c.project(t.data.tau.as_slice(), data.tau.as_mut_slice());
            return Ok(data.tau.as_slice());
        }
        forward_kinematics_unchecked(self, data, q);
        rnea_unchecked(self, data, dq, None, true);
        Ok(data.tau.as_slice())
    }
}

/// RNEA after `forward_kinematics_unchecked(data, q)`, with `ddq = None` meaning zero;
/// writes `data.tau`. Over the tree: each body's velocity and acceleration from its parent's
/// (forward, in index order), each body's wrench passed to its parent (backward).
pub(crate) fn rnea_unchecked(
    model: &Model,
    data: &mut Data,
    dq: &[f64],
    ddq: Option<&[f64]>,
    with_gravity: bool,
) {
    if model.is_chain() {
        rnea_tree::<true>(model, data, dq, ddq, with_gravity);
    } else {
        rnea_tree::<false>(model, data, dq, ddq, with_gravity);
    }
}

/// The RNEA's forward pass over the tree after `forward_kinematics_unchecked(data, q)`, with
/// every body's angular velocity, angular acceleration and origin acceleration kept in
/// `data.scratch.dynamics` (`w`, `dw`, `a`), for the algorithms built on those motions (the
/// regressor); `ddq = None` means zero. The backward pass runs too (its `data.tau` is the
/// RNEA's).
pub(crate) fn body_motions(
    model: &Model,
    data: &mut Data,
    dq: &[f64],
    ddq: Option<&[f64]>,
    with_gravity: bool,
) {
    rnea_tree::<false>(model, data, dq, ddq, with_gravity);
}

/// The RNEA over the tree; with `CHAIN` (every joint hangs from the one before) the parent's
/// motion and the child's wrench stay in registers instead of the per-body records.
fn rnea_tree<const CHAIN: bool>(
    model: &Model,
    data: &mut Data,
    dq: &[f64],
    ddq: Option<&[f64]>,
    with_gravity: bool,
) {
    let constants = model.constants();
    // A fixed base accelerating upward at g is equivalent to gravity acting on every body.
    let a_base = if with_gravity {
        -model.world_gravity()
    } else {
        Vector3::zeros()
    };
    let dynamics = &mut data.scratch.dynamics;
    // The previous body's motion: in a chain, every body's parent.
    let mut previous = (Vector3::zeros(), Vector3::zeros(), a_base, Vector3::zeros());
    for (i, (b, c)) in data.bodies.iter().zip(constants).enumerate() {
        let (w_p, dw_p, a_p, o_p) = match c.parent {
            _ if CHAIN => previous,
            None => (Vector3::zeros(), Vector3::zeros(), a_base, Vector3::zeros()),
            Some(p) => {
                let d = &dynamics[p];
                (d.w, d.dw, d.a, data.bodies[p].world_from_body_pos)
            }
        };
        // Acceleration of the parent-body point where this body's origin is.
        let lever = b.world_from_body_pos - o_p;
        let mut a = a_p + dw_p.cross(&lever) + w_p.cross(&w_p.cross(&lever));
        let rate = b.world_axis * dq[i];
        let (w, mut dw) = if c.prismatic {
            // The origin slides along an axis that turns with the parent: Coriolis 2 w x v.
            a += 2.0 * w_p.cross(&rate);
            (w_p, dw_p)
        } else {
            (w_p + rate, dw_p + w_p.cross(&rate))
        };
        if let Some(ddq) = ddq {
            if c.prismatic {
                a += b.world_axis * ddq[i];
            } else {
                dw += b.world_axis * ddq[i];
            }
        }
        let r = b.world_com - b.world_from_body_pos;
        let a_com = a + dw.cross(&r) + w.cross(&w.cross(&r));
        let iw = &b.world_inertia_com;
        let d = &mut dynamics[i];
        d.force = a_com * c.mass;
        d.moment = iw * dw + w.cross(&(iw * w));
        if CHAIN {
            previous = (w, dw, a, b.world_from_body_pos);
        } else {
            d.w = w;
            d.dw = dw;
            d.a = a;
            // The subtree's wrench about this body's origin, completed by its children below.
            d.sub_force = d.force;
            d.sub_moment = d.moment + r.cross(&d.force);
        }
    }
    // Backward: every body's subtree wrench is final once its children (higher indices) have
    // added theirs; the joint takes its component along the axis.
    let (mut f_child, mut m_child, mut o_child) =
        (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    for i in (0..data.n).rev() {
        let b = &data.bodies[i];
        let c = &constants[i];
        let d = &dynamics[i];
        let o = b.world_from_body_pos;
        let (f, m) = if CHAIN {
            (
                d.force + f_child,
                d.moment
                    + (b.world_com - o).cross(&d.force)
                    + m_child
                    + (o_child - o).cross(&f_child),
            )
        } else {
            (d.sub_force, d.sub_moment)
        };
        let armature = ddq.map_or(0.0, |ddq| c.armature * ddq[i]);
        data.tau[i] = if c.prismatic {
            b.world_axis.dot(&f)
        } else {
            b.world_axis.dot(&m)
        } + armature;
        if CHAIN {
            (f_child, m_child, o_child) = (f, m, o);
        } else if let Some(p) = c.parent {
            let lever = o - data.bodies[p].world_from_body_pos;
            let d = &mut dynamics[p];
            d.sub_force += f;
            d.sub_moment += m + lever.cross(&f);
        }
    }
}

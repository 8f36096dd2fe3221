//! The classic boundary-layer sliding-mode controller in the style of Slotine and Li:
//! s = de + Lambda e, dq_r = dq_d - Lambda e, ddq_r = ddq_d - Lambda de,
//! tau = H(q) ddq_r + C(q, dq) dq_r + D dq_r + g(q) - K sat(s / phi),
//! sat being the unit saturation, phi the boundary-layer width.

use crate::controller::{ControlError, Controller, check_dof, positive_gain};
use crate::data::Data;
use crate::model::Model;
use crate::trajectory::Reference;

/// Gains of the boundary-layer SMC.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SlotineLiGains {
    pub lambda: Vec<f64>,
    /// Switching gain K, N m.
    pub k: Vec<f64>,
    /// Boundary-layer width phi, rad/s.
    pub phi: Vec<f64>,
}

/// Boundary-layer SMC with the nominal model (H, the Christoffel C, D and g).
#[derive(Clone, Debug)]
pub struct SlotineLi {
    gains: SlotineLiGains,
    model: Model,
    data: Data,
    s: Vec<f64>,
    dq_r: Vec<f64>,
    ddq_r: Vec<f64>,
    tau_model: Vec<f64>,
    zeros: Vec<f64>,
}

impl SlotineLi {
    pub fn new(gains: SlotineLiGains, model: Model) -> Result<Self, ControlError> {
        let n = model.dof();
        positive_gain("slotine_li", "lambda", &gains.lambda, n)?;
        positive_gain("slotine_li", "k", &gains.k, n)?;
        positive_gain("slotine_li", "phi", &gains.phi, n)?;
        Ok(Self {
            gains,
            data: Data::new(&model),
            model,
            s: vec![0.0; n],
            dq_r: vec![0.0; n],
            ddq_r: vec![0.0; n],
            tau_model: vec![0.0; n],
            zeros: vec![0.0; n],
        })
    }
}

impl Controller for SlotineLi {
    fn name(&self) -> &str {
        "slotine_li"
    }

    fn dof(&self) -> usize {
        self.s.len()
    }

    fn compute(
        &mut self,
        _t: f64,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.s.len();
        check_dof("slotine_li", n, q.len())?;
        let g = &self.gains;
        for i in 0..n {
            let e = q[i] - reference.q[i];
            let de = dq[i] - reference.dq[i];
            self.s[i] = de + g.lambda[i] * e;
            self.dq_r[i] = reference.dq[i] - g.lambda[i] * e;
            self.ddq_r[i] = reference.ddq[i] - g.lambda[i] * de;
        }
        let err = ControlError::model("slotine_li");
        // H ddq_r + g from the RNEA at zero velocity, then C(q, dq) dq_r by polarisation.
        let h_ddq_g = self
            .model
            .rnea(&mut self.data, q, &self.zeros, &self.ddq_r)
            .map_err(err)?;
        self.tau_model.copy_from_slice(h_ddq_g);
        let c_dq_r = self
            .model
            .coriolis_product(&mut self.data, q, dq, &self.dq_r)
            .map_err(err)?;
        for i in 0..n {
            let sat = (self.s[i] / g.phi[i]).clamp(-1.0, 1.0);
            tau[i] = self.tau_model[i] + c_dq_r[i] + self.model.joints[i].damping * self.dq_r[i]
                - g.k[i] * sat;
        }
        Ok(())
    }

    fn sliding(&self) -> &[f64] {
        &self.s
    }
}

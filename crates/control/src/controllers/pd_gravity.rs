//! PD control with gravity compensation: tau = -Kp e - Kd de + g(q).

use crate::controller::{ControlError, Controller, check_dof, positive_gain};
use crate::data::Data;
use crate::model::Model;
use crate::trajectory::Reference;

/// Gains of PD + gravity compensation; `lambda` only defines the recorded s = de + Lambda e.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PdGravityGains {
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
    pub lambda: Vec<f64>,
}

/// PD + gravity compensation, with the nominal model's g(q).
#[derive(Clone, Debug)]
pub struct PdGravity {
    gains: PdGravityGains,
    model: Model,
    data: Data,
    s: Vec<f64>,
}

impl PdGravity {
    pub fn new(gains: PdGravityGains, model: Model) -> Result<Self, ControlError> {
        let n = model.dof();
        positive_gain("pd_gravity", "kp", &gains.kp, n)?;
        positive_gain("pd_gravity", "kd", &gains.kd, n)?;
        positive_gain("pd_gravity", "lambda", &gains.lambda, n)?;
        Ok(Self {
            gains,
            data: Data::new(&model),
            model,
            s: vec![0.0; n],
        })
    }
}

impl Controller for PdGravity {
    fn name(&self) -> &str {
        "pd_gravity"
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
        check_dof("pd_gravity", self.s.len(), q.len())?;
        let g = self
            .model
            .gravity(&mut self.data, q)
            .map_err(ControlError::model("pd_gravity"))?;
        for i in 0..self.s.len() {
            let e = q[i] - reference.q[i];
            let de = dq[i] - reference.dq[i];
            self.s[i] = de + self.gains.lambda[i] * e;
            tau[i] = -self.gains.kp[i] * e - self.gains.kd[i] * de + g[i];
        }
        Ok(())
    }

    fn sliding(&self) -> &[f64] {
        &self.s
    }
}

//! Computed torque (inverse dynamics + PD):
//! tau = H(q) (ddq_d - Kd de - Kp e) + C(q, dq) dq + D dq + g(q).

use crate::controller::{ControlError, Controller, check_dof, positive_gain};
use crate::data::Data;
use crate::model::Model;
use crate::trajectory::Reference;

/// Gains of computed torque; `lambda` only defines the recorded s = de + Lambda e.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ComputedTorqueGains {
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
    pub lambda: Vec<f64>,
}

/// Computed torque with the nominal model: the RNEA evaluated at the commanded acceleration.
#[derive(Clone, Debug)]
pub struct ComputedTorque {
    gains: ComputedTorqueGains,
    model: Model,
    data: Data,
    s: Vec<f64>,
    ddq_cmd: Vec<f64>,
}

impl ComputedTorque {
    pub fn new(gains: ComputedTorqueGains, model: Model) -> Result<Self, ControlError> {
        let n = model.dof();
        positive_gain("computed_torque", "kp", &gains.kp, n)?;
        positive_gain("computed_torque", "kd", &gains.kd, n)?;
        positive_gain("computed_torque", "lambda", &gains.lambda, n)?;
        Ok(Self {
            gains,
            data: Data::new(&model),
            model,
            s: vec![0.0; n],
            ddq_cmd: vec![0.0; n],
        })
    }
}

impl Controller for ComputedTorque {
    fn name(&self) -> &str {
        "computed_torque"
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
        check_dof("computed_torque", n, q.len())?;
        for i in 0..n {
            let e = q[i] - reference.q[i];
            let de = dq[i] - reference.dq[i];
            self.s[i] = de + self.gains.lambda[i] * e;
            self.ddq_cmd[i] = reference.ddq[i] - self.gains.kd[i] * de - self.gains.kp[i] * e;
        }
        let id = self
            .model
            .rnea(&mut self.data, q, dq, &self.ddq_cmd)
            .map_err(ControlError::model("computed_torque"))?;
        for i in 0..n {
            tau[i] = id[i] + self.model.joints[i].damping * dq[i];
        }
        Ok(())
    }

    fn sliding(&self) -> &[f64] {
        &self.s
    }
}

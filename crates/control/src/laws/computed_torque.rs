//! Computed torque (inverse dynamics + PD):
//! tau = H(q) (ddq_d - Kd de - Kp e) + C(q, dq) dq + D dq + g(q), with the nominal model.

use dynamics::Model;

use crate::controller::{ControlError, Controller, check_inputs, check_torque, errors};
use crate::gain::GainError;
use crate::laws::pd_gravity::{PdGains, PdSpec};
use crate::laws::{Law, Nominal, check_dof};
use crate::trajectory::Reference;

/// Computed torque: the RNEA evaluated at the commanded acceleration.
#[derive(Clone, Debug)]
pub struct ComputedTorque {
    gains: PdGains,
    nominal: Nominal,
    s: Vec<f64>,
    ddq_cmd: Vec<f64>,
}

impl Law for ComputedTorque {
    const NAME: &'static str = "computed_torque";
    type Spec = PdSpec;
    type Gains = PdGains;

    /// Kp = 100 1/s^2, Kd = 20 1/s (critically damped at 10 rad/s), Lambda = 10 1/s: this
    /// project's choice.
    fn default_spec() -> PdSpec {
        PdSpec::scalar(100.0, 20.0, 10.0)
    }

    fn parse(spec: &PdSpec, n: usize) -> Result<PdGains, GainError> {
        spec.check(n)
    }

    fn new(gains: PdGains, model: &Model) -> Result<Self, ControlError> {
        check_dof(Self::NAME, gains.kp.len(), model.dof())?;
        let n = model.dof();
        Ok(Self {
            gains,
            nominal: Nominal::new(model),
            s: vec![0.0; n],
            ddq_cmd: vec![0.0; n],
        })
    }
}

impl Controller for ComputedTorque {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn dof(&self) -> usize {
        self.s.len()
    }

    fn compute(
        &mut self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.s.len();
        check_inputs(Self::NAME, n, q, dq, reference, tau)?;
        let k = &self.gains;
        for i in 0..n {
            let (e, de) = errors(q, dq, reference, i);
            self.s[i] = de + k.lambda[i] * e;
            self.ddq_cmd[i] = reference.ddq[i] - k.kd[i] * de - k.kp[i] * e;
        }
        let nominal = &mut self.nominal;
        let id = nominal
            .model
            .rnea(&mut nominal.data, q, dq, &self.ddq_cmd)
            .map_err(ControlError::model(Self::NAME))?;
        for i in 0..n {
            tau[i] = id[i] + nominal.model.joints()[i].damping * dq[i];
        }
        check_torque(Self::NAME, t, tau, &self.s)
    }

    fn sliding(&self) -> &[f64] {
        &self.s
    }
}

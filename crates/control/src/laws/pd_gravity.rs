//! PD control with gravity compensation: tau = -Kp e - Kd de + g(q), with the nominal model's
//! g(q).

use dynamics::Model;
use serde::{Deserialize, Serialize};

use crate::controller::{ControlError, Controller, check_inputs, check_torque, errors};
use crate::gain::{Gain, GainError, Range};
use crate::laws::{Law, Nominal, check_dof};
use crate::trajectory::Reference;

/// Gains of a PD law as a scenario file writes them; `lambda` only defines the recorded
/// s = de + Lambda e.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdSpec {
    /// Kp: N m/rad for PD + gravity, 1/s^2 for computed torque.
    pub kp: Gain,
    /// Kd: N m s/rad for PD + gravity, 1/s for computed torque.
    pub kd: Gain,
    /// Lambda of the recorded s, 1/s.
    pub lambda: Gain,
}

/// Checked PD gains, one per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PdGains {
    pub(crate) kp: Vec<f64>,
    pub(crate) kd: Vec<f64>,
    pub(crate) lambda: Vec<f64>,
}

impl PdSpec {
    /// Every gain finite and > 0, one per joint.
    pub(crate) fn check(&self, n: usize) -> Result<PdGains, GainError> {
        Ok(PdGains {
            kp: self.kp.resolve("kp", n, Range::Positive)?,
            kd: self.kd.resolve("kd", n, Range::Positive)?,
            lambda: self.lambda.resolve("lambda", n, Range::Positive)?,
        })
    }

    pub(crate) fn scalar(kp: f64, kd: f64, lambda: f64) -> Self {
        Self {
            kp: kp.into(),
            kd: kd.into(),
            lambda: lambda.into(),
        }
    }
}

/// PD + gravity compensation.
#[derive(Clone, Debug)]
pub struct PdGravity {
    gains: PdGains,
    nominal: Nominal,
    s: Vec<f64>,
}

impl Law for PdGravity {
    const NAME: &'static str = "pd_gravity";
    type Spec = PdSpec;
    type Gains = PdGains;

    /// Kp = 400 N m/rad, Kd = 40 N m s/rad, Lambda = 10 1/s: this project's choice for the
    /// CRS A465.
    fn default_spec() -> PdSpec {
        PdSpec::scalar(400.0, 40.0, 10.0)
    }

    fn parse(spec: &PdSpec, n: usize) -> Result<PdGains, GainError> {
        spec.check(n)
    }

    fn new(gains: PdGains, model: &Model) -> Result<Self, ControlError> {
        check_dof(Self::NAME, gains.kp.len(), model.dof())?;
        Ok(Self {
            s: vec![0.0; model.dof()],
            gains,
            nominal: Nominal::new(model),
        })
    }
}

impl Controller for PdGravity {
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
        check_inputs(Self::NAME, self.s.len(), q, dq, reference, tau)?;
        let n = &mut self.nominal;
        let g = n
            .model
            .gravity(&mut n.data, q)
            .map_err(ControlError::model(Self::NAME))?;
        let k = &self.gains;
        for i in 0..self.s.len() {
            let (e, de) = errors(q, dq, reference, i);
            self.s[i] = de + k.lambda[i] * e;
            tau[i] = -k.kp[i] * e - k.kd[i] * de + g[i];
        }
        check_torque(Self::NAME, t, tau, &self.s)
    }

    fn sliding(&self) -> &[f64] {
        &self.s
    }
}

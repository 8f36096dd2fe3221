//! PD control with gravity compensation: tau = -Kp e - Kd de + g(q), with the nominal model's
//! g(q).

use dynamics::Model;
use serde::{Deserialize, Serialize};

use crate::controller::ControlError;
use crate::gain::{Gain, GainError, Range};
use crate::gain_context::{GainContext, ModelGains, round_gain, round_gains};
use crate::law::{Law, Sample};
use crate::nominal::Nominal;

/// The baselines' largest closed-loop bandwidth in [`Law::model_gains`], rad/s, where the
/// sampling allows it.
pub const BASELINE_BANDWIDTH: f64 = 50.0;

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
        Ok(Self {
            gains,
            nominal: Nominal::new(model),
        })
    }

    #[inline]
    fn torque(
        &mut self,
        x: &Sample<'_>,
        s: &mut [f64],
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let (model, data) = self.nominal.model_and_data();
        let g = model
            .gravity(data, x.q)
            .map_err(ControlError::model(Self::NAME))?;
        let k = &self.gains;
        for i in 0..s.len() {
            let (e, de) = x.errors(i);
            s[i] = de + k.lambda[i] * e;
            tau[i] = -k.kp[i] * e - k.kd[i] * de + g[i];
        }
        Ok(())
    }

    /// At the bandwidth w_b = min(50 rad/s, 0.1 / (T kappa)): Kp = w_b^2 M, Kd = 2 w_b M
    /// (critically damped at w_b on the heaviest inertia), Lambda = w_b.
    fn model_gains(c: &GainContext) -> Option<ModelGains<PdSpec>> {
        let w = c.bandwidth(BASELINE_BANDWIDTH);
        let kp: Vec<f64> = c.inertia.iter().map(|m| w * w * m).collect();
        let kd: Vec<f64> = c.inertia.iter().map(|m| 2.0 * w * m).collect();
        Some(ModelGains {
            spec: PdSpec {
                kp: Gain::PerJoint(round_gains(&kp)),
                kd: Gain::PerJoint(round_gains(&kd)),
                lambda: round_gain(w).into(),
            },
            note: format!(
                "PD + gravity at the baselines' bandwidth w_b = min({BASELINE_BANDWIDTH} rad/s, 0.1 / (T kappa)) = {} rad/s:\n\
                 Kp = w_b^2 M, Kd = 2 w_b M (critically damped at w_b on the heaviest inertia).",
                round_gain(w)
            ),
            switching: None,
        })
    }
}

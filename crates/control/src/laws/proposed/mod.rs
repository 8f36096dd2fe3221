//! The paper's model-free fixed-time sliding-mode law, equations (3)-(8).

use dynamics::Model;
use serde::{Deserialize, Serialize};

use crate::controller::ControlError;
use crate::gain::{Gain, GainError, Range};
use crate::gain_context::{GainContext, ModelGains, round_gain, round_gains};
use crate::law::{Law, Sample};

pub mod theorem;

/// The law's gains as a scenario file writes them (each one value or one per joint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProposedSpec {
    /// Lambda of (3)-(4), 1/s.
    pub lambda: Gain,
    /// K_v of (6), N m.
    pub kv: Gain,
    /// K_p of (6), N m s^2/rad^2.
    pub kp: Gain,
    /// lambda_s of (7).
    pub lambda_s: Gain,
    /// mu_s of (7).
    pub mu_s: Gain,
}

/// Checked gains of the law (6)-(7), one value per joint; every matrix gain is diagonal and
/// kept as its diagonal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProposedGains {
    pub(crate) lambda: Vec<f64>,
    pub(crate) kv: Vec<f64>,
    pub(crate) kp: Vec<f64>,
    pub(crate) lambda_s: Vec<f64>,
    pub(crate) mu_s: Vec<f64>,
}

impl ProposedSpec {
    /// The paper's gains (Section IV): Lambda = 10 I, Kv = diag(700, 200, 200), Kp = I,
    /// lambda_s = 2, mu_s = 0.1.
    pub fn paper() -> Self {
        Self {
            lambda: Gain::Scalar(10.0),
            kv: Gain::PerJoint(vec![700.0, 200.0, 200.0]),
            kp: Gain::Scalar(1.0),
            lambda_s: Gain::Scalar(2.0),
            mu_s: Gain::Scalar(0.1),
        }
    }
}

impl ProposedGains {
    /// Lambda of (3)-(4), 1/s, per joint.
    pub fn lambda(&self) -> &[f64] {
        &self.lambda
    }

    /// K_v of (6), N m, per joint.
    pub fn kv(&self) -> &[f64] {
        &self.kv
    }
}

/// f_si(x) = |x|^(lambda x^2 / (1 + mu x^2)) of (14), with its limit f_si(0) = 1.
///
/// Computed as exp(ex ln|x|); at x = 0 the product is 0 * -inf, so the limit is returned
/// instead. For tiny |x| the exponent underflows to 0 and f = 1; for large |x|, f grows like
/// |x|^(lambda/mu) and may overflow to +inf, which the caller reports.
#[inline]
pub fn f_s(x: f64, lambda_s: f64, mu_s: f64) -> f64 {
    if x == 0.0 {
        return 1.0;
    }
    let x2 = x * x;
    let ex = if x2.is_finite() {
        lambda_s * x2 / (1.0 + mu_s * x2)
    } else {
        lambda_s / mu_s
    };
    (ex * x.abs().ln()).exp()
}

/// tau_s,i = sign(s_i) f_si(s_i) of (7); zero at s_i = 0.
#[inline]
pub fn tau_s(x: f64, lambda_s: f64, mu_s: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.signum() * f_s(x, lambda_s, mu_s)
    }
}

/// The law tau = -K_v tau_s - K_p ||s|| s of (6), with s = de + Lambda e of (4).
/// It uses no model of the robot.
#[derive(Clone, Debug)]
pub struct Proposed {
    gains: ProposedGains,
}

impl Law for Proposed {
    const NAME: &'static str = "proposed";
    type Spec = ProposedSpec;
    type Gains = ProposedGains;

    fn default_spec() -> ProposedSpec {
        ProposedSpec::paper()
    }

    /// Every gain finite and > 0, one per joint, and condition (8):
    /// beta_i = lambda_s,i / (1 + mu_s,i) > 1.
    fn parse(spec: &ProposedSpec, n: usize) -> Result<ProposedGains, GainError> {
        let gains = ProposedGains {
            lambda: spec.lambda.resolve("lambda", n, Range::Positive)?,
            kv: spec.kv.resolve("kv", n, Range::Positive)?,
            kp: spec.kp.resolve("kp", n, Range::Positive)?,
            lambda_s: spec.lambda_s.resolve("lambda_s", n, Range::Positive)?,
            mu_s: spec.mu_s.resolve("mu_s", n, Range::Positive)?,
        };
        for i in 0..n {
            let (l, m) = (gains.lambda_s[i], gains.mu_s[i]);
            let beta = l / (1.0 + m);
            if !(beta > 1.0) {
                return Err(GainError::new(
                    format!("lambda_s[{i}] / (1 + mu_s[{i}])"),
                    format!("{l} / (1 + {m}) = {beta}"),
                    "> 1 (condition (8) of the paper)",
                ));
            }
        }
        Ok(gains)
    }

    fn new(gains: ProposedGains, _model: &Model) -> Result<Self, ControlError> {
        Ok(Self { gains })
    }

    #[inline]
    fn torque(
        &mut self,
        x: &Sample<'_>,
        s: &mut [f64],
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let g = &self.gains;
        let n = s.len();
        let mut norm2 = 0.0;
        for i in 0..n {
            let (e, de) = x.errors(i);
            s[i] = de + g.lambda[i] * e;
            norm2 += s[i] * s[i];
        }
        let norm = norm2.sqrt();
        for i in 0..n {
            let ts = tau_s(s[i], g.lambda_s[i], g.mu_s[i]);
            tau[i] = -g.kv[i] * ts - g.kp[i] * norm * s[i];
        }
        Ok(())
    }

    /// Lambda = w = min(10 rad/s, 0.1 / (T kappa)) (the paper's 10 where the sampling allows
    /// it); K_v = 1.5 (tau + p) + 0.05 w^2 M, since its sign term must supply every torque the
    /// model-free law does not compute; K_p = K_v / 100; the paper's lambda_s = 2 and
    /// mu_s = 0.1 (condition (8): 2 / 1.1 > 1).
    fn model_gains(c: &GainContext) -> Option<ModelGains<ProposedSpec>> {
        let w = c.bandwidth(SLIDING_BANDWIDTH);
        let kv: Vec<f64> = (0..c.dof())
            .map(|i| 1.5 * (c.torque[i] + c.perturbation[i]) + 0.05 * w * w * c.inertia[i])
            .collect();
        let kp: Vec<f64> = kv.iter().map(|k| k / 100.0).collect();
        Some(ModelGains {
            spec: ProposedSpec {
                lambda: round_gain(w).into(),
                kv: Gain::PerJoint(round_gains(&kv)),
                kp: Gain::PerJoint(round_gains(&kp)),
                lambda_s: 2.0.into(),
                mu_s: 0.1.into(),
            },
            note: format!(
                "The paper's model-free law: Lambda = w = {}; K_v = 1.5 (tau + p) + 0.05 w^2 M, since its sign\n\
                 term must supply every torque it does not compute; K_p = K_v / 100; the paper's\n\
                 lambda_s and mu_s (condition (8): 2 / 1.1 > 1).",
                round_gain(w)
            ),
            switching: Some(kv),
        })
    }
}

/// The sliding-mode laws' largest closed-loop bandwidth in [`Law::model_gains`], rad/s: the
/// paper's Lambda = 10.
pub const SLIDING_BANDWIDTH: f64 = 10.0;

impl Proposed {
    /// The law's gains.
    pub fn gains(&self) -> &ProposedGains {
        &self.gains
    }
}

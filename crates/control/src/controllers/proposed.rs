//! The paper's model-free fixed-time sliding-mode law, equations (3)-(8).

use crate::controller::{ControlError, Controller, check_dof, positive_gain};
use crate::trajectory::Reference;

/// Gains of the law (6)-(7); every matrix gain is diagonal and given by its diagonal.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ProposedGains {
    /// Lambda of (3)-(4), 1/s.
    pub lambda: Vec<f64>,
    /// K_v of (6), N m.
    pub kv: Vec<f64>,
    /// K_p of (6), N m s^2/rad^2.
    pub kp: Vec<f64>,
    /// lambda_s of (7).
    pub lambda_s: Vec<f64>,
    /// mu_s of (7).
    pub mu_s: Vec<f64>,
}

impl ProposedGains {
    /// The paper's gains (Section IV): Lambda = 10 I, Kv = diag(700, 200, 200), Kp = I,
    /// lambda_s = 2, mu_s = 0.1.
    pub fn paper() -> Self {
        Self {
            lambda: vec![10.0; 3],
            kv: vec![700.0, 200.0, 200.0],
            kp: vec![1.0; 3],
            lambda_s: vec![2.0; 3],
            mu_s: vec![0.1; 3],
        }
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
    s: Vec<f64>,
}

impl Proposed {
    /// Checks every gain (> 0, finite, one per joint) and condition (8),
    /// beta_i = lambda_i / (1 + mu_i) > 1.
    pub fn new(gains: ProposedGains) -> Result<Self, ControlError> {
        let n = gains.lambda.len();
        let name = "proposed";
        positive_gain(name, "lambda", &gains.lambda, n)?;
        positive_gain(name, "kv", &gains.kv, n)?;
        positive_gain(name, "kp", &gains.kp, n)?;
        positive_gain(name, "lambda_s", &gains.lambda_s, n)?;
        positive_gain(name, "mu_s", &gains.mu_s, n)?;
        for i in 0..n {
            let beta = gains.lambda_s[i] / (1.0 + gains.mu_s[i]);
            if !(beta > 1.0) {
                return Err(ControlError::Gain {
                    controller: name.into(),
                    gain: format!("lambda_s[{i}] / (1 + mu_s[{i}])"),
                    value: format!("{} / (1 + {}) = {beta}", gains.lambda_s[i], gains.mu_s[i]),
                    expected: "> 1 (condition (8) of the paper)".into(),
                });
            }
        }
        Ok(Self {
            s: vec![0.0; n],
            gains,
        })
    }

    pub fn gains(&self) -> &ProposedGains {
        &self.gains
    }
}

impl Controller for Proposed {
    fn name(&self) -> &str {
        "proposed"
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
        check_dof("proposed", n, q.len())?;
        let g = &self.gains;
        let mut norm2 = 0.0;
        for i in 0..n {
            let e = q[i] - reference.q[i];
            let de = dq[i] - reference.dq[i];
            self.s[i] = de + g.lambda[i] * e;
            norm2 += self.s[i] * self.s[i];
        }
        let norm = norm2.sqrt();
        for i in 0..n {
            let ts = tau_s(self.s[i], g.lambda_s[i], g.mu_s[i]);
            tau[i] = -g.kv[i] * ts - g.kp[i] * norm * self.s[i];
            if !tau[i].is_finite() {
                return Err(ControlError::Overflow {
                    controller: "proposed".into(),
                    what: "tau",
                    t,
                    s: self.s.clone(),
                });
            }
        }
        Ok(())
    }

    fn sliding(&self) -> &[f64] {
        &self.s
    }
}

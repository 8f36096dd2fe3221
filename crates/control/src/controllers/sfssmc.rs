//! SFSSMC: the singularity-free fixed-time sliding-mode controller of the paper's reference [3],
//! as this project reconstructs it (shared/spec/controllers.md, section 2).
//!
//! This is a reconstruction: the paper gives only the parameter values of [3], whose text was
//! not available. Every parameter is used in the role a standard fixed-time SMC gives it. Unlike
//! the proposed law it is model-based: it uses the model's C, D and g exactly and the constant
//! nominal inertia H0 = 2 / (gamma1 + gamma2) I.

use crate::controller::{ControlError, Controller, check_dof, positive_gain, positive_scalar, sig};
use crate::data::Data;
use crate::model::Model;
use crate::trajectory::Reference;

/// Parameters of the reconstructed SFSSMC.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SfssmcGains {
    /// Half-width of the singularity-free region of phi.
    pub delta: f64,
    pub gamma1: f64,
    pub gamma2: f64,
    /// Exponent of sig^alpha, 0 < alpha < 1.
    pub alpha: f64,
    /// Exponent of the fixed-time term sig^r, r > 1.
    pub r: f64,
    /// Exponent of the inner polynomial of phi, beta > 1.
    pub beta: f64,
    pub c1: Vec<f64>,
    pub c2: Vec<f64>,
    pub k1: Vec<f64>,
    pub k2: Vec<f64>,
    /// Exponent of the K1 term, > 1.
    pub nu1: f64,
    /// Exponent of the K2 term, 0 < nu2 < 1.
    pub nu2: f64,
    /// rho = a0 + a1 ||dq||^2.
    pub a0: f64,
    pub a1: f64,
}

impl SfssmcGains {
    /// The paper's parameter values (Section IV).
    pub fn paper() -> Self {
        Self {
            delta: 0.3,
            gamma1: 0.0873,
            gamma2: 4.6129,
            alpha: 0.7,
            r: 1.7,
            beta: 1.9,
            c1: vec![3.0; 3],
            c2: vec![3.0; 3],
            k1: vec![5.0; 3],
            k2: vec![5.0; 3],
            nu1: 2.5,
            nu2: 0.5,
            a0: 12.0,
            a1: 2.2,
        }
    }

    /// The nominal inertia H0 = 2 / (gamma1 + gamma2), kg m^2 (times I).
    pub fn h0(&self) -> f64 {
        2.0 / (self.gamma1 + self.gamma2)
    }
}

/// The singularity-free replacement of sig^alpha near zero and its derivative.
#[derive(Clone, Copy, Debug)]
pub struct Phi {
    alpha: f64,
    beta: f64,
    delta: f64,
    l1: f64,
    l2: f64,
}

impl Phi {
    pub fn new(alpha: f64, beta: f64, delta: f64) -> Self {
        let l2 = (alpha - 1.0) / (beta - 1.0) * delta.powf(alpha - beta);
        let l1 = delta.powf(alpha - 1.0) - l2 * delta.powf(beta - 1.0);
        Self {
            alpha,
            beta,
            delta,
            l1,
            l2,
        }
    }

    /// phi(x) = sig^alpha(x) for |x| >= delta, l1 x + l2 sig^beta(x) inside.
    #[inline]
    pub fn value(&self, x: f64) -> f64 {
        if x.abs() >= self.delta {
            sig(x, self.alpha)
        } else {
            self.l1 * x + self.l2 * sig(x, self.beta)
        }
    }

    /// phi'(x): alpha |x|^(alpha-1) outside, l1 + l2 beta |x|^(beta-1) inside.
    #[inline]
    pub fn derivative(&self, x: f64) -> f64 {
        let a = x.abs();
        if a >= self.delta {
            self.alpha * a.powf(self.alpha - 1.0)
        } else {
            self.l1 + self.l2 * self.beta * a.powf(self.beta - 1.0)
        }
    }
}

/// The reconstructed SFSSMC:
/// sigma = de + C1 phi(e) + C2 sig^r(e);
/// v = ddq_d - C1 phi'(e) de - C2 r |e|^(r-1) de - K1 sig^nu1(sigma) - K2 sig^nu2(sigma)
///     - rho sign(sigma), rho = a0 + a1 ||dq||^2;
/// tau = H0 v + C(q, dq) dq + D dq + g(q).
#[derive(Clone, Debug)]
pub struct Sfssmc {
    gains: SfssmcGains,
    phi: Phi,
    model: Model,
    data: Data,
    sigma: Vec<f64>,
    v: Vec<f64>,
}

impl Sfssmc {
    /// `model` is the nominal model whose C, D and g the law uses.
    pub fn new(gains: SfssmcGains, model: Model) -> Result<Self, ControlError> {
        let n = model.dof();
        let name = "sfssmc";
        for (gain, v) in [
            ("delta", gains.delta),
            ("gamma1", gains.gamma1),
            ("gamma2", gains.gamma2),
            ("alpha", gains.alpha),
            ("r", gains.r),
            ("beta", gains.beta),
            ("nu1", gains.nu1),
            ("nu2", gains.nu2),
            ("a0", gains.a0),
        ] {
            positive_scalar(name, gain, v)?;
        }
        if !(gains.a1.is_finite() && gains.a1 >= 0.0) {
            return Err(gain_error("a1", gains.a1, "a finite value >= 0"));
        }
        if !(gains.alpha < 1.0) {
            return Err(gain_error("alpha", gains.alpha, "0 < alpha < 1"));
        }
        if !(gains.beta > 1.0) {
            return Err(gain_error("beta", gains.beta, "> 1"));
        }
        if !(gains.r > 1.0) {
            return Err(gain_error("r", gains.r, "> 1"));
        }
        if !(gains.nu1 > 1.0) {
            return Err(gain_error("nu1", gains.nu1, "> 1"));
        }
        if !(gains.nu2 < 1.0) {
            return Err(gain_error("nu2", gains.nu2, "0 < nu2 < 1"));
        }
        positive_gain(name, "c1", &gains.c1, n)?;
        positive_gain(name, "c2", &gains.c2, n)?;
        positive_gain(name, "k1", &gains.k1, n)?;
        positive_gain(name, "k2", &gains.k2, n)?;
        Ok(Self {
            phi: Phi::new(gains.alpha, gains.beta, gains.delta),
            gains,
            data: Data::new(&model),
            model,
            sigma: vec![0.0; n],
            v: vec![0.0; n],
        })
    }

    pub fn gains(&self) -> &SfssmcGains {
        &self.gains
    }
}

fn gain_error(gain: &str, value: f64, expected: &str) -> ControlError {
    ControlError::Gain {
        controller: "sfssmc".into(),
        gain: gain.into(),
        value: value.to_string(),
        expected: expected.into(),
    }
}

impl Controller for Sfssmc {
    fn name(&self) -> &str {
        "sfssmc"
    }

    fn dof(&self) -> usize {
        self.sigma.len()
    }

    fn compute(
        &mut self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.sigma.len();
        check_dof("sfssmc", n, q.len())?;
        let g = &self.gains;
        let dq_norm2: f64 = dq.iter().map(|x| x * x).sum();
        let rho = g.a0 + g.a1 * dq_norm2;
        for i in 0..n {
            let e = q[i] - reference.q[i];
            let de = dq[i] - reference.dq[i];
            let sigma = de + g.c1[i] * self.phi.value(e) + g.c2[i] * sig(e, g.r);
            self.sigma[i] = sigma;
            self.v[i] = reference.ddq[i]
                - g.c1[i] * self.phi.derivative(e) * de
                - g.c2[i] * g.r * e.abs().powf(g.r - 1.0) * de
                - g.k1[i] * sig(sigma, g.nu1)
                - g.k2[i] * sig(sigma, g.nu2)
                - rho * if sigma == 0.0 { 0.0 } else { sigma.signum() };
        }
        // C(q, dq) dq + g(q): the RNEA at zero acceleration.
        let bias = self
            .model
            .bias(&mut self.data, q, dq)
            .map_err(ControlError::model("sfssmc"))?;
        let h0 = g.h0();
        for i in 0..n {
            tau[i] = h0 * self.v[i] + bias[i] + self.model.joints[i].damping * dq[i];
            if !tau[i].is_finite() {
                return Err(ControlError::Overflow {
                    controller: "sfssmc".into(),
                    what: "tau",
                    t,
                    s: self.sigma.clone(),
                });
            }
        }
        Ok(())
    }

    fn sliding(&self) -> &[f64] {
        &self.sigma
    }

    fn sliding_symbol(&self) -> &'static str {
        "sigma"
    }
}

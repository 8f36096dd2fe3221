//! SFSSMC: the singularity-free fixed-time sliding-mode controller of the paper's reference \[3\],
//! as this project reconstructs it (`docs/controllers.md`, section 2).
//!
//! This is a reconstruction: the paper gives only the parameter values of \[3\], whose text was
//! not available. Every parameter is used in the role a standard fixed-time SMC gives it. Unlike
//! the proposed law it is model-based: it uses the model's C, D and g exactly and the constant
//! nominal inertia H0 = 2 / (gamma1 + gamma2) I.

use dynamics::Model;
use serde::{Deserialize, Serialize};

use nalgebra::{DMatrix, DVector};

use crate::controller::ControlError;
use crate::gain::{Gain, GainError, Range};
use crate::gain_context::{GainContext, ModelGains, round_gain};
use crate::law::{Law, Sample};
use crate::laws::proposed::SLIDING_BANDWIDTH;
use crate::nominal::Nominal;

/// The reconstructed SFSSMC's parameters as a scenario file writes them, with the paper's
/// names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SfssmcSpec {
    /// Half-width of the singularity-free region of phi, rad.
    pub delta: f64,
    /// gamma1 of H0 = 2 / (gamma1 + gamma2) I.
    pub gamma1: f64,
    /// gamma2 of H0.
    pub gamma2: f64,
    /// Exponent of sig^alpha, 0 < alpha < 1.
    pub alpha: f64,
    /// Exponent of the fixed-time term sig^r, r > 1.
    pub r: f64,
    /// Exponent of the inner polynomial of phi, beta > 1.
    pub beta: f64,
    /// C1, per joint.
    pub c1: Gain,
    /// C2, per joint.
    pub c2: Gain,
    /// K1, per joint.
    pub k1: Gain,
    /// K2, per joint.
    pub k2: Gain,
    /// Exponent of the K1 term, > 1.
    pub nu1: f64,
    /// Exponent of the K2 term, 0 < nu2 < 1.
    pub nu2: f64,
    /// a0 of rho = a0 + a1 ||dq||^2.
    pub a0: f64,
    /// a1 of rho.
    pub a1: f64,
}

impl SfssmcSpec {
    /// The paper's parameter values (Section IV).
    pub fn paper() -> Self {
        Self {
            delta: 0.3,
            gamma1: 0.0873,
            gamma2: 4.6129,
            alpha: 0.7,
            r: 1.7,
            beta: 1.9,
            c1: Gain::Scalar(3.0),
            c2: Gain::Scalar(3.0),
            k1: Gain::Scalar(5.0),
            k2: Gain::Scalar(5.0),
            nu1: 2.5,
            nu2: 0.5,
            a0: 12.0,
            a1: 2.2,
        }
    }
}

/// Checked SFSSMC parameters: the scalars in range, the matrix gains one per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SfssmcGains {
    delta: f64,
    gamma1: f64,
    gamma2: f64,
    alpha: f64,
    r: f64,
    beta: f64,
    c1: Vec<f64>,
    c2: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    nu1: f64,
    nu2: f64,
    a0: f64,
    a1: f64,
}

impl SfssmcGains {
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
    /// phi for the exponents `alpha` < 1 < `beta` and the half-width `delta`.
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

    /// phi(x) = sig^alpha(x) for |x| >= delta, l1 x + l2 sig^beta(x) inside (the law's own
    /// evaluation, [`Phi::value_and_derivative`]).
    #[inline]
    pub fn value(&self, x: f64) -> f64 {
        self.value_and_derivative(x).0
    }

    /// phi'(x): alpha |x|^(alpha-1) outside, l1 + l2 beta |x|^(beta-1) inside.
    #[inline]
    pub fn derivative(&self, x: f64) -> f64 {
        self.value_and_derivative(x).1
    }

    /// (phi(x), phi'(x)) with one power: |x|^(a-1) = |x|^a / |x| (see [`power_and_rate`]).
    #[inline]
    pub fn value_and_derivative(&self, x: f64) -> (f64, f64) {
        let a = x.abs();
        self.value_and_derivative_ln(x, a.ln())
    }

    /// [`Phi::value_and_derivative`] given ln |x| (shared with the law's other powers of |x|).
    #[inline]
    pub fn value_and_derivative_ln(&self, x: f64, ln_a: f64) -> (f64, f64) {
        let a = x.abs();
        let sign = sign(x);
        if a >= self.delta {
            let (p, rate) = power_and_rate(a, ln_a, self.alpha);
            (sign * p, self.alpha * rate)
        } else {
            let (p, rate) = power_and_rate(a, ln_a, self.beta);
            (
                self.l1 * x + self.l2 * (sign * p),
                self.l1 + self.l2 * self.beta * rate,
            )
        }
    }
}

/// sign(x): -1, 0 or 1 (0 at +-0, unlike `f64::signum`).
#[inline]
pub(crate) fn sign(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x.signum() }
}

/// (a^p, a^(p-1)) for a >= 0 given `ln_a` = ln a: a^p = exp(p ln a), so that several powers of
/// one base share one logarithm (relative error about |p ln a| ulp, 1e-15 for the errors of a
/// tracking run), and a^(p-1) = a^p / a; both by `powf` at a = 0 (0, and 0 or infinity).
#[inline]
pub fn power_and_rate(a: f64, ln_a: f64, p: f64) -> (f64, f64) {
    if a > 0.0 {
        let v = (p * ln_a).exp();
        (v, v / a)
    } else {
        (a.powf(p), a.powf(p - 1.0))
    }
}

/// 2 nu when that is an integer from 1 to 16 (nu = 0.5, 1, 1.5, ... 8: the paper's nu1 = 2.5 and
/// nu2 = 0.5), so that a^nu is [`half_integer_power`]; `None` otherwise.
fn twice_if_half_integer(nu: f64) -> Option<u32> {
    let m = 2.0 * nu;
    (m == m.round() && (1.0..=16.0).contains(&m)).then_some(m as u32)
}

/// a^(m/2) for a >= 0: a^(m div 2) by multiplications, times sqrt a when m is odd. Faster than
/// exp((m/2) ln a) and more accurate (a few ulp against |m/2 ln a| ulp), and needs no
/// logarithm of a.
#[inline]
pub fn half_integer_power(a: f64, m: u32) -> f64 {
    let mut v = if m % 2 == 1 { a.sqrt() } else { 1.0 };
    for _ in 0..m / 2 {
        v *= a;
    }
    v
}

/// The reconstructed SFSSMC:
/// sigma = de + C1 phi(e) + C2 sig^r(e);
/// v = ddq_d - C1 phi'(e) de - C2 r |e|^(r-1) de - K1 sig^nu1(sigma) - K2 sig^nu2(sigma)
///     - rho sign(sigma), rho = a0 + a1 ||dq||^2;
/// tau = H0 v + C(q, dq) dq + D dq + g(q), with the nominal model's C, D and g.
#[derive(Clone, Debug)]
pub struct Sfssmc {
    gains: SfssmcGains,
    phi: Phi,
    nominal: Nominal,
    /// 2 nu1 and 2 nu2 where they are integers (see [`half_integer_power`]).
    nu_halves: [Option<u32>; 2],
    /// The nominal model's joint damping D, N m s/rad.
    damping: Vec<f64>,
    v: Vec<f64>,
}

impl Law for Sfssmc {
    const NAME: &'static str = "sfssmc";
    const SLIDING_SYMBOL: &'static str = "sigma";
    type Spec = SfssmcSpec;
    type Gains = SfssmcGains;

    fn default_spec() -> SfssmcSpec {
        SfssmcSpec::paper()
    }

    fn parse(s: &SfssmcSpec, n: usize) -> Result<SfssmcGains, GainError> {
        let p = Range::Positive;
        Ok(SfssmcGains {
            delta: p.check("delta", s.delta)?,
            gamma1: p.check("gamma1", s.gamma1)?,
            gamma2: p.check("gamma2", s.gamma2)?,
            alpha: Range::Between(0.0, 1.0).check("alpha", s.alpha)?,
            r: Range::Above(1.0).check("r", s.r)?,
            beta: Range::Above(1.0).check("beta", s.beta)?,
            c1: s.c1.resolve("c1", n, p)?,
            c2: s.c2.resolve("c2", n, p)?,
            k1: s.k1.resolve("k1", n, p)?,
            k2: s.k2.resolve("k2", n, p)?,
            nu1: Range::Above(1.0).check("nu1", s.nu1)?,
            nu2: Range::Between(0.0, 1.0).check("nu2", s.nu2)?,
            a0: p.check("a0", s.a0)?,
            a1: Range::NonNegative.check("a1", s.a1)?,
        })
    }

    /// `model` is the nominal model whose C, D and g the law uses.
    fn new(gains: SfssmcGains, model: &Model) -> Result<Self, ControlError> {
        Ok(Self {
            phi: Phi::new(gains.alpha, gains.beta, gains.delta),
            nu_halves: [
                twice_if_half_integer(gains.nu1),
                twice_if_half_integer(gains.nu2),
            ],
            gains,
            nominal: Nominal::new(model),
            damping: model.damping(),
            v: vec![0.0; model.dof()],
        })
    }

    fn nominal(&self) -> Option<&Nominal> {
        Some(&self.nominal)
    }

    #[inline]
    fn torque(
        &mut self,
        x: &Sample<'_>,
        sigma_out: &mut [f64],
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = sigma_out.len();
        let (q, dq, reference) = (x.q, x.dq, x.reference);
        let g = &self.gains;
        let dq_norm2: f64 = dq.iter().map(|x| x * x).sum();
        let rho = g.a0 + g.a1 * dq_norm2;
        for i in 0..n {
            let (e, de) = x.errors(i);
            // Every power of |e| from one logarithm, and both powers of |sigma| from another.
            let ln_e = e.abs().ln();
            let (phi, dphi) = self.phi.value_and_derivative_ln(e, ln_e);
            let (e_r, e_r1) = power_and_rate(e.abs(), ln_e, g.r);
            let sig_r = sign(e) * e_r;
            let sigma = de + g.c1[i] * phi + g.c2[i] * sig_r;
            sigma_out[i] = sigma;
            // sig^nu(sigma), 0 at sigma = 0 whatever nu (as `sig`); a half-integer nu (the
            // paper's two) by multiplications and a square root, without ln |sigma|.
            let (a_s, sign_s) = (sigma.abs(), sign(sigma));
            let ln_s = if self.nu_halves.iter().all(Option::is_some) {
                0.0
            } else {
                a_s.ln()
            };
            let sig_nu = |nu: f64, half: Option<u32>| {
                if sigma == 0.0 {
                    0.0
                } else {
                    sign_s
                        * match half {
                            Some(m) => half_integer_power(a_s, m),
                            None => power_and_rate(a_s, ln_s, nu).0,
                        }
                }
            };
            let [half1, half2] = self.nu_halves;
            let (sig_nu1, sig_nu2) = (sig_nu(g.nu1, half1), sig_nu(g.nu2, half2));
            self.v[i] = reference.ddq[i]
                - g.c1[i] * dphi * de
                - g.c2[i] * g.r * e_r1 * de
                - g.k1[i] * sig_nu1
                - g.k2[i] * sig_nu2
                - rho * sign_s;
        }
        // C(q, dq) dq + g(q): the RNEA at zero acceleration.
        let bias = self
            .nominal
            .bias(q, dq, x.bias)
            .map_err(ControlError::model(Self::NAME))?;
        let h0 = g.h0();
        for i in 0..n {
            tau[i] = h0 * self.v[i] + bias[i] + self.damping[i] * dq[i];
        }
        Ok(())
    }

    /// H0 = 2 / (gamma1 + gamma2) the harmonic mean of the extreme eigenvalues of H along the
    /// reference (gamma1 = 1 / lambda_max, gamma2 = 1 / lambda_min); C1 = C2 = 0.3 w,
    /// K1 = K2 = 0.5 w (the paper's 3 and 5 at w = 10 rad/s, w as the proposed law's); rho = a0
    /// with a0 = 1.5 max_t max_i (|((H - H0 I) ddq_d)_i| + p_i) / H0 (the acceleration its
    /// constant H0 cannot supply; at least 0.5 w^2), a1 = 0 (C is the model's); the paper's
    /// exponents and delta.
    fn model_gains(c: &GainContext) -> Option<ModelGains<SfssmcSpec>> {
        let n = c.dof();
        let w = c.bandwidth(SLIDING_BANDWIDTH);
        let (lambda_min, lambda_max) = c.inertia_eigenvalues;
        let gamma1 = 1.0 / lambda_max;
        let gamma2 = 1.0 / lambda_min;
        let h0 = 2.0 / (gamma1 + gamma2);
        let mut missing: f64 = 0.0;
        for sample in &c.samples {
            let a = DVector::from_column_slice(&sample.ddq);
            let rest = (&sample.h - DMatrix::identity(n, n) * h0) * a;
            for i in 0..n {
                missing = missing.max((rest[i].abs() + c.perturbation[i]) / h0);
            }
        }
        let a0 = (1.5 * missing).max(0.5 * w * w);
        let paper = SfssmcSpec::paper();
        Some(ModelGains {
            spec: SfssmcSpec {
                gamma1: round_gain(gamma1),
                gamma2: round_gain(gamma2),
                c1: round_gain(0.3 * w).into(),
                c2: round_gain(0.3 * w).into(),
                k1: round_gain(0.5 * w).into(),
                k2: round_gain(0.5 * w).into(),
                a0: round_gain(a0),
                a1: 0.0,
                ..paper
            },
            note: format!(
                "SFSSMC: H0 = 2 / (gamma1 + gamma2) = {} kg m^2, the harmonic mean of the extreme eigenvalues\n\
                 of H along the reference ({} .. {}); C1 = C2 = 0.3 w, K1 = K2 = 0.5 w; rho = a0 with\n\
                 a0 = 1.5 max |(H - H0 I) ddq_d + p| / H0 (floor 0.5 w^2), a1 = 0 (C is the model's);\n\
                 the paper's exponents.",
                round_gain(h0),
                round_gain(lambda_min),
                round_gain(lambda_max),
            ),
            switching: Some(vec![h0 * a0; n]),
        })
    }
}

impl Sfssmc {
    /// The law's parameters.
    pub fn gains(&self) -> &SfssmcGains {
        &self.gains
    }
}

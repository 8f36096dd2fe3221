//! The classic boundary-layer sliding-mode controller in the style of Slotine and Li:
//! s = de + Lambda e, dq_r = dq_d - Lambda e, ddq_r = ddq_d - Lambda de,
//! tau = H(q) ddq_r + C(q, dq) dq_r + D dq_r + g(q) - K sat(s / phi),
//! sat being the unit saturation, phi the boundary-layer width.

use dynamics::Model;
use serde::{Deserialize, Serialize};

use crate::controller::ControlError;
use crate::gain::{Gain, GainError, Range};
use crate::gain_context::{GainContext, ModelGains, round_gain, round_gains};
use crate::law::{Law, Sample};
use crate::laws::pd_gravity::BASELINE_BANDWIDTH;
use crate::nominal::Nominal;

/// Gains of the boundary-layer SMC as a scenario file writes them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlotineLiSpec {
    /// Lambda, 1/s.
    pub lambda: Gain,
    /// Switching gain K, N m.
    pub k: Gain,
    /// Boundary-layer width phi, rad/s.
    pub phi: Gain,
}

/// Checked gains of the boundary-layer SMC, one per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SlotineLiGains {
    lambda: Vec<f64>,
    k: Vec<f64>,
    phi: Vec<f64>,
}

/// Boundary-layer SMC with the nominal model (H, the Christoffel C, D and g).
#[derive(Clone, Debug)]
pub struct SlotineLi {
    gains: SlotineLiGains,
    nominal: Nominal,
    dq_r: Vec<f64>,
    ddq_r: Vec<f64>,
    tau_model: Vec<f64>,
    zeros: Vec<f64>,
}

impl Law for SlotineLi {
    const NAME: &'static str = "slotine_li";
    type Spec = SlotineLiSpec;
    type Gains = SlotineLiGains;

    /// Lambda = 10 1/s, K = 20 N m, boundary layer 0.1 rad/s: this project's choice for the
    /// CRS A465.
    fn default_spec() -> SlotineLiSpec {
        SlotineLiSpec {
            lambda: 10.0.into(),
            k: 20.0.into(),
            phi: 0.1.into(),
        }
    }

    fn parse(spec: &SlotineLiSpec, n: usize) -> Result<SlotineLiGains, GainError> {
        Ok(SlotineLiGains {
            lambda: spec.lambda.resolve("lambda", n, Range::Positive)?,
            k: spec.k.resolve("k", n, Range::Positive)?,
            phi: spec.phi.resolve("phi", n, Range::Positive)?,
        })
    }

    fn new(gains: SlotineLiGains, model: &Model) -> Result<Self, ControlError> {
        let n = model.dof();
        Ok(Self {
            gains,
            nominal: Nominal::new(model),
            dq_r: vec![0.0; n],
            ddq_r: vec![0.0; n],
            tau_model: vec![0.0; n],
            zeros: vec![0.0; n],
        })
    }

    #[inline]
    fn torque(
        &mut self,
        x: &Sample<'_>,
        s: &mut [f64],
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = s.len();
        let g = &self.gains;
        for i in 0..n {
            let (e, de) = x.errors(i);
            s[i] = de + g.lambda[i] * e;
            self.dq_r[i] = x.reference.dq[i] - g.lambda[i] * e;
            self.ddq_r[i] = x.reference.ddq[i] - g.lambda[i] * de;
        }
        let err = ControlError::model(Self::NAME);
        let (model, data) = self.nominal.model_and_data();
        // H ddq_r + g from the RNEA at zero velocity, then C(q, dq) dq_r by polarisation.
        let h_ddq_g = model
            .rnea(data, x.q, &self.zeros, &self.ddq_r)
            .map_err(err)?;
        self.tau_model.copy_from_slice(h_ddq_g);
        let c_dq_r = model
            .coriolis_product(data, x.q, x.dq, &self.dq_r)
            .map_err(err)?;
        for i in 0..n {
            let sat = (s[i] / g.phi[i]).clamp(-1.0, 1.0);
            let friction = model.joints()[i].damping * self.dq_r[i];
            tau[i] = self.tau_model[i] + c_dq_r[i] + friction - g.k[i] * sat;
        }
        Ok(())
    }

    /// At the bandwidth w_b = min(50 rad/s, 0.1 / (T kappa)): Lambda = w_b,
    /// K = 1.5 p + 0.05 tau + 0.05 w_b^2 M, phi = K / (2 w_b M), so that its gain inside the
    /// layer is 2 w_b M.
    fn model_gains(c: &GainContext) -> Option<ModelGains<SlotineLiSpec>> {
        let w = c.bandwidth(BASELINE_BANDWIDTH);
        let k: Vec<f64> = (0..c.dof())
            .map(|i| 1.5 * c.perturbation[i] + 0.05 * c.torque[i] + 0.05 * w * w * c.inertia[i])
            .collect();
        let phi: Vec<f64> = (0..c.dof())
            .map(|i| k[i] / (2.0 * w * c.inertia[i]))
            .collect();
        Some(ModelGains {
            spec: SlotineLiSpec {
                lambda: round_gain(w).into(),
                k: Gain::PerJoint(round_gains(&k)),
                phi: Gain::PerJoint(round_gains(&phi)),
            },
            note: format!(
                "Boundary-layer SMC at the baselines' bandwidth w_b = {} rad/s: Lambda = w_b;\n\
                 K = 1.5 p + 0.05 tau + 0.05 w_b^2 M; phi = K / (2 w_b M), so that its gain inside the\n\
                 layer is 2 w_b M.",
                round_gain(w)
            ),
            switching: None,
        })
    }
}

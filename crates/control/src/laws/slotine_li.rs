//! The classic boundary-layer sliding-mode controller in the style of Slotine and Li:
//! s = de + Lambda e, dq_r = dq_d - Lambda e, ddq_r = ddq_d - Lambda de,
//! tau = H(q) ddq_r + C(q, dq) dq_r + D dq_r + g(q) - K sat(s / phi),
//! sat being the unit saturation, phi the boundary-layer width.

use dynamics::Model;
use serde::{Deserialize, Serialize};

use crate::controller::{ControlError, Controller, check_inputs, check_torque, errors};
use crate::gain::{Gain, GainError, Range};
use crate::laws::{Law, Nominal, check_dof};
use crate::trajectory::Reference;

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
    s: Vec<f64>,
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
        check_dof(Self::NAME, gains.k.len(), model.dof())?;
        let n = model.dof();
        Ok(Self {
            gains,
            nominal: Nominal::new(model),
            s: vec![0.0; n],
            dq_r: vec![0.0; n],
            ddq_r: vec![0.0; n],
            tau_model: vec![0.0; n],
            zeros: vec![0.0; n],
        })
    }
}

impl Controller for SlotineLi {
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
        let g = &self.gains;
        for i in 0..n {
            let (e, de) = errors(q, dq, reference, i);
            self.s[i] = de + g.lambda[i] * e;
            self.dq_r[i] = reference.dq[i] - g.lambda[i] * e;
            self.ddq_r[i] = reference.ddq[i] - g.lambda[i] * de;
        }
        let err = ControlError::model(Self::NAME);
        let nominal = &mut self.nominal;
        // H ddq_r + g from the RNEA at zero velocity, then C(q, dq) dq_r by polarisation.
        let h_ddq_g = nominal
            .model
            .rnea(&mut nominal.data, q, &self.zeros, &self.ddq_r)
            .map_err(err)?;
        self.tau_model.copy_from_slice(h_ddq_g);
        let c_dq_r = nominal
            .model
            .coriolis_product(&mut nominal.data, q, dq, &self.dq_r)
            .map_err(err)?;
        for i in 0..n {
            let sat = (self.s[i] / g.phi[i]).clamp(-1.0, 1.0);
            let friction = nominal.model.joints()[i].damping * self.dq_r[i];
            tau[i] = self.tau_model[i] + c_dq_r[i] + friction - g.k[i] * sat;
        }
        check_torque(Self::NAME, t, tau, &self.s)
    }

    fn sliding(&self) -> &[f64] {
        &self.s
    }
}

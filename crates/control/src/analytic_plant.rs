//! The analytic plant: the model's forward dynamics integrated by fixed-step classical RK4.

use dynamics::{Data, FixedDynamics, Kernel, Model, StateTerms, on_kernel};
use serde::{Deserialize, Serialize};

use crate::nominal::Nominal;
use crate::plant::{Plant, PlantError, check_state, check_step, substeps};
use crate::rk4::Stages;

/// The analytic plant's settings, the `[plant.analytic]` table of a scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalyticSettings {
    /// The largest RK4 step, s (at most the control period is used). Default 25 us.
    pub step: f64,
}

impl Default for AnalyticSettings {
    fn default() -> Self {
        Self { step: 25e-6 }
    }
}

/// The [`Model`]'s dynamics (1) integrated by RK4 at a fixed internal step no larger than
/// `max_step`: a call to `step(.., duration)` takes ceil(duration / max_step) equal substeps.
#[derive(Clone, Debug)]
pub struct AnalyticPlant {
    model: Model,
    data: Data,
    max_step: f64,
    t: f64,
    q: Vec<f64>,
    dq: Vec<f64>,
    /// The general path's RK4 memory.
    stages: Stages<Vec<f64>>,
    tau_total: Vec<f64>,
    /// The fixed-size kernel (closed form or chain kernel; same model, computed on the stack);
    /// `None`: the general path.
    kernel: Option<Box<Kernel>>,
    /// The closed form's terms at the current state, computed by [`Plant::prepare_bias`] for
    /// the first stage of the next step when `is_prepared` (held in place, not as an `Option`,
    /// so that taking them copies nothing).
    prepared: StateTerms,
    is_prepared: bool,
}

/// The kernel's terms at the state (q, dq) into `terms` ([`FixedDynamics::state_terms`]);
/// `false` for a kernel without them or a state of another size.
#[inline]
fn state_terms<const N: usize, K: FixedDynamics<N>>(
    kernel: &K,
    q: &[f64],
    dq: &[f64],
    terms: &mut StateTerms,
) -> bool {
    let (Ok(q), Ok(dq)) = (<&[f64; N]>::try_from(q), <&[f64; N]>::try_from(dq)) else {
        return false;
    };
    kernel.state_terms(q, dq, terms)
}

/// One classical RK4 step of `h` on the stack ([`crate::rk4::step`], as the general path),
/// with a fixed-size kernel's forward dynamics;
/// with `FROM_TERMS`, the first stage finished from `first`, the kernel's terms at (q, dq)
/// (a constant, so that the step without them compiles as if the option did not exist: the
/// forward dynamics inlined once, into the loop).
#[inline]
#[allow(clippy::too_many_arguments)]
fn rk4_fixed<const N: usize, K: FixedDynamics<N>, const FROM_TERMS: bool>(
    kernel: &K,
    q: &mut [f64],
    dq: &mut [f64],
    tau: &[f64],
    h: f64,
    t: f64,
    first: &StateTerms,
) -> Result<(), PlantError> {
    let (Ok(mut q0), Ok(mut dq0), Ok(tau)) = (
        <[f64; N]>::try_from(&*q),
        <[f64; N]>::try_from(&*dq),
        <[f64; N]>::try_from(tau),
    ) else {
        return Err(PlantError::Model(dynamics::ModelError::Dimension {
            what: "the fixed-size kernel's state",
            found: q.len(),
            expected: N,
        }));
    };
    let mut base = None;
    crate::rk4::step(&mut q0, &mut dq0, h, &mut Stages::new([0.0; N]), |stage| {
        let (qs, dqs) = (stage.q, stage.dq);
        if qs.iter().chain(dqs).any(|v| !v.is_finite()) {
            return Err(PlantError::NonFinite {
                t,
                q: qs.to_vec(),
                dq: dqs.to_vec(),
            });
        }
        // The first stage's angles (a closed form's sines and cosines), carried to the
        // later stages by angle addition.
        let ddq = if FROM_TERMS && stage.index == 0 {
            base = Some(kernel.terms_angles(first));
            kernel.forward_dynamics_from(first, qs, dqs, &tau)
        } else {
            let angles = match &base {
                None => *base.insert(kernel.angles(qs)),
                Some(base) => kernel.angles_moved(base, stage.delta, qs),
            };
            kernel.forward_dynamics_at(&angles, qs, dqs, &tau)
        };
        *stage.ddq = ddq.map_err(|(pivot, value)| dynamics::ModelError::NotPositiveDefinite {
            q: qs.to_vec(),
            pivot,
            value,
        })?;
        Ok(())
    })?;
    q.copy_from_slice(&q0);
    dq.copy_from_slice(&dq0);
    Ok(())
}

impl AnalyticPlant {
    /// A plant at rest at q = 0, integrating with substeps of at most `max_step` seconds, on
    /// the fastest forward dynamics its model has: the closed form of a model of at most 4
    /// joints ([`dynamics::ClosedFormKernel`]: the CRS A465, most small arms), else the chain
    /// kernel of a serial chain of at most 8 joints about coordinate axes of unrotated frames
    /// ([`dynamics::ChainKernel`]), else the general forward dynamics. All three compute model
    /// (1) and agree to rounding.
    pub fn new(model: Model, max_step: f64) -> Result<Self, PlantError> {
        let kernel = Kernel::of(&model);
        Self::build(model, max_step, kernel)
    }

    /// [`AnalyticPlant::new`] without the closed form: the chain kernel where the model has
    /// one (an axis-aligned serial chain of at most 8 joints), else the general path. The
    /// reference the closed form is checked and timed against.
    pub fn new_chain_kernel(model: Model, max_step: f64) -> Result<Self, PlantError> {
        let kernel = Kernel::chain_kernel_of(&model);
        Self::build(model, max_step, kernel)
    }

    /// [`AnalyticPlant::new`] on the general forward dynamics whatever the model: the reference
    /// path that the fixed-size kernels are checked and timed against.
    pub fn new_general(model: Model, max_step: f64) -> Result<Self, PlantError> {
        Self::build(model, max_step, None)
    }

    /// Whether this plant integrates with the fixed-size chain kernel
    /// ([`dynamics::ChainKernel`]).
    pub fn uses_chain_kernel(&self) -> bool {
        self.kernel.as_deref().is_some_and(|k| !k.is_closed_form())
    }

    /// Whether this plant integrates with the closed form of its model's dynamics
    /// ([`dynamics::ClosedFormKernel`]; the CRS A465 does).
    pub fn uses_closed_form(&self) -> bool {
        self.kernel.as_deref().is_some_and(Kernel::is_closed_form)
    }

    /// Whether this plant's closed form has its pattern of terms compiled in (the CRS A465's
    /// and any model of that pattern; the same bits as the interpreted terms, faster).
    pub fn uses_compiled_closed_form(&self) -> bool {
        self.kernel
            .as_deref()
            .is_some_and(Kernel::is_compiled_closed_form)
    }

    fn build(model: Model, max_step: f64, kernel: Option<Kernel>) -> Result<Self, PlantError> {
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(PlantError::BadStep {
                what: "RK4 step",
                value: max_step,
            });
        }
        let n = model.dof();
        let data = Data::new(&model);
        let kernel = kernel.map(Box::new);
        Ok(Self {
            model,
            data,
            max_step,
            t: 0.0,
            q: vec![0.0; n],
            dq: vec![0.0; n],
            stages: Stages::new(vec![0.0; n]),
            tau_total: vec![0.0; n],
            kernel,
            prepared: StateTerms::default(),
            is_prepared: false,
        })
    }

    /// The model it integrates.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The largest RK4 substep, s.
    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    /// One RK4 step of length `h` with the total torque in `self.tau_total`, its first stage
    /// finished from `self.prepared` (the kernel's terms at the current state) when
    /// `from_prepared`.
    fn rk4(&mut self, h: f64, from_prepared: bool) -> Result<(), PlantError> {
        let (q, dq, tau, t) = (&mut self.q, &mut self.dq, &self.tau_total, self.t);
        if let Some(kernel) = self.kernel.as_deref() {
            let first = &self.prepared;
            return match from_prepared {
                true => {
                    on_kernel!(kernel, k => rk4_fixed::<_, _, true>(k, q, dq, tau, h, t, first))
                }
                false => {
                    on_kernel!(kernel, k => rk4_fixed::<_, _, false>(k, q, dq, tau, h, t, first))
                }
            };
        }
        let (model, data, tau, t) = (&self.model, &mut self.data, &self.tau_total, self.t);
        crate::rk4::step(&mut self.q, &mut self.dq, h, &mut self.stages, |stage| {
            if stage
                .q
                .iter()
                .chain(stage.dq.iter())
                .any(|v| !v.is_finite())
            {
                return Err(PlantError::NonFinite {
                    t,
                    q: stage.q.clone(),
                    dq: stage.dq.clone(),
                });
            }
            let ddq = model.forward_dynamics(data, stage.q, stage.dq, tau)?;
            stage.ddq.copy_from_slice(ddq);
            Ok(())
        })
    }
}

impl Plant for AnalyticPlant {
    fn dof(&self) -> usize {
        self.q.len()
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn q(&self) -> &[f64] {
        &self.q
    }

    fn dq(&self) -> &[f64] {
        &self.dq
    }

    fn set_state(&mut self, t: f64, q: &[f64], dq: &[f64]) -> Result<(), PlantError> {
        check_state(self.dof(), q, dq)?;
        self.is_prepared = false;
        self.t = t;
        self.q.copy_from_slice(q);
        self.dq.copy_from_slice(dq);
        Ok(())
    }

    fn step(&mut self, tau: &[f64], tau_p: &[f64], duration: f64) -> Result<(), PlantError> {
        // What `prepare_bias` kept is at the current state: for this step's first stage only.
        let mut first = std::mem::take(&mut self.is_prepared);
        check_step(self.dof(), tau, tau_p, duration)?;
        for i in 0..tau.len() {
            self.tau_total[i] = tau[i] + tau_p[i];
        }
        let substeps = substeps(duration, self.max_step)?;
        let h = duration / substeps as f64;
        let t_start = self.t;
        for k in 0..substeps {
            self.t = t_start + k as f64 * h;
            self.rk4(h, std::mem::take(&mut first))?;
            if self.q.iter().chain(&self.dq).any(|v| !v.is_finite()) {
                return Err(PlantError::NonFinite {
                    t: self.t + h,
                    q: self.q.clone(),
                    dq: self.dq.clone(),
                });
            }
        }
        self.t = t_start + duration;
        Ok(())
    }

    fn name(&self) -> &str {
        "analytic"
    }

    /// On a closed form with `nominal`'s terms ([`dynamics::ClosedFormKernel::same_terms`]).
    fn shares_bias_with(&self, nominal: &Nominal) -> bool {
        match (self.kernel.as_deref(), nominal.kernel.as_deref()) {
            (Some(plant), Some(nominal)) => plant.same_terms(nominal),
            _ => false,
        }
    }

    /// The closed form's terms at the current state ([`dynamics::ClosedFormKernel::state_terms`]); the
    /// chain kernel and the general path have none.
    fn prepare_bias(&mut self, bias: &mut [f64]) -> bool {
        self.is_prepared = false;
        let Some(kernel) = self.kernel.as_deref() else {
            return false;
        };
        let (q, dq, terms) = (&self.q, &self.dq, &mut self.prepared);
        if !on_kernel!(kernel, k => state_terms(k, q, dq, terms))
            || terms.bias().len() != bias.len()
        {
            return false;
        }
        bias.copy_from_slice(terms.bias());
        self.is_prepared = true;
        true
    }
}

//! The `Plant` trait: anything that takes joint torques and advances time.

use crate::nominal::Nominal;

/// Why a plant could not advance.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// An input of the wrong length.
    #[error("{what} has {found} entries, but the plant has {expected} joints")]
    Dimension {
        /// The input.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The plant's joint count.
        expected: usize,
    },
    /// A step or duration that is not a finite value > 0.
    #[error("the plant's {what} must be a finite value > 0, got {value}")]
    BadStep {
        /// Which step.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A call would take more substeps than [`MAX_SUBSTEPS`] (a step far shorter than the
    /// duration asked for).
    #[error(
        "advancing {duration:e} s at steps of at most {max_step:e} s takes {substeps:.3e} substeps; at most {max} per call are allowed (a longer plant step, or a shorter control period)",
        max = MAX_SUBSTEPS
    )]
    TooManySubsteps {
        /// The duration asked for, s.
        duration: f64,
        /// The plant's largest step, s.
        max_step: f64,
        /// The substeps it would take.
        substeps: f64,
    },
    /// The state became non-finite.
    #[error("the plant's state became non-finite at t = {t} s (q = {q:?}, dq = {dq:?})")]
    NonFinite {
        /// Simulated time, s.
        t: f64,
        /// Joint positions, rad.
        q: Vec<f64>,
        /// Joint velocities, rad/s.
        dq: Vec<f64>,
    },
    /// The model refused a call.
    #[error(transparent)]
    Model(#[from] dynamics::ModelError),
    /// A batch of runs that cannot advance in lock step (see `AnalyticBatch`).
    #[error("model {model}: cannot be batched: {reason}")]
    NotBatchable {
        /// The model's name.
        model: String,
        /// Why not.
        reason: String,
    },
    /// A plant implementation's own error (for example a physics engine's).
    #[error("{plant} plant: {source}")]
    Backend {
        /// The plant's name.
        plant: &'static str,
        /// Its error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// A simulated robot driven by joint torques.
///
/// Contract: `step(tau, tau_p, duration)` holds the input torque `tau` and the external
/// perturbation torque `tau_p` (both N m, one per joint) constant over `duration` seconds
/// (a zero-order hold, as a sampled controller applies them) and integrates the dynamics
/// H ddq + C dq + D dq + g = tau + tau_p of the paper's model (1) over it.
pub trait Plant {
    /// The number of joints.
    fn dof(&self) -> usize;
    /// Simulated time, s.
    fn time(&self) -> f64;
    /// Joint positions, rad.
    fn q(&self) -> &[f64];
    /// Joint velocities, rad/s.
    fn dq(&self) -> &[f64];
    /// Sets the joint state and the time.
    fn set_state(&mut self, t: f64, q: &[f64], dq: &[f64]) -> Result<(), PlantError>;
    /// Advances by `duration` seconds under constant `tau` and `tau_p`.
    fn step(&mut self, tau: &[f64], tau_p: &[f64], duration: f64) -> Result<(), PlantError>;
    /// A short name for reports ("analytic", "rapier").
    fn name(&self) -> &str;

    /// Whether [`Plant::prepare_bias`] gives, to the bit, the C(q, dq) dq + g(q) that
    /// `nominal` computes at the plant's state: the analytic plant on a closed form with the
    /// terms of `nominal`'s (a model-based law on the plant's own model). A run asks once,
    /// before its first sample, and only when its controller measures the state without noise.
    /// Default: `false`.
    fn shares_bias_with(&self, nominal: &Nominal) -> bool {
        let _ = nominal;
        false
    }

    /// Computes, at the current state, what the first stage of the next [`Plant::step`]
    /// computes before it takes the torques into account, and keeps it for that step (which
    /// then does not compute it again: the same bits either way); writes its C(q, dq) dq + g(q)
    /// (friction aside) into `bias`. `false`, with nothing written or kept, for a plant without
    /// such terms (the default). [`Plant::set_state`] drops what was kept.
    fn prepare_bias(&mut self, bias: &mut [f64]) -> bool {
        let _ = bias;
        false
    }
}

/// Checks the arguments of [`Plant::step`] for a plant of `n` joints: one torque and one
/// perturbation per joint, and a finite duration > 0. For implementations of the trait.
pub fn check_step(n: usize, tau: &[f64], tau_p: &[f64], duration: f64) -> Result<(), PlantError> {
    check_len("tau", tau.len(), n)?;
    check_len("tau_p", tau_p.len(), n)?;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(PlantError::BadStep {
            what: "step duration",
            value: duration,
        });
    }
    Ok(())
}

/// The most substeps one [`Plant::step`] call may take: a bound on the work of a call, so
/// that a tiny step (say 1e-300 s) is an error instead of a loop that never ends.
pub const MAX_SUBSTEPS: usize = 10_000_000;

/// The number of equal substeps of at most `max_step` that cover `duration` (at least one;
/// a duration within 1e-9 substeps of a whole number takes that number), or
/// [`PlantError::TooManySubsteps`] beyond [`MAX_SUBSTEPS`].
pub fn substeps(duration: f64, max_step: f64) -> Result<usize, PlantError> {
    let count = (duration / max_step - 1e-9).ceil().max(1.0);
    if !(count <= MAX_SUBSTEPS as f64) {
        return Err(PlantError::TooManySubsteps {
            duration,
            max_step,
            substeps: count,
        });
    }
    Ok(count as usize)
}

/// Checks the arguments of [`Plant::set_state`] for a plant of `n` joints.
pub fn check_state(n: usize, q: &[f64], dq: &[f64]) -> Result<(), PlantError> {
    check_len("q", q.len(), n)?;
    check_len("dq", dq.len(), n)
}

fn check_len(what: &'static str, found: usize, expected: usize) -> Result<(), PlantError> {
    if found == expected {
        Ok(())
    } else {
        Err(PlantError::Dimension {
            what,
            found,
            expected,
        })
    }
}

//! The `Plant` trait: anything that takes joint torques and advances time.

/// Why a plant could not advance.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    #[error("{what} has {found} entries, but the plant has {expected} joints")]
    Dimension {
        what: &'static str,
        found: usize,
        expected: usize,
    },
    #[error("the plant's {what} must be a finite value > 0, got {value}")]
    BadStep { what: &'static str, value: f64 },
    #[error("the plant's state became non-finite at t = {t} s (q = {q:?}, dq = {dq:?})")]
    NonFinite { t: f64, q: Vec<f64>, dq: Vec<f64> },
    #[error(transparent)]
    Model(#[from] crate::error::ModelError),
    #[error("{0}")]
    Backend(String),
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

/// Checks the arguments of [`Plant::set_state`] for a plant of `n` joints.
pub fn check_state(n: usize, q: &[f64], dq: &[f64]) -> Result<(), PlantError> {
    check_len("q", q.len(), n)?;
    check_len("dq", dq.len(), n)
}

pub(crate) fn check_len(
    what: &'static str,
    found: usize,
    expected: usize,
) -> Result<(), PlantError> {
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

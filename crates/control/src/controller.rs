//! The `Controller` trait for sampled tracking controllers, and its error.

use crate::gain::GainError;
use crate::nominal::Nominal;
use crate::trajectory::Reference;

/// Why a controller could not be built or could not compute a torque.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain out of range.
    #[error("controller `{controller}`: {source}")]
    Gain {
        /// The controller's name.
        controller: &'static str,
        /// Which gain, its value, what it must be.
        #[source]
        source: GainError,
    },
    /// The torque overflowed to a non-finite value.
    #[error(
        "controller `{controller}`: {what} overflowed to a non-finite value at t = {t} s (s = {s:?})"
    )]
    Overflow {
        /// The controller's name.
        controller: &'static str,
        /// The quantity that overflowed.
        what: &'static str,
        /// Simulated time, s.
        t: f64,
        /// The sliding variable at the time.
        s: Vec<f64>,
    },
    /// An input of the wrong length.
    #[error("controller `{controller}` was made for {expected} joints, but {what} has {found}")]
    Dimension {
        /// The controller's name.
        controller: &'static str,
        /// The input: q, dq, the reference's q, dq or ddq, or tau.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The controller's joint count.
        expected: usize,
    },
    /// A prescribed-performance law's error left its funnel (|error| >= rho): the guarantee
    /// the law is built on no longer holds, and its torque would be undefined.
    #[error(
        "controller `{controller}`: joint {} left its {what} funnel at t = {t} s (error / rho = {xi})",
        joint + 1
    )]
    Funnel {
        /// The controller's name.
        controller: &'static str,
        /// The joint, from 0.
        joint: usize,
        /// "position" or "velocity".
        what: &'static str,
        /// Simulated time, s.
        t: f64,
        /// The error over the funnel's half-width.
        xi: f64,
    },
    /// A controller outside the registry (a Python object, say) failed or returned a torque
    /// that cannot be applied.
    #[error("controller `{controller}` at t = {t} s: {message}")]
    External {
        /// The controller's name.
        controller: String,
        /// Simulated time, s.
        t: f64,
        /// What went wrong.
        message: String,
    },
    /// A model call of a model-based law failed.
    #[error("controller `{controller}`: {source}")]
    Model {
        /// The controller's name.
        controller: &'static str,
        /// The model's error.
        #[source]
        source: Box<dynamics::ModelError>,
    },
}

impl ControlError {
    /// The error of a model call made by `controller` (the model-based laws).
    pub(crate) fn model(controller: &'static str) -> impl Fn(dynamics::ModelError) -> Self + Copy {
        move |source| ControlError::Model {
            controller,
            source: Box::new(source),
        }
    }
}

/// A sampled controller: at each sample it maps the time, the measured joint state and the
/// reference sample to joint torques. It may keep state between samples. Every registered law
/// runs as one ([`crate::LawController`]); implement [`crate::Law`] rather than this trait for
/// a law that scenario files, sweeps and the viewer should name.
pub trait Controller {
    /// The law's name ("proposed", "sfssmc", ...), as scenario files write it.
    fn name(&self) -> &str;
    /// The number of joints.
    fn dof(&self) -> usize;
    /// Forgets any internal state.
    fn reset(&mut self) {}
    /// Computes the torque `tau` (N m) at time `t` from `q`, `dq` and the reference. Every
    /// input must have [`Controller::dof`] entries (an error otherwise, see [`check_inputs`]).
    fn compute(
        &mut self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        tau: &mut [f64],
    ) -> Result<(), ControlError>;
    /// The sliding variable of the last `compute` (s of (4), or sigma for SFSSMC), for
    /// recording.
    fn sliding(&self) -> &[f64];
    /// What the sliding variable is called in plots ("s" or "sigma").
    fn sliding_symbol(&self) -> &'static str {
        "s"
    }
    /// The nominal model whose C(q, dq) dq + g(q) at the measured state this law adds to its
    /// torque, for a law that does (SFSSMC); `None` (the default) for the others. A batch of
    /// runs ([`crate::simulate_batch`]) computes those terms for all its runs at once, in
    /// lanes, and gives each run its own through [`Controller::compute_with_bias`].
    fn nominal(&self) -> Option<&Nominal> {
        None
    }
    /// [`Controller::compute`] given `bias`, C(q, dq) dq + g(q) of [`Controller::nominal`] at
    /// this `q` and `dq`, computed elsewhere to the bits the law itself would compute (a law
    /// that takes it checks that it is finite, and computes its own otherwise). The default
    /// ignores it.
    fn compute_with_bias(
        &mut self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        bias: &[f64],
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let _ = bias;
        self.compute(t, q, dq, reference, tau)
    }
}

/// Checks that every input of [`Controller::compute`] has `n` entries: what each law calls
/// first, so that no index in a law can go out of bounds.
pub fn check_inputs(
    controller: &'static str,
    n: usize,
    q: &[f64],
    dq: &[f64],
    reference: &Reference,
    tau: &[f64],
) -> Result<(), ControlError> {
    for (what, found) in [
        ("q", q.len()),
        ("dq", dq.len()),
        ("the reference's q", reference.q.len()),
        ("the reference's dq", reference.dq.len()),
        ("the reference's ddq", reference.ddq.len()),
        ("tau", tau.len()),
    ] {
        if found != n {
            return Err(ControlError::Dimension {
                controller,
                what,
                found,
                expected: n,
            });
        }
    }
    Ok(())
}

/// The check every law ends with: a torque that overflowed (or came out NaN from extreme
/// inputs) is an error that says when and with which sliding variable, never `Ok`.
pub fn check_torque(
    controller: &'static str,
    t: f64,
    tau: &[f64],
    s: &[f64],
) -> Result<(), ControlError> {
    if tau.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::Overflow {
            controller,
            what: "tau",
            t,
            s: s.to_vec(),
        })
    }
}

/// sig^a(x) = sign(x) |x|^a.
#[inline]
pub fn sig(x: f64, a: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.signum() * x.abs().powf(a)
    }
}

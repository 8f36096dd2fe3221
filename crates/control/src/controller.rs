//! The `Controller` trait for sampled tracking controllers.

use crate::trajectory::Reference;

/// Why a controller could not be built or could not compute a torque.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    #[error("controller `{controller}`: gain {gain} = {value}, expected {expected}")]
    Gain {
        controller: String,
        gain: String,
        value: String,
        expected: String,
    },
    #[error(
        "controller `{controller}`: {what} overflowed to a non-finite value at t = {t} s (s = {s:?})"
    )]
    Overflow {
        controller: String,
        what: &'static str,
        t: f64,
        s: Vec<f64>,
    },
    #[error("controller `{controller}` was made for {expected} joints, got {found}")]
    Dimension {
        controller: String,
        found: usize,
        expected: usize,
    },
    #[error("controller `{controller}`: {source}")]
    Model {
        controller: String,
        #[source]
        source: Box<crate::error::ModelError>,
    },
}

impl ControlError {
    /// The error of a model call made by `controller` (the model-based laws).
    pub(crate) fn model(
        controller: &'static str,
    ) -> impl Fn(crate::error::ModelError) -> Self + Copy {
        move |source| ControlError::Model {
            controller: controller.to_string(),
            source: Box::new(source),
        }
    }
}

/// A sampled controller: at each sample it maps the time, the measured joint state and the
/// reference sample to joint torques. It may keep state between samples.
pub trait Controller {
    /// The law's name ("proposed", "sfssmc", ...).
    fn name(&self) -> &str;
    /// The number of joints.
    fn dof(&self) -> usize;
    /// Forgets any internal state.
    fn reset(&mut self) {}
    /// Computes the torque `tau` (N m) at time `t` from `q`, `dq` and the reference.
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

/// Checks that a gain vector has `n` entries, all finite and > 0.
pub(crate) fn positive_gain(
    controller: &str,
    gain: &str,
    v: &[f64],
    n: usize,
) -> Result<(), ControlError> {
    let err = |value: String, expected: String| ControlError::Gain {
        controller: controller.to_string(),
        gain: gain.to_string(),
        value,
        expected,
    };
    if v.len() != n {
        return Err(err(
            format!("{v:?}"),
            format!("{n} entries (one per joint)"),
        ));
    }
    for (i, &x) in v.iter().enumerate() {
        if !(x.is_finite() && x > 0.0) {
            return Err(err(format!("{x} (entry {i})"), "a finite value > 0".into()));
        }
    }
    Ok(())
}

pub(crate) fn positive_scalar(controller: &str, gain: &str, x: f64) -> Result<(), ControlError> {
    positive_gain(controller, gain, &[x], 1)
}

pub(crate) fn check_dof(
    controller: &str,
    expected: usize,
    found: usize,
) -> Result<(), ControlError> {
    if found == expected {
        Ok(())
    } else {
        Err(ControlError::Dimension {
            controller: controller.to_string(),
            found,
            expected,
        })
    }
}

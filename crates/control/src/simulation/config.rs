//! How a run is set up: what it tracks ([`TrackingTask`]), its settings ([`SimulationConfig`])
//! and their limits.

use super::run::SimulationError;
use crate::perturbation::Perturbation;
use crate::trajectory::Trajectory;

/// Bounded measurement noise: q and dq are read with uniform noise in [-q, q] and [-dq, dq],
/// drawn from `seed` and the sample index (reproducible).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MeasurementNoise {
    /// Bound of the position noise, rad.
    pub q: f64,
    /// Bound of the velocity noise, rad/s.
    pub dq: f64,
    /// The seed of the noise sequence.
    pub seed: u64,
}

/// What a run tracks: the reference, the perturbation and the initial state at `t0`.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingTask {
    /// The desired trajectory q_d(t).
    pub trajectory: Trajectory,
    /// The external perturbation tau_p(t).
    pub perturbation: Perturbation,
    /// q(t0), rad.
    pub q0: Vec<f64>,
    /// dq(t0), rad/s.
    pub dq0: Vec<f64>,
}

/// The `record_every` of [`SimulationConfig::record_metrics_only`]: beyond any run's samples.
const METRICS_ONLY: usize = usize::MAX / 2;

/// The number of samples between recorded ones that a run keeps by default
/// ([`SimulationConfig::tail_samples`]).
pub const DEFAULT_TAIL_SAMPLES: usize = 200;

/// The largest |q| (rad or m) a run may reach: beyond it the squares the error metrics sum
/// would overflow (a bounded torque, a sign law's, can leave an absurd start there without any
/// speed limit tripping), so the run counts as diverged.
pub const MAX_POSITION: f64 = 1e100;

/// How to run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationConfig {
    /// Start time, s.
    pub t0: f64,
    /// Length of the run, s.
    pub duration: f64,
    /// Control sampling period, s (the torque is held over it).
    pub control_period: f64,
    /// Record every k-th control sample (1 = all).
    pub record_every: usize,
    /// How many of the latest samples between recorded ones a run keeps (at most
    /// `record_every - 1`), so that a run that stops early shows its last ones sample by sample
    /// ([`DEFAULT_TAIL_SAMPLES`] by default; 0 when nothing but the metrics is wanted, as
    /// [`SimulationConfig::record_metrics_only`] sets it for a sweep: a batch of eight runs'
    /// rings of 200 samples made a batched sweep 7 % slower).
    pub tail_samples: usize,
    /// Clamp the torque to +-these (N m, per joint), e.g. the URDF's rated effort.
    pub saturation: Option<Vec<f64>>,
    /// Noise added to the measured q and dq.
    pub measurement_noise: Option<MeasurementNoise>,
    /// A joint speed beyond this (rad/s) ends the run as diverged.
    pub max_speed: f64,
    /// The time after which the steady-state error is measured, s.
    pub transient_end: f64,
    /// The band of ||s|| for the reaching time.
    pub reach_band: f64,
}

impl Default for SimulationConfig {
    /// One second from t = 0 at 1 kHz, every sample recorded, no saturation and no noise,
    /// divergence beyond 50 rad/s, the steady-state error over the whole run, a reaching band
    /// of 0.5 (rad/s for s).
    fn default() -> Self {
        Self {
            t0: 0.0,
            duration: 1.0,
            control_period: 1e-3,
            record_every: 1,
            tail_samples: DEFAULT_TAIL_SAMPLES,
            saturation: None,
            measurement_noise: None,
            max_speed: 50.0,
            transient_end: 0.0,
            reach_band: 0.5,
        }
    }
}

/// The most control samples one run may take (10^12: at 50 us that is 579 days of
/// simulated time): a bound on the loop that follows from validated settings. Studies refuse far
/// smaller runs unless asked (see the study layer's work estimate).
pub const MAX_CONTROL_SAMPLES: f64 = 1e12;

/// The most samples a run reserves memory for up front; a longer recording grows as it goes.
pub(crate) const RESERVED_SAMPLES: usize = 1 << 16;

impl SimulationConfig {
    /// Settings for a run of which only the metrics are wanted (a sweep, the sampling study):
    /// no sample recorded after the first, and no tail of samples kept.
    pub fn record_metrics_only(&mut self) {
        self.record_every = METRICS_ONLY;
        self.tail_samples = 0;
    }

    /// Whether the run records its series beyond the first sample (not
    /// [`SimulationConfig::record_metrics_only`]).
    pub fn records_series(&self) -> bool {
        self.record_every < METRICS_ONLY
    }

    /// The number of control samples of a run: duration / control period, rounded.
    pub fn control_samples(&self) -> f64 {
        (self.duration / self.control_period).round()
    }

    /// The number of recorded samples of a complete run.
    pub fn recorded_samples(&self) -> f64 {
        (self.control_samples() / self.record_every.max(1) as f64).floor() + 1.0
    }

    pub(crate) fn validate(&self) -> Result<(), SimulationError> {
        let bad = |field, value: f64, expected| SimulationError::Config {
            field,
            value: value.to_string(),
            expected,
        };
        if !self.t0.is_finite() {
            return Err(bad("t0", self.t0, "a finite time"));
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(bad("duration", self.duration, "a finite value > 0 s"));
        }
        if !(self.control_period.is_finite() && self.control_period > 0.0)
            || self.control_period > self.duration
        {
            return Err(bad(
                "control_period",
                self.control_period,
                "a value > 0 s and <= the duration",
            ));
        }
        if !(self.control_samples() <= MAX_CONTROL_SAMPLES) {
            return Err(bad(
                "control_period",
                self.control_period,
                "a period that makes at most 10^12 control samples over the duration",
            ));
        }
        if self.record_every == 0 {
            return Err(bad("record_every", 0.0, "an integer >= 1"));
        }
        if !(self.max_speed > 0.0) {
            return Err(bad("max_speed", self.max_speed, "a value > 0 rad/s"));
        }
        if !(self.reach_band > 0.0 && self.reach_band.is_finite()) {
            return Err(bad("reach_band", self.reach_band, "a finite value > 0"));
        }
        Ok(())
    }
}

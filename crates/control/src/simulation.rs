//! The simulation loop: a sampled controller on a plant, with the torque held between samples.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::controller::{ControlError, Controller};
use crate::event::{Event, EventKind};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::perturbation::{Perturbation, PerturbationSampler};
use crate::plant::{Plant, PlantError};
use crate::random::uniform_pm1;
use crate::recording::{Recording, SampleRef, Tail};
use crate::trajectory::{Reference, Trajectory, TrajectorySampler};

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

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimulationError {
    /// A joint speed beyond the bound, or a non-finite position.
    #[error("the run diverged at t = {t:.6} s: {reason} (q = {q:?} rad, dq = {dq:?} rad/s)")]
    Diverged {
        /// Simulated time, s.
        t: f64,
        /// What happened.
        reason: String,
        /// Joint positions at the time, rad.
        q: Vec<f64>,
        /// Joint velocities at the time, rad/s.
        dq: Vec<f64>,
    },
    /// The caller asked the run to stop (for example on Ctrl-C), at this sample.
    #[error("the run was interrupted at t = {t:.6} s")]
    Interrupted {
        /// Simulated time, s.
        t: f64,
    },
    /// A setting out of range.
    #[error("bad simulation setting {field} = {value}: expected {expected}")]
    Config {
        /// The setting.
        field: &'static str,
        /// The offending value.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// Controller, plant and task of different joint counts.
    #[error(
        "the controller has {controller} joints, the plant {plant}, the trajectory {trajectory}, the initial state {initial}"
    )]
    Dimension {
        /// The controller's joint count.
        controller: usize,
        /// The plant's joint count.
        plant: usize,
        /// The trajectory's joint count.
        trajectory: usize,
        /// The initial state's length.
        initial: usize,
    },
    /// The controller failed.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The plant failed.
    #[error(transparent)]
    Plant(#[from] PlantError),
}

/// The index of the entry of largest magnitude (a non-finite one first).
fn worst_entry(values: &[f64]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite()).or_else(|| {
        values
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map(|(i, _)| i)
    })
}

impl SimulationError {
    /// The joint that went first, for a run that diverged: the one with a non-finite position
    /// or velocity, else the fastest (for an overflowing controller, the one whose sliding
    /// variable is largest).
    pub fn joint(&self) -> Option<usize> {
        match self {
            SimulationError::Diverged { q, dq, .. }
            | SimulationError::Plant(PlantError::NonFinite { q, dq, .. }) => q
                .iter()
                .position(|v| !v.is_finite())
                .or_else(|| worst_entry(dq)),
            SimulationError::Control(ControlError::Overflow { s, .. }) => worst_entry(s),
            SimulationError::Control(ControlError::Funnel { joint, .. }) => Some(*joint),
            _ => None,
        }
    }

    /// The time of divergence, if the run diverged.
    pub fn diverged_at(&self) -> Option<f64> {
        match self {
            SimulationError::Diverged { t, .. } => Some(*t),
            SimulationError::Plant(PlantError::NonFinite { t, .. }) => Some(*t),
            SimulationError::Control(
                ControlError::Overflow { t, .. } | ControlError::Funnel { t, .. },
            ) => Some(*t),
            _ => None,
        }
    }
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
const RESERVED_SAMPLES: usize = 1 << 16;

impl SimulationConfig {
    /// Settings for a run of which only the metrics are wanted (a sweep, the sampling study):
    /// no sample recorded after the first, and no tail of samples kept.
    pub fn record_metrics_only(&mut self) {
        self.record_every = usize::MAX / 2;
        self.tail_samples = 0;
    }

    /// The number of control samples of a run: duration / control period, rounded.
    pub fn control_samples(&self) -> f64 {
        (self.duration / self.control_period).round()
    }

    /// The number of recorded samples of a complete run.
    pub fn recorded_samples(&self) -> f64 {
        (self.control_samples() / self.record_every.max(1) as f64).floor() + 1.0
    }

    fn validate(&self) -> Result<(), SimulationError> {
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

/// One run of a controller on a plant: what was recorded, what happened, the metrics over the
/// samples run, and why it stopped early, if it did.
#[derive(Debug)]
pub struct Run {
    /// The controller's name.
    pub controller: String,
    /// What the controller's sliding variable is called ("s" or "sigma").
    pub sliding_symbol: &'static str,
    /// The plant's name.
    pub plant: String,
    /// The recorded time series, up to the stop.
    pub recording: Recording,
    /// What happened, in time order.
    pub events: Vec<Event>,
    /// The metrics over every control sample run (all of them for a complete run).
    pub metrics: Metrics,
    /// Why the run stopped before its end (a divergence, an overflow, a plant failure), or
    /// `None` for a complete run.
    pub stop: Option<SimulationError>,
    /// Wall-clock time of the loop, s.
    pub wall_s: f64,
}

impl Run {
    /// Whether the run went to its end.
    pub fn is_complete(&self) -> bool {
        self.stop.is_none()
    }

    /// The run if it went to its end, or why it stopped.
    pub fn completed(self) -> Result<Run, SimulationError> {
        match self.stop {
            None => Ok(self),
            Some(e) => Err(e),
        }
    }
}

/// Runs `controller` on `plant` from the task's initial state at `config.t0`, tracking its
/// trajectory under its perturbation, keeping what was recorded when the run stops early.
///
/// Each control period: sample the reference at t_k, measure (with optional noise), compute
/// tau_k, saturate (optional), and let the plant integrate over the period with tau_k and
/// tau_p(t_k) held. The metrics are taken at every sample; the recording at every
/// `record_every`-th. A non-finite state, a speed beyond `max_speed`, a position beyond
/// [`MAX_POSITION`], or a non-finite torque ends
/// the run with an error that says when and in what state.
/// Bad settings, mismatched dimensions or a bad initial state are errors before the run
/// starts; a stop during the run is [`Run::stop`].
///
/// The run stops at the next control sample once `interrupt` is set (from a signal handler or
/// another thread; pass `&AtomicBool::new(false)` for none): it ends with
/// [`SimulationError::Interrupted`] as its [`Run::stop`], and keeps what it recorded.
pub fn simulate(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    task: &TrackingTask,
    config: &SimulationConfig,
    interrupt: &AtomicBool,
) -> Result<Run, SimulationError> {
    let mut run = RunState::new(plant.dof(), controller, task, config)?;
    plant.set_state(config.t0, &task.q0, &task.dq0)?;
    // A law on the plant's own model, measuring the state itself, takes its C dq + g from the
    // terms the plant's next step computes anyway (the same bits: see `Plant::prepare_bias`).
    let share_bias = config.measurement_noise.is_none()
        && controller
            .nominal()
            .is_some_and(|nominal| plant.shares_bias_with(nominal));
    let mut bias = vec![0.0; plant.dof()];
    let mut run_loop = || -> Result<(), SimulationError> {
        for k in 0..run.steps {
            run.measure(k, plant.q(), plant.dq(), interrupt)?;
            let given = (share_bias && plant.prepare_bias(&mut bias)).then_some(&bias[..]);
            run.sample_reference(k);
            run.act(k, controller, plant.q(), plant.dq(), None, given)?;
            plant.step(&run.tau, &run.tau_p, config.control_period)?;
        }
        Ok(())
    };
    let stopped = run_loop().err();
    Ok(run.finish(
        stopped,
        controller,
        plant.name(),
        plant.time(),
        plant.q(),
        plant.dq(),
    ))
}

/// One run between its start and its end, apart from its plant: what [`simulate`] does at each
/// control sample before the plant integrates the period, and what it makes of a run that ends.
/// The batched loop ([`crate::simulate_batch`]) drives one of these per lane, so that a run in a
/// batch computes exactly what it computes alone.
pub(crate) struct RunState<'a> {
    task: &'a TrackingTask,
    config: &'a SimulationConfig,
    n: usize,
    /// Control samples of the complete run.
    pub(crate) steps: usize,
    start: Instant,
    recording: Recording,
    metrics: MetricsAccumulator,
    events: Vec<Event>,
    reference: Reference,
    sampler: TrajectorySampler<'a>,
    perturbation: PerturbationSampler<'a>,
    /// The torque computed at the last sample, held over its period, N m.
    pub(crate) tau: Vec<f64>,
    /// The perturbation at the last sample, N m.
    pub(crate) tau_p: Vec<f64>,
    q_meas: Vec<f64>,
    dq_meas: Vec<f64>,
    e: Vec<f64>,
    saturated_once: Vec<bool>,
    tail: Tail,
}

/// What a run's controller measures of the state (q, dq): the noisy copies `q_meas` and
/// `dq_meas` that [`RunState::measure`] wrote when the run has measurement noise, else the
/// state itself. (Over the fields, so that [`RunState::act`] can hold it while it writes the
/// torque.)
fn measured_state<'s>(
    config: &SimulationConfig,
    q_meas: &'s [f64],
    dq_meas: &'s [f64],
    q: &'s [f64],
    dq: &'s [f64],
) -> (&'s [f64], &'s [f64]) {
    match &config.measurement_noise {
        Some(_) => (q_meas, dq_meas),
        None => (q, dq),
    }
}

impl<'a> RunState<'a> {
    /// Checks the settings and dimensions (a plant of `n` joints) and resets the controller:
    /// the run's state before its first sample. The caller sets the plant's initial state.
    pub(crate) fn new(
        n: usize,
        controller: &mut dyn Controller,
        task: &'a TrackingTask,
        config: &'a SimulationConfig,
    ) -> Result<Self, SimulationError> {
        config.validate()?;
        let TrackingTask {
            trajectory,
            perturbation,
            q0,
            dq0,
        } = task;
        if controller.dof() != n || trajectory.dof() != n || q0.len() != n || dq0.len() != n {
            return Err(SimulationError::Dimension {
                controller: controller.dof(),
                plant: n,
                trajectory: trajectory.dof(),
                initial: q0.len().max(dq0.len()),
            });
        }
        let start = Instant::now();
        controller.reset();
        let steps = (config.duration / config.control_period).round() as usize;
        let recording = Recording::new(n, (steps / config.record_every + 1).min(RESERVED_SAMPLES));
        let metrics = MetricsAccumulator::new(n, config.transient_end, config.reach_band);
        let mut events = Vec::new();
        if let Some(t_on) = perturbation.first_start()
            && t_on > config.t0
            && t_on < config.t0 + config.duration
        {
            events.push(Event {
                t: t_on,
                kind: EventKind::PerturbationOn,
            });
        }
        Ok(Self {
            task,
            config,
            n,
            steps,
            start,
            recording,
            metrics,
            events,
            reference: Reference::zeros(n),
            sampler: task.trajectory.sampler(),
            perturbation: task.perturbation.sampler(),
            tau: vec![0.0; n],
            tau_p: vec![0.0; n],
            q_meas: vec![0.0; n],
            dq_meas: vec![0.0; n],
            e: vec![0.0; n],
            saturated_once: vec![false; n],
            // The samples between recorded ones, shown if the run stops early.
            tail: Tail::new(n, (config.record_every - 1).min(config.tail_samples)),
        })
    }

    /// The first part of control sample `k` with the plant in state (q, dq): the interrupt, the
    /// state's checks and the measurement (with optional noise), which [`RunState::measured`]
    /// then gives. The caller then computes the torque and the rest ([`RunState::act`]) and
    /// integrates the period.
    #[inline]
    pub(crate) fn measure(
        &mut self,
        k: usize,
        q: &[f64],
        dq: &[f64],
        interrupt: &AtomicBool,
    ) -> Result<(), SimulationError> {
        let (n, config) = (self.n, self.config);
        let t = config.t0 + k as f64 * config.control_period;
        if interrupt.load(Ordering::Relaxed) {
            return Err(SimulationError::Interrupted { t });
        }
        if let Some(i) =
            (0..n).find(|&i| !(dq[i].abs() <= config.max_speed) || !(q[i].abs() <= MAX_POSITION))
        {
            let reason = if q[i].abs() <= MAX_POSITION {
                format!(
                    "joint {} speed {:.3e} rad/s exceeds the bound {} rad/s",
                    i + 1,
                    dq[i],
                    config.max_speed
                )
            } else {
                format!(
                    "joint {} position {:.3e} is beyond {MAX_POSITION:e} (rad or m), where the \
                     run's error metrics would overflow",
                    i + 1,
                    q[i]
                )
            };
            return Err(SimulationError::Diverged {
                t,
                reason,
                q: q.to_vec(),
                dq: dq.to_vec(),
            });
        }
        if let Some(noise_cfg) = &config.measurement_noise {
            self.q_meas.copy_from_slice(q);
            self.dq_meas.copy_from_slice(dq);
            for i in 0..n {
                self.q_meas[i] += noise_cfg.q * uniform_pm1(noise_cfg.seed, k as u64, 2 * i as u64);
                self.dq_meas[i] +=
                    noise_cfg.dq * uniform_pm1(noise_cfg.seed, k as u64, 2 * i as u64 + 1);
            }
        }
        Ok(())
    }

    /// What the controller measures of the state (q, dq) at the last [`RunState::measure`]:
    /// the state itself without noise.
    pub(crate) fn measured<'s>(&'s self, q: &'s [f64], dq: &'s [f64]) -> (&'s [f64], &'s [f64]) {
        measured_state(self.config, &self.q_meas, &self.dq_meas, q, dq)
    }

    /// Samples the run's own reference at control sample `k`, which [`RunState::act`] then
    /// reads unless it is given one to share.
    #[inline]
    pub(crate) fn sample_reference(&mut self, k: usize) {
        let (t0, period) = (self.config.t0, self.config.control_period);
        self.sampler.sample_at(k, t0, period, &mut self.reference);
    }

    /// The rest of control sample `k` after [`RunState::measure`] and
    /// [`RunState::sample_reference`] in the same state (q, dq): the torque (from the run's
    /// reference or `shared`; given `bias`, the nominal terms C(q, dq) dq + g(q) at the
    /// measured state when they were computed elsewhere, [`Controller::compute_with_bias`]),
    /// saturation, perturbation, metrics and recording.
    #[inline]
    pub(crate) fn act(
        &mut self,
        k: usize,
        controller: &mut dyn Controller,
        q: &[f64],
        dq: &[f64],
        shared: Option<&Reference>,
        bias: Option<&[f64]>,
    ) -> Result<(), SimulationError> {
        let (n, config) = (self.n, self.config);
        let t = config.t0 + k as f64 * config.control_period;
        // A shared reference is read where it is (not copied: a run that shares it never
        // publishes its own, and `finish` samples the reference again).
        let reference = shared.unwrap_or(&self.reference);
        let (q_meas, dq_meas) = measured_state(config, &self.q_meas, &self.dq_meas, q, dq);
        match bias {
            Some(bias) => {
                controller.compute_with_bias(t, q_meas, dq_meas, reference, bias, &mut self.tau)?
            }
            None => controller.compute(t, q_meas, dq_meas, reference, &mut self.tau)?,
        }
        if let Some(limit) = &config.saturation {
            for i in 0..n {
                if self.tau[i].abs() > limit[i] {
                    self.tau[i] = self.tau[i].clamp(-limit[i], limit[i]);
                    if !self.saturated_once[i] {
                        self.saturated_once[i] = true;
                        self.events.push(Event {
                            t,
                            kind: EventKind::Saturated {
                                joint: i,
                                limit: limit[i],
                            },
                        });
                    }
                }
            }
        }
        self.perturbation
            .sample_at(k, config.t0, config.control_period, &mut self.tau_p);
        for i in 0..n {
            self.e[i] = q[i] - reference.q[i];
        }
        let s = controller.sliding();
        self.metrics.add(t, &self.e, s, &self.tau);
        let sample = SampleRef {
            t,
            q,
            dq,
            q_d: &reference.q,
            dq_d: &reference.dq,
            s,
            tau: &self.tau,
            tau_p: &self.tau_p,
        };
        if k.is_multiple_of(config.record_every) {
            self.recording.push(sample);
            self.tail.clear();
        } else {
            self.tail.push(k, q, dq, s, &self.tau);
        }
        Ok(())
    }

    /// The reference this run sampled last (not one it was given to share).
    pub(crate) fn reference(&self) -> &Reference {
        &self.reference
    }

    /// Whether `other` samples the same reference at the same times.
    pub(crate) fn same_reference_times(&self, other: &RunState<'_>) -> bool {
        self.config.t0.to_bits() == other.config.t0.to_bits()
            && self.config.control_period.to_bits() == other.config.control_period.to_bits()
            && self.task.trajectory == other.task.trajectory
    }

    /// The run, ended at plant time `t_stop` in state (q, dq), complete when `stopped` is
    /// `None`.
    pub(crate) fn finish(
        mut self,
        stopped: Option<SimulationError>,
        controller: &dyn Controller,
        plant: &str,
        t_stop: f64,
        q: &[f64],
        dq: &[f64],
    ) -> Run {
        let (n, config) = (self.n, self.config);
        let metrics = self.metrics.finish(config.duration);
        let mut recording = self.recording;
        if stopped.is_some() {
            // A run that stops early shows its last control samples (the reference and
            // perturbation of each computed again from its index, the same bits as at the
            // sample), and the state it stopped in.
            let (t0, period) = (config.t0, config.control_period);
            let mut tau_p = vec![0.0; n];
            for kept in self.tail.kept() {
                self.sampler
                    .sample_at(kept.k, t0, period, &mut self.reference);
                self.perturbation.sample_at(kept.k, t0, period, &mut tau_p);
                recording.push(SampleRef {
                    t: t0 + kept.k as f64 * period,
                    q: kept.q,
                    dq: kept.dq,
                    q_d: &self.reference.q,
                    dq_d: &self.reference.dq,
                    s: kept.s,
                    tau: kept.tau,
                    tau_p: &tau_p,
                });
            }
            if recording.t.last().is_none_or(|&t| t < t_stop) {
                self.sampler.sample(t_stop, &mut self.reference);
                recording.push(SampleRef {
                    t: t_stop,
                    q,
                    dq,
                    q_d: &self.reference.q,
                    dq_d: &self.reference.dq,
                    s: controller.sliding(),
                    tau: &self.tau,
                    tau_p: &self.tau_p,
                });
            }
        }
        let mut events = self.events;
        if let Some(stop) = &stopped {
            events.push(Event {
                t: stop.diverged_at().unwrap_or(t_stop),
                kind: EventKind::Stopped {
                    reason: stop.to_string(),
                },
            });
        }
        if let (None, Some(t)) = (&stopped, metrics.reach_time_s) {
            events.push(Event {
                t,
                kind: EventKind::Reached {
                    symbol: controller.sliding_symbol(),
                    band: config.reach_band,
                },
            });
        }
        events.sort_by(|a, b| a.t.total_cmp(&b.t));
        Run {
            controller: controller.name().to_string(),
            sliding_symbol: controller.sliding_symbol(),
            plant: plant.to_string(),
            recording,
            events,
            metrics,
            stop: stopped,
            wall_s: self.start.elapsed().as_secs_f64(),
        }
    }
}

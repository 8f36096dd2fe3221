//! One run's state between samples ([`RunState`]): what a run alone and a lane of a batch
//! both do at each control sample, so that they compute the same.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::config::{MAX_POSITION, RESERVED_SAMPLES, SimulationConfig, TrackingTask};
use super::run::{Run, SimulationError};
use crate::controller::Controller;
use crate::event::{Event, EventKind};
use crate::metrics::MetricsAccumulator;
use crate::perturbation::PerturbationSampler;
use crate::random::uniform_pm1;
use crate::recording::{Envelope, Recording, SampleRef, Tail};
use crate::trajectory::{Reference, TrajectorySampler};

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
    /// The torque's band between recorded samples; `None` when every sample is recorded or
    /// only the metrics are (nothing to spread over).
    envelope: Option<Envelope>,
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
            envelope: (config.record_every > 1 && config.records_series())
                .then(|| Envelope::new(n)),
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
        if let Some(envelope) = &mut self.envelope {
            envelope.add(&self.tau, s, &self.e);
        }
        if k.is_multiple_of(config.record_every) {
            self.recording.push(sample, self.envelope.as_ref());
            if let Some(envelope) = &mut self.envelope {
                envelope.clear();
            }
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
        // A run whose errors or torques overflow f64 in its metrics (a torque of 1e160 squares
        // to infinity) while every state stayed finite has no figure to report: it counts as
        // diverged, with the first metric that overflowed, never as complete.
        let stopped = stopped.or_else(|| {
            let (name, joint) = metrics.first_non_finite()?;
            Some(SimulationError::Diverged {
                t: t_stop,
                reason: format!(
                    "its {name} on joint {} is not finite (the errors or torques overflowed f64)",
                    joint + 1
                ),
                q: q.to_vec(),
                dq: dq.to_vec(),
            })
        });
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
                recording.push(
                    SampleRef {
                        t: t0 + kept.k as f64 * period,
                        q: kept.q,
                        dq: kept.dq,
                        q_d: &self.reference.q,
                        dq_d: &self.reference.dq,
                        s: kept.s,
                        tau: kept.tau,
                        tau_p: &tau_p,
                    },
                    None,
                );
            }
            if recording.t.last().is_none_or(|&t| t < t_stop) {
                self.sampler.sample(t_stop, &mut self.reference);
                recording.push(
                    SampleRef {
                        t: t_stop,
                        q,
                        dq,
                        q_d: &self.reference.q,
                        dq_d: &self.reference.dq,
                        s: controller.sliding(),
                        tau: &self.tau,
                        tau_p: &self.tau_p,
                    },
                    None,
                );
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

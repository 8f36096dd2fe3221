//! The simulation loop: a sampled controller on a plant, with the torque held between samples.

use std::time::Instant;

use crate::controller::{ControlError, Controller};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::perturbation::Perturbation;
use crate::plant::{Plant, PlantError};
use crate::random::uniform_pm1;
use crate::trajectory::{Reference, Trajectory};

/// Bounded measurement noise: q and dq are read with uniform noise in [-q, q] and [-dq, dq],
/// drawn from `seed` and the sample index (reproducible).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MeasurementNoise {
    pub q: f64,
    pub dq: f64,
    pub seed: u64,
}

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
    /// Clamp the torque to +-these (N m, per joint), e.g. the URDF's rated effort.
    pub saturation: Option<Vec<f64>>,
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
pub enum SimulationError {
    #[error("the run diverged at t = {t:.6} s: {reason} (q = {q:?} rad, dq = {dq:?} rad/s)")]
    Diverged {
        t: f64,
        reason: String,
        q: Vec<f64>,
        dq: Vec<f64>,
    },
    #[error("bad simulation setting {field} = {value}: expected {expected}")]
    Config {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    #[error(
        "the controller has {controller} joints, the plant {plant}, the trajectory {trajectory}"
    )]
    Dimension {
        controller: usize,
        plant: usize,
        trajectory: usize,
    },
    #[error(transparent)]
    Control(#[from] ControlError),
    #[error(transparent)]
    Plant(#[from] PlantError),
}

impl SimulationError {
    /// The time of divergence, if the run diverged.
    pub fn diverged_at(&self) -> Option<f64> {
        match self {
            SimulationError::Diverged { t, .. } => Some(*t),
            SimulationError::Plant(PlantError::NonFinite { t, .. }) => Some(*t),
            SimulationError::Control(ControlError::Overflow { t, .. }) => Some(*t),
            _ => None,
        }
    }
}

/// What happened during a run, for the text log of a viewer.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Event {
    pub t: f64,
    pub message: String,
}

/// Columnar time series of a run: each per-joint series is row-major, `n` values per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    pub n: usize,
    pub t: Vec<f64>,
    pub q: Vec<f64>,
    pub dq: Vec<f64>,
    pub q_d: Vec<f64>,
    pub dq_d: Vec<f64>,
    pub e: Vec<f64>,
    pub de: Vec<f64>,
    /// s of (4), or sigma for SFSSMC.
    pub s: Vec<f64>,
    /// The applied (possibly saturated) torque.
    pub tau: Vec<f64>,
    pub tau_p: Vec<f64>,
}

impl Recording {
    fn new(n: usize, capacity: usize) -> Self {
        let series = || Vec::with_capacity(capacity * n);
        Self {
            n,
            t: Vec::with_capacity(capacity),
            q: series(),
            dq: series(),
            q_d: series(),
            dq_d: series(),
            e: series(),
            de: series(),
            s: series(),
            tau: series(),
            tau_p: series(),
        }
    }

    /// The number of recorded samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Joint `i` of a row-major series.
    pub fn joint<'a>(&self, series: &'a [f64], i: usize) -> impl Iterator<Item = f64> + 'a {
        let n = self.n;
        series.iter().skip(i).step_by(n).copied()
    }
}

/// The outcome of a completed run.
#[derive(Clone, Debug)]
pub struct SimulationResult {
    pub controller: String,
    pub sliding_symbol: &'static str,
    pub plant: String,
    pub recording: Recording,
    pub metrics: Metrics,
    pub events: Vec<Event>,
    /// Wall-clock time of the loop, s.
    pub wall_s: f64,
}

impl SimulationConfig {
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

/// A run that may have stopped early: what was recorded up to the stop, and how it ended.
#[derive(Debug)]
pub struct Run {
    pub controller: String,
    pub sliding_symbol: &'static str,
    pub plant: String,
    pub recording: Recording,
    pub events: Vec<Event>,
    pub wall_s: f64,
    /// The metrics of a completed run, or why it stopped (divergence, overflow, ...).
    pub outcome: Result<Metrics, SimulationError>,
}

/// Runs `controller` on `plant` from the initial state (`q0`, `dq0`) at `config.t0`, tracking
/// `trajectory` under `perturbation`. See [`simulate_run`]; a run that stops early is an
/// error here.
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    perturbation: &Perturbation,
    q0: &[f64],
    dq0: &[f64],
    config: &SimulationConfig,
) -> Result<SimulationResult, SimulationError> {
    simulate_run(plant, controller, trajectory, perturbation, q0, dq0, config)?.into_result()
}

impl Run {
    /// The completed run's result, or why it stopped.
    pub fn into_result(self) -> Result<SimulationResult, SimulationError> {
        let metrics = self.outcome?;
        Ok(SimulationResult {
            controller: self.controller,
            sliding_symbol: self.sliding_symbol,
            plant: self.plant,
            recording: self.recording,
            metrics,
            events: self.events,
            wall_s: self.wall_s,
        })
    }
}

/// Runs `controller` on `plant` from the initial state (`q0`, `dq0`) at `config.t0`, tracking
/// `trajectory` under `perturbation`, keeping what was recorded when the run stops early.
///
/// Each control period: sample the reference at t_k, measure (with optional noise), compute
/// tau_k, saturate (optional), and let the plant integrate over the period with tau_k and
/// tau_p(t_k) held. The metrics are taken at every sample; the recording at every
/// `record_every`-th. A non-finite state, a speed beyond `max_speed`, or a non-finite torque ends
/// the run with an error that says when and in what state.
/// Bad settings, mismatched dimensions or a bad initial state are errors before the run starts.
#[allow(clippy::too_many_arguments)]
pub fn simulate_run(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    perturbation: &Perturbation,
    q0: &[f64],
    dq0: &[f64],
    config: &SimulationConfig,
) -> Result<Run, SimulationError> {
    config.validate()?;
    let n = plant.dof();
    if controller.dof() != n || trajectory.dof() != n {
        return Err(SimulationError::Dimension {
            controller: controller.dof(),
            plant: n,
            trajectory: trajectory.dof(),
        });
    }
    let start = Instant::now();
    controller.reset();
    plant.set_state(config.t0, q0, dq0)?;
    let steps = (config.duration / config.control_period).round() as usize;
    let mut recording = Recording::new(n, steps / config.record_every + 1);
    let mut metrics = MetricsAccumulator::new(n, config.transient_end, config.reach_band);
    let mut events = Vec::new();
    if let Some(t_on) = perturbation.first_start()
        && t_on > config.t0
        && t_on < config.t0 + config.duration
    {
        events.push(Event {
            t: t_on,
            message: format!("perturbation switched on at t = {t_on:.3} s"),
        });
    }
    let mut reference = Reference::zeros(n);
    let mut tau = vec![0.0; n];
    let mut tau_p = vec![0.0; n];
    let mut q_meas = vec![0.0; n];
    let mut dq_meas = vec![0.0; n];
    let mut e = vec![0.0; n];
    let mut saturated_once = vec![false; n];
    let mut run_loop = || -> Result<(), SimulationError> {
        for k in 0..steps {
            let t = config.t0 + k as f64 * config.control_period;
            let (q, dq) = (plant.q(), plant.dq());
            if let Some(i) =
                (0..n).find(|&i| !(dq[i].abs() <= config.max_speed) || !q[i].is_finite())
            {
                return Err(SimulationError::Diverged {
                    t,
                    reason: format!(
                        "joint {i} speed {:.3e} rad/s exceeds the bound {} rad/s",
                        dq[i], config.max_speed
                    ),
                    q: q.to_vec(),
                    dq: dq.to_vec(),
                });
            }
            trajectory.sample(t, &mut reference);
            q_meas.copy_from_slice(q);
            dq_meas.copy_from_slice(dq);
            if let Some(noise_cfg) = &config.measurement_noise {
                for i in 0..n {
                    q_meas[i] += noise_cfg.q * uniform_pm1(noise_cfg.seed, k as u64, 2 * i as u64);
                    dq_meas[i] +=
                        noise_cfg.dq * uniform_pm1(noise_cfg.seed, k as u64, 2 * i as u64 + 1);
                }
            }
            controller.compute(t, &q_meas, &dq_meas, &reference, &mut tau)?;
            if let Some(limit) = &config.saturation {
                for i in 0..n {
                    if tau[i].abs() > limit[i] {
                        tau[i] = tau[i].clamp(-limit[i], limit[i]);
                        if !saturated_once[i] {
                            saturated_once[i] = true;
                            events.push(Event {
                                t,
                                message: format!(
                                    "joint {i} torque saturated at +-{} N m",
                                    limit[i]
                                ),
                            });
                        }
                    }
                }
            }
            perturbation.sample(t, &mut tau_p);
            let (q, dq) = (plant.q(), plant.dq());
            for i in 0..n {
                e[i] = q[i] - reference.q[i];
            }
            let s = controller.sliding();
            metrics.add(t, &e, s, &tau);
            if k % config.record_every == 0 {
                recording.t.push(t);
                recording.q.extend_from_slice(q);
                recording.dq.extend_from_slice(dq);
                recording.q_d.extend_from_slice(&reference.q);
                recording.dq_d.extend_from_slice(&reference.dq);
                recording.e.extend_from_slice(&e);
                recording
                    .de
                    .extend(dq.iter().zip(&reference.dq).map(|(a, b)| a - b));
                recording.s.extend_from_slice(s);
                recording.tau.extend_from_slice(&tau);
                recording.tau_p.extend_from_slice(&tau_p);
            }
            plant.step(&tau, &tau_p, config.control_period)?;
        }
        Ok(())
    };
    let stopped = run_loop().err();
    let metrics = metrics.finish(config.duration);
    if let Some(stop) = &stopped {
        events.push(Event {
            t: stop.diverged_at().unwrap_or(f64::NAN),
            message: format!("run stopped: {stop}"),
        });
    }
    if let (None, Some(t)) = (&stopped, metrics.reach_time_s) {
        events.push(Event {
            t,
            message: format!(
                "||{}|| entered the band {} and stayed in it from t = {t:.4} s",
                controller.sliding_symbol(),
                config.reach_band
            ),
        });
    }
    events.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok(Run {
        controller: controller.name().to_string(),
        sliding_symbol: controller.sliding_symbol(),
        plant: plant.name().to_string(),
        recording,
        events,
        wall_s: start.elapsed().as_secs_f64(),
        outcome: match stopped {
            None => Ok(metrics),
            Some(e) => Err(e),
        },
    })
}

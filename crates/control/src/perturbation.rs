//! External perturbation torques tau_p(t) of the paper's model (1) (Assumption 3.1: bounded).

use crate::grid_waves::GridWaves;
use crate::random::{signed_unit, splitmix64};

/// One component of a perturbation; a [`Perturbation`] sums them. In a scenario file, a
/// `[[perturbation]]` table with `kind = "sinusoid" | "step" | "noise"` and the variant's fields.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PerturbationTerm {
    /// tau_p,i(t) = a_i sin(w_i t + phi_i) for t >= start, zero before (the paper's Fig. 3).
    Sinusoid {
        /// Switch-on time, s.
        start: f64,
        /// Amplitude per joint, N m.
        amplitude: Vec<f64>,
        /// Angular frequency per joint, rad/s.
        omega: Vec<f64>,
        /// Phase per joint, rad.
        phase: Vec<f64>,
    },
    /// A constant torque from `start` on.
    Step {
        /// Switch-on time, s.
        start: f64,
        /// The value reached.
        value: Vec<f64>,
    },
    /// Bounded noise: on each interval of length `hold`, tau_p,i is uniform in
    /// [-amplitude_i, amplitude_i], drawn from `seed` and the interval's index, so that the
    /// value is a pure function of t (reproducible, independent of the sampling).
    Noise {
        /// Switch-on time, s.
        start: f64,
        /// Amplitude per joint, N m.
        amplitude: Vec<f64>,
        /// Length of each constant interval, s.
        hold: f64,
        /// The seed of the sequence.
        seed: u64,
    },
}

/// A sum of perturbation terms, zero when empty.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Perturbation {
    /// The terms, summed.
    pub terms: Vec<PerturbationTerm>,
}

/// Why a perturbation is not acceptable.
#[derive(Debug, thiserror::Error)]
#[error("perturbation term {term}: {message}")]
pub struct PerturbationError {
    /// The index of the term.
    pub term: usize,
    /// What is wrong with it.
    pub message: String,
}

impl Perturbation {
    /// The same perturbation with every amplitude (and step value) multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Perturbation {
        let scale = |v: &[f64]| v.iter().map(|x| x * factor).collect();
        Perturbation {
            terms: self
                .terms
                .iter()
                .map(|term| match term {
                    PerturbationTerm::Sinusoid {
                        start,
                        amplitude,
                        omega,
                        phase,
                    } => PerturbationTerm::Sinusoid {
                        start: *start,
                        amplitude: scale(amplitude),
                        omega: omega.clone(),
                        phase: phase.clone(),
                    },
                    PerturbationTerm::Step { start, value } => PerturbationTerm::Step {
                        start: *start,
                        value: scale(value),
                    },
                    PerturbationTerm::Noise {
                        start,
                        amplitude,
                        hold,
                        seed,
                    } => PerturbationTerm::Noise {
                        start: *start,
                        amplitude: scale(amplitude),
                        hold: *hold,
                        seed: *seed,
                    },
                })
                .collect(),
        }
    }

    /// No perturbation.
    pub fn none() -> Self {
        Self::default()
    }

    /// Checks every term against `n` joints.
    pub fn validate(&self, n: usize) -> Result<(), PerturbationError> {
        for (term, p) in self.terms.iter().enumerate() {
            let err = |message: String| PerturbationError { term, message };
            let (start, vectors): (f64, Vec<(&str, &Vec<f64>)>) = match p {
                PerturbationTerm::Sinusoid {
                    start,
                    amplitude,
                    omega,
                    phase,
                } => (
                    *start,
                    vec![("amplitude", amplitude), ("omega", omega), ("phase", phase)],
                ),
                PerturbationTerm::Step { start, value } => (*start, vec![("value", value)]),
                PerturbationTerm::Noise {
                    start,
                    amplitude,
                    hold,
                    ..
                } => {
                    if !(hold.is_finite() && *hold > 0.0) {
                        return Err(err(format!("hold = {hold}, expected a finite value > 0 s")));
                    }
                    if amplitude.iter().any(|a| *a < 0.0) {
                        return Err(err(format!(
                            "amplitude = {amplitude:?}, expected values >= 0"
                        )));
                    }
                    (*start, vec![("amplitude", amplitude)])
                }
            };
            if !start.is_finite() {
                return Err(err(format!("start = {start}, expected a finite time")));
            }
            for (name, v) in vectors {
                if v.len() != n {
                    return Err(err(format!(
                        "{name} has {} entries, expected {n} (one per joint)",
                        v.len()
                    )));
                }
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(err(format!("{name} contains {x}, expected finite numbers")));
                }
            }
        }
        Ok(())
    }

    /// Writes tau_p(t) into `out`. A caller that samples many instants holds a
    /// [`PerturbationSampler`] instead (the same values, without this call's allocation).
    pub fn sample(&self, t: f64, out: &mut [f64]) {
        self.sampler().sample(t, out);
    }

    /// This perturbation made ready for sampling at many instants.
    pub fn sampler(&self) -> PerturbationSampler<'_> {
        let waves = self
            .terms
            .iter()
            .map(|p| match p {
                PerturbationTerm::Sinusoid { omega, phase, .. } => GridWaves::new(omega, phase),
                _ => GridWaves::new(&[], &[]),
            })
            .collect();
        PerturbationSampler {
            perturbation: self,
            waves,
        }
    }

    /// The time of the first switch-on, if any term starts after t = -inf.
    pub fn first_start(&self) -> Option<f64> {
        self.terms
            .iter()
            .map(|p| match p {
                PerturbationTerm::Sinusoid { start, .. }
                | PerturbationTerm::Step { start, .. }
                | PerturbationTerm::Noise { start, .. } => *start,
            })
            .reduce(f64::min)
    }

    /// A bound p_max >= ||tau_p(t)|| for all t (Assumption 3.1): the sum of each term's bound,
    /// where a term's bound is the norm of its amplitudes (conservative when terms partly cancel).
    pub fn bound(&self) -> f64 {
        self.terms
            .iter()
            .map(|p| match p {
                PerturbationTerm::Sinusoid { amplitude, .. } => crate::norm(amplitude),
                PerturbationTerm::Step { value, .. } => crate::norm(value),
                PerturbationTerm::Noise { amplitude, .. } => crate::norm(amplitude),
            })
            .sum()
    }
}

/// A [`Perturbation`] made ready for sampling at many instants ([`Perturbation::sampler`]): a
/// sinusoid's waves turn from one sample of a time grid to the next
/// ([`PerturbationSampler::sample_at`]). [`Perturbation::sample`] goes through it too.
#[derive(Clone, Debug)]
pub struct PerturbationSampler<'p> {
    perturbation: &'p Perturbation,
    /// Per term, the waves of a sinusoid (none for the others).
    waves: Vec<GridWaves>,
}

impl PerturbationSampler<'_> {
    /// Writes tau_p(t) into `out`.
    pub fn sample(&mut self, t: f64, out: &mut [f64]) {
        self.write(t, out, |waves| {
            waves.at_time(t);
        });
    }

    /// Writes tau_p at the grid's sample k, t_k = `t0` + k `period`, into `out`. A sinusoid
    /// computes its waves at the anchor samples, every [`ANCHOR_EVERY`](crate::ANCHOR_EVERY)-th,
    /// and turns them from one sample to the next in between: the values are those of
    /// [`PerturbationSampler::sample`] at t_k to the bit at the anchors and within 1e-14 of the
    /// amplitudes between them, and depend on k alone.
    pub fn sample_at(&mut self, k: usize, t0: f64, period: f64, out: &mut [f64]) {
        self.write(t0 + k as f64 * period, out, |waves| {
            waves.at_sample(k, t0, period);
        });
    }

    /// tau_p at `t`, a sinusoid's waves brought to `t` by `advance` while it is on.
    fn write(&mut self, t: f64, out: &mut [f64], advance: impl Fn(&mut GridWaves)) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for (p, waves) in self.perturbation.terms.iter().zip(&mut self.waves) {
            match p {
                PerturbationTerm::Sinusoid {
                    start, amplitude, ..
                } => {
                    if t >= *start {
                        advance(waves);
                        for (out, (&a, &(sin, _))) in
                            out.iter_mut().zip(amplitude.iter().zip(waves.values()))
                        {
                            *out += a * sin;
                        }
                    }
                }
                PerturbationTerm::Step { start, value } => {
                    if t >= *start {
                        for i in 0..out.len() {
                            out[i] += value[i];
                        }
                    }
                }
                PerturbationTerm::Noise {
                    start,
                    amplitude,
                    hold,
                    seed,
                } => {
                    if t >= *start {
                        let k = ((t - start) / hold).floor() as u64;
                        for i in 0..out.len() {
                            let h = splitmix64(
                                seed ^ splitmix64(k.wrapping_mul(31).wrapping_add(i as u64)),
                            );
                            out[i] += amplitude[i] * signed_unit(h);
                        }
                    }
                }
            }
        }
    }
}

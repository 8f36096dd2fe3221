//! Reference trajectories q_d(t) with analytic first and second derivatives.

use dynamics::{Model, sin_cos};

use crate::grid_waves::GridWaves;

/// One sample of a reference: q_d, dq_d, ddq_d (rad, rad/s, rad/s^2).
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// q_d, rad.
    pub q: Vec<f64>,
    /// dq_d, rad/s.
    pub dq: Vec<f64>,
    /// ddq_d, rad/s^2.
    pub ddq: Vec<f64>,
}

impl Reference {
    /// A zero reference for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self {
            q: vec![0.0; n],
            dq: vec![0.0; n],
            ddq: vec![0.0; n],
        }
    }
}

/// A [`Trajectory`] made ready for sampling at many instants ([`Trajectory::sampler`]): for a
/// sum of sines, the sines and cosines of its phases computed once, so that a sample takes one
/// `sin_cos` per frequency (6 for the paper's reference) instead of one per joint and frequency
/// (18), and none at all between the anchors of a time grid ([`TrajectorySampler::sample_at`]).
/// [`Trajectory::sample`] goes through it too: the same bits everywhere.
#[derive(Clone, Debug)]
pub struct TrajectorySampler<'t> {
    trajectory: &'t Trajectory,
    /// Per four joints and frequency (the fours in order, each four's frequencies in order),
    /// the amplitudes split by the phases.
    terms: Vec<WaveTerms>,
    /// sin and cos of w_k t, one per frequency.
    waves: GridWaves,
}

/// Four joints' waves of one frequency w, x_i = a_i sin(w t + phi_i), by angle addition:
/// x_i = alpha_i sin(w t) + beta_i cos(w t), dx_i = w (alpha_i cos(w t) - beta_i sin(w t)),
/// ddx_i = -w^2 x_i, with alpha_i = a_i cos(phi_i), beta_i = a_i sin(phi_i) (zero past the
/// last joint).
#[derive(Clone, Copy, Debug)]
struct WaveTerms {
    alpha: [f64; 4],
    beta: [f64; 4],
    w_alpha: [f64; 4],
    w_beta: [f64; 4],
    w2: f64,
}

impl TrajectorySampler<'_> {
    /// Writes q_d(t), dq_d(t), ddq_d(t) into `out`.
    pub fn sample(&mut self, t: f64, out: &mut Reference) {
        if let Trajectory::SumOfSines { .. } = self.trajectory {
            self.waves.at_time(t);
        }
        self.write(t, out);
    }

    /// Writes q_d, dq_d, ddq_d at the grid's sample k, t_k = `t0` + k `period`, into `out`.
    /// A sum of sines computes its waves at the anchor samples, every
    /// [`ANCHOR_EVERY`](crate::ANCHOR_EVERY)-th, and turns them from one sample to the next in
    /// between: the values are those of [`TrajectorySampler::sample`] at t_k to the bit at the
    /// anchors and within 1e-14 (relative to the amplitudes) between them, and depend on k
    /// alone (not on the samples asked before); called for k = 0, 1, 2, ... in order a sample
    /// costs no `sin_cos` between anchors.
    pub fn sample_at(&mut self, k: usize, t0: f64, period: f64, out: &mut Reference) {
        if let Trajectory::SumOfSines { .. } = self.trajectory {
            self.waves.at_sample(k, t0, period);
        }
        self.write(t0 + k as f64 * period, out);
    }

    /// The reference at `t`, a sum of sines from the waves at `t`.
    fn write(&self, t: f64, out: &mut Reference) {
        match self.trajectory {
            Trajectory::SumOfSines { offset, omega, .. } => {
                // a sin(w t + phi) = alpha sin(w t) + beta cos(w t) on the waves of the
                // frequencies, shared by the joints. Four joints at a time (zero terms pad the
                // last four), the frequencies outside: four independent chains of additions in
                // one vector, each joint's terms summed in the order of its frequencies.
                let (waves, per_joint) = (self.waves.values(), omega.len());
                for j0 in (0..offset.len()).step_by(4) {
                    let joints = (offset.len() - j0).min(4);
                    let terms = self.terms.get(j0 / 4 * per_joint..(j0 / 4 + 1) * per_joint);
                    let (mut q, mut dq, mut ddq) = ([0.0; 4], [0.0; 4], [0.0; 4]);
                    // A loop, not `copy_from_slice`: for a length known only at run time
                    // that is a call of memmove.
                    #[allow(clippy::manual_memcpy)]
                    for l in 0..joints {
                        q[l] = offset[j0 + l];
                    }
                    for (term, &(sw, cw)) in terms.unwrap_or_default().iter().zip(waves) {
                        for l in 0..4 {
                            let x = term.alpha[l] * sw + term.beta[l] * cw;
                            q[l] += x;
                            dq[l] += term.w_alpha[l] * cw - term.w_beta[l] * sw;
                            ddq[l] -= term.w2 * x;
                        }
                    }
                    for l in 0..joints {
                        (out.q[j0 + l], out.dq[j0 + l], out.ddq[j0 + l]) = (q[l], dq[l], ddq[l]);
                    }
                }
            }
            Trajectory::Quintic {
                start,
                goal,
                t0,
                duration,
            } => {
                let tau = ((t - t0) / duration).clamp(0.0, 1.0);
                let inside = t > *t0 && t < t0 + duration;
                // s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5.
                let s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
                let ds = if inside {
                    30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / duration
                } else {
                    0.0
                };
                let dds = if inside {
                    60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (duration * duration)
                } else {
                    0.0
                };
                for i in 0..start.len() {
                    let d = goal[i] - start[i];
                    out.q[i] = start[i] + d * s;
                    out.dq[i] = d * ds;
                    out.ddq[i] = d * dds;
                }
            }
            Trajectory::Constant { q } => {
                out.q.copy_from_slice(q);
                out.dq.iter_mut().for_each(|v| *v = 0.0);
                out.ddq.iter_mut().for_each(|v| *v = 0.0);
            }
        }
    }
}

/// Why a trajectory is not acceptable.
#[derive(Debug, thiserror::Error)]
pub enum TrajectoryError {
    /// A field out of shape or range.
    #[error("trajectory {field}: {message}")]
    Invalid {
        /// The field.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    #[error(
        "trajectory leaves the ratings of joint `{joint}`: {quantity} reaches {value:.4} at t = {t:.3} s, rated {limit:.4}"
    )]
    /// The reference leaves a joint's rating.
    Limit {
        /// The joint's name.
        joint: String,
        /// The quantity: position, speed or acceleration.
        quantity: &'static str,
        /// The value reached.
        value: f64,
        /// The rated limit.
        limit: f64,
        /// When, s.
        t: f64,
    },
}

/// A reference trajectory. In a scenario file it is a `[trajectory]` table with
/// `kind = "sum_of_sines" | "quintic" | "constant"` and the variant's fields.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Trajectory {
    /// q_d,i(t) = qbar_i + sum_k A_ik sin(w_k t + phi_ik): the paper's "sum of six different
    /// sinusoidal signals for each joint". `omega` (rad/s) is shared by the joints.
    SumOfSines {
        /// qbar_i, rad.
        offset: Vec<f64>,
        /// w_k, rad/s.
        omega: Vec<f64>,
        /// A_ik, rad: one row per joint, one column per frequency.
        amplitude: Vec<Vec<f64>>,
        /// phi_ik, rad: as `amplitude`.
        phase: Vec<Vec<f64>>,
    },
    /// A quintic (minimum-jerk) move from `start` to `goal` over [t0, t0 + duration], with zero
    /// velocity and acceleration at both ends; constant outside it.
    Quintic {
        /// q at the start, rad.
        start: Vec<f64>,
        /// q at the end, rad.
        goal: Vec<f64>,
        /// Start time, s.
        t0: f64,
        /// Length of the move, s.
        duration: f64,
    },
    /// A constant set point.
    Constant {
        /// Joint positions at the time, rad.
        q: Vec<f64>,
    },
}

fn invalid(field: &str, message: String) -> TrajectoryError {
    TrajectoryError::Invalid {
        field: field.to_string(),
        message,
    }
}

fn all_finite(field: &str, v: &[f64]) -> Result<(), TrajectoryError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(invalid(
            field,
            format!("entry {i} is {}, expected a finite number", v[i]),
        )),
        None => Ok(()),
    }
}

impl Trajectory {
    /// The number of joints, after checking the shapes and values.
    pub fn validate(&self) -> Result<usize, TrajectoryError> {
        match self {
            Trajectory::SumOfSines {
                offset,
                omega,
                amplitude,
                phase,
            } => {
                let n = offset.len();
                all_finite("offset", offset)?;
                all_finite("omega", omega)?;
                if amplitude.len() != n || phase.len() != n {
                    return Err(invalid(
                        "amplitude/phase",
                        format!(
                            "expected one row per joint ({n}), got {} amplitude and {} phase rows",
                            amplitude.len(),
                            phase.len()
                        ),
                    ));
                }
                for (i, (a, p)) in amplitude.iter().zip(phase).enumerate() {
                    if a.len() != omega.len() || p.len() != omega.len() {
                        return Err(invalid(
                            "amplitude/phase",
                            format!(
                                "row {i} has {} amplitudes and {} phases, expected {} (one per frequency)",
                                a.len(),
                                p.len(),
                                omega.len()
                            ),
                        ));
                    }
                    all_finite("amplitude", a)?;
                    all_finite("phase", p)?;
                }
                Ok(n)
            }
            Trajectory::Quintic {
                start,
                goal,
                t0,
                duration,
            } => {
                all_finite("start", start)?;
                all_finite("goal", goal)?;
                if start.len() != goal.len() {
                    return Err(invalid(
                        "goal",
                        format!("has {} entries, start has {}", goal.len(), start.len()),
                    ));
                }
                if !t0.is_finite() {
                    return Err(invalid("t0", format!("{t0}, expected a finite time")));
                }
                if !(duration.is_finite() && *duration > 0.0) {
                    return Err(invalid("duration", format!("{duration}, expected > 0 s")));
                }
                Ok(start.len())
            }
            Trajectory::Constant { q } => {
                all_finite("q", q)?;
                Ok(q.len())
            }
        }
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        match self {
            Trajectory::SumOfSines { offset, .. } => offset.len(),
            Trajectory::Quintic { start, .. } => start.len(),
            Trajectory::Constant { q } => q.len(),
        }
    }

    /// Writes q_d(t), dq_d(t), ddq_d(t) into `out`. A caller that samples many instants holds
    /// a [`TrajectorySampler`] instead (the same values, without this call's allocation).
    pub fn sample(&self, t: f64, out: &mut Reference) {
        self.sampler().sample(t, out);
    }

    /// This trajectory made ready for sampling at many instants.
    pub fn sampler(&self) -> TrajectorySampler<'_> {
        let (terms, waves) = match self {
            Trajectory::SumOfSines {
                omega,
                amplitude,
                phase,
                ..
            } => {
                // Joints in fours, each four's frequencies in order.
                let mut terms = Vec::new();
                for j0 in (0..amplitude.len()).step_by(4) {
                    for (k, &w) in omega.iter().enumerate() {
                        let mut t = WaveTerms {
                            alpha: [0.0; 4],
                            beta: [0.0; 4],
                            w_alpha: [0.0; 4],
                            w_beta: [0.0; 4],
                            w2: w * w,
                        };
                        for l in 0..(amplitude.len() - j0).min(4) {
                            let a = amplitude[j0 + l].get(k).copied().unwrap_or(0.0);
                            let phi = phase.get(j0 + l).and_then(|p| p.get(k)).copied();
                            let (sp, cp) = sin_cos(phi.unwrap_or(0.0));
                            (t.alpha[l], t.beta[l]) = (a * cp, a * sp);
                            (t.w_alpha[l], t.w_beta[l]) = (w * t.alpha[l], w * t.beta[l]);
                        }
                        terms.push(t);
                    }
                }
                (terms, GridWaves::new(omega, &vec![0.0; omega.len()]))
            }
            _ => (Vec::new(), GridWaves::new(&[], &[])),
        };
        TrajectorySampler {
            trajectory: self,
            terms,
            waves,
        }
    }

    /// The most samples [`Trajectory::bounds`] takes: over a span longer than
    /// `MAX_BOUND_SAMPLES * dt` the samples spread out to span / `MAX_BOUND_SAMPLES`, so that the
    /// check of a very long run (beyond 1000 s at 1 ms) stays a fraction of a second.
    pub const MAX_BOUND_SAMPLES: f64 = 1e6;

    /// The extremes of the reference over [t0, t1], sampled every `dt` (or every
    /// (t1 - t0) / [`Trajectory::MAX_BOUND_SAMPLES`] when that is longer).
    pub fn bounds(&self, t0: f64, t1: f64, dt: f64) -> TrajectoryBounds {
        let dt = dt.max((t1 - t0) / Self::MAX_BOUND_SAMPLES);
        let n = self.dof();
        let mut r = Reference::zeros(n);
        let mut b = TrajectoryBounds {
            q_min: vec![f64::INFINITY; n],
            q_max: vec![f64::NEG_INFINITY; n],
            dq_abs_max: vec![0.0; n],
            ddq_abs_max: vec![0.0; n],
            v_max: 0.0,
            a_max: 0.0,
            t_at: vec![[0.0; 4]; n],
        };
        let steps = ((t1 - t0) / dt).ceil().max(1.0) as usize;
        let mut sampler = self.sampler();
        for s in 0..=steps {
            let t = (t0 + s as f64 * dt).min(t1);
            sampler.sample(t, &mut r);
            for i in 0..n {
                if r.q[i] < b.q_min[i] {
                    b.q_min[i] = r.q[i];
                    b.t_at[i][0] = t;
                }
                if r.q[i] > b.q_max[i] {
                    b.q_max[i] = r.q[i];
                    b.t_at[i][1] = t;
                }
                if r.dq[i].abs() > b.dq_abs_max[i] {
                    b.dq_abs_max[i] = r.dq[i].abs();
                    b.t_at[i][2] = t;
                }
                if r.ddq[i].abs() > b.ddq_abs_max[i] {
                    b.ddq_abs_max[i] = r.ddq[i].abs();
                    b.t_at[i][3] = t;
                }
            }
            b.v_max = b.v_max.max(crate::norm(&r.dq));
            b.a_max = b.a_max.max(crate::norm(&r.ddq));
        }
        b
    }

    /// Checks the reference over [t0, t1] against the model's joint range, rated speed and
    /// rated acceleration. Returns the violations; `strict` makes the first one an error.
    pub fn check_limits(
        &self,
        model: &Model,
        t0: f64,
        t1: f64,
        strict: bool,
    ) -> Result<Vec<TrajectoryError>, TrajectoryError> {
        let b = self.bounds(t0, t1, 1e-3);
        let mut found = Vec::new();
        for (i, joint) in model.joints().iter().enumerate().take(self.dof()) {
            let l = &joint.limits;
            // An empty range (lower = upper) counts as unknown: the model warns about it.
            let (lower, upper) = if l.lower < l.upper {
                (l.lower, l.upper)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            };
            let checks = [
                ("position (min)", -b.q_min[i], -lower, b.t_at[i][0]),
                ("position (max)", b.q_max[i], upper, b.t_at[i][1]),
                ("speed", b.dq_abs_max[i], l.velocity, b.t_at[i][2]),
                (
                    "acceleration",
                    b.ddq_abs_max[i],
                    l.acceleration,
                    b.t_at[i][3],
                ),
            ];
            for (quantity, value, limit, t) in checks {
                if value > limit {
                    let (value, limit) = if quantity == "position (min)" {
                        (-value, -limit)
                    } else {
                        (value, limit)
                    };
                    let e = TrajectoryError::Limit {
                        joint: joint.name.clone(),
                        quantity,
                        value,
                        limit,
                        t,
                    };
                    if strict {
                        return Err(e);
                    }
                    found.push(e);
                }
            }
        }
        Ok(found)
    }
}

/// Extremes of a sampled reference.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryBounds {
    /// min_t q_d,i, rad.
    pub q_min: Vec<f64>,
    /// max_t q_d,i, rad.
    pub q_max: Vec<f64>,
    /// max_t |dq_d,i|, rad/s.
    pub dq_abs_max: Vec<f64>,
    /// max_t |ddq_d,i|, rad/s^2.
    pub ddq_abs_max: Vec<f64>,
    /// max_t ||dq_d(t)|| (Theorem 3.1's v_max).
    pub v_max: f64,
    /// max_t ||ddq_d(t)|| (Theorem 3.1's a_max).
    pub a_max: f64,
    /// Times of the per-joint extremes: q_min, q_max, |dq|, |ddq|.
    pub t_at: Vec<[f64; 4]>,
}

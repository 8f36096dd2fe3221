//! The model properties of the paper's Section II, evaluated numerically over the joint ranges:
//! lambda_h, lambda_H (Property 2.1), k_c (Property 2.3) and k_g (Property 2.4).
//!
//! What is searched. H, C and g do not depend on a revolute joint that hangs from the fixed
//! base with its axis along gravity (turning its whole subtree about that axis changes nothing
//! in joint coordinates, nor the potential energy), so such joints are left out; every other
//! joint is searched over its range (a revolute joint without a proper range over one turn,
//! a prismatic joint without one is held at 0 and named in [`ModelBounds::held`]).
//!
//! How. With d searched joints, a full grid of `grid` points per joint when grid^d fits in the
//! sample budget (the 3-joint arms of the paper: 25^2 states); beyond that the budget is spent
//! on the 2^d corners of the range box (where the extremes of an arm's inertia often lie, when
//! they fit in a quarter of it) and a Halton low-discrepancy sequence, so that the cost grows
//! with the budget, not exponentially with d. Each extremum is then refined by a pattern search
//! from the best few samples, staying inside the ranges. k_c at one state,
//! max over unit x of ||C(q, x)||, is the spectral norm of the Christoffel tensor
//! Gamma_ijk (C(q, x)_ij = sum_k Gamma_ijk x_k), computed by the higher-order power method from
//! the best of the coordinate directions and some spread ones. A sampled search finds the extremes from inside: the figures
//! are estimates of the true inf/sup, not guaranteed bounds; [`ModelBounds::states`] says how
//! many states they rest on.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::data::Data;
use crate::error::ModelError;
use crate::halton::{first_primes, radical_inverse};
use crate::model::{JointKind, Model};

/// The bounds the paper's Theorem 3.1 needs, with what they rest on.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ModelBounds {
    /// min over q of the smallest eigenvalue of H(q), kg m^2 (kg for a prismatic joint's row).
    pub lambda_h: f64,
    /// max over q of the largest eigenvalue of H(q), kg m^2.
    pub lambda_big_h: f64,
    /// max over q and unit x of ||C(q, x)|| (spectral norm), kg m^2.
    pub k_c: f64,
    /// max over q of ||g(q)||, N m.
    pub k_g: f64,
    /// How many states (joint positions) were evaluated, samples and refinement.
    pub states: usize,
    /// The joints the figures do not depend on, left out of the search.
    pub skipped: Vec<String>,
    /// The joints held at q = 0 because their range is unknown (prismatic, no proper range).
    pub held: Vec<String>,
}

/// How much to search.
#[derive(Clone, Debug)]
pub struct BoundsSearch {
    /// Grid points per searched joint when a full grid fits in `samples`.
    pub grid: usize,
    /// The sample budget: states evaluated before the refinement.
    pub samples: usize,
    /// Samples each extremum's pattern search starts from.
    pub refine_starts: usize,
    /// Pattern-search sweeps per start (each tries +-step on every searched joint).
    pub refine_sweeps: usize,
    /// The most states the refinement evaluates, over all extremes and starts (a long tree
    /// would otherwise spend 2 x joints evaluations per sweep).
    pub refine_states: usize,
}

impl Default for BoundsSearch {
    fn default() -> Self {
        Self {
            grid: 25,
            samples: 4096,
            refine_starts: 2,
            refine_sweeps: 30,
            refine_states: 2048,
        }
    }
}

/// The searched joints and their ranges.
struct SearchSpace {
    joints: Vec<usize>,
    ranges: Vec<(f64, f64)>,
    skipped: Vec<String>,
    held: Vec<String>,
}

fn search_space(model: &Model) -> SearchSpace {
    let gravity = model.world_gravity();
    let mut space = SearchSpace {
        joints: Vec::new(),
        ranges: Vec::new(),
        skipped: Vec::new(),
        held: Vec::new(),
    };
    for (k, joint) in model.joints().iter().enumerate() {
        if joint.kind == JointKind::Revolute && joint.parent.is_none() {
            let axis = joint.parent_from_joint.rotation * joint.axis.into_inner();
            if axis.cross(&gravity).norm() <= 1e-9 * gravity.norm().max(1.0) {
                space.skipped.push(joint.name.clone());
                continue;
            }
        }
        let range = if joint.limits.has_finite_range() {
            (joint.limits.lower, joint.limits.upper)
        } else if joint.kind == JointKind::Revolute {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else {
            space.held.push(joint.name.clone());
            continue;
        };
        space.joints.push(k);
        space.ranges.push(range);
    }
    space
}

/// Sample points in the unit cube [0, 1]^d: a full grid, or corners plus a Halton sequence.
fn unit_samples(d: usize, search: &BoundsSearch) -> Vec<Vec<f64>> {
    let grid = search.grid.max(2);
    let budget = search.samples.max(1);
    if d == 0 {
        return vec![Vec::new()];
    }
    let full = u32::try_from(d)
        .ok()
        .and_then(|d| grid.checked_pow(d))
        .filter(|&total| total <= budget);
    if let Some(total) = full {
        return (0..total)
            .map(|flat| {
                let mut r = flat;
                (0..d)
                    .map(|_| {
                        let index = r % grid;
                        r /= grid;
                        index as f64 / (grid - 1) as f64
                    })
                    .collect()
            })
            .collect();
    }
    let mut points = Vec::with_capacity(budget);
    if d < 20 && (1usize << d) <= budget / 4 {
        for corner in 0..1usize << d {
            points.push((0..d).map(|k| ((corner >> k) & 1) as f64).collect());
        }
    }
    let primes = first_primes(d);
    let mut i = 1u64;
    while points.len() < budget {
        points.push(primes.iter().map(|&p| radical_inverse(i, p)).collect());
        i += 1;
    }
    points
}

/// The four objectives: 0 lambda_min (minimised), 1 lambda_max, 2 k_c, 3 |g| (maximised).
const OBJECTIVES: usize = 4;

struct Evaluator<'m> {
    model: &'m Model,
    data: Data,
    states: usize,
}

impl Model {
    /// max over unit x of ||C(q, x)||_2 (spectral norm) at one state: the quantity whose sup
    /// over the joint ranges is k_c (Property 2.3). Computed as the spectral norm of the
    /// Christoffel tensor by the higher-order power method started from every coordinate
    /// direction (a local method: from those starts it finds the global maximum in practice, and
    /// never reports more than the true value). Uses `data.dh_dq` as its work space.
    pub fn coriolis_norm(&self, data: &mut Data, q: &[f64]) -> Result<f64, ModelError> {
        self.inertia_derivatives(data, q)?;
        data.scratch.tensor.fill(&data.dh_dq);
        Ok(data.scratch.tensor.spectral_norm())
    }
}

impl Evaluator<'_> {
    /// The objectives at q; `only` restricts the work to one (the others are NaN).
    fn eval(&mut self, q: &[f64], only: Option<usize>) -> Result<[f64; OBJECTIVES], ModelError> {
        self.states += 1;
        let wants = |m: usize| only.is_none_or(|o| o == m);
        let mut v = [f64::NAN; OBJECTIVES];
        if wants(0) || wants(1) {
            let e = self.model.inertia_eigenvalues(&mut self.data, q)?;
            v[0] = e.min();
            v[1] = e.max();
        }
        if wants(2) {
            v[2] = self.model.coriolis_norm(&mut self.data, q)?;
        }
        if wants(3) {
            v[3] = self
                .model
                .gravity(&mut self.data, q)?
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt();
        }
        if let Some(bad) = v.iter().find(|x| !x.is_finite() && !x.is_nan()) {
            return Err(ModelError::NonFiniteBounds {
                origin: self.model.origin().to_string(),
                q: q.to_vec(),
                value: *bad,
            });
        }
        if v.iter().enumerate().any(|(m, x)| wants(m) && x.is_nan()) {
            return Err(ModelError::NonFiniteBounds {
                origin: self.model.origin().to_string(),
                q: q.to_vec(),
                value: f64::NAN,
            });
        }
        Ok(v)
    }
}

/// Whether `a` is a better value of objective `m` than `b`.
fn better(m: usize, a: f64, b: f64) -> bool {
    if m == 0 { a < b } else { a > b }
}

impl Model {
    /// Estimates the model bounds of Properties 2.1, 2.3 and 2.4 over the joint ranges (see the
    /// module documentation for the method and what the figures mean), stopping at the next
    /// evaluated state once `interrupt` is set (a Ctrl-C: on a robot of some tens of joints the
    /// search takes minutes): `None` then. Pass `&AtomicBool::new(false)` for a search that
    /// runs to its end.
    pub fn bounds(
        &self,
        search: &BoundsSearch,
        interrupt: &AtomicBool,
    ) -> Result<Option<ModelBounds>, ModelError> {
        let stopped = || interrupt.load(Ordering::Relaxed);
        let n = self.dof();
        let space = search_space(self);
        let d = space.joints.len();
        let mut evaluator = Evaluator {
            model: self,
            data: Data::new(self),
            states: 0,
        };
        let q_at = |unit: &[f64]| -> Vec<f64> {
            let mut q = vec![0.0; n];
            for ((&k, &(lo, hi)), &u) in space.joints.iter().zip(&space.ranges).zip(unit) {
                q[k] = lo + (hi - lo) * u;
            }
            q
        };
        // The best `refine_starts` samples of every objective, best first.
        let starts = search.refine_starts.max(1);
        let mut leaders: [Vec<(f64, Vec<f64>)>; OBJECTIVES] = std::array::from_fn(|_| Vec::new());
        for unit in unit_samples(d, search) {
            if stopped() {
                return Ok(None);
            }
            let q = q_at(&unit);
            let v = evaluator.eval(&q, None)?;
            for (m, list) in leaders.iter_mut().enumerate() {
                let position = list
                    .iter()
                    .position(|(best, _)| better(m, v[m], *best))
                    .unwrap_or(list.len());
                if position < starts {
                    list.insert(position, (v[m], q.clone()));
                    list.truncate(starts);
                }
            }
        }
        // Pattern search from each leader, inside the ranges; steps start at half a sample
        // spacing (of a grid with as many points as the budget gives per joint).
        let per_joint = (search.samples.max(2) as f64)
            .powf(1.0 / d.max(1) as f64)
            .clamp(2.0, search.grid.max(2) as f64);
        let mut best = [f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0];
        for (m, list) in leaders.iter().enumerate() {
            for (start_value, start_q) in list {
                let mut q = start_q.clone();
                let mut value = *start_value;
                let mut step: Vec<f64> = space
                    .ranges
                    .iter()
                    .map(|(lo, hi)| (hi - lo) / (per_joint - 1.0) / 2.0)
                    .collect();
                // Each extreme's each start gets an equal share of the refinement's states.
                let budget = (search.refine_states / (OBJECTIVES * starts)).max(1);
                let mut spent = 0;
                'sweeps: for _ in 0..search.refine_sweeps {
                    let mut improved = false;
                    for (slot, &k) in space.joints.iter().enumerate() {
                        let (lo, hi) = space.ranges[slot];
                        for dir in [-1.0, 1.0] {
                            if spent >= budget {
                                break 'sweeps;
                            }
                            if stopped() {
                                return Ok(None);
                            }
                            spent += 1;
                            let mut trial = q.clone();
                            trial[k] = (trial[k] + dir * step[slot]).clamp(lo, hi);
                            if trial[k] == q[k] {
                                continue;
                            }
                            let v = evaluator.eval(&trial, Some(m))?[m];
                            if better(m, v, value) {
                                value = v;
                                q = trial;
                                improved = true;
                            }
                        }
                    }
                    if !improved {
                        step.iter_mut().for_each(|s| *s *= 0.5);
                    }
                }
                if better(m, value, best[m]) {
                    best[m] = value;
                }
            }
        }
        Ok(Some(ModelBounds {
            lambda_h: best[0],
            lambda_big_h: best[1],
            k_c: best[2],
            k_g: best[3],
            states: evaluator.states,
            skipped: space.skipped,
            held: space.held,
        }))
    }
}

//! The model properties of the paper's Section II, evaluated numerically over the joint ranges:
//! lambda_h, lambda_H (Property 2.1), k_c (Property 2.3) and k_g (Property 2.4).
//!
//! H, C and g of a fixed-base arm do not depend on the first joint (rotating the whole arm
//! about the first axis changes nothing in joint coordinates, and the first axis of a spec arm
//! is vertical, so neither does g; for a URDF whose first axis is not parallel to gravity g does
//! depend on q1, and the search then covers q1 as well). The search is a grid over the remaining
//! joints' ranges (continuous joints: one turn), refined by a pattern search around the best
//! grid points. A sampled search finds the extremum to the grid's accuracy: the figures are
//! estimates of the true sup/inf from inside, not guaranteed bounds.

use nalgebra::DMatrix;

use crate::data::Data;
use crate::error::ModelError;
use crate::model::Model;

/// The bounds the paper's Theorem 3.1 needs.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ModelBounds {
    /// min over q of the smallest eigenvalue of H(q), kg m^2.
    pub lambda_h: f64,
    /// max over q of the largest eigenvalue of H(q), kg m^2.
    pub lambda_big_h: f64,
    /// max over q and unit x of ||C(q, x)|| (spectral norm), kg m^2.
    pub k_c: f64,
    /// max over q of ||g(q)||, N m.
    pub k_g: f64,
}

/// How finely to search.
#[derive(Clone, Debug)]
pub struct BoundsSearch {
    /// Grid points per searched joint.
    pub grid: usize,
    /// Unit directions x tried for k_c at each q.
    pub directions: usize,
}

impl Default for BoundsSearch {
    fn default() -> Self {
        Self {
            grid: 25,
            directions: 64,
        }
    }
}

fn ranges(model: &Model) -> Vec<(f64, f64)> {
    model
        .joints()
        .iter()
        .map(|j| {
            if j.limits.lower.is_finite() && j.limits.upper.is_finite() {
                (j.limits.lower, j.limits.upper)
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            }
        })
        .collect()
}

fn eigen_extremes(h: &DMatrix<f64>) -> (f64, f64) {
    let e = h.clone().symmetric_eigenvalues();
    (e.min(), e.max())
}

/// Deterministic, well-spread unit directions in R^n (a Halton sequence mapped to the sphere,
/// plus the coordinate axes).
fn unit_directions(n: usize, count: usize) -> Vec<Vec<f64>> {
    const PRIMES: [u32; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    let radical = |mut i: u32, base: u32| {
        let mut f = 1.0;
        let mut r = 0.0;
        while i > 0 {
            f /= base as f64;
            r += f * (i % base) as f64;
            i /= base;
        }
        r
    };
    let mut out: Vec<Vec<f64>> = (0..n)
        .map(|k| (0..n).map(|i| if i == k { 1.0 } else { 0.0 }).collect())
        .collect();
    for s in 1..=count as u32 {
        // Box-Muller on Halton points gives a normal sample; normalise it.
        let mut v = Vec::with_capacity(n);
        for k in 0..n {
            let u1 = radical(s, PRIMES[(2 * k) % 12]).max(1e-12);
            let u2 = radical(s, PRIMES[(2 * k + 1) % 12]);
            v.push((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos());
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-9 {
            out.push(v.iter().map(|x| x / norm).collect());
        }
    }
    out
}

impl Model {
    /// Estimates the model bounds of Properties 2.1, 2.3 and 2.4 over the joint ranges.
    pub fn bounds(&self, search: &BoundsSearch) -> Result<ModelBounds, ModelError> {
        let n = self.dof();
        let mut data = Data::new(self);
        let ranges = ranges(self);
        // q1 matters only for g, and only when the first axis is not parallel to gravity.
        let first_axis_vertical = {
            let first = &self.joints()[0];
            let z = first.parent_from_joint.rotation * first.axis.into_inner();
            let gravity = self.world_gravity();
            z.cross(&gravity).norm() < 1e-9 * gravity.norm().max(1.0)
        };
        let searched: Vec<usize> = (0..n).filter(|&k| k > 0 || !first_axis_vertical).collect();
        let grid = search.grid.max(2);
        let directions = unit_directions(n, search.directions);
        let q_at = |index: &[usize]| -> Vec<f64> {
            let mut q = vec![0.0; n];
            for (slot, &k) in searched.iter().enumerate() {
                let (lo, hi) = ranges[k];
                q[k] = lo + (hi - lo) * index[slot] as f64 / (grid - 1) as f64;
            }
            q
        };
        // Objective `m` at q: 0 lambda_min, 1 lambda_max (one eigen-decomposition serves both),
        // 2 k_c, 3 |g|; `only` restricts the work to one objective (the refinement), the
        // others are then left at NaN.
        let eval =
            |q: &[f64], data: &mut Data, only: Option<usize>| -> Result<[f64; 4], ModelError> {
                let wants = |m: usize| only.is_none_or(|o| o == m);
                let mut v = [f64::NAN; 4];
                if wants(0) || wants(1) {
                    let (lmin, lmax) = eigen_extremes(self.crba(data, q)?);
                    v[0] = lmin;
                    v[1] = lmax;
                }
                if wants(2) {
                    let mut kc: f64 = 0.0;
                    for x in &directions {
                        let c = self.coriolis_matrix(data, q, x)?;
                        kc = kc.max(c.clone().singular_values().max());
                    }
                    v[2] = kc;
                }
                if wants(3) {
                    v[3] = self
                        .gravity(data, q)?
                        .iter()
                        .map(|x| x * x)
                        .sum::<f64>()
                        .sqrt();
                }
                Ok(v)
            };
        let total = grid.pow(searched.len() as u32);
        let mut best = [f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0];
        let mut best_q: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
        let mut index = vec![0usize; searched.len()];
        for flat in 0..total {
            let mut r = flat;
            for slot in index.iter_mut() {
                *slot = r % grid;
                r /= grid;
            }
            let q = q_at(&index);
            let v = eval(&q, &mut data, None)?;
            for m in 0..4 {
                let better = if m == 0 {
                    v[m] < best[m]
                } else {
                    v[m] > best[m]
                };
                if better {
                    best[m] = v[m];
                    best_q[m] = q.clone();
                }
            }
        }
        // Pattern-search refinement of each extremum, staying inside the ranges.
        for m in 0..4 {
            let sign = if m == 0 { -1.0 } else { 1.0 };
            let mut q = best_q[m].clone();
            let mut value = best[m];
            let mut step: Vec<f64> = ranges
                .iter()
                .map(|(lo, hi)| (hi - lo) / (grid - 1) as f64 / 2.0)
                .collect();
            for _ in 0..40 {
                let mut improved = false;
                for &k in &searched {
                    for dir in [-1.0, 1.0] {
                        let mut trial = q.clone();
                        trial[k] = (trial[k] + dir * step[k]).clamp(ranges[k].0, ranges[k].1);
                        let v = eval(&trial, &mut data, Some(m))?[m];
                        if sign * v > sign * value {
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
            best[m] = value;
        }
        Ok(ModelBounds {
            lambda_h: best[0],
            lambda_big_h: best[1],
            k_c: best[2],
            k_g: best[3],
        })
    }
}

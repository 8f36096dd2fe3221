//! Sines and cosines of w_j t + phi_j along a uniform time grid t_k = t0 + k T, by rotation
//! from one sample to the next: what the sum-of-sines reference and the sinusoidal perturbation
//! need at every control sample.
//!
//! From sample k - 1 to k each wave turns by w_j T:
//! sin(x + d) = sin x cos d + cos x sin d, cos(x + d) = cos x cos d - sin x sin d,
//! four multiplications and two additions instead of a `sin_cos`. Every [`ANCHOR_EVERY`]-th
//! sample the values are computed afresh from t_k, so the rotations' rounding (about one ulp
//! each, at most 63 in a row) stays below 1e-14. That is the size of the direct evaluation's
//! own error: w t_k itself is rounded, and t_k = t0 + k T carries an error of an ulp of t
//! (2e-15 s at 10 s), which a wave of 4 rad/s turns into 1e-14 rad. The value at sample k
//! depends on k alone, so a run gives the same bits whichever samples were asked before, alone
//! or in a batch.

use dynamics::{sin_cos, sin_cos4};

/// The samples between fresh evaluations: at k = 0, 64, 128, ... the values are those of the
/// direct evaluation, bit for bit.
pub const ANCHOR_EVERY: usize = 64;

/// The waves sin(w_j t + phi_j), cos(w_j t + phi_j) of one set of frequencies and phases, at
/// the last time asked for.
#[derive(Clone, Debug)]
pub(crate) struct GridWaves {
    omega: Vec<f64>,
    phase: Vec<f64>,
    /// (sin, cos) of w_j T for the grid in `grid`.
    turn: Vec<(f64, f64)>,
    /// (sin, cos) of w_j t + phi_j at the last time asked for.
    value: Vec<(f64, f64)>,
    /// The grid (bits of t0 and T) that `turn` is for.
    grid: Option<(u64, u64)>,
    /// The index of the grid sample `value` holds (`None` after [`GridWaves::at_time`]).
    last: Option<usize>,
}

impl GridWaves {
    /// Waves of the frequencies `omega` (rad/s) and phases `phase` (rad), one per pair (the
    /// shorter list sets the count; validated inputs have equal lengths).
    pub(crate) fn new(omega: &[f64], phase: &[f64]) -> Self {
        let count = omega.len().min(phase.len());
        Self {
            omega: omega[..count].to_vec(),
            phase: phase[..count].to_vec(),
            turn: vec![(0.0, 1.0); count],
            value: vec![(0.0, 1.0); count],
            grid: None,
            last: None,
        }
    }

    /// (sin, cos) of w_j t + phi_j at time `t`, computed directly (four waves at a time by
    /// `sin_cos4`, which gives `sin_cos`'s bits).
    pub(crate) fn at_time(&mut self, t: f64) -> &[(f64, f64)] {
        self.last = None;
        self.evaluate(t);
        &self.value
    }

    /// (sin, cos) of w_j t_k + phi_j at t_k = `t0` + k `period`: computed directly at the
    /// anchor a = k - (k mod [`ANCHOR_EVERY`]) (as [`GridWaves::at_time`], to the bit) and
    /// turned k - a times. A pure function of k and the grid, whatever was asked before; asked
    /// for k = 0, 1, 2, ... in order it turns once per sample.
    pub(crate) fn at_sample(&mut self, k: usize, t0: f64, period: f64) -> &[(f64, f64)] {
        let grid = (t0.to_bits(), period.to_bits());
        if self.grid != Some(grid) {
            for (turn, &w) in self.turn.iter_mut().zip(&self.omega) {
                *turn = sin_cos(w * period);
            }
            self.grid = Some(grid);
            self.last = None;
        }
        let offset = k % ANCHOR_EVERY;
        let turns = if offset > 0 && self.last == Some(k - 1) {
            1
        } else {
            self.evaluate(t0 + (k - offset) as f64 * period);
            offset
        };
        for _ in 0..turns {
            for (value, &(sin_d, cos_d)) in self.value.iter_mut().zip(&self.turn) {
                let (s, c) = *value;
                *value = (s * cos_d + c * sin_d, c * cos_d - s * sin_d);
            }
        }
        self.last = Some(k);
        &self.value
    }

    /// The values of the last call.
    pub(crate) fn values(&self) -> &[(f64, f64)] {
        &self.value
    }

    fn evaluate(&mut self, t: f64) {
        let waves = self.omega.chunks(4).zip(self.phase.chunks(4));
        for (value, (omega, phase)) in self.value.chunks_mut(4).zip(waves) {
            let mut x = [0.0; 4];
            for ((x, &w), &p) in x.iter_mut().zip(omega).zip(phase) {
                *x = w * t + p;
            }
            let (sin, cos) = sin_cos4(&x);
            for (k, value) in value.iter_mut().enumerate() {
                *value = (sin[k], cos[k]);
            }
        }
    }
}

//! The work space of the k_c evaluation of the model bounds: the Christoffel tensor of a state
//! and the power method over it ([`crate::ModelBounds`]).

use nalgebra::{DMatrix, DVector};

use crate::halton::{first_primes, radical_inverse};

/// Work space of the k_c evaluation: the Christoffel tensor and the power method's vectors.
#[derive(Clone, Debug)]
pub(crate) struct TensorScratch {
    n: usize,
    /// Gamma_ijk at index (k * n + j) * n + i.
    gamma: Vec<f64>,
    /// The columns (j, k) of Gamma with a non-zero entry, in the order k, then j: on a tree
    /// Gamma_ijk vanishes unless the joints lie on one path, so that most columns are zero,
    /// and skipping them, or a column's zeros before its first and after its last non-zero
    /// entry, changes no sum (they add exact zeros).
    columns: Vec<Column>,
    /// Candidate start directions x (the coordinate axes and well-spread others), flattened.
    starts: Vec<f64>,
    u: DVector<f64>,
    v: DVector<f64>,
    x: DVector<f64>,
    next: DVector<f64>,
    matrix: DMatrix<f64>,
}

/// A column (j, k) of the Christoffel tensor: its entries i in `rows` are at `base + i`.
#[derive(Clone, Debug)]
struct Column {
    j: usize,
    k: usize,
    base: usize,
    rows: std::ops::Range<usize>,
    /// sum over i of Gamma_ijk u_i for the current u (set by `update_v`, read by `update_x`:
    /// u does not change between them).
    dot_u: f64,
}

/// How many of the candidate directions the power method is run from.
const POWER_STARTS: usize = 4;

impl TensorScratch {
    pub(crate) fn new(n: usize) -> Self {
        let mut starts = Vec::new();
        for k in 0..n {
            starts.extend((0..n).map(|i| if i == k { 1.0 } else { 0.0 }));
        }
        // Halton points mapped to normal samples (Box-Muller), normalised: spread directions.
        let primes = first_primes(2 * n);
        // At most 24 spread directions: enough to seed the power method, cheap for long trees.
        for s in 1..=(4 * n + 8).min(24) as u64 {
            let v: Vec<f64> = (0..n)
                .map(|k| {
                    let u1 = radical_inverse(s, primes[2 * k]).max(1e-12);
                    let u2 = radical_inverse(s, primes[2 * k + 1]);
                    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
                })
                .collect();
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 1e-9 {
                starts.extend(v.iter().map(|x| x / norm));
            }
        }
        Self {
            n,
            gamma: vec![0.0; n * n * n],
            columns: Vec::with_capacity(n * n),
            starts,
            u: DVector::zeros(n),
            v: DVector::zeros(n),
            x: DVector::zeros(n),
            next: DVector::zeros(n),
            matrix: DMatrix::zeros(n, n),
        }
    }

    pub(crate) fn at(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n + j) * self.n + i
    }

    /// Gamma_ijk = (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i) / 2.
    pub(crate) fn fill(&mut self, dh_dq: &[DMatrix<f64>]) {
        let n = self.n;
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let g = 0.5 * (dh_dq[k][(i, j)] + dh_dq[j][(i, k)] - dh_dq[i][(j, k)]);
                    let idx = self.at(i, j, k);
                    self.gamma[idx] = g;
                }
            }
        }
        self.columns.clear();
        for k in 0..n {
            for j in 0..n {
                let base = self.at(0, j, k);
                let entries = &self.gamma[base..base + n];
                if let Some(first) = entries.iter().position(|&g| g != 0.0) {
                    let last = entries.iter().rposition(|&g| g != 0.0).unwrap_or(first);
                    self.columns.push(Column {
                        j,
                        k,
                        base,
                        rows: first..last + 1,
                        dot_u: 0.0,
                    });
                }
            }
        }
    }

    /// ||C(q, x)||_2 for the current `x` by a few power steps on C^T C; leaves the dominant
    /// right singular vector estimate in `v`.
    pub(crate) fn matrix_norm_estimate(&mut self, steps: usize) -> f64 {
        let n = self.n;
        self.matrix.as_mut_slice().fill(0.0);
        for &Column {
            j,
            k,
            base,
            ref rows,
            ..
        } in &self.columns
        {
            let xk = self.x[k];
            if xk == 0.0 {
                continue;
            }
            let column = &mut self.matrix.column_mut(j);
            let gamma = &self.gamma[base + rows.start..base + rows.end];
            for (m, g) in column.as_mut_slice()[rows.clone()].iter_mut().zip(gamma) {
                *m += g * xk;
            }
        }
        self.v.as_mut_slice().fill(1.0 / (n as f64).sqrt());
        let mut sigma = 0.0;
        for _ in 0..steps {
            let cv = &self.matrix * &self.v;
            sigma = cv.norm();
            let mut ctcv = self.matrix.tr_mul(&cv);
            if Self::normalise(&mut ctcv, &mut self.v) == 0.0 {
                return 0.0;
            }
        }
        sigma
    }

    /// max over unit u, v, x of sum Gamma_ijk u_i v_j x_k = max over unit x of ||C(q, x)||_2,
    /// by the higher-order power method (each step maximises over one vector exactly, so the
    /// value never decreases), run from the candidate directions x whose C(x) has the largest
    /// norm (u and v from that C(x)).
    pub(crate) fn spectral_norm(&mut self) -> f64 {
        let n = self.n;
        let mut ranked: Vec<(f64, usize)> = Vec::with_capacity(self.starts.len() / n.max(1));
        for (index, start) in (0..self.starts.len()).step_by(n).enumerate() {
            for i in 0..n {
                self.x[i] = self.starts[start + i];
            }
            let estimate = self.matrix_norm_estimate(6);
            ranked.push((estimate, index));
        }
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut best: f64 = 0.0;
        for &(_, index) in ranked.iter().take(POWER_STARTS) {
            for i in 0..n {
                self.x[i] = self.starts[index * n + i];
            }
            self.matrix_norm_estimate(6);
            let mut value = 0.0;
            for _ in 0..50 {
                self.update_u();
                self.update_v();
                self.update_x();
                let new = self.form();
                if (new - value).abs() <= 1e-11 * new.abs().max(1e-300) {
                    value = new;
                    break;
                }
                value = new;
            }
            best = best.max(value);
        }
        best
    }

    fn normalise(next: &mut DVector<f64>, into: &mut DVector<f64>) -> f64 {
        let norm = next.norm();
        if norm > 0.0 {
            into.copy_from(&(&*next / norm));
        }
        norm
    }

    fn update_u(&mut self) {
        self.next.as_mut_slice().fill(0.0);
        for &Column {
            j,
            k,
            base,
            ref rows,
            ..
        } in &self.columns
        {
            let w = self.v[j] * self.x[k];
            if w == 0.0 {
                continue;
            }
            let gamma = &self.gamma[base + rows.start..base + rows.end];
            for (next, g) in self.next.as_mut_slice()[rows.clone()].iter_mut().zip(gamma) {
                *next += g * w;
            }
        }
        Self::normalise(&mut self.next, &mut self.u);
    }

    fn update_v(&mut self) {
        self.next.as_mut_slice().fill(0.0);
        let u = self.u.as_slice();
        for column in &mut self.columns {
            let rows = column.rows.clone();
            let gamma = &self.gamma[column.base + rows.start..column.base + rows.end];
            let mut s = 0.0;
            for (g, u) in gamma.iter().zip(&u[rows]) {
                s += g * u;
            }
            column.dot_u = s;
            self.next[column.j] += s * self.x[column.k];
        }
        Self::normalise(&mut self.next, &mut self.v);
    }

    /// x from u and v; `update_v` must have run since u last changed (its sums are reused).
    fn update_x(&mut self) {
        self.next.as_mut_slice().fill(0.0);
        for column in &self.columns {
            self.next[column.k] += column.dot_u * self.v[column.j];
        }
        Self::normalise(&mut self.next, &mut self.x);
    }

    pub(crate) fn form(&self) -> f64 {
        let mut s = 0.0;
        for &Column {
            j,
            k,
            base,
            ref rows,
            ..
        } in &self.columns
        {
            let w = self.v[j] * self.x[k];
            let gamma = &self.gamma[base + rows.start..base + rows.end];
            for (g, u) in gamma.iter().zip(&self.u.as_slice()[rows.clone()]) {
                s += g * u * w;
            }
        }
        s.abs()
    }
}

//! The recorded time series of a run, in columns.

/// Columnar time series of a run: each per-joint series is row-major, `n` values per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    /// The number of joints: each per-joint series holds `n` values per sample.
    pub n: usize,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// q, rad.
    pub q: Vec<f64>,
    /// dq, rad/s.
    pub dq: Vec<f64>,
    /// q_d, rad.
    pub q_d: Vec<f64>,
    /// dq_d, rad/s.
    pub dq_d: Vec<f64>,
    /// e = q - q_d, rad.
    pub e: Vec<f64>,
    /// de = dq - dq_d, rad/s.
    pub de: Vec<f64>,
    /// s of (4), or sigma for SFSSMC.
    pub s: Vec<f64>,
    /// The applied (possibly saturated) torque, N m.
    pub tau: Vec<f64>,
    /// The perturbation torque, N m.
    pub tau_p: Vec<f64>,
}

impl Recording {
    pub(crate) fn new(n: usize, capacity: usize) -> Self {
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

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Joint `i` of a row-major series.
    pub fn joint<'a>(&self, series: &'a [f64], i: usize) -> impl Iterator<Item = f64> + 'a {
        let n = self.n;
        series.iter().skip(i).step_by(n).copied()
    }
}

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

    /// Appends one sample.
    pub(crate) fn push(&mut self, sample: SampleRef<'_>) {
        self.t.push(sample.t);
        self.q.extend_from_slice(sample.q);
        self.dq.extend_from_slice(sample.dq);
        self.q_d.extend_from_slice(sample.q_d);
        self.dq_d.extend_from_slice(sample.dq_d);
        self.e.extend_from_slice(sample.e);
        self.de
            .extend(sample.dq.iter().zip(sample.dq_d).map(|(a, b)| a - b));
        self.s.extend_from_slice(sample.s);
        self.tau.extend_from_slice(sample.tau);
        self.tau_p.extend_from_slice(sample.tau_p);
    }

    /// Joint `i` of a row-major series.
    pub fn joint<'a>(&self, series: &'a [f64], i: usize) -> impl Iterator<Item = f64> + 'a {
        let n = self.n;
        series.iter().skip(i).step_by(n).copied()
    }
}

/// One control sample, borrowed from the simulation loop.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SampleRef<'a> {
    pub(crate) t: f64,
    pub(crate) q: &'a [f64],
    pub(crate) dq: &'a [f64],
    pub(crate) q_d: &'a [f64],
    pub(crate) dq_d: &'a [f64],
    pub(crate) e: &'a [f64],
    pub(crate) s: &'a [f64],
    pub(crate) tau: &'a [f64],
    pub(crate) tau_p: &'a [f64],
}

/// The last control samples that the recording's decimation skipped, kept in a ring so that a
/// run that stops early can show its last milliseconds sample by sample. No allocation after
/// construction.
#[derive(Clone, Debug)]
pub(crate) struct Tail {
    n: usize,
    capacity: usize,
    t: Vec<f64>,
    /// q, dq, q_d, dq_d, e, s, tau, tau_p: `capacity * n` each.
    series: [Vec<f64>; 8],
    next: usize,
    len: usize,
}

impl Tail {
    /// A ring of `capacity` samples of `n` joints.
    pub(crate) fn new(n: usize, capacity: usize) -> Self {
        Self {
            n,
            capacity,
            t: vec![0.0; capacity],
            series: std::array::from_fn(|_| vec![0.0; capacity * n]),
            next: 0,
            len: 0,
        }
    }

    /// Keeps `sample`, dropping the oldest when full.
    pub(crate) fn push(&mut self, sample: SampleRef<'_>) {
        if self.capacity == 0 {
            return;
        }
        let slot = self.next;
        self.t[slot] = sample.t;
        let parts = [
            sample.q,
            sample.dq,
            sample.q_d,
            sample.dq_d,
            sample.e,
            sample.s,
            sample.tau,
            sample.tau_p,
        ];
        for (series, part) in self.series.iter_mut().zip(parts) {
            series[slot * self.n..(slot + 1) * self.n].copy_from_slice(part);
        }
        // The next slot without a division (this runs at every control sample).
        self.next = if slot + 1 == self.capacity {
            0
        } else {
            slot + 1
        };
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Forgets every kept sample (they were followed by a recorded one).
    pub(crate) fn clear(&mut self) {
        self.len = 0;
    }

    /// Appends the kept samples, oldest first, to `recording`, and forgets them.
    pub(crate) fn drain_into(&mut self, recording: &mut Recording) {
        let n = self.n;
        let start = (self.next + self.capacity - self.len) % self.capacity.max(1);
        for k in 0..self.len {
            let slot = (start + k) % self.capacity;
            let part = |i: usize| &self.series[i][slot * n..(slot + 1) * n];
            recording.push(SampleRef {
                t: self.t[slot],
                q: part(0),
                dq: part(1),
                q_d: part(2),
                dq_d: part(3),
                e: part(4),
                s: part(5),
                tau: part(6),
                tau_p: part(7),
            });
        }
        self.len = 0;
    }
}

//! The recorded time series of a run, in columns.

/// A signal's band between recorded samples: for each recorded sample and joint, the least,
/// largest and mean value over the control samples it stands for (those since the previous
/// recorded sample, this one included), row-major as the signal. A recording decimated below
/// the control rate shows a chatter in it where the recorded samples alone would alias (a
/// 20 kHz chatter sampled at 1 kHz). Equal to the signal when every control sample is
/// recorded.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SeriesBand {
    /// The least value.
    pub min: Vec<f64>,
    /// The largest value.
    pub max: Vec<f64>,
    /// The mean value.
    pub mean: Vec<f64>,
}

impl SeriesBand {
    fn with_capacity(capacity: usize) -> Self {
        Self {
            min: Vec::with_capacity(capacity),
            max: Vec::with_capacity(capacity),
            mean: Vec::with_capacity(capacity),
        }
    }

    /// Appends one recorded sample's band: `spread`'s (least, largest, summed over `count`
    /// samples) when it holds the sample's values, else the values themselves.
    fn push(&mut self, values: &[f64], spread: Option<([&[f64]; 3], usize)>) {
        match spread {
            Some(([min, max, sum], count)) if count > 0 && min.len() == values.len() => {
                self.min.extend_from_slice(min);
                self.max.extend_from_slice(max);
                let count = count as f64;
                self.mean.extend(sum.iter().map(|x| x / count));
            }
            _ => {
                self.min.extend_from_slice(values);
                self.max.extend_from_slice(values);
                self.mean.extend_from_slice(values);
            }
        }
    }
}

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
    /// The torque's band between recorded samples, N m.
    pub tau_band: SeriesBand,
    /// The sliding variable's band between recorded samples.
    pub s_band: SeriesBand,
    /// The error's band between recorded samples, rad (m for a prismatic joint).
    pub e_band: SeriesBand,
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
            tau_band: SeriesBand::with_capacity(capacity * n),
            s_band: SeriesBand::with_capacity(capacity * n),
            e_band: SeriesBand::with_capacity(capacity * n),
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

    /// Appends one sample, with e = q - q_d and de = dq - dq_d from its series, and the bands
    /// of the torque, s and e over the samples it stands for from `spread` (the sample's own
    /// values without). A sliding variable of another length than the joints' (a custom
    /// controller's) is recorded as it is, its band as its values.
    pub(crate) fn push(&mut self, sample: SampleRef<'_>, spread: Option<&Envelope>) {
        self.t.push(sample.t);
        self.q.extend_from_slice(sample.q);
        self.dq.extend_from_slice(sample.dq);
        self.q_d.extend_from_slice(sample.q_d);
        self.dq_d.extend_from_slice(sample.dq_d);
        let e_start = self.e.len();
        self.e
            .extend(sample.q.iter().zip(sample.q_d).map(|(a, b)| a - b));
        self.de
            .extend(sample.dq.iter().zip(sample.dq_d).map(|(a, b)| a - b));
        self.s.extend_from_slice(sample.s);
        self.tau.extend_from_slice(sample.tau);
        let part = |k: usize| spread.map(|band| (band.signal(k), band.count));
        self.tau_band.push(sample.tau, part(0));
        self.s_band.push(sample.s, part(1));
        self.e_band.push(&self.e[e_start..], part(2));
        self.tau_p.extend_from_slice(sample.tau_p);
    }

    /// Joint `i` of a row-major series.
    pub fn joint<'a>(&self, series: &'a [f64], i: usize) -> impl Iterator<Item = f64> + 'a {
        let n = self.n;
        series.iter().skip(i).step_by(n).copied()
    }
}

/// The least, largest and summed torque, sliding variable and error per joint over the control
/// samples since the last recorded one (see [`SeriesBand`]). No allocation after construction.
#[derive(Clone, Debug)]
pub(crate) struct Envelope {
    /// tau, s and e side by side: `3 n` values each.
    min: Vec<f64>,
    max: Vec<f64>,
    sum: Vec<f64>,
    count: usize,
}

/// Widens the band (`min`, `max`) to hold `x` and adds `x` to `sum`, entry by entry (as many
/// as the shortest holds). Plain comparisons, not f64::min/max: this runs at every control
/// sample, and a NaN state or torque ends the run anyway (its state check).
#[inline]
fn widen(min: &mut [f64], max: &mut [f64], sum: &mut [f64], x: &[f64]) {
    for (((lo, hi), total), &v) in min.iter_mut().zip(max.iter_mut()).zip(sum).zip(x) {
        if v < *lo {
            *lo = v;
        }
        if v > *hi {
            *hi = v;
        }
        *total += v;
    }
}

impl Envelope {
    /// An empty band of `n` joints.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            min: vec![f64::INFINITY; 3 * n],
            max: vec![f64::NEG_INFINITY; 3 * n],
            sum: vec![0.0; 3 * n],
            count: 0,
        }
    }

    /// Adds one control sample's torque, sliding variable and error (`n` values each; an `s`
    /// of another length widens only the entries it has, and is recorded without its band).
    #[inline]
    pub(crate) fn add(&mut self, tau: &[f64], s: &[f64], e: &[f64]) {
        let n = self.min.len() / 3;
        for (k, x) in [tau, s, e].into_iter().enumerate() {
            let span = k * n..(k + 1) * n;
            widen(
                &mut self.min[span.clone()],
                &mut self.max[span.clone()],
                &mut self.sum[span],
                x,
            );
        }
        self.count += 1;
    }

    /// Signal `k`'s (0: tau, 1: s, 2: e) least, largest and summed values, one per joint (an
    /// `s` of another length is recorded without them: [`SeriesBand::push`] checks).
    fn signal(&self, k: usize) -> [&[f64]; 3] {
        let n = self.min.len() / 3;
        let span = k * n..(k + 1) * n;
        [
            &self.min[span.clone()],
            &self.max[span.clone()],
            &self.sum[span],
        ]
    }

    /// Empties the band (its samples were recorded).
    pub(crate) fn clear(&mut self) {
        self.min.fill(f64::INFINITY);
        self.max.fill(f64::NEG_INFINITY);
        self.sum.fill(0.0);
        self.count = 0;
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
    pub(crate) s: &'a [f64],
    pub(crate) tau: &'a [f64],
    pub(crate) tau_p: &'a [f64],
}

/// The last control samples that the recording's decimation skipped, kept in a ring so that a
/// run that stops early can show its last milliseconds sample by sample. It keeps what only
/// the run knows (the sample's index, q, dq, the sliding variable and the torque); its time,
/// q_d, dq_d and tau_p are pure functions of the index that the run computes again when it
/// drains the ring, to the same bits (e and de follow in [`Recording::push`]). No allocation
/// after construction.
#[derive(Clone, Debug)]
pub(crate) struct Tail {
    n: usize,
    capacity: usize,
    /// Per slot, the control sample's index.
    k: Vec<usize>,
    /// Per slot, q, dq, s and tau side by side: `4 n` values.
    rows: Vec<f64>,
    next: usize,
    len: usize,
}

/// One sample kept by a [`Tail`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Kept<'a> {
    pub(crate) k: usize,
    pub(crate) q: &'a [f64],
    pub(crate) dq: &'a [f64],
    pub(crate) s: &'a [f64],
    pub(crate) tau: &'a [f64],
}

impl Tail {
    /// A ring of `capacity` samples of `n` joints.
    pub(crate) fn new(n: usize, capacity: usize) -> Self {
        Self {
            n,
            capacity,
            k: vec![0; capacity],
            rows: vec![0.0; capacity * 4 * n],
            next: 0,
            len: 0,
        }
    }

    /// Keeps control sample `k` (q, dq, s, tau: `n` values each), dropping the oldest when
    /// full.
    pub(crate) fn push(&mut self, k: usize, q: &[f64], dq: &[f64], s: &[f64], tau: &[f64]) {
        if self.capacity == 0 {
            return;
        }
        let (n, slot) = (self.n, self.next);
        self.k[slot] = k;
        let row = &mut self.rows[slot * 4 * n..(slot + 1) * 4 * n];
        let (row_q, rest) = row.split_at_mut(n);
        let (row_dq, rest) = rest.split_at_mut(n);
        let (row_s, row_tau) = rest.split_at_mut(n);
        // The state and torque in one loop over the joints (a few values: no call to memcpy
        // per series); the sliding variable on its own, zipped, so that one of another length
        // (a custom controller's) can neither make this panic nor shift the other series.
        let state = q.iter().zip(dq).zip(tau);
        let rows = row_q
            .iter_mut()
            .zip(row_dq.iter_mut())
            .zip(row_tau.iter_mut());
        for (((a, b), d), ((x, y), w)) in rows.zip(state) {
            (*a, *b, *d) = (*x, *y, *w);
        }
        for (c, z) in row_s.iter_mut().zip(s) {
            *c = *z;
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

    /// The kept samples, oldest first.
    pub(crate) fn kept(&self) -> impl Iterator<Item = Kept<'_>> {
        let n = self.n;
        let capacity = self.capacity.max(1);
        let start = (self.next + capacity - self.len) % capacity;
        (0..self.len).map(move |j| {
            let slot = (start + j) % capacity;
            let row = &self.rows[slot * 4 * n..(slot + 1) * 4 * n];
            Kept {
                k: self.k[slot],
                q: &row[..n],
                dq: &row[n..2 * n],
                s: &row[2 * n..3 * n],
                tau: &row[3 * n..],
            }
        })
    }
}

//! Performance figures of a run, accumulated online at every control sample (so that they do
//! not depend on how finely the run is recorded).

/// What a run reports, per joint unless noted, in each joint's SI units: a position error in
/// rad for a revolute joint and m for a prismatic one, an effort in N m or N. Reports convert
/// (Table I is in degrees).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// sqrt(mean over the run of e_i^2), rad or m (Table I, in degrees).
    pub rmse: Vec<f64>,
    /// max |e_i| after `transient_end`, rad or m.
    pub max_abs_e_after: Vec<f64>,
    /// The time after which `max_abs_e_after` is taken, s.
    pub transient_end: f64,
    /// RMS effort, N m or N.
    pub rms_tau: Vec<f64>,
    /// Peak |tau|, N m or N.
    pub max_abs_tau: Vec<f64>,
    /// Total variation of the effort per second, sum_k |tau_k - tau_k-1| / T, N m/s or N/s:
    /// a chattering figure.
    pub torque_tv_per_s: Vec<f64>,
    /// The first time at which ||s|| (or ||sigma||) enters the band and stays in it to the end
    /// of the run; `None` if it is outside at the end.
    pub reach_time_s: Option<f64>,
    /// The band for `reach_time_s`, in the sliding variable's units.
    pub reach_band: f64,
    /// The number of control samples the figures are taken over.
    pub samples: usize,
}

impl Metrics {
    /// The first per-joint figure that is not finite, as (its name, the joint's index), or
    /// `None` when every one is finite (as in any run whose errors and torques stay within
    /// about 1e150; beyond, their squares overflow).
    pub fn first_non_finite(&self) -> Option<(&'static str, usize)> {
        [
            ("RMS error", &self.rmse),
            ("max |e| after the transient", &self.max_abs_e_after),
            ("RMS torque", &self.rms_tau),
            ("peak torque", &self.max_abs_tau),
            ("torque variation", &self.torque_tv_per_s),
        ]
        .into_iter()
        .find_map(|(name, v)| v.iter().position(|x| !x.is_finite()).map(|j| (name, j)))
    }
}

/// Online accumulator of [`Metrics`].
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    n: usize,
    transient_end: f64,
    band: f64,
    samples: usize,
    sum_e2: Vec<f64>,
    max_e_after: Vec<f64>,
    sum_tau2: Vec<f64>,
    max_tau: Vec<f64>,
    tv: Vec<f64>,
    last_tau: Vec<f64>,
    t_first: f64,
    t_last: f64,
    entered_at: Option<f64>,
}

impl MetricsAccumulator {
    /// An accumulator for `n` joints; the steady-state error is taken from `transient_end`
    /// (s) on, the reaching time for the band `band` of the sliding variable's norm.
    pub fn new(n: usize, transient_end: f64, band: f64) -> Self {
        Self {
            n,
            transient_end,
            band,
            samples: 0,
            sum_e2: vec![0.0; n],
            max_e_after: vec![0.0; n],
            sum_tau2: vec![0.0; n],
            max_tau: vec![0.0; n],
            tv: vec![0.0; n],
            last_tau: vec![0.0; n],
            t_first: 0.0,
            t_last: 0.0,
            entered_at: None,
        }
    }

    /// Adds one control sample: tracking error `e` (rad or m), sliding variable `s`, applied torque.
    pub fn add(&mut self, t: f64, e: &[f64], s: &[f64], tau: &[f64]) {
        let n = self.n;
        let (e, tau) = (&e[..n], &tau[..n]);
        if self.samples == 0 {
            self.t_first = t;
            self.last_tau.copy_from_slice(tau);
        }
        self.t_last = t;
        self.samples += 1;
        let after = t >= self.transient_end;
        // The joints by iterators over slices of one length (no bounds check per entry).
        let sums = self.sum_e2.iter_mut().zip(&mut self.sum_tau2);
        let peaks = self.max_e_after.iter_mut().zip(&mut self.max_tau);
        let changes = self.tv.iter_mut().zip(&mut self.last_tau);
        for ((((sum_e2, sum_tau2), (max_e, max_tau)), (tv, last)), (&e, &tau)) in
            sums.zip(peaks).zip(changes).zip(e.iter().zip(tau))
        {
            *sum_e2 += e * e;
            if after {
                *max_e = max_e.max(e.abs());
            }
            *sum_tau2 += tau * tau;
            *max_tau = max_tau.max(tau.abs());
            *tv += (tau - *last).abs();
            *last = tau;
        }
        let s_norm = s.iter().map(|x| x * x).sum::<f64>().sqrt();
        if s_norm <= self.band {
            self.entered_at.get_or_insert(t);
        } else {
            self.entered_at = None;
        }
    }

    /// The figures over the samples so far; `duration` is the run's length, s.
    pub fn finish(&self, duration: f64) -> Metrics {
        let count = self.samples.max(1) as f64;
        Metrics {
            rmse: self.sum_e2.iter().map(|s| (s / count).sqrt()).collect(),
            max_abs_e_after: self.max_e_after.clone(),
            transient_end: self.transient_end,
            rms_tau: self.sum_tau2.iter().map(|s| (s / count).sqrt()).collect(),
            max_abs_tau: self.max_tau.clone(),
            torque_tv_per_s: self.tv.iter().map(|v| v / duration).collect(),
            reach_time_s: self.entered_at,
            reach_band: self.band,
            samples: self.samples,
        }
    }
}

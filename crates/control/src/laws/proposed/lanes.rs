//! The proposed law (6)-(7) over the lanes of a batch (see [`crate::laws::lanes`]): the steps
//! of [`Proposed`]'s `compute` with the runs side by side. The common case: every s_i nonzero
//! and a finite torque.

use crate::laws::lanes::{LaneInputs, W};
use crate::laws::proposed::Proposed;
use crate::trajectory::Reference;

/// The gains of the batch's runs of the proposed law, lane by lane, with their inputs and
/// outputs at the current sample (joint-major: `x[i][lane]`).
pub(crate) struct ProposedLanes {
    /// The lanes whose run is the proposed law.
    served: [bool; W],
    lambda: Vec<[f64; W]>,
    /// -K_v (the law's `-kv * tau_s`, with the negation first).
    minus_kv: Vec<[f64; W]>,
    kp: Vec<[f64; W]>,
    lambda_s: Vec<[f64; W]>,
    mu_s: Vec<[f64; W]>,
    inputs: LaneInputs,
    /// The outputs of the lanes in the common case: s of (4) and the torque.
    s: Vec<[f64; W]>,
    tau: Vec<[f64; W]>,
}

impl ProposedLanes {
    /// The lanes of `laws` (lane by lane; `None`: another law) on `n` joints, or `None` when no
    /// lane is served.
    pub(crate) fn new(laws: &[Option<&Proposed>], n: usize) -> Option<Self> {
        let per_joint = || vec![[0.0; W]; n];
        let mut lanes = Self {
            served: [false; W],
            lambda: per_joint(),
            minus_kv: per_joint(),
            kp: per_joint(),
            lambda_s: per_joint(),
            mu_s: per_joint(),
            inputs: LaneInputs::new(n),
            s: per_joint(),
            tau: per_joint(),
        };
        for (lane, law) in laws.iter().enumerate().take(W) {
            let Some(law) = law.filter(|law| law.s.len() == n) else {
                continue;
            };
            let g = &law.gains;
            lanes.served[lane] = true;
            for i in 0..n {
                lanes.lambda[i][lane] = g.lambda[i];
                lanes.minus_kv[i][lane] = -g.kv[i];
                lanes.kp[i][lane] = g.kp[i];
                lanes.lambda_s[i][lane] = g.lambda_s[i];
                lanes.mu_s[i][lane] = g.mu_s[i];
            }
        }
        lanes.served.contains(&true).then_some(lanes)
    }

    /// Whether lane `lane` is computed here.
    pub(crate) fn serves(&self, lane: usize) -> bool {
        self.served.get(lane).copied().unwrap_or(false)
    }

    /// Lane `lane`'s inputs at this sample: the measured state and the reference.
    pub(crate) fn set_inputs(&mut self, lane: usize, q: &[f64], dq: &[f64], reference: &Reference) {
        if self.serves(lane) {
            self.inputs.set(lane, q, dq, reference);
        }
    }

    /// The torque of every lane whose inputs were set, by the steps of the law alone.
    pub(crate) fn compute(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.compute_avx2() };
            return;
        }
        self.compute_body();
    }

    /// [`Self::compute`] compiled for AVX2 (without fused multiply-add: the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn compute_avx2(&mut self) {
        self.compute_body();
    }

    #[inline(always)]
    fn compute_body(&mut self) {
        let n = self.s.len();
        let mut ready = self.inputs.ready;
        // s = de + Lambda e of (4), and ||s||^2 summed joint by joint from +0.
        let mut norm2 = [0.0; W];
        for i in 0..n {
            let (e, de) = self.inputs.errors(i);
            for l in 0..W {
                let s = de[l] + self.lambda[i][l] * e[l];
                self.s[i][l] = s;
                norm2[l] += s * s;
                ready[l] &= s != 0.0;
            }
        }
        let mut norm = [0.0; W];
        for l in 0..W {
            norm[l] = norm2[l].sqrt();
        }
        for i in 0..n {
            // tau_s,i of (7) by the scalar law's own function, lane by lane (its exp and ln
            // calls are per lane anyway); a lane left to its law alone (s_i = 0, or not
            // running) skips it.
            let mut tau_s = [0.0; W];
            for l in 0..W {
                if ready[l] {
                    tau_s[l] = super::tau_s(self.s[i][l], self.lambda_s[i][l], self.mu_s[i][l]);
                }
            }
            for l in 0..W {
                let tau = self.minus_kv[i][l] * tau_s[l] - self.kp[i][l] * norm[l] * self.s[i][l];
                ready[l] &= tau.is_finite();
                self.tau[i][l] = tau;
            }
        }
        self.inputs.ready = ready;
    }

    /// Lane `lane`'s result, if [`Self::compute`] computed it: writes its torque into `tau`
    /// and leaves `law` as its `compute` leaves it (its s), then returns true; false (nothing
    /// written) when the lane is to be computed alone. Clears the lane's inputs.
    pub(crate) fn take(&mut self, lane: usize, law: &mut Proposed, tau: &mut [f64]) -> bool {
        let n = self.s.len();
        let ready = lane < W && std::mem::take(&mut self.inputs.ready[lane]);
        if !ready || law.s.len() != n || tau.len() != n {
            return false;
        }
        for i in 0..n {
            law.s[i] = self.s[i][lane];
            tau[i] = self.tau[i][lane];
        }
        true
    }
}

//! SFSSMC over the lanes of a batch (see [`crate::laws::lanes`]): the steps of
//! [`Sfssmc::torque`] with the runs side by side. The common case: every |e_i| and |sigma_i|
//! nonzero and finite, the nominal terms given (by the batch's
//! [`crate::bias_lanes::BiasLanes`]) and finite, and a finite torque.

use crate::laws::lanes::{LaneInputs, W};
use crate::laws::sfssmc::{Phi, Sfssmc, half_integer_power, power_and_rate, sign};
use crate::trajectory::Reference;

/// The gains of the batch's SFSSMC runs, lane by lane, with their inputs and outputs at the
/// current sample (joint-major: `x[i][lane]`).
pub(crate) struct SfssmcLanes {
    /// The lanes whose run is an SFSSMC with nominal terms given by the batch.
    served: [bool; W],
    /// Each lane's phi (the first served lane's in the others).
    phi: [Phi; W],
    r: [f64; W],
    a0: [f64; W],
    a1: [f64; W],
    h0: [f64; W],
    nu: [[f64; W]; 2],
    /// Each lane's half-integer nu as 2 nu (see `half_integer_power`).
    halves: [[Option<u32>; 2]; W],
    /// The halves when every served lane has the same ones, both half-integers.
    common_halves: Option<[u32; 2]>,
    c1: Vec<[f64; W]>,
    c2: Vec<[f64; W]>,
    /// `c2 * r` (the scalar law's `c2 * r * e_r1`, evaluated left to right).
    c2_r: Vec<[f64; W]>,
    k1: Vec<[f64; W]>,
    k2: Vec<[f64; W]>,
    damping: Vec<[f64; W]>,
    /// The inputs: measured state, reference, nominal terms.
    inputs: LaneInputs,
    bias: Vec<[f64; W]>,
    /// The outputs of the lanes in the common case.
    sigma: Vec<[f64; W]>,
    v: Vec<[f64; W]>,
    tau: Vec<[f64; W]>,
}

impl SfssmcLanes {
    /// The lanes of `laws` (lane by lane; `None`: not an SFSSMC run or its nominal terms are
    /// not batched) on `n` joints, or `None` when no lane is served.
    pub(crate) fn new(laws: &[Option<&Sfssmc>], n: usize) -> Option<Self> {
        let per_joint = || vec![[0.0; W]; n];
        let first = laws.iter().flatten().find(|law| law.sigma.len() == n)?;
        let mut lanes = Self {
            served: [false; W],
            phi: [first.phi; W],
            r: [0.0; W],
            a0: [0.0; W],
            a1: [0.0; W],
            h0: [0.0; W],
            nu: [[0.0; W]; 2],
            halves: [[None; 2]; W],
            common_halves: None,
            c1: per_joint(),
            c2: per_joint(),
            c2_r: per_joint(),
            k1: per_joint(),
            k2: per_joint(),
            damping: per_joint(),
            inputs: LaneInputs::new(n),
            bias: per_joint(),
            sigma: per_joint(),
            v: per_joint(),
            tau: per_joint(),
        };
        let mut halves = Vec::new();
        for (lane, law) in laws.iter().enumerate().take(W) {
            let Some(law) = law.filter(|law| law.sigma.len() == n) else {
                continue;
            };
            let (g, phi) = (&law.gains, &law.phi);
            lanes.served[lane] = true;
            lanes.phi[lane] = *phi;
            lanes.r[lane] = g.r;
            lanes.a0[lane] = g.a0;
            lanes.a1[lane] = g.a1;
            lanes.h0[lane] = g.h0();
            lanes.nu[0][lane] = g.nu1;
            lanes.nu[1][lane] = g.nu2;
            lanes.halves[lane] = law.nu_halves;
            halves.push(law.nu_halves);
            let joints = law.nominal.model.joints();
            for i in 0..n {
                lanes.c1[i][lane] = g.c1[i];
                lanes.c2[i][lane] = g.c2[i];
                lanes.c2_r[i][lane] = g.c2[i] * g.r;
                lanes.k1[i][lane] = g.k1[i];
                lanes.k2[i][lane] = g.k2[i];
                lanes.damping[i][lane] = joints[i].damping;
            }
        }
        let first = *halves.first()?;
        lanes.common_halves = match first {
            [Some(m1), Some(m2)] if halves.iter().all(|h| *h == first) => Some([m1, m2]),
            _ => None,
        };
        Some(lanes)
    }

    /// Whether lane `lane` is computed here.
    pub(crate) fn serves(&self, lane: usize) -> bool {
        self.served.get(lane).copied().unwrap_or(false)
    }

    /// Lane `lane`'s inputs at this sample: the measured state, the reference and the nominal
    /// terms C(q, dq) dq + g(q) at that state. A lane not served, or whose terms are not all
    /// finite (its law computes them itself), is left to be computed alone.
    pub(crate) fn set_inputs(
        &mut self,
        lane: usize,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        bias: &[f64],
    ) {
        let n = self.bias.len();
        if !self.serves(lane) || bias.len() != n || !self.inputs.set(lane, q, dq, reference) {
            return;
        }
        for i in 0..n {
            self.bias[i][lane] = bias[i];
        }
        self.inputs.ready[lane] = bias.iter().all(|b| b.is_finite());
    }

    /// The torque of every lane whose inputs were set, by the steps of [`Sfssmc::torque`].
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
        let n = self.bias.len();
        let inputs = &self.inputs;
        let mut ready = inputs.ready;
        // |dq|^2 summed joint by joint, as the scalar law's iterator sum.
        let mut rho = [0.0; W];
        for i in 0..n {
            for l in 0..W {
                let x = inputs.dq[i][l] * inputs.dq[i][l];
                rho[l] = if i == 0 { x } else { rho[l] + x };
            }
        }
        for l in 0..W {
            rho[l] = self.a0[l] + self.a1[l] * rho[l];
        }
        for i in 0..n {
            let (e, de) = inputs.errors(i);
            let mut a = [0.0; W];
            for l in 0..W {
                a[l] = e[l].abs();
            }
            // phi and |e|^r with their derivatives from one logarithm, by the scalar law's own
            // functions lane by lane (their exp and ln calls are per lane anyway); a lane left
            // to its law alone (or not running) skips them.
            let mut sigma = [0.0; W];
            let mut dphi = [0.0; W];
            let mut e_r1 = [0.0; W];
            for l in 0..W {
                ready[l] &= a[l] > 0.0 && a[l] < f64::INFINITY;
                if ready[l] {
                    let ln_a = a[l].ln();
                    let (phi, d) = self.phi[l].value_and_derivative_ln(e[l], ln_a);
                    let (e_r, rate) = power_and_rate(a[l], ln_a, self.r[l]);
                    dphi[l] = d;
                    e_r1[l] = rate;
                    sigma[l] = de[l] + self.c1[i][l] * phi + self.c2[i][l] * (sign(e[l]) * e_r);
                }
            }
            // sig^nu(|sigma|) for both nu: by a square root and multiplications for half-integers.
            let (mut a_s, mut sign_s) = ([0.0; W], [0.0; W]);
            for l in 0..W {
                a_s[l] = sigma[l].abs();
                sign_s[l] = sign(sigma[l]);
                ready[l] &= sigma[l] != 0.0;
            }
            let mut powers = [[0.0; W]; 2];
            match self.common_halves {
                Some(ms) => {
                    for (power, m) in powers.iter_mut().zip(ms) {
                        for l in 0..W {
                            power[l] = if m % 2 == 1 { a_s[l].sqrt() } else { 1.0 };
                        }
                        for _ in 0..m / 2 {
                            for l in 0..W {
                                power[l] *= a_s[l];
                            }
                        }
                    }
                }
                None => {
                    for l in (0..W).filter(|&l| ready[l]) {
                        let halves = self.halves[l];
                        let ln_s = if halves.iter().all(Option::is_some) {
                            0.0
                        } else {
                            a_s[l].ln()
                        };
                        for j in 0..2 {
                            powers[j][l] = match halves[j] {
                                Some(m) => half_integer_power(a_s[l], m),
                                None => (self.nu[j][l] * ln_s).exp(),
                            };
                        }
                    }
                }
            }
            for l in 0..W {
                let (sig_nu1, sig_nu2) = (sign_s[l] * powers[0][l], sign_s[l] * powers[1][l]);
                let v = inputs.ddq_d[i][l]
                    - self.c1[i][l] * dphi[l] * de[l]
                    - self.c2_r[i][l] * e_r1[l] * de[l]
                    - self.k1[i][l] * sig_nu1
                    - self.k2[i][l] * sig_nu2
                    - rho[l] * sign_s[l];
                let tau = self.h0[l] * v + self.bias[i][l] + self.damping[i][l] * inputs.dq[i][l];
                ready[l] &= tau.is_finite();
                self.sigma[i][l] = sigma[l];
                self.v[i][l] = v;
                self.tau[i][l] = tau;
            }
        }
        self.inputs.ready = ready;
    }

    /// Lane `lane`'s result, if [`Self::compute`] computed it: writes its torque into `tau`
    /// and leaves `law` as [`Sfssmc::torque`] leaves it (its sliding variable, its nominal
    /// terms), then returns true; false (nothing written) when the lane is to be computed
    /// alone. Clears the lane's inputs for the next sample.
    pub(crate) fn take(&mut self, lane: usize, law: &mut Sfssmc, tau: &mut [f64]) -> bool {
        let n = self.bias.len();
        let ready = lane < W && std::mem::take(&mut self.inputs.ready[lane]);
        if !ready || law.sigma.len() != n || tau.len() != n || law.nominal.bias.len() != n {
            return false;
        }
        for i in 0..n {
            law.sigma[i] = self.sigma[i][lane];
            law.v[i] = self.v[i][lane];
            law.nominal.bias[i] = self.bias[i][lane];
            tau[i] = self.tau[i][lane];
        }
        true
    }
}

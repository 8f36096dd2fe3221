//! A starter scenario for any URDF: a trajectory inside the joint ranges and the rated speeds
//! and accelerations, a small perturbation, and every registered controller with gains chosen
//! from the model, written as a commented TOML file that loads like any other scenario.
//!
//! How the gains are chosen (the file repeats it beside each value). Along the reference
//! q_d(t), sampled at 200 instants, the generator evaluates H(q_d), H^-1(q_d) and the inverse
//! dynamics tau_ref(t) = RNEA(q_d, dq_d, ddq_d) + D dq_d; from them:
//! - M_i = max_t H_ii, the largest inertia joint i sees, and
//!   kappa = max_t lambda_max(H^-1 diag(M)) >= 1, how much lighter the lightest motion is;
//! - a closed-loop bandwidth w = min(10 rad/s, 0.1 / (T kappa)) at the control period T, so
//!   that a law whose joint-space gain is 2 w diag(M) moves the fastest closed-loop mode by at
//!   most 0.2 per period (a sampled loop is unstable near 2);
//! - tau_i = max_t |tau_ref,i|, the torque tracking needs, and p_i the perturbation's amplitude.
//!
//! Per law, with the baselines at their own bandwidth w_b = min(50 rad/s, 0.1 / (T kappa))
//! ([`BASELINE_BANDWIDTH`]; the sliding-mode laws keep w, whose 10 rad/s is the paper's Lambda):
//! PD + gravity Kp = w_b^2 M, Kd = 2 w_b M; computed torque Kp = w_ct^2, Kd = 2 w_ct with
//! w_ct = min(50 rad/s, 0.1 / T) (the model linearises its loop: its modes are w_ct whatever H); the
//! boundary-layer SMC Lambda = w_b, K = 1.5 p + 0.05 tau + 0.05 w_b^2 M, phi = K / (2 w_b M) (its
//! linear gain inside the layer is 2 w_b M); the proposed law Lambda = w,
//! K_v = 1.5 (tau + p) + 0.05 w^2 M (the sign term must cover every torque the model-free law
//! does not compute), K_p = K_v / 100, lambda_s = 2, mu_s = 0.1 (the paper's, condition (8)
//! holds); the SFSSMC with H0 = 2 / (gamma1 + gamma2) the harmonic mean of the extreme
//! eigenvalues of H along the reference (gamma1 = 1 / lambda_max, gamma2 = 1 / lambda_min),
//! C1 = C2 = 0.3 w, K1 = K2 = 0.5 w (the paper's 3 and 5 at w = 10), rho = a0 with
//! a0 = 1.5 max_t max_i (|((H - H0 I) ddq_d)_i| + p_i) / H0 (the acceleration its constant H0
//! cannot supply), a1 = 0 (C is the model's), and the paper's exponents.
//!
//! The analytic plant's RK4 step is a quarter of the control period, or finer where the joint
//! damping is stiff: h lambda_max(H^-1 D) <= 2 along the reference (`RK4_DAMPING_STEP`;
//! RK4 is stable on the negative real axis up to about 2.79).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use control::laws::pd_gravity::PdSpec;
use control::laws::slotine_li::SlotineLiSpec;
use control::{Gain, LawSpec, Reference, Trajectory};
use dynamics::{Data, JointKind, Model};
use nalgebra::{DMatrix, DVector};

use crate::error::{ScenarioError, StudyError};
use crate::scenario::Scenario;

/// The starter's run settings.
#[derive(Clone, Debug)]
pub struct StarterOptions {
    /// Control rate, Hz.
    pub control_rate: f64,
    /// Duration, s.
    pub duration: f64,
    /// Load the URDF with its unphysical inertias balanced ([`dynamics::UrdfOptions`]), and
    /// write `balance_inertia = true` into the scenario.
    pub balance_inertia: bool,
}

impl Default for StarterOptions {
    /// 2 kHz for 6 s, the URDF as it is.
    fn default() -> Self {
        Self {
            control_rate: 2000.0,
            duration: 6.0,
            balance_inertia: false,
        }
    }
}

/// Frequencies (rad/s) and relative amplitudes of every joint's sum of sines.
const OMEGA: [f64; 3] = [0.4, 0.7, 1.1];
const SHARE: [f64; 3] = [0.5, 0.3, 0.2];
/// Samples of the reference the gains are computed from.
const SAMPLES: usize = 200;

fn vector(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{}", round(*x))).collect();
    format!("[{}]", items.join(", "))
}

/// Six significant digits: the file is for people to read and edit.
fn round(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let digits = 6 - 1 - x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    (x * scale).round() / scale
}

/// Per-joint centre and total amplitude of the reference: inside the range (30 % of its
/// half-width, at most 0.3 rad or 0.05 m), within half the rated speed and acceleration.
fn reference_shape(model: &Model) -> (Vec<f64>, Vec<f64>) {
    let speed_factor: f64 = SHARE.iter().zip(OMEGA).map(|(a, w)| a * w).sum();
    let accel_factor: f64 = SHARE.iter().zip(OMEGA).map(|(a, w)| a * w * w).sum();
    model
        .joints()
        .iter()
        .map(|j| {
            let l = &j.limits;
            let cap = match j.kind {
                JointKind::Revolute => 0.3,
                JointKind::Prismatic => 0.05,
            };
            let (centre, mut amplitude) = if l.has_finite_range() {
                (
                    0.5 * (l.lower + l.upper),
                    (0.3 * 0.5 * (l.upper - l.lower)).min(cap),
                )
            } else if j.kind == JointKind::Revolute {
                // Continuous, or an empty range (unknown): swing about the URDF's position.
                (if l.lower.is_finite() { l.lower } else { 0.0 }, cap)
            } else {
                // A prismatic joint without a range: hold it where the URDF puts it.
                (if l.lower.is_finite() { l.lower } else { 0.0 }, 0.0)
            };
            if l.velocity.is_finite() {
                amplitude = amplitude.min(0.5 * l.velocity / speed_factor);
            }
            if l.acceleration.is_finite() {
                amplitude = amplitude.min(0.5 * l.acceleration / accel_factor);
            }
            (centre, amplitude)
        })
        .unzip()
}

/// What the gains are computed from.
struct ModelStats {
    /// M_i = max_t H_ii.
    m: Vec<f64>,
    /// max_t lambda_max(H^-1 diag(M)).
    kappa: f64,
    /// max_t |tau_ref,i|.
    tau: Vec<f64>,
    lambda_min: f64,
    lambda_max: f64,
    /// max_t lambda_max(H^-1 D), 1/s: the fastest decay the joint damping gives a motion, which
    /// RK4 follows stably only at steps below about 2.8 over it.
    damping_rate: f64,
    /// The joints of the motion that decays at `damping_rate`, with their components.
    damping_mode: Vec<(String, f64)>,
    /// H, H^-1 (when H is invertible) and ddq_d at every sample of the reference, for the
    /// SFSSMC's missing acceleration and the switching terms' step.
    samples: Vec<ReferenceSample>,
}

struct ReferenceSample {
    h: DMatrix<f64>,
    h_inverse: Option<DMatrix<f64>>,
    ddq: Vec<f64>,
}

fn model_stats(
    model: &Model,
    trajectory: &Trajectory,
    t0: f64,
    duration: f64,
) -> Result<ModelStats, StudyError> {
    let n = model.dof();
    let mut data = Data::new(model);
    let mut r = Reference::zeros(n);
    let mut stats = ModelStats {
        m: vec![0.0; n],
        kappa: 1.0,
        tau: vec![0.0; n],
        lambda_min: f64::INFINITY,
        lambda_max: 0.0,
        damping_rate: 0.0,
        damping_mode: Vec::new(),
        samples: Vec::with_capacity(SAMPLES + 1),
    };
    let damping = model.damping();
    for k in 0..=SAMPLES {
        let t = t0 + duration * k as f64 / SAMPLES as f64;
        trajectory.sample(t, &mut r);
        let tau = model.rnea(&mut data, &r.q, &r.dq, &r.ddq)?;
        for i in 0..n {
            stats.tau[i] = stats.tau[i].max((tau[i] + damping[i] * r.dq[i]).abs());
        }
        let e = model.inertia_eigenvalues(&mut data, &r.q)?;
        let h = data.h().clone();
        for i in 0..n {
            stats.m[i] = stats.m[i].max(h[(i, i)]);
        }
        // (A NaN eigenvalue, which a finite model never gives, would fail the test too.)
        let regular = e.min() > SINGULAR_RATIO * e.max();
        if !regular {
            return Err(singular_inertia(model, &h, t));
        }
        stats.lambda_min = stats.lambda_min.min(e.min());
        stats.lambda_max = stats.lambda_max.max(e.max());
        stats.samples.push(ReferenceSample {
            h_inverse: h.clone().try_inverse(),
            h,
            ddq: r.ddq.clone(),
        });
    }
    // kappa = max_t lambda_max(H^-1 M), at least 1; lambda_max(H^-1 D) (D diagonal, >= 0).
    stats.kappa = stats
        .kappa
        .max(max_eigenvalue_of_inverse_times(&stats.samples, &stats.m));
    if let Some((rate, x)) = fastest_mode(&stats.samples, &damping) {
        stats.damping_rate = rate;
        stats.damping_mode = mode_joints(model, &x);
    }
    Ok(stats)
}

/// The smallest ratio of H's extreme eigenvalues a reference sample may have: below it the
/// forward dynamics lose twelve of their sixteen digits, and the gains and the RK4 step built
/// on H^-1 become absurd. (The full iCub's point-mass head on a three-axis neck gives 4e-18 at
/// q = 0; along the starter's reference its smallest eigenvalue is 4.5e-10 kg m^2, which is
/// accepted and makes the joint damping stiff instead: see [`STIFF_SUBSTEPS`].)
const SINGULAR_RATIO: f64 = 1e-12;

/// The error for a reference sample at `t` whose mass matrix `h` is singular, naming the
/// joints of its null motion.
fn singular_inertia(model: &Model, h: &DMatrix<f64>, t: f64) -> StudyError {
    let eigen = h.clone().symmetric_eigen();
    let (smallest_at, smallest) = eigen.eigenvalues.argmin();
    let mode = mode_joints(model, &eigen.eigenvectors.column(smallest_at).into_owned());
    StudyError::SingularInertia {
        origin: model.origin().to_string(),
        t,
        smallest,
        largest: eigen.eigenvalues.max(),
        ratio: SINGULAR_RATIO,
        mode,
    }
}

/// max over the samples of lambda_max(H^-1 diag(d)) for d >= 0: lambda_max(R H^-1 R) with
/// R = diag(d)^1/2, a symmetric matrix; 0 when no sample's H is invertible.
fn max_eigenvalue_of_inverse_times(samples: &[ReferenceSample], d: &[f64]) -> f64 {
    largest_of_inverse_times(samples, d).map_or(0.0, |(lambda, _)| lambda)
}

/// R H^-1 R for a sample's H^-1, R = diag(d)^1/2 given as `root`.
fn scaled_inverse(inverse: &DMatrix<f64>, root: &DVector<f64>) -> DMatrix<f64> {
    let n = root.len();
    DMatrix::from_fn(n, n, |i, j| root[i] * inverse[(i, j)] * root[j])
}

/// The largest lambda_max(H^-1 diag(d)) over the samples, when positive, and the sample's
/// H^-1 (eigenvalues only: the motion is computed once, for that sample, by
/// [`fastest_mode`]).
fn largest_of_inverse_times<'s>(
    samples: &'s [ReferenceSample],
    d: &[f64],
) -> Option<(f64, &'s DMatrix<f64>)> {
    let root = DVector::from_iterator(d.len(), d.iter().map(|x| x.sqrt()));
    let mut best: Option<(f64, &DMatrix<f64>)> = None;
    for inverse in samples.iter().filter_map(|s| s.h_inverse.as_ref()) {
        let lambda = scaled_inverse(inverse, &root).symmetric_eigenvalues().max();
        if lambda > best.map_or(0.0, |(b, _)| b) {
            best = Some((lambda, inverse));
        }
    }
    best
}

/// The largest eigenvalue of H^-1 diag(d) over the samples (d >= 0), when positive, and its
/// eigenvector x (unit length), the motion it belongs to: with R = diag(d)^1/2 and
/// R H^-1 R y = lambda y, x is along H^-1 R y (then H^-1 diag(d) x = H^-1 R (R H^-1 R y) =
/// lambda x).
fn fastest_mode(samples: &[ReferenceSample], d: &[f64]) -> Option<(f64, DVector<f64>)> {
    let (lambda, inverse) = largest_of_inverse_times(samples, d)?;
    let root = DVector::from_iterator(d.len(), d.iter().map(|x| x.sqrt()));
    let eigen = scaled_inverse(inverse, &root).symmetric_eigen();
    let (k, _) = eigen.eigenvalues.argmax();
    let x = inverse * root.component_mul(&eigen.eigenvectors.column(k));
    let norm = x.norm();
    Some((lambda, if norm > 0.0 { x / norm } else { x }))
}

/// The joints of a motion `x` (unit length) with their components of magnitude at least 0.1,
/// largest first.
fn mode_joints(model: &Model, x: &DVector<f64>) -> Vec<(String, f64)> {
    let mut mode: Vec<(String, f64)> = model
        .joints()
        .iter()
        .zip(x.iter())
        .filter(|(_, w)| w.abs() >= 0.1)
        .map(|(joint, &w)| (joint.name.clone(), w))
        .collect();
    mode.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    mode
}

/// `joint weight, ...` of a motion.
fn mode_text(mode: &[(String, f64)]) -> String {
    mode.iter()
        .map(|(joint, w)| format!("{joint} {w:.2}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The reference of the starter and what the model does along it: the same at every
/// control rate tried.
struct Basis {
    offset: Vec<f64>,
    amplitude_rows: Vec<Vec<f64>>,
    phase_rows: Vec<Vec<f64>>,
    trajectory: Trajectory,
    stats: ModelStats,
}

impl Basis {
    fn new(model: &Model, duration: f64) -> Result<Self, StudyError> {
        let n = model.dof();
        let (offset, amplitude) = reference_shape(model);
        let amplitude_rows: Vec<Vec<f64>> = amplitude
            .iter()
            .map(|a| SHARE.iter().map(|s| s * a).collect())
            .collect();
        let phase_rows: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..OMEGA.len())
                    .map(|k| 0.4 * i as f64 + 1.1 * k as f64)
                    .collect()
            })
            .collect();
        let trajectory = Trajectory::SumOfSines {
            offset: offset.clone(),
            omega: OMEGA.to_vec(),
            amplitude: amplitude_rows.clone(),
            phase: phase_rows.clone(),
        };
        let stats = model_stats(model, &trajectory, 0.0, duration)?;
        Ok(Self {
            offset,
            amplitude_rows,
            phase_rows,
            trajectory,
            stats,
        })
    }
}

/// Control rates tried, from `StarterOptions::control_rate` up, Hz.
const FASTER_RATES: [f64; 3] = [5e3, 10e3, 20e3];
/// The largest velocity change a switching term may make in one control period, rad/s: well
/// below |s| = 1, past which the proposed law's gain grows like |s|^(lambda_s / mu_s).
const SWITCH_STEP: f64 = 0.1;
/// The velocity change per period beyond which the starter warns that the sliding-mode laws
/// may fail, rad/s: half of |s| = 1 (the 7-joint test arm runs every law at 0.105; iCub's
/// proposed law diverges in 0.04 s at 1.52).
const SWITCH_WARNING: f64 = 0.5;
/// The largest h lambda_max(H^-1 D) the starter gives RK4 (stable up to about 2.79 on the
/// negative real axis; the controllers' velocity feedback adds to the joint damping).
const RK4_DAMPING_STEP: f64 = 2.0;

/// RK4 steps a control period beyond which the starter's file says which joints make the
/// damping stiff and how to run faster.
const STIFF_SUBSTEPS: f64 = 1000.0;

/// The starter scenario of `model` as TOML text; `urdf` is written as the file's `urdf` key.
/// The control rate is `options.control_rate`, or the first of 5, 10 and 20 kHz at which the
/// switching terms of the sliding-mode laws change the velocity of any joint by at most
/// 0.1 rad/s per period (a light joint coupled to heavy ones needs a faster loop); when even
/// 20 kHz leaves it above 0.5 rad/s, the text starts with a `# Warning:` line saying so and
/// what brings it down.
pub fn starter_toml(
    model: &Model,
    urdf: &Path,
    options: &StarterOptions,
) -> Result<String, StudyError> {
    Ok(starter_toml_checked(model, urdf, options)?.0)
}

/// Where the starter's fastest rate left the switching terms' velocity change per period above
/// [`SWITCH_WARNING`].
struct SwitchLimit {
    /// The control rate taken, Hz.
    rate: f64,
    /// The velocity change per period there, rad/s.
    step: f64,
}

impl SwitchLimit {
    /// What the user of the starter scenario should hear.
    fn warning(&self) -> String {
        format!(
            "the starter's sliding-mode gains change a joint's velocity by up to {:.3} rad/s in one control period at {} kHz (the starter aims at {SWITCH_STEP} rad/s and raises the rate up to {} kHz for it; a light joint coupled to heavy ones asks for more): the proposed law and SFSSMC may chatter or diverge; a faster control_rate, or smaller kv (proposed) and a0 (SFSSMC), bring it down",
            self.step,
            self.rate / 1e3,
            FASTER_RATES[FASTER_RATES.len() - 1] / 1e3,
        )
    }
}

/// [`starter_toml`] (headed by the warning when the rate stays above [`SWITCH_WARNING`]), and
/// that limit.
fn starter_toml_checked(
    model: &Model,
    urdf: &Path,
    options: &StarterOptions,
) -> Result<(String, Option<SwitchLimit>), StudyError> {
    let rates: Vec<f64> = std::iter::once(options.control_rate)
        .chain(
            FASTER_RATES
                .into_iter()
                .filter(|r| *r > options.control_rate),
        )
        .collect();
    let basis = Basis::new(model, options.duration)?;
    let mut text = String::new();
    let mut limit = None;
    for rate in rates {
        let (rendered, switch_step) = render(model, urdf, options, &basis, rate)?;
        text = rendered;
        if switch_step <= SWITCH_STEP {
            limit = None;
            break;
        }
        limit = (switch_step > SWITCH_WARNING).then_some(SwitchLimit {
            rate,
            step: switch_step,
        });
    }
    if let Some(limit) = &limit {
        text = format!("# Warning: {}.\n{text}", limit.warning());
    }
    Ok((text, limit))
}

/// The scenario at control rate `rate`, and the largest velocity change per period of the
/// switching terms, rad/s.
fn render(
    model: &Model,
    urdf: &Path,
    options: &StarterOptions,
    basis: &Basis,
    rate: f64,
) -> Result<(String, f64), StudyError> {
    let n = model.dof();
    let Basis {
        offset,
        amplitude_rows,
        phase_rows,
        trajectory,
        stats,
    } = basis;
    let duration = options.duration;
    let period = 1.0 / rate;
    let w = (0.1 / (period * stats.kappa)).min(10.0);
    let m = &stats.m;
    let w2m: Vec<f64> = m.iter().map(|mi| w * w * mi).collect();
    let perturbation: Vec<f64> = (0..n)
        .map(|i| 0.05 * stats.tau[i].max(0.05 * w2m[i]))
        .collect();

    // Initial state: 0.02 rad (0.005 m) behind the reference, at its velocity.
    let mut r0 = Reference::zeros(n);
    trajectory.sample(0.0, &mut r0);
    let q0: Vec<f64> = model
        .joints()
        .iter()
        .zip(&r0.q)
        .map(|(j, q)| {
            let shift = match j.kind {
                JointKind::Revolute => 0.02,
                JointKind::Prismatic => 0.005,
            };
            if j.limits.has_finite_range() {
                (q - shift).max(j.limits.lower)
            } else {
                q - shift
            }
        })
        .collect();
    let s0: f64 = q0
        .iter()
        .zip(&r0.q)
        .map(|(a, b)| (w * (a - b)).powi(2))
        .sum::<f64>()
        .sqrt();

    // The baselines (PD + gravity, computed torque, the boundary-layer SMC) at the baseline
    // bandwidth, as `baseline_gains` chooses it for any scenario.
    let wb = (0.1 / (period * stats.kappa)).min(BASELINE_BANDWIDTH);
    // Computed torque linearises the loop exactly: its modes are w itself, whatever H.
    let wct = (0.1 / period).min(BASELINE_BANDWIDTH);
    let pd_kp: Vec<f64> = m.iter().map(|mi| wb * wb * mi).collect();
    let pd_kd: Vec<f64> = m.iter().map(|mi| 2.0 * wb * mi).collect();
    let sl_k: Vec<f64> = (0..n)
        .map(|i| 1.5 * perturbation[i] + 0.05 * stats.tau[i] + 0.05 * wb * wb * m[i])
        .collect();
    let sl_phi: Vec<f64> = (0..n).map(|i| sl_k[i] / (2.0 * wb * m[i])).collect();
    let kv: Vec<f64> = (0..n)
        .map(|i| 1.5 * (stats.tau[i] + perturbation[i]) + 0.05 * w2m[i])
        .collect();
    let kp: Vec<f64> = kv.iter().map(|k| k / 100.0).collect();
    let gamma1 = 1.0 / stats.lambda_max;
    let gamma2 = 1.0 / stats.lambda_min;
    let h0 = 2.0 / (gamma1 + gamma2);
    let mut missing: f64 = 0.0;
    for sample in &stats.samples {
        let a = DVector::from_column_slice(&sample.ddq);
        let rest = (&sample.h - DMatrix::identity(n, n) * h0) * a;
        for i in 0..n {
            missing = missing.max((rest[i].abs() + perturbation[i]) / h0);
        }
    }
    let a0 = (1.5 * missing).max(0.5 * w * w);
    // The switching terms' velocity change per period: T max_i sum_j |H^-1_ij| K_j, with
    // K = K_v (proposed) or H0 a0 (SFSSMC).
    let mut switch_step: f64 = 0.0;
    for inverse in stats.samples.iter().filter_map(|s| s.h_inverse.as_ref()) {
        for i in 0..n {
            let (mut proposed, mut sfssmc) = (0.0, 0.0);
            for j in 0..n {
                proposed += inverse[(i, j)].abs() * kv[j];
                sfssmc += inverse[(i, j)].abs() * h0 * a0;
            }
            switch_step = switch_step.max(period * f64::max(proposed, sfssmc));
        }
    }

    let max_speed = model
        .joints()
        .iter()
        .map(|j| j.limits.velocity)
        .filter(|v| v.is_finite())
        .fold(5.0, f64::max)
        * 10.0;
    let units = model
        .joints()
        .iter()
        .map(|j| format!("{} ({})", j.name, j.kind.position_unit()))
        .collect::<Vec<_>>()
        .join(", ");

    let mut s = String::new();
    let name = format!("{}_starter", model.name());
    let urdf_text = urdf.display().to_string().replace('\\', "/");
    // `write!` into a String cannot fail.
    let _ = writeln!(
        s,
        "# A starter scenario for the URDF robot `{}` ({n} joints), generated from its model: edit\n\
         # anything. Joints in order: {units}.\n\
         # Every gain below is chosen from the model along the reference (see each comment);\n\
         # the inputs: control period T = {period} s, closed-loop bandwidth w = {w} rad/s\n\
         # (= min(10, 0.1 / (T kappa)), kappa = max_t lambda_max(H^-1 diag(M)) = {kappa}),\n\
         # switching terms' velocity change per period T max |H^-1| K = {switch} rad/s (the rate is\n\
         # raised from 2 kHz until it is at most 0.1, up to 20 kHz),\n\
         # M = max_t diag H(q_d) = {m},\n\
         # tau = max_t |RNEA(q_d, dq_d, ddq_d) + D dq_d| = {tau}.\n",
        model.name(),
        period = round(period),
        w = round(w),
        kappa = round(stats.kappa),
        switch = round(switch_step),
        m = vector(m),
        tau = vector(&stats.tau),
    );
    let _ = writeln!(s, "name = \"{name}\"");
    let _ = writeln!(
        s,
        "description = \"{} ({n} joints): sum of three sines per joint inside the ranges, perturbation from t = {} s, {} kHz control\"\n",
        model.name(),
        duration / 2.0,
        rate / 1e3
    );
    let _ = writeln!(s, "[model]\nurdf = \"{urdf_text}\"\n");
    let _ = writeln!(
        s,
        "# q_d,i(t) = offset_i + sum_k amplitude_ik sin(omega_k t + phase_ik): centred in each range,\n\
         # amplitude at most 30 % of the half-range (0.3 rad, 0.05 m), half the rated speed and\n\
         # acceleration.\n[trajectory]\nkind = \"sum_of_sines\"\noffset = {}\nomega = {}\namplitude = [\n{}]\nphase = [\n{}]\n",
        vector(offset),
        vector(&OMEGA),
        amplitude_rows
            .iter()
            .map(|r| format!("  {},\n", vector(r)))
            .collect::<String>(),
        phase_rows
            .iter()
            .map(|r| format!("  {},\n", vector(r)))
            .collect::<String>(),
    );
    let _ = writeln!(
        s,
        "# tau_p,i = p_i sin(2 t + i) from t = {}, p = 5 % of the tracking torque (at least\n\
         # 5 % of 0.05 w^2 M_i).\n[[perturbation]]\nkind = \"sinusoid\"\nstart = {}\namplitude = {}\nomega = {}\nphase = {}\n",
        duration / 2.0,
        duration / 2.0,
        vector(&perturbation),
        vector(&vec![2.0; n]),
        vector(&(0..n).map(|i| i as f64).collect::<Vec<_>>()),
    );
    let _ = writeln!(
        s,
        "# 0.02 rad (0.005 m) behind the reference, at its velocity.\n[initial_state]\nq = {}\ndq = {}\n",
        vector(&q0),
        vector(&r0.dq)
    );
    let _ = writeln!(
        s,
        "[simulation]\nt0 = 0.0\nduration = {duration}\ncontrol_rate = {}\nsaturation = false\nrecord_rate = 500.0\n\
         max_speed = {}          # beyond this joint speed the run counts as diverged\n\
         transient_end = {}\nreach_band = {}         # 25 % of ||s(0)|| = ||w e(0)||\n",
        rate,
        round(max_speed),
        (duration - 2.0).max(0.0),
        round((0.25 * s0).max(1e-3)),
    );
    // RK4 at a quarter of the control period, or finer where the joint damping is stiffer:
    // h lambda_max(H^-1 D) <= 2 (RK4 is stable on the negative real axis up to about 2.79).
    let substeps = (period * stats.damping_rate / RK4_DAMPING_STEP)
        .ceil()
        .max(4.0);
    let analytic_step = if substeps > 4.0 {
        format!(
            "{}              # RK4: {substeps} steps a control period, so that h lambda_max(H^-1 D) <= {RK4_DAMPING_STEP}\n\
             # (the joint damping: lambda_max(H^-1 D) = {} 1/s along the reference, the motion\n\
             # {}){}",
            round(period / substeps),
            round(stats.damping_rate),
            mode_text(&stats.damping_mode),
            if substeps > STIFF_SUBSTEPS {
                "\n# That damping acts on almost no inertia: locking these joints (--lock) or\n\
                 # lowering their damping runs the study faster."
            } else {
                ""
            }
        )
    } else {
        format!(
            "{}              # RK4, a quarter of the control period",
            round(period / 4.0)
        )
    };
    let _ = writeln!(
        s,
        "[plant.analytic]\nstep = {analytic_step}\n\n[plant.rapier]\nstep = {}              # first order: at most 50 us\n",
        round(period.min(50e-6)),
    );
    let _ = writeln!(
        s,
        "# The paper's model-free law: Lambda = w; K_v = 1.5 (tau + p) + 0.05 w^2 M, since its sign\n\
         # term must supply every torque it does not compute; K_p = K_v / 100; the paper's\n\
         # lambda_s and mu_s (condition (8): 2 / 1.1 > 1).\n[[controllers]]\nlaw = \"proposed\"\nlambda = {}\nkv = {}\nkp = {}\nlambda_s = 2.0\nmu_s = 0.1\n",
        round(w),
        vector(&kv),
        vector(&kp),
    );
    let _ = writeln!(
        s,
        "# SFSSMC: H0 = 2 / (gamma1 + gamma2) = {} kg m^2, the harmonic mean of the extreme eigenvalues\n\
         # of H along the reference ({} .. {}); C1 = C2 = 0.3 w, K1 = K2 = 0.5 w; rho = a0 with\n\
         # a0 = 1.5 max |(H - H0 I) ddq_d + p| / H0 (floor 0.5 w^2), a1 = 0 (C is the model's);\n\
         # the paper's exponents.\n[[controllers]]\nlaw = \"sfssmc\"\ndelta = 0.3\ngamma1 = {}\ngamma2 = {}\nalpha = 0.7\nr = 1.7\nbeta = 1.9\n\
         c1 = {}\nc2 = {}\nk1 = {}\nk2 = {}\nnu1 = 2.5\nnu2 = 0.5\na0 = {}\na1 = 0.0\n",
        round(h0),
        round(stats.lambda_min),
        round(stats.lambda_max),
        round(gamma1),
        round(gamma2),
        round(0.3 * w),
        round(0.3 * w),
        round(0.5 * w),
        round(0.5 * w),
        round(a0),
    );
    let _ = writeln!(
        s,
        "# The baselines run at their own bandwidth w_b = min({BASELINE_BANDWIDTH} rad/s, 0.1 / (T kappa)) = {} rad/s.\n\
         # PD + gravity: Kp = w_b^2 M, Kd = 2 w_b M (critically damped at w_b on the heaviest inertia).\n\
         [[controllers]]\nlaw = \"pd_gravity\"\nkp = {}\nkd = {}\nlambda = {}\n",
        round(wb),
        vector(&pd_kp),
        vector(&pd_kd),
        round(wb),
    );
    let _ = writeln!(
        s,
        "# Computed torque: the model linearises the loop exactly, so its closed-loop modes are its\n\
         # bandwidth itself, whatever H: w_ct = min({BASELINE_BANDWIDTH} rad/s, 0.1 / T) = {} rad/s, Kp = w_ct^2, Kd = 2 w_ct.\n\
         [[controllers]]\nlaw = \"computed_torque\"\nkp = {}\nkd = {}\nlambda = {}\n",
        round(wct),
        round(wct * wct),
        round(2.0 * wct),
        round(wct),
    );
    let _ = writeln!(
        s,
        "# Boundary-layer SMC: Lambda = w_b; K = 1.5 p + 0.05 tau + 0.05 w_b^2 M; phi = K / (2 w_b M),\n\
         # so that its gain inside the layer is 2 w_b M.\n[[controllers]]\nlaw = \"slotine_li\"\nlambda = {}\nk = {}\nphi = {}",
        round(wb),
        vector(&sl_k),
        vector(&sl_phi),
    );
    Ok((s, switch_step))
}

/// The closed-loop bandwidth of [`baseline_gains`], rad/s, where the sampling allows it.
pub const BASELINE_BANDWIDTH: f64 = 50.0;

/// Gains for a baseline law (`pd_gravity`, `computed_torque`, `slotine_li`) that `scenario`
/// does not configure, chosen from its model along its own reference by the starter's rules at
/// a closed-loop bandwidth w = min([`BASELINE_BANDWIDTH`], 0.1 / (T kappa)) at its control
/// period T (for computed torque, whose loop the model linearises so that its modes are w
/// whatever H, w = min([`BASELINE_BANDWIDTH`], 0.1 / T)): computed torque Kp = w^2, Kd = 2 w
/// (critically damped: e(t) = e(0) (1 + w t) e^-wt from rest); PD + gravity Kp = w^2 M, Kd = 2 w M; the boundary-layer SMC Lambda = w,
/// K = 1.5 p + 0.05 tau + 0.05 w^2 M, phi = K / (2 w M), with p_i the largest perturbation on
/// joint i along the reference. `None` for the sliding-mode laws of the paper, whose gains are
/// the study's to set; returns the bandwidth used too.
pub fn baseline_gains(
    scenario: &Scenario,
    law: &str,
) -> Result<Option<(LawSpec, f64)>, StudyError> {
    if !["pd_gravity", "computed_torque", "slotine_li"].contains(&law) {
        return Ok(None);
    }
    let model = &scenario.model;
    let n = model.dof();
    let config = &scenario.config;
    let stats = model_stats(model, &scenario.task.trajectory, config.t0, config.duration)?;
    let w = if law == "computed_torque" {
        (0.1 / config.control_period).min(BASELINE_BANDWIDTH)
    } else {
        (0.1 / (config.control_period * stats.kappa)).min(BASELINE_BANDWIDTH)
    };
    let m = &stats.m;
    let mut p = vec![0.0; n];
    let mut sample = vec![0.0; n];
    for k in 0..=SAMPLES {
        let t = config.t0 + config.duration * k as f64 / SAMPLES as f64;
        scenario.task.perturbation.sample(t, &mut sample);
        for i in 0..n {
            p[i] = f64::max(p[i], sample[i].abs());
        }
    }
    let per_joint =
        |f: &dyn Fn(usize) -> f64| Gain::PerJoint((0..n).map(|i| round(f(i))).collect());
    let spec = match law {
        "computed_torque" => LawSpec::ComputedTorque(PdSpec {
            kp: round(w * w).into(),
            kd: round(2.0 * w).into(),
            lambda: round(w).into(),
        }),
        "pd_gravity" => LawSpec::PdGravity(PdSpec {
            kp: per_joint(&|i| w * w * m[i]),
            kd: per_joint(&|i| 2.0 * w * m[i]),
            lambda: round(w).into(),
        }),
        _ => {
            let k: Vec<f64> = (0..n)
                .map(|i| 1.5 * p[i] + 0.05 * stats.tau[i] + 0.05 * w * w * m[i])
                .collect();
            LawSpec::SlotineLi(SlotineLiSpec {
                lambda: round(w).into(),
                k: per_joint(&|i| k[i]),
                phi: per_joint(&|i| k[i] / (2.0 * w * m[i])),
            })
        }
    };
    Ok(Some((spec, w)))
}

/// The starter scenario of the URDF at `urdf`, loaded as a scenario file next to it would be.
/// `lock` joints are held at the given positions first (see [`Model::locked`]).
pub fn starter_scenario(
    urdf: &Path,
    lock: &[(String, f64)],
    options: &StarterOptions,
) -> Result<(Scenario, String), StudyError> {
    let (text, limit) = starter_text(urdf, lock, options, None)?;
    let virtual_path = urdf.with_extension("starter.toml");
    let mut scenario = Scenario::from_toml(&text, &virtual_path)?;
    if let Some(limit) = limit {
        scenario.warnings.push(limit.warning());
    }
    Ok((scenario, text))
}

/// Writes the starter scenario of `urdf` to `out` (which must not exist yet), with the URDF
/// named by its absolute path; returns the text written.
pub fn write_starter_scenario(
    urdf: &Path,
    lock: &[(String, f64)],
    options: &StarterOptions,
    out: &Path,
) -> Result<String, StudyError> {
    let absolute = std::path::absolute(urdf).map_err(|source| ScenarioError::Read {
        path: urdf.to_path_buf(),
        source,
    })?;
    let (text, _) = starter_text(urdf, lock, options, Some(&absolute))?;
    // Check that it loads before writing it.
    Scenario::from_toml(&text, out)?;
    crate::atomic_file::write_new(out, text.as_bytes()).map_err(|source| StudyError::Write {
        path: out.to_path_buf(),
        source,
    })?;
    Ok(text)
}

fn starter_text(
    urdf: &Path,
    lock: &[(String, f64)],
    options: &StarterOptions,
    urdf_key: Option<&Path>,
) -> Result<(String, Option<SwitchLimit>), StudyError> {
    let urdf_options = dynamics::UrdfOptions {
        balance_inertia: options.balance_inertia,
    };
    let mut model =
        Model::from_urdf_file_with(urdf, &urdf_options).map_err(StudyError::StarterModel)?;
    if !lock.is_empty() {
        model = model.locked(lock).map_err(StudyError::StarterModel)?;
    }
    let key: PathBuf = match urdf_key {
        Some(k) => k.to_path_buf(),
        None => PathBuf::from(urdf.file_name().unwrap_or(urdf.as_os_str())),
    };
    let (mut text, limit) = starter_toml_checked(&model, &key, options)?;
    if !lock.is_empty() {
        let entries: Vec<String> = lock
            .iter()
            .map(|(name, value)| format!("\"{name}\" = {value}"))
            .collect();
        text = text.replacen(
            "[model]\n",
            &format!("[model]\nlock = {{ {} }}\n", entries.join(", ")),
            1,
        );
    }
    if options.balance_inertia {
        text = text.replacen(
            "[model]\n",
            "[model]\n# Links whose inertia no rigid body has: every principal moment set to their mean.\nbalance_inertia = true\n",
            1,
        );
    }
    Ok((text, limit))
}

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
//! - tau_i = max_t |tau_ref,i|, the torque tracking needs, and p_i the perturbation's amplitude
//!   (5 % of tau_i, at least 5 % of 0.05 w^2 M_i).
//!
//! Each registered law then chooses its gains from these statistics (`control::GainContext`,
//! [`control::Law::model_gains`]; the built-in laws' rules are in their docs and in
//! docs/robots.md), with a note that the file writes as the comment above its table; a law that
//! chooses none gets its default gains where they fit the robot. Where a law has a switching
//! term, the control rate is raised until that term changes no joint's velocity by more than
//! 0.1 rad/s per period.
//!
//! The analytic plant's RK4 step is a quarter of the control period, or finer where the joint
//! damping is stiff: h lambda_max(H^-1 D) <= 2 along the reference (`RK4_DAMPING_STEP`;
//! RK4 is stable on the negative real axis up to about 2.79).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use control::{GainContext, LawSpec, Reference, ReferenceSample, Registry, Trajectory};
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
    /// Give moving links without an `<inertial>` the body of their geometry
    /// ([`dynamics::InertiaFromGeometry`]), and write `inertia_from_geometry` into the scenario.
    pub inertia_from_geometry: Option<dynamics::InertiaFromGeometry>,
    /// Keep `control_rate` even where the switching terms ask for a faster one (the
    /// benchmark's fixed protocols); the scenario then carries the starter's warning.
    pub fixed_rate: bool,
    /// The laws the scenario lists, each with the gains it chooses from the model
    /// ([`control::Law::model_gains`]).
    pub registry: Registry,
}

impl Default for StarterOptions {
    /// 2 kHz for 6 s, the URDF as it is, the built-in laws.
    fn default() -> Self {
        Self {
            control_rate: 2000.0,
            duration: 6.0,
            balance_inertia: false,
            inertia_from_geometry: None,
            fixed_rate: false,
            registry: Registry::default(),
        }
    }
}

/// Frequencies (rad/s) and relative amplitudes of every joint's sum of sines.
const OMEGA: [f64; 3] = [0.4, 0.7, 1.1];
const SHARE: [f64; 3] = [0.5, 0.3, 0.2];
/// Samples of the reference the gains are computed from.
const SAMPLES: usize = 200;

fn vector(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| float(round(*x))).collect();
    format!("[{}]", items.join(", "))
}

// Every value the file takes from the robot or the user (names, paths, numbers) is written by
// `toml`'s own serializer, never spliced in raw: a robot named `arm "v2"`, a joint name with a
// line break or a gain of 1e19 (which `{}` prints as an integer literal TOML cannot hold) would
// otherwise give a file that does not parse.

/// A TOML float literal of `x` (`1.0`, `1e19`), never an integer literal.
fn float(x: f64) -> String {
    toml::Value::Float(x).to_string()
}

/// A TOML basic string of `s`, quoted and escaped; also a quoted key.
fn string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// `s` for a comment line: control characters (a line break would end the comment) as spaces.
fn plain(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// Six significant digits: the file is for people to read and edit.
use control::round_gain as round;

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
    /// The model along the reference, for the laws' [`control::Law::model_gains`]; its control
    /// period and perturbation are set where they are known.
    context: GainContext,
    /// max_t lambda_max(H^-1 D), 1/s: the fastest decay the joint damping gives a motion, which
    /// RK4 follows stably only at steps below about 2.8 over it.
    damping_rate: f64,
    /// The joints of the motion that decays at `damping_rate`, with their components.
    damping_mode: Vec<(String, f64)>,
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
    let mut stats = GainContext {
        control_period: f64::NAN,
        inertia: vec![0.0; n],
        kappa: 1.0,
        torque: vec![0.0; n],
        perturbation: vec![0.0; n],
        inertia_eigenvalues: (f64::INFINITY, 0.0),
        samples: Vec::with_capacity(SAMPLES + 1),
    };
    let damping = model.damping();
    for k in 0..=SAMPLES {
        let t = t0 + duration * k as f64 / SAMPLES as f64;
        trajectory.sample(t, &mut r);
        let tau = model.rnea(&mut data, &r.q, &r.dq, &r.ddq)?;
        for i in 0..n {
            stats.torque[i] = stats.torque[i].max((tau[i] + damping[i] * r.dq[i]).abs());
        }
        let e = model.inertia_eigenvalues(&mut data, &r.q)?;
        let h = data.h().clone();
        for i in 0..n {
            stats.inertia[i] = stats.inertia[i].max(h[(i, i)]);
        }
        // (A NaN eigenvalue, which a finite model never gives, would fail the test too.)
        let regular = e.min() > SINGULAR_RATIO * e.max();
        if !regular {
            return Err(singular_inertia(model, &h, t));
        }
        let (lambda_min, lambda_max) = stats.inertia_eigenvalues;
        stats.inertia_eigenvalues = (lambda_min.min(e.min()), lambda_max.max(e.max()));
        stats.samples.push(ReferenceSample {
            h_inverse: h.clone().try_inverse(),
            h,
            dq: r.dq.clone(),
            ddq: r.ddq.clone(),
        });
    }
    // kappa = max_t lambda_max(H^-1 M), at least 1; lambda_max(H^-1 D) (D diagonal, >= 0).
    stats.kappa = stats.kappa.max(max_eigenvalue_of_inverse_times(
        &stats.samples,
        &stats.inertia,
    ));
    let (damping_rate, damping_mode) = match fastest_mode(&stats.samples, &damping) {
        Some((rate, x)) => (rate, mode_joints(model, &x)),
        None => (0.0, Vec::new()),
    };
    Ok(ModelStats {
        context: stats,
        damping_rate,
        damping_mode,
    })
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
        .map(|(joint, w)| format!("{} {w:.2}", plain(joint)))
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
            "the starter's sliding-mode gains change a joint's velocity by up to {:.3} rad/s in one control period at {} kHz (the starter aims at {SWITCH_STEP} rad/s and raises the rate up to {} kHz for it; a light joint coupled to heavy ones asks for more): the laws with a switching term may chatter or diverge; a faster control_rate, or smaller switching gains (kv of the proposed law, a0 of SFSSMC), bring it down",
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
                .filter(|r| *r > options.control_rate && !options.fixed_rate),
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
    let mut context = stats.context.clone();
    context.control_period = period;
    let w = context.bandwidth(control::laws::proposed::SLIDING_BANDWIDTH);
    let m = &context.inertia;
    // The perturbation: 5 % of the tracking torque, at least 5 % of 0.05 w^2 M.
    context.perturbation = (0..n)
        .map(|i| 0.05 * context.torque[i].max(0.05 * (w * w * m[i])))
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

    // Every registered law with the gains it chooses from the model (or its defaults), and
    // the switching terms' velocity change per period: T max_i sum_j |H^-1_ij| K_j over the
    // laws with a switching torque K.
    let mut laws = String::new();
    let mut switch_step: f64 = 0.0;
    for name in options.registry.names() {
        let chosen = options
            .registry
            .model_gains(name, &context)
            .map_err(|e| StudyError::Starter(e.to_string()))?;
        let (spec, note) = match chosen {
            Some(gains) => {
                if let Some(k) = &gains.switching {
                    for inverse in context.samples.iter().filter_map(|s| s.h_inverse.as_ref()) {
                        for i in 0..n {
                            let row: f64 = (0..n).map(|j| inverse[(i, j)].abs() * k[j]).sum();
                            switch_step = switch_step.max(period * row);
                        }
                    }
                }
                (gains.spec, gains.note)
            }
            None => {
                let spec = options
                    .registry
                    .default_spec(name)
                    .map_err(|e| StudyError::Starter(e.to_string()))?;
                if spec.check(n).is_err() {
                    let _ = writeln!(
                        laws,
                        "# `{name}` chooses no gains from the model, and its default gains do not fit\n\
                         # {n} joints: add its [[controllers]] table by hand.\n"
                    );
                    continue;
                }
                (
                    spec,
                    format!("`{name}` with its default gains (it chooses none from the model)."),
                )
            }
        };
        let table = toml::to_string(&spec)
            .map_err(|e| StudyError::Starter(format!("law `{name}`: {e}")))?;
        for line in note.lines() {
            let _ = writeln!(laws, "# {line}");
        }
        let _ = writeln!(laws, "[[controllers]]\n{table}");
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
        .map(|j| format!("{} ({})", plain(&j.name), j.kind.position_unit()))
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
        plain(model.name()),
        period = round(period),
        w = round(w),
        kappa = round(context.kappa),
        switch = round(switch_step),
        m = vector(m),
        tau = vector(&context.torque),
    );
    let _ = writeln!(s, "name = {}", string(&name));
    let description = format!(
        "{} ({n} joints): sum of three sines per joint inside the ranges, perturbation from t = {} s, {} kHz control",
        model.name(),
        duration / 2.0,
        rate / 1e3
    );
    let _ = writeln!(s, "description = {}\n", string(&description));
    let _ = writeln!(s, "[model]\nurdf = {}\n", string(&urdf_text));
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
        float(duration / 2.0),
        vector(&context.perturbation),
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
        "[simulation]\nt0 = 0.0\nduration = {}\ncontrol_rate = {}\nsaturation = false\nrecord_rate = 500.0\n\
         max_speed = {}          # beyond this joint speed the run counts as diverged\n\
         transient_end = {}\nreach_band = {}         # 25 % of ||s(0)|| = ||w e(0)||\n",
        float(duration),
        float(rate),
        float(round(max_speed)),
        float((duration - 2.0).max(0.0)),
        float(round((0.25 * s0).max(1e-3))),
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
            float(round(period / substeps)),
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
            float(round(period / 4.0))
        )
    };
    let _ = writeln!(
        s,
        "[plant.analytic]\nstep = {analytic_step}\n\n[plant.rapier]\nstep = {}              # first order: at most 50 us\n",
        float(round(period.min(50e-6))),
    );
    s.push_str(laws.trim_end());
    s.push('\n');
    Ok((s, switch_step))
}

/// The baselines' largest closed-loop bandwidth, rad/s, where the sampling allows it.
pub use control::laws::pd_gravity::BASELINE_BANDWIDTH;

/// The gains law `law` of `registry` chooses from `scenario`'s model along the scenario's own
/// reference, at its control period and with p_i the largest perturbation on joint i along it
/// ([`control::Law::model_gains`]; the rules are the starter's), for a scenario that does not
/// configure the law (the viewer's `--controller`); `None` when the law chooses none. Returns
/// the law's note (how the gains were chosen) too.
pub fn model_gains(
    scenario: &Scenario,
    registry: &Registry,
    law: &str,
) -> Result<Option<(LawSpec, String)>, StudyError> {
    let model = &scenario.model;
    let n = model.dof();
    let config = &scenario.config;
    let mut context =
        model_stats(model, &scenario.task.trajectory, config.t0, config.duration)?.context;
    context.control_period = config.control_period;
    let mut sample = vec![0.0; n];
    for k in 0..=SAMPLES {
        let t = config.t0 + config.duration * k as f64 / SAMPLES as f64;
        scenario.task.perturbation.sample(t, &mut sample);
        for (p, x) in context.perturbation.iter_mut().zip(&sample) {
            *p = p.max(x.abs());
        }
    }
    let gains = registry
        .model_gains(law, &context)
        .map_err(|e| StudyError::Starter(e.to_string()))?;
    Ok(gains.map(|g| (g.spec, g.note)))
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
    let mut scenario = Scenario::from_toml_with(&text, &virtual_path, &options.registry)?;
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
    Scenario::from_toml_with(&text, out, &options.registry)?;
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
        inertia_from_geometry: options.inertia_from_geometry,
        packages: dynamics::PackagePaths::from_env(),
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
            .map(|(name, value)| format!("{} = {}", string(name), float(*value)))
            .collect();
        text = text.replacen(
            "[model]\n",
            &format!("[model]\nlock = {{ {} }}\n", entries.join(", ")),
            1,
        );
    }
    if let Some(mode) = options.inertia_from_geometry {
        let value = match mode {
            dynamics::InertiaFromGeometry::Density(d) => format!("{{ density = {} }}", float(d)),
            dynamics::InertiaFromGeometry::TotalMass(m) => format!("{{ mass = {} }}", float(m)),
        };
        text = text.replacen(
            "[model]\n",
            &format!("[model]\n# Links without an <inertial>: solids of their geometry (estimates).\ninertia_from_geometry = {value}\n"),
            1,
        );
    }
    // The joints that mimic another are no coordinates: every per-joint list of the file is over
    // the others; say which follow which, and that rapier cannot run them.
    let followers: Vec<String> = model
        .tree_joints()
        .iter()
        .zip(model.tree_coordinates())
        .filter(|(j, _)| j.mimic.is_some())
        .map(|(j, (c, m, o))| {
            format!(
                "# {} = {m:?} {} + {o:?}",
                plain(&j.name),
                plain(&model.joints()[c].name)
            )
        })
        .collect();
    if !followers.is_empty() {
        text = text.replacen(
            "[model]\n",
            &format!(
                "[model]\n# Mimic joints (URDF <mimic>), no coordinates of their own: every per-joint list\n# here is over the other joints. Run on the analytic plant (rapier cannot couple joints).\n{}\n",
                followers.join("\n")
            ),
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

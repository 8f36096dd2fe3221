//! The forward dynamics of a small model (at most [`MAX_CLOSED_FORM`] joints) in closed form:
//! H(q), C(q, dq) dq and g(q) as sums of products of the joints' sines and cosines, whose
//! coefficients are found once, when a plant is built, from the recursive algorithms
//! themselves. It is what symbolic generators of robot dynamics produce, found numerically
//! instead of symbolically, and it is the fastest path on the CRS A465 (about half the chain
//! kernel's time, see the benches).
//!
//! Why the form is exact:
//! - The kinetic energy of every body is a quadratic form in dq whose coefficients involve each
//!   joint's rotation at most twice (once in each of the two velocity factors, each expressed in
//!   the frame of the later joint of the pair), so every entry of H(q) is a trigonometric
//!   polynomial of degree at most 2 in each revolute angle (a span of 1, cos q, sin q, cos 2q,
//!   sin 2q) and a polynomial of degree at most 2 in each prismatic offset. Entry H_ij does not
//!   depend on the joints that support both bodies i and j (on the first joint of a chain).
//! - The potential energy is linear in each joint's rotation, so g(q) = dV/dq has degree at most
//!   1 in each angle.
//! - C(q, dq) dq = sum over j, k of Gamma_ijk(q) dq_j dq_k, with the Christoffel symbols
//!   Gamma_ijk = (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i) / 2 of the same H; the derivatives of the
//!   basis functions stay in the basis.
//!
//! So the coefficients follow from H and g at 5^N grid points (5 equally spaced angles per
//! revolute joint, 5 offsets of -1 to 1 m per prismatic joint: exact interpolation for the
//! degrees above, done per coordinate), computed by the composite-rigid-body algorithm and the
//! Newton-Euler gravity pass of [`Model`]. Coefficients below 1e-13 of the largest of their kind
//! (the rounding noise of the fit, about 1e-16 of it) are dropped: on the CRS A465, 52 terms
//! remain. The kernel is then checked against [`Model::crba`] and [`Model::bias`] at 32
//! pseudo-random states and refused (`None`) when any entry differs by more than 1e-9 of the
//! entry's scale, or when more than [`MAX_CLOSED_FORM_TERMS`] terms remain or the terms depend on
//! more than [`MAX_CLOSED_FORM_USED`] joints (where the recursive kernels are faster).
//!
//! The result differs from the recursive algorithms by rounding only (1e-14 relative on the
//! CRS A465 against the general path, tested); it is a different order of operations, so runs
//! on it are not bit-identical to runs on the chain kernel.
//!
//! Evaluation: the sine and cosine of each joint some term depends on (at most
//! [`MAX_CLOSED_FORM_USED`]; the A465's waist enters none), the table of products of their
//! basis functions, the velocity monomials dq_j dq_k, then for each output (H's lower triangle,
//! then C dq + g) the sum of its terms `coefficient x monomial x product` in four partial sums,
//! and the solve of H ddq = tau - C dq - g - D dq (by the adjugate up to 3 joints, by LDL^T for
//! 4). Inside an RK4 step the later stages' sines and cosines are the first stage's carried by
//! angle addition ([`ClosedFormLanes::angles_moved`]). Written once over `W` lanes
//! ([`ClosedFormLanes`], runs in lock step, each lane its own coefficients); the single kernel
//! is one lane of it, compiled without AVX2, which made it slower here.
//!
//! A pattern of terms known when the crate is built (the CRS A465's) has those sums compiled
//! in with constant indices ([`ClosedFormKernel::is_compiled`], module `compiled`): the same
//! operations in the same order, so the same bits, without reading an index per term.

mod compiled;

use nalgebra::SMatrix;

use crate::data::Data;
use crate::model::{JointKind, Model};
use crate::simd::avx_dispatch;

/// The most joints a closed form is built for: beyond, the grid (5^N points) and the terms grow
/// faster than the recursions' cost.
pub const MAX_CLOSED_FORM: usize = 4;

/// The most terms a closed form may keep: each term costs a few multiply-adds per call, so
/// that beyond this count the chain kernel is faster (measured: docs/performance.md).
pub const MAX_CLOSED_FORM_TERMS: usize = 160;

/// Basis functions per coordinate.
const BASIS: usize = 5;
/// Outputs: H's lower triangle and the bias, for 4 joints.
const MAX_OUTPUTS: usize = 14;
/// The most joints the terms may depend on (the table of products has 5^3 = 125 entries).
pub const MAX_CLOSED_FORM_USED: usize = 3;

/// What a joint's coordinate is, which sets its basis functions and interpolation nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Coordinate {
    /// An angle: 1, cos q, sin q, cos 2q, sin 2q.
    Angle,
    /// An offset: 1, q, q^2, q^3, q^4 (the last two vanish; kept so both kinds share a size).
    Offset,
}

impl Coordinate {
    fn nodes(self) -> [f64; BASIS] {
        match self {
            Coordinate::Angle => {
                std::array::from_fn(|m| 2.0 * std::f64::consts::PI * m as f64 / BASIS as f64)
            }
            Coordinate::Offset => [-1.0, -0.5, 0.0, 0.5, 1.0],
        }
    }

    /// The basis functions at x, as the fit sees them.
    fn basis(self, x: f64) -> [f64; BASIS] {
        match self {
            Coordinate::Angle => [1.0, x.cos(), x.sin(), (2.0 * x).cos(), (2.0 * x).sin()],
            Coordinate::Offset => [1.0, x, x * x, x * x * x, x * x * x * x],
        }
    }

    /// d(phi_a)/dx = scale phi_b: `Some((b, scale))`, `None` for the constant.
    fn derivative(self, a: usize) -> Option<(usize, f64)> {
        match (self, a) {
            (_, 0) => None,
            (Coordinate::Angle, 1) => Some((2, -1.0)),
            (Coordinate::Angle, 2) => Some((1, 1.0)),
            (Coordinate::Angle, 3) => Some((4, -2.0)),
            (Coordinate::Angle, _) => Some((3, 2.0)),
            (Coordinate::Offset, a) => Some((a - 1, a as f64)),
        }
    }
}

/// Index of H_ij (either order) in the lower triangle, row by row.
const fn lower(i: usize, j: usize) -> usize {
    let (i, j) = if i >= j { (i, j) } else { (j, i) };
    i * (i + 1) / 2 + j
}

/// The terms' shape apart from each term's indices (in its [`Term`]), shared by every model of
/// one structure: the coordinates, the joints used, and where each output's terms end.
#[derive(Clone, Debug, PartialEq)]
struct Pattern<const N: usize> {
    coordinates: [Coordinate; N],
    /// The joints some term depends on (their basis functions are computed), in order.
    used: Box<[usize]>,
    /// The end of each output's terms (H's lower triangle, then the bias).
    ends: [u16; MAX_OUTPUTS],
}

/// The sines and cosines of a state's joint angles in `W` lanes, as the closed form reads them
/// (only the angles its terms depend on; the others hold sin 0 and cos 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angles<const N: usize, const W: usize> {
    sin: [[f64; W]; N],
    cos: [[f64; W]; N],
}

impl<const N: usize, const W: usize> Angles<N, W> {
    /// Lane `to` takes lane `from`'s values (both below `W`; otherwise nothing changes).
    pub fn copy_lane(&mut self, to: usize, from: usize) {
        if to < W && from < W {
            for k in 0..N {
                self.sin[k][to] = self.sin[k][from];
                self.cos[k][to] = self.cos[k][from];
            }
        }
    }
}

/// What the closed form computes at one state (q, dq) before it takes the efforts into
/// account: the sines and cosines of the angles its terms depend on, H's lower triangle
/// (armature aside) and C(q, dq) dq + g(q) (friction aside). Made by
/// [`ClosedFormKernel::state_terms`] and finished by [`ClosedFormKernel::forward_dynamics_from`]
/// (the same bits as [`ClosedFormKernel::forward_dynamics`] at that state), so that a caller
/// that needs the bias at a state before it knows the efforts there (a model-based law on the
/// plant's own model) gets it from the plant's next forward dynamics instead of computing it a
/// second time. Sized for [`MAX_CLOSED_FORM`] joints whatever the kernel's, so that one type
/// serves kernels of every size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateTerms {
    dof: usize,
    sin: [f64; MAX_CLOSED_FORM],
    cos: [f64; MAX_CLOSED_FORM],
    outputs: [[f64; 1]; MAX_OUTPUTS],
}

impl Default for StateTerms {
    /// No terms (zero joints): what a holder starts from before [`ClosedFormKernel::state_terms`]
    /// writes into it.
    fn default() -> Self {
        Self {
            dof: 0,
            sin: [0.0; MAX_CLOSED_FORM],
            cos: [1.0; MAX_CLOSED_FORM],
            outputs: [[0.0]; MAX_OUTPUTS],
        }
    }
}

impl StateTerms {
    /// The number of joints of the kernel that made these terms.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// C(q, dq) dq + g(q) at the state, friction aside: bit for bit
    /// [`ClosedFormKernel::bias`] there.
    pub fn bias(&self) -> &[f64] {
        let nh = self.dof * (self.dof + 1) / 2;
        self.outputs[nh..nh + self.dof].as_flattened()
    }

    /// H_ij (either order) at the state, armature aside; `None` beyond the joint count.
    pub fn mass_matrix_entry(&self, i: usize, j: usize) -> Option<f64> {
        (i < self.dof && j < self.dof).then(|| self.outputs[lower(i, j)][0])
    }
}

/// The closed-form forward dynamics of one model of `N` joints (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedFormKernel<const N: usize> {
    lanes: ClosedFormLanes<N, 1>,
}

/// The closed form over `W` lanes whose models share one pattern of terms (masses, inertias,
/// armature and friction may differ: a payload, an inertia error per run): each lane computes,
/// bit for bit, what [`ClosedFormKernel::forward_dynamics`] of its own model gives.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedFormLanes<const N: usize, const W: usize> {
    pattern: Pattern<N>,
    /// The pattern's terms in its order, each with its coefficients.
    terms: Box<[Term<W>]>,
    /// The pattern's evaluation compiled in, where there is one ([`compiled`]): the same
    /// operations with constant indices.
    compiled: Option<compiled::Compiled>,
    armature: [[f64; W]; N],
    damping: [[f64; W]; N],
}

/// One term as the sums read it: its coefficient in every lane beside the pattern's indices of
/// its product of basis functions and of its velocity monomial, so that an output's terms are
/// one slice (one bounds check per output, none per term).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Term<const W: usize> {
    coefficient: [f64; W],
    /// Its product of the used joints' basis functions: sum over the used joints u of a_u 5^u,
    /// an index into the table of all such products.
    product: u8,
    /// Its velocity monomial (0: the constant 1).
    monomial: u8,
}

/// Whether `a` and `b` have one pattern of terms (the same shape and, term by term, the same
/// product and monomial), whatever their coefficients and lanes.
fn same_pattern<const N: usize, const A: usize, const B: usize>(
    a: &ClosedFormLanes<N, A>,
    b: &ClosedFormLanes<N, B>,
) -> bool {
    a.pattern == b.pattern
        && a.terms.len() == b.terms.len()
        && a.terms
            .iter()
            .zip(b.terms.iter())
            .all(|(x, y)| (x.product, x.monomial) == (y.product, y.monomial))
}

/// A small deterministic generator for the build-time check (no dependency, same states on
/// every machine).
struct CheckStates(u64);

impl CheckStates {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

impl<const N: usize> ClosedFormKernel<N> {
    /// The closed form of `model`, or `None` when the model does not have exactly `N` joints,
    /// `N` is 0 or beyond [`MAX_CLOSED_FORM`], the form needs more than
    /// [`MAX_CLOSED_FORM_TERMS`] terms or depends on more than [`MAX_CLOSED_FORM_USED`]
    /// joints, or it fails the check against the recursive algorithms (see the module doc).
    /// Any tree of at most 4 joints has a closed form, whatever its joint frames and axes; the
    /// caps keep only those faster than the recursions.
    pub fn new(model: &Model) -> Option<Self> {
        Self::with_max_terms(model, MAX_CLOSED_FORM_TERMS)
    }

    /// [`ClosedFormKernel::new`] with another cap on the terms: general joint frames and axes
    /// give dense forms (951 terms for four joints of the 7-joint test arm), correct but slower
    /// than the chain kernel.
    pub fn with_max_terms(model: &Model, max_terms: usize) -> Option<Self> {
        if N == 0 || N > MAX_CLOSED_FORM || model.dof() != N || model.has_mimic() {
            return None;
        }
        // The ends of the outputs' terms are held in 16 bits.
        let max_terms = max_terms.min(u16::MAX as usize);
        let joints = model.joints();
        let coordinates: [Coordinate; N] = std::array::from_fn(|k| match joints[k].kind {
            JointKind::Revolute => Coordinate::Angle,
            JointKind::Prismatic => Coordinate::Offset,
        });
        let armature: [f64; N] = std::array::from_fn(|k| joints[k].armature);
        let damping: [f64; N] = std::array::from_fn(|k| joints[k].damping);
        let grid = BASIS.pow(N as u32);
        let nh = N * (N + 1) / 2;
        let digits = |g: usize| -> [usize; N] {
            let mut rest = g;
            std::array::from_fn(|_| {
                let a = rest % BASIS;
                rest /= BASIS;
                a
            })
        };
        let number = |d: &[usize; N]| d.iter().rev().fold(0, |g, &a| g * BASIS + a);
        // H (armature aside) and g at every grid point.
        let mut data = Data::new(model);
        let mut h_fit = vec![vec![0.0; grid]; nh];
        let mut g_fit = vec![vec![0.0; grid]; N];
        for g in 0..grid {
            let d = digits(g);
            let q: [f64; N] = std::array::from_fn(|k| coordinates[k].nodes()[d[k]]);
            let h = model.crba(&mut data, &q).ok()?;
            for i in 0..N {
                for j in 0..=i {
                    let arm = if i == j { armature[i] } else { 0.0 };
                    h_fit[lower(i, j)][g] = h[(i, j)] - arm;
                }
            }
            let gravity = model.gravity(&mut data, &q).ok()?;
            for i in 0..N {
                g_fit[i][g] = gravity[i];
            }
        }
        // Values at the nodes -> coefficients, one coordinate at a time.
        let mut inverse = [SMatrix::<f64, BASIS, BASIS>::zeros(); N];
        for k in 0..N {
            let nodes = coordinates[k].nodes();
            let at =
                SMatrix::<f64, BASIS, BASIS>::from_fn(|m, b| coordinates[k].basis(nodes[m])[b]);
            inverse[k] = at.try_inverse()?;
        }
        let fit = |values: &mut Vec<f64>| {
            let mut stride = 1;
            for inv in &inverse {
                let old = values.clone();
                for (g, value) in values.iter_mut().enumerate() {
                    let b = (g / stride) % BASIS;
                    let base = g - b * stride;
                    *value = (0..BASIS)
                        .map(|m| inv[(b, m)] * old[base + m * stride])
                        .sum();
                }
                stride *= BASIS;
            }
        };
        for values in h_fit.iter_mut().chain(g_fit.iter_mut()) {
            fit(values);
        }
        // The bias: gravity, then the Christoffel symbols' terms per velocity monomial.
        let nm = 1 + nh;
        let mut bias = vec![vec![vec![0.0; grid]; nm]; N];
        let derivative = |entry: usize, k: usize, scale: f64, out: &mut Vec<f64>| {
            for (g, &c) in h_fit[entry].iter().enumerate() {
                let mut d = digits(g);
                if c != 0.0
                    && let Some((b, s)) = coordinates[k].derivative(d[k])
                {
                    d[k] = b;
                    out[number(&d)] += scale * s * c;
                }
            }
        };
        for (i, per_monomial) in bias.iter_mut().enumerate() {
            per_monomial[0].clone_from(&g_fit[i]);
            for j in 0..N {
                for k in 0..N {
                    let out = &mut per_monomial[1 + lower(j, k)];
                    derivative(lower(i, j), k, 0.5, out);
                    derivative(lower(i, k), j, 0.5, out);
                    derivative(lower(j, k), i, -0.5, out);
                }
            }
        }
        // Keep what is above the fit's rounding noise.
        let largest = |v: &[Vec<f64>]| v.iter().flatten().fold(0.0f64, |m, c| m.max(c.abs()));
        let (h_scale, g_scale) = (largest(&h_fit), largest(&g_fit));
        let mut terms = Terms::<N>::default();
        let mut ends = [0u16; MAX_OUTPUTS];
        for (e, values) in h_fit.iter().enumerate() {
            for (g, &c) in values.iter().enumerate() {
                terms.keep(c, digits(g), 0, h_scale);
            }
            ends[e] = terms.coefficients.len() as u16;
        }
        for (i, per_monomial) in bias.iter().enumerate() {
            for (m, values) in per_monomial.iter().enumerate() {
                let scale = if m == 0 { g_scale } else { h_scale };
                for (g, &c) in values.iter().enumerate() {
                    terms.keep(c, digits(g), m, scale);
                }
            }
            ends[nh + i] = terms.coefficients.len() as u16;
        }
        if terms.coefficients.len() > max_terms {
            return None;
        }
        let used: Vec<usize> = (0..N)
            .filter(|&k| terms.digits.iter().any(|d| d[k] != 0))
            .collect();
        if used.len() > MAX_CLOSED_FORM_USED {
            return None;
        }
        let terms: Box<[Term<1>]> = terms
            .coefficients
            .iter()
            .zip(terms.digits.iter().zip(&terms.monomial))
            .map(|(&coefficient, (d, &monomial))| Term {
                coefficient,
                product: used.iter().rev().fold(0, |p, &k| p * BASIS + d[k]) as u8,
                monomial,
            })
            .collect();
        let pattern = Pattern {
            coordinates,
            used: used.into(),
            ends,
        };
        let kernel = Self {
            lanes: ClosedFormLanes {
                compiled: compiled::Compiled::find(&pattern, &terms),
                pattern,
                terms,
                armature: armature.map(|a| [a]),
                damping: damping.map(|d| [d]),
            },
        };
        kernel.agrees_with(model, &mut data).then_some(kernel)
    }

    /// The build-time check: H and C dq + g against the recursive algorithms at 32 states
    /// (angles in [-pi, pi], offsets in [-1, 1] m, rates in [-3, 3]).
    fn agrees_with(&self, model: &Model, data: &mut Data) -> bool {
        let mut states = CheckStates(0x5eed);
        let coordinates = self.lanes.pattern.coordinates;
        for _ in 0..32 {
            let q: [f64; N] = std::array::from_fn(|k| match coordinates[k] {
                Coordinate::Angle => std::f64::consts::PI * states.next(),
                Coordinate::Offset => states.next(),
            });
            let dq: [f64; N] = std::array::from_fn(|_| 3.0 * states.next());
            let mut out = [[0.0; 1]; MAX_OUTPUTS];
            let q1 = q.map(|x| [x]);
            self.lanes
                .outputs(&self.lanes.angles(&q1), &q1, &dq.map(|x| [x]), 0, &mut out);
            let Ok(h) = model.crba(data, &q) else {
                return false;
            };
            let h_scale = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..N {
                for j in 0..=i {
                    let arm = if i == j {
                        self.lanes.armature[i][0]
                    } else {
                        0.0
                    };
                    if !((out[lower(i, j)][0] + arm - h[(i, j)]).abs() <= 1e-9 * h_scale) {
                        return false;
                    }
                }
            }
            let Ok(bias) = model.bias(data, &q, &dq) else {
                return false;
            };
            let b_scale = bias.iter().fold(h_scale, |m, v| m.max(v.abs()));
            let nh = N * (N + 1) / 2;
            if (0..N).any(|i| !((out[nh + i][0] - bias[i]).abs() <= 1e-9 * b_scale)) {
                return false;
            }
        }
        true
    }

    /// The number of terms kept (H, C dq and g together).
    pub fn terms(&self) -> usize {
        self.lanes.terms.len()
    }

    /// Whether this kernel's pattern of terms has its evaluation compiled in (the CRS A465's:
    /// the same bits as the interpreted terms, in about half their time); every other pattern
    /// is interpreted.
    pub fn is_compiled(&self) -> bool {
        self.lanes.compiled.is_some()
    }

    /// The Rust source of this kernel's pattern compiled in, as the crate's file for the
    /// CRS A465 holds it (`origin` names the model in its header): the sums of its terms in
    /// their order with constant indices. The `closed_form_source` example prints it for a
    /// URDF; compiling a pattern in takes a module and a variant in the crate besides (see
    /// docs/model.md).
    pub fn evaluation_source(&self, origin: &str) -> String {
        compiled::source(&self.lanes, origin)
    }

    /// Whether `other` has this kernel's pattern of terms, so that both can share a batch
    /// ([`ClosedFormLanes::set_lane`]); their coefficients may differ.
    pub fn same_structure(&self, other: &ClosedFormKernel<N>) -> bool {
        same_pattern(&self.lanes, &other.lanes)
    }

    /// Whether `other` computes the same H and C(q, dq) dq + g(q) to the bit: the same pattern
    /// and the same coefficients (friction may differ: it is in neither; an armature changes
    /// the fit's rounding, so a model with one has other coefficients). Then
    /// [`StateTerms::bias`] of either kernel is the other's [`ClosedFormKernel::bias`] at the
    /// same state.
    pub fn same_terms(&self, other: &ClosedFormKernel<N>) -> bool {
        let (a, b) = (&self.lanes, &other.lanes);
        same_pattern(a, b)
            && a.terms
                .iter()
                .zip(b.terms.iter())
                .all(|(x, y)| x.coefficient[0].to_bits() == y.coefficient[0].to_bits())
    }

    /// The terms at the state (q, dq) that [`Self::forward_dynamics`] computes before it takes
    /// the efforts into account, into `terms` (written in place: a holder keeps them where they
    /// are, with no copy).
    #[inline]
    pub fn state_terms(&self, q: &[f64; N], dq: &[f64; N], terms: &mut StateTerms) {
        let angles = self.angles(q);
        let (q1, dq1) = (q.map(|x| [x]), dq.map(|x| [x]));
        self.lanes
            .outputs(&angles, &q1, &dq1, 0, &mut terms.outputs);
        terms.dof = N;
        for k in 0..N.min(MAX_CLOSED_FORM) {
            terms.sin[k] = angles.sin[k][0];
            terms.cos[k] = angles.cos[k][0];
        }
    }

    /// The angles of the state that `terms` were computed at, as [`Self::angles`] gives them
    /// there (for [`Self::angles_moved`]).
    #[inline]
    pub fn terms_angles(&self, terms: &StateTerms) -> Angles<N, 1> {
        Angles {
            sin: std::array::from_fn(|k| [terms.sin[k.min(MAX_CLOSED_FORM - 1)]]),
            cos: std::array::from_fn(|k| [terms.cos[k.min(MAX_CLOSED_FORM - 1)]]),
        }
    }

    /// [`Self::forward_dynamics`] at the state (q, dq) that `terms` were computed at (by
    /// [`Self::state_terms`] of this kernel), finished from them: the same bits, without
    /// computing the terms again. Terms of a kernel of another size are computed anew at
    /// (q, dq).
    #[inline]
    pub fn forward_dynamics_from(
        &self,
        terms: &StateTerms,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        if terms.dof != N {
            return self.forward_dynamics_cold(q, dq, tau);
        }
        let (dq, tau) = (dq.map(|x| [x]), tau.map(|x| [x]));
        self.lanes
            .solve_body(&terms.outputs, &dq, &tau)
            .map(|ddq| ddq.map(|[x]| x))
            .map_err(|(_, pivot, value)| (pivot, value))
    }

    /// [`Self::forward_dynamics`] out of line, for the misuse of terms of another kernel (so
    /// that the callers' code is as without the check).
    #[cold]
    #[inline(never)]
    fn forward_dynamics_cold(
        &self,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        self.forward_dynamics(q, dq, tau)
    }

    /// Joint accelerations under the joint efforts `tau` (N m or N), with the model's viscous
    /// friction; `Err((pivot, value))` when H is not positive definite (the LDL^T pivot, or
    /// the ratio of leading minors that fails for the adjugate solve).
    ///
    /// The single kernel runs baseline x86-64 code (its AVX2 build measured slower here); the
    /// lanes run AVX2 code where the CPU has it, without fused multiply-add, so that every lane
    /// is this function's bits.
    #[inline]
    pub fn forward_dynamics(
        &self,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        self.forward_dynamics_at(&self.angles(q), q, dq, tau)
    }

    /// C(q, dq) dq + g(q), friction aside: what a model-based law adds to its feedback.
    #[inline]
    pub fn bias(&self, q: &[f64; N], dq: &[f64; N]) -> [f64; N] {
        self.lanes
            .bias(&q.map(|x| [x]), &dq.map(|x| [x]))
            .map(|[x]| x)
    }

    /// The sines and cosines of the angles the terms depend on, at `q`
    /// ([`ClosedFormLanes::angles`]).
    #[inline(always)]
    pub fn angles(&self, q: &[f64; N]) -> Angles<N, 1> {
        self.lanes.angles(&q.map(|x| [x]))
    }

    /// `base` moved by `delta` to `q` ([`ClosedFormLanes::angles_moved`]).
    #[inline(always)]
    pub fn angles_moved(
        &self,
        base: &Angles<N, 1>,
        delta: &[f64; N],
        q: &[f64; N],
    ) -> Angles<N, 1> {
        self.lanes
            .angles_moved(base, &delta.map(|x| [x]), &q.map(|x| [x]))
    }

    /// [`Self::forward_dynamics`] at a state whose angles are `angles`
    /// ([`ClosedFormLanes::forward_dynamics_at`]).
    #[inline(always)]
    pub fn forward_dynamics_at(
        &self,
        angles: &Angles<N, 1>,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        let (q, dq, tau) = (q.map(|x| [x]), dq.map(|x| [x]), tau.map(|x| [x]));
        self.lanes
            .forward_dynamics_at(angles, &q, &dq, &tau)
            .map(|ddq| ddq.map(|[x]| x))
            .map_err(|(_, pivot, value)| (pivot, value))
    }
}

/// The terms kept while a closed form is built.
struct Terms<const N: usize> {
    /// Per term, each joint's basis function.
    digits: Vec<[usize; N]>,
    monomial: Vec<u8>,
    coefficients: Vec<[f64; 1]>,
}

impl<const N: usize> Default for Terms<N> {
    fn default() -> Self {
        Self {
            digits: Vec::new(),
            monomial: Vec::new(),
            coefficients: Vec::new(),
        }
    }
}

impl<const N: usize> Terms<N> {
    /// Keeps the term `c` x monomial `m` x basis functions `d` (one per joint) when `c` is
    /// above the fit's rounding noise, 1e-13 of `scale`.
    fn keep(&mut self, c: f64, d: [usize; N], m: usize, scale: f64) {
        if c.abs() > 1e-13 * scale {
            self.digits.push(d);
            self.monomial.push(m as u8);
            self.coefficients.push([c]);
        }
    }
}

impl<const N: usize, const W: usize> ClosedFormLanes<N, W> {
    /// Every lane `kernel`.
    pub fn new(kernel: &ClosedFormKernel<N>) -> Self {
        let one = &kernel.lanes;
        Self {
            pattern: one.pattern.clone(),
            compiled: one.compiled,
            terms: one
                .terms
                .iter()
                .map(|t| Term {
                    coefficient: [t.coefficient[0]; W],
                    product: t.product,
                    monomial: t.monomial,
                })
                .collect(),
            armature: one.armature.map(|[a]| [a; W]),
            damping: one.damping.map(|[d]| [d; W]),
        }
    }

    /// Lane `lane` takes the coefficients of `kernel`; `false` (and nothing changes) when
    /// `kernel` has another pattern or the lane is out of range.
    pub fn set_lane(&mut self, lane: usize, kernel: &ClosedFormKernel<N>) -> bool {
        let one = &kernel.lanes;
        if lane >= W || !same_pattern(self, one) {
            return false;
        }
        for (t, k) in self.terms.iter_mut().zip(one.terms.iter()) {
            t.coefficient[lane] = k.coefficient[0];
        }
        for i in 0..N {
            self.armature[i][lane] = one.armature[i][0];
            self.damping[i][lane] = one.damping[i][0];
        }
        true
    }

    avx_dispatch! {
        /// The forward dynamics of lane k's model at state k, for every lane: lane k is bit for
        /// bit [`ClosedFormKernel::forward_dynamics`] of its model. `Err((lane, pivot, value))`
        /// when a lane's H is not positive definite (the first such lane).
        #[inline]
        pub fn forward_dynamics(
            &self,
            q: &[[f64; W]; N],
            dq: &[[f64; W]; N],
            tau: &[[f64; W]; N],
        ) -> Result<[[f64; W]; N], (usize, usize, f64)>
        where W > 1, avx2 = forward_dynamics_avx2
        { self.forward_dynamics_body(&self.angles_body(q), q, dq, tau) }
    }

    avx_dispatch! {
        /// [`Self::forward_dynamics`] at a state whose angles' sines and cosines are `angles`
        /// (from [`Self::angles`] or [`Self::angles_moved`]): the RK4 stages after the first
        /// carry the first stage's by angle addition instead of computing them anew.
        #[inline(always)]
        pub fn forward_dynamics_at(
            &self,
            angles: &Angles<N, W>,
            q: &[[f64; W]; N],
            dq: &[[f64; W]; N],
            tau: &[[f64; W]; N],
        ) -> Result<[[f64; W]; N], (usize, usize, f64)>
        where W > 1, avx2 = forward_dynamics_at_avx2
        { self.forward_dynamics_body(angles, q, dq, tau) }
    }

    avx_dispatch! {
        /// The sines and cosines of the angles the terms depend on, at `q`.
        #[inline(always)]
        pub fn angles(&self, q: &[[f64; W]; N]) -> Angles<N, W>
        where W > 1, avx2 = angles_avx2
        { self.angles_body(q) }
    }

    #[inline(always)]
    pub(crate) fn angles_body(&self, q: &[[f64; W]; N]) -> Angles<N, W> {
        let mut angles = Angles {
            sin: [[0.0; W]; N],
            cos: [[1.0; W]; N],
        };
        for &k in self.pattern.used.iter() {
            if self.pattern.coordinates[k] == Coordinate::Angle {
                (angles.sin[k], angles.cos[k]) = lanes_sin_cos(&q[k]);
            }
        }
        angles
    }

    avx_dispatch! {
        /// The angles of `base` moved by `delta` (the state `q` = base + delta): by angle addition
        /// where |delta| <= 1e-3 rad (sin and cos of delta by their series to the first neglected
        /// term below 1e-17 absolute), by `sin_cos(q)` elsewhere, lane by lane.
        #[inline(always)]
        pub fn angles_moved(
            &self,
            base: &Angles<N, W>,
            delta: &[[f64; W]; N],
            q: &[[f64; W]; N],
        ) -> Angles<N, W>
        where W > 1, avx2 = angles_moved_avx2
        { self.angles_moved_body(base, delta, q) }
    }

    #[inline(always)]
    pub(crate) fn angles_moved_body(
        &self,
        base: &Angles<N, W>,
        delta: &[[f64; W]; N],
        q: &[[f64; W]; N],
    ) -> Angles<N, W> {
        let mut moved = *base;
        for &k in self.pattern.used.iter() {
            if self.pattern.coordinates[k] != Coordinate::Angle {
                continue;
            }
            let mut far = false;
            for l in 0..W {
                let d = delta[k][l];
                let d2 = d * d;
                // sin d = d (1 - d^2/6 (1 - d^2/20)), cos d - 1 = -d^2/2 (1 - d^2/12).
                let sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0)));
                let cm1 = -(d2 * 0.5) * (1.0 - d2 * (1.0 / 12.0));
                let (s0, c0) = (base.sin[k][l], base.cos[k][l]);
                moved.sin[k][l] = s0 + (s0 * cm1 + c0 * sd);
                moved.cos[k][l] = c0 + (c0 * cm1 - s0 * sd);
                far |= !(d.abs() <= 1e-3);
            }
            if far {
                for l in 0..W {
                    if !(delta[k][l].abs() <= 1e-3) {
                        (moved.sin[k][l], moved.cos[k][l]) = crate::trig::sin_cos(q[k][l]);
                    }
                }
            }
        }
        moved
    }

    avx_dispatch! {
        /// C(q, dq) dq + g(q) in every lane: lane k is bit for bit [`ClosedFormKernel::bias`] of
        /// its model at state k (AVX2 code for several lanes where the CPU has it, without fused
        /// multiply-add, as [`Self::forward_dynamics`]).
        #[inline]
        pub fn bias(&self, q: &[[f64; W]; N], dq: &[[f64; W]; N]) -> [[f64; W]; N]
        where W > 1, avx2 = bias_avx2
        { self.bias_body(q, dq) }
    }

    #[inline(always)]
    fn bias_body(&self, q: &[[f64; W]; N], dq: &[[f64; W]; N]) -> [[f64; W]; N] {
        let mut out = [[0.0; W]; MAX_OUTPUTS];
        let nh = N * (N + 1) / 2;
        self.outputs(&self.angles_body(q), q, dq, nh, &mut out);
        std::array::from_fn(|i| out[nh + i])
    }

    /// H (lower triangle, armature aside) and the bias, by the terms, from output `first` on
    /// (0: all; N (N + 1) / 2: the bias alone; the outputs before `first` are left as they
    /// are): with the table of products of the used joints' basis functions sized for their
    /// count (at most [`MAX_CLOSED_FORM_USED`]; 1, 8, 32 or 128 entries, indexed with a mask,
    /// so that the sums have no bounds checks).
    #[inline(always)]
    fn outputs(
        &self,
        angles: &Angles<N, W>,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        first: usize,
        out: &mut [[f64; W]; MAX_OUTPUTS],
    ) {
        let nh = N * (N + 1) / 2;
        if let Some(compiled) = self.compiled
            && (first == 0 || first == nh)
        {
            // By an array expression, not `from_fn`: built in place (960 bytes for 8 lanes).
            let basis = [
                self.basis(0, angles, q),
                self.basis(1, angles, q),
                self.basis(2, angles, q),
            ];
            if compiled.outputs(&self.terms, &basis, &monomials(dq), first == 0, out) {
                return;
            }
        }
        match self.pattern.used.len() {
            0 => self.outputs_with::<1>(angles, q, dq, first, out),
            1 => self.outputs_with::<8>(angles, q, dq, first, out),
            2 => self.outputs_with::<32>(angles, q, dq, first, out),
            _ => self.outputs_with::<128>(angles, q, dq, first, out),
        }
    }

    #[inline(always)]
    fn outputs_with<const SIZE: usize>(
        &self,
        angles: &Angles<N, W>,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        first: usize,
        out: &mut [[f64; W]; MAX_OUTPUTS],
    ) {
        // Each used joint's basis functions, by value (in registers), then their products
        // with constant indices: a table built entry by entry from earlier entries made the
        // compiler read pairs of entries just written one by one, a stalled store forwarding
        // that cost a tenth of an RK4 step. Entry a + 5 b + 25 c is f_0[a] f_1[b] f_2[c],
        // multiplied in that order (f[0] = 1).
        let p = &self.pattern;
        let basis = |u: usize| self.basis(u, angles, q);
        let mut products = [[1.0; W]; SIZE];
        match SIZE {
            1 => {}
            8 => products[..BASIS].copy_from_slice(&basis(0)),
            32 => {
                let (f0, f1) = (basis(0), basis(1));
                for b in 0..BASIS {
                    for a in 0..BASIS {
                        products[(a + BASIS * b) & (SIZE - 1)] = mul(&f0[a], &f1[b]);
                    }
                }
            }
            _ => {
                let (f0, f1, f2) = (basis(0), basis(1), basis(2));
                for c in 0..BASIS {
                    for b in 0..BASIS {
                        for a in 0..BASIS {
                            let v = mul(&mul(&f0[a], &f1[b]), &f2[c]);
                            products[(a + BASIS * (b + BASIS * c)) & (SIZE - 1)] = v;
                        }
                    }
                }
            }
        }
        let monomial = monomials(dq);
        let nh = N * (N + 1) / 2;
        let outputs = (nh + N).min(MAX_OUTPUTS);
        let terms_of = |o: usize| {
            let start = o.checked_sub(1).map_or(0, |before| p.ends[before] as usize);
            self.terms
                .get(start..p.ends[o] as usize)
                .unwrap_or_default()
        };
        // H's terms have the monomial 1, whose product c 1 = c is exact: H's outputs skip it
        // (the same bits, a load and a multiplication fewer per term).
        for o in first..nh.min(outputs) {
            sum_terms(
                terms_of(o),
                |sums, k, t| sums.add(k, t, &products[t.product as usize & (SIZE - 1)]),
                &mut out[o],
            );
        }
        for o in first.max(nh)..outputs {
            sum_terms(
                terms_of(o),
                |sums, k, t| {
                    let m = &monomial[t.monomial as usize & 15];
                    sums.add_m(k, t, m, &products[t.product as usize & (SIZE - 1)]);
                },
                &mut out[o],
            );
        }
    }

    /// The basis functions of used joint `u` (all 1 beyond the used joints), in every lane.
    #[inline(always)]
    fn basis(&self, u: usize, angles: &Angles<N, W>, q: &[[f64; W]; N]) -> [[f64; W]; BASIS] {
        let p = &self.pattern;
        let mut f = [[1.0; W]; BASIS];
        let Some(&k) = p.used.get(u) else {
            return f;
        };
        match p.coordinates[k] {
            Coordinate::Angle => {
                let (sin, cos) = (&angles.sin[k], &angles.cos[k]);
                for l in 0..W {
                    let (s, c) = (sin[l], cos[l]);
                    (f[1][l], f[2][l]) = (c, s);
                    f[3][l] = c * c - s * s;
                    f[4][l] = 2.0 * (s * c);
                }
            }
            Coordinate::Offset => {
                for l in 0..W {
                    let x = q[k][l];
                    f[1][l] = x;
                    f[2][l] = x * x;
                    f[3][l] = f[2][l] * x;
                    f[4][l] = f[2][l] * f[2][l];
                }
            }
        }
        f
    }

    #[inline(always)]
    pub(crate) fn forward_dynamics_body(
        &self,
        angles: &Angles<N, W>,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        let mut out = [[0.0; W]; MAX_OUTPUTS];
        self.outputs(angles, q, dq, 0, &mut out);
        self.solve_body(&out, dq, tau)
    }

    /// The forward dynamics from the outputs (H's lower triangle, then the bias) at a state of
    /// velocities `dq`: H ddq = tau - bias - D dq, with the armature on H's diagonal.
    #[inline(always)]
    fn solve_body(
        &self,
        out: &[[f64; W]; MAX_OUTPUTS],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        let nh = N * (N + 1) / 2;
        let mut rhs = [[0.0; W]; N];
        for i in 0..N {
            for l in 0..W {
                rhs[i][l] = tau[i][l] - out[nh + i][l] - self.damping[i][l] * dq[i][l];
            }
        }
        let mut h = [[[0.0; W]; N]; N];
        for i in 0..N {
            for j in 0..N {
                h[i][j] = out[lower(i, j)];
            }
            for l in 0..W {
                h[i][i][l] += self.armature[i][l];
            }
        }
        if N <= 3 {
            return solve_by_cofactors(&h, &rhs);
        }
        // H = L D L^T: u[r][c] = L_rc D_c (r > c), inv[c] = 1 / D_c.
        let mut u = [[[0.0; W]; N]; N];
        let mut inv = [[0.0; W]; N];
        for c in 0..N {
            let mut d = h[c][c];
            for l in 0..W {
                for k in 0..c {
                    d[l] -= u[c][k][l] * (u[c][k][l] * inv[k][l]);
                }
            }
            if let Some(l) = (0..W).find(|&l| !(d[l] > 0.0)) {
                return Err((l, c, d[l]));
            }
            for l in 0..W {
                inv[c][l] = 1.0 / d[l];
            }
            for r in c + 1..N {
                let mut s = h[r][c];
                for l in 0..W {
                    for k in 0..c {
                        s[l] -= u[r][k][l] * (u[c][k][l] * inv[k][l]);
                    }
                }
                u[r][c] = s;
            }
        }
        // L y = rhs, then D z = y, then L^T ddq = z.
        for r in 0..N {
            for k in 0..r {
                for l in 0..W {
                    rhs[r][l] -= (u[r][k][l] * inv[k][l]) * rhs[k][l];
                }
            }
        }
        for r in 0..N {
            for l in 0..W {
                rhs[r][l] *= inv[r][l];
            }
        }
        for r in (0..N).rev() {
            for k in r + 1..N {
                for l in 0..W {
                    rhs[r][l] -= (u[k][r][l] * inv[r][l]) * rhs[k][l];
                }
            }
        }
        Ok(rhs)
    }
}

/// The velocity monomials in every lane: entry 1 + lower(j, k) is dq_j dq_k, entry 0 (the
/// monomial of gravity's terms) is 1, and the rest is unused.
#[inline(always)]
fn monomials<const N: usize, const W: usize>(dq: &[[f64; W]; N]) -> [[f64; W]; 16] {
    let mut monomial = [[1.0; W]; 16];
    for j in 0..N {
        for k in 0..=j {
            for l in 0..W {
                monomial[1 + lower(j, k)][l] = dq[j][l] * dq[k][l];
            }
        }
    }
    monomial
}

/// One output's terms summed into `out`, `term` adding one term into partial sum `k` of
/// [`Sums`] (term t into sum t mod 4, so that the additions form four short chains instead of
/// one long one), read four terms at a time as fixed-size chunks (no bounds check per term),
/// the last one to three into the first sums. The compiled patterns make the same calls with
/// constant indices ([`compiled`]), so the two give the same bits.
#[inline(always)]
fn sum_terms<const W: usize>(
    terms: &[Term<W>],
    term: impl Fn(&mut Sums<W>, usize, &Term<W>),
    out: &mut [f64; W],
) {
    let mut sums = Sums::ZERO;
    let (fours, rest) = terms.as_chunks::<4>();
    for [t0, t1, t2, t3] in fours {
        term(&mut sums, 0, t0);
        term(&mut sums, 1, t1);
        term(&mut sums, 2, t2);
        term(&mut sums, 3, t3);
    }
    match rest {
        [t0, t1, t2, ..] => {
            term(&mut sums, 0, t0);
            term(&mut sums, 1, t1);
            term(&mut sums, 2, t2);
        }
        [t0, t1] => {
            term(&mut sums, 0, t0);
            term(&mut sums, 1, t1);
        }
        [t0] => term(&mut sums, 0, t0),
        [] => {}
    }
    *out = sums.total();
}

/// The four partial sums of one output: term t goes into sum t mod 4, the total is
/// (s0 + s1) + (s2 + s3). The one definition of that order, for the interpreted terms
/// ([`sum_terms`]) and the compiled ones.
struct Sums<const W: usize>([[f64; W]; 4]);

impl<const W: usize> Sums<W> {
    const ZERO: Self = Self([[0.0; W]; 4]);

    /// Sum `k` += c f (a term of H, whose monomial is 1).
    #[inline(always)]
    fn add(&mut self, k: usize, t: &Term<W>, f: &[f64; W]) {
        for l in 0..W {
            self.0[k][l] += t.coefficient[l] * f[l];
        }
    }

    /// Sum `k` += (c m) f (a term of the bias).
    #[inline(always)]
    fn add_m(&mut self, k: usize, t: &Term<W>, m: &[f64; W], f: &[f64; W]) {
        for l in 0..W {
            self.0[k][l] += (t.coefficient[l] * m[l]) * f[l];
        }
    }

    #[inline(always)]
    fn total(&self) -> [f64; W] {
        let s = &self.0;
        let mut total = [0.0; W];
        for l in 0..W {
            total[l] = (s[0][l] + s[1][l]) + (s[2][l] + s[3][l]);
        }
        total
    }
}

/// Lane-wise a b, the products of basis functions (by a loop: `std::array::from_fn` kept eight
/// lanes out of vector registers).
#[inline(always)]
fn mul<const W: usize>(a: &[f64; W], b: &[f64; W]) -> [f64; W] {
    let mut product = [0.0; W];
    for l in 0..W {
        product[l] = a[l] * b[l];
    }
    product
}

/// H ddq = rhs for N <= 3 by the adjugate, in every lane: ddq = adj(H) rhs / det H, whose
/// chain of dependent operations (the cofactors, the determinant, one division) is a third of
/// an LDL^T solve's (three divisions in a row). H is positive definite exactly when its leading
/// minors are (Sylvester's criterion); otherwise `Err((lane, pivot, value))` with the LDL^T
/// pivot that fails, the ratio of the leading minors.
#[inline(always)]
fn solve_by_cofactors<const N: usize, const W: usize>(
    h: &[[[f64; W]; N]; N],
    rhs: &[[f64; W]; N],
) -> Result<[[f64; W]; N], (usize, usize, f64)> {
    let mut x = [[0.0; W]; N];
    let mut minors = [[0.0; W]; 3];
    for l in 0..W {
        let at = |i: usize, j: usize| h[i.min(N - 1)][j.min(N - 1)][l];
        let b = |i: usize| rhs[i.min(N - 1)][l];
        match N {
            1 => {
                minors[0][l] = at(0, 0);
                x[0][l] = b(0) / at(0, 0);
            }
            2 => {
                let det = at(0, 0) * at(1, 1) - at(0, 1) * at(0, 1);
                (minors[0][l], minors[1][l]) = (at(0, 0), det);
                let inv = 1.0 / det;
                x[0][l] = (at(1, 1) * b(0) - at(0, 1) * b(1)) * inv;
                x[N - 1][l] = (at(0, 0) * b(1) - at(0, 1) * b(0)) * inv;
            }
            _ => {
                let c00 = at(1, 1) * at(2, 2) - at(1, 2) * at(1, 2);
                let c01 = at(1, 2) * at(0, 2) - at(0, 1) * at(2, 2);
                let c02 = at(0, 1) * at(1, 2) - at(1, 1) * at(0, 2);
                let c11 = at(0, 0) * at(2, 2) - at(0, 2) * at(0, 2);
                let c12 = at(0, 1) * at(0, 2) - at(0, 0) * at(1, 2);
                let c22 = at(0, 0) * at(1, 1) - at(0, 1) * at(0, 1);
                let det = (at(0, 0) * c00 + at(0, 1) * c01) + at(0, 2) * c02;
                (minors[0][l], minors[1][l], minors[2][l]) = (at(0, 0), c22, det);
                let inv = 1.0 / det;
                let (b0, b1, b2) = (b(0), b(1), b(2));
                x[0][l] = ((c00 * b0 + c01 * b1) + c02 * b2) * inv;
                x[1.min(N - 1)][l] = ((c01 * b0 + c11 * b1) + c12 * b2) * inv;
                x[N - 1][l] = ((c02 * b0 + c12 * b1) + c22 * b2) * inv;
            }
        }
    }
    // One test over every lane and minor (no branch per entry), then the first that fails.
    let mut all_positive = true;
    for minor in minors.iter().take(N.min(3)) {
        for &m in minor {
            all_positive &= m > 0.0;
        }
    }
    if all_positive {
        return Ok(x);
    }
    for l in 0..W {
        for c in 0..N.min(3) {
            if !(minors[c][l] > 0.0) {
                let value = if c == 0 {
                    minors[0][l]
                } else {
                    minors[c][l] / minors[c - 1][l]
                };
                return Err((l, c, value));
            }
        }
    }
    Ok(x)
}

/// (sin, cos) in every lane: four lanes at once by `sin_cos4`, the same bits as `sin_cos`.
#[inline(always)]
fn lanes_sin_cos<const W: usize>(q: &[f64; W]) -> ([f64; W], [f64; W]) {
    let (mut sn, mut cs) = ([0.0; W], [0.0; W]);
    let mut k = 0;
    while k + 4 <= W {
        let x = [q[k], q[k + 1], q[k + 2], q[k + 3]];
        // The AVX2 body called directly, so that it can be inlined into the AVX2 kernel.
        #[cfg(target_arch = "x86_64")]
        let (s4, c4) = if crate::simd::has_avx2() {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { crate::trig::sin_cos4_avx2(&x) }
        } else {
            crate::trig::sin_cos4(&x)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let (s4, c4) = crate::trig::sin_cos4(&x);
        sn[k..k + 4].copy_from_slice(&s4);
        cs[k..k + 4].copy_from_slice(&c4);
        k += 4;
    }
    for k in k..W {
        (sn[k], cs[k]) = crate::trig::sin_cos(q[k]);
    }
    (sn, cs)
}

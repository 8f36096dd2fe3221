//! The chain kernel's batched forward dynamics: `W` states at once (`W` runs advanced in lock
//! step, each lane its own model of one structure), in the lanes of `crate::lanes`, the same
//! recursions as [`ChainKernel::forward_dynamics`] written over lanes so that the compiler
//! vectorises across runs (with AVX2, four states cost well under half of four states alone:
//! docs/performance.md). The scalar kernel stays its own code: written over one lane, the same
//! recursions were slower than the scalar kernel.

use crate::axis::Axis;
use crate::chain_kernel::ChainKernel;
use crate::kinematics::joint_rotation;
use crate::lanes::{M, S, V};
use crate::simd::avx2_dispatch;

/// e_K * d.
#[inline(always)]
fn unit_scaled<const K: usize, const W: usize>(d: S<W>) -> V<W> {
    let mut v = V::zero();
    v.0[K] = d;
    v
}

/// w x (e_K d).
#[inline(always)]
fn cross_unit<const K: usize, const W: usize>(w: &V<W>, d: S<W>) -> V<W> {
    let z = S::splat(0.0);
    let [x, y, zz] = w.0;
    match K {
        0 => V([z, zz * d, -(y * d)]),
        1 => V([-(zz * d), z, x * d]),
        _ => V([y * d, -(x * d), z]),
    }
}

impl Axis {
    /// axis * d.
    #[inline(always)]
    fn scaled_lanes<const W: usize>(&self, d: S<W>) -> V<W> {
        match *self {
            Axis::X(s) => unit_scaled::<0, W>(d * s),
            Axis::Y(s) => unit_scaled::<1, W>(d * s),
            Axis::Z(s) => unit_scaled::<2, W>(d * s),
            Axis::General(a) => V::splat(&a).scale(d),
        }
    }

    /// axis . v.
    #[inline(always)]
    fn dot_lanes<const W: usize>(&self, v: &V<W>) -> S<W> {
        match *self {
            Axis::X(s) => v.0[0] * s,
            Axis::Y(s) => v.0[1] * s,
            Axis::Z(s) => v.0[2] * s,
            Axis::General(a) => v.dot_f(&a),
        }
    }

    /// w x (axis d).
    #[inline(always)]
    fn cross_after_lanes<const W: usize>(&self, w: &V<W>, d: S<W>) -> V<W> {
        match *self {
            Axis::X(s) => cross_unit::<0, W>(w, d * s),
            Axis::Y(s) => cross_unit::<1, W>(w, d * s),
            Axis::Z(s) => cross_unit::<2, W>(w, d * s),
            Axis::General(a) => w.cross(V::splat(&a).scale(d)),
        }
    }

    /// I axis for a symmetric I (a column for a coordinate axis).
    #[inline(always)]
    fn times_lanes<const W: usize>(&self, i: &M<W>) -> V<W> {
        match *self {
            Axis::X(s) => i.column(0).scale_f(s),
            Axis::Y(s) => i.column(1).scale_f(s),
            Axis::Z(s) => i.column(2).scale_f(s),
            Axis::General(a) => i.mul_v(V::splat(&a)),
        }
    }
}

/// (sin, cos) of `sign * q` in every lane: four lanes at once by `sin_cos4`, the same bits.
#[inline(always)]
fn lanes_sin_cos<const W: usize>(sign: f64, q: &[f64; W]) -> (S<W>, S<W>) {
    let (mut sn, mut cs) = (S::splat(0.0), S::splat(0.0));
    let mut k = 0;
    while k + 4 <= W {
        let x = [
            sign * q[k],
            sign * q[k + 1],
            sign * q[k + 2],
            sign * q[k + 3],
        ];
        let (s4, c4) = sin_cos4_out_of_line(&x);
        sn.0[k..k + 4].copy_from_slice(&s4);
        cs.0[k..k + 4].copy_from_slice(&c4);
        k += 4;
    }
    for k in k..W {
        (sn.0[k], cs.0[k]) = crate::trig::sin_cos(sign * q[k]);
    }
    (sn, cs)
}

/// `sin_cos4`, kept out of this kernel: inlined into its AVX2 body it made the kernel slower
/// (register pressure in a large function; docs/performance.md).
#[inline(never)]
fn sin_cos4_out_of_line(x: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
    crate::trig::sin_cos4(x)
}

/// A body's rotation in its parent, per lane: the identity, a rotation about a coordinate axis
/// (a joint about that axis with no placement rotation) by the angle with sine and cosine
/// (s, c), or a general matrix. The variant is the same in every lane (it depends on the model).
#[derive(Clone, Copy, Debug)]
enum Rot<const W: usize> {
    Identity,
    X(S<W>, S<W>),
    Y(S<W>, S<W>),
    Z(S<W>, S<W>),
    General(M<W>),
}

/// The rotation in the plane (A, B) by (s, c): a' = c a - s b, b' = s a + c b.
#[inline(always)]
fn plane<const A: usize, const B: usize, const W: usize>(v: &V<W>, s: S<W>, c: S<W>) -> V<W> {
    let mut out = *v;
    out.0[A] = c * v.0[A] - s * v.0[B];
    out.0[B] = s * v.0[A] + c * v.0[B];
    out
}

/// R I R^T for the rotation in the plane (A, B) by (s, c), I symmetric.
#[inline(always)]
fn plane_sandwich<const A: usize, const B: usize, const W: usize>(
    i: &M<W>,
    s: S<W>,
    c: S<W>,
) -> M<W> {
    let k = 3 - A - B;
    let g = |p: usize, q: usize| i.0[p][q];
    let (iaa, ibb, iab) = (g(A, A), g(B, B), g(A, B));
    let (iak, ibk) = (g(A, k), g(B, k));
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let mut o = *i;
    o.0[A][A] = cc * iaa - cs * iab * 2.0 + ss * ibb;
    o.0[B][B] = ss * iaa + cs * iab * 2.0 + cc * ibb;
    let ab = cs * (iaa - ibb) + (cc - ss) * iab;
    o.0[A][B] = ab;
    o.0[B][A] = ab;
    let ak = c * iak - s * ibk;
    let bk = s * iak + c * ibk;
    o.0[A][k] = ak;
    o.0[k][A] = ak;
    o.0[B][k] = bk;
    o.0[k][B] = bk;
    o
}

impl<const W: usize> Rot<W> {
    /// parent_from_body * v.
    #[inline(always)]
    fn apply(&self, v: &V<W>) -> V<W> {
        match self {
            Rot::Identity => *v,
            Rot::X(s, c) => plane::<1, 2, W>(v, *s, *c),
            Rot::Y(s, c) => plane::<2, 0, W>(v, *s, *c),
            Rot::Z(s, c) => plane::<0, 1, W>(v, *s, *c),
            Rot::General(m) => m.mul_v(*v),
        }
    }

    /// body_from_parent * v.
    #[inline(always)]
    fn apply_t(&self, v: &V<W>) -> V<W> {
        match self {
            Rot::Identity => *v,
            Rot::X(s, c) => plane::<1, 2, W>(v, -*s, *c),
            Rot::Y(s, c) => plane::<2, 0, W>(v, -*s, *c),
            Rot::Z(s, c) => plane::<0, 1, W>(v, -*s, *c),
            Rot::General(m) => m.tr_mul_v(*v),
        }
    }

    /// R I R^T for a symmetric I.
    #[inline(always)]
    fn sandwich(&self, i: &M<W>) -> M<W> {
        match self {
            Rot::Identity => *i,
            Rot::X(s, c) => plane_sandwich::<1, 2, W>(i, *s, *c),
            Rot::Y(s, c) => plane_sandwich::<2, 0, W>(i, *s, *c),
            Rot::Z(s, c) => plane_sandwich::<0, 1, W>(i, *s, *c),
            Rot::General(m) => m.sandwich(i),
        }
    }
}

/// `m (|p|^2 1 - p p^T) + 2 (p . h) 1 - h p^T - p h^T`: what moving a body of mass m and first
/// moment h (about its origin) by p adds to its inertia about the new origin.
#[inline(always)]
fn shift<const W: usize>(m: S<W>, h: &V<W>, p: &V<W>) -> M<W> {
    let d = p.dot(*p) * m + p.dot(*h) * 2.0;
    let z = S::splat(0.0);
    let mut s = M([[z; 3]; 3]);
    for i in 0..3 {
        for j in 0..3 {
            let diag = if i == j { d } else { z };
            s.0[i][j] = diag - (p.0[i] * m * p.0[j] + h.0[i] * p.0[j] + p.0[i] * h.0[j]);
        }
    }
    s
}

/// The inertial constants of each lane: the bodies' masses, first moments and inertias, the
/// joints' armature and friction, one model per lane (models of one structure: the same
/// joints, axes and placements).
#[derive(Clone, Debug)]
pub(crate) struct LaneConstants<const N: usize, const W: usize> {
    mass: [S<W>; N],
    h: [V<W>; N],
    inertia: [M<W>; N],
    armature: [S<W>; N],
    damping: [S<W>; N],
}

impl<const N: usize, const W: usize> LaneConstants<N, W> {
    /// Every lane `kernel`'s constants.
    fn splat(kernel: &ChainKernel<N>) -> Self {
        let j = &kernel.joints;
        Self {
            mass: std::array::from_fn(|i| S::splat(j[i].mass)),
            h: std::array::from_fn(|i| V::splat(&j[i].h)),
            inertia: std::array::from_fn(|i| M::splat(&j[i].inertia_o)),
            armature: std::array::from_fn(|i| S::splat(j[i].armature)),
            damping: std::array::from_fn(|i| S::splat(j[i].damping)),
        }
    }

    /// Lane `lane` takes `kernel`'s constants.
    fn set(&mut self, lane: usize, kernel: &ChainKernel<N>) {
        for (i, j) in kernel.joints.iter().enumerate() {
            self.mass[i].0[lane] = j.mass;
            self.armature[i].0[lane] = j.armature;
            self.damping[i].0[lane] = j.damping;
            for r in 0..3 {
                self.h[i].0[r].0[lane] = j.h[r];
                for c in 0..3 {
                    self.inertia[i].0[r][c].0[lane] = j.inertia_o[(r, c)];
                }
            }
        }
    }
}

/// The chain kernel over `W` lanes whose models may differ in their inertial constants
/// (masses, first moments, inertias, armature, friction: a payload, an inertia error per run)
/// but share one structure (joints, axes, placements, gravity): each lane computes, bit for
/// bit, what [`ChainKernel::forward_dynamics`] of its own model gives.
#[derive(Clone, Debug)]
pub struct ChainKernelLanes<const N: usize, const W: usize> {
    structure: ChainKernel<N>,
    constants: LaneConstants<N, W>,
}

impl<const N: usize, const W: usize> ChainKernelLanes<N, W> {
    /// Every lane `kernel`.
    pub fn new(kernel: &ChainKernel<N>) -> Self {
        Self {
            structure: kernel.clone(),
            constants: LaneConstants::splat(kernel),
        }
    }

    /// Lane `lane` takes the constants of `kernel`; `false` (and nothing changes) when
    /// `kernel` has another structure or the lane is out of range.
    pub fn set_lane(&mut self, lane: usize, kernel: &ChainKernel<N>) -> bool {
        if lane >= W || !self.structure.same_structure(kernel) {
            return false;
        }
        self.constants.set(lane, kernel);
        true
    }

    /// The forward dynamics of lane k's model at state k, for every lane (see
    /// [`ChainKernel::forward_dynamics_lanes`]).
    #[inline]
    pub fn forward_dynamics(
        &self,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        self.structure.lanes_dispatch(&self.constants, q, dq, tau)
    }
}

impl<const N: usize> ChainKernel<N> {
    /// Whether `other` has this kernel's structure (joints, axes, placements, gravity), its
    /// inertial constants aside.
    pub fn same_structure(&self, other: &ChainKernel<N>) -> bool {
        self.base_accel == other.base_accel
            && self.joints.iter().zip(&other.joints).all(|(a, b)| {
                a.placement_rot == b.placement_rot
                    && a.placement_rot_is_identity == b.placement_rot_is_identity
                    && a.placement_pos == b.placement_pos
                    && a.axis == b.axis
                    && a.s == b.s
                    && a.prismatic == b.prismatic
            })
    }

    /// The forward dynamics of `W` states at once (`W` runs of this model advanced in lock
    /// step), `q[i][k]` being joint i of run k: lane k of the result is bit for bit what
    /// [`ChainKernel::forward_dynamics`] gives for run k (the same operations in the same
    /// order; the loops over lanes are what the compiler vectorises).
    /// `Err((lane, pivot, value))` when a run's H is not positive definite.
    ///
    /// On x86-64 CPUs with AVX2 (checked at run time) the same code is compiled for 256-bit
    /// registers, four lanes per instruction: only the instructions change, not the operations
    /// (no fused multiply-add is enabled), so the results are the same bits.
    ///
    /// Every lane is this model (its constants copied into lanes at each call); a batch that
    /// calls it repeatedly holds a [`ChainKernelLanes`], which also lets the lanes' models
    /// differ.
    #[inline]
    pub fn forward_dynamics_lanes<const W: usize>(
        &self,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        ChainKernelLanes::new(self).forward_dynamics(q, dq, tau)
    }

    avx2_dispatch! {
        #[inline]
        fn lanes_dispatch[const W: usize](
            &self,
            constants: &LaneConstants<N, W>,
            q: &[[f64; W]; N],
            dq: &[[f64; W]; N],
            tau: &[[f64; W]; N],
        ) -> Result<[[f64; W]; N], (usize, usize, f64)>
        where true, avx2 = forward_dynamics_lanes_avx2
        { self.lanes_body(constants, q, dq, tau) }
    }

    /// The recursions, inlined into each compiled variant: the structure from `self`, the
    /// inertial constants from `c`.
    #[inline(always)]
    pub(crate) fn lanes_body<const W: usize>(
        &self,
        c: &LaneConstants<N, W>,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        let zero = V::<W>::zero();
        // Kinematics: parent_from_body rotation and the body origin in the parent.
        let mut rot = [Rot::<W>::Identity; N];
        let mut pos = [zero; N];
        for i in 0..N {
            let j = &self.joints[i];
            let qi = S(q[i]);
            if j.prismatic {
                if !j.placement_rot_is_identity {
                    rot[i] = Rot::General(M::splat(&j.placement_rot));
                }
                pos[i] = V::splat(&j.placement_pos)
                    + M::const_mul_v(&j.placement_rot, j.s.scaled_lanes(qi));
            } else {
                let sc = |sign: f64| lanes_sin_cos(sign, &q[i]);
                rot[i] = match (j.placement_rot_is_identity, j.s) {
                    (true, Axis::X(sign)) => {
                        let (sn, cs) = sc(sign);
                        Rot::X(sn, cs)
                    }
                    (true, Axis::Y(sign)) => {
                        let (sn, cs) = sc(sign);
                        Rot::Y(sn, cs)
                    }
                    (true, Axis::Z(sign)) => {
                        let (sn, cs) = sc(sign);
                        Rot::Z(sn, cs)
                    }
                    _ => Rot::General(M::from_lanes(|k| {
                        j.placement_rot * joint_rotation(&j.s, q[i][k])
                    })),
                };
                pos[i] = V::splat(&j.placement_pos);
            }
        }
        // Newton-Euler, outward: velocities and accelerations (ddq = 0, gravity as the base's
        // acceleration), then each body's force F = I a + v x* (I v).
        let (mut w, mut v, mut al, mut a) = (zero, zero, zero, V::splat(&self.base_accel));
        let mut n_body = [zero; N];
        let mut f_body = [zero; N];
        for i in 0..N {
            let j = &self.joints[i];
            let r = &rot[i];
            let p = pos[i];
            let dqi = S(dq[i]);
            let h = c.h[i];
            // The first body: as the scalar kernel.
            let (w_i, v_i, al_i, a_i) = if i == 0 {
                let a_i = r.apply_t(&a);
                if j.prismatic {
                    (zero, j.s.scaled_lanes(dqi), zero, a_i)
                } else {
                    (j.s.scaled_lanes(dqi), zero, zero, a_i)
                }
            } else if j.prismatic {
                let sv = j.s.scaled_lanes(dqi);
                let w_i = r.apply_t(&w);
                let v_i = r.apply_t(&(v + w.cross(p))) + sv;
                let al_i = r.apply_t(&al);
                // a_i = X a_parent + v_i x (S dq_i), the spatial cross product of motions.
                let a_i = r.apply_t(&(a + al.cross(p))) + j.s.cross_after_lanes(&w_i, dqi);
                (w_i, v_i, al_i, a_i)
            } else {
                let w_i = r.apply_t(&w) + j.s.scaled_lanes(dqi);
                let v_i = r.apply_t(&(v + w.cross(p)));
                let al_i = r.apply_t(&al) + j.s.cross_after_lanes(&w_i, dqi);
                let a_i = r.apply_t(&(a + al.cross(p))) + j.s.cross_after_lanes(&v_i, dqi);
                (w_i, v_i, al_i, a_i)
            };
            // Momentum I v and force I a + v x* (I v).
            let n_v = c.inertia[i].mul_v(w_i) + h.cross(v_i);
            let f_v = v_i.scale(c.mass[i]) + w_i.cross(h);
            n_body[i] = c.inertia[i].mul_v(al_i) + h.cross(a_i) + w_i.cross(n_v) + v_i.cross(f_v);
            f_body[i] = a_i.scale(c.mass[i]) + al_i.cross(h) + w_i.cross(f_v);
            (w, v, al, a) = (w_i, v_i, al_i, a_i);
        }
        // Inward: each joint's bias effort, and its body's force carried to the parent.
        let mut rhs = [S::<W>::splat(0.0); N];
        for i in (0..N).rev() {
            let j = &self.joints[i];
            let bias = if j.prismatic {
                j.s.dot_lanes(&f_body[i])
            } else {
                j.s.dot_lanes(&n_body[i])
            };
            rhs[i] = S(tau[i]) - bias - S(dq[i]) * c.damping[i];
            if i > 0 {
                let f_p = rot[i].apply(&f_body[i]);
                let n_p = rot[i].apply(&n_body[i]) + pos[i].cross(f_p);
                f_body[i - 1] += f_p;
                n_body[i - 1] += n_p;
            }
        }
        // Composite inertias, inward, each in its body's frame about its origin.
        let mut cm = [S::<W>::splat(0.0); N];
        let mut ch = [zero; N];
        let mut ci = [M([[S::splat(0.0); 3]; 3]); N];
        // Joint by joint, not as whole-array copies: those measured 10 % slower in the sweep.
        #[allow(clippy::manual_memcpy)]
        for i in 0..N {
            cm[i] = c.mass[i];
            ch[i] = c.h[i];
            ci[i] = c.inertia[i];
        }
        for i in (1..N).rev() {
            let p = pos[i];
            let h_rot = rot[i].apply(&ch[i]);
            let moved = rot[i].sandwich(&ci[i]) + shift(cm[i], &h_rot, &p);
            cm[i - 1] += cm[i];
            ch[i - 1] += h_rot + p.scale(cm[i]);
            ci[i - 1] += moved;
        }
        // H: column i is the composite's force under a unit motion of joint i, carried inward.
        let one = S::<W>::splat(1.0);
        let mut hm = [[S::<W>::splat(0.0); N]; N];
        for i in 0..N {
            let j = &self.joints[i];
            let (mut n, mut f) = if j.prismatic {
                (j.s.cross_after_lanes(&ch[i], one), j.s.scaled_lanes(cm[i]))
            } else {
                (j.s.times_lanes(&ci[i]), -j.s.cross_after_lanes(&ch[i], one))
            };
            let own = if j.prismatic {
                j.s.dot_lanes(&f)
            } else {
                j.s.dot_lanes(&n)
            };
            hm[i][i] = own + c.armature[i];
            for k in (0..i).rev() {
                let fp = rot[k + 1].apply(&f);
                n = rot[k + 1].apply(&n) + pos[k + 1].cross(fp);
                f = fp;
                let jk = &self.joints[k];
                let value = if jk.prismatic {
                    jk.s.dot_lanes(&f)
                } else {
                    jk.s.dot_lanes(&n)
                };
                hm[i][k] = value;
                hm[k][i] = value;
            }
        }
        // Cholesky H = L L^T (lower), then L y = rhs, L^T ddq = y.
        let mut l = [[S::<W>::splat(0.0); N]; N];
        for c in 0..N {
            let mut d = hm[c][c];
            for k in 0..c {
                d = d - l[c][k] * l[c][k];
            }
            if let Some(lane) = (0..W).find(|&k| !(d.0[k] > 0.0)) {
                return Err((lane, c, d.0[lane]));
            }
            let d = d.map(f64::sqrt);
            l[c][c] = d;
            let inv = one / d;
            for r in c + 1..N {
                let mut s = hm[r][c];
                for k in 0..c {
                    s = s - l[r][k] * l[c][k];
                }
                l[r][c] = s * inv;
            }
        }
        for r in 0..N {
            let mut s = rhs[r];
            for k in 0..r {
                s = s - l[r][k] * rhs[k];
            }
            rhs[r] = s / l[r][r];
        }
        for r in (0..N).rev() {
            let mut s = rhs[r];
            for k in r + 1..N {
                s = s - l[k][r] * rhs[k];
            }
            rhs[r] = s / l[r][r];
        }
        Ok(rhs.map(|x| x.0))
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use crate::ChainKernel;

    /// The AVX2 build of both kernels gives the portable build's bits (when this CPU has AVX2).
    #[test]
    fn avx2_and_portable_builds_agree_bit_for_bit() {
        if !crate::simd::has_avx2() {
            return;
        }
        let model = crate::sample::crs_a465().unwrap();
        let kernel = ChainKernel::<3>::new(&model).unwrap();
        let mut x = 0.123_f64;
        let mut next = || {
            // A fixed sequence over [-3, 3) (a Weyl sequence), no random source needed.
            x = (x + 0.618_033_988_749_895) % 1.0;
            6.0 * x - 3.0
        };
        for _ in 0..200 {
            let q: [[f64; 4]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| next()));
            let dq: [[f64; 4]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| next()));
            let tau: [[f64; 4]; 3] =
                std::array::from_fn(|_| std::array::from_fn(|_| 10.0 * next()));
            let constants = super::LaneConstants::splat(&kernel);
            let portable = kernel.lanes_body(&constants, &q, &dq, &tau).unwrap();
            // SAFETY: AVX2 checked above.
            let avx2 =
                unsafe { kernel.forward_dynamics_lanes_avx2(&constants, &q, &dq, &tau) }.unwrap();
            assert_eq!(
                portable.map(|r| r.map(f64::to_bits)),
                avx2.map(|r| r.map(f64::to_bits))
            );
            let (q0, dq0, tau0) = (q.map(|r| r[0]), dq.map(|r| r[0]), tau.map(|r| r[0]));
            let portable = kernel.scalar_body::<true>(&q0, &dq0, &tau0).unwrap();
            // SAFETY: AVX2 checked above.
            let avx2 = unsafe { kernel.forward_dynamics_avx2(&q0, &dq0, &tau0) }.unwrap();
            assert_eq!(portable.map(f64::to_bits), avx2.map(f64::to_bits));
        }
    }
}

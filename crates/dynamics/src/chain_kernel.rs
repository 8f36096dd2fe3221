//! A forward-dynamics kernel that knows its size: a serial chain of `N` joints (N at most
//! [`MAX_CHAIN_KERNEL`]), chosen when a plant is built, with every intermediate on the stack
//! and the loops unrolled by the compiler. The general path ([`Model::forward_dynamics`]) stays
//! for trees and longer chains.
//!
//! It computes the same model (1), ddq = H^-1 (tau - C dq - g - D dq), as the general path, by
//! another formulation, so that each checks the other: the general path works in the world
//! frame (every body's inertia rotated into the world at each call); this one works in the
//! bodies' own frames, where every inertia is constant (Featherstone's spatial recursions):
//! - kinematics: each body's rotation and origin in its parent (`parent_from_body`);
//! - the recursive Newton-Euler pass with ddq = 0 and the base accelerating against gravity
//!   gives the bias C dq + g, spatial velocities and accelerations carried from parent to child,
//!   body forces carried back;
//! - the composite-rigid-body pass gives H, each composite inertia moved to its parent with the
//!   parallel-axis theorem; armature is added on the diagonal;
//! - a Cholesky factorisation of the N x N matrix solves for ddq.
//!
//! Spatial vectors are pairs of 3-vectors in body coordinates, about the body origin: motion
//! (angular w, linear v of the point at the origin), force (moment n about the origin, force f).

//!
//! The recursions are written once over [`Lane`]: `f64` for one state
//! ([`ChainKernel::forward_dynamics`]) and `W` lanes for `W` states of models of one structure
//! ([`crate::ChainKernelLanes`]), each lane bit for bit the single state's result.

use nalgebra::{Matrix3, Vector3};

use crate::axis::Axis;
use crate::kinematics::joint_rotation;
use crate::lanes::{Lane, M, V};
use crate::model::Model;
use crate::simd::avx_dispatch;

/// e_K * d.
#[inline(always)]
fn unit_scaled<const K: usize, T: Lane>(d: T) -> V<T> {
    let mut v = V::zero();
    v.0[K] = d;
    v
}

/// w x (e_K d).
#[inline(always)]
fn cross_unit<const K: usize, T: Lane>(w: &V<T>, d: T) -> V<T> {
    let z = T::splat(0.0);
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
    pub(crate) fn scaled<T: Lane>(&self, d: T) -> V<T> {
        match *self {
            Axis::X(s) => unit_scaled::<0, T>(d * s),
            Axis::Y(s) => unit_scaled::<1, T>(d * s),
            Axis::Z(s) => unit_scaled::<2, T>(d * s),
            Axis::General(a) => V::splat(&a).scale(d),
        }
    }

    /// axis . v.
    #[inline(always)]
    pub(crate) fn dot<T: Lane>(&self, v: &V<T>) -> T {
        match *self {
            Axis::X(s) => v.0[0] * s,
            Axis::Y(s) => v.0[1] * s,
            Axis::Z(s) => v.0[2] * s,
            Axis::General(a) => v.dot_f(&a),
        }
    }

    /// w x (axis d).
    #[inline(always)]
    pub(crate) fn cross_after<T: Lane>(&self, w: &V<T>, d: T) -> V<T> {
        match *self {
            Axis::X(s) => cross_unit::<0, T>(w, d * s),
            Axis::Y(s) => cross_unit::<1, T>(w, d * s),
            Axis::Z(s) => cross_unit::<2, T>(w, d * s),
            Axis::General(a) => w.cross(V::splat(&a).scale(d)),
        }
    }

    /// I axis for a symmetric I (a column for a coordinate axis).
    #[inline(always)]
    fn times<T: Lane>(&self, i: &M<T>) -> V<T> {
        match *self {
            Axis::X(s) => i.column(0).scale_f(s),
            Axis::Y(s) => i.column(1).scale_f(s),
            Axis::Z(s) => i.column(2).scale_f(s),
            Axis::General(a) => i.mul_v(V::splat(&a)),
        }
    }
}

/// A body's rotation in its parent: the identity, a rotation about a coordinate axis (a joint
/// about that axis with no placement rotation) by the angle with sine and cosine (s, c), or a
/// general matrix. The variant is the same in every lane (it depends on the structure).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Rot<T> {
    Identity,
    X(T, T),
    Y(T, T),
    Z(T, T),
    General(M<T>),
}

/// The rotation in the plane (A, B) by (s, c): a' = c a - s b, b' = s a + c b; its transpose
/// with -s.
#[inline(always)]
fn plane<const A: usize, const B: usize, T: Lane>(v: &V<T>, s: T, c: T) -> V<T> {
    let mut out = *v;
    out.0[A] = c * v.0[A] - s * v.0[B];
    out.0[B] = s * v.0[A] + c * v.0[B];
    out
}

/// R I R^T for the rotation in the plane (A, B) by (s, c), I symmetric.
#[inline(always)]
fn plane_sandwich<const A: usize, const B: usize, T: Lane>(i: &M<T>, s: T, c: T) -> M<T> {
    let k = 3 - A - B;
    let (iaa, ibb, iab) = (i.at(A, A), i.at(B, B), i.at(A, B));
    let (iak, ibk) = (i.at(A, k), i.at(B, k));
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let mut o = *i;
    o.set(A, A, cc * iaa - cs * iab * 2.0 + ss * ibb);
    o.set(B, B, ss * iaa + cs * iab * 2.0 + cc * ibb);
    let ab = cs * (iaa - ibb) + (cc - ss) * iab;
    o.set(A, B, ab);
    o.set(B, A, ab);
    let ak = c * iak - s * ibk;
    let bk = s * iak + c * ibk;
    o.set(A, k, ak);
    o.set(k, A, ak);
    o.set(B, k, bk);
    o.set(k, B, bk);
    o
}

impl<T: Lane> Rot<T> {
    /// parent_from_body * v.
    #[inline(always)]
    pub(crate) fn apply(&self, v: &V<T>) -> V<T> {
        match self {
            Rot::Identity => *v,
            Rot::X(s, c) => plane::<1, 2, T>(v, *s, *c),
            Rot::Y(s, c) => plane::<2, 0, T>(v, *s, *c),
            Rot::Z(s, c) => plane::<0, 1, T>(v, *s, *c),
            Rot::General(m) => m.mul_v(*v),
        }
    }

    /// body_from_parent * v.
    #[inline(always)]
    pub(crate) fn apply_t(&self, v: &V<T>) -> V<T> {
        match self {
            Rot::Identity => *v,
            Rot::X(s, c) => plane::<1, 2, T>(v, -*s, *c),
            Rot::Y(s, c) => plane::<2, 0, T>(v, -*s, *c),
            Rot::Z(s, c) => plane::<0, 1, T>(v, -*s, *c),
            Rot::General(m) => m.tr_mul_v(*v),
        }
    }

    /// R I R^T for a symmetric I.
    #[inline(always)]
    pub(crate) fn sandwich(&self, i: &M<T>) -> M<T> {
        match self {
            Rot::Identity => *i,
            Rot::X(s, c) => plane_sandwich::<1, 2, T>(i, *s, *c),
            Rot::Y(s, c) => plane_sandwich::<2, 0, T>(i, *s, *c),
            Rot::Z(s, c) => plane_sandwich::<0, 1, T>(i, *s, *c),
            Rot::General(m) => m.sandwich(i),
        }
    }
}

/// `m (|p|^2 1 - p p^T) + 2 (p . h) 1 - h p^T - p h^T`: what moving a body of mass m and first
/// moment h (about its origin) by p adds to its inertia about the new origin.
#[inline(always)]
fn shift<T: Lane>(m: T, h: &V<T>, p: &V<T>) -> M<T> {
    let d = p.dot(*p) * m + p.dot(*h) * 2.0;
    let z = T::splat(0.0);
    let mut s = M::zero();
    for i in 0..3 {
        for j in 0..3 {
            let diag = if i == j { d } else { z };
            s.set(
                i,
                j,
                diag - (p.0[i] * m * p.0[j] + h.0[i] * p.0[j] + p.0[i] * h.0[j]),
            );
        }
    }
    s
}

/// The longest chain the fixed-size kernel is built for.
pub const MAX_CHAIN_KERNEL: usize = 8;

/// One joint and its body's placement, in the kernel's layout: the structure, which every lane
/// of a batch shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct KernelJoint {
    pub(crate) placement_rot: Matrix3<f64>,
    pub(crate) placement_rot_is_identity: bool,
    pub(crate) placement_pos: Vector3<f64>,
    pub(crate) axis: Vector3<f64>,
    /// The axis, with coordinate axes singled out.
    pub(crate) s: Axis,
    pub(crate) prismatic: bool,
}

/// The inertial constants of each joint and its body, in `T`'s lanes (one model per lane, of
/// one structure): the body's mass, first moment m c and rotational inertia about its own
/// origin in its own frame, the joint's armature and viscous friction.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Inertials<const N: usize, T> {
    pub(crate) mass: [T; N],
    pub(crate) h: [V<T>; N],
    pub(crate) inertia: [M<T>; N],
    pub(crate) armature: [T; N],
    pub(crate) damping: [T; N],
}

impl<const N: usize, T: Lane> Inertials<N, T> {
    /// `one`'s constants in every lane.
    pub(crate) fn splat(one: &Inertials<N, f64>) -> Self {
        Self {
            mass: one.mass.map(T::splat),
            h: one.h.map(|v| V(v.0.map(T::splat))),
            inertia: one.inertia.map(|m| M(m.0.map(|r| r.map(T::splat)))),
            armature: one.armature.map(T::splat),
            damping: one.damping.map(T::splat),
        }
    }

    /// Lane `lane` takes `one`'s constants.
    pub(crate) fn set(&mut self, lane: usize, one: &Inertials<N, f64>) {
        for i in 0..N {
            self.mass[i].set_lane(lane, one.mass[i]);
            self.armature[i].set_lane(lane, one.armature[i]);
            self.damping[i].set_lane(lane, one.damping[i]);
            for r in 0..3 {
                self.h[i].0[r].set_lane(lane, one.h[i].0[r]);
                for c in 0..3 {
                    self.inertia[i].0[r][c].set_lane(lane, one.inertia[i].0[r][c]);
                }
            }
        }
    }
}

/// The fixed-size forward dynamics of a serial chain of `N` joints. Two kernels are equal when
/// they hold the same constants, that is, compute the same dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainKernel<const N: usize> {
    pub(crate) joints: [KernelJoint; N],
    pub(crate) inertials: Inertials<N, f64>,
    /// The base's linear acceleration that stands for gravity: -g, world frame.
    pub(crate) base_accel: Vector3<f64>,
}

impl<const N: usize> ChainKernel<N> {
    /// The kernel of `model`, or `None` when the model is not a serial chain of exactly `N`
    /// joints (or `N` is 0 or beyond [`MAX_CHAIN_KERNEL`]).
    pub fn new(model: &Model) -> Option<Self> {
        if N == 0
            || N > MAX_CHAIN_KERNEL
            || model.dof() != N
            || !model.is_chain()
            || model.has_mimic()
        {
            return None;
        }
        let c = model.constants();
        let joints = std::array::from_fn(|i| {
            let j = &c[i];
            KernelJoint {
                placement_rot: j.placement_rot,
                placement_rot_is_identity: j.placement_rot_is_identity,
                placement_pos: j.placement_pos,
                axis: j.axis,
                s: Axis::of(&j.axis),
                prismatic: j.prismatic,
            }
        });
        // Parallel axis: about the origin, I_o = I_com + m (|c|^2 1 - c c^T).
        let inertia_o = |i: usize| {
            let j = &c[i];
            j.inertia_com
                + (Matrix3::from_diagonal_element(j.com.norm_squared()) - j.com * j.com.transpose())
                    * j.mass
        };
        let inertials = Inertials {
            mass: std::array::from_fn(|i| c[i].mass),
            h: std::array::from_fn(|i| V::splat(&(c[i].com * c[i].mass))),
            inertia: std::array::from_fn(|i| M::splat(&inertia_o(i))),
            armature: std::array::from_fn(|i| c[i].armature),
            damping: std::array::from_fn(|i| c[i].damping),
        };
        Some(Self {
            joints,
            inertials,
            base_accel: -model.world_gravity(),
        })
    }

    /// Whether every joint moves about (or along) a coordinate axis of an unrotated joint frame:
    /// the case this kernel is built for, where each rotation costs four products instead of
    /// nine. With rotated frames or general axes it is no faster than the general path (on the
    /// 7-joint test arm; docs/performance.md has the figures), and a plant should keep the
    /// general path.
    pub fn is_axis_aligned(&self) -> bool {
        self.joints
            .iter()
            .all(|j| j.placement_rot_is_identity && !matches!(j.s, Axis::General(_)))
    }

    /// Whether `other` has this kernel's structure (joints, axes, placements, gravity), its
    /// inertial constants aside.
    pub fn same_structure(&self, other: &ChainKernel<N>) -> bool {
        self.base_accel == other.base_accel && self.joints == other.joints
    }

    avx_dispatch! {
        /// Joint accelerations under the joint efforts `tau` (N m or N, input plus perturbation),
        /// with the model's viscous friction; `Err((pivot, value))` when H is not positive definite.
        ///
        /// On x86-64 CPUs with AVX2 (checked at run time) the same code is compiled with the AVX
        /// instruction encodings; no fused multiply-add is enabled, so the
        /// results are the same bits.
        #[inline]
        pub fn forward_dynamics(
            &self,
            q: &[f64; N],
            dq: &[f64; N],
            tau: &[f64; N],
        ) -> Result<[f64; N], (usize, f64)>
        where true, avx2 = forward_dynamics_avx2
        {
            self.body::<f64, true>(&self.inertials, q, dq, tau)
                .map_err(|(_, pivot, value)| (pivot, value))
        }
    }

    avx_dispatch! {
        /// C(q, dq) dq + g(q), the efforts that hold the chain at zero acceleration (no
        /// friction): what a model-based law adds to its feedback. The forward dynamics' own
        /// Newton-Euler passes (and the same AVX2 dispatch).
        #[inline]
        pub fn bias(&self, q: &[f64; N], dq: &[f64; N]) -> [f64; N]
        where true, avx2 = bias_avx2
        {
            let zero = [0.0; N];
            self.body::<f64, false>(&self.inertials, q, dq, &zero).unwrap_or(zero)
        }
    }

    /// Each body's rotation in its parent (`parent_from_body`) and its origin in the parent, at
    /// q.
    #[inline(always)]
    pub(crate) fn kinematics<T: Lane>(
        &self,
        q: &[T::Array; N],
        rot: &mut [Rot<T>; N],
        pos: &mut [V<T>; N],
    ) {
        for i in 0..N {
            let j = &self.joints[i];
            let qi = T::load(&q[i]);
            if j.prismatic {
                if !j.placement_rot_is_identity {
                    rot[i] = Rot::General(M::splat(&j.placement_rot));
                }
                pos[i] =
                    V::splat(&j.placement_pos) + M::const_mul_v(&j.placement_rot, j.s.scaled(qi));
            } else {
                let sc = |sign: f64| (qi * sign).sin_cos();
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
                        j.placement_rot * joint_rotation(&j.s, qi.lane(k))
                    })),
                };
                pos[i] = V::splat(&j.placement_pos);
            }
        }
    }

    /// The recursions, inlined into each compiled variant: the structure from `self`, the
    /// inertial constants from `c`; with `SOLVE`, ddq; without, the bias C dq + g (the
    /// Newton-Euler passes only; `tau` unused). `Err((lane, pivot, value))` for the first lane
    /// whose H is not positive definite.
    #[inline(always)]
    pub(crate) fn body<T: Lane, const SOLVE: bool>(
        &self,
        c: &Inertials<N, T>,
        q: &[T::Array; N],
        dq: &[T::Array; N],
        tau: &[T::Array; N],
    ) -> Result<[T; N], (usize, usize, f64)> {
        let zero = V::<T>::zero();
        let mut rot = [Rot::<T>::Identity; N];
        let mut pos = [zero; N];
        self.kinematics(q, &mut rot, &mut pos);
        // Newton-Euler, outward: velocities and accelerations (ddq = 0, gravity as the base's
        // acceleration), then each body's force F = I a + v x* (I v).
        let (mut w, mut v, mut al, mut a) = (zero, zero, zero, V::splat(&self.base_accel));
        let mut n_body = [zero; N];
        let mut f_body = [zero; N];
        for i in 0..N {
            let j = &self.joints[i];
            let r = &rot[i];
            let p = pos[i];
            let dqi = T::load(&dq[i]);
            let h = c.h[i];
            // The first body's parent is the base, at rest: its motion is the joint's own and
            // the base acceleration (the terms of the general case that vanish are skipped; a
            // zero's sign is all they could change).
            let (w_i, v_i, al_i, a_i) = if i == 0 {
                let a_i = r.apply_t(&a);
                if j.prismatic {
                    (zero, j.s.scaled(dqi), zero, a_i)
                } else {
                    (j.s.scaled(dqi), zero, zero, a_i)
                }
            } else if j.prismatic {
                let sv = j.s.scaled(dqi);
                let w_i = r.apply_t(&w);
                let v_i = r.apply_t(&(v + w.cross(p))) + sv;
                let al_i = r.apply_t(&al);
                // a_i = X a_parent + v_i x (S dq_i), the spatial cross product of motions.
                let a_i = r.apply_t(&(a + al.cross(p))) + j.s.cross_after(&w_i, dqi);
                (w_i, v_i, al_i, a_i)
            } else {
                let w_i = r.apply_t(&w) + j.s.scaled(dqi);
                let v_i = r.apply_t(&(v + w.cross(p)));
                let al_i = r.apply_t(&al) + j.s.cross_after(&w_i, dqi);
                let a_i = r.apply_t(&(a + al.cross(p))) + j.s.cross_after(&v_i, dqi);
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
        let mut rhs = [T::splat(0.0); N];
        for i in (0..N).rev() {
            let j = &self.joints[i];
            let bias = if j.prismatic {
                j.s.dot(&f_body[i])
            } else {
                j.s.dot(&n_body[i])
            };
            rhs[i] = if SOLVE {
                T::load(&tau[i]) - bias - T::load(&dq[i]) * c.damping[i]
            } else {
                bias
            };
            if i > 0 {
                let f_p = rot[i].apply(&f_body[i]);
                let n_p = rot[i].apply(&n_body[i]) + pos[i].cross(f_p);
                f_body[i - 1] += f_p;
                n_body[i - 1] += n_p;
            }
        }
        if !SOLVE {
            return Ok(rhs);
        }
        // Composite inertias, inward, each in its body's frame about its origin.
        let mut cm = [T::splat(0.0); N];
        let mut ch = [zero; N];
        let mut ci = [M::<T>::zero(); N];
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
        let one = T::splat(1.0);
        let mut hm = [[T::splat(0.0); N]; N];
        for i in 0..N {
            let j = &self.joints[i];
            let (mut n, mut f) = if j.prismatic {
                (j.s.cross_after(&ch[i], one), j.s.scaled(cm[i]))
            } else {
                (j.s.times(&ci[i]), -j.s.cross_after(&ch[i], one))
            };
            let own = if j.prismatic {
                j.s.dot(&f)
            } else {
                j.s.dot(&n)
            };
            hm[i][i] = own + c.armature[i];
            for k in (0..i).rev() {
                let fp = rot[k + 1].apply(&f);
                n = rot[k + 1].apply(&n) + pos[k + 1].cross(fp);
                f = fp;
                let jk = &self.joints[k];
                let value = if jk.prismatic {
                    jk.s.dot(&f)
                } else {
                    jk.s.dot(&n)
                };
                hm[i][k] = value;
                hm[k][i] = value;
            }
        }
        // Cholesky H = L L^T (lower), then L y = rhs, L^T ddq = y.
        let mut l = [[T::splat(0.0); N]; N];
        for c in 0..N {
            let mut d = hm[c][c];
            for k in 0..c {
                d = d - l[c][k] * l[c][k];
            }
            if let Some(lane) = (0..T::WIDTH).find(|&k| !(d.lane(k) > 0.0)) {
                return Err((lane, c, d.lane(lane)));
            }
            let d = d.sqrt();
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
        Ok(rhs)
    }
}

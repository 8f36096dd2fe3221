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

use nalgebra::{Matrix3, Vector3};

use crate::axis::Axis;
use crate::kinematics::joint_rotation;
use crate::model::Model;
use crate::simd::avx2_dispatch;

/// e_K * d.
#[inline(always)]
fn unit_scaled<const K: usize>(d: f64) -> Vector3<f64> {
    let mut v = Vector3::zeros();
    v[K] = d;
    v
}

/// w x (e_K d).
#[inline(always)]
fn cross_unit<const K: usize>(w: &Vector3<f64>, d: f64) -> Vector3<f64> {
    match K {
        0 => Vector3::new(0.0, w.z * d, -w.y * d),
        1 => Vector3::new(-w.z * d, 0.0, w.x * d),
        _ => Vector3::new(w.y * d, -w.x * d, 0.0),
    }
}

impl Axis {
    /// axis * d.
    #[inline(always)]
    pub(crate) fn scaled(&self, d: f64) -> Vector3<f64> {
        match *self {
            Axis::X(s) => unit_scaled::<0>(s * d),
            Axis::Y(s) => unit_scaled::<1>(s * d),
            Axis::Z(s) => unit_scaled::<2>(s * d),
            Axis::General(a) => a * d,
        }
    }

    /// axis . v.
    #[inline(always)]
    pub(crate) fn dot(&self, v: &Vector3<f64>) -> f64 {
        match *self {
            Axis::X(s) => s * v.x,
            Axis::Y(s) => s * v.y,
            Axis::Z(s) => s * v.z,
            Axis::General(a) => a.dot(v),
        }
    }

    /// w x (axis d).
    #[inline(always)]
    pub(crate) fn cross_after(&self, w: &Vector3<f64>, d: f64) -> Vector3<f64> {
        match *self {
            Axis::X(s) => cross_unit::<0>(w, s * d),
            Axis::Y(s) => cross_unit::<1>(w, s * d),
            Axis::Z(s) => cross_unit::<2>(w, s * d),
            Axis::General(a) => w.cross(&(a * d)),
        }
    }

    /// I axis for a symmetric I (a column for a coordinate axis).
    #[inline(always)]
    pub(crate) fn times(&self, i: &Matrix3<f64>) -> Vector3<f64> {
        match *self {
            Axis::X(s) => i.column(0) * s,
            Axis::Y(s) => i.column(1) * s,
            Axis::Z(s) => i.column(2) * s,
            Axis::General(a) => i * a,
        }
    }
}

/// A body's rotation in its parent: the identity, a rotation about a coordinate axis (a joint
/// about that axis with no placement rotation) by the angle with sine and cosine (s, c), or a
/// general matrix.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Rot {
    Identity,
    X(f64, f64),
    Y(f64, f64),
    Z(f64, f64),
    General(Matrix3<f64>),
}

/// The rotation in the plane (A, B) by (s, c): a' = c a - s b, b' = s a + c b; its transpose
/// with -s.
#[inline(always)]
fn plane<const A: usize, const B: usize>(v: &Vector3<f64>, s: f64, c: f64) -> Vector3<f64> {
    let mut out = *v;
    out[A] = c * v[A] - s * v[B];
    out[B] = s * v[A] + c * v[B];
    out
}

/// R I R^T for the rotation in the plane (A, B) by (s, c), I symmetric.
#[inline(always)]
fn plane_sandwich<const A: usize, const B: usize>(
    i: &Matrix3<f64>,
    s: f64,
    c: f64,
) -> Matrix3<f64> {
    let k = 3 - A - B;
    let (iaa, ibb, iab) = (i[(A, A)], i[(B, B)], i[(A, B)]);
    let (iak, ibk) = (i[(A, k)], i[(B, k)]);
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let mut o = *i;
    o[(A, A)] = cc * iaa - 2.0 * cs * iab + ss * ibb;
    o[(B, B)] = ss * iaa + 2.0 * cs * iab + cc * ibb;
    let ab = cs * (iaa - ibb) + (cc - ss) * iab;
    o[(A, B)] = ab;
    o[(B, A)] = ab;
    let ak = c * iak - s * ibk;
    let bk = s * iak + c * ibk;
    o[(A, k)] = ak;
    o[(k, A)] = ak;
    o[(B, k)] = bk;
    o[(k, B)] = bk;
    o
}

impl Rot {
    /// parent_from_body * v.
    #[inline(always)]
    pub(crate) fn apply(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            Rot::Identity => *v,
            Rot::X(s, c) => plane::<1, 2>(v, s, c),
            Rot::Y(s, c) => plane::<2, 0>(v, s, c),
            Rot::Z(s, c) => plane::<0, 1>(v, s, c),
            Rot::General(m) => m * v,
        }
    }

    /// body_from_parent * v.
    #[inline(always)]
    pub(crate) fn apply_t(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            Rot::Identity => *v,
            Rot::X(s, c) => plane::<1, 2>(v, -s, c),
            Rot::Y(s, c) => plane::<2, 0>(v, -s, c),
            Rot::Z(s, c) => plane::<0, 1>(v, -s, c),
            Rot::General(m) => m.tr_mul(v),
        }
    }

    /// R I R^T for a symmetric I.
    #[inline(always)]
    pub(crate) fn sandwich(&self, i: &Matrix3<f64>) -> Matrix3<f64> {
        match *self {
            Rot::Identity => *i,
            Rot::X(s, c) => plane_sandwich::<1, 2>(i, s, c),
            Rot::Y(s, c) => plane_sandwich::<2, 0>(i, s, c),
            Rot::Z(s, c) => plane_sandwich::<0, 1>(i, s, c),
            Rot::General(m) => crate::kinematics::rotate_symmetric(&m, i),
        }
    }
}

/// The longest chain the fixed-size kernel is built for.
pub const MAX_CHAIN_KERNEL: usize = 8;

/// One joint and its body, in the kernel's layout: the body's inertia about its own origin, in
/// its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct KernelJoint {
    pub(crate) placement_rot: Matrix3<f64>,
    pub(crate) placement_rot_is_identity: bool,
    pub(crate) placement_pos: Vector3<f64>,
    pub(crate) axis: Vector3<f64>,
    /// The axis, with coordinate axes singled out.
    pub(crate) s: Axis,
    pub(crate) prismatic: bool,
    pub(crate) mass: f64,
    /// First moment m c, body frame.
    pub(crate) h: Vector3<f64>,
    /// Rotational inertia about the body origin, body frame.
    pub(crate) inertia_o: Matrix3<f64>,
    pub(crate) armature: f64,
    pub(crate) damping: f64,
}

/// The fixed-size forward dynamics of a serial chain of `N` joints. Two kernels are equal when
/// they hold the same constants, that is, compute the same dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainKernel<const N: usize> {
    pub(crate) joints: [KernelJoint; N],
    /// The base's linear acceleration that stands for gravity: -g, world frame.
    pub(crate) base_accel: Vector3<f64>,
}

/// `m (|p|^2 1 - p p^T) + 2 (p . h) 1 - h p^T - p h^T`: what moving a body of mass m and first
/// moment h (about its origin) by p adds to its inertia about the new origin.
#[inline(always)]
fn shift(m: f64, h: &Vector3<f64>, p: &Vector3<f64>) -> Matrix3<f64> {
    let d = m * p.norm_squared() + 2.0 * p.dot(h);
    let mut s = Matrix3::from_diagonal_element(d);
    for i in 0..3 {
        for j in 0..3 {
            s[(i, j)] -= m * p[i] * p[j] + h[i] * p[j] + p[i] * h[j];
        }
    }
    s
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
            let h = j.com * j.mass;
            // Parallel axis: about the origin, I_o = I_com + m (|c|^2 1 - c c^T).
            let inertia_o = j.inertia_com
                + (Matrix3::from_diagonal_element(j.com.norm_squared())
                    - j.com * j.com.transpose())
                    * j.mass;
            KernelJoint {
                placement_rot: j.placement_rot,
                placement_rot_is_identity: j.placement_rot_is_identity,
                placement_pos: j.placement_pos,
                axis: j.axis,
                s: Axis::of(&j.axis),
                prismatic: j.prismatic,
                mass: j.mass,
                h,
                inertia_o,
                armature: j.armature,
                damping: j.damping,
            }
        });
        Some(Self {
            joints,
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

    avx2_dispatch! {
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
        { self.scalar_body::<true>(q, dq, tau) }
    }

    avx2_dispatch! {
        /// C(q, dq) dq + g(q), the efforts that hold the chain at zero acceleration (no
        /// friction): what a model-based law adds to its feedback. The forward dynamics' own
        /// Newton-Euler passes (and the same AVX2 dispatch).
        #[inline]
        pub fn bias(&self, q: &[f64; N], dq: &[f64; N]) -> [f64; N]
        where true, avx2 = bias_avx2
        {
            let zero = [0.0; N];
            self.scalar_body::<false>(q, dq, &zero).unwrap_or(zero)
        }
    }

    /// Each body's rotation in its parent (`parent_from_body`) and its origin in the parent, at
    /// q.
    #[inline(always)]
    pub(crate) fn kinematics(&self, q: &[f64; N], rot: &mut [Rot; N], pos: &mut [Vector3<f64>; N]) {
        for i in 0..N {
            let j = &self.joints[i];
            if j.prismatic {
                if !j.placement_rot_is_identity {
                    rot[i] = Rot::General(j.placement_rot);
                }
                pos[i] = j.placement_pos + j.placement_rot * j.s.scaled(q[i]);
            } else {
                let sc = |sign: f64| crate::trig::sin_cos(sign * q[i]);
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
                    _ => Rot::General(j.placement_rot * joint_rotation(&j.s, q[i])),
                };
                pos[i] = j.placement_pos;
            }
        }
    }

    /// The recursions, inlined into each compiled variant: with `SOLVE`, ddq; without, the
    /// bias C dq + g (the Newton-Euler passes only; `tau` unused).
    #[inline(always)]
    pub(crate) fn scalar_body<const SOLVE: bool>(
        &self,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        let zero = Vector3::zeros();
        let mut rot = [Rot::Identity; N];
        let mut pos = [zero; N];
        self.kinematics(q, &mut rot, &mut pos);
        // Newton-Euler, outward: velocities and accelerations (ddq = 0, gravity as the base's
        // acceleration), then each body's force F = I a + v x* (I v).
        let (mut w, mut v, mut al, mut a) = (zero, zero, zero, self.base_accel);
        let mut n_body = [zero; N];
        let mut f_body = [zero; N];
        for i in 0..N {
            let j = &self.joints[i];
            let r = &rot[i];
            let p = &pos[i];
            // The first body's parent is the base, at rest: its motion is the joint's own and
            // the base acceleration (the terms of the general case that vanish are skipped; a
            // zero's sign is all they could change).
            let (w_i, v_i, al_i, a_i) = if i == 0 {
                let a_i = r.apply_t(&a);
                if j.prismatic {
                    (zero, j.s.scaled(dq[i]), zero, a_i)
                } else {
                    (j.s.scaled(dq[i]), zero, zero, a_i)
                }
            } else if j.prismatic {
                let sv = j.s.scaled(dq[i]);
                let w_i = r.apply_t(&w);
                let v_i = r.apply_t(&(v + w.cross(p))) + sv;
                let al_i = r.apply_t(&al);
                // a_i = X a_parent + v_i x (S dq_i), the spatial cross product of motions.
                let a_i = r.apply_t(&(a + al.cross(p))) + j.s.cross_after(&w_i, dq[i]);
                (w_i, v_i, al_i, a_i)
            } else {
                let w_i = r.apply_t(&w) + j.s.scaled(dq[i]);
                let v_i = r.apply_t(&(v + w.cross(p)));
                let al_i = r.apply_t(&al) + j.s.cross_after(&w_i, dq[i]);
                let a_i = r.apply_t(&(a + al.cross(p))) + j.s.cross_after(&v_i, dq[i]);
                (w_i, v_i, al_i, a_i)
            };
            // Momentum I v and force I a + v x* (I v).
            let n_v = j.inertia_o * w_i + j.h.cross(&v_i);
            let f_v = v_i * j.mass + w_i.cross(&j.h);
            n_body[i] = j.inertia_o * al_i + j.h.cross(&a_i) + w_i.cross(&n_v) + v_i.cross(&f_v);
            f_body[i] = a_i * j.mass + al_i.cross(&j.h) + w_i.cross(&f_v);
            (w, v, al, a) = (w_i, v_i, al_i, a_i);
        }
        // Inward: each joint's bias effort, and its body's force carried to the parent.
        let mut rhs = [0.0; N];
        for i in (0..N).rev() {
            let j = &self.joints[i];
            let bias = if j.prismatic {
                j.s.dot(&f_body[i])
            } else {
                j.s.dot(&n_body[i])
            };
            rhs[i] = if SOLVE {
                tau[i] - bias - j.damping * dq[i]
            } else {
                bias
            };
            if i > 0 {
                let f_p = rot[i].apply(&f_body[i]);
                let n_p = rot[i].apply(&n_body[i]) + pos[i].cross(&f_p);
                f_body[i - 1] += f_p;
                n_body[i - 1] += n_p;
            }
        }
        if !SOLVE {
            return Ok(rhs);
        }
        // Composite inertias, inward, each in its body's frame about its origin.
        let mut cm = [0.0; N];
        let mut ch = [zero; N];
        let mut ci = [Matrix3::zeros(); N];
        for i in 0..N {
            cm[i] = self.joints[i].mass;
            ch[i] = self.joints[i].h;
            ci[i] = self.joints[i].inertia_o;
        }
        for i in (1..N).rev() {
            let p = &pos[i];
            let h_rot = rot[i].apply(&ch[i]);
            let moved = rot[i].sandwich(&ci[i]) + shift(cm[i], &h_rot, p);
            cm[i - 1] += cm[i];
            ch[i - 1] += h_rot + p * cm[i];
            ci[i - 1] += moved;
        }
        // H: column i is the composite's force under a unit motion of joint i, carried inward.
        let mut hm = [[0.0; N]; N];
        for i in 0..N {
            let j = &self.joints[i];
            let (mut n, mut f) = if j.prismatic {
                (j.s.cross_after(&ch[i], 1.0), j.s.scaled(cm[i]))
            } else {
                (j.s.times(&ci[i]), -j.s.cross_after(&ch[i], 1.0))
            };
            let own = if j.prismatic {
                j.s.dot(&f)
            } else {
                j.s.dot(&n)
            };
            hm[i][i] = own + j.armature;
            for k in (0..i).rev() {
                let fp = rot[k + 1].apply(&f);
                n = rot[k + 1].apply(&n) + pos[k + 1].cross(&fp);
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
        let mut l = [[0.0; N]; N];
        for c in 0..N {
            let mut d = hm[c][c];
            for k in 0..c {
                d -= l[c][k] * l[c][k];
            }
            if !(d > 0.0) {
                return Err((c, d));
            }
            let d = d.sqrt();
            l[c][c] = d;
            let inv = 1.0 / d;
            for r in c + 1..N {
                let mut s = hm[r][c];
                for k in 0..c {
                    s -= l[r][k] * l[c][k];
                }
                l[r][c] = s * inv;
            }
        }
        for r in 0..N {
            let mut s = rhs[r];
            for k in 0..r {
                s -= l[r][k] * rhs[k];
            }
            rhs[r] = s / l[r][r];
        }
        for r in (0..N).rev() {
            let mut s = rhs[r];
            for k in r + 1..N {
                s -= l[k][r] * rhs[k];
            }
            rhs[r] = s / l[r][r];
        }
        Ok(rhs)
    }
}

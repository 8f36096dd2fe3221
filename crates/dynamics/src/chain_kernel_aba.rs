//! The chain kernel's articulated-body algorithm (Featherstone's ABA), the O(N) alternative
//! to its composite-rigid-body forward dynamics (O(N^2) for H, O(N^3) for the factorisation),
//! kept to measure both on each arm: on the CRS A465 and on the 7-joint test arm the CRBA path
//! is faster (see the `dynamics` bench, `forward_dynamics_chain_kernel_aba*`), which is why the
//! analytic plant uses [`ChainKernel::forward_dynamics`]. The two agree to rounding (tested).
//!
//! Spatial quantities in body coordinates about the body origin, as in the kernel: a motion is
//! (w, v), a force (n, f); an articulated inertia is three 3x3 blocks, n = A w + B v and
//! f = B^T w + C v (for a rigid body: A = I_o, B = [h]x, C = m 1).

use nalgebra::{Matrix3, Vector3};

use crate::chain_kernel::{ChainKernel, Rot};
use crate::simd::avx2_dispatch;

/// An articulated-body inertia: n = a w + b v, f = b^T w + c v (a and c symmetric).
#[derive(Clone, Copy)]
struct Articulated {
    a: Matrix3<f64>,
    b: Matrix3<f64>,
    c: Matrix3<f64>,
}

impl Articulated {
    fn times(&self, w: &Vector3<f64>, v: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        (self.a * w + self.b * v, self.b.tr_mul(w) + self.c * v)
    }

    /// The inertia seen from the parent: rotated by R = parent_from_body, then moved from
    /// the body origin to the parent's by p (the body origin in the parent).
    fn seen_from_parent(&self, r: &Rot, p: &Vector3<f64>) -> Articulated {
        let a1 = r.sandwich(&self.a);
        let c1 = r.sandwich(&self.c);
        // R B R^T for a general B: R on the columns, then on the rows.
        let rb = Matrix3::from_columns(&[
            r.apply(&self.b.column(0).into()),
            r.apply(&self.b.column(1).into()),
            r.apply(&self.b.column(2).into()),
        ]);
        let rbt = rb.transpose();
        let b1 = Matrix3::from_columns(&[
            r.apply(&rbt.column(0).into()),
            r.apply(&rbt.column(1).into()),
            r.apply(&rbt.column(2).into()),
        ])
        .transpose();
        // A motion (w, v_o) at the parent origin is (w, v_o - P w) at the body origin, and a
        // force (n, f) there is (n + P f, f) at the parent origin, P = [p]x.
        let pk = p.cross_matrix();
        Articulated {
            a: a1 - b1 * pk + pk * b1.transpose() - pk * c1 * pk,
            b: b1 + pk * c1,
            c: c1,
        }
    }
}

impl<const N: usize> ChainKernel<N> {
    avx2_dispatch! {
        /// ddq by the articulated-body algorithm: the same model and inputs as
        /// [`ChainKernel::forward_dynamics`] (viscous friction and armature included);
        /// `Err((joint, value))` when a joint's articulated inertia about its axis is not positive.
        /// Run-time AVX2 dispatch as the other kernels.
        #[inline]
        pub fn forward_dynamics_aba(
            &self,
            q: &[f64; N],
            dq: &[f64; N],
            tau: &[f64; N],
        ) -> Result<[f64; N], (usize, f64)>
        where true, avx2 = aba_avx2
        { self.aba_body(q, dq, tau) }
    }

    #[inline(always)]
    fn aba_body(
        &self,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        let zero = Vector3::zeros();
        let mut rot = [Rot::Identity; N];
        let mut pos = [zero; N];
        self.kinematics(q, &mut rot, &mut pos);
        // Outward: velocities, velocity-product accelerations c, rigid inertias and bias
        // forces v x* (I v).
        let (mut w, mut v) = (zero, zero);
        let mut c_w = [zero; N];
        let mut c_v = [zero; N];
        let mut ia = [Articulated {
            a: Matrix3::zeros(),
            b: Matrix3::zeros(),
            c: Matrix3::zeros(),
        }; N];
        let mut pa_n = [zero; N];
        let mut pa_f = [zero; N];
        for i in 0..N {
            let j = &self.joints[i];
            let (r, p) = (&rot[i], &pos[i]);
            let (w_i, v_i) = if j.prismatic {
                (
                    r.apply_t(&w),
                    r.apply_t(&(v + w.cross(p))) + j.s.scaled(dq[i]),
                )
            } else {
                (
                    r.apply_t(&w) + j.s.scaled(dq[i]),
                    r.apply_t(&(v + w.cross(p))),
                )
            };
            (c_w[i], c_v[i]) = if j.prismatic {
                (zero, j.s.cross_after(&w_i, dq[i]))
            } else {
                (j.s.cross_after(&w_i, dq[i]), j.s.cross_after(&v_i, dq[i]))
            };
            ia[i] = Articulated {
                a: j.inertia_o,
                b: j.h.cross_matrix(),
                c: Matrix3::from_diagonal_element(j.mass),
            };
            let (n_v, f_v) = ia[i].times(&w_i, &v_i);
            pa_n[i] = w_i.cross(&n_v) + v_i.cross(&f_v);
            pa_f[i] = w_i.cross(&f_v);
            (w, v) = (w_i, v_i);
        }
        // Inward: each joint's articulated inertia about its axis (D), its effort left after
        // the bias (u), and what its body passes to the parent.
        let mut u_n = [zero; N];
        let mut u_f = [zero; N];
        let mut d = [0.0; N];
        let mut u = [0.0; N];
        for i in (0..N).rev() {
            let j = &self.joints[i];
            let axis = j.axis;
            let ia_i = ia[i];
            (u_n[i], u_f[i]) = if j.prismatic {
                (ia_i.b * axis, ia_i.c * axis)
            } else {
                (ia_i.a * axis, ia_i.b.tr_mul(&axis))
            };
            let (own, bias) = if j.prismatic {
                (j.s.dot(&u_f[i]), j.s.dot(&pa_f[i]))
            } else {
                (j.s.dot(&u_n[i]), j.s.dot(&pa_n[i]))
            };
            d[i] = own + j.armature;
            if !(d[i] > 0.0) {
                return Err((i, d[i]));
            }
            u[i] = tau[i] - j.damping * dq[i] - bias;
            if i > 0 {
                let inv = 1.0 / d[i];
                let reduced = Articulated {
                    a: ia_i.a - u_n[i] * u_n[i].transpose() * inv,
                    b: ia_i.b - u_n[i] * u_f[i].transpose() * inv,
                    c: ia_i.c - u_f[i] * u_f[i].transpose() * inv,
                };
                let (in_, if_) = reduced.times(&c_w[i], &c_v[i]);
                let scale = u[i] * inv;
                let p_n = pa_n[i] + in_ + u_n[i] * scale;
                let p_f = pa_f[i] + if_ + u_f[i] * scale;
                let moved = reduced.seen_from_parent(&rot[i], &pos[i]);
                let parent = &mut ia[i - 1];
                parent.a += moved.a;
                parent.b += moved.b;
                parent.c += moved.c;
                let f_p = rot[i].apply(&p_f);
                pa_n[i - 1] += rot[i].apply(&p_n) + pos[i].cross(&f_p);
                pa_f[i - 1] += f_p;
            }
        }
        // Outward: accelerations (gravity as the base's acceleration) and ddq.
        let (mut al, mut a) = (zero, self.base_accel);
        let mut ddq = [0.0; N];
        for i in 0..N {
            let j = &self.joints[i];
            let (r, p) = (&rot[i], &pos[i]);
            let mut al_i = r.apply_t(&al) + c_w[i];
            let mut a_i = r.apply_t(&(a + al.cross(p))) + c_v[i];
            ddq[i] = (u[i] - (u_n[i].dot(&al_i) + u_f[i].dot(&a_i))) / d[i];
            if j.prismatic {
                a_i += j.s.scaled(ddq[i]);
            } else {
                al_i += j.s.scaled(ddq[i]);
            }
            (al, a) = (al_i, a_i);
        }
        Ok(ddq)
    }
}

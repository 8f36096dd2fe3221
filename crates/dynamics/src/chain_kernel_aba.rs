//! The chain kernel's articulated-body algorithm (Featherstone's ABA), the O(N) alternative
//! to its composite-rigid-body forward dynamics (O(N^2) for H, O(N^3) for the factorisation),
//! kept as a test: a third formulation of model (1) that the kernel's forward dynamics and the
//! general path must agree with. (Measured on the CRS A465 and the 7-joint test arm, the CRBA
//! path was faster, which is why the kernel uses it: docs/performance.md.) Written in nalgebra
//! over the kernel's structure and constants, one state at a time.
//!
//! Spatial quantities in body coordinates about the body origin, as in the kernel: a motion is
//! (w, v), a force (n, f); an articulated inertia is three 3x3 blocks, n = A w + B v and
//! f = B^T w + C v (for a rigid body: A = I_o, B = [h]x, C = m 1).

use nalgebra::{Matrix3, Vector3};

use crate::chain_kernel::{ChainKernel, Rot};
use crate::lanes::{M, V};

fn lanes(v: &Vector3<f64>) -> V<f64> {
    V([v.x, v.y, v.z])
}

/// parent_from_body * v.
fn apply(r: &Rot<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    r.apply(&lanes(v)).lane(0)
}

/// body_from_parent * v.
fn apply_t(r: &Rot<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    r.apply_t(&lanes(v)).lane(0)
}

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
    fn seen_from_parent(&self, r: &Rot<f64>, p: &Vector3<f64>) -> Articulated {
        let a1 = r.sandwich(&M::splat(&self.a)).lane(0);
        let c1 = r.sandwich(&M::splat(&self.c)).lane(0);
        // R B R^T for a general B: R on the columns, then on the rows.
        let rb = Matrix3::from_columns(&[
            apply(r, &self.b.column(0).into()),
            apply(r, &self.b.column(1).into()),
            apply(r, &self.b.column(2).into()),
        ]);
        let rbt = rb.transpose();
        let b1 = Matrix3::from_columns(&[
            apply(r, &rbt.column(0).into()),
            apply(r, &rbt.column(1).into()),
            apply(r, &rbt.column(2).into()),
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
    /// ddq by the articulated-body algorithm: the same model and inputs as
    /// [`ChainKernel::forward_dynamics`] (viscous friction and armature included);
    /// `Err((joint, value))` when a joint's articulated inertia about its axis is not positive.
    fn forward_dynamics_aba(
        &self,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        let zero = Vector3::zeros();
        let mut rot = [Rot::Identity; N];
        let mut pos_lanes = [V::zero(); N];
        self.kinematics(q, &mut rot, &mut pos_lanes);
        let pos = pos_lanes.map(|p| p.lane(0));
        let c = &self.inertials;
        let scaled = |axis: &Vector3<f64>, d: f64| axis * d;
        let cross_after = |axis: &Vector3<f64>, w: &Vector3<f64>, d: f64| w.cross(&(axis * d));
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
                    apply_t(r, &w),
                    apply_t(r, &(v + w.cross(p))) + scaled(&j.axis, dq[i]),
                )
            } else {
                (
                    apply_t(r, &w) + scaled(&j.axis, dq[i]),
                    apply_t(r, &(v + w.cross(p))),
                )
            };
            (c_w[i], c_v[i]) = if j.prismatic {
                (zero, cross_after(&j.axis, &w_i, dq[i]))
            } else {
                (
                    cross_after(&j.axis, &w_i, dq[i]),
                    cross_after(&j.axis, &v_i, dq[i]),
                )
            };
            ia[i] = Articulated {
                a: c.inertia[i].lane(0),
                b: c.h[i].lane(0).cross_matrix(),
                c: Matrix3::from_diagonal_element(c.mass[i]),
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
                (axis.dot(&u_f[i]), axis.dot(&pa_f[i]))
            } else {
                (axis.dot(&u_n[i]), axis.dot(&pa_n[i]))
            };
            d[i] = own + c.armature[i];
            if !(d[i] > 0.0) {
                return Err((i, d[i]));
            }
            u[i] = tau[i] - c.damping[i] * dq[i] - bias;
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
                let f_p = apply(&rot[i], &p_f);
                pa_n[i - 1] += apply(&rot[i], &p_n) + pos[i].cross(&f_p);
                pa_f[i - 1] += f_p;
            }
        }
        // Outward: accelerations (gravity as the base's acceleration) and ddq.
        let (mut al, mut a) = (zero, self.base_accel);
        let mut ddq = [0.0; N];
        for i in 0..N {
            let j = &self.joints[i];
            let (r, p) = (&rot[i], &pos[i]);
            let mut al_i = apply_t(r, &al) + c_w[i];
            let mut a_i = apply_t(r, &(a + al.cross(p))) + c_v[i];
            ddq[i] = (u[i] - (u_n[i].dot(&al_i) + u_f[i].dot(&a_i))) / d[i];
            if j.prismatic {
                a_i += scaled(&j.axis, ddq[i]);
            } else {
                al_i += scaled(&j.axis, ddq[i]);
            }
            (al, a) = (al_i, a_i);
        }
        Ok(ddq)
    }
}

#[cfg(test)]
mod tests {
    use crate::test_robots as robots;
    use crate::{ChainKernel, Data, Model};

    /// The articulated-body algorithm, the kernel's composite-rigid-body solve and the general
    /// path's world-frame solve agree at states spread over the bundled arm (axis-aligned,
    /// armature) and the 7-joint test arm (rotated frames, a general axis, a continuous and a
    /// prismatic joint, damping).
    fn check<const N: usize>(model: &Model) {
        let kernel = ChainKernel::<N>::new(model).unwrap();
        let mut data = Data::new(model);
        let mut x = 0.377_f64;
        let mut next = |lo: f64, hi: f64| {
            // A fixed Weyl sequence over [lo, hi).
            x = (x + 0.618_033_988_749_895) % 1.0;
            lo + (hi - lo) * x
        };
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let q: [f64; N] = std::array::from_fn(|i| {
                let limits = &model.joints()[i].limits;
                match limits.has_finite_range() {
                    true => next(limits.lower, limits.upper),
                    false => next(-3.0, 3.0),
                }
            });
            let dq: [f64; N] = std::array::from_fn(|_| next(-2.0, 2.0));
            let tau: [f64; N] = std::array::from_fn(|_| next(-20.0, 20.0));
            let general = model
                .forward_dynamics(&mut data, &q, &dq, &tau)
                .unwrap()
                .to_vec();
            let aba = kernel.forward_dynamics_aba(&q, &dq, &tau).unwrap();
            let crba = kernel.forward_dynamics(&q, &dq, &tau).unwrap();
            let scale = general.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for i in 0..N {
                worst = worst.max((aba[i] - general[i]).abs() / scale);
                worst = worst.max((aba[i] - crba[i]).abs() / scale);
            }
        }
        assert!(
            worst < 1e-11,
            "{}: largest relative difference {worst:e}",
            model.name()
        );
    }

    #[test]
    fn the_articulated_body_algorithm_agrees_with_both_solves() {
        let mut a465 = crate::sample::crs_a465().unwrap();
        a465.set_armature(&[0.2, 0.1, 0.05]).unwrap();
        check::<3>(&a465);
        let seven = Model::from_urdf_str(&robots::seven_joint_arm()).unwrap();
        check::<7>(&seven);
    }
}

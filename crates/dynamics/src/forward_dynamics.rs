//! Forward dynamics of the paper's model (1): ddq = H^-1 (tau + tau_p - C dq - D dq - g), with
//! H from the CRBA, C dq + g from the RNEA, and an in-place Cholesky factorisation.

use crate::data::Data;
use crate::error::ModelError;
use crate::model::Model;

impl Model {
    /// Joint accelerations under the joint torques `tau` (input plus perturbation, N m), with the
    /// model's viscous friction D dq; the result is `data.ddq`.
    pub fn forward_dynamics<'d>(
        &self,
        data: &'d mut Data,
        q: &[f64],
        dq: &[f64],
        tau: &[f64],
    ) -> Result<&'d [f64], ModelError> {
        self.check_data(data)?;
        self.check_len("q", q.len())?;
        self.check_len("dq", dq.len())?;
        self.check_len("tau", tau.len())?;
        let solved = match (self.coupling(), data.tree.as_deref_mut()) {
            (Some(c), Some(t)) => {
                // H ddq = tau - G^T (C_tree dq_tree + D_tree dq_tree + g_tree), with
                // H = G^T H_tree G: dense, as the coupling joins branches.
                c.expand_positions(q, t.q.as_mut_slice());
                c.expand_rates(dq, t.dq.as_mut_slice());
                let tree = &mut t.data;
                crate::kinematics::forward_kinematics_unchecked(self, tree, t.q.as_slice());
                crate::crba::crba_unchecked(self, tree);
                crate::rnea::rnea_unchecked(self, tree, t.dq.as_slice(), None, true);
                for (k, j) in self.constants().iter().enumerate() {
                    tree.tau[k] += j.damping * t.dq[k];
                }
                c.project_matrix(&tree.h, &mut data.h);
                let s = &mut data.scratch;
                c.project(tree.tau.as_slice(), s.rhs.as_mut_slice());
                for (r, t) in s.rhs.iter_mut().zip(tau) {
                    *r = t - *r;
                }
                let solved = cholesky_solve(&data.h, &mut s.chol, &mut s.rhs);
                data.ddq.copy_from(&s.rhs);
                solved
            }
            _ => forward_dynamics_unchecked(self, data, q, dq, tau),
        };
        solved.map_err(|(pivot, value)| ModelError::NotPositiveDefinite {
            q: q.to_vec(),
            pivot,
            value,
        })?;
        Ok(data.ddq.as_slice())
    }
}

/// Forward dynamics without length checks (the caller guarantees that `data` and every slice
/// have the model's size); `Err((pivot, value))` when H is not positive definite.
pub(crate) fn forward_dynamics_unchecked(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
) -> Result<(), (usize, f64)> {
    crate::kinematics::forward_kinematics_unchecked(model, data, q);
    crate::crba::crba_unchecked(model, data);
    crate::rnea::rnea_unchecked(model, data, dq, None, true);
    let s = &mut data.scratch;
    for (i, j) in model.constants().iter().enumerate() {
        s.rhs[i] = tau[i] - data.tau[i] - j.damping * dq[i];
    }
    if model.is_chain() {
        cholesky_solve(&data.h, &mut s.chol, &mut s.rhs)?;
    } else {
        tree_solve(&data.h, &mut s.chol, &mut s.rhs, |i| model.support(i))?;
    }
    data.ddq.copy_from(&s.rhs);
    Ok(())
}

/// Solves `a x = b` for the mass matrix `a` of a branching tree, in place in `b`, by
/// Featherstone's sparse factorisation a = L^T L (Rigid Body Dynamics Algorithms, section 6.5):
/// a_ij is zero unless one of joints i and j supports the other, and factoring from the last
/// joint to the first (every joint's parent has a lower index) keeps L within that pattern, so
/// that the work is the sum over joints of their depth squared instead of n^3 / 6 (on a humanoid
/// of 29 joints in five branches, about a sixth). `support(i)` lists the joints that support
/// joint i, ascending, i itself last ([`Model::support`]): the loops walk them from i's parent
/// down to the root.
/// `l` receives L (row k holds L_kk and L_ki for the joints i that support k).
/// `Err((joint, value))` when a pivot is not positive.
pub(crate) fn tree_solve<'s>(
    a: &nalgebra::DMatrix<f64>,
    l: &mut nalgebra::DMatrix<f64>,
    b: &mut nalgebra::DVector<f64>,
    support: impl Fn(usize) -> &'s [usize],
) -> Result<(), (usize, f64)> {
    let n = a.nrows();
    let a = a.as_slice();
    let l = l.as_mut_slice();
    let b = b.as_mut_slice();
    let at = |i: usize, j: usize| j * n + i;
    // The joints that support k, from its parent down to the root.
    let ancestors = |k: usize| {
        let s = support(k);
        s[..s.len().saturating_sub(1)].iter().rev().copied()
    };
    for k in 0..n {
        l[at(k, k)] = a[at(k, k)];
        for p in ancestors(k) {
            l[at(k, p)] = a[at(k, p)];
        }
    }
    for k in (0..n).rev() {
        let d = l[at(k, k)];
        if !(d > 0.0) {
            return Err((k, d));
        }
        let d = d.sqrt();
        l[at(k, k)] = d;
        let inv = 1.0 / d;
        for p in ancestors(k) {
            l[at(k, p)] *= inv;
        }
        // a_ij -= L_ki L_kj for every pair of joints i, j that support k, j supporting i.
        for p in ancestors(k) {
            let lki = l[at(k, p)];
            // p itself, then the joints that support it.
            for r in support(p).iter().rev() {
                l[at(p, *r)] -= lki * l[at(k, *r)];
            }
        }
    }
    // L^T y = b, from the last joint up: y_k = b_k / L_kk, then b_i -= L_ki y_k below k.
    for k in (0..n).rev() {
        let y = b[k] / l[at(k, k)];
        b[k] = y;
        for p in ancestors(k) {
            b[p] -= l[at(k, p)] * y;
        }
    }
    // L x = y, from the first joint down: x_k = (y_k - sum over i supporting k of L_ki x_i) / L_kk.
    for k in 0..n {
        let mut s = b[k];
        for p in ancestors(k) {
            s -= l[at(k, p)] * b[p];
        }
        b[k] = s / l[at(k, k)];
    }
    Ok(())
}

/// Solves `a x = b` for symmetric positive definite `a`, in place in `b`; `l` receives the
/// Cholesky factor (lower triangle). No allocation; column-major slices, no index checks in
/// the inner loops beyond the slices' own.
pub(crate) fn cholesky_solve(
    a: &nalgebra::DMatrix<f64>,
    l: &mut nalgebra::DMatrix<f64>,
    b: &mut nalgebra::DVector<f64>,
) -> Result<(), (usize, f64)> {
    let n = a.nrows();
    let a = a.as_slice();
    let l = l.as_mut_slice();
    let b = b.as_mut_slice();
    // Element (i, j) of a column-major n x n matrix.
    let at = |i: usize, j: usize| j * n + i;
    for j in 0..n {
        let mut d = a[at(j, j)];
        for k in 0..j {
            d -= l[at(j, k)] * l[at(j, k)];
        }
        if !(d > 0.0) {
            return Err((j, d));
        }
        let d = d.sqrt();
        l[at(j, j)] = d;
        let inv = 1.0 / d;
        for i in j + 1..n {
            let mut s = a[at(i, j)];
            for k in 0..j {
                s -= l[at(i, k)] * l[at(j, k)];
            }
            l[at(i, j)] = s * inv;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[at(i, k)] * b[k];
        }
        b[i] = s / l[at(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[at(k, i)] * b[k];
        }
        b[i] = s / l[at(i, i)];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// On a matrix with a tree's pattern (a = J^T J + I from a random J with that pattern is
    /// positive definite and keeps it), the sparse factorisation solves as the dense one does.
    #[test]
    fn the_tree_solve_agrees_with_the_dense_cholesky() {
        // Two branches on a trunk: 0 - 1 - {2 - 3, 4 - 5 - 6}.
        let parents = [None, Some(0), Some(1), Some(2), Some(1), Some(4), Some(5)];
        let n = parents.len();
        // Each joint's support, ascending, itself last.
        let lists: Vec<Vec<usize>> = (0..n)
            .map(|k| {
                let mut s = vec![k];
                let mut x = parents[k];
                while let Some(y) = x {
                    s.insert(0, y);
                    x = parents[y];
                }
                s
            })
            .collect();
        let support = |k: usize| lists[k].as_slice();
        let supports = |i: usize, k: usize| {
            let mut x = Some(k);
            while let Some(y) = x {
                if y == i {
                    return true;
                }
                x = parents[y];
            }
            false
        };
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        // J's row k has entries only at k and the joints supporting it, so that J^T J has
        // entries only between joints of which one supports the other.
        let j = DMatrix::from_fn(n, n, |k, i| if supports(i, k) { next() } else { 0.0 });
        let a = j.transpose() * &j + DMatrix::identity(n, n);
        for r in 0..n {
            for c in 0..n {
                if !(supports(r, c) || supports(c, r)) {
                    assert_eq!(a[(r, c)], 0.0);
                }
            }
        }
        let b = DVector::from_fn(n, |_, _| next());
        let mut dense = b.clone();
        cholesky_solve(&a, &mut DMatrix::zeros(n, n), &mut dense).unwrap();
        let mut sparse = b.clone();
        tree_solve(&a, &mut DMatrix::zeros(n, n), &mut sparse, support).unwrap();
        assert!((&dense - &sparse).amax() < 1e-13, "{dense} {sparse}");
        assert!((&a * &sparse - &b).amax() < 1e-13);
        // Not positive definite: the pivot is named.
        let mut bad = a.clone();
        bad[(6, 6)] = -1.0;
        assert!(matches!(
            tree_solve(&bad, &mut DMatrix::zeros(n, n), &mut b.clone(), support),
            Err((6, v)) if v < 0.0
        ));
    }
}

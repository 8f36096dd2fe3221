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
        forward_dynamics_unchecked(self, data, q, dq, tau).map_err(|(pivot, value)| {
            ModelError::NotPositiveDefinite {
                q: q.to_vec(),
                pivot,
                value,
            }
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
    cholesky_solve(&data.h, &mut s.chol, &mut s.rhs)?;
    data.ddq.copy_from(&s.rhs);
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

//! Classical fourth-order Runge-Kutta: its Butcher tableau is data (as MuJoCo's `mj_RungeKutta`
//! keeps its own), and one step function serves the single plant's two kinds of state: a model
//! of any size (`Vec<f64>`) and a fixed-size kernel's state on the stack (`[f64; N]`). A batch's
//! lanes (`[[f64; W]; N]`) keep their own stage loop over the same constants: through `step`
//! the batch measured 1.46x slower (docs/performance.md).
//!
//! The system is the model (1) as a first-order system: q' = dq, dq' = ddq(q, dq), where the
//! caller's `derivative` gives ddq at each stage (and checks the stage state). Classical RK4's
//! matrix A has only its sub-diagonal, so stage s is evaluated at
//! (q0 + c_s h k_q[s-1], dq0 + c_s h k_dq[s-1]); the step adds h/6 (k_0 + 2 k_1 + 2 k_2 + k_3),
//! summed in that order. Because every kind takes these same operations in the same order, a
//! run gives the same bits whichever path integrates it, alone or in a batch.

/// The nodes c_s: where stage s is evaluated, as a fraction of the step along the previous
/// stage's slope.
pub(crate) const NODES: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

/// The weights b_s, times [`WEIGHT_DIVISOR`] (exact small integers, so that a weight of one
/// costs no rounding: 1 x k is k).
const WEIGHTS: [f64; 4] = [1.0, 2.0, 2.0, 1.0];

/// The divisor of [`WEIGHTS`]: b = WEIGHTS / 6. The step divides h by it (h / 6, rounded once).
pub(crate) const WEIGHT_DIVISOR: f64 = 6.0;

/// A state (or a slope) of one of the kinds above, seen as its flat list of entries.
pub(crate) trait Entries {
    fn entries(&self) -> &[f64];
    fn entries_mut(&mut self) -> &mut [f64];
}

impl Entries for Vec<f64> {
    #[inline(always)]
    fn entries(&self) -> &[f64] {
        self
    }
    #[inline(always)]
    fn entries_mut(&mut self) -> &mut [f64] {
        self
    }
}

impl<const N: usize> Entries for [f64; N] {
    #[inline(always)]
    fn entries(&self) -> &[f64] {
        self
    }
    #[inline(always)]
    fn entries_mut(&mut self) -> &mut [f64] {
        self
    }
}

/// The memory of one step: the stage state (qs, dqs), its offset from the step's start in q
/// (`delta`, which a closed form carries its angles by) and the four stages' slopes.
#[derive(Clone, Debug)]
pub(crate) struct Stages<X> {
    qs: X,
    dqs: X,
    delta: X,
    k_q: [X; 4],
    k_dq: [X; 4],
}

impl<X: Clone> Stages<X> {
    /// Every buffer a copy of `zero` (the state's shape).
    pub(crate) fn new(zero: X) -> Self {
        Self {
            qs: zero.clone(),
            dqs: zero.clone(),
            delta: zero.clone(),
            k_q: std::array::from_fn(|_| zero.clone()),
            k_dq: std::array::from_fn(|_| zero.clone()),
        }
    }
}

/// The stage of a step that `derivative` is asked for.
pub(crate) struct Stage<'a, X> {
    /// 0 to 3.
    pub(crate) index: usize,
    /// The stage state: q, dq (the stage's slope k_q is this dq).
    pub(crate) q: &'a X,
    pub(crate) dq: &'a X,
    /// q - q0 (zero at the first stage).
    pub(crate) delta: &'a X,
    /// Where ddq goes.
    pub(crate) ddq: &'a mut X,
}

/// One classical RK4 step of `h` from (q, dq), in place; `derivative` computes ddq at each
/// stage in turn (an error stops the step and leaves (q, dq) as they were).
#[inline(always)]
pub(crate) fn step<X: Entries, E>(
    q: &mut X,
    dq: &mut X,
    h: f64,
    stages: &mut Stages<X>,
    mut derivative: impl FnMut(Stage<'_, X>) -> Result<(), E>,
) -> Result<(), E> {
    for s in 0..4 {
        let Stages {
            qs,
            dqs,
            delta,
            k_q,
            k_dq,
        } = stages;
        {
            let (q0, dq0) = (q.entries(), dq.entries());
            let (qs, dqs, delta) = (qs.entries_mut(), dqs.entries_mut(), delta.entries_mut());
            if s == 0 {
                qs.copy_from_slice(q0);
                dqs.copy_from_slice(dq0);
                delta.fill(0.0);
            } else {
                let a = NODES[s] * h;
                let (kq, kdq) = (k_q[s - 1].entries(), k_dq[s - 1].entries());
                for i in 0..q0.len() {
                    delta[i] = a * kq[i];
                    qs[i] = q0[i] + delta[i];
                    dqs[i] = dq0[i] + a * kdq[i];
                }
            }
        }
        derivative(Stage {
            index: s,
            q: qs,
            dq: dqs,
            delta,
            ddq: &mut k_dq[s],
        })?;
        k_q[s].entries_mut().copy_from_slice(dqs.entries());
    }
    let hb = h / WEIGHT_DIVISOR;
    let (k_q, k_dq) = (&stages.k_q, &stages.k_dq);
    let (q, dq) = (q.entries_mut(), dq.entries_mut());
    for i in 0..q.len() {
        q[i] += hb * weighted(k_q, i);
        dq[i] += hb * weighted(k_dq, i);
    }
    Ok(())
}

/// sum_s WEIGHTS[s] k[s][i], in stage order.
#[inline(always)]
fn weighted<X: Entries>(k: &[X; 4], i: usize) -> f64 {
    let mut sum = WEIGHTS[0] * k[0].entries()[i];
    for s in 1..4 {
        sum += WEIGHTS[s] * k[s].entries()[i];
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 is exact for a polynomial of degree up to 4 in t: q'' = 12 t^2 (q = t^4 from rest at
    /// the origin), integrated from t = 0 to 1 in ten steps, ends at q = 1, dq = 4 to rounding;
    /// and its error on q'' = -q (a harmonic oscillator) falls as h^4 (the local error as h^5).
    #[test]
    fn the_step_is_fourth_order() {
        let mut t = 0.0;
        let (mut q, mut dq) = ([0.0], [0.0]);
        let h = 0.1;
        let mut stages = Stages::new([0.0]);
        for _ in 0..10 {
            let t0 = t;
            step(&mut q, &mut dq, h, &mut stages, |stage| {
                let ts = t0 + NODES[stage.index] * h;
                stage.ddq[0] = 12.0 * ts * ts;
                Ok::<(), ()>(())
            })
            .unwrap();
            t += h;
        }
        assert!(
            (q[0] - 1.0).abs() < 1e-12 && (dq[0] - 4.0).abs() < 1e-12,
            "{q:?} {dq:?}"
        );

        let error = |steps: usize| {
            let h = 1.0 / steps as f64;
            let (mut q, mut dq) = (vec![1.0], vec![0.0]);
            let mut stages = Stages::new(vec![0.0]);
            for _ in 0..steps {
                step(&mut q, &mut dq, h, &mut stages, |stage| {
                    stage.ddq[0] = -stage.q[0];
                    Ok::<(), ()>(())
                })
                .unwrap();
            }
            (q[0] - 1.0_f64.cos()).abs()
        };
        let ratio = error(20) / error(40);
        assert!((ratio - 16.0).abs() < 0.5, "error ratio {ratio}");
    }
}

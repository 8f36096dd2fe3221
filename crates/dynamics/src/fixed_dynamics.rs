//! What the fixed-size kernels have in common, so that an integrator can be written once over
//! them: the chain kernel ([`crate::ChainKernel`], [`crate::ChainKernelLanes`]) and the closed
//! form ([`crate::ClosedFormKernel`], [`crate::ClosedFormLanes`]).

use crate::chain_kernel::ChainKernel;
use crate::chain_kernel_lanes::ChainKernelLanes;
use crate::closed_form::{Angles, ClosedFormKernel, ClosedFormLanes, StateTerms};

/// The forward dynamics of a model of `N` joints, on the stack.
pub trait FixedDynamics<const N: usize> {
    /// What the kernel computes of a state's joint angles and can carry to a nearby state
    /// (the closed form: their sines and cosines, see [`ClosedFormLanes::angles_moved`]); `()`
    /// for a kernel that keeps nothing.
    type Angles: Copy;

    /// The angles' part of the state `q`.
    fn angles(&self, q: &[f64; N]) -> Self::Angles;

    /// `base` carried to `q` = base's state + `delta`.
    fn angles_moved(&self, base: &Self::Angles, delta: &[f64; N], q: &[f64; N]) -> Self::Angles;

    /// [`FixedDynamics::forward_dynamics`] at `q`, whose angles' part is `angles`.
    fn forward_dynamics_at(
        &self,
        angles: &Self::Angles,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)>;

    /// Joint accelerations under the efforts `tau`, with the model's viscous friction;
    /// `Err((pivot, value))` when H is not positive definite.
    fn forward_dynamics(
        &self,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)>;

    /// C(q, dq) dq + g(q), friction aside.
    fn bias(&self, q: &[f64; N], dq: &[f64; N]) -> [f64; N];

    /// What the forward dynamics computes at (q, dq) before it takes the efforts into account
    /// ([`StateTerms`]), into `terms`, for a later [`FixedDynamics::forward_dynamics_from`] at
    /// the same state; `false` (and `terms` as it was) for a kernel without that split (the
    /// chain kernel).
    fn state_terms(&self, q: &[f64; N], dq: &[f64; N], terms: &mut StateTerms) -> bool;

    /// The angles' part of the state that `terms` were computed at.
    fn terms_angles(&self, terms: &StateTerms) -> Self::Angles;

    /// [`FixedDynamics::forward_dynamics`] at the state (q, dq) that `terms` were computed at,
    /// finished from them (the same bits).
    fn forward_dynamics_from(
        &self,
        terms: &StateTerms,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)>;
}

/// The forward dynamics of `W` states at once (`q[i][lane]`), each lane its own model's bits.
///
/// The closed form's methods here are inlined into the caller and compiled for the caller's
/// instruction set, with no dispatch of their own (its inherent methods choose AVX2 at run
/// time): call them from a function compiled for AVX2, as the batched plant's RK4 step is, to
/// get vector code with no call and no state passed through memory in between. Either way the
/// bits are the same (no fused multiply-add).
pub trait FixedDynamicsLanes<const N: usize, const W: usize> {
    /// As [`FixedDynamics::Angles`], in lanes.
    type Angles: Copy;

    /// The angles' part of the states `q`.
    fn angles(&self, q: &[[f64; W]; N]) -> Self::Angles;

    /// Lane `to` of `angles` takes lane `from`'s values.
    fn copy_lane(angles: &mut Self::Angles, to: usize, from: usize);

    /// `base` carried to `q` = base's states + `delta`, lane by lane.
    fn angles_moved(
        &self,
        base: &Self::Angles,
        delta: &[[f64; W]; N],
        q: &[[f64; W]; N],
    ) -> Self::Angles;

    /// [`FixedDynamicsLanes::forward_dynamics`] at `q`, whose angles' part is `angles`.
    fn forward_dynamics_at(
        &self,
        angles: &Self::Angles,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)>;

    /// Every lane's accelerations; `Err((lane, pivot, value))` for the first lane whose H is
    /// not positive definite.
    fn forward_dynamics(
        &self,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)>;
}

impl<const N: usize> FixedDynamics<N> for ChainKernel<N> {
    type Angles = ();

    #[inline]
    fn angles(&self, _q: &[f64; N]) {}

    #[inline]
    fn angles_moved(&self, _base: &(), _delta: &[f64; N], _q: &[f64; N]) {}

    #[inline]
    fn forward_dynamics_at(
        &self,
        _angles: &(),
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        ChainKernel::forward_dynamics(self, q, dq, tau)
    }

    #[inline]
    fn forward_dynamics(
        &self,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        ChainKernel::forward_dynamics(self, q, dq, tau)
    }

    #[inline]
    fn bias(&self, q: &[f64; N], dq: &[f64; N]) -> [f64; N] {
        ChainKernel::bias(self, q, dq)
    }

    #[inline]
    fn state_terms(&self, _q: &[f64; N], _dq: &[f64; N], _terms: &mut StateTerms) -> bool {
        false
    }

    #[inline]
    fn terms_angles(&self, _terms: &StateTerms) {}

    /// The whole forward dynamics at (q, dq): the chain kernel keeps no terms (and is never
    /// given any: out of line, so that the callers' code is as without this method).
    #[cold]
    #[inline(never)]
    fn forward_dynamics_from(
        &self,
        _terms: &StateTerms,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        ChainKernel::forward_dynamics(self, q, dq, tau)
    }
}

impl<const N: usize> FixedDynamics<N> for ClosedFormKernel<N> {
    type Angles = Angles<N, 1>;

    #[inline(always)]
    fn angles(&self, q: &[f64; N]) -> Angles<N, 1> {
        ClosedFormKernel::angles(self, q)
    }

    #[inline(always)]
    fn angles_moved(&self, base: &Angles<N, 1>, delta: &[f64; N], q: &[f64; N]) -> Angles<N, 1> {
        ClosedFormKernel::angles_moved(self, base, delta, q)
    }

    #[inline(always)]
    fn forward_dynamics_at(
        &self,
        angles: &Angles<N, 1>,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        ClosedFormKernel::forward_dynamics_at(self, angles, q, dq, tau)
    }

    #[inline]
    fn forward_dynamics(
        &self,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        ClosedFormKernel::forward_dynamics(self, q, dq, tau)
    }

    #[inline]
    fn bias(&self, q: &[f64; N], dq: &[f64; N]) -> [f64; N] {
        ClosedFormKernel::bias(self, q, dq)
    }

    #[inline]
    fn state_terms(&self, q: &[f64; N], dq: &[f64; N], terms: &mut StateTerms) -> bool {
        ClosedFormKernel::state_terms(self, q, dq, terms);
        true
    }

    #[inline]
    fn terms_angles(&self, terms: &StateTerms) -> Angles<N, 1> {
        ClosedFormKernel::terms_angles(self, terms)
    }

    #[inline]
    fn forward_dynamics_from(
        &self,
        terms: &StateTerms,
        q: &[f64; N],
        dq: &[f64; N],
        tau: &[f64; N],
    ) -> Result<[f64; N], (usize, f64)> {
        ClosedFormKernel::forward_dynamics_from(self, terms, q, dq, tau)
    }
}

impl<const N: usize, const W: usize> FixedDynamicsLanes<N, W> for ChainKernelLanes<N, W> {
    type Angles = ();

    #[inline]
    fn angles(&self, _q: &[[f64; W]; N]) {}

    #[inline]
    fn copy_lane(_angles: &mut (), _to: usize, _from: usize) {}

    #[inline]
    fn angles_moved(&self, _base: &(), _delta: &[[f64; W]; N], _q: &[[f64; W]; N]) {}

    #[inline]
    fn forward_dynamics_at(
        &self,
        _angles: &(),
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        ChainKernelLanes::forward_dynamics(self, q, dq, tau)
    }

    #[inline]
    fn forward_dynamics(
        &self,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        ChainKernelLanes::forward_dynamics(self, q, dq, tau)
    }
}

impl<const N: usize, const W: usize> FixedDynamicsLanes<N, W> for ClosedFormLanes<N, W> {
    type Angles = Angles<N, W>;

    #[inline(always)]
    fn angles(&self, q: &[[f64; W]; N]) -> Angles<N, W> {
        self.angles_body(q)
    }

    #[inline]
    fn copy_lane(angles: &mut Angles<N, W>, to: usize, from: usize) {
        angles.copy_lane(to, from);
    }

    #[inline(always)]
    fn angles_moved(
        &self,
        base: &Angles<N, W>,
        delta: &[[f64; W]; N],
        q: &[[f64; W]; N],
    ) -> Angles<N, W> {
        self.angles_moved_body(base, delta, q)
    }

    #[inline(always)]
    fn forward_dynamics_at(
        &self,
        angles: &Angles<N, W>,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        self.forward_dynamics_body(angles, q, dq, tau)
    }

    #[inline(always)]
    fn forward_dynamics(
        &self,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        self.forward_dynamics_body(&self.angles_body(q), q, dq, tau)
    }
}

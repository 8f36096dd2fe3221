//! What the fixed-size kernels have in common, so that an integrator can be written once over
//! them: the chain kernel ([`crate::ChainKernel`], [`crate::ChainKernelLanes`]) and the closed
//! form ([`crate::ClosedFormKernel`], [`crate::ClosedFormLanes`]).

use crate::chain_kernel::ChainKernel;
use crate::chain_kernel_lanes::ChainKernelLanes;
use crate::closed_form::{ClosedFormKernel, ClosedFormLanes};

/// The forward dynamics of a model of `N` joints, on the stack.
pub trait FixedDynamics<const N: usize> {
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
}

/// The forward dynamics of `W` states at once (`q[i][lane]`), each lane its own model's bits.
pub trait FixedDynamicsLanes<const N: usize, const W: usize> {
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
}

impl<const N: usize> FixedDynamics<N> for ClosedFormKernel<N> {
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
}

impl<const N: usize, const W: usize> FixedDynamicsLanes<N, W> for ChainKernelLanes<N, W> {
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
    #[inline]
    fn forward_dynamics(
        &self,
        q: &[[f64; W]; N],
        dq: &[[f64; W]; N],
        tau: &[[f64; W]; N],
    ) -> Result<[[f64; W]; N], (usize, usize, f64)> {
        ClosedFormLanes::forward_dynamics(self, q, dq, tau)
    }
}

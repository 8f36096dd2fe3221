//! The chain kernel over `W` lanes: `W` states at once (`W` runs advanced in lock step, each
//! lane its own model of one structure), by the recursions of [`ChainKernel`] instantiated
//! for the lanes of `crate::lanes` instead of `f64`, so that the compiler vectorises across
//! runs (with AVX2, four states cost well under half of four states alone:
//! docs/performance.md).

use crate::chain_kernel::{ChainKernel, Inertials};
use crate::lanes::S;
use crate::simd::avx_dispatch;

/// The chain kernel over `W` lanes whose models may differ in their inertial constants
/// (masses, first moments, inertias, armature, friction: a payload, an inertia error per run)
/// but share one structure (joints, axes, placements, gravity): each lane computes, bit for
/// bit, what [`ChainKernel::forward_dynamics`] of its own model gives.
#[derive(Clone, Debug)]
pub struct ChainKernelLanes<const N: usize, const W: usize> {
    structure: ChainKernel<N>,
    constants: Inertials<N, S<W>>,
}

impl<const N: usize, const W: usize> ChainKernelLanes<N, W> {
    /// Every lane `kernel`.
    pub fn new(kernel: &ChainKernel<N>) -> Self {
        Self {
            structure: kernel.clone(),
            constants: Inertials::splat(&kernel.inertials),
        }
    }

    /// Lane `lane` takes the constants of `kernel`; `false` (and nothing changes) when
    /// `kernel` has another structure or the lane is out of range.
    pub fn set_lane(&mut self, lane: usize, kernel: &ChainKernel<N>) -> bool {
        if lane >= W || !self.structure.same_structure(kernel) {
            return false;
        }
        self.constants.set(lane, &kernel.inertials);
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
    /// The forward dynamics of `W` states at once (`W` runs of this model advanced in lock
    /// step), `q[i][k]` being joint i of run k: lane k of the result is bit for bit what
    /// [`ChainKernel::forward_dynamics`] gives for run k (the same recursions over lanes; the
    /// loops over lanes are what the compiler vectorises).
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

    avx_dispatch! {
        #[inline]
        fn lanes_dispatch[const W: usize](
            &self,
            constants: &Inertials<N, S<W>>,
            q: &[[f64; W]; N],
            dq: &[[f64; W]; N],
            tau: &[[f64; W]; N],
        ) -> Result<[[f64; W]; N], (usize, usize, f64)>
        where true, avx2 = forward_dynamics_lanes_avx2
        {
            self.body::<S<W>, true>(constants, q, dq, tau)
                .map(|ddq| ddq.map(|x| x.0))
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use crate::ChainKernel;
    use crate::chain_kernel::Inertials;
    use crate::lanes::S;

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
            let constants = Inertials::splat(&kernel.inertials);
            let portable = kernel
                .body::<S<4>, true>(&constants, &q, &dq, &tau)
                .unwrap();
            // SAFETY: AVX2 checked above.
            let avx2 =
                unsafe { kernel.forward_dynamics_lanes_avx2(&constants, &q, &dq, &tau) }.unwrap();
            assert_eq!(
                portable.map(|r| r.0.map(f64::to_bits)),
                avx2.map(|r| r.map(f64::to_bits))
            );
            let (q0, dq0, tau0) = (q.map(|r| r[0]), dq.map(|r| r[0]), tau.map(|r| r[0]));
            let portable = kernel
                .body::<f64, true>(&kernel.inertials, &q0, &dq0, &tau0)
                .unwrap();
            // SAFETY: AVX2 checked above.
            let avx2 = unsafe { kernel.forward_dynamics_avx2(&q0, &dq0, &tau0) }.unwrap();
            assert_eq!(portable.map(f64::to_bits), avx2.map(f64::to_bits));
        }
    }
}

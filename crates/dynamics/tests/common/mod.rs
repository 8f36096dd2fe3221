//! Shared helpers for the dynamics crate's integration tests.
#![allow(
    dead_code,
    unused_imports,
    missing_docs,
    unreachable_pub,
    clippy::unwrap_used,
    clippy::expect_used
)]

use dynamics::Model;

#[path = "../../../../tests/support/robots.rs"]
pub mod robots;

pub fn crs_a465() -> Model {
    dynamics::sample::crs_a465().expect("the bundled URDF loads")
}

/// The models every identity is checked on: the bundled 3-joint arm, the 7-joint arm
/// (rotated frames, general axis, continuous and prismatic joints) and the branching tree.
pub use robots::test_models;

/// A small deterministic generator (SplitMix64), so that tests need no RNG crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    pub fn vector(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// Joint positions drawn inside the model's ranges; a joint without a proper range (continuous,
/// or empty) is drawn from `unbounded`.
pub fn q_in_range(model: &Model, rng: &mut Rng, unbounded: (f64, f64)) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| {
            if j.limits.has_finite_range() {
                rng.uniform(j.limits.lower, j.limits.upper)
            } else {
                rng.uniform(unbounded.0, unbounded.1)
            }
        })
        .collect()
}

/// Four random states of `model` in lanes (`q[i][lane]`): positions in the joint ranges (or
/// -3..3), rates in +-`rate`, efforts in +-20.
pub type LaneStates<const N: usize> = ([[f64; 4]; N], [[f64; 4]; N], [[f64; 4]; N]);

pub fn lane_states<const N: usize>(model: &Model, rng: &mut Rng, rate: f64) -> LaneStates<N> {
    let mut q = [[0.0; 4]; N];
    let mut dq = [[0.0; 4]; N];
    let mut tau = [[0.0; 4]; N];
    for k in 0..4 {
        let qk = q_in_range(model, rng, (-3.0, 3.0));
        for i in 0..N {
            q[i][k] = qk[i];
            dq[i][k] = rng.uniform(-rate, rate);
            tau[i][k] = rng.uniform(-20.0, 20.0);
        }
    }
    (q, dq, tau)
}

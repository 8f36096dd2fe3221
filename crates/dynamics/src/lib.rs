//! `dynamics`: URDF robot models and their rigid-body dynamics.
//!
//! A [`Model`] is a fixed-base kinematic tree of revolute and prismatic joints built from a
//! URDF (fixed joints merged into their parent body, as Pinocchio does; named joints can be
//! locked at given positions with [`Model::locked`]); a [`Data`] is the memory its algorithms
//! work in, made once so that no call allocates. The algorithms are methods of the model:
//! forward kinematics, inverse dynamics (RNEA), the joint-space inertia matrix H (CRBA), the
//! Christoffel C(q, dq) and dH/dq, C(q, x) y by polarisation, forward dynamics of
//! H ddq + C dq + D dq + g = tau, mechanical energy, and numerical estimates of the model bounds
//! of Properties 2.1-2.4 of the paper (lambda_h, lambda_H, k_c, k_g).
//!
//! Conventions: f64, SI units, radians; every quantity named by its frames
//! (`world_from_body_rot`). Gravity is 9.81 m/s^2 along the base's -z for a URDF model.
//!
//! ```
//! use dynamics::{Data, Model};
//!
//! let model = dynamics::sample::crs_a465()?;
//! let mut data = Data::new(&model);
//! let (q, dq) = ([0.1, 0.2, 0.3], [0.4, -0.5, 0.6]);
//! // RNEA at zero acceleration is the bias C(q, dq) dq + g(q) ...
//! let bias = model.bias(&mut data, &q, &dq)?.to_vec();
//! // ... so forward dynamics under tau = bias + D dq accelerates nowhere.
//! let tau: Vec<f64> = (0..3).map(|i| bias[i] + model.damping()[i] * dq[i]).collect();
//! let ddq = model.forward_dynamics(&mut data, &q, &dq, &tau)?;
//! assert!(ddq.iter().all(|a| a.abs() < 1e-9));
//! # Ok::<(), dynamics::ModelError>(())
//! ```

// Numeric kernels index several parallel per-joint arrays in one loop, and `!(x > 0.0)` is the
// check that also rejects NaN: both are deliberate here.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

mod axis;
mod bounds;
mod chain_kernel;
#[cfg(test)]
mod chain_kernel_aba;
mod chain_kernel_lanes;
mod closed_form;
mod coriolis;
mod crba;
mod data;
mod energy;
mod error;
mod fixed_dynamics;
mod forward_dynamics;
mod geometry;
pub mod geometry_inertia;
mod halton;
mod inertial_change;
mod kernel;
mod kinematics;
mod lane_width;
mod lanes;
mod lock;
pub mod mass_properties;
pub mod mesh_file;
mod mesh_path;
mod mimic;
mod model;
pub mod physical_range;
mod regressor;
mod regular_file;
mod rigid_body;
mod rnea;
pub mod sample;
pub mod simd;
mod tensor_scratch;
// The test robots name this crate `dynamics`, as the integration tests do.
#[cfg(test)]
extern crate self as dynamics;
/// The workspace's test robots (URDF text), for the crate's unit tests.
#[cfg(test)]
#[path = "../../../tests/support/robots.rs"]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod test_robots;
mod trig;
mod urdf_import;
mod urdf_locate;
mod urdf_repair;
mod warning;
mod xml_depth;
mod xml_scan;

pub use bounds::{BoundsSearch, ModelBounds};
pub use chain_kernel::{ChainKernel, MAX_CHAIN_KERNEL};
pub use chain_kernel_lanes::ChainKernelLanes;
pub use closed_form::{
    Angles, ClosedFormKernel, ClosedFormLanes, MAX_CLOSED_FORM, MAX_CLOSED_FORM_TERMS,
    MAX_CLOSED_FORM_USED, StateTerms,
};
pub use data::{BodyKinematics, Data};
pub use error::ModelError;
pub use fixed_dynamics::{FixedDynamics, FixedDynamicsLanes};
pub use geometry::{Geometry, LinkShape, ShapeRole};
pub use geometry_inertia::InertiaFromGeometry;
pub use kernel::{Kernel, LanesKernel};
pub use lane_width::{BATCH_LANES, LaneFamily, NARROW_LANES, Width};
pub use mesh_path::{MeshPathError, PackagePaths};
pub use model::{Joint, JointKind, JointLimits, LinkFrame, Mimic, Model, STANDARD_GRAVITY};
pub use regressor::PARAMETERS_PER_BODY;
pub use rigid_body::RigidBodyInertia;
pub use trig::{sin_cos, sin_cos4};
pub use urdf_import::UrdfOptions;
pub use warning::ModelWarning;

//! `control`: the headless core of the workspace.
//!
//! A URDF robot model and its rigid-body dynamics (RNEA, CRBA, Christoffel C, forward
//! dynamics), the model properties of the paper's Section II, the analytic plant, and (in later
//! modules) the controllers, trajectories, perturbations, simulation loop, metrics and theory.
//!
//! Conventions: f64, SI units, radians. The paper's model (1) is
//! H(q) ddq + C(q, dq) dq + D dq + g(q) = tau + tau_p.

// Numeric kernels index several parallel per-joint arrays in one loop, and `!(x > 0.0)` is the
// check that also rejects NaN: both are deliberate here.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod analytic_plant;
pub mod controller;
pub mod controllers;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod energy;
pub mod error;
pub mod forward_dynamics;
pub mod kinematics;
pub mod metrics;
pub mod model;
pub mod perturbation;
pub mod plant;
pub mod properties;
mod random;
pub mod rigid_body;
pub mod rnea;
pub mod scenario;
pub mod simulation;
pub mod study;
pub mod theorem;
pub mod trajectory;
pub mod trig;
pub mod urdf_import;

pub use analytic_plant::AnalyticPlant;
pub use data::Data;
pub use error::ModelError;
pub use model::{Geometry, Joint, JointLimits, LinkFrame, LinkShape, Model, ShapeRole};
pub use plant::{Plant, PlantError};
pub use properties::{BoundsSearch, ModelBounds};
pub use rigid_body::RigidBodyInertia;

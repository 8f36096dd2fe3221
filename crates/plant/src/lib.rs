//! `plant`: the rapier3d multibody plant of a URDF arm, behind `control`'s [`control::Plant`]
//! trait: contact-free links in one reduced-coordinate multibody, driven by joint torques,
//! built from the same [`dynamics::Model`] as the analytic plant.

mod convert;
mod error;
mod rapier_plant;

pub use error::RapierBuildError;
pub use rapier_plant::{RapierPlant, RapierSettings};

//! `plant`: simulated plants of a URDF arm behind the `control::Plant` trait: the rapier3d
//! multibody ([`RapierPlant`]) and, through [`PlantKind`], the core's analytic plant.

mod convert;
pub mod error;
pub mod kind;
pub mod rapier_plant;

pub use error::RapierBuildError;
pub use kind::PlantKind;
pub use rapier_plant::RapierPlant;

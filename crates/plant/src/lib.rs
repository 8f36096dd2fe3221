//! `plant`: simulated plants of a URDF arm behind the `control::Plant` trait.

pub mod kind;

pub use kind::PlantKind;

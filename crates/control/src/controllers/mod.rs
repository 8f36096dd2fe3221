//! The controllers: the paper's law, the reconstructed comparison law, and the usual baselines.

pub mod computed_torque;
pub mod pd_gravity;
pub mod proposed;
pub mod sfssmc;
pub mod slotine_li;

pub use computed_torque::{ComputedTorque, ComputedTorqueGains};
pub use pd_gravity::{PdGravity, PdGravityGains};
pub use proposed::{Proposed, ProposedGains};
pub use sfssmc::{Sfssmc, SfssmcGains};
pub use slotine_li::{SlotineLi, SlotineLiGains};

//! Why a URDF model cannot become a rapier multibody.

/// The typed error of the rapier builder: every variant names the link or joint.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RapierBuildError {
    /// A shape dimension that is not a finite value > 0.
    #[error("link `{link}`: {what} = {value}, expected a finite value > 0")]
    BadShape {
        /// The link's name.
        link: String,
        /// What is wrong.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// rapier refused a joint.
    #[error("joint `{joint}`: rapier refused the multibody joint (a loop or a second parent?)")]
    JointRejected {
        /// The joint's name.
        joint: String,
    },
    /// A joint that mimics another: rapier's multibody joints are independent (it has no
    /// coupling between joint coordinates), so the model's dynamics would not be simulated.
    #[error(
        "joint `{joint}` mimics `{leader}`: the rapier plant has no coupled joints (rapier's multibody joints are independent); simulate this robot on the analytic plant"
    )]
    Mimic {
        /// The mimic joint.
        joint: String,
        /// The joint it follows.
        leader: String,
    },
    /// A joint value out of range.
    #[error("joint `{joint}`: {what} = {value}, expected {expected}")]
    BadJoint {
        /// The joint's name.
        joint: String,
        /// What is wrong.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
}

impl From<RapierBuildError> for control::PlantError {
    fn from(e: RapierBuildError) -> Self {
        control::PlantError::Backend {
            plant: "rapier",
            source: Box::new(e),
        }
    }
}

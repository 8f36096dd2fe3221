//! Why a URDF model cannot become a rapier multibody.

/// The typed error of the rapier builder: every variant names the link or joint.
#[derive(Debug, thiserror::Error)]
pub enum RapierBuildError {
    #[error(
        "link `{link}`: {geometry} geometry is not supported by the rapier plant (use box, cylinder, capsule or sphere collision shapes)"
    )]
    UnsupportedGeometry { link: String, geometry: String },
    #[error("link `{link}`: {what} = {value}, expected a finite value > 0")]
    BadShape {
        link: String,
        what: &'static str,
        value: f64,
    },
    #[error("joint `{joint}`: rapier refused the multibody joint (a loop or a second parent?)")]
    JointRejected { joint: String },
    #[error("joint `{joint}`: {what} = {value}, expected {expected}")]
    BadJoint {
        joint: String,
        what: &'static str,
        value: f64,
        expected: &'static str,
    },
}

impl From<RapierBuildError> for control::PlantError {
    fn from(e: RapierBuildError) -> Self {
        control::PlantError::Backend(e.to_string())
    }
}

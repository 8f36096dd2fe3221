//! The units a report writes a joint's figures in. Inside, every figure is in the joint's SI
//! unit (rad or m, N m or N); reports write a revolute joint's position errors in degrees (the
//! paper's unit) and a prismatic joint's in millimetres, and efforts unscaled. Every column or
//! key that holds such figures names its unit, so that a robot with both kinds of joint is
//! never written in one unit it does not have.

use dynamics::{JointKind, Model};

/// The unit a report writes joint position errors of `kind` in: "deg" or "mm".
pub fn position_unit(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "deg",
        JointKind::Prismatic => "mm",
    }
}

/// A position error of a joint of `kind` (rad or m) in [`position_unit`]: degrees by
/// `f64::to_degrees`, millimetres by a factor 1000.
pub fn to_position_unit(kind: JointKind, x: f64) -> f64 {
    match kind {
        JointKind::Revolute => x.to_degrees(),
        JointKind::Prismatic => x * 1e3,
    }
}

/// The kinds of `model`'s joints, in order: what sets each joint's units.
pub fn joint_kinds(model: &Model) -> Vec<JointKind> {
    model.joints().iter().map(|j| j.kind).collect()
}

/// The per-joint errors `x` (rad or m) of `model`'s joints in their report units.
pub fn to_position_units(model: &Model, x: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(model.joints())
        .map(|(&x, j)| to_position_unit(j.kind, x))
        .collect()
}

/// The effort unit of a joint of `kind` as a column name writes it: "Nm" or "N".
pub fn effort_column_unit(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "Nm",
        JointKind::Prismatic => "N",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_convert_by_the_joint_kind() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert_eq!(to_position_unit(JointKind::Revolute, half_pi), 90.0);
        assert_eq!(to_position_unit(JointKind::Prismatic, 0.25), 250.0);
        assert_eq!(position_unit(JointKind::Prismatic), "mm");
        assert_eq!(effort_column_unit(JointKind::Prismatic), "N");
    }
}

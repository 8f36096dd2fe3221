//! [`Axis`]: a joint axis, with the coordinate axes singled out so that their rotations and
//! products cost a few sign changes.

use nalgebra::Vector3;

/// A joint axis: a signed coordinate axis (most robots' joints), whose products cost a few
/// sign changes, or a general unit vector. The coordinate is a type-level index in the helpers
/// below, so that no vector is indexed at run time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Axis {
    X(f64),
    Y(f64),
    Z(f64),
    General(Vector3<f64>),
}

impl Axis {
    /// The axis along the unit vector `v`: a coordinate axis when `v` is exactly one (with its
    /// sign), else general.
    pub(crate) fn of(v: &Vector3<f64>) -> Self {
        let unit = |c: f64| c.abs() == 1.0;
        if unit(v.x) && v.y == 0.0 && v.z == 0.0 {
            Axis::X(v.x)
        } else if unit(v.y) && v.x == 0.0 && v.z == 0.0 {
            Axis::Y(v.y)
        } else if unit(v.z) && v.x == 0.0 && v.y == 0.0 {
            Axis::Z(v.z)
        } else {
            Axis::General(*v)
        }
    }
}

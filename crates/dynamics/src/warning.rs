//! What a model accepts but a user should hear about.

/// Something about a model that does not stop it from loading but changes what its figures
/// mean. A model's warnings are [`crate::Model::warnings`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelWarning {
    /// A joint range of zero width: the URDF gives `lower = upper`, usually for a joint that
    /// is meant to be held. The range then counts as unknown.
    #[error(
        "{origin}: joint `{joint}` has the empty range [{lower}, {upper}] {unit}; its range counts as unknown (the model bounds search a revolute joint over one turn and hold a prismatic one at 0); lock the joint if it is meant to be fixed"
    )]
    EmptyRange {
        /// Where the model came from.
        origin: String,
        /// The joint's name.
        joint: String,
        /// The range's lower end (rad or m).
        lower: f64,
        /// The range's upper end (rad or m).
        upper: f64,
        /// "rad" or "m".
        unit: &'static str,
    },
    /// A link's inertia violated the triangle inequality of principal moments (no rigid body
    /// has it) and was balanced on request ([`crate::UrdfOptions::balance_inertia`]): every
    /// principal moment set to their mean, as MuJoCo's `balanceinertia` does.
    #[error(
        "{origin}: link `{link}` has the inertia principal moments {moments:?} kg m^2, which no rigid body has (triangle inequality); balanced to {mean:e} kg m^2 about every axis (balance_inertia)"
    )]
    BalancedInertia {
        /// Where the model came from.
        origin: String,
        /// The link's name.
        link: String,
        /// The URDF's principal moments, kg m^2, ascending.
        moments: [f64; 3],
        /// The moment about every axis after balancing: the mean of `moments`, kg m^2.
        mean: f64,
    },
    /// A moving link without an `<inertial>` was given the body of its shapes at a uniform
    /// density ([`crate::UrdfOptions::inertia_from_geometry`]).
    #[error(
        "{origin}: link `{link}` has no <inertial>: estimated from its {shapes} {role} shape(s) as {mass:.4} kg ({volume:.4e} m^3 at {density} kg/m^3){}",
        if open_meshes.is_empty() { String::new() } else { format!("; not closed, so counted as MuJoCo's legacy mesh inertia counts them (exact only for convex shapes): {}", open_meshes.join(", ")) }
    )]
    InertiaFromGeometry {
        /// Where the model came from.
        origin: String,
        /// The link's name.
        link: String,
        /// The estimated mass, kg.
        mass: f64,
        /// The shapes' volume, m^3.
        volume: f64,
        /// The density used, kg/m^3.
        density: f64,
        /// How many shapes.
        shapes: usize,
        /// "collision" or "visual": the shapes used.
        role: &'static str,
        /// The meshes that are not closed, each with its count of open edges.
        open_meshes: Vec<String>,
    },
    /// Text that ROS's URDF parser accepts and the parser here would refuse, repaired before
    /// parsing (a second `<material>` in a visual, an undeclared namespace prefix).
    #[error("{origin}, line {line}: {what}")]
    Repaired {
        /// Where the model came from.
        origin: String,
        /// The 1-based line concerned.
        line: usize,
        /// What was repaired.
        what: String,
    },
}

//! Models whose inertial parameters differ from a given one: a payload attached to a body, or
//! every body's mass and inertia scaled. A study makes the plant differ from the model a
//! model-based controller is given with them (a payload the controller does not know, a
//! controller whose model is wrong by a relative error).

use nalgebra::{Matrix3, Vector3};

use crate::error::ModelError;
use crate::model::Model;
use crate::physical_range::{MAX_DAMPING, MAX_INERTIA, MAX_LENGTH, MAX_MASS, within};
use crate::rigid_body::RigidBodyInertia;

impl Model {
    /// The model with a point-mass payload of `mass` kg rigidly attached to body `body` (an
    /// index into [`Model::tree_joints`]) at `com`, m, in that body's frame (the joint frame). Zero mass gives the same
    /// model.
    pub fn with_payload(
        &self,
        body: usize,
        mass: f64,
        com: Vector3<f64>,
    ) -> Result<Model, ModelError> {
        self.with_payload_body(body, mass, com, 0.0)
    }

    /// The model with a payload of `mass` kg and isotropic rotational inertia `inertia` kg m^2
    /// about its own centre (a solid sphere of radius r has 2/5 m r^2) rigidly attached to body
    /// `body` at `com`, m, in that body's frame. The payload's inertia about the body's joint
    /// follows from the parallel-axis theorem when it is combined with the body's.
    pub fn with_payload_body(
        &self,
        body: usize,
        mass: f64,
        com: Vector3<f64>,
        inertia: f64,
    ) -> Result<Model, ModelError> {
        let n = self.tree_joints().len();
        if body >= n {
            return Err(ModelError::Dimension {
                what: "the payload's body index",
                found: body,
                expected: n,
            });
        }
        let bad = |what: String| ModelError::BadInertial {
            origin: self.origin().to_string(),
            link: self.tree_joints()[body].link.clone(),
            what,
        };
        if !(0.0..=MAX_MASS).contains(&mass) {
            return Err(bad(format!(
                "payload mass = {mass:e} kg, expected a value in [0, {MAX_MASS:e}] kg"
            )));
        }
        if !(0.0..=MAX_INERTIA).contains(&inertia) {
            return Err(bad(format!(
                "payload inertia = {inertia:e} kg m^2, expected a value in [0, {MAX_INERTIA:e}] kg m^2"
            )));
        }
        if !com.iter().all(|&v| within(v, MAX_LENGTH)) {
            return Err(bad(format!(
                "payload position {:?} m, expected coordinates of magnitude at most {MAX_LENGTH:e} m",
                com.as_slice()
            )));
        }
        let payload = RigidBodyInertia {
            mass,
            com,
            inertia_com: Matrix3::identity() * inertia,
        };
        let mut joints = self.tree_joints().to_vec();
        joints[body].inertia = joints[body].inertia.combined(&payload);
        self.rebuilt(joints)
    }

    /// The model with every body's mass and inertia (about its centre of mass) multiplied by
    /// `factor` > 0, centres of mass unchanged: the model of a controller whose inertial
    /// parameters are off by `factor - 1`. Damping and armature are kept.
    pub fn with_scaled_inertia(&self, factor: f64) -> Result<Model, ModelError> {
        if !(factor > 0.0 && factor <= 1e3) {
            return Err(ModelError::BadInertial {
                origin: self.origin().to_string(),
                link: self.joints()[0].link.clone(),
                what: format!("inertia scale {factor:e}, expected a value in (0, 1e3]"),
            });
        }
        let mut joints = self.tree_joints().to_vec();
        for joint in &mut joints {
            joint.inertia.mass *= factor;
            joint.inertia.inertia_com *= factor;
        }
        self.rebuilt(joints)
    }

    /// The model with every joint's viscous damping (the friction term D dq) multiplied by
    /// `factor` >= 0: the model of a controller whose friction estimate is off by `factor - 1`.
    pub fn with_scaled_damping(&self, factor: f64) -> Result<Model, ModelError> {
        let damping: Vec<f64> = self.damping().iter().map(|d| d * factor).collect();
        if !(factor >= 0.0) || damping.iter().any(|d| !(*d <= MAX_DAMPING)) {
            return Err(ModelError::BadInertial {
                origin: self.origin().to_string(),
                link: self.joints()[0].link.clone(),
                what: format!(
                    "damping scale {factor:e}, expected a value >= 0 that keeps every damping at most {MAX_DAMPING:e}"
                ),
            });
        }
        let mut model = self.clone();
        model.set_damping(&damping)?;
        Ok(model)
    }

    /// This model with other joints (same tree, links and shapes), checked again.
    fn rebuilt(&self, joints: Vec<crate::model::Joint>) -> Result<Model, ModelError> {
        Model::new(
            self.name(),
            self.origin(),
            self.base_link(),
            joints,
            self.links().to_vec(),
            self.shapes().to_vec(),
            self.world_gravity(),
        )
    }
}

//! The rapier3d multibody plant: the URDF's links as contact-free rigid bodies in one
//! reduced-coordinate multibody, driven by joint torques.
//!
//! Modelling choices, stated here: one rigid body per moving joint, carrying the core model's
//! merged inertia (the URDF's mass, centre of mass and full inertia tensor of the child link
//! plus every link fixed to it, never recomputed from shapes); the base is a fixed body;
//! colliders from the URDF's `<collision>` primitives, with zero density and empty collision and
//! solver groups, so that they never touch anything (mesh collision shapes get none: a disabled,
//! massless collider cannot change the motion, so a mesh never stops a simulation); revolute and prismatic multibody joints at
//! the URDF's origins and axes, in the model's tree (one multibody rooted at the fixed base),
//! without limits or motors (like the analytic plant); viscous friction
//! through rapier's implicit joint damping, set to the URDF's damping on every joint (rapier's
//! default is 0.1); rotor inertia through rapier's armature; sleeping off; gravity from the
//! model (-9.81 m/s^2 along z). A revolute joint's torque tau_i acts as a torque pair: +tau_i
//! about the joint axis on the child body, -tau_i on the parent; a prismatic joint's force acts
//! as a force pair along the axis at one point (the child body's origin, on the joint's line),
//! so that it does no work on any other joint; both set anew every step. rapier integrates
//! to first order (implicit damping, semi-implicit Coriolis), so the plant takes `substeps`
//! steps of at most `max_step` per call.

use control::{Plant, PlantError, check_state, check_step, substeps};
use dynamics::{Geometry, JointKind, Model, ShapeRole};
use nalgebra::{DMatrix, Isometry3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use crate::convert::{mat3, na_isometry, na_vec3, pose, vec3};
use crate::error::RapierBuildError;

/// The rapier plant's settings, the `[plant.rapier]` table of a scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RapierSettings {
    /// The largest rapier step, s (at most the control period is used). rapier integrates to
    /// first order, so its step sets its accuracy. Default 50 us.
    pub step: f64,
}

impl Default for RapierSettings {
    fn default() -> Self {
        Self { step: 50e-6 }
    }
}

/// A failure inside the rapier plant, as a [`PlantError`].
fn backend(message: impl Into<String>) -> PlantError {
    PlantError::Backend {
        plant: "rapier",
        source: message.into().into(),
    }
}

/// The rapier multibody of a [`Model`].
pub struct RapierPlant {
    world: PhysicsWorld,
    base: RigidBodyHandle,
    bodies: Vec<RigidBodyHandle>,
    joints: Vec<MultibodyJointHandle>,
    /// Each joint's axis in its child body's frame.
    axes: Vec<Vector3<f64>>,
    /// Each joint's kind.
    kinds: Vec<JointKind>,
    /// Each joint's parent body (None: the base).
    parents: Vec<Option<usize>>,
    /// Each body's centre of mass in its frame.
    coms: Vec<Vector3<f64>>,
    /// Model links: (body index or base, body_from_link).
    links: Vec<(Option<usize>, Isometry3<f64>)>,
    damping: Vec<f64>,
    max_step: f64,
    t: f64,
    q: Vec<f64>,
    dq: Vec<f64>,
    mb_index: MultibodyIndex,
    link_ids: Vec<usize>,
    /// Each joint's index in the generalized coordinates.
    dofs: Vec<usize>,
    /// The held torque tau + tau_p of the current step (scratch, no allocation per step).
    tau_total: Vec<f64>,
    /// q at the start of the last rapier step (where its mass matrix was assembled).
    q_last_step: Vec<f64>,
    last_dt: f64,
}

/// A rotation taking the x axis (rapier's revolute axis) to `axis`.
fn x_to(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        // axis = -x: any half-turn about an axis perpendicular to x.
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

/// The collider of a collision shape and its frame in the shape's frame; `None` for a mesh.
fn collider_for(
    link: &str,
    geometry: &Geometry,
) -> Result<Option<(ColliderBuilder, Isometry3<f64>)>, RapierBuildError> {
    let positive = |what: &'static str, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(RapierBuildError::BadShape {
                link: link.to_string(),
                what,
                value,
            })
        }
    };
    // parry's cylinder is along y; URDF's along z.
    let z_from_y = Isometry3::from_parts(
        nalgebra::Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    );
    Ok(Some(match geometry {
        Geometry::Box { size } => (
            ColliderBuilder::cuboid(
                positive("box size x", size.x)? / 2.0,
                positive("box size y", size.y)? / 2.0,
                positive("box size z", size.z)? / 2.0,
            ),
            Isometry3::identity(),
        ),
        Geometry::Cylinder { radius, length } => (
            ColliderBuilder::cylinder(
                positive("cylinder length", *length)? / 2.0,
                positive("cylinder radius", *radius)?,
            ),
            z_from_y,
        ),
        Geometry::Capsule { radius, length } => (
            ColliderBuilder::capsule_z(
                positive("capsule length", *length)? / 2.0,
                positive("capsule radius", *radius)?,
            ),
            Isometry3::identity(),
        ),
        Geometry::Sphere { radius } => (
            ColliderBuilder::ball(positive("sphere radius", *radius)?),
            Isometry3::identity(),
        ),
        // Mesh collision shapes get no collider: every collider here is disabled and weighs
        // nothing, so it could never change the motion, and decoding meshes would only cost
        // time (the viewer draws the visual meshes itself).
        Geometry::Mesh { .. } => return Ok(None),
    }))
}

impl RapierPlant {
    /// Builds the multibody of `model`, at rest at q = 0, stepping at most `max_step` seconds.
    pub fn new(model: &Model, max_step: f64) -> Result<Self, PlantError> {
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(PlantError::BadStep {
                what: "rapier step",
                value: max_step,
            });
        }
        let tree = model.tree_joints();
        if let Some((joint, mimic)) = tree.iter().find_map(|j| j.mimic.map(|m| (j, m))) {
            return Err(RapierBuildError::Mimic {
                joint: joint.name.clone(),
                leader: tree[mimic.leader].name.clone(),
            }
            .into());
        }
        let mut world = PhysicsWorld::new();
        world.gravity = vec3(&model.world_gravity());
        let params = &mut world.integration_parameters;
        params.dt = max_step;
        params.num_solver_iterations = 1;
        params.normalized_max_linear_velocity = Real::MAX;
        let base = world
            .bodies
            .insert(RigidBodyBuilder::fixed().can_sleep(false));
        let mut bodies = Vec::with_capacity(model.dof());
        let mut joints = Vec::with_capacity(model.dof());
        let mut axes = Vec::with_capacity(model.dof());
        let mut world_from_bodies: Vec<Isometry3<f64>> = Vec::with_capacity(model.dof());
        for joint in model.joints() {
            for (what, value) in [("damping", joint.damping), ("armature", joint.armature)] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(RapierBuildError::BadJoint {
                        joint: joint.name.clone(),
                        what,
                        value,
                        expected: "a finite value >= 0",
                    }
                    .into());
                }
            }
            // Bodies start at the zero pose; forward kinematics places them exactly.
            let world_from_parent = joint
                .parent
                .map_or_else(Isometry3::identity, |p| world_from_bodies[p]);
            let world_from_body = world_from_parent * joint.parent_from_joint;
            world_from_bodies.push(world_from_body);
            let inertia = &joint.inertia;
            let mprops = MassProperties::with_inertia_matrix(
                vec3(&inertia.com),
                inertia.mass,
                mat3(&inertia.inertia_com),
            );
            let body = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(pose(&world_from_body))
                    .additional_mass_properties(mprops)
                    .can_sleep(false)
                    .ccd_enabled(false)
                    .linear_damping(0.0)
                    .angular_damping(0.0),
            );
            let parent = joint.parent.map_or(base, |p| bodies[p]);
            let axis = joint.axis.into_inner();
            let frame = x_to(&axis);
            let frame1 = joint.parent_from_joint
                * Isometry3::from_parts(nalgebra::Translation3::identity(), frame);
            let frame2 = Isometry3::from_parts(nalgebra::Translation3::identity(), frame);
            // Both kinds move along or about the joint frame's x axis, which `frame` turns onto
            // the URDF axis.
            let mask = match joint.kind {
                JointKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
                JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
            };
            let data = GenericJointBuilder::new(mask)
                .local_frame1(pose(&frame1))
                .local_frame2(pose(&frame2))
                .contacts_enabled(false)
                .build();
            let handle = world
                .multibody_joints
                .insert(parent, body, data, true)
                .ok_or_else(|| RapierBuildError::JointRejected {
                    joint: joint.name.clone(),
                })?;
            bodies.push(body);
            joints.push(handle);
            axes.push(axis);
        }
        // Colliders: the collision shapes of every link, on its body, never in contact.
        for shape in model
            .shapes()
            .iter()
            .filter(|s| s.role == ShapeRole::Collision)
        {
            let link = &model.links()[shape.link];
            let Some((builder, shape_from_parry)) = collider_for(&link.name, &shape.geometry)?
            else {
                continue;
            };
            let parent = match link.body {
                None => base,
                Some(k) => bodies[k],
            };
            let body_from_parry = link.body_from_link * shape.link_from_shape * shape_from_parry;
            let collider = builder
                .density(0.0)
                .collision_groups(InteractionGroups::none())
                .solver_groups(InteractionGroups::none())
                .active_collision_types(ActiveCollisionTypes::empty())
                .enabled(false)
                .position(pose(&body_from_parry))
                .build();
            world
                .colliders
                .insert_with_parent(collider, parent, &mut world.bodies);
        }
        let n = model.dof();
        // Fix the root (the multibody has 9 dofs until then), then find the joints' dofs.
        let index = world
            .multibody_joints
            .rigid_body_link(bodies[0])
            .map(|l| l.multibody)
            .ok_or_else(|| backend("the arm is not a multibody"))?;
        if let Some(mb) = world.multibody_joints.get_multibody_mut(index) {
            mb.forward_kinematics(&world.bodies, true);
        }
        let mut plant = Self {
            world,
            base,
            bodies,
            joints,
            axes,
            kinds: model.joints().iter().map(|j| j.kind).collect(),
            parents: model.joints().iter().map(|j| j.parent).collect(),
            coms: model.joints().iter().map(|j| j.inertia.com).collect(),
            links: model
                .links()
                .iter()
                .map(|l| (l.body, l.body_from_link))
                .collect(),
            damping: model.damping(),
            max_step,
            t: 0.0,
            q: vec![0.0; n],
            dq: vec![0.0; n],
            q_last_step: vec![0.0; n],
            tau_total: vec![0.0; n],
            last_dt: max_step,
            mb_index: index,
            link_ids: Vec::new(),
            dofs: Vec::new(),
        };
        plant.locate()?;
        {
            let mb = plant
                .world
                .multibody_joints
                .get_multibody_mut(plant.mb_index)
                .ok_or_else(|| backend("the arm's multibody is missing"))?;
            for (k, &i) in plant.dofs.iter().enumerate() {
                mb.damping_mut()[i] = model.joints()[k].damping;
                mb.armature_mut()[i] = model.joints()[k].armature;
            }
        }
        plant.set_state(0.0, &vec![0.0; n], &vec![0.0; n])?;
        Ok(plant)
    }

    fn multibody(&self) -> Result<&Multibody, PlantError> {
        self.world
            .multibody_joints
            .get_multibody(self.mb_index)
            .ok_or_else(|| backend("the arm's multibody is missing"))
    }

    /// Locates the multibody and each joint's link and generalized-coordinate index (valid once
    /// forward kinematics has fixed the root, which turns the multibody's 9 dofs into n).
    fn locate(&mut self) -> Result<(), PlantError> {
        let index = self
            .world
            .multibody_joints
            .rigid_body_link(self.bodies[0])
            .map(|l| l.multibody)
            .ok_or_else(|| backend("the arm is not a multibody"))?;
        self.mb_index = index;
        let link_ids: Vec<usize> = self
            .joints
            .iter()
            .map(|h| self.world.multibody_joints.get(*h).map(|(_, id)| id))
            .collect::<Option<_>>()
            .ok_or_else(|| backend("a multibody joint disappeared"))?;
        let mb = self.multibody()?;
        let dofs = link_ids
            .iter()
            .map(|&id| mb.link(id).map(|l| l.assembly_id()))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| backend("a multibody link is missing"))?;
        if mb.ndofs() != self.joints.len() {
            return Err(backend(format!(
                "the multibody has {} dofs, expected {}",
                mb.ndofs(),
                self.joints.len()
            )));
        }
        self.link_ids = link_ids;
        self.dofs = dofs;
        Ok(())
    }

    /// Reads q and dq from the multibody's generalized coordinates.
    fn read_state(&mut self) -> Result<(), PlantError> {
        let mb = self
            .world
            .multibody_joints
            .get_multibody(self.mb_index)
            .ok_or_else(|| backend("the arm's multibody is missing"))?;
        let velocity = mb.generalized_velocity();
        for k in 0..self.link_ids.len() {
            let link = mb
                .link(self.link_ids[k])
                .ok_or_else(|| backend("a multibody link is missing"))?;
            // The dof is the translation along (coordinate 0) or the rotation about
            // (coordinate 3) the joint frame's x axis.
            self.q[k] = match self.kinds[k] {
                JointKind::Prismatic => link.joint().coords()[0],
                JointKind::Revolute => link.joint().coords()[3],
            };
            self.dq[k] = velocity[self.dofs[k]];
        }
        Ok(())
    }

    /// The world pose of every model link (`Model::links` order), for viewing.
    pub fn world_from_links(&self) -> Vec<Isometry3<f64>> {
        self.links
            .iter()
            .map(|(body, body_from_link)| {
                let handle = match body {
                    None => self.base,
                    Some(k) => self.bodies[*k],
                };
                let world_from_body = self
                    .world
                    .bodies
                    .get(handle)
                    .map(|rb| na_isometry(rb.position()))
                    .unwrap_or_else(Isometry3::identity);
                world_from_body * body_from_link
            })
            .collect()
    }

    /// rapier's joint-space mass matrix as assembled at the start of its last step (at
    /// [`Self::q_at_last_step`]), recovered from the LU factors rapier solves with: the inverse
    /// of the inverse, less the implicit damping dt D that rapier adds to its diagonal.
    pub fn mass_matrix(&self) -> Result<DMatrix<f64>, PlantError> {
        let mb = self.multibody()?;
        let dofs = &self.dofs;
        let n = mb.ndofs();
        let inverse = mb
            .inv_augmented_mass()
            .solve(&DMatrix::identity(n, n))
            .ok_or_else(|| backend("rapier's mass matrix is singular"))?;
        let mut m = inverse
            .try_inverse()
            .ok_or_else(|| backend("rapier's inverse mass matrix is singular"))?;
        let mut out = DMatrix::zeros(dofs.len(), dofs.len());
        for (a, &i) in dofs.iter().enumerate() {
            m[(i, i)] -= self.last_dt * self.damping[a];
            for (b, &j) in dofs.iter().enumerate() {
                out[(a, b)] = m[(i, j)];
            }
        }
        Ok(out)
    }

    /// q where [`Self::mass_matrix`] was assembled.
    pub fn q_at_last_step(&self) -> &[f64] {
        &self.q_last_step
    }

    fn apply_torques(&mut self, tau: &[f64]) {
        for (k, &handle) in self.bodies.iter().enumerate() {
            let Some(rb) = self.world.bodies.get_mut(handle) else {
                continue;
            };
            let world_axis = na_vec3(rb.position().rotation * vec3(&self.axes[k]));
            let parent = self.parents[k].map_or(self.base, |p| self.bodies[p]);
            match self.kinds[k] {
                JointKind::Revolute => {
                    let torque = world_axis * tau[k];
                    rb.add_torque(vec3(&torque), true);
                    if let Some(parent) = self.world.bodies.get_mut(parent) {
                        parent.add_torque(vec3(&(-torque)), true);
                    }
                }
                JointKind::Prismatic => {
                    // rapier's own force-at-point reads a centre of mass that `set_state`
                    // does not update, so the moment about each body's centre of mass is
                    // formed here from the model's.
                    let force = world_axis * tau[k];
                    let point = na_vec3(rb.position().translation);
                    let moment_on = |world_from_body: &Isometry3<f64>, com: &Vector3<f64>| {
                        (point - world_from_body.transform_point(&(*com).into()).coords)
                            .cross(&force)
                    };
                    let child_moment = moment_on(&na_isometry(rb.position()), &self.coms[k]);
                    rb.add_force(vec3(&force), true);
                    rb.add_torque(vec3(&child_moment), true);
                    if let Some(p) = self.parents[k]
                        && let Some(parent) = self.world.bodies.get_mut(self.bodies[p])
                    {
                        let parent_moment =
                            moment_on(&na_isometry(parent.position()), &self.coms[p]);
                        parent.add_force(vec3(&(-force)), true);
                        parent.add_torque(vec3(&(-parent_moment)), true);
                    }
                }
            }
        }
    }

    /// Steps rapier over `duration` with the joint torques `total` held.
    fn advance(&mut self, total: &[f64], duration: f64) -> Result<(), PlantError> {
        let substeps = substeps(duration, self.max_step)?;
        let dt = duration / substeps as f64;
        self.world.integration_parameters.dt = dt;
        self.last_dt = dt;
        let t_start = self.t;
        for k in 0..substeps {
            self.q_last_step.copy_from_slice(&self.q);
            self.reset_torques();
            self.apply_torques(total);
            self.world.step();
            self.read_state()?;
            if self.q.iter().chain(&self.dq).any(|v| !v.is_finite()) {
                return Err(PlantError::NonFinite {
                    t: t_start + (k + 1) as f64 * dt,
                    q: self.q.clone(),
                    dq: self.dq.clone(),
                });
            }
        }
        self.t = t_start + duration;
        Ok(())
    }

    fn reset_torques(&mut self) {
        for &handle in self.bodies.iter().chain(std::iter::once(&self.base)) {
            if let Some(rb) = self.world.bodies.get_mut(handle) {
                rb.reset_torques(true);
                rb.reset_forces(true);
            }
        }
    }
}

impl Plant for RapierPlant {
    fn dof(&self) -> usize {
        self.q.len()
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn q(&self) -> &[f64] {
        &self.q
    }

    fn dq(&self) -> &[f64] {
        &self.dq
    }

    fn set_state(&mut self, t: f64, q: &[f64], dq: &[f64]) -> Result<(), PlantError> {
        check_state(self.dof(), q, dq)?;
        self.read_state()?;
        let current = self.q.clone();
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.mb_index)
            .ok_or_else(|| backend("the arm's multibody is missing"))?;
        let mut displacement = vec![0.0; mb.ndofs()];
        for (k, &i) in self.dofs.iter().enumerate() {
            displacement[i] = q[k] - current[k];
        }
        mb.apply_displacements(&displacement);
        {
            let mut v = mb.generalized_velocity_mut();
            for (k, &i) in self.dofs.iter().enumerate() {
                v[i] = dq[k];
            }
        }
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        self.t = t;
        self.read_state()
    }

    fn step(&mut self, tau: &[f64], tau_p: &[f64], duration: f64) -> Result<(), PlantError> {
        check_step(self.dof(), tau, tau_p, duration)?;
        let mut total = std::mem::take(&mut self.tau_total);
        for ((sum, a), b) in total.iter_mut().zip(tau).zip(tau_p) {
            *sum = a + b;
        }
        let result = self.advance(&total, duration);
        self.tau_total = total;
        result
    }

    fn name(&self) -> &str {
        "rapier"
    }
}

//! Scratch memory for the dynamics algorithms, as Pinocchio's `Data`: made once per model by
//! [`Data::new`], so that no algorithm allocates per call.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::kinematics::AxisKind;
use crate::model::Model;

/// The constants of one joint and its body, cached from the model in the layout the kernels
/// read.
#[derive(Clone, Debug)]
pub(crate) struct JointConstants {
    pub(crate) placement_rot: Matrix3<f64>,
    pub(crate) placement_rot_is_identity: bool,
    pub(crate) placement_pos: Vector3<f64>,
    pub(crate) axis: Vector3<f64>,
    pub(crate) axis_kind: AxisKind,
    pub(crate) mass: f64,
    pub(crate) com: Vector3<f64>,
    pub(crate) inertia_com: Matrix3<f64>,
    pub(crate) armature: f64,
    pub(crate) damping: f64,
}

/// One body's kinematics in the world (= base) frame, from the last kinematics pass.
/// Names carry their frames.
#[derive(Clone, Debug)]
pub struct BodyKinematics {
    /// Rotation of the body frame into the world frame.
    pub world_from_body_rot: Matrix3<f64>,
    /// The body frame's origin (the joint's origin) in the world.
    pub world_from_body_pos: Vector3<f64>,
    /// The joint axis in the world.
    pub world_axis: Vector3<f64>,
    /// The centre of mass in the world.
    pub world_com: Vector3<f64>,
    /// The inertia tensor about the centre of mass, world axes.
    pub world_inertia_com: Matrix3<f64>,
}

/// Per-body quantities of the recursive algorithms, world frame.
#[derive(Clone, Debug, Default)]
pub(crate) struct BodyDynamics {
    /// Net force and moment (about the COM) that the body's motion requires.
    pub(crate) force: Vector3<f64>,
    pub(crate) moment: Vector3<f64>,
    // Composite of the subtree from this body on: mass, first moment, inertia about the origin.
    pub(crate) comp_mass: f64,
    pub(crate) comp_first: Vector3<f64>,
    pub(crate) comp_inertia: Matrix3<f64>,
    // Body-Jacobian scratch for dH/dq.
    pub(crate) jac_v: Vector3<f64>,
    pub(crate) djac_v: Vector3<f64>,
    pub(crate) djac_w: Vector3<f64>,
}

/// Scratch memory and the results of the last algorithm calls.
#[derive(Clone, Debug)]
pub struct Data {
    pub(crate) n: usize,
    pub(crate) joints: Vec<JointConstants>,
    pub(crate) gravity: Vector3<f64>,
    /// Kinematics at the last `forward_kinematics` (or any algorithm that runs it).
    pub bodies: Vec<BodyKinematics>,
    pub(crate) dynamics: Vec<BodyDynamics>,
    /// Joint torques from the last `rnea` (or bias).
    pub tau: DVector<f64>,
    /// Joint-space inertia matrix H from the last `crba` (both triangles filled).
    pub h: DMatrix<f64>,
    /// Its Cholesky factor (lower triangle) from the last `forward_dynamics`.
    pub(crate) chol: DMatrix<f64>,
    /// Gravity torques g from the last `gravity`.
    pub g: DVector<f64>,
    /// C(q, dq) from the last `coriolis_matrix`.
    pub c: DMatrix<f64>,
    /// dH/dq_k, k = 0..n, from the last `inertia_derivatives`.
    pub dh_dq: Vec<DMatrix<f64>>,
    /// Joint accelerations from the last `forward_dynamics`.
    pub ddq: DVector<f64>,
    pub(crate) rhs: DVector<f64>,
    pub(crate) zeros: DVector<f64>,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        let joints = model
            .joints
            .iter()
            .map(|j| {
                let placement_rot = *j.parent_from_joint.rotation.to_rotation_matrix().matrix();
                JointConstants {
                    placement_rot,
                    placement_rot_is_identity: placement_rot == Matrix3::identity(),
                    placement_pos: j.parent_from_joint.translation.vector,
                    axis: j.axis.into_inner(),
                    axis_kind: AxisKind::of(&j.axis),
                    mass: j.inertia.mass,
                    com: j.inertia.com,
                    inertia_com: j.inertia.inertia_com,
                    armature: j.armature,
                    damping: j.damping,
                }
            })
            .collect();
        let body = BodyKinematics {
            world_from_body_rot: Matrix3::identity(),
            world_from_body_pos: Vector3::zeros(),
            world_axis: Vector3::zeros(),
            world_com: Vector3::zeros(),
            world_inertia_com: Matrix3::zeros(),
        };
        Self {
            n,
            joints,
            gravity: model.gravity,
            bodies: vec![body; n],
            dynamics: vec![BodyDynamics::default(); n],
            tau: DVector::zeros(n),
            h: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            g: DVector::zeros(n),
            c: DMatrix::zeros(n, n),
            dh_dq: vec![DMatrix::zeros(n, n); n],
            ddq: DVector::zeros(n),
            rhs: DVector::zeros(n),
            zeros: DVector::zeros(n),
        }
    }

    /// The number of joints this data was made for.
    pub fn dof(&self) -> usize {
        self.n
    }
}

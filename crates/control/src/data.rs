//! Scratch memory for the dynamics algorithms, as Pinocchio's `Data`: made once per model by
//! [`Data::new`], so that no algorithm allocates per call.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::model::Model;

/// Per-joint kinematic and dynamic quantities, and the results of the last algorithm calls.
///
/// Names carry their frames: `parent_from_body_rot` rotates body-frame vectors into the parent
/// frame; `world_from_body_*` is the body's pose in the world (= base) frame.
#[derive(Clone, Debug)]
pub struct Data {
    pub(crate) n: usize,
    // Cached from the model.
    pub(crate) placement_rot: Vec<Matrix3<f64>>,
    pub(crate) placement_pos: Vec<Vector3<f64>>,
    pub(crate) axis: Vec<Vector3<f64>>,
    pub(crate) axis_kind: Vec<crate::kinematics::AxisKind>,
    pub(crate) placement_rot_is_identity: Vec<bool>,
    pub(crate) mass: Vec<f64>,
    pub(crate) com: Vec<Vector3<f64>>,
    pub(crate) inertia_com: Vec<Matrix3<f64>>,
    pub(crate) armature: Vec<f64>,
    pub(crate) damping: Vec<f64>,
    pub(crate) gravity: Vector3<f64>,
    /// Kinematics at the last `forward_kinematics` call.
    pub parent_from_body_rot: Vec<Matrix3<f64>>,
    pub parent_from_body_pos: Vec<Vector3<f64>>,
    pub world_from_body_rot: Vec<Matrix3<f64>>,
    pub world_from_body_pos: Vec<Vector3<f64>>,
    /// Joint axes in the world frame.
    pub world_axis: Vec<Vector3<f64>>,
    /// Centres of mass of the bodies in the world frame.
    pub world_com: Vec<Vector3<f64>>,
    // RNEA scratch.
    pub(crate) omega: Vec<Vector3<f64>>,
    pub(crate) domega: Vec<Vector3<f64>>,
    pub(crate) acc: Vec<Vector3<f64>>,
    pub(crate) force: Vec<Vector3<f64>>,
    pub(crate) moment: Vec<Vector3<f64>>,
    // Composite-rigid-body scratch (world frame): mass, first moment, inertia about the origin.
    pub(crate) comp_mass: Vec<f64>,
    pub(crate) comp_first: Vec<Vector3<f64>>,
    pub(crate) comp_inertia: Vec<Matrix3<f64>>,
    // Body-Jacobian scratch for dH/dq.
    pub(crate) jac_v: Vec<Vector3<f64>>,
    pub(crate) djac_v: Vec<Vector3<f64>>,
    pub(crate) djac_w: Vec<Vector3<f64>>,
    /// Joint torques from the last `rnea`.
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
        let v3 = vec![Vector3::zeros(); n];
        let m3 = vec![Matrix3::zeros(); n];
        Self {
            n,
            placement_rot: model
                .joints
                .iter()
                .map(|j| *j.parent_from_joint.rotation.to_rotation_matrix().matrix())
                .collect(),
            placement_pos: model
                .joints
                .iter()
                .map(|j| j.parent_from_joint.translation.vector)
                .collect(),
            axis: model.joints.iter().map(|j| j.axis.into_inner()).collect(),
            axis_kind: model
                .joints
                .iter()
                .map(|j| crate::kinematics::AxisKind::of(&j.axis))
                .collect(),
            placement_rot_is_identity: model
                .joints
                .iter()
                .map(|j| {
                    *j.parent_from_joint.rotation.to_rotation_matrix().matrix()
                        == Matrix3::identity()
                })
                .collect(),
            mass: model.joints.iter().map(|j| j.inertia.mass).collect(),
            com: model.joints.iter().map(|j| j.inertia.com).collect(),
            inertia_com: model.joints.iter().map(|j| j.inertia.inertia_com).collect(),
            armature: model.joints.iter().map(|j| j.armature).collect(),
            damping: model.joints.iter().map(|j| j.damping).collect(),
            gravity: model.gravity,
            parent_from_body_rot: m3.clone(),
            parent_from_body_pos: v3.clone(),
            world_from_body_rot: m3.clone(),
            world_from_body_pos: v3.clone(),
            world_axis: v3.clone(),
            world_com: v3.clone(),
            omega: v3.clone(),
            domega: v3.clone(),
            acc: v3.clone(),
            force: v3.clone(),
            moment: v3.clone(),
            comp_mass: vec![0.0; n],
            comp_first: v3.clone(),
            comp_inertia: m3,
            jac_v: v3.clone(),
            djac_v: v3.clone(),
            djac_w: v3,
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

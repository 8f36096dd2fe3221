//! Per-call memory of the dynamics algorithms, as Pinocchio's `Data`: made once per model by
//! [`Data::new`], so that no algorithm allocates per call. It holds the results of the last
//! calls (read through accessors) and scratch space, and no model constant: the algorithms
//! read masses, inertias, axes, damping, armature and gravity from the [`Model`] they are
//! called on, so a model changed after `Data::new` is honoured.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::model::Model;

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
    /// Angular velocity, angular acceleration and the origin's linear acceleration (gravity
    /// included as a base acceleration).
    pub(crate) w: Vector3<f64>,
    pub(crate) dw: Vector3<f64>,
    pub(crate) a: Vector3<f64>,
    /// Net force and moment (about the COM) that the body's motion requires.
    pub(crate) force: Vector3<f64>,
    pub(crate) moment: Vector3<f64>,
    /// The wrench the subtree from this body on needs, moment about the body's origin.
    pub(crate) sub_force: Vector3<f64>,
    pub(crate) sub_moment: Vector3<f64>,
    // Composite of the subtree from this body on: mass, first moment, inertia about the origin.
    pub(crate) comp_mass: f64,
    pub(crate) comp_first: Vector3<f64>,
    pub(crate) comp_inertia: Matrix3<f64>,
    // Body-Jacobian scratch for dH/dq.
    pub(crate) jac_v: Vector3<f64>,
    pub(crate) jac_w: Vector3<f64>,
    pub(crate) djac_v: Vector3<f64>,
    pub(crate) djac_w: Vector3<f64>,
}

/// Scratch space: nothing here is a result.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    pub(crate) dynamics: Vec<BodyDynamics>,
    /// The Cholesky factor of H (lower triangle) from the last forward dynamics.
    pub(crate) chol: DMatrix<f64>,
    pub(crate) rhs: DVector<f64>,
    pub(crate) sum: DVector<f64>,
    pub(crate) diff: DVector<f64>,
    pub(crate) zeros: DVector<f64>,
    pub(crate) tensor: crate::tensor_scratch::TensorScratch,
}

/// Results of the last algorithm calls, and scratch space.
#[derive(Clone, Debug)]
pub struct Data {
    pub(crate) n: usize,
    pub(crate) bodies: Vec<BodyKinematics>,
    pub(crate) tau: DVector<f64>,
    pub(crate) h: DMatrix<f64>,
    pub(crate) g: DVector<f64>,
    pub(crate) c: DMatrix<f64>,
    pub(crate) dh_dq: Vec<DMatrix<f64>>,
    pub(crate) ddq: DVector<f64>,
    /// The last regressor, n x 10 n_tree (ten parameters per body).
    pub(crate) regressor: DMatrix<f64>,
    pub(crate) scratch: Scratch,
    /// For a model with mimic joints, the algorithms' memory over every moving joint; the
    /// results above are over the coordinates, projected from it.
    pub(crate) tree: Option<Box<crate::mimic::TreeData>>,
}

impl Data {
    /// Memory for the algorithms on `model` (or any model with as many joints and mimic
    /// joints).
    pub fn new(model: &Model) -> Self {
        let (n, n_tree) = (model.dof(), model.tree_joints().len());
        let mut data = Self::of_size(n, n_tree);
        if model.has_mimic() {
            data.tree = Some(Box::new(crate::mimic::TreeData::new(n_tree, n)));
        }
        data
    }

    /// Memory for `n` coordinates of a tree of `n_tree` bodies, without the tree's own.
    pub(crate) fn of_size(n: usize, n_tree: usize) -> Self {
        let body = BodyKinematics {
            world_from_body_rot: Matrix3::identity(),
            world_from_body_pos: Vector3::zeros(),
            world_axis: Vector3::zeros(),
            world_com: Vector3::zeros(),
            world_inertia_com: Matrix3::zeros(),
        };
        Self {
            n,
            bodies: vec![body; n],
            tau: DVector::zeros(n),
            h: DMatrix::zeros(n, n),
            g: DVector::zeros(n),
            c: DMatrix::zeros(n, n),
            dh_dq: vec![DMatrix::zeros(n, n); n],
            ddq: DVector::zeros(n),
            regressor: DMatrix::zeros(n, crate::regressor::PARAMETERS_PER_BODY * n_tree),
            scratch: Scratch {
                dynamics: vec![BodyDynamics::default(); n],
                chol: DMatrix::zeros(n, n),
                rhs: DVector::zeros(n),
                sum: DVector::zeros(n),
                diff: DVector::zeros(n),
                zeros: DVector::zeros(n),
                tensor: crate::tensor_scratch::TensorScratch::new(n),
            },
            tree: None,
        }
    }

    /// The number of coordinates this data was made for.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Every body's kinematics at the last kinematics pass (any algorithm runs one), one per
    /// moving joint ([`Model::tree_joints`]), mimic joints included.
    pub fn bodies(&self) -> &[BodyKinematics] {
        match &self.tree {
            Some(tree) => &tree.data.bodies,
            None => &self.bodies,
        }
    }

    /// Joint torques from the last `rnea`, `bias` or `coriolis_product`.
    pub fn tau(&self) -> &[f64] {
        self.tau.as_slice()
    }

    /// The joint-space inertia matrix H from the last `crba` or `forward_dynamics` (both
    /// triangles filled).
    pub fn h(&self) -> &DMatrix<f64> {
        &self.h
    }

    /// Gravity torques g from the last `gravity`.
    pub fn g(&self) -> &[f64] {
        self.g.as_slice()
    }

    /// C(q, dq) from the last `coriolis_matrix`.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// dH/dq_k, k = 0..n, from the last `inertia_derivatives` or `coriolis_matrix`.
    pub fn dh_dq(&self) -> &[DMatrix<f64>] {
        &self.dh_dq
    }

    /// Joint accelerations from the last `forward_dynamics`.
    pub fn ddq(&self) -> &[f64] {
        self.ddq.as_slice()
    }
}

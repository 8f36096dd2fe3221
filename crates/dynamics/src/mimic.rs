//! Mimic joints (URDF `<mimic>`): a joint whose position is a fixed affine function of another
//! joint's, q_k = m_k q_c(k) + o_k. Such a joint is no coordinate of its own: the model's
//! coordinates are the other moving joints, in topological order, and the tree's positions,
//! rates and accelerations are
//!
//! q_tree = G q + o, dq_tree = G dq, ddq_tree = G ddq,
//!
//! with G (n_tree x n) holding m_k in row k, column c(k). The equations of motion over the
//! coordinates follow by the principle of virtual work (every joint's effort does work
//! tau_k dq_k = tau_k m_k dq_c): tau = G^T tau_tree, so that
//!
//! H = G^T H_tree G, C(q, dq) = G^T C_tree(q_tree, G dq) G, g = G^T g_tree, D = G^T D_tree G,
//!
//! and dH/dq_c = sum over k with c(k) = c of m_k G^T (dH_tree/dq_k) G. Every algorithm runs on
//! the tree at the expanded state, in a second [`Data`] held by the coordinates' one, and its
//! result is projected; so each algorithm is written once, for the tree. This is Pinocchio's
//! model of mimic joints (`buildModelFromUrdf(path, mimic=True)`, Pinocchio 3.4 and later);
//! the coupling is ideal: the mechanism that enforces it (a linkage, a tendon, a gear) is
//! rigid, massless and frictionless beyond what the URDF gives its links and joints.
//!
//! Because every row of G has one entry, G^T D_tree G is diagonal: a coordinate's damping is
//! its joint's plus m_k^2 times each follower's (armature likewise).
//!
//! A mimic joint may follow another mimic joint (the chain is followed to the coordinate, its
//! multipliers multiplied and offsets carried); a cycle, a joint mimicking itself or a joint
//! that is not a moving joint of the model is an error.

use nalgebra::{DMatrix, DVector};

use crate::data::Data;
use crate::error::ModelError;
use crate::model::Joint;
use crate::physical_range::{MAX_POSITION, within};

/// How a joint follows another: its position is `multiplier q_leader + offset` (rad or m), its
/// rate and acceleration `multiplier` times the leader's (URDF `<mimic joint multiplier
/// offset>`, whose defaults are 1 and 0).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Mimic {
    /// The index of the joint followed, among every moving joint ([`crate::Model::tree_joints`]).
    pub leader: usize,
    /// The ratio of this joint's motion to the leader's (rad/rad, m/m, m/rad or rad/m).
    pub multiplier: f64,
    /// This joint's position when the leader is at zero (rad or m).
    pub offset: f64,
}

/// The coordinates of a model with mimic joints and the map from them to every joint.
#[derive(Clone, Debug)]
pub(crate) struct Coupling {
    /// For every moving joint: the coordinate it follows (its own for a coordinate's joint).
    pub(crate) coordinate: Vec<usize>,
    /// For every moving joint: its multiplier (1 for a coordinate's joint).
    pub(crate) multiplier: Vec<f64>,
    /// For every moving joint: its offset (0 for a coordinate's joint).
    pub(crate) offset: Vec<f64>,
    /// For every coordinate: the index of its joint among every moving joint.
    pub(crate) leaders: Vec<usize>,
    /// The coordinates' joints, with the followers' damping and armature reduced onto them.
    pub(crate) joints: Vec<Joint>,
}

impl Coupling {
    /// The coupling of `joints` (topological order), `None` when no joint mimics another.
    pub(crate) fn of(joints: &[Joint], origin: &str) -> Result<Option<Self>, ModelError> {
        if joints.iter().all(|j| j.mimic.is_none()) {
            return Ok(None);
        }
        let bad = |joint: &Joint, value: String, expected: String| ModelError::BadJointValue {
            origin: origin.to_string(),
            joint: joint.name.clone(),
            field: "mimic",
            value,
            expected,
        };
        for joint in joints {
            if let Some(m) = &joint.mimic {
                let leader_ok = m.leader < joints.len() && joints[m.leader].name != joint.name;
                if !leader_ok {
                    return Err(bad(
                        joint,
                        format!("joint index {}", m.leader),
                        "another moving joint of the model".into(),
                    ));
                }
                if !within(m.multiplier, MAX_POSITION) || !within(m.offset, MAX_POSITION) {
                    return Err(bad(
                        joint,
                        format!("multiplier {:e}, offset {:e}", m.multiplier, m.offset),
                        format!("finite numbers of magnitude at most {MAX_POSITION:e}"),
                    ));
                }
            }
        }
        // Follow each joint's chain of leaders to a joint that mimics none.
        let n = joints.len();
        let mut root = vec![0usize; n];
        let mut multiplier = vec![1.0; n];
        let mut offset = vec![0.0; n];
        for k in 0..n {
            let (mut at, mut m, mut o) = (k, 1.0, 0.0);
            let mut steps = 0;
            while let Some(mimic) = &joints[at].mimic {
                // q_at = mimic.m q_leader + mimic.o, so q_k = m q_at + o becomes
                // (m mimic.m) q_leader + (m mimic.o + o).
                o += m * mimic.offset;
                m *= mimic.multiplier;
                at = mimic.leader;
                steps += 1;
                if steps > n {
                    let cycle: Vec<&str> =
                        std::iter::successors(Some(k), |&j| joints[j].mimic.map(|m| m.leader))
                            .take(n + 1)
                            .map(|j| joints[j].name.as_str())
                            .collect();
                    return Err(bad(
                        &joints[k],
                        format!("a cycle {}", cycle.join(" -> ")),
                        "a chain of mimic joints that ends at a joint that mimics none".into(),
                    ));
                }
            }
            root[k] = at;
            multiplier[k] = m;
            offset[k] = o;
        }
        let leaders: Vec<usize> = (0..n).filter(|&k| joints[k].mimic.is_none()).collect();
        let mut index_of = vec![usize::MAX; n];
        for (c, &k) in leaders.iter().enumerate() {
            index_of[k] = c;
        }
        let coordinate = root.iter().map(|&r| index_of[r]).collect();
        let mut coupling = Self {
            coordinate,
            multiplier,
            offset,
            leaders,
            joints: Vec::new(),
        };
        coupling.reduce_joints(joints);
        Ok(Some(coupling))
    }

    /// Rebuilds the coordinates' joints from every joint's current damping and armature. A
    /// coordinate's range and rated speed are those that keep every follower inside its own
    /// too (the intersection of the leader's with each follower's mapped back through
    /// q = (q_k - o_k) / m_k); where that intersection is empty the leader's own are kept. Its
    /// effort is its own joint's (the actuator that drives the coupling).
    pub(crate) fn reduce_joints(&mut self, joints: &[Joint]) {
        let mut reduced: Vec<Joint> = self.leaders.iter().map(|&k| joints[k].clone()).collect();
        for r in &mut reduced {
            r.damping = 0.0;
            r.armature = 0.0;
        }
        let mut range: Vec<(f64, f64, f64)> = reduced
            .iter()
            .map(|r| (r.limits.lower, r.limits.upper, r.limits.velocity))
            .collect();
        for (k, joint) in joints.iter().enumerate() {
            let (c, m, o) = (self.coordinate[k], self.multiplier[k], self.offset[k]);
            reduced[c].damping += m * m * joint.damping;
            reduced[c].armature += m * m * joint.armature;
            if joint.mimic.is_some() && m != 0.0 {
                let l = &joint.limits;
                let (a, b) = ((l.lower - o) / m, (l.upper - o) / m);
                let (lo, hi) = if m > 0.0 { (a, b) } else { (b, a) };
                let r = &mut range[c];
                // A NaN (an unlimited side: inf - inf) constrains nothing.
                r.0 = if lo > r.0 { lo } else { r.0 };
                r.1 = if hi < r.1 { hi } else { r.1 };
                r.2 = r.2.min(l.velocity / m.abs());
            }
        }
        for (r, (lo, hi, v)) in reduced.iter_mut().zip(range) {
            if lo <= hi {
                r.limits.lower = lo;
                r.limits.upper = hi;
            }
            r.limits.velocity = v;
        }
        self.joints = reduced;
    }

    /// `out` (every joint) = G `q` + o.
    pub(crate) fn expand_positions(&self, q: &[f64], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.multiplier[k] * q[self.coordinate[k]] + self.offset[k];
        }
    }

    /// `out` (every joint) = G `rate`: rates and accelerations.
    pub(crate) fn expand_rates(&self, rate: &[f64], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.multiplier[k] * rate[self.coordinate[k]];
        }
    }

    /// `out` (the coordinates) = G^T `tree`: efforts.
    pub(crate) fn project(&self, tree: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (k, t) in tree.iter().enumerate() {
            out[self.coordinate[k]] += self.multiplier[k] * t;
        }
    }

    /// `out` = G^T `tree` G, `tree` n_tree x n_tree.
    pub(crate) fn project_matrix(&self, tree: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        out.fill(0.0);
        for j in 0..tree.ncols() {
            let (cj, mj) = (self.coordinate[j], self.multiplier[j]);
            for i in 0..tree.nrows() {
                out[(self.coordinate[i], cj)] += self.multiplier[i] * mj * tree[(i, j)];
            }
        }
    }

    /// `out` = G^T `tree`, `tree` n_tree x p (the regressor's rows).
    pub(crate) fn project_rows(&self, tree: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        out.fill(0.0);
        for j in 0..tree.ncols() {
            for i in 0..tree.nrows() {
                out[(self.coordinate[i], j)] += self.multiplier[i] * tree[(i, j)];
            }
        }
    }

    /// `out[c]` = dH/dq_c = sum over k following c of m_k G^T (dH_tree/dq_k) G.
    pub(crate) fn project_derivatives(
        &self,
        tree: &[DMatrix<f64>],
        scratch: &mut DMatrix<f64>,
        out: &mut [DMatrix<f64>],
    ) {
        for o in out.iter_mut() {
            o.fill(0.0);
        }
        for (k, dh) in tree.iter().enumerate() {
            self.project_matrix(dh, scratch);
            out[self.coordinate[k]] += scratch.scale(self.multiplier[k]);
        }
    }
}

/// The tree's memory of a model with mimic joints: the algorithms' [`Data`] over every moving
/// joint, and the state expanded to every joint.
#[derive(Clone, Debug)]
pub(crate) struct TreeData {
    pub(crate) data: Data,
    pub(crate) q: DVector<f64>,
    pub(crate) dq: DVector<f64>,
    pub(crate) ddq: DVector<f64>,
    /// A fourth rate (Slotine and Li's reference rate).
    pub(crate) rate: DVector<f64>,
    /// n x n scratch for the projections.
    pub(crate) square: DMatrix<f64>,
}

impl TreeData {
    pub(crate) fn new(n_tree: usize, n: usize) -> Self {
        Self {
            data: Data::of_size(n_tree, n_tree),
            q: DVector::zeros(n_tree),
            dq: DVector::zeros(n_tree),
            ddq: DVector::zeros(n_tree),
            rate: DVector::zeros(n_tree),
            square: DMatrix::zeros(n, n),
        }
    }
}

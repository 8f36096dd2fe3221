//! Locking joints: the reduced model in which named joints are fixed at given positions, as
//! Pinocchio's `buildReducedModel` makes it. A locked joint's body is merged into its parent's
//! (inertia by the parallel-axis theorem, its links and shapes carried over), the joints below
//! it hang from that parent with their placements composed through the locked joint, and its
//! damping and armature disappear with it. The reduced model's dynamics equal the full model's
//! restricted to the free joints with the locked ones held.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::error::ModelError;
use crate::model::{Joint, JointKind, LinkFrame, Model};
use crate::warning::ModelWarning;

/// The motion of joint `joint` at position `q`, in the joint frame.
fn joint_motion(joint: &Joint, q: f64) -> Isometry3<f64> {
    match joint.kind {
        JointKind::Revolute => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&joint.axis, q),
        ),
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(joint.axis.into_inner() * q),
            UnitQuaternion::identity(),
        ),
    }
}

impl Model {
    /// The model with the joints named in `lock` turned into fixed joints at the given
    /// positions (rad or m); the joints that mimic a locked joint are locked where it puts them.
    /// Errors name an unknown joint, a mimic joint (lock the joint it follows), a position
    /// outside the joint's range, or a lock of every joint (no joint left).
    pub fn locked<S: AsRef<str>>(&self, lock: &[(S, f64)]) -> Result<Model, ModelError> {
        let origin = self.origin().to_string();
        let tree = self.tree_joints();
        let mut position: Vec<Option<f64>> = vec![None; tree.len()];
        // Locks of mimic joints, checked once their leaders' locks place them.
        let mut follower_locks: Vec<(usize, f64)> = Vec::new();
        for (i, (name, value)) in lock.iter().enumerate() {
            let name = name.as_ref();
            if let Some((_, first)) = lock[..i].iter().find(|(n, _)| n.as_ref() == name) {
                return Err(ModelError::LockedTwice {
                    origin,
                    joint: name.to_string(),
                    first: *first,
                    second: *value,
                });
            }
            let Some(k) = tree.iter().position(|j| j.name == name) else {
                return Err(ModelError::UnknownJoint {
                    origin,
                    joint: name.to_string(),
                    known: self.joints().iter().map(|j| j.name.clone()).collect(),
                });
            };
            let joint = &tree[k];
            if joint.mimic.is_some() {
                follower_locks.push((k, *value));
                continue;
            }
            let limits = &joint.limits;
            let in_range = value.is_finite()
                && (!limits.lower.is_finite() || *value >= limits.lower)
                && (!limits.upper.is_finite() || *value <= limits.upper);
            if !in_range {
                return Err(ModelError::BadLockPosition {
                    origin,
                    joint: name.to_string(),
                    value: *value,
                    lower: limits.lower,
                    upper: limits.upper,
                    unit: joint.kind.position_unit(),
                });
            }
            position[k] = Some(*value);
        }
        // A follower of a locked coordinate is locked where the coordinate puts it.
        let coordinates = self.tree_coordinates();
        for (k, &(c, m, o)) in coordinates.iter().enumerate() {
            if let Some(q) = position[self.tree_index(c)] {
                position[k] = Some(m * q + o);
            }
        }
        // A mimic joint named in `lock` too is accepted where its leader's lock puts it (a
        // file that locks both fingers of a gripper at one opening), and is an error otherwise.
        for (k, value) in follower_locks {
            let placed = position[k];
            let agrees = placed.is_some_and(|p| (p - value).abs() <= 1e-12 * value.abs().max(1.0));
            if !agrees {
                let (c, _, _) = coordinates[k];
                return Err(ModelError::LockedMimic {
                    origin,
                    joint: tree[k].name.clone(),
                    leader: self.joints()[c].name.clone(),
                    value,
                    placed,
                });
            }
        }
        let mut new_index: Vec<Option<usize>> = vec![None; tree.len()];
        // Where every old body ends up: the new body (None = base) and the old body's frame in
        // the new body's frame.
        let mut place: Vec<(Option<usize>, Isometry3<f64>)> = Vec::with_capacity(tree.len());
        let mut joints: Vec<Joint> = Vec::new();
        let mut merged: Vec<(Option<usize>, crate::RigidBodyInertia)> = Vec::new();
        for (k, joint) in tree.iter().enumerate() {
            let (new_parent, new_from_parent) = match joint.parent {
                None => (None, Isometry3::identity()),
                Some(p) => place[p],
            };
            let new_from_joint = new_from_parent * joint.parent_from_joint;
            match position[k] {
                Some(q) => {
                    let new_from_body = new_from_joint * joint_motion(joint, q);
                    merged.push((new_parent, joint.inertia.transformed(&new_from_body)));
                    place.push((new_parent, new_from_body));
                }
                None => {
                    let mut kept = joint.clone();
                    kept.parent = new_parent;
                    kept.parent_from_joint = new_from_joint;
                    // A kept follower's leader is kept (a locked leader locks its followers);
                    // leaders come before or after their followers, so indices are remapped
                    // once every joint has its new one.
                    new_index[k] = Some(joints.len());
                    place.push((Some(joints.len()), Isometry3::identity()));
                    joints.push(kept);
                }
            }
        }
        if joints.is_empty() {
            return Err(ModelError::LockedAll {
                origin,
                locked: lock.len(),
            });
        }
        for joint in &mut joints {
            if let Some(mimic) = &mut joint.mimic {
                match new_index[mimic.leader] {
                    Some(leader) => mimic.leader = leader,
                    None => unreachable!("a follower of a locked joint is locked"),
                }
            }
        }
        // A locked body's mass joins the body it is now fixed to (on the base it leaves the
        // dynamics, as any link fixed to the base does).
        for (body, inertia) in merged {
            if let Some(b) = body {
                joints[b].inertia = joints[b].inertia.combined(&inertia);
            }
        }
        let links = self
            .links()
            .iter()
            .map(|link| match link.body {
                None => link.clone(),
                Some(b) => LinkFrame {
                    name: link.name.clone(),
                    body: place[b].0,
                    body_from_link: place[b].1 * link.body_from_link,
                },
            })
            .collect();
        // Model::new checks the result and recomputes the warnings of the joints left; the
        // loader's own (balanced inertias) stay.
        let mut model = Model::new(
            self.name(),
            origin,
            self.base_link(),
            joints,
            links,
            self.shapes().to_vec(),
            self.world_gravity(),
        )?;
        for w in self.warnings() {
            if !matches!(w, ModelWarning::EmptyRange { .. }) {
                model.add_warning(w.clone());
            }
        }
        Ok(model)
    }
}

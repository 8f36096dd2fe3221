//! The dynamics against truths that do not come from the algorithms under test: closed-form
//! pendulum dynamics, Jacobians from finite differences of forward kinematics, finite
//! differences of the potential energy and of H, and energy conservation.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{Rng, crs_a465, test_models};
use dynamics::{Data, Model};
use nalgebra::{DMatrix, Matrix3, Vector3};

fn random_state(rng: &mut Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        rng.vector(n, -2.0, 2.0),
        rng.vector(n, -3.0, 3.0),
        rng.vector(n, -10.0, 10.0),
    )
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, &b| a.max(b.abs()))
}

/// A rod about y at its top: COM 0.4 m below the axis, mass 2 kg, I_yy about COM 0.05.
fn pendulum_urdf() -> String {
    r#"<robot name="pendulum">
      <link name="world_link"/>
      <joint name="pivot" type="revolute">
        <parent link="world_link"/><child link="rod"/>
        <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
        <limit lower="-3" upper="3" velocity="10" effort="10"/>
        <dynamics damping="0.3"/>
      </joint>
      <link name="rod"><inertial><origin xyz="0 0 -0.4"/><mass value="2"/>
        <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.001"/></inertial></link>
    </robot>"#
        .to_string()
}

#[test]
fn single_pendulum_matches_closed_form() {
    let urdf = pendulum_urdf();
    let urdf = urdf.as_str();
    let model = Model::from_urdf_str(urdf).unwrap();
    let mut data = Data::new(&model);
    let (m, l, i, g) = (2.0, 0.4, 0.05, 9.81);
    for &q in &[-1.3, 0.0, 0.7, 2.5] {
        let h = model.crba(&mut data, &[q]).unwrap()[(0, 0)];
        assert!((h - (i + m * l * l)).abs() < 1e-14);
        // Rotating about +y by q moves the COM (0,0,-l) to (-l sin q, 0, -l cos q): the
        // gravity torque about +y is m g l sin q.
        let gq = model.gravity(&mut data, &[q]).unwrap()[0];
        assert!((gq - m * g * l * q.sin()).abs() < 1e-12, "g({q}) = {gq}");
        let ddq = model
            .forward_dynamics(&mut data, &[q], &[1.5], &[0.8])
            .unwrap()[0];
        let expected = (0.8 - 0.3 * 1.5 - m * g * l * q.sin()) / (i + m * l * l);
        assert!((ddq - expected).abs() < 1e-12);
    }
}

fn com_and_rot(data: &Data) -> (Vec<Vector3<f64>>, Vec<Matrix3<f64>>) {
    (
        data.bodies().iter().map(|b| b.world_com).collect(),
        data.bodies()
            .iter()
            .map(|b| b.world_from_body_rot)
            .collect(),
    )
}

/// H from its definition, sum_b m_b Jv^T Jv + Jw^T I_b Jw, with the Jacobians taken by central
/// differences of the forward kinematics (COM positions and body rotations).
fn h_from_fk_differences(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let n = model.dof();
    let mut data = Data::new(model);
    let eps = 1e-6;
    let mut h = DMatrix::zeros(n, n);
    model.forward_kinematics(&mut data, q).unwrap();
    let rot0: Vec<Matrix3<f64>> = data
        .bodies()
        .iter()
        .map(|b| b.world_from_body_rot)
        .collect();
    let mut jv = vec![vec![Vector3::zeros(); n]; n];
    let mut jw = vec![vec![Vector3::zeros(); n]; n];
    for k in 0..n {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[k] += eps;
        qm[k] -= eps;
        model.forward_kinematics(&mut data, &qp).unwrap();
        let (cp, rp) = com_and_rot(&data);
        model.forward_kinematics(&mut data, &qm).unwrap();
        let (cm, rm) = com_and_rot(&data);
        for b in 0..n {
            jv[b][k] = (cp[b] - cm[b]) / (2.0 * eps);
            // dR/dq R^T = [w]x.
            let w = (rp[b] - rm[b]) / (2.0 * eps) * rot0[b].transpose();
            jw[b][k] = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        }
    }
    for b in 0..n {
        let joint = &model.joints()[b];
        let i_world = rot0[b] * joint.inertia.inertia_com * rot0[b].transpose();
        for i in 0..n {
            for j in 0..n {
                h[(i, j)] += joint.inertia.mass * jv[b][i].dot(&jv[b][j])
                    + jw[b][i].dot(&(i_world * jw[b][j]));
            }
        }
    }
    h
}

/// A state inside the model's ranges (continuous joints anywhere in -3..3 rad), with random
/// rates.
fn state_in_range(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.dof();
    let q = common::q_in_range(model, rng, (-3.0, 3.0));
    (q, rng.vector(n, -3.0, 3.0), rng.vector(n, -10.0, 10.0))
}

#[test]
fn crba_matches_jacobian_definition_and_is_spd() {
    for (name, model) in test_models() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(1);
        for _ in 0..30 {
            let (q, _, _) = state_in_range(&model, &mut rng);
            let h = model.crba(&mut data, &q).unwrap().clone();
            let reference = h_from_fk_differences(&model, &q);
            assert!(
                max_abs(&(&h - &reference)) < 1e-8,
                "{name}: H {h} vs {reference}"
            );
            assert!(max_abs(&(&h - h.transpose())) < 1e-15);
            let eig = h.clone().symmetric_eigenvalues();
            assert!(eig.min() > 0.0, "{name}: H not positive definite at {q:?}");
        }
    }
}

#[test]
fn rnea_equals_h_ddq_plus_c_dq_plus_g() {
    for (name, model) in test_models() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(2);
        for _ in 0..30 {
            let (q, dq, ddq) = state_in_range(&model, &mut rng);
            let tau = model.rnea(&mut data, &q, &dq, &ddq).unwrap().to_vec();
            let h = model.crba(&mut data, &q).unwrap().clone();
            let c = model.coriolis_matrix(&mut data, &q, &dq).unwrap().clone();
            let g = model.gravity(&mut data, &q).unwrap().to_vec();
            let rhs = &h * nalgebra::DVector::from_column_slice(&ddq)
                + &c * nalgebra::DVector::from_column_slice(&dq)
                + nalgebra::DVector::from_column_slice(&g);
            for i in 0..n {
                assert!(
                    (tau[i] - rhs[i]).abs() < 1e-10 * (1.0 + tau[i].abs()),
                    "{name}: {tau:?} vs {rhs}"
                );
            }
        }
    }
}

#[test]
fn gravity_is_gradient_of_potential_energy() {
    for (name, model) in test_models() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(3);
        let eps = 1e-6;
        for _ in 0..20 {
            let (q, _, _) = state_in_range(&model, &mut rng);
            let g = model.gravity(&mut data, &q).unwrap().to_vec();
            for k in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += eps;
                qm[k] -= eps;
                let dv = (model.potential_energy(&mut data, &qp).unwrap()
                    - model.potential_energy(&mut data, &qm).unwrap())
                    / (2.0 * eps);
                assert!(
                    (g[k] - dv).abs() < 1e-6 * (1.0 + dv.abs()),
                    "{name}: g[{k}] = {} vs dV/dq = {dv}",
                    g[k]
                );
            }
        }
    }
}

#[test]
fn inertia_derivatives_match_finite_differences() {
    for (name, model) in test_models() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(4);
        let eps = 1e-6;
        for _ in 0..10 {
            let (q, _, _) = state_in_range(&model, &mut rng);
            let dh = model.inertia_derivatives(&mut data, &q).unwrap().to_vec();
            for k in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += eps;
                qm[k] -= eps;
                let hp = model.crba(&mut data, &qp).unwrap().clone();
                let hm = model.crba(&mut data, &qm).unwrap().clone();
                let fd = (hp - hm) / (2.0 * eps);
                assert!(
                    max_abs(&(&dh[k] - &fd)) < 1e-8,
                    "{name}: dH/dq{k}: {} vs {fd}",
                    dh[k]
                );
            }
        }
    }
}

#[test]
fn hdot_minus_2c_is_skew_symmetric() {
    for (name, model) in test_models() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(5);
        let eps = 1e-6;
        for _ in 0..20 {
            let (q, dq, _) = state_in_range(&model, &mut rng);
            let qp: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a + eps * b).collect();
            let qm: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a - eps * b).collect();
            let hp = model.crba(&mut data, &qp).unwrap().clone();
            let hm = model.crba(&mut data, &qm).unwrap().clone();
            let hdot = (hp - hm) / (2.0 * eps);
            let c = model.coriolis_matrix(&mut data, &q, &dq).unwrap().clone();
            let skew = &hdot - 2.0 * &c;
            assert!(
                max_abs(&(&skew + skew.transpose())) < 1e-7,
                "{name}: N + N^T = {}",
                &skew + skew.transpose()
            );
            // And C dq is the RNEA's velocity product.
            let cdq = &c * nalgebra::DVector::from_column_slice(&dq);
            let bias = model.bias(&mut data, &q, &dq).unwrap().to_vec();
            let g = model.gravity(&mut data, &q).unwrap().to_vec();
            for i in 0..n {
                assert!((cdq[i] - (bias[i] - g[i])).abs() < 1e-10 * (1.0 + cdq[i].abs()));
            }
            // C(q, x) y by polarisation equals the matrix C(q, x) times y.
            let x = rng.vector(n, -2.0, 2.0);
            let y = rng.vector(n, -2.0, 2.0);
            let cx = model.coriolis_matrix(&mut data, &q, &x).unwrap().clone();
            let cxy = &cx * nalgebra::DVector::from_column_slice(&y);
            let product = model.coriolis_product(&mut data, &q, &x, &y).unwrap();
            for i in 0..n {
                assert!((cxy[i] - product[i]).abs() < 1e-10 * (1.0 + cxy[i].abs()));
            }
        }
    }
}

/// Energy balance: forward dynamics with no torque and no friction conserves
/// kinetic + potential energy (RK4 over 1 s at 0.1 ms: drift far below the energy swing).
#[test]
fn free_motion_conserves_energy() {
    for (name, mut model) in test_models() {
        let n = model.dof();
        model.set_damping(&vec![0.0; n]).unwrap();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(7);
        let (mut q, mut dq, _) = state_in_range(&model, &mut rng);
        dq.iter_mut().for_each(|v| *v *= 0.3);
        let zero = vec![0.0; n];
        let energy = |model: &Model, data: &mut Data, q: &[f64], dq: &[f64]| {
            model.kinetic_energy(data, q, dq).unwrap() + model.potential_energy(data, q).unwrap()
        };
        let e0 = energy(&model, &mut data, &q, &dq);
        let (mut lo, mut hi) = (e0, e0);
        let h = 1e-4;
        let mut accel = |q: &[f64], dq: &[f64]| {
            model
                .forward_dynamics(&mut data, q, dq, &zero)
                .unwrap()
                .to_vec()
        };
        let mut kinetic_swing: f64 = 0.0;
        for _ in 0..10_000 {
            let k1v = dq.clone();
            let k1a = accel(&q, &dq);
            let mid = |x: &[f64], d: &[f64], s: f64| -> Vec<f64> {
                x.iter().zip(d).map(|(a, b)| a + s * b).collect()
            };
            let k2v = mid(&dq, &k1a, h / 2.0);
            let k2a = accel(&mid(&q, &k1v, h / 2.0), &k2v);
            let k3v = mid(&dq, &k2a, h / 2.0);
            let k3a = accel(&mid(&q, &k2v, h / 2.0), &k3v);
            let k4v = mid(&dq, &k3a, h);
            let k4a = accel(&mid(&q, &k3v, h), &k4v);
            for i in 0..n {
                q[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
                dq[i] += h / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
            }
            let e = energy(&model, &mut Data::new(&model), &q, &dq);
            let kinetic = model
                .kinetic_energy(&mut Data::new(&model), &q, &dq)
                .unwrap();
            kinetic_swing = kinetic_swing.max(kinetic);
            lo = lo.min(e);
            hi = hi.max(e);
        }
        assert!(kinetic_swing > 0.1, "{name}: the test moved nothing");
        assert!(
            hi - lo < 1e-6 * kinetic_swing,
            "{name}: energy drifted by {} J over a kinetic swing of {kinetic_swing} J",
            hi - lo
        );
    }
}

/// A model with joints locked is the full model with those joints held: H, g and the RNEA of
/// the reduced model equal the full model's rows and columns of the free joints at the same
/// positions, with the locked joints' rates zero.
#[test]
fn locked_model_equals_the_full_model_with_joints_held() {
    let cases: [(&str, &[(&str, f64)]); 3] = [
        ("crs_a465", &[("shoulder", 0.4)]),
        (
            "seven_joint_arm",
            &[("j3", 0.7), ("j4", 0.12), ("j7", -0.5)],
        ),
        (
            "branching_tree",
            &[("lift", 0.25), ("left_pitch", -0.6), ("head_yaw", 0.3)],
        ),
    ];
    let models = test_models();
    for (name, lock) in cases {
        let full = &models.iter().find(|(n, _)| *n == name).unwrap().1;
        let reduced = full.locked(lock).unwrap();
        let locked_index: Vec<usize> = lock
            .iter()
            .map(|(j, _)| full.joints().iter().position(|x| x.name == *j).unwrap())
            .collect();
        let free: Vec<usize> = (0..full.dof())
            .filter(|k| !locked_index.contains(k))
            .collect();
        assert_eq!(reduced.dof(), free.len());
        let names: Vec<&str> = reduced.joints().iter().map(|j| j.name.as_str()).collect();
        let expected: Vec<&str> = free
            .iter()
            .map(|&k| full.joints()[k].name.as_str())
            .collect();
        assert_eq!(names, expected);
        let mut rng = Rng::new(8);
        let (mut df, mut dr) = (Data::new(full), Data::new(&reduced));
        for _ in 0..10 {
            let (qr, dqr, ddqr) = state_in_range(&reduced, &mut rng);
            let mut q = vec![0.0; full.dof()];
            let mut dq = vec![0.0; full.dof()];
            let mut ddq = vec![0.0; full.dof()];
            for (slot, &k) in free.iter().enumerate() {
                q[k] = qr[slot];
                dq[k] = dqr[slot];
                ddq[k] = ddqr[slot];
            }
            for ((_, v), &k) in lock.iter().zip(&locked_index) {
                q[k] = *v;
            }
            let h = full.crba(&mut df, &q).unwrap().clone();
            let hr = reduced.crba(&mut dr, &qr).unwrap().clone();
            let tau = full.rnea(&mut df, &q, &dq, &ddq).unwrap().to_vec();
            let taur = reduced.rnea(&mut dr, &qr, &dqr, &ddqr).unwrap().to_vec();
            for (a, &i) in free.iter().enumerate() {
                assert!(
                    (tau[i] - taur[a]).abs() < 1e-10 * (1.0 + tau[i].abs()),
                    "{name}"
                );
                for (b, &j) in free.iter().enumerate() {
                    assert!(
                        (h[(i, j)] - hr[(a, b)]).abs() < 1e-12,
                        "{name}: H {h} vs {hr}"
                    );
                }
            }
            // The links are where the full model puts them.
            full.forward_kinematics(&mut df, &q).unwrap();
            reduced.forward_kinematics(&mut dr, &qr).unwrap();
            let lf = full.world_from_links(&df).unwrap();
            let lr = reduced.world_from_links(&dr).unwrap();
            for (a, b) in lf.iter().zip(&lr) {
                assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
                assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
            }
        }
    }
}

#[test]
fn lock_errors_name_the_joint_and_the_range() {
    let model = crs_a465();
    let e = model.locked(&[("wrist", 0.0)]).unwrap_err();
    assert!(
        e.to_string().contains("`wrist`") && e.to_string().contains("elbow"),
        "{e}"
    );
    let e = model.locked(&[("elbow", 3.0)]).unwrap_err();
    assert!(e.to_string().contains("at 3 rad"), "{e}");
    let e = model.locked(&[("elbow", f64::NAN)]).unwrap_err();
    assert!(e.to_string().contains("NaN"), "{e}");
    let e = model
        .locked(&[("waist", 0.0), ("shoulder", 0.0), ("elbow", 0.0)])
        .unwrap_err();
    assert!(e.to_string().contains("no moving joint"), "{e}");
}

/// Joints are numbered depth first, each link's children in the order of their joints'
/// names, fixed joints included (urdfdom's, hence Pinocchio's, order: the torso's children are
/// `left_yaw`, `neck_mount` (fixed, carrying the head) and `right_yaw`, written in the file as
/// left, right, head).
#[test]
fn trees_are_numbered_depth_first_with_their_parents() {
    let (_, tree) = test_models().into_iter().nth(2).unwrap();
    let names: Vec<&str> = tree.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "lift",
            "left_yaw",
            "left_pitch",
            "left_elbow",
            "head_yaw",
            "right_yaw",
            "right_roll",
            "right_slide"
        ]
    );
    let parents: Vec<Option<usize>> = tree.joints().iter().map(|j| j.parent).collect();
    assert_eq!(
        parents,
        [
            None,
            Some(0),
            Some(1),
            Some(2),
            Some(0),
            Some(0),
            Some(5),
            Some(6)
        ]
    );
    assert!(!tree.is_chain());
    assert_eq!(tree.support(7), &[0, 5, 6, 7]);
    // The two arms do not couple in H.
    let mut data = Data::new(&tree);
    let h = tree.crba(&mut data, &[0.1; 8]).unwrap();
    assert_eq!(h[(2, 6)], 0.0);
    assert_ne!(h[(0, 6)], 0.0);
}

#[test]
fn armature_adds_to_the_diagonal() {
    let mut model = crs_a465();
    let q = [0.3, -0.4, 0.9];
    let h0 = model.crba(&mut Data::new(&model), &q).unwrap().clone();
    model.set_armature(&[0.1, 0.2, 0.3]).unwrap();
    let h1 = model.crba(&mut Data::new(&model), &q).unwrap().clone();
    let diff = h1 - h0;
    assert!(
        max_abs(
            &(diff - DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.1, 0.2, 0.3])))
        ) < 1e-15
    );
    assert!(model.set_armature(&[0.1, -1.0, 0.0]).is_err());
    assert!(model.set_armature(&[0.1]).is_err());
}

/// The model is the one source of truth: a `Data` made before a change of the model's damping,
/// armature or gravity computes with the changed values (the friction in forward dynamics,
/// H's diagonal, g), exactly as a fresh `Data` does.
#[test]
fn model_changes_after_data_new_are_honoured() {
    let mut model = crs_a465();
    let mut stale = Data::new(&model);
    let (q, dq, tau) = ([0.3, -0.4, 0.9], [0.5, -0.2, 0.7], [1.0, -2.0, 0.5]);
    model.set_armature(&[0.1, 0.2, 0.3]).unwrap();
    model.set_damping(&[2.0, 3.0, 4.0]).unwrap();
    model
        .set_gravity(nalgebra::Vector3::new(0.0, 0.0, -1.62))
        .unwrap();
    let mut fresh = Data::new(&model);
    let a = model
        .forward_dynamics(&mut stale, &q, &dq, &tau)
        .unwrap()
        .to_vec();
    let b = model
        .forward_dynamics(&mut fresh, &q, &dq, &tau)
        .unwrap()
        .to_vec();
    assert_eq!(a, b);
    // And the change did something: armature on H's diagonal, friction D dq, lunar gravity.
    let h = model.crba(&mut stale, &q).unwrap().clone();
    let mut plain = crs_a465();
    let h_plain = plain.crba(&mut Data::new(&plain), &q).unwrap().clone();
    assert!(((h[(2, 2)] - h_plain[(2, 2)]) - 0.3).abs() < 1e-15);
    let g = model.gravity(&mut stale, &q).unwrap().to_vec();
    let g_plain = plain.gravity(&mut Data::new(&plain), &q).unwrap().to_vec();
    for i in 0..3 {
        assert!(
            (g[i] - g_plain[i] * 1.62 / 9.81).abs() < 1e-12,
            "{g:?} {g_plain:?}"
        );
    }
    plain.set_damping(&[2.0, 3.0, 4.0]).unwrap();
    assert!(plain.set_damping(&[2.0, -3.0, 4.0]).is_err());
    assert!(
        plain
            .set_gravity(nalgebra::Vector3::new(0.0, f64::NAN, 0.0))
            .is_err()
    );
}

/// A `Data` made for a model of another size is an error naming both sizes, never a panic.
#[test]
fn data_of_another_size_is_an_error() {
    let model = crs_a465();
    let pendulum = Model::from_urdf_str(&pendulum_urdf()).unwrap();
    let mut small = Data::new(&pendulum);
    let err = model.crba(&mut small, &[0.0; 3]).unwrap_err();
    assert!(
        err.to_string()
            .contains("the Data has 1 joints, but the model has 3"),
        "{err}"
    );
    assert!(model.forward_kinematics(&mut small, &[0.0; 3]).is_err());
    assert!(model.world_from_links(&small).is_err());
}

#[test]
fn dimension_errors_are_reported() {
    let model = crs_a465();
    let mut data = Data::new(&model);
    let err = model
        .rnea(&mut data, &[0.0; 2], &[0.0; 3], &[0.0; 3])
        .unwrap_err();
    assert!(err.to_string().contains("q has 2 entries"), "{err}");
}

#[test]
fn six_axis_arm_loads_and_satisfies_the_identities() {
    // The full 6-axis A465: the bundled URDF with its three wrist joints unlocked.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/crs_a465/crs_a465.urdf"
    ))
    .unwrap();
    let limit = r#"<limit lower="-3" upper="3" velocity="3" effort="10"/>"#;
    let text = text
        .replace(
            r#"<joint name="wrist_roll_locked" type="fixed">"#,
            &format!(r#"<joint name="wrist_roll" type="revolute"><axis xyz="0 0 1"/>{limit}"#),
        )
        .replace(
            r#"<joint name="wrist_pitch_locked" type="fixed">"#,
            &format!(r#"<joint name="wrist_pitch" type="revolute"><axis xyz="0 -1 0"/>{limit}"#),
        )
        .replace(
            r#"<joint name="tool_roll_locked" type="fixed">"#,
            &format!(r#"<joint name="tool_roll" type="revolute"><axis xyz="0 0 1"/>{limit}"#),
        );
    let model = Model::from_urdf_str(&text).unwrap();
    assert_eq!(model.dof(), 6);
    let mut data = Data::new(&model);
    let mut rng = Rng::new(6);
    for _ in 0..20 {
        let (q, dq, ddq) = random_state(&mut rng, 6);
        let h = model.crba(&mut data, &q).unwrap().clone();
        assert!(max_abs(&(&h - h_from_fk_differences(&model, &q))) < 1e-8);
        assert!(h.clone().symmetric_eigenvalues().min() > 0.0);
        let tau = model.rnea(&mut data, &q, &dq, &ddq).unwrap().to_vec();
        let c = model.coriolis_matrix(&mut data, &q, &dq).unwrap().clone();
        let g = model.gravity(&mut data, &q).unwrap().to_vec();
        let rhs = &h * nalgebra::DVector::from_column_slice(&ddq)
            + &c * nalgebra::DVector::from_column_slice(&dq)
            + nalgebra::DVector::from_column_slice(&g);
        for i in 0..6 {
            assert!((tau[i] - rhs[i]).abs() < 1e-10 * (1.0 + tau[i].abs()));
        }
    }
}

/// On a humanoid-sized tree (31 joints in five branches, where the general path solves by the
/// sparse tree factorisation) the forward dynamics invert the RNEA: RNEA(q, dq, ddq) + D dq =
/// tau at random states, and H ddq = tau - D dq - (C dq + g) with H from the CRBA.
#[test]
fn forward_dynamics_of_a_humanoid_tree_inverts_the_rnea() {
    let model = Model::from_urdf_str(&common::robots::humanoid()).unwrap();
    assert_eq!(model.dof(), 31);
    assert!(!model.is_chain());
    let n = model.dof();
    let mut data = Data::new(&model);
    let mut rng = Rng::new(31);
    let damping = model.damping();
    for _ in 0..20 {
        let (q, dq, tau) = random_state(&mut rng, n);
        let ddq = model
            .forward_dynamics(&mut data, &q, &dq, &tau)
            .unwrap()
            .to_vec();
        let back = model.rnea(&mut data, &q, &dq, &ddq).unwrap().to_vec();
        let scale = tau.iter().fold(1.0_f64, |m, t| m.max(t.abs()));
        for i in 0..n {
            let residual = back[i] + damping[i] * dq[i] - tau[i];
            assert!(residual.abs() < 1e-10 * scale, "joint {i}: {residual}");
        }
    }
}

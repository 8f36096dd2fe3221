//! Mimic joints: the model over the independent coordinates against the same URDF without its
//! `<mimic>` elements (every joint free), evaluated at the expanded state and projected by hand
//! with a G written down from the URDF's numbers here, not from the code under test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::Rng;
use dynamics::{Data, Kernel, Model, ModelError};
use nalgebra::{DMatrix, DVector};

/// An arm of two revolute joints carrying a gripper: a prismatic finger `f1`, a second finger
/// `f2` that mimics it (multiplier -1, offset 0.01 m), a revolute `knuckle` that mimics `f1`
/// (20 rad/m, offset 0.1 rad), and `tip` that mimics `knuckle` (multiplier -0.5): a chain of
/// mimics and a branch whose joints follow a joint in another branch.
fn gripper_urdf(mimic: bool) -> String {
    let m = |leader: &str, multiplier: f64, offset: f64| {
        if mimic {
            format!(r#"<mimic joint="{leader}" multiplier="{multiplier}" offset="{offset}"/>"#)
        } else {
            String::new()
        }
    };
    let link = |name: &str, mass: f64, z: f64| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="0.01 0.005 {z}"/><mass value="{mass}"/>
            <inertia ixx="{a}" iyy="{b}" izz="{c}" ixy="{d}" ixz="{e}" iyz="{f}"/></inertial></link>"#,
            a = 0.01 * mass,
            b = 0.012 * mass,
            c = 0.008 * mass,
            d = 0.0001 * mass,
            e = -0.0002 * mass,
            f = 0.00005 * mass
        )
    };
    format!(
        r#"<robot name="gripper_arm">
  <link name="base"/>
  {l1}{l2}{palm}{f1}{f2}{k}{t}
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="50" velocity="2"/>
    <dynamics damping="0.3"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0.05 0.4" rpy="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="30" velocity="2"/>
    <dynamics damping="0.2"/></joint>
  <joint name="wrist_fixed" type="fixed"><parent link="fore"/><child link="palm"/><origin xyz="0 0 0.3"/></joint>
  <joint name="f1" type="prismatic"><parent link="palm"/><child link="finger1"/>
    <origin xyz="0 0.02 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <dynamics damping="0.5"/></joint>
  <joint name="f2" type="prismatic"><parent link="palm"/><child link="finger2"/>
    <origin xyz="0 -0.02 0.05"/><axis xyz="0 1 0"/><limit lower="-0.04" upper="0.01" effort="20" velocity="0.2"/>
    <dynamics damping="0.4"/>{m2}</joint>
  <joint name="knuckle" type="revolute"><parent link="palm"/><child link="knuckle_link"/>
    <origin xyz="0.03 0 0.05" rpy="0 0.3 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="0.7" effort="5" velocity="2"/>
    <dynamics damping="0.1"/>{mk}</joint>
  <joint name="tip" type="revolute"><parent link="knuckle_link"/><child link="tip_link"/>
    <origin xyz="0 0 0.04"/><axis xyz="0.6 0 0.8"/><limit lower="-1" upper="1" effort="5" velocity="2"/>
    <dynamics damping="0.05"/>{mt}</joint>
</robot>"#,
        l1 = link("upper", 3.0, 0.2),
        l2 = link("fore", 2.0, 0.15),
        palm = link("palm", 0.6, 0.02),
        f1 = link("finger1", 0.1, 0.02),
        f2 = link("finger2", 0.12, 0.02),
        k = link("knuckle_link", 0.05, 0.02),
        t = link("tip_link", 0.03, 0.01),
        m2 = m("f1", -1.0, 0.01),
        mk = m("f1", 20.0, 0.1),
        mt = m("knuckle", -0.5, 0.0),
    )
}

/// The tree's joints in this project's order (depth first, children by joint name):
/// shoulder, elbow, f1, f2, knuckle, tip; the coordinates are shoulder, elbow, f1.
/// Row k of G and o: joint k = G[k] q + o[k], written from the URDF above.
fn coupling() -> (DMatrix<f64>, DVector<f64>) {
    let mut g = DMatrix::zeros(6, 3);
    g[(0, 0)] = 1.0;
    g[(1, 1)] = 1.0;
    g[(2, 2)] = 1.0;
    g[(3, 2)] = -1.0;
    g[(4, 2)] = 20.0;
    g[(5, 2)] = -0.5 * 20.0;
    let o = DVector::from_vec(vec![0.0, 0.0, 0.0, 0.01, 0.1, -0.5 * 0.1]);
    (g, o)
}

fn models() -> (Model, Model) {
    let coupled = Model::from_urdf_str(&gripper_urdf(true)).unwrap();
    let free = Model::from_urdf_str(&gripper_urdf(false)).unwrap();
    (coupled, free)
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-12)
}

fn col(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v)
}

#[test]
fn the_coordinates_are_the_joints_that_mimic_none() {
    let (coupled, free) = models();
    let names = |m: &Model| {
        m.joints()
            .iter()
            .map(|j| j.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&coupled), ["shoulder", "elbow", "f1"]);
    assert_eq!(
        names(&free),
        ["shoulder", "elbow", "f1", "f2", "knuckle", "tip"]
    );
    assert_eq!(coupled.dof(), 3);
    assert_eq!(coupled.tree_joints().len(), 6);
    assert!(coupled.has_mimic() && !free.has_mimic());
    let (g, o) = coupling();
    for (k, (c, m, off)) in coupled.tree_coordinates().into_iter().enumerate() {
        assert_eq!(g[(k, c)], m, "joint {k}");
        assert!((off - o[k]).abs() < 1e-15, "joint {k}: offset {off}");
    }
    // The reduced damping is G^T D G: diagonal, each follower's damping times m^2.
    let d_free = DMatrix::from_diagonal(&DVector::from_vec(free.damping()));
    let d_reduced = g.transpose() * d_free * &g;
    for (c, d) in coupled.damping().iter().enumerate() {
        assert!((d - d_reduced[(c, c)]).abs() < 1e-12, "coordinate {c}: {d}");
    }
    // The coordinate's range keeps every follower in its own: the knuckle's upper 0.7 rad is
    // f1 = (0.7 - 0.1) / 20 = 0.03 m; its rated 2 rad/s is 0.1 m/s of f1.
    let f1 = &coupled.joints()[2].limits;
    assert_eq!(f1.lower, 0.0);
    assert!((f1.upper - 0.03).abs() < 1e-15, "{}", f1.upper);
    assert!((f1.velocity - 0.1).abs() < 1e-15, "{}", f1.velocity);
    assert_eq!(free.joints()[2].limits.upper, 0.04);
    // No fixed-size kernel models the coupling: the general path runs it.
    assert!(Kernel::of(&coupled).is_none());
}

#[test]
fn dynamics_equal_the_free_tree_projected_by_hand() {
    let (coupled, free) = models();
    let (g, o) = coupling();
    let gt = g.transpose();
    let mut dc = Data::new(&coupled);
    let mut df = Data::new(&free);
    let mut rng = Rng::new(31);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let q = DVector::from_vec(vec![
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(0.0, 0.04),
        ]);
        let dq = DVector::from_vec(rng.vector(3, -1.5, 1.5));
        let ddq = DVector::from_vec(rng.vector(3, -3.0, 3.0));
        let qt = &g * &q + &o;
        let dqt = &g * &dq;
        let ddqt = &g * &ddq;
        let (q, dq, ddq) = (q.as_slice(), dq.as_slice(), ddq.as_slice());
        let (qt, dqt, ddqt) = (qt.as_slice(), dqt.as_slice(), ddqt.as_slice());
        // The knuckle's multiplier of 20 makes H's condition number large: the accelerations
        // are checked through H, so that they differ by rounding times that number.
        let mut check = |what: &str, ours: DMatrix<f64>, truth: DMatrix<f64>| {
            let e = rel(&ours, &truth);
            let tolerance = if what == "forward dynamics" {
                1e-10
            } else {
                1e-12
            };
            assert!(e < tolerance, "{what}: relative difference {e:e}");
            worst = worst.max(e);
        };
        let tau = col(free.rnea(&mut df, qt, dqt, ddqt).unwrap());
        check(
            "rnea",
            col(coupled.rnea(&mut dc, q, dq, ddq).unwrap()),
            &gt * &tau,
        );
        let h = free.crba(&mut df, qt).unwrap().clone();
        check(
            "H",
            coupled.crba(&mut dc, q).unwrap().clone(),
            &gt * &h * &g,
        );
        let grav = col(free.gravity(&mut df, qt).unwrap());
        check("g", col(coupled.gravity(&mut dc, q).unwrap()), &gt * &grav);
        let bias = col(free.bias(&mut df, qt, dqt).unwrap());
        check(
            "bias",
            col(coupled.bias(&mut dc, q, dq).unwrap()),
            &gt * &bias,
        );
        let c = free.coriolis_matrix(&mut df, qt, dqt).unwrap().clone();
        check(
            "C",
            coupled.coriolis_matrix(&mut dc, q, dq).unwrap().clone(),
            &gt * &c * &g,
        );
        let x = rng.vector(3, -1.0, 1.0);
        let y = rng.vector(3, -1.0, 1.0);
        let (xt, yt) = (&g * col(&x), &g * col(&y));
        let cxy = col(free
            .coriolis_product(&mut df, qt, xt.as_slice(), yt.as_slice())
            .unwrap());
        check(
            "C(q, x) y",
            col(coupled.coriolis_product(&mut dc, q, &x, &y).unwrap()),
            &gt * &cxy,
        );
        // Y_r pi = G^T Y pi over the same ten parameters per body.
        let pi = free.inertial_parameters();
        assert_eq!(coupled.inertial_parameters(), pi);
        let y_free = free.regressor(&mut df, qt, dqt, ddqt).unwrap().clone();
        check(
            "regressor",
            coupled.regressor(&mut dc, q, dq, ddq).unwrap().clone(),
            &gt * &y_free,
        );
        let dq_r = rng.vector(3, -1.0, 1.0);
        let ddq_r = rng.vector(3, -1.0, 1.0);
        let (dq_rt, ddq_rt) = (&g * col(&dq_r), &g * col(&ddq_r));
        let sl_free = free
            .slotine_li_regressor(&mut df, qt, dqt, dq_rt.as_slice(), ddq_rt.as_slice())
            .unwrap()
            .clone();
        check(
            "Slotine-Li regressor",
            coupled
                .slotine_li_regressor(&mut dc, q, dq, &dq_r, &ddq_r)
                .unwrap()
                .clone(),
            &gt * &sl_free,
        );
        // Forward dynamics: the coupled accelerations, expanded, need the tree's efforts
        // G^T (tau_tree + D dq_tree) = applied efforts.
        let applied = rng.vector(3, -5.0, 5.0);
        let acc = coupled
            .forward_dynamics(&mut dc, q, dq, &applied)
            .unwrap()
            .to_vec();
        let acct = &g * col(&acc);
        let needed = col(free.rnea(&mut df, qt, dqt, acct.as_slice()).unwrap());
        let friction = col(&free
            .damping()
            .iter()
            .zip(dqt)
            .map(|(d, v)| d * v)
            .collect::<Vec<_>>());
        check("forward dynamics", &gt * (needed + friction), col(&applied));
        // Energies and kinematics are the tree's at the expanded state.
        let ke = coupled.kinetic_energy(&mut dc, q, dq).unwrap();
        let ke_free = free.kinetic_energy(&mut df, qt, dqt).unwrap();
        assert!((ke - ke_free).abs() <= 1e-12 * ke_free.abs().max(1.0));
        let pe = coupled.potential_energy(&mut dc, q).unwrap();
        let pe_free = free.potential_energy(&mut df, qt).unwrap();
        assert!((pe - pe_free).abs() <= 1e-12 * pe_free.abs().max(1.0));
        coupled.forward_kinematics(&mut dc, q).unwrap();
        free.forward_kinematics(&mut df, qt).unwrap();
        for (a, b) in coupled
            .world_from_links(&dc)
            .unwrap()
            .iter()
            .zip(free.world_from_links(&df).unwrap())
        {
            assert!((a.to_homogeneous() - b.to_homogeneous()).amax() < 1e-14);
        }
        assert_eq!(dc.bodies().len(), 6);
    }
    eprintln!("largest relative difference: {worst:e}");
}

#[test]
fn inertia_derivatives_match_finite_differences_of_the_reduced_h() {
    let (coupled, _) = models();
    let mut data = Data::new(&coupled);
    let q = [0.4, -0.7, 0.015];
    let dh = coupled.inertia_derivatives(&mut data, &q).unwrap().to_vec();
    let step = 1e-6;
    let scale = coupled.crba(&mut data, &q).unwrap().amax();
    for (c, dh_c) in dh.iter().enumerate() {
        let mut plus = q;
        let mut minus = q;
        plus[c] += step;
        minus[c] -= step;
        let hp = coupled.crba(&mut data, &plus).unwrap().clone();
        let hm = coupled.crba(&mut data, &minus).unwrap().clone();
        let fd = (hp - hm) / (2.0 * step);
        // Relative to H (dH/dq_0 is zero: the shoulder turns about gravity's axis).
        let e = (dh_c - &fd).amax() / scale;
        assert!(e < 1e-7, "dH/dq_{c}: difference {e:e} of H's largest entry");
    }
}

#[test]
fn locking_a_coordinate_locks_its_followers() {
    let (coupled, free) = models();
    let (g, o) = coupling();
    let q_f1 = 0.02;
    let locked = coupled.locked(&[("f1", q_f1)]).unwrap();
    assert!(!locked.has_mimic());
    assert_eq!(locked.dof(), 2);
    let held: Vec<(String, f64)> = ["f1", "f2", "knuckle", "tip"]
        .iter()
        .enumerate()
        .map(|(i, name)| (name.to_string(), g[(i + 2, 2)] * q_f1 + o[i + 2]))
        .collect();
    let reference = free.locked(&held).unwrap();
    let (mut a, mut b) = (Data::new(&locked), Data::new(&reference));
    let (q, dq) = ([0.3, -0.4], [0.5, 0.2]);
    let ha = locked.crba(&mut a, &q).unwrap().clone();
    let hb = reference.crba(&mut b, &q).unwrap().clone();
    assert!(rel(&ha, &hb) < 1e-13);
    let ba = col(locked.bias(&mut a, &q, &dq).unwrap());
    let bb = col(reference.bias(&mut b, &q, &dq).unwrap());
    assert!(rel(&ba, &bb) < 1e-13);
    // Locking the arm keeps the gripper's coupling, its leaders renumbered.
    let hand = coupled
        .locked(&[("shoulder", 0.1), ("elbow", 0.2)])
        .unwrap();
    assert!(hand.has_mimic());
    assert_eq!(hand.dof(), 1);
    assert_eq!(hand.tree_joints().len(), 4);
    let mut d = Data::new(&hand);
    let h = hand.crba(&mut d, &[0.01]).unwrap()[(0, 0)];
    assert!(h > 0.0);
}

#[test]
fn a_mimic_joint_is_locked_through_its_leader() {
    let (coupled, _) = models();
    for lock in [vec![("f2", 0.0)], vec![("f1", 0.02), ("f2", 0.0)]] {
        let err = coupled.locked(&lock).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, ModelError::LockedMimic { .. }), "{text}");
        assert!(text.contains("`f2`") && text.contains("`f1`"), "{text}");
    }
    // Where the leader's lock puts it (f2 = -f1 + 0.01), naming it too is the same model.
    let both = coupled.locked(&[("f1", 0.02), ("f2", -0.01)]).unwrap();
    let one = coupled.locked(&[("f1", 0.02)]).unwrap();
    let (mut a, mut b) = (Data::new(&both), Data::new(&one));
    let q = [0.3, -0.4];
    assert_eq!(
        both.crba(&mut a, &q).unwrap(),
        one.crba(&mut b, &q).unwrap()
    );
}

#[test]
fn bad_mimics_are_errors_that_name_the_joint() {
    let two = |m1: &str, m2: &str| {
        format!(
            r#"<robot name="r"><link name="base"/>
            <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
            <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
            <link name="c"/>
            <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
              <limit lower="-1" upper="1" effort="1" velocity="1"/>{m1}</joint>
            <joint name="jb" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
              <limit lower="-1" upper="1" effort="1" velocity="1"/>{m2}</joint>
            <joint name="jc" type="fixed"><parent link="b"/><child link="c"/></joint>
            </robot>"#
        )
    };
    let cases = [
        (
            two(r#"<mimic joint="jb"/>"#, r#"<mimic joint="ja"/>"#),
            "cycle",
        ),
        (
            two("", r#"<mimic joint="nowhere"/>"#),
            "no joint of the URDF",
        ),
        (two("", r#"<mimic joint="jc"/>"#), "a fixed joint"),
        (two("", r#"<mimic joint="jb"/>"#), "another moving joint"),
        (
            two("", r#"<mimic joint="ja" multiplier="1e300"/>"#),
            "multiplier",
        ),
    ];
    for (urdf, expected) in cases {
        let err = Model::from_urdf_str(&urdf).unwrap_err().to_string();
        assert!(err.contains(expected), "expected `{expected}` in: {err}");
        assert!(err.contains("mimic"), "{err}");
    }
    // A follower with defaults: multiplier 1, offset 0.
    let ok = Model::from_urdf_str(&two("", r#"<mimic joint="ja"/>"#)).unwrap();
    assert_eq!(ok.tree_coordinates(), vec![(0, 1.0, 0.0), (0, 1.0, 0.0)]);
}

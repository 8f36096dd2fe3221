//! Loading the bundled URDF (against the spec's figures) and every bad-URDF error.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::crs_a465;
use dynamics::{BoundsSearch, Model, ModelError};
use std::sync::atomic::AtomicBool;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn bundled_urdf_is_the_spec_model() {
    let model = crs_a465();
    assert_eq!(model.dof(), 3);
    let names: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["waist", "shoulder", "elbow"]);
    // The lumped forearm of docs/model.md, in the elbow frame.
    let forearm = &model.joints()[2].inertia;
    assert!(rel(forearm.mass, 3.43187) < 1e-5);
    assert!(rel(forearm.com.z, 0.176243) < 1e-5);
    assert!(forearm.com.x.abs() < 1e-12 && forearm.com.y.abs() < 1e-12);
    let i = forearm.inertia_com;
    assert!(rel(i[(0, 0)], 0.0507599) < 1e-4, "{i}");
    assert!(rel(i[(1, 1)], 0.0507607) < 1e-4, "{i}");
    assert!(rel(i[(2, 2)], 0.00549808) < 1e-4, "{i}");
    // Axes z, y, -y; damping 0.5; limits.
    let axes: Vec<[f64; 3]> = model
        .joints()
        .iter()
        .map(|j| [j.axis.x, j.axis.y, j.axis.z])
        .collect();
    assert_eq!(axes, [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]);
    assert_eq!(model.damping(), vec![0.5; 3]);
    assert!(rel(model.joints()[1].limits.effort, 66.08) < 1e-12);
    assert!(rel(model.joints()[2].limits.upper, 110f64.to_radians()) < 1e-12);
    assert!(rel(model.joints()[0].limits.acceleration, 12.566) < 1e-12);
    // Shoulder 0.33 m above the base, elbow 0.305 m above it, wrist centre 0.33 m above that.
    let mut data = dynamics::Data::new(&model);
    model.forward_kinematics(&mut data, &[0.0; 3]).unwrap();
    let links = model.world_from_links(&data).unwrap();
    let z = |name: &str| links[model.link_index(name).unwrap()].translation.vector.z;
    assert!((z("upper_arm") - 0.33).abs() < 1e-12);
    assert!((z("forearm") - 0.635).abs() < 1e-12);
    assert!((z("wrist_pitch") - 0.965).abs() < 1e-12);
    assert!((z("tcp") - 1.041).abs() < 1e-12);
}

#[test]
fn bounds_match_the_spec_figures() {
    let b = crs_a465()
        .bounds(&BoundsSearch::default(), &AtomicBool::new(false))
        .unwrap()
        .unwrap();
    assert!(rel(b.lambda_h, 0.0307) < 0.01, "lambda_h = {}", b.lambda_h);
    assert!(
        rel(b.lambda_big_h, 1.113) < 0.01,
        "lambda_H = {}",
        b.lambda_big_h
    );
    assert!(rel(b.k_g, 21.5) < 0.01, "k_g = {}", b.k_g);
    assert!(b.k_c > 0.0 && b.k_c.is_finite());
    // The 3-joint arm is searched on the full 25 x 25 grid (the waist is skipped: its axis is
    // vertical) plus the refinement.
    assert_eq!(b.skipped, ["waist"]);
    assert!(b.held.is_empty());
    assert!(
        b.states > 625 && b.states < 625 + 4 * 2 * 30 * 4 + 1,
        "{}",
        b.states
    );
}

/// max over unit x of ||C(q, x)|| by brute force over a dense Fibonacci sphere of directions.
fn coriolis_norm_dense(model: &Model, data: &mut dynamics::Data, q: &[f64]) -> f64 {
    let count = 20_000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut best: f64 = 0.0;
    for i in 0..count {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
        let r = (1.0 - z * z).sqrt();
        let x = [
            r * (golden * i as f64).cos(),
            r * (golden * i as f64).sin(),
            z,
        ];
        let c = model.coriolis_matrix(data, q, &x).unwrap();
        best = best.max(c.clone().singular_values().max());
    }
    best
}

/// k_c's inner maximum (over the direction x) against brute force on the 3-joint arm: never
/// above the dense maximum, and within the dense sampling's resolution of it.
#[test]
fn coriolis_norm_is_the_maximum_over_directions() {
    let model = crs_a465();
    let mut data = dynamics::Data::new(&model);
    for q in [
        [0.0, 0.3, -0.5],
        [0.4, -1.2, 1.5],
        [1.0, 0.7, 0.1],
        [0.0, 1.9, -1.9],
    ] {
        let fast = model.coriolis_norm(&mut data, &q).unwrap();
        let dense = coriolis_norm_dense(&model, &mut data, &q);
        assert!(
            fast >= dense * (1.0 - 1e-9),
            "q = {q:?}: {fast} < dense {dense}"
        );
        assert!(
            fast <= dense * (1.0 + 1e-3),
            "q = {q:?}: {fast} > dense {dense}"
        );
    }
}

fn min_max_eig_and_gravity(model: &Model, q: &[f64]) -> (f64, f64, f64) {
    let mut data = dynamics::Data::new(model);
    let e = model
        .crba(&mut data, q)
        .unwrap()
        .clone()
        .symmetric_eigenvalues();
    let g = model.gravity(&mut data, q).unwrap();
    (
        e.min(),
        e.max(),
        g.iter().map(|v| v * v).sum::<f64>().sqrt(),
    )
}

/// An interrupt stops the search before its next state (`None`); an unset flag lets it run to
/// its end, with the same figures each time.
#[test]
fn an_interrupt_stops_the_bounds_search() {
    let model = crs_a465();
    let search = BoundsSearch::default();
    let plain = model
        .bounds(&search, &AtomicBool::new(false))
        .unwrap()
        .unwrap();
    let unset = model
        .bounds(&search, &AtomicBool::new(false))
        .unwrap()
        .unwrap();
    assert_eq!(format!("{plain:?}"), format!("{unset:?}"));
    assert!(
        model
            .bounds(&search, &AtomicBool::new(true))
            .unwrap()
            .is_none()
    );
}

/// On a 7-joint arm and a branching tree the search stays within its budget, and no random
/// state inside the ranges beats its estimates by more than a few per cent (they are estimates
/// from inside; a random state that beat them by much would mean the search missed a region).
#[test]
fn bounds_of_large_models_stay_in_budget_and_are_not_beaten() {
    for (name, model) in common::test_models().into_iter().skip(1) {
        let search = BoundsSearch::default();
        let b = model
            .bounds(&search, &AtomicBool::new(false))
            .unwrap()
            .unwrap();
        let refine_cap = search.refine_states;
        assert!(
            b.states <= search.samples + refine_cap,
            "{name}: {} states",
            b.states
        );
        assert!(
            0.0 < b.lambda_h && b.lambda_h < b.lambda_big_h,
            "{name}: {b:?}"
        );
        let mut rng = common::Rng::new(11);
        let mut data = dynamics::Data::new(&model);
        for _ in 0..300 {
            let pi = std::f64::consts::PI;
            let q = common::q_in_range(&model, &mut rng, (-pi, pi));
            let (lo, hi, g) = min_max_eig_and_gravity(&model, &q);
            let kc = model.coriolis_norm(&mut data, &q).unwrap();
            assert!(
                lo >= b.lambda_h * 0.97,
                "{name}: lambda_min {lo} < {}",
                b.lambda_h
            );
            assert!(
                hi <= b.lambda_big_h * 1.03,
                "{name}: lambda_max {hi} > {}",
                b.lambda_big_h
            );
            assert!(g <= b.k_g * 1.03, "{name}: |g| {g} > {}", b.k_g);
            assert!(kc <= b.k_c * 1.03, "{name}: C norm {kc} > {}", b.k_c);
        }
    }
}

const GOOD_LINK: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn robot(body: &str) -> String {
    format!(r#"<robot name="r">{body}</robot>"#)
}

fn revolute(name: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
           <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>"#
    )
}

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{GOOD_LINK}</link>"#)
}

fn load(body: &str) -> Result<Model, ModelError> {
    Model::from_urdf_str(&robot(body))
}

#[test]
fn bad_urdfs_give_named_errors() {
    let base = r#"<link name="base"/>"#;
    // Floating and planar joints: a moving base is out of scope, and the error says so.
    for t in ["floating", "planar"] {
        let text = format!(
            r#"{base}{}<joint name="j" type="{t}"><parent link="base"/><child link="a"/></joint>"#,
            link("a")
        );
        let e = load(&text).unwrap_err();
        assert!(
            matches!(&e, ModelError::UnsupportedJoint { joint, joint_type, .. } if joint == "j" && joint_type == t),
            "{e}"
        );
        assert!(
            e.to_string()
                .contains("floating and planar bases are out of scope"),
            "{e}"
        );
    }
    // Moving link without an inertial.
    let massless = format!(r#"{base}<link name="a"/>{}"#, revolute("ja", "base", "a"));
    let e = load(&massless).unwrap_err();
    assert!(
        matches!(&e, ModelError::MissingInertial { joint, link, .. } if joint == "ja" && link == "a"),
        "{e}"
    );
    assert!(e.to_string().contains("`a`"));
    // Unknown link.
    let unknown = format!("{base}{}", revolute("ja", "base", "ghost"));
    assert!(
        matches!(load(&unknown).unwrap_err(), ModelError::UnknownLink { link, .. } if link == "ghost")
    );
    // Two roots.
    let two_roots = format!(
        "{base}{}{}{}",
        link("a"),
        link("loose"),
        revolute("ja", "base", "a")
    );
    assert!(
        matches!(load(&two_roots).unwrap_err(), ModelError::Root { roots, .. } if roots.len() == 2)
    );
    // No link at all (an empty `<robot>`, as example-robot-data's ur3.urdf is).
    let e = Model::from_urdf_str(&robot("")).unwrap_err();
    assert!(
        matches!(&e, ModelError::Root { roots, .. } if roots.is_empty()),
        "{e}"
    );
    assert!(e.to_string().contains("defines no link"), "{e}");
    // No moving joint.
    assert!(matches!(
        load(base).unwrap_err(),
        ModelError::NoJoints { .. }
    ));
    // Bad inertia (triangle inequality violated).
    let bad_inertia = format!(
        r#"{base}<link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>{}"#,
        revolute("ja", "base", "a")
    );
    assert!(
        matches!(load(&bad_inertia).unwrap_err(), ModelError::BadInertial { link, .. } if link == "a")
    );
    // Zero axis; inverted limits.
    let zero_axis = format!(
        r#"{base}{}<joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>"#,
        link("a")
    );
    assert!(matches!(
        load(&zero_axis).unwrap_err(),
        ModelError::BadJointValue { field: "axis", .. }
    ));
    let inverted = format!(
        r#"{base}{}<joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="1" upper="-1" velocity="1" effort="1"/></joint>"#,
        link("a")
    );
    assert!(matches!(
        load(&inverted).unwrap_err(),
        ModelError::BadJointValue { .. }
    ));
    // An empty range loads, with a warning that names the joint.
    let empty = format!(
        r#"{base}{}<joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="0" upper="0" velocity="1" effort="1"/></joint>"#,
        link("a")
    );
    let model = load(&empty).unwrap();
    assert_eq!(model.warnings().len(), 1);
    let w = model.warnings()[0].to_string();
    assert!(
        w.contains("`ja`") && w.contains("empty range [0, 0] rad"),
        "{w}"
    );
    // Not XML (the place named); XML that is no URDF; missing file.
    let e = Model::from_urdf_str("<robot name=\"r\">\n  <link name=\"a\">\n</robot>").unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::Xml {
                line: 3,
                column: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let e = Model::from_urdf_str("<robot name=\"r\">\n<link/></robot>").unwrap_err();
    assert!(
        matches!(&e, ModelError::UrdfDefect { line: 2, column: 1, what, .. } if what.contains("<link> has no `name`")),
        "{e:?}"
    );
    // What the locator has no rule for keeps urdf-rs's own message.
    let hinge = robot(&format!(
        "{}{}{}",
        link("base"),
        link("a"),
        revolute("ja", "base", "a").replace("revolute", "hinge")
    ));
    assert!(matches!(
        Model::from_urdf_str(&hinge).unwrap_err(),
        ModelError::Parse { .. }
    ));
    let e = Model::from_urdf_file("/nonexistent/arm.urdf").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/arm.urdf"), "{e}");
}

/// SDFormat's "no limit", +-1e16, which URDFs converted from SDF carry (`iris.urdf`'s rotors),
/// is no bound on that side: a revolute joint with both is the continuous joint, a prismatic
/// one keeps its finite side; a bound between the physical range (1e6) and that is an error.
#[test]
fn sdf_no_limit_bounds_are_no_bounds() {
    let with_range = |kind: &str, lower: &str, upper: &str| {
        load(&format!(
            "{}{}{}",
            link("base"),
            link("a"),
            revolute("ja", "base", "a")
                .replace("revolute", kind)
                .replace(
                    r#"lower="-1" upper="1""#,
                    &format!(r#"lower="{lower}" upper="{upper}""#)
                )
        ))
    };
    let rotor = with_range("revolute", "-1e16", "1e16").unwrap();
    let continuous = with_range("continuous", "-1", "1").unwrap();
    assert_eq!(
        format!("{:?}", rotor.joints()),
        format!("{:?}", continuous.joints())
    );
    assert!(!rotor.joints()[0].limits.has_finite_range());
    let slide = with_range("prismatic", "0", "1e16").unwrap();
    let limits = &slide.joints()[0].limits;
    assert_eq!((limits.lower, limits.upper), (0.0, f64::INFINITY));
    let e = with_range("revolute", "-1e10", "1").unwrap_err();
    assert!(
        matches!(&e, ModelError::BadJointValue { field, .. } if field.contains("limit")),
        "{e}"
    );
    assert!(with_range("revolute", "1e16", "-1e16").is_err());
}

#[test]
fn fixed_joints_merge_and_continuous_joints_load() {
    // A moving massless link with a massive fixed child is one body with the child's inertia.
    let text = format!(
        r#"<link name="base"/><link name="a"/>{}{}
           <joint name="fix" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0 0.5"/></joint>"#,
        link("b"),
        revolute("ja", "base", "a").replace("revolute", "continuous")
    );
    let model = load(&text).unwrap();
    assert_eq!(model.dof(), 1);
    assert!((model.joints()[0].inertia.mass - 1.0).abs() < 1e-15);
    assert!((model.joints()[0].inertia.com.z - 0.5).abs() < 1e-15);
    assert!(model.joints()[0].limits.upper.is_infinite());
}

/// Values whose products do not fit in f64 (which once made the bounds' eigen-solver hang or
/// panic) are refused when the URDF is read.
#[test]
fn an_overflowing_model_is_refused_at_load() {
    let text = robot(
        r#"<link name="base"/><link name="a"><inertial><origin xyz="1e100 0 0"/><mass value="1e150"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
           <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>"#,
    );
    let e = Model::from_urdf_str(&text).unwrap_err();
    assert!(e.to_string().contains("mass = 1e150 kg"), "{e}");
}

/// The bundled URDF's text.
fn crs_a465_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/crs_a465/crs_a465.urdf"
    ))
    .unwrap()
}

#[test]
fn deeply_nested_xml_is_an_error_not_a_stack_overflow() {
    // 30 000 nested elements overflowed the XML parser's stack (SIGABRT).
    let n = 30_000;
    let text = format!(
        "<robot name=\"r\"><link name=\"a\">{}{}</link></robot>",
        "<visual>".repeat(n),
        "</visual>".repeat(n)
    );
    match Model::from_urdf_str(&text) {
        Err(ModelError::TooDeep { depth, line, .. }) => assert_eq!((depth, line), (257, 1)),
        other => panic!("expected TooDeep, got {other:?}"),
    }
}

#[test]
fn a_huge_axis_is_normalised_without_overflow() {
    // |(1e200, 1e200, 0)|^2 overflows: the axis once normalised to zero and was refused.
    let text =
        crs_a465_text().replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"1e200 1e200 0\"/>", 1);
    assert!(text.contains("1e200"), "fixture");
    let model = Model::from_urdf_str(&text).unwrap();
    let a = model.joints()[0].axis;
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (a.x - h).abs() < 1e-15 && (a.y - h).abs() < 1e-15 && a.z == 0.0,
        "{a:?}"
    );
    // A vanishing axis has no direction: refused.
    let text = crs_a465_text().replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 1e-300\"/>", 1);
    assert!(
        Model::from_urdf_str(&text).is_err(),
        "an axis below 1e-9 is refused"
    );
}

#[test]
fn values_whose_products_overflow_are_refused_where_they_are_read() {
    // Each was accepted and led to NaN bounds, an endless eigen iteration or a negative
    // lambda_h; each is now an error naming the field, the value and the range.
    let text = crs_a465_text();
    let cases = [
        (
            "<mass value=\"4.9089\"/>",
            "<mass value=\"1e308\"/>",
            "mass = 1e308 kg",
        ),
        (
            "ixz=\"0\" iyy=\"0.065705\"",
            "ixz=\"-1e308\" iyy=\"0.065705\"",
            "ixz = -1e308",
        ),
        ("damping=\"0.5\"", "damping=\"1e308\"", "damping = 1e308"),
        (
            "<origin xyz=\"0 0 0.17\" rpy=\"0 0 0\"/>",
            "<origin xyz=\"1e308 1e308 1e308\" rpy=\"0 0 0\"/>",
            "at most 1e3 m",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(text.contains(from), "fixture: {from}");
        let e = Model::from_urdf_str(&text.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "{to}: {e}");
    }
}

/// A two-joint arm whose links' inertial blocks are given (the base's, then the two links').
fn two_link_arm(base_inertial: &str, a_inertial: &str) -> String {
    robot(&format!(
        r#"<link name="base">{base_inertial}</link>
           <link name="a">{a_inertial}</link>
           <link name="b"><inertial><origin xyz="0.3 0 0"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>
           <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
           <joint name="jb" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>"#
    ))
}

fn mass_matrix_and_gravity(model: &Model, q: &[f64]) -> (nalgebra::DMatrix<f64>, Vec<f64>) {
    let mut data = dynamics::Data::new(model);
    let h = model.crba(&mut data, q).unwrap().clone();
    let g = model.gravity(&mut data, q).unwrap().to_vec();
    (h, g)
}

/// A link fixed to the world never moves, so that its inertia is no part of the dynamics:
/// a placeholder no rigid body has (ANYmal's `base` gives the principal moments (3e-6, 0, 0))
/// loads, and the model is the same as with a physical one there.
#[test]
fn the_inertia_of_a_link_fixed_to_the_world_is_not_checked() {
    let a = r#"<inertial><origin xyz="0.25 0 0"/><mass value="3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>"#;
    let placeholder = r#"<inertial><mass value="5"/><inertia ixx="3e-6" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#;
    let physical = r#"<inertial><mass value="5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let with_placeholder = Model::from_urdf_str(&two_link_arm(placeholder, a)).unwrap();
    let with_physical = Model::from_urdf_str(&two_link_arm(physical, a)).unwrap();
    assert!(with_placeholder.warnings().is_empty());
    for q in [[0.0, 0.0], [0.7, -1.2], [-1.5, 0.4]] {
        assert_eq!(
            mass_matrix_and_gravity(&with_placeholder, &q),
            mass_matrix_and_gravity(&with_physical, &q)
        );
    }
    // A link fixed to the base by a fixed joint is fixed to the world too.
    let text = two_link_arm("", a).replace(
        "</robot>",
        &format!(
            r#"<link name="camera">{placeholder}</link><joint name="mount" type="fixed"><parent link="base"/><child link="camera"/></joint></robot>"#
        ),
    );
    assert!(Model::from_urdf_str(&text).is_ok());
    // The same placeholder on a moving link is an error that names the link.
    let e = Model::from_urdf_str(&two_link_arm("", placeholder)).unwrap_err();
    assert!(
        matches!(&e, ModelError::BadInertial { link, .. } if link == "a"),
        "{e}"
    );
}

/// A moving link's inertia that violates the triangle inequality (the Allegro hand's
/// `link_11.0` gives the principal moments (2.30, 3.49, 7.27) x 1e-6 kg m^2) is an error that
/// names the remedy; with `balance_inertia` it loads with every moment set to their mean, and
/// the model is the one whose URDF gives that isotropic inertia.
#[test]
fn an_unphysical_inertia_loads_balanced_on_request() {
    // Principal moments (0.01, 0.02, 0.06) about axes rotated by the inertial origin's rpy.
    let bad = r#"<inertial><origin xyz="0.25 0 0.05" rpy="0.3 -0.2 0.5"/><mass value="3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.06"/></inertial>"#;
    let text = two_link_arm("", bad);
    let e = Model::from_urdf_str(&text).unwrap_err();
    assert!(
        matches!(&e, ModelError::BadInertial { link, .. } if link == "a"),
        "{e}"
    );
    assert!(e.to_string().contains("balance_inertia"), "{e}");

    let options = dynamics::UrdfOptions {
        balance_inertia: true,
        ..Default::default()
    };
    let balanced = Model::from_urdf_str_with_options(&text, "arm.urdf", &options).unwrap();
    let [w] = balanced.warnings() else {
        panic!("one warning expected: {:?}", balanced.warnings());
    };
    let dynamics::ModelWarning::BalancedInertia {
        link,
        moments,
        mean,
        ..
    } = w
    else {
        panic!("{w}");
    };
    assert_eq!(link, "a");
    for (m, expected) in moments.iter().zip([0.01, 0.02, 0.06]) {
        assert!((m - expected).abs() < 1e-14, "{moments:?}");
    }
    assert!((mean - 0.03).abs() < 1e-14, "{mean}");
    assert!(w.to_string().contains("`a`"), "{w}");

    let isotropic = r#"<inertial><origin xyz="0.25 0 0.05"/><mass value="3"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>"#;
    let expected = Model::from_urdf_str(&two_link_arm("", isotropic)).unwrap();
    for q in [[0.0, 0.0], [0.7, -1.2], [-1.5, 0.4]] {
        let (h, g) = mass_matrix_and_gravity(&balanced, &q);
        let (h_ref, g_ref) = mass_matrix_and_gravity(&expected, &q);
        assert!((&h - &h_ref).abs().max() < 1e-13, "{h} {h_ref}");
        for (x, y) in g.iter().zip(&g_ref) {
            assert!((x - y).abs() < 1e-12, "{g:?} {g_ref:?}");
        }
    }
    // The warning survives locking a joint.
    let locked = balanced.locked(&[("jb", 0.3)]).unwrap();
    assert_eq!(locked.warnings(), balanced.warnings());

    // A negative principal moment is no rounding of a body: an error, balanced or not.
    let negative = r#"<inertial><mass value="3"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="-0.01"/></inertial>"#;
    let e = Model::from_urdf_str_with_options(&two_link_arm("", negative), "arm.urdf", &options)
        .unwrap_err();
    assert!(
        matches!(&e, ModelError::BadInertial { link, .. } if link == "a"),
        "{e}"
    );
    assert!(!e.to_string().contains("balance_inertia"), "{e}");
}

/// An exported zero inertia that carries rounding noise (iCub's head: a 1.34 kg point mass
/// whose only moment is ixz = 2.4e-35, principal moments (-2.4e-35, 0, 2.4e-35); its
/// `l_ankle_2` has ixx = iyy = -5.4e-20) is a point mass, not an unphysical body: the model is
/// the one with the zeros. A negative moment beyond m (1 um)^2 stays an error.
#[test]
fn rounding_noise_on_a_zero_inertia_is_a_point_mass() {
    let point = |ixz: &str| {
        format!(
            r#"<inertial><origin xyz="0.0185 -0.1108 6.78454e-18"/><mass value="1.33687"/><inertia ixx="0" ixy="0" ixz="{ixz}" iyy="0" iyz="0" izz="0"/></inertial>"#
        )
    };
    let noisy = Model::from_urdf_str(&two_link_arm("", &point("2.40741e-35"))).unwrap();
    let zero = Model::from_urdf_str(&two_link_arm("", &point("0"))).unwrap();
    for q in [[0.0, 0.0], [0.7, -1.2], [-1.5, 0.4]] {
        let (h, g) = mass_matrix_and_gravity(&noisy, &q);
        let (h_ref, g_ref) = mass_matrix_and_gravity(&zero, &q);
        assert!((&h - &h_ref).abs().max() < 1e-30, "{h} {h_ref}");
        assert_eq!(g, g_ref);
    }
    let diagonal = |ixx: &str| {
        point("0").replace(
            r#"ixx="0" ixy="0" ixz="0" iyy="0""#,
            &format!(r#"ixx="{ixx}" ixy="0" ixz="0" iyy="{ixx}""#),
        )
    };
    assert!(Model::from_urdf_str(&two_link_arm("", &diagonal("-5.42101e-20"))).is_ok());
    // m (1 um)^2 = 1.34e-12 kg m^2.
    let real = diagonal("-2e-12");
    assert!(matches!(
        Model::from_urdf_str(&two_link_arm("", &real)),
        Err(ModelError::BadInertial { .. })
    ));
}

/// A `<texture/>` without a `filename` (iCub's and Romeo's descriptions give every material
/// one; ROS's parser ignores it, urdf-rs refused the file with "missing field `filename`")
/// loads as if it were absent: the same joints, bodies and visual shapes; blanking it keeps
/// the lines, so that a broken tag after it is reported at its line in the file.
#[test]
fn a_texture_without_a_file_is_ignored() {
    let text = crs_a465_text();
    let plain = Model::from_urdf_str(&text).unwrap();
    let with_textures = text
        .replace("\"/></material>", "\"/><texture /></material>")
        .replacen(
            "<material name=\"crs_grey\"/>",
            "<material name=\"crs_grey\"><texture>\n</texture></material>",
            1,
        );
    assert!(with_textures.matches("<texture").count() >= 4);
    assert!(matches!(
        urdf_rs::read_from_string(&with_textures),
        Err(e) if e.to_string().contains("filename")
    ));
    let model = Model::from_urdf_str(&with_textures).unwrap();
    assert_eq!(
        format!("{:?}", model.joints()),
        format!("{:?}", plain.joints())
    );
    assert_eq!(
        format!("{:?}", model.links()),
        format!("{:?}", plain.links())
    );
    assert_eq!(
        format!("{:?}", model.shapes()),
        format!("{:?}", plain.shapes())
    );
    assert!(model.warnings().is_empty());
    let first_link_end = with_textures.find("</link>").unwrap();
    let line = 1 + with_textures[..first_link_end].matches('\n').count();
    let broken = with_textures.replacen("</link>", "</lnk>", 1);
    match Model::from_urdf_str(&broken) {
        Err(ModelError::Xml { line: at, .. }) => assert_eq!(at as usize, line),
        other => panic!("expected an XML error at line {line}, got {other:?}"),
    }
}

/// urdf-rs's errors that name no place ("missing field `inertia`", "invalid float literal",
/// a vector of the wrong length) come with the line of the element at fault: for a missing
/// child, the element that lacks it.
#[test]
fn urdf_errors_name_the_line_of_the_element() {
    let text = crs_a465_text();
    let line_at = |t: &str, offset: usize| 1 + t[..offset].matches('\n').count();
    // The first <inertia> loses its name: its <inertial> lacks the child.
    let inertia = text.find("<inertia ").unwrap();
    let inertial = text[..inertia].rfind("<inertial>").unwrap();
    let no_inertia = text.replacen("<inertia ", "<inertiaa ", 1);
    // The first <mass> gets a decimal comma.
    let mass = text.find("<mass value=\"").unwrap();
    let value_end = mass + 13 + text[mass + 13..].find('"').unwrap();
    let comma = format!("{}1,5{}", &text[..mass + 13], &text[value_end..]);
    // The first xyz gets two numbers.
    let xyz = text.find("xyz=\"").unwrap();
    let xyz_end = xyz + 5 + text[xyz + 5..].find('"').unwrap();
    let short = format!("{}1 2{}", &text[..xyz + 5], &text[xyz_end..]);
    for (broken, line, expected) in [
        (
            &no_inertia,
            line_at(&text, inertial),
            "<inertial> has no `inertia`",
        ),
        (
            &comma,
            line_at(&text, mass),
            "value = \"1,5\" is not a number",
        ),
        (
            &short,
            line_at(&text, xyz),
            "= \"1 2\" has 2 numbers, expected 3",
        ),
    ] {
        let e = Model::from_urdf_str(broken).unwrap_err();
        let ModelError::UrdfDefect { line: at, what, .. } = &e else {
            panic!("{e:?}");
        };
        assert_eq!(*at as usize, line, "{e}");
        assert!(what.contains(expected), "{e}");
        assert!(
            e.to_string().contains(&format!("line {line}, column ")),
            "{e}"
        );
    }
}

/// What ROS's parser (urdfdom) accepts loads here too: an `<origin>` without `xyz` (zero) or
/// `rpy`, elements in any order, a second `<material>` in a visual (the first is used), and
/// elements with a namespace prefix that nothing declares (Gazebo's `sensor:`); the last two
/// with a warning naming the line. Each file gives the model of its tidy twin.
#[test]
fn urdfs_that_ros_accepts_load_with_a_warning_where_repaired() {
    let tidy = load(&format!(
        r#"<link name="base"/>{}<link name="a"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial><visual><geometry><box size="1 1 1"/></geometry><material name="red"/></visual></link>"#,
        revolute("j", "base", "a").replace("<axis", r#"<origin xyz="0 0 0" rpy="0 0.3 0"/><axis"#)
    ))
    .unwrap();
    let untidy = Model::from_urdf_str(
        r#"<robot name="r">
<link name="base"/>
<joint name="j" type="revolute"><limit lower="-1" upper="1" velocity="1" effort="1"/><axis xyz="0 0 1"/><origin rpy="0 0.3 0"/><child link="a"/><parent link="base"/></joint>
<link name="a"><visual><material name="red"/><geometry><box size="1 1 1"/></geometry>
<material name="blue"><color rgba="0 0 1 1"/></material></visual>
<inertial><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/><mass value="1"/><origin/></inertial></link>
<gazebo reference="a"><sensor:camera name="c"><sensor:fov value="1"/></sensor:camera></gazebo>
</robot>"#,
    )
    .unwrap();
    let (mut a, mut b) = (dynamics::Data::new(&tidy), dynamics::Data::new(&untidy));
    assert_eq!(
        tidy.crba(&mut a, &[0.4]).unwrap(),
        untidy.crba(&mut b, &[0.4]).unwrap()
    );
    assert_eq!(
        tidy.gravity(&mut a, &[0.4]).unwrap(),
        untidy.gravity(&mut b, &[0.4]).unwrap()
    );
    let warnings: Vec<String> = untidy.warnings().iter().map(|w| w.to_string()).collect();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings[0].contains("line 5") && warnings[0].contains("<material>"),
        "{warnings:?}"
    );
    assert!(
        warnings[1].contains("line 7") && warnings[1].contains("`sensor:`"),
        "{warnings:?}"
    );
    assert!(tidy.warnings().is_empty());
}

/// A URDF path that names a device, a FIFO-like endless file or a folder is refused at once,
/// naming the path, never read until memory runs out.
#[test]
fn a_urdf_path_that_is_no_regular_file_is_refused() {
    for path in ["/dev/zero", "/proc/self/status", "/tmp"] {
        let e = Model::from_urdf_file(path).unwrap_err().to_string();
        assert!(e.contains(path) && e.contains("not a regular file"), "{e}");
    }
}

/// Two links or two joints with one name are refused, as urdfdom refuses them, naming it.
#[test]
fn a_name_given_twice_is_an_error() {
    let twice_joint = format!(
        "{}{}{}{}",
        link("base"),
        link("a"),
        link("b"),
        revolute("j", "base", "a") + &revolute("j", "a", "b")
    );
    let e = load(&twice_joint).unwrap_err().to_string();
    assert!(e.contains("two joints are named `j`"), "{e}");
    let twice_link = format!(
        "{}{}{}{}",
        link("base"),
        link("a"),
        link("a"),
        revolute("j", "base", "a")
    );
    let e = load(&twice_link).unwrap_err().to_string();
    assert!(e.contains("two links are named `a`"), "{e}");
}

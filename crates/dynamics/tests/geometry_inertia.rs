//! Inertia from geometry through the URDF loader: a kinematic URDF (shapes, no `<inertial>`)
//! loads as the same model as the URDF that writes the closed-form inertials of those shapes
//! by hand.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use dynamics::{Data, InertiaFromGeometry, Model, ModelError, ModelWarning, UrdfOptions};

/// A binary STL of an axis-aligned box of full extents `size` centred at `centre`.
fn box_stl(size: [f64; 3], centre: [f64; 3]) -> Vec<u8> {
    let h = size.map(|s| s / 2.0);
    let corner = |k: usize| {
        [
            centre[0] + if k & 1 == 0 { -h[0] } else { h[0] },
            centre[1] + if k & 2 == 0 { -h[1] } else { h[1] },
            centre[2] + if k & 4 == 0 { -h[2] } else { h[2] },
        ]
    };
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&12u32.to_le_bytes());
    for q in quads {
        for tri in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            out.extend_from_slice(&[0u8; 12]);
            for k in tri {
                for c in corner(k) {
                    out.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            out.extend_from_slice(&[0u8; 2]);
        }
    }
    out
}

fn joint(name: &str, parent: &str, child: &str, xyz: &str, axis: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>"#
    )
}

/// Link `a`: a box collision shape at an offset and turned; link `b`: a cylinder and a box
/// mesh (collision), and a visual sphere that does not count; link `c` (fixed to `b`): only a
/// visual sphere, which counts because it has no collision shape.
fn kinematic(mesh: &str) -> String {
    format!(
        r#"<robot name="k"><link name="base"/>
        <link name="a"><collision><origin xyz="0.1 0 0.2" rpy="0 0 0.5"/><geometry><box size="0.1 0.2 0.4"/></geometry></collision></link>
        <link name="b"><collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
          <collision><geometry><mesh filename="{mesh}"/></geometry></collision>
          <visual><geometry><sphere radius="1"/></geometry></visual></link>
        <link name="c"><visual><origin xyz="0 0 0.3"/><geometry><sphere radius="0.04"/></geometry></visual></link>
        {}{}<joint name="fix" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#,
        joint("j1", "base", "a", "0 0 0.1", "0 0 1"),
        joint("j2", "a", "b", "0 0 0.4", "0 1 0"),
    )
}

/// The same robot with every shape's closed-form inertial written out at `density`.
fn by_hand(density: f64) -> String {
    let pi = std::f64::consts::PI;
    let inertial = |m: f64, xyz: &str, rpy: &str, [ixx, iyy, izz]: [f64; 3]| {
        format!(
            r#"<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{m:e}"/><inertia ixx="{ixx:e}" ixy="0" ixz="0" iyy="{iyy:e}" iyz="0" izz="{izz:e}"/></inertial>"#
        )
    };
    let cuboid = |[x, y, z]: [f64; 3]| {
        let m = density * x * y * z;
        (
            m,
            [
                m * (y * y + z * z) / 12.0,
                m * (x * x + z * z) / 12.0,
                m * (x * x + y * y) / 12.0,
            ],
        )
    };
    let (ma, ia) = cuboid([0.1, 0.2, 0.4]);
    let (r, l) = (0.05, 0.3);
    let mc = density * pi * r * r * l;
    let ic = [
        mc * (3.0 * r * r + l * l) / 12.0,
        mc * (3.0 * r * r + l * l) / 12.0,
        mc * r * r / 2.0,
    ];
    let (mm, im) = cuboid([0.08, 0.06, 0.1]);
    let rs: f64 = 0.04;
    let ms = density * 4.0 / 3.0 * pi * rs.powi(3);
    let is = [0.4 * ms * rs * rs; 3];
    // One URDF link per shape, fixed to its link: the loader merges them as Pinocchio does.
    let fixed = |name: &str, parent: &str| {
        format!(
            r#"<joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{name}"/></joint>"#
        )
    };
    format!(
        r#"<robot name="k"><link name="base"/>
        <link name="a">{}</link>
        <link name="b">{}</link><link name="bm">{}</link>
        <link name="c">{}</link>
        {}{}{}<joint name="fix" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#,
        inertial(ma, "0.1 0 0.2", "0 0 0.5", ia),
        inertial(mc, "0 0 0.15", "0 0 0", ic),
        inertial(mm, "0.02 0.01 -0.05", "0 0 0", im),
        inertial(ms, "0 0 0.3", "0 0 0", is),
        joint("j1", "base", "a", "0 0 0.1", "0 0 1"),
        joint("j2", "a", "b", "0 0 0.4", "0 1 0"),
        fixed("bm", "b"),
    )
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("geometry_inertia_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn options(mode: InertiaFromGeometry) -> UrdfOptions {
    UrdfOptions {
        inertia_from_geometry: Some(mode),
        ..Default::default()
    }
}

#[test]
fn a_kinematic_urdf_is_the_model_of_its_shapes_inertials() {
    let dir = temp_dir("same");
    std::fs::write(
        dir.join("part.stl"),
        box_stl([0.08, 0.06, 0.1], [0.02, 0.01, -0.05]),
    )
    .unwrap();
    let urdf = dir.join("k.urdf");
    std::fs::write(&urdf, kinematic("part.stl")).unwrap();

    // Without the option: massless, and the error names the remedy.
    let e = Model::from_urdf_file(&urdf).unwrap_err();
    assert!(matches!(e, ModelError::MissingInertial { .. }), "{e}");
    assert!(e.to_string().contains("--inertia-from-geometry"), "{e}");

    let density = 2700.0;
    let model =
        Model::from_urdf_file_with(&urdf, &options(InertiaFromGeometry::Density(density))).unwrap();
    let hand = Model::from_urdf_str(&by_hand(density)).unwrap();
    let estimated: Vec<String> = model
        .warnings()
        .iter()
        .filter_map(|w| match w {
            ModelWarning::InertiaFromGeometry { link, role, .. } => Some(format!("{link}:{role}")),
            _ => None,
        })
        .collect();
    assert_eq!(estimated, ["a:collision", "b:collision", "c:visual"]);
    // An STL keeps coordinates in single precision (relative rounding 6e-8): the mesh's part
    // agrees to that, the primitives to the last digits.
    let tol = 1e-7;
    let (mut d1, mut d2) = (Data::new(&model), Data::new(&hand));
    let q = [0.3, -0.8];
    let h1 = model.crba(&mut d1, &q).unwrap().clone_owned();
    let h2 = hand.crba(&mut d2, &q).unwrap().clone_owned();
    assert!((&h1 - &h2).amax() < tol * h2.amax(), "{h1} vs {h2}");
    let g1 = model.gravity(&mut d1, &q).unwrap().to_vec();
    let g2 = hand.gravity(&mut d2, &q).unwrap().to_vec();
    for (a, b) in g1.iter().zip(&g2) {
        assert!(
            (a - b).abs() < tol * g2.iter().map(|g| g.abs()).fold(0.0, f64::max),
            "{g1:?} vs {g2:?}"
        );
    }

    // A total mass: spread by volume, so the masses are the density's scaled to it.
    let total = 12.5;
    let spread =
        Model::from_urdf_file_with(&urdf, &options(InertiaFromGeometry::TotalMass(total))).unwrap();
    let sum: f64 = spread.joints().iter().map(|j| j.inertia.mass).sum();
    assert!((sum - total).abs() < 1e-12 * total, "{sum}");
    let ratio = spread.joints()[0].inertia.mass / model.joints()[0].inertia.mass;
    let hand_total: f64 = hand.joints().iter().map(|j| j.inertia.mass).sum();
    assert!((ratio - total / hand_total).abs() < tol * ratio, "{ratio}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_inertial_that_is_written_is_kept() {
    let dir = temp_dir("kept");
    std::fs::write(dir.join("part.stl"), box_stl([0.08, 0.06, 0.1], [0.0; 3])).unwrap();
    let text = kinematic("part.stl").replace(
        r#"<link name="a">"#,
        r#"<link name="a"><inertial><mass value="3"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#,
    );
    let urdf = dir.join("k.urdf");
    std::fs::write(&urdf, text).unwrap();
    let model =
        Model::from_urdf_file_with(&urdf, &options(InertiaFromGeometry::Density(1000.0))).unwrap();
    assert_eq!(model.joints()[0].inertia.mass, 3.0);
    assert_eq!(model.warnings().len(), 2, "{:?}", model.warnings());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_mesh_that_cannot_be_read_or_an_open_one_is_named() {
    let dir = temp_dir("bad");
    let urdf = dir.join("k.urdf");
    std::fs::write(&urdf, kinematic("missing.stl")).unwrap();
    let e = Model::from_urdf_file_with(&urdf, &options(InertiaFromGeometry::Density(1000.0)))
        .unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, ModelError::GeometryInertia { .. }), "{text}");
    assert!(
        text.contains("link `b`") && text.contains("missing.stl"),
        "{text}"
    );

    // The box mesh without its last two triangles (one face): open, loaded with a warning.
    let mut stl = box_stl([0.08, 0.06, 0.1], [0.0; 3]);
    stl.truncate(84 + 10 * 50);
    stl[80..84].copy_from_slice(&10u32.to_le_bytes());
    std::fs::write(dir.join("open.stl"), stl).unwrap();
    std::fs::write(&urdf, kinematic("open.stl")).unwrap();
    let model =
        Model::from_urdf_file_with(&urdf, &options(InertiaFromGeometry::Density(1000.0))).unwrap();
    let open = model.warnings().iter().any(|w| {
        matches!(w, ModelWarning::InertiaFromGeometry { link, open_meshes, .. } if link == "b" && open_meshes.len() == 1)
    });
    assert!(open, "{:?}", model.warnings());
    assert!(
        model
            .warnings()
            .iter()
            .any(|w| w.to_string().contains("open.stl (4 open edges)"))
    );

    for bad in [0.0, -1.0, f64::NAN, 1e9] {
        let e = Model::from_urdf_file_with(&urdf, &options(InertiaFromGeometry::Density(bad)))
            .unwrap_err();
        assert!(e.to_string().contains("density"), "{e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

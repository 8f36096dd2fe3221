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

/// The corners (f32, little-endian) and triangles (u16) of an axis-aligned box of full extents
/// `size` centred at the origin, as one glTF buffer: positions in bytes 0..96, indices after.
fn box_gltf_buffer(size: [f64; 3]) -> Vec<u8> {
    let h = size.map(|s| s / 2.0);
    let mut out = Vec::new();
    for k in 0..8 {
        for (axis, bit) in [(0, 1), (1, 2), (2, 4)] {
            let c = if k & bit == 0 { -h[axis] } else { h[axis] };
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    for q in [
        [0u16, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ] {
        for i in [q[0], q[1], q[2], q[0], q[2], q[3]] {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    out
}

/// The glTF document of that box, placed at `centre` by a child node's translation under a
/// root node, its buffer at `uri` (`None`: a GLB's BIN chunk).
fn box_gltf_json(size: [f64; 3], centre: [f64; 3], uri: Option<&str>) -> String {
    let h = size.map(|s| s / 2.0);
    let uri = uri.map_or(String::new(), |u| format!(r#","uri":"{u}""#));
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
        "nodes":[{{"children":[1]}},{{"mesh":0,"translation":[{},{},{}]}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
        "buffers":[{{"byteLength":168{uri}}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":96}},{{"buffer":0,"byteOffset":96,"byteLength":72}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":8,"type":"VEC3","min":[{},{},{}],"max":[{},{},{}]}},
          {{"bufferView":1,"componentType":5123,"count":36,"type":"SCALAR"}}]}}"#,
        centre[0], centre[1], centre[2], -h[0], -h[1], -h[2], h[0], h[1], h[2]
    )
}

/// A binary glTF (GLB) of the box: header, JSON chunk, BIN chunk.
fn box_glb(size: [f64; 3], centre: [f64; 3]) -> Vec<u8> {
    let mut json = box_gltf_json(size, centre, None).into_bytes();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let bin = box_gltf_buffer(size);
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(&bin);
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
fn gltf_meshes_are_the_same_body_as_the_stl() {
    use base64::Engine as _;
    let dir = temp_dir("gltf");
    let (size, centre) = ([0.08, 0.06, 0.1], [0.02, 0.01, -0.05]);
    std::fs::write(dir.join("part.stl"), box_stl(size, centre)).unwrap();
    let payload = base64::engine::general_purpose::STANDARD.encode(box_gltf_buffer(size));
    let data_uri = format!("data:application/octet-stream;base64,{payload}");
    std::fs::write(
        dir.join("embedded.gltf"),
        box_gltf_json(size, centre, Some(&data_uri)),
    )
    .unwrap();
    // A buffer in a file beside it, its name percent-escaped in the URI.
    std::fs::write(dir.join("box data.bin"), box_gltf_buffer(size)).unwrap();
    std::fs::write(
        dir.join("separate.gltf"),
        box_gltf_json(size, centre, Some("box%20data.bin")),
    )
    .unwrap();
    std::fs::write(dir.join("binary.glb"), box_glb(size, centre)).unwrap();
    let load = |mesh: &str| {
        let urdf = dir.join(format!("{mesh}.urdf"));
        std::fs::write(&urdf, kinematic(mesh)).unwrap();
        Model::from_urdf_file_with(&urdf, &options(InertiaFromGeometry::Density(1000.0))).unwrap()
    };
    let stl = load("part.stl");
    let hand = Model::from_urdf_str(&by_hand(1000.0)).unwrap();
    for mesh in ["embedded.gltf", "separate.gltf", "binary.glb"] {
        let model = load(mesh);
        for (a, b) in model.joints().iter().zip(hand.joints()) {
            let (ia, ib) = (&a.inertia, &b.inertia);
            assert!(
                (ia.mass - ib.mass).abs() < 1e-7 * ib.mass,
                "{mesh}: {ia:?} vs {ib:?}"
            );
            assert!((ia.com - ib.com).amax() < 1e-7, "{mesh}: {ia:?} vs {ib:?}");
            let scale = ib.inertia_com.amax();
            assert!(
                (ia.inertia_com - ib.inertia_com).amax() < 1e-6 * scale,
                "{mesh}: {ia:?} vs {ib:?}"
            );
        }
        // The same f32 corners as the STL's: the same body to rounding.
        let (ma, mb) = (&model.joints()[1].inertia, &stl.joints()[1].inertia);
        assert!((ma.mass - mb.mass).abs() < 1e-12 * mb.mass, "{mesh}");
    }
    // A glTF whose buffer file is missing names it.
    std::fs::write(
        dir.join("lost.gltf"),
        box_gltf_json(size, centre, Some("nowhere.bin")),
    )
    .unwrap();
    let urdf = dir.join("lost.urdf");
    std::fs::write(&urdf, kinematic("lost.gltf")).unwrap();
    let e = Model::from_urdf_file_with(&urdf, &options(InertiaFromGeometry::Density(1000.0)))
        .unwrap_err()
        .to_string();
    assert!(e.contains("nowhere.bin"), "{e}");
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

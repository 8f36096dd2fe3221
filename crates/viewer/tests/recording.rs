//! The `viewer` binary, headless: it records a short scenario to .rrd, which is decoded here
//! with rerun's own decoder and checked against a simulation run here; `--spawn` and
//! `--connect` without a viewer return within seconds and keep the data; bad input is a clear
//! error.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use control::simulate;
use re_chunk::Chunk;
use re_log_encoding::DecoderApp;
use study::Scenario;

#[path = "../../../tests/support/quoted.rs"]
mod quoted;

const VIEWER: &str = env!("CARGO_BIN_EXE_viewer");

fn paper() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/paper.toml")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smc_arm_viewer_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str], dir: &Path, path_env: Option<&str>) -> (Output, Duration) {
    let mut cmd = Command::new(VIEWER);
    cmd.args(args).current_dir(dir).env_remove("CI");
    if let Some(p) = path_env {
        cmd.env("PATH", p);
    }
    let start = Instant::now();
    let out = cmd.output().expect("the viewer binary runs");
    (out, start.elapsed())
}

/// Every chunk of the recording's data store (not the blueprint's), decoded with rerun's own
/// decoder.
fn recording_chunks(path: &Path) -> Vec<Chunk> {
    let file = std::fs::File::open(path).unwrap();
    let mut chunks = Vec::new();
    for msg in DecoderApp::decode_eager(std::io::BufReader::new(file)).unwrap() {
        let msg = msg.unwrap();
        let re_log_types::LogMsg::ArrowMsg(store, arrow) = &msg else {
            continue;
        };
        if store.is_recording() {
            chunks.push(Chunk::from_arrow_msg(arrow).unwrap());
        }
    }
    chunks
}

/// Entity path -> (times in s, values).
type ScalarSeries = BTreeMap<String, (Vec<f64>, Vec<f64>)>;

/// Every temporal scalar column in the recording, and every entity path.
fn decode_scalars(path: &Path) -> (ScalarSeries, Vec<String>) {
    let mut scalars = ScalarSeries::new();
    let mut entities = Vec::new();
    for chunk in recording_chunks(path) {
        let entity = chunk.entity_path().to_string();
        entities.push(entity.clone());
        let Some(time) = chunk
            .timelines()
            .iter()
            .find(|(name, _)| name.as_str() == "sim_time")
            .map(|(_, t)| t)
        else {
            continue;
        };
        let times: Vec<f64> = time
            .times_raw()
            .iter()
            .map(|ns| *ns as f64 * 1e-9)
            .collect();
        for component in chunk.components_identifiers() {
            if !component.as_str().ends_with("scalars") {
                continue;
            }
            let values: Vec<f64> = chunk
                .iter_slices::<f64>(component)
                .flat_map(|s| s.to_vec())
                .collect();
            let entry = scalars.entry(entity.clone()).or_default();
            entry.0.extend(&times);
            entry.1.extend(values);
        }
    }
    (scalars, entities)
}

#[test]
fn saved_recording_holds_the_simulated_values() {
    let dir = temp_dir("save");
    let rrd = dir.join("short.rrd");
    let scenario_path = paper();
    let (out, _) = run(
        &[
            "--scenario",
            scenario_path.to_str().unwrap(),
            "--duration",
            "0.2",
            "--plant",
            "analytic",
            "--log-rate",
            "1000",
            "--save",
            rrd.to_str().unwrap(),
        ],
        &dir,
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("rerun "),
        "prints how to open it"
    );
    let (scalars, entities) = decode_scalars(&rrd);

    // The entity paths of the scene and the plots.
    for expected in [
        "/world/proposed/arm/forearm",
        "/world/sfssmc/ghost/upper_arm",
        "/world/proposed/path_desired",
        "/plots/q/joint1/desired",
        "/plots/e/joint3/sfssmc",
        "/plots/e_steady/joint2/proposed",
        "/plots/s/proposed/joint2",
        "/plots/tau/sfssmc/joint1",
        "/plots/tau_p/joint2",
        "/plots/s_norm/proposed",
        "/plots/V_s/sfssmc",
        "/events",
    ] {
        assert!(
            entities.iter().any(|e| e == expected),
            "missing {expected}; have {entities:?}"
        );
    }

    // The same simulation, here.
    let mut scenario = Scenario::load(&scenario_path).unwrap();
    scenario.config.duration = 0.2;
    scenario.config.transient_end = 0.2;
    scenario.config.record_every = 20;
    for section in &scenario.controllers {
        let mut controller = section.build(&scenario.model).unwrap();
        let mut plant =
            control::AnalyticPlant::new(scenario.model.clone(), scenario.plants.analytic.step)
                .unwrap();
        let r = simulate(
            &mut plant,
            controller.as_mut(),
            &scenario.task,
            &scenario.config,
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap()
        .completed()
        .unwrap();
        let rec = &r.recording;
        assert_eq!(rec.len(), 200);
        for i in 0..3 {
            let (times, e) = &scalars[&format!("/plots/e/joint{}/{}", i + 1, r.controller)];
            assert_eq!(e.len(), 200, "one logged point per 1 ms");
            for k in 0..200 {
                assert!((times[k] - rec.t[k]).abs() < 1e-9);
                assert_eq!(
                    e[k],
                    rec.e[3 * k + i].to_degrees(),
                    "{} e{} at {k}",
                    r.controller,
                    i + 1
                );
            }
            // After the transient (the last fifth of a 0.2 s run): the same errors.
            let (t_after, e_after) =
                &scalars[&format!("/plots/e_steady/joint{}/{}", i + 1, r.controller)];
            let transient_end = 0.8 * 0.2; // what --duration 0.2 sets, as Scenario::set_duration
            let first = rec.t.partition_point(|&t| t < transient_end);
            assert_eq!(t_after.len(), 200 - first);
            assert!((t_after[0] - rec.t[first]).abs() < 1e-12 && t_after[0] >= transient_end);
            assert_eq!(e_after[..], e[first..]);
            let (_, tau) = &scalars[&format!("/plots/tau/{}/joint{}", r.controller, i + 1)];
            let expected: Vec<f64> = rec.joint(&rec.tau_band.mean, i).collect();
            assert_eq!(tau, &expected);
            // The band between recorded samples (20 control samples each here).
            for (bound, series) in [("min", &rec.tau_band.min), ("max", &rec.tau_band.max)] {
                let (_, band) =
                    &scalars[&format!("/plots/tau/{}/joint{}/{bound}", r.controller, i + 1)];
                let expected: Vec<f64> = rec.joint(series, i).collect();
                assert_eq!(band, &expected, "tau {bound}");
            }
            assert!(
                rec.joint(&rec.tau_band.min, i)
                    .zip(rec.joint(&rec.tau_band.max, i))
                    .any(|(lo, hi)| hi > lo),
                "a band wider than a line somewhere"
            );
            let (_, s) = &scalars[&format!("/plots/s/{}/joint{}", r.controller, i + 1)];
            let expected: Vec<f64> = rec.joint(&rec.s, i).collect();
            assert_eq!(s, &expected);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn spawn_and_connect_without_a_viewer_return_and_keep_the_data() {
    let dir = temp_dir("noviewer");
    let scenario_path = paper();
    let common = [
        "--scenario",
        scenario_path.to_str().unwrap(),
        "--duration",
        "0.05",
        "--plant",
        "analytic",
    ];
    // --spawn with no `rerun` on PATH.
    let (out, took) = run(
        &[&common[..], &["--spawn"]].concat(),
        &dir,
        Some("/nonexistent"),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(took < Duration::from_secs(30), "took {took:?}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("no `rerun` executable") && stdout.contains("paper.rrd"),
        "{stdout}"
    );
    assert!(dir.join("paper.rrd").is_file());
    std::fs::remove_file(dir.join("paper.rrd")).unwrap();
    // --spawn with a `rerun` on PATH that exits at once (as a viewer without a display does):
    // noticed before the 10 s viewer timeout.
    let fake_bin = dir.join("bin");
    std::fs::create_dir_all(&fake_bin).unwrap();
    let fake = fake_bin.join("rerun");
    std::fs::write(
        &fake,
        "#!/bin/sh\nif [ \"$1\" = \"--version\" ]; then echo 'rerun-cli 0.36.3'; fi\nexit 0\n",
    )
    .unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let (out, took) = run(
        &[&common[..], &["--spawn"]].concat(),
        &dir,
        Some(fake_bin.to_str().unwrap()),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("paper.rrd"), "{stdout}");
    if cfg!(target_os = "linux") {
        assert!(stdout.contains("exited before listening"), "{stdout}");
        assert!(
            took < Duration::from_secs(9),
            "took {took:?}: the early exit was not noticed"
        );
    }
    std::fs::remove_file(dir.join("paper.rrd")).unwrap();
    // --connect to a port nobody listens on.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let (out, took) = run(&[&common[..], &["--connect", &url]].concat(), &dir, None);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(took < Duration::from_secs(30), "took {took:?}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("no viewer answers") && stdout.contains("paper.rrd"),
        "{stdout}"
    );
    let (scalars, _) = decode_scalars(&dir.join("paper.rrd"));
    assert!(scalars.contains_key("/plots/e/joint1/proposed"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_flags_and_scenarios_are_clear_errors() {
    let dir = temp_dir("bad");
    let scenario_path = paper();
    let s = scenario_path.to_str().unwrap();
    let file_in_a_file = dir.join("bad.toml/x.rrd");
    let under_a_file = file_in_a_file.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 10] = [
        (
            &["--scenario", s, "--controller", "magic"],
            &["magic", "proposed", "sfssmc", "slotine_li"],
        ),
        (
            &["--scenario", "/nonexistent/x.toml"],
            &["/nonexistent/x.toml"],
        ),
        (&["--scenario", s, "--log-rate", "0"], &["--log-rate"]),
        (&["--scenario", s, "--duration", "-1"], &["--duration"]),
        (&["--scenario", s, "--plant", "mujoco"], &["mujoco"]),
        // Huge and non-finite timeouts are refused before the run, never a panic.
        (
            &["--scenario", s, "--viewer-timeout", "1e300"],
            &["--viewer-timeout", "one day"],
        ),
        (
            &["--scenario", s, "--viewer-timeout", "NaN"],
            &["--viewer-timeout"],
        ),
        // A run of 10^7 s once reserved 80 GB up front and aborted: refused with the estimate,
        // and never beyond 10^12 control samples even when confirmed.
        (
            &["--scenario", s, "--duration", "1e7"],
            &["plant steps", "--allow-long"],
        ),
        (
            &["--scenario", s, "--duration", "1e9", "--allow-long"],
            &["1e12 control samples"],
        ),
        // An output path that cannot be written is an error before the run, not after it.
        (
            &["--scenario", s, "--save", under_a_file],
            &["--save", "bad.toml"],
        ),
    ];
    std::fs::write(dir.join("bad.toml"), "name = 3\n").unwrap();
    for (args, needles) in cases {
        let (out, took) = run(args, &dir, None);
        assert!(took < Duration::from_secs(60), "{args:?} took {took:?}");
        assert!(!out.status.success(), "{args:?} should fail");
        let stderr = String::from_utf8_lossy(&out.stderr);
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: `{stderr}` lacks `{n}`");
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = 3\n").unwrap();
    let (out, _) = run(&["--scenario", bad.to_str().unwrap()], &dir, None);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.toml"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The links' inertial element of the tests' own URDFs.
const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.15"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/></inertial>"#;

/// A binary STL box (12 triangles) of half-size `h`.
fn stl_box(h: f32) -> Vec<u8> {
    let corner = |i: usize| -> [f32; 3] {
        [
            if i & 1 == 0 { -h } else { h },
            if i & 2 == 0 { -h } else { h },
            if i & 4 == 0 { -h } else { h },
        ]
    };
    let faces = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ];
    let mut out = vec![0u8; 80];
    out.extend((faces.len() as u32).to_le_bytes());
    for f in faces {
        out.extend([0u8; 12]);
        for v in f {
            for c in corner(v) {
                out.extend(c.to_le_bytes());
            }
        }
        out.extend([0u8; 2]);
    }
    out
}

/// A Collada box of half-size `h`: 8 vertices, 12 triangles.
fn collada_box(h: f32) -> String {
    let mut positions = Vec::new();
    for i in 0..8 {
        for bit in [1, 2, 4] {
            positions.push(if i & bit == 0 { -h } else { h });
        }
    }
    let positions: Vec<String> = positions.iter().map(|v| v.to_string()).collect();
    let faces = "0 1 3 0 3 2 4 6 7 4 7 5 0 4 5 0 5 1 2 3 7 2 7 6 0 2 6 0 6 4 1 5 7 1 7 3";
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="box" name="box"><mesh>
    <source id="box-pos"><float_array id="box-pos-array" count="24">{}</float_array>
      <technique_common><accessor source="#box-pos-array" count="8" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="box-vtx"><input semantic="POSITION" source="#box-pos"/></vertices>
    <triangles count="12"><input semantic="VERTEX" source="#box-vtx" offset="0"/><p>{faces}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="n"><instance_geometry url="#box"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>"##,
        positions.join(" ")
    )
}

/// The vertex positions logged as Mesh3D under each entity.
fn mesh3d_vertices(path: &Path) -> BTreeMap<String, Vec<[f32; 3]>> {
    let mut found = BTreeMap::new();
    for chunk in recording_chunks(path) {
        for component in chunk.components_identifiers() {
            if component.as_str().ends_with("Mesh3D:vertex_positions") {
                let values: Vec<[f32; 3]> = chunk
                    .iter_slices::<[f32; 3]>(component)
                    .flat_map(|s| s.to_vec())
                    .collect();
                found.insert(chunk.entity_path().to_string(), values);
            }
        }
    }
    found
}

/// Every entity path that holds the given component (by the end of its identifier).
fn entities_with_component(path: &Path, component_suffix: &str) -> Vec<String> {
    let mut found = Vec::new();
    for chunk in recording_chunks(path) {
        if chunk
            .components_identifiers()
            .any(|c| c.as_str().ends_with(component_suffix))
        {
            found.push(chunk.entity_path().to_string());
        }
    }
    found
}

/// A robot described by meshes under package:// (found through its package.xml above the
/// URDF), file:// and a relative path, one of them missing: the viewer draws the meshes it
/// finds as Asset3D, warns once about the missing file, and still writes the recording. Each
/// moving link's mesh is in the recording once for all arms and once for all ghosts (two
/// controllers here), posed per arm by instance poses; the base's once for all arms.
#[test]
fn mesh_robots_are_drawn_and_a_missing_mesh_is_one_warning() {
    let dir = temp_dir("meshes");
    let pkg = dir.join("two_link_description");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    std::fs::write(
        pkg.join("package.xml"),
        "<package><name>two_link_description</name></package>",
    )
    .unwrap();
    std::fs::write(pkg.join("meshes/box.stl"), stl_box(0.05)).unwrap();
    std::fs::write(pkg.join("meshes/box.dae"), collada_box(0.04)).unwrap();
    // An OBJ tetrahedron: four vertices, four faces.
    std::fs::write(
        pkg.join("meshes/tetra.obj"),
        "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    // A vertex beyond f32 (infinite once read): the mesh is not drawn, with a warning.
    std::fs::write(
        pkg.join("meshes/huge.obj"),
        "v 0 0 0\nv 1e39 0 0\nv 0 0.05 0\nf 1 2 3\n",
    )
    .unwrap();
    let inertial = INERTIAL;
    let file_uri = format!("file://{}", pkg.join("meshes/box.stl").display());
    let urdf = format!(
        r#"<robot name="two_link"><link name="base"><visual><geometry><mesh filename="../meshes/box.stl"/></geometry></visual></link>
        <link name="a">{inertial}<visual><geometry><mesh filename="package://two_link_description/meshes/box.stl" scale="1 1 3"/></geometry></visual>
          <collision><geometry><mesh filename="package://two_link_description/meshes/box.stl"/></geometry></collision></link>
        <link name="b">{inertial}<visual><geometry><mesh filename="{file_uri}"/></geometry></visual>
          <visual><geometry><mesh filename="package://two_link_description/meshes/missing.stl"/></geometry></visual>
          <visual><geometry><mesh filename="package://two_link_description/meshes/box.dae"/></geometry></visual>
          <visual><geometry><mesh filename="package://two_link_description/meshes/tetra.obj"/></geometry></visual>
          <visual><geometry><mesh filename="package://two_link_description/meshes/huge.obj"/></geometry></visual></link>
        <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="2" effort="20"/></joint>
        <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="2" effort="20"/></joint>
        </robot>"#
    );
    let urdf_path = pkg.join("urdf/two_link.urdf");
    std::fs::write(&urdf_path, urdf).unwrap();
    let rrd = dir.join("meshes.rrd");
    let (out, _) = run(
        &[
            "--urdf",
            urdf_path.to_str().unwrap(),
            "--controller",
            "pd_gravity",
            "--controller",
            "computed_torque",
            "--duration",
            "0.2",
            "--save",
            rrd.to_str().unwrap(),
        ],
        &dir,
        None,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(
        stderr.lines().filter(|l| l.contains("missing.stl")).count(),
        1,
        "one warning for the missing file (arm and ghost share it): {stderr}"
    );
    assert_eq!(
        stderr
            .lines()
            .filter(|l| l.contains("huge.obj") && l.contains("not finite"))
            .count(),
        1,
        "one warning for the mesh with an infinite vertex: {stderr}"
    );
    let assets = entities_with_component(&rrd, "Asset3D:blob");
    let has = |prefix: String| assets.iter().any(|e| e.starts_with(&prefix));
    for role in ["arm", "ghost"] {
        for link in ["a", "b"] {
            assert!(
                has(format!("/world/meshes/{role}/{link}/visual_")),
                "{assets:?}"
            );
        }
    }
    // The base: once for all arms (1; a ghost's base is its arm's); a's STL, b's STL and b's
    // OBJ: once for all arms and once for all ghosts (6), not once per controller (12). The
    // missing one is not an asset; the OBJ goes to Rerun as the file's bytes, as written.
    assert!(has("/world/meshes/arm/base/visual_0".into()), "{assets:?}");
    assert_eq!(assets.len(), 7, "{assets:?}");
    // Each arm says whose it is by a plinth in its controller's colour.
    let plinths = entities_with_component(&rrd, "Boxes3D:half_sizes");
    for controller in ["pd_gravity", "computed_torque"] {
        let plinth = format!("/world/{controller}/plinth");
        assert!(plinths.contains(&plinth), "{plinths:?}");
    }
    assert!(has("/world/meshes/arm/b/visual_6".into()), "{assets:?}");
    let obj_bytes = std::fs::read(pkg.join("meshes/tetra.obj")).unwrap();
    let mut obj_logged = false;
    for chunk in recording_chunks(&rrd) {
        if chunk.entity_path().to_string() == "/world/meshes/arm/b/visual_6" {
            for component in chunk.components_identifiers() {
                if component.as_str().ends_with("Asset3D:blob") {
                    let blob: Vec<u8> = chunk
                        .iter_slices::<&[u8]>(component)
                        .flat_map(|row| row.into_iter().flat_map(|b| b.as_slice().to_vec()))
                        .collect();
                    assert_eq!(blob, obj_bytes);
                    obj_logged = true;
                }
            }
        }
    }
    assert!(obj_logged);
    // Link a turns about z through (0, 0, 0.1): each of its two instances stands there, at
    // its arm's place (the arms side by side along x, centred on the origin).
    let mut instance_rows = 0;
    for chunk in recording_chunks(&rrd) {
        if chunk.entity_path().to_string() != "/world/meshes/arm/a/visual_1" {
            continue;
        }
        for component in chunk.components_identifiers() {
            if component.as_str().ends_with("InstancePoses3D:translations") {
                for row in chunk.iter_slices::<[f32; 3]>(component) {
                    assert_eq!(row.len(), 2, "one instance per controller");
                    assert!(
                        (row[0][0] + row[1][0]).abs() < 1e-5 && row[0][0] < 0.0,
                        "{row:?}"
                    );
                    assert!(
                        row.iter()
                            .all(|t| t[1].abs() < 1e-6 && (t[2] - 0.1).abs() < 1e-6)
                    );
                    instance_rows += 1;
                }
            }
        }
    }
    // A mesh robot's poses at 100 a second (the first and the last included): 0.2 s gives
    // 21 of them, whatever the record rate.
    assert_eq!(instance_rows, 21, "{instance_rows} logged poses");
    // The Collada box, decoded here, on the arm and the ghost: its 12 triangles (mesh-loader
    // gives every triangle its own three vertices) over the 8 corners at +-0.04 m.
    let meshes = mesh3d_vertices(&rrd);
    assert_eq!(meshes.len(), 2, "{meshes:?}");
    for (entity, vertices) in &meshes {
        assert!(entity.contains("/b/visual_"), "{entity}");
        assert_eq!(vertices.len(), 36, "{entity}: {vertices:?}");
        for v in vertices {
            assert!(v.iter().all(|c| (c.abs() - 0.04).abs() < 1e-6), "{v:?}");
        }
        let corners: std::collections::BTreeSet<[i32; 3]> = vertices
            .iter()
            .map(|v| v.map(|c| c.signum() as i32))
            .collect();
        assert_eq!(corners.len(), 8, "{corners:?}");
    }
    // --collision draws the collision geometry instead: link a's one collision mesh (once for
    // both arms, once for both ghosts) and no visual.
    let collision_rrd = dir.join("collision.rrd");
    let (out, _) = run(
        &[
            "--urdf",
            urdf_path.to_str().unwrap(),
            "--controller",
            "pd_gravity",
            "--controller",
            "computed_torque",
            "--duration",
            "0.05",
            "--collision",
            "--save",
            collision_rrd.to_str().unwrap(),
        ],
        &dir,
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let assets = entities_with_component(&collision_rrd, "Asset3D:blob");
    assert_eq!(
        assets,
        [
            "/world/meshes/arm/a/collision_2",
            "/world/meshes/ghost/a/collision_2"
        ],
        "{assets:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A full stdout (`> /dev/full`) loses only the closing notice: the recording is saved, the
/// exit code is 0, nothing panics. The default scenario is found from any folder.
#[test]
fn a_full_stdout_is_not_a_panic() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("no /dev/full here: skipped");
        return;
    }
    let dir = temp_dir("fullstdout");
    let rrd = dir.join("x.rrd");
    let out = Command::new(VIEWER)
        .args([
            "--duration",
            "0.05",
            "--plant",
            "analytic",
            "--save",
            rrd.to_str().unwrap(),
        ])
        .current_dir(&dir)
        .stdout(std::fs::File::create(full).unwrap())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(rrd.is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Without --save, a second run never replaces the first one's recording: it is saved under
/// the next free name, and the message names it.
#[test]
fn default_recordings_are_never_overwritten() {
    let dir = temp_dir("nooverwrite");
    let args = ["--duration", "0.02", "--plant", "analytic"];
    let (first, _) = run(&args, &dir, Some(""));
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let before = std::fs::read(dir.join("paper.rrd")).unwrap();
    let (second, _) = run(&args, &dir, Some(""));
    assert!(second.status.success());
    assert!(String::from_utf8_lossy(&second.stdout).contains("paper_2.rrd"));
    assert_eq!(std::fs::read(dir.join("paper.rrd")).unwrap(), before);
    assert!(dir.join("paper_2.rrd").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// An input error is printed once: the message with the file, each cause that adds something,
/// no repeated cause and no backtrace (even with RUST_BACKTRACE set).
#[test]
fn errors_print_each_cause_once() {
    let dir = temp_dir("errors_once");
    let out = Command::new(VIEWER)
        .args(["--scenario", "/nonexistent/x.toml"])
        .current_dir(&dir)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.matches("/nonexistent/x.toml").count(), 1, "{stderr}");
    assert_eq!(stderr.matches("No such file").count(), 1, "{stderr}");
    assert!(
        !stderr.contains("backtrace") && !stderr.contains("Caused by"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A `rerun` on PATH whose `--version` never answers (rerun's own spawn waits for it without
/// a limit), and a peer that accepts TCP but never reads gRPC (rerun's sink blocks on its full
/// channel before any flush timeout): both once hung the viewer with nothing saved. Each now
/// gives up after --viewer-timeout and saves the recording.
#[test]
fn a_viewer_that_never_answers_costs_the_timeout_not_the_run() {
    let dir = temp_dir("hangs");
    let common = [
        "--duration",
        "0.3",
        "--plant",
        "analytic",
        "--viewer-timeout",
        "2",
    ];
    let fake_bin = dir.join("bin");
    std::fs::create_dir_all(&fake_bin).unwrap();
    let fake = fake_bin.join("rerun");
    std::fs::write(&fake, "#!/bin/sh\nexec /bin/sleep 600\n").unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let (out, took) = run(
        &[&common[..], &["--spawn"]].concat(),
        &dir,
        Some(fake_bin.to_str().unwrap()),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("did not answer") && stdout.contains("paper.rrd"),
        "{stdout}"
    );
    assert!(took < Duration::from_secs(60), "took {took:?}");
    assert!(!recording_chunks(&dir.join("paper.rrd")).is_empty());

    // A TCP peer that never reads: the recording (over 100 messages) fills rerun's channel.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let held = std::thread::spawn(move || {
        let mut open = Vec::new();
        for conn in listener.incoming().take(4) {
            open.push(conn);
        }
        std::thread::sleep(Duration::from_secs(120));
    });
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let (out, took) = run(&[&common[..], &["--connect", &url]].concat(), &dir, None);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("did not take the recording") && stdout.contains("paper_2.rrd"),
        "{stdout}"
    );
    assert!(took < Duration::from_secs(60), "took {took:?}");
    assert!(!recording_chunks(&dir.join("paper_2.rrd")).is_empty());
    drop(held);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Streaming to a real rerun 0.36.3 server (`rerun --save`, no display needed) delivers every
/// chunk: once 148-170 of 240 arrived in 3 of 8 runs, because the process ended before the
/// gRPC stream was closed. Needs `rerun` 0.36.3 on PATH (`pip install rerun-sdk==0.36.3`), so
/// it is ignored by default (`cargo test` lists it as ignored, never as a pass) and CI runs it
/// with `--ignored`, where a missing `rerun` is a failure.
#[test]
#[ignore = "needs rerun 0.36.3 on PATH: cargo test --workspace --test recording -- --ignored"]
fn every_chunk_reaches_a_real_rerun_server() {
    let version = Command::new("rerun")
        .arg("--version")
        .output()
        .expect("`rerun` 0.36.3 on PATH (pip install rerun-sdk==0.36.3)");
    assert!(String::from_utf8_lossy(&version.stdout).contains("0.36.3"));
    let dir = temp_dir("realserver");
    let args = ["--duration", "0.5", "--plant", "analytic"];
    let local = dir.join("local.rrd");
    let (out, _) = run(
        &[&args[..], &["--save", local.to_str().unwrap()]].concat(),
        &dir,
        None,
    );
    assert!(out.status.success());
    let expected = recording_chunks(&local).len();
    for trial in 0..3 {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let received = dir.join(format!("server_{trial}.rrd"));
        // Its own process group: `rerun` on PATH is often a Python launcher with the real
        // server as its child, and the whole group is stopped below.
        let mut command = Command::new("rerun");
        command
            .args([
                "--port",
                &port.to_string(),
                "--save",
                received.to_str().unwrap(),
            ])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped());
        #[cfg(unix)]
        {
            use std::os::unix::process::CommandExt;
            command.process_group(0);
        }
        let server = command.spawn().unwrap();
        let url = format!("rerun+http://127.0.0.1:{port}/proxy");
        let (out, _) = run(
            &[&args[..], &["--connect", &url, "--viewer-timeout", "20"]].concat(),
            &dir,
            None,
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("streamed the recording"), "{stdout}");
        // The server writes what it received as it arrives; give it a moment, then stop it
        // with SIGTERM (SIGINT is ignored by processes a non-interactive shell starts in the
        // background, as CI may), which lets it finish the file.
        std::thread::sleep(Duration::from_millis(500));
        let group = format!("-{}", server.id());
        let _ = Command::new("kill").args(["-TERM", "--", &group]).status();
        let deadline = Instant::now() + Duration::from_secs(30);
        let mut server = server;
        while server.try_wait().unwrap().is_none() {
            if Instant::now() > deadline {
                let _ = Command::new("kill").args(["-KILL", "--", &group]).status();
                panic!("the rerun server did not stop within 30 s of SIGTERM");
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let status = server.wait_with_output().unwrap();
        let server_log = String::from_utf8_lossy(&status.stderr);
        assert!(!server_log.contains("h2 protocol error"), "{server_log}");
        let got = recording_chunks(&received).len();
        assert_eq!(
            got, expected,
            "trial {trial}: {got} of {expected} chunks arrived"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Ctrl-C during a long simulation once lost the whole run. Now the runs stop at their next
/// control sample, what they recorded is saved (no temporary left behind), and the exit code
/// is 130, as for any program stopped by SIGINT.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_runs_and_saves_what_they_recorded() {
    let dir = temp_dir("sigint");
    let rrd = dir.join("long.rrd");
    let child = Command::new(VIEWER)
        .args([
            "--duration",
            "2000",
            "--plant",
            "analytic",
            "--log-rate",
            "50",
        ])
        .args(["--save", rrd.to_str().unwrap()])
        .current_dir(&dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(2));
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let started = Instant::now();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(started.elapsed() < Duration::from_secs(60));
    assert!(stderr.contains("INTERRUPTED at t ="), "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("saved the recording"));
    let (scalars, _) = decode_scalars(&rrd);
    let (t, _) = &scalars["/plots/e/joint1/proposed"];
    assert!(
        t.len() > 10 && *t.last().unwrap() < 2000.0,
        "{} samples",
        t.len()
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A prismatic joint's positions and errors are plotted in millimetres, a revolute joint's in
/// degrees: the logged desired position of each joint is the starter scenario's reference in
/// that unit.
#[test]
fn a_prismatic_joint_is_plotted_in_millimetres() {
    let dir = temp_dir("prismatic");
    let inertial = INERTIAL;
    let urdf = format!(
        r#"<robot name="turn_and_slide"><link name="base"/><link name="a">{inertial}</link><link name="b">{inertial}</link>
        <joint name="turn" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="2" effort="20"/></joint>
        <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3"/><axis xyz="1 0 0"/><limit lower="-0.2" upper="0.2" velocity="0.5" effort="100"/></joint>
        </robot>"#
    );
    let urdf_path = dir.join("turn_and_slide.urdf");
    std::fs::write(&urdf_path, urdf).unwrap();
    let rrd = dir.join("slide.rrd");
    let (out, _) = run(
        &[
            "--urdf",
            urdf_path.to_str().unwrap(),
            "--controller",
            "pd_gravity",
            "--duration",
            "0.2",
            "--save",
            rrd.to_str().unwrap(),
        ],
        &dir,
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (scalars, _) = decode_scalars(&rrd);
    let (scenario, _) =
        study::starter_scenario(&urdf_path, &[], &study::StarterOptions::default()).unwrap();
    let mut reference = control::Reference::zeros(2);
    for (joint, scale) in [(0, 180.0 / std::f64::consts::PI), (1, 1e3)] {
        let (times, q_d) = &scalars[&format!("/plots/q/joint{}/desired", joint + 1)];
        assert!(times.len() > 10);
        for (t, plotted) in times.iter().zip(q_d) {
            scenario.task.trajectory.sample(*t, &mut reference);
            let expected = reference.q[joint] * scale;
            assert!(
                (plotted - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                "joint {} at t = {t}: {plotted} against {expected}",
                joint + 1
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// docs/viewer.md quotes the size of the default paper recording (`cargo run -p viewer --
/// --save paper.rrd`): it is this build's, at the precision printed, so that the page cannot
/// drift as the recording gains or loses series.
/// The paper study recorded whole by the viewer, once for the tests that read it.
fn paper_recording() -> &'static Path {
    static RRD: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    RRD.get_or_init(|| {
        let dir = temp_dir("paper");
        let rrd = dir.join("paper.rrd");
        let (out, _) = run(&["--save", rrd.to_str().unwrap()], &dir, None);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        rrd
    })
}

/// Every chunk of the recording's blueprint, by entity path.
fn blueprint_chunks(path: &Path) -> BTreeMap<String, Vec<Chunk>> {
    let file = std::fs::File::open(path).unwrap();
    let mut chunks: BTreeMap<String, Vec<Chunk>> = BTreeMap::new();
    for msg in DecoderApp::decode_eager(std::io::BufReader::new(file)).unwrap() {
        let msg = msg.unwrap();
        let re_log_types::LogMsg::ArrowMsg(store, arrow) = &msg else {
            continue;
        };
        if !store.is_recording() {
            let chunk = Chunk::from_arrow_msg(arrow).unwrap();
            chunks
                .entry(chunk.entity_path().to_string())
                .or_default()
                .push(chunk);
        }
    }
    chunks
}

/// The first value of component `C` at `entity` in `chunks`.
fn component<C: rerun::Component + Clone>(
    chunks: &BTreeMap<String, Vec<Chunk>>,
    entity: &str,
    descriptor: rerun::ComponentDescriptor,
) -> Option<C> {
    chunks.get(entity)?.iter().find_map(|chunk| {
        chunk
            .iter_component::<C>(descriptor.component)
            .find_map(|values| values.first().cloned())
    })
}

/// The blueprint frames what the study shows: the proposed law's torque plot opens on its
/// band after the transient (read from the recorded band itself) and says so, with the start
/// (thousands of N m) outside; every plot places its legend; the 3D eye looks at the arms from
/// in front and above.
#[test]
fn the_blueprint_frames_the_plots_and_the_arms() {
    use rerun::external::re_sdk_types::blueprint::archetypes::{
        EyeControls3D, PlotLegend, ScalarAxis, ViewBlueprint,
    };
    use rerun::external::re_sdk_types::blueprint::components::{Corner2D, ViewClass};
    let rrd = paper_recording();
    let chunks = blueprint_chunks(rrd);
    let views: Vec<(String, String, String)> = chunks
        .keys()
        .filter(|e| e.starts_with("/view/") && e.matches('/').count() == 2)
        .map(|e| {
            let name: rerun::components::Name =
                component(&chunks, e, ViewBlueprint::descriptor_display_name()).unwrap();
            let class: ViewClass =
                component(&chunks, e, ViewBlueprint::descriptor_class_identifier()).unwrap();
            (e.clone(), name.to_string(), class.0.to_string())
        })
        .collect();
    let plots: Vec<_> = views.iter().filter(|v| v.2 == "TimeSeries").collect();
    // q, e and e after the transient per joint; s, tau and V_s per law; tau_p and ||s||.
    assert_eq!(plots.len(), 3 * 3 + 3 * 2 + 2, "{views:?}");
    for (entity, name, _) in &plots {
        let corner: Option<Corner2D> = component(
            &chunks,
            &format!("{entity}/PlotLegend"),
            PlotLegend::descriptor_corner(),
        );
        assert!(corner.is_some(), "{name}: no legend corner");
    }
    // The recorded band of the proposed law's torque, after t = 8 s and over the whole run.
    let (scalars, _) = decode_scalars(rrd);
    let (mut steady, mut whole) = ((f64::INFINITY, f64::NEG_INFINITY), 0.0f64);
    for (entity, (t, v)) in &scalars {
        if entity.starts_with("/plots/tau/proposed/")
            && (entity.ends_with("/min") || entity.ends_with("/max"))
        {
            for (t, v) in t.iter().zip(v) {
                whole = whole.max(v.abs());
                if *t >= 8.0 {
                    steady = (steady.0.min(*v), steady.1.max(*v));
                }
            }
        }
    }
    let (entity, name, _) = plots
        .iter()
        .find(|v| v.1.starts_with("proposed: tau"))
        .expect("the proposed law's torque plot");
    assert!(name.contains("zoomed to t > 8 s"), "{name}");
    let range: rerun::components::Range1D = component(
        &chunks,
        &format!("{entity}/ScalarAxis"),
        ScalarAxis::descriptor_range(),
    )
    .expect("a y range");
    let [lo, hi] = [range.0.0[0], range.0.0[1]];
    let span = steady.1 - steady.0;
    assert!(
        lo <= steady.0 && hi >= steady.1 && hi - lo <= 1.25 * span,
        "[{lo}, {hi}] for {steady:?}"
    );
    assert!(
        whole > 4.0 * hi.abs().max(lo.abs()),
        "the start, {whole} N m, is outside [{lo}, {hi}]"
    );
    // The errors' plots show the transient: no range set.
    let (e1, ..) = plots.iter().find(|v| v.1.starts_with("e1 [")).unwrap();
    assert!(!chunks.contains_key(&format!("{e1}/ScalarAxis")));
    let (scene, ..) = views.iter().find(|v| v.2 == "3D").unwrap();
    let eye = format!("{scene}/EyeControls3D");
    let position: rerun::components::Position3D =
        component(&chunks, &eye, EyeControls3D::descriptor_position()).unwrap();
    let target: rerun::components::Position3D =
        component(&chunks, &eye, EyeControls3D::descriptor_look_target()).unwrap();
    assert!(
        position.y() < target.y() && position.z() > target.z(),
        "{position:?} -> {target:?}"
    );
}

#[test]
fn the_documented_recording_size_is_the_recordings() {
    let rrd = paper_recording();
    let size = std::fs::metadata(rrd).unwrap().len() as f64 / 1e6;
    let page =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/viewer.md"))
            .unwrap();
    let quoted = page
        .split("`paper.rrd` is ")
        .nth(1)
        .and_then(|rest| rest.split(" MB").next())
        .expect("docs/viewer.md: `paper.rrd` is X MB");
    assert_eq!(
        quoted::as_quoted(size, quoted),
        quoted,
        "docs/viewer.md says paper.rrd is {quoted} MB; this build writes {size:.3} MB"
    );
}

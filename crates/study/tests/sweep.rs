//! Sweeps: cases reproducible from their index, the same rows whatever the thread count or
//! sharding, CSV that reads back to itself, and the settings doing what they say (a payload's
//! potential energy, scaled inertias, scaled gains) checked against the model directly.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

#[path = "../../../tests/support/robots.rs"]
mod robots;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use study::sweep::{Sweep, SweepOptions, merge_rows, plan, read_rows, rows_csv, run_sweep};

const SCENARIOS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/scenarios");

/// A sweep file beside the paper scenario (written to a folder of the test's own).
fn sweep(tag: &str, body: &str) -> Sweep {
    let dir = std::env::temp_dir().join(format!("smc_arm_sweep_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join("sweep.toml");
    let scenario = Path::new(SCENARIOS).join("paper.toml");
    let text = format!(
        "name = \"{tag}\"\nscenario = \"{}\"\n{body}",
        scenario.display()
    );
    std::fs::write(&path, &text).unwrap();
    Sweep::load(&path).unwrap()
}

const SMALL: &str = r#"
seed = 11
samples = 2
[[grid]]
key = "simulation.duration"
values = [0.2]
[[grid]]
key = "simulation.control_rate"
values = [5000.0, 20000.0]
[[grid]]
key = "controllers.proposed.kv_scale"
values = [0.5, 1.0]
[[random]]
key = "payload.mass"
uniform = [0.0, 2.0]
"#;

/// Every run of `s`, on every core, without interruption or progress.
fn run_all(s: &Sweep) -> Vec<study::sweep::SweepRow> {
    run_sweep(
        s,
        &SweepOptions::default(),
        &AtomicBool::new(false),
        &|_, _, _| {},
    )
    .unwrap()
}

/// Errors of the paper arm's revolute joints, rad, in degrees (as the rows write them).
fn deg(rad: &[f64]) -> Vec<f64> {
    rad.iter().map(|e| e.to_degrees()).collect()
}

fn no_wall(csv: &str) -> String {
    csv.lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn rows_do_not_depend_on_threads_or_shards_and_read_back() {
    let s = sweep("threads", SMALL);
    assert_eq!(s.cases(), 8);
    let stop = AtomicBool::new(false);
    let run = |threads: usize, shard: (usize, usize)| {
        let options = SweepOptions {
            threads,
            shard,
            ..SweepOptions::default()
        };
        run_sweep(&s, &options, &stop, &|_, _, _| {}).unwrap()
    };
    let one = run(1, (0, 1));
    assert_eq!(one.len(), 16, "8 cases x 2 controllers");
    let two = run(2, (0, 1));
    let csv = rows_csv(&s, &one);
    assert_eq!(no_wall(&csv), no_wall(&rows_csv(&s, &two)));
    // Every run alone (no lock-step batches): the same rows.
    let alone = run_sweep(
        &s,
        &SweepOptions {
            lanes: 1,
            ..SweepOptions::default()
        },
        &stop,
        &|_, _, _| {},
    )
    .unwrap();
    assert_eq!(no_wall(&csv), no_wall(&rows_csv(&s, &alone)));
    // Two shards merged: the unsharded file.
    let merged = merge_rows(&s, vec![run(2, (1, 2)), run(1, (0, 2))]).unwrap();
    assert_eq!(no_wall(&csv), no_wall(&rows_csv(&s, &merged)));
    // The CSV reads back to itself, byte for byte.
    assert_eq!(rows_csv(&s, &read_rows(&s, &csv).unwrap()), csv);
    // The fingerprint depends on what sets the rows, not on where the sweep file is.
    let moved = {
        let text = std::fs::read_to_string(&s.path).unwrap();
        let path = s.path.with_file_name("threads_moved.toml");
        std::fs::write(
            &path,
            text.replace("name = \"threads\"", "name = \"renamed\""),
        )
        .unwrap();
        Sweep::load(&path).unwrap()
    };
    assert_eq!(moved.fingerprint(), s.fingerprint());
    assert_eq!(rows_csv(&moved, &read_rows(&moved, &csv).unwrap()), csv);
    let mut other = s.clone();
    other.seed += 1;
    assert_ne!(other.fingerprint(), s.fingerprint());
    let e = read_rows(&other, &csv).unwrap_err();
    assert!(e.contains("another sweep") && e.contains("line 2"), "{e}");
    let mut gains = s.clone();
    gains.laws.reverse();
    assert_ne!(
        gains.fingerprint(),
        s.fingerprint(),
        "the controllers' order is a row's order"
    );
    // A resumed run skips what is done.
    let done: Vec<(usize, String)> = one[..5]
        .iter()
        .map(|r| (r.case, r.controller.clone()))
        .collect();
    let rest = run_sweep(
        &s,
        &SweepOptions {
            done,
            ..SweepOptions::default()
        },
        &stop,
        &|_, _, _| {},
    )
    .unwrap();
    assert_eq!(rest.len(), 11);
    let resumed = merge_rows(&s, vec![one[..5].to_vec(), rest]).unwrap();
    assert_eq!(no_wall(&csv), no_wall(&rows_csv(&s, &resumed)));
    // SFSSMC completes everywhere; the paper's gains of the proposed law need 20 kHz on this
    // arm (at 5 kHz they diverge within a millisecond, as the sampling study shows).
    for r in &one {
        let fast = r.values[1] == 20_000.0;
        if r.controller == "sfssmc" || fast {
            assert_eq!(r.status, "complete", "{csv}");
        } else {
            assert_eq!(r.status, "diverged", "{csv}");
        }
    }
    // Twice the same case from a fresh load: the same values.
    let again = sweep("threads", SMALL);
    for c in 0..8 {
        assert_eq!(s.case(c), again.case(c));
        let payload = s.case(c).values[3];
        assert!((0.0..=2.0).contains(&payload));
    }
    assert_ne!(
        s.case(0).values[3],
        s.case(1).values[3],
        "two draws per grid point"
    );
}

/// Cases that share the plant model run up to eight to a batch, across cases; a batch's rows are the
/// rows of its runs alone, bit for bit, whatever the lanes, threads or shards, including runs
/// that diverge beside runs that complete (initial offsets beyond the proposed law's basin).
#[test]
fn batched_rows_equal_the_runs_alone() {
    let s = sweep(
        "batched",
        r#"
seed = 5
samples = 7
[[grid]]
key = "simulation.duration"
values = [0.15]
[[random]]
key = "initial_state.q_offset_deg"
uniform = [-16.0, 16.0]
[[random]]
key = "measurement_noise.q"
uniform = [0.0, 2e-3]
"#,
    );
    let stop = AtomicBool::new(false);
    let run = |lanes: usize, threads: usize, shard: (usize, usize)| {
        let options = SweepOptions {
            lanes,
            threads,
            shard,
            ..SweepOptions::default()
        };
        run_sweep(&s, &options, &stop, &|_, _, _| {}).unwrap()
    };
    let alone = rows_csv(&s, &run(1, 1, (0, 1)));
    let column = alone
        .lines()
        .next()
        .and_then(|h| h.split(',').position(|c| c == "status"))
        .unwrap();
    let statuses: Vec<&str> = alone
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(column).unwrap_or(""))
        .collect();
    assert!(
        alone.contains("diverged") && alone.contains("complete"),
        "the draws were meant to mix divergence and completion:\n{alone}"
    );
    for (lanes, threads) in [(8, 1), (8, 2), (5, 2), (4, 1), (3, 2), (2, 1)] {
        let batched = rows_csv(&s, &run(lanes, threads, (0, 1)));
        assert_eq!(
            no_wall(&alone),
            no_wall(&batched),
            "{lanes} lanes, {threads} threads"
        );
    }
    let merged = merge_rows(
        &s,
        vec![run(4, 2, (0, 3)), run(4, 1, (1, 3)), run(4, 2, (2, 3))],
    )
    .unwrap();
    assert_eq!(
        no_wall(&alone),
        no_wall(&rows_csv(&s, &merged)),
        "{statuses:?}"
    );
}

#[test]
fn a_payload_adds_its_potential_energy_and_scaling_scales_h() {
    let model = dynamics::sample::crs_a465().unwrap();
    let last = model.dof() - 1;
    let com = model.joints()[last].inertia.com;
    let mass = 2.5;
    let loaded = model.with_payload(last, mass, com).unwrap();
    let scaled = model.with_scaled_inertia(1.2).unwrap();
    let mut data = dynamics::Data::new(&model);
    let g = model.world_gravity().norm();
    for q in [[0.0, 0.3, 0.6], [1.0, -0.4, 1.2], [-2.0, 0.9, -0.3]] {
        // The payload's potential energy: m g times the height of the last body's COM.
        model.forward_kinematics(&mut data, &q).unwrap();
        let z = data.bodies()[last].world_com.z;
        let v0 = model.potential_energy(&mut data, &q).unwrap();
        let v1 = loaded.potential_energy(&mut data, &q).unwrap();
        assert!((v1 - v0 - mass * g * z).abs() < 1e-9, "{v1} {v0} {z}");
        // Every inertial parameter times 1.2: H and g times 1.2 (the A465 has no armature).
        let h0 = model.crba(&mut data, &q).unwrap().clone();
        let h1 = scaled.crba(&mut data, &q).unwrap().clone();
        assert!((h1 - h0 * 1.2).abs().max() < 1e-12);
    }
    assert!(model.with_scaled_inertia(0.0).is_err());
    assert!(model.with_payload(last, -1.0, com).is_err());
}

/// An isotropic payload inertia J about the payload's centre adds exactly J to the last
/// joint's diagonal of H (its projection on any unit axis is J), whatever the posture; a
/// damping scale scales D and nothing else.
#[test]
fn a_payload_inertia_adds_to_h_and_a_friction_error_scales_d() {
    let model = dynamics::sample::crs_a465().unwrap();
    let last = model.dof() - 1;
    let com = model.joints()[last].inertia.com;
    let j = 0.04;
    let loaded = model.with_payload_body(last, 0.0, com, j).unwrap();
    let mut data = dynamics::Data::new(&model);
    for q in [[0.0, 0.3, 0.6], [1.0, -0.4, 1.2], [-2.0, 0.9, -0.3]] {
        let h0 = model.crba(&mut data, &q).unwrap().clone();
        let h1 = loaded.crba(&mut data, &q).unwrap().clone();
        assert!((h1[(last, last)] - h0[(last, last)] - j).abs() < 1e-12);
    }
    assert!(model.with_payload_body(last, 1.0, com, -1.0).is_err());
    let rough = model.with_scaled_damping(1.5).unwrap();
    let d0 = model.damping();
    assert!(d0.iter().any(|d| *d > 0.0));
    for (a, b) in rough.damping().iter().zip(&d0) {
        assert_eq!(*a, 1.5 * b);
    }
    assert!(model.with_scaled_damping(-0.5).is_err());
}

/// A friction error of the controllers' model changes SFSSMC (which compensates D0 dq) and not
/// the model-free proposed law; a payload inertia changes both (it is in the plant).
#[test]
fn model_errors_reach_only_the_laws_that_use_the_model() {
    let s = sweep(
        "friction",
        r#"
[[grid]]
key = "simulation.duration"
values = [0.3]
[[grid]]
key = "model_error.friction"
values = [0.0, 1.0]
[[grid]]
key = "payload.inertia"
values = [0.0, 0.05]
"#,
    );
    let rows = run_all(&s);
    let find = |ctrl: &str, friction: f64, inertia: f64| {
        rows.iter()
            .find(|r| r.controller == ctrl && r.values[1] == friction && r.values[2] == inertia)
            .unwrap()
    };
    for ctrl in ["proposed", "sfssmc"] {
        for friction in [0.0, 1.0] {
            assert_ne!(
                find(ctrl, friction, 0.0).rmse,
                find(ctrl, friction, 0.05).rmse
            );
        }
    }
    assert_eq!(
        find("proposed", 0.0, 0.0).rmse,
        find("proposed", 1.0, 0.0).rmse
    );
    assert_ne!(find("sfssmc", 0.0, 0.0).rmse, find("sfssmc", 1.0, 0.0).rmse);
}

#[test]
fn sweep_files_are_checked_with_clear_errors() {
    let dir = std::env::temp_dir().join(format!("smc_arm_sweep_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = Path::new(SCENARIOS).join("paper.toml");
    let head = format!("name = \"bad\"\nscenario = \"{}\"\n", scenario.display());
    for (body, needle) in [
        (
            "[[grid]]\nkey = \"simulation.speed\"\nvalues = [1.0]\n",
            "simulation.duration",
        ),
        (
            "[[grid]]\nkey = \"controllers.magic.kv\"\nvalues = [1.0]\n",
            "proposed, sfssmc",
        ),
        (
            "[[grid]]\nkey = \"simulation.control_rate\"\nvalues = []\n",
            "grid[0]",
        ),
        (
            "[[random]]\nkey = \"payload.mass\"\nuniform = [2.0, 1.0]\n",
            "low <= high",
        ),
        ("samples = 0\n", "samples"),
        // Work bounded before anything is built: an axis of 10^9 or i64::MAX values, and
        // 10^8 samples, are refused as they are read (they allocated gigabytes, or panicked).
        (
            "[[grid]]\nkey = \"simulation.duration\"\nfrom = 1.0\nto = 2.0\ncount = 1000000000\n",
            "grid[0].count",
        ),
        (
            "[[grid]]\nkey = \"simulation.duration\"\nfrom = 1.0\nto = 2.0\ncount = 9223372036854775807\n",
            "at most 10000000",
        ),
        ("samples = 100000000\n", "samples"),
        // Two axes on one key: the first axis's column would be false.
        (
            "[[grid]]\nkey = \"simulation.duration\"\nvalues = [1.0]\n[[random]]\nkey = \"simulation.duration\"\nuniform = [1.0, 2.0]\n",
            "axis 1 sets it",
        ),
        ("plant = \"mujoco\"\n", "analytic"),
        ("speed = 3\n", "unknown field"),
        // A label twice in `controllers`: two rows of one (case, label) could not be told apart.
        (
            "controllers = [\"sfssmc\", \"proposed\", \"sfssmc\"]\n",
            "listed twice",
        ),
    ] {
        let path = dir.join("bad.toml");
        std::fs::write(&path, format!("{head}{body}")).unwrap();
        let e = Sweep::load(&path).unwrap_err().to_string();
        assert!(e.contains(needle) && e.contains("bad.toml"), "{body}: {e}");
    }
    // A name that is not one plain path component (the default output folder is
    // sweep_<name>): refused, so that no sweep file writes outside the current folder.
    for name in ["x/../../../escaped", "..", "", "a b", "tab\t"] {
        let path = dir.join("bad.toml");
        std::fs::write(
            &path,
            head.replace("name = \"bad\"", &format!("name = {name:?}")),
        )
        .unwrap();
        let e = Sweep::load(&path).unwrap_err().to_string();
        assert!(e.contains("`name`") || e.contains("name"), "{name}: {e}");
        assert!(
            e.contains("one to 100") || e.contains("1 to 100"),
            "{name}: {e}"
        );
    }
    // A gain that the law does not have: an error when the file is read.
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        format!("{head}[[grid]]\nkey = \"controllers.sfssmc.kv_scale\"\nvalues = [2.0]\n"),
    )
    .unwrap();
    let e = Sweep::load(&path).unwrap_err().to_string();
    assert!(e.contains("no gain `kv`"), "{e}");
}

/// A sweep's rows equal the same cases written as scenario files by hand (duration, control
/// rate, K_v and the initial offset edited in the paper scenario's text) and run through the
/// study one by one: the same numbers to the last digit.
#[test]
fn a_sweep_equals_its_cases_run_one_by_one() {
    let s = sweep(
        "by_hand",
        r#"
[[grid]]
key = "simulation.duration"
values = [0.25]
[[grid]]
key = "simulation.control_rate"
values = [10000.0, 20000.0]
[[grid]]
key = "controllers.proposed.kv_scale"
values = [0.5]
[[grid]]
key = "initial_state.q_offset_deg"
values = [-5.0, -10.0]
"#,
    );
    let rows = run_all(&s);
    assert_eq!(rows.len(), 8);
    let text = std::fs::read_to_string(Path::new(SCENARIOS).join("paper.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("smc_arm_sweep_by_hand_{}", std::process::id()));
    for r in &rows {
        let (rate, offset) = (r.values[1], r.values[3]);
        let urdf = Path::new(SCENARIOS).join("../crs_a465/crs_a465.urdf");
        let edited = text
            .replace(
                "urdf = \"../crs_a465/crs_a465.urdf\"",
                &format!("urdf = \"{}\"", urdf.display()),
            )
            .replace("duration = 10.0", "duration = 0.25")
            .replace(
                "control_rate = 20000.0",
                &format!("control_rate = {rate:.1}"),
            )
            .replace("transient_end = 8.0", "transient_end = 0.2")
            .replace("kv = [700.0, 200.0, 200.0]", "kv = [350.0, 100.0, 100.0]")
            .replace(
                "q_offset_deg = -10.0",
                &format!("q_offset_deg = {offset:.1}"),
            );
        assert_ne!(edited, text);
        let path = dir.join(format!("case_{}.toml", r.case));
        std::fs::write(&path, edited).unwrap();
        let scenario = study::Scenario::load(&path).unwrap();
        let runs = study::run_controllers(
            &scenario,
            &scenario.controllers,
            study::PlantKind::Analytic,
            &scenario.config,
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap();
        let run = runs
            .iter()
            .find(|run| run.controller == r.controller)
            .unwrap();
        assert_eq!(run.is_complete(), r.status == "complete", "case {}", r.case);
        assert_eq!(
            deg(&run.metrics.rmse),
            r.rmse,
            "case {} {}",
            r.case,
            r.controller
        );
        assert_eq!(run.metrics.rms_tau, r.rms_tau);
        assert_eq!(deg(&run.metrics.max_abs_e_after), r.max_e_after);
    }
}

/// The Arrow IPC file reads back (with arrow's own reader) to the rows: the same columns as
/// the CSV, typed, absent values as nulls, every number bit for bit.
#[test]
fn the_arrow_file_reads_back_to_the_rows() {
    use arrow_array::{Array, Float64Array, StringArray, UInt64Array};
    let s = sweep("arrow", SMALL);
    let rows = run_all(&s);
    let bytes = study::sweep::rows_arrow(&s, &rows).unwrap();
    assert_eq!(&bytes[..6], b"ARROW1", "the Arrow IPC file magic");
    let reader = arrow_ipc::reader::FileReader::try_new(std::io::Cursor::new(bytes), None).unwrap();
    let schema = reader.schema();
    assert_eq!(
        schema.metadata().get("sweep").map(String::as_str),
        Some("arrow")
    );
    let csv = rows_csv(&s, &rows);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(names, header);
    let batches: Vec<_> = reader.map(|b| b.unwrap()).collect();
    assert_eq!(batches.len(), 1);
    let b = &batches[0];
    assert_eq!(b.num_rows(), rows.len());
    let col = |name: &str| b.column(schema.index_of(name).unwrap()).clone();
    let case = col("case");
    let case = case.as_any().downcast_ref::<UInt64Array>().unwrap();
    let controller = col("controller");
    let controller = controller.as_any().downcast_ref::<StringArray>().unwrap();
    let payload = col("payload.mass");
    let payload = payload.as_any().downcast_ref::<Float64Array>().unwrap();
    let stop_t = col("stop_t_s");
    let stop_t = stop_t.as_any().downcast_ref::<Float64Array>().unwrap();
    let rmse2 = col("rmse_deg_2");
    let rmse2 = rmse2.as_any().downcast_ref::<Float64Array>().unwrap();
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(case.value(k), r.case as u64);
        assert_eq!(controller.value(k), r.controller);
        assert_eq!(payload.value(k).to_bits(), r.values[3].to_bits());
        assert_eq!(stop_t.is_null(k), r.stop_t.is_none());
        if let Some(t) = r.stop_t {
            assert_eq!(stop_t.value(k), t);
        }
        assert_eq!(rmse2.value(k).to_bits(), r.rmse[1].to_bits());
    }
    assert!(
        rows.iter().any(|r| r.stop_t.is_some()) && rows.iter().any(|r| r.stop_t.is_none()),
        "both nulls and values are exercised"
    );
}

/// The sweep's figures: a PNG of the stated size with something drawn, and an SVG whose text
/// holds the axis keys, for each varying axis, plus the stability map of the two grid axes.
#[test]
fn sweep_figures_are_written_for_each_axis_and_the_map() {
    let s = sweep("figures", SMALL);
    let rows = run_all(&s);
    let dir = std::env::temp_dir().join(format!("smc_arm_sweep_figures_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let written = study::figure::sweep_figures(&s, &rows, &dir).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // The duration takes one value: no figure of it.
    for stem in [
        "axis2_simulation_control_rate",
        "axis3_controllers_proposed_kv_scale",
        "axis4_payload_mass",
        "rmse_distribution",
        "stability_map",
    ] {
        assert!(names.contains(&format!("{stem}.png")), "{names:?}");
        assert!(names.contains(&format!("{stem}.svg")), "{names:?}");
    }
    assert!(!names.iter().any(|n| n.contains("duration")));
    let png = image::open(dir.join("axis2_simulation_control_rate.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(png.dimensions(), (1400, 900));
    let colours: std::collections::HashSet<[u8; 3]> = png.pixels().map(|p| p.0).collect();
    assert!(
        colours.len() > 20,
        "more than a blank page: {} colours",
        colours.len()
    );
    let svg = std::fs::read_to_string(dir.join("stability_map.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("simulation.control_rate (Hz)"));
    assert!(
        svg.contains("diverged"),
        "the proposed law diverges at 5 kHz"
    );
}

/// A robot with a prismatic joint (the 7-joint test arm's fourth): its columns name the unit of
/// each joint's figures (`rmse_mm_4`, `rms_tau_N_4` beside `rmse_deg_3`, `rms_tau_Nm_3`), and
/// each row holds its run's SI metrics in those units (mm = 1000 m, deg = 180/pi rad), read
/// back bit for bit.
#[test]
fn a_prismatic_joint_is_written_in_its_own_units() {
    let dir = std::env::temp_dir().join(format!("smc_arm_sweep_prismatic_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("seven_joint_arm.urdf");
    std::fs::write(&urdf, robots::seven_joint_arm()).unwrap();
    let options = study::StarterOptions {
        duration: 0.25,
        ..study::StarterOptions::default()
    };
    let (scenario, text) = study::starter_scenario(&urdf, &[], &options).unwrap();
    let scenario_path = dir.join("scenario.toml");
    std::fs::write(&scenario_path, &text).unwrap();
    let sweep_path = dir.join("sweep.toml");
    std::fs::write(
        &sweep_path,
        format!(
            "name = \"prismatic\"\nscenario = \"{}\"\n[[grid]]\nkey = \"simulation.duration\"\nvalues = [0.25]\n",
            scenario_path.display()
        ),
    )
    .unwrap();
    let s = Sweep::load(&sweep_path).unwrap();
    let rows = run_all(&s);
    let csv = rows_csv(&s, &rows);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for name in [
        "rmse_deg_3",
        "rmse_mm_4",
        "max_e_after_mm_4",
        "rms_tau_Nm_3",
        "rms_tau_N_4",
        "max_tau_N_4",
        "tv_tau_N_per_s_4",
        "rmse_deg_5",
    ] {
        assert!(header.contains(&name), "{name} in {header:?}");
    }
    assert!(!header.contains(&"rmse_deg_4") && !header.contains(&"rms_tau_Nm_4"));
    let runs = study::run_controllers(
        &scenario,
        &scenario.controllers,
        study::PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(rows.len(), runs.len());
    for (row, run) in rows.iter().zip(&runs) {
        assert_eq!(row.controller, run.controller);
        for i in 0..7 {
            let scale = if i == 3 {
                1e3
            } else {
                180.0 / std::f64::consts::PI
            };
            let expected = run.metrics.rmse[i] * scale;
            assert!(
                (row.rmse[i] - expected).abs() <= 1e-12 * expected.abs(),
                "{} joint {}: {} against {expected}",
                row.controller,
                i + 1,
                row.rmse[i]
            );
            assert_eq!(row.rms_tau[i], run.metrics.rms_tau[i]);
        }
    }
    assert_eq!(
        no_wall(&rows_csv(&s, &read_rows(&s, &csv).unwrap())),
        no_wall(&csv)
    );
    let summary = study::sweep::summary_json(&s, &rows);
    // The one-number figures are over the revolute joints, in degrees.
    let first = &s.laws[0].0;
    assert!(
        summary["overall"][first]["rmse_mean_deg"]["n"].is_number(),
        "{summary}"
    );
}

/// `simulation.saturation` clamps every joint's torque at its multiple of the URDF's effort,
/// and `perturbation.step` adds a step of a fraction of the effort at half the run, which moves
/// the error after it and not before; batched and alone give the same rows.
#[test]
fn saturation_and_a_step_disturbance_do_what_they_say() {
    let s = sweep(
        "saturation_step",
        r#"
seed = 2
[[grid]]
key = "simulation.duration"
values = [0.4]
[[grid]]
key = "simulation.saturation"
values = [0.0, 0.5]
[[grid]]
key = "perturbation.step"
values = [0.0, 0.3]
"#,
    );
    let effort: Vec<f64> = s
        .scenario
        .model
        .joints()
        .iter()
        .map(|j| j.limits.effort)
        .collect();
    let stop = AtomicBool::new(false);
    let run = |lanes: usize| {
        let options = SweepOptions {
            lanes,
            ..SweepOptions::default()
        };
        run_sweep(&s, &options, &stop, &|_, _, _| {}).unwrap()
    };
    let rows = run(1);
    assert_eq!(
        no_wall(&rows_csv(&s, &rows)),
        no_wall(&rows_csv(&s, &run(8)))
    );
    let at = |controller: &str, saturation: f64, step: f64| {
        rows.iter()
            .find(|r| {
                r.controller == controller && r.values[1] == saturation && r.values[2] == step
            })
            .unwrap()
    };
    for (label, _) in &s.laws {
        let free = at(label, 0.0, 0.0);
        let clamped = at(label, 0.5, 0.0);
        // The paper's law asks for hundreds of N m at the start: far beyond half the rating.
        if label == "proposed" {
            assert!(free.max_tau.iter().zip(&effort).any(|(t, e)| *t > 0.5 * e));
        }
        for (t, e) in clamped.max_tau.iter().zip(&effort) {
            assert!(*t <= 0.5 * e * (1.0 + 1e-12), "{label}: {t} > {}", 0.5 * e);
        }
        // The step starts at 0.2 s; the RMSE over the whole run changes, the run completes.
        let stepped = at(label, 0.0, 0.3);
        assert_eq!(stepped.status, "complete", "{label}");
        assert_ne!(stepped.rmse, free.rmse, "{label}");
    }
    // A negative multiple is refused when the case is built: the rows say so.
    let bad = Sweep::load(write_sweep_file(
        "saturation_bad",
        "[[grid]]\nkey = \"simulation.saturation\"\nvalues = [-1.0]\n",
    ))
    .unwrap();
    let rows = run_sweep(&bad, &SweepOptions::default(), &stop, &|_, _, _| {}).unwrap();
    assert!(!rows.is_empty());
    for r in &rows {
        assert!(
            r.status == "invalid" && r.reason.contains("Saturation"),
            "{r:?}"
        );
    }
}

/// The path of a sweep file beside the paper scenario.
fn write_sweep_file(tag: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smc_arm_sweep_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sweep.toml");
    let scenario = Path::new(SCENARIOS).join("paper.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"{tag}\"\nscenario = \"{}\"\n{body}",
            scenario.display()
        ),
    )
    .unwrap();
    path
}

/// A sweep of fewer runs than lanes x threads is batched narrower, so that every thread has a
/// batch (a tune's generation of 7 to 12 candidates in one batch of 8 kept one core of two
/// idle); the rows are those of runs alone.
#[test]
fn a_small_sweep_gives_every_thread_a_batch() {
    let s = sweep(
        "small_batches",
        r#"
[[grid]]
key = "simulation.duration"
values = [0.05]
[[grid]]
key = "payload.mass"
values = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
"#,
    );
    let options = |threads: usize, lanes: usize| SweepOptions {
        threads,
        lanes,
        ..SweepOptions::default()
    };
    // 7 cases x the paper's 2 laws: two batches of 7 on one thread, four on four.
    assert_eq!(plan(&s, &options(1, 8)).unwrap().batches(), 2);
    assert_eq!(plan(&s, &options(4, 8)).unwrap().batches(), 4);
    let stop = AtomicBool::new(false);
    let rows = |o: SweepOptions| run_sweep(&s, &o, &stop, &|_, _, _| {}).unwrap();
    let (wide, alone) = (rows(options(4, 8)), rows(options(1, 1)));
    assert_eq!(wide.len(), 14);
    for (a, b) in wide.iter().zip(&alone) {
        assert_eq!(
            (&a.controller, &a.rmse, &a.tv_tau),
            (&b.controller, &b.rmse, &b.tv_tau)
        );
    }
}

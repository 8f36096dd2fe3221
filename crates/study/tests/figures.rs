//! Figures: the paper's figures from a short study, every file written with the stated size
//! and content; decimation keeps every bin's extremes in time order.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use study::figure::{decimate, paper_figures};

#[test]
fn decimation_keeps_extremes_in_time_order() {
    // A chattering signal: a slow sine plus a one-sample spike every 97 samples.
    let points: Vec<(f64, f64)> = (0..100_000)
        .map(|k| {
            let t = k as f64 * 1e-4;
            let spike = if k % 97 == 0 { 5.0 } else { 0.0 };
            (t, t.sin() + spike)
        })
        .collect();
    let kept = decimate(&points, 500);
    assert!(kept.len() <= 1000 && kept.len() >= 500, "{}", kept.len());
    assert!(kept.windows(2).all(|w| w[0].0 < w[1].0), "time order");
    let max = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MIN, f64::max);
    let min = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MAX, f64::min);
    assert_eq!(max(&kept), max(&points));
    assert_eq!(min(&kept), min(&points));
    // Every kept point is one of the originals.
    assert!(kept.iter().all(|p| points.contains(p)));
    // Short series are kept whole.
    assert_eq!(decimate(&points[..10], 500), points[..10].to_vec());
}

#[test]
fn the_paper_figures_are_written_from_a_study() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenarios/paper.toml"
    );
    let mut scenario = study::Scenario::load(path).unwrap();
    scenario.set_duration(0.4).unwrap();
    let runs = study::run_controllers(
        &scenario,
        &scenario.controllers,
        study::PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("smc_arm_paper_figures_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let written = paper_figures(
        &runs,
        &scenario.model,
        scenario.config.transient_end,
        &study::PAPER_TABLE_I,
        &dir,
    )
    .unwrap();
    assert_eq!(
        written.len(),
        12,
        "six figures, PNG and SVG each: {written:?}"
    );
    let fig2 = image::open(dir.join("fig2_errors.png")).unwrap().to_rgb8();
    assert_eq!(fig2.dimensions(), (1400, 80 + 220 * 3));
    // Both controllers' colours are on the page.
    let has = |c: [u8; 3]| fig2.pixels().any(|p| p.0 == c);
    assert!(has([31, 119, 180]) && has([255, 127, 14]));
    let svg = std::fs::read_to_string(dir.join("fig1_positions.svg")).unwrap();
    for text in ["Fig. 1", "q_d", "proposed", "sfssmc", "q1 (deg)", "t (s)"] {
        assert!(svg.contains(text), "{text}");
    }
    let table = std::fs::read_to_string(dir.join("table1_rmse.svg")).unwrap();
    assert!(table.contains("sfssmc (paper)") && table.contains("1.051"));
    // The measured RMSE is printed on its bar, to three decimals.
    let rmse = runs[0].metrics.rmse[0].to_degrees();
    assert!(table.contains(&format!("{rmse:.3}")));
    // Without published values, no Table I figure.
    let other = dir.join("no_paper");
    std::fs::create_dir_all(&other).unwrap();
    let written = paper_figures(&runs, &scenario.model, 0.3, &[], &other).unwrap();
    assert_eq!(written.len(), 10);
}

/// Figures of no rows (a sweep read back from an empty merge, say) are drawn, not a panic.
#[test]
fn sweep_figures_of_no_rows_are_drawn() {
    let dir = std::env::temp_dir().join(format!("smc_arm_empty_figures_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sweep.toml");
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenarios/paper.toml"
    );
    std::fs::write(
        &path,
        format!(
            "name = \"empty\"\nscenario = \"{scenario}\"\nsamples = 3\n\
             [[grid]]\nkey = \"simulation.control_rate\"\nvalues = [5000.0, 20000.0]\n\
             [[grid]]\nkey = \"controllers.proposed.kv_scale\"\nvalues = [0.5, 1.0]\n\
             [[random]]\nkey = \"payload.mass\"\nuniform = [0.0, 1.0]\n"
        ),
    )
    .unwrap();
    let sweep = study::sweep::Sweep::load(&path).unwrap();
    let written = study::figure::sweep_figures(&sweep, &[], &dir).unwrap();
    assert_eq!(
        written.len(),
        2 * 5,
        "three axes, the distribution and the map"
    );
}

//! The paper's scenario on the analytic plant: convergence, reaching, Theorem 3.1,
//! determinism, divergence at a low sampling rate; computed torque against its linear closed
//! loop.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use control::{AnalyticPlant, LawConfig, Run, SimulationConfig, SimulationError, simulate};
use study::{PlantKind, Scenario};

#[path = "../../../tests/support/quoted.rs"]
mod quoted;
use quoted::as_quoted;
#[path = "../../../tests/support/pages.rs"]
mod pages;
use pages::{row, section};

fn paper() -> Scenario {
    Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenarios/paper.toml"
    ))
    .unwrap()
}

/// Every controller of the scenario on the analytic plant.
fn run_all(scenario: &Scenario) -> Vec<Run> {
    study::run_controllers(
        scenario,
        &scenario.controllers,
        PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
}

/// One controller on the analytic plant, complete or stopped.
fn run_one(scenario: &Scenario, law: &LawConfig, config: &SimulationConfig) -> Run {
    study::run_controllers(
        scenario,
        std::slice::from_ref(law),
        PlantKind::Analytic,
        config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
    .remove(0)
}

#[test]
fn paper_scenario_converges_reaches_and_is_deterministic() {
    let scenario = paper();
    let results = run_all(&scenario);
    assert_eq!(results.len(), 2);
    for r in &results {
        assert!(r.is_complete(), "{:?}", r.stop);
        // The errors converge: max |e| over the last 2 s below 0.25 deg on every joint.
        for (i, e) in r.metrics.max_abs_e_after.iter().enumerate() {
            let e = e.to_degrees();
            assert!(
                e < 0.25,
                "{}: joint {i} max |e| after 8 s = {e} deg",
                r.controller
            );
        }
        // The initial 10 deg error decays: RMSE between 0.3 and 2 deg (Table I's order).
        for e in r.metrics.rmse.iter().map(|e| e.to_degrees()) {
            assert!(e > 0.3 && e < 2.0, "{}: RMSE {e} deg", r.controller);
        }
        assert!(
            r.metrics.reach_time_s.is_some(),
            "{} never settles in its band",
            r.controller
        );
        assert_eq!(r.recording.len(), 10_000);
    }
    // Bit-identical on a second run.
    let again = run_all(&scenario);
    for (a, b) in results.iter().zip(&again) {
        assert_eq!(a.recording, b.recording);
        assert_eq!(a.metrics, b.metrics);
    }
}

#[test]
fn reaching_happens_before_theorem_3_1_bound_when_its_condition_holds() {
    // With the paper's 10 deg initial error, (12) asks for k_v > 2400 N m and fails for
    // Kv = diag(700, 200, 200). With a 0.5 deg initial error it holds; then s must reach its
    // band before T_max.
    let mut scenario = paper();
    let bounds = study::model_bounds(&scenario, &std::sync::atomic::AtomicBool::new(false))
        .unwrap()
        .unwrap();
    let paper_theorem = study::theorem_report(&scenario, &bounds).unwrap();
    assert!(!paper_theorem.figures.condition_12);
    assert!(paper_theorem.figures.t_max.is_none());
    let mut r0 = control::Reference::zeros(3);
    scenario.task.trajectory.sample(0.0, &mut r0);
    scenario.task.q0 = r0.q.iter().map(|q| q - 0.5f64.to_radians()).collect();
    scenario.config.duration = 2.0;
    scenario.config.transient_end = 1.0;
    let th = study::theorem_report(&scenario, &bounds).unwrap();
    assert!(th.figures.condition_12, "{:?}", th.figures);
    let t_max = th.figures.t_max.unwrap();
    let law = scenario.controller("proposed").unwrap();
    let r = run_one(&scenario, law, &scenario.config)
        .completed()
        .unwrap();
    let reach = r.metrics.reach_time_s.expect("reaches its band");
    assert!(reach < t_max, "reached at {reach} s, T_max = {t_max} s");
}

#[test]
fn paper_gains_diverge_at_1_khz_with_a_clear_error() {
    let scenario = paper();
    let mut config = scenario.config.clone();
    config.control_period = 1e-3;
    config.duration = 2.0;
    let law = scenario.controller("proposed").unwrap();
    let run = run_one(&scenario, law, &config);
    let source = run.stop.as_ref().expect("the run stops");
    let t = source.diverged_at().expect("a divergence");
    assert!(t > 0.0 && t < 2.0);
    assert!(source.to_string().contains("diverged") || source.to_string().contains("non-finite"));
    // What was recorded up to the stop is kept, and the stop is the last event.
    assert!(!run.recording.is_empty());
    assert!(run.recording.t.iter().all(|&s| s <= t));
    assert!(run.events.last().is_some_and(|e| e.is_stop()));
}

#[test]
fn computed_torque_follows_its_linear_closed_loop() {
    // With the exact model each joint is a double integrator e'' = u driven by the held
    // u_k = -Kp e_k - Kd de_k (up to the change of H and the bias within one 0.1 ms period):
    // e_k+1 = e_k + T de_k + T^2/2 u_k, de_k+1 = de_k + T u_k. In continuous time, Kp = 100,
    // Kd = 20 is critically damped, e(t) = e0 (1 + 10 t) exp(-10 t).
    let text = format!(
        r#"name = "ct"
[model]
urdf = "{}/../../assets/crs_a465/crs_a465.urdf"
[trajectory]
kind = "constant"
q = [0.2, 0.3, 0.4]
[initial_state]
q_offset_deg = 5.0
dq_offset = 0.0
[simulation]
duration = 1.0
control_rate = 10000.0
record_rate = 1000.0
max_speed = 50.0
transient_end = 0.5
reach_band = 0.01
[[controllers]]
law = "computed_torque"
kp = 100.0
kd = 20.0
lambda = 10.0
[plant.analytic]
step = 1e-4
"#,
        env!("CARGO_MANIFEST_DIR")
    );
    let scenario = Scenario::from_toml(&text, std::path::Path::new("ct.toml")).unwrap();
    let r = run_one(&scenario, &scenario.controllers[0], &scenario.config)
        .completed()
        .unwrap();
    let e0 = 5f64.to_radians();
    let period = 1e-4;
    let (mut e, mut de) = (e0, 0.0);
    let mut discrete = Vec::new();
    for _ in 0..10_000 {
        discrete.push(e);
        let u = -100.0 * e - 20.0 * de;
        e += period * de + 0.5 * period * period * u;
        de += period * u;
    }
    let mut worst = [0.0f64; 3];
    for (k, &t) in r.recording.t.iter().enumerate() {
        let expected = discrete[k * 10];
        let continuous = e0 * (1.0 + 10.0 * t) * (-10.0 * t).exp();
        assert!((expected - continuous).abs() < 5e-4 * e0);
        for (i, w) in worst.iter_mut().enumerate() {
            let got = r.recording.e[3 * k + i];
            *w = w.max((got - expected).abs() / e0);
        }
    }
    // What remains is the hold of the nonlinear terms: g(q) and H(q) change within a period
    // while tau is held, an acceleration error of about |dg/dt| (T/2) / H ~ 1e-2 rad/s^2 in the
    // transient, i.e. ~1e-5 rad (1.5e-4 e0) over its 0.1 s.
    for (i, w) in worst.iter().enumerate() {
        assert!(*w < 3e-4, "joint {i}: worst |e - e_linear| = {w} e0");
    }
    // And the loop did converge (the test is not passing on a frozen arm).
    let last = r.recording.e[r.recording.e.len() - 3..].to_vec();
    assert!(last.iter().all(|e| e.abs() < 1e-3 * e0), "{last:?}");
}

#[test]
fn bad_configs_are_errors() {
    let scenario = paper();
    let mut plant = AnalyticPlant::new(scenario.model.clone(), 25e-6).unwrap();
    let mut c = scenario.controllers[0].build(&scenario.model).unwrap();
    let mut config = scenario.config.clone();
    config.control_period = 0.0;
    let e = simulate(
        &mut plant,
        c.as_mut(),
        &scenario.task,
        &config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            SimulationError::Config {
                field: "control_period",
                ..
            }
        ),
        "{e}"
    );
}

/// The cells of the row of the Markdown tables in `text` that starts with `label`.
/// The paper scenario with a `[[controllers]]` table naming only its law (its default
/// gains) for each of `laws`, after the paper's own two laws when `keep_paper_laws`.
fn paper_with_defaults(laws: &[&str], keep_paper_laws: bool) -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenarios/paper.toml"
    );
    let toml = std::fs::read_to_string(path).unwrap();
    let mut text = if keep_paper_laws {
        toml.clone()
    } else {
        toml.split("[[controllers]]").next().unwrap().to_owned()
    };
    for law in laws {
        text.push_str(&format!("\n[[controllers]]\nlaw = \"{law}\"\n"));
    }
    Scenario::from_toml(&text, std::path::Path::new(path)).unwrap()
}

/// docs/results.md.
fn results_page() -> String {
    pages::page("docs/results.md")
}

/// `study::sampling_study` of `scenario` at `rates_hz` on the analytic plant.
fn sampling(scenario: &Scenario, rates_hz: &[f64]) -> Vec<study::RateResult> {
    study::sampling_study(
        scenario,
        rates_hz,
        PlantKind::Analytic,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
    .unwrap()
}

/// Law `law`'s cell at `rate` (Hz) of a sampling study.
fn cell<'c>(cells: &'c [study::RateResult], law: &str, rate: f64) -> &'c study::RateResult {
    cells
        .iter()
        .find(|c| c.controller == law && c.control_rate_hz == rate)
        .unwrap_or_else(|| panic!("no cell for {law} at {rate} Hz"))
}

/// The numbers the README and docs/results.md quote from the paper study are what the code
/// gives, at the precision they are printed with: read from the pages themselves, so that a
/// change that moves a figure fails here until the pages say the new one (and a page edited by
/// hand fails too). Table I in both pages (and the paper's columns against
/// [`study::PAPER_TABLE_I`]), docs/results.md's table of metrics, the README's RMS torque.
#[test]
fn quoted_figures_are_what_the_code_gives() {
    let scenario = paper();
    let runs = run_all(&scenario);
    let run = |name: &str| runs.iter().find(|r| r.controller == name).unwrap();
    let (proposed, sfssmc) = (&run("proposed").metrics, &run("sfssmc").metrics);
    let read = pages::page;
    let check = |file: &str, what: &str, got: f64, quoted: &str| {
        let quoted = quoted.trim_end_matches(" s");
        assert_eq!(
            as_quoted(got, quoted),
            quoted,
            "{file}: {what} is quoted as {quoted}, the code gives {got}"
        );
    };
    let paper_i = |name: &str| {
        study::PAPER_TABLE_I
            .iter()
            .find(|(n, _)| *n == name)
            .unwrap()
            .1
    };
    for file in ["README.md", "docs/results.md"] {
        let text = read(file);
        for i in 0..3 {
            let cells = row(&text, file, &format!("e{}", i + 1));
            let what = |law: &str| format!("Table I, {law} e{}", i + 1);
            check(
                file,
                &what("proposed"),
                proposed.rmse[i].to_degrees(),
                cells[0],
            );
            check(
                file,
                &what("the paper's proposed"),
                paper_i("proposed")[i],
                cells[1],
            );
            check(file, &what("sfssmc"), sfssmc.rmse[i].to_degrees(), cells[2]);
            check(
                file,
                &what("the paper's sfssmc"),
                paper_i("sfssmc")[i],
                cells[3],
            );
        }
    }
    let file = "docs/results.md";
    let text = read(file);
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
    let rows: [(&str, Vec<f64>, Vec<f64>); 4] = [
        (
            "max \\|e\\| over the last 2 s, deg",
            deg(&proposed.max_abs_e_after),
            deg(&sfssmc.max_abs_e_after),
        ),
        (
            "RMS torque, N m",
            proposed.rms_tau.clone(),
            sfssmc.rms_tau.clone(),
        ),
        (
            "peak \\|torque\\|, N m",
            proposed.max_abs_tau.clone(),
            sfssmc.max_abs_tau.clone(),
        ),
        (
            "torque total variation, N m/s",
            proposed.torque_tv_per_s.clone(),
            sfssmc.torque_tv_per_s.clone(),
        ),
    ];
    for (label, p, s) in rows {
        let cells = row(&text, file, label);
        for (law, values, cell) in [("proposed", p, cells[0]), ("sfssmc", s, cells[1])] {
            let quoted: Vec<&str> = cell.split(", ").collect();
            assert_eq!(quoted.len(), values.len(), "{file}: {label}, {law}: {cell}");
            for (got, q) in values.iter().zip(quoted) {
                check(file, &format!("{label}, {law}"), *got, q);
            }
        }
    }
    let cells = row(&text, file, "reaching time, band 0.5 rad/s");
    check(
        file,
        "reaching time, proposed",
        proposed.reach_time_s.unwrap(),
        cells[0],
    );
    check(
        file,
        "reaching time, sfssmc",
        sfssmc.reach_time_s.unwrap(),
        cells[1],
    );
    let readme = read("README.md");
    let rms = format!("RMS {:.0} N m on the", proposed.rms_tau[0]);
    assert!(readme.contains(&rms), "README.md: no `{rms}`");
}

/// The model bounds that the README and docs/results.md quote, to 1 %.
/// docs/results.md's sampling-rate table is what `study::sampling_study` gives for the paper
/// scenario on the analytic plant: every cell read from the page, a divergence time (ms) or the
/// three RMSEs (deg) compared at the precision printed.
#[test]
fn the_sampling_table_is_what_the_study_gives() {
    let scenario = paper();
    let file = "docs/results.md";
    let page = results_page();
    let section = section(&page, "#### Sampling rate");
    let rows: Vec<(f64, Vec<&str>)> = pages::table(section, "| control rate")
        .1
        .into_iter()
        .map(|cells| {
            let rate: f64 = cells[0].trim_end_matches(" kHz").parse().unwrap();
            (rate * 1e3, cells[1..].to_vec())
        })
        .collect();
    assert!(rows.len() >= 5, "{file}: {} rows", rows.len());
    let rates: Vec<f64> = rows.iter().map(|(r, _)| *r).collect();
    let cells = sampling(&scenario, &rates);
    let laws = ["proposed", "sfssmc"];
    for (rate, quoted) in &rows {
        for (l, law) in laws.iter().enumerate() {
            let cell = cell(&cells, law, *rate);
            let text = quoted[l];
            let at = format!("{file}, {} kHz, {law}", rate / 1e3);
            if let Some(ms) = text
                .strip_prefix("diverges at ")
                .and_then(|t| t.strip_suffix(" ms"))
            {
                let t = cell
                    .diverged_at_s
                    .unwrap_or_else(|| panic!("{at}: the run did not diverge"));
                assert_eq!(as_quoted(1e3 * t, ms), ms, "{at}");
            } else {
                let list = text
                    .strip_prefix("stable, RMSE ")
                    .unwrap_or_else(|| panic!("{at}: `{text}`"))
                    .trim_end_matches(" deg");
                assert!(cell.stable, "{at}: diverged at {:?}", cell.diverged_at_s);
                let rmse = &cell.metrics.as_ref().unwrap().rmse_deg;
                for (i, q) in list.split(", ").enumerate() {
                    let got = rmse[i].unwrap();
                    assert_eq!(as_quoted(got, q), q, "{at}, joint {}", i + 1);
                }
            }
        }
    }
}

#[test]
fn model_bounds_hold() {
    let scenario = paper();
    let b = study::model_bounds(&scenario, &std::sync::atomic::AtomicBool::new(false))
        .unwrap()
        .unwrap();
    for (what, got, readme) in [
        ("lambda_h", b.lambda_h, 0.03073),
        ("lambda_H", b.lambda_big_h, 1.1128),
        ("k_g", b.k_g, 21.51),
        ("k_c", b.k_c, 0.573),
    ] {
        assert!(
            ((got - readme) / readme).abs() < 0.01,
            "{what} = {got}, README {readme}"
        );
    }
}

/// docs/results.md's section on the other laws with their default gains.
const DEFAULT_GAINS: &str = "### The other laws on the paper's study, default gains";

/// docs/results.md's table of the other laws on the paper's study with their default gains
/// (each a `[[controllers]]` table naming only its law), and its line on the paper's law, are
/// what the code gives at the precision they are printed with: every cell of every row.
#[test]
fn the_default_gains_table_is_what_the_code_gives() {
    let file = "docs/results.md";
    let page = results_page();
    let section = section(&page, DEFAULT_GAINS);
    let laws: Vec<&str> = section
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once('`').map(|(law, _)| law))
        .take_while(|law| *law != "proposed")
        .collect();
    assert!(laws.len() >= 9, "{file}: the table's laws: {laws:?}");
    let runs = run_all(&paper_with_defaults(&laws, false));
    let check = |what: String, got: f64, quoted: &str| {
        assert_eq!(
            as_quoted(got, quoted),
            quoted,
            "{file}: {what} is quoted as {quoted}, the code gives {got}"
        );
    };
    let cells = |values: &[f64], cell: &str, what: &str| {
        let quoted: Vec<&str> = cell.split(", ").collect();
        assert_eq!(quoted.len(), values.len(), "{file}: {what}: {cell}");
        for (i, (got, q)) in values.iter().zip(quoted).enumerate() {
            check(format!("{what}, joint {}", i + 1), *got, q);
        }
    };
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
    for (law, run) in laws.iter().zip(&runs) {
        assert_eq!(run.controller, *law);
        let m = &run.metrics;
        let row = row(section, file, &format!("`{law}`"));
        cells(&deg(&m.rmse), row[1], &format!("{law} RMSE"));
        cells(&deg(&m.max_abs_e_after), row[2], &format!("{law} max |e|"));
        cells(&m.rms_tau, row[3], &format!("{law} RMS torque"));
        cells(&m.torque_tv_per_s, row[4], &format!("{law} torque TV"));
        check(
            format!("{law} reaching time"),
            m.reach_time_s.unwrap(),
            row[5],
        );
    }
    // The paper's law, as the section's comparison quotes it.
    let proposed = run_all(&paper())
        .into_iter()
        .find(|r| r.controller == "proposed")
        .unwrap()
        .metrics;
    let line = section
        .split("Against the paper's law (")
        .nth(1)
        .and_then(|rest| rest.split(')').next())
        .expect("docs/results.md: the paper's law's line");
    // One line, as the page's wrapping does not matter.
    let line = line.split_whitespace().collect::<Vec<_>>().join(" ");
    let part = |label: &str| {
        line.split("; ")
            .find_map(|p| p.strip_prefix(label))
            .unwrap_or_else(|| panic!("{file}: `{label}` in `{line}`"))
            .trim()
            .trim_end_matches(" N m/s")
            .trim_end_matches(" N m")
    };
    cells(&deg(&proposed.rmse), part("RMSE "), "proposed RMSE");
    cells(
        &deg(&proposed.max_abs_e_after),
        part("max |e| "),
        "proposed max |e|",
    );
    cells(
        &proposed.rms_tau,
        part("RMS torque "),
        "proposed RMS torque",
    );
    cells(&proposed.torque_tv_per_s, part("TV "), "proposed torque TV");
}

/// docs/results.md's table of the lowest control rate at which each law completes the paper's
/// study (the paper's two laws with the paper's gains, the others with their defaults) is what
/// `study::sampling_study` gives: every cell, "diverges" or the largest RMSE over the joints
/// at its printed precision, and the lowest rate.
#[test]
fn the_per_law_sampling_table_is_what_the_study_gives() {
    let file = "docs/results.md";
    let page = results_page();
    let section = section(&page, DEFAULT_GAINS);
    let (header, rows) = pages::table(section, "| law | 1 kHz");
    let rates: Vec<f64> = header[1..header.len() - 1]
        .iter()
        .map(|h| h.trim_end_matches(" kHz").parse::<f64>().unwrap() * 1e3)
        .collect();
    let laws: Vec<&str> = rows.iter().map(|r| r[0].trim_matches('`')).collect();
    assert!(laws.len() >= 14, "{file}: {laws:?}");
    let others: Vec<&str> = laws
        .iter()
        .copied()
        .filter(|l| !["proposed", "sfssmc"].contains(l))
        .collect();
    let scenario = paper_with_defaults(&others, true);
    let cells = sampling(&scenario, &rates);
    for (row, law) in rows.iter().zip(&laws) {
        let mut lowest = None;
        for (j, rate) in rates.iter().enumerate() {
            let cell = cell(&cells, law, *rate);
            let quoted = row[1 + j];
            let at = format!("{file}, {law} at {} kHz", rate / 1e3);
            if quoted == "diverges" {
                assert!(!cell.stable, "{at}: the run completed");
                continue;
            }
            assert!(cell.stable, "{at}: diverged at {:?}", cell.diverged_at_s);
            lowest.get_or_insert(*rate);
            let worst = cell
                .metrics
                .as_ref()
                .unwrap()
                .rmse_deg
                .iter()
                .flatten()
                .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
            assert_eq!(as_quoted(worst, quoted), quoted, "{at}");
        }
        let lowest = lowest.map(|r| format!("{} kHz", r / 1e3));
        assert_eq!(
            lowest.as_deref(),
            Some(row[row.len() - 1]),
            "{file}, {law}: lowest rate"
        );
    }
}

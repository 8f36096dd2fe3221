//! The docs' long tables are what the code gives, cell by cell at the precision printed:
//! docs/results.md's every law tuned the same way (fourteen CMA-ES tunes, about 3 min on 2
//! cores) and every law on two public arms, docs/tuning.md's two bundled tunes (and what the
//! README quotes of them), docs/benchmark.md's quick and full benchmarks and the README's list
//! of places. The public robots come from example-robot-data, fetched by
//! `python3 scripts/fetch_robots.py DIR` and named by `SMC_ARM_ROBOTS=DIR`. These tests are
//! `#[ignore]`d by `cargo test` for their cost; `.ci/run` fetches the robots and runs all but
//! the full benchmark (13 min), which is run by hand after a change that can move it. The
//! shorter tables of docs/results.md are checked in `paper_study.rs`.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use study::sweep::SweepOptions;
use study::tune::{Tune, efforts, peak_over_effort, run_tune};
use study::{PlantKind, StarterOptions};

#[path = "../../../tests/support/quoted.rs"]
mod quoted;
use quoted::as_quoted;
#[path = "../../../tests/support/pages.rs"]
mod pages;
use pages::section;

const FILE: &str = "docs/results.md";

/// The rows of the first table under `heading` of docs/results.md, one per registered law:
/// each line's cells, the law's backticks removed.
fn law_rows(heading: &str) -> Vec<Vec<String>> {
    let page = pages::page(FILE);
    let rows: Vec<Vec<String>> = pages::table(section(&page, heading), "| law |")
        .1
        .into_iter()
        .map(|cells| {
            let mut cells: Vec<String> = cells.into_iter().map(str::to_owned).collect();
            cells[0] = cells[0].trim_matches('`').to_owned();
            cells
        })
        .collect();
    let registered = control::Registry::builtin().names().len();
    assert_eq!(
        rows.len(),
        registered,
        "{FILE}: `{heading}`: one row per registered law"
    );
    rows
}

fn check(what: &str, got: f64, quoted: &str) {
    check_in(FILE, what, got, quoted);
}

/// `got` written as `quoted` is written, on page `file`.
fn check_in(file: &str, what: &str, got: f64, quoted: &str) {
    assert_eq!(
        as_quoted(got, quoted),
        quoted,
        "{file}: {what} is quoted as {quoted}, the code gives {got}"
    );
}

fn largest(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// "Every law tuned the same way": each row's law tuned with
/// `assets/tunes/every_law_1khz.toml` as `tune --law NAME` tunes it (the same seed, so the
/// same evaluations bit for bit), and every column but the wall time compared: the start's
/// mean RMSE (or "diverges"), the tuned RMSE per joint, the largest max |e| after the
/// transient, the peak torque over the rating, each factor on the start, and the objective
/// from start to tuned; the rows in the order of the tuned objective.
#[test]
#[ignore = "fourteen tunes, about 3 min: .ci/run runs it"]
fn the_tuned_table_is_what_the_tuner_gives() {
    let rows = law_rows("### Every law tuned the same way (the paper's study at 1 kHz)");
    let file = pages::repo("assets/tunes/every_law_1khz.toml");
    let mut previous = f64::NEG_INFINITY;
    for row in &rows {
        let law = row[0].as_str();
        let tune = Tune::load_for(&file, Some(law)).unwrap();
        let effort = efforts(&tune.scenario.model);
        let result = tuned(&tune);
        let best = &result.evaluations[result.best.unwrap()];
        assert!(best.feasible, "{law}: the tuned gains fail");
        let start = &result.start;
        let objective = |e: &study::tune::Evaluation| {
            if e.feasible {
                format!("{:.3}", e.objective)
            } else {
                "fails".to_owned()
            }
        };
        assert_eq!(
            row[6],
            format!("{} -> {}", objective(start), objective(best)),
            "{FILE}: {law}'s objective, start -> tuned"
        );
        assert!(
            best.objective >= previous,
            "{FILE}: {law} is not in the order of the tuned objective"
        );
        previous = best.objective;
        if start.feasible {
            check(
                &format!("{law}'s start RMSE mean"),
                start.rows[0].rmse_mean(),
                &row[1],
            );
        } else {
            assert_eq!(row[1], "diverges", "{FILE}: {law}'s start");
        }
        let tuned = &best.rows[0];
        let quoted: Vec<&str> = row[2].split(", ").collect();
        assert_eq!(quoted.len(), tuned.rmse.len(), "{FILE}: {law}'s RMSE");
        for (j, (got, q)) in tuned.rmse.iter().zip(quoted).enumerate() {
            check(&format!("{law}'s tuned RMSE, joint {}", j + 1), *got, q);
        }
        check(
            &format!("{law}'s max |e| after"),
            tuned.max_e_after_max(),
            &row[3],
        );
        check(
            &format!("{law}'s peak torque / rating"),
            peak_over_effort(tuned, &effort),
            &row[4],
        );
        let factors: Vec<(&str, &str)> = row[5]
            .split(", ")
            .map(|f| f.split_once(' ').unwrap())
            .collect();
        let keys: Vec<&str> = tune.gains.iter().map(|g| g.key.as_str()).collect();
        let quoted_keys: Vec<&str> = factors.iter().map(|(k, _)| *k).collect();
        assert_eq!(quoted_keys, keys, "{FILE}: {law}'s tuned gains");
        for ((key, q), got) in factors.iter().zip(&best.values) {
            check(&format!("{law}'s factor on {key}"), *got, q);
        }
    }
}

/// "Every law on two public arms, starter gains": the starter scenarios of example-robot-data's
/// UR5 and Panda (fingers locked at 0), every law run on the analytic plant, and each cell
/// (the largest entry over the joints of the RMSE and max |e| after the transient in deg, the
/// RMS torque and its total variation) compared; every law completes on both.
#[test]
#[ignore = "needs example-robot-data (SMC_ARM_ROBOTS): .ci/run fetches it and runs this"]
fn the_public_arms_table_is_what_the_starter_gives() {
    let robots = robots_dir().join("example-robot-data/robots");
    let rows = law_rows("### Every law on two public arms, starter gains");
    let registered = rows.len();
    let arms = [
        ("UR5", "ur_description/urdf/ur5_robot.urdf", vec![]),
        (
            "Panda",
            "panda_description/urdf/panda.urdf",
            vec![("panda_finger_joint1".to_owned(), 0.0)],
        ),
    ];
    for (a, (arm, urdf, lock)) in arms.iter().enumerate() {
        let urdf = robots.join(urdf);
        let (scenario, _) =
            study::starter_scenario(&urdf, lock, &StarterOptions::default()).unwrap();
        let runs = study::run_controllers(
            &scenario,
            &scenario.controllers,
            PlantKind::Analytic,
            &scenario.config,
            &AtomicBool::new(false),
        )
        .unwrap();
        assert_eq!(runs.len(), registered, "{arm}: the starter's laws");
        for row in &rows {
            let law = row[0].as_str();
            let run = runs
                .iter()
                .find(|r| r.controller == law)
                .unwrap_or_else(|| panic!("{arm}: the starter has no {law}"));
            assert!(run.is_complete(), "{arm}, {law}: {:?}", run.stop);
            let m = &run.metrics;
            let deg = |v: &[f64]| largest(v).to_degrees();
            let cells = &row[1 + 4 * a..5 + 4 * a];
            check(&format!("{arm} {law} RMSE"), deg(&m.rmse), &cells[0]);
            check(
                &format!("{arm} {law} max |e| after"),
                deg(&m.max_abs_e_after),
                &cells[1],
            );
            check(
                &format!("{arm} {law} RMS tau"),
                largest(&m.rms_tau),
                &cells[2],
            );
            check(
                &format!("{arm} {law} TV"),
                largest(&m.torque_tv_per_s),
                &cells[3],
            );
        }
    }
}

/// The public robots' folder (`SMC_ARM_ROBOTS`, the DIR of `scripts/fetch_robots.py DIR`).
fn robots_dir() -> PathBuf {
    std::env::var_os("SMC_ARM_ROBOTS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            panic!(
                "SMC_ARM_ROBOTS is not set: run `python3 scripts/fetch_robots.py DIR` and set \
                 SMC_ARM_ROBOTS=DIR"
            )
        })
}

/// The bundled benchmark (`assets/benchmark/benchmark.toml`), `--quick` or whole, run as the
/// `benchmark` command runs it: its leaderboard.
fn benchmark_board(quick: bool) -> study::benchmark::Leaderboard {
    use study::benchmark::{Benchmark, BenchmarkOptions, leaderboard, run_benchmark};
    let file = pages::repo("assets/benchmark/benchmark.toml");
    let mut bench = Benchmark::load(&file, &robots_dir()).unwrap();
    if quick {
        bench = bench.quick();
    }
    let options = BenchmarkOptions {
        threads: 2,
        ..BenchmarkOptions::default()
    };
    let result = run_benchmark(&bench, &options, &AtomicBool::new(false), &|_, _, _| {}).unwrap();
    let laws = control::Registry::builtin().names();
    leaderboard(&bench, &result, &laws)
}

/// The standings table of `file` after `intro` against `board`: every row it shows (a `...`
/// row stands for rows left out), every column it has (place, law, mean rank, the mean rank
/// per robot, the cells held by the tuned and the starter gains, the mean score).
fn check_standings(file: &str, intro: &str, board: &study::benchmark::Leaderboard) {
    let page = pages::page(file);
    let text = page
        .split_once(intro)
        .unwrap_or_else(|| panic!("{file}: no `{intro}`"))
        .1;
    let (header, rows) = pages::table(text, "| place |");
    assert!(
        !rows.is_empty(),
        "{file}: no standings table after `{intro}`"
    );
    let cells_run = board.cells.len();
    let mut shown = 0;
    for cells in &rows {
        if cells[0] == "..." {
            continue;
        }
        shown += 1;
        let place: usize = cells[0].parse().unwrap();
        let s = board
            .standings
            .iter()
            .find(|s| s.place == place)
            .unwrap_or_else(|| panic!("{file}: no place {place} in the benchmark"));
        assert_eq!(
            cells[1].trim_matches('`'),
            s.law,
            "{file}: place {place}'s law"
        );
        let number = |h: &str, got: f64, cell: &str| {
            check_in(file, &format!("place {place} ({}), {h}", s.law), got, cell);
        };
        let held = |h: &str, got: usize, cell: &str| {
            assert_eq!(
                cell,
                format!("{got}/{cells_run}"),
                "{file}: place {place} ({}), {h}",
                s.law
            );
        };
        for (h, cell) in header.iter().zip(cells).skip(2) {
            match *h {
                "mean rank" => number(h, s.mean_rank, cell),
                "held (tuned)" => held(h, s.held_tuned, cell),
                "held (starter)" => held(h, s.held_starter, cell),
                "mean score (held)" => number(h, s.mean_score, cell),
                robot => {
                    let (_, rank) = s
                        .per_robot
                        .iter()
                        .find(|(r, _)| r == robot)
                        .unwrap_or_else(|| panic!("{file}: no robot `{robot}` in the benchmark"));
                    number(h, *rank, cell);
                }
            }
        }
    }
    assert!(shown >= 3, "{file}: {shown} rows after `{intro}`");
}

/// docs/benchmark.md's table of the quick benchmark (`benchmark --quick`, about a minute):
/// every row shown, every column.
#[test]
#[ignore = "needs example-robot-data (SMC_ARM_ROBOTS): .ci/run fetches it and runs this"]
fn the_quick_benchmark_table_is_what_the_benchmark_gives() {
    check_standings(
        "docs/benchmark.md",
        "The quick benchmark (",
        &benchmark_board(true),
    );
}

/// docs/benchmark.md's table of the full benchmark and the README's list of every law's
/// place (its mean rank and cells held): the whole benchmark, 13 min on 2 cores, so not run by
/// `.ci/run`; run it after a change that can move the standings:
/// `SMC_ARM_ROBOTS=DIR cargo test --workspace --test results_tables -- --ignored full`.
#[test]
#[ignore = "the whole benchmark, 13 min: run by hand (see its doc)"]
fn the_full_benchmark_tables_are_what_the_benchmark_gives() {
    let board = benchmark_board(false);
    check_standings("docs/benchmark.md", "The full benchmark (", &board);
    let readme = pages::page("README.md");
    let list = readme_places(&readme);
    assert_eq!(
        list.len(),
        board.standings.len(),
        "README.md: the list of places"
    );
    for (line, s) in list.iter().zip(&board.standings) {
        let expected = format!(
            "{}. `{}` (mean rank {:.2}, tuned runs held in {}/{} cells)",
            s.place,
            s.law,
            s.mean_rank,
            s.held_tuned,
            board.cells.len()
        );
        assert!(
            line.starts_with(&expected),
            "README.md: `{line}`, the benchmark gives `{expected}`"
        );
    }
}

/// The lines of the README's list of every law's place (`1. `law` (mean rank ...`).
fn readme_places(readme: &str) -> Vec<&str> {
    readme
        .lines()
        .filter(|l| l.contains("(mean rank "))
        .collect()
}

/// The README's list of every law's place is docs/benchmark.md's full table, law by law (its
/// place, mean rank and tuned cells held): the two pages cannot drift apart without a rerun of
/// the benchmark, which the test above checks against the code.
#[test]
fn the_readme_places_are_the_benchmark_page_s() {
    let page = pages::page("docs/benchmark.md");
    let (_, table) = pages::table(
        page.split_once("The full benchmark (")
            .expect("docs/benchmark.md: the full benchmark")
            .1,
        "| place |",
    );
    let readme = pages::page("README.md");
    let list = readme_places(&readme);
    assert!(
        table.len() >= 14,
        "docs/benchmark.md: {} places",
        table.len()
    );
    assert_eq!(list.len(), table.len(), "README.md: the list of places");
    for (line, row) in list.iter().zip(&table) {
        let expected = format!(
            "{}. {} (mean rank {}, tuned runs held in {} cells)",
            row[0], row[1], row[2], row[8]
        );
        assert!(
            line.starts_with(&expected),
            "README.md: `{line}`, docs/benchmark.md's table gives `{expected}`"
        );
    }
}

/// The numbers of `text` after `label`: a parenthesised list `(a, b, c)`, or one number.
fn numbers_after<'t>(text: &'t str, label: &str) -> Vec<&'t str> {
    let rest = text
        .split_once(label)
        .unwrap_or_else(|| panic!("no `{label}` in `{text}`"))
        .1;
    if let Some(list) = rest.strip_prefix('(') {
        list.split(')').next().unwrap().split(", ").collect()
    } else {
        let end = rest
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(rest.len());
        vec![rest[..end].trim_end_matches('.')]
    }
}

/// The list `a, b, c` of `text` between `label` and the next " deg".
fn degrees_after<'t>(text: &'t str, label: &str) -> Vec<&'t str> {
    text.split_once(label)
        .unwrap_or_else(|| panic!("no `{label}` in `{text}`"))
        .1
        .split(" deg")
        .next()
        .unwrap()
        .split(", ")
        .collect()
}

/// A range `lo-hi` of `text` after `label`, as its two ends.
fn range_after<'t>(text: &'t str, label: &str) -> (&'t str, &'t str) {
    let rest = text
        .split_once(label)
        .unwrap_or_else(|| panic!("no `{label}` in `{text}`"))
        .1;
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .unwrap_or(rest.len());
    rest[..end].split_once('-').unwrap()
}

/// `tune` run as the `tune` command runs it on this machine's two cores.
fn tuned(tune: &Tune) -> study::tune::TuneResult {
    let options = SweepOptions {
        threads: 2,
        ..SweepOptions::default()
    };
    run_tune(tune, &options, &[], &AtomicBool::new(false), &|_, _, _| {}).unwrap()
}

/// `tune FILE` (a path from the repository's root): its best evaluation.
fn best_of(file: &str) -> study::tune::Evaluation {
    let mut result = tuned(&Tune::load(pages::repo(file)).unwrap());
    let best = result.best.unwrap();
    result.evaluations.swap_remove(best)
}

fn check_all(what: &str, got: &[f64], quoted: &[&str]) {
    assert_eq!(got.len(), quoted.len(), "{what}: {quoted:?}");
    for (j, (g, q)) in got.iter().zip(quoted).enumerate() {
        check_in("docs/tuning.md", &format!("{what}, {}", j + 1), *g, q);
    }
}

/// The least and the largest of `got` against a quoted range `lo-hi` on page `file`.
fn check_range(file: &str, what: &str, got: &[f64], (lo, hi): (&str, &str)) {
    let least = got.iter().copied().fold(f64::INFINITY, f64::min);
    check_in(file, &format!("{what}, least"), least, lo);
    check_in(file, &format!("{what}, largest"), largest(got), hi);
}

/// docs/tuning.md's bundled tunes and what it and the README quote of them: `proposed_1khz.toml`'s
/// gains and metrics (and the four-decimal RMSE `paper_table --tuned` gives), `pid_paper.toml`'s
/// gains and its RMSE range and error after the transient at both rates.
#[test]
#[ignore = "two tunes, about a minute: .ci/run runs it"]
fn the_bundled_tunes_are_what_the_tuner_gives() {
    let file = "docs/tuning.md";
    let page = pages::page(file);
    let readme = pages::page("README.md");
    let one_line = |t: &str| t.split_whitespace().collect::<Vec<_>>().join(" ");

    let proposed = best_of("assets/tunes/proposed_1khz.toml");
    assert!(proposed.feasible);
    let text = pages::line(&page, file, "`assets/tunes/proposed_1khz.toml`");
    let v = &proposed.values;
    check_all(
        "proposed_1khz K_v",
        &v[0..3],
        &numbers_after(text, "K_v = "),
    );
    check_all(
        "proposed_1khz Lambda",
        &v[3..4],
        &numbers_after(text, "Lambda = "),
    );
    check_all(
        "proposed_1khz K_p",
        &v[4..5],
        &numbers_after(text, "K_p = "),
    );
    let row = &proposed.rows[0];
    check_all(
        "proposed_1khz RMSE",
        &row.rmse,
        &degrees_after(text, "RMSE "),
    );
    check_all(
        "proposed_1khz max |e| after",
        &row.max_e_after,
        &degrees_after(text, "after the transient "),
    );
    let rerun = one_line(&page);
    check_all(
        "paper_table --tuned RMSE",
        &row.rmse,
        &degrees_after(&rerun, "to every digit (RMSE "),
    );
    let readme_line = one_line(&readme);
    check_range(
        "README.md",
        "the tuned proposed law's RMSE",
        &row.rmse,
        range_after(&readme_line, "the paper study at 1 kHz (RMSE "),
    );

    let pid = best_of("assets/tunes/pid_paper.toml");
    assert!(pid.feasible);
    let text = pages::line(&page, file, "`assets/tunes/pid_paper.toml`");
    let v = &pid.values;
    check_all("pid_paper Kp", &v[0..3], &numbers_after(text, "Kp = "));
    check_all("pid_paper Ki", &v[3..4], &numbers_after(text, "Ki = "));
    check_all("pid_paper Kd", &v[4..7], &numbers_after(text, "Kd = "));
    assert_eq!(pid.rows.len(), 2, "pid_paper: its two rates");
    let rmse: Vec<f64> = pid.rows.iter().flat_map(|r| r.rmse.clone()).collect();
    check_range(file, "pid_paper RMSE", &rmse, range_after(text, "RMSE "));
    let after = degrees_after(text, "after the transient ");
    for r in &pid.rows {
        check_all("pid_paper max |e| after, each rate", &r.max_e_after, &after);
    }
    check_range(
        file,
        "the tuned PID's RMSE against the paper's law",
        &rmse,
        range_after(&rerun, "at 20 kHz (RMSE "),
    );
}

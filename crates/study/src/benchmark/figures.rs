//! The leaderboard's figures: a heat map of every law's mean rank per protocol (over the
//! robots) with the overall mean rank, and bars of every law's mean rank per robot.

use std::path::{Path, PathBuf};

use super::{Benchmark, Leaderboard};
use crate::error::StudyError;
use crate::figure::{BarChart, BarSeries, HeatMap, controller_color, write_figure};

/// Writes `ranks.png`/`.svg` (laws x protocols) and `robots.png`/`.svg` (laws x robots) into
/// `dir`; returns the paths.
pub fn benchmark_figures(
    benchmark: &Benchmark,
    board: &Leaderboard,
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let laws: Vec<&str> = board.standings.iter().map(|s| s.law.as_str()).collect();
    let mut columns: Vec<String> = benchmark.protocols.iter().map(|p| p.name.clone()).collect();
    columns.push("overall".into());
    let values: Vec<Vec<Option<f64>>> = board
        .standings
        .iter()
        .map(|s| {
            let mut row: Vec<Option<f64>> = benchmark
                .protocols
                .iter()
                .map(|p| {
                    let ranks: Vec<f64> = board
                        .cells
                        .iter()
                        .filter(|c| c.protocol == p.name)
                        .filter_map(|c| {
                            c.entries
                                .iter()
                                .find(|e| e.law == s.law && e.gains == "tuned")
                                .and_then(|e| e.rank)
                        })
                        .collect();
                    (!ranks.is_empty()).then(|| ranks.iter().sum::<f64>() / ranks.len() as f64)
                })
                .collect();
            row.push(Some(s.mean_rank));
            row
        })
        .collect();
    let robots: Vec<&str> = benchmark.robots.iter().map(|r| r.name.as_str()).collect();
    let map = HeatMap {
        title: format!(
            "{}{}: mean rank of each law's tuned gains per protocol",
            benchmark.name,
            if benchmark.quick { " (quick)" } else { "" }
        ),
        note: format!(
            "1 = best of {} laws; mean over {}; laws by overall place",
            laws.len(),
            robots.join(", ")
        ),
        rows: laws
            .iter()
            .enumerate()
            .map(|(k, l)| format!("{}. {l}", k + 1))
            .collect(),
        columns,
        values,
        low_is_good: true,
        size: (
            300 + 105 * (benchmark.protocols.len() as u32 + 1),
            130 + 34 * laws.len() as u32,
        ),
    };
    let mut written = write_figure(&map, dir, "ranks")?;
    let series: Vec<BarSeries> = robots
        .iter()
        .enumerate()
        .map(|(k, robot)| BarSeries {
            label: robot.to_string(),
            color: controller_color(k),
            light: false,
            values: board
                .standings
                .iter()
                .map(|s| {
                    s.per_robot
                        .iter()
                        .find(|(r, _)| r == robot)
                        .map_or(f64::NAN, |(_, m)| *m)
                })
                .collect(),
        })
        .collect();
    let bars = BarChart {
        title: format!(
            "{}{}: mean rank over the protocols, per robot (lower is better)",
            benchmark.name,
            if benchmark.quick { " (quick)" } else { "" }
        ),
        groups: laws.iter().map(|l| l.to_string()).collect(),
        y_label: "mean rank (1 = best)".into(),
        series,
        size: (200 + 125 * laws.len() as u32, 560),
    };
    written.extend(write_figure(&bars, dir, "robots")?);
    Ok(written)
}

//! Scores and ranks. Every run gets the benchmark's score ([`crate::tune::Objective::score`]:
//! the weighted metrics, or 1e6 and more when it did not complete). In each cell (robot x
//! protocol) the laws' tuned runs are ranked by score, 1 the best; equal scores share the mean
//! of their places, and every law whose run failed (or that has no tuned gains) shares the
//! mean of the places after the last run that held. A law's overall rank is the order of its
//! mean rank over every cell (ties by the mean score of its held cells, then by name).

use std::collections::BTreeMap;

use super::{Benchmark, BenchmarkResult};
use crate::sweep::SweepRow;
use crate::tune::{efforts, peak_over_effort};

/// One law's run in one cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// The law.
    pub law: String,
    /// `starter` or `tuned`.
    pub gains: String,
    /// The run's status.
    pub status: String,
    /// Whether it held (completed).
    pub held: bool,
    /// The score.
    pub score: f64,
    /// Mean RMSE over the headline joints, deg (mm).
    pub rmse: f64,
    /// Largest max |e| after the transient, deg (mm).
    pub max_e_after: f64,
    /// Mean RMS torque over the joints' ratings.
    pub rms_tau_over_effort: f64,
    /// Largest peak torque over its rating.
    pub peak_over_effort: f64,
    /// Mean torque total variation per second over the joints' ratings, 1/s.
    pub tv_tau_over_effort: f64,
    /// The rank in the cell (tuned gains only).
    pub rank: Option<f64>,
}

/// One robot x protocol.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The robot.
    pub robot: String,
    /// The protocol.
    pub protocol: String,
    /// Every run, tuned then starter, each in the registry's order.
    pub entries: Vec<Entry>,
}

/// One law's standing.
#[derive(Clone, Debug, PartialEq)]
pub struct Standing {
    /// The law.
    pub law: String,
    /// Its place, 1 the best.
    pub place: usize,
    /// Its mean rank over the cells.
    pub mean_rank: f64,
    /// Cells where its tuned run held.
    pub held_tuned: usize,
    /// Cells where its starter run held.
    pub held_starter: usize,
    /// Mean score of its held tuned runs.
    pub mean_score: f64,
    /// Mean rank per robot, in the benchmark's order.
    pub per_robot: Vec<(String, f64)>,
}

/// The scored and ranked benchmark.
#[derive(Clone, Debug, PartialEq)]
pub struct Leaderboard {
    /// Every cell, robot by robot, protocol by protocol.
    pub cells: Vec<Cell>,
    /// Every law, best first.
    pub standings: Vec<Standing>,
}

fn entry(row: &SweepRow, law: &str, gains: &str, benchmark: &Benchmark, effort: &[f64]) -> Entry {
    let (score, held) = benchmark
        .score
        .score(row, effort, benchmark.duration, false);
    let over = |v: &[f64]| {
        let (sum, count) = v
            .iter()
            .zip(effort)
            .filter(|(_, e)| **e > 0.0)
            .fold((0.0, 0usize), |(s, c), (x, e)| (s + x / e, c + 1));
        sum / count.max(1) as f64
    };
    Entry {
        law: law.to_string(),
        gains: gains.to_string(),
        status: row.status.clone(),
        held,
        score,
        rmse: row.rmse_mean(),
        max_e_after: row.max_e_after_max(),
        rms_tau_over_effort: over(&row.rms_tau),
        peak_over_effort: peak_over_effort(row, effort),
        tv_tau_over_effort: over(&row.tv_tau),
        rank: None,
    }
}

/// Ranks of `scores` (`None`: failed), 1 the best, ties sharing the mean of their places, the
/// failed sharing the mean of the places after the held.
fn ranks(scores: &[Option<f64>]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..scores.len()).filter(|&k| scores[k].is_some()).collect();
    order.sort_by(|&a, &b| {
        let (x, y) = (scores[a].unwrap_or(0.0), scores[b].unwrap_or(0.0));
        x.total_cmp(&y)
    });
    let mut rank = vec![0.0; scores.len()];
    let mut k = 0;
    while k < order.len() {
        let mut j = k;
        while j + 1 < order.len() && scores[order[j + 1]] == scores[order[k]] {
            j += 1;
        }
        let shared = (k + j) as f64 / 2.0 + 1.0;
        for &i in &order[k..=j] {
            rank[i] = shared;
        }
        k = j + 1;
    }
    let held = order.len();
    let failed = scores.len() - held;
    let shared = held as f64 + (failed as f64 + 1.0) / 2.0;
    for (i, s) in scores.iter().enumerate() {
        if s.is_none() {
            rank[i] = shared;
        }
    }
    rank
}

/// Scores and ranks `result`; `laws` are the registered laws, in order.
pub fn leaderboard(benchmark: &Benchmark, result: &BenchmarkResult, laws: &[&str]) -> Leaderboard {
    let mut cells = Vec::new();
    for scored in &result.scored {
        let effort = efforts(&scored.sweep.scenario.model);
        let find = |label: String| scored.rows.iter().find(|r| r.controller == label);
        let mut tuned: Vec<Entry> = Vec::new();
        let mut starter: Vec<Entry> = Vec::new();
        for law in laws {
            match find(format!("tuned/{law}")) {
                Some(row) => tuned.push(entry(row, law, "tuned", benchmark, &effort)),
                None => tuned.push(Entry {
                    law: law.to_string(),
                    gains: "tuned".into(),
                    status: "no gains".into(),
                    held: false,
                    score: f64::INFINITY,
                    rmse: f64::NAN,
                    max_e_after: f64::NAN,
                    rms_tau_over_effort: f64::NAN,
                    peak_over_effort: f64::NAN,
                    tv_tau_over_effort: f64::NAN,
                    rank: None,
                }),
            }
            if let Some(row) = find(format!("starter/{law}")) {
                starter.push(entry(row, law, "starter", benchmark, &effort));
            }
        }
        let scores: Vec<Option<f64>> = tuned.iter().map(|e| e.held.then_some(e.score)).collect();
        for (e, r) in tuned.iter_mut().zip(ranks(&scores)) {
            e.rank = Some(r);
        }
        tuned.extend(starter);
        cells.push(Cell {
            robot: scored.robot.clone(),
            protocol: scored.protocol.clone(),
            entries: tuned,
        });
    }
    let mut standings: Vec<Standing> = laws
        .iter()
        .map(|law| {
            let mine = |gains: &str| -> Vec<&Entry> {
                cells
                    .iter()
                    .flat_map(|c| c.entries.iter())
                    .filter(|e| e.law == *law && e.gains == gains)
                    .collect()
            };
            let tuned = mine("tuned");
            let ranks: Vec<f64> = tuned.iter().filter_map(|e| e.rank).collect();
            let held: Vec<f64> = tuned.iter().filter(|e| e.held).map(|e| e.score).collect();
            let mut per_robot: BTreeMap<usize, (String, f64, usize)> = BTreeMap::new();
            for cell in &cells {
                let order = benchmark
                    .robots
                    .iter()
                    .position(|r| r.name == cell.robot)
                    .unwrap_or(usize::MAX);
                if let Some(rank) = cell
                    .entries
                    .iter()
                    .find(|e| e.law == *law && e.gains == "tuned")
                    .and_then(|e| e.rank)
                {
                    let slot = per_robot
                        .entry(order)
                        .or_insert_with(|| (cell.robot.clone(), 0.0, 0));
                    slot.1 += rank;
                    slot.2 += 1;
                }
            }
            Standing {
                law: law.to_string(),
                place: 0,
                mean_rank: ranks.iter().sum::<f64>() / ranks.len().max(1) as f64,
                held_tuned: held.len(),
                held_starter: mine("starter").iter().filter(|e| e.held).count(),
                mean_score: if held.is_empty() {
                    f64::INFINITY
                } else {
                    held.iter().sum::<f64>() / held.len() as f64
                },
                per_robot: per_robot
                    .into_values()
                    .map(|(robot, sum, count)| (robot, sum / count.max(1) as f64))
                    .collect(),
            }
        })
        .collect();
    standings.sort_by(|a, b| {
        a.mean_rank
            .total_cmp(&b.mean_rank)
            .then(a.mean_score.total_cmp(&b.mean_score))
            .then(a.law.cmp(&b.law))
    });
    for (k, s) in standings.iter_mut().enumerate() {
        s.place = k + 1;
    }
    Leaderboard { cells, standings }
}

/// A number for the JSON: finite, or null.
fn num(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

impl Leaderboard {
    /// The leaderboard as JSON: the benchmark's definition, every cell's entries, the
    /// standings and the tunes. Wall times are only under `wall_s`, so that two runs give
    /// the same file apart from that key.
    pub fn to_json(&self, benchmark: &Benchmark, result: &BenchmarkResult) -> serde_json::Value {
        let robots: Vec<serde_json::Value> = benchmark
            .robots
            .iter()
            .map(|r| {
                serde_json::json!({
                    "name": r.name,
                    "dof": result.dof.iter().find(|(n, _)| *n == r.name).map(|(_, d)| *d),
                    "urdf_sha256": r.sha256,
                    "lock": r.lock.iter().map(|(j, v)| serde_json::json!({"joint": j, "at": v})).collect::<Vec<_>>(),
                })
            })
            .collect();
        let protocols: Vec<serde_json::Value> = benchmark
            .protocols
            .iter()
            .map(|p| {
                let settings: serde_json::Map<String, serde_json::Value> = p
                    .settings
                    .iter()
                    .map(|(k, v)| (k.clone(), serde_json::json!(v)))
                    .collect();
                serde_json::json!({"name": p.name, "description": p.description, "settings": settings})
            })
            .collect();
        let cells: Vec<serde_json::Value> = self
            .cells
            .iter()
            .map(|c| {
                serde_json::json!({
                    "robot": c.robot,
                    "protocol": c.protocol,
                    "entries": c.entries.iter().map(|e| serde_json::json!({
                        "law": e.law,
                        "gains": e.gains,
                        "status": e.status,
                        "held": e.held,
                        "score": num(e.score),
                        "rank": e.rank,
                        "rmse": num(e.rmse),
                        "max_e_after": num(e.max_e_after),
                        "rms_tau_over_effort": num(e.rms_tau_over_effort),
                        "peak_over_effort": num(e.peak_over_effort),
                        "tv_tau_over_effort_per_s": num(e.tv_tau_over_effort),
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        let standings: Vec<serde_json::Value> = self
            .standings
            .iter()
            .map(|s| {
                serde_json::json!({
                    "place": s.place,
                    "law": s.law,
                    "mean_rank": s.mean_rank,
                    "held_tuned": s.held_tuned,
                    "held_starter": s.held_starter,
                    "mean_score": num(s.mean_score),
                    "per_robot": s.per_robot.iter().map(|(r, m)| serde_json::json!({"robot": r, "mean_rank": m})).collect::<Vec<_>>(),
                })
            })
            .collect();
        let tuning: Vec<serde_json::Value> = result
            .tuned
            .iter()
            .map(|t| {
                serde_json::json!({
                    "robot": t.robot,
                    "law": t.law,
                    "start_objective": num(t.start_objective),
                    "objective": num(t.objective),
                    "feasible": t.feasible,
                    "evaluations": t.evaluations,
                    "gains": t.config,
                })
            })
            .collect();
        let mut wall = serde_json::Map::new();
        for t in &result.tuned {
            wall.insert(
                format!("tune/{}/{}", t.robot, t.law),
                serde_json::json!(t.wall_s),
            );
        }
        for s in &result.scored {
            wall.insert(
                format!("score/{}/{}", s.robot, s.protocol),
                serde_json::json!(s.wall_s),
            );
        }
        serde_json::json!({
            "benchmark": benchmark.name,
            "description": benchmark.description,
            "quick": benchmark.quick,
            "seed": benchmark.seed,
            "control_rate_hz": benchmark.control_rate,
            "duration_s": benchmark.duration,
            "score": {
                "rmse": benchmark.score.rmse,
                "max_e_after": benchmark.score.max_e_after,
                "rms_tau": benchmark.score.rms_tau,
                "tv_tau": benchmark.score.tv_tau,
                "peak_over_effort": benchmark.score.peak_over_effort,
            },
            "tuning": {
                "t0_s": benchmark.tuning.t0,
                "duration_s": benchmark.tuning.duration,
                "evaluations": benchmark.tuning.evaluations,
                "spread": benchmark.tuning.spread,
            },
            "robots": robots,
            "protocols": protocols,
            "standings": standings,
            "cells": cells,
            "tunes": tuning,
            "wall_s": wall,
        })
    }
}

fn cell_text(e: Option<&Entry>) -> String {
    match e {
        Some(e) if e.held => format!("{:.3}", e.score),
        Some(e) => e.status.clone(),
        None => "-".into(),
    }
}

/// The leaderboard as Markdown: the standings, then per robot a table of every law's tuned
/// score per protocol (its starter score in brackets), then the tunes.
pub fn leaderboard_markdown(
    benchmark: &Benchmark,
    board: &Leaderboard,
    result: &BenchmarkResult,
) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Leaderboard: {}{}\n\n{}\n",
        benchmark.name,
        if benchmark.quick { " (quick)" } else { "" },
        benchmark.description
    );
    let _ = writeln!(
        out,
        "Score per run (lower is better): {} x RMSE + {} x max |e| after the transient (deg, mean \
         and largest over the revolute joints) + {} x peak torque over the rating; a run that \
         does not complete scores 1e6 or more. Ranks per robot x protocol on the tuned gains; \
         place by the mean rank over {} cells. Tuned: CMA-ES, {} evaluations per law and robot, \
         seed {}, on t0 = {} s, {} s of each robot's reference (the scored runs are t = 0-{} s).\n",
        benchmark.score.rmse,
        benchmark.score.max_e_after,
        benchmark.score.peak_over_effort,
        board.cells.len(),
        benchmark.tuning.evaluations,
        benchmark.seed,
        benchmark.tuning.t0,
        benchmark.tuning.duration,
        benchmark.duration
    );
    let robots: Vec<&str> = benchmark.robots.iter().map(|r| r.name.as_str()).collect();
    let _ = writeln!(
        out,
        "| place | law | mean rank | {} | held (tuned) | held (starter) | mean score (held) |",
        robots.join(" | ")
    );
    let _ = writeln!(
        out,
        "|---|---|---|{}---|---|---|",
        "---|".repeat(robots.len())
    );
    for s in &board.standings {
        let per: Vec<String> = robots
            .iter()
            .map(|r| {
                s.per_robot
                    .iter()
                    .find(|(n, _)| n == r)
                    .map_or("-".into(), |(_, m)| format!("{m:.2}"))
            })
            .collect();
        let _ = writeln!(
            out,
            "| {} | `{}` | {:.2} | {} | {}/{} | {}/{} | {} |",
            s.place,
            s.law,
            s.mean_rank,
            per.join(" | "),
            s.held_tuned,
            board.cells.len(),
            s.held_starter,
            board.cells.len(),
            if s.mean_score.is_finite() {
                format!("{:.3}", s.mean_score)
            } else {
                "-".into()
            }
        );
    }
    for robot in &robots {
        let cells: Vec<_> = board.cells.iter().filter(|c| c.robot == *robot).collect();
        if cells.is_empty() {
            continue;
        }
        let dof = result
            .dof
            .iter()
            .find(|(n, _)| n == robot)
            .map_or(0, |(_, d)| *d);
        let _ = writeln!(
            out,
            "\n## {robot} ({dof} joints): tuned score (starter score)\n"
        );
        let names: Vec<&str> = cells.iter().map(|c| c.protocol.as_str()).collect();
        let _ = writeln!(out, "| law | {} |", names.join(" | "));
        let _ = writeln!(out, "|---|{}", "---|".repeat(names.len()));
        for s in &board.standings {
            let row: Vec<String> = cells
                .iter()
                .map(|c| {
                    let find = |g: &str| c.entries.iter().find(|e| e.law == s.law && e.gains == g);
                    format!(
                        "{} ({})",
                        cell_text(find("tuned")),
                        cell_text(find("starter"))
                    )
                })
                .collect();
            let _ = writeln!(out, "| `{}` | {} |", s.law, row.join(" | "));
        }
    }
    let _ = writeln!(
        out,
        "\n## Tunes: objective on the tuning protocol, starter -> tuned\n\n| law | {} |\n|---|{}",
        robots.join(" | "),
        "---|".repeat(robots.len())
    );
    for s in &board.standings {
        let row: Vec<String> = robots
            .iter()
            .map(|r| {
                result
                    .tuned
                    .iter()
                    .find(|t| t.robot == *r && t.law == s.law)
                    .map_or("-".into(), |t| {
                        let f = |x: f64| {
                            if x >= 1e6 {
                                "fails".to_string()
                            } else {
                                format!("{x:.3}")
                            }
                        };
                        format!("{} -> {}", f(t.start_objective), f(t.objective))
                    })
            })
            .collect();
        let _ = writeln!(out, "| `{}` | {} |", s.law, row.join(" | "));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::ranks;

    #[test]
    fn ranks_share_ties_and_failures() {
        let r = ranks(&[Some(2.0), None, Some(1.0), Some(2.0), None]);
        assert_eq!(r, vec![2.5, 4.5, 1.0, 2.5, 4.5]);
        assert_eq!(ranks(&[None, None]), vec![1.5, 1.5]);
        assert_eq!(ranks(&[]), Vec::<f64>::new());
    }
}

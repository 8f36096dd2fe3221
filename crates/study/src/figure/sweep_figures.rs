//! A sweep's figures: for every axis that takes more than one value, the metrics against the
//! parameter per controller (grid axes: the median with a 5-95 % band over the other axes and
//! draws; random axes: every run as a point, with the median per quantile bin) and the fraction
//! of runs that completed; for sweeps with random axes, the distribution (empirical CDF) of each
//! controller's RMSE; for two or more grid axes, a stability map over the first two.

use std::path::{Path, PathBuf};

use super::chart::{Band, Chart, Legend, Line, Panel, Points, Stroke};
use super::stability_map::{Cell, StabilityMap};
use super::{controller_color, write_figure};
use crate::error::StudyError;
use crate::sweep::spread::{equal_count_bins, grid_values, nearest_rank};
use crate::sweep::{AxisValues, Sweep, SweepRow, headline_kind};
use crate::units::{joint_kinds, position_unit};
use dynamics::JointKind;

/// A metric of a row: (file-name tag, axis label, value).
type Metric = (&'static str, String, fn(&SweepRow) -> f64);

/// The joints the position figures are taken over, and their unit: "the joints (deg)", or
/// "the revolute joints (deg)" for a model with prismatic joints too, or "the joints (mm)".
fn over_joints(sweep: &Sweep) -> String {
    let kinds = joint_kinds(&sweep.scenario.model);
    let kind = headline_kind(&kinds);
    let which = if kinds.iter().all(|&k| k == kind) {
        "the joints"
    } else {
        "the revolute joints"
    };
    format!("{which} ({})", position_unit(kind))
}

/// The unit of the largest effort over the joints: "N m", "N", or "N m or N".
fn effort_unit(sweep: &Sweep) -> &'static str {
    let joints = sweep.scenario.model.joints();
    match (
        joints.iter().any(|j| j.kind == JointKind::Revolute),
        joints.iter().any(|j| j.kind == JointKind::Prismatic),
    ) {
        (true, true) => "N m or N",
        (false, true) => "N",
        _ => "N m",
    }
}

fn metrics(sweep: &Sweep) -> [Metric; 3] {
    let over = over_joints(sweep);
    [
        (
            "rmse",
            format!("mean RMSE over {over}"),
            SweepRow::rmse_mean,
        ),
        (
            "e_after",
            format!("largest max |e| after the transient, over {over}"),
            SweepRow::max_e_after_max,
        ),
        (
            "rms_tau",
            format!("largest RMS effort ({})", effort_unit(sweep)),
            |r| r.rms_tau.iter().copied().fold(0.0, f64::max),
        ),
    ]
}

/// The 5th, 50th and 95th percentiles (nearest rank), or `None` when empty.
fn percentiles(mut v: Vec<f64>) -> Option<(f64, f64, f64)> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let at = |p: f64| nearest_rank(&v, p);
    Some((at(0.05), at(0.5), at(0.95)))
}

fn label(sweep: &Sweep, a: usize) -> String {
    let axis = &sweep.axes[a];
    match axis.setting.unit() {
        "" => axis.key.clone(),
        unit => format!("{} ({unit})", axis.key),
    }
}

/// A file-name part for an axis key.
fn tag(key: &str) -> String {
    key.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// Writes the sweep's figures for `rows` into `dir` (PNG and SVG each); returns the paths.
pub fn sweep_figures(
    sweep: &Sweep,
    rows: &[SweepRow],
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let mut written = Vec::new();
    let varying: Vec<usize> = (0..sweep.axes.len())
        .filter(|&a| match &sweep.axes[a].values {
            AxisValues::Uniform(lo, hi) => hi > lo,
            AxisValues::Normal(_, std) => *std > 0.0,
            grid => grid_values(grid).is_some_and(|v| v.len() > 1),
        })
        .collect();
    for &a in &varying {
        let fig = axis_figure(sweep, rows, a);
        written.extend(write_figure(
            &fig,
            dir,
            &format!("axis{}_{}", a + 1, tag(&sweep.axes[a].key)),
        )?);
    }
    if sweep
        .axes
        .iter()
        .any(|a| !matches!(a.values, AxisValues::Grid(_)))
    {
        written.extend(write_figure(
            &distribution(sweep, rows),
            dir,
            "rmse_distribution",
        )?);
    }
    let grids: Vec<usize> = varying
        .iter()
        .copied()
        .filter(|&a| matches!(sweep.axes[a].values, AxisValues::Grid(_)))
        .collect();
    if grids.len() >= 2 {
        let map = stability_map(sweep, rows, grids[0], grids[1]);
        written.extend(write_figure(&map, dir, "stability_map")?);
    }
    Ok(written)
}

fn axis_figure(sweep: &Sweep, rows: &[SweepRow], a: usize) -> Chart {
    let x_label = label(sweep, a);
    let grid = grid_values(&sweep.axes[a].values);
    let groups: Vec<(f64, Vec<&SweepRow>)> = match &grid {
        Some(values) => values
            .iter()
            .map(|v| (*v, rows.iter().filter(|r| r.values[a] == *v).collect()))
            .collect(),
        // For a random axis: bins holding equal numbers of draws, by the axis's value.
        None => equal_count_bins(rows, a, 8)
            .into_iter()
            .map(|(lo, hi)| {
                let mine: Vec<&SweepRow> = rows
                    .iter()
                    .filter(|r| r.values[a] >= lo && r.values[a] <= hi)
                    .collect();
                let mid = mine.iter().map(|r| r.values[a]).sum::<f64>() / mine.len().max(1) as f64;
                (mid, mine)
            })
            .collect(),
    };
    let mut panels = Vec::new();
    for (m, (_, y_label, metric)) in metrics(sweep).iter().enumerate() {
        let mut p = Panel::new("", x_label.clone(), y_label.clone());
        p.log_y = true;
        for (k, (name, _)) in sweep.laws.iter().enumerate() {
            let color = controller_color(k);
            let stroke = if k == 1 {
                Stroke::Dashed
            } else {
                Stroke::Solid
            };
            let mut band = Vec::new();
            let mut median = Vec::new();
            for (x, group) in &groups {
                let values: Vec<f64> = group
                    .iter()
                    .filter(|r| &r.controller == name && r.status == "complete")
                    .map(|r| metric(r))
                    .collect();
                if let Some((lo, mid, hi)) = percentiles(values) {
                    band.push((*x, lo, hi));
                    median.push((*x, mid));
                } else {
                    median.push((*x, f64::NAN));
                }
            }
            if grid.is_some() {
                p.bands.push(Band {
                    color,
                    points: band,
                });
                p.points.push(Points {
                    label: String::new(),
                    color,
                    filled: true,
                    points: median.clone(),
                });
            } else {
                p.points.push(Points {
                    label: String::new(),
                    color,
                    filled: false,
                    points: rows
                        .iter()
                        .filter(|r| &r.controller == name && r.status == "complete")
                        .map(|r| (r.values[a], metric(r)))
                        .collect(),
                });
            }
            p.lines.push(Line {
                label: format!("{name} (median)"),
                color,
                stroke,
                points: median,
            });
        }
        p.legend = if m == 0 {
            Legend::UpperLeft
        } else {
            Legend::None
        };
        panels.push(p);
    }
    let mut p = Panel::new("", x_label.clone(), "fraction of runs completed");
    p.y_range = Some((-0.05, 1.05));
    for (k, (name, _)) in sweep.laws.iter().enumerate() {
        let points = groups
            .iter()
            .map(|(x, group)| {
                let mine: Vec<&&SweepRow> =
                    group.iter().filter(|r| &r.controller == name).collect();
                let done = mine.iter().filter(|r| r.status == "complete").count();
                (*x, done as f64 / mine.len().max(1) as f64)
            })
            .collect::<Vec<_>>();
        p.points.push(Points {
            label: String::new(),
            color: controller_color(k),
            filled: true,
            points: points.clone(),
        });
        p.lines.push(Line {
            label: name.clone(),
            color: controller_color(k),
            stroke: if k == 1 {
                Stroke::Dashed
            } else {
                Stroke::Solid
            },
            points,
        });
    }
    p.legend = Legend::LowerLeft;
    panels.push(p);
    Chart {
        title: format!(
            "{}: {} ({})",
            sweep.name,
            sweep.axes[a].key,
            if grid.is_some() {
                "median and 5-95 % band over the other axes"
            } else {
                "every completed run, median per bin"
            }
        ),
        rows: 2,
        cols: 2,
        panels,
        size: (1400, 900),
    }
}

fn distribution(sweep: &Sweep, rows: &[SweepRow]) -> Chart {
    let mut p = Panel::new(
        "",
        format!("mean RMSE over {}", over_joints(sweep)),
        "fraction of completed runs with a smaller RMSE",
    );
    p.y_range = Some((0.0, 1.0));
    for (k, (name, _)) in sweep.laws.iter().enumerate() {
        let mut v: Vec<f64> = rows
            .iter()
            .filter(|r| &r.controller == name && r.status == "complete")
            .map(SweepRow::rmse_mean)
            .filter(|x| x.is_finite())
            .collect();
        v.sort_by(f64::total_cmp);
        let n = v.len().max(1) as f64;
        let mut points = Vec::with_capacity(2 * v.len());
        for (i, x) in v.iter().enumerate() {
            points.push((*x, i as f64 / n));
            points.push((*x, (i + 1) as f64 / n));
        }
        p.lines.push(Line {
            label: format!("{name} ({} runs)", v.len()),
            color: controller_color(k),
            stroke: if k == 1 {
                Stroke::Dashed
            } else {
                Stroke::Solid
            },
            points,
        });
    }
    p.legend = Legend::LowerRight;
    let mut panels = vec![p];
    // One panel per controller: its own RMSE range, so that a narrow spread is visible.
    for (k, (name, _)) in sweep.laws.iter().enumerate() {
        let mut q = Panel::new(
            name.clone(),
            format!("mean RMSE over {}", over_joints(sweep)),
            "fraction",
        );
        q.y_range = Some((0.0, 1.0));
        if let Some(line) = panels[0].lines.get(k) {
            q.lines.push(Line {
                label: String::new(),
                ..line.clone()
            });
        }
        q.legend = Legend::None;
        panels.push(q);
    }
    let cols = panels.len();
    Chart {
        title: format!("{}: distribution of the RMSE (empirical CDF)", sweep.name),
        rows: 1,
        cols,
        panels,
        size: ((480 * cols as u32).clamp(1000, 2400), 520),
    }
}

fn stability_map(sweep: &Sweep, rows: &[SweepRow], ax: usize, ay: usize) -> StabilityMap {
    let values = |a: usize| grid_values(&sweep.axes[a].values).unwrap_or_default();
    let (xs, ys) = (values(ax), values(ay));
    let panels = sweep
        .laws
        .iter()
        .map(|(name, _)| {
            let cells = ys
                .iter()
                .map(|y| {
                    xs.iter()
                        .map(|x| {
                            let mine: Vec<&SweepRow> = rows
                                .iter()
                                .filter(|r| {
                                    &r.controller == name
                                        && r.values[ax] == *x
                                        && r.values[ay] == *y
                                })
                                .collect();
                            let done: Vec<f64> = mine
                                .iter()
                                .filter(|r| r.status == "complete")
                                .map(|r| r.rmse_mean())
                                .collect();
                            let median = percentiles(done.clone()).map_or(f64::NAN, |p| p.1);
                            if mine.is_empty() {
                                Cell::Empty
                            } else if done.is_empty() {
                                Cell::Diverged
                            } else if done.len() == mine.len() {
                                Cell::Stable(median)
                            } else {
                                Cell::Partial(done.len(), mine.len(), median)
                            }
                        })
                        .collect()
                })
                .collect();
            (name.clone(), cells)
        })
        .collect::<Vec<_>>();
    let count = panels.len().max(1) as u32;
    StabilityMap {
        title: format!(
            "{}: stability and median RMSE ({}) over {} x {}",
            sweep.name,
            position_unit(headline_kind(&joint_kinds(&sweep.scenario.model))),
            sweep.axes[ax].key,
            sweep.axes[ay].key
        ),
        x: (label(sweep, ax), xs),
        y: (label(sweep, ay), ys),
        panels,
        size: ((640 * count).clamp(900, 2400), 640),
    }
}

//! The paper's figures from a study's runs, in the paper's layout (one panel per joint,
//! stacked; the first law solid, the second dashed, the reference dotted):
//! Fig. 1 joint positions q with q_d, Fig. 2 tracking errors e (with a second column after the
//! transient, where the laws differ), Fig. 3 the perturbation tau_p, Fig. 4 the torques tau
//! (with a second column scaled to the law with the smaller torque, so that both can be read),
//! the sliding variables s (one column per law, each on its own scale) and Table I (this
//! project's RMSE per joint beside the paper's).
//!
//! Positions and errors are in degrees (metres for prismatic joints), torques in N m (N).
//! Curves are drawn from the recorded samples (the scenario's record rate), decimated to each
//! bin's minimum and maximum so that peaks and chattering bands stay visible. The torque, the
//! errors and the sliding variables are drawn over their band between recorded samples (the
//! least and largest value of the control samples each recorded one stands for,
//! `control::Recording::tau_band` and the like) and their mean over them, so that a chatter
//! faster than the record rate shows as the band it fills around its mean, not as aliasing. q and tau_p have no band: q moves by at most
//! |dq| T_record between two recorded samples (a milliradian at 1 rad/s and 1 kHz), and tau_p
//! is a smooth function of time.

use std::path::{Path, PathBuf};

use control::{Recording, Run, SeriesBand};
use dynamics::{JointKind, Model};
use plotters::style::{BLACK, RGBColor};

use super::bar_chart::{BarChart, BarSeries};
use super::chart::{Band, Chart, Legend, Line, Panel, Stroke, decimate};
use super::{controller_color, write_figure};
use crate::error::StudyError;

/// Points drawn per curve at most (twice the bins).
const BINS: usize = 1200;

/// The unit of joint i's position and its scale from SI (degrees, or millimetres for a
/// prismatic joint, as every report writes them: `crate::units`; the factor of one unit is
/// the constant each conversion multiplies by, so that x * scale is the same bits).
fn position_unit(model: &Model, i: usize) -> (&'static str, f64) {
    let kind = model.joints()[i].kind;
    (
        crate::units::position_unit(kind),
        crate::units::to_position_unit(kind, 1.0),
    )
}

fn effort_unit(model: &Model, i: usize) -> &'static str {
    match model.joints()[i].kind {
        JointKind::Revolute => "N m",
        JointKind::Prismatic => "N",
    }
}

/// Joint i of `series` against time, scaled, from `t_from` on.
fn curve(rec: &Recording, series: &[f64], i: usize, scale: f64, t_from: f64) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = rec
        .t
        .iter()
        .copied()
        .zip(rec.joint(series, i))
        .filter(|(t, _)| *t >= t_from)
        .map(|(t, v)| (t, v * scale))
        .collect();
    decimate(&pts, BINS)
}

/// Joint i's band between recorded samples from `t_from` to `t_to`, scaled: (t, least,
/// largest) of every recorded sample of `series` (a recording's `tau_band`, `s_band` or
/// `e_band`), merged into [`BINS`] bins (each
/// bin's least and largest) when there are more.
fn band(
    rec: &Recording,
    series: &SeriesBand,
    i: usize,
    scale: f64,
    (t_from, t_to): (f64, f64),
) -> Vec<(f64, f64, f64)> {
    let pts: Vec<(f64, f64, f64)> = rec
        .t
        .iter()
        .copied()
        .zip(rec.joint(&series.min, i).zip(rec.joint(&series.max, i)))
        .filter(|(t, _)| *t >= t_from && *t <= t_to)
        .map(|(t, (lo, hi))| (t, lo * scale, hi * scale))
        .collect();
    if pts.len() <= 2 * BINS {
        return pts;
    }
    pts.chunks(pts.len().div_ceil(BINS))
        .map(|c| {
            let lo = c.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let hi = c.iter().map(|p| p.2).fold(f64::NEG_INFINITY, f64::max);
            (c[0].0, lo, hi)
        })
        .collect()
}

/// One band per run: joint i's band between recorded samples, of the signal whose band
/// `series` picks from each run's recording, scaled, from `t_from` on, in the run's colour.
fn run_bands(
    runs: &[Run],
    series: fn(&Recording) -> &SeriesBand,
    i: usize,
    scale: f64,
    t_from: f64,
) -> Vec<Band> {
    runs.iter()
        .enumerate()
        .map(|(k, r)| Band {
            color: controller_color(k),
            points: band(
                &r.recording,
                series(&r.recording),
                i,
                scale,
                (t_from, f64::MAX),
            ),
        })
        .collect()
}

/// One line per run: joint i of the series `series` picks from each run's recording, scaled,
/// from `t_from` on, in the run's colour and stroke, labelled with its controller.
fn run_lines(
    runs: &[Run],
    series: fn(&Recording) -> &[f64],
    i: usize,
    scale: f64,
    t_from: f64,
) -> Vec<Line> {
    runs.iter()
        .enumerate()
        .map(|(k, r)| Line {
            label: r.controller.clone(),
            color: controller_color(k),
            stroke: stroke(k),
            points: curve(&r.recording, series(&r.recording), i, scale, t_from),
        })
        .collect()
}

fn stroke(k: usize) -> Stroke {
    if k == 1 {
        Stroke::Dashed
    } else {
        Stroke::Solid
    }
}

/// Writes the paper's figures for `runs` (the complete runs of one scenario on `model`) into
/// `dir`: `fig1_positions`, `fig2_errors`, `fig3_perturbation`, `fig4_torques`,
/// `fig_sliding` and, when `paper` gives published RMSE per joint by controller name,
/// `table1_rmse`; each as PNG and SVG. `transient_end` (s) starts the second column of
/// Fig. 2. Returns the paths written.
pub fn paper_figures(
    runs: &[Run],
    model: &Model,
    transient_end: f64,
    paper: &[(&str, [f64; 3])],
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let n = model.dof();
    let mut written = Vec::new();
    if runs.is_empty() {
        return Ok(written);
    }
    let height = (80 + 220 * n as u32).min(2400);
    let legend_of = |k: usize| {
        if k == 0 {
            Legend::UpperRight
        } else {
            Legend::None
        }
    };

    // Fig. 1: q and q_d.
    let mut panels = Vec::new();
    for i in 0..n {
        let (unit, scale) = position_unit(model, i);
        let mut p = Panel::new(
            format!("joint {} ({})", i + 1, model.joints()[i].name),
            "t (s)",
            format!("q{} ({unit})", i + 1),
        );
        p.lines = run_lines(runs, |r| &r.q, i, scale, f64::MIN);
        // The reference last, on top.
        p.lines.push(Line {
            label: "q_d".into(),
            color: BLACK,
            stroke: Stroke::Dotted,
            points: curve(
                &runs[0].recording,
                &runs[0].recording.q_d,
                i,
                scale,
                f64::MIN,
            ),
        });
        p.legend = legend_of(i);
        panels.push(p);
    }
    let fig = Chart {
        title: "Fig. 1: joint positions q and references q_d".into(),
        rows: n,
        cols: 1,
        panels,
        size: (1000, height),
    };
    written.extend(write_figure(&fig, dir, "fig1_positions")?);

    // Fig. 2: e, whole run and after the transient.
    let mut panels = Vec::new();
    for i in 0..n {
        let (unit, scale) = position_unit(model, i);
        for (col, from) in [(0, f64::MIN), (1, transient_end)] {
            let title = if col == 0 {
                format!("joint {}: e{}", i + 1, i + 1)
            } else {
                format!("joint {}: e{} after t = {transient_end} s", i + 1, i + 1)
            };
            let mut p = Panel::new(title, "t (s)", format!("e{} ({unit})", i + 1));
            p.bands = run_bands(runs, |r| &r.e_band, i, scale, from);
            p.lines = run_lines(runs, |r| &r.e_band.mean, i, scale, from);
            p.legend = if i == 0 && col == 1 {
                Legend::UpperRight
            } else {
                Legend::None
            };
            panels.push(p);
        }
    }
    let fig = Chart {
        title:
            "Fig. 2: tracking errors e = q - q_d (mean and min-max band between recorded samples)"
                .into(),
        rows: n,
        cols: 2,
        panels,
        size: (1400, height),
    };
    written.extend(write_figure(&fig, dir, "fig2_errors")?);

    // Fig. 3: tau_p (the same for every run).
    let mut panels = Vec::new();
    for i in 0..n {
        let mut p = Panel::new(
            format!("joint {}", i + 1),
            "t (s)",
            format!("tau_p{} ({})", i + 1, effort_unit(model, i)),
        );
        p.lines.push(Line {
            label: String::new(),
            color: RGBColor(90, 90, 90),
            stroke: Stroke::Solid,
            points: curve(
                &runs[0].recording,
                &runs[0].recording.tau_p,
                i,
                1.0,
                f64::MIN,
            ),
        });
        p.legend = Legend::None;
        panels.push(p);
    }
    let fig = Chart {
        title: "Fig. 3: the external perturbation tau_p".into(),
        rows: n,
        cols: 1,
        panels,
        size: (1000, height),
    };
    written.extend(write_figure(&fig, dir, "fig3_perturbation")?);

    // Fig. 4: tau over the run, and over a representative 0.1 s window in the middle of the run
    // (the paper, too, shows a window), one window per law on its own scale: on a shared scale
    // one law's chatter flattens the other's torque, and clipping it would read as saturation.
    // Each law's torque is drawn as its band (the least and largest torque of the control
    // samples between recorded ones, control::Recording::tau_band) and the mean over
    // them: a recording decimated below a 20 kHz chatter would otherwise draw aliasing.
    let t_end = runs[0].recording.t.last().copied().unwrap_or(0.0);
    let window = (0.5 * t_end, 0.5 * t_end + 0.1_f64.min(0.5 * t_end));
    let cols = 1 + runs.len();
    let mut panels = Vec::new();
    for i in 0..n {
        let unit = effort_unit(model, i);
        for col in 0..cols {
            let (title, shown): (String, Vec<usize>) = if col == 0 {
                (
                    format!("joint {}: tau{}", i + 1, i + 1),
                    (0..runs.len()).collect(),
                )
            } else {
                (
                    format!(
                        "joint {}: tau{} of {}, {:.1}-{:.1} s",
                        i + 1,
                        i + 1,
                        runs[col - 1].controller,
                        window.0,
                        window.1
                    ),
                    vec![col - 1],
                )
            };
            let mut p = Panel::new(title, "t (s)", format!("tau{} ({unit})", i + 1));
            let (from, to) = if col == 0 {
                (f64::MIN, f64::MAX)
            } else {
                window
            };
            for &k in &shown {
                let r = &runs[k].recording;
                p.bands.push(Band {
                    color: controller_color(k),
                    points: band(r, &r.tau_band, i, 1.0, (from, to)),
                });
                let mut line = Line {
                    label: format!("{} (mean; band: min-max)", runs[k].controller),
                    color: controller_color(k),
                    stroke: stroke(k),
                    points: curve(r, &r.tau_band.mean, i, 1.0, from),
                };
                line.points.retain(|(t, _)| *t <= to);
                p.lines.push(line);
            }
            if col > 0 {
                p.x_range = Some(window);
            }
            p.legend = if i == 0 && col == 0 {
                Legend::UpperRight
            } else {
                Legend::None
            };
            panels.push(p);
        }
    }
    let fig = Chart {
        title:
            "Fig. 4: input torques tau, each law's band (min-max between recorded samples) and mean"
                .into(),
        rows: n,
        cols,
        panels,
        size: (700 * cols as u32, height),
    };
    written.extend(write_figure(&fig, dir, "fig4_torques")?);

    // The sliding variables, one column per law (their definitions and sizes differ), each as
    // its band between recorded samples and its mean over them, as the torque.
    let mut panels = Vec::new();
    for i in 0..n {
        for (k, r) in runs.iter().enumerate() {
            let mut p = Panel::new(
                format!("{}: {}{}", r.controller, r.sliding_symbol, i + 1),
                "t (s)",
                format!("{}{} (rad/s)", r.sliding_symbol, i + 1),
            );
            let rec = &r.recording;
            p.bands.push(Band {
                color: controller_color(k),
                points: band(rec, &rec.s_band, i, 1.0, (f64::MIN, f64::MAX)),
            });
            p.lines.push(Line {
                label: String::new(),
                color: controller_color(k),
                stroke: Stroke::Solid,
                points: curve(rec, &rec.s_band.mean, i, 1.0, f64::MIN),
            });
            p.legend = Legend::None;
            panels.push(p);
        }
    }
    let fig = Chart {
        title:
            "Sliding variables, each law on its own scale (mean and min-max band between recorded samples)"
                .into(),
        rows: n,
        cols: runs.len(),
        panels,
        size: ((500 * runs.len() as u32).clamp(1000, 2400), height),
    };
    written.extend(write_figure(&fig, dir, "fig_sliding")?);

    // Table I: this project's RMSE per joint beside the paper's, where the paper has them.
    let published: Vec<(usize, &[f64; 3])> = runs
        .iter()
        .enumerate()
        .filter_map(|(k, r)| {
            paper
                .iter()
                .find(|(name, _)| *name == r.controller)
                .map(|(_, v)| (k, v))
        })
        .collect();
    // (The paper's arm has three revolute joints; the chart is in degrees.)
    let revolute = model.joints().iter().all(|j| j.kind == JointKind::Revolute);
    if n == 3 && revolute && !published.is_empty() {
        let mut series = Vec::new();
        for (k, r) in runs.iter().enumerate() {
            series.push(BarSeries {
                label: format!("{} (this project)", r.controller),
                color: controller_color(k),
                light: false,
                values: r.metrics.rmse.iter().map(|e| e.to_degrees()).collect(),
            });
            if let Some((_, v)) = published.iter().find(|(p, _)| *p == k) {
                series.push(BarSeries {
                    label: format!("{} (paper)", r.controller),
                    color: controller_color(k),
                    light: true,
                    values: v.to_vec(),
                });
            }
        }
        let fig = BarChart {
            title: "Table I: position-tracking RMSE per joint".into(),
            groups: (1..=n).map(|i| format!("e{i}")).collect(),
            y_label: "RMSE (deg)".into(),
            series,
            size: (1000, 560),
        };
        written.extend(write_figure(&fig, dir, "table1_rmse")?);
    }
    Ok(written)
}

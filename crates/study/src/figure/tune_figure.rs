//! A tune's convergence: the best objective found against the evaluations spent, with every
//! feasible candidate's objective as a point and the starting gains' as a dashed line, on a
//! log axis.

use super::{Chart, Legend, Line, Panel, Points, Stroke, controller_color};
use crate::tune::{Tune, TuneResult};

/// The convergence figure of a tune's result. Candidates that failed a case (objectives of 1e6
/// and more by construction) are left out of the points and of the best line, which starts at
/// the first feasible one; the title counts them. The start's line is drawn when it is
/// feasible.
pub fn tune_figure(tune: &Tune, result: &TuneResult) -> Chart {
    let evaluations = &result.evaluations;
    let mut panel = Panel::new(
        "",
        "evaluations (candidates, each run in every case)",
        "objective (lower is better)",
    );
    panel.log_y = true;
    let mut best = f64::INFINITY;
    let mut line = Vec::new();
    let mut points = Vec::new();
    for e in evaluations.iter().filter(|e| e.feasible) {
        let x = (e.index + 1) as f64;
        points.push((x, e.objective));
        if e.objective < best {
            if best.is_finite() {
                line.push((x, best));
            }
            best = e.objective;
        }
        line.push((x, best));
    }
    if let (Some(&(_, y)), Some(last)) = (line.last(), evaluations.last()) {
        line.push(((last.index + 1) as f64, y));
    }
    panel.x_range = Some((0.0, evaluations.len().max(1) as f64));
    panel.points.push(Points {
        label: "a feasible candidate".into(),
        color: controller_color(7),
        filled: false,
        points,
    });
    panel.lines.push(Line {
        label: "best so far".into(),
        color: controller_color(0),
        stroke: Stroke::Solid,
        points: line,
    });
    if result.start.feasible {
        let end = evaluations.len().max(1) as f64;
        panel.lines.push(Line {
            label: "the starting gains".into(),
            color: controller_color(1),
            stroke: Stroke::Dashed,
            points: vec![(0.0, result.start.objective), (end, result.start.objective)],
        });
    }
    panel.legend = Legend::UpperRight;
    let failed = evaluations.iter().filter(|e| !e.feasible).count();
    Chart {
        title: format!(
            "tune `{}`: {} ({:?}, seed {}), {} of {} candidates failed a case",
            tune.name,
            tune.start.name(),
            tune.optimiser,
            tune.seed,
            failed,
            evaluations.len()
        ),
        rows: 1,
        cols: 1,
        panels: vec![panel],
        size: (900, 560),
    }
}

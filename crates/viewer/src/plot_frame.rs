//! Where each plot's y range and legend go, read from the data it shows.
//!
//! Two rules, so that a plot shows what a controller does rather than its first milliseconds:
//! - a plot whose transient dwarfs the rest (its full span more than [`DWARFED`] times its span
//!   after the transient) opens on the part after the transient; its title says so, and the
//!   start is one zoom-out away (the range is where the plot opens, not a clip);
//! - its legend goes to the corner where it covers the least of the drawn lines.

use std::collections::HashMap;

use rerun::external::re_sdk_types::blueprint::components::Corner2D;

/// A full span this many times the span after the transient opens the plot on the latter.
pub(crate) const DWARFED: f64 = 4.0;

/// Time bins a series is sketched in: enough to place a legend, small at any length.
const SKETCH_BINS: usize = 256;

/// The plot's occupancy grid, columns by rows, for placing the legend.
const GRID: (usize, usize) = (32, 20);

/// One series, as the least and largest value in each of [`SKETCH_BINS`] time bins, and its
/// exact least and largest value after the transient.
struct Sketch {
    /// (t, least, largest) per non-empty bin, in time order.
    bins: Vec<(f64, f64, f64)>,
    steady: Option<(f64, f64)>,
}

/// The series logged into each plot (by the plot's origin), sketched as they are logged.
pub(crate) struct Plots {
    /// s: the time axis every plot spans, and where the transient ends.
    t_range: [f64; 2],
    transient_end: f64,
    plots: HashMap<String, Vec<Sketch>>,
}

/// What the blueprint sets for one plot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Frame {
    /// The y range it opens on, when its transient dwarfs the rest (then the title says so).
    pub(crate) y_range: Option<[f64; 2]>,
    pub(crate) legend: Corner2D,
}

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

fn union(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, b) => a.or(b),
    }
}

/// `range` widened by 5 % of its span on each side (or of its magnitude when it is one value).
fn padded((lo, hi): (f64, f64)) -> [f64; 2] {
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        (0.05 * lo.abs()).max(1e-9)
    };
    [lo - pad, hi + pad]
}

impl Plots {
    /// Plots over `t_range` (s) whose transient ends at `transient_end` (s).
    pub(crate) fn new(t_range: [f64; 2], transient_end: f64) -> Self {
        Self {
            t_range,
            transient_end,
            plots: HashMap::new(),
        }
    }

    /// Records `values` (one per time in `times`) as a series of the plot at `plot`.
    pub(crate) fn add(&mut self, plot: &str, times: &[f64], values: &[f64]) {
        let [t0, t1] = self.t_range;
        let width = (t1 - t0).max(f64::MIN_POSITIVE);
        let mut bins: Vec<(f64, f64, f64)> = Vec::new();
        let mut current = usize::MAX;
        for (&t, &v) in times.iter().zip(values) {
            if !v.is_finite() {
                continue;
            }
            let bin = (((t - t0) / width * SKETCH_BINS as f64) as usize).min(SKETCH_BINS - 1);
            match bins.last_mut() {
                Some(last) if bin == current => {
                    last.1 = last.1.min(v);
                    last.2 = last.2.max(v);
                }
                _ => {
                    bins.push((t, v, v));
                    current = bin;
                }
            }
        }
        let steady = min_max(
            times
                .iter()
                .zip(values)
                .filter(|(t, _)| **t >= self.transient_end)
                .map(|(_, v)| *v),
        );
        self.plots
            .entry(plot.to_owned())
            .or_default()
            .push(Sketch { bins, steady });
    }

    /// The frame of the plot at `plot`, whose legend lists `entries` series; `steady` allows
    /// the range after the transient (off for plots that show the transient on purpose, such
    /// as the error beside its own after-the-transient plot).
    pub(crate) fn frame(&self, plot: &str, entries: usize, steady: bool) -> Frame {
        let sketches = self.plots.get(plot).map_or(&[][..], Vec::as_slice);
        let full = sketches
            .iter()
            .map(|s| min_max(s.bins.iter().flat_map(|b| [b.1, b.2])))
            .fold(None, union);
        let after = sketches.iter().map(|s| s.steady).fold(None, union);
        let transient_inside =
            self.transient_end > self.t_range[0] && self.transient_end < self.t_range[1];
        let y_range = match (full, after) {
            (Some(full), Some(after)) if steady && transient_inside => {
                let [lo, hi] = padded(after);
                ((full.1 - full.0) > DWARFED * (hi - lo)).then_some([lo, hi])
            }
            _ => None,
        };
        let shown = y_range.or_else(|| full.map(padded));
        let legend = match shown {
            Some(shown) => self.emptiest_corner(sketches, shown, entries),
            None => Corner2D::RightTop,
        };
        Frame { y_range, legend }
    }

    /// The corner whose legend-sized box (a third of the width, a row per entry) covers the
    /// fewest cells that a line crosses; ties go in the order right top, left top, right
    /// bottom, left bottom.
    fn emptiest_corner(&self, sketches: &[Sketch], [lo, hi]: [f64; 2], entries: usize) -> Corner2D {
        let (cols, rows) = GRID;
        let [t0, t1] = self.t_range;
        let col_of = |t: f64| {
            (((t - t0) / (t1 - t0).max(f64::MIN_POSITIVE) * cols as f64).max(0.0) as usize)
                .min(cols - 1)
        };
        // Rows count from the top.
        let row_of = |v: f64| ((hi - v) / (hi - lo) * rows as f64).floor();
        let mut crossed = vec![false; cols * rows];
        for sketch in sketches {
            let mut previous: Option<(f64, f64)> = None;
            for &(t, low, high) in &sketch.bins {
                // The cells between this bin's extremes and the previous bin's, in this column:
                // the line drawn through them.
                let (a, b) = match previous {
                    Some((p_lo, p_hi)) => (low.min(p_hi), high.max(p_lo)),
                    None => (low, high),
                };
                previous = Some((low, high));
                let (top, bottom) = (row_of(b), row_of(a));
                if bottom < 0.0 || top >= rows as f64 {
                    continue;
                }
                let col = col_of(t);
                for row in (top.max(0.0) as usize)..=(bottom.min(rows as f64 - 1.0) as usize) {
                    crossed[row * cols + col] = true;
                }
            }
        }
        let box_cols = cols.div_ceil(3);
        let box_rows = ((0.08 + 0.075 * entries as f64).min(0.9) * rows as f64).ceil() as usize;
        let covered = |right: bool, bottom: bool| {
            let c0 = if right { cols - box_cols } else { 0 };
            let r0 = if bottom { rows - box_rows } else { 0 };
            (r0..r0 + box_rows)
                .flat_map(|r| (c0..c0 + box_cols).map(move |c| r * cols + c))
                .filter(|&i| crossed[i])
                .count()
        };
        [
            (Corner2D::RightTop, covered(true, false)),
            (Corner2D::LeftTop, covered(false, false)),
            (Corner2D::RightBottom, covered(true, true)),
            (Corner2D::LeftBottom, covered(false, true)),
        ]
        .into_iter()
        .min_by_key(|&(_, n)| n)
        .map_or(Corner2D::RightTop, |(corner, _)| corner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn times() -> Vec<f64> {
        (0..=10_000).map(|k| k as f64 * 1e-3).collect()
    }

    /// A decay from 1 000 to a +-1 oscillation after 1 s opens on the oscillation; the same
    /// plot with the rule off, or a plot without a transient, opens on everything.
    #[test]
    fn a_dwarfing_transient_opens_on_the_rest() {
        let t = times();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1000.0 * (-20.0 * t).exp() + (50.0 * t).sin())
            .collect();
        let mut plots = Plots::new([0.0, 10.0], 1.0);
        plots.add("p", &t, &y);
        let frame = plots.frame("p", 1, true);
        let [lo, hi] = frame.y_range.expect("dwarfed");
        assert!(
            (-1.2..-0.9).contains(&lo) && (0.9..1.2).contains(&hi),
            "{lo} {hi}"
        );
        assert_eq!(plots.frame("p", 1, false).y_range, None);
        let calm: Vec<f64> = t.iter().map(|&t| (50.0 * t).sin()).collect();
        plots.add("calm", &t, &calm);
        assert_eq!(plots.frame("calm", 1, true).y_range, None);
    }

    /// The legend goes where the lines are not: a line along the top leaves the bottom
    /// corners, a decay from the top left leaves the right top.
    #[test]
    fn the_legend_goes_where_no_line_is() {
        let t = times();
        let mut plots = Plots::new([0.0, 10.0], 1.0);
        // High everywhere, one dip to the bottom on the right half: left bottom is empty.
        let y: Vec<f64> = t
            .iter()
            .map(|&t| if (7.0..7.1).contains(&t) { -1.0 } else { 1.0 })
            .collect();
        plots.add("top", &t, &y);
        assert_eq!(plots.frame("top", 1, false).legend, Corner2D::LeftBottom);
        // A decay from 1 to 0 at the bottom: the right top is empty.
        let decay: Vec<f64> = t.iter().map(|&t| (-5.0 * t).exp()).collect();
        plots.add("decay", &t, &decay);
        assert_eq!(plots.frame("decay", 1, false).legend, Corner2D::RightTop);
        // The same, upside down: the right bottom.
        let rise: Vec<f64> = decay.iter().map(|v| -v).collect();
        plots.add("rise", &t, &rise);
        assert_eq!(plots.frame("rise", 1, false).legend, Corner2D::RightBottom);
    }
}

//! A stability map: two grid axes of a sweep, one panel per controller, each cell coloured by
//! the median RMSE of its runs (logarithmic colour scale, shared by all panels) when all of
//! them completed, grey when all diverged, hatched-light with the completed fraction when some
//! did; the value is written in the cell.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::FONT_FAMILY;
use super::output::Figure;

/// One cell: the runs' outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// No run.
    Empty,
    /// Every run completed; the median RMSE, deg.
    Stable(f64),
    /// Some completed: (completed, runs, their median RMSE).
    Partial(usize, usize, f64),
    /// None completed.
    Diverged,
}

/// The map of every controller over two axes.
#[derive(Clone, Debug)]
pub struct StabilityMap {
    /// The title.
    pub title: String,
    /// The x axis's label (with unit) and its values.
    pub x: (String, Vec<f64>),
    /// The y axis's label (with unit) and its values.
    pub y: (String, Vec<f64>),
    /// (controller, its cells: row k holds the cells of the k-th y value, by x value).
    pub panels: Vec<(String, Vec<Vec<Cell>>)>,
    /// Pixels.
    pub size: (u32, u32),
}

/// Viridis at t in [0, 1] (five anchors, linear between them).
pub(crate) fn viridis(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = t - k as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(
        mix(A[k].0, A[k + 1].0),
        mix(A[k].1, A[k + 1].1),
        mix(A[k].2, A[k + 1].2),
    )
}

/// Whether text on `color` should be white (a dark fill).
pub(crate) fn is_dark(color: RGBColor) -> bool {
    let luma = 0.3 * color.0 as f64 + 0.59 * color.1 as f64 + 0.11 * color.2 as f64;
    luma < 140.0
}

/// Draws one cell of a grid chart: `fill` over [x, x + 1] x [y, y + 1] less `inset` (x, y) on
/// each side, and `text` centred on it, white when `dark`.
pub(crate) fn draw_cell<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    (x, y): (f64, f64),
    inset: (f64, f64),
    fill: ShapeStyle,
    text: String,
    dark: bool,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [
                (x + inset.0, y + inset.1),
                (x + 1.0 - inset.0, y + 1.0 - inset.1),
            ],
            fill,
        )))
        .map_err(e)?;
    let color = if dark { WHITE } else { BLACK };
    let style =
        (FONT_FAMILY, 13)
            .into_font()
            .color(&color)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ));
    chart
        .draw_series(std::iter::once(Text::new(text, (x + 0.5, y + 0.5), style)))
        .map_err(e)?;
    Ok(())
}

fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&v.abs()) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

impl Figure for StabilityMap {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
        root.fill(&WHITE).map_err(e)?;
        let (top, body) = root.split_vertically(64);
        top.titled(&self.title, (FONT_FAMILY, 20)).map_err(e)?;
        top.draw_text(
            "colour: median RMSE (log scale, dark = small); grey: every run diverged; light: some diverged (completed/runs)",
            &(FONT_FAMILY, 13).into_text_style(&top),
            (12, 44),
        )
        .map_err(e)?;
        let values: Vec<f64> = self
            .panels
            .iter()
            .flat_map(|(_, rows)| rows.iter().flatten())
            .filter_map(|c| match c {
                Cell::Stable(v) | Cell::Partial(_, _, v) if *v > 0.0 && v.is_finite() => {
                    Some(v.log10())
                }
                _ => None,
            })
            .collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let shade = |v: f64| {
            if !(lo.is_finite() && hi > lo) {
                viridis(0.5)
            } else {
                viridis((v.log10() - lo) / (hi - lo))
            }
        };
        let (nx, ny) = (self.x.1.len().max(1), self.y.1.len().max(1));
        let areas = body.split_evenly((1, self.panels.len().max(1)));
        for (area, (name, rows)) in areas.iter().zip(&self.panels) {
            let xs = self.x.1.clone();
            let ys = self.y.1.clone();
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .caption(name, (FONT_FAMILY, 17))
                .x_label_area_size(44)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
                .map_err(e)?;
            let x_fmt = move |v: &f64| {
                let k = v.floor() as usize;
                if (v - k as f64 - 0.5).abs() < 1e-6 {
                    xs.get(k).map(|x| short(*x)).unwrap_or_default()
                } else {
                    String::new()
                }
            };
            let y_fmt = move |v: &f64| {
                let k = v.floor() as usize;
                if (v - k as f64 - 0.5).abs() < 1e-6 {
                    ys.get(k).map(|y| short(*y)).unwrap_or_default()
                } else {
                    String::new()
                }
            };
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(2 * nx + 1)
                .y_labels(2 * ny + 1)
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .x_desc(&self.x.0)
                .y_desc(&self.y.0)
                .label_style((FONT_FAMILY, 14))
                .axis_desc_style((FONT_FAMILY, 15))
                .draw()
                .map_err(e)?;
            for (iy, row) in rows.iter().enumerate() {
                for (ix, cell) in row.iter().enumerate() {
                    let (x, y) = (ix as f64, iy as f64);
                    let (fill, text, dark) = match *cell {
                        Cell::Empty => continue,
                        Cell::Stable(v) => {
                            let c = shade(v);
                            (c.filled(), short(v), is_dark(c))
                        }
                        Cell::Partial(k, m, v) => (
                            shade(v).mix(0.35).filled(),
                            format!("{} ({k}/{m})", short(v)),
                            false,
                        ),
                        Cell::Diverged => (
                            RGBColor(200, 200, 200).filled(),
                            "diverged".to_string(),
                            false,
                        ),
                    };
                    draw_cell(&mut chart, (x, y), (0.02, 0.02), fill, text, dark)?;
                }
            }
        }
        root.present().map_err(e)
    }
}

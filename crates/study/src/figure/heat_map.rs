//! A heat map of named rows and columns (laws x protocols, say): each cell coloured by its
//! value on a linear viridis scale (bright = better, by the map's sense), the value written
//! in it, grey where there is none.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::FONT_FAMILY;
use super::output::Figure;
use super::stability_map::{draw_cell, is_dark, viridis};

/// Named rows x named columns of values.
#[derive(Clone, Debug)]
pub struct HeatMap {
    /// The title.
    pub title: String,
    /// What the colour and the numbers say, under the title.
    pub note: String,
    /// The rows' names, top first.
    pub rows: Vec<String>,
    /// The columns' names, left first.
    pub columns: Vec<String>,
    /// `values[r][c]` (`None`: grey, no number).
    pub values: Vec<Vec<Option<f64>>>,
    /// Small values are the good ones (drawn bright).
    pub low_is_good: bool,
    /// Pixels.
    pub size: (u32, u32),
}

impl Figure for HeatMap {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
        root.fill(&WHITE).map_err(e)?;
        let (top, body) = root.split_vertically(64);
        top.titled(&self.title, (FONT_FAMILY, 20)).map_err(e)?;
        top.draw_text(
            &self.note,
            &(FONT_FAMILY, 13).into_text_style(&top),
            (12, 44),
        )
        .map_err(e)?;
        let all: Vec<f64> = self.values.iter().flatten().flatten().copied().collect();
        let lo = all.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let shade = |v: f64| {
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            viridis(if self.low_is_good { 1.0 - t } else { t })
        };
        let (nx, ny) = (self.columns.len().max(1), self.rows.len().max(1));
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(170)
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
            .map_err(e)?;
        let columns = self.columns.clone();
        let rows = self.rows.clone();
        let at = |names: &[String], v: f64, flip: bool| {
            let k = v.floor() as usize;
            if (v - k as f64 - 0.5).abs() > 1e-6 {
                return String::new();
            }
            let k = if flip {
                names.len().wrapping_sub(k + 1)
            } else {
                k
            };
            names.get(k).cloned().unwrap_or_default()
        };
        let x_fmt = move |v: &f64| at(&columns, *v, false);
        let y_fmt = move |v: &f64| at(&rows, *v, true);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(2 * nx + 1)
            .y_labels(2 * ny + 1)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style((FONT_FAMILY, 14))
            .draw()
            .map_err(e)?;
        for (r, row) in self.values.iter().enumerate() {
            // The first row on top.
            let y = (ny - 1 - r) as f64;
            for (c, value) in row.iter().enumerate() {
                let x = c as f64;
                let (fill, text, dark) = match value {
                    Some(v) => {
                        let color = shade(*v);
                        (color.filled(), format!("{v:.1}"), is_dark(color))
                    }
                    None => (RGBColor(200, 200, 200).filled(), String::new(), false),
                };
                draw_cell(&mut chart, (x, y), (0.02, 0.04), fill, text, dark)?;
            }
        }
        root.present().map_err(e)
    }
}

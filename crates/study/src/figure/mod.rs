//! Figures as PNG and SVG files, drawn with plotters and the embedded DejaVu Sans font (no
//! system fonts, no Python): the paper's Figs. 1-4 and a Table I figure from a study's runs
//! ([`paper_figures`]), a sweep's per-axis plots and stability maps ([`sweep_figures`]), and a tune's convergence
//! ([`tune_figure`]).

mod bar_chart;
mod chart;
mod heat_map;
mod output;
mod paper_figures;
mod stability_map;
mod sweep_figures;
mod tune_figure;

pub use bar_chart::{BarChart, BarSeries};
pub use chart::{Band, Chart, Legend, Line, Panel, Points, Stroke, decimate};
pub use heat_map::HeatMap;
pub use output::{Figure, write_figure};
pub use paper_figures::paper_figures;
pub use stability_map::StabilityMap;
pub use sweep_figures::sweep_figures;
pub use tune_figure::tune_figure;

use plotters::style::RGBColor;

/// The font family every figure uses: DejaVu Sans, registered once from the bytes built in.
pub(crate) const FONT_FAMILY: &str = "sans-serif";

static FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded font with plotters (once per process).
pub(crate) fn register_font() -> Result<(), String> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, plotters::style::FontStyle::Normal, FONT)
            .map_err(|_| "the embedded DejaVu Sans font cannot be read".to_string())
    })
    .clone()
}

/// The colour of controller number `k` in figures ([`crate::palette`], as in the viewer).
pub fn controller_color(k: usize) -> RGBColor {
    let [r, g, b] = crate::palette::controller_rgb(k);
    RGBColor(r, g, b)
}

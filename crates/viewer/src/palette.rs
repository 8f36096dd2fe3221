//! Colours: one per controller, so that every plot and arm of a controller shares it.

use rerun::Color;

/// The colour of the `index`-th controller: [`study::palette`], shared with the figures.
pub(crate) fn controller(index: usize) -> Color {
    let [r, g, b] = study::palette::controller_rgb(index);
    Color::from_rgb(r, g, b)
}

/// The reference (desired) trajectory: grey.
pub(crate) fn desired() -> Color {
    Color::from_rgb(110, 110, 110)
}

/// The ghost arm at the desired pose: a translucent warm grey, unlike any controller's colour
/// and any usual URDF material.
pub(crate) fn ghost() -> Color {
    Color::from_unmultiplied_rgba(250, 200, 120, 115)
}

/// Per-joint series (perturbation, and each controller's s and tau): ten distinguishable
/// colours, the first three as before.
pub(crate) fn joint(index: usize) -> Color {
    const J: [[u8; 3]; 10] = [
        [23, 190, 207],
        [188, 189, 34],
        [227, 119, 194],
        [127, 127, 127],
        [255, 187, 120],
        [152, 223, 138],
        [197, 176, 213],
        [255, 152, 150],
        [174, 199, 232],
        [196, 156, 148],
    ];
    let [r, g, b] = J[index % J.len()];
    Color::from_rgb(r, g, b)
}

/// `color` faint (translucent): a band's edges under the series it bounds.
pub(crate) fn faint(color: Color) -> Color {
    let [r, g, b, _] = color.to_array();
    Color::from_unmultiplied_rgba(r, g, b, 110)
}

//! The controllers' colours, one list for the viewer, the figures and the docs' pictures: the
//! k-th controller of a run has colour k in every panel and figure. Fourteen, one per
//! registered law, so that a run of every law repeats none: Tableau's ten (matplotlib's
//! `tab10`, blue first: the proposed law in the paper scenario) and four saturated hues far
//! from them (violet, magenta, azure, crimson). Every one is of middle lightness, so that it
//! reads as a line or a label on Rerun's dark panels as on a figure's white (the four darker
//! hues of before, navy, teal, maroon and black, vanished on the dark panels). Beyond fourteen
//! the list repeats.

/// The controllers' colours, sRGB.
pub const CONTROLLER_RGB: [[u8; 3]; 14] = [
    [31, 119, 180],  // blue
    [255, 127, 14],  // orange
    [44, 160, 44],   // green
    [214, 39, 40],   // red
    [148, 103, 189], // purple
    [140, 86, 75],   // brown
    [227, 119, 194], // pink
    [127, 127, 127], // grey
    [188, 189, 34],  // olive
    [23, 190, 207],  // cyan
    [150, 30, 255],  // violet
    [255, 0, 210],   // magenta
    [0, 105, 255],   // azure
    [255, 0, 120],   // crimson
];

/// The colour of the `k`-th controller of a run, sRGB.
pub fn controller_rgb(k: usize) -> [u8; 3] {
    CONTROLLER_RGB[k % CONTROLLER_RGB.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pair of colours is at least 25 apart in CIE76 (L*a*b* distance from sRGB, D65):
    /// clearly distinct side by side, a just-noticeable difference being about 2.3. Every
    /// colour's lightness L* is within [40, 75]: at least 30 from the viewer's dark panels
    /// (L* about 5) and from a figure's white (100).
    #[test]
    fn fourteen_distinguishable_colours() {
        fn lab([r, g, b]: [u8; 3]) -> [f64; 3] {
            let lin = |c: u8| {
                let c = c as f64 / 255.0;
                if c <= 0.04045 {
                    c / 12.92
                } else {
                    ((c + 0.055) / 1.055).powf(2.4)
                }
            };
            let (r, g, b) = (lin(r), lin(g), lin(b));
            let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
            let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
            let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
            let f = |t: f64| {
                if t > 0.008856 {
                    t.cbrt()
                } else {
                    7.787 * t + 16.0 / 116.0
                }
            };
            [
                116.0 * f(y) - 16.0,
                500.0 * (f(x) - f(y)),
                200.0 * (f(y) - f(z)),
            ]
        }
        let mut closest = f64::INFINITY;
        for c in &CONTROLLER_RGB {
            let l = lab(*c)[0];
            assert!((40.0..=75.0).contains(&l), "{c:?}: lightness {l:.1}");
        }
        for (i, a) in CONTROLLER_RGB.iter().enumerate() {
            for b in &CONTROLLER_RGB[i + 1..] {
                let (la, lb) = (lab(*a), lab(*b));
                let d = la
                    .iter()
                    .zip(&lb)
                    .map(|(p, q)| (p - q).powi(2))
                    .sum::<f64>()
                    .sqrt();
                closest = closest.min(d);
            }
        }
        assert!(
            closest >= 25.0,
            "two colours only {closest:.1} apart (CIE76)"
        );
        assert_eq!(
            CONTROLLER_RGB.len(),
            control::Registry::builtin().names().len(),
            "one colour per registered law"
        );
    }
}

//! `sin_cos` in one pass: the fdlibm/musl kernels with Cody-Waite reduction by pi/2.
//!
//! `f64::sin_cos` calls the C library's `sin` and `cos` separately; the joint rotations of
//! every kinematics pass need both, and two library calls per joint were half the cost of
//! forward kinematics. This shares one argument reduction and evaluates the same minimax
//! polynomials as fdlibm (error below 1 ulp on the reduced range). Arguments beyond
//! 2^19 pi/2 (about 8e5 rad), where the three-part reduction is no longer exact, fall back to
//! the standard library.

// The fdlibm constants are kept digit for digit as published.
#![allow(clippy::excessive_precision)]

const TOINT: f64 = 1.5 / f64::EPSILON;
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

#[inline]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let v = z * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

#[inline]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

fn biased_exponent(x: f64) -> i64 {
    ((x.to_bits() >> 52) & 0x7ff) as i64
}

/// (sin x, cos x).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let ax = x.abs();
    if ax <= std::f64::consts::FRAC_PI_4 {
        return (kernel_sin(x, 0.0), kernel_cos(x, 0.0));
    }
    if !(ax < 8.0e5) {
        return x.sin_cos();
    }
    // Cody-Waite reduction x = n pi/2 + (y0 + y1), as musl's __rem_pio2 (medium case).
    let f = x * INV_PIO2 + TOINT - TOINT;
    let n = f as i64;
    let mut r = x - f * PIO2_1;
    let mut w = f * PIO2_1T;
    let mut y0 = r - w;
    let ex = biased_exponent(x);
    if ex - biased_exponent(y0) > 16 {
        let t = r;
        w = f * PIO2_2;
        r = t - w;
        w = f * PIO2_2T - ((t - r) - w);
        y0 = r - w;
        if ex - biased_exponent(y0) > 49 {
            let t = r;
            w = f * PIO2_3;
            r = t - w;
            w = f * PIO2_3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    /// Against the C library over a wide spread of arguments, to within 1 ulp-scale error.
    #[test]
    fn agrees_with_the_standard_library() {
        let mut x = -1.0e5;
        let mut worst: f64 = 0.0;
        while x < 1.0e5 {
            for v in [x, x * 1e-3, x * 1e-6, 1.0e6 * x] {
                let (s, c) = sin_cos(v);
                worst = worst.max((s - v.sin()).abs()).max((c - v.cos()).abs());
            }
            x += 0.987_654_321;
        }
        assert!(worst < 2.5e-16, "worst error {worst:e}");
        for v in [
            0.0,
            -0.0,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            1e-300,
        ] {
            let (s, c) = sin_cos(v);
            assert!(
                (s - v.sin()).abs() < 2.5e-16 && (c - v.cos()).abs() < 2.5e-16,
                "{v}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }
}

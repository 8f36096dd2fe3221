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
        return std_sin_cos(x);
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

/// The standard library's `sin_cos`, for the arguments the reduction above does not cover.
/// Out of line on purpose: inlined, the compiler treated the library call as free of side
/// effects and made it on every call, before the test that selects it (measured: a call of
/// glibc's `sincos` for every `sin_cos`, a tenth of a paper run).
#[cold]
#[inline(never)]
fn std_sin_cos(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// [`sin_cos`] of four arguments at once, lane by lane the same bits. On x86-64 CPUs with AVX2
/// (checked at run time) the common case (an argument below 8e5 rad whose reduction by pi/2
/// needs no refinement) is computed for the four lanes in 256-bit registers, with the same
/// IEEE operations in the same order as [`sin_cos`]; the lanes that need the rare cases
/// (refinement near a multiple of pi/2, a huge or non-finite argument) are recomputed by
/// [`sin_cos`]. Elsewhere it is four calls of [`sin_cos`].
#[inline]
pub fn sin_cos4(x: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::has_avx2() {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { sin_cos4_avx2(x) };
    }
    let mut sin = [0.0; 4];
    let mut cos = [0.0; 4];
    for k in 0..4 {
        (sin[k], cos[k]) = sin_cos(x[k]);
    }
    (sin, cos)
}

/// [`sin_cos4`] in AVX2 registers (inlined into callers compiled for AVX2, so that the four
/// arguments need not pass through memory).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn sin_cos4_avx2(x: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
    use std::arch::x86_64::*;
    let set = _mm256_set1_pd;
    let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
    // SAFETY: `x` is four f64, read unaligned.
    let xv = unsafe { _mm256_loadu_pd(x.as_ptr()) };
    let ax = _mm256_and_pd(xv, _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX)));
    // All ones where |x| <= pi/4, where `sin_cos` evaluates the kernels at (x, 0), quadrant 0.
    let small = _mm256_cmp_pd::<_CMP_LE_OQ>(ax, set(std::f64::consts::FRAC_PI_4));
    // The first step of the Cody-Waite reduction; t's last bits hold the integer n = f.
    let t = add(mul(xv, set(INV_PIO2)), set(TOINT));
    let f = sub(t, set(TOINT));
    let r = sub(xv, mul(f, set(PIO2_1)));
    let w = mul(f, set(PIO2_1T));
    let y0r = sub(r, w);
    let y1r = sub(sub(r, y0r), w);
    let y0 = _mm256_blendv_pd(y0r, xv, small);
    let y1 = _mm256_andnot_pd(small, y1r);
    let quadrant = _mm256_andnot_si256(
        _mm256_castpd_si256(small),
        _mm256_and_si256(_mm256_castpd_si256(t), _mm256_set1_epi64x(3)),
    );
    // kernel_sin(y0, y1).
    let z = mul(y0, y0);
    let v = mul(z, y0);
    let rs = add(
        set(S2),
        mul(
            z,
            add(
                set(S3),
                mul(z, add(set(S4), mul(z, add(set(S5), mul(z, set(S6)))))),
            ),
        ),
    );
    let s = sub(
        y0,
        sub(
            sub(mul(z, sub(mul(set(0.5), y1), mul(v, rs))), y1),
            mul(v, set(S1)),
        ),
    );
    // kernel_cos(y0, y1).
    let zz = mul(z, z);
    let rc = add(
        mul(z, add(set(C1), mul(z, add(set(C2), mul(z, set(C3)))))),
        mul(
            mul(zz, zz),
            add(set(C4), mul(z, add(set(C5), mul(z, set(C6))))),
        ),
    );
    let hz = mul(set(0.5), z);
    let wc = sub(set(1.0), hz);
    let c = add(
        wc,
        add(sub(sub(set(1.0), wc), hz), sub(mul(z, rc), mul(y0, y1))),
    );
    // Quadrants 0..3: (s, c), (c, -s), (-s, -c), (-c, s).
    let one = _mm256_set1_epi64x(1);
    let odd = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(quadrant, one), one));
    let sin_flip = _mm256_slli_epi64::<62>(_mm256_and_si256(quadrant, _mm256_set1_epi64x(2)));
    let cos_flip = _mm256_slli_epi64::<63>(_mm256_and_si256(
        _mm256_xor_si256(quadrant, _mm256_srli_epi64::<1>(quadrant)),
        one,
    ));
    let sin_v = _mm256_xor_pd(_mm256_blendv_pd(s, c, odd), _mm256_castsi256_pd(sin_flip));
    let cos_v = _mm256_xor_pd(_mm256_blendv_pd(c, s, odd), _mm256_castsi256_pd(cos_flip));
    let mut sin = [0.0; 4];
    let mut cos = [0.0; 4];
    // SAFETY: four f64 each, written unaligned.
    unsafe {
        _mm256_storeu_pd(sin.as_mut_ptr(), sin_v);
        _mm256_storeu_pd(cos.as_mut_ptr(), cos_v);
    }
    // The lanes `sin_cos` takes elsewhere: refinement near a multiple of pi/2 (the exponent of
    // y0 more than 16 below x's), beyond 8e5 rad, not finite.
    let exponent = |v: __m256d| {
        _mm256_and_si256(
            _mm256_srli_epi64::<52>(_mm256_castpd_si256(v)),
            _mm256_set1_epi64x(0x7ff),
        )
    };
    let refine = _mm256_cmpgt_epi64(
        _mm256_sub_epi64(exponent(xv), exponent(y0r)),
        _mm256_set1_epi64x(16),
    );
    let in_range = _mm256_cmp_pd::<_CMP_LT_OQ>(ax, set(8.0e5));
    let rare = _mm256_andnot_pd(
        small,
        _mm256_or_pd(
            _mm256_castsi256_pd(refine),
            _mm256_xor_pd(in_range, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))),
        ),
    );
    let rare = _mm256_movemask_pd(rare);
    if rare != 0 {
        rare_lanes(x, rare, &mut sin, &mut cos);
    }
    (sin, cos)
}

/// [`sin_cos`] for the lanes of `sin_cos4_avx2` set in the mask `rare`; kept out of line so that
/// the common path is small enough to be inlined into its callers.
#[cold]
#[inline(never)]
fn rare_lanes(x: &[f64; 4], rare: i32, sin: &mut [f64; 4], cos: &mut [f64; 4]) {
    for k in 0..4 {
        if rare & (1 << k) != 0 {
            (sin[k], cos[k]) = sin_cos(x[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{sin_cos, sin_cos4};

    /// The lanes give `sin_cos`'s bits: arguments spread over +-1e5 rad and beyond, next to
    /// multiples of pi/2 (where the reduction needs its refinements), at +-pi/4 (the edge of the
    /// unreduced range), tiny, huge and non-finite.
    #[test]
    fn lanes_give_the_scalar_bits() {
        let mut args: Vec<f64> = Vec::new();
        let mut x = -1.0e5;
        while x < 1.0e5 {
            args.extend([x, x * 1e-3, x * 1e-6, 1.0e6 * x]);
            x += 0.987_654_321;
        }
        for m in -2000..2000 {
            let near = m as f64 * std::f64::consts::FRAC_PI_2;
            let mut v = near;
            for _ in 0..4 {
                args.extend([v, -v]);
                v = f64::from_bits(v.to_bits() + 1);
            }
        }
        let quarter = std::f64::consts::FRAC_PI_4;
        let mut v = f64::from_bits(quarter.to_bits() - 8);
        for _ in 0..16 {
            args.extend([v, -v]);
            v = f64::from_bits(v.to_bits() + 1);
        }
        args.extend([
            0.0,
            -0.0,
            1e-300,
            -1e-310,
            7.9e5,
            8.1e5,
            1e300,
            f64::NAN,
            f64::INFINITY,
        ]);
        while !args.len().is_multiple_of(4) {
            args.push(0.5);
        }
        let bits = |v: f64| if v.is_nan() { u64::MAX } else { v.to_bits() };
        for chunk in args.chunks_exact(4) {
            let lanes: [f64; 4] = [chunk[0], chunk[1], chunk[2], chunk[3]];
            let (s, c) = sin_cos4(&lanes);
            for k in 0..4 {
                let (s1, c1) = sin_cos(lanes[k]);
                assert_eq!(
                    (bits(s[k]), bits(c[k])),
                    (bits(s1), bits(c1)),
                    "x = {:e}",
                    lanes[k]
                );
            }
        }
    }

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

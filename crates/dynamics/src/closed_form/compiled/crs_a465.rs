//! The closed form's evaluation compiled in for the pattern of `assets/crs_a465/crs_a465.urdf`
//! (52 terms; 3 joints, the terms depending on joints [1, 2], counted from 0).
//! Written by `ClosedFormKernel::evaluation_source`: not to be edited by hand (see
//! compiled.rs).

use super::super::{Coordinate, MAX_OUTPUTS, Term};
use super::{Basis, Key, Sums, mul};

pub(super) const KEY: Key = Key {
    coordinates: &[Coordinate::Angle, Coordinate::Angle, Coordinate::Angle],
    used: &[1, 2],
    ends: [7, 10, 12, 14, 16, 17, 34, 44, 52, 0, 0, 0, 0, 0],
    terms: &[
        (0, 0), (3, 0), (5, 0), (8, 0), (14, 0), (18, 0), (24, 0), (1, 0),
        (6, 0), (12, 0), (0, 0), (5, 0), (6, 0), (12, 0), (0, 0), (5, 0),
        (0, 0), (4, 2), (9, 2), (13, 2), (19, 2), (23, 2), (2, 3), (7, 3),
        (11, 3), (9, 4), (10, 4), (13, 4), (19, 4), (23, 4), (7, 5), (11, 5),
        (7, 6), (11, 6), (2, 0), (7, 0), (11, 0), (4, 1), (9, 1), (13, 1),
        (19, 1), (23, 1), (10, 5), (10, 6), (7, 0), (11, 0), (9, 1), (10, 1),
        (13, 1), (19, 1), (23, 1), (10, 3),
    ],
};

#[inline(always)]
pub(super) fn outputs<const W: usize>(
    c: &[Term<W>; 52],
    f: &Basis<W>,
    m: &[[f64; W]; 16],
    with_h: bool,
    out: &mut [[f64; W]; MAX_OUTPUTS],
) {
    let p0 = mul(&f[0][0], &f[1][0]);
    let p1 = mul(&f[0][1], &f[1][0]);
    let p2 = mul(&f[0][2], &f[1][0]);
    let p3 = mul(&f[0][3], &f[1][0]);
    let p4 = mul(&f[0][4], &f[1][0]);
    let p5 = mul(&f[0][0], &f[1][1]);
    let p6 = mul(&f[0][1], &f[1][1]);
    let p7 = mul(&f[0][2], &f[1][1]);
    let p8 = mul(&f[0][3], &f[1][1]);
    let p9 = mul(&f[0][4], &f[1][1]);
    let p10 = mul(&f[0][0], &f[1][2]);
    let p11 = mul(&f[0][1], &f[1][2]);
    let p12 = mul(&f[0][2], &f[1][2]);
    let p13 = mul(&f[0][3], &f[1][2]);
    let p14 = mul(&f[0][4], &f[1][2]);
    let p18 = mul(&f[0][3], &f[1][3]);
    let p19 = mul(&f[0][4], &f[1][3]);
    let p23 = mul(&f[0][3], &f[1][4]);
    let p24 = mul(&f[0][4], &f[1][4]);
    if with_h {
        let mut s = Sums::ZERO;
        s.add(0, &c[0], &p0);
        s.add(1, &c[1], &p3);
        s.add(2, &c[2], &p5);
        s.add(3, &c[3], &p8);
        s.add(0, &c[4], &p14);
        s.add(1, &c[5], &p18);
        s.add(2, &c[6], &p24);
        out[0] = s.total();
        let mut s = Sums::ZERO;
        s.add(0, &c[7], &p1);
        s.add(1, &c[8], &p6);
        s.add(2, &c[9], &p12);
        out[1] = s.total();
        let mut s = Sums::ZERO;
        s.add(0, &c[10], &p0);
        s.add(1, &c[11], &p5);
        out[2] = s.total();
        let mut s = Sums::ZERO;
        s.add(0, &c[12], &p6);
        s.add(1, &c[13], &p12);
        out[3] = s.total();
        let mut s = Sums::ZERO;
        s.add(0, &c[14], &p0);
        s.add(1, &c[15], &p5);
        out[4] = s.total();
        let mut s = Sums::ZERO;
        s.add(0, &c[16], &p0);
        out[5] = s.total();
    }
    let mut s = Sums::ZERO;
    s.add_m(0, &c[17], &m[2], &p4);
    s.add_m(1, &c[18], &m[2], &p9);
    s.add_m(2, &c[19], &m[2], &p13);
    s.add_m(3, &c[20], &m[2], &p19);
    s.add_m(0, &c[21], &m[2], &p23);
    s.add_m(1, &c[22], &m[3], &p2);
    s.add_m(2, &c[23], &m[3], &p7);
    s.add_m(3, &c[24], &m[3], &p11);
    s.add_m(0, &c[25], &m[4], &p9);
    s.add_m(1, &c[26], &m[4], &p10);
    s.add_m(2, &c[27], &m[4], &p13);
    s.add_m(3, &c[28], &m[4], &p19);
    s.add_m(0, &c[29], &m[4], &p23);
    s.add_m(1, &c[30], &m[5], &p7);
    s.add_m(2, &c[31], &m[5], &p11);
    s.add_m(3, &c[32], &m[6], &p7);
    s.add_m(0, &c[33], &m[6], &p11);
    out[6] = s.total();
    let mut s = Sums::ZERO;
    s.add_m(0, &c[34], &m[0], &p2);
    s.add_m(1, &c[35], &m[0], &p7);
    s.add_m(2, &c[36], &m[0], &p11);
    s.add_m(3, &c[37], &m[1], &p4);
    s.add_m(0, &c[38], &m[1], &p9);
    s.add_m(1, &c[39], &m[1], &p13);
    s.add_m(2, &c[40], &m[1], &p19);
    s.add_m(3, &c[41], &m[1], &p23);
    s.add_m(0, &c[42], &m[5], &p10);
    s.add_m(1, &c[43], &m[6], &p10);
    out[7] = s.total();
    let mut s = Sums::ZERO;
    s.add_m(0, &c[44], &m[0], &p7);
    s.add_m(1, &c[45], &m[0], &p11);
    s.add_m(2, &c[46], &m[1], &p9);
    s.add_m(3, &c[47], &m[1], &p10);
    s.add_m(0, &c[48], &m[1], &p13);
    s.add_m(1, &c[49], &m[1], &p19);
    s.add_m(2, &c[50], &m[1], &p23);
    s.add_m(3, &c[51], &m[3], &p10);
    out[8] = s.total();
}

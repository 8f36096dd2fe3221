//! Lanes: the number type the chain kernel is written over once, so that one set of recursions
//! serves a single state (`f64`) and `W` states at once ([`S<W>`], `W` runs of one model
//! structure advanced in lock step), as rapier writes its solver once over `SimdRealCopy` for
//! `Real` and `SimdReal`. Every operation of [`S<W>`] acts lane by lane, in the order `f64`
//! does it, so that lane k of a batch is bit for bit the value the single-state code computes
//! from lane k's inputs; the loops over lanes are what the compiler vectorises. [`V`] and [`M`]
//! are 3-vectors and 3x3 matrices of either.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

use nalgebra::{Matrix3, Vector3};

/// A number of the kernel: one `f64`, or `W` lanes of them ([`S<W>`]).
pub(crate) trait Lane:
    Copy
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Mul<f64, Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    /// How many values: 1 for `f64`.
    const WIDTH: usize;

    /// The values as the kernel's callers hold them: `f64`, or `[f64; W]` (one joint's
    /// entry of `W` states).
    type Array: Copy;

    /// The number of `a`'s values (read where it is used, not copied in ahead).
    fn load(a: &Self::Array) -> Self;

    /// `x` in every lane.
    fn splat(x: f64) -> Self;

    /// Lane `k`'s value.
    fn lane(&self, k: usize) -> f64;

    /// Lane `k` takes `x`.
    fn set_lane(&mut self, k: usize, x: f64);

    /// The square root of every lane.
    fn sqrt(self) -> Self;

    /// (sin, cos) of every lane, by [`crate::trig::sin_cos`] (four lanes at once by
    /// `sin_cos4`, the same bits).
    fn sin_cos(self) -> (Self, Self);
}

impl Lane for f64 {
    const WIDTH: usize = 1;
    type Array = f64;

    #[inline(always)]
    fn load(a: &f64) -> Self {
        *a
    }

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }

    #[inline(always)]
    fn lane(&self, _k: usize) -> f64 {
        *self
    }

    #[inline(always)]
    fn set_lane(&mut self, _k: usize, x: f64) {
        *self = x;
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }

    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        crate::trig::sin_cos(self)
    }
}

/// `W` lanes of one scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct S<const W: usize>(pub(crate) [f64; W]);

impl<const W: usize> Lane for S<W> {
    const WIDTH: usize = W;
    type Array = [f64; W];

    #[inline(always)]
    fn load(a: &[f64; W]) -> Self {
        S(*a)
    }

    #[inline(always)]
    fn splat(x: f64) -> Self {
        S([x; W])
    }

    #[inline(always)]
    fn lane(&self, k: usize) -> f64 {
        self.0[k]
    }

    #[inline(always)]
    fn set_lane(&mut self, k: usize, x: f64) {
        self.0[k] = x;
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        S(self.0.map(f64::sqrt))
    }

    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (mut sn, mut cs) = (S([0.0; W]), S([0.0; W]));
        let mut k = 0;
        while k + 4 <= W {
            let x = [self.0[k], self.0[k + 1], self.0[k + 2], self.0[k + 3]];
            let (s4, c4) = sin_cos4_out_of_line(&x);
            sn.0[k..k + 4].copy_from_slice(&s4);
            cs.0[k..k + 4].copy_from_slice(&c4);
            k += 4;
        }
        for k in k..W {
            (sn.0[k], cs.0[k]) = crate::trig::sin_cos(self.0[k]);
        }
        (sn, cs)
    }
}

/// `sin_cos4`, kept out of the kernel: inlined into its AVX2 body it made the kernel slower
/// (register pressure in a large function; docs/performance.md).
#[inline(never)]
fn sin_cos4_out_of_line(x: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
    crate::trig::sin_cos4(x)
}

macro_rules! lane_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl<const W: usize> $trait for S<W> {
            type Output = S<W>;
            #[inline(always)]
            fn $f(self, o: S<W>) -> S<W> {
                let mut r = self.0;
                for k in 0..W {
                    r[k] = self.0[k] $op o.0[k];
                }
                S(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const W: usize> Mul<f64> for S<W> {
    type Output = S<W>;
    #[inline(always)]
    fn mul(self, o: f64) -> S<W> {
        let mut r = self.0;
        for k in 0..W {
            r[k] = self.0[k] * o;
        }
        S(r)
    }
}

impl<const W: usize> Neg for S<W> {
    type Output = S<W>;
    #[inline(always)]
    fn neg(self) -> S<W> {
        S(self.0.map(|x| -x))
    }
}

impl<const W: usize> AddAssign for S<W> {
    #[inline(always)]
    fn add_assign(&mut self, o: S<W>) {
        *self = *self + o;
    }
}

/// A 3-vector of lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct V<T>(pub(crate) [T; 3]);

impl<T: Lane> V<T> {
    #[inline(always)]
    pub(crate) fn zero() -> Self {
        V([T::splat(0.0); 3])
    }

    /// The same constant vector in every lane.
    #[inline(always)]
    pub(crate) fn splat(v: &Vector3<f64>) -> Self {
        V([T::splat(v.x), T::splat(v.y), T::splat(v.z)])
    }

    #[inline(always)]
    pub(crate) fn scale(self, s: T) -> Self {
        V([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }

    #[inline(always)]
    pub(crate) fn scale_f(self, s: f64) -> Self {
        V([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }

    #[inline(always)]
    pub(crate) fn cross(self, b: V<T>) -> Self {
        let [ax, ay, az] = self.0;
        let [bx, by, bz] = b.0;
        V([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx])
    }

    #[inline(always)]
    pub(crate) fn dot(self, b: V<T>) -> T {
        self.0[0] * b.0[0] + self.0[1] * b.0[1] + self.0[2] * b.0[2]
    }

    /// The dot product with a constant vector.
    #[inline(always)]
    pub(crate) fn dot_f(self, b: &Vector3<f64>) -> T {
        self.0[0] * b.x + self.0[1] * b.y + self.0[2] * b.z
    }

    /// Lane `k` as a vector.
    #[cfg(test)]
    pub(crate) fn lane(&self, k: usize) -> Vector3<f64> {
        Vector3::new(self.0[0].lane(k), self.0[1].lane(k), self.0[2].lane(k))
    }
}

impl<T: Lane> Add for V<T> {
    type Output = V<T>;
    #[inline(always)]
    fn add(self, b: V<T>) -> V<T> {
        V([self.0[0] + b.0[0], self.0[1] + b.0[1], self.0[2] + b.0[2]])
    }
}

impl<T: Lane> Sub for V<T> {
    type Output = V<T>;
    #[inline(always)]
    fn sub(self, b: V<T>) -> V<T> {
        V([self.0[0] - b.0[0], self.0[1] - b.0[1], self.0[2] - b.0[2]])
    }
}

impl<T: Lane> Neg for V<T> {
    type Output = V<T>;
    #[inline(always)]
    fn neg(self) -> V<T> {
        V([-self.0[0], -self.0[1], -self.0[2]])
    }
}

impl<T: Lane> AddAssign for V<T> {
    #[inline(always)]
    fn add_assign(&mut self, b: V<T>) {
        *self = *self + b;
    }
}

/// A 3x3 matrix of lanes, stored by columns (`self.0[j]` is column j) as nalgebra's: a product
/// with a vector is then a sum of scaled columns, which the compiler turns into vector
/// instructions for `f64` (stored by rows, the single-state kernel took 8 % more instructions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct M<T>(pub(crate) [[T; 3]; 3]);

impl<T: Lane> M<T> {
    #[inline(always)]
    pub(crate) fn zero() -> Self {
        M([[T::splat(0.0); 3]; 3])
    }

    /// The entry at row `i`, column `j`.
    #[inline(always)]
    pub(crate) fn at(&self, i: usize, j: usize) -> T {
        self.0[j][i]
    }

    /// The entry at row `i`, column `j` takes `x`.
    #[inline(always)]
    pub(crate) fn set(&mut self, i: usize, j: usize, x: T) {
        self.0[j][i] = x;
    }

    /// The same constant matrix in every lane.
    #[inline(always)]
    pub(crate) fn splat(m: &Matrix3<f64>) -> Self {
        let e = m.as_slice(); // column-major
        let s = |k: usize| T::splat(e[k]);
        M([[s(0), s(1), s(2)], [s(3), s(4), s(5)], [s(6), s(7), s(8)]])
    }

    /// Lane k of the result is `f(k)`.
    #[inline(always)]
    pub(crate) fn from_lanes(f: impl Fn(usize) -> Matrix3<f64>) -> Self {
        let mut out = Self::zero();
        for k in 0..T::WIDTH {
            let m = f(k);
            for i in 0..3 {
                for j in 0..3 {
                    out.0[j][i].set_lane(k, m[(i, j)]);
                }
            }
        }
        out
    }

    /// Lane `k` as a matrix.
    #[cfg(test)]
    pub(crate) fn lane(&self, k: usize) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.at(i, j).lane(k))
    }

    /// self * v.
    #[inline(always)]
    pub(crate) fn mul_v(&self, v: V<T>) -> V<T> {
        let [c0, c1, c2] = &self.0;
        let [x, y, z] = v.0;
        V([
            c0[0] * x + c1[0] * y + c2[0] * z,
            c0[1] * x + c1[1] * y + c2[1] * z,
            c0[2] * x + c1[2] * y + c2[2] * z,
        ])
    }

    /// self^T * v.
    #[inline(always)]
    pub(crate) fn tr_mul_v(&self, v: V<T>) -> V<T> {
        let [c0, c1, c2] = &self.0;
        let [x, y, z] = v.0;
        V([
            c0[0] * x + c0[1] * y + c0[2] * z,
            c1[0] * x + c1[1] * y + c1[2] * z,
            c2[0] * x + c2[1] * y + c2[2] * z,
        ])
    }

    /// self * b.
    #[inline(always)]
    pub(crate) fn mul_m(&self, b: &M<T>) -> M<T> {
        let a = self;
        M(std::array::from_fn(|j| {
            std::array::from_fn(|i| {
                a.at(i, 0) * b.at(0, j) + a.at(i, 1) * b.at(1, j) + a.at(i, 2) * b.at(2, j)
            })
        }))
    }

    /// R I R^T for a symmetric I (`self` is R), the six distinct entries computed.
    #[inline(always)]
    pub(crate) fn sandwich(&self, i: &M<T>) -> M<T> {
        let a = self.mul_m(i);
        let r = self;
        let e = |p: usize, q: usize| {
            a.at(p, 0) * r.at(q, 0) + a.at(p, 1) * r.at(q, 1) + a.at(p, 2) * r.at(q, 2)
        };
        let (xx, yy, zz, xy, xz, yz) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2));
        M([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    }

    /// A constant matrix times a vector of lanes.
    #[inline(always)]
    pub(crate) fn const_mul_v(m: &Matrix3<f64>, v: V<T>) -> V<T> {
        let [x, y, z] = v.0;
        let e = m.as_slice(); // column-major
        V([
            x * e[0] + y * e[3] + z * e[6],
            x * e[1] + y * e[4] + z * e[7],
            x * e[2] + y * e[5] + z * e[8],
        ])
    }

    /// Column k.
    #[inline(always)]
    pub(crate) fn column(&self, k: usize) -> V<T> {
        V(self.0[k])
    }
}

impl<T: Lane> Add for M<T> {
    type Output = M<T>;
    #[inline(always)]
    fn add(self, b: M<T>) -> M<T> {
        M(std::array::from_fn(|i| {
            std::array::from_fn(|j| self.0[i][j] + b.0[i][j])
        }))
    }
}

impl<T: Lane> AddAssign for M<T> {
    #[inline(always)]
    fn add_assign(&mut self, b: M<T>) {
        *self = *self + b;
    }
}

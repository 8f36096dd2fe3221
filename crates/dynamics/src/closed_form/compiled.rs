//! Patterns of terms whose evaluation is compiled in: the same sums as the closed form's
//! interpreted loop over its terms, in the same order (so the same bits), with every index a
//! constant, so that the products and monomials stay in registers and the terms cost no
//! loads of indices (what that gained on the CRS A465: docs/performance.md).
//!
//! A pattern is the structure of a model's closed form (which terms remain, with which product
//! of basis functions and which velocity monomial), not its coefficients: a payload, a changed
//! mass or inertia keeps it, so batches of perturbed models use the compiled evaluation too
//! whenever their pattern is one of these. Every other pattern is interpreted.
//!
//! Each file under `compiled/` is written by [`ClosedFormKernel::evaluation_source`] (the
//! `closed_form_source` example prints it for a URDF) and holds its pattern (`KEY`) and its
//! evaluation (`outputs`); the test `compiled_patterns_are_current` writes each again from its
//! model and fails when a file differs. To compile in another pattern: write its file with the
//! example, add a module and a variant of [`Compiled`] here, and a case to that test.

use std::fmt::Write;

// `Sums` and `mul` are the interpreted loop's own; the generated files name them from here.
use super::{BASIS, ClosedFormLanes, Coordinate, MAX_CLOSED_FORM_USED, MAX_OUTPUTS, Pattern, Term};
use super::{Sums, mul};

// Written by `source`, as it writes them (not in rustfmt's layout).
#[rustfmt::skip]
mod crs_a465;

/// The basis functions of the used joints, in every lane (all 1 beyond the used joints).
pub(super) type Basis<const W: usize> = [[[f64; W]; BASIS]; MAX_CLOSED_FORM_USED];

/// A pattern of terms as a compiled file holds it.
pub(super) struct Key {
    pub(super) coordinates: &'static [Coordinate],
    pub(super) used: &'static [usize],
    pub(super) ends: [u16; MAX_OUTPUTS],
    /// Each term's product and monomial, in order.
    pub(super) terms: &'static [(u8, u8)],
}

/// A pattern whose evaluation is compiled in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Compiled {
    /// The CRS A465's (`assets/crs_a465/crs_a465.urdf`): 52 terms over its last two joints.
    CrsA465,
}

impl Compiled {
    const ALL: [Compiled; 1] = [Compiled::CrsA465];

    fn key(self) -> &'static Key {
        match self {
            Compiled::CrsA465 => &crs_a465::KEY,
        }
    }

    /// The compiled pattern that `pattern` with `terms` is, if any.
    pub(super) fn find<const N: usize, const W: usize>(
        pattern: &Pattern<N>,
        terms: &[Term<W>],
    ) -> Option<Self> {
        Self::ALL.into_iter().find(|c| {
            let key = c.key();
            pattern.coordinates[..] == *key.coordinates
                && *pattern.used == *key.used
                && pattern.ends == key.ends
                && terms.len() == key.terms.len()
                && terms
                    .iter()
                    .zip(key.terms)
                    .all(|(t, &(product, monomial))| (t.product, t.monomial) == (product, monomial))
        })
    }

    /// H's lower triangle (when `with_h`) and the bias into `out` from the terms' coefficients,
    /// the used joints' basis functions and the velocity monomials; `false` (and nothing
    /// written) when `terms` are not this pattern's count.
    #[inline(always)]
    pub(super) fn outputs<const W: usize>(
        self,
        terms: &[Term<W>],
        basis: &Basis<W>,
        monomials: &[[f64; W]; 16],
        with_h: bool,
        out: &mut [[f64; W]; MAX_OUTPUTS],
    ) -> bool {
        match self {
            Compiled::CrsA465 => match terms.try_into() {
                Ok(c) => crs_a465::outputs(c, basis, monomials, with_h, out),
                Err(_) => return false,
            },
        }
        true
    }
}

/// The Rust source of a compiled file for the pattern of `lanes` (see the module doc);
/// `origin` says what model it was written from.
pub(super) fn source<const N: usize, const W: usize>(
    lanes: &ClosedFormLanes<N, W>,
    origin: &str,
) -> String {
    let p = &lanes.pattern;
    let terms = &lanes.terms;
    let nh = N * (N + 1) / 2;
    let mut s = String::new();
    let coordinates: Vec<String> = p
        .coordinates
        .iter()
        .map(|c| format!("Coordinate::{c:?}"))
        .collect();
    let used: Vec<String> = p.used.iter().map(usize::to_string).collect();
    let ends: Vec<String> = p.ends.iter().map(u16::to_string).collect();
    // Writing to a String cannot fail.
    let _ = writeln!(
        s,
        "//! The closed form's evaluation compiled in for the pattern of {origin}\n\
         //! ({} terms; {} joints, the terms depending on joints {:?}, counted from 0).\n\
         //! Written by `ClosedFormKernel::evaluation_source`: not to be edited by hand (see\n\
         //! compiled.rs).\n\
         \n\
         use super::super::{{Coordinate, MAX_OUTPUTS, Term}};\n\
         use super::{{Basis, Key, Sums, mul}};\n\n\
         pub(super) const KEY: Key = Key {{\n    \
         coordinates: &[{}],\n    \
         used: &[{}],\n    \
         ends: [{}],\n    \
         terms: &[",
        terms.len(),
        N,
        p.used,
        coordinates.join(", "),
        used.join(", "),
        ends.join(", "),
    );
    for chunk in terms.chunks(8) {
        let pairs: Vec<String> = chunk
            .iter()
            .map(|t| format!("({}, {})", t.product, t.monomial))
            .collect();
        let _ = writeln!(s, "        {},", pairs.join(", "));
    }
    let _ = writeln!(
        s,
        "    ],\n}};\n\n\
         #[inline(always)]\n\
         pub(super) fn outputs<const W: usize>(\n    \
         c: &[Term<W>; {}],\n    \
         f: &Basis<W>,\n    \
         m: &[[f64; W]; 16],\n    \
         with_h: bool,\n    \
         out: &mut [[f64; W]; MAX_OUTPUTS],\n\
         ) {{",
        terms.len()
    );
    // The products the terms read, as the interpreted table forms them.
    let mut products: Vec<u8> = terms.iter().map(|t| t.product).collect();
    products.sort_unstable();
    products.dedup();
    for &product in &products {
        let digits: Vec<usize> = (0..p.used.len())
            .map(|u| (product as usize / BASIS.pow(u as u32)) % BASIS)
            .collect();
        let value = match digits[..] {
            [] => "[1.0; W]".to_string(),
            [a] => format!("f[0][{a}]"),
            [a, b] => format!("mul(&f[0][{a}], &f[1][{b}])"),
            [a, b, c, ..] => format!("mul(&mul(&f[0][{a}], &f[1][{b}]), &f[2][{c}])"),
        };
        let _ = writeln!(s, "    let p{product} = {value};");
    }
    let mut start = 0;
    for (o, &end) in p.ends.iter().enumerate().take(nh + N) {
        let end = end as usize;
        let h = o < nh;
        let indent = if h { "        " } else { "    " };
        if o == 0 {
            let _ = writeln!(s, "    if with_h {{");
        }
        if start == end {
            let _ = writeln!(s, "{indent}out[{o}] = [0.0; W];");
        } else {
            let _ = writeln!(s, "{indent}let mut s = Sums::ZERO;");
            for (i, t) in terms[start..end].iter().enumerate() {
                let (k, idx) = (i % 4, start + i);
                if h {
                    let _ = writeln!(s, "{indent}s.add({k}, &c[{idx}], &p{});", t.product);
                } else {
                    let _ = writeln!(
                        s,
                        "{indent}s.add_m({k}, &c[{idx}], &m[{}], &p{});",
                        t.monomial, t.product
                    );
                }
            }
            let _ = writeln!(s, "{indent}out[{o}] = s.total();");
        }
        if o + 1 == nh {
            let _ = writeln!(s, "    }}");
        }
        start = end;
    }
    let _ = writeln!(s, "}}");
    s
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use super::super::{ClosedFormKernel, ClosedFormLanes, StateTerms};
    use crate::Model;

    fn a465(edit: impl Fn(String) -> String) -> Model {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/crs_a465/crs_a465.urdf"
        );
        let text = std::fs::read_to_string(path).unwrap();
        Model::from_urdf_str(&edit(text)).unwrap()
    }

    /// The kernel with its pattern interpreted.
    fn interpreted(kernel: &ClosedFormKernel<3>) -> ClosedFormKernel<3> {
        let mut k = kernel.clone();
        k.lanes.compiled = None;
        k
    }

    /// A state from `x` in [0, 1): angles over several turns, rates of +-5 rad/s.
    fn state(x: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let wave = |k: f64| (x * k * 12.9898).sin();
        (
            [7.0 * wave(1.0), 7.0 * wave(2.0), 7.0 * wave(3.0)],
            [5.0 * wave(4.0), 5.0 * wave(5.0), 5.0 * wave(6.0)],
            [30.0 * wave(7.0), 20.0 * wave(8.0), 10.0 * wave(9.0)],
        )
    }

    fn bits<const N: usize>(v: [f64; N]) -> [u64; N] {
        v.map(f64::to_bits)
    }

    #[test]
    fn the_bundled_arm_and_its_heavier_versions_are_compiled() {
        assert!(
            ClosedFormKernel::<3>::new(&a465(|t| t))
                .unwrap()
                .is_compiled()
        );
        // A heavier forearm and a heavier wrist: other coefficients, the same pattern.
        let heavier = a465(|t| {
            t.replace("<mass value=\"4.9089\"/>", "<mass value=\"6.5\"/>")
                .replace("<mass value=\"0.84552\"/>", "<mass value=\"1.9\"/>")
        });
        let kernel = ClosedFormKernel::<3>::new(&heavier).unwrap();
        assert!(kernel.is_compiled());
        assert!(!kernel.same_terms(&ClosedFormKernel::<3>::new(&a465(|t| t)).unwrap()));
    }

    /// The compiled evaluation against the interpreted terms: the same bits in the forward
    /// dynamics, the bias and the state's terms, at states far from the fit's nodes.
    #[test]
    fn compiled_and_interpreted_give_the_same_bits() {
        let kernel = ClosedFormKernel::<3>::new(&a465(|t| t)).unwrap();
        let slow = interpreted(&kernel);
        assert!(kernel.is_compiled() && !slow.is_compiled());
        for i in 0..2000 {
            let (q, dq, tau) = state(i as f64 / 2000.0);
            let fast = kernel.forward_dynamics(&q, &dq, &tau).unwrap();
            assert_eq!(
                bits(fast),
                bits(slow.forward_dynamics(&q, &dq, &tau).unwrap())
            );
            assert_eq!(bits(kernel.bias(&q, &dq)), bits(slow.bias(&q, &dq)));
            let (mut a, mut b) = (StateTerms::default(), StateTerms::default());
            kernel.state_terms(&q, &dq, &mut a);
            slow.state_terms(&q, &dq, &mut b);
            assert_eq!(a, b);
            assert!(a.bias().iter().all(|v| v.is_finite()));
        }
    }

    /// Four lanes of four models of one pattern (AVX2 code where the CPU has it): each lane
    /// the interpreted single kernel of its own model, bit for bit.
    #[test]
    fn compiled_lanes_give_each_lane_its_model_bits() {
        let masses = ["4.9089", "5.5", "6.25", "3.75"];
        let kernels: Vec<ClosedFormKernel<3>> = masses
            .iter()
            .map(|m| {
                let model = a465(|t| {
                    t.replace(
                        "<mass value=\"4.9089\"/>",
                        &format!("<mass value=\"{m}\"/>"),
                    )
                });
                ClosedFormKernel::<3>::new(&model).unwrap()
            })
            .collect();
        let mut lanes = ClosedFormLanes::<3, 4>::new(&kernels[0]);
        for (l, k) in kernels.iter().enumerate() {
            assert!(lanes.set_lane(l, k));
        }
        assert!(lanes.compiled.is_some());
        for i in 0..500 {
            let states: Vec<_> = (0..4).map(|l| state((4 * i + l) as f64 / 2000.0)).collect();
            let q = std::array::from_fn(|j| std::array::from_fn(|l| states[l].0[j]));
            let dq = std::array::from_fn(|j| std::array::from_fn(|l| states[l].1[j]));
            let tau = std::array::from_fn(|j| std::array::from_fn(|l| states[l].2[j]));
            let ddq = lanes.forward_dynamics(&q, &dq, &tau).unwrap();
            let bias = lanes.bias(&q, &dq);
            for (l, k) in kernels.iter().enumerate() {
                let slow = interpreted(k);
                let (ql, dql, taul) = &states[l];
                let one = slow.forward_dynamics(ql, dql, taul).unwrap();
                assert_eq!(bits(std::array::from_fn(|j| ddq[j][l])), bits(one));
                let one = slow.bias(ql, dql);
                assert_eq!(bits(std::array::from_fn(|j| bias[j][l])), bits(one));
            }
        }
    }
}

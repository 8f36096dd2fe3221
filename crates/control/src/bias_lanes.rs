//! C(q, dq) dq + g(q) of the nominal models of a batch's model-based laws (SFSSMC), computed
//! for all the batch's runs at once: the closed form's bias in lanes
//! ([`dynamics::ClosedFormLanes::bias`]), each lane bit for bit what its law computes alone
//! ([`dynamics::ClosedFormKernel::bias`]), so that a batched run still equals its run alone.
//!
//! A lane is served when its controller names a nominal model ([`Controller::nominal`]) whose
//! closed form has the pattern of the first lane's nominal closed form (masses, inertias and
//! friction may differ); the others compute their terms themselves. Models without a closed form (more than
//! four joints) are never served: the chain kernel has no batched bias.

use crate::controller::Controller;
use dynamics::{
    BATCH_LANES, ClosedFormLanes, Kernel, LaneFamily, LanesKernel, NARROW_LANES, Width, on_width,
};

/// The nominal terms of up to [`BATCH_LANES`] runs, four or eight lanes wide (as the batch's
/// plant).
pub(crate) struct BiasLanes {
    width: Width<WideLanes>,
    /// The lanes served.
    served: [bool; BATCH_LANES],
}

/// [`Wide`] of every width.
struct WideLanes;

impl LaneFamily for WideLanes {
    type Of<const W: usize> = Wide<W>;
}

/// The closed forms of `W` lanes, their inputs and outputs.
struct Wide<const W: usize> {
    /// The lanes' closed form (never a chain kernel, see [`Wide::new`]).
    forms: LanesKernel<W>,
    /// The measured states, joint-major (`q[i][lane]`).
    q: Vec<[f64; W]>,
    dq: Vec<[f64; W]>,
    /// Each lane's terms, as a slice for its law.
    out: [Vec<f64>; W],
}

impl<const W: usize> Wide<W> {
    /// Lanes of the closed form `first`, with each of `kernels` set into its lane when it has
    /// the same pattern (`served[lane]` says which were).
    fn new(
        first: &Kernel,
        kernels: &[Option<&Kernel>],
        n: usize,
        served: &mut [bool; BATCH_LANES],
    ) -> Box<Self> {
        let mut forms = LanesKernel::of(first);
        for (lane, kernel) in kernels.iter().enumerate().take(W) {
            served[lane] = kernel.is_some_and(|k| forms.set_lane(lane, k));
        }
        Box::new(Self {
            forms,
            q: vec![[0.0; W]; n],
            dq: vec![[0.0; W]; n],
            out: std::array::from_fn(|_| vec![0.0; n]),
        })
    }

    /// Every lane's terms at its state, into `out`.
    fn compute(&mut self) {
        fn lanes<const N: usize, const W: usize>(
            form: &ClosedFormLanes<N, W>,
            q: &[[f64; W]],
            dq: &[[f64; W]],
            out: &mut [Vec<f64>; W],
        ) {
            let (Ok(q), Ok(dq)) = (
                <&[[f64; W]; N]>::try_from(q),
                <&[[f64; W]; N]>::try_from(dq),
            ) else {
                return;
            };
            let bias = form.bias(q, dq);
            for (lane, out) in out.iter_mut().enumerate() {
                for (i, value) in out.iter_mut().enumerate().take(N) {
                    *value = bias[i][lane];
                }
            }
        }
        let (q, dq, out) = (&self.q, &self.dq, &mut self.out);
        match &self.forms {
            LanesKernel::F1(form) => lanes(form, q, dq, out),
            LanesKernel::F2(form) => lanes(form, q, dq, out),
            LanesKernel::F3(form) => lanes(form, q, dq, out),
            LanesKernel::F4(form) => lanes(form, q, dq, out),
            // Not built (the chain kernel has no batched bias).
            _ => {}
        }
    }
}

impl BiasLanes {
    /// The nominal terms of the runs of `controllers` (lane by lane) on `lanes` lanes of `n`
    /// joints, or `None` when no lane would be served (no nominal model with a closed form).
    pub(crate) fn new(controllers: &[&dyn Controller], n: usize, lanes: usize) -> Option<Self> {
        let kernels: Vec<Option<&Kernel>> = controllers
            .iter()
            .map(|c| {
                c.nominal()
                    .filter(|nominal| nominal.model.dof() == n)
                    .and_then(|nominal| nominal.kernel.as_deref())
            })
            .collect();
        let first = kernels.iter().flatten().find(|k| k.is_closed_form())?;
        let mut served = [false; BATCH_LANES];
        let width = if lanes <= NARROW_LANES {
            Width::Narrow(Wide::new(first, &kernels, n, &mut served))
        } else {
            Width::Full(Wide::new(first, &kernels, n, &mut served))
        };
        Some(Self { width, served })
    }

    /// Whether lane `lane`'s terms are computed here.
    pub(crate) fn serves(&self, lane: usize) -> bool {
        self.served.get(lane).copied().unwrap_or(false)
    }

    /// Lane `lane`'s measured state for the next [`BiasLanes::compute`] (`n` values each; a
    /// lane beyond the batch's, or a state of another length, is ignored).
    pub(crate) fn set_state(&mut self, lane: usize, q: &[f64], dq: &[f64]) {
        on_width!(&mut self.width, w => {
            if lane < w.out.len() && q.len() == w.q.len() && dq.len() == w.dq.len() {
                for i in 0..q.len() {
                    w.q[i][lane] = q[i];
                    w.dq[i][lane] = dq[i];
                }
            }
        });
    }

    /// Every lane's terms at the state set last.
    pub(crate) fn compute(&mut self) {
        on_width!(&mut self.width, w => w.compute());
    }

    /// Lane `lane`'s terms of the last [`BiasLanes::compute`] (empty beyond the batch's lanes).
    pub(crate) fn terms(&self, lane: usize) -> &[f64] {
        on_width!(&self.width, w => w.out.get(lane).map_or(&[][..], |out| &out[..]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LawSpec;

    fn law(name: &str, model: &dynamics::Model) -> Box<dyn Controller + Send> {
        let spec = LawSpec::default_for(name).unwrap().check(3).unwrap();
        spec.build(model).unwrap()
    }

    /// The lanes of laws whose nominal closed forms share a pattern are served, each with the
    /// bits of its own model's closed form; a law without a model, one whose closed form has
    /// other terms, and lanes beyond the batch are not.
    #[test]
    fn serves_the_lanes_of_one_pattern_with_their_own_models_bits() {
        let a465 = dynamics::sample::crs_a465().unwrap();
        let heavier = a465.with_scaled_inertia(1.4).unwrap();
        let off_axis = a465
            .with_payload(2, 1.5, nalgebra::Vector3::new(0.1, 0.0, 0.0))
            .unwrap();
        let laws = [
            law("proposed", &a465),
            law("sfssmc", &a465),
            law("sfssmc", &off_axis),
            law("sfssmc", &heavier),
            law("pd_gravity", &a465),
        ];
        let controllers: Vec<&dyn Controller> = laws.iter().map(|l| &**l as _).collect();
        for lanes in [5, 8] {
            let mut bias = BiasLanes::new(&controllers, 3, lanes).unwrap();
            let served: Vec<bool> = (0..9).map(|lane| bias.serves(lane)).collect();
            assert_eq!(
                served,
                [false, true, false, true, false, false, false, false, false]
            );
            let states = [
                ([0.1, 0.5, -0.7], [0.3, -1.2, 2.0]),
                ([-2.0, 1.1, 0.4], [-0.5, 0.7, -3.0]),
            ];
            for lane in [1, 3] {
                let (q, dq) = states[lane / 2];
                bias.set_state(lane, &q, &dq);
            }
            bias.compute();
            for (lane, model) in [(1, &a465), (3, &heavier)] {
                let (q, dq) = states[lane / 2];
                let dynamics = Kernel::of(model).unwrap();
                let Kernel::F3(kernel) = dynamics else {
                    panic!("the A465 has a closed form");
                };
                let alone = kernel.bias(&q, &dq).map(f64::to_bits);
                let batched: Vec<u64> = bias.terms(lane).iter().map(|v| v.to_bits()).collect();
                assert_eq!(batched, alone, "lane {lane}");
            }
        }
        // No lane to serve: no lanes.
        let proposed: Vec<&dyn Controller> = vec![&*laws[0]];
        assert!(BiasLanes::new(&proposed, 3, 4).is_none());
    }
}

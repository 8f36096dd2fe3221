//! The laws a batch of runs ([`crate::simulate_batch`]) computes over its lanes at once: up to
//! [`BATCH_LANES`] runs side by side, joint by joint, so that a law's arithmetic runs in vector
//! registers across runs instead of one run at a time.
//!
//! Each law's lanes ([`crate::laws::sfssmc::SfssmcLanes`], [`crate::laws::proposed::ProposedLanes`])
//! compute the operations of the law alone in the same order, and call the same `f64::ln` and
//! `f64::exp` (lane by lane: the standard library's), so a lane's torque and sliding variable
//! are the bits its run computes alone. They take only the common case; a lane outside it (an
//! error exactly zero, a torque about to overflow, ...) is computed alone by the caller, through
//! the law's own [`Controller::compute`], which gives its value or its error.

use crate::analytic_batch::BATCH_LANES;
use crate::bias_lanes::BiasLanes;
use crate::controller::{Controller, LanesLaw};
use crate::laws::proposed::{Proposed, ProposedLanes};
use crate::laws::sfssmc::{Sfssmc, SfssmcLanes};
use crate::trajectory::Reference;

pub(crate) const W: usize = BATCH_LANES;

/// A law's inputs at a control sample, lane by lane (joint-major: `q[i][lane]`): the measured
/// state and the reference.
pub(crate) struct LaneInputs {
    pub(crate) q: Vec<[f64; W]>,
    pub(crate) dq: Vec<[f64; W]>,
    pub(crate) q_d: Vec<[f64; W]>,
    pub(crate) dq_d: Vec<[f64; W]>,
    pub(crate) ddq_d: Vec<[f64; W]>,
    /// Which lanes have their inputs at this sample and are, so far, in the common case.
    pub(crate) ready: [bool; W],
}

impl LaneInputs {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            q: vec![[0.0; W]; n],
            dq: vec![[0.0; W]; n],
            q_d: vec![[0.0; W]; n],
            dq_d: vec![[0.0; W]; n],
            ddq_d: vec![[0.0; W]; n],
            ready: [false; W],
        }
    }

    /// Lane `lane`'s measured state and reference; false (nothing set) when a length is not
    /// the lanes' joint count.
    pub(crate) fn set(
        &mut self,
        lane: usize,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
    ) -> bool {
        let n = self.q.len();
        let r = reference;
        if lane >= W || [q, dq, &r.q, &r.dq, &r.ddq].iter().any(|x| x.len() != n) {
            return false;
        }
        for i in 0..n {
            self.q[i][lane] = q[i];
            self.dq[i][lane] = dq[i];
            self.q_d[i][lane] = r.q[i];
            self.dq_d[i][lane] = r.dq[i];
            self.ddq_d[i][lane] = r.ddq[i];
        }
        self.ready[lane] = true;
        true
    }

    /// The tracking errors (e, de) of joint `i` in every lane, as [`crate::controller::errors`].
    #[inline(always)]
    pub(crate) fn errors(&self, i: usize) -> ([f64; W], [f64; W]) {
        let (mut e, mut de) = ([0.0; W], [0.0; W]);
        for l in 0..W {
            e[l] = self.q[i][l] - self.q_d[i][l];
            de[l] = self.dq[i][l] - self.dq_d[i][l];
        }
        (e, de)
    }
}

/// The laws over lanes of one batch: its SFSSMC runs given the batch's nominal terms, and its
/// runs of the proposed law (a batch of a sweep holds one law; a batch may hold both).
pub(crate) struct LawLanes {
    sfssmc: Option<SfssmcLanes>,
    proposed: Option<ProposedLanes>,
}

impl LawLanes {
    /// The lanes of `controllers` (lane by lane) on `n` joints whose law is computed here, or
    /// `None` when there are none. An SFSSMC lane is served when `bias` computes its terms.
    pub(crate) fn new(
        controllers: &mut [&mut (dyn Controller + '_)],
        bias: Option<&BiasLanes>,
        n: usize,
    ) -> Option<Self> {
        let mut sfssmc: Vec<Option<&Sfssmc>> = Vec::with_capacity(controllers.len());
        let mut proposed: Vec<Option<&Proposed>> = Vec::with_capacity(controllers.len());
        for (lane, controller) in controllers.iter_mut().enumerate() {
            let (mut s, mut p) = (None, None);
            match controller.lanes_law() {
                Some(LanesLaw::Sfssmc(law)) if bias.is_some_and(|b| b.serves(lane)) => {
                    s = Some(&*law)
                }
                Some(LanesLaw::Proposed(law)) => p = Some(&*law),
                _ => {}
            }
            sfssmc.push(s);
            proposed.push(p);
        }
        let lanes = Self {
            sfssmc: SfssmcLanes::new(&sfssmc, n),
            proposed: ProposedLanes::new(&proposed, n),
        };
        (lanes.sfssmc.is_some() || lanes.proposed.is_some()).then_some(lanes)
    }

    /// Whether lane `lane`'s law is computed here.
    pub(crate) fn serves(&self, lane: usize) -> bool {
        self.sfssmc.as_ref().is_some_and(|l| l.serves(lane))
            || self.proposed.as_ref().is_some_and(|l| l.serves(lane))
    }

    /// Lane `lane`'s inputs at this sample: its measured state, its reference and, for an
    /// SFSSMC lane, the nominal terms C(q, dq) dq + g(q) at that state.
    pub(crate) fn set_inputs(
        &mut self,
        lane: usize,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        bias: Option<&[f64]>,
    ) {
        if let Some(l) = self.sfssmc.as_mut().filter(|l| l.serves(lane))
            && let Some(bias) = bias
        {
            l.set_inputs(lane, q, dq, reference, bias);
        }
        if let Some(l) = self.proposed.as_mut().filter(|l| l.serves(lane)) {
            l.set_inputs(lane, q, dq, reference);
        }
    }

    /// Every law's torque in every lane whose inputs were set.
    pub(crate) fn compute(&mut self) {
        if let Some(l) = self.sfssmc.as_mut() {
            l.compute();
        }
        if let Some(l) = self.proposed.as_mut() {
            l.compute();
        }
    }

    /// Lane `lane`'s torque into `tau`, with `controller` left as its law alone leaves it,
    /// when it was computed here: true; false (nothing written) when the lane is to be computed
    /// alone. Clears the lane's inputs for the next sample.
    pub(crate) fn take(
        &mut self,
        lane: usize,
        controller: &mut dyn Controller,
        tau: &mut [f64],
    ) -> bool {
        match controller.lanes_law() {
            Some(LanesLaw::Sfssmc(law)) => {
                self.sfssmc.as_mut().is_some_and(|l| l.take(lane, law, tau))
            }
            Some(LanesLaw::Proposed(law)) => self
                .proposed
                .as_mut()
                .is_some_and(|l| l.take(lane, law, tau)),
            _ => false,
        }
    }
}

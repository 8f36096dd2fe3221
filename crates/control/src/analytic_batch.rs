//! The analytic plant over lanes: up to [`BATCH_LANES`] runs advanced in lock step, on models
//! of one structure (each lane's masses, inertias, armature and friction its own), each lane
//! bit for bit the [`AnalyticPlant`](crate::AnalyticPlant) it stands for.
//!
//! The RK4 stages of all lanes are computed together by the batched forward dynamics of the
//! plant's fixed-size kernel ([`dynamics::ClosedFormLanes`], [`dynamics::ChainKernelLanes`]),
//! which the compiler vectorises across lanes. Every lane takes the same operations in the
//! same order as the single plant
//! (same stage weights, same checks, same kernel arithmetic), so a run gives the same bits in a
//! batch as alone, whatever the other lanes hold. A lane that fails (a non-finite state, an
//! inertia matrix that is not positive definite) stops with the error the single plant would
//! give, and from then on computes a copy of a live lane's inputs, which nobody reads: a
//! diverging run can neither stop nor change the others.

use dynamics::{
    BATCH_LANES, FixedDynamicsLanes, Kernel, LaneFamily, LanesKernel, Model, NARROW_LANES, Width,
    on_lanes_kernel, on_width,
};

use crate::plant::{PlantError, check_state, substeps};

/// Up to [`BATCH_LANES`] analytic plants of one structure ([`AnalyticBatch::set_model`] gives a
/// lane its own model), integrated together by RK4 at a fixed substep no larger than
/// `max_step` (the same substeps as [`crate::AnalyticPlant::new`]).
#[derive(Clone, Debug)]
pub struct AnalyticBatch {
    /// Lane 0's model's kernel: the structure every lane shares.
    kernel: Box<Kernel>,
    /// The lanes' kernel and states, four or eight lanes wide.
    width: Width<WideLanes>,
    model_name: String,
    dof: usize,
    max_step: f64,
}

/// [`Wide`] of every width.
#[derive(Clone, Debug)]
struct WideLanes;

impl LaneFamily for WideLanes {
    type Of<const W: usize> = Wide<W>;
}

/// The kernel and states of `W` lanes.
#[derive(Clone, Debug)]
struct Wide<const W: usize> {
    /// Every lane's constants, in lanes.
    kernel: LanesKernel<W>,
    s: Lanes<W>,
}

/// The lanes' states, joint-major (`q[i][lane]`): the layout the batched kernel reads.
#[derive(Clone, Debug)]
struct Lanes<const W: usize> {
    lanes: usize,
    t: [f64; W],
    q: Vec<[f64; W]>,
    dq: Vec<[f64; W]>,
    tau_total: Vec<[f64; W]>,
    /// One lane's q and dq, as slices for the callers.
    q_out: [Vec<f64>; W],
    dq_out: [Vec<f64>; W],
    /// Lanes still running: set by `set_state`, cleared by a failure.
    alive: [bool; W],
}

impl<const W: usize> Wide<W> {
    fn new(kernel: &Kernel, n: usize, lanes: usize) -> Box<Self> {
        Box::new(Self {
            kernel: LanesKernel::of(kernel),
            s: Lanes {
                lanes,
                t: [0.0; W],
                q: vec![[0.0; W]; n],
                dq: vec![[0.0; W]; n],
                tau_total: vec![[0.0; W]; n],
                q_out: std::array::from_fn(|_| vec![0.0; n]),
                dq_out: std::array::from_fn(|_| vec![0.0; n]),
                alive: [false; W],
            },
        })
    }

    /// See [`AnalyticBatch::step`]; `failed` holds this width's lanes.
    fn step(&mut self, duration: f64, max_step: f64, failed: &mut [Option<PlantError>; W]) {
        let call = || -> Result<usize, PlantError> {
            if !(duration.is_finite() && duration > 0.0) {
                return Err(PlantError::BadStep {
                    what: "step duration",
                    value: duration,
                });
            }
            substeps(duration, max_step)
        };
        let substeps = match call() {
            Ok(count) => count,
            Err(_) => {
                for lane in 0..self.s.lanes {
                    if self.s.alive[lane] {
                        failed[lane] = call().err();
                        self.s.alive[lane] = false;
                    }
                }
                return;
            }
        };
        let h = duration / substeps as f64;
        let t_start = self.s.t;
        let was_running = self.s.alive;
        for k in 0..substeps {
            for lane in 0..self.s.lanes {
                if self.s.alive[lane] {
                    self.s.t[lane] = t_start[lane] + k as f64 * h;
                }
            }
            let finite = on_lanes_kernel!(&self.kernel, kernel => self.s.rk4(kernel, h, failed));
            for lane in 0..self.s.lanes {
                if self.s.alive[lane] && !finite[lane] {
                    self.s.alive[lane] = false;
                    self.s.publish(lane);
                    failed[lane] = Some(PlantError::NonFinite {
                        t: self.s.t[lane] + h,
                        q: self.s.q_out[lane].clone(),
                        dq: self.s.dq_out[lane].clone(),
                    });
                }
            }
        }
        for lane in 0..self.s.lanes {
            if self.s.alive[lane] {
                self.s.t[lane] = t_start[lane] + duration;
            }
            if was_running[lane] {
                self.s.publish(lane);
            }
        }
    }
}

impl AnalyticBatch {
    /// `lanes` plants of `model` (1 to [`BATCH_LANES`]), at rest at q = 0 and not yet
    /// running: [`AnalyticBatch::set_state`] starts a lane. Only models on which
    /// [`crate::AnalyticPlant::new`] takes a fixed-size kernel can be batched (a closed form of
    /// at most 4 joints, or a serial chain of at most 8 joints about coordinate axes); others
    /// are [`PlantError::NotBatchable`].
    pub fn new(model: &Model, max_step: f64, lanes: usize) -> Result<Self, PlantError> {
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(PlantError::BadStep {
                what: "RK4 step",
                value: max_step,
            });
        }
        let not = |reason: String| PlantError::NotBatchable {
            model: model.name().to_string(),
            reason,
        };
        if !(1..=BATCH_LANES).contains(&lanes) {
            return Err(not(format!(
                "{lanes} lanes asked for, expected 1 to {BATCH_LANES}"
            )));
        }
        let kernel = Kernel::of(model).ok_or_else(|| {
            not(
                "only models with a closed form (at most 4 joints) and serial chains of at most \
                 8 joints about coordinate axes are"
                    .to_string(),
            )
        })?;
        let n = model.dof();
        let width = if lanes <= NARROW_LANES {
            Width::Narrow(Wide::new(&kernel, n, lanes))
        } else {
            Width::Full(Wide::new(&kernel, n, lanes))
        };
        Ok(Self {
            width,
            kernel: Box::new(kernel),
            model_name: model.name().to_string(),
            dof: n,
            max_step,
        })
    }

    /// Whether a plant of `model` can take a lane of this batch ([`AnalyticBatch::set_model`]):
    /// a model of the same structure, whatever its masses, inertias, armature and friction (for
    /// a chain kernel: the same joints, axes, placements and gravity; for a closed form: the
    /// same pattern of terms, which payloads and inertia errors usually keep).
    pub fn accepts(&self, model: &Model) -> bool {
        Kernel::of(model).is_some_and(|k| self.kernel.same_structure(&k))
    }

    /// Whether `other` batches models of this batch's structure.
    pub fn same_structure(&self, other: &AnalyticBatch) -> bool {
        self.kernel.same_structure(&other.kernel)
    }

    /// Lane `lane` integrates `model` from now on (the batch was built with one model for
    /// every lane): its inertial constants may differ from the others', its structure may not.
    pub fn set_model(&mut self, lane: usize, model: &Model) -> Result<(), PlantError> {
        self.check_lane(lane)?;
        let kernel = Kernel::of(model).filter(|k| self.kernel.same_structure(k));
        let set =
            kernel.is_some_and(|k| on_width!(&mut self.width, w => w.kernel.set_lane(lane, &k)));
        if !set {
            return Err(PlantError::NotBatchable {
                model: model.name().to_string(),
                reason: format!(
                    "its joints, axes or placements differ from those of model {} in the batch",
                    self.model_name
                ),
            });
        }
        Ok(())
    }

    /// Whether `model` can be batched at all.
    pub fn supports(model: &Model) -> bool {
        Kernel::of(model).is_some()
    }

    /// The lanes of this batch.
    pub fn lanes(&self) -> usize {
        on_width!(&self.width, w => w.s.lanes)
    }

    /// The joint count.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The largest RK4 substep, s.
    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    /// Lane `lane`'s time, s (0 for a lane beyond the batch's).
    pub fn time(&self, lane: usize) -> f64 {
        on_width!(&self.width, w => w.s.t.get(lane).copied().unwrap_or(0.0))
    }

    /// Lane `lane`'s joint positions (empty for a lane beyond the batch's).
    pub fn q(&self, lane: usize) -> &[f64] {
        on_width!(&self.width, w => w.s.q_out.get(lane).map_or(&[][..], |q| &q[..]))
    }

    /// Lane `lane`'s joint velocities (empty for a lane beyond the batch's).
    pub fn dq(&self, lane: usize) -> &[f64] {
        on_width!(&self.width, w => w.s.dq_out.get(lane).map_or(&[][..], |dq| &dq[..]))
    }

    /// Whether lane `lane` is running (started and not failed or stopped).
    pub fn is_running(&self, lane: usize) -> bool {
        on_width!(&self.width, w => lane < w.s.lanes && w.s.alive[lane])
    }

    /// Sets lane `lane`'s state and starts it.
    pub fn set_state(
        &mut self,
        lane: usize,
        t: f64,
        q: &[f64],
        dq: &[f64],
    ) -> Result<(), PlantError> {
        check_state(self.dof, q, dq)?;
        self.check_lane(lane)?;
        let n = self.dof;
        on_width!(&mut self.width, w => {
            w.s.t[lane] = t;
            for i in 0..n {
                w.s.q[i][lane] = q[i];
                w.s.dq[i][lane] = dq[i];
            }
            w.s.publish(lane);
            w.s.alive[lane] = true;
        });
        Ok(())
    }

    /// Stops lane `lane` (its run ended): the other lanes go on without it.
    pub fn stop(&mut self, lane: usize) {
        on_width!(&mut self.width, w => {
            if let Some(alive) = w.s.alive.get_mut(lane) {
                *alive = false;
            }
        });
    }

    /// Sets lane `lane`'s efforts for the next [`AnalyticBatch::step`]: the input `tau` plus
    /// the perturbation `tau_p` (N m or N), held over the step.
    pub fn set_torque(
        &mut self,
        lane: usize,
        tau: &[f64],
        tau_p: &[f64],
    ) -> Result<(), PlantError> {
        self.check_lane(lane)?;
        crate::plant::check_step(self.dof, tau, tau_p, 1.0)?;
        let n = self.dof;
        on_width!(&mut self.width, w => {
            for i in 0..n {
                w.s.tau_total[i][lane] = tau[i] + tau_p[i];
            }
        });
        Ok(())
    }

    fn check_lane(&self, lane: usize) -> Result<(), PlantError> {
        let lanes = self.lanes();
        if lane < lanes {
            Ok(())
        } else {
            Err(PlantError::NotBatchable {
                model: self.model_name.clone(),
                reason: format!("lane {lane} asked for, the batch has {lanes}"),
            })
        }
    }

    /// Advances every running lane by `duration` (the substeps of [`crate::Plant::step`] of
    /// [`crate::AnalyticPlant`]). A lane that fails stops, and its error is put in
    /// `failed[lane]` (with its time and state left where the single plant leaves them); the
    /// others go on. A bad duration, or one that takes too many substeps, fails every running
    /// lane.
    pub fn step(&mut self, duration: f64, failed: &mut [Option<PlantError>; BATCH_LANES]) {
        let max_step = self.max_step;
        match &mut self.width {
            Width::Narrow(w) => {
                let (narrow, _) = failed.split_at_mut(NARROW_LANES);
                if let Ok(narrow) = <&mut [Option<PlantError>; NARROW_LANES]>::try_from(narrow) {
                    w.step(duration, max_step, narrow);
                }
            }
            Width::Full(w) => w.step(duration, max_step, failed),
        }
    }
}

impl<const W: usize> Lanes<W> {
    /// Copies lane `lane`'s state into its output slices.
    fn publish(&mut self, lane: usize) {
        for i in 0..self.q.len() {
            self.q_out[lane][i] = self.q[i][lane];
            self.dq_out[lane][i] = self.dq[i][lane];
        }
    }

    dynamics::avx_dispatch! {
        /// One RK4 step of `h` for every running lane: the stages of `rk4_fixed` of the single
        /// plant, lane by lane; per lane, whether its new state is finite (true for a lane that is
        /// not running or failed in the step). Compiled for AVX2 where the CPU has it, as one
        /// function into which the closed form's code is inlined (its [`FixedDynamicsLanes`]
        /// methods take the caller's instruction set) instead of baseline code calling the
        /// kernel's own AVX2 functions, with the end states' check done here (measurably faster:
        /// docs/performance.md). Eight lanes where the CPU has AVX-512F are compiled for it (eight
        /// f64 in one register; four lanes stay on AVX2, which fits them: AVX-512 made them
        /// slower). Without fused multiply-add, so every lane keeps the single plant's bits.
        fn rk4[const N: usize, K: FixedDynamicsLanes<N, W>](
            &mut self,
            kernel: &K,
            h: f64,
            failed: &mut [Option<PlantError>; W],
        ) -> [bool; W]
        where true, avx2 = rk4_avx2, avx512f(W == BATCH_LANES) = rk4_avx512
        { self.rk4_body(kernel, h, failed) }
    }

    #[inline(always)]
    fn rk4_body<const N: usize, K: FixedDynamicsLanes<N, W>>(
        &mut self,
        kernel: &K,
        h: f64,
        failed: &mut [Option<PlantError>; W],
    ) -> [bool; W] {
        // The first running lane, whose inputs the other lanes copy; none: nothing to do.
        let Some(source) = (0..self.lanes).find(|&l| self.alive[l]) else {
            return [true; W];
        };
        let (Ok(q0), Ok(dq0), Ok(tau)) = (
            <&[[f64; W]; N]>::try_from(&self.q[..]),
            <&[[f64; W]; N]>::try_from(&self.dq[..]),
            <&[[f64; W]; N]>::try_from(&self.tau_total[..]),
        ) else {
            return [true; W];
        };
        let (mut q0, mut dq0, mut tau) = (*q0, *dq0, *tau);
        let mut alive = [false; W];
        for lane in 0..W {
            alive[lane] = lane < self.lanes && self.alive[lane];
            if !alive[lane] {
                for i in 0..N {
                    (q0[i][lane], dq0[i][lane], tau[i][lane]) =
                        (q0[i][source], dq0[i][source], tau[i][source]);
                }
            }
        }
        let mut k_q = [[[0.0; W]; N]; 4];
        let mut k_dq = [[[0.0; W]; N]; 4];
        let mut base = None;
        for s in 0..4 {
            let (mut qs, mut dqs) = (q0, dq0);
            let mut delta = [[0.0; W]; N];
            if s > 0 {
                let a = crate::rk4::NODES[s] * h;
                for i in 0..N {
                    for lane in 0..W {
                        delta[i][lane] = a * k_q[s - 1][i][lane];
                        qs[i][lane] = q0[i][lane] + delta[i][lane];
                        dqs[i][lane] = dq0[i][lane] + a * k_dq[s - 1][i][lane];
                    }
                }
            }
            // Every lane's check at once (no branch per joint), then the lanes that fail: x 0
            // is 0 for a finite x and NaN otherwise, so a lane's sum of them is 0 exactly when
            // its stage state is finite (in vector registers, unlike a test per entry).
            let mut zero = [0.0; W];
            for i in 0..N {
                for lane in 0..W {
                    zero[lane] += qs[i][lane] * 0.0 + dqs[i][lane] * 0.0;
                }
            }
            // One test for the whole batch in the common case (NaN != 0 holds).
            let mut any_failed = false;
            for lane in 0..W {
                any_failed |= alive[lane] & (zero[lane] != 0.0);
            }
            if any_failed {
                for lane in 0..W {
                    if alive[lane] && zero[lane] != 0.0 {
                        failed[lane] = Some(PlantError::NonFinite {
                            t: self.t[lane],
                            q: (0..N).map(|i| qs[i][lane]).collect(),
                            dq: (0..N).map(|i| dqs[i][lane]).collect(),
                        });
                        alive[lane] = false;
                    }
                }
            }
            let ddq = loop {
                let Some(source) = (0..W).find(|&l| alive[l]) else {
                    // Every lane failed in this step.
                    self.alive = [false; W];
                    return [true; W];
                };
                for lane in 0..W {
                    if !alive[lane] {
                        for i in 0..N {
                            (qs[i][lane], dqs[i][lane], tau[i][lane], delta[i][lane]) = (
                                qs[i][source],
                                dqs[i][source],
                                tau[i][source],
                                delta[i][source],
                            );
                        }
                    }
                }
                // As the single plant: the first stage's angles computed (again, when a lane
                // failed and took a live lane's copy), carried to the later stages (a dead
                // lane's copy of a live lane's state takes that lane's base too).
                let angles = match base.as_mut().filter(|_| s > 0) {
                    Some(base) => {
                        for lane in 0..W {
                            if !alive[lane] {
                                K::copy_lane(base, lane, source);
                            }
                        }
                        kernel.angles_moved(base, &delta, &qs)
                    }
                    None => *base.insert(kernel.angles(&qs)),
                };
                match kernel.forward_dynamics_at(&angles, &qs, &dqs, &tau) {
                    Ok(ddq) => break ddq,
                    Err((lane, pivot, value)) => {
                        // A copied lane fails as its source does.
                        let lane = if alive[lane] { lane } else { source };
                        failed[lane] = Some(PlantError::Model(
                            dynamics::ModelError::NotPositiveDefinite {
                                q: (0..N).map(|i| qs[i][lane]).collect(),
                                pivot,
                                value,
                            },
                        ));
                        alive[lane] = false;
                    }
                }
            };
            k_dq[s] = ddq;
            k_q[s] = dqs;
        }
        // The step's sum, as `rk4::step` takes it (WEIGHTS are 1, 2, 2, 1), written out here:
        // the batch through `rk4::step` was 1.46x slower (throughput_64, eight lanes).
        let h6 = h / crate::rk4::WEIGHT_DIVISOR;
        for i in 0..N {
            for lane in 0..W {
                // Dead lanes compute too (their values are never read), so that the loop over
                // lanes has no branch and vectorises.
                q0[i][lane] += h6
                    * (k_q[0][i][lane]
                        + 2.0 * k_q[1][i][lane]
                        + 2.0 * k_q[2][i][lane]
                        + k_q[3][i][lane]);
                dq0[i][lane] += h6
                    * (k_dq[0][i][lane]
                        + 2.0 * k_dq[1][i][lane]
                        + 2.0 * k_dq[2][i][lane]
                        + k_dq[3][i][lane]);
            }
        }
        // Every lane's end state checked at once, as the stages' (the caller stops the lanes
        // that are not finite).
        let mut finite = [true; W];
        for i in 0..N {
            for lane in 0..W {
                finite[lane] &= q0[i][lane].is_finite() & dq0[i][lane].is_finite();
                if alive[lane] {
                    self.q[i][lane] = q0[i][lane];
                    self.dq[i][lane] = dq0[i][lane];
                }
            }
        }
        self.alive = alive;
        finite
    }
}

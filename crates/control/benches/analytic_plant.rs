//! Criterion bench of the analytic plant on the 3-DOF CRS A465 (release):
//! `cargo bench -p control --bench analytic_plant`. One RK4 step of 25 us is four
//! forward-dynamics evaluations, by the fixed-size chain kernel
//! (`rk4_step_25us`) and by the general path (`rk4_step_25us_general`); one control period of
//! the paper's loop per law (`control_period_50us_<law>`: the law, then two RK4 steps; SFSSMC
//! given the plant's first-stage C dq + g as `simulate` gives it, and computing its own in
//! `control_period_50us_sfssmc_unshared`).
//! Batched: one RK4 step of four lanes (`rk4_step_25us_batch4`, four states per call), and four
//! 0.2 s runs (two per law, 4 000 control periods each) one after another
//! (`four_runs_0p2s_alone`) against the same four in one batch (`four_runs_0p2s_batch`), and
//! the same for eight runs (each law four times) on a batch of eight lanes
//! (`eight_runs_0p2s_alone`, `eight_runs_0p2s_batch`).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use std::sync::atomic::AtomicBool;

use control::{
    AnalyticBatch, AnalyticPlant, BatchRun, LawSpec, Plant, Reference, SimulationConfig,
    TrackingTask, Trajectory, simulate, simulate_batch,
};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let model = dynamics::sample::crs_a465().expect("bundled URDF");
    let q = [0.1, 0.2, 0.3];
    let dq = [0.4, -0.5, 0.6];
    let tau = [1.0, 2.0, -1.0];
    let mut plant = AnalyticPlant::new(model.clone(), 25e-6).expect("plant");
    plant.set_state(0.0, &q, &dq).expect("state");
    // Back to the start state every 1 000 steps (25 ms of motion), so that every sample of the
    // bench steps from the same states: left to itself the arm swings under gravity and the
    // constant torque for the bench's millions of steps, and the figure moved from run to run.
    let mut steps = 0u32;
    c.bench_function("rk4_step_25us", |b| {
        b.iter(|| {
            steps += 1;
            if steps == 1000 {
                steps = 0;
                plant.set_state(0.0, &q, &dq).expect("state");
            }
            plant.step(black_box(&tau), black_box(&[0.0; 3]), 25e-6)
        })
    });
    // One control period of the paper's loop: the law at the sample, then the plant over 50 us
    // (two RK4 steps of 25 us) with the torque held.
    let reference = Reference {
        q: vec![0.1, 0.3, 0.6],
        dq: vec![0.2, -0.1, 0.3],
        ddq: vec![0.5, 0.4, -0.2],
    };
    // As `simulate` runs it: a law on the plant's own model (SFSSMC) takes its C dq + g from the
    // terms the plant's next step computes anyway (`Plant::prepare_bias`); `_unshared`, the
    // law computing them itself, as on a plant that does not share them.
    for (law, may_share) in [("proposed", true), ("sfssmc", true), ("sfssmc", false)] {
        let mut controller = LawSpec::default_for(law)
            .expect("a law")
            .check(3)
            .expect("gains")
            .build(&model)
            .expect("controller");
        let mut plant = AnalyticPlant::new(model.clone(), 25e-6).expect("plant");
        let share = may_share
            && controller
                .nominal()
                .is_some_and(|n| plant.shares_bias_with(n));
        let mut torque = [0.0; 3];
        let mut bias = [0.0; 3];
        let name = match may_share {
            true => format!("control_period_50us_{law}"),
            false => format!("control_period_50us_{law}_unshared"),
        };
        c.bench_function(&name, |b| {
            b.iter(|| {
                plant.set_state(0.0, &q, &dq).expect("state");
                let reference = black_box(&reference);
                if share && plant.prepare_bias(&mut bias) {
                    controller.compute_with_bias(0.0, &q, &dq, reference, &bias, &mut torque)
                } else {
                    controller.compute(0.0, &q, &dq, reference, &mut torque)
                }
                .expect("torque");
                plant.step(&torque, &[0.0; 3], 50e-6)
            })
        });
    }
    let mut batch = AnalyticBatch::new(&model, 25e-6, 4).expect("batch");
    for lane in 0..4 {
        let offset = lane as f64 * 0.01;
        batch
            .set_state(lane, 0.0, &q.map(|x| x + offset), &dq)
            .expect("state");
        batch.set_torque(lane, &tau, &[0.0; 3]).expect("torque");
    }
    let mut failed = Default::default();
    c.bench_function("rk4_step_25us_batch4", |b| {
        b.iter(|| batch.step(black_box(25e-6), &mut failed))
    });
    // Four short runs of the paper's loop, alone and batched.
    let task = |offset: f64| TrackingTask {
        trajectory: Trajectory::SumOfSines {
            offset: vec![0.0, 0.4, 0.9],
            omega: vec![1.0, 2.3, 3.1],
            amplitude: vec![vec![0.3, 0.1, 0.05]; 3],
            phase: vec![vec![0.0, 1.0, 2.0]; 3],
        },
        perturbation: Default::default(),
        q0: vec![offset, 0.4 + offset, 0.9 + offset],
        dq0: vec![0.0; 3],
    };
    let tasks = [task(0.01), task(0.02), task(-0.01), task(-0.02)];
    let config = SimulationConfig {
        duration: 0.2,
        control_period: 50e-6,
        record_every: 1_000_000,
        ..Default::default()
    };
    let controller = |law: &str| {
        LawSpec::default_for(law)
            .expect("a law")
            .check(3)
            .expect("gains")
            .build(&model)
            .expect("controller")
    };
    let mut laws: Vec<_> = ["proposed", "sfssmc", "proposed", "sfssmc"]
        .map(controller)
        .into();
    runs_alone_and_batched(c, "four_runs_0p2s", &model, &mut laws, &tasks, &config);
    // Eight such runs (each law four times) as one batch of eight lanes, against the same
    // eight alone.
    let tasks8: Vec<TrackingTask> = [0.01, 0.02, -0.01, -0.02, 0.015, 0.025, -0.015, -0.025]
        .map(task)
        .into();
    let mut laws8: Vec<_> = (0..8)
        .map(|k| controller(if k < 4 { "proposed" } else { "sfssmc" }))
        .collect();
    runs_alone_and_batched(c, "eight_runs_0p2s", &model, &mut laws8, &tasks8, &config);
    let mut general = AnalyticPlant::new_general(model, 25e-6).expect("plant");
    general.set_state(0.0, &q, &dq).expect("state");
    c.bench_function("rk4_step_25us_general", |b| {
        b.iter(|| general.step(black_box(&tau), black_box(&[0.0; 3]), 25e-6))
    });
}

/// `{name}_alone`: each of `laws` (with its task of `tasks`) run alone on its own plant, one
/// after another; `{name}_batch`: the same runs as one batch of as many lanes.
fn runs_alone_and_batched(
    c: &mut Criterion,
    name: &str,
    model: &dynamics::Model,
    laws: &mut [Box<dyn control::Controller + Send>],
    tasks: &[TrackingTask],
    config: &SimulationConfig,
) {
    c.bench_function(&format!("{name}_alone"), |b| {
        b.iter(|| {
            for (law, task) in laws.iter_mut().zip(tasks) {
                let mut plant = AnalyticPlant::new(model.clone(), 25e-6).expect("plant");
                black_box(
                    simulate(
                        &mut plant,
                        law.as_mut(),
                        task,
                        config,
                        &std::sync::atomic::AtomicBool::new(false),
                    )
                    .expect("run"),
                );
            }
        })
    });
    c.bench_function(&format!("{name}_batch"), |b| {
        b.iter(|| {
            let mut batch = AnalyticBatch::new(model, 25e-6, laws.len()).expect("batch");
            let mut runs: Vec<BatchRun> = laws
                .iter_mut()
                .zip(tasks)
                .map(|(law, task)| BatchRun {
                    controller: law.as_mut(),
                    task,
                    config,
                })
                .collect();
            black_box(simulate_batch(&mut batch, &mut runs, &AtomicBool::new(false)).expect("runs"))
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);

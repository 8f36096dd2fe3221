//! A batch of runs in lock step gives each run the bits it gets alone: the batched plant and
//! loop against `simulate` on an `AnalyticPlant`, run by run, including a run that diverges
//! in the middle of the batch, runs of different lengths and a batch with an empty lane.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::sync::atomic::AtomicBool;

use control::{
    AnalyticBatch, AnalyticPlant, BatchRun, LawSpec, Run, SimulationConfig, TrackingTask,
    Trajectory, simulate, simulate_batch,
};

fn trajectory() -> Trajectory {
    Trajectory::SumOfSines {
        offset: vec![0.0, 0.4, 0.9],
        omega: vec![1.0, 2.3, 3.1],
        amplitude: vec![
            vec![0.3, 0.1, 0.05],
            vec![0.2, 0.1, 0.02],
            vec![0.25, 0.05, 0.1],
        ],
        phase: vec![
            vec![0.0, 1.0, 2.0],
            vec![0.5, 1.5, 2.5],
            vec![1.0, 0.2, 0.3],
        ],
    }
}

/// A sinusoid switched on after the diverging run's stop and a step: runs of a batch share
/// the first run's samples of it, and must show the bits they get alone.
fn perturbation() -> control::Perturbation {
    control::Perturbation {
        terms: vec![
            control::PerturbationTerm::Sinusoid {
                start: 0.05,
                amplitude: vec![3.0, 1.5, 0.5],
                omega: vec![20.0, 31.0, 47.0],
                phase: vec![0.0, 0.3, 0.6],
            },
            control::PerturbationTerm::Step {
                start: 0.1,
                value: vec![0.5, -0.2, 0.1],
            },
        ],
    }
}

/// What must agree: everything a run reports except its wall time.
fn fingerprint(run: &Run) -> String {
    format!(
        "{:?} {:?} {:?} {:?} {}",
        run.recording,
        run.metrics,
        run.events,
        run.stop.as_ref().map(ToString::to_string),
        run.controller
    )
}

#[test]
fn each_run_of_a_batch_equals_the_run_alone() {
    let model = dynamics::sample::crs_a465().unwrap();
    let law = |name: &str| LawSpec::default_for(name).unwrap().check(3).unwrap();
    // (law, initial offset from q_d(0) in rad, duration in s)
    let cases = [
        ("proposed", 0.05, 0.4),
        ("sfssmc", -0.1, 0.4),
        // Far outside the proposed law's basin: it diverges within a few samples.
        ("proposed", -0.6, 0.4),
        ("sfssmc", 0.02, 0.25),
    ];
    let q_d0 = {
        let mut r = control::Reference::zeros(3);
        trajectory().sample(0.0, &mut r);
        r.q
    };
    let tasks: Vec<TrackingTask> = cases
        .iter()
        .map(|&(_, offset, _)| TrackingTask {
            trajectory: trajectory(),
            perturbation: perturbation(),
            q0: q_d0.iter().map(|q| q + offset).collect(),
            dq0: vec![0.0; 3],
        })
        .collect();
    let configs: Vec<SimulationConfig> = cases
        .iter()
        .map(|&(_, _, duration)| SimulationConfig {
            duration,
            control_period: 50e-6,
            record_every: 7,
            transient_end: 0.1,
            ..Default::default()
        })
        .collect();
    let alone: Vec<String> = cases
        .iter()
        .zip(tasks.iter().zip(&configs))
        .map(|(&(name, _, _), (task, config))| {
            let mut plant = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
            let mut controller = law(name).build(&model).unwrap();
            fingerprint(
                &simulate(
                    &mut plant,
                    controller.as_mut(),
                    task,
                    config,
                    &std::sync::atomic::AtomicBool::new(false),
                )
                .unwrap(),
            )
        })
        .collect();
    assert!(
        alone[2].contains("Stopped"),
        "the third run was meant to stop early: {}",
        &alone[2][alone[2].len().saturating_sub(300)..]
    );
    assert!(!alone[0].contains("Stopped") && !alone[1].contains("Stopped"));

    // All four together, then the first three in a batch of four lanes (one lane empty); the
    // same in a batch of eight lanes (computed eight wide), and the four cases twice over.
    for (count, lanes) in [(4, 4), (3, 4), (4, 8), (3, 5), (8, 8)] {
        let mut controllers: Vec<_> = (0..count)
            .map(|k| law(cases[k % 4].0).build(&model).unwrap())
            .collect();
        let mut runs: Vec<BatchRun> = controllers
            .iter_mut()
            .enumerate()
            .map(|(k, c)| BatchRun {
                controller: c.as_mut(),
                task: &tasks[k % 4],
                config: &configs[k % 4],
            })
            .collect();
        let mut batch = AnalyticBatch::new(&model, 25e-6, lanes).unwrap();
        let results = simulate_batch(&mut batch, &mut runs, &AtomicBool::new(false)).unwrap();
        assert_eq!(results.len(), count);
        for (k, result) in results.into_iter().enumerate() {
            let run = result.unwrap();
            assert!(
                fingerprint(&run) == alone[k % 4],
                "run {k} of a batch of {count} on {lanes} lanes differs from the run alone"
            );
        }
    }
}

/// Lanes of different models of one structure (a payload on the forearm's axis, inertia errors,
/// friction): each run of the batch equals the run alone on its own model.
#[test]
fn lanes_of_different_models_equal_their_runs_alone() {
    let model = dynamics::sample::crs_a465().unwrap();
    let models = [
        model.clone(),
        model.with_scaled_inertia(1.7).unwrap(),
        model
            .with_payload(2, 2.5, nalgebra::Vector3::new(0.0, 0.0, 0.1))
            .unwrap(),
        model.with_scaled_damping(0.3).unwrap(),
    ];
    let task = TrackingTask {
        trajectory: trajectory(),
        perturbation: Default::default(),
        q0: vec![0.02, 0.42, 0.88],
        dq0: vec![0.0; 3],
    };
    let config = SimulationConfig {
        duration: 0.3,
        control_period: 50e-6,
        record_every: 11,
        ..Default::default()
    };
    let spec = LawSpec::default_for("sfssmc").unwrap().check(3).unwrap();
    let alone: Vec<String> = models
        .iter()
        .map(|m| {
            let mut plant = AnalyticPlant::new(m.clone(), 25e-6).unwrap();
            let mut law = spec.build(&model).unwrap();
            fingerprint(
                &simulate(
                    &mut plant,
                    law.as_mut(),
                    &task,
                    &config,
                    &std::sync::atomic::AtomicBool::new(false),
                )
                .unwrap(),
            )
        })
        .collect();
    assert_ne!(
        alone[0], alone[1],
        "the models were meant to move differently"
    );
    let mut laws: Vec<_> = models.iter().map(|_| spec.build(&model).unwrap()).collect();
    let mut runs: Vec<BatchRun> = laws
        .iter_mut()
        .map(|law| BatchRun {
            controller: law.as_mut(),
            task: &task,
            config: &config,
        })
        .collect();
    let mut batch = AnalyticBatch::new(&models[0], 25e-6, 4).unwrap();
    for (lane, m) in models.iter().enumerate() {
        batch.set_model(lane, m).unwrap();
    }
    let results = simulate_batch(&mut batch, &mut runs, &AtomicBool::new(false)).unwrap();
    for (k, result) in results.into_iter().enumerate() {
        assert!(
            fingerprint(&result.unwrap()) == alone[k],
            "lane {k}'s model: the batch differs from the run alone"
        );
    }
}

/// SFSSMC laws on nominal models of their own (an inertia error, friction, a payload off the
/// forearm's axis whose closed form has other terms) beside a law without a model, in one
/// batch and with measurement noise: the batch computes the nominal C dq + g of the runs whose
/// closed forms share a pattern in lanes, the others compute theirs alone, and every run gives
/// the bits it gives alone.
#[test]
fn model_based_laws_on_their_own_nominal_models_equal_their_runs_alone() {
    let model = dynamics::sample::crs_a465().unwrap();
    let nominals = [
        model.with_scaled_inertia(1.3).unwrap(),
        model
            .with_payload(2, 1.5, nalgebra::Vector3::new(0.1, 0.0, 0.0))
            .unwrap(),
        model.clone(),
        model.with_scaled_damping(4.0).unwrap(),
        model.clone(),
    ];
    let names = ["sfssmc", "sfssmc", "proposed", "sfssmc", "sfssmc"];
    let task = TrackingTask {
        trajectory: trajectory(),
        perturbation: perturbation(),
        q0: vec![0.05, 0.35, 0.95],
        dq0: vec![0.0; 3],
    };
    let config = SimulationConfig {
        duration: 0.3,
        control_period: 50e-6,
        record_every: 13,
        measurement_noise: Some(control::MeasurementNoise {
            q: 1e-4,
            dq: 1e-3,
            seed: 5,
        }),
        ..Default::default()
    };
    let law = |k: usize| {
        LawSpec::default_for(names[k])
            .unwrap()
            .check(3)
            .unwrap()
            .build(&nominals[k])
            .unwrap()
    };
    let alone: Vec<String> = (0..names.len())
        .map(|k| {
            let mut plant = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
            fingerprint(
                &simulate(
                    &mut plant,
                    law(k).as_mut(),
                    &task,
                    &config,
                    &std::sync::atomic::AtomicBool::new(false),
                )
                .unwrap(),
            )
        })
        .collect();
    assert_ne!(
        alone[0], alone[4],
        "the nominal models were meant to differ"
    );
    assert_ne!(
        alone[3], alone[4],
        "the nominal models were meant to differ"
    );
    for lanes in [5, 8] {
        let mut laws: Vec<_> = (0..names.len()).map(law).collect();
        let mut runs: Vec<BatchRun> = laws
            .iter_mut()
            .map(|law| BatchRun {
                controller: law.as_mut(),
                task: &task,
                config: &config,
            })
            .collect();
        let mut batch = AnalyticBatch::new(&model, 25e-6, lanes).unwrap();
        let results = simulate_batch(&mut batch, &mut runs, &AtomicBool::new(false)).unwrap();
        for (k, result) in results.into_iter().enumerate() {
            assert!(
                fingerprint(&result.unwrap()) == alone[k],
                "run {k} ({}) on {lanes} lanes differs from the run alone",
                names[k]
            );
        }
    }
}

#[test]
fn batches_refuse_what_they_cannot_run() {
    let model = dynamics::sample::crs_a465().unwrap();
    assert!(AnalyticBatch::supports(&model));
    assert!(AnalyticBatch::new(&model, 25e-6, 9).is_err());
    assert!(AnalyticBatch::new(&model, 25e-6, 0).is_err());
    assert!(AnalyticBatch::new(&model, 0.0, 4).is_err());
    let mut batch = AnalyticBatch::new(&model, 25e-6, 2).unwrap();
    assert!(batch.accepts(&model));
    // Other inertial constants: a lane of its own; another structure (a longer arm): refused.
    let heavier = model.with_scaled_inertia(1.5).unwrap();
    assert!(batch.accepts(&heavier));
    batch.set_model(1, &heavier).unwrap();
    // A payload off the forearm's axis adds terms to the A465's closed form (52 -> 84): the
    // plant alone computes more terms, so it cannot share the lanes of the arm without it.
    let off_axis = model
        .with_payload(2, 2.5, nalgebra::Vector3::new(0.1, 0.0, 0.0))
        .unwrap();
    assert!(AnalyticBatch::supports(&off_axis));
    assert!(!batch.accepts(&off_axis));
    assert!(batch.set_model(1, &off_axis).is_err());
    assert!(
        batch.set_model(2, &heavier).is_err(),
        "lane 2 of a batch of two"
    );
    let mut moved = model.clone();
    moved
        .set_gravity(nalgebra::Vector3::new(0.0, -9.81, 0.0))
        .unwrap();
    assert!(!batch.accepts(&moved));
    assert!(batch.set_model(0, &moved).is_err());
    // Runs of two control periods cannot share a batch.
    let task = TrackingTask {
        trajectory: Trajectory::Constant { q: vec![0.0; 3] },
        perturbation: Default::default(),
        q0: vec![0.0; 3],
        dq0: vec![0.0; 3],
    };
    let (a, b) = (
        SimulationConfig::default(),
        SimulationConfig {
            control_period: 5e-4,
            ..Default::default()
        },
    );
    let spec = LawSpec::default_for("pd_gravity")
        .unwrap()
        .check(3)
        .unwrap();
    let (mut c1, mut c2) = (spec.build(&model).unwrap(), spec.build(&model).unwrap());
    let mut runs = [
        BatchRun {
            controller: c1.as_mut(),
            task: &task,
            config: &a,
        },
        BatchRun {
            controller: c2.as_mut(),
            task: &task,
            config: &b,
        },
    ];
    let mut batch = AnalyticBatch::new(&model, 25e-6, 2).unwrap();
    let err = simulate_batch(&mut batch, &mut runs, &AtomicBool::new(false)).unwrap_err();
    assert!(err.to_string().contains("control_period"), "{err}");
}

/// An interrupt ends every run of a batch at its next sample, as it ends a run alone.
#[test]
fn an_interrupted_batch_stops_every_run_as_alone() {
    let model = dynamics::sample::crs_a465().unwrap();
    let task = TrackingTask {
        trajectory: trajectory(),
        perturbation: Default::default(),
        q0: vec![0.0, 0.4, 0.9],
        dq0: vec![0.0; 3],
    };
    let config = SimulationConfig {
        duration: 0.1,
        control_period: 50e-6,
        ..Default::default()
    };
    let stop = AtomicBool::new(true);
    let spec = LawSpec::default_for("sfssmc").unwrap().check(3).unwrap();
    let mut alone_plant = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
    let mut alone_law = spec.build(&model).unwrap();
    let alone =
        control::simulate(&mut alone_plant, alone_law.as_mut(), &task, &config, &stop).unwrap();
    assert!(
        alone
            .stop
            .as_ref()
            .is_some_and(|e| e.to_string().contains("interrupted"))
    );
    let (mut a, mut b) = (spec.build(&model).unwrap(), spec.build(&model).unwrap());
    let mut runs = [
        BatchRun {
            controller: a.as_mut(),
            task: &task,
            config: &config,
        },
        BatchRun {
            controller: b.as_mut(),
            task: &task,
            config: &config,
        },
    ];
    let mut batch = AnalyticBatch::new(&model, 25e-6, 4).unwrap();
    for result in simulate_batch(&mut batch, &mut runs, &stop).unwrap() {
        assert_eq!(fingerprint(&result.unwrap()), fingerprint(&alone));
    }
}

/// A lane whose state overflows stops with the single plant's error, at its time and in its
/// state, and the other lanes go on with the single plant's bits, over several steps of two
/// substeps each, on four lanes and on eight.
#[test]
fn a_lane_that_overflows_fails_as_the_plant_alone_and_the_others_go_on() {
    use control::Plant;
    let model = dynamics::sample::crs_a465().unwrap();
    let q = [
        [0.1, 0.2, 0.3],
        [0.0, -0.4, 0.9],
        [0.5, 0.5, -0.5],
        [-0.2, 0.1, 1.2],
    ];
    let dq = [0.4, -0.5, 0.6];
    // Lane 2's torque makes its accelerations overflow in the first stage.
    let tau = |lane: usize| {
        if lane % 4 == 2 {
            [f64::MAX, 0.0, 0.0]
        } else {
            [1.0, 2.0 - (lane % 4) as f64, -1.0]
        }
    };
    // Four lanes (one register), then eight (two), lane 6 overflowing too.
    for lanes in [4, 8] {
        let mut batch = AnalyticBatch::new(&model, 25e-6, lanes).unwrap();
        let mut alone: Vec<AnalyticPlant> = (0..lanes)
            .map(|lane| {
                let mut plant = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
                plant.set_state(0.0, &q[lane % 4], &dq).unwrap();
                batch.set_state(lane, 0.0, &q[lane % 4], &dq).unwrap();
                plant
            })
            .collect();
        for step in 0..3 {
            let mut failed = Default::default();
            for lane in 0..lanes {
                if batch.is_running(lane) {
                    batch.set_torque(lane, &tau(lane), &[0.0; 3]).unwrap();
                }
            }
            batch.step(50e-6, &mut failed);
            for lane in 0..lanes {
                if lane % 4 == 2 && step > 0 {
                    assert!(!batch.is_running(lane) && failed[lane].is_none());
                    continue;
                }
                let single = alone[lane].step(&tau(lane), &[0.0; 3], 50e-6);
                match (&single, &failed[lane]) {
                    (Ok(()), None) => {}
                    (Err(a), Some(b)) => assert_eq!(a.to_string(), b.to_string()),
                    _ => panic!("lane {lane}, step {step}: alone {single:?}, batched {failed:?}"),
                }
                assert_eq!(single.is_err(), lane % 4 == 2, "lane {lane}");
                assert_eq!(batch.time(lane).to_bits(), alone[lane].time().to_bits());
                assert_eq!(batch.q(lane), alone[lane].q(), "lane {lane}, step {step}");
                assert_eq!(batch.dq(lane), alone[lane].dq(), "lane {lane}, step {step}");
            }
        }
    }
}

/// SFSSMC runs of different gains in one batch, computed over the lanes: half-integer and other
/// exponents nu (the lanes then take each run's own powers), errors on both sides of phi's
/// switch at |e| = delta, and a run that starts on its reference (e = 0, then sigma = 0: the
/// lane takes its law alone at that sample). Each run gives the bits it gives alone.
#[test]
fn sfssmc_runs_of_different_gains_equal_their_runs_alone() {
    use control::laws::sfssmc::SfssmcSpec;
    let model = dynamics::sample::crs_a465().unwrap();
    let paper = SfssmcSpec::paper();
    // (gains, initial offset from the reference in rad: 0 starts on it)
    let cases = [
        (paper.clone(), 0.05),
        (
            SfssmcSpec {
                nu1: 2.2,
                nu2: 0.6,
                ..paper.clone()
            },
            -0.08,
        ),
        // Beyond delta = 0.3 rad at the start: phi's outer branch.
        (
            SfssmcSpec {
                alpha: 0.6,
                r: 1.4,
                ..paper.clone()
            },
            0.45,
        ),
        (paper.clone(), 0.0),
        (
            SfssmcSpec {
                nu2: 0.5,
                nu1: 3.0,
                c1: control::Gain::PerJoint(vec![2.0, 3.0, 4.0]),
                ..paper.clone()
            },
            0.02,
        ),
    ];
    let mut reference = control::Reference::zeros(3);
    trajectory().sample(0.0, &mut reference);
    let tasks: Vec<TrackingTask> = cases
        .iter()
        .map(|(_, offset)| TrackingTask {
            trajectory: trajectory(),
            perturbation: perturbation(),
            q0: reference.q.iter().map(|q| q + offset).collect(),
            dq0: if *offset == 0.0 {
                reference.dq.clone()
            } else {
                vec![0.0; 3]
            },
        })
        .collect();
    let config = SimulationConfig {
        duration: 0.2,
        control_period: 50e-6,
        record_every: 9,
        ..Default::default()
    };
    let law = |k: usize| {
        LawSpec::new::<control::laws::sfssmc::Sfssmc>(cases[k].0.clone())
            .check(3)
            .unwrap()
            .build(&model)
            .unwrap()
    };
    let alone: Vec<String> = (0..cases.len())
        .map(|k| {
            let mut plant = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
            fingerprint(
                &simulate(
                    &mut plant,
                    law(k).as_mut(),
                    &tasks[k],
                    &config,
                    &std::sync::atomic::AtomicBool::new(false),
                )
                .unwrap(),
            )
        })
        .collect();
    for (k, run) in alone.iter().enumerate() {
        assert!(!run.contains("Stopped"), "run {k} was meant to complete");
    }
    for lanes in [5, 8] {
        let mut laws: Vec<_> = (0..cases.len()).map(law).collect();
        let mut runs: Vec<BatchRun> = laws
            .iter_mut()
            .zip(&tasks)
            .map(|(law, task)| BatchRun {
                controller: law.as_mut(),
                task,
                config: &config,
            })
            .collect();
        let mut batch = AnalyticBatch::new(&model, 25e-6, lanes).unwrap();
        let results = simulate_batch(&mut batch, &mut runs, &AtomicBool::new(false)).unwrap();
        for (k, result) in results.into_iter().enumerate() {
            assert!(
                fingerprint(&result.unwrap()) == alone[k],
                "run {k} on {lanes} lanes differs from the run alone"
            );
        }
    }
}

//! What a run that stops early records between its decimated samples: its last control
//! samples, kept in a ring and completed when the run stops, must be the samples a run that
//! records every sample takes at those times, bit for bit.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use control::{
    AnalyticPlant, LawSpec, Perturbation, PerturbationTerm, SimulationConfig, TrackingTask,
    Trajectory, simulate,
};

/// SFSSMC with its default gains on the A465 (analytic plant, 25 us RK4 step) under `config`.
fn run_sfssmc(task: &TrackingTask, config: &SimulationConfig) -> control::Run {
    let model = dynamics::sample::crs_a465().unwrap();
    let mut controller = LawSpec::default_for("sfssmc")
        .unwrap()
        .check(3)
        .unwrap()
        .build(&model)
        .unwrap();
    let mut plant = AnalyticPlant::new(model, 25e-6).unwrap();
    simulate(
        &mut plant,
        controller.as_mut(),
        task,
        config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
}

#[test]
fn the_last_samples_of_a_run_that_stops_are_the_samples_it_took() {
    let task = TrackingTask {
        trajectory: Trajectory::SumOfSines {
            offset: vec![0.0, 0.4, 0.9],
            omega: vec![1.0, 2.3, 3.1],
            amplitude: vec![vec![0.3, 0.1, 0.05]; 3],
            phase: vec![vec![0.0, 1.0, 2.0]; 3],
        },
        perturbation: Perturbation {
            terms: vec![PerturbationTerm::Sinusoid {
                start: 0.0005,
                amplitude: vec![2.0, 1.5, 1.0],
                omega: vec![2.0, 3.0, 4.0],
                phase: vec![0.0, 1.0, 2.0],
            }],
        },
        q0: vec![0.1, 0.5, 0.8],
        dq0: vec![0.0; 3],
    };
    let run = |record_every: usize, tail_samples: usize| {
        let config = SimulationConfig {
            duration: 0.5,
            control_period: 50e-6,
            record_every,
            tail_samples,
            // The law's first pull on the 0.1 rad error passes this speed within 3 ms.
            max_speed: 0.6,
            ..Default::default()
        };
        run_sfssmc(&task, &config)
    };
    let tail = control::DEFAULT_TAIL_SAMPLES;
    let (every, decimated) = (run(1, tail), run(50, tail));
    let stop = decimated
        .stop
        .as_ref()
        .expect("the run stops at the speed bound");
    assert_eq!(stop.to_string(), every.stop.as_ref().unwrap().to_string());
    let (a, b) = (&every.recording, &decimated.recording);
    // The decimated run: every 50th sample, then the samples after the last of them (from the
    // ring), then the state it stopped in (both runs end with it).
    let on_grid =
        b.t.iter()
            .filter(|t| ((**t / 50e-6).round() as usize).is_multiple_of(50))
            .count();
    let kept = b.len() - on_grid - 1;
    assert!(
        (10..50).contains(&kept),
        "{kept} samples after the last decimated one"
    );
    // A shorter ring keeps that many of them (the latest), none keeps none; the run stops alike.
    for short in [0, 5] {
        let c = run(50, short);
        assert_eq!(c.stop.as_ref().unwrap().to_string(), stop.to_string());
        assert_eq!(c.recording.len(), on_grid + short + 1, "a ring of {short}");
        assert_eq!(
            c.recording.t[on_grid..],
            b.t[b.len() - short - 1..],
            "a ring of {short}"
        );
    }
    let stop_t = b.t[b.len() - 1];
    assert!(stop_t > 0.001, "stopped at {stop_t} s");
    let n = a.n;
    for j in 0..b.len() {
        let i =
            a.t.iter()
                .position(|t| t.to_bits() == b.t[j].to_bits())
                .unwrap();
        for (x, y) in [
            (&a.q, &b.q),
            (&a.dq, &b.dq),
            (&a.q_d, &b.q_d),
            (&a.dq_d, &b.dq_d),
            (&a.e, &b.e),
            (&a.de, &b.de),
            (&a.s, &b.s),
            (&a.tau, &b.tau),
            (&a.tau_p, &b.tau_p),
        ] {
            assert_eq!(
                &x[i * n..(i + 1) * n],
                &y[j * n..(j + 1) * n],
                "sample at {} s",
                b.t[j]
            );
        }
    }
    assert_eq!(b.t.last(), a.t.last());
    // The ring's samples carry the perturbation, which is on by then.
    let n_b = b.tau_p.len();
    assert!(b.tau_p[n_b - 2 * n..n_b - n].iter().all(|v| *v != 0.0));
}

/// The torque's band between decimated samples: each recorded sample's `tau_band` (`min`, `max`
/// and `mean`) is the least, largest and mean torque of the control samples it stands for
/// (those since the previous recorded sample, itself included), as a run that records every
/// sample shows them. The law is SFSSMC, whose switching term chatters sample to sample, so
/// that the band is wide where `tau` alone would alias. The sliding variable's and the
/// error's bands (`s_band`, `e_band`) follow the same rule.
#[test]
fn a_decimated_recording_keeps_the_bands_of_the_samples_between() {
    let task = TrackingTask {
        trajectory: Trajectory::SumOfSines {
            offset: vec![0.0, 0.4, 0.9],
            omega: vec![1.0, 2.3, 3.1],
            amplitude: vec![vec![0.3, 0.1, 0.05]; 3],
            phase: vec![vec![0.0, 1.0, 2.0]; 3],
        },
        perturbation: Perturbation::default(),
        q0: vec![0.0, 0.41, 0.9],
        dq0: vec![0.0; 3],
    };
    let every = 20;
    let run = |record_every: usize| {
        let config = SimulationConfig {
            duration: 0.05,
            control_period: 50e-6,
            record_every,
            ..Default::default()
        };
        run_sfssmc(&task, &config).completed().unwrap()
    };
    let (all, decimated) = (run(1), run(every));
    let (a, b) = (&all.recording, &decimated.recording);
    let n = a.n;
    // Every control sample recorded: the band is the torque itself.
    for (band, signal) in [(&a.tau_band, &a.tau), (&a.s_band, &a.s), (&a.e_band, &a.e)] {
        assert_eq!((&band.min, &band.max, &band.mean), (signal, signal, signal));
    }
    let mut widest: f64 = 0.0;
    let mut widest_s: f64 = 0.0;
    for j in 0..b.len() {
        let k = j * every;
        assert_eq!(a.t[k].to_bits(), b.t[j].to_bits());
        let first = if j == 0 { 0 } else { k + 1 - every };
        for i in 0..n {
            let window: Vec<f64> = (first..=k).map(|m| a.tau[m * n + i]).collect();
            let lo = window.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = window.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mean = window.iter().sum::<f64>() / window.len() as f64;
            assert_eq!(b.tau_band.min[j * n + i], lo, "sample {j}, joint {i}");
            assert_eq!(b.tau_band.max[j * n + i], hi, "sample {j}, joint {i}");
            let m = b.tau_band.mean[j * n + i];
            assert!((m - mean).abs() <= 1e-12 * hi.abs().max(lo.abs()).max(1.0));
            assert!(lo <= b.tau[j * n + i] && b.tau[j * n + i] <= hi);
            widest = widest.max(hi - lo);
            for (full, band, name) in [(&a.s, &b.s_band, "s"), (&a.e, &b.e_band, "e")] {
                let window = (first..=k).map(|m| full[m * n + i]);
                let lo = window.clone().fold(f64::INFINITY, f64::min);
                let hi = window.fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(band.min[j * n + i], lo, "{name}: sample {j}, joint {i}");
                assert_eq!(band.max[j * n + i], hi, "{name}: sample {j}, joint {i}");
                if name == "s" {
                    widest_s = widest_s.max(hi - lo);
                }
            }
        }
    }
    assert!(widest > 1.0, "the chatter fills a band of {widest} N m");
    assert!(widest_s > 0.0, "sigma moves between recorded samples");
}

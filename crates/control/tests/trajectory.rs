//! Trajectories' analytic derivatives against finite differences; perturbations; metrics.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use control::{MetricsAccumulator, Perturbation, PerturbationTerm, Reference, Trajectory};

fn paper_trajectory() -> Trajectory {
    let a1 = [0.20, 0.15, 0.10, 0.08, 0.05, 0.03];
    let p1 = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5];
    Trajectory::SumOfSines {
        offset: vec![0.0, 0.3, 0.6],
        omega: vec![0.5, 0.9, 1.4, 2.1, 3.0, 4.2],
        amplitude: [1.0, 0.8, 0.9]
            .iter()
            .map(|f| a1.iter().map(|a| a * f).collect())
            .collect(),
        phase: [0.0, 0.3, 0.6]
            .iter()
            .map(|d| p1.iter().map(|p| p + d).collect())
            .collect(),
    }
}

fn check_derivatives(traj: &Trajectory, times: &[f64]) {
    let n = traj.dof();
    let (mut r, mut rp, mut rm) = (
        Reference::zeros(n),
        Reference::zeros(n),
        Reference::zeros(n),
    );
    let h = 1e-5;
    for &t in times {
        traj.sample(t, &mut r);
        traj.sample(t + h, &mut rp);
        traj.sample(t - h, &mut rm);
        for i in 0..n {
            let dq = (rp.q[i] - rm.q[i]) / (2.0 * h);
            let ddq = (rp.dq[i] - rm.dq[i]) / (2.0 * h);
            assert!(
                (dq - r.dq[i]).abs() < 1e-8,
                "t = {t}: dq {dq} vs {}",
                r.dq[i]
            );
            assert!(
                (ddq - r.ddq[i]).abs() < 1e-7,
                "t = {t}: ddq {ddq} vs {}",
                r.ddq[i]
            );
        }
    }
}

#[test]
fn sum_of_sines_derivatives_match_finite_differences() {
    let traj = paper_trajectory();
    assert_eq!(traj.validate().unwrap(), 3);
    check_derivatives(&traj, &[0.0, 0.37, 1.0, 2.5, 7.77, 9.99]);
    // The spec's initial reference: q_d(0) = qbar + sum A sin(phi).
    let mut r = Reference::zeros(3);
    traj.sample(0.0, &mut r);
    let expected: f64 = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]
        .iter()
        .zip([0.20, 0.15, 0.10, 0.08, 0.05, 0.03])
        .map(|(p, a)| a * f64::sin(*p))
        .sum();
    assert!((r.q[0] - expected).abs() < 1e-15);
}

#[test]
fn quintic_derivatives_and_endpoints() {
    let traj = Trajectory::Quintic {
        start: vec![0.0, 1.0],
        goal: vec![1.0, -1.0],
        t0: 0.5,
        duration: 2.0,
    };
    check_derivatives(&traj, &[0.7, 1.0, 1.5, 2.2]);
    let mut r = Reference::zeros(2);
    traj.sample(2.5, &mut r);
    assert_eq!(r.q, vec![1.0, -1.0]);
    assert_eq!(r.dq, vec![0.0, 0.0]);
    traj.sample(0.0, &mut r);
    assert_eq!(r.q, vec![0.0, 1.0]);
    assert!(
        Trajectory::Quintic {
            start: vec![0.0],
            goal: vec![1.0],
            t0: 0.0,
            duration: 0.0
        }
        .validate()
        .is_err()
    );
}

#[test]
fn limits_are_checked_against_the_urdf() {
    let model = dynamics::sample::crs_a465().unwrap();
    // The paper's trajectory is inside the ratings.
    assert!(
        paper_trajectory()
            .check_limits(&model, 0.0, 10.0, true)
            .unwrap()
            .is_empty()
    );
    // A fast move is not: 1 rad in 0.2 s peaks at 9.4 rad/s > pi rad/s.
    let fast = Trajectory::Quintic {
        start: vec![0.0; 3],
        goal: vec![1.0, 0.0, 0.0],
        t0: 0.0,
        duration: 0.2,
    };
    let warnings = fast.check_limits(&model, 0.0, 1.0, false).unwrap();
    assert!(
        warnings.iter().any(|w| w.to_string().contains("speed")),
        "{warnings:?}"
    );
    let err = fast.check_limits(&model, 0.0, 1.0, true).unwrap_err();
    assert!(err.to_string().contains("waist"), "{err}");
}

#[test]
fn perturbation_switches_on_and_is_bounded() {
    let p = Perturbation {
        terms: vec![PerturbationTerm::Sinusoid {
            start: 2.0,
            amplitude: vec![2.0, 1.5, 1.0],
            omega: vec![2.0, 3.0, 4.0],
            phase: vec![0.0, 1.0, 2.0],
        }],
    };
    p.validate(3).unwrap();
    let mut out = [0.0; 3];
    p.sample(1.999, &mut out);
    assert_eq!(out, [0.0; 3]);
    p.sample(2.5, &mut out);
    assert!((out[1] - 1.5 * (3.0f64 * 2.5 + 1.0).sin()).abs() < 1e-15);
    assert!((p.bound() - (4.0f64 + 2.25 + 1.0).sqrt()).abs() < 1e-12);
    // Noise: bounded, reproducible, and not constant.
    let noise = Perturbation {
        terms: vec![PerturbationTerm::Noise {
            start: 0.0,
            amplitude: vec![0.5; 3],
            hold: 1e-3,
            seed: 7,
        }],
    };
    let mut a = [0.0; 3];
    let mut b = [0.0; 3];
    let mut distinct = std::collections::BTreeSet::new();
    for k in 0..1000 {
        let t = k as f64 * 1e-3 + 1e-4;
        noise.sample(t, &mut a);
        noise.sample(t, &mut b);
        assert_eq!(a, b);
        assert!(a.iter().all(|v| v.abs() <= 0.5));
        distinct.insert(a[0].to_bits());
    }
    assert!(distinct.len() > 900);
    assert!(
        Perturbation {
            terms: vec![PerturbationTerm::Step {
                start: 0.0,
                value: vec![1.0; 2]
            }]
        }
        .validate(3)
        .is_err()
    );
}

#[test]
fn metrics_of_known_signals() {
    // e = A sin(w t) sampled over whole periods: RMSE = A / sqrt(2); tau = 0 then 1 (one jump).
    let mut m = MetricsAccumulator::new(1, 0.5, 0.1);
    let (a, w, dt) = (0.01, std::f64::consts::TAU, 1e-4);
    for k in 0..10_000 {
        let t = k as f64 * dt;
        let tau = if t < 0.5 { 0.0 } else { 1.0 };
        let s = if t < 0.3 { 1.0 } else { 0.01 };
        m.add(t, &[a * (w * t).sin()], &[s], &[tau]);
    }
    let r = m.finish(1.0);
    assert!((r.rmse[0] - a / 2f64.sqrt()).abs() < 1e-11);
    assert!((r.torque_tv_per_s[0] - 1.0).abs() < 1e-12);
    assert!((r.rms_tau[0] - 0.5f64.sqrt()).abs() < 1e-3);
    assert_eq!(r.max_abs_tau[0], 1.0);
    assert!((r.reach_time_s.unwrap() - 0.3).abs() < 1e-9);
    assert!((r.max_abs_e_after[0] - a).abs() < 1e-8);
}

/// q_d, dq_d, ddq_d of a sum of sines by the formula, with the C library's sine and cosine:
/// the truth the sampler is checked against.
fn sum_of_sines_by_formula(traj: &Trajectory, t: f64) -> Reference {
    let Trajectory::SumOfSines {
        offset,
        omega,
        amplitude,
        phase,
    } = traj
    else {
        panic!("a sum of sines")
    };
    let mut r = Reference::zeros(offset.len());
    for i in 0..offset.len() {
        r.q[i] = offset[i];
        for k in 0..omega.len() {
            let x = omega[k] * t + phase[i][k];
            r.q[i] += amplitude[i][k] * x.sin();
            r.dq[i] += amplitude[i][k] * omega[k] * x.cos();
            r.ddq[i] -= amplitude[i][k] * omega[k] * omega[k] * x.sin();
        }
    }
    r
}

/// Along the paper's 20 kHz grid over 10 s, the sampler's waves turned from sample to sample
/// stay within 1e-13 of the formula (rad, rad/s, rad/s^2), equal `sample(t_k)` to the bit at
/// every anchor, and give the same bits whatever order the samples are asked in.
#[test]
fn samples_on_a_grid_follow_the_formula_and_do_not_depend_on_the_order() {
    let traj = paper_trajectory();
    let (t0, period, samples) = (0.0, 50e-6, 200_000usize);
    let mut sampler = traj.sampler();
    let (mut r, mut direct) = (Reference::zeros(3), Reference::zeros(3));
    let mut in_order = Vec::new();
    let mut worst: f64 = 0.0;
    for k in 0..=samples {
        let t = t0 + k as f64 * period;
        sampler.sample_at(k, t0, period, &mut r);
        let truth = sum_of_sines_by_formula(&traj, t);
        for i in 0..3 {
            worst = worst
                .max((r.q[i] - truth.q[i]).abs())
                .max((r.dq[i] - truth.dq[i]).abs())
                .max((r.ddq[i] - truth.ddq[i]).abs() / 4.0);
        }
        if k.is_multiple_of(control::ANCHOR_EVERY) {
            traj.sample(t, &mut direct);
            assert_eq!(r, direct, "anchor k = {k}");
        }
        if k % 997 == 0 || k % control::ANCHOR_EVERY == 63 {
            in_order.push((k, r.clone()));
        }
    }
    assert!(worst < 1e-13, "worst deviation from the formula {worst:e}");
    // Asked out of order (another sampler, backwards), every sample is the same bits.
    let mut other = traj.sampler();
    for (k, expected) in in_order.iter().rev() {
        other.sample_at(*k, t0, period, &mut r);
        assert_eq!(&r, expected, "k = {k}");
    }
}

/// A sinusoidal perturbation on a grid: within 1e-13 N m of a sin(w t + phi), zero before the
/// switch-on, and the same bits whatever order the samples are asked in.
#[test]
fn perturbation_samples_on_a_grid_follow_the_formula() {
    let (amplitude, omega, phase) = ([2.0, 1.5, 1.0], [2.0, 3.0, 4.0], [0.0, 1.0, 2.0]);
    let p = Perturbation {
        terms: vec![
            PerturbationTerm::Sinusoid {
                start: 2.0,
                amplitude: amplitude.to_vec(),
                omega: omega.to_vec(),
                phase: phase.to_vec(),
            },
            PerturbationTerm::Step {
                start: 5.0,
                value: vec![0.5; 3],
            },
        ],
    };
    let (t0, period) = (0.1, 50e-6);
    let mut sampler = p.sampler();
    let mut out = [0.0; 3];
    let mut kept = Vec::new();
    let mut worst: f64 = 0.0;
    for k in 0..200_000usize {
        let t = t0 + k as f64 * period;
        sampler.sample_at(k, t0, period, &mut out);
        for i in 0..3 {
            let mut truth = if t >= 2.0 {
                amplitude[i] * (omega[i] * t + phase[i]).sin()
            } else {
                0.0
            };
            if t >= 5.0 {
                truth += 0.5;
            }
            if t < 2.0 {
                assert_eq!(out[i], 0.0, "t = {t}");
            }
            worst = worst.max((out[i] - truth).abs());
        }
        if k % 1009 == 0 {
            kept.push((k, out));
        }
    }
    assert!(worst < 1e-13, "worst deviation from the formula {worst:e}");
    let mut other = p.sampler();
    for (k, expected) in kept.iter().rev() {
        other.sample_at(*k, t0, period, &mut out);
        assert_eq!(&out, expected, "k = {k}");
    }
}

/// Sums of sines of more joints than one vector's four (the sampler takes joints in fours)
/// and of no frequencies at all (the offsets) follow the formula.
#[test]
fn sums_of_sines_of_any_joint_count_follow_the_formula() {
    let joints = 6;
    let omega = vec![0.7, 1.3, 2.9];
    let traj = Trajectory::SumOfSines {
        offset: (0..joints).map(|i| 0.1 * i as f64).collect(),
        omega: omega.clone(),
        amplitude: (0..joints)
            .map(|i| omega.iter().map(|w| 0.05 * (i + 1) as f64 / w).collect())
            .collect(),
        phase: (0..joints)
            .map(|i| omega.iter().map(|w| w * i as f64 - 1.0).collect())
            .collect(),
    };
    let mut r = Reference::zeros(joints);
    for t in [0.0, 0.37, 2.5, 9.99, 123.4] {
        traj.sample(t, &mut r);
        let truth = sum_of_sines_by_formula(&traj, t);
        for i in 0..joints {
            assert!((r.q[i] - truth.q[i]).abs() < 1e-14, "q{i} at {t}");
            assert!((r.dq[i] - truth.dq[i]).abs() < 1e-14, "dq{i} at {t}");
            assert!((r.ddq[i] - truth.ddq[i]).abs() < 1e-13, "ddq{i} at {t}");
        }
    }
    let flat = Trajectory::SumOfSines {
        offset: vec![0.4, -0.2],
        omega: vec![],
        amplitude: vec![vec![], vec![]],
        phase: vec![vec![], vec![]],
    };
    let mut r = Reference::zeros(2);
    r.q = vec![9.0; 2];
    flat.sample(1.0, &mut r);
    assert_eq!(
        (r.q, r.dq, r.ddq),
        (vec![0.4, -0.2], vec![0.0; 2], vec![0.0; 2])
    );
}

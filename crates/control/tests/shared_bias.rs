//! A model-based law on the plant's own model takes its C(q, dq) dq + g(q) from the terms the
//! analytic plant's next step computes anyway (`Plant::prepare_bias`): the runs are the bits of
//! runs on a plant that does not share them, whatever the control period's substeps; a plant
//! that has prepared its terms and is then moved elsewhere drops them; only a nominal model
//! with the plant's terms, measured without noise, is served.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use control::{
    AnalyticPlant, Controller, LawSpec, Plant, PlantError, Run, SimulationConfig, TrackingTask,
    Trajectory, simulate,
};
use dynamics::Model;

/// The analytic plant without its shared terms: the `Plant` trait's defaults for
/// `shares_bias_with` and `prepare_bias`, so that a law computes its own.
struct Unshared(AnalyticPlant);

impl Plant for Unshared {
    fn dof(&self) -> usize {
        self.0.dof()
    }
    fn time(&self) -> f64 {
        self.0.time()
    }
    fn q(&self) -> &[f64] {
        self.0.q()
    }
    fn dq(&self) -> &[f64] {
        self.0.dq()
    }
    fn set_state(&mut self, t: f64, q: &[f64], dq: &[f64]) -> Result<(), PlantError> {
        self.0.set_state(t, q, dq)
    }
    fn step(&mut self, tau: &[f64], tau_p: &[f64], duration: f64) -> Result<(), PlantError> {
        self.0.step(tau, tau_p, duration)
    }
    fn name(&self) -> &str {
        self.0.name()
    }
}

fn task() -> TrackingTask {
    TrackingTask {
        trajectory: Trajectory::SumOfSines {
            offset: vec![0.0, 0.3, 0.6],
            omega: vec![0.5, 2.1, 4.2],
            amplitude: vec![vec![0.2, 0.08, 0.03]; 3],
            phase: vec![
                vec![0.0, 1.5, 2.5],
                vec![0.3, 1.8, 2.8],
                vec![0.6, 2.1, 3.1],
            ],
        },
        perturbation: control::Perturbation {
            terms: vec![control::PerturbationTerm::Sinusoid {
                start: 0.1,
                amplitude: vec![2.0, 1.5, 1.0],
                omega: vec![2.0, 3.0, 4.0],
                phase: vec![0.0, 1.0, 2.0],
            }],
        },
        q0: vec![0.05, 0.40, 0.73],
        dq0: vec![0.0, 0.1, 0.2],
    }
}

/// Everything a run reports except its wall time.
fn fingerprint(run: &Run) -> String {
    format!(
        "{:?} {:?} {:?} {:?}",
        run.recording,
        run.metrics,
        run.events,
        run.stop.as_ref().map(ToString::to_string)
    )
}

fn law(name: &str, nominal: &Model) -> Box<dyn Controller + Send> {
    LawSpec::default_for(name)
        .unwrap()
        .check(3)
        .unwrap()
        .build(nominal)
        .unwrap()
}

/// SFSSMC on the plant's own model, at control periods of one RK4 substep, two (the paper's
/// 20 kHz) and forty (1 kHz): the run on the plant that shares its terms is the run on the one
/// that does not, to the bit; so are runs whose law is not served (noise, another nominal
/// model, a law without one).
#[test]
fn runs_with_the_plants_terms_are_the_bits_of_runs_without() {
    let model = dynamics::sample::crs_a465().unwrap();
    let heavier = model.with_scaled_inertia(1.4).unwrap();
    let cases: [(&str, &Model, f64, bool); 6] = [
        ("sfssmc", &model, 25e-6, false),
        ("sfssmc", &model, 50e-6, false),
        ("sfssmc", &model, 1e-3, false),
        ("sfssmc", &model, 50e-6, true),
        ("sfssmc", &heavier, 50e-6, false),
        ("proposed", &model, 50e-6, false),
    ];
    for (name, nominal, period, noisy) in cases {
        let config = SimulationConfig {
            duration: 0.4,
            control_period: period,
            record_every: 7,
            measurement_noise: noisy.then_some(control::MeasurementNoise {
                q: 1e-4,
                dq: 1e-3,
                seed: 3,
            }),
            ..Default::default()
        };
        let mut plant = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
        let mut controller = law(name, nominal);
        let served = controller
            .nominal()
            .is_some_and(|n| plant.shares_bias_with(n));
        assert_eq!(
            served,
            name == "sfssmc" && std::ptr::eq(nominal, &model),
            "{name} on its nominal model"
        );
        let shared = simulate(
            &mut plant,
            controller.as_mut(),
            &task(),
            &config,
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap();
        assert!(shared.is_complete(), "{name} at {period} s");
        let mut unshared = Unshared(AnalyticPlant::new(model.clone(), 25e-6).unwrap());
        let alone = simulate(
            &mut unshared,
            law(name, nominal).as_mut(),
            &task(),
            &config,
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap();
        assert!(
            fingerprint(&shared) == fingerprint(&alone),
            "{name} at {period} s (noise: {noisy}): the shared terms changed the run"
        );
    }
}

/// The prepared terms' bias is the closed form's C dq + g at the plant's state, to the bit; a
/// step from prepared terms is a step without them; `set_state` drops them; the chain kernel and
/// the general path have none.
#[test]
fn prepared_terms_are_the_states_and_are_dropped_when_it_moves() {
    let model = dynamics::sample::crs_a465().unwrap();
    let kernel = dynamics::ClosedFormKernel::<3>::new(&model).unwrap();
    let (q, dq) = ([0.3, -0.4, 1.1], [0.5, -1.2, 0.8]);
    let (tau, tau_p) = ([4.0, -30.0, 6.0], [0.5, 0.0, -0.5]);
    let fresh = || {
        let mut p = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
        p.set_state(0.0, &q, &dq).unwrap();
        p
    };
    let mut bias = [0.0; 3];
    let mut prepared = fresh();
    assert!(prepared.prepare_bias(&mut bias));
    assert_eq!(bias, kernel.bias(&q, &dq));
    let mut plain = fresh();
    for _ in 0..3 {
        prepared.prepare_bias(&mut bias);
        prepared.step(&tau, &tau_p, 75e-6).unwrap();
        plain.step(&tau, &tau_p, 75e-6).unwrap();
        assert_eq!(prepared.q(), plain.q());
        assert_eq!(prepared.dq(), plain.dq());
    }
    // Terms prepared, then the state set elsewhere: the step is from the new state.
    let mut moved = fresh();
    moved.prepare_bias(&mut bias);
    moved.set_state(0.0, &dq, &q).unwrap();
    moved.step(&tau, &tau_p, 50e-6).unwrap();
    let mut direct = fresh();
    direct.set_state(0.0, &dq, &q).unwrap();
    direct.step(&tau, &tau_p, 50e-6).unwrap();
    assert_eq!(moved.q(), direct.q());
    assert_eq!(moved.dq(), direct.dq());
    for mut other in [
        AnalyticPlant::new_chain_kernel(model.clone(), 25e-6).unwrap(),
        AnalyticPlant::new_general(model.clone(), 25e-6).unwrap(),
    ] {
        let mut bias = [7.0; 3];
        assert!(!other.prepare_bias(&mut bias));
        assert_eq!(bias, [7.0; 3], "nothing written");
        let sfssmc = law("sfssmc", &model);
        assert!(!other.shares_bias_with(sfssmc.nominal().unwrap()));
    }
}

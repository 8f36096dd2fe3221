//! The paper's scenario on the analytic plant: convergence, reaching, Theorem 3.1,
//! determinism, divergence at a low sampling rate; computed torque against its linear closed
//! loop.

use control::scenario::Scenario;
use control::simulation::{SimulationError, simulate};
use control::study::{self, StudyError};
use control::{AnalyticPlant, Plant, PlantError};

fn paper() -> Scenario {
    Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenarios/paper.toml"
    ))
    .unwrap()
}

fn analytic(scenario: &Scenario, period: f64) -> Result<Box<dyn Plant>, PlantError> {
    Ok(Box::new(AnalyticPlant::new(
        scenario.model.clone(),
        scenario.plant_step.min(period),
    )?))
}

#[test]
fn paper_scenario_converges_reaches_and_is_deterministic() {
    let scenario = paper();
    let results = study::run_all(&scenario, &analytic, &scenario.config).unwrap();
    assert_eq!(results.len(), 2);
    for r in &results {
        // The errors converge: max |e| over the last 2 s below 0.25 deg on every joint.
        for (i, e) in r.metrics.max_abs_e_after_deg.iter().enumerate() {
            assert!(
                *e < 0.25,
                "{}: joint {i} max |e| after 8 s = {e} deg",
                r.controller
            );
        }
        // The initial 10 deg error decays: RMSE between 0.3 and 2 deg (Table I's order).
        for e in &r.metrics.rmse_deg {
            assert!(*e > 0.3 && *e < 2.0, "{}: RMSE {e}", r.controller);
        }
        assert!(
            r.metrics.reach_time_s.is_some(),
            "{} never settles in its band",
            r.controller
        );
        assert_eq!(r.recording.len(), 10_000);
    }
    // Bit-identical on a second run.
    let again = study::run_all(&scenario, &analytic, &scenario.config).unwrap();
    for (a, b) in results.iter().zip(&again) {
        assert_eq!(a.recording, b.recording);
        assert_eq!(a.metrics, b.metrics);
    }
}

#[test]
fn reaching_happens_before_theorem_3_1_bound_when_its_condition_holds() {
    // With the paper's 10 deg initial error, (12) asks for k_v > 2400 N m and fails for
    // Kv = diag(700, 200, 200). With a 0.5 deg initial error it holds; then s must reach its
    // band before T_max.
    let mut scenario = paper();
    let bounds = study::model_bounds(&scenario).unwrap();
    let paper_theorem = study::theorem_report(&scenario, &bounds).unwrap();
    assert!(!paper_theorem.figures.condition_12);
    assert!(paper_theorem.figures.t_max.is_none());
    let mut r0 = control::trajectory::Reference::zeros(3);
    scenario.trajectory.sample(0.0, &mut r0);
    scenario.q0 = r0.q.iter().map(|q| q - 0.5f64.to_radians()).collect();
    scenario.config.duration = 2.0;
    scenario.config.transient_end = 1.0;
    let th = study::theorem_report(&scenario, &bounds).unwrap();
    assert!(th.figures.condition_12, "{:?}", th.figures);
    let t_max = th.figures.t_max.unwrap();
    let section = scenario.controller("proposed").unwrap();
    let r = study::run_controller(&scenario, section, &analytic, &scenario.config).unwrap();
    let reach = r.metrics.reach_time_s.expect("reaches its band");
    assert!(reach < t_max, "reached at {reach} s, T_max = {t_max} s");
}

#[test]
fn paper_gains_diverge_at_1_khz_with_a_clear_error() {
    let scenario = paper();
    let mut config = scenario.config.clone();
    config.control_period = 1e-3;
    config.duration = 2.0;
    let section = scenario.controller("proposed").unwrap();
    let err = study::run_controller(&scenario, section, &analytic, &config).unwrap_err();
    match err {
        StudyError::Simulation { source, .. } => {
            let t = source.diverged_at().expect("a divergence");
            assert!(t > 0.0 && t < 2.0);
            assert!(
                source.to_string().contains("diverged")
                    || source.to_string().contains("non-finite")
            );
        }
        other => panic!("expected a divergence, got {other}"),
    }
}

#[test]
fn computed_torque_follows_its_linear_closed_loop() {
    // With the exact model each joint is a double integrator e'' = u driven by the held
    // u_k = -Kp e_k - Kd de_k (up to the change of H and the bias within one 0.1 ms period):
    // e_k+1 = e_k + T de_k + T^2/2 u_k, de_k+1 = de_k + T u_k. In continuous time, Kp = 100,
    // Kd = 20 is critically damped, e(t) = e0 (1 + 10 t) exp(-10 t).
    let text = format!(
        r#"name = "ct"
[model]
urdf = "{}/../../assets/crs_a465/crs_a465.urdf"
[trajectory]
kind = "constant"
q = [0.2, 0.3, 0.4]
[initial_state]
q_offset_deg = 5.0
dq_offset = 0.0
[simulation]
duration = 1.0
control_rate = 10000.0
plant_step = 1e-4
record_rate = 1000.0
max_speed = 50.0
transient_end = 0.5
reach_band = 0.01
[[controllers]]
law = "computed_torque"
kp = 100.0
kd = 20.0
lambda = 10.0
"#,
        env!("CARGO_MANIFEST_DIR")
    );
    let scenario = Scenario::from_toml(&text, std::path::Path::new("ct.toml")).unwrap();
    let section = &scenario.controllers[0];
    let r = study::run_controller(&scenario, section, &analytic, &scenario.config).unwrap();
    let e0 = 5f64.to_radians();
    let period = 1e-4;
    let (mut e, mut de) = (e0, 0.0);
    let mut discrete = Vec::new();
    for _ in 0..10_000 {
        discrete.push(e);
        let u = -100.0 * e - 20.0 * de;
        e += period * de + 0.5 * period * period * u;
        de += period * u;
    }
    let mut worst = [0.0f64; 3];
    for (k, &t) in r.recording.t.iter().enumerate() {
        let expected = discrete[k * 10];
        let continuous = e0 * (1.0 + 10.0 * t) * (-10.0 * t).exp();
        assert!((expected - continuous).abs() < 5e-4 * e0);
        for (i, w) in worst.iter_mut().enumerate() {
            let got = r.recording.e[3 * k + i];
            *w = w.max((got - expected).abs() / e0);
        }
    }
    // What remains is the hold of the nonlinear terms: g(q) and H(q) change within a period
    // while tau is held, an acceleration error of about |dg/dt| (T/2) / H ~ 1e-2 rad/s^2 in the
    // transient, i.e. ~1e-5 rad (1.5e-4 e0) over its 0.1 s.
    for (i, w) in worst.iter().enumerate() {
        assert!(*w < 3e-4, "joint {i}: worst |e - e_linear| = {w} e0");
    }
    // And the loop did converge (the test is not passing on a frozen arm).
    let last = r.recording.e[r.recording.e.len() - 3..].to_vec();
    assert!(last.iter().all(|e| e.abs() < 1e-3 * e0), "{last:?}");
}

#[test]
fn bad_configs_are_errors() {
    let scenario = paper();
    let mut plant = AnalyticPlant::new(scenario.model.clone(), 25e-6).unwrap();
    let mut c = scenario.controllers[0].build(&scenario.model).unwrap();
    let mut config = scenario.config.clone();
    config.control_period = 0.0;
    let e = simulate(
        &mut plant,
        c.as_mut(),
        &scenario.trajectory,
        &scenario.perturbation,
        &scenario.q0,
        &scenario.dq0,
        &config,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            SimulationError::Config {
                field: "control_period",
                ..
            }
        ),
        "{e}"
    );
}

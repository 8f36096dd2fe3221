//! The control laws against direct evaluation, limits, symmetry and their gain checks.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use control::laws::proposed::{Proposed, ProposedSpec, f_s, tau_s};
use control::laws::sfssmc::{Phi, Sfssmc, SfssmcSpec};
use control::{
    ControlError, Controller, Gain, Law, LawController, LawSpec, Reference, Registry, RegistryError,
};
use dynamics::{Data, Model};

fn proposed(spec: ProposedSpec) -> Result<LawController<Proposed>, control::GainError> {
    let gains = Proposed::parse(&spec, 3)?;
    Ok(LawController::new(
        Proposed::new(gains, &crs_a465()).unwrap(),
        3,
    ))
}

fn sfssmc(spec: &SfssmcSpec, model: &Model) -> LawController<Sfssmc> {
    let law = Sfssmc::new(Sfssmc::parse(spec, 3).unwrap(), model).unwrap();
    LawController::new(law, 3)
}

#[test]
fn law_7_matches_direct_evaluation() {
    let (l, m) = (2.0, 0.1);
    let mut x: f64 = -5.0;
    while x <= 5.0 {
        if x != 0.0 {
            let direct = x.signum() * x.abs().powf(l * x * x / (1.0 + m * x * x));
            let got = tau_s(x, l, m);
            assert!(
                (got - direct).abs() <= 1e-13 * direct.abs().max(1.0),
                "x = {x}: {got} vs {direct}"
            );
            // Odd symmetry.
            assert_eq!(tau_s(-x, l, m), -got);
        }
        x += 0.01;
    }
}

#[test]
fn law_7_limits_and_extremes_are_finite() {
    let (l, m) = (2.0, 0.1);
    assert_eq!(f_s(0.0, l, m), 1.0);
    assert_eq!(tau_s(0.0, l, m), 0.0);
    for tiny in [1e-300, 5e-324, 1e-12, 1e-6] {
        assert!((f_s(tiny, l, m) - 1.0).abs() < 1e-9, "f_s({tiny})");
        assert!((tau_s(-tiny, l, m) + 1.0).abs() < 1e-9);
    }
    // The minimum of |x|^(l x^2) over |x| <= 1 is exp(-l / (2e)) (the paper's (30)-(31));
    // f_s >= |x|^(l x^2) there, by (29).
    let floor = (-l / (2.0 * std::f64::consts::E)).exp();
    let mut x = 1e-4;
    while x <= 1.0 {
        assert!(f_s(x, l, m) >= x.powf(l * x * x) - 1e-15);
        assert!(x.powf(l * x * x) >= floor - 1e-12);
        x += 1e-3;
    }
    // Large s: grows like |s|^(l/m) = |s|^20, finite up to overflow.
    assert!(f_s(1e6, l, m).is_finite());
    assert!((f_s(1e6, l, m).log10() - 20.0 * 6.0).abs() < 1e-3);
    assert!(f_s(1e200, l, m).is_infinite());
    assert!(!f_s(1e200, l, m).is_nan());
}

fn reference(n: usize) -> Reference {
    Reference::zeros(n)
}

#[test]
fn proposed_law_computes_6_and_reports_overflow() {
    let mut c = proposed(ProposedSpec::paper()).unwrap();
    let mut tau = [0.0; 3];
    let q = [0.01, -0.02, 0.0];
    let dq = [0.1, 0.2, -0.3];
    c.compute(0.0, &q, &dq, &reference(3), &mut tau).unwrap();
    let s: Vec<f64> = (0..3).map(|i| dq[i] + 10.0 * q[i]).collect();
    let norm = s.iter().map(|x| x * x).sum::<f64>().sqrt();
    let kv = [700.0, 200.0, 200.0];
    for i in 0..3 {
        let expected = -kv[i] * tau_s(s[i], 2.0, 0.1) - norm * s[i];
        assert!((tau[i] - expected).abs() < 1e-12);
        assert_eq!(c.sliding()[i], s[i]);
    }
    // Exactly on the surface: tau_s = 0, no NaN.
    c.compute(0.0, &[0.0; 3], &[0.0; 3], &reference(3), &mut tau)
        .unwrap();
    assert_eq!(tau, [0.0; 3]);
    // A huge s overflows: a clear error, not a NaN torque.
    let err = c
        .compute(1.5, &[0.0; 3], &[1e200, 0.0, 0.0], &reference(3), &mut tau)
        .unwrap_err();
    assert!(
        matches!(err, ControlError::Overflow { t, .. } if t == 1.5),
        "{err}"
    );
}

#[test]
fn proposed_gain_errors_name_the_gain() {
    let mut g = ProposedSpec::paper();
    g.kv = Gain::PerJoint(vec![700.0, -1.0, 200.0]);
    let e = proposed(g).unwrap_err();
    assert_eq!(e.gain, "kv[1]", "{e}");
    assert_eq!(e.value, "-1");
    let mut g = ProposedSpec::paper();
    g.lambda_s = Gain::Scalar(1.0);
    g.mu_s = Gain::Scalar(0.5);
    let e = proposed(g).unwrap_err();
    assert!(e.to_string().contains("condition (8)"), "{e}");
    let mut g = ProposedSpec::paper();
    g.mu_s = Gain::PerJoint(vec![0.1, 0.1, f64::NAN]);
    assert!(proposed(g).is_err());
    let mut g = ProposedSpec::paper();
    g.kp = Gain::PerJoint(vec![1.0; 2]);
    let e = proposed(g).unwrap_err();
    assert!(e.expected.contains("3 values"), "{e}");
}

/// The registry: every law by name, its defaults checked for the CRS A465, built, named as
/// registered, and read from a scenario table that rejects unknown keys.
#[test]
fn every_registered_law_builds_and_parses_by_name() {
    let model = crs_a465();
    let registry = Registry::builtin();
    assert!(!registry.names().is_empty());
    for name in registry.names() {
        let spec = LawSpec::default_for(name).unwrap();
        assert_eq!(spec.name(), name);
        let config = spec.check(model.dof()).unwrap();
        assert_eq!(config.name(), name);
        let controller = config.build(&model).unwrap();
        assert_eq!(controller.name(), name);
        assert_eq!(controller.dof(), 3);
        // The spec as a scenario's `[[controllers]]` table, and back.
        let text = toml_table(&spec);
        assert!(text.contains(&format!("law = \"{name}\"")), "{text}");
        let again = toml_from(&text).unwrap();
        assert_eq!(again, spec);
        assert_eq!(toml_table(&again), text);
        let unknown = toml_from(&format!("{text}\nbogus = 1.0\n"));
        assert!(unknown.unwrap_err().contains("bogus"), "{name}");
        // The checked gains as a table name the law too, and read back as the same law.
        let checked = toml::Value::try_from(&config).unwrap();
        assert_eq!(checked.get("law").and_then(|v| v.as_str()), Some(name));
        // Gains checked for 3 joints do not build a 1-joint controller.
        let pendulum = pendulum();
        assert!(matches!(
            config.build(&pendulum),
            Err(ControlError::Dimension { .. })
        ));
    }
    assert!(LawSpec::default_for("no_such_law").is_none());
    assert!(matches!(
        registry.default_spec("no_such_law"),
        Err(RegistryError::Unknown { .. })
    ));
}

/// A registry refuses a second law of one name and a name that scenario files cannot write.
#[test]
fn a_registry_refuses_duplicate_and_malformed_names() {
    let mut registry = Registry::empty();
    registry.register::<Proposed>().unwrap();
    assert_eq!(registry.names(), ["proposed"]);
    assert_eq!(
        registry.register::<Proposed>().unwrap_err(),
        RegistryError::Duplicate { name: "proposed" }
    );
    #[derive(Clone)]
    struct Shouting;
    impl Law for Shouting {
        const NAME: &'static str = "Bad Name";
        type Spec = ();
        type Gains = ();
        fn default_spec() {}
        fn parse(_: &(), _: usize) -> Result<(), control::GainError> {
            Ok(())
        }
        fn new(_: (), _: &Model) -> Result<Self, ControlError> {
            Ok(Self)
        }
        fn torque(
            &mut self,
            _: &control::Sample<'_>,
            _: &mut [f64],
            tau: &mut [f64],
        ) -> Result<(), ControlError> {
            tau.fill(0.0);
            Ok(())
        }
    }
    assert!(matches!(
        registry.register::<Shouting>(),
        Err(RegistryError::InvalidName { .. })
    ));
}

/// Every law checks every input's length: a short q, dq, reference or tau is an error that
/// names it, never an index panic.
#[test]
fn every_law_rejects_inputs_of_the_wrong_length() {
    let model = crs_a465();
    for name in Registry::builtin().names() {
        let config = LawSpec::default_for(name).unwrap().check(3).unwrap();
        let mut c = config.build(&model).unwrap();
        let ok = [0.1, 0.2, 0.3];
        let short = [0.1, 0.2];
        let r = Reference::zeros(3);
        let mut r_short = Reference::zeros(3);
        r_short.ddq.pop();
        let mut tau = [0.0; 3];
        let mut tau_short = [0.0; 2];
        for (what, result) in [
            ("q", c.compute(0.0, &short, &ok, &r, &mut tau)),
            ("dq", c.compute(0.0, &ok, &short, &r, &mut tau)),
            ("ddq", c.compute(0.0, &ok, &ok, &r_short, &mut tau)),
            ("tau", c.compute(0.0, &ok, &ok, &r, &mut tau_short)),
        ] {
            match result {
                Err(ControlError::Dimension { what: w, .. }) => {
                    assert!(w.contains(what), "{name}: {w} for {what}")
                }
                other => panic!("{name}, short {what}: {other:?}"),
            }
        }
        assert!(c.compute(0.0, &ok, &ok, &r, &mut tau).is_ok(), "{name}");
    }
}

/// Every law answers extreme but finite inputs (q = 1e308, a huge error rate) with an overflow
/// error that names it, never `Ok` with a NaN or infinite torque.
#[test]
fn every_law_reports_a_non_finite_torque_as_an_error() {
    let model = crs_a465();
    for name in Registry::builtin().names() {
        let config = LawSpec::default_for(name).unwrap().check(3).unwrap();
        let mut c = config.build(&model).unwrap();
        let mut r = Reference::zeros(3);
        r.ddq = vec![1e308, -1e308, 1e308];
        let mut tau = [0.0; 3];
        let result = c.compute(0.5, &[1e308, -1e308, 1e308], &[1e308; 3], &r, &mut tau);
        match result {
            Err(ControlError::Overflow { controller, t, .. }) => {
                assert_eq!(controller, name);
                assert_eq!(t, 0.5);
            }
            Err(other) => eprintln!("{name}: {other}"),
            Ok(()) => panic!("{name}: Ok with tau = {tau:?}"),
        }
    }
}

fn pendulum() -> Model {
    Model::from_urdf_str(
        r#"<robot name="p"><link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <link name="a"><inertial><origin xyz="0 0 -0.3"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link></robot>"#,
    )
    .unwrap()
}

fn toml_table(spec: &LawSpec) -> String {
    toml::to_string(spec).unwrap()
}

/// A `[[controllers]]` table's text read as the scenario loader reads it.
fn toml_from(text: &str) -> Result<LawSpec, String> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let Some(toml::Value::String(name)) = table.remove("law") else {
        return Err("no law".into());
    };
    Registry::builtin()
        .spec(&name, toml::Value::Table(table))
        .map_err(|e| e.to_string())
}

#[test]
fn sfssmc_phi_is_c1_at_delta_and_odd() {
    let phi = Phi::new(0.7, 1.9, 0.3);
    let h = 1e-9;
    for d in [0.3, -0.3] {
        let (inside, outside) = if d > 0.0 {
            (d - h, d + h)
        } else {
            (d + h, d - h)
        };
        assert!((phi.value(inside) - phi.value(outside)).abs() < 1e-8);
        assert!((phi.derivative(inside) - phi.derivative(outside)).abs() < 1e-6);
    }
    let mut x = -1.0;
    while x < 1.0 {
        assert!((phi.value(-x) + phi.value(x)).abs() < 1e-15);
        assert!(phi.derivative(x) > 0.0 && phi.derivative(x).is_finite());
        // phi' is the derivative of phi (central differences).
        let fd = (phi.value(x + 1e-7) - phi.value(x - 1e-7)) / 2e-7;
        if (x.abs() - 0.3).abs() > 1e-6 {
            assert!(
                (fd - phi.derivative(x)).abs() < 1e-5 * phi.derivative(x).max(1.0),
                "x = {x}"
            );
        }
        x += 0.0137;
    }
    assert!(phi.derivative(0.0).is_finite());
}

#[test]
fn sfssmc_uses_the_model_bias_and_h0() {
    let model = crs_a465();
    let mut c = sfssmc(&SfssmcSpec::paper(), &model);
    let q = [0.1, 0.4, -0.2];
    let dq = [0.3, -0.2, 0.5];
    let mut r = reference(3);
    r.q = vec![0.1, 0.4, -0.2]; // e = 0: phi(0) = 0, sigma = de.
    r.dq = vec![0.3, -0.2, 0.5];
    r.ddq = vec![1.0, -1.0, 2.0];
    let mut tau = [0.0; 3];
    c.compute(0.0, &q, &dq, &r, &mut tau).unwrap();
    // On the surface (sigma = 0): v = ddq_d, tau = H0 ddq_d + C dq + D dq + g.
    let mut data = Data::new(&model);
    let bias = model.bias(&mut data, &q, &dq).unwrap().to_vec();
    let h0 = 2.0 / (0.0873 + 4.6129);
    for i in 0..3 {
        let expected = h0 * r.ddq[i] + bias[i] + 0.5 * dq[i];
        assert!((tau[i] - expected).abs() < 1e-12, "{tau:?}");
    }
    let mut g = SfssmcSpec::paper();
    g.alpha = 1.2;
    let e = Sfssmc::parse(&g, 3).unwrap_err();
    assert_eq!(e.gain, "alpha", "{e}");
    assert!(e.expected.contains("(0, 1)"), "{e}");
}

#[test]
fn coriolis_product_matches_the_matrix() {
    let model: Model = crs_a465();
    let mut data = Data::new(&model);
    let q = [0.3, -0.7, 1.1];
    let x = [0.5, -1.0, 2.0];
    let y = [-0.4, 0.9, 0.3];
    let c = model.coriolis_matrix(&mut data, &q, &x).unwrap().clone();
    let expected = &c * nalgebra::DVector::from_column_slice(&y);
    let got = model.coriolis_product(&mut data, &q, &x, &y).unwrap();
    for i in 0..3 {
        assert!(
            (got[i] - expected[i]).abs() < 1e-12,
            "{got:?} vs {expected}"
        );
    }
}

/// The bundled 3-DOF CRS A465.
fn crs_a465() -> dynamics::Model {
    dynamics::sample::crs_a465().unwrap()
}

/// SFSSMC's torque against its formula written out with `powf` (docs/controllers.md, section
/// 2) and the model's RNEA bias, at errors inside and outside phi's region |e| < delta and of
/// either sign, with the paper's exponents (nu1 = 2.5 and nu2 = 0.5, which the law evaluates by
/// square roots) and with exponents that are not half-integers (by exp and ln).
#[test]
fn sfssmc_torque_follows_its_formula() {
    let model = crs_a465();
    let mut data = Data::new(&model);
    let paper = SfssmcSpec::paper();
    let mut other = SfssmcSpec::paper();
    (other.nu1, other.nu2) = (2.3, 0.6);
    for spec in [paper, other] {
        let mut law = sfssmc(&spec, &model);
        let (alpha, beta, delta, r) = (spec.alpha, spec.beta, spec.delta, spec.r);
        let l2 = (alpha - 1.0) / (beta - 1.0) * delta.powf(alpha - beta);
        let l1 = delta.powf(alpha - 1.0) - l2 * delta.powf(beta - 1.0);
        let sig = |x: f64, p: f64| x.signum() * x.abs().powf(p);
        let h0 = 2.0 / (spec.gamma1 + spec.gamma2);
        for (e, de) in [
            ([0.05, -0.2, 0.6], [0.3, -0.1, 0.02]),
            ([-0.4, 0.29, -0.31], [-0.5, 0.7, 0.1]),
            ([1e-3, -2e-5, 0.9], [1e-2, 3.0, -0.4]),
        ] {
            let q = [0.1, 0.4, -0.2];
            let dq = [0.3, -0.2, 0.5];
            let mut reference = reference(3);
            for i in 0..3 {
                reference.q[i] = q[i] - e[i];
                reference.dq[i] = dq[i] - de[i];
                reference.ddq[i] = 0.5 * i as f64 - 0.3;
            }
            let mut tau = [0.0; 3];
            law.compute(0.0, &q, &dq, &reference, &mut tau).unwrap();
            let bias = model.bias(&mut data, &q, &dq).unwrap().to_vec();
            let rho = spec.a0 + spec.a1 * dq.iter().map(|x| x * x).sum::<f64>();
            for i in 0..3 {
                let (x, a) = (e[i], e[i].abs());
                let (phi, dphi) = if a >= delta {
                    (sig(x, alpha), alpha * a.powf(alpha - 1.0))
                } else {
                    (
                        l1 * x + l2 * sig(x, beta),
                        l1 + l2 * beta * a.powf(beta - 1.0),
                    )
                };
                let sigma = de[i] + 3.0 * phi + 3.0 * sig(x, r);
                let v = reference.ddq[i]
                    - 3.0 * dphi * de[i]
                    - 3.0 * r * a.powf(r - 1.0) * de[i]
                    - 5.0 * sig(sigma, spec.nu1)
                    - 5.0 * sig(sigma, spec.nu2)
                    - rho * sigma.signum();
                let expected = h0 * v + bias[i] + 0.5 * dq[i];
                assert!(
                    (tau[i] - expected).abs() < 1e-12 * (1.0 + expected.abs()),
                    "nu = ({}, {}), e = {e:?}: joint {i} {} against {expected}",
                    spec.nu1,
                    spec.nu2,
                    tau[i]
                );
            }
        }
    }
}

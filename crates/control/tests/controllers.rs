//! The control laws against direct evaluation, limits, symmetry and their gain checks.

mod common;

use common::crs_a465;
use control::controller::{ControlError, Controller};
use control::controllers::proposed::{f_s, tau_s};
use control::controllers::sfssmc::Phi;
use control::controllers::{Proposed, ProposedGains, Sfssmc, SfssmcGains};
use control::trajectory::Reference;
use control::{Data, Model};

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
    let mut c = Proposed::new(ProposedGains::paper()).unwrap();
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
    let mut g = ProposedGains::paper();
    g.kv[1] = -1.0;
    let e = Proposed::new(g).unwrap_err();
    assert!(
        matches!(&e, ControlError::Gain { gain, .. } if gain == "kv"),
        "{e}"
    );
    let mut g = ProposedGains::paper();
    g.lambda_s = vec![1.0; 3];
    g.mu_s = vec![0.5; 3];
    let e = Proposed::new(g).unwrap_err();
    assert!(e.to_string().contains("condition (8)"), "{e}");
    let mut g = ProposedGains::paper();
    g.mu_s[2] = f64::NAN;
    assert!(Proposed::new(g).is_err());
    let mut g = ProposedGains::paper();
    g.kp = vec![1.0; 2];
    assert!(Proposed::new(g).is_err());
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
    let mut c = Sfssmc::new(SfssmcGains::paper(), model.clone()).unwrap();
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
    let mut g = SfssmcGains::paper();
    g.alpha = 1.2;
    assert!(
        matches!(Sfssmc::new(g, model).unwrap_err(), ControlError::Gain { gain, .. } if gain == "alpha")
    );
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

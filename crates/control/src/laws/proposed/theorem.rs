//! Theorem 3.1 of the paper: the gain condition (12) and the reaching-time bound (13) of the
//! proposed law, from the model's bounds (Properties 2.1-2.4), the trajectory's bounds, the
//! initial errors and the perturbation bound (Assumption 3.1).

use dynamics::ModelBounds;

use super::ProposedGains;

/// What Theorem 3.1 needs besides the gains.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TheoremInputs {
    /// lambda_h, lambda_H, k_c, k_g of Properties 2.1-2.4.
    pub bounds: ModelBounds,
    /// lambda_max(D), N m s/rad.
    pub d_max: f64,
    /// max ||dq_d||, rad/s.
    pub v_max: f64,
    /// max ||ddq_d||, rad/s^2.
    pub a_max: f64,
    /// s(t0) of (4), rad/s.
    pub s0: Vec<f64>,
    /// e(t0), rad.
    pub e0: Vec<f64>,
    /// p_max of Assumption 3.1, N m.
    pub p_max: f64,
}

/// Theorem 3.1's figures, equations (18)-(23), (12), (13), (35), (41).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TheoremFigures {
    /// (18) s_max = sqrt(lambda_H / lambda_h) ||s(t0)||, rad/s.
    pub s_max: f64,
    /// (19)-(20) e_max = || (|e_i(t0)| + s_max / lambda_i)_i ||, rad.
    pub e_max: f64,
    /// (21) de_max = lambda_max(Lambda) e_max + s_max, rad/s.
    pub de_max: f64,
    /// (22) tau_a,max, N m.
    pub tau_a_max: f64,
    /// (23) alpha_max = tau_a,max + p_max, N m.
    pub alpha_max: f64,
    /// k_v = lambda_min(K_v) of the gains, N m.
    pub k_v: f64,
    /// (12): the k_v the condition asks for, alpha_max exp(lambda_max(lambda_s) / (2e)), N m.
    pub k_v_required: f64,
    /// Whether (12) holds.
    pub condition_12: bool,
    /// (35) T_s1 = lambda_H^(3/2) / (lambda_h^(1/2) lambda_min(K_p)), s.
    pub t_s1: f64,
    /// (41) T_s2 = sqrt(lambda_h lambda_H) / (k_v exp(-lambda_max(lambda_s)/(2e)) - alpha_max),
    /// s; `None` when (12) fails (the bound does not exist).
    pub t_s2: Option<f64>,
    /// (13) T_max = T_s1 + T_s2, s; `None` when (12) fails.
    pub t_max: Option<f64>,
    /// V_s(t0) of (15) bounded above by (lambda_H / lambda_h) ||s(t0)||^2 (16): when it is at most
    /// 1 the first phase (35) is not needed and T_s1 is itself conservative.
    pub v_s0_upper: f64,
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Evaluates Theorem 3.1 for the proposed law's gains.
///
/// Conservatism, stated where it enters: lambda_h, lambda_H, k_c and k_g are extremes over the
/// whole joint range, not along the motion; (18) bounds ||s|| by its initial value under
/// V_s non-increasing; (22) bounds every term by its worst case simultaneously, with
/// ||dq|| <= v_max + de_max and ||dq_r|| <= v_max + lambda_max(Lambda) e_max; (31) uses the
/// worst value exp(-lambda_s/(2e)) of |x|^(lambda_s x^2); and (37) replaces each joint's
/// k_vi by the smallest. The resulting T_max is an upper bound that the measured reaching time
/// is typically far below.
pub fn theorem_3_1(gains: &ProposedGains, inputs: &TheoremInputs) -> TheoremFigures {
    let b = &inputs.bounds;
    let (lh, l_big_h) = (b.lambda_h, b.lambda_big_h);
    let s0 = crate::norm(&inputs.s0);
    let s_max = (l_big_h / lh).sqrt() * s0;
    let e_bound: Vec<f64> = inputs
        .e0
        .iter()
        .zip(&gains.lambda)
        .map(|(e, l)| e.abs() + s_max / l)
        .collect();
    let e_max = crate::norm(&e_bound);
    let lambda_max = max(&gains.lambda);
    let de_max = lambda_max * e_max + s_max;
    let tau_a_max = l_big_h * (inputs.a_max + lambda_max * de_max)
        + b.k_g
        + (b.k_c * (inputs.v_max + de_max) + inputs.d_max) * (inputs.v_max + lambda_max * e_max);
    let alpha_max = tau_a_max + inputs.p_max;
    let k_v = min(&gains.kv);
    let ls_max = max(&gains.lambda_s);
    let factor = (ls_max / (2.0 * std::f64::consts::E)).exp();
    let k_v_required = alpha_max * factor;
    let condition_12 = k_v > k_v_required;
    let t_s1 = l_big_h.powf(1.5) / (lh.sqrt() * min(&gains.kp));
    let margin = k_v / factor - alpha_max;
    let t_s2 = (margin > 0.0).then(|| (lh * l_big_h).sqrt() / margin);
    TheoremFigures {
        s_max,
        e_max,
        de_max,
        tau_a_max,
        alpha_max,
        k_v,
        k_v_required,
        condition_12,
        t_s1,
        t_s2,
        t_max: t_s2.map(|t| t + t_s1),
        v_s0_upper: l_big_h / lh * s0 * s0,
    }
}

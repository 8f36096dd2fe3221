//! Plants whose closed loops have known answers, for the laws' tests: a unit mass on a
//! horizontal slider (a double integrator) and a pendulum (g(q) = m g l sin q).
// Each test file uses some of these.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::too_many_arguments
)]

use control::{
    AnalyticPlant, Controller, Law, LawController, Perturbation, PerturbationTerm, Recording,
    SimulationConfig, TrackingTask, Trajectory, simulate,
};
use dynamics::Model;

/// A mass of `mass` kg on a prismatic joint along x (gravity, along -z, does no work on it):
/// H = mass, C = 0, g = 0, no friction. Rated effort `effort` N.
pub(crate) fn slider(mass: f64, effort: f64) -> Model {
    Model::from_urdf_str(&format!(
        r#"<robot name="s"><link name="base"/>
      <joint name="x" type="prismatic"><parent link="base"/><child link="cart"/><axis xyz="1 0 0"/>
        <limit lower="-10" upper="10" velocity="100" effort="{effort}"/></joint>
      <link name="cart"><inertial><mass value="{mass}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link></robot>"#
    ))
    .unwrap()
}

/// A pendulum about y: 1 kg at 0.3 m below the joint, so that g(q) = m g l sin(q) with
/// m g l = [`MGL`] N m and H = 0.091 kg m^2; rated effort `effort`, no friction.
pub(crate) fn pendulum(effort: f64) -> Model {
    Model::from_urdf_str(&format!(
        r#"<robot name="p"><link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
        <limit lower="-2" upper="2" velocity="10" effort="{effort}"/></joint>
      <link name="a"><inertial><origin xyz="0 0 -0.3"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link></robot>"#
    ))
    .unwrap()
}

/// m g l of [`pendulum`], N m.
pub(crate) const MGL: f64 = 1.0 * 9.81 * 0.3;

/// The law `spec` on `model` as a controller.
pub(crate) fn controller<L: Law>(spec: &L::Spec, model: &Model) -> LawController<L> {
    let law = L::new(L::parse(spec, model.dof()).unwrap(), model).unwrap();
    LawController::new(law, model.dof())
}

/// A sinusoidal perturbation a sin(w t) on every joint from t = 0.
pub(crate) fn sinusoid(n: usize, a: f64, w: f64) -> Perturbation {
    Perturbation {
        terms: vec![PerturbationTerm::Sinusoid {
            start: 0.0,
            amplitude: vec![a; n],
            omega: vec![w; n],
            phase: vec![0.0; n],
        }],
    }
}

/// `controller` on `model` (the analytic plant, RK4 at a tenth of the control period) from
/// (q0, dq0) tracking `trajectory` under `perturbation` for `duration` s at control period
/// `period`, every sample recorded.
pub(crate) fn run(
    model: &Model,
    controller: &mut dyn Controller,
    trajectory: Trajectory,
    perturbation: Perturbation,
    q0: Vec<f64>,
    dq0: Vec<f64>,
    duration: f64,
    period: f64,
) -> Recording {
    let mut plant = AnalyticPlant::new(model.clone(), period / 10.0).unwrap();
    let task = TrackingTask {
        trajectory,
        perturbation,
        q0,
        dq0,
    };
    let config = SimulationConfig {
        duration,
        control_period: period,
        record_every: 1,
        transient_end: duration / 2.0,
        ..SimulationConfig::default()
    };
    simulate(
        &mut plant,
        controller,
        &task,
        &config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
    .completed()
    .unwrap()
    .recording
}

/// The largest |x| of `series` (n values per sample) over samples whose time is in
/// [from, to].
pub(crate) fn max_abs_between(rec: &Recording, series: &[f64], from: f64, to: f64) -> f64 {
    rec.t
        .iter()
        .enumerate()
        .filter(|(_, t)| **t >= from && **t <= to)
        .flat_map(|(k, _)| series[k * rec.n..(k + 1) * rec.n].iter())
        .fold(0.0, |m: f64, x| m.max(x.abs()))
}

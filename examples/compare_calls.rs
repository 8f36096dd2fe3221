//! This project's side of `benches/compare/run.sh`: the dynamics calls and plant steps that the
//! Pinocchio and MuJoCo programs there time, by the same method, printed as one JSON object
//! per line (`{"lib": ..., "call": ..., "ns": ...}`).
//!
//! Method (the same in the three programs): 64 states drawn once from a fixed linear
//! congruential sequence (q in [-1, 1] rad, dq in [-1, 1] rad/s, tau in [-5, 5] N m), each call
//! made `REPS` times cycling through them, the best of three such passes, in ns per call.
//!
//! cargo run --release --example compare_calls -- assets/crs_a465/crs_a465.urdf [--no-rapier]
//!
//! `--no-rapier` leaves out the rapier plant's step (most of the run's time on a large model).

use std::hint::black_box;
use std::time::Instant;

use anyhow::{Context, Result};
use control::{AnalyticPlant, Plant};
use dynamics::{ChainKernel, ClosedFormKernel, Data, Model};

const REPS: usize = 200_000;
const STATES: usize = 64;

/// The states: the sequence x_{k+1} = (a x_k + c) mod 2^64 mapped to [-1, 1), as the C++
/// programs draw them.
fn states(n: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut x: u64 = 12345;
    let mut next = || {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..STATES)
        .map(|_| {
            let q = (0..n).map(|_| next()).collect();
            let dq = (0..n).map(|_| next()).collect();
            let tau = (0..n).map(|_| 5.0 * next()).collect();
            (q, dq, tau)
        })
        .collect()
}

/// ns per call of `f(k)` (k cycling over the states), the best of three passes.
fn time(mut f: impl FnMut(usize)) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let start = Instant::now();
        for k in 0..REPS {
            f(k % STATES);
        }
        best = best.min(start.elapsed().as_secs_f64() * 1e9 / REPS as f64);
    }
    best
}

fn emit(call: &str, ns: f64) {
    println!("{{\"lib\": \"smc-arm\", \"call\": \"{call}\", \"ns\": {ns:.1}}}");
}

fn main() -> Result<()> {
    let usage = "usage: compare_calls URDF [--no-rapier]";
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (urdf, with_rapier) = match &args[..] {
        [urdf] => (urdf, true),
        [urdf, flag] if flag == "--no-rapier" => (urdf, false),
        _ => anyhow::bail!("{usage} (got {args:?})"),
    };
    let model = Model::from_urdf_file(urdf).with_context(|| format!("cannot load {urdf}"))?;
    let n = model.dof();
    let states = states(n);
    let mut data = Data::new(&model);
    let zeros = vec![0.0; n];
    let mut sum = 0.0;
    emit(
        "rnea",
        time(|k| {
            let (q, dq, _) = &states[k];
            if let Ok(t) = model.rnea(&mut data, black_box(q), black_box(dq), &zeros) {
                sum += t[0];
            }
        }),
    );
    emit(
        "crba",
        time(|k| {
            if let Ok(h) = model.crba(&mut data, black_box(&states[k].0)) {
                sum += h[(0, 0)];
            }
        }),
    );
    emit(
        "forward_dynamics",
        time(|k| {
            let (q, dq, tau) = &states[k];
            if let Ok(a) = model.forward_dynamics(&mut data, black_box(q), dq, tau) {
                sum += a[0];
            }
        }),
    );
    if n == 3
        && let Some(kernel) = ChainKernel::<3>::new(&model)
    {
        let arrays: Vec<([f64; 3], [f64; 3], [f64; 3])> = states
            .iter()
            .map(|(q, dq, tau)| {
                let a = |v: &Vec<f64>| [v[0], v[1], v[2]];
                (a(q), a(dq), a(tau))
            })
            .collect();
        emit(
            "forward_dynamics_kernel",
            time(|k| {
                let (q, dq, tau) = &arrays[k];
                if let Ok(a) = kernel.forward_dynamics(black_box(q), dq, tau) {
                    sum += a[0];
                }
            }),
        );
        if let Some(closed) = ClosedFormKernel::<3>::new(&model) {
            emit(
                "forward_dynamics_closed_form",
                time(|k| {
                    let (q, dq, tau) = &arrays[k];
                    if let Ok(a) = closed.forward_dynamics(black_box(q), dq, tau) {
                        sum += a[0];
                    }
                }),
            );
        }
    }
    // One RK4 step of 25 us from each state, the torque held (the plant's own path: the closed
    // form on this arm).
    let mut plant = AnalyticPlant::new(model.clone(), 25e-6)?;
    emit(
        "rk4_step_25us",
        time(|k| {
            let (q, dq, tau) = &states[k];
            if plant.set_state(0.0, q, dq).is_ok()
                && plant.step(black_box(tau), &zeros, 25e-6).is_ok()
            {
                sum += plant.q()[0];
            }
        }),
    );
    // One first-order step of 50 us of the rapier multibody plant, continuing its motion (a
    // rapier state cannot be set as cheaply as an array: it is stepped on from one state).
    if with_rapier {
        let mut rapier = plant::RapierPlant::new(&model, 50e-6)?;
        rapier.set_state(0.0, &states[0].0, &states[0].1)?;
        emit(
            "rapier_step_50us",
            time(|k| {
                if rapier.step(black_box(&states[k].2), &zeros, 50e-6).is_ok() {
                    sum += rapier.q()[0];
                }
            }),
        );
    }
    eprintln!("checksum {sum:e}");
    Ok(())
}

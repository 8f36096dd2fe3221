//! Prints the dynamic terms of a URDF robot at one state, as one JSON object: the joints
//! (name, kind, parent, units; the joints that mimic another listed apart under `mimic_joints`,
//! with the coordinate they follow), `H` (n x n), `C` (n x n), `g` (n), `D` (n), and with `--bounds`
//! the model bounds of Properties 2.1-2.4 with how many states they rest on.
//!
//! cargo run --release --example model_terms -- --urdf PATH [--q=0.1,0.2,...] [--dq=...]
//!     [--lock NAME=VALUE ...] [--balance-inertia] [--bounds]

use std::io::Write;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use dynamics::{BoundsSearch, Data, Model};

#[derive(Parser)]
#[command(
    about = "Print H, C, g, D (and with --bounds the model bounds) of a URDF robot at (q, dq) as JSON"
)]
struct Args {
    /// Joint positions (rad, or m for a prismatic joint), comma-separated, one per moving
    /// joint in the model's order; zeros when absent.
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Joint velocities (rad/s or m/s), comma-separated; zeros when absent.
    #[arg(long, allow_hyphen_values = true)]
    dq: Option<String>,
    /// The URDF file.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/crs_a465/crs_a465.urdf"))]
    urdf: std::path::PathBuf,
    /// Lock a joint at a position, `NAME=VALUE` (rad or m); repeat for several joints.
    #[arg(long = "lock", value_name = "NAME=VALUE")]
    lock: Vec<String>,
    /// Load links whose inertia no rigid body has (triangle inequality) with every principal
    /// moment set to their mean, with a warning (MuJoCo's balanceinertia).
    #[arg(long)]
    balance_inertia: bool,
    /// Give each moving link without an <inertial> the body of its collision geometry (visual
    /// where it has none) at this density, kg/m^3, or with mass=KG the density that makes them
    /// weigh KG together; a warning names every link so estimated.
    #[arg(long, value_name = "DENSITY|mass=KG",
          value_parser = |s: &str| study::scenario::settings::inertia_from_geometry(s).map_err(|e| e.to_string()))]
    inertia_from_geometry: Option<dynamics::InertiaFromGeometry>,
    /// Also estimate the model bounds lambda_h, lambda_H, k_c, k_g over the joint ranges.
    #[arg(long)]
    bounds: bool,
}

fn parse_vector(name: &str, text: Option<&str>, n: usize) -> Result<Vec<f64>> {
    let Some(text) = text else {
        return Ok(vec![0.0; n]);
    };
    let values = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .with_context(|| format!("--{name}: `{s}` is not a finite number"))
        })
        .collect::<Result<Vec<_>>>()?;
    if values.len() != n {
        bail!(
            "--{name}: expected {n} comma-separated values (one per joint), got {}",
            values.len()
        );
    }
    Ok(values)
}

fn matrix_rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn main() -> std::process::ExitCode {
    study::exit_code(run())
}

fn run() -> Result<()> {
    let args = Args::parse();
    let options = dynamics::UrdfOptions {
        balance_inertia: args.balance_inertia,
        inertia_from_geometry: args.inertia_from_geometry,
        packages: dynamics::PackagePaths::from_env(),
    };
    let mut model = Model::from_urdf_file_with(&args.urdf, &options)?;
    let lock = args
        .lock
        .iter()
        .map(|l| {
            study::scenario::settings::joint_lock(l).map_err(|e| anyhow::anyhow!("--lock {e}"))
        })
        .collect::<Result<Vec<_>>>()?;
    if !lock.is_empty() {
        model = model.locked(&lock)?;
    }
    for warning in model.warnings() {
        eprintln!("warning: {warning}");
    }
    let n = model.dof();
    let q = parse_vector("q", args.q.as_deref(), n)?;
    let dq = parse_vector("dq", args.dq.as_deref(), n)?;
    let mut data = Data::new(&model);
    let h = matrix_rows(model.crba(&mut data, &q)?);
    let c = matrix_rows(model.coriolis_matrix(&mut data, &q, &dq)?);
    let g = model.gravity(&mut data, &q)?.to_vec();
    let joints: Vec<_> = model
        .joints()
        .iter()
        .map(|j| {
            serde_json::json!({
                "name": j.name,
                "kind": j.kind,
                "parent": j.parent.map(|p| model.tree_joints()[p].name.clone()),
                "position_unit": j.kind.position_unit(),
                "effort_unit": j.kind.effort_unit(),
                "lower": j.limits.lower,
                "upper": j.limits.upper,
                // The body it moves (its child link and the links fixed to it): kg, m in the
                // joint's frame.
                "mass": j.inertia.mass,
                "com": j.inertia.com.as_slice(),
            })
        })
        .collect();
    // The joints that mimic another: no coordinate of their own, named with the coordinate they
    // follow (position = multiplier q[coordinate] + offset).
    let mimic_joints: Vec<_> = model
        .tree_joints()
        .iter()
        .zip(model.tree_coordinates())
        .filter(|(j, _)| j.mimic.is_some())
        .map(|(j, (c, multiplier, offset))| {
            serde_json::json!({
                "name": j.name,
                "follows": model.joints()[c].name,
                "multiplier": multiplier,
                "offset": offset,
            })
        })
        .collect();
    let mut out = serde_json::json!({
        "urdf": args.urdf.display().to_string(),
        "joints": joints,
        "mimic_joints": mimic_joints,
        "q": q,
        "dq": dq,
        "H": h,
        "C": c,
        "g": g,
        "D": model.damping(),
    });
    if args.bounds {
        let started = Instant::now();
        // No interrupt is installed here: the search runs to its end.
        let Some(bounds) = model.bounds(
            &BoundsSearch::default(),
            &std::sync::atomic::AtomicBool::new(false),
        )?
        else {
            anyhow::bail!("the model bounds' search stopped before its end");
        };
        out["bounds"] = serde_json::json!({
            "lambda_h": bounds.lambda_h,
            "lambda_H": bounds.lambda_big_h,
            "k_c": bounds.k_c,
            "k_g": bounds.k_g,
            "states_evaluated": bounds.states,
            "skipped_joints": bounds.skipped,
            "held_at_zero": bounds.held,
            "seconds": started.elapsed().as_secs_f64(),
            "note": "estimates of the extremes from sampled states inside the joint ranges, not guaranteed bounds",
        });
    }
    // A closed or full stdout is an error (the output is lost), never a panic.
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{}", serde_json::to_string_pretty(&out)?)
        .and_then(|()| stdout.flush())
        .context("the output could not be written to stdout")?;
    Ok(())
}

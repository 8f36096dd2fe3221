//! Prints the dynamic terms of a URDF arm at one state, as one JSON object:
//! `H` (n x n), `C` (n x n), `g` (n), `D` (n) and `bounds` (Properties 2.1-2.4).
//!
//! cargo run --release --example model_terms -- --q=0.1,0.2,0.3 --dq=0.4,-0.5,0.6 [--urdf PATH]

use anyhow::{Context, Result, bail};
use clap::Parser;
use dynamics::{BoundsSearch, Data, Model};

#[derive(Parser)]
#[command(about = "Print H, C, g, D and the model bounds of a URDF arm at (q, dq) as JSON")]
struct Args {
    /// Joint positions, rad, comma-separated (one per moving joint).
    #[arg(long, allow_hyphen_values = true)]
    q: String,
    /// Joint velocities, rad/s, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    dq: String,
    /// The URDF file.
    #[arg(long, default_value = "assets/crs_a465/crs_a465.urdf")]
    urdf: std::path::PathBuf,
}

fn parse_vector(name: &str, text: &str, n: usize) -> Result<Vec<f64>> {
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

fn main() -> Result<()> {
    let args = Args::parse();
    let model = Model::from_urdf_file(&args.urdf)?;
    let n = model.dof();
    let q = parse_vector("q", &args.q, n)?;
    let dq = parse_vector("dq", &args.dq, n)?;
    let mut data = Data::new(&model);
    let h = matrix_rows(model.crba(&mut data, &q)?);
    let c = matrix_rows(model.coriolis_matrix(&mut data, &q, &dq)?);
    let g = model.gravity(&mut data, &q)?.to_vec();
    let bounds = model.bounds(&BoundsSearch::default())?;
    let out = serde_json::json!({
        "urdf": args.urdf.display().to_string(),
        "q": q,
        "dq": dq,
        "H": h,
        "C": c,
        "g": g,
        "D": model.damping(),
        "bounds": {
            "lambda_h": bounds.lambda_h,
            "lambda_H": bounds.lambda_big_h,
            "k_c": bounds.k_c,
            "k_g": bounds.k_g,
        },
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

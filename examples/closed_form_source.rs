//! Prints the Rust source of a URDF's closed-form pattern compiled in (see
//! `ClosedFormKernel::evaluation_source` and docs/model.md): the file the `dynamics` crate
//! holds for the CRS A465 is
//! `cargo run --release --example closed_form_source -- assets/crs_a465/crs_a465.urdf`.

use anyhow::{Context, Result, bail};
use dynamics::{ClosedFormKernel, Model};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path] = &args[..] else {
        bail!("usage: closed_form_source URDF (a model of 1 to 4 joints)");
    };
    let model = Model::from_urdf_file(path).with_context(|| format!("loading {path}"))?;
    let origin = format!("`{path}`");
    let source = match model.dof() {
        1 => ClosedFormKernel::<1>::new(&model).map(|k| k.evaluation_source(&origin)),
        2 => ClosedFormKernel::<2>::new(&model).map(|k| k.evaluation_source(&origin)),
        3 => ClosedFormKernel::<3>::new(&model).map(|k| k.evaluation_source(&origin)),
        4 => ClosedFormKernel::<4>::new(&model).map(|k| k.evaluation_source(&origin)),
        n => bail!("{path}: {n} joints; a closed form has 1 to 4"),
    };
    let Some(source) = source else {
        bail!(
            "{path}: no closed form within its limits (terms, joints used), so nothing to compile"
        );
    };
    print!("{source}");
    Ok(())
}

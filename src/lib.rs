//! `smc-arm`: robust sliding-mode tracking control of robot manipulators, in Rust.
//!
//! The workspace in one crate, layer by layer (each a crate of its own, dependencies pointing
//! one way):
//!
//! - [`dynamics`]: URDF -> [`dynamics::Model`], and its rigid-body algorithms (kinematics,
//!   RNEA, CRBA, Christoffel C, forward dynamics, energy, the model bounds of the paper's
//!   Properties 2.1-2.4); a bundled CRS A465 ([`dynamics::sample`]);
//! - [`control`]: the controllers (the paper's law, SFSSMC, baselines) in one registry,
//!   trajectories and perturbations, the [`control::Plant`] trait and the analytic RK4 plant,
//!   the sampled simulation loop, metrics, and Theorem 3.1;
//! - [`plant`]: the rapier3d multibody plant of the same URDF;
//! - [`study`]: scenario files, the study runner, the choice of plant by name, Theorem 3.1
//!   reports, the sampling-rate study, the paper's Table I.
//!
//! The `viewer` binary (`cargo run -p viewer`) shows runs in Rerun; `examples/` holds the
//! paper's study (`paper_table`) and `model_terms`; `docs/ARCHITECTURE.md` maps the layers.
//!
//! ```
//! use smc_arm::{control, dynamics, study};
//!
//! // The paper's two laws on the bundled CRS A465, checked for its three joints.
//! let model = dynamics::sample::crs_a465()?;
//! for name in ["proposed", "sfssmc"] {
//!     let law = control::LawSpec::default_for(name).unwrap().check(model.dof())?;
//!     let controller = law.build(&model)?;
//!     assert_eq!(controller.name(), name);
//! }
//! assert_eq!(study::PAPER_TABLE_I[0].0, "proposed");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod progress;

pub use control;
pub use dynamics;
pub use plant;
pub use study;

/// Prints a notice line on stdout (what a command did, once its files are written): a closed or
/// full stdout (`sweep ... | head -1`, `> /dev/full`) loses only the notice, never panics and
/// never undoes the run.
#[macro_export]
macro_rules! notice {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// The most worker threads a command takes: far above any machine's cores, and a bound on what
/// `--threads` can ask of the operating system.
pub const MAX_THREADS: usize = 1024;

/// `--threads N` of the commands: 1 to [`MAX_THREADS`].
pub fn threads_arg(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if (1..=MAX_THREADS).contains(&n) => Ok(n),
        _ => Err(format!(
            "`{text}`: expected a number of threads from 1 to {MAX_THREADS}"
        )),
    }
}

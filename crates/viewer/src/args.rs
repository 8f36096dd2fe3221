//! The command line.

use std::path::PathBuf;

use clap::Parser;
use study::PlantKind;

/// Run a scenario with one or more controllers and show it in Rerun: the arms in 3D beside a
/// ghost of the reference, and the paper's Figs. 1-4 (positions, errors, sliding variables,
/// torques, perturbation) as time series on the `sim_time` timeline.
///
/// Output: by default a Rerun viewer is spawned if `rerun` is on PATH; otherwise the recording
/// is saved to `<scenario>.rrd` and the command that opens it is printed. With `--spawn` or
/// `--connect` and no viewer answering, the recording is saved instead, never lost.
#[derive(Debug, Parser)]
#[command(name = "viewer", version, allow_negative_numbers = true)]
pub(crate) struct Args {
    /// The scenario file (TOML). Default: the paper's study in this repository's `assets/`
    /// (found from any folder).
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/scenarios/paper.toml"))]
    pub(crate) scenario: PathBuf,
    /// Run the starter scenario of this URDF instead: a trajectory inside its joint ranges and
    /// every controller with gains chosen from its model.
    #[arg(long, value_name = "PATH.urdf", conflicts_with = "scenario")]
    pub(crate) urdf: Option<PathBuf>,
    /// With --urdf: lock a joint at a position, NAME=VALUE (rad or m); repeatable.
    #[arg(long = "lock", value_name = "NAME=VALUE", requires = "urdf",
          value_parser = |s: &str| study::scenario::settings::joint_lock(s).map_err(|e| e.to_string()))]
    pub(crate) lock: Vec<(String, f64)>,
    /// With --urdf: load links whose inertia no rigid body has (triangle inequality) with
    /// every principal moment set to their mean, with a warning (MuJoCo's balanceinertia).
    #[arg(long, requires = "urdf")]
    pub(crate) balance_inertia: bool,
    /// With --urdf: give each moving link without an <inertial> the body of its collision
    /// geometry (visual where it has none) at this density, kg/m^3 (1000: water, MuJoCo's
    /// default), or with mass=KG the density that makes them weigh KG together; a warning
    /// names every link so estimated.
    #[arg(long, value_name = "DENSITY|mass=KG", requires = "urdf",
          value_parser = |s: &str| study::scenario::settings::inertia_from_geometry(s).map_err(|e| e.to_string()))]
    pub(crate) inertia_from_geometry: Option<dynamics::InertiaFromGeometry>,
    /// With --urdf: write the starter scenario to this file (which must not exist), to edit
    /// and run with --scenario, and exit.
    #[arg(long, value_name = "OUT.toml", requires = "urdf")]
    pub(crate) write_scenario: Option<PathBuf>,
    /// A controller to run (repeatable). The scenario's gains are used where it has them,
    /// defaults otherwise. Default: every controller of the scenario.
    #[arg(long = "controller", value_name = "NAME",
          value_parser = clap::builder::PossibleValuesParser::new(control::Registry::builtin().names()))]
    pub(crate) controllers: Vec<String>,
    /// Where a `package://NAME/...` mesh's package is, NAME=DIR (before ROS_PACKAGE_PATH,
    /// AMENT_PREFIX_PATH and the folders above the URDF); repeatable.
    #[arg(long = "package-path", value_name = "NAME=DIR", value_parser = package_path)]
    pub(crate) package_paths: Vec<(String, PathBuf)>,
    /// Draw the URDF's collision geometry instead of its visual geometry.
    #[arg(long)]
    pub(crate) collision: bool,
    /// Override the scenario's duration, s.
    #[arg(long, value_name = "SECONDS")]
    pub(crate) duration: Option<f64>,
    /// Override the scenario's control rate, Hz.
    #[arg(long, value_name = "HZ")]
    pub(crate) control_rate: Option<f64>,
    /// The plant the controllers run on. Default: rapier, or analytic for a robot with mimic
    /// joints (rapier's multibody joints cannot be coupled).
    #[arg(long, value_enum)]
    pub(crate) plant: Option<PlantKind>,
    /// Display rate, Hz: how often the arm and the time series are logged (at most the control
    /// rate).
    #[arg(long, value_name = "HZ", default_value_t = 1000.0)]
    pub(crate) log_rate: f64,
    /// Save the recording to this .rrd file (written whole, then moved into place).
    #[arg(long, value_name = "PATH.rrd", conflicts_with_all = ["spawn", "connect"])]
    pub(crate) save: Option<PathBuf>,
    /// Spawn a Rerun viewer (the `rerun` executable on PATH) and stream to it.
    #[arg(long, conflicts_with = "connect")]
    pub(crate) spawn: bool,
    /// Stream to a running viewer over gRPC [default URL: rerun+http://127.0.0.1:9876/proxy].
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    pub(crate) connect: Option<String>,
    /// Run even when the estimated work is beyond 6e8 joint steps (plant steps weighted by their cost at the model's joint count: 2e8 steps of a 3-joint arm, 1.2e6 of a 60-joint chain) or 4.3 GB of recordings.
    #[arg(long)]
    pub(crate) allow_long: bool,
    /// Seconds to wait for a viewer to accept the data before saving it instead.
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    pub(crate) viewer_timeout: f64,
}

/// `NAME=DIR` of `--package-path`.
fn package_path(text: &str) -> Result<(String, PathBuf), String> {
    match text.split_once('=') {
        Some((name, dir)) if !name.trim().is_empty() && !dir.trim().is_empty() => {
            Ok((name.trim().to_string(), PathBuf::from(dir.trim())))
        }
        _ => Err(format!(
            "`{text}`: expected NAME=DIR (a package name and its folder)"
        )),
    }
}

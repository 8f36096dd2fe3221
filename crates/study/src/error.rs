//! The study layer's typed errors.

use std::path::PathBuf;

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML, or a key is unknown, missing or of the wrong type.
    #[error("scenario {path}: {source}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The TOML error, with its line and column.
        #[source]
        source: toml::de::Error,
    },
    /// A value out of range.
    #[error(
        "scenario {path}{}: `{key}` = {value}: expected {expected}",
        line.map(|l| format!(":{l}")).unwrap_or_default()
    )]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The line of the key (1-based), when it is written in the file.
        line: Option<usize>,
        /// The key, dotted (`simulation.duration`, `controllers[1].kv`).
        key: String,
        /// The offending value.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The URDF could not become a model.
    #[error("scenario {path}: model: {source}")]
    Model {
        /// The file.
        path: PathBuf,
        /// The model's error.
        #[source]
        source: dynamics::ModelError,
    },
}

/// Why a study could not be run (a run that stops early is not an error: see
/// [`control::Run::stop`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A run could not start.
    #[error("controller `{controller}`: {source}")]
    Simulation {
        /// The controller's name.
        controller: String,
        /// Why.
        #[source]
        source: control::SimulationError,
    },
    /// A plant could not be built.
    #[error("cannot build the {plant} plant: {source}")]
    Plant {
        /// The plant's name.
        plant: &'static str,
        /// Why.
        #[source]
        source: control::PlantError,
    },
    /// A controller could not be built.
    #[error("controller `{controller}`: {source}")]
    Controller {
        /// The controller's name.
        controller: &'static str,
        /// Why.
        #[source]
        source: control::ControlError,
    },
    /// The model bounds could not be computed.
    #[error("model bounds: {0}")]
    Model(#[from] dynamics::ModelError),
    /// The URDF given for a starter scenario did not load, or a joint to lock was refused (the
    /// model's error names the file).
    #[error(transparent)]
    StarterModel(dynamics::ModelError),
    /// A scenario could not be made or read.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A law of the registry could not write its gains into the starter scenario.
    #[error("starter scenario: {0}")]
    Starter(String),
    /// A tune file's key with a value out of shape or range.
    #[error("tune {path}: `{key}` = {value}: expected {expected}")]
    TuneFile {
        /// The tune file.
        path: PathBuf,
        /// The key, dotted (`gain[0].low`).
        key: String,
        /// The offending value.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A tune that cannot go on (a candidate's gains the law refuses).
    #[error("tune: {0}")]
    Tune(String),
    /// A benchmark file's key with a value out of shape or range (a robot's URDF missing or
    /// of another version).
    #[error("benchmark {path}: `{key}` = {value}: expected {expected}")]
    BenchmarkFile {
        /// The benchmark file.
        path: PathBuf,
        /// The key, dotted (`robot[1].sha256`).
        key: String,
        /// The offending value.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A benchmark that cannot go on.
    #[error("benchmark: {0}")]
    Benchmark(String),
    /// The settings ask for more work than allowed (see [`crate::WorkEstimate`]).
    #[error(
        "the study asks for {estimate}; the limit is {limit}{}",
        if *allowable { ", which --allow-long lifts" } else { "" }
    )]
    TooMuchWork {
        /// The estimate, in words.
        estimate: String,
        /// The limit it exceeds.
        limit: String,
        /// Whether a confirmation (`allow_long`) lifts the limit.
        allowable: bool,
    },
    /// The mass matrix is singular (to rounding) at a state of the reference: a motion of
    /// some joints moves no inertia, so that the forward dynamics are undefined there.
    #[error(
        "{origin}: the mass matrix H is singular along the reference: at t = {t:.3} s its smallest eigenvalue is {smallest:e} against a largest of {largest:e} (expected a ratio above {ratio:e}); the motion {} moves no inertia (a point mass on the joint axes, or massless links): lock one of these joints (--lock NAME=VALUE, or `lock` in the scenario's [model] table) or give the links an inertia",
        mode.iter().map(|(joint, weight)| format!("{joint} {weight:.2}")).collect::<Vec<_>>().join(", ")
    )]
    SingularInertia {
        /// Where the model came from.
        origin: String,
        /// The time of the reference sample, s.
        t: f64,
        /// H's smallest eigenvalue there.
        smallest: f64,
        /// H's largest eigenvalue there.
        largest: f64,
        /// The smallest ratio accepted.
        ratio: f64,
        /// The joints of the smallest eigenvalue's eigenvector, with their components (those of
        /// magnitude at least 0.1, largest first).
        mode: Vec<(String, f64)>,
    },
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A figure could not be drawn or written.
    #[error("figure {path}: {reason}")]
    Figure {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

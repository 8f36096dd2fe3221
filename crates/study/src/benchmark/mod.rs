//! The benchmark: fixed protocols x robots x every registered law, each law with its starter
//! gains and with gains tuned on a separate tuning protocol (the same search, budget and seed
//! for every law), scored and ranked by a rule stated in the benchmark file
//! (`assets/benchmark/benchmark.toml`, docs/benchmark.md).
//!
//! A benchmark file names the robots (the bundled CRS A465 and public URDFs under a robots
//! folder, each with its SHA-256, fetched by `scripts/fetch_robots.py`), the nominal run (control
//! rate and duration; each robot's reference is its starter scenario's, inside its ranges and
//! rated speeds), the scoring protocols (sweep settings applied to the nominal run: model
//! error, payload, noise, control rate, saturation, a step disturbance), the per-run score,
//! and the tuning protocol (another stretch of the same reference, its duration, the budget).
//! Everything runs through the sweep runner and the tuner, so a benchmark is reproducible bit
//! for bit on any number of threads.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{ScenarioError, StudyError};
use crate::sweep::Setting;
use crate::tune::Objective;

mod figures;
mod leaderboard;
mod run;

pub use figures::benchmark_figures;
pub use leaderboard::{Cell, Entry, Leaderboard, Standing, leaderboard, leaderboard_markdown};
pub use run::{
    BenchmarkOptions, BenchmarkResult, Scored, TunedLaw, nominal_scenario, run_benchmark,
};

/// The tuning protocol: where on the reference, how long, with what budget.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tuning {
    /// The tuning runs' start on the reference, s (the scored runs start at 0: the tuner never
    /// sees the stretch it is scored on).
    pub t0: f64,
    /// The tuning runs' duration, s.
    pub duration: f64,
    /// Candidates per law and robot.
    pub evaluations: usize,
    /// Candidates per law and robot with `--quick`.
    pub quick_evaluations: usize,
    /// Every per-joint gain is one factor on its starter value in [1/spread, spread] (log).
    pub spread: f64,
}

/// One robot of the benchmark.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// Its name in the results.
    pub name: String,
    /// Its URDF, resolved.
    pub urdf: PathBuf,
    /// The URDF's SHA-256 (hex), checked before anything runs; `None` for a bundled file.
    pub sha256: Option<String>,
    /// Joints held at a position (a gripper's fingers).
    pub lock: Vec<(String, f64)>,
    /// Part of `--quick`.
    pub quick: bool,
}

/// One scoring protocol: sweep settings on each robot's nominal run.
#[derive(Clone, Debug, PartialEq)]
pub struct Protocol {
    /// Its name in the results.
    pub name: String,
    /// What it tests, in words.
    pub description: String,
    /// The sweep settings (docs/sweeps.md) and their values.
    pub settings: Vec<(String, f64)>,
    /// Part of `--quick`.
    pub quick: bool,
}

/// A loaded, checked benchmark.
#[derive(Clone, Debug)]
pub struct Benchmark {
    /// The benchmark file.
    pub path: PathBuf,
    /// Its name and version (`smc-arm-v1`).
    pub name: String,
    /// What it is.
    pub description: String,
    /// The tuner's seed (every law's).
    pub seed: u64,
    /// The nominal control rate, Hz.
    pub control_rate: f64,
    /// The scored runs' duration, s.
    pub duration: f64,
    /// The per-run score (lower is better); the tuner minimises the same.
    pub score: Objective,
    /// The tuning protocol.
    pub tuning: Tuning,
    /// The robots.
    pub robots: Vec<Robot>,
    /// The scoring protocols.
    pub protocols: Vec<Protocol>,
    /// Whether this is the `--quick` subset.
    pub quick: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BenchmarkFile {
    name: String,
    #[serde(default)]
    description: String,
    seed: u64,
    control_rate: f64,
    duration: f64,
    score: Objective,
    tuning: Tuning,
    robot: Vec<RobotFile>,
    protocol: Vec<ProtocolFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: String,
    /// Relative to the benchmark file (`bundled = true`) or to the robots folder.
    urdf: PathBuf,
    #[serde(default)]
    bundled: bool,
    #[serde(default)]
    sha256: Option<String>,
    #[serde(default)]
    lock: toml::Table,
    #[serde(default)]
    quick: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProtocolFile {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    settings: toml::Table,
    #[serde(default)]
    quick: bool,
}

fn invalid(path: &Path, key: &str, value: String, expected: String) -> StudyError {
    StudyError::BenchmarkFile {
        path: path.to_path_buf(),
        key: key.to_string(),
        value,
        expected,
    }
}

/// A name that is a file name on every system and a CSV field without quotes.
fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

impl Benchmark {
    /// Loads and checks a benchmark file; public robots' URDFs are looked up under `robots`
    /// (a robot whose file is missing or whose SHA-256 differs is an error that says how to
    /// fetch it).
    pub fn load(path: impl AsRef<Path>, robots_dir: &Path) -> Result<Self, StudyError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let file: BenchmarkFile = toml::from_str(&text).map_err(|e| {
            invalid(
                path,
                "",
                e.message().to_string(),
                "a benchmark file (docs/benchmark.md)".into(),
            )
        })?;
        let folder = path.parent().unwrap_or(Path::new("."));
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(invalid(path, key, v.to_string(), "a number > 0".into()))
            }
        };
        positive("control_rate", file.control_rate)?;
        positive("duration", file.duration)?;
        positive("tuning.duration", file.tuning.duration)?;
        if !file.tuning.t0.is_finite() || file.tuning.t0 < file.duration {
            return Err(invalid(
                path,
                "tuning.t0",
                file.tuning.t0.to_string(),
                format!(
                    "a start at or after the scored runs' end ({} s): the tuner must not see them",
                    file.duration
                ),
            ));
        }
        if !(file.tuning.spread.is_finite() && file.tuning.spread > 1.0) {
            return Err(invalid(
                path,
                "tuning.spread",
                file.tuning.spread.to_string(),
                "a factor > 1".into(),
            ));
        }
        for (key, n) in [
            ("tuning.evaluations", file.tuning.evaluations),
            ("tuning.quick_evaluations", file.tuning.quick_evaluations),
        ] {
            if n == 0 || n > 100_000 {
                return Err(invalid(path, key, n.to_string(), "1 to 100000".into()));
            }
        }
        let mut robots = Vec::with_capacity(file.robot.len());
        for (k, r) in file.robot.iter().enumerate() {
            let at = format!("robot[{k}]");
            if !plain_name(&r.name) || file.robot[..k].iter().any(|o| o.name == r.name) {
                return Err(invalid(
                    path,
                    &format!("{at}.name"),
                    format!("\"{}\"", r.name),
                    "a unique name of letters, digits, _ and -".into(),
                ));
            }
            let urdf = if r.bundled {
                folder.join(&r.urdf)
            } else {
                robots_dir.join(&r.urdf)
            };
            if !urdf.is_file() {
                return Err(invalid(
                    path,
                    &format!("{at}.urdf"),
                    urdf.display().to_string(),
                    if r.bundled {
                        "a URDF file beside the benchmark file".into()
                    } else {
                        format!(
                            "a URDF under the robots folder {}: fetch the public robots with \
                             `python3 scripts/fetch_robots.py {}` or pass --robots DIR",
                            robots_dir.display(),
                            robots_dir.display()
                        )
                    },
                ));
            }
            if let Some(expected) = &r.sha256 {
                let bytes = std::fs::read(&urdf).map_err(|source| ScenarioError::Read {
                    path: urdf.clone(),
                    source,
                })?;
                let found = sha256_hex(&bytes);
                if !found.eq_ignore_ascii_case(expected) {
                    return Err(invalid(
                        path,
                        &format!("{at}.sha256"),
                        format!("{found} (of {})", urdf.display()),
                        format!("{expected}: another version of the file than the benchmark's"),
                    ));
                }
            } else if !r.bundled {
                return Err(invalid(
                    path,
                    &format!("{at}.sha256"),
                    "(none)".into(),
                    "the SHA-256 of a public robot's URDF".into(),
                ));
            }
            let mut lock = Vec::new();
            for (joint, value) in &r.lock {
                let v = crate::sweep::setting::number(value)
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        invalid(
                            path,
                            &format!("{at}.lock.{joint}"),
                            value.to_string(),
                            "a position, rad or m".into(),
                        )
                    })?;
                lock.push((joint.clone(), v));
            }
            robots.push(Robot {
                name: r.name.clone(),
                urdf,
                sha256: r.sha256.clone(),
                lock,
                quick: r.quick,
            });
        }
        let mut protocols = Vec::with_capacity(file.protocol.len());
        for (k, p) in file.protocol.iter().enumerate() {
            let at = format!("protocol[{k}]");
            if !plain_name(&p.name) || file.protocol[..k].iter().any(|o| o.name == p.name) {
                return Err(invalid(
                    path,
                    &format!("{at}.name"),
                    format!("\"{}\"", p.name),
                    "a unique name of letters, digits, _ and -".into(),
                ));
            }
            let mut settings = Vec::new();
            for (key, value) in &p.settings {
                let where_ = format!("{at}.settings.{key}");
                let setting =
                    Setting::parse(key, &[]).map_err(|e| invalid(path, &where_, key.clone(), e))?;
                if matches!(setting, Setting::Gain { .. } | Setting::Duration) {
                    return Err(invalid(
                        path,
                        &where_,
                        key.clone(),
                        "a setting of the run, not a gain or the duration".into(),
                    ));
                }
                let v = crate::sweep::setting::number(value)
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| invalid(path, &where_, value.to_string(), "a number".into()))?;
                settings.push((key.clone(), v));
            }
            protocols.push(Protocol {
                name: p.name.clone(),
                description: p.description.clone(),
                settings,
                quick: p.quick,
            });
        }
        for (key, empty) in [
            ("robot", robots.is_empty()),
            ("protocol", protocols.is_empty()),
        ] {
            if empty {
                return Err(invalid(
                    path,
                    key,
                    "(none)".into(),
                    format!("at least one [[{key}]]"),
                ));
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            name: file.name,
            description: file.description,
            seed: file.seed,
            control_rate: file.control_rate,
            duration: file.duration,
            score: file.score,
            tuning: file.tuning,
            robots,
            protocols,
            quick: false,
        })
    }

    /// The `--quick` subset: the robots and protocols marked `quick`, the quick budget.
    pub fn quick(&self) -> Self {
        let mut quick = self.clone();
        quick.robots.retain(|r| r.quick);
        quick.protocols.retain(|p| p.quick);
        quick.tuning.evaluations = self.tuning.quick_evaluations;
        quick.quick = true;
        quick
    }

    /// Keeps only the named robots (`--robot`), in the file's order; an unknown name is an
    /// error that lists the known ones.
    pub fn only_robots(&mut self, names: &[String]) -> Result<(), StudyError> {
        if let Some(unknown) = names
            .iter()
            .find(|n| !self.robots.iter().any(|r| &r.name == *n))
        {
            let known: Vec<&str> = self.robots.iter().map(|r| r.name.as_str()).collect();
            return Err(invalid(
                &self.path,
                "robot",
                format!("\"{unknown}\""),
                format!("one of {}", known.join(", ")),
            ));
        }
        if !names.is_empty() {
            self.robots.retain(|r| names.contains(&r.name));
        }
        Ok(())
    }
}

/// SHA-256 of `bytes`, lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    let digest = sha2::Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

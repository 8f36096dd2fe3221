//! The work a study asks for, estimated from its settings before anything runs: control
//! samples, plant steps (weighted by the model's joints) and recorded memory. Above
//! [`WorkEstimate::LONG_JOINT_STEPS`] joint steps or [`WorkEstimate::LONG_RECORD_BYTES`] of
//! recordings a run is refused unless the user confirms it (`--allow-long`), so that a slip of
//! the keyboard (`duration = 1e9`, `step = 1e-300`) is an error with the figures in it, not a
//! process that never returns.

use control::{MAX_CONTROL_SAMPLES, MAX_SUBSTEPS, SimulationConfig};

use crate::error::StudyError;
use crate::plant_kind::{PlantKind, PlantSettings};

/// What a set of runs will cost.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkEstimate {
    /// The number of runs (controllers).
    pub runs: usize,
    /// Control samples per run.
    pub control_samples: f64,
    /// Plant substeps per control period.
    pub substeps: f64,
    /// Plant steps of all runs together.
    pub plant_steps: f64,
    /// Plant steps weighted by what a step of their model costs ([`joint_step_weight`]), of all
    /// runs together, in joint steps of a 3-joint arm: the long-work limit counts these, so
    /// that it stands for about the same wall time at any joint count.
    pub joint_steps: f64,
    /// Recorded samples of all runs together.
    pub recorded_samples: f64,
    /// Memory the recordings of all runs take, bytes.
    pub record_bytes: f64,
}

impl WorkEstimate {
    /// Joint steps (plant steps x [`joint_step_weight`]) above which a study asks for
    /// confirmation: 6 x 10^8, 2 x 10^8 plant steps of the 3-joint CRS A465 (the paper's 10 s
    /// run is 4 x 10^5 steps per controller), 1.2 x 10^6 steps of a 60-joint chain: about five
    /// minutes of work on the analytic plant either way, more on the rapier plant
    /// (docs/reliability.md).
    pub const LONG_JOINT_STEPS: f64 = 6e8;
    /// Recording memory above which a study asks for confirmation: 4 GiB.
    pub const LONG_RECORD_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

    /// The work of `runs` runs of a `dof`-joint model with `config` on `plant` at its step in
    /// `settings` (cut to the control period, as the plant is built).
    pub fn new(
        config: &SimulationConfig,
        plant: PlantKind,
        settings: &PlantSettings,
        dof: usize,
        runs: usize,
    ) -> Self {
        let control_samples = config.control_samples();
        let step = plant.step(settings).min(config.control_period);
        let substeps = (config.control_period / step - 1e-9).ceil().max(1.0);
        let recorded_samples = config.recorded_samples() * runs as f64;
        // t and twelve per-joint series (see control::Recording), f64 each.
        let bytes_per_sample = 8.0 * (1.0 + 12.0 * dof as f64);
        let plant_steps = control_samples * substeps * runs as f64;
        Self {
            runs,
            control_samples,
            substeps,
            plant_steps,
            joint_steps: plant_steps * joint_step_weight(dof),
            recorded_samples,
            record_bytes: recorded_samples * bytes_per_sample,
        }
    }

    /// Whether the work is beyond the limits that ask for confirmation.
    pub fn is_long(&self) -> bool {
        !(self.joint_steps <= Self::LONG_JOINT_STEPS
            && self.record_bytes <= Self::LONG_RECORD_BYTES)
    }

    /// The estimate in words.
    pub fn describe(&self) -> String {
        format!(
            "{} run{} x {} control samples x {} plant substeps = {} plant steps ({} joint steps), and {} recorded samples ({} GB)",
            self.runs,
            if self.runs == 1 { "" } else { "s" },
            count(self.control_samples),
            count(self.substeps),
            count(self.plant_steps),
            count(self.joint_steps),
            count(self.recorded_samples),
            count_3(self.record_bytes / 1e9)
        )
    }

    /// Ok when the work can run: within the limits, or beyond them with `allow_long`; never
    /// beyond what the simulation loop accepts at all (10^12 control samples, 10^7 substeps
    /// per period).
    pub fn check(&self, allow_long: bool) -> Result<(), StudyError> {
        if !(self.control_samples <= MAX_CONTROL_SAMPLES && self.substeps <= MAX_SUBSTEPS as f64) {
            return Err(StudyError::TooMuchWork {
                estimate: self.describe(),
                limit: format!(
                    "{MAX_CONTROL_SAMPLES:e} control samples per run and {MAX_SUBSTEPS:e} plant substeps per control period (check the duration, the control rate and the plant step)"
                ),
                allowable: false,
            });
        }
        if self.is_long() && !allow_long {
            return Err(StudyError::TooMuchWork {
                estimate: self.describe(),
                limit: format!(
                    "{:e} joint steps (plant steps x the cost of a step at the model's joint count, in joints of a 3-joint arm) and {:.1} GB of recordings",
                    Self::LONG_JOINT_STEPS,
                    Self::LONG_RECORD_BYTES / 1e9
                ),
                allowable: true,
            });
        }
        Ok(())
    }
}

/// What one plant step of a `dof`-joint model costs, in steps of one joint of a 3-joint arm
/// (so 3 for the CRS A465): n (n + 5) / 8. A step's cost grows faster than the joints: the
/// mass matrix has n^2 entries and its factorisation n^3 / 6 operations. The form is a fit of
/// the analytic plant's RK4 step on chains of 3 to 60 joints (0.3 n + 0.06 n^2 us; measured in
/// docs/performance.md), conservative for trees, whose mass matrices are sparser.
pub fn joint_step_weight(dof: usize) -> f64 {
    let n = dof.max(1) as f64;
    n * (n + 5.0) / 8.0
}

/// A count as an integer below a million, in scientific notation above.
fn count(x: f64) -> String {
    if x < 1e6 {
        format!("{x}")
    } else {
        format!("{x:.3e}")
    }
}

/// Three significant digits, in scientific notation beyond 10^6.
fn count_3(x: f64) -> String {
    if x < 1e6 {
        format!(
            "{:.*}",
            (2 - x.abs().log10().floor().clamp(-1.0, 2.0) as i32).max(0) as usize,
            x
        )
    } else {
        format!("{x:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(duration: f64, rate: f64) -> SimulationConfig {
        SimulationConfig {
            duration,
            control_period: 1.0 / rate,
            record_every: 20,
            ..SimulationConfig::default()
        }
    }

    /// The weight is the 3-joint arm's joints exactly, and grows faster than the joints.
    #[test]
    fn a_step_weighs_three_joints_on_three_and_more_than_linear_beyond() {
        assert_eq!(joint_step_weight(3), 3.0);
        let per_joint = |n: usize| joint_step_weight(n) / n as f64;
        for n in 1..100 {
            assert!(per_joint(n + 1) > per_joint(n), "{n}");
        }
        assert_eq!(joint_step_weight(60), 487.5);
    }

    #[test]
    fn the_paper_run_is_short_and_its_counts_are_exact() {
        // 10 s at 20 kHz, RK4 at 25 us: 2 substeps per 50 us period, 2 controllers.
        let mut settings = PlantSettings::default();
        settings.analytic.step = 25e-6;
        let w = WorkEstimate::new(
            &config(10.0, 20_000.0),
            PlantKind::Analytic,
            &settings,
            3,
            2,
        );
        assert_eq!(w.control_samples, 200_000.0);
        assert_eq!(w.substeps, 2.0);
        assert_eq!(w.plant_steps, 800_000.0);
        assert_eq!(w.joint_steps, 2_400_000.0);
        assert_eq!(w.recorded_samples, 2.0 * 10_001.0);
        assert!(!w.is_long());
        assert!(w.check(false).is_ok());
    }

    #[test]
    fn a_huge_duration_or_tiny_step_is_refused_with_the_figures() {
        let settings = PlantSettings::default();
        let w = WorkEstimate::new(&config(1e9, 20_000.0), PlantKind::Analytic, &settings, 3, 1);
        // 2 x 10^13 control samples: beyond what any run accepts, confirmed or not.
        let e = w.check(false).unwrap_err().to_string();
        assert!(e.contains("2.000e13") && !e.contains("--allow-long"), "{e}");
        assert!(w.check(true).is_err());

        let mut tiny = PlantSettings::default();
        tiny.analytic.step = 1e-300;
        let w = WorkEstimate::new(&config(10.0, 1000.0), PlantKind::Analytic, &tiny, 3, 1);
        assert!(w.check(true).unwrap_err().to_string().contains("substeps"));
    }

    #[test]
    fn a_long_but_possible_run_runs_when_confirmed() {
        let settings = PlantSettings::default();
        let w = WorkEstimate::new(
            &config(10_000.0, 20_000.0),
            PlantKind::Analytic,
            &settings,
            3,
            2,
        );
        assert!(w.is_long());
        assert!(w.check(false).is_err());
        assert!(w.check(true).is_ok());
    }

    #[test]
    fn the_limit_counts_joints_so_a_large_robot_is_long_sooner() {
        let settings = PlantSettings::default();
        // 2000 s at 20 kHz with 25 us RK4 steps: 8 x 10^7 plant steps per run.
        let of = |dof| {
            WorkEstimate::new(
                &config(2000.0, 20_000.0),
                PlantKind::Analytic,
                &settings,
                dof,
                1,
            )
        };
        let (arm, humanoid) = (of(3), of(29));
        assert_eq!(arm.plant_steps, humanoid.plant_steps);
        assert!(!arm.is_long(), "{}", arm.describe());
        assert!(humanoid.is_long(), "{}", humanoid.describe());
        let e = humanoid.check(false).unwrap_err().to_string();
        assert!(
            e.contains("9.860e9 joint steps") && e.contains("--allow-long"),
            "{e}"
        );
    }
}

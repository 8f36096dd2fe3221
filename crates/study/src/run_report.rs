//! One run as a study reports it: complete, or diverged (when, which joint, why), with the
//! metrics over the samples it ran, for text and JSON output alike.

use control::{LawConfig, Metrics, Run};
use dynamics::{JointKind, Model};

use crate::units::{joint_kinds, to_position_unit};

/// How a run ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    /// It ran to its end.
    Complete,
    /// The user stopped it (Ctrl-C).
    Interrupted {
        /// When, s (simulated time).
        t: f64,
    },
    /// It stopped early.
    Diverged {
        /// When, s (simulated time).
        t: Option<f64>,
        /// The joint that went first, when there is one.
        joint: Option<String>,
        /// Why, in words.
        reason: String,
    },
}

/// A run's outcome and figures.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunReport {
    /// The controller's name.
    pub controller: String,
    /// The plant's name.
    pub plant: String,
    /// How it ended.
    #[serde(flatten)]
    pub status: RunStatus,
    /// The metrics over the control samples run (all of them for a complete run), in SI units.
    #[serde(skip)]
    pub metrics: Metrics,
    /// The same metrics as JSON writes them: each joint's position errors under the key of its
    /// report unit.
    #[serde(rename = "metrics")]
    pub reported: ReportedMetrics,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
    /// The gains the controller ran with, when known.
    pub gains: Option<LawConfig>,
    /// The metrics that are not finite numbers (`max_abs_tau[2]`, joints from 1), which JSON
    /// writes as `null`: this list tells them from absent values.
    pub non_finite: Vec<String>,
}

/// A run's [`Metrics`] as a report writes them (see [`crate::units`]): a revolute joint's
/// position errors in degrees under the `_deg` keys, a prismatic joint's in millimetres under
/// the `_mm` keys (present only for a model with a prismatic joint), `None` (JSON `null`) under
/// the other unit's key; efforts in N m or N (SI).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ReportedMetrics {
    /// RMSE per revolute joint, deg.
    pub rmse_deg: Vec<Option<f64>>,
    /// RMSE per prismatic joint, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rmse_mm: Option<Vec<Option<f64>>>,
    /// max |e| after `transient_end` per revolute joint, deg.
    pub max_abs_e_after_deg: Vec<Option<f64>>,
    /// max |e| after `transient_end` per prismatic joint, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_abs_e_after_mm: Option<Vec<Option<f64>>>,
    /// The time after which the `max_abs_e_after` figures are taken, s.
    pub transient_end: f64,
    /// RMS effort, N m or N.
    pub rms_tau: Vec<f64>,
    /// Peak |tau|, N m or N.
    pub max_abs_tau: Vec<f64>,
    /// Total variation of the effort per second, N m/s or N/s.
    pub torque_tv_per_s: Vec<f64>,
    /// See [`Metrics::reach_time_s`].
    pub reach_time_s: Option<f64>,
    /// See [`Metrics::reach_band`].
    pub reach_band: f64,
    /// See [`Metrics::samples`].
    pub samples: usize,
}

impl ReportedMetrics {
    /// `metrics` of a run on a model whose joints are of `kinds`, in order.
    pub fn of(metrics: &Metrics, kinds: &[JointKind]) -> Self {
        let unit = |values: &[f64], of: JointKind| -> Vec<Option<f64>> {
            values
                .iter()
                .zip(kinds)
                .map(|(&x, &k)| (k == of).then(|| to_position_unit(k, x)))
                .collect()
        };
        let prismatic = kinds.contains(&JointKind::Prismatic);
        Self {
            rmse_deg: unit(&metrics.rmse, JointKind::Revolute),
            rmse_mm: prismatic.then(|| unit(&metrics.rmse, JointKind::Prismatic)),
            max_abs_e_after_deg: unit(&metrics.max_abs_e_after, JointKind::Revolute),
            max_abs_e_after_mm: prismatic
                .then(|| unit(&metrics.max_abs_e_after, JointKind::Prismatic)),
            transient_end: metrics.transient_end,
            rms_tau: metrics.rms_tau.clone(),
            max_abs_tau: metrics.max_abs_tau.clone(),
            torque_tv_per_s: metrics.torque_tv_per_s.clone(),
            reach_time_s: metrics.reach_time_s,
            reach_band: metrics.reach_band,
            samples: metrics.samples,
        }
    }

    /// Joint `i`'s RMSE in its report unit (deg or mm; see [`ReportedMetrics::position_unit`]),
    /// `None` beyond the joints.
    pub fn rmse(&self, i: usize) -> Option<f64> {
        let mm = self
            .rmse_mm
            .as_ref()
            .and_then(|v| v.get(i).copied().flatten());
        self.rmse_deg.get(i).copied().flatten().or(mm)
    }

    /// The report unit of joint `i`'s position errors: "deg", or "mm" for a prismatic joint.
    pub fn position_unit(&self, i: usize) -> &'static str {
        match self
            .rmse_mm
            .as_ref()
            .and_then(|v| v.get(i).copied().flatten())
        {
            Some(_) => "mm",
            None => "deg",
        }
    }

    /// The entries that are NaN or infinite, named `field[joint]` (joints from 1) by their JSON
    /// keys.
    fn non_finite(&self) -> Vec<String> {
        let position: [(&str, Option<&[Option<f64>]>); 4] = [
            ("rmse_deg", Some(&self.rmse_deg)),
            ("rmse_mm", self.rmse_mm.as_deref()),
            ("max_abs_e_after_deg", Some(&self.max_abs_e_after_deg)),
            ("max_abs_e_after_mm", self.max_abs_e_after_mm.as_deref()),
        ];
        let effort: [(&str, &[f64]); 3] = [
            ("rms_tau", &self.rms_tau),
            ("max_abs_tau", &self.max_abs_tau),
            ("torque_tv_per_s", &self.torque_tv_per_s),
        ];
        let named = |name: &str, i: usize| format!("{name}[{}]", i + 1);
        let mut out: Vec<String> = Vec::new();
        for (name, values) in position {
            for (i, v) in values.into_iter().flatten().enumerate() {
                if v.is_some_and(|v| !v.is_finite()) {
                    out.push(named(name, i));
                }
            }
        }
        for (name, values) in effort {
            for (i, v) in values.iter().enumerate() {
                if !v.is_finite() {
                    out.push(named(name, i));
                }
            }
        }
        if self.reach_time_s.is_some_and(|t| !t.is_finite()) {
            out.push("reach_time_s".into());
        }
        out
    }
}

/// A law's gains on one line, `name = value` as a scenario file writes them (without the
/// `law` key).
pub fn gains_text(config: &LawConfig) -> String {
    match toml::to_string(config) {
        Ok(text) => text
            .lines()
            .filter(|l| !l.starts_with("law ="))
            .map(str::trim)
            .collect::<Vec<_>>()
            .join(", "),
        Err(e) => format!("(gains not printable: {e})"),
    }
}

impl RunReport {
    /// The report of `run` on `model` (for the joint names).
    pub fn of(run: &Run, model: &Model) -> Self {
        let status = match &run.stop {
            None => RunStatus::Complete,
            Some(control::SimulationError::Interrupted { t }) => RunStatus::Interrupted { t: *t },
            Some(stop) => RunStatus::Diverged {
                t: stop.diverged_at(),
                joint: stop
                    .joint()
                    .and_then(|i| model.joints().get(i))
                    .map(|j| j.name.clone()),
                reason: stop.to_string(),
            },
        };
        let reported = ReportedMetrics::of(&run.metrics, &joint_kinds(model));
        Self {
            controller: run.controller.clone(),
            plant: run.plant.clone(),
            status,
            metrics: run.metrics.clone(),
            non_finite: reported.non_finite(),
            reported,
            wall_s: run.wall_s,
            gains: None,
        }
    }

    /// The same report, saying which gains the controller ran with.
    pub fn with_gains(mut self, gains: &LawConfig) -> Self {
        self.gains = Some(gains.clone());
        self
    }

    /// Whether the run went to its end.
    pub fn is_complete(&self) -> bool {
        self.status == RunStatus::Complete
    }

    /// One line: `name on plant: diverged at t = .. s (joint `j`): why`, or the RMSE (each
    /// joint in its report unit).
    pub fn summary(&self) -> String {
        match &self.status {
            RunStatus::Complete => format!(
                "{} on {}: complete, RMSE [{}], {:.3} s wall",
                self.controller,
                self.plant,
                (0..self.reported.rmse_deg.len())
                    .map(|i| match self.reported.rmse(i) {
                        Some(x) => format!("{x:.4} {}", self.reported.position_unit(i)),
                        None => "-".to_string(),
                    })
                    .collect::<Vec<_>>()
                    .join(", "),
                self.wall_s
            ),
            RunStatus::Interrupted { t } => format!(
                "{} on {}: INTERRUPTED at t = {t:.4} s (the metrics cover the samples run)",
                self.controller, self.plant
            ),
            RunStatus::Diverged { t, joint, reason } => format!(
                "{} on {}: DIVERGED{}{}: {reason}",
                self.controller,
                self.plant,
                t.map(|t| format!(" at t = {t:.4} s")).unwrap_or_default(),
                joint
                    .as_ref()
                    .map(|j| format!(" (joint `{j}` first)"))
                    .unwrap_or_default(),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_metrics_are_named_so_that_json_nulls_are_told_apart() {
        let metrics = Metrics {
            rmse: vec![0.7, f64::NAN, 0.7],
            max_abs_e_after: vec![0.0; 3],
            max_abs_tau: vec![1.0, 2.0, f64::INFINITY],
            ..Metrics::default()
        };
        let kinds = [JointKind::Revolute; 3];
        let reported = ReportedMetrics::of(&metrics, &kinds);
        assert_eq!(reported.non_finite(), ["rmse_deg[2]", "max_abs_tau[3]"]);
        let json = serde_json::to_value(&reported).unwrap();
        // JSON itself cannot say it: serde_json writes the NaN as null.
        assert!(json["rmse_deg"][1].is_null());
        assert!(json.get("rmse_mm").is_none());
        assert!(
            ReportedMetrics::of(&Metrics::default(), &[])
                .non_finite()
                .is_empty()
        );
    }

    #[test]
    fn each_joint_is_written_under_its_own_unit() {
        let metrics = Metrics {
            rmse: vec![std::f64::consts::PI, 0.002, f64::NAN],
            max_abs_e_after: vec![0.0, 0.001, 0.0],
            ..Metrics::default()
        };
        let kinds = [
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Prismatic,
        ];
        let reported = ReportedMetrics::of(&metrics, &kinds);
        assert_eq!(reported.rmse_deg[..2], [Some(180.0), None]);
        let mm = reported.rmse_mm.as_deref().unwrap();
        assert_eq!(mm[..2], [None, Some(2.0)]);
        assert_eq!(
            reported.max_abs_e_after_mm.as_deref().unwrap()[1],
            Some(1.0)
        );
        assert_eq!(reported.non_finite(), ["rmse_mm[3]"]);
        let json = serde_json::to_value(&reported).unwrap();
        assert!(json["rmse_deg"][1].is_null());
        assert_eq!(json["rmse_mm"][1], 2.0);
    }
}

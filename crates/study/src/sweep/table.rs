//! A sweep's results: one row per case and controller, as CSV (every number written in full
//! precision, so that a merge or a resume reproduces the file byte for byte), and a JSON
//! summary per grid axis value.

use control::Run;
use dynamics::{JointKind, Model};

use super::spread::{equal_count_bins, nearest_rank};
use super::{AxisValues, Case, Sweep};
use crate::units::{effort_column_unit, joint_kinds, position_unit, to_position_units};

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// The case number.
    pub case: usize,
    /// The controller's label.
    pub controller: String,
    /// Every axis's value, in the sweep's order.
    pub values: Vec<f64>,
    /// `complete`, `diverged` or `invalid` (the case's settings or gains could not apply).
    pub status: String,
    /// When it stopped, s, for a diverged run.
    pub stop_t: Option<f64>,
    /// The joint that went first, for a diverged run.
    pub stop_joint: Option<String>,
    /// Why it stopped, or why the case is invalid.
    pub reason: String,
    /// The kind of each joint, which sets the units of its figures (not a CSV column: the
    /// sweep's model says it).
    pub kinds: Vec<JointKind>,
    /// RMSE per joint over the samples run, in the joint's report unit: deg for a revolute
    /// joint, mm for a prismatic one ([`crate::units`]; the CSV column names say which).
    pub rmse: Vec<f64>,
    /// max |e| after the transient per joint, deg or mm.
    pub max_e_after: Vec<f64>,
    /// RMS effort per joint, N m or N.
    pub rms_tau: Vec<f64>,
    /// Peak |effort| per joint, N m or N.
    pub max_tau: Vec<f64>,
    /// Effort total variation per second, per joint, N m/s or N/s.
    pub tv_tau: Vec<f64>,
    /// Reaching time of the sliding variable, s.
    pub reach_s: Option<f64>,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
}

impl SweepRow {
    pub(crate) fn new(case: &Case, controller: &str, model: &Model) -> Self {
        let n = model.dof();
        Self {
            kinds: joint_kinds(model),
            case: case.index,
            controller: controller.to_string(),
            values: case.values.clone(),
            status: String::new(),
            stop_t: None,
            stop_joint: None,
            reason: String::new(),
            rmse: vec![f64::NAN; n],
            max_e_after: vec![f64::NAN; n],
            rms_tau: vec![f64::NAN; n],
            max_tau: vec![f64::NAN; n],
            tv_tau: vec![f64::NAN; n],
            reach_s: None,
            wall_s: 0.0,
        }
    }

    pub(crate) fn invalid(mut self, reason: String) -> Self {
        self.status = "invalid".into();
        self.reason = reason;
        self
    }

    pub(crate) fn with_run(mut self, run: &Run, model: &Model, wall_s: f64) -> Self {
        let m = &run.metrics;
        self.rmse = to_position_units(model, &m.rmse);
        self.max_e_after = to_position_units(model, &m.max_abs_e_after);
        self.rms_tau = m.rms_tau.clone();
        self.max_tau = m.max_abs_tau.clone();
        self.tv_tau = m.torque_tv_per_s.clone();
        self.reach_s = m.reach_time_s;
        self.wall_s = wall_s;
        match &run.stop {
            None => self.status = "complete".into(),
            Some(control::SimulationError::Interrupted { .. }) => {
                self.status = "interrupted".into()
            }
            Some(stop) => {
                self.status = "diverged".into();
                self.stop_t = stop.diverged_at();
                self.stop_joint = stop
                    .joint()
                    .and_then(|i| model.joints().get(i))
                    .map(|j| j.name.clone());
                self.reason = stop.to_string();
            }
        }
        self
    }

    /// The mean RMSE over the joints of the headline kind ([`headline_kind`]), in its unit.
    pub fn rmse_mean(&self) -> f64 {
        let kind = headline_kind(&self.kinds);
        let (sum, count) = self
            .rmse
            .iter()
            .zip(&self.kinds)
            .filter(|(_, k)| **k == kind)
            .fold((0.0, 0usize), |(s, c), (x, _)| (s + x, c + 1));
        sum / count.max(1) as f64
    }

    /// The largest max |e| after the transient over the joints of the headline kind, in its
    /// unit.
    pub fn max_e_after_max(&self) -> f64 {
        let kind = headline_kind(&self.kinds);
        self.max_e_after
            .iter()
            .zip(&self.kinds)
            .filter(|(_, k)| **k == kind)
            .fold(0.0, |m, (x, _)| f64::max(m, *x))
    }
}

/// A run that could not start (gains the law refuses): status `invalid`, metrics NaN.
pub(crate) fn invalid_row(model: &Model, reason: String) -> SweepRow {
    let case = Case {
        index: 0,
        values: Vec::new(),
    };
    SweepRow::new(&case, "", model).invalid(reason)
}

/// The joints a sweep's one-number figures (the mean RMSE, the largest error) are taken over:
/// the revolute ones (in deg) when the model has any, else the prismatic ones (in mm), so that
/// no figure mixes the two units.
pub fn headline_kind(kinds: &[JointKind]) -> JointKind {
    if kinds.is_empty() || kinds.contains(&JointKind::Revolute) {
        JointKind::Revolute
    } else {
        JointKind::Prismatic
    }
}

/// A CSV field: numbers in full precision (empty when absent or not finite is written as
/// `NaN`/`inf`), text quoted when it holds a comma, a quote or a line break.
pub(crate) fn text_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace(['\n', '\r'], " "))
    } else {
        s.to_string()
    }
}

pub(crate) fn number(x: f64) -> String {
    format!("{x}")
}

fn optional(x: Option<f64>) -> String {
    x.map(number).unwrap_or_default()
}

/// The CSV header of `sweep`'s rows: case, controller, the sweep's fingerprint
/// ([`Sweep::fingerprint`]), the axes' keys as written, then [`run_header`].
pub(crate) fn header(sweep: &Sweep) -> Vec<String> {
    let mut h = vec![
        "case".to_string(),
        "controller".to_string(),
        "fingerprint".to_string(),
    ];
    h.extend(sweep.axes.iter().map(|a| a.key.clone()));
    h.extend(run_header(&sweep.scenario.model));
    h
}

/// The columns that every table of runs ends with (a sweep's, a tune's evaluations): status,
/// stop, reason, the per-joint metrics with their units in the names, reaching time and wall
/// time.
pub(crate) fn run_header(model: &Model) -> Vec<String> {
    let mut h: Vec<String> = ["status", "stop_t_s", "stop_joint", "reason"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let kinds = joint_kinds(model);
    for (name, unit, _) in METRICS {
        h.extend(kinds.iter().enumerate().map(|(i, &k)| match unit {
            Unit::Position => format!("{name}_{}_{}", position_unit(k), i + 1),
            Unit::Effort => format!("{name}_{}_{}", effort_column_unit(k), i + 1),
            Unit::EffortRate => format!("{name}_{}_per_s_{}", effort_column_unit(k), i + 1),
        }));
    }
    h.push("reach_s".into());
    h.push("wall_s".into());
    h
}

/// How many [`run_header`] columns a model of `dof` joints has.
pub(crate) fn run_width(dof: usize) -> usize {
    4 + METRICS.len() * dof + 2
}

/// A row's [`run_header`] fields as CSV text.
pub(crate) fn run_fields(r: &SweepRow) -> Vec<String> {
    let mut f = vec![
        r.status.clone(),
        optional(r.stop_t),
        text_field(r.stop_joint.as_deref().unwrap_or("")),
        text_field(&r.reason),
    ];
    for (_, _, series) in METRICS {
        f.extend(series(r).iter().map(|v| number(*v)));
    }
    f.push(optional(r.reach_s));
    f.push(number(r.wall_s));
    f
}

/// The run read back from its [`run_header`] fields (exactly [`run_width`] of them): case 0,
/// no controller label, no axis values (the caller's columns say those).
pub(crate) fn read_run(f: &[String], kinds: &[JointKind]) -> Result<SweepRow, String> {
    let n = kinds.len();
    if f.len() != run_width(n) {
        return Err(format!("{} run fields, expected {}", f.len(), run_width(n)));
    }
    let num = |s: &str| -> Result<f64, String> {
        s.parse::<f64>()
            .map_err(|_| format!("`{s}` is not a number"))
    };
    let opt = |s: &str| -> Result<Option<f64>, String> {
        if s.is_empty() {
            Ok(None)
        } else {
            num(s).map(Some)
        }
    };
    let series = |m: usize| -> Result<Vec<f64>, String> {
        let start = 4 + m * n;
        f[start..start + n].iter().map(|s| num(s)).collect()
    };
    Ok(SweepRow {
        kinds: kinds.to_vec(),
        case: 0,
        controller: String::new(),
        values: Vec::new(),
        status: f[0].clone(),
        stop_t: opt(&f[1])?,
        stop_joint: (!f[2].is_empty()).then(|| f[2].clone()),
        reason: f[3].clone(),
        rmse: series(0)?,
        max_e_after: series(1)?,
        rms_tau: series(2)?,
        max_tau: series(3)?,
        tv_tau: series(4)?,
        reach_s: opt(&f[f.len() - 2])?,
        wall_s: num(&f[f.len() - 1])?,
    })
}

/// A row's per-joint series.
pub(crate) type Series = fn(&SweepRow) -> &Vec<f64>;

/// What a per-joint metric's column names as its unit: the joint's position error unit (deg
/// or mm), effort unit (Nm or N) or effort per second.
#[derive(Clone, Copy)]
pub(crate) enum Unit {
    Position,
    Effort,
    EffortRate,
}

/// The per-joint metrics: column `{name}_{unit}_{joint}` (`rmse_deg_1`, `rms_tau_N_3`).
pub(crate) const METRICS: [(&str, Unit, Series); 5] = [
    ("rmse", Unit::Position, |r| &r.rmse),
    ("max_e_after", Unit::Position, |r| &r.max_e_after),
    ("rms_tau", Unit::Effort, |r| &r.rms_tau),
    ("max_tau", Unit::Effort, |r| &r.max_tau),
    ("tv_tau", Unit::EffortRate, |r| &r.tv_tau),
];

/// The rows as CSV text, with the header.
pub fn rows_csv(sweep: &Sweep, rows: &[SweepRow]) -> String {
    let fingerprint = sweep.fingerprint();
    let mut out = header_line(sweep);
    for r in rows {
        out.push_str(&row_line(&fingerprint, r));
    }
    out
}

/// The CSV header line of `sweep`'s rows, with its line break.
pub fn header_line(sweep: &Sweep) -> String {
    let mut line = header(sweep).join(",");
    line.push('\n');
    line
}

/// One row as a CSV line, with its line break; `fingerprint` is its sweep's.
pub fn row_line(fingerprint: &str, r: &SweepRow) -> String {
    let mut f = vec![
        r.case.to_string(),
        text_field(&r.controller),
        fingerprint.to_string(),
    ];
    f.extend(r.values.iter().map(|v| number(*v)));
    f.extend(run_fields(r));
    let mut line = f.join(",");
    line.push('\n');
    line
}

/// The statuses a row can have in a results file.
const STATUSES: [&str; 3] = ["complete", "diverged", "invalid"];

/// Splits one CSV line into fields (quotes as [`rows_csv`] writes them).
pub(crate) fn split_line(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// The rows of a CSV that [`rows_csv`] wrote for `sweep`, or why it is not one. Checked, so
/// that rows of another sweep are never taken for this one's: the header (same axes, same
/// joints); every row's fingerprint ([`Sweep::fingerprint`]), case (one of the sweep's), axis
/// values (the case's own), controller (one of the sweep's) and status; no (case, controller)
/// pair twice; and the last line ends with a line break (a file cut by a stopped copy or a
/// killed run is refused: [`whole_lines`] keeps what precedes the cut).
pub fn read_rows(sweep: &Sweep, text: &str) -> Result<Vec<SweepRow>, String> {
    if !text.is_empty() && !text.ends_with('\n') {
        return Err(format!(
            "its last line (line {}) ends without a line break: the file was cut",
            text.lines().count()
        ));
    }
    let mut lines = text.lines();
    let expected = header(sweep).join(",");
    match lines.next() {
        Some(h) if h == expected => {}
        Some(h) => {
            return Err(format!(
                "its header `{}` is not this sweep's `{}`",
                h.chars().take(120).collect::<String>(),
                expected.chars().take(120).collect::<String>()
            ));
        }
        None => return Err("it is empty".into()),
    }
    let fingerprint = sweep.fingerprint();
    let a = sweep.axes.len();
    let kinds = joint_kinds(&sweep.scenario.model);
    let width = 3 + a + run_width(kinds.len());
    let cases = sweep.cases();
    let mut seen = std::collections::HashSet::new();
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        let f = split_line(line);
        let bad = |what: &str| format!("line {}: {what}", k + 2);
        if f.len() != width {
            return Err(bad(&format!("{} fields, expected {width}", f.len())));
        }
        if f[2] != fingerprint {
            return Err(bad(&format!(
                "a row of another sweep (fingerprint {}, this sweep's is {fingerprint}): the sweep \
                 file, its scenario, the model or the code's results changed since it was written",
                f[2].chars().take(40).collect::<String>()
            )));
        }
        let case = f[0]
            .parse::<usize>()
            .map_err(|_| bad("the case is not a number"))?;
        if case >= cases {
            return Err(bad(&format!(
                "case {case}, but this sweep has {cases} cases (0 to {})",
                cases - 1
            )));
        }
        let Some(law) = sweep.laws.iter().position(|(l, _)| *l == f[1]) else {
            return Err(bad(&format!(
                "controller `{}`, which this sweep does not run",
                f[1]
            )));
        };
        if !seen.insert((case, law)) {
            return Err(bad(&format!("case {case} of `{}` appears twice", f[1])));
        }
        let values = f[3..3 + a]
            .iter()
            .map(|s| {
                s.parse::<f64>()
                    .map_err(|_| bad(&format!("`{s}` is not a number")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let own = sweep.case(case).values;
        if let Some(i) = (0..a).find(|&i| values[i].to_bits() != own[i].to_bits()) {
            return Err(bad(&format!(
                "`{}` = {} in case {case}, where this sweep gives {}",
                sweep.axes[i].key, values[i], own[i]
            )));
        }
        let mut row = read_run(&f[3 + a..], &kinds).map_err(|e| bad(&e))?;
        if !STATUSES.contains(&row.status.as_str()) {
            return Err(bad(&format!(
                "status `{}`, expected one of {}",
                row.status,
                STATUSES.join(", ")
            )));
        }
        row.case = case;
        row.controller = f[1].clone();
        row.values = values;
        rows.push(row);
    }
    Ok(rows)
}

/// `text` up to the end of its last whole line, and whether anything followed it (a line cut
/// by a killed run).
pub fn whole_lines(text: &str) -> (&str, bool) {
    let end = text.rfind('\n').map_or(0, |i| i + 1);
    (&text[..end], end < text.len())
}

/// Rows of several parts (shards, or a resumed run's old and new rows) as the unsharded run
/// orders them: by case, then by the sweep's controller order; a (case, controller) pair
/// present twice is an error.
pub fn merge_rows(sweep: &Sweep, parts: Vec<Vec<SweepRow>>) -> Result<Vec<SweepRow>, String> {
    let order = |label: &str| sweep.laws.iter().position(|(l, _)| l == label);
    let mut rows: Vec<SweepRow> = parts.into_iter().flatten().collect();
    if let Some(r) = rows.iter().find(|r| order(&r.controller).is_none()) {
        return Err(format!(
            "a row of controller `{}`, which this sweep does not run",
            r.controller
        ));
    }
    rows.sort_by_key(|r| (r.case, order(&r.controller)));
    if let Some(w) = rows
        .windows(2)
        .find(|w| w[0].case == w[1].case && w[0].controller == w[1].controller)
    {
        return Err(format!(
            "case {} of `{}` appears twice",
            w[0].case, w[0].controller
        ));
    }
    Ok(rows)
}

/// Mean, standard deviation and the 5th, 50th and 95th percentiles of `values` (sorted
/// copies, nearest rank), or nulls when empty.
fn stats(values: &mut [f64]) -> serde_json::Value {
    if values.is_empty() {
        return serde_json::json!({"n": 0});
    }
    values.sort_by(f64::total_cmp);
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    serde_json::json!({
        "n": values.len(),
        "mean": mean,
        "std": var.sqrt(),
        "p05": nearest_rank(values, 0.05),
        "p50": nearest_rank(values, 0.5),
        "p95": nearest_rank(values, 0.95),
    })
}

/// Per controller: runs, the fraction that completed, and the statistics of the mean RMSE and
/// the largest error after the transient of the completed ones (over the headline joints, in
/// their unit: `rmse_mean_deg`, or `rmse_mean_mm` for a model of prismatic joints only).
fn group(sweep: &Sweep, rows: &[&SweepRow]) -> serde_json::Value {
    let mut out = serde_json::Map::new();
    for (label, _) in &sweep.laws {
        let mine: Vec<&&SweepRow> = rows.iter().filter(|r| &r.controller == label).collect();
        let complete: Vec<&&SweepRow> = mine
            .iter()
            .copied()
            .filter(|r| r.status == "complete")
            .collect();
        let mut rmse: Vec<f64> = complete.iter().map(|r| r.rmse_mean()).collect();
        let mut e_after: Vec<f64> = complete.iter().map(|r| r.max_e_after_max()).collect();
        let unit = position_unit(headline_kind(&joint_kinds(&sweep.scenario.model)));
        out.insert(
            label.clone(),
            serde_json::json!({
                "runs": mine.len(),
                "stable_fraction": if mine.is_empty() { 0.0 } else { complete.len() as f64 / mine.len() as f64 },
                format!("rmse_mean_{unit}"): stats(&mut rmse),
                format!("max_e_after_{unit}"): stats(&mut e_after),
            }),
        );
    }
    serde_json::Value::Object(out)
}

/// A random axis's draws in four bins of equal count (by the axis's value, over the cases):
/// each bin's range and the per-controller statistics of its rows.
fn quartile_groups(sweep: &Sweep, rows: &[SweepRow], a: usize) -> Vec<serde_json::Value> {
    equal_count_bins(rows, a, 4)
        .into_iter()
        .map(|(lo, hi)| {
            let at: Vec<&SweepRow> = rows
                .iter()
                .filter(|r| r.values[a] >= lo && r.values[a] <= hi)
                .collect();
            serde_json::json!({"low": lo, "high": hi, "controllers": group(sweep, &at)})
        })
        .collect()
}

/// The summary: over all rows, per value of each grid axis, and per quartile of each random
/// axis's draws.
pub fn summary_json(sweep: &Sweep, rows: &[SweepRow]) -> serde_json::Value {
    let all: Vec<&SweepRow> = rows.iter().collect();
    let axes: Vec<serde_json::Value> = sweep
        .axes
        .iter()
        .enumerate()
        .map(|(a, axis)| match &axis.values {
            AxisValues::Grid(values) => serde_json::json!({
                "key": axis.key,
                "kind": "grid",
                "values": values.iter().map(|v| {
                    let at: Vec<&SweepRow> = rows.iter().filter(|r| r.values[a] == *v).collect();
                    serde_json::json!({"value": v, "controllers": group(sweep, &at)})
                }).collect::<Vec<_>>(),
            }),
            AxisValues::Uniform(lo, hi) => serde_json::json!({
                "key": axis.key, "kind": "uniform", "low": lo, "high": hi,
                "quartiles": quartile_groups(sweep, rows, a),
            }),
            AxisValues::Normal(mean, std) => serde_json::json!({
                "key": axis.key, "kind": "normal", "mean": mean, "std": std,
                "quartiles": quartile_groups(sweep, rows, a),
            }),
        })
        .collect();
    serde_json::json!({
        "sweep": sweep.name,
        "fingerprint": sweep.fingerprint(),
        "cases": sweep.cases(),
        "rows": rows.len(),
        "seed": sweep.seed,
        "samples": sweep.samples,
        "overall": group(sweep, &all),
        "axes": axes,
    })
}

//! A tune's evaluations as a table: one row per candidate and case, the candidate's columns
//! (`evaluation`, `generation`, `case`, `objective`, `feasible`, one column per tuned
//! coordinate) and then the sweep's run columns (status, per-joint metrics with their units,
//! wall time). CSV in full precision, so that `--resume` reads back the very bits it wrote,
//! and Arrow IPC, typed, for pandas, polars and DuckDB.

use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, UInt64Array};
use arrow_schema::{DataType, Field};

use super::{Evaluation, Tune};
use crate::error::StudyError;
use crate::sweep::arrow_table::{arrow_file, float, run_columns};
use crate::sweep::table::{number, read_run, run_fields, run_header, run_width, split_line};
use crate::units::joint_kinds;

/// The column names, in order.
fn header(tune: &Tune) -> Vec<String> {
    let n = tune.scenario.model.dof();
    let mut h: Vec<String> = ["evaluation", "generation", "case", "objective", "feasible"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for g in &tune.gains {
        if g.per_joint {
            h.extend((1..=n).map(|i| format!("{}_{i}", g.column())));
        } else {
            h.push(g.column());
        }
    }
    h.extend(run_header(&tune.scenario.model));
    h
}

/// The evaluations as CSV text, with the header.
pub fn evaluations_csv(tune: &Tune, evaluations: &[Evaluation]) -> String {
    let mut out = header(tune).join(",");
    out.push('\n');
    for e in evaluations {
        for row in &e.rows {
            let mut f = vec![
                e.index.to_string(),
                e.generation.to_string(),
                row.case.to_string(),
                number(e.objective),
                e.feasible.to_string(),
            ];
            f.extend(e.values.iter().map(|v| number(*v)));
            f.extend(run_fields(row));
            out.push_str(&f.join(","));
            out.push('\n');
        }
    }
    out
}

/// The evaluations as the bytes of an Arrow IPC file (the CSV's columns, typed; `feasible`
/// Boolean); the tune's name, law and seed in the schema's metadata.
pub fn evaluations_arrow(tune: &Tune, evaluations: &[Evaluation]) -> Result<Vec<u8>, StudyError> {
    let names = header(tune);
    let rows: Vec<(&Evaluation, &crate::sweep::SweepRow)> = evaluations
        .iter()
        .flat_map(|e| e.rows.iter().map(move |r| (e, r)))
        .collect();
    let count = |f: fn(&Evaluation, usize) -> u64| -> ArrayRef {
        Arc::new(UInt64Array::from(
            rows.iter().map(|(e, r)| f(e, r.case)).collect::<Vec<_>>(),
        ))
    };
    let mut columns: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new(names[0].clone(), DataType::UInt64, false),
            count(|e, _| e.index as u64),
        ),
        (
            Field::new(names[1].clone(), DataType::UInt64, false),
            count(|e, _| e.generation as u64),
        ),
        (
            Field::new(names[2].clone(), DataType::UInt64, false),
            count(|_, c| c as u64),
        ),
        (
            Field::new(names[3].clone(), DataType::Float64, false),
            float(rows.iter().map(|(e, _)| Some(e.objective)).collect()),
        ),
        (
            Field::new(names[4].clone(), DataType::Boolean, false),
            Arc::new(BooleanArray::from(
                rows.iter().map(|(e, _)| e.feasible).collect::<Vec<_>>(),
            )),
        ),
    ];
    let d = tune.dimension();
    for k in 0..d {
        columns.push((
            Field::new(names[5 + k].clone(), DataType::Float64, false),
            float(rows.iter().map(|(e, _)| e.values.get(k).copied()).collect()),
        ));
    }
    let runs: Vec<crate::sweep::SweepRow> = rows.iter().map(|(_, r)| (*r).clone()).collect();
    columns.extend(run_columns(&tune.scenario.model, &runs));
    arrow_file(
        columns,
        [
            ("tune".to_string(), tune.name.clone()),
            ("law".to_string(), tune.start.name().to_string()),
            ("seed".to_string(), tune.seed.to_string()),
        ],
    )
    .map_err(|e| StudyError::Tune(format!("cannot form the Arrow table: {e}")))
}

/// The evaluations of a CSV that [`evaluations_csv`] wrote for `tune`, or why it is not one
/// (another tune's header, a malformed line, a candidate without all its cases). Their gains
/// (`config`) are not in the file: [`super::run_tune`] draws them again when it replays.
pub fn read_evaluations(tune: &Tune, text: &str) -> Result<Vec<Evaluation>, String> {
    let mut lines = text.lines();
    let expected = header(tune).join(",");
    match lines.next() {
        Some(h) if h == expected => {}
        Some(h) => {
            return Err(format!(
                "its header `{}` is not this tune's `{}`",
                h.chars().take(120).collect::<String>(),
                expected.chars().take(120).collect::<String>()
            ));
        }
        None => return Err("it is empty".into()),
    }
    let kinds = joint_kinds(&tune.scenario.model);
    let d = tune.dimension();
    let width = 5 + d + run_width(kinds.len());
    let mut out: Vec<Evaluation> = Vec::new();
    for (k, line) in lines.enumerate() {
        let bad = |what: &str| format!("line {}: {what}", k + 2);
        let f = split_line(line);
        if f.len() != width {
            return Err(bad(&format!("{} fields, expected {width}", f.len())));
        }
        let count = |s: &str| {
            s.parse::<usize>()
                .map_err(|_| bad(&format!("`{s}` is not a count")))
        };
        let num = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| bad(&format!("`{s}` is not a number")))
        };
        let (index, generation, case) = (count(&f[0])?, count(&f[1])?, count(&f[2])?);
        let objective = num(&f[3])?;
        let feasible = match f[4].as_str() {
            "true" => true,
            "false" => false,
            other => return Err(bad(&format!("feasible `{other}`: expected true or false"))),
        };
        let values = f[5..5 + d]
            .iter()
            .map(|s| num(s))
            .collect::<Result<Vec<_>, _>>()?;
        let mut row = read_run(&f[5 + d..], &kinds).map_err(|e| bad(&e))?;
        row.case = case;
        row.controller = tune.start.name().to_string();
        row.values = tune
            .cases
            .get(case)
            .ok_or_else(|| bad(&format!("case {case}: this tune has {}", tune.cases.len())))?
            .iter()
            .map(|(_, v)| *v)
            .collect();
        match out.last_mut() {
            Some(e) if e.index == index => {
                if e.generation != generation || e.rows.len() != case {
                    return Err(bad("the cases of an evaluation are not in order"));
                }
                e.rows.push(row);
            }
            _ => {
                if index != out.len() || case != 0 {
                    return Err(bad(&format!(
                        "evaluation {index} case {case}: expected evaluation {} case 0",
                        out.len()
                    )));
                }
                out.push(Evaluation {
                    index,
                    generation,
                    config: None,
                    values,
                    objective,
                    feasible,
                    rows: vec![row],
                });
            }
        }
    }
    if let Some(e) = out.iter().find(|e| e.rows.len() != tune.cases.len()) {
        return Err(format!(
            "evaluation {} has {} of the tune's {} cases",
            e.index,
            e.rows.len(),
            tune.cases.len()
        ));
    }
    Ok(out)
}

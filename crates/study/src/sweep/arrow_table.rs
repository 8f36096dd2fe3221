//! A sweep's results as an Arrow IPC file (Feather v2): the same columns as the CSV, typed
//! (case as UInt64, numbers as Float64, absent values as nulls, text as Utf8), so that pandas
//! (`pd.read_feather`), polars (`pl.read_ipc`), pyarrow and DuckDB (its `arrow` extension) read
//! it directly. One record batch, no compression.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_ipc::writer::FileWriter;
use arrow_schema::{ArrowError, DataType, Field, Schema};

use super::Sweep;
use dynamics::Model;

use super::table::{METRICS, SweepRow, header, run_header};

/// The rows as the bytes of an Arrow IPC file, column names as in [`super::rows_csv`]; the
/// sweep's name and description are in the schema's metadata.
pub fn rows_arrow(sweep: &Sweep, rows: &[SweepRow]) -> Result<Vec<u8>, ArrowError> {
    let names = header(sweep);
    let a = sweep.axes.len();
    let mut columns: Vec<(Field, ArrayRef)> = Vec::with_capacity(names.len());
    columns.push((
        Field::new(names[0].clone(), DataType::UInt64, false),
        Arc::new(UInt64Array::from(
            rows.iter().map(|r| r.case as u64).collect::<Vec<_>>(),
        )),
    ));
    columns.push((
        Field::new(names[1].clone(), DataType::Utf8, false),
        text(rows.iter().map(|r| Some(r.controller.as_str())).collect()),
    ));
    let fingerprint = sweep.fingerprint();
    columns.push((
        Field::new(names[2].clone(), DataType::Utf8, false),
        text(rows.iter().map(|_| Some(fingerprint.as_str())).collect()),
    ));
    for k in 0..a {
        columns.push((
            Field::new(names[3 + k].clone(), DataType::Float64, false),
            float(rows.iter().map(|r| Some(r.values[k])).collect()),
        ));
    }
    columns.extend(run_columns(&sweep.scenario.model, rows));
    arrow_file(
        columns,
        [
            ("sweep".to_string(), sweep.name.clone()),
            ("description".to_string(), sweep.description.clone()),
        ],
    )
}

/// A Float64 column (`None`: null).
pub(crate) fn float(values: Vec<Option<f64>>) -> ArrayRef {
    Arc::new(Float64Array::from(values))
}

/// A Utf8 column (`None`: null).
pub(crate) fn text(values: Vec<Option<&str>>) -> ArrayRef {
    Arc::new(StringArray::from(values))
}

/// The typed columns of [`run_header`] for `rows`.
pub(crate) fn run_columns(model: &Model, rows: &[SweepRow]) -> Vec<(Field, ArrayRef)> {
    let n = model.dof();
    let names = run_header(model);
    let mut name = names.into_iter();
    let mut next = || name.next().unwrap_or_default();
    let mut columns: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new(next(), DataType::Utf8, false),
            text(rows.iter().map(|r| Some(r.status.as_str())).collect()),
        ),
        (
            Field::new(next(), DataType::Float64, true),
            float(rows.iter().map(|r| r.stop_t).collect()),
        ),
        (
            Field::new(next(), DataType::Utf8, true),
            text(rows.iter().map(|r| r.stop_joint.as_deref()).collect()),
        ),
        (
            Field::new(next(), DataType::Utf8, false),
            text(rows.iter().map(|r| Some(r.reason.as_str())).collect()),
        ),
    ];
    for (_, _, series) in METRICS {
        for j in 0..n {
            columns.push((
                Field::new(next(), DataType::Float64, false),
                float(rows.iter().map(|r| Some(series(r)[j])).collect()),
            ));
        }
    }
    columns.push((
        Field::new(next(), DataType::Float64, true),
        float(rows.iter().map(|r| r.reach_s).collect()),
    ));
    columns.push((
        Field::new(next(), DataType::Float64, false),
        float(rows.iter().map(|r| Some(r.wall_s)).collect()),
    ));
    columns
}

/// One record batch of `columns` as the bytes of an Arrow IPC file, `metadata` in its schema.
pub(crate) fn arrow_file(
    columns: Vec<(Field, ArrayRef)>,
    metadata: impl IntoIterator<Item = (String, String)>,
) -> Result<Vec<u8>, ArrowError> {
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = columns.into_iter().unzip();
    let schema = Arc::new(Schema::new_with_metadata(
        fields,
        metadata.into_iter().collect(),
    ));
    let batch = RecordBatch::try_new(schema.clone(), arrays)?;
    let mut writer = FileWriter::try_new(Vec::new(), &schema)?;
    writer.write(&batch)?;
    writer.finish()?;
    writer.into_inner()
}

//! A sweep's results as an Arrow IPC file (Feather v2): the same columns as the CSV, typed
//! (case as UInt64, numbers as Float64, absent values as nulls, text as Utf8), so that pandas
//! (`pd.read_feather`), polars (`pl.read_ipc`), pyarrow and DuckDB (its `arrow` extension) read
//! it directly. One record batch, no compression.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_ipc::writer::FileWriter;
use arrow_schema::{ArrowError, DataType, Field, Schema};

use super::Sweep;
use super::table::{METRICS, SweepRow, header};

/// The rows as the bytes of an Arrow IPC file, column names as in [`super::rows_csv`]; the
/// sweep's name and description are in the schema's metadata.
pub fn rows_arrow(sweep: &Sweep, rows: &[SweepRow]) -> Result<Vec<u8>, ArrowError> {
    let names = header(sweep);
    let n = sweep.scenario.model.dof();
    let a = sweep.axes.len();
    let mut columns: Vec<(Field, ArrayRef)> = Vec::with_capacity(names.len());
    let mut name = names.iter();
    let mut next = || name.next().cloned().unwrap_or_default();
    let float = |values: Vec<Option<f64>>| -> ArrayRef { Arc::new(Float64Array::from(values)) };
    let text = |values: Vec<Option<&str>>| -> ArrayRef { Arc::new(StringArray::from(values)) };
    columns.push((
        Field::new(next(), DataType::UInt64, false),
        Arc::new(UInt64Array::from(
            rows.iter().map(|r| r.case as u64).collect::<Vec<_>>(),
        )),
    ));
    columns.push((
        Field::new(next(), DataType::Utf8, false),
        text(rows.iter().map(|r| Some(r.controller.as_str())).collect()),
    ));
    for k in 0..a {
        columns.push((
            Field::new(next(), DataType::Float64, false),
            float(rows.iter().map(|r| Some(r.values[k])).collect()),
        ));
    }
    columns.push((
        Field::new(next(), DataType::Utf8, false),
        text(rows.iter().map(|r| Some(r.status.as_str())).collect()),
    ));
    columns.push((
        Field::new(next(), DataType::Float64, true),
        float(rows.iter().map(|r| r.stop_t).collect()),
    ));
    columns.push((
        Field::new(next(), DataType::Utf8, true),
        text(rows.iter().map(|r| r.stop_joint.as_deref()).collect()),
    ));
    columns.push((
        Field::new(next(), DataType::Utf8, false),
        text(rows.iter().map(|r| Some(r.reason.as_str())).collect()),
    ));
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
    let metadata = [
        ("sweep".to_string(), sweep.name.clone()),
        ("description".to_string(), sweep.description.clone()),
    ]
    .into_iter()
    .collect();
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = columns.into_iter().unzip();
    let schema = Arc::new(Schema::new_with_metadata(fields, metadata));
    let batch = RecordBatch::try_new(schema.clone(), arrays)?;
    let mut writer = FileWriter::try_new(Vec::new(), &schema)?;
    writer.write(&batch)?;
    writer.finish()?;
    writer.into_inner()
}

//! A table of flat JSON records as Parquet ([`super::records`] writes the
//! same table as CSV): one row group, every column optional (a missing
//! value or null is a null), its type from the values: INT64 when every
//! value is an integer, DOUBLE for numbers (every f64 exactly), BOOLEAN,
//! or UTF-8 text; a column of nulls alone is DOUBLE. Uncompressed, written
//! with the parquet crate's low-level column writer (no Arrow).

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::column::writer::ColumnWriter;
use parquet::data_type::ByteArray;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use serde_json::Value;
use std::io::{self, Write};
use std::sync::Arc;

/// The type of one column.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Int,
    Float,
    Bool,
    Text,
}

fn kind_of(column: &str, records: &[Value]) -> io::Result<Kind> {
    let mut kind = None;
    for r in records {
        let k = match r.get(column) {
            None | Some(Value::Null) => continue,
            Some(Value::Number(n)) if n.is_i64() || n.is_u64() => Kind::Int,
            Some(Value::Number(_)) => Kind::Float,
            Some(Value::Bool(_)) => Kind::Bool,
            Some(Value::String(_)) => Kind::Text,
            Some(v) => {
                return Err(io::Error::other(format!(
                    "column {column}: {v} is not a number, a boolean or a text"
                )))
            }
        };
        kind = Some(match (kind, k) {
            (None, k) => k,
            (Some(a), b) if a == b => a,
            (Some(Kind::Int | Kind::Float), Kind::Int | Kind::Float) => Kind::Float,
            (Some(a), b) => {
                return Err(io::Error::other(format!(
                    "column {column} mixes {a:?} and {b:?} values"
                )))
            }
        });
    }
    Ok(kind.unwrap_or(Kind::Float))
}

fn schema(columns: &[&str], kinds: &[Kind]) -> parquet::errors::Result<Type> {
    let fields = (columns.iter().zip(kinds))
        .map(|(name, kind)| {
            let physical = match kind {
                Kind::Int => Physical::INT64,
                Kind::Float => Physical::DOUBLE,
                Kind::Bool => Physical::BOOLEAN,
                Kind::Text => Physical::BYTE_ARRAY,
            };
            let b =
                Type::primitive_type_builder(name, physical).with_repetition(Repetition::OPTIONAL);
            let b = match kind {
                Kind::Text => b.with_logical_type(Some(LogicalType::String)),
                _ => b,
            };
            b.build().map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    Type::group_type_builder("records")
        .with_fields(fields)
        .build()
}

/// The Parquet file of `records` (JSON objects) with `columns`, as bytes.
pub fn records_parquet(columns: &[&str], records: &[Value]) -> io::Result<Vec<u8>> {
    let kinds = (columns.iter())
        .map(|c| kind_of(c, records))
        .collect::<io::Result<Vec<_>>>()?;
    write(columns, &kinds, records).map_err(io::Error::other)
}

/// Write `records` (JSON objects) with `columns` as a Parquet file to `w`.
pub fn write_records_parquet(
    w: &mut impl Write,
    columns: &[&str],
    records: &[Value],
) -> io::Result<()> {
    w.write_all(&records_parquet(columns, records)?)
}

fn write(columns: &[&str], kinds: &[Kind], records: &[Value]) -> parquet::errors::Result<Vec<u8>> {
    let schema = Arc::new(schema(columns, kinds)?);
    let props = Arc::new(WriterProperties::builder().build());
    let mut file = SerializedFileWriter::new(Vec::new(), schema, props)?;
    let mut group = file.next_row_group()?;
    for (column, kind) in columns.iter().zip(kinds) {
        let cells: Vec<Option<&Value>> = (records.iter())
            .map(|r| r.get(column).filter(|v| !v.is_null()))
            .collect();
        let defs: Vec<i16> = cells.iter().map(|c| i16::from(c.is_some())).collect();
        let present = cells.iter().flatten();
        let mut writer = group
            .next_column()?
            .expect("a column writer for each field of the schema");
        match (writer.untyped(), kind) {
            (ColumnWriter::Int64ColumnWriter(w), Kind::Int) => {
                let v: Vec<i64> = present.map(|v| as_i64(v)).collect();
                w.write_batch(&v, Some(&defs), None)?;
            }
            (ColumnWriter::DoubleColumnWriter(w), Kind::Float) => {
                let v: Vec<f64> = present.map(|v| v.as_f64().unwrap_or(f64::NAN)).collect();
                w.write_batch(&v, Some(&defs), None)?;
            }
            (ColumnWriter::BoolColumnWriter(w), Kind::Bool) => {
                let v: Vec<bool> = present.map(|v| v.as_bool() == Some(true)).collect();
                w.write_batch(&v, Some(&defs), None)?;
            }
            (ColumnWriter::ByteArrayColumnWriter(w), Kind::Text) => {
                let v: Vec<ByteArray> = present
                    .map(|v| ByteArray::from(v.as_str().unwrap_or_default()))
                    .collect();
                w.write_batch(&v, Some(&defs), None)?;
            }
            _ => unreachable!("the schema's types are the kinds"),
        }
        writer.close()?;
    }
    group.close()?;
    file.into_inner()
}

/// An integer cell (a u64 beyond i64 saturates; the table's counts and
/// indices are far below).
fn as_i64(v: &Value) -> i64 {
    v.as_i64().unwrap_or_else(|| {
        v.as_u64()
            .map_or(0, |u| i64::try_from(u).unwrap_or(i64::MAX))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use serde_json::json;

    #[test]
    fn a_table_reads_back_with_its_types_nulls_and_every_bit() {
        let rows = [
            json!({"i": 3, "f": 0.1, "s": "tip-heavy", "b": true, "n": null, "m": 1}),
            json!({"i": -1, "f": 1e-300, "s": "x,\"y\"", "b": false, "m": 2.5}),
        ];
        let cols = ["i", "f", "s", "b", "n", "m"];
        let bytes = records_parquet(&cols, &rows).unwrap();
        assert_eq!(&bytes[..4], b"PAR1");
        let mut file = tempfile::tempfile().unwrap();
        file.write_all(&bytes).unwrap();
        let reader = SerializedFileReader::new(file).unwrap();
        let meta = reader.metadata().file_metadata();
        assert_eq!(meta.num_rows(), 2);
        let fields = meta.schema_descr();
        let types: Vec<_> = (0..6).map(|k| fields.column(k).physical_type()).collect();
        use Physical::*;
        assert_eq!(types, [INT64, DOUBLE, BYTE_ARRAY, BOOLEAN, DOUBLE, DOUBLE]);
        let read: Vec<String> = reader
            .get_row_iter(None)
            .unwrap()
            .map(|r| r.unwrap().to_string())
            .collect();
        assert_eq!(
            read,
            [
                "{i: 3, f: 0.1, s: \"tip-heavy\", b: true, n: null, m: 1.0}",
                "{i: -1, f: 1E-300, s: \"x,\"y\"\", b: false, n: null, m: 2.5}",
            ]
        );
        let bad = records_parquet(&["x"], &[json!({"x": 1}), json!({"x": "a"})]).unwrap_err();
        assert!(bad.to_string().contains("column x mixes"), "{bad}");
    }
}

//! `runs.parquet`: `runs.csv` as a typed Parquet table, written from the complete rows of
//! `runs.csv` (which stream to disk as the runs end), in row groups of [`ROW_GROUP`] rows, so
//! that memory stays flat however many runs the campaign has.
//!
//! The columns are `runs.csv`'s, in its order and under its names, each typed:
//!
//! | column | Parquet type | null |
//! |---|---|---|
//! | `index`, `grid_point` | INT64 | never |
//! | a drawn value | its [`ColumnType`] from the campaign file (the manifest's `column_types`): DOUBLE, INT64 (seeds, thruster indices, a choice among integers) or a UTF-8 string (a choice with a word) | a value the run did not draw |
//! | a metric | DOUBLE | a run that ended in an error, or a metric that does not apply (no rated connection, no free surface, no thrusters) |
//! | `req.<name>` | BOOLEAN | a requirement not judged |
//! | `pass` | BOOLEAN | never |
//! | `first_failing`, `error` | UTF-8 string | a run that passed / had no error |
//!
//! A manifest written before the types were recorded has none: its drawn columns are then
//! DOUBLE when every value reads as a number, else text. A number is the `f64` that its
//! `runs.csv` text reads back to, bit for bit (the text is the shortest one that does). The
//! file is uncompressed (no codec is built in) and written under a temporary name, then
//! renamed.

use std::fs::File;
use std::io::{BufRead as _, BufReader};
use std::path::Path;
use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use parquet::column::writer::ColumnWriter;
use parquet::data_type::ByteArray;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::app::campaign::distribution::ColumnType;
use crate::app::campaign::files;
use crate::app::campaign::manifest::Manifest;
use crate::app::campaign::record::{METRICS, REQUIREMENTS, csv_header, split_csv};
use crate::base::error::Error;

/// Rows per row group (a reader's unit of work; the writer holds one group at a time).
pub const ROW_GROUP: usize = 8192;

/// How one column is typed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// INT64, never null.
    Count,
    /// DOUBLE, null when empty.
    Number,
    /// INT64, null when empty.
    Integer,
    /// BOOLEAN from `1` / `0`, null when empty.
    Flag,
    /// BOOLEAN from `1` / `0`, never null.
    RequiredFlag,
    /// UTF-8 string, null when empty.
    Text,
}

/// One row group's values of one column, with the definition levels of a nullable one (1: a
/// value, 0: null).
enum Buffer {
    Count(Vec<i64>),
    Number(Vec<f64>, Vec<i16>),
    Integer(Vec<i64>, Vec<i16>),
    Flag(Vec<bool>, Vec<i16>),
    RequiredFlag(Vec<bool>),
    Text(Vec<ByteArray>, Vec<i16>),
}

impl Buffer {
    fn new(kind: Kind) -> Self {
        match kind {
            Kind::Count => Self::Count(Vec::new()),
            Kind::Number => Self::Number(Vec::new(), Vec::new()),
            Kind::Integer => Self::Integer(Vec::new(), Vec::new()),
            Kind::Flag => Self::Flag(Vec::new(), Vec::new()),
            Kind::RequiredFlag => Self::RequiredFlag(Vec::new()),
            Kind::Text => Self::Text(Vec::new(), Vec::new()),
        }
    }

    /// Append the cell `s`; `Err` says why it does not fit the column.
    fn push(&mut self, s: &str) -> Result<(), String> {
        let flag = |s: &str| match s {
            "1" => Ok(true),
            "0" => Ok(false),
            _ => Err(format!("`{s}` is not 1 or 0")),
        };
        match self {
            Self::Count(v) => v.push(s.parse().map_err(|_| format!("`{s}` is not an integer"))?),
            Self::RequiredFlag(v) => v.push(flag(s)?),
            Self::Number(_, d) | Self::Integer(_, d) | Self::Flag(_, d) | Self::Text(_, d) if s.is_empty() => d.push(0),
            Self::Number(v, d) => {
                v.push(s.parse().map_err(|_| format!("`{s}` is not a number"))?);
                d.push(1);
            }
            Self::Integer(v, d) => {
                v.push(s.parse().map_err(|_| format!("`{s}` is not an integer"))?);
                d.push(1);
            }
            Self::Flag(v, d) => {
                v.push(flag(s)?);
                d.push(1);
            }
            Self::Text(v, d) => {
                v.push(ByteArray::from(s));
                d.push(1);
            }
        }
        Ok(())
    }

    /// Write the group's values to `w` (a writer of this column's type) and empty the buffer.
    fn write_to(&mut self, w: &mut ColumnWriter<'_>) -> parquet::errors::Result<()> {
        match (&*self, w) {
            (Self::Count(v), ColumnWriter::Int64ColumnWriter(w)) => w.write_batch(v, None, None),
            (Self::Integer(v, d), ColumnWriter::Int64ColumnWriter(w)) => w.write_batch(v, Some(d), None),
            (Self::Number(v, d), ColumnWriter::DoubleColumnWriter(w)) => w.write_batch(v, Some(d), None),
            (Self::Flag(v, d), ColumnWriter::BoolColumnWriter(w)) => w.write_batch(v, Some(d), None),
            (Self::RequiredFlag(v), ColumnWriter::BoolColumnWriter(w)) => w.write_batch(v, None, None),
            (Self::Text(v, d), ColumnWriter::ByteArrayColumnWriter(w)) => w.write_batch(v, Some(d), None),
            _ => Err(parquet::errors::ParquetError::General(
                "a column's buffer and its writer disagree on its type".into(),
            )),
        }?;
        self.clear();
        Ok(())
    }

    /// Empty the buffer for the next row group (its definition levels too).
    fn clear(&mut self) {
        match self {
            Self::Count(v) => v.clear(),
            Self::RequiredFlag(v) => v.clear(),
            Self::Number(v, d) => {
                v.clear();
                d.clear();
            }
            Self::Integer(v, d) => {
                v.clear();
                d.clear();
            }
            Self::Flag(v, d) => {
                v.clear();
                d.clear();
            }
            Self::Text(v, d) => {
                v.clear();
                d.clear();
            }
        }
    }
}

/// The column's Parquet type.
fn column_type(name: &str, kind: Kind) -> parquet::errors::Result<Type> {
    let (physical, repetition, logical) = match kind {
        Kind::Count => (PhysicalType::INT64, Repetition::REQUIRED, None),
        Kind::Number => (PhysicalType::DOUBLE, Repetition::OPTIONAL, None),
        Kind::Integer => (PhysicalType::INT64, Repetition::OPTIONAL, None),
        Kind::Flag => (PhysicalType::BOOLEAN, Repetition::OPTIONAL, None),
        Kind::RequiredFlag => (PhysicalType::BOOLEAN, Repetition::REQUIRED, None),
        Kind::Text => (PhysicalType::BYTE_ARRAY, Repetition::OPTIONAL, Some(LogicalType::String)),
    };
    Type::primitive_type_builder(name, physical).with_repetition(repetition).with_logical_type(logical).build()
}

/// Each `runs.csv` column's name and kind: a drawn column's from the manifest's types, or, for
/// a manifest without them, a number unless a value of it in `csv` (read only then) is not.
fn columns(m: &Manifest, csv: &Path) -> Result<Vec<(String, Kind)>, Error> {
    let nd = m.columns.len();
    let drawn: Vec<Kind> = if m.column_types.is_empty() {
        let mut numeric = vec![true; nd];
        for line in rows(csv, m)? {
            let line = line?;
            let f = split_csv(&line);
            for (k, n) in numeric.iter_mut().enumerate() {
                if *n && let Some(s) = f.get(2 + k) {
                    *n = s.is_empty() || s.parse::<f64>().is_ok();
                }
            }
        }
        numeric.into_iter().map(|n| if n { Kind::Number } else { Kind::Text }).collect()
    } else if m.column_types.len() == nd {
        m.column_types
            .iter()
            .map(|t| match t {
                ColumnType::Number => Kind::Number,
                ColumnType::Integer => Kind::Integer,
                ColumnType::Text => Kind::Text,
            })
            .collect()
    } else {
        return Err(Error::Refused(format!(
            "manifest.json: {} column types for {nd} drawn columns",
            m.column_types.len()
        )));
    };
    let mut cols = vec![("index".to_string(), Kind::Count), ("grid_point".to_string(), Kind::Count)];
    cols.extend(m.columns.iter().cloned().zip(drawn));
    cols.extend(METRICS.iter().map(|(n, _)| (n.to_string(), Kind::Number)));
    cols.extend(REQUIREMENTS.iter().map(|n| (format!("req.{n}"), Kind::Flag)));
    cols.extend([
        ("pass".to_string(), Kind::RequiredFlag),
        ("first_failing".to_string(), Kind::Text),
        ("error".to_string(), Kind::Text),
    ]);
    Ok(cols)
}

/// The lines of `path` after its header, which must be `m`'s `runs.csv` header.
fn rows(path: &Path, m: &Manifest) -> Result<impl Iterator<Item = Result<String, Error>>, Error> {
    let f = File::open(path).map_err(|e| Error::io(path, e))?;
    let owned = path.to_path_buf();
    let mut lines = BufReader::new(f).lines().map(move |l| l.map_err(|e| Error::io(&owned, e)));
    let header = lines.next().transpose()?.unwrap_or_default();
    if header != csv_header(&m.columns).trim_end() {
        return Err(Error::Refused(format!("{}: line 1: the header is not this campaign's", path.display())));
    }
    Ok(lines)
}

/// Write `dir/runs.parquet` from the complete `runs.csv` rows in `csv` (the file, or the
/// campaign's `runs.csv.part` before it is renamed), whose columns `m` describes.
pub fn write_runs_parquet(csv: &Path, dir: &Path, m: &Manifest) -> Result<(), Error> {
    let out = dir.join(files::RUNS_PARQUET);
    let cols = columns(m, csv)?;
    let failed = |why: String| Error::Output { what: out.display().to_string(), reason: why };
    let fields = cols
        .iter()
        .map(|(name, kind)| column_type(name, *kind).map(Arc::new))
        .collect::<parquet::errors::Result<Vec<_>>>()
        .map_err(|e| failed(e.to_string()))?;
    let schema = Type::group_type_builder("runs").with_fields(fields).build().map_err(|e| failed(e.to_string()))?;
    // (the row groups are the flushes below: this writer takes no group size of its own)
    let props =
        WriterProperties::builder().set_created_by(format!("hauv-transport {}", env!("CARGO_PKG_VERSION"))).build();
    let tmp = files::temporary_in(dir, &out)?;
    let file = tmp.reopen().map_err(|e| Error::io(&out, e))?;
    let mut writer =
        SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props)).map_err(|e| failed(e.to_string()))?;
    let mut buffers: Vec<Buffer> = cols.iter().map(|(_, k)| Buffer::new(*k)).collect();
    let flush = |buffers: &mut [Buffer], writer: &mut SerializedFileWriter<File>| -> parquet::errors::Result<()> {
        let mut group = writer.next_row_group()?;
        for b in buffers.iter_mut() {
            let Some(mut column) = group.next_column()? else {
                return Err(parquet::errors::ParquetError::General("fewer columns than the schema".into()));
            };
            b.write_to(column.untyped())?;
            column.close()?;
        }
        group.close()?;
        Ok(())
    };
    let mut in_group = 0;
    for (ln, line) in rows(csv, m)?.enumerate() {
        let line = line?;
        let f = split_csv(&line);
        if f.len() != cols.len() {
            return Err(Error::Refused(format!(
                "{}: line {}: {} fields, the header has {}",
                csv.display(),
                ln + 2,
                f.len(),
                cols.len()
            )));
        }
        for ((b, cell), (name, _)) in buffers.iter_mut().zip(&f).zip(&cols) {
            b.push(cell)
                .map_err(|why| Error::Refused(format!("{}: line {}: column `{name}`: {why}", csv.display(), ln + 2)))?;
        }
        in_group += 1;
        if in_group == ROW_GROUP {
            flush(&mut buffers, &mut writer).map_err(|e| failed(e.to_string()))?;
            in_group = 0;
        }
    }
    if in_group > 0 {
        flush(&mut buffers, &mut writer).map_err(|e| failed(e.to_string()))?;
    }
    writer.close().map_err(|e| failed(e.to_string()))?;
    files::persist(tmp, &out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::campaign::manifest::RecordSettingsFile;
    use parquet::basic::Type as Physical;
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;

    /// A manifest of the drawn columns `a` (a number), `b` (a word) and `k` (an integer); with
    /// `typed` false, one written before the types were recorded.
    fn manifest(typed: bool) -> Manifest {
        Manifest {
            format: 1,
            hauv_version: "test".into(),
            campaign: "t".into(),
            campaign_file: "t.toml".into(),
            inputs_sha256: String::new(),
            seed: 1,
            runs_per_point: 1,
            grid_points: 1,
            total_runs: 1,
            shard: None,
            first: 0,
            end: 1,
            columns: ["a", "b", "k"].map(String::from).to_vec(),
            column_types: if typed {
                vec![ColumnType::Number, ColumnType::Text, ColumnType::Integer]
            } else {
                Vec::new()
            },
            sweeps: 0,
            duration: 1.0,
            record: RecordSettingsFile { series_every: 0, series_failures: 0, series_samples: 1, worst: 0 },
        }
    }

    /// A `runs.csv` row: run `i` draws `a` (a number, or nothing), `b` (a word; one that reads as
    /// a number from row 10 on) and `k` (an integer, or nothing); every third run ends in an
    /// error (no metrics, no judgement), the others pass or fail.
    fn row(i: usize) -> String {
        let a = if i % 5 == 4 { String::new() } else { format!("{}", 0.1 * i as f64 + 1e-17) };
        let b = if i >= 10 && i % 7 == 0 { "inf" } else { ["low", "high, with a comma"][i % 2] };
        let k = if i % 4 == 3 { String::new() } else { (i % 6).to_string() };
        let mut cells = vec![i.to_string(), (i % 2).to_string(), a, crate::app::campaign::record::csv_field(b), k];
        let error = i % 3 == 2;
        for k in 0..METRICS.len() {
            cells.push(if error { String::new() } else { format!("{}", (i * 7 + k) as f64 / 3.0) });
        }
        for k in 0..REQUIREMENTS.len() {
            cells.push(if error { String::new() } else { ((i + k) % 2).to_string() });
        }
        let pass = !error && i % 2 == 0;
        cells.push(if pass { "1" } else { "0" }.into());
        cells.push(if error {
            "error".into()
        } else if pass {
            String::new()
        } else {
            REQUIREMENTS[0].into()
        });
        cells.push(if error { "diverged at t = 1 s".into() } else { String::new() });
        cells.join(",") + "\n"
    }

    fn write_csv(dir: &Path, m: &Manifest, rows: impl Iterator<Item = String>) {
        let mut text = csv_header(&m.columns);
        text.extend(rows);
        std::fs::write(dir.join(files::RUNS), text).unwrap();
    }

    fn reader(dir: &Path) -> SerializedFileReader<File> {
        SerializedFileReader::new(File::open(dir.join(files::RUNS_PARQUET)).unwrap()).unwrap()
    }

    /// Each column's (name, physical type, nullable).
    fn schema(r: &SerializedFileReader<File>) -> Vec<(String, Physical, bool)> {
        let d = r.metadata().file_metadata().schema_descr_ptr();
        d.columns().iter().map(|c| (c.name().to_string(), c.physical_type(), c.self_type().is_optional())).collect()
    }

    #[test]
    fn a_table_longer_than_a_row_group_reads_back_cell_for_cell_with_each_column_typed() {
        let t = tempfile::tempdir().unwrap();
        let m = manifest(true);
        let n = ROW_GROUP + 3;
        write_csv(t.path(), &m, (0..n).map(row));
        write_runs_parquet(&t.path().join(files::RUNS), t.path(), &m).unwrap();
        let r = reader(t.path());
        assert_eq!(r.metadata().num_row_groups(), 2, "two row groups");
        assert_eq!(r.metadata().file_metadata().num_rows(), n as i64);
        let mut want = vec![
            ("index".to_string(), Physical::INT64, false),
            ("grid_point".to_string(), Physical::INT64, false),
            ("a".to_string(), Physical::DOUBLE, true),
            ("b".to_string(), Physical::BYTE_ARRAY, true),
            ("k".to_string(), Physical::INT64, true),
        ];
        want.extend(METRICS.iter().map(|(c, _)| (c.to_string(), Physical::DOUBLE, true)));
        want.extend(REQUIREMENTS.iter().map(|c| (format!("req.{c}"), Physical::BOOLEAN, true)));
        want.push(("pass".into(), Physical::BOOLEAN, false));
        want.push(("first_failing".into(), Physical::BYTE_ARRAY, true));
        want.push(("error".into(), Physical::BYTE_ARRAY, true));
        assert_eq!(schema(&r), want);
        for (i, got) in r.get_row_iter(None).unwrap().enumerate() {
            let got = got.unwrap();
            let line = row(i);
            let cells = split_csv(line.trim_end());
            let f: Vec<&Field> = got.get_column_iter().map(|(_, f)| f).collect();
            assert_eq!(f.len(), cells.len());
            for ((field, cell), (name, physical, _)) in f.iter().zip(&cells).zip(&want) {
                let at = format!("row {i}, column {name}: {field:?} against `{cell}`");
                let expect = match physical {
                    _ if cell.is_empty() => Field::Null,
                    Physical::INT64 => Field::Long(cell.parse().unwrap()),
                    // the same f64, bit for bit (`Field`'s equality compares the values)
                    Physical::DOUBLE => Field::Double(cell.parse().unwrap()),
                    Physical::BOOLEAN => Field::Bool(cell == "1"),
                    _ => Field::Str(cell.to_string()),
                };
                assert_eq!(**field, expect, "{at}");
                if let (Field::Double(x), Field::Double(y)) = (*field, &expect) {
                    assert_eq!(x.to_bits(), y.to_bits(), "{at}");
                }
            }
        }
        let mode = std::fs::metadata(t.path().join(files::RUNS_PARQUET)).unwrap().permissions();
        #[cfg(unix)]
        assert_eq!(std::os::unix::fs::PermissionsExt::mode(&mode) & 0o777, 0o644);
        let _ = mode;
    }

    #[test]
    fn without_recorded_types_a_column_is_a_number_unless_a_value_is_not_and_no_rows_is_an_empty_table() {
        let t = tempfile::tempdir().unwrap();
        let m = manifest(false);
        // the word `inf` reads as a number: a column of it alone would be DOUBLE (why the types
        // are recorded); with the other words it is text
        write_csv(t.path(), &m, (0..30).map(row));
        write_runs_parquet(&t.path().join(files::RUNS), t.path(), &m).unwrap();
        let types: Vec<Physical> = schema(&reader(t.path()))[2..5].iter().map(|c| c.1).collect();
        assert_eq!(types, [Physical::DOUBLE, Physical::BYTE_ARRAY, Physical::DOUBLE]);
        // a campaign shard can hold no run: a table with its columns and no row group
        write_csv(t.path(), &manifest(true), std::iter::empty());
        write_runs_parquet(&t.path().join(files::RUNS), t.path(), &manifest(true)).unwrap();
        let r = reader(t.path());
        assert_eq!((r.metadata().num_row_groups(), r.metadata().file_metadata().num_rows()), (0, 0));
        assert_eq!(schema(&r).len(), 5 + METRICS.len() + REQUIREMENTS.len() + 3);
    }

    #[test]
    fn a_bad_cell_a_short_row_or_another_header_is_refused_with_its_line_and_column() {
        let t = tempfile::tempdir().unwrap();
        let m = manifest(true);
        let edit = |i: usize, column: usize, to: &str| {
            // rows 0 and 4 have words that need no quotes: their cells join back with commas
            let line = row(i);
            let mut cells = split_csv(line.trim_end());
            cells[column] = to.into();
            cells.join(",") + "\n"
        };
        let cases = [
            (vec![row(0), edit(4, 6, "abc")], "line 3: column `max_error_y`: `abc` is not a number"),
            (vec![row(0), "1,0,2\n".into()], "line 3: 3 fields"),
            (vec![edit(0, 5 + METRICS.len(), "yes")], "line 2: column `req.connection_intact`: `yes` is not 1 or 0"),
            (vec![edit(0, 4, "2.5")], "line 2: column `k`: `2.5` is not an integer"),
        ];
        let leftovers = |d: &Path| {
            std::fs::read_dir(d)
                .unwrap()
                .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".tmp"))
                .count()
        };
        for (rows, expect) in cases {
            write_csv(t.path(), &m, rows.into_iter());
            let e = write_runs_parquet(&t.path().join(files::RUNS), t.path(), &m).unwrap_err().to_string();
            assert!(e.contains("runs.csv") && e.contains(expect), "{e}");
            assert!(!t.path().join(files::RUNS_PARQUET).exists(), "no table after a refusal");
            assert_eq!(leftovers(t.path()), 0, "no temporary left behind");
        }
        let mut other = manifest(true);
        other.columns.pop();
        other.column_types.pop();
        write_csv(t.path(), &other, std::iter::once(row(0)));
        let e = write_runs_parquet(&t.path().join(files::RUNS), t.path(), &m).unwrap_err().to_string();
        assert!(e.contains("line 1: the header is not this campaign's"), "{e}");
        let mut short = manifest(true);
        short.column_types.pop();
        write_csv(t.path(), &short, std::iter::once(row(0)));
        let e = write_runs_parquet(&t.path().join(files::RUNS), t.path(), &short).unwrap_err().to_string();
        assert!(e.contains("2 column types for 3 drawn columns"), "{e}");
    }
}

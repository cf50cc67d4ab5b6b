//! The recorded time series of a run: rows of `f64` in a [`ColumnLayout`], filled from the typed
//! step records (a [`Recorder`]) and written as CSV.
//!
//! Two recorders: [`TimeSeries`] keeps every row in memory (tests, library users, short runs);
//! [`CsvStream`] writes each row as it is recorded through a buffered writer (so memory does not
//! grow with the run: `hauv run` uses it) and keeps an evenly strided subsample of at most a
//! fixed number of rows in a [`TimeSeries`] for the plots and the report.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::base::error::Error;
use crate::output::columns::{ColumnLayout, detail_need};
use crate::record::{DetailNeed, Recorder, StepRecord};

/// Rows of `f64` in the columns of a [`ColumnLayout`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimeSeries {
    layout: ColumnLayout,
    width: usize,
    data: Vec<f64>,
    row: Vec<f64>,
}

impl TimeSeries {
    /// An empty series in `layout`; `capacity_rows` rows are reserved up front so that recording
    /// does not reallocate.
    pub fn new(layout: ColumnLayout, capacity_rows: usize) -> Self {
        let width = layout.width();
        Self { layout, width, data: Vec::with_capacity(width * capacity_rows), row: vec![0.0; width] }
    }

    /// The layout.
    pub fn layout(&self) -> &ColumnLayout {
        &self.layout
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.width).unwrap_or(0)
    }

    /// `true` when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Append one row of exactly [`Self::width`] values.
    pub fn push(&mut self, row: &[f64]) -> Result<(), Error> {
        if row.len() != self.width {
            return Err(Error::Model(format!("a row of {} values for {} columns", row.len(), self.width)));
        }
        self.data.extend_from_slice(row);
        Ok(())
    }

    /// Column `j` as a new vector (`j` from the layout).
    pub fn column(&self, j: usize) -> Vec<f64> {
        self.data.chunks_exact(self.width.max(1)).map(|r| r[j]).collect()
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.width..(i + 1) * self.width]
    }

    /// CSV text: a header row, then one row per sample (shortest round-trip float formatting).
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(self.data.len() * 12 + 256);
        s.push_str(&csv_header(&self.layout));
        for r in self.data.chunks_exact(self.width.max(1)) {
            csv_line(r, &mut s);
        }
        s
    }
}

/// The CSV header line (with its newline).
fn csv_header(layout: &ColumnLayout) -> String {
    let mut s = layout.names().join(",");
    s.push('\n');
    s
}

/// Append one CSV row and its newline to `s`. Each value is written in the shortest form that
/// reads back to the same `f64`: plain decimals for `1e-5 <= |v| < 1e16` (and 0), scientific
/// notation otherwise (`-9.90159560965031e-18`, not 34 characters of zeros).
fn csv_line(row: &[f64], s: &mut String) {
    for (j, v) in row.iter().enumerate() {
        if j > 0 {
            s.push(',');
        }
        csv_value(*v, s);
    }
    s.push('\n');
}

/// Append one value to `s` in the shortest form that reads back to the same `f64` (see
/// [`csv_line`]).
pub(crate) fn csv_value(v: f64, s: &mut String) {
    let a = v.abs();
    if v == 0.0 || (1e-5..1e16).contains(&a) {
        let _ = write!(s, "{v}");
    } else {
        let _ = write!(s, "{v:e}");
    }
}

/// Fill `row` from `r` and check that every value is finite (the error names the column): what
/// every recorder of this module does with a step (public for recorders outside it, e.g. the
/// Python package's column store).
pub fn fill_checked(layout: &ColumnLayout, r: &StepRecord<'_>, row: &mut [f64]) -> Result<(), Error> {
    layout.fill(r, row)?;
    if let Some(j) = row.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite { what: format!("column `{}` at t = {} s", layout.names()[j], r.t) });
    }
    Ok(())
}

/// Bytes per CSV value assumed by [`csv_size_estimate`]: shortest round-trip formatting of a
/// full-precision value (`-0.012345678901234568` is 21 characters) plus its separator.
pub const CSV_BYTES_PER_VALUE: u64 = 22;

/// The approximate size of a CSV of `rows` rows in `layout`, bytes (an upper-side estimate used
/// to refuse, before a run starts, an output larger than `--max-output`).
pub fn csv_size_estimate(layout: &ColumnLayout, rows: u64) -> u64 {
    let header = csv_header(layout).len() as u64;
    header.saturating_add(rows.saturating_mul((layout.width() as u64).saturating_mul(CSV_BYTES_PER_VALUE)))
}

/// The number of rows a run of `steps` steps (`steps + 1` samples, `t = 0` included) writes when
/// recording every `every`-th sample; the last sample is always written.
pub fn recorded_rows(steps: usize, every: usize) -> usize {
    let every = every.max(1);
    steps / every + 1 + usize::from(steps % every != 0)
}

/// Most rows [`CsvStream`] keeps in memory for the plots and the report.
pub const SAMPLE_ROWS: usize = 20_000;

/// The stride of the plot subsample of a run of `steps` steps: every `sample_stride(steps)`-th
/// step (and the last) is kept, at most about [`SAMPLE_ROWS`] rows.
pub fn sample_stride(steps: usize) -> usize {
    (steps + 1).div_ceil(SAMPLE_ROWS).max(1)
}

/// A [`Recorder`] that writes each recorded row to `out` as CSV (header first) as the run goes,
/// keeping in memory only one row and a strided subsample ([`CsvStream::finish`]).
#[derive(Debug)]
pub struct CsvStream<W: std::io::Write> {
    layout: ColumnLayout,
    row: Vec<f64>,
    line: String,
    out: W,
    dest: PathBuf,
    every: usize,
    last_step: usize,
    rows: usize,
    sample: TimeSeries,
    sample_every: usize,
}

impl<W: std::io::Write> CsvStream<W> {
    /// A stream into `out` (named `dest` in errors) of a run of `steps` steps, writing every
    /// `every`-th step (`>= 1`) and the last; the subsample holds at most about [`SAMPLE_ROWS`]
    /// steps (every k-th step, and the last), independent of `every`.
    pub fn new(layout: ColumnLayout, mut out: W, dest: &Path, steps: usize, every: usize) -> Result<Self, Error> {
        let every = every.max(1);
        out.write_all(csv_header(&layout).as_bytes()).map_err(|e| Error::io(dest, e))?;
        let sample_every = sample_stride(steps);
        let width = layout.width();
        let sample = TimeSeries::new(layout.clone(), (steps + 1).div_ceil(sample_every) + 1);
        Ok(Self {
            layout,
            row: vec![0.0; width],
            line: String::with_capacity(width * 24),
            out,
            dest: dest.to_path_buf(),
            every,
            last_step: steps,
            rows: 0,
            sample,
            sample_every,
        })
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flush the writer; returns the subsample (for the plots and the report) and the writer.
    pub fn finish(mut self) -> Result<(TimeSeries, W), Error> {
        self.out.flush().map_err(|e| Error::io(&self.dest, e))?;
        Ok((self.sample, self.out))
    }
}

impl<W: std::io::Write> Recorder for CsvStream<W> {
    fn detail_need(&self) -> DetailNeed {
        detail_need(&self.layout)
    }

    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        let last = r.step >= self.last_step;
        let write = r.step % self.every == 0 || last;
        // the subsample strides over the steps, not over the written rows: the plots show the
        // run, whatever `--record-every` thins out of the file
        let keep = r.step % self.sample_every == 0 || last;
        if !write && !keep {
            return Ok(());
        }
        fill_checked(&self.layout, r, &mut self.row)?;
        if write {
            self.line.clear();
            csv_line(&self.row, &mut self.line);
            self.out.write_all(self.line.as_bytes()).map_err(|e| Error::io(&self.dest, e))?;
            self.rows += 1;
        }
        if keep {
            self.sample.push(&self.row)?;
        }
        Ok(())
    }
}

impl Recorder for TimeSeries {
    fn detail_need(&self) -> DetailNeed {
        detail_need(&self.layout)
    }

    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        let mut row = std::mem::take(&mut self.row);
        let res = fill_checked(&self.layout, r, &mut row);
        if res.is_ok() {
            self.data.extend_from_slice(&row);
        }
        self.row = row;
        res
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::{Vector6, Vector12};

    #[test]
    fn csv_has_header_and_rows() {
        let mut ts = TimeSeries::new(ColumnLayout::default(), 2);
        let x = Vector12::from_element(0.5);
        let tau = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let r = StepRecord {
            step: 0,
            t: 0.25,
            state: &x,
            tau: &tau,
            thrust: &[],
            saturated: &[],
            control: None,
            detail: None,
            clearance: None,
            water: crate::record::WaterAtO::default(),
            navigation: None,
            measurements: &[],
        };
        ts.record(&r).unwrap();
        let csv = ts.to_csv();
        assert!(
            csv.starts_with(
                "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,X,Y,Z,K,M,N,current_n,current_e,current_d,wave_elevation\n0.25,0.5,"
            ),
            "{csv}"
        );
        assert!(csv.ends_with(",1,2,3,4,5,6,0,0,0,0\n"), "{csv}");
        // tiny and huge values in the shortest form that reads back exactly
        let mut line = String::new();
        csv_line(&[-9.90159560965031e-18, 1e-5, 123.25, 2e16, 0.0, -0.0], &mut line);
        assert_eq!(line, "-9.90159560965031e-18,0.00001,123.25,2e16,0,-0\n");
        for v in line.trim().split(',') {
            assert!(v.parse::<f64>().is_ok(), "{v}");
        }
        assert_eq!(ts.column(ColumnLayout::T), vec![0.25]);
        // a closed-loop layout refuses a record without the controller's values
        let mut cl = TimeSeries::new(ColumnLayout { closed_loop: true, ..Default::default() }, 1);
        assert!(cl.record(&r).is_err());
        // a non-finite value is an error naming its column
        let bad = Vector12::from_element(f64::NAN);
        let e = ts.record(&StepRecord { state: &bad, ..r }).unwrap_err().to_string();
        assert!(e.contains("column `x`"), "{e}");
    }

    fn record_at(step: usize, x: &Vector12, tau: &Vector6) -> StepRecord<'static> {
        // the records borrow; leak two small vectors for the test's lifetime
        let x: &'static Vector12 = Box::leak(Box::new(*x));
        let tau: &'static Vector6 = Box::leak(Box::new(*tau));
        StepRecord {
            step,
            t: step as f64 * 0.5,
            state: x,
            tau,
            thrust: &[],
            saturated: &[],
            control: None,
            detail: None,
            clearance: None,
            water: crate::record::WaterAtO::default(),
            navigation: None,
            measurements: &[],
        }
    }

    #[test]
    fn stream_writes_every_nth_row_and_the_last_and_matches_the_in_memory_csv() {
        let (x, tau) = (Vector12::from_element(0.25), Vector6::from_element(-1.5));
        // every step: byte-identical to TimeSeries::to_csv
        let mut ts = TimeSeries::new(ColumnLayout::default(), 11);
        let mut st = CsvStream::new(ColumnLayout::default(), Vec::new(), Path::new("x.csv"), 10, 1).unwrap();
        for k in 0..=10 {
            ts.record(&record_at(k, &x, &tau)).unwrap();
            st.record(&record_at(k, &x, &tau)).unwrap();
        }
        let (sample, bytes) = st.finish().unwrap();
        assert_eq!(String::from_utf8(bytes).unwrap(), ts.to_csv());
        assert_eq!(sample.len(), 11);
        // thinning the file does not thin the plots' subsample
        let mut st = CsvStream::new(ColumnLayout::default(), Vec::new(), Path::new("x.csv"), 10, 5).unwrap();
        for k in 0..=10 {
            st.record(&record_at(k, &x, &tau)).unwrap();
        }
        assert_eq!(st.rows(), 3);
        assert_eq!(st.finish().unwrap().0.len(), 11);
        // every 3rd of 10 steps: t = 0, 1.5, 3, 4.5 and the last, 5
        let mut st = CsvStream::new(ColumnLayout::default(), Vec::new(), Path::new("x.csv"), 10, 3).unwrap();
        for k in 0..=10 {
            st.record(&record_at(k, &x, &tau)).unwrap();
        }
        assert_eq!(st.rows(), recorded_rows(10, 3));
        let (_, bytes) = st.finish().unwrap();
        let text = String::from_utf8(bytes).unwrap();
        let times: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(times, ["0", "1.5", "3", "4.5", "5"]);
        assert_eq!(recorded_rows(9, 3), 4);
        assert_eq!(recorded_rows(0, 1), 1);
    }

    #[test]
    fn stream_keeps_a_bounded_subsample_with_the_last_row() {
        let (x, tau) = (Vector12::zeros(), Vector6::zeros());
        let steps = 3 * SAMPLE_ROWS + 7;
        let mut st = CsvStream::new(ColumnLayout::default(), std::io::sink(), Path::new("x.csv"), steps, 1).unwrap();
        for k in 0..=steps {
            st.record(&record_at(k, &x, &tau)).unwrap();
        }
        let (sample, _) = st.finish().unwrap();
        assert!(sample.len() <= SAMPLE_ROWS + 1, "{}", sample.len());
        assert!(sample.len() > SAMPLE_ROWS / 2, "{}", sample.len());
        assert_eq!(sample.row(sample.len() - 1)[0], steps as f64 * 0.5);
    }

    #[test]
    fn a_write_error_names_the_destination() {
        #[derive(Debug)]
        struct Full;
        impl std::io::Write for Full {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::Error::from_raw_os_error(28))
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let e = CsvStream::new(ColumnLayout::default(), Full, Path::new("out/timeseries.csv"), 1, 1).err().unwrap();
        assert!(e.to_string().contains("out/timeseries.csv"), "{e}");
    }

    #[test]
    fn a_navigation_layout_appends_estimate_variance_and_nees_and_refuses_a_record_without() {
        let l = ColumnLayout { closed_loop: true, navigation: true, ..Default::default() };
        let names = l.names();
        let w = l.water(0);
        assert_eq!(names.len(), w + 4 + 25);
        assert_eq!(names[w + 4], "x_hat");
        assert_eq!(names[w + 4 + 11], "r_hat");
        assert_eq!(names[w + 4 + 12], "P_x");
        assert_eq!(names[w + 4 + 17], "P_psi");
        assert_eq!(names[w + 4 + 24], "nees");
        assert_eq!(l.schema().columns.len(), names.len());
        assert_eq!(l.schema().columns[w + 4 + 12].unit, "m^2");
        assert_eq!((l.estimate(5), l.variance(0), l.nees()), (Some(w + 9), Some(w + 16), Some(w + 28)));
        assert_eq!(ColumnLayout::default().nees(), None);
        let x = Vector12::from_element(0.5);
        let tau = Vector6::zeros();
        let control = crate::record::ControlRecord::default();
        let nav = crate::record::NavigationRecord {
            estimate: Vector12::from_fn(|i, _| i as f64),
            variance: Vector12::from_fn(|i, _| 0.01 * (i + 1) as f64),
            nees: 11.5,
        };
        let r = StepRecord {
            step: 0,
            t: 0.5,
            state: &x,
            tau: &tau,
            thrust: &[],
            saturated: &[],
            control: Some(&control),
            detail: None,
            clearance: None,
            water: crate::record::WaterAtO::default(),
            navigation: Some(&nav),
            measurements: &[],
        };
        let mut ts = TimeSeries::new(l.clone(), 1);
        ts.record(&r).unwrap();
        assert_eq!(ts.column(l.estimate(11).unwrap()), vec![11.0]);
        assert_eq!(ts.column(l.variance(2).unwrap()), vec![0.03]);
        assert_eq!(ts.column(l.nees().unwrap()), vec![11.5]);
        assert!(
            ts.to_csv().trim_end().ends_with(
                ",0,1,2,3,4,5,6,7,8,9,10,11,0.01,0.02,0.03,0.04,0.05,0.06,0.07,0.08,0.09,0.1,0.11,0.12,11.5"
            )
        );
        let e = ts.record(&StepRecord { navigation: None, ..r }).unwrap_err().to_string();
        assert!(e.contains("navigation estimate") && e.contains("t = 0.5 s"), "{e}");
        // a truth-mode closed-loop layout has no navigation columns
        let truth = ColumnLayout { closed_loop: true, ..Default::default() };
        assert_eq!(truth.width(), w + 4);
        assert!(!truth.names().iter().any(|n| n.ends_with("_hat") || n == "nees"));
    }

    #[test]
    fn size_estimate_is_an_upper_side_bound_for_typical_rows() {
        let l = ColumnLayout::default();
        let mut line = String::new();
        csv_line(&[-0.012345678901234567; 19], &mut line);
        assert!(csv_size_estimate(&l, 1000) >= 1000 * line.len() as u64);
    }
}

//! A column-named time series, recorded row by row and written as CSV.

use std::fmt::Write as _;

/// Rows of `f64` under named columns (first column conventionally `t`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimeSeries {
    names: Vec<String>,
    data: Vec<f64>,
}

impl TimeSeries {
    /// An empty series with these columns; `capacity_rows` rows are reserved up front so that
    /// recording does not reallocate.
    pub fn new(names: Vec<String>, capacity_rows: usize) -> Self {
        let data = Vec::with_capacity(names.len() * capacity_rows);
        Self { names, data }
    }

    /// Column names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.names.len()
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        if self.names.is_empty() { 0 } else { self.data.len() / self.names.len() }
    }

    /// `true` when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Append one row; `row.len()` must equal [`Self::width`] (extra values are ignored, missing
    /// ones are recorded as NaN so that a bug shows in the output instead of shifting columns).
    pub fn push(&mut self, row: &[f64]) {
        let w = self.width();
        for i in 0..w {
            self.data.push(row.get(i).copied().unwrap_or(f64::NAN));
        }
    }

    /// Index of a column.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// A column as a new vector.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.index(name)?;
        Some(self.data.chunks_exact(self.width()).map(|r| r[j]).collect())
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let w = self.width();
        &self.data[i * w..(i + 1) * w]
    }

    /// CSV text: a header row, then one row per sample (shortest round-trip float formatting).
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(self.data.len() * 12 + 256);
        s.push_str(&self.names.join(","));
        s.push('\n');
        for r in self.data.chunks_exact(self.width().max(1)) {
            for (j, v) in r.iter().enumerate() {
                if j > 0 {
                    s.push(',');
                }
                let _ = write!(s, "{v}");
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_header_and_rows() {
        let mut ts = TimeSeries::new(vec!["t".into(), "x".into()], 2);
        ts.push(&[0.0, 1.5]);
        ts.push(&[0.01, -2.0]);
        assert_eq!(ts.to_csv(), "t,x\n0,1.5\n0.01,-2\n");
        assert_eq!(ts.column("x").unwrap(), vec![1.5, -2.0]);
        assert_eq!(ts.len(), 2);
    }
}

//! The column store a run records into for Python: every recorded step's row (filled and checked
//! by the library's `output::timeseries::fill_checked`, exactly as `timeseries.csv` gets it) goes
//! into one column-major buffer sized before the run, so each column is one contiguous `float64`
//! array and the buffer moves into numpy without a copy.
//!
//! Rows arrive one at a time, and writing one straight into the column-major buffer touches one
//! memory page per column (the columns lie `8 rows` bytes apart): for the default run's ~200
//! columns and 4000 rows that is 800 000 page-table walks, a quarter of the run's time. The rows
//! are therefore gathered `CHUNK` at a time in a small row-major block (in cache) and moved into
//! the columns a block at a time, `CHUNK` contiguous values per column.
//!
//! The column-major buffer is reserved, not zeroed: a zeroed 6 MB buffer (which the allocator
//! clears with a `memset` whenever it reuses freed memory, the usual case in a Python process)
//! cost a third of the package's overhead over the Rust run. Every value is written exactly once
//! before the buffer is handed over (see [`ColumnStore::finish`]).

use hauv::base::error::Error;
use hauv::output::ColumnLayout;
use hauv::output::columns::detail_need;
use hauv::output::timeseries::{TimeSeries, fill_checked, recorded_rows, sample_stride};
use hauv::record::{DetailNeed, Recorder, StepRecord};

/// Rows gathered before they move into the columns: 64 rows of ~200 columns are 100 kB, within
/// the L2 cache.
const CHUNK: usize = 64;

/// Side of the square tiles the rows are transposed in (`CHUNK` is a multiple of it).
const TILE: usize = 8;

/// Column-major rows of a run, every `every`-th step and the last (the rows of
/// `hauv run --record-every N`).
#[derive(Debug)]
pub struct ColumnStore {
    layout: ColumnLayout,
    every: usize,
    last_step: usize,
    rows: usize,
    filled: usize,
    /// Up to `CHUNK` rows not yet in `data`, row-major (`chunk[r * width + j]`).
    chunk: Vec<f64>,
    /// Rows in `chunk`.
    chunk_rows: usize,
    /// `data[j * rows + i]`: column `j`, row `i`; reserved (`width * rows`), written through its
    /// spare capacity, its length set once every row is in.
    data: Vec<f64>,
    /// The step of each recorded row.
    steps: Vec<usize>,
}

impl ColumnStore {
    /// A store for a run of `steps` steps in `layout`, recording every `every`-th step (>= 1) and
    /// the last.
    pub fn new(layout: ColumnLayout, steps: usize, every: usize) -> Self {
        let every = every.max(1);
        let rows = recorded_rows(steps, every);
        let width = layout.width();
        Self {
            layout,
            every,
            last_step: steps,
            rows,
            filled: 0,
            chunk: vec![0.0; width * CHUNK],
            chunk_rows: 0,
            data: Vec::with_capacity(width * rows),
            steps: Vec::with_capacity(rows),
        }
    }

    /// Number of rows the store holds (all of them once the run has finished).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Move the rows of `chunk` into their columns, in tiles of `TILE x TILE` values: each tile
    /// is read from `TILE` row pieces and written as `TILE` contiguous column pieces (one bounds
    /// check per piece, not per value); the edges that do not fill a tile value by value.
    fn flush(&mut self) {
        let (width, n, k) = (self.layout.width(), self.rows, self.chunk_rows);
        let first = self.filled - k;
        let chunk = &self.chunk[..k * width];
        let dst = &mut self.data.spare_capacity_mut()[..width * n];
        let (full_rows, full_cols) = (k - k % TILE, width - width % TILE);
        for j0 in (0..full_cols).step_by(TILE) {
            for r0 in (0..full_rows).step_by(TILE) {
                let rows: [&[f64]; TILE] = std::array::from_fn(|r| &chunk[(r0 + r) * width + j0..][..TILE]);
                for c in 0..TILE {
                    let column = &mut dst[(j0 + c) * n + first + r0..][..TILE];
                    for (d, row) in column.iter_mut().zip(&rows) {
                        d.write(row[c]);
                    }
                }
            }
        }
        // the rows past the last full tile (every column), then the columns past it (all rows)
        for r in full_rows..k {
            for j in 0..full_cols {
                dst[j * n + first + r].write(chunk[r * width + j]);
            }
        }
        for j in full_cols..width {
            for r in 0..k {
                dst[j * n + first + r].write(chunk[r * width + j]);
            }
        }
        self.chunk_rows = 0;
    }

    /// The buffer (column-major, `width x rows`) and the step of each row, once every row is in.
    pub fn finish(mut self) -> Result<(ColumnLayout, Vec<f64>, Vec<usize>), Error> {
        self.flush();
        if self.filled != self.rows {
            return Err(Error::Model(format!("the run recorded {} rows of the {} expected", self.filled, self.rows)));
        }
        let len = self.layout.width() * self.rows;
        // SAFETY: `data` has capacity `len` (reserved in `new`, never reallocated). Every row
        // 0..rows was recorded (`filled == rows`, checked above) and moved by a `flush` of its
        // chunk, which writes that row's value in every column `j` at `j * rows + row`: each
        // of the `len` elements is initialised.
        unsafe { self.data.set_len(len) };
        Ok((self.layout, self.data, self.steps))
    }
}

impl Recorder for ColumnStore {
    fn detail_need(&self) -> DetailNeed {
        detail_need(&self.layout)
    }

    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        if r.step % self.every != 0 && r.step < self.last_step {
            return Ok(());
        }
        if self.filled == self.rows {
            return Err(Error::Model(format!("a row at t = {} s beyond the {} expected", r.t, self.rows)));
        }
        let width = self.layout.width();
        let slot = self.chunk_rows * width;
        fill_checked(&self.layout, r, &mut self.chunk[slot..slot + width])?;
        self.chunk_rows += 1;
        self.steps.push(r.step);
        self.filled += 1;
        if self.chunk_rows == CHUNK {
            self.flush();
        }
        Ok(())
    }
}

/// The rows of a recorded run the plots are drawn from, as `hauv run` keeps them: every
/// `sample_stride(steps)`-th step and the last (of the rows recorded).
pub fn plot_sample(
    layout: &ColumnLayout,
    data: &[f64],
    row_steps: &[usize],
    steps: usize,
) -> Result<TimeSeries, Error> {
    let stride = sample_stride(steps);
    let n = row_steps.len();
    let width = layout.width();
    let mut ts = TimeSeries::new(layout.clone(), n.div_ceil(stride) + 1);
    let mut row = vec![0.0; width];
    for (i, &k) in row_steps.iter().enumerate() {
        if k % stride == 0 || k >= steps {
            for (j, v) in row.iter_mut().enumerate() {
                *v = data[j * n + i];
            }
            ts.push(&row)?;
        }
    }
    Ok(ts)
}

//! Output: time series (CSV), summaries (JSON), written atomically.

pub mod files;
pub mod plots;
pub mod report;
pub mod timeseries;

pub use files::{OutputDir, write_atomic};
pub use timeseries::TimeSeries;

//! Analysis: metrics and requirement verdicts of a run.
pub mod metrics;

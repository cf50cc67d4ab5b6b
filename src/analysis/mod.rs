//! Analysis: metrics and requirement verdicts of a run.
pub mod bang_bang;
pub mod feasibility;
pub mod metrics;
pub mod robustness;
pub mod summary;

//! Analysis: metrics measured from typed step records, the paper's requirements, the mission's
//! force demand against the thrusters, the bang-bang bound of a set-point run, and the
//! estimation error and consistency of an EKF run; the statistics of many runs (binomial
//! confidence bounds, rank correlation).
//!
//! Layer: imports `base`, `model`, `guidance`, `propulsion`, `fleet`, `record`; never `sim`
//! (it measures records, it does not run anything).

pub mod bang_bang;
pub mod binomial;
mod connection_peaks;
pub mod feasibility;
pub mod metrics;
pub mod navigation_metrics;
pub mod rank_correlation;
pub mod requirements;

pub use metrics::{AxisSpec, Judging, Metrics, MetricsSpec, RunMetrics, Segment};
pub use navigation_metrics::{NavigationErrorStats, NavigationMetrics};
pub use requirements::Requirements;

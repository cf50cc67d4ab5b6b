//! Campaigns: Monte Carlo studies and grid sweeps of one closed-loop scenario, with every
//! drawn value recorded, statistics with confidence, and shards that merge exactly.
//!
//! ```text
//! CampaignSpec::load(path)              file.rs (serde) -> spec.rs: checks, every key tried on the scenario
//! run_campaign(&spec, &options, progress)
//!   for run i (workers, in index order):  stream.rs (seed, i, dispersion) -> dispersion.rs draws -> overrides
//!                                        + plant / failure / initial-state changes -> scenario -> simulate_run
//!   record.rs rows -> runs.csv.part       series.rs error bins -> envelope, kept series
//!   statistics.rs over runs.csv           campaign.json
//!   runs_parquet.rs runs.csv ->           runs.parquet
//! merge::merge(dirs, out)                 shards -> one directory, identical to the unsharded run
//! ```
//!
//! The library API (for scripts and later front ends): [`CampaignSpec::load`],
//! [`run_campaign`] with [`CampaignOptions`], returning a [`CampaignOutcome`] whose
//! [`CampaignStats`] is `campaign.json`; [`run_one`] gives the typed [`RunRecord`] of any run.

pub mod dispersion;
pub mod distribution;
pub(crate) mod file;
pub mod files;
pub mod manifest;
pub mod merge;
pub mod record;
pub mod runner;
pub mod runs_parquet;
pub mod series;
pub mod shard;
pub mod spec;
pub mod statistics;
pub mod stream;

pub use manifest::Manifest;
pub use merge::merge;
pub use record::{RunMeasures, RunRecord};
pub use runner::{CampaignOptions, CampaignOutcome, Progress, Timing, run_campaign, run_draws, run_one, simulate_run};
pub use shard::Shard;
pub use spec::CampaignSpec;
pub use statistics::CampaignStats;

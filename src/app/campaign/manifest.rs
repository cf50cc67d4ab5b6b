//! `manifest.json`: what a campaign directory holds (which campaign, which inputs, which runs),
//! written before the first run, so that `--resume` continues the same campaign, `merge` joins
//! shards of one campaign only, and `rerun` finds the campaign file again.

use serde::{Deserialize, Serialize};

use crate::app::campaign::distribution::ColumnType;
use crate::app::campaign::shard::Shard;
use crate::app::campaign::spec::{CampaignSpec, RecordSettings};

/// Version of the directory layout.
pub const FORMAT: u32 = 1;

/// The manifest of a campaign directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Layout version ([`FORMAT`]).
    pub format: u32,
    /// The hauv version that wrote it.
    pub hauv_version: String,
    /// The campaign's name.
    pub campaign: String,
    /// The campaign file, as an absolute path (for `rerun`).
    pub campaign_file: String,
    /// SHA-256 over the campaign file, the scenario and the parameter file texts.
    pub inputs_sha256: String,
    /// Seed.
    pub seed: u64,
    /// Monte Carlo runs per grid point.
    pub runs_per_point: u64,
    /// Grid points.
    pub grid_points: u64,
    /// Runs of the whole campaign.
    pub total_runs: u64,
    /// The shard this directory holds (`None`: the whole campaign).
    pub shard: Option<Shard>,
    /// First run index held.
    pub first: u64,
    /// One past the last run index held (an adaptive stop may end earlier: see `campaign.json`).
    pub end: u64,
    /// The drawn columns of `runs.csv` (the first [`Self::sweeps`] are the sweep keys).
    pub columns: Vec<String>,
    /// The type of each of [`Self::columns`] (for `runs.parquet`); empty in a manifest written
    /// before it was recorded, whose table then types a column by its values.
    #[serde(default)]
    pub column_types: Vec<ColumnType>,
    /// Number of sweep axes.
    pub sweeps: usize,
    /// Duration of one run, s (the time axis of the series).
    pub duration: f64,
    /// What is kept besides `runs.csv`.
    pub record: RecordSettingsFile,
}

/// [`RecordSettings`] as stored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RecordSettingsFile {
    /// See [`RecordSettings::series_every`].
    pub series_every: u64,
    /// See [`RecordSettings::series_failures`].
    pub series_failures: u64,
    /// See [`RecordSettings::series_samples`].
    pub series_samples: usize,
    /// See [`RecordSettings::worst`].
    pub worst: usize,
}

impl From<RecordSettings> for RecordSettingsFile {
    fn from(r: RecordSettings) -> Self {
        Self {
            series_every: r.series_every,
            series_failures: r.series_failures,
            series_samples: r.series_samples,
            worst: r.worst,
        }
    }
}

impl Manifest {
    /// The manifest of `spec`'s shard `shard` (or all of it).
    pub fn new(spec: &CampaignSpec, shard: Option<Shard>) -> Self {
        let total = spec.total_runs();
        let (first, end) = shard.map(|s| s.range(total)).unwrap_or((0, total));
        let file = std::fs::canonicalize(&spec.file).unwrap_or_else(|_| spec.file.clone());
        Self {
            format: FORMAT,
            hauv_version: env!("CARGO_PKG_VERSION").to_string(),
            campaign: spec.name.clone(),
            campaign_file: file.display().to_string(),
            inputs_sha256: spec.inputs_sha256.clone(),
            seed: spec.seed,
            runs_per_point: spec.runs,
            grid_points: spec.grid_points(),
            total_runs: total,
            shard,
            first,
            end,
            columns: spec.draw_columns(),
            column_types: spec.draw_column_types(),
            sweeps: spec.sweeps.len(),
            duration: spec.base.duration,
            record: spec.record.into(),
        }
    }

    /// The same campaign (everything but the shard and its range), or what differs.
    pub fn same_campaign(&self, o: &Manifest) -> Result<(), String> {
        let checks = [
            ("format", self.format == o.format),
            ("campaign", self.campaign == o.campaign),
            ("inputs_sha256", self.inputs_sha256 == o.inputs_sha256),
            ("seed", self.seed == o.seed),
            ("runs_per_point", self.runs_per_point == o.runs_per_point),
            ("grid_points", self.grid_points == o.grid_points),
            ("columns", self.columns == o.columns),
            ("record", self.record == o.record),
        ];
        match checks.iter().find(|(_, ok)| !ok) {
            Some((k, _)) => Err(format!("`{k}` differs")),
            None => Ok(()),
        }
    }
}

//! Options shared by several commands.

use std::path::PathBuf;

use crate::base::error::Result;
use crate::scenario::Overrides;

/// `--out`, `--force`, `--strict`, `--quiet`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct OutputArgs {
    /// Output directory (default: a new `results/<scenario>-<n>`, for `hauv design`
    /// `results/<design>-design-<n>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// Exit with status 3 when a requirement fails (`hauv design`: also when no design meets
    /// every margin).
    #[arg(long)]
    pub strict: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `--set KEY=VALUE` (repeatable).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SetArgs {
    /// Override a scenario key (`control.gains.x.kp=12000`, `simulation.dt=0.02`,
    /// `trajectory.waypoints[1].position=[4.0, 0.0, 5.0]`, `allocation.weights."V1.lat"=2`) or,
    /// prefixed with `params.`, a key of the scenario's parameter file
    /// (`params.vehicle_models.minerva.mass=470`). Same key paths as the files; checked like the
    /// files; repeatable, later wins.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl SetArgs {
    /// The parsed overrides.
    pub fn overrides(&self) -> Result<Overrides> {
        Ok(Overrides::parse(&self.set)?)
    }
}

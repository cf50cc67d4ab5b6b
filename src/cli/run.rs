//! `hauv run [SCENARIO] [--out DIR] [--force]`: simulate and write results.

use std::path::PathBuf;

use serde_json::json;

use crate::error::Result;
use crate::output::OutputDir;
use crate::scenario::{self, Control};
use crate::sim::open_loop::run_constant_tau;

/// Arguments of `hauv run`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Examples:\n  hauv run                                   # the built-in paper mission\n  hauv run scenarios/open-loop-surge.toml --out results/surge"
)]
pub struct RunArgs {
    /// Scenario file (default: the built-in paper-trajectory scenario).
    pub scenario: Option<PathBuf>,
    /// Output directory (default: a new `results/<scenario>-<n>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

/// Run `hauv run`.
pub fn execute(args: &RunArgs) -> Result<()> {
    let s = scenario::load_or_default(args.scenario.as_deref())?;
    let dir = OutputDir::choose(args.out.as_deref(), &s.name, args.force)?;
    let steps = s.steps();
    let ts = match &s.control {
        Control::OpenLoop { tau } => run_constant_tau(s.body.model(), &s.initial, tau, &s.current_ned, s.dt, steps)?,
    };
    let last = ts.row(ts.len() - 1);
    let names = ts.names();
    let final_state: serde_json::Map<String, serde_json::Value> =
        names.iter().zip(last.iter()).map(|(n, v)| (n.clone(), json!(v))).collect();
    let model = s.body.model();
    let summary = json!({
        "scenario": s.name,
        "source": s.source.display().to_string(),
        "duration": s.duration,
        "dt": s.dt,
        "steps": steps,
        "mass": model.mass,
        "final": final_state,
    });
    dir.create()?;
    dir.write("timeseries.csv", ts.to_csv().as_bytes())?;
    dir.write("summary.json", serde_json::to_string_pretty(&summary).unwrap_or_default().as_bytes())?;
    eprintln!("wrote {} ({} steps of {} s)", dir.path().display(), steps, s.dt);
    Ok(())
}

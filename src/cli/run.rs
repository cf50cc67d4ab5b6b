//! `hauv run [SCENARIO] [--out DIR] [--force] [--strict] [--quiet] [--allow-infeasible]`.

use std::path::PathBuf;
use std::time::Instant;

use crate::cli::output_args::OutputArgs;
use crate::error::{Error, Result};
use crate::output::OutputDir;
use crate::output::plots::render_all;
use crate::output::report::{ReportInput, render_report};
use crate::scenario;
use crate::sim::run::{RunOptions, run_scenario};

/// Arguments of `hauv run`.
#[derive(Debug, Clone, Default, clap::Args)]
#[command(
    after_help = "Examples:\n  hauv run                                         # the built-in paper mission -> results/paper-trajectory-<n>/\n  hauv run scenarios/improved-trajectory.toml --out results/improved\n  hauv run scenarios/paper-trajectory.toml --strict   # exit status 2 if a requirement fails"
)]
pub struct RunArgs {
    /// Scenario file (default: the built-in paper-trajectory scenario).
    pub scenario: Option<PathBuf>,
    /// Output options.
    #[command(flatten)]
    pub output: OutputArgs,
    /// Simulate a mission that the feasibility check says the thrusters cannot fly.
    #[arg(long)]
    pub allow_infeasible: bool,
    /// Skip the plots and the report (faster; CSV and JSON only).
    #[arg(long)]
    pub no_plots: bool,
}

/// Run `hauv run`. Returns `Ok(false)` when `--strict` is set and a requirement failed.
pub fn execute(args: &RunArgs) -> Result<bool> {
    let start = Instant::now();
    let s = scenario::load_or_default(args.scenario.as_deref())?;
    let dir = OutputDir::choose(args.output.out.as_deref(), &s.name, args.output.force)?;
    let progress = crate::cli::progress::Stages::new(args.output.quiet, 3 + usize::from(!args.no_plots) * 2);
    progress.stage("simulating");
    let outcome = run_scenario(&s, &RunOptions { perturbation: None, allow_infeasible: args.allow_infeasible })?;
    let summary_text = serde_json::to_string_pretty(&outcome.summary).map_err(|e| Error::Refused(e.to_string()))?;
    let figures = match (&outcome.plot_spec, args.no_plots) {
        (Some(spec), false) => {
            progress.stage("plotting");
            render_all(&outcome.series, spec).map_err(|e| Error::Refused(format!("plots: {e}")))?
        }
        _ => Vec::new(),
    };
    progress.stage("writing");
    dir.create()?;
    dir.write("timeseries.csv", outcome.series.to_csv().as_bytes())?;
    dir.write("summary.json", summary_text.as_bytes())?;
    for f in &figures {
        dir.write(&format!("plots/{}.svg", f.name), f.svg.as_bytes())?;
        dir.write(&format!("plots/{}.png", f.name), &f.png)?;
    }
    if !args.no_plots && outcome.plot_spec.is_some() {
        progress.stage("report");
        let params = s.params.records.clone();
        let html = render_report(&ReportInput {
            title: &format!("hauv-transport: {}", s.name),
            scenario_name: &s.name,
            scenario_description: s.description.as_deref().unwrap_or(""),
            scenario_source: &s.source.display().to_string(),
            scenario_text: &s.text,
            summary: &outcome.summary,
            figures: &figures,
            params: &params,
            body: Some(s.body.model()),
        });
        dir.write("report.html", html.as_bytes())?;
    }
    progress.finish();
    if !args.output.quiet {
        eprintln!(
            "wrote {} ({} steps of {} s, {:.2} s wall)",
            dir.path().display(),
            s.steps(),
            s.dt,
            start.elapsed().as_secs_f64()
        );
        if let Some(pass) = outcome.requirements_pass {
            eprintln!("{}", crate::cli::progress::verdict_lines(&outcome.summary, pass));
        }
    }
    Ok(!(args.output.strict && outcome.requirements_pass == Some(false)))
}

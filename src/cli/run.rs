//! `hauv run [SCENARIO] [--set KEY=VALUE]... [--out DIR] [--force] [--strict] [--quiet]
//! [--allow-infeasible] [--no-plots] [--record-every N] [--max-output SIZE]`.
//!
//! Writes `timeseries.csv` (streamed), `timeseries.schema.json`, `summary.json`, the plots and
//! `report.html`; a closed-loop run with `[navigation] mode = "ekf"` also streams every sensor
//! sample to `measurements.csv` (see [`crate::output::measurements`]).

use std::path::PathBuf;
use std::time::Instant;

use crate::app::{RunOptions, run_scenario};
use crate::base::error::{Error, Result};
use crate::cli::output_args::{OutputArgs, SetArgs};
use crate::cli::progress::StepProgress;
use crate::navigation::NavigationMode;
use crate::output::plots::{PlotSpec, render_all};
use crate::output::report::render_run_report;
use crate::output::timeseries::{csv_size_estimate, recorded_rows};
use crate::output::{ColumnLayout, CsvStream, MeasurementsCsv, OutputDir};
use crate::scenario;

/// Default `--max-output`: 4 GB.
pub const DEFAULT_MAX_OUTPUT: u64 = 4_000_000_000;

/// Arguments of `hauv run`.
#[derive(Debug, Clone, Default, clap::Args)]
#[command(
    after_help = "Examples:\n  hauv run                                         # the built-in paper mission -> results/paper-trajectory-<n>/\n  hauv run scenarios/improved-trajectory.toml --out results/improved\n  hauv run scenarios/paper-trajectory.toml --set control.gains.z.kp=30000 --set simulation.dt=0.02\n  hauv run scenarios/paper-trajectory.toml --strict   # exit status 3 if a requirement fails\n  hauv run long.toml --record-every 10 --max-output 500M"
)]
pub struct RunArgs {
    /// Scenario file (default: the built-in paper-trajectory scenario).
    pub scenario: Option<PathBuf>,
    /// Overrides.
    #[command(flatten)]
    pub set: SetArgs,
    /// Output options.
    #[command(flatten)]
    pub output: OutputArgs,
    /// Simulate a mission that the feasibility check says the thrusters cannot fly.
    #[arg(long)]
    pub allow_infeasible: bool,
    /// Skip the plots and the report (faster; CSV and JSON only).
    #[arg(long)]
    pub no_plots: bool,
    /// Write every N-th step to timeseries.csv (and always the last); the metrics and the
    /// requirements still see every step.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub record_every: u64,
    /// Refuse, before it starts, a run whose timeseries.csv would be larger than SIZE (bytes, or
    /// with a suffix k, M, G: 4G, 500M; decimal units).
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    pub max_output: Option<u64>,
}

/// Parse `4G`, `500M`, `12k`, `1000000` (decimal units; a trailing `B` is allowed).
pub fn parse_size(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let t = t.strip_suffix(['B', 'b']).unwrap_or(t);
    let (num, mult) = match t.chars().last() {
        Some('k' | 'K') => (&t[..t.len() - 1], 1e3),
        Some('m' | 'M') => (&t[..t.len() - 1], 1e6),
        Some('g' | 'G') => (&t[..t.len() - 1], 1e9),
        Some('t' | 'T') => (&t[..t.len() - 1], 1e12),
        _ => (t, 1.0),
    };
    let v: f64 = num.trim().parse().map_err(|_| format!("`{text}` is not a size (e.g. 4G, 500M, 1000000)"))?;
    let bytes = v * mult;
    if !bytes.is_finite() || !(1.0..=1e18).contains(&bytes) {
        return Err(format!("`{text}`: a size from 1 byte to 1e18 bytes"));
    }
    Ok(bytes as u64)
}

/// `12.3 GB`-style size for messages.
fn show_size(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.0} kB", (b / 1e3).ceil())
    }
}

/// Run `hauv run`. Returns `Ok(false)` when `--strict` is set and a requirement failed.
pub fn execute(args: &RunArgs) -> Result<bool> {
    let start = Instant::now();
    let s = scenario::load_or_default_with(args.scenario.as_deref(), &args.set.overrides()?)?;
    crate::cli::print_warnings(&s);
    write_run(&s, args, start).map(|(ok, _)| ok)
}

/// Run the checked scenario `s` and write its directory as `hauv run` does (`args.scenario` and
/// `args.set` are not read: `s` is already built). Returns what [`execute`] returns and the
/// summary (for `hauv campaign rerun`, which checks it against the campaign's record).
pub fn write_run(s: &scenario::Scenario, args: &RunArgs, start: Instant) -> Result<(bool, crate::app::RunSummary)> {
    let layout = ColumnLayout::for_scenario(s);
    let every = usize::try_from(args.record_every).unwrap_or(usize::MAX);
    let rows = recorded_rows(s.steps(), every);
    let estimate = csv_size_estimate(&layout, rows as u64);
    let limit = args.max_output.unwrap_or(DEFAULT_MAX_OUTPUT);
    if estimate > limit {
        let need = (estimate as f64 / limit as f64 * every as f64).ceil();
        return Err(Error::Refused(format!(
            "timeseries.csv would be about {} ({rows} rows of {} columns), more than --max-output {}: record fewer rows with --record-every {need:.0}, or raise --max-output",
            show_size(estimate),
            layout.width(),
            show_size(limit)
        )));
    }
    let mut dir = OutputDir::choose(args.output.out.as_deref(), &s.name, args.output.force)?;
    crate::output::files::cleanup_on_signals()?;
    let plots = !args.no_plots;
    let progress = crate::cli::progress::Stages::new(args.output.quiet, 3 + usize::from(plots) * 2);
    progress.stage("simulating");
    let file = dir.create("timeseries.csv")?;
    let shown = file.shown().to_path_buf();
    let mut stream = CsvStream::new(layout, file, &shown, s.steps(), every)?;
    let mut bar = StepProgress::new(args.output.quiet, s.steps());
    let opts = RunOptions { perturbation: None, allow_infeasible: args.allow_infeasible };
    // an EKF run also streams every sensor sample to measurements.csv
    let ekf = s.closed_loop().is_some() && s.navigation.mode == NavigationMode::Ekf;
    let mut measurements = None;
    let mut summary = if ekf {
        let file = dir.create("measurements.csv")?;
        let shown = file.shown().to_path_buf();
        let vehicles = s.fleet().map(|f| f.vehicles.iter().map(|v| v.name.clone()).collect()).unwrap_or_default();
        let mut m = MeasurementsCsv::new(file, &shown, vehicles)?;
        let summary = run_scenario(s, &opts, &mut (&mut bar, (&mut stream, &mut m)))?;
        measurements = Some(m);
        summary
    } else {
        run_scenario(s, &opts, &mut (&mut bar, &mut stream))?
    };
    summary.provenance = summary.provenance.recording_every(every);
    bar.finish();
    let (sample, file) = stream.finish()?;
    file.close()?;
    let measurement_rows = match measurements {
        Some(m) => {
            let rows = m.rows();
            m.finish()?.close()?;
            Some(rows)
        }
        None => None,
    };
    let summary_text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Output { what: "summary.json".into(), reason: e.to_string() })?;
    let figures = if plots {
        progress.stage("plotting");
        render_all(&sample, &PlotSpec::for_scenario(s))
            .map_err(|e| Error::Output { what: "plots".into(), reason: e.to_string() })?
    } else {
        Vec::new()
    };
    progress.stage("writing");
    dir.write("summary.json", summary_text.as_bytes())?;
    let schema = serde_json::to_string_pretty(&ColumnLayout::for_scenario(s).schema())
        .map_err(|e| Error::Output { what: "timeseries.schema.json".into(), reason: e.to_string() })?;
    dir.write("timeseries.schema.json", schema.as_bytes())?;
    for f in &figures {
        dir.write(&format!("plots/{}.svg", f.name), f.svg.as_bytes())?;
        dir.write(&format!("plots/{}.png", f.name), &f.png)?;
    }
    if plots {
        progress.stage("report");
        let html = render_run_report(s, &summary, &figures);
        dir.write("report.html", html.as_bytes())?;
    }
    let written = dir.publish()?;
    progress.finish();
    if !args.output.quiet {
        crate::errln!(
            "wrote {} ({} steps of {} s, {} rows in timeseries.csv, {:.2} s wall)",
            written.display(),
            s.steps(),
            s.dt,
            rows,
            start.elapsed().as_secs_f64()
        );
        if let Some(n) = measurement_rows {
            crate::errln!("measurements.csv: {n} rows (one per measured component)");
        }
        if let Some(cl) = &summary.closed_loop {
            crate::errln!("{}", crate::cli::progress::verdict_lines(&cl.requirements));
        }
    }
    Ok((!(args.output.strict && summary.requirements_pass() == Some(false)), summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_decimal_suffixes_and_refuse_nonsense() {
        assert_eq!(parse_size("4G"), Ok(4_000_000_000));
        assert_eq!(parse_size("500M"), Ok(500_000_000));
        assert_eq!(parse_size("12kB"), Ok(12_000));
        assert_eq!(parse_size("1000"), Ok(1000));
        assert_eq!(parse_size("1.5G"), Ok(1_500_000_000));
        for bad in ["", "G", "-1G", "0", "nanG", "1e30", "4X"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }
}

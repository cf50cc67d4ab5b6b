//! `hauv robustness [SCENARIO] [--random N] [--seed S] [--hydro F] [--mass F] [--out DIR]`.

use std::path::PathBuf;

use crate::app::{StudyConfig, robustness_study};
use crate::base::error::{Error, Result};
use crate::cli::output_args::OutputArgs;
use crate::output::OutputDir;
use crate::scenario;

/// Most random draws of one study (each run's requirements, about 2 kB, are held for the file).
pub const MAX_RANDOM_RUNS: usize = 100_000;

/// Arguments of `hauv robustness`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Example:\n  hauv robustness scenarios/paper-trajectory.toml --random 16 --seed 1 --hydro 0.2 --mass 0.1"
)]
pub struct RobustnessArgs {
    /// Closed-loop scenario file (default: the built-in paper-trajectory scenario).
    pub scenario: Option<PathBuf>,
    /// Overrides.
    #[command(flatten)]
    pub set: crate::cli::output_args::SetArgs,
    /// Random draws besides the 4 corners of the uncertainty box.
    #[arg(long, default_value_t = 8, allow_negative_numbers = true)]
    pub random: usize,
    /// First seed of the random draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Relative half-range of every hydrodynamic coefficient (0.2 = +-20%).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub hydro: f64,
    /// Relative half-range of the payload mass (0.1 = +-10%).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub mass: f64,
    /// Output options (`--out` is the directory for robustness.json; `--strict` exits with
    /// status 3 when a perturbed run fails a requirement).
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Run `hauv robustness`.
pub fn execute(a: &RobustnessArgs) -> Result<bool> {
    for (name, v) in [("--hydro", a.hydro), ("--mass", a.mass)] {
        if !(v.is_finite() && (0.0..1.0).contains(&v)) {
            return Err(Error::Refused(format!("{name} must be in [0, 1), got {v}")));
        }
    }
    if a.random > MAX_RANDOM_RUNS {
        return Err(Error::Refused(format!(
            "--random {}: at most {MAX_RANDOM_RUNS} (every run's requirements are kept for robustness.json)",
            a.random
        )));
    }
    let s = scenario::load_or_default_with(a.scenario.as_deref(), &a.set.overrides()?)?;
    crate::cli::print_warnings(&s);
    if s.closed_loop().is_none() {
        return Err(Error::Refused(format!("scenario `{}` is not closed-loop (control.mode)", s.name)));
    }
    let mut dir = OutputDir::choose(a.output.out.as_deref(), &format!("{}-robustness", s.name), a.output.force)?;
    let cfg = StudyConfig { hydro: a.hydro, mass: a.mass, random: a.random, seed: a.seed };
    let bar = crate::cli::progress::Stages::with_style(
        a.output.quiet,
        (4 + a.random) as u64,
        "{prefix:>10} [{bar:30}] {pos}/{len} runs",
    );
    let result = robustness_study(&s, &cfg, &|| bar.inc())?;
    bar.finish();
    let text = serde_json::to_string_pretty(&result)
        .map_err(|e| Error::Output { what: "robustness.json".into(), reason: e.to_string() })?;
    crate::output::files::cleanup_on_signals()?;
    dir.write("robustness.json", text.as_bytes())?;
    let written = dir.publish()?;
    if !a.output.quiet {
        crate::errln!(
            "{}: {}/{} perturbed runs meet every requirement (hydro +-{:.0}%, payload mass +-{:.0}%); worst band use x {:.0}%, y {:.0}%, z {:.0}%, psi {:.0}%, worst connection utilisation {:.0}%, worst attitude {:.2} deg; wrote {}",
            s.name,
            result.passed,
            result.runs.len(),
            a.hydro * 100.0,
            a.mass * 100.0,
            result.worst_tolerance_use[0] * 100.0,
            result.worst_tolerance_use[1] * 100.0,
            result.worst_tolerance_use[2] * 100.0,
            result.worst_tolerance_use[3] * 100.0,
            result.worst_connection_utilisation * 100.0,
            result.worst_attitude_deg,
            written.join("robustness.json").display()
        );
    }
    Ok(!(a.output.strict && result.passed < result.runs.len()))
}

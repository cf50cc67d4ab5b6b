//! `hauv design DESIGN.toml [--out DIR]`: the smallest fleet (and its arrangement) that carries
//! the design's payload along its mission within every margin, its parameter file and scenario,
//! the verification run and a short campaign. The work is in [`crate::app::design`]; the report
//! in [`crate::output::design_report`].

use std::path::PathBuf;
use std::time::Instant;

use crate::app::design::generate::{PARAMS_NAME, SCENARIO_NAME};
use crate::app::design::verify::{CAMPAIGN_NAME, campaign_text, verify};
use crate::app::design::{load, report, search};
use crate::base::error::{Error, Result};
use crate::base::finite::check_finite;
use crate::cli::output_args::OutputArgs;
use crate::output::files::OutputDir;

/// Arguments of `hauv design`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Examples:\n  hauv design designs/paper-sphere.toml --out results/paper-design\n  hauv run results/paper-design/scenario.toml   # fly the chosen design again\n  hauv campaign results/paper-design/campaign.toml --out results/paper-design-mc"
)]
pub struct DesignArgs {
    /// The design file (TOML: payload, vehicle model, arm, arrangements, mission, environment, margins).
    pub file: PathBuf,
    /// `--out`, `--force`, `--strict` (exit with status 3 when no design meets every margin or
    /// its verification run fails a requirement), `--quiet`.
    #[command(flatten)]
    pub output: OutputArgs,
    /// Skip the plots (the report then has no figures).
    #[arg(long)]
    pub no_plots: bool,
}

/// Run `hauv design`.
pub fn execute(a: &DesignArgs) -> Result<bool> {
    let started = Instant::now();
    let spec = load(&a.file)?;
    let mut dir = OutputDir::choose(a.output.out.as_deref(), &format!("{}-design", spec.name), a.output.force)?;
    crate::output::files::cleanup_on_signals()?;
    let found = search(&spec)?;
    let searched = started.elapsed().as_secs_f64();
    let (verification, campaign) = match &found.chosen {
        Some((_, c)) => {
            let scratch = tempfile::Builder::new()
                .prefix(".hauv-design-")
                .tempdir()
                .map_err(|e| Error::io(std::env::temp_dir(), e))?;
            crate::output::files::register(scratch.path());
            let out = verify(scratch.path(), &spec.name, &c.params, &c.scenario_text, &spec.campaign);
            crate::output::files::unregister(scratch.path());
            let (v, k) = out?;
            (Some(v), k)
        }
        None => (None, None),
    };
    let r = report(&spec, &found, verification, campaign);
    check_finite(&r).map_err(|e| Error::NonFinite { what: format!("design `{}`: design.json: {e}", spec.name) })?;
    let json = serde_json::to_string_pretty(&r)
        .map_err(|e| Error::Refused(format!("design `{}`: design.json: {e}", spec.name)))?;
    dir.write("design.json", json.as_bytes())?;
    if let Some((_, c)) = &found.chosen {
        dir.write(PARAMS_NAME, c.params.as_bytes())?;
        dir.write(SCENARIO_NAME, c.scenario_text.as_bytes())?;
        if spec.campaign.runs > 0 {
            dir.write(CAMPAIGN_NAME, campaign_text(&spec.name, &spec.campaign).as_bytes())?;
        }
        if let Some(k) = &r.campaign {
            dir.write("campaign/campaign.json", &k.campaign_json)?;
            dir.write("campaign/runs.csv", &k.runs_csv)?;
        }
    }
    let figures = if a.no_plots {
        Vec::new()
    } else {
        crate::output::plots::design_figures(&r, (spec.vehicle.hull_center, spec.vehicle.hull_half))
            .map_err(|e| Error::Refused(format!("design `{}`: {e}", spec.name)))?
    };
    for f in &figures {
        dir.write(&format!("plots/{}.svg", f.name), f.svg.as_bytes())?;
        dir.write(&format!("plots/{}.png", f.name), &f.png)?;
    }
    dir.write("report.html", crate::output::design_report::render(&r, &figures, &spec.text).as_bytes())?;
    let written = dir.publish()?;
    if !a.output.quiet {
        for w in &r.why_not_smaller {
            crate::errln!("{w}");
        }
        match &r.chosen {
            Some(c) => crate::errln!(
                "design `{}`: N = {} ({}), {:.0}% of its tightest margin used; {} candidates in {:.2} s",
                spec.name,
                c.n,
                c.arrangement.describe(),
                c.limit_use * 100.0,
                r.candidates.len(),
                searched
            ),
            None => {
                crate::errln!("design `{}`: no fleet of up to {} vehicles meets every margin", spec.name, spec.n_max)
            }
        }
        if let Some(v) = &r.verification {
            crate::errln!(
                "verification run: {}",
                if v.all_met {
                    "every requirement met".to_string()
                } else {
                    let failed: Vec<&str> =
                        v.requirements.verdicts().into_iter().filter(|(_, p)| !p).map(|(n, _)| n).collect();
                    format!("fails {}", failed.join(", "))
                }
            );
        }
        if let Some(k) = &r.campaign {
            let p = &k.all_requirements;
            crate::errln!(
                "campaign: {}/{} runs meet every requirement, P = {:.3} [{:.3}, {:.3}] (95%)",
                p.successes,
                p.trials,
                p.estimate,
                p.lower,
                p.upper
            );
        }
        crate::errln!("wrote {} in {:.2} s", written.display(), started.elapsed().as_secs_f64());
    }
    let ok = r.chosen.is_some() && r.verification.as_ref().is_none_or(|v| v.all_met);
    Ok(!a.output.strict || ok)
}

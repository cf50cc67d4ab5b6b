//! `hauv campaign CAMPAIGN.toml [--out DIR] [--threads N] [--shard K/N] [--resume]`,
//! `hauv campaign merge DIR... [--out DIR]`, `hauv campaign rerun DIR --run I --out RUNDIR`,
//! `hauv campaign report DIR`. The work is in [`crate::app::campaign`]; the report in
//! [`crate::output::campaign_report`].

use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use crate::analysis::binomial::ProportionInterval;
use crate::app::campaign::files;
use crate::app::campaign::record::{RunMeasures, RunRecord, split_csv};
use crate::app::campaign::{CampaignOptions, CampaignSpec, CampaignStats, Manifest, Progress, Shard, run_campaign};
use crate::base::error::{ConfigError, Error, Result};

/// Arguments of `hauv campaign`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_help = "Examples:\n  hauv campaign campaigns/paper-robustness.toml --out results/robust\n  hauv campaign campaigns/paper-robustness.toml --shard 0/4 --out results/robust/shard-0\n  hauv campaign merge results/robust/shard-* --out results/robust/merged\n  hauv campaign rerun results/robust --run 17 --out results/robust-run-17\n  hauv campaign report results/robust\n  hauv campaign campaigns/paper-robustness.toml --out results/robust --resume   # after an interruption"
)]
pub struct CampaignArgs {
    /// `merge`, `rerun` or `report` (without one: run the campaign file).
    #[command(subcommand)]
    pub command: Option<CampaignCommand>,
    /// The campaign file (TOML: scenario, runs, seed, dispersions, families, sweep, record, stop).
    #[arg(required = true)]
    pub file: Option<PathBuf>,
    /// Campaign directory (default: a new `results/<campaign>-campaign-<n>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Run only shard K of N (0 <= K < N): the K-th of N contiguous blocks of runs; join the
    /// shards with `hauv campaign merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Continue the interrupted campaign in `--out`.
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// Exit with status 3 when a run fails a requirement.
    #[arg(long)]
    pub strict: bool,
    /// No progress bar or summary line.
    #[arg(long, short)]
    pub quiet: bool,
    /// Skip report.html.
    #[arg(long)]
    pub no_report: bool,
}

/// The subcommands of `hauv campaign`.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum CampaignCommand {
    /// Join the shard directories of one campaign into one directory (identical to the campaign
    /// run in one process).
    Merge(MergeArgs),
    /// Re-run one run of a campaign with its full time series, plots and report.
    Rerun(RerunArgs),
    /// Write report.html of a campaign directory again.
    Report(ReportArgs),
}

/// Arguments of `hauv campaign merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// The shard directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The merged directory (default: `merged` beside the first shard directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No summary line.
    #[arg(long, short)]
    pub quiet: bool,
    /// Skip report.html.
    #[arg(long)]
    pub no_report: bool,
}

/// Arguments of `hauv campaign rerun`.
#[derive(Debug, Clone, clap::Args)]
pub struct RerunArgs {
    /// The campaign directory.
    pub dir: PathBuf,
    /// The run's index (column `index` of runs.csv).
    #[arg(long)]
    pub run: u64,
    /// Where the run is written (as `hauv run --out`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an existing non-empty `--out`.
    #[arg(long)]
    pub force: bool,
    /// Skip the plots and the report.
    #[arg(long)]
    pub no_plots: bool,
    /// No summary line.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Arguments of `hauv campaign report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// The campaign directory.
    pub dir: PathBuf,
}

/// Run `hauv campaign`.
pub fn execute(a: &CampaignArgs) -> Result<bool> {
    match &a.command {
        Some(CampaignCommand::Merge(m)) => merge(m),
        Some(CampaignCommand::Rerun(r)) => rerun(r),
        Some(CampaignCommand::Report(r)) => report(&r.dir).map(|_| true),
        None => run(a),
    }
}

fn run(a: &CampaignArgs) -> Result<bool> {
    let Some(file) = &a.file else { return Err(Error::Refused("a campaign file is needed".into())) };
    let shard = match &a.shard {
        Some(t) => Some(Shard::parse(t).map_err(|r| ConfigError::new("--shard", "", r))?),
        None => None,
    };
    let spec = CampaignSpec::load(file)?;
    crate::cli::print_warnings(&spec.base);
    let out = match &a.out {
        Some(o) => o.clone(),
        None => free_dir(&format!("{}-campaign", spec.name)),
    };
    let total = match shard {
        Some(s) => {
            let (f, e) = s.range(spec.total_runs());
            e - f
        }
        None => spec.total_runs(),
    };
    let bar = bar(a.quiet, total);
    let mut last = Instant::now();
    let mut on_progress = |p: &Progress| {
        if let Some(b) = &bar {
            b.set_position(p.done);
            if last.elapsed().as_secs_f64() > 0.25 || p.done == p.total {
                last = Instant::now();
                let ci = ProportionInterval::clopper_pearson(p.passed, p.done, 0.95);
                b.set_message(format!(
                    "P(all met) {:.4} [{:.4}, {:.4}], {:.0} runs/s",
                    ci.estimate,
                    ci.lower,
                    ci.upper,
                    p.done_here as f64 / p.elapsed_s.max(1e-9)
                ));
            }
        }
    };
    let opts = CampaignOptions { threads: a.threads, shard, out: out.clone(), resume: a.resume };
    let outcome = run_campaign(&spec, &opts, &mut on_progress)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if !a.no_report {
        report(&outcome.dir)?;
    }
    if !a.quiet {
        crate::errln!("{}", summary_line(&outcome.stats, &outcome.dir));
        if outcome.timing.runs > 0 {
            crate::errln!(
                "{} runs in {:.1} s on {} threads: {:.0} runs/s",
                outcome.timing.runs,
                outcome.timing.elapsed_s,
                outcome.timing.threads,
                outcome.timing.runs_per_second
            );
        }
    }
    Ok(!(a.strict && outcome.stats.passed < outcome.stats.runs))
}

fn bar(quiet: bool, total: u64) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::new(total);
    if let Ok(style) = ProgressStyle::with_template("{prefix:>10} [{bar:30}] {pos}/{len} runs, ETA {eta}, {msg}") {
        b.set_style(style.progress_chars("=> "));
    }
    b.set_prefix("hauv");
    Some(b)
}

/// `results/<name>-<n>`, the first that does not exist.
fn free_dir(name: &str) -> PathBuf {
    (1..)
        .map(|n| PathBuf::from("results").join(format!("{name}-{n}")))
        .find(|p| std::fs::symlink_metadata(p).is_err())
        .unwrap_or_else(|| PathBuf::from("results").join(name))
}

/// One line: the verdict with its interval.
pub fn summary_line(s: &CampaignStats, dir: &Path) -> String {
    let a = &s.all_requirements;
    let mut line = format!(
        "campaign {}: {}/{} runs meet every requirement: P = {:.4}, 95% interval [{:.4}, {:.4}] (Clopper-Pearson)",
        s.campaign, s.passed, s.runs, a.estimate, a.lower, a.upper
    );
    if let Some(r) = s.demonstrated_reliability_95 {
        line.push_str(&format!("; no failure: reliability >= {r:.4} demonstrated at 95% confidence"));
    }
    if s.errors > 0 {
        line.push_str(&format!("; {} runs stopped with an error", s.errors));
    }
    if s.stopped_early {
        line.push_str(&format!("; stopped early after {} of {} runs (interval narrow enough)", s.runs, s.planned_runs));
    }
    if let Some(d) = s.sensitivity.first()
        && let Some(rho) = d.failure
    {
        line.push_str(&format!("; top driver of failure {} (rho {rho:+.2})", d.key));
    }
    line.push_str(&format!("; wrote {}", dir.display()));
    line
}

fn merge(m: &MergeArgs) -> Result<bool> {
    let out = match &m.out {
        Some(o) => o.clone(),
        None => m.dirs[0].parent().map(|p| p.join("merged")).unwrap_or_else(|| PathBuf::from("merged")),
    };
    let (_, stats) = crate::app::campaign::merge(&m.dirs, &out)?;
    if !m.no_report {
        report(&out)?;
    }
    if !m.quiet {
        crate::errln!("merged {} shard directories: {}", m.dirs.len(), summary_line(&stats, &out));
    }
    Ok(true)
}

fn rerun(r: &RerunArgs) -> Result<bool> {
    let start = Instant::now();
    let manifest: Manifest = files::read_json(&r.dir.join(files::MANIFEST))?;
    let spec = CampaignSpec::load(Path::new(&manifest.campaign_file))?;
    if spec.inputs_sha256 != manifest.inputs_sha256 {
        return Err(Error::Refused(format!(
            "{}: the campaign file or its scenario changed since {} was run (inputs SHA-256 differs)",
            manifest.campaign_file,
            r.dir.display()
        )));
    }
    if !(manifest.first..manifest.end).contains(&r.run) {
        return Err(Error::Refused(format!(
            "--run {}: {} holds runs {} to {}",
            r.run,
            r.dir.display(),
            manifest.first,
            manifest.end.saturating_sub(1)
        )));
    }
    let row = find_row(&r.dir, r.run)?;
    let (draws, s) = crate::app::campaign::run_draws(&spec, r.run)?;
    let args = crate::cli::run::RunArgs {
        scenario: None,
        set: Default::default(),
        output: crate::cli::output_args::OutputArgs {
            out: r.out.clone(),
            force: r.force,
            strict: false,
            quiet: r.quiet,
        },
        allow_infeasible: true,
        no_plots: r.no_plots,
        record_every: 1,
        max_output: None,
    };
    let (_, summary) = crate::cli::run::write_run(&s, &args, start)?;
    let cl =
        summary.closed_loop.as_ref().ok_or_else(|| Error::Refused("the rerun gave no closed-loop result".into()))?;
    let again = RunRecord {
        index: r.run,
        grid_point: spec.run_index(r.run).grid_point,
        draws,
        outcome: Ok(RunMeasures::new(&cl.metrics, &cl.requirements)),
    };
    let mine_row = again.csv_row();
    let mine = split_csv(mine_row.trim_end());
    let header_row = crate::app::campaign::record::csv_header(&manifest.columns);
    let header = split_csv(header_row.trim_end());
    let field = |f: &[std::borrow::Cow<'_, str>], k: usize| f.get(k).map(|c| c.to_string());
    if let Some(k) = (0..mine.len()).find(|&k| field(&mine, k) != row.get(k).cloned()) {
        return Err(Error::Refused(format!(
            "the rerun of run {} differs from its runs.csv row in `{}`: {} here, {} in the campaign",
            r.run,
            header.get(k).map(|c| &**c).unwrap_or("?"),
            mine.get(k).map(|c| &**c).unwrap_or(""),
            row.get(k).map(String::as_str).unwrap_or("")
        )));
    }
    if !r.quiet {
        crate::errln!("run {}: every drawn value, metric and verdict identical to its row in runs.csv", r.run);
    }
    Ok(true)
}

/// The fields of run `index`'s row in `dir/runs.csv`.
fn find_row(dir: &Path, index: u64) -> Result<Vec<String>> {
    use std::io::BufRead as _;
    let path = dir.join(files::RUNS);
    let f = std::fs::File::open(&path).map_err(|e| Error::io(&path, e))?;
    let want = format!("{index},");
    for line in std::io::BufReader::new(f).lines().skip(1) {
        let line = line.map_err(|e| Error::io(&path, e))?;
        if line.starts_with(&want) {
            return Ok(split_csv(&line).into_iter().map(std::borrow::Cow::into_owned).collect());
        }
    }
    Err(Error::Refused(format!("{}: no row of run {index}", path.display())))
}

fn report(dir: &Path) -> Result<()> {
    let manifest: Manifest = files::read_json(&dir.join(files::MANIFEST))?;
    let stats = crate::app::campaign::statistics::campaign_statistics(dir, &manifest)?;
    let html = crate::output::campaign_report::render(dir, &manifest, &stats)?;
    files::write_atomic(&dir.join("report.html"), html.as_bytes())
}

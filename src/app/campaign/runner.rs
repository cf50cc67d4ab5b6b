//! Running a campaign: the runs of a shard (or all of them) on `threads` worker threads, each
//! run's record written to `runs.csv.part` as soon as every run before it is written.
//!
//! **Order and memory.** Workers take run indices in order, but no worker takes an index more
//! than `4 x threads` beyond the last row written; finished runs wait in a reorder buffer
//! until their turn. The rows are therefore in index order whatever the thread count, and the
//! memory holds at most `4 x threads` records (each a few kB with its error bins), never
//! `O(runs)`.
//!
//! **Interruption and `--resume`.** Each row is appended with a single `write`, so an
//! interrupted campaign (SIGINT, SIGTERM, a Slurm time limit) leaves whole rows. About once a
//! second `checkpoint.json` records how many rows (and bytes of `runs.csv.part` and
//! `series.csv.part`) are complete together with the error envelope and the counters;
//! `--resume` cuts both files back to the checkpoint (dropping any row written after it, and a
//! partial one after a SIGKILL) and continues from there. Because every run depends only on
//! `(seed, index)`, the resumed campaign is byte-identical to an uninterrupted one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Condvar, Mutex};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::analysis::binomial::ProportionInterval;
use crate::analysis::{Requirements, RunMetrics};
use crate::app::campaign::distribution::DrawValue;
use crate::app::campaign::files::{self, RowFile};
use crate::app::campaign::manifest::Manifest;
use crate::app::campaign::record::{RunMeasures, RunRecord, csv_header};
use crate::app::campaign::series::{Envelope, RunBins, SERIES_HEADER, series_rows};
use crate::app::campaign::shard::Shard;
use crate::app::campaign::spec::{CampaignSpec, RunIndex};
use crate::app::campaign::statistics::{CampaignStats, campaign_statistics};
use crate::app::run::{clock, closed_loop_driver, metrics_spec, plant};
use crate::base::error::{Error, Result};
use crate::scenario::Scenario;
use crate::sim::simulate;

/// How to run a campaign.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignOptions {
    /// Worker threads (0: one per available core).
    pub threads: usize,
    /// Only this shard of the runs (`None`: all).
    pub shard: Option<Shard>,
    /// The campaign directory.
    pub out: PathBuf,
    /// Continue an interrupted campaign in `out`.
    pub resume: bool,
}

/// Where a running campaign stands (for a progress bar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Runs written, the resumed ones included.
    pub done: u64,
    /// Runs of this shard.
    pub total: u64,
    /// Runs meeting every requirement.
    pub passed: u64,
    /// Runs done by this process so far.
    pub done_here: u64,
    /// Seconds since this process started the runs.
    pub elapsed_s: f64,
}

/// Wall time of a campaign (`timing.json`; not a result: it differs between identical runs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Runs done by this process (not the resumed ones).
    pub runs: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall time, s.
    pub elapsed_s: f64,
    /// Runs per second of wall time.
    pub runs_per_second: f64,
}

/// What a campaign produced.
#[derive(Debug, Clone)]
pub struct CampaignOutcome {
    /// The campaign directory.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
    /// The statistics (`campaign.json`).
    pub stats: CampaignStats,
    /// Wall time of this process's part.
    pub timing: Timing,
}

/// `checkpoint.json`: how far the rows are complete.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Checkpoint {
    rows: u64,
    runs_bytes: u64,
    series_bytes: u64,
    passed: u64,
    failures_kept: u64,
    stopped: bool,
    envelope: Envelope,
}

/// Simulate one closed-loop scenario with the streaming metrics only (no time series, no
/// pre-run feasibility check, no failure-impact rerun): what a campaign run measures. The
/// metrics are those `app::run_scenario` gives for the same scenario (same plant, driver and
/// `RunMetrics`), which `hauv campaign rerun` checks.
pub fn simulate_run(s: &Scenario, bins: usize) -> Result<(RunMeasures, RunBins)> {
    let cfg = s.closed_loop().ok_or_else(|| Error::Refused(format!("scenario `{}` is not closed-loop", s.name)))?;
    let fleet = s.fleet().ok_or_else(|| Error::Refused(format!("scenario `{}` has no thrusters", s.name)))?;
    let p = plant(s, None)?;
    let spec = metrics_spec(s, cfg, fleet);
    let band = std::array::from_fn(|i| spec.axes[i].tolerance(cfg.tolerance));
    let mut metrics = RunMetrics::new(spec);
    let mut d = closed_loop_driver(s, cfg, fleet, &p, band, true)?;
    let mut b = RunBins::new(bins, s.steps());
    simulate(&p, Some(fleet), clock(s), &s.initial, &mut d, &mut (&mut metrics, &mut b))
        .map_err(|e| e.in_scenario(&s.name))?;
    let m = metrics.finish()?;
    let r = Requirements::judge(&m, metrics.spec());
    Ok((RunMeasures::new(&m, &r), b))
}

/// The sweep values of `at`'s grid point followed by every draw, in `draw_columns` order.
fn flat_draws(spec: &CampaignSpec, at: RunIndex, draws: &[Vec<DrawValue>]) -> Vec<DrawValue> {
    let mut flat: Vec<DrawValue> = spec
        .sweeps
        .iter()
        .zip(spec.grid_values(at.grid_point))
        .map(|(s, v)| DrawValue::Choice { index: s.values.iter().position(|x| x == v).unwrap_or(0), value: v.clone() })
        .collect();
    flat.extend(draws.iter().flatten().cloned());
    // a run whose draw failed still fills every column
    flat.resize(spec.draw_column_count(), DrawValue::Missing);
    flat
}

/// Every drawn value of run `index` in `draw_columns` order, and its scenario (what
/// `hauv campaign rerun` runs).
pub fn run_draws(spec: &CampaignSpec, index: u64) -> Result<(Vec<DrawValue>, Scenario)> {
    let at = spec.run_index(index);
    let draws = spec.draws(at.mc).map_err(Error::Refused)?;
    let s = spec.scenario_for(at, &draws)?;
    Ok((flat_draws(spec, at, &draws), s))
}

/// Run `index` of `spec`: its record and its error bins. An error (a scenario a draw makes
/// invalid, a diverging run, even a panic) is a failed run, not the end of the campaign.
pub fn run_one(spec: &CampaignSpec, index: u64) -> (RunRecord, Option<RunBins>) {
    let at = spec.run_index(index);
    let bins = spec.record.series_samples;
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let draws = match spec.draws(at.mc) {
            Ok(d) => d,
            Err(e) => return (flat_draws(spec, at, &[]), Err(Error::Refused(e))),
        };
        let flat = flat_draws(spec, at, &draws);
        let outcome = spec.scenario_for(at, &draws).and_then(|s| simulate_run(&s, bins));
        (flat, outcome)
    }));
    let (draws, outcome) = match result {
        Ok(x) => x,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            (flat_draws(spec, at, &[]), Err(Error::Refused(format!("internal error (panic) in run {index}: {what}"))))
        }
    };
    match outcome {
        Ok((m, b)) => (RunRecord { index, grid_point: at.grid_point, draws, outcome: Ok(m) }, Some(b)),
        Err(e) => {
            let msg = e.to_string().split_whitespace().collect::<Vec<_>>().join(" ");
            (RunRecord { index, grid_point: at.grid_point, draws, outcome: Err(msg) }, None)
        }
    }
}

/// Work handed out to the workers.
struct Dispatch {
    next: u64,
    written: u64,
    end: u64,
    stop: bool,
}

/// Run `spec` (or one shard of it) into `opts.out`; `progress` is called after every row.
pub fn run_campaign(
    spec: &CampaignSpec,
    opts: &CampaignOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<CampaignOutcome> {
    let dir = opts.out.clone();
    let manifest = Manifest::new(spec, opts.shard);
    if spec.stop.is_some() && opts.shard.is_some() {
        return Err(Error::Refused(format!(
            "{}: [stop] (an adaptive stop) needs the whole campaign in one process, not --shard",
            spec.file.display()
        )));
    }
    let runs_path = dir.join(files::RUNS);
    let part_path = dir.join(files::RUNS_PART);
    let series_part = dir.join(files::SERIES_PART);
    let check_path = dir.join(files::CHECKPOINT);
    let (mut runs, mut series, mut cp) = if opts.resume {
        let old: Manifest = files::read_json(&dir.join(files::MANIFEST))
            .map_err(|e| Error::Refused(format!("--resume: {} holds no campaign to resume ({e})", dir.display())))?;
        manifest.same_campaign(&old).map_err(|why| {
            Error::Refused(format!(
                "--resume: {} holds another campaign ({why}: the campaign file or its inputs changed)",
                dir.display()
            ))
        })?;
        if (old.shard, old.first, old.end) != (manifest.shard, manifest.first, manifest.end) {
            return Err(Error::Refused(format!(
                "--resume: {} holds shard {} (runs {}..{}), not {}",
                dir.display(),
                old.shard.map(|s| s.to_string()).unwrap_or_else(|| "all".into()),
                old.first,
                old.end,
                manifest.shard.map(|s| s.to_string()).unwrap_or_else(|| "all".into())
            )));
        }
        if runs_path.exists() {
            // already complete: the statistics again, and the typed table if it is missing (a
            // directory of an earlier version)
            if !dir.join(files::RUNS_PARQUET).exists() {
                crate::app::campaign::runs_parquet::write_runs_parquet(&runs_path, &dir, &manifest)?;
            }
            let stats = campaign_statistics(&dir, &manifest)?;
            files::write_json(&dir.join(files::CAMPAIGN_JSON), &stats)?;
            let timing = Timing { runs: 0, threads: 0, elapsed_s: 0.0, runs_per_second: 0.0 };
            return Ok(CampaignOutcome { dir, manifest, stats, timing });
        }
        let cp: Checkpoint = files::read_json(&check_path)?;
        (RowFile::resume(&part_path, cp.runs_bytes)?, RowFile::resume(&series_part, cp.series_bytes)?, cp)
    } else {
        prepare_dir(&dir)?;
        files::write_json(&dir.join(files::MANIFEST), &manifest)?;
        let runs = RowFile::create(&part_path, &csv_header(&manifest.columns))?;
        let series = RowFile::create(&series_part, SERIES_HEADER)?;
        let cp = Checkpoint {
            rows: 0,
            runs_bytes: runs.bytes(),
            series_bytes: series.bytes(),
            passed: 0,
            failures_kept: 0,
            stopped: false,
            envelope: Envelope::default(),
        };
        files::write_json(&check_path, &cp)?;
        (runs, series, cp)
    };
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    } else {
        opts.threads
    };
    let start = Instant::now();
    let (first, end) = (manifest.first, manifest.end);
    let total = end - first;
    let done_before = cp.rows;
    let window = 4 * threads as u64;
    let dispatch = Mutex::new(Dispatch {
        next: first + cp.rows,
        written: first + cp.rows,
        end: if cp.stopped { first + cp.rows } else { end },
        stop: false,
    });
    let turn = Condvar::new();
    let lock = || dispatch.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let (tx, rx) = std::sync::mpsc::channel::<(RunRecord, Option<RunBins>)>();
    let duration = spec.base.duration;
    let record = spec.record;
    let mut last_checkpoint = Instant::now();
    let written: Result<()> = std::thread::scope(|scope| {
        for _ in 0..threads {
            let tx = tx.clone();
            let (dispatch, turn) = (&dispatch, &turn);
            scope.spawn(move || {
                loop {
                    let index = {
                        let mut d = dispatch.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                        loop {
                            if d.stop || d.next >= d.end {
                                return;
                            }
                            if d.next < d.written + window {
                                d.next += 1;
                                break d.next - 1;
                            }
                            d = turn.wait(d).unwrap_or_else(std::sync::PoisonError::into_inner);
                        }
                    };
                    if tx.send(run_one(spec, index)).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);
        let mut pending: BTreeMap<u64, (RunRecord, Option<RunBins>)> = BTreeMap::new();
        let mut next = first + cp.rows;
        let stop_all = |e: Option<Error>| -> Result<()> {
            let mut d = lock();
            d.stop = true;
            turn.notify_all();
            e.map_or(Ok(()), Err)
        };
        let mut result = Ok(());
        'receive: for (rec, bins) in rx.iter() {
            pending.insert(rec.index, (rec, bins));
            while let Some((rec, bins)) = pending.remove(&next) {
                let step = (|| -> Result<bool> {
                    runs.append(&rec.csv_row())?;
                    let pass = rec.pass();
                    if let Some(b) = &bins {
                        cp.envelope.add(b);
                        let every = record.series_every > 0 && rec.index % record.series_every == 0;
                        let failure = !pass && cp.failures_kept < record.series_failures;
                        if every || failure {
                            series.append(&series_rows(rec.index, b, duration))?;
                            if failure && !every {
                                cp.failures_kept += 1;
                            }
                        }
                    }
                    cp.rows += 1;
                    cp.passed += u64::from(pass);
                    cp.runs_bytes = runs.bytes();
                    cp.series_bytes = series.bytes();
                    let stop = spec.stop.is_some_and(|r| {
                        cp.rows >= r.min_runs
                            && cp.rows % r.every == 0
                            && ProportionInterval::clopper_pearson(cp.passed, cp.rows, 0.95).width() < r.width
                    });
                    if stop || last_checkpoint.elapsed().as_secs_f64() > 1.0 {
                        cp.stopped = stop;
                        runs.sync()?;
                        series.sync()?;
                        files::write_json(&check_path, &cp)?;
                        last_checkpoint = Instant::now();
                    }
                    Ok(stop)
                })();
                next += 1;
                {
                    let mut d = lock();
                    d.written = next;
                    turn.notify_all();
                }
                progress(&Progress {
                    done: cp.rows,
                    total,
                    passed: cp.passed,
                    done_here: cp.rows - done_before,
                    elapsed_s: start.elapsed().as_secs_f64(),
                });
                match step {
                    Ok(false) => {}
                    Ok(true) => {
                        result = stop_all(None);
                        break 'receive;
                    }
                    Err(e) => {
                        result = stop_all(Some(e));
                        break 'receive;
                    }
                }
            }
        }
        result
    });
    written?;
    let elapsed = start.elapsed().as_secs_f64();
    runs.sync()?;
    series.sync()?;
    files::write_json(&check_path, &cp)?;
    if !cp.stopped && cp.rows < total {
        return Err(Error::Refused(format!("{}: only {} of {total} runs were written", dir.display(), cp.rows)));
    }
    // the typed table before the renames: if it cannot be written, the checkpoint stays and
    // `--resume` writes it again
    crate::app::campaign::runs_parquet::write_runs_parquet(&part_path, &dir, &manifest)?;
    files::write_atomic(&dir.join(files::ENVELOPE), cp.envelope.csv(duration).as_bytes())?;
    std::fs::rename(&series_part, dir.join(files::SERIES)).map_err(|e| Error::io(&series_part, e))?;
    std::fs::rename(&part_path, &runs_path).map_err(|e| Error::io(&part_path, e))?;
    let _ = std::fs::remove_file(&check_path);
    let stats = campaign_statistics(&dir, &manifest)?;
    files::write_json(&dir.join(files::CAMPAIGN_JSON), &stats)?;
    let here = cp.rows - done_before;
    let timing = Timing {
        runs: here,
        threads,
        elapsed_s: elapsed,
        runs_per_second: if elapsed > 0.0 { here as f64 / elapsed } else { 0.0 },
    };
    files::write_json(&dir.join(files::TIMING), &timing)?;
    Ok(CampaignOutcome { dir, manifest, stats, timing })
}

/// Create the campaign directory, or accept an existing empty one; anything else is refused
/// (a campaign never writes over other results; `--resume` continues one).
pub(crate) fn prepare_dir(dir: &Path) -> Result<()> {
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => Err(Error::Refused(format!(
            "{}: a symlink (a campaign directory is never written through a link)",
            dir.display()
        ))),
        Ok(m) if !m.is_dir() => Err(Error::Refused(format!("{}: exists and is not a directory", dir.display()))),
        Ok(_) => {
            let mut entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
            if entries.next().is_some() {
                Err(Error::Refused(format!(
                    "{}: not empty (continue an interrupted campaign with --resume, or choose another --out)",
                    dir.display()
                )))
            } else {
                Ok(())
            }
        }
        Err(_) => std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e)),
    }
}

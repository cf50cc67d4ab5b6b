//! `campaign.json`: the statistics of a complete `runs.csv`, computed in one pass over the file
//! after the runs (the runner itself holds no per-run data).
//!
//! - **P(all requirements met)** and each requirement's probability with the two-sided 95%
//!   Clopper-Pearson interval ([`crate::analysis::binomial`]); a run that stopped with an error
//!   counts as a failure of every requirement it could not be judged on (of `all`).
//! - With no failure in `n` runs, the **demonstrated reliability** at 95% confidence by the
//!   success-run theorem, `R = 0.05^(1/n)` (0 failures in 299 runs: `R = 0.990`).
//! - Per metric: count, mean, standard deviation (`n - 1`), min, the 50/95/99% quantiles
//!   (nearest rank: the `ceil(p n)`-th smallest value) and max.
//! - The **worst runs** by `limit_use` (runs with an error first), with every drawn value.
//! - **Sensitivity**: Spearman's rank correlation of each drawn value with each metric (over
//!   the runs without error) and with failure (1 failed, 0 passed; over every run), drivers
//!   sorted by `|rho|` with failure, then with `limit_use`.
//!
//! Memory: the drawn and metric columns as `f64` (8 bytes x runs x columns: 80 MB for 10^5 runs
//! of 100 columns), the file read line by line.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::analysis::binomial::{ProportionInterval, success_run_reliability};
use crate::analysis::rank_correlation::{pearson, ranks};
use crate::app::campaign::files;
use crate::app::campaign::manifest::Manifest;
use crate::app::campaign::record::{LIMIT_USE, METRICS, REQUIREMENTS, split_csv};
use crate::base::error::{Error, Result};

/// Confidence of every interval.
pub const CONFIDENCE: f64 = 0.95;

/// One requirement over the campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RequirementStats {
    /// The requirement.
    pub name: String,
    /// Runs in which it was judged (or failed with an error).
    pub runs: u64,
    /// Runs meeting it.
    pub met: u64,
    /// P(met) with its interval.
    pub probability: ProportionInterval,
}

/// One metric over the campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricStats {
    /// Column name.
    pub name: String,
    /// Meaning and unit.
    pub meaning: String,
    /// Runs with a value.
    pub n: u64,
    /// Mean.
    pub mean: Option<f64>,
    /// Standard deviation (n - 1).
    pub std: Option<f64>,
    /// Smallest.
    pub min: Option<f64>,
    /// Median (nearest rank).
    pub p50: Option<f64>,
    /// 95% quantile.
    pub p95: Option<f64>,
    /// 99% quantile.
    pub p99: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
}

/// One of the worst runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstRun {
    /// Run index (for `hauv campaign rerun DIR --run I`).
    pub index: u64,
    /// Grid point.
    pub grid_point: u64,
    /// Its `limit_use` (null for a run with an error).
    pub limit_use: Option<f64>,
    /// Its first failed requirement (`error` for an error, null for a pass).
    pub first_failing: Option<String>,
    /// The error message, if any.
    pub error: Option<String>,
    /// Every drawn value, by column.
    pub draws: BTreeMap<String, String>,
}

/// The rank correlations of one drawn value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Driver {
    /// The drawn column.
    pub key: String,
    /// Spearman's rho with failure (1 failed, 0 passed); null when no run failed or the value
    /// is constant.
    pub failure: Option<f64>,
    /// Spearman's rho with every metric (null when constant).
    pub metrics: BTreeMap<String, Option<f64>>,
    /// The metric with the largest |rho|.
    pub strongest_metric: Option<String>,
    /// Its rho.
    pub strongest_rho: Option<f64>,
}

/// One grid point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridPointStats {
    /// Grid point.
    pub grid_point: u64,
    /// Its sweep values, by key.
    pub values: BTreeMap<String, String>,
    /// P(all requirements met) at this point.
    pub all_requirements: ProportionInterval,
}

/// `campaign.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignStats {
    /// The campaign's name.
    pub campaign: String,
    /// SHA-256 of its inputs.
    pub inputs_sha256: String,
    /// Runs in `runs.csv`.
    pub runs: u64,
    /// Runs the directory was planned for (more than `runs` after an adaptive stop).
    pub planned_runs: u64,
    /// Whether the adaptive stop ended the campaign early.
    pub stopped_early: bool,
    /// Runs meeting every requirement.
    pub passed: u64,
    /// Runs that stopped with an error.
    pub errors: u64,
    /// P(all requirements met), two-sided 95% Clopper-Pearson interval, and the one-sided 95%
    /// lower bound.
    pub all_requirements: ProportionInterval,
    /// One-sided 95% upper bound on P(failure) (`1 - all_requirements.one_sided_lower`).
    pub failure_upper_bound_95: f64,
    /// With no failure: the reliability demonstrated at 95% confidence, `0.05^(1/n)`.
    pub demonstrated_reliability_95: Option<f64>,
    /// Per requirement.
    pub requirements: Vec<RequirementStats>,
    /// How many runs each requirement was the first to fail (and `error`).
    pub first_failing: BTreeMap<String, u64>,
    /// Per metric.
    pub metrics: Vec<MetricStats>,
    /// The worst runs by `limit_use`.
    pub worst_runs: Vec<WorstRun>,
    /// The drawn values by their rank correlation with failure, then with `limit_use`.
    pub sensitivity: Vec<Driver>,
    /// Per grid point (sweeps only).
    pub grid: Vec<GridPointStats>,
}

/// The statistics of `dir/runs.csv` described by `m`.
pub fn campaign_statistics(dir: &Path, m: &Manifest) -> Result<CampaignStats> {
    use std::io::BufRead as _;
    let path = dir.join(files::RUNS);
    let f = std::fs::File::open(&path).map_err(|e| Error::io(&path, e))?;
    let lines = std::io::BufReader::new(f).lines().map(|l| l.map_err(|e| Error::io(&path, e)));
    statistics_of(&path, lines, m)
}

fn nearest_rank(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let k = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    Some(sorted[k - 1])
}

/// The statistics of the lines of a `runs.csv` (read one at a time; `path` names it in errors).
pub fn statistics_of(path: &Path, lines: impl Iterator<Item = Result<String>>, m: &Manifest) -> Result<CampaignStats> {
    let bad = |line: usize, why: String| Error::Refused(format!("{}: line {line}: {why}", path.display()));
    let mut lines = lines;
    let header_line = lines.next().transpose()?.unwrap_or_default();
    let header = split_csv(&header_line);
    let want_line = crate::app::campaign::record::csv_header(&m.columns);
    let want = split_csv(want_line.trim_end());
    if header != want {
        return Err(bad(1, "the header is not this campaign's".into()));
    }
    let nd = m.columns.len();
    let (c_metric, c_req) = (2 + nd, 2 + nd + METRICS.len());
    let c_pass = c_req + REQUIREMENTS.len();
    let mut draws: Vec<Vec<f64>> = vec![Vec::new(); nd];
    // categorical draws (text): the order of first appearance
    let mut categories: Vec<BTreeMap<String, f64>> = vec![BTreeMap::new(); nd];
    let mut metrics: Vec<Vec<f64>> = vec![Vec::new(); METRICS.len()];
    let mut failed: Vec<f64> = Vec::new();
    let mut ok_rows: Vec<usize> = Vec::new();
    let mut req_runs = [0u64; REQUIREMENTS.len()];
    let mut req_met = [0u64; REQUIREMENTS.len()];
    let mut first_failing: BTreeMap<String, u64> = BTreeMap::new();
    let (mut passed, mut errors) = (0u64, 0u64);
    let mut worst: Vec<(f64, u64, Vec<String>)> = Vec::new();
    let mut grid: BTreeMap<u64, (u64, u64, BTreeMap<String, String>)> = BTreeMap::new();
    for (expected, (ln, line)) in (m.first..).zip(lines.enumerate()) {
        let line = line?;
        let f = split_csv(&line);
        if f.len() != header.len() {
            return Err(bad(ln + 2, format!("{} fields, the header has {}", f.len(), header.len())));
        }
        let index: u64 = f[0].parse().map_err(|_| bad(ln + 2, format!("index `{}`", f[0])))?;
        if index != expected {
            return Err(bad(
                ln + 2,
                format!("run {index} where run {expected} belongs (rows must be complete and in order)"),
            ));
        }
        let grid_point: u64 = f[1].parse().map_err(|_| bad(ln + 2, format!("grid_point `{}`", f[1])))?;
        let num = |s: &str| if s.is_empty() { f64::NAN } else { s.parse::<f64>().unwrap_or(f64::NAN) };
        for k in 0..nd {
            let s = &f[2 + k];
            let v = match s.parse::<f64>() {
                Ok(x) => x,
                Err(_) if s.is_empty() => f64::NAN,
                Err(_) => {
                    let n = categories[k].len() as f64;
                    *categories[k].entry(s.to_string()).or_insert(n)
                }
            };
            draws[k].push(v);
        }
        for (k, col) in metrics.iter_mut().enumerate() {
            col.push(num(&f[c_metric + k]));
        }
        let pass = f[c_pass] == "1";
        let is_error = f[c_pass + 1] == "error";
        for k in 0..REQUIREMENTS.len() {
            match &*f[c_req + k] {
                "1" => {
                    req_runs[k] += 1;
                    req_met[k] += 1;
                }
                "0" => req_runs[k] += 1,
                _ if is_error && k < 3 => req_runs[k] += 1,
                _ => {}
            }
        }
        passed += u64::from(pass);
        errors += u64::from(is_error);
        if !is_error {
            ok_rows.push(failed.len());
        }
        failed.push(if pass { 0.0 } else { 1.0 });
        if !pass {
            *first_failing.entry(f[c_pass + 1].to_string()).or_insert(0) += 1;
        }
        let g = grid.entry(grid_point).or_insert_with(|| {
            let values =
                m.columns.iter().zip(&f[2..]).take(m.sweeps).map(|(c, v)| (c.clone(), v.to_string())).collect();
            (0, 0, values)
        });
        g.0 += 1;
        g.1 += u64::from(pass);
        // severity: an error is the worst
        let sev = if is_error { f64::INFINITY } else { num(&f[c_metric + LIMIT_USE]) };
        let sev = if sev.is_nan() { f64::NEG_INFINITY } else { sev };
        if m.record.worst > 0 {
            worst.push((sev, index, f.into_iter().map(Cow::into_owned).collect()));
            worst.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            worst.truncate(m.record.worst);
        }
    }
    let n = failed.len() as u64;
    let all = ProportionInterval::clopper_pearson(passed, n, CONFIDENCE);
    let requirements = REQUIREMENTS
        .iter()
        .enumerate()
        .filter(|(k, _)| req_runs[*k] > 0)
        .map(|(k, name)| RequirementStats {
            name: name.to_string(),
            runs: req_runs[k],
            met: req_met[k],
            probability: ProportionInterval::clopper_pearson(req_met[k], req_runs[k], CONFIDENCE),
        })
        .collect();
    let metric_stats = metrics
        .iter()
        .zip(METRICS)
        .map(|(col, (name, meaning))| {
            let mut v: Vec<f64> = col.iter().copied().filter(|x| x.is_finite()).collect();
            v.sort_by(f64::total_cmp);
            let k = v.len();
            let mean = (k > 0).then(|| v.iter().sum::<f64>() / k as f64);
            let std = mean
                .filter(|_| k > 1)
                .map(|mu| (v.iter().map(|x| (x - mu) * (x - mu)).sum::<f64>() / (k - 1) as f64).sqrt());
            MetricStats {
                name: name.to_string(),
                meaning: meaning.to_string(),
                n: k as u64,
                mean,
                std,
                min: v.first().copied(),
                p50: nearest_rank(&v, 0.50),
                p95: nearest_rank(&v, 0.95),
                p99: nearest_rank(&v, 0.99),
                max: v.last().copied(),
            }
        })
        .collect();
    let worst_runs = worst
        .into_iter()
        .map(|(sev, index, f)| WorstRun {
            index,
            grid_point: f[1].parse().unwrap_or(0),
            limit_use: sev.is_finite().then_some(sev),
            first_failing: Some(f[c_pass + 1].clone()).filter(|s| !s.is_empty()),
            error: Some(f[c_pass + 2].clone()).filter(|s| !s.is_empty()),
            draws: m.columns.iter().zip(&f[2..2 + nd]).map(|(c, v)| (c.clone(), v.clone())).collect(),
        })
        .collect();
    let sensitivity = sensitivity(&m.columns, &draws, &metrics, &failed, &ok_rows);
    let grid = if m.grid_points > 1 {
        grid.into_iter()
            .map(|(g, (runs, passed, values))| GridPointStats {
                grid_point: g,
                values,
                all_requirements: ProportionInterval::clopper_pearson(passed, runs, CONFIDENCE),
            })
            .collect()
    } else {
        Vec::new()
    };
    Ok(CampaignStats {
        campaign: m.campaign.clone(),
        inputs_sha256: m.inputs_sha256.clone(),
        runs: n,
        planned_runs: m.end - m.first,
        stopped_early: n < m.end - m.first,
        passed,
        errors,
        all_requirements: all,
        failure_upper_bound_95: 1.0 - all.one_sided_lower,
        demonstrated_reliability_95: (passed == n && n > 0).then(|| success_run_reliability(n, CONFIDENCE)),
        requirements,
        first_failing,
        metrics: metric_stats,
        worst_runs,
        sensitivity,
        grid,
    })
}

/// Rank correlations of every drawn column with every metric (over the runs without error)
/// and with failure (over every run), sorted.
fn sensitivity(
    columns: &[String],
    draws: &[Vec<f64>],
    metrics: &[Vec<f64>],
    failed: &[f64],
    ok: &[usize],
) -> Vec<Driver> {
    let any_failure = failed.iter().any(|f| *f > 0.0);
    let fail_ranks = ranks(failed);
    let subset = |v: &[f64]| -> Vec<f64> { ok.iter().map(|&i| v[i]).collect() };
    // a metric enters only when every run without error has it
    let metric_ranks: Vec<Option<Vec<f64>>> = metrics
        .iter()
        .map(|col| {
            let s = subset(col);
            (s.len() > 1 && s.iter().all(|x| x.is_finite())).then(|| ranks(&s))
        })
        .collect();
    let mut out: Vec<Driver> = columns
        .iter()
        .zip(draws)
        .filter(|(_, col)| col.iter().all(|x| x.is_finite()))
        .map(|(key, col)| {
            let failure = if any_failure { pearson(&ranks(col), &fail_ranks) } else { None };
            let r_ok = ranks(&subset(col));
            let mut map = BTreeMap::new();
            let mut strongest: Option<(String, f64)> = None;
            for ((name, _), mr) in METRICS.iter().zip(&metric_ranks) {
                let rho = mr.as_ref().and_then(|mr| pearson(&r_ok, mr));
                if let Some(r) = rho
                    && strongest.as_ref().is_none_or(|(_, s)| r.abs() > s.abs())
                {
                    strongest = Some((name.to_string(), r));
                }
                map.insert(name.to_string(), rho);
            }
            Driver {
                key: key.clone(),
                failure,
                strongest_metric: strongest.as_ref().map(|s| s.0.clone()),
                strongest_rho: strongest.map(|s| s.1),
                metrics: map,
            }
        })
        .collect();
    let key = |d: &Driver| {
        let lu = d.metrics.get(METRICS[LIMIT_USE].0).copied().flatten().unwrap_or(0.0).abs();
        (d.failure.unwrap_or(0.0).abs(), lu)
    };
    out.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        kb.0.total_cmp(&ka.0).then(kb.1.total_cmp(&ka.1)).then(a.key.cmp(&b.key))
    });
    out
}

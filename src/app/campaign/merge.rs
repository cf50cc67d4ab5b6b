//! `hauv campaign merge`: join the shard directories of one campaign into one directory,
//! identical to the directory of the same campaign run in one process (`runs.csv`,
//! `runs.parquet`, `series.csv`, `envelope.csv`, `campaign.json`, `manifest.json`).
//!
//! The shards must be of the same campaign (same inputs, seed, runs, columns), complete, and
//! cover every shard index of their count exactly once. `runs.csv` is the shards' rows in
//! index order (streamed, never held whole); the envelopes fold by min and max; `series.csv`
//! keeps what a single process keeps (every `series_every`-th run and the first
//! `series_failures` failing runs of the whole campaign, so a shard's extra failure series are
//! dropped).

use std::collections::BTreeSet;
use std::io::{BufRead as _, Write as _};
use std::path::{Path, PathBuf};

use crate::app::campaign::files;
use crate::app::campaign::manifest::Manifest;
use crate::app::campaign::record::{METRICS, REQUIREMENTS, split_csv};
use crate::app::campaign::series::Envelope;
use crate::app::campaign::statistics::{CampaignStats, campaign_statistics};
use crate::base::error::{Error, Result};

/// Merge the shard directories `dirs` into `out` (new or empty).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(Manifest, CampaignStats)> {
    if dirs.is_empty() {
        return Err(Error::Refused("merge: no shard directory given".into()));
    }
    let mut shards: Vec<(PathBuf, Manifest)> = Vec::new();
    for d in dirs {
        let m: Manifest = files::read_json(&d.join(files::MANIFEST))
            .map_err(|e| Error::Refused(format!("merge: {} is not a campaign directory ({e})", d.display())))?;
        if !d.join(files::RUNS).exists() {
            return Err(Error::Refused(format!(
                "merge: {} is not complete (no runs.csv: finish it with `hauv campaign ... --resume`)",
                d.display()
            )));
        }
        if let Some((d0, m0)) = shards.first() {
            m0.same_campaign(&m).map_err(|why| {
                Error::Refused(format!("merge: {} and {} are not the same campaign ({why})", d0.display(), d.display()))
            })?;
        }
        shards.push((d.clone(), m));
    }
    shards.sort_by_key(|(_, m)| (m.first, m.shard.map(|s| s.index)));
    let count = shards[0].1.shard.map(|s| s.count).unwrap_or(1);
    let have: Vec<Option<u64>> = shards.iter().map(|(_, m)| m.shard.map(|s| s.index)).collect();
    for (d, m) in &shards {
        if m.shard.map(|s| s.count).unwrap_or(1) != count {
            return Err(Error::Refused(format!(
                "merge: {} is a shard of {} shards, the others of {count}",
                d.display(),
                m.shard.map(|s| s.count).unwrap_or(1)
            )));
        }
    }
    let unique: BTreeSet<Option<u64>> = have.iter().copied().collect();
    if unique.len() != have.len() {
        return Err(Error::Refused("merge: a shard is given twice".into()));
    }
    let missing: Vec<String> = if have == [None] {
        Vec::new()
    } else {
        (0..count).filter(|k| !unique.contains(&Some(*k))).map(|k| format!("{k}/{count}")).collect()
    };
    if !missing.is_empty() {
        return Err(Error::Refused(format!("merge: shards {} are missing", missing.join(", "))));
    }
    let mut next = 0;
    for (d, m) in &shards {
        if m.first != next {
            return Err(Error::Refused(format!(
                "merge: {} starts at run {}, run {next} was expected",
                d.display(),
                m.first
            )));
        }
        next = m.end;
    }
    let first = &shards[0].1;
    if next != first.total_runs {
        return Err(Error::Refused(format!("merge: the shards end at run {next} of {}", first.total_runs)));
    }
    crate::app::campaign::runner::prepare_dir(out)?;
    let manifest = Manifest { shard: None, first: 0, end: first.total_runs, ..first.clone() };
    files::write_json(&out.join(files::MANIFEST), &manifest)?;
    let c_pass = 2 + manifest.columns.len() + METRICS.len() + REQUIREMENTS.len();
    let (every, cap) = (manifest.record.series_every, manifest.record.series_failures);
    let mut kept_failures = 0u64;
    let mut runs_out = Staged::new(out, files::RUNS)?;
    let mut series_out = Staged::new(out, files::SERIES)?;
    let mut envelope = Envelope::default();
    for (k, (d, m)) in shards.iter().enumerate() {
        // runs.csv: the rows; note the failures whose series a single process keeps
        let mut keep: BTreeSet<u64> = BTreeSet::new();
        let mut rows = 0u64;
        copy_rows(&d.join(files::RUNS), &mut runs_out, k == 0, |line| {
            let f = split_csv(line);
            let index: u64 = f.first().and_then(|s| s.parse().ok()).unwrap_or(u64::MAX);
            let failed_sim = f.get(c_pass).is_some_and(|p| p == "0") && f.get(c_pass + 1).is_some_and(|s| s != "error");
            let every_kept = every > 0 && index % every == 0;
            if failed_sim && !every_kept && kept_failures < cap {
                kept_failures += 1;
                keep.insert(index);
            }
            rows += 1;
            true
        })?;
        if rows != m.end - m.first {
            return Err(Error::Refused(format!(
                "merge: {}: {rows} rows in runs.csv, {} expected",
                d.display(),
                m.end - m.first
            )));
        }
        copy_rows(&d.join(files::SERIES), &mut series_out, k == 0, |line| {
            let index: u64 = line.split(',').next().and_then(|s| s.parse().ok()).unwrap_or(u64::MAX);
            (every > 0 && index % every == 0) || keep.contains(&index)
        })?;
        envelope.merge(&read_envelope(&d.join(files::ENVELOPE), rows)?);
    }
    files::write_atomic(&out.join(files::ENVELOPE), envelope.csv(manifest.duration).as_bytes())?;
    series_out.finish()?;
    runs_out.finish()?;
    crate::app::campaign::runs_parquet::write_runs_parquet(&out.join(files::RUNS), out, &manifest)?;
    let stats = campaign_statistics(out, &manifest)?;
    files::write_json(&out.join(files::CAMPAIGN_JSON), &stats)?;
    Ok((manifest, stats))
}

/// A file written to a temporary beside its name and renamed when complete.
struct Staged {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
}

impl Staged {
    fn new(dir: &Path, name: &str) -> Result<Self> {
        let path = dir.join(name);
        let tmp = files::temporary_in(dir, &path)?;
        let out = std::io::BufWriter::new(tmp.reopen().map_err(|e| Error::io(&path, e))?);
        Ok(Self { tmp, path, out })
    }

    fn write(&mut self, text: &str) -> Result<()> {
        self.out.write_all(text.as_bytes()).map_err(|e| Error::io(&self.path, e))
    }

    fn finish(mut self) -> Result<()> {
        self.out.flush().map_err(|e| Error::io(&self.path, e))?;
        drop(self.out);
        files::persist(self.tmp, &self.path)
    }
}

/// Copy the rows of `from` that `keep` accepts (its header too when `header`).
fn copy_rows(from: &Path, to: &mut Staged, header: bool, mut keep: impl FnMut(&str) -> bool) -> Result<()> {
    let f = std::fs::File::open(from).map_err(|e| Error::io(from, e))?;
    let mut lines = std::io::BufReader::new(f).lines();
    let head = lines.next().transpose().map_err(|e| Error::io(from, e))?.unwrap_or_default();
    if header {
        to.write(&format!("{head}\n"))?;
    }
    for line in lines {
        let line = line.map_err(|e| Error::io(from, e))?;
        if keep(&line) {
            to.write(&format!("{line}\n"))?;
        }
    }
    Ok(())
}

/// Read an `envelope.csv` of `runs` runs.
fn read_envelope(path: &Path, runs: u64) -> Result<Envelope> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut e = Envelope { runs, ..Default::default() };
    for (ln, line) in text.lines().enumerate().skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|s| s.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| Error::Refused(format!("{}: line {}: not a row of numbers", path.display(), ln + 1)))?;
        if v.len() != 14 {
            return Err(Error::Refused(format!(
                "{}: line {}: {} fields, 14 expected",
                path.display(),
                ln + 1,
                v.len()
            )));
        }
        e.lo.push([v[2], v[4], v[6], v[8]]);
        e.hi.push([v[3], v[5], v[7], v[9]]);
        e.band.push([v[10], v[11], v[12], v[13]]);
    }
    if runs == 0 || e.lo.is_empty() {
        e = Envelope::default();
    }
    Ok(e)
}

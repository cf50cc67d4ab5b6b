//! The files of a campaign directory, written so that a reader never sees a half-written
//! result: `runs.csv.part` and `series.csv.part` grow one complete row per `write` while the
//! campaign runs and are renamed to `runs.csv` and `series.csv` when it is complete; every other
//! file (`manifest.json`, `checkpoint.json`, `envelope.csv`, `runs.parquet`, `campaign.json`) is
//! written to a fresh temporary beside it and renamed into place.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};

/// `runs.csv` while the campaign runs.
pub const RUNS_PART: &str = "runs.csv.part";
/// The complete run table.
pub const RUNS: &str = "runs.csv";
/// `runs.csv` as a typed Parquet table ([`crate::app::campaign::runs_parquet`]).
pub const RUNS_PARQUET: &str = "runs.parquet";
/// `series.csv` while the campaign runs.
pub const SERIES_PART: &str = "series.csv.part";
/// The kept decimated series.
pub const SERIES: &str = "series.csv";
/// What the directory holds.
pub const MANIFEST: &str = "manifest.json";
/// Progress for `--resume`.
pub const CHECKPOINT: &str = "checkpoint.json";
/// The tracking-error envelope.
pub const ENVELOPE: &str = "envelope.csv";
/// The statistics.
pub const CAMPAIGN_JSON: &str = "campaign.json";
/// Wall time and rate (not part of the results: they differ between identical campaigns).
pub const TIMING: &str = "timing.json";

/// Write `contents` to `path` atomically (a fresh temporary in the same folder, then a rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp = temporary_in(&dir, path)?;
    tmp.as_file_mut().write_all(contents).and_then(|_| tmp.as_file_mut().flush()).map_err(|e| Error::io(path, e))?;
    persist(tmp, path)
}

/// A fresh temporary file in `dir` (`.hauv-*.tmp`) that will become `path` ([`persist`]).
pub fn temporary_in(dir: &Path, path: &Path) -> Result<tempfile::NamedTempFile> {
    tempfile::Builder::new().prefix(".hauv-").suffix(".tmp").tempfile_in(dir).map_err(|e| Error::io(path, e))
}

/// Rename the complete temporary `tmp` to `path`, readable by everyone as the other results are
/// (a temporary file is created readable by its owner only).
pub fn persist(tmp: tempfile::NamedTempFile, path: &Path) -> Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        let _ = std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o644));
    }
    tmp.persist(path).map(|_| ()).map_err(|e| Error::io(path, e.error))
}

/// Serialize `v` as pretty JSON into `path`, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> Result<()> {
    // JSON writes NaN and infinity as null: a broken number must be an error, not "no value"
    crate::base::finite::check_finite(v)
        .map_err(|e| Error::Output { what: path.display().to_string(), reason: format!("not finite: {e}") })?;
    let text = serde_json::to_string_pretty(v)
        .map_err(|e| Error::Output { what: path.display().to_string(), reason: e.to_string() })?;
    write_atomic(path, format!("{text}\n").as_bytes())
}

/// Read and parse a JSON file.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_str(&text)
        .map_err(|e| Error::Refused(format!("{}: not a campaign file of this hauv version: {e}", path.display())))
}

/// An append-only file of complete rows.
#[derive(Debug)]
pub struct RowFile {
    file: std::fs::File,
    path: PathBuf,
    bytes: u64,
}

impl RowFile {
    /// Create `path` with `header`.
    pub fn create(path: &Path, header: &str) -> Result<Self> {
        let mut file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        file.write_all(header.as_bytes()).map_err(|e| Error::io(path, e))?;
        Ok(Self { file, path: path.to_path_buf(), bytes: header.len() as u64 })
    }

    /// Open `path` for appending after cutting it to `bytes` (what a checkpoint covers).
    pub fn resume(path: &Path, bytes: u64) -> Result<Self> {
        let file = std::fs::OpenOptions::new().write(true).open(path).map_err(|e| Error::io(path, e))?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        if len < bytes {
            return Err(Error::Refused(format!(
                "{}: {len} bytes, fewer than the {bytes} its checkpoint covers: the directory was changed since",
                path.display()
            )));
        }
        file.set_len(bytes).map_err(|e| Error::io(path, e))?;
        let mut f = Self { file, path: path.to_path_buf(), bytes };
        use std::io::Seek as _;
        f.file.seek(std::io::SeekFrom::Start(bytes)).map_err(|e| Error::io(path, e))?;
        Ok(f)
    }

    /// Append complete rows with one write.
    pub fn append(&mut self, rows: &str) -> Result<()> {
        self.file.write_all(rows.as_bytes()).map_err(|e| Error::io(&self.path, e))?;
        self.bytes += rows.len() as u64;
        Ok(())
    }

    /// Bytes written so far.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Flush to the disk.
    pub fn sync(&mut self) -> Result<()> {
        self.file.sync_data().map_err(|e| Error::io(&self.path, e))
    }
}

//! Result folders and files, written so that a reader sees the old results or the new ones, never
//! a mix, and nothing outside the destination is ever touched.
//!
//! - A run's files go into a fresh **staging folder** created beside the destination with a random
//!   name (`O_CREAT | O_EXCL` semantics through `tempfile`), and the whole folder is published with
//!   one rename. With `--force` the old folder is first moved aside (again to a fresh random name)
//!   and removed once the new one is in place.
//! - A single output file (`hauv trajectory --out`) is written to a fresh random temporary in the
//!   destination's folder and renamed into place.
//! - A destination that exists and is a symlink, or is not a directory (for a run) or not a regular
//!   file (for a single file), is refused: `--force` never replaces a device node or follows a
//!   planted link.
//! - On an error, and on SIGINT or SIGTERM, everything the run created is removed (the staging
//!   folders are registered with a signal handler, [`cleanup_on_signals`]).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use crate::base::error::{Error, Result};

/// Staging folders and temporaries that a SIGINT or SIGTERM must remove.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Folders this run created (missing parents of a destination): removed on a signal only when
/// empty (another run may have published into one meanwhile).
static PENDING_EMPTY: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static HANDLER: OnceLock<std::result::Result<(), String>> = OnceLock::new();
/// Held while a run's folder is being written or published, and taken (never released) by the
/// signal handler before it removes anything: a write in progress completes, nothing starts after,
/// so the handler never races a write that would recreate what it removed.
static WRITING: Mutex<()> = Mutex::new(());

/// Permissions asked for a result file (the umask applies, as for any file a program creates):
/// `tempfile`'s own default, 0600, would make results unreadable by the group.
#[cfg(unix)]
pub fn result_permissions() -> std::fs::Permissions {
    std::os::unix::fs::PermissionsExt::from_mode(0o666)
}

/// The lock on result folders (see [`WRITING`]); a poisoned lock is still a lock.
fn writing() -> std::sync::MutexGuard<'static, ()> {
    WRITING.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Remove `p` (a file or folder) if a SIGINT or SIGTERM arrives before [`unregister`].
pub fn register(p: &Path) {
    if let Ok(mut v) = PENDING.lock() {
        v.push(p.to_path_buf());
    }
}

/// `p` no longer needs removing on a signal.
pub fn unregister(p: &Path) {
    if let Ok(mut v) = PENDING.lock() {
        v.retain(|q| q != p);
    }
}

/// Install (once) the SIGINT/SIGTERM handler that removes every pending staging folder and
/// temporary, then exits with status 130 (SIGINT) or 143 (SIGTERM).
pub fn cleanup_on_signals() -> Result<()> {
    HANDLER
        .get_or_init(|| {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(|e| e.to_string())?;
            std::thread::spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    // kept until exit: no result write starts after this point
                    let _writing = writing();
                    if let Ok(v) = PENDING.lock() {
                        for p in v.iter() {
                            let _ = if p.is_dir() { std::fs::remove_dir_all(p) } else { std::fs::remove_file(p) };
                        }
                    }
                    if let Ok(v) = PENDING_EMPTY.lock() {
                        for p in v.iter().rev() {
                            let _ = std::fs::remove_dir(p);
                        }
                    }
                    std::process::exit(128 + sig);
                }
            });
            Ok(())
        })
        .clone()
        .map_err(|e| Error::Output { what: "signal handler".into(), reason: e })
}

/// What is at `p`, without following a symlink.
fn kind(p: &Path) -> Option<std::fs::FileType> {
    std::fs::symlink_metadata(p).ok().map(|m| m.file_type())
}

/// The folder a path's parent names (`.` for a bare name).
fn parent_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Write `contents` to `path` atomically: a fresh random temporary in the same folder, then a
/// rename. An existing `path` must be a regular file (never a symlink or a device).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    use std::io::Write as _;
    if let Some(k) = kind(path)
        && !k.is_file()
    {
        return Err(Error::Refused(format!(
            "{}: exists and is not a regular file (a symlink, folder or device is never replaced)",
            path.display()
        )));
    }
    let dir = parent_of(path);
    let mut b = tempfile::Builder::new();
    #[cfg(unix)]
    b.permissions(result_permissions());
    let mut tmp = b.prefix(".hauv-").suffix(".tmp").tempfile_in(&dir).map_err(|e| Error::io(path, e))?;
    let tmp_path = tmp.path().to_path_buf();
    register(&tmp_path);
    let written = tmp.as_file_mut().write_all(contents).and_then(|_| tmp.as_file_mut().flush());
    let result = match written {
        Err(e) => Err(Error::io(path, e)),
        Ok(()) => tmp.persist(path).map(|_| ()).map_err(|e| Error::io(path, e.error)),
    };
    unregister(&tmp_path);
    result
}

/// A folder that a run's results go into, published whole.
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    force: bool,
    staging: Option<tempfile::TempDir>,
    /// Missing parent folders this run created, outermost first (removed, if still empty, when
    /// the run is not published).
    created: Vec<PathBuf>,
    published: bool,
}

impl OutputDir {
    /// Choose the destination: `out` if given (refused when it is a symlink or not a directory,
    /// and when it is a non-empty directory without `force`), else the first free
    /// `results/<name>-<n>` (n = 1, 2, ...). Nothing is created yet.
    pub fn choose(out: Option<&Path>, name: &str, force: bool) -> Result<Self> {
        if let Some(p) = out {
            match kind(p) {
                None => {}
                Some(k) if k.is_symlink() => {
                    return Err(Error::Refused(format!(
                        "--out {}: is a symlink (dangling or not); results are never written through a link",
                        p.display()
                    )));
                }
                Some(k) if !k.is_dir() => {
                    return Err(Error::Refused(format!("--out {}: exists and is not a directory", p.display())));
                }
                Some(_) => {
                    let non_empty = std::fs::read_dir(p).map_err(|e| Error::io(p, e))?.next().is_some();
                    if non_empty && !force {
                        return Err(Error::Refused(format!(
                            "--out {}: directory exists and is not empty; earlier results are never overwritten silently (use --force to replace them)",
                            p.display()
                        )));
                    }
                }
            }
            return Ok(Self { path: p.to_path_buf(), force, staging: None, created: Vec::new(), published: false });
        }
        let safe: String =
            name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
        for n in 1..100_000 {
            let p = PathBuf::from("results").join(format!("{safe}-{n}"));
            if kind(&p).is_none() {
                return Ok(Self { path: p, force, staging: None, created: Vec::new(), published: false });
            }
        }
        Err(Error::Refused("results/: no free run directory name".into()))
    }

    /// The destination folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn staging(&mut self) -> Result<PathBuf> {
        if let Some(s) = &self.staging {
            return Ok(s.path().to_path_buf());
        }
        let parent = parent_of(&self.path);
        // create missing parents one by one, remembering them (removed again if the run fails)
        let mut missing = Vec::new();
        let mut p = parent.as_path();
        while kind(p).is_none() {
            missing.push(p.to_path_buf());
            match p.parent() {
                Some(q) if !q.as_os_str().is_empty() => p = q,
                _ => break,
            }
        }
        for m in missing.into_iter().rev() {
            std::fs::create_dir(&m).map_err(|e| Error::io(&self.path, e))?;
            if let Ok(mut v) = PENDING_EMPTY.lock() {
                v.push(m.clone());
            }
            self.created.push(m);
        }
        let s =
            tempfile::Builder::new().prefix(".hauv-run-").tempdir_in(&parent).map_err(|e| Error::io(&self.path, e))?;
        register(s.path());
        let p = s.path().to_path_buf();
        self.staging = Some(s);
        Ok(p)
    }

    /// Write `name` (a relative path such as `plots/tracking.svg`) into the run, not yet visible
    /// at the destination.
    pub fn write(&mut self, name: &str, contents: &[u8]) -> Result<()> {
        let _writing = writing();
        let root = self.staging()?;
        let p = root.join(name);
        // errors name the destination (`--out`), never the hidden staging folder
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| Error::io(self.path.join(name).parent().unwrap_or(&self.path), e))?;
        }
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&p)
            .map_err(|e| Error::io(self.path.join(name), e))?;
        std::io::Write::write_all(&mut f, contents).map_err(|e| Error::io(self.path.join(name), e))
    }

    /// Create `name` (a relative path) in the run for writing as a stream, not yet visible at the
    /// destination. The returned writer is buffered; errors name the destination file.
    pub fn create(&mut self, name: &str) -> Result<StagedFile> {
        let _writing = writing();
        let root = self.staging()?;
        let p = root.join(name);
        let shown = self.path.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(shown.parent().unwrap_or(&self.path), e))?;
        }
        let f = std::fs::OpenOptions::new().write(true).create_new(true).open(&p).map_err(|e| Error::io(&shown, e))?;
        Ok(StagedFile { out: std::io::BufWriter::with_capacity(1 << 16, f), shown })
    }

    /// Publish the run: the staging folder becomes the destination in one rename. With `force`, an
    /// existing destination is moved aside first and removed after. On error the new files are
    /// removed and the old results stay where they were.
    pub fn publish(mut self) -> Result<PathBuf> {
        let _writing = writing();
        let staging = self.staging()?;
        let parent = parent_of(&self.path);
        let old = match kind(&self.path) {
            None => None,
            // an empty folder (made for the run, say) is simply taken: nothing in it to keep
            Some(k) if k.is_dir() && !k.is_symlink() && std::fs::remove_dir(&self.path).is_ok() => None,
            Some(k) if k.is_dir() && !k.is_symlink() && self.force => {
                // a fresh name for the old run, reserved by creating it, then replaced by the rename
                let aside = tempfile::Builder::new()
                    .prefix(".hauv-old-")
                    .tempdir_in(&parent)
                    .map_err(|e| Error::io(&self.path, e))?
                    .keep();
                std::fs::remove_dir(&aside).map_err(|e| Error::io(&self.path, e))?;
                std::fs::rename(&self.path, &aside).map_err(|e| Error::io(&self.path, e))?;
                // a signal from here on removes the old run (the handler waits for this lock)
                register(&aside);
                Some(aside)
            }
            Some(_) => {
                return Err(Error::Refused(format!(
                    "--out {}: appeared or changed while the run was computed; nothing was written",
                    self.path.display()
                )));
            }
        };
        if let Err(e) = std::fs::rename(&staging, &self.path) {
            if let Some(a) = &old {
                if std::fs::rename(a, &self.path).is_ok() {
                    unregister(a);
                }
            }
            return Err(Error::io(&self.path, e));
        }
        // the staging folder is now the destination: nothing left to remove on drop
        if let Some(s) = self.staging.take() {
            let _ = s.keep();
        }
        unregister(&staging);
        self.published = true;
        if let Some(a) = old {
            let removed = std::fs::remove_dir_all(&a);
            unregister(&a);
            removed.map_err(|e| {
                Error::Refused(format!(
                    "--out {}: the new run is in place, but the old one, moved aside to {}, could not be removed: {}",
                    self.path.display(),
                    a.display(),
                    e.raw_os_error().map_or(e, std::io::Error::from_raw_os_error)
                ))
            })?;
        }
        Ok(self.path.clone())
    }
}

/// A file being streamed into a run's staging folder ([`OutputDir::create`]); published with the
/// folder. Writes go through a 64 KiB buffer.
#[derive(Debug)]
pub struct StagedFile {
    out: std::io::BufWriter<std::fs::File>,
    shown: PathBuf,
}

impl StagedFile {
    /// The path the file will have once the run is published (for messages).
    pub fn shown(&self) -> &Path {
        &self.shown
    }

    /// Flush the buffer and close the file; a failure (a full disk) names the destination file.
    pub fn close(self) -> Result<()> {
        let shown = self.shown;
        self.out.into_inner().map(drop).map_err(|e| Error::io(&shown, e.into_error()))
    }
}

impl std::io::Write for StagedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if let Some(s) = &self.staging {
            unregister(s.path());
        }
        // parents this run created: removed again when the run was not published (and only if
        // still empty; the staging folder inside them is removed by its own drop, after this)
        if let Some(s) = self.staging.take() {
            drop(s);
        }
        for c in self.created.iter().rev() {
            if !self.published {
                let _ = std::fs::remove_dir(c);
            }
            if let Ok(mut v) = PENDING_EMPTY.lock() {
                v.retain(|q| q != c);
            }
        }
    }
}

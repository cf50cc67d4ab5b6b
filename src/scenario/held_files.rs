//! Input files read once and held: the texts a campaign's runs build their scenarios from.
//!
//! A campaign builds its scenario again for every run, with the run's overrides, from the
//! scenario file, its parameter file and the files that one imports (`models_from`). Read from
//! disk each time, a file edited while the campaign runs would change the runs after the edit
//! (and the campaign's `inputs_sha256` would no longer describe them), and each run would pay
//! three opens and reads. [`HeldFiles`] reads each path the first time it is asked for and
//! returns that text for every later ask, from any thread: every run of the campaign sees the
//! texts its first use saw (the base scenario's check, before any run), byte for byte.
//!
//! A read that fails is not held (the next ask reads again and fails with its own reason). The
//! held texts are at most [`MAX_CONFIG_BYTES`] each, and a campaign names a handful of files.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use crate::base::error::{MAX_CONFIG_BYTES, read_input};

/// Files read once, by path as spelled (`a/./b` is another path: it names the file in errors).
#[derive(Debug, Default)]
pub struct HeldFiles {
    files: Mutex<Vec<(PathBuf, Arc<str>)>>,
}

impl HeldFiles {
    /// No file held yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The text of `path`: as read at its first ask (with [`read_input`]'s checks: a regular
    /// file of at most [`MAX_CONFIG_BYTES`], UTF-8), the held copy at every later one. The error
    /// is the reason in words (the caller names the file and key).
    pub fn text(&self, path: &Path) -> Result<String, String> {
        // a panic while the lock was held cannot leave a half-written entry (a push is the
        // only write): the list is still sound
        let mut files = self.files.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some((_, t)) = files.iter().find(|(p, _)| p.as_os_str() == path.as_os_str()) {
            return Ok(t.to_string());
        }
        // read under the lock: two threads asking at once read the file once
        let text = read_input(path, MAX_CONFIG_BYTES)?;
        files.push((path.to_path_buf(), Arc::from(text.as_str())));
        Ok(text)
    }

    /// The paths held, in the order first read.
    pub fn paths(&self) -> Vec<PathBuf> {
        let files = self.files.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        files.iter().map(|(p, _)| p.clone()).collect()
    }

    /// `f(path, text)` for every file held, in the order first read.
    pub fn each(&self, mut f: impl FnMut(&Path, &str)) {
        let files = self.files.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        for (p, t) in files.iter() {
            f(p, t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_read_at_its_first_ask_and_its_text_held_for_every_later_one() {
        let t = tempfile::tempdir().unwrap();
        let dir = t.path();
        let (a, b) = (dir.join("a.toml"), dir.join("b.toml"));
        std::fs::write(&a, "x = 1\n").unwrap();
        let held = HeldFiles::new();
        assert_eq!(held.text(&a).unwrap(), "x = 1\n");
        // edited after the first ask: the held text stands
        std::fs::write(&a, "x = 2\n").unwrap();
        assert_eq!(held.text(&a).unwrap(), "x = 1\n");
        // a file that cannot be read is an error each time, and is read at the next ask
        let missing = held.text(&b).unwrap_err();
        assert!(!missing.is_empty());
        std::fs::write(&b, "y = 3\n").unwrap();
        assert_eq!(held.text(&b).unwrap(), "y = 3\n");
        assert_eq!(held.paths(), vec![a.clone(), b.clone()]);
        let mut seen = Vec::new();
        held.each(|p, t| seen.push((p.to_path_buf(), t.to_string())));
        assert_eq!(seen, vec![(a.clone(), "x = 1\n".to_string()), (b.clone(), "y = 3\n".to_string())]);
        // the same file by another spelling is another path (it names the file in errors)
        let other = dir.join(".").join("a.toml");
        assert_eq!(held.text(&other).unwrap(), "x = 2\n");
        // from several threads at once: one text
        let c = dir.join("c.toml");
        std::fs::write(&c, "z = 0\n").unwrap();
        let texts: Vec<String> = std::thread::scope(|s| {
            let hs: Vec<_> = (0..4).map(|_| s.spawn(|| held.text(&c).unwrap())).collect();
            std::fs::write(&c, "z = 9\n").unwrap();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let first = held.text(&c).unwrap();
        assert!(texts.iter().all(|t| *t == first), "{texts:?} {first}");
    }
}

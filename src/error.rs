//! Error types shared by the library and the CLI.
//!
//! Every failure a user can cause has a variant that says *where* (file, key, line, time) and
//! *why*. Nothing in the library panics on bad input.

use std::fmt;
use std::path::PathBuf;

/// A problem in an input file: which file, which key, which line (when known), and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// The file that holds the problem (or `<built-in>` for the default scenario).
    pub file: PathBuf,
    /// Dotted path of the offending key, e.g. `body.mass` (empty when the whole file is at fault).
    pub key: String,
    /// 1-based line number, when the parser knows it.
    pub line: Option<usize>,
    /// What is wrong, in words.
    pub reason: String,
}

impl ConfigError {
    /// A new error for `key` in `file`.
    pub fn new(file: impl Into<PathBuf>, key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self { file: file.into(), key: key.into(), line: None, reason: reason.into() }
    }

    /// The same error with a line number attached.
    pub fn at_line(mut self, line: Option<usize>) -> Self {
        self.line = line;
        self
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.reason)
        } else {
            write!(f, ": key `{}`: {}", self.key, self.reason)
        }
    }
}

impl std::error::Error for ConfigError {}

/// Everything that can go wrong in `hauv`.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input file.
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// A setup that is readable but physically impossible (negative mass, uncontrollable DOF, ...).
    #[error("physically impossible setup: {0}")]
    Model(String),
    /// The simulation left the domain where the model is valid.
    #[error("simulation stopped: {0}")]
    Simulation(#[from] crate::sim::SimError),
    /// File-system trouble, with the path involved.
    #[error("{path}: {source}")]
    Io {
        /// The path that could not be read or written.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A request the CLI refuses (e.g. writing over earlier results without `--force`).
    #[error("{0}")]
    Refused(String),
}

impl Error {
    /// Wrap an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
}

/// Result alias used across the crate.
pub type Result<T> = std::result::Result<T, Error>;

//! The command-line front end: one module per subcommand, each with an `Args` struct and an
//! `execute` function. `main.rs` only parses and dispatches.

use std::sync::Mutex;

/// Exit statuses of `hauv`, one meaning each (also in the README's "Exit status" table).
pub mod exit {
    /// Success (and, with `--strict`, every requirement met).
    pub const OK: i32 = 0;
    /// An error: a bad input file or key, an infeasible mission, a refused or failed output, a
    /// diverging run. One `error:` line on stderr says where.
    pub const ERROR: i32 = 1;
    /// A command-line usage error (unknown option, missing argument): clap's message on stderr.
    pub const USAGE: i32 = 2;
    /// `--strict`: the run completed and its results were written, but a requirement failed.
    pub const REQUIREMENT_FAILED: i32 = 3;
    /// Interrupted by SIGINT (128 + 2); everything the run created was removed.
    pub const INTERRUPTED: i32 = 130;
    /// Terminated by SIGTERM (128 + 15); everything the run created was removed.
    pub const TERMINATED: i32 = 143;
}

/// The first stdout write error other than a closed pipe (the output was lost: exit 1).
static STDOUT_ERROR: Mutex<Option<String>> = Mutex::new(None);

/// Write `text` to stdout. A reader that goes away (`hauv body | head`) ends the output quietly;
/// any other failure (a full disk, `/dev/full`) is remembered for [`stdout_error`]. Never panics.
pub fn write_stdout(text: &str) {
    use std::io::Write as _;
    let mut o = std::io::stdout().lock();
    if let Err(e) = o.write_all(text.as_bytes()).and_then(|_| o.flush())
        && e.kind() != std::io::ErrorKind::BrokenPipe
        && let Ok(mut slot) = STDOUT_ERROR.lock()
        && slot.is_none()
    {
        *slot = Some(e.to_string());
    }
}

/// The stdout failure, if any (see [`write_stdout`]).
pub fn stdout_error() -> Option<String> {
    STDOUT_ERROR.lock().ok().and_then(|s| s.clone())
}

/// Write `text` to stderr, ignoring failures: stderr is where failures are reported, so a closed or
/// full stderr has nowhere left to go (and `eprintln!` would panic, exit 101).
pub fn write_stderr(text: &str) {
    use std::io::Write as _;
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

/// `println!` to stdout through [`write_stdout`].
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        $crate::cli::write_stdout(&format!("{}\n", format_args!($($arg)*)));
    }};
}

/// `print!` counterpart of [`outln!`].
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {{
        $crate::cli::write_stdout(&format!($($arg)*));
    }};
}

/// `eprintln!` that never panics ([`write_stderr`]).
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {{
        $crate::cli::write_stderr(&format!("{}\n", format_args!($($arg)*)));
    }};
}

/// The value a serde enum is written as in the files (`"full"`, `"pseudo_inverse"`): what the
/// user reads and writes, never a Rust name.
pub fn file_name<T: serde::Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(other) => other.to_string(),
        Err(_) => "?".into(),
    }
}

/// Print the scenario's warnings (implausible but accepted values) to stderr, one line each.
pub fn print_warnings(s: &crate::scenario::Scenario) {
    for w in &s.warnings {
        crate::errln!("warning: {w}");
    }
}

pub mod allocation;
pub mod body;
pub mod campaign;
pub mod cpu_level;
pub mod design;
pub mod output_args;
pub mod progress;
pub mod robustness;
pub mod run;
pub mod trajectory;
pub mod validate;

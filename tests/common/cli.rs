//! Helpers for the end-to-end CLI tests. Include with `#[path = "common/cli.rs"] mod cli;`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh, empty scratch directory for one test (per process and tag).
pub fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hauv-cli-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run the `hauv` binary in `cwd`: `(exit status, stdout, stderr)`.
pub fn hauv(args: &[&str], cwd: &Path) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_hauv")).args(args).current_dir(cwd).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

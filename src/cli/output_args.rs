//! Options shared by the commands that write results.

use std::path::PathBuf;

/// `--out`, `--force`, `--strict`, `--quiet`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct OutputArgs {
    /// Output directory (default: a new `results/<scenario>-<n>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// Exit with status 2 when a requirement fails.
    #[arg(long)]
    pub strict: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

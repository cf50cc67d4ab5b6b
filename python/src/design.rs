//! `hauv.design(file, out)`: the library's fleet design (`hauv design FILE --out OUT`) with the
//! GIL released, writing the directory the command writes; the package returns its `design.json`
//! as Python dicts.

use std::path::PathBuf;

use hauv::base::error::Error;
use hauv::cli::design::{DesignArgs, execute};
use hauv::cli::output_args::OutputArgs;
use pyo3::prelude::*;

use crate::errors::IntoPy;

/// Design the fleet of the design file `file` into the directory `out`, as `hauv design FILE
/// --out OUT [--force] [--no-plots]` does (search, generated parameter file and scenario,
/// verification run, campaign, plots, report); returns the text of `out/design.json`.
#[pyfunction]
#[pyo3(signature = (file, out, *, force = false, plots = true))]
pub fn design(py: Python<'_>, file: PathBuf, out: PathBuf, force: bool, plots: bool) -> PyResult<String> {
    py.detach(|| -> Result<String, Error> {
        let output = OutputArgs { out: Some(out.clone()), force, strict: false, quiet: true };
        let args = DesignArgs { file, output, no_plots: !plots };
        execute(&args)?;
        let path = out.join("design.json");
        std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))
    })
    .py_err(py)
}

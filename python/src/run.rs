//! `hauv.run(scenario, record=True)` and its `Result`: the library's `run_scenario` with the GIL
//! released, the summary as `summary.json` holds it, the time series as numpy columns, and the
//! plots and the report of `hauv run` drawn by the library's own functions.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use hauv::app::{RunOptions, RunSummary, run_scenario};
use hauv::base::error::Error;
use hauv::output::plots::{Figure, PlotSpec, render_all};
use hauv::output::report::render_run_report;
use hauv::output::{ColumnLayout, TimeSeries, write_atomic};
use hauv::record::NoRecorder;
use hauv::scenario::Scenario;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::columns::{ColumnStore, plot_sample};
use crate::errors::IntoPy;
use crate::scenario::PyScenario;

/// The recorded rows of a run, as numpy holds them.
struct Recorded {
    layout: ColumnLayout,
    /// `width x rows`, C order: row `j` of this array is column `j` of `timeseries.csv`.
    array: Py<PyArray2<f64>>,
    /// The step of each recorded row.
    steps: Vec<usize>,
    /// `{name: array[j]}`.
    dict: Py<PyDict>,
}

/// The outcome of one run: `summary` (the content of `summary.json`), `timeseries` (when recorded),
/// `requirements`, and the plots and report `hauv run` writes.
#[pyclass(name = "Result", module = "hauv", frozen)]
pub struct PyRunResult {
    scenario: Arc<Scenario>,
    summary_rust: RunSummary,
    summary: Py<PyDict>,
    recorded: Option<Recorded>,
}

fn summary_dict(py: Python<'_>, s: &RunSummary) -> PyResult<Py<PyDict>> {
    let v = serde_json::to_value(s)
        .map_err(|e| Error::Output { what: "summary".into(), reason: e.to_string() })
        .py_err(py)?;
    Ok(crate::convert::json_to_py(py, &v)?.cast_into::<PyDict>()?.unbind())
}

/// Run `scenario` as `hauv run` does (feasibility check first, unless `allow_infeasible`),
/// recording every `record_every`-th step and the last when `record` is true.
#[pyfunction]
#[pyo3(signature = (scenario, record = true, *, allow_infeasible = false, record_every = 1))]
pub fn run(
    py: Python<'_>,
    scenario: &PyScenario,
    record: bool,
    allow_infeasible: bool,
    record_every: usize,
) -> PyResult<PyRunResult> {
    if record_every == 0 {
        return Err(PyValueError::new_err("record_every must be at least 1"));
    }
    let s = scenario.inner.clone();
    let opts = RunOptions { perturbation: None, allow_infeasible };
    let (summary, store) = py
        .detach(|| -> Result<(RunSummary, Option<ColumnStore>), Error> {
            if record {
                let mut store = ColumnStore::new(ColumnLayout::for_scenario(&s), s.steps(), record_every);
                let summary = run_scenario(&s, &opts, &mut store)?;
                Ok((summary, Some(store)))
            } else {
                Ok((run_scenario(&s, &opts, &mut NoRecorder)?, None))
            }
        })
        .py_err(py)?;
    let mut summary = summary;
    summary.provenance = summary.provenance.recording_every(if record { record_every } else { 1 });
    let recorded = match store {
        None => None,
        Some(store) => {
            let rows = store.rows();
            let (layout, data, steps) = store.finish().py_err(py)?;
            let width = layout.width();
            let array = Array2::from_shape_vec((width, rows), data)
                .map_err(|e| PyValueError::new_err(e.to_string()))?
                .into_pyarray(py);
            let dict = PyDict::new(py);
            for (j, name) in layout.names().iter().enumerate() {
                dict.set_item(name, array.as_any().get_item(j)?)?;
            }
            Some(Recorded { layout, array: array.unbind(), steps, dict: dict.unbind() })
        }
    };
    Ok(PyRunResult { summary: summary_dict(py, &summary)?, scenario: s, summary_rust: summary, recorded })
}

/// Seconds of `repeat` runs of `scenario` by the library alone (`run_scenario` into the library's
/// in-memory `TimeSeries`, or into no recorder), timed in Rust: the reference of the benchmark of
/// `hauv.run`'s overhead.
#[pyfunction]
#[pyo3(signature = (scenario, record = true, repeat = 1))]
pub fn run_native_seconds(py: Python<'_>, scenario: &PyScenario, record: bool, repeat: usize) -> PyResult<Vec<f64>> {
    let s = scenario.inner.clone();
    py.detach(|| -> Result<Vec<f64>, Error> {
        let mut out = Vec::with_capacity(repeat);
        for _ in 0..repeat {
            let start = Instant::now();
            if record {
                let mut ts = TimeSeries::new(ColumnLayout::for_scenario(&s), s.steps() + 1);
                run_scenario(&s, &RunOptions::default(), &mut ts)?;
                std::hint::black_box(&ts);
            } else {
                run_scenario(&s, &RunOptions::default(), &mut NoRecorder)?;
            }
            out.push(start.elapsed().as_secs_f64());
        }
        Ok(out)
    })
    .py_err(py)
}

impl PyRunResult {
    fn recorded(&self) -> PyResult<&Recorded> {
        self.recorded.as_ref().ok_or_else(|| {
            PyValueError::new_err("this run was not recorded: run it with hauv.run(scenario, record=True)")
        })
    }

    /// The figures of `hauv run`, drawn from the recorded rows.
    fn figures(&self, py: Python<'_>) -> PyResult<Vec<Figure>> {
        let r = self.recorded()?;
        let array = r.array.bind(py).readonly();
        let data = array.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?;
        let sample = plot_sample(&r.layout, data, &r.steps, self.scenario.steps()).py_err(py)?;
        let s = self.scenario.clone();
        py.detach(|| render_all(&sample, &PlotSpec::for_scenario(&s)))
            .map_err(|e| Error::Output { what: "plots".into(), reason: e.to_string() })
            .py_err(py)
    }
}

#[pymethods]
impl PyRunResult {
    /// `{column name: numpy float64 array}` in `timeseries.csv` order, or `None` when the run was
    /// not recorded.
    #[getter]
    fn timeseries(&self, py: Python<'_>) -> Option<Py<PyDict>> {
        self.recorded.as_ref().map(|r| r.dict.clone_ref(py))
    }

    /// The column names of `timeseries`, in order (empty when not recorded).
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.recorded.as_ref().map(|r| r.layout.names()).unwrap_or_default()
    }

    /// Unit, frame and meaning of every column (`timeseries.schema.json`).
    #[getter]
    fn schema(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let layout = ColumnLayout::for_scenario(&self.scenario);
        let v = serde_json::to_value(layout.schema())
            .map_err(|e| Error::Output { what: "schema".into(), reason: e.to_string() })
            .py_err(py)?;
        Ok(crate::convert::json_to_py(py, &v)?.unbind())
    }

    /// The content of `summary.json` as Python dicts and lists.
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyDict> {
        self.summary.clone_ref(py)
    }

    /// The requirement verdicts and the numbers behind them (`summary["requirements"]`), `None`
    /// for an open-loop run.
    #[getter]
    fn requirements(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        match self.summary.bind(py).get_item("requirements")? {
            Some(r) if !r.is_none() => Ok(Some(r.unbind())),
            _ => Ok(None),
        }
    }

    /// Whether every requirement was met (`None` for an open-loop run).
    #[getter]
    fn passed(&self) -> Option<bool> {
        self.summary_rust.requirements_pass()
    }

    /// The time series as a pandas DataFrame (one column per `timeseries` entry, no copy).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let r = self.recorded()?;
        let pd = py
            .import("pandas")
            .map_err(|e| pyo3::exceptions::PyImportError::new_err(format!("Result.to_pandas needs pandas: {e}")))?;
        let kw = PyDict::new(py);
        kw.set_item("copy", false)?;
        Ok(pd.getattr("DataFrame")?.call((r.dict.bind(py),), Some(&kw))?.unbind())
    }

    /// Write the figures of `hauv run` (`<name>.svg` and `<name>.png`) into `dir` (created if
    /// missing); returns the paths written.
    fn plots(&self, py: Python<'_>, dir: PathBuf) -> PyResult<Vec<PathBuf>> {
        let figures = self.figures(py)?;
        py.detach(|| -> Result<Vec<PathBuf>, Error> {
            std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
            let mut out = Vec::with_capacity(2 * figures.len());
            for f in &figures {
                let svg = dir.join(format!("{}.svg", f.name));
                write_atomic(&svg, f.svg.as_bytes())?;
                let png = dir.join(format!("{}.png", f.name));
                write_atomic(&png, &f.png)?;
                out.extend([svg, png]);
            }
            Ok(out)
        })
        .py_err(py)
    }

    /// Write the self-contained `report.html` of `hauv run` to `path`; returns `path`.
    fn report(&self, py: Python<'_>, path: PathBuf) -> PyResult<PathBuf> {
        let figures = self.figures(py)?;
        let s = self.scenario.clone();
        let summary = &self.summary_rust;
        py.detach(|| -> Result<(), Error> {
            let html = render_run_report(&s, summary, &figures);
            write_atomic(&path, html.as_bytes())
        })
        .py_err(py)?;
        Ok(path)
    }

    fn __repr__(&self) -> String {
        let verdict = match self.summary_rust.requirements_pass() {
            Some(true) => "all requirements met",
            Some(false) => "a requirement failed",
            None => "open loop",
        };
        let rows = self.recorded.as_ref().map(|r| r.steps.len()).unwrap_or(0);
        format!("Result(scenario={:?}, {verdict}, {rows} rows)", self.scenario.name)
    }
}

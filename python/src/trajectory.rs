//! `hauv.trajectory(times, values, query_times=q, rest_at=None)`: the minimum-snap trajectory of
//! `hauv trajectory`, built and checked by the same library functions (`cli::trajectory::build_from`,
//! `check_query_times`, `Trajectory::check_samples`), sampled at the query times with the GIL
//! released. Errors name the argument like the command names the JSON key
//! (`hauv.trajectory(): key `times[2]`: ...`).

use std::path::Path;

use hauv::base::error::Error;
use hauv::base::math::all_finite_slice;
use hauv::cli::trajectory::{build_from, check_query_times};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPy;

/// The name errors give as their "file".
pub const ORIGIN: &str = "hauv.trajectory()";

/// Derivative orders returned: position, velocity, acceleration, jerk, snap.
const ORDERS: [&str; 5] = ["p", "v", "a", "j", "s"];

fn arg_error(key: &str, reason: String) -> Error {
    Error::Config(hauv::base::error::ConfigError::new(ORIGIN, key, reason))
}

/// The trajectory through `values` at `times` (s), stopping at `rest_at`, sampled at
/// `query_times`: `{"t": (q,), "p", "v", "a", "j", "s": (q, dims)}` (float64).
#[pyfunction]
#[pyo3(signature = (times, values, query_times, rest_at = None))]
pub fn trajectory<'py>(
    py: Python<'py>,
    times: PyReadonlyArray1<'py, f64>,
    values: PyReadonlyArrayDyn<'py, f64>,
    query_times: PyReadonlyArray1<'py, f64>,
    rest_at: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    // every input is copied while the GIL is held: with it released, another Python thread
    // could write to the caller's arrays during the solve (a numpy borrow does not stop that)
    let times = times.as_array().to_vec();
    let q = query_times.as_array().to_vec();
    let rest = rest_at.map(|r| r.as_array().to_vec()).unwrap_or_default();
    let v = values.as_array();
    let (rows, columns): (usize, Vec<Vec<f64>>) = match *values.shape() {
        [n] => (n, vec![v.iter().copied().collect()]),
        [n, d] => {
            let mut cols = vec![Vec::with_capacity(n); d];
            for row in v.outer_iter() {
                for (c, x) in cols.iter_mut().zip(row.iter()) {
                    c.push(*x);
                }
            }
            (n, cols)
        }
        ref other => {
            return Err(arg_error(
                "values",
                format!("an array of shape {other:?}: give (waypoints,) or (waypoints, dims)"),
            ))
            .py_err(py);
        }
    };
    let out = py
        .detach(|| -> Result<(Vec<f64>, [Vec<f64>; ORDERS.len()]), Error> {
            if q.is_empty() {
                return Err(arg_error("query_times", "is empty: give at least one time".into()));
            }
            let file = Path::new(ORIGIN);
            let (traj, _names) = build_from(file, &[], &times, &columns, rows, &rest)?;
            check_query_times(file, &[], &traj, &q)?;
            let d = traj.dims();
            // derivatives 0..=4 only (5 Horner passes of the 7), written in place: one
            // `[p, v, a, j, s]` per axis and query time
            let mut outs: [Vec<f64>; ORDERS.len()] = std::array::from_fn(|_| vec![0.0; q.len() * d]);
            let [p, v, a, j, s] = &mut outs;
            let mut sampler = traj.sampler();
            let mut buf = vec![[0.0; ORDERS.len()]; d];
            let rows = p.chunks_exact_mut(d).zip(v.chunks_exact_mut(d)).zip(a.chunks_exact_mut(d));
            let rows = rows.zip(j.chunks_exact_mut(d)).zip(s.chunks_exact_mut(d));
            for (&t, ((((p, v), a), j), s)) in q.iter().zip(rows) {
                sampler.eval_n_into::<{ ORDERS.len() }>(t, &mut buf);
                for (axis, d) in buf.iter().enumerate() {
                    (p[axis], v[axis], a[axis], j[axis], s[axis]) = (d[0], d[1], d[2], d[3], d[4]);
                }
            }
            // every number returned must be finite: on the rare failure the library's own check
            // finds the axis, derivative, piece and time (a second pass only then)
            if !outs.iter().all(|o| all_finite_slice(o)) {
                traj.check_samples(&q, ORDERS.len() - 1).map_err(|e| arg_error("values", format!("{e}")))?;
                return Err(arg_error("values", "a sample is not finite".into()));
            }
            Ok((q, outs))
        })
        .py_err(py)?;
    let (q, outs) = out;
    let n = q.len();
    let d = outs[0].len() / n.max(1);
    let dict = PyDict::new(py);
    dict.set_item("t", PyArray1::from_vec(py, q))?;
    for (name, data) in ORDERS.iter().zip(outs) {
        let a =
            Array2::from_shape_vec((n, d), data).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        let a: Bound<'py, PyArray2<f64>> = a.into_pyarray(py);
        dict.set_item(*name, a)?;
    }
    Ok(dict)
}

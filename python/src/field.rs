//! A Python function as an implicit field, evaluated in batches.
//!
//! The oracle gathers independent evaluations (grids, interval ends; see
//! `oracle::implicit::batch`) into one [`BatchField`] call, and each call here
//! is one call of the Python function on a `(k, 3)` float64 array, with the
//! GIL taken for the call only. The first exception the function raises is
//! kept, the run's cancel flag is set, and every later evaluation returns NaN
//! without calling Python; the caller re-raises the exception after the run.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use glam::DVec3;
use numpy::ndarray::Array2;
use numpy::{PyReadonlyArray1, ToPyArray};
use oracle::implicit::BatchField;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// What a run shares with its Python field: the first error, and the flag that stops the run.
#[derive(Default)]
pub(crate) struct FieldState {
    /// The first exception raised by the function (or its bad result).
    pub error: Mutex<Option<PyErr>>,
    /// Set on the first error; the mesher polls it.
    pub cancel: Arc<AtomicBool>,
    /// Calls of the Python function.
    pub calls: std::sync::atomic::AtomicUsize,
}

impl FieldState {
    fn fail(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(e);
        }
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Takes the stored error, if any.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

/// `f` (a Python callable of a `(k, 3)` array returning `k` values) as a batched field.
pub(crate) fn python_field(f: Py<PyAny>, state: Arc<FieldState>) -> BatchField {
    Arc::new(move |points: &[DVec3], out: &mut [f64]| {
        // Cancelled (an earlier error, or Ctrl-C): no more Python calls.
        if state.cancel.load(Ordering::Relaxed) {
            out.fill(f64::NAN);
            return;
        }
        state.calls.fetch_add(1, Ordering::Relaxed);
        let result = Python::attach(|py| evaluate(py, &f, points, out));
        if let Err(e) = result {
            out.fill(f64::NAN);
            state.fail(e);
        }
    })
}

/// One call: `out = f(points)`, checked for its length.
fn evaluate(py: Python<'_>, f: &Py<PyAny>, points: &[DVec3], out: &mut [f64]) -> PyResult<()> {
    let p = Array2::from_shape_fn((points.len(), 3), |(i, k)| points[i][k]);
    let r = f.call1(py, (p.to_pyarray(py),))?;
    let values: PyReadonlyArray1<'_, f64> = r.bind(py).extract().map_err(|_| {
        PyValueError::new_err(format!(
            "the implicit function must return a 1-D float64 array of {} values for a ({}, 3) input",
            points.len(),
            points.len()
        ))
    })?;
    let values = values.as_array();
    if values.len() != out.len() {
        return Err(PyValueError::new_err(format!(
            "the implicit function returned {} values for {} points",
            values.len(),
            out.len()
        )));
    }
    for (o, v) in out.iter_mut().zip(values.iter()) {
        *o = *v;
    }
    Ok(())
}

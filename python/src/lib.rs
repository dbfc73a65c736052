//! The native part of the `surfmesh` Python package (`surfmesh._native`).
//!
//! Every function takes arrays the pure-Python layer has already converted to
//! C-contiguous float64 `(n, 3)` vertices and int64 `(m, 3)` faces, and
//! returns reports as JSON text (the CLI's `--json` objects, built by the same
//! code in `surfmesh_cli`), which the Python layer parses. Errors follow the
//! CLI's exit codes: bad input (2) raises `ValueError`, failures (1)
//! `RuntimeError`, with the CLI's message and hint. No Rust panic crosses into
//! Python: each entry point catches them and raises `RuntimeError`.

mod convert;
mod field;
mod run;

use std::path::{Path, PathBuf};

use numpy::PyReadonlyArray2;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use surfmesh_cli::check::{check_report, Reference};
use surfmesh_cli::error::{CliError, EXIT_INPUT};

use crate::convert::{arrays_to_mesh, mesh_to_arrays, Arrays, ARRAYS_LABEL};

/// A CLI error as the matching Python exception.
pub(crate) fn cli_err(e: CliError) -> PyErr {
    let line = e.line();
    let msg = line.strip_prefix("error: ").unwrap_or(&line).to_string();
    if e.code == EXIT_INPUT {
        PyValueError::new_err(msg)
    } else {
        PyRuntimeError::new_err(msg)
    }
}

/// A meshio error as the matching Python exception (missing file:
/// `FileNotFoundError`; failed write: `OSError`; bad content: `ValueError`).
pub(crate) fn io_err(e: meshio::MeshIoError) -> PyErr {
    match &e {
        meshio::MeshIoError::NotFound { .. } => PyFileNotFoundError::new_err(e.to_string()),
        meshio::MeshIoError::Write { .. } | meshio::MeshIoError::Read { .. } => {
            PyOSError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Runs `f`, turning a panic into `RuntimeError` (a bug: never a crash of the interpreter).
pub(crate) fn no_panic<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(PyRuntimeError::new_err(format!(
            "internal error: {} (please report this bug)",
            panic_message(payload.as_ref())
        ))),
    }
}

/// The text of a panic payload.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Reads a mesh file: `(V, F)`, welded as the CLI welds its input.
#[pyfunction]
fn read<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Arrays<'py>> {
    let mesh = no_panic(|| py.detach(|| meshio::read_mesh(&path)).map_err(io_err))?;
    Ok(mesh_to_arrays(py, &mesh))
}

/// Writes `(V, F)` to a mesh file (format from the extension, atomic).
#[pyfunction]
fn write(
    py: Python<'_>,
    path: PathBuf,
    vertices: PyReadonlyArray2<'_, f64>,
    faces: PyReadonlyArray2<'_, i64>,
) -> PyResult<()> {
    let (positions, triangles) = convert::raw_arrays(&vertices, &faces)?;
    let n = positions.len();
    let mut tris = Vec::with_capacity(triangles.len());
    for (f, t) in triangles.iter().enumerate() {
        if let Some(&v) = t
            .iter()
            .find(|&&v| v < 0 || v as u64 >= n as u64 || v > u32::MAX as i64)
        {
            return Err(PyValueError::new_err(format!(
                "{}: face {f} refers to vertex {v}, but the mesh has only {n} vertices",
                path.display()
            )));
        }
        tris.push(t.map(|v| v as u32));
    }
    let mesh = mesh::TriMesh::new(positions, tris);
    no_panic(|| {
        py.detach(|| meshio::write_mesh(&path, &mesh))
            .map_err(io_err)
    })
}

/// The `surfmesh check --json` report of `(V, F)` as JSON text; with a
/// reference mesh, the two-sided distances to it.
#[pyfunction]
#[pyo3(signature = (vertices, faces, reference=None, samples=20_000))]
fn check(
    py: Python<'_>,
    vertices: PyReadonlyArray2<'_, f64>,
    faces: PyReadonlyArray2<'_, i64>,
    reference: Option<(PyReadonlyArray2<'_, f64>, PyReadonlyArray2<'_, i64>, String)>,
    samples: usize,
) -> PyResult<String> {
    let (mesh, _) = arrays_to_mesh(&vertices, &faces, Path::new(ARRAYS_LABEL))?;
    let reference = match reference {
        Some((rv, rf, name)) => {
            let (m, _) = arrays_to_mesh(&rv, &rf, Path::new(&name))?;
            Some(Reference::Mesh(name, m))
        }
        None => None,
    };
    no_panic(|| {
        py.detach(|| check_report(ARRAYS_LABEL, mesh, reference, samples))
            .map(|v| v.to_string())
            .map_err(cli_err)
    })
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(write, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(run::remesh, m)?)?;
    m.add_function(wrap_pyfunction!(run::mesh_implicit, m)?)?;
    m.add("CANCELLED", surfmesh::CANCELLED)?;
    m.add(
        "BUILTIN_SURFACES",
        oracle::implicit::builtin::NAMES.to_vec(),
    )?;
    Ok(())
}

//! `remesh` and `mesh_implicit`: a meshing run with the GIL released, Ctrl-C
//! and progress handled on the calling thread.
//!
//! The run goes on a scoped thread (on a rayon pool of `threads` workers when
//! given). The calling thread, without the GIL, wakes every 50 ms, takes the
//! GIL to call `PyErr_CheckSignals` (a pending KeyboardInterrupt sets the
//! cancel flag; the mesher stops at its next operation and the exception is
//! raised) and to hand the latest progress counts to the Python callback.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use numpy::{PyArray2, PyReadonlyArray2};
use oracle::implicit::ImplicitSurface;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use surfmesh::{Length, Progress};
use surfmesh_cli::features::{FeatureArg, ImplicitFeatures};
use surfmesh_cli::mesh_cmd::{implicit_job, remesh_job, Job};
use surfmesh_cli::{surfaces, AlgoArg, InputMode, MeshOpts};

use crate::convert::{arrays_to_mesh, mesh_to_arrays, ARRAYS_LABEL};
use crate::field::{python_field, FieldState};
use crate::{cli_err, no_panic, panic_message};

/// What a meshing function returns to the Python layer: `(V, F, report JSON)`.
type Output<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>, String);

/// A length option: a number (model units) or a string such as `"2%"`.
fn length(name: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Length>> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if let Ok(s) = v.extract::<String>() {
        return s
            .parse::<Length>()
            .map(Some)
            .map_err(|e| PyValueError::new_err(format!("{name}: {e}")));
    }
    v.extract::<f64>()
        .map(|x| Some(Length::Absolute(x)))
        .map_err(|_| {
            PyValueError::new_err(format!(
                "{name} must be a number or a percentage string like \"2%\", got {}",
                v.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })
}

/// The CLI's options from the keyword arguments (the Python layer has filled in
/// its defaults and dropped the ones the algorithm does not take).
#[allow(clippy::too_many_arguments)]
fn mesh_opts(
    size: Option<&Bound<'_, PyAny>>,
    distance: Option<&Bound<'_, PyAny>>,
    angle: Option<f64>,
    eps: Option<f64>,
    algorithm: &str,
    lam: Option<f64>,
    min_size: Option<&Bound<'_, PyAny>>,
    max_vertices: Option<usize>,
    threads: Option<usize>,
    seed: u64,
) -> PyResult<MeshOpts> {
    let algo = match algorithm.to_ascii_lowercase().as_str() {
        "delsmsurf1" => AlgoArg::Delsmsurf1,
        "delsmsurf2" => AlgoArg::Delsmsurf2,
        other => {
            return Err(PyValueError::new_err(format!(
                "algorithm must be \"delsmsurf1\" or \"delsmsurf2\", got {other:?}"
            )))
        }
    };
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    Ok(MeshOpts {
        algo,
        angle,
        size: length("size", size)?,
        eps,
        distance: length("distance", distance)?,
        lambda: lam,
        min_size: length("min_size", min_size)?,
        max_vertices,
        threads,
        seed,
        // The notes the CLI prints are in the report; nothing goes to stderr.
        quiet: true,
        json: true,
    })
}

/// Progress counts as the dict the Python callback receives.
fn progress_dict<'py>(py: Python<'py>, p: &Progress) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("phase", p.phase)?;
    d.set_item("vertices", p.vertices)?;
    d.set_item("restricted_facets", p.restricted_facets)?;
    d.set_item("queued", p.queued)?;
    d.set_item("max_vertices", p.max_vertices)?;
    Ok(d)
}

/// Runs `job` without the GIL, watching for Ctrl-C and feeding `progress`.
fn run_job<'py>(
    py: Python<'py>,
    job: &Job,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    state: &FieldState,
) -> PyResult<Output<'py>> {
    let cancel: &AtomicBool = &state.cancel;
    let latest: Mutex<Option<Progress>> = Mutex::new(None);
    let pool = match threads {
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| PyRuntimeError::new_err(format!("cannot start {n} threads: {e}")))?,
        ),
        None => None,
    };
    let mut interrupt: Option<PyErr> = None;
    let result = py.detach(|| {
        std::thread::scope(|scope| {
            // The worker says when it is done, so the wait ends then, not at the next poll.
            let (done, finished) = std::sync::mpsc::channel::<()>();
            let (latest, pool) = (&latest, &pool);
            let worker = scope.spawn(move || {
                let mut on_progress = |p: Progress| {
                    *latest.lock().unwrap_or_else(|e| e.into_inner()) = Some(p);
                };
                let mut go = || job.run(&mut on_progress, Some(cancel));
                let outcome =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match pool {
                        Some(pool) => pool.install(go),
                        None => go(),
                    }));
                // The receiver only goes away after the join below.
                let _ = done.send(());
                outcome
            });
            while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) =
                finished.recv_timeout(Duration::from_millis(50))
            {
                Python::attach(|py| {
                    if interrupt.is_none() {
                        if let Err(e) = py.check_signals() {
                            cancel.store(true, Ordering::Relaxed);
                            interrupt = Some(e);
                        }
                    }
                    let p = latest.lock().unwrap_or_else(|e| e.into_inner()).take();
                    if let (Some(cb), Some(p), None) = (&progress, p, &interrupt) {
                        let r = progress_dict(py, &p).and_then(|d| cb.call1(py, (d,)));
                        if let Err(e) = r {
                            cancel.store(true, Ordering::Relaxed);
                            interrupt = Some(e);
                        }
                    }
                });
            }
            worker.join()
        })
    });
    if let Some(e) = interrupt.or_else(|| state.take_error()) {
        return Err(e);
    }
    let outcome = match result {
        Ok(Ok(outcome)) => outcome,
        Ok(Err(panic)) | Err(panic) => {
            return Err(PyRuntimeError::new_err(format!(
                "internal error: {} (please report this bug)",
                panic_message(panic.as_ref())
            )))
        }
    };
    let (mesh, report) = outcome.map_err(cli_err)?;
    let json = job.report_json(None, &report).to_string();
    let (v, f) = mesh_to_arrays(py, &mesh);
    Ok((v, f, json))
}

/// Remeshes `(V, F)`; see the Python `surfmesh.remesh` for the options.
#[pyfunction]
#[pyo3(signature = (vertices, faces, *, size=None, distance=None, angle=None, eps=None,
    algorithm="delsmsurf1", lam=None, min_size=None, max_vertices=None, input="auto",
    features=None, features_out=None, threads=None, seed=0, allow_open=false, progress=None,
    label=None, feature_scale=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn remesh<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    size: Option<&Bound<'py, PyAny>>,
    distance: Option<&Bound<'py, PyAny>>,
    angle: Option<f64>,
    eps: Option<f64>,
    algorithm: &str,
    lam: Option<f64>,
    min_size: Option<&Bound<'py, PyAny>>,
    max_vertices: Option<usize>,
    input: &str,
    features: Option<String>,
    features_out: Option<std::path::PathBuf>,
    threads: Option<usize>,
    seed: u64,
    allow_open: bool,
    progress: Option<Py<PyAny>>,
    label: Option<String>,
    feature_scale: Option<&Bound<'py, PyAny>>,
) -> PyResult<Output<'py>> {
    let feature_scale = length("feature_scale", feature_scale)?;
    let opts = mesh_opts(
        size,
        distance,
        angle,
        eps,
        algorithm,
        lam,
        min_size,
        max_vertices,
        threads,
        seed,
    )?;
    let mode = match input {
        "exact" => InputMode::Exact,
        "solid" => InputMode::Solid,
        "auto" => InputMode::Auto,
        other => {
            return Err(PyValueError::new_err(format!(
                "input must be \"exact\", \"solid\" or \"auto\", got {other:?}"
            )))
        }
    };
    let features = feature_arg(features)?;
    let label = label.unwrap_or_else(|| ARRAYS_LABEL.to_string());
    let (mesh, read) = arrays_to_mesh(&vertices, &faces, Path::new(&label))?;
    let job = no_panic(|| {
        py.detach(|| {
            remesh_job(
                mesh,
                &read,
                Path::new(&label),
                &opts,
                allow_open,
                mode,
                features.as_ref(),
                feature_scale,
                features_out.as_deref(),
            )
        })
        .map_err(cli_err)
    })?;
    run_job(py, &job, threads, progress, &FieldState::default())
}

/// Meshes an implicit surface: `spec` (a built-in name or an expression) or
/// `function` (a Python callable over `(k, 3)` arrays) inside `bbox`.
#[pyfunction]
#[pyo3(signature = (spec=None, function=None, *, bbox=None, size=None, distance=None,
    angle=None, eps=None, algorithm="delsmsurf1", lam=None, min_size=None, max_vertices=None,
    features=None, features_out=None, threads=None, seed=0, progress=None, name=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn mesh_implicit<'py>(
    py: Python<'py>,
    spec: Option<String>,
    function: Option<Py<PyAny>>,
    bbox: Option<[f64; 6]>,
    size: Option<&Bound<'py, PyAny>>,
    distance: Option<&Bound<'py, PyAny>>,
    angle: Option<f64>,
    eps: Option<f64>,
    algorithm: &str,
    lam: Option<f64>,
    min_size: Option<&Bound<'py, PyAny>>,
    max_vertices: Option<usize>,
    features: Option<String>,
    features_out: Option<std::path::PathBuf>,
    threads: Option<usize>,
    seed: u64,
    progress: Option<Py<PyAny>>,
    name: Option<String>,
) -> PyResult<Output<'py>> {
    let opts = mesh_opts(
        size,
        distance,
        angle,
        eps,
        algorithm,
        lam,
        min_size,
        max_vertices,
        threads,
        seed,
    )?;
    let requested = feature_arg(features)?;
    let bbox_text = bbox.map(|b| b.map(|x| x.to_string()).join(","));
    let state = Arc::new(FieldState::default());
    let job = match (spec, function) {
        (Some(spec), None) => no_panic(|| {
            py.detach(|| {
                let surface = surfaces::implicit(&spec, bbox_text.as_deref())?;
                let features = ImplicitFeatures {
                    requested,
                    write_to: features_out,
                    ..ImplicitFeatures::for_spec(&spec)
                };
                implicit_job(surface, &spec, &opts, &features)
            })
            .map_err(cli_err)
        })?,
        (None, Some(f)) => {
            let Some(text) = bbox_text else {
                return Err(PyValueError::new_err(
                    "a Python function needs a bounding box: bbox=(xmin, ymin, zmin, xmax, ymax, zmax)",
                ));
            };
            let aabb = surfaces::parse_bbox(&text).map_err(cli_err)?;
            let field = python_field(f, Arc::clone(&state));
            let name = name.unwrap_or_else(|| "<python function>".into());
            let built = py.detach(|| {
                let surface = ImplicitSurface::from_batch_field(field, aabb);
                surfaces::check_closed_in_bbox(&surface, "function")?;
                let features = ImplicitFeatures {
                    requested,
                    write_to: features_out,
                    ..Default::default()
                };
                implicit_job(surface, &name, &opts, &features)
            });
            if let Some(e) = state.take_error() {
                return Err(e);
            }
            built.map_err(cli_err)?
        }
        _ => {
            return Err(PyValueError::new_err(
                "give exactly one of a surface name/expression and a function",
            ))
        }
    };
    run_job(py, &job, threads, progress, &state)
}

/// `features` as the CLI's `--features`: an angle, "off" or a polylines file.
fn feature_arg(features: Option<String>) -> PyResult<Option<FeatureArg>> {
    features
        .map(|f| f.parse::<FeatureArg>())
        .transpose()
        .map_err(|e| PyValueError::new_err(format!("features: {e}")))
}

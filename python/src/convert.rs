//! numpy arrays to meshes and back.

use std::path::Path;

use glam::DVec3;
use numpy::ndarray::Array2;
use numpy::{PyArray2, PyReadonlyArray2, ToPyArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::io_err;

/// What error messages call a mesh given as arrays.
pub(crate) const ARRAYS_LABEL: &str = "vertices/faces";

/// Positions and raw (unchecked) index triples of `(n, 3)` arrays.
pub(crate) fn raw_arrays(
    vertices: &PyReadonlyArray2<'_, f64>,
    faces: &PyReadonlyArray2<'_, i64>,
) -> PyResult<(Vec<DVec3>, Vec<[i64; 3]>)> {
    let v = vertices.as_array();
    let f = faces.as_array();
    if v.ncols() != 3 {
        return Err(PyValueError::new_err(format!(
            "vertices must have shape (n, 3), got (n, {})",
            v.ncols()
        )));
    }
    if f.ncols() != 3 {
        return Err(PyValueError::new_err(format!(
            "faces must have shape (m, 3) (triangles), got (m, {})",
            f.ncols()
        )));
    }
    let positions = v
        .rows()
        .into_iter()
        .map(|r| DVec3::new(r[0], r[1], r[2]))
        .collect();
    let triangles = f.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
    Ok((positions, triangles))
}

/// A checked, welded mesh from arrays, as the CLI would read the same data
/// from a file (same weld tolerance, same messages with `label` for the file).
pub(crate) fn arrays_to_mesh(
    vertices: &PyReadonlyArray2<'_, f64>,
    faces: &PyReadonlyArray2<'_, i64>,
    label: &Path,
) -> PyResult<(mesh::TriMesh, meshio::ReadReport)> {
    let (positions, triangles) = raw_arrays(vertices, faces)?;
    meshio::mesh_from_arrays(
        label,
        positions,
        &triangles,
        &meshio::ReadOptions::default(),
    )
    .map_err(io_err)
}

/// `(V, F)` as numpy arrays.
pub(crate) type Arrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// `(V, F)`: float64 `(n, 3)` and int64 `(m, 3)` arrays of a mesh.
pub(crate) fn mesh_to_arrays<'py>(py: Python<'py>, mesh: &mesh::TriMesh) -> Arrays<'py> {
    let v = Array2::from_shape_fn((mesh.positions.len(), 3), |(i, k)| mesh.positions[i][k]);
    let f = Array2::from_shape_fn((mesh.triangles.len(), 3), |(i, k)| {
        i64::from(mesh.triangles[i][k])
    });
    (v.to_pyarray(py), f.to_pyarray(py))
}

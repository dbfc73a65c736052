"""surfmesh: restricted Delaunay surface meshing from Python.

numpy in, numpy out. Every run returns a closed, manifold mesh whose triangles
meet the angle bound (up to 30 degrees), or says in its report why not:

>>> import surfmesh
>>> V, F, report = surfmesh.mesh_implicit("torus", size=0.1, distance=0.01)
>>> report["genus"], report["closed"], report["min_angle_deg"] >= 30
(1, True, True)

The meshing runs in Rust with the GIL released; Ctrl-C stops it. Bad input
raises ``ValueError`` (with the command line's message), a failed run
``RuntimeError``, and a run that stopped early (vertex budget) returns with
``report["complete"] == False`` and a ``RuntimeWarning``.
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from typing import Any, Callable, Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._batch import batch

__all__ = [
    "remesh",
    "mesh_implicit",
    "check",
    "read",
    "write",
    "remesh_trimesh",
    "batch",
    "BUILTIN_SURFACES",
]

__version__ = "0.1.0"

#: Names of the built-in implicit surfaces (``surfmesh implicit --list``).
BUILTIN_SURFACES: Tuple[str, ...] = tuple(_native.BUILTIN_SURFACES)

Length = Union[float, int, str]
Progress = Union[None, bool, Callable[[Dict[str, Any]], Any]]
Features = Union[None, bool, float, int, str, "os.PathLike[str]"]


def _vertices(vertices: Any, name: str = "vertices") -> np.ndarray:
    """``vertices`` as a C-contiguous float64 (n, 3) array, or ValueError."""
    try:
        a = np.asarray(vertices)
    except Exception as e:  # ragged lists and the like
        raise ValueError(f"{name} must be an (n, 3) array of numbers: {e}") from None
    if a.dtype.kind not in "fiu" or a.dtype.kind == "b":
        raise ValueError(f"{name} must be an (n, 3) array of numbers, got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3), got {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float64)


def _faces(faces: Any, name: str = "faces") -> np.ndarray:
    """``faces`` as a C-contiguous int64 (m, 3) array, or ValueError."""
    try:
        a = np.asarray(faces)
    except Exception as e:
        raise ValueError(f"{name} must be an (m, 3) integer array: {e}") from None
    if a.dtype.kind not in "iu":
        if a.dtype.kind == "f" and a.size and np.all(np.isfinite(a)) and np.all(a == np.round(a)):
            a = a.astype(np.int64)
        else:
            raise ValueError(f"{name} must be an (m, 3) integer array of vertex indices, got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must have shape (m, 3) (triangles), got {a.shape}")
    if a.dtype == np.uint64 and a.size and a.max() > np.iinfo(np.int64).max:
        raise ValueError(f"{name}: index {a.max()} is out of range")
    return np.ascontiguousarray(a, dtype=np.int64)


def _mesh_arrays(vertices: Any, faces: Any) -> Tuple[np.ndarray, np.ndarray]:
    V, F = _vertices(vertices), _faces(faces)
    if len(F) == 0:
        raise ValueError(f"the mesh is empty: faces has no triangles ({len(V)} vertices)")
    return V, F


def _length(name: str, value: Optional[Length]) -> Optional[Union[float, str]]:
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f'{name} must be a number or a percentage string like "2%", got {value!r}')
    return float(value)


def _features(features: Features) -> Optional[str]:
    """``features`` as the command line's ``--features`` value."""
    if features is None:
        return None
    if features is False:
        return "off"
    if isinstance(features, bool):
        raise ValueError('features must be None, "off"/False, an angle in degrees, or a polylines file')
    if isinstance(features, (int, float, np.integer, np.floating)):
        return repr(float(features))
    if isinstance(features, (str, os.PathLike)):
        return os.fspath(features)
    raise ValueError(f'features must be None, "off"/False, an angle in degrees, or a polylines file, got {features!r}')


def _progress_callback(progress: Progress) -> Tuple[Optional[Callable[[Dict[str, Any]], Any]], Any]:
    """The callback handed to the native run, and a bar to close afterwards."""
    if callable(progress):
        return progress, None
    if progress is False:
        return None, None
    try:
        from tqdm.auto import tqdm  # type: ignore[import-not-found]
    except ImportError:
        tqdm = None
    if progress is None and (tqdm is None or not sys.stderr.isatty()):
        return None, None
    if tqdm is None:  # progress=True without tqdm: one line on stderr
        def line(p: Dict[str, Any]) -> None:
            print(f"\r{p['phase']}: {p['vertices']} vertices, {p['queued']} queued", end="", file=sys.stderr)
        return line, None
    bar = tqdm(total=None, unit=" vertices", desc="meshing", leave=False)

    def update(p: Dict[str, Any]) -> None:
        bar.set_description(p["phase"])
        bar.update(p["vertices"] - bar.n)
        bar.set_postfix(queued=p["queued"], refresh=False)

    return update, bar


def _options(kw: Dict[str, Any]) -> Dict[str, Any]:
    """The native keyword arguments: the CLI's flags with the CLI's rule that an
    option the algorithm ignores is refused (angle/lam left at their defaults
    are simply not passed)."""
    features = _features(kw.pop("features", None))
    if features is not None:
        kw["features"] = features
    algorithm = str(kw.get("algorithm", "delsmsurf1")).lower()
    angle, lam = kw.pop("angle", 30.0), kw.pop("lam", 0.3)
    out = dict(kw)
    if algorithm == "delsmsurf1" or angle != 30.0:
        out["angle"] = None if angle is None else float(angle)
    if algorithm == "delsmsurf2" or lam != 0.3:
        out["lam"] = None if lam is None else float(lam)
    for name in ("size", "distance", "min_size"):
        out[name] = _length(name, out.get(name))
    if out.get("eps") is not None:
        out["eps"] = float(out["eps"])
    return out


def _finish(result: Tuple[np.ndarray, np.ndarray, str], bar: Any) -> Tuple[np.ndarray, np.ndarray, Dict[str, Any]]:
    if bar is not None:
        bar.close()
    V, F, text = result
    report = json.loads(text)
    if not report.get("complete", True):
        warnings.warn(
            f"surfmesh stopped early ({report.get('stop_reason') or 'no reason given'}); "
            "the mesh is incomplete (report['complete'] is False)",
            RuntimeWarning,
            stacklevel=3,
        )
    return V, F, report


def remesh(
    vertices: Any,
    faces: Any,
    *,
    size: Optional[Length] = None,
    distance: Optional[Length] = None,
    angle: float = 30.0,
    eps: Optional[float] = None,
    algorithm: str = "delsmsurf1",
    lam: float = 0.3,
    min_size: Optional[Length] = None,
    max_vertices: Optional[int] = None,
    features: Features = None,
    features_out: Optional[Union[str, "os.PathLike[str]"]] = None,
    feature_scale: Optional[Length] = None,
    input: str = "auto",
    threads: Optional[int] = None,
    seed: int = 0,
    allow_open: bool = False,
    progress: Progress = None,
) -> Tuple[np.ndarray, np.ndarray, Dict[str, Any]]:
    """Remesh a triangle mesh; the options are ``surfmesh remesh``'s flags.

    ``vertices`` (n, 3) numbers and ``faces`` (m, 3) integer indices (converted
    to float64/int64; other shapes or dtypes raise ValueError). Lengths
    (``size``, ``distance``, ``min_size``) are model units or strings such as
    ``"2%"`` of the bounding-box diagonal; without size and distance the
    defaults are 2% and 0.1%. ``features`` selects the sharp creases kept by
    protecting balls, as ``--features``: None is the command line's default
    (creases sharper than 60 degrees are protected with ``delsmsurf1``),
    ``"off"``/False none, a number another angle, a path a polylines file;
    ``features_out`` writes the protected curves there (CGAL's polylines
    format); ``feature_scale``, a length, protects only the detected creases
    it resolves, as ``--feature-scale`` (for noisy scans; default: the size bound when
    most of the detected creases' length is in pieces smaller than it, else all; ``0``: all). ``input``: ``"auto"`` (the default, as in the
    CLI) meshes a clean mesh itself and the boundary of the winding-number
    solid of one that is open, non-manifold or self-intersecting (its creases
    protected); ``"exact"`` refuses such a mesh with its defects listed;
    ``"solid"`` always meshes the solid. ``threads``
    defaults to all cores. ``progress``: None shows a tqdm bar on a terminal
    when tqdm is installed, True always, False never; a callable receives a
    dict of counts a few times a second.

    Returns ``(V, F, report)``: float64 (n, 3), int64 (m, 3), and the dict of
    ``surfmesh remesh --json`` (``output`` is None).
    """
    V, F = _mesh_arrays(vertices, faces)
    opts = _options(dict(size=size, distance=distance, angle=angle, eps=eps, algorithm=algorithm,
                         lam=lam, min_size=min_size, max_vertices=max_vertices, features=features,
                         threads=threads, seed=seed))
    callback, bar = _progress_callback(progress)
    try:
        if features_out is not None:
            opts["features_out"] = os.fspath(features_out)
        if feature_scale is not None:
            opts["feature_scale"] = feature_scale
        result = _native.remesh(V, F, input=input, allow_open=allow_open, progress=callback, **opts)
    except BaseException:
        if bar is not None:
            bar.close()
        raise
    return _finish(result, bar)


def mesh_implicit(
    surface: Union[str, Callable[[np.ndarray], Any]],
    *,
    bbox: Optional[Sequence[float]] = None,
    size: Optional[Length] = None,
    distance: Optional[Length] = None,
    angle: float = 30.0,
    eps: Optional[float] = None,
    algorithm: str = "delsmsurf1",
    lam: float = 0.3,
    min_size: Optional[Length] = None,
    max_vertices: Optional[int] = None,
    features: Features = None,
    features_out: Optional[Union[str, "os.PathLike[str]"]] = None,
    threads: Optional[int] = None,
    seed: int = 0,
    progress: Progress = None,
) -> Tuple[np.ndarray, np.ndarray, Dict[str, Any]]:
    """Mesh the implicit surface f = 0 (f < 0 inside).

    ``surface`` is a built-in name (``BUILTIN_SURFACES``), an expression in
    x, y, z such as ``"x^2 + y^2 + z^2 - 1"`` (needs ``bbox``), or a Python
    function taking a (k, 3) float64 array of points and returning k values
    (needs ``bbox``). The oracle gathers its evaluations into batches (whole
    grids at once, both ends of each interval together), so the function is
    called far fewer times than there are evaluations; an exception it raises
    stops the run and is re-raised here. ``bbox`` is
    ``(xmin, ymin, zmin, xmax, ymax, zmax)``. ``features``: None protects the
    creases of the built-ins that are SDF/CSG trees (``cube-minus-sphere``) at
    60 degrees, nothing otherwise; a polylines file works for any surface, an
    angle only for a tree. Other options as in :func:`remesh`.
    """
    opts = _options(dict(size=size, distance=distance, angle=angle, eps=eps, algorithm=algorithm,
                         lam=lam, min_size=min_size, max_vertices=max_vertices, features=features,
                         threads=threads, seed=seed))
    if features_out is not None:
        opts["features_out"] = os.fspath(features_out)
    if bbox is not None:
        b = np.asarray(bbox, dtype=np.float64).reshape(-1)
        if b.shape != (6,):
            raise ValueError(f"bbox must be 6 numbers (xmin, ymin, zmin, xmax, ymax, zmax), got {len(b)}")
        opts["bbox"] = [float(x) for x in b]
    callback, bar = _progress_callback(progress)
    try:
        if isinstance(surface, str):
            result = _native.mesh_implicit(surface, progress=callback, **opts)
        elif callable(surface):
            result = _native.mesh_implicit(
                None, _vectorised(surface), progress=callback,
                name=getattr(surface, "__name__", "<python function>"), **opts)
        else:
            raise ValueError(f"surface must be a name, an expression or a function, got {type(surface).__name__}")
    except BaseException:
        if bar is not None:
            bar.close()
        raise
    return _finish(result, bar)


def _vectorised(f: Callable[[np.ndarray], Any]) -> Callable[[np.ndarray], np.ndarray]:
    """``f`` with its result checked and made a contiguous float64 vector."""
    def call(points: np.ndarray) -> np.ndarray:
        values = np.asarray(f(points), dtype=np.float64)
        if values.shape not in ((len(points),), (len(points), 1)):
            raise ValueError(
                f"the implicit function returned shape {values.shape} for points of shape "
                f"{points.shape}; it must return one value per point, shape ({len(points)},)")
        return np.ascontiguousarray(values.reshape(-1))
    return call


def check(vertices: Any, faces: Any, reference: Any = None, *, samples: int = 20_000) -> Dict[str, Any]:
    """The ``surfmesh check --json`` report of a mesh: topology, quality,
    defects, and with ``reference`` (a ``(V, F)`` pair or a mesh file path)
    the two-sided Hausdorff and RMS distances."""
    V, F = _mesh_arrays(vertices, faces)
    ref = None
    if reference is not None:
        if isinstance(reference, (str, os.PathLike)):
            rv, rf = read(reference)
            ref = (rv, rf, os.fspath(reference))
        else:
            rv, rf = reference
            ref = (_vertices(rv, "reference vertices"), _faces(rf, "reference faces"), "reference")
    return json.loads(_native.check(V, F, ref, samples))


def read(path: Union[str, "os.PathLike[str]"]) -> Tuple[np.ndarray, np.ndarray]:
    """Read a mesh file (OBJ, glTF/GLB, PLY, OFF, STL): ``(V, F)``, welded as
    the CLI welds its inputs."""
    return _native.read(os.fspath(path))


def write(path: Union[str, "os.PathLike[str]"], vertices: Any, faces: Any) -> None:
    """Write a mesh file; the format follows the extension (atomic write)."""
    V, F = _mesh_arrays(vertices, faces)
    _native.write(os.fspath(path), V, F)


def remesh_trimesh(mesh: Any, **kw: Any) -> Any:
    """Remesh a ``trimesh.Trimesh``: returns a new Trimesh with the report in
    ``result.metadata["surfmesh"]``. Needs trimesh (not a dependency of surfmesh)."""
    try:
        import trimesh  # type: ignore[import-not-found]
    except ImportError:
        raise ImportError("remesh_trimesh needs trimesh: pip install trimesh") from None
    V, F, report = remesh(np.asarray(mesh.vertices), np.asarray(mesh.faces), **kw)
    out = trimesh.Trimesh(vertices=V, faces=F, process=False)
    out.metadata["surfmesh"] = report
    return out

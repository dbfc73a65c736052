"""The built-in implicit surfaces (f < 0 inside), with analytic gradients.

Formulas: /work/shared/anchors/cgal/README.md (the same as the Rust built-ins
`oracle::implicit::builtin::{sphere, torus, genus2, tanglecube}`).
Also: Newton projection onto f = 0 and sampling of the zero set.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Implicit:
    """An implicit surface: value f, gradient, and a box that contains the zero set."""

    name: str
    f: Callable[[np.ndarray], np.ndarray]
    grad: Callable[[np.ndarray], np.ndarray]
    bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    genus: int
    components: int


def _sphere_f(p):
    return np.einsum("ij,ij->i", p, p) - 1.0


def _sphere_g(p):
    return 2.0 * p


_R, _r = 1.0, 0.35


def _torus_f(p):
    q = np.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2)
    return (q - _R) ** 2 + p[:, 2] ** 2 - _r**2


def _torus_g(p):
    q = np.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2)
    qs = np.where(q > 0, q, 1.0)
    s = 2.0 * (q - _R) / qs
    return np.stack([s * p[:, 0], s * p[:, 1], 2.0 * p[:, 2]], axis=1)


def _torus_sdf(u, y, z):
    """Torus SDF t(u) = sqrt((sqrt(u^2+y^2) - 1)^2 + z^2) - 0.35 and its gradient in (u, y, z)."""
    q = np.sqrt(u * u + y * y)
    qs = np.where(q > 0, q, 1.0)
    w = np.sqrt((q - _R) ** 2 + z * z)
    ws = np.where(w > 0, w, 1.0)
    t = w - _r
    dq = (q - _R) / ws
    g = np.stack([dq * u / qs, dq * y / qs, z / ws], axis=1)
    return t, g


_K = 0.1


def _genus2_parts(p):
    a, ga = _torus_sdf(p[:, 0] - 1.1, p[:, 1], p[:, 2])
    b, gb = _torus_sdf(p[:, 0] + 1.1, p[:, 1], p[:, 2])
    m = np.minimum(a, b)
    # f = -k ln(e^{-a/k} + e^{-b/k}) = m - k ln(1 + e^{-|a-b|/k})
    f = m - _K * np.log1p(np.exp(-np.abs(a - b) / _K))
    ea = np.exp(-(a - m) / _K)
    eb = np.exp(-(b - m) / _K)
    wa = ea / (ea + eb)
    return f, wa[:, None] * ga + (1.0 - wa)[:, None] * gb


def _genus2_f(p):
    return _genus2_parts(p)[0]


def _genus2_g(p):
    return _genus2_parts(p)[1]


def _tangle_f(p):
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    return x**4 - 5 * x**2 + y**4 - 5 * y**2 + z**4 - 5 * z**2 + 11.8


def _tangle_g(p):
    return 4 * p**3 - 10 * p


def _two_spheres_f(p):
    q = p - np.array([3.0, 0.0, 0.0])
    return np.minimum(np.einsum("ij,ij->i", p, p), np.einsum("ij,ij->i", q, q)) - 1.0


def _two_spheres_g(p):
    q = p - np.array([3.0, 0.0, 0.0])
    first = np.einsum("ij,ij->i", p, p) <= np.einsum("ij,ij->i", q, q)
    return 2.0 * np.where(first[:, None], p, q)


def _box_parts(p, h):
    """The box SDF (half extents h, at the origin) and its gradient."""
    q = np.abs(p) - h
    outside = np.maximum(q, 0.0)
    norm = np.linalg.norm(outside, axis=1)
    inside = np.minimum(q.max(axis=1), 0.0)
    g_out = np.sign(p) * outside / np.where(norm > 0, norm, 1.0)[:, None]
    axis = np.argmax(q, axis=1)
    g_in = np.zeros_like(p)
    g_in[np.arange(len(p)), axis] = np.sign(p[np.arange(len(p)), axis])
    return norm + inside, np.where((norm > 0)[:, None], g_out, g_in)


def _cube_minus_sphere_parts(p):
    """max(box(p, 0.8), 1 - |p|): the CLI built-in cube-minus-sphere (Sdf::cuboid(0.8) minus
    Sdf::sphere(1.0)), value and gradient."""
    b, gb = _box_parts(p, 0.8)
    r = np.linalg.norm(p, axis=1)
    s = 1.0 - r
    gs = -p / np.where(r > 0, r, 1.0)[:, None]
    first = b >= s
    return np.where(first, b, s), np.where(first[:, None], gb, gs)


def _cube_minus_sphere_f(p):
    return _cube_minus_sphere_parts(p)[0]


def _cube_minus_sphere_g(p):
    return _cube_minus_sphere_parts(p)[1]


def _drilled_block_parts(p):
    """max(max(|x|,|y|,|z|) - 0.5, 0.2 - rho_xy, 0.2 - rho_yz, 0.2 - rho_xz): a half-unit
    cube drilled through along the three axes by holes of radius 0.2, value and gradient."""
    ap = np.abs(p)
    axis = np.argmax(ap, axis=1)
    rows = np.arange(len(p))
    values = [ap.max(axis=1) - 0.5]
    grads = [np.zeros_like(p)]
    grads[0][rows, axis] = np.sign(p[rows, axis])
    for i, j in ((0, 1), (1, 2), (0, 2)):
        rho = np.hypot(p[:, i], p[:, j])
        g = np.zeros_like(p)
        safe = np.where(rho > 0, rho, 1.0)
        g[:, i], g[:, j] = -p[:, i] / safe, -p[:, j] / safe
        values.append(0.2 - rho)
        grads.append(g)
    values, grads = np.stack(values, axis=1), np.stack(grads, axis=1)
    k = np.argmax(values, axis=1)
    return values[rows, k], grads[rows, k]


def _drilled_block_f(p):
    return _drilled_block_parts(p)[0]


def _drilled_block_g(p):
    return _drilled_block_parts(p)[1]


BUILTINS: dict[str, Implicit] = {
    "sphere": Implicit("sphere", _sphere_f, _sphere_g, ((-1.0,) * 3, (1.0,) * 3), 0, 1),
    "torus": Implicit("torus", _torus_f, _torus_g, ((-1.35, -1.35, -0.35), (1.35, 1.35, 0.35)), 1, 1),
    "genus2": Implicit("genus2", _genus2_f, _genus2_g, ((-2.5, -1.4, -0.45), (2.5, 1.4, 0.45)), 2, 1),
    "tanglecube": Implicit("tanglecube", _tangle_f, _tangle_g, ((-2.3,) * 3, (2.3,) * 3), 5, 1),
}


# Surfaces the CLI meshes from an expression (not CLI built-ins); the corpus names them as `reference`.
EXTRA: dict[str, Implicit] = {
    # min(x^2+y^2+z^2-1, (x-3)^2+y^2+z^2-1): two unit spheres, 2 components
    "two_spheres": Implicit("two_spheres", _two_spheres_f, _two_spheres_g, ((-1.0, -1.0, -1.0), (4.0, 1.0, 1.0)), 0, 2),
    # The CLI built-in cube-minus-sphere (an SDF tree, its creases protected): the cube's 12
    # edges around one cavity that opens through the 6 faces, genus 5.
    "cube_minus_sphere": Implicit("cube_minus_sphere", _cube_minus_sphere_f, _cube_minus_sphere_g, ((-0.8,) * 3, (0.8,) * 3), 5, 1),
    # A CSG part written as an expression (its creases found where its max switches): a cube
    # drilled along the three axes, genus 5.
    "drilled_block": Implicit("drilled_block", _drilled_block_f, _drilled_block_g, ((-0.5,) * 3, (0.5,) * 3), 5, 1),
}
ALL: dict[str, Implicit] = {**BUILTINS, **EXTRA}


def get(name: str) -> Implicit:
    """The built-in implicit surface called `name` (KeyError with the known names otherwise)."""
    try:
        return ALL[name]
    except KeyError:
        raise KeyError(f"unknown implicit {name!r}; known: {', '.join(sorted(ALL))}") from None


def first_order_distance(imp: Implicit, p: np.ndarray) -> np.ndarray:
    """|f| / |grad f|: the first-order estimate of the distance to f = 0."""
    g = np.linalg.norm(imp.grad(p), axis=1)
    return np.abs(imp.f(p)) / np.maximum(g, 1e-300)


def project(imp: Implicit, p: np.ndarray, iters: int = 50, tol: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """Newton projection onto f = 0 along the gradient: x <- x - f grad / |grad|^2.

    Returns (points, converged).  Steps are clamped to a quarter of the bbox
    diagonal so a point near a critical point cannot jump away.
    """
    x = np.array(p, dtype=np.float64, copy=True)
    lo, hi = np.array(imp.bbox[0]), np.array(imp.bbox[1])
    max_step = 0.25 * float(np.linalg.norm(hi - lo))
    active = np.ones(len(x), dtype=bool)
    for _ in range(iters):
        idx = np.nonzero(active)[0]
        if idx.size == 0:
            break
        xa = x[idx]
        fv = imp.f(xa)
        g = imp.grad(xa)
        gg = np.einsum("ij,ij->i", g, g)
        step = (fv / np.maximum(gg, 1e-300))[:, None] * g
        n = np.linalg.norm(step, axis=1)
        scale = np.where(n > max_step, max_step / np.maximum(n, 1e-300), 1.0)
        x[idx] = xa - step * scale[:, None]
        done = n < tol
        active[idx[done]] = False
    fin = first_order_distance(imp, x)
    converged = np.isfinite(fin) & (fin < 1e-9)
    return x, converged


def surface_samples(imp: Implicit, target: int = 150_000, seed: int = 0) -> np.ndarray:
    """Points on f = 0 covering the whole zero set.

    A jittered grid of the (slightly enlarged) bbox with cell h is evaluated;
    grid points whose first-order distance is below h are projected.  Every
    surface point has a grid point within h*sqrt(3)/2, so the samples cover the
    surface at a spacing of about 2h whatever the mesh under test looks like.
    h is chosen for about `target` samples (at most 1e7 grid cells).
    """
    rng = np.random.default_rng(seed)
    lo = np.array(imp.bbox[0]) - 0.05
    hi = np.array(imp.bbox[1]) + 0.05
    ext = hi - lo

    def band(h: float) -> np.ndarray:
        n = np.maximum(np.ceil(ext / h).astype(int), 2)
        out = []
        # Slab by slab in x to bound memory.
        ys = lo[1] + (np.arange(n[1]) + 0.5) * h
        zs = lo[2] + (np.arange(n[2]) + 0.5) * h
        Y, Z = np.meshgrid(ys, zs, indexing="ij")
        Y = Y.ravel()
        Z = Z.ravel()
        for i in range(n[0]):
            x = lo[0] + (i + 0.5) * h
            P = np.stack([np.full(Y.shape, x), Y, Z], axis=1)
            P += rng.uniform(-0.25 * h, 0.25 * h, P.shape)
            d = first_order_distance(imp, P)
            out.append(P[d < h])
        return np.concatenate(out, axis=0) if out else np.zeros((0, 3))

    # Pilot pass at a coarse cell to estimate the area, then the real pass.
    h0 = float(ext.max()) / 60.0
    pilot = band(h0)
    area = max(len(pilot) * h0 * h0 / 2.0, 1e-6)  # band of width 2h0 holds area*2h0/h0^3 points
    # band count ~ 2 area / h^2; at most ~1e7 grid cells in all
    h = max(np.sqrt(2.0 * area / target), float(np.prod(ext) / 1e7) ** (1.0 / 3.0))
    pts = band(h)
    proj, ok = project(imp, pts)
    return proj[ok]

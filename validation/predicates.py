"""Exact-sign geometric predicates, vectorised over numpy arrays.

Each predicate first evaluates in float64 with Shewchuk's static error bound
("stage A" filter); rows whose sign is not certain are recomputed exactly with
Python integers (every double is an integer times a power of two, so a
common shift turns a row into exact integer arithmetic).  The signs are thus
exact for the doubles given, like CGAL's exact-predicates kernel.
"""

from __future__ import annotations

import numpy as np

_EPS = 2.0**-53
# Shewchuk, "Adaptive precision floating-point arithmetic and fast robust
# geometric predicates" (1997): ccwerrboundA and o3derrboundA, doubled for margin.
_O2D_BOUND = 2.0 * (3.0 + 16.0 * _EPS) * _EPS
_O3D_BOUND = 2.0 * (7.0 + 56.0 * _EPS) * _EPS


def _to_exact_ints(rows: np.ndarray) -> list[list[int]]:
    """Rows of doubles -> rows of Python ints, each row scaled by its own power of two."""
    mant, expo = np.frexp(rows)
    m_int = (mant * 2.0**53).astype(np.int64)
    expo = expo.astype(np.int64) - 53
    big = np.iinfo(np.int64).max
    shift = np.where(m_int != 0, expo, big).min(axis=1)
    shift = np.where(shift == big, 0, shift)
    rel = expo - shift[:, None]
    out = []
    for mi, ri in zip(m_int.tolist(), rel.tolist()):
        out.append([m << r if m != 0 else 0 for m, r in zip(mi, ri)])
    return out


def _sign(x: int) -> int:
    return (x > 0) - (x < 0)


def orient3d(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Exact sign of det[a-d; b-d; c-d] for rows of (n,3) arrays; int8 array in {-1,0,1}."""
    a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
    c = np.asarray(c, dtype=np.float64).reshape(-1, 3)
    d = np.asarray(d, dtype=np.float64).reshape(-1, 3)
    n = a.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int8)
    ad = a - d
    bd = b - d
    cd = c - d
    bdxcdy = bd[:, 0] * cd[:, 1]
    cdxbdy = cd[:, 0] * bd[:, 1]
    cdxady = cd[:, 0] * ad[:, 1]
    adxcdy = ad[:, 0] * cd[:, 1]
    adxbdy = ad[:, 0] * bd[:, 1]
    bdxady = bd[:, 0] * ad[:, 1]
    det = ad[:, 2] * (bdxcdy - cdxbdy) + bd[:, 2] * (cdxady - adxcdy) + cd[:, 2] * (adxbdy - bdxady)
    perm = (
        (np.abs(bdxcdy) + np.abs(cdxbdy)) * np.abs(ad[:, 2])
        + (np.abs(cdxady) + np.abs(adxcdy)) * np.abs(bd[:, 2])
        + (np.abs(adxbdy) + np.abs(bdxady)) * np.abs(cd[:, 2])
    )
    sign = np.sign(det).astype(np.int8)
    unsure = ~(np.abs(det) > _O3D_BOUND * perm)
    unsure |= ~np.isfinite(det)
    idx = np.nonzero(unsure)[0]
    if idx.size:
        rows = np.hstack([a[idx], b[idx], c[idx], d[idx]])
        for k, r in zip(idx.tolist(), _to_exact_ints(rows)):
            ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz = r
            adx, ady, adz = ax - dx, ay - dy, az - dz
            bdx, bdy, bdz = bx - dx, by - dy, bz - dz
            cdx, cdy, cdz = cx - dx, cy - dy, cz - dz
            e = (
                adz * (bdx * cdy - cdx * bdy)
                + bdz * (cdx * ady - adx * cdy)
                + cdz * (adx * bdy - bdx * ady)
            )
            sign[k] = _sign(e)
    return sign


def orient2d(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Exact sign of det[a-c; b-c] for rows of (n,2) arrays; int8 array in {-1,0,1}."""
    a = np.asarray(a, dtype=np.float64).reshape(-1, 2)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 2)
    c = np.asarray(c, dtype=np.float64).reshape(-1, 2)
    n = a.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int8)
    left = (a[:, 0] - c[:, 0]) * (b[:, 1] - c[:, 1])
    right = (a[:, 1] - c[:, 1]) * (b[:, 0] - c[:, 0])
    det = left - right
    sign = np.sign(det).astype(np.int8)
    unsure = ~(np.abs(det) > _O2D_BOUND * (np.abs(left) + np.abs(right)))
    unsure |= ~np.isfinite(det)
    idx = np.nonzero(unsure)[0]
    if idx.size:
        rows = np.hstack([a[idx], b[idx], c[idx]])
        for k, r in zip(idx.tolist(), _to_exact_ints(rows)):
            ax, ay, bx, by, cx, cy = r
            sign[k] = _sign((ax - cx) * (by - cy) - (ay - cy) * (bx - cx))
    return sign

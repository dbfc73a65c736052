"""Exact self-intersection test of a triangle mesh (no sampling).

Candidate pairs come from an R-tree over the face bounding boxes (`rtree`
bulk query); every candidate pair is then decided with exact predicates
(`predicates.py`):

* pairs sharing no vertex: closed triangle-triangle intersection;
* pairs sharing one vertex v, T1 = (v,a,b), T2 = (v,c,d): they meet in more
  than v iff segment ab meets T2 or segment cd meets T1 (the intersection is
  convex and contains v, so a point other than v exists iff the side opposite
  v of one triangle reaches the other);
* pairs sharing an edge ab with opposite vertices c, d: they meet in more than
  the edge iff they are coplanar and c, d lie on the same side of ab (a fold).

Faces with a repeated vertex index, (near-)zero area or that duplicate
another face are excluded here; the validator reports them separately.
"""

from __future__ import annotations

import numpy as np

from predicates import orient2d, orient3d


def _drop_axis(normals: np.ndarray) -> np.ndarray:
    """Index of the coordinate to drop so the projection of each plane is a bijection."""
    return np.argmax(np.abs(normals), axis=1)


def _project(p: np.ndarray, axis: np.ndarray) -> np.ndarray:
    keep = np.array([[1, 2], [0, 2], [0, 1]])[axis]
    return np.take_along_axis(p, keep, axis=1)


def _on_segment_2d(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """For r collinear with pq: is r within the closed box of segment pq."""
    lo = np.minimum(p, q)
    hi = np.maximum(p, q)
    return np.all((r >= lo) & (r <= hi), axis=1)


def segments_intersect_2d(p1, p2, q1, q2) -> np.ndarray:
    """Closed 2D segment-segment intersection for rows of (n,2) arrays."""
    d1 = orient2d(q1, q2, p1)
    d2 = orient2d(q1, q2, p2)
    d3 = orient2d(p1, p2, q1)
    d4 = orient2d(p1, p2, q2)
    hit = (d1.astype(np.int16) * d2 < 0) & (d3.astype(np.int16) * d4 < 0)
    hit |= (d1 == 0) & _on_segment_2d(q1, q2, p1)
    hit |= (d2 == 0) & _on_segment_2d(q1, q2, p2)
    hit |= (d3 == 0) & _on_segment_2d(p1, p2, q1)
    hit |= (d4 == 0) & _on_segment_2d(p1, p2, q2)
    return hit


def point_in_triangle_2d(p, a, b, c) -> np.ndarray:
    """Closed point-in-triangle for non-degenerate 2D triangles."""
    s1 = orient2d(a, b, p)
    s2 = orient2d(b, c, p)
    s3 = orient2d(c, a, p)
    return ((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))


def segment_triangle_intersect(p, q, x, y, z) -> np.ndarray:
    """Closed segment pq vs closed non-degenerate triangle xyz, rows of (n,3) arrays."""
    n = p.shape[0]
    out = np.zeros(n, dtype=bool)
    if n == 0:
        return out
    sp = orient3d(x, y, z, p)
    sq = orient3d(x, y, z, q)
    straddle = sp.astype(np.int16) * sq <= 0
    cop = straddle & (sp == 0) & (sq == 0)
    cross = straddle & ~cop
    i = np.nonzero(cross)[0]
    if i.size:
        s1 = orient3d(p[i], q[i], x[i], y[i])
        s2 = orient3d(p[i], q[i], y[i], z[i])
        s3 = orient3d(p[i], q[i], z[i], x[i])
        out[i] = ((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))
    j = np.nonzero(cop)[0]
    if j.size:
        axis = _drop_axis(np.cross(y[j] - x[j], z[j] - x[j]))
        P, Q = _project(p[j], axis), _project(q[j], axis)
        X, Y, Z = _project(x[j], axis), _project(y[j], axis), _project(z[j], axis)
        hit = point_in_triangle_2d(P, X, Y, Z) | point_in_triangle_2d(Q, X, Y, Z)
        hit |= segments_intersect_2d(P, Q, X, Y)
        hit |= segments_intersect_2d(P, Q, Y, Z)
        hit |= segments_intersect_2d(P, Q, Z, X)
        out[j] = hit
    return out


def triangles_intersect(a0, a1, a2, b0, b1, b2) -> np.ndarray:
    """Closed triangle-triangle intersection for rows of (n,3) arrays (non-degenerate triangles)."""
    n = a0.shape[0]
    out = np.zeros(n, dtype=bool)
    if n == 0:
        return out
    # Plane-side rejection (exact): all of one triangle strictly on one side of the other's plane.
    sb = np.stack([orient3d(a0, a1, a2, v) for v in (b0, b1, b2)], axis=1).astype(np.int16)
    live = ~(np.all(sb > 0, axis=1) | np.all(sb < 0, axis=1))
    i = np.nonzero(live)[0]
    if i.size == 0:
        return out
    sa = np.stack([orient3d(b0[i], b1[i], b2[i], v[i]) for v in (a0, a1, a2)], axis=1).astype(np.int16)
    keep = ~(np.all(sa > 0, axis=1) | np.all(sa < 0, axis=1))
    i = i[keep]
    if i.size == 0:
        return out
    coplanar = np.all(sb[i] == 0, axis=1)
    ic = i[coplanar]
    inc = i[~coplanar]
    if inc.size:
        A = (a0[inc], a1[inc], a2[inc])
        B = (b0[inc], b1[inc], b2[inc])
        hit = np.zeros(inc.size, dtype=bool)
        for (s, t) in ((0, 1), (1, 2), (2, 0)):
            hit |= segment_triangle_intersect(A[s], A[t], *B)
            hit |= segment_triangle_intersect(B[s], B[t], *A)
        out[inc] = hit
    if ic.size:
        axis = _drop_axis(np.cross(a1[ic] - a0[ic], a2[ic] - a0[ic]))
        A = [_project(v[ic], axis) for v in (a0, a1, a2)]
        B = [_project(v[ic], axis) for v in (b0, b1, b2)]
        hit = point_in_triangle_2d(A[0], *B) | point_in_triangle_2d(B[0], *A)
        for (s, t) in ((0, 1), (1, 2), (2, 0)):
            for (u, w) in ((0, 1), (1, 2), (2, 0)):
                hit |= segments_intersect_2d(A[s], A[t], B[u], B[w])
        out[ic] = hit
    return out


def candidate_pairs(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Face pairs (i<j) whose bounding boxes overlap, from an R-tree bulk query."""
    import rtree

    if len(F) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    tri = V[F]
    lo = tri.min(axis=1)
    hi = tri.max(axis=1)
    # Touching boxes must count: inflate by a few ulps of the coordinates.
    pad = 4.0 * np.finfo(float).eps * np.maximum(np.abs(lo), np.abs(hi)).max(axis=1, keepdims=True)
    lo = lo - pad
    hi = hi + pad
    prop = rtree.index.Property()
    prop.dimension = 3
    ids = np.arange(len(F), dtype=np.int64)
    # Bulk load from numpy arrays (rtree's array stream loader).
    idx = rtree.index.Index((ids, np.ascontiguousarray(lo), np.ascontiguousarray(hi)), interleaved=True, properties=prop)
    hits, counts = idx.intersection_v(lo, hi)
    src = np.repeat(ids, counts.astype(np.int64))
    pairs = np.stack([src, hits.astype(np.int64)], axis=1)
    pairs = pairs[pairs[:, 0] < pairs[:, 1]]
    return pairs


def self_intersections(V: np.ndarray, F: np.ndarray, max_report: int = 20) -> dict:
    """Exact count of improperly intersecting face pairs (indices refer to the given F)."""
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64).reshape(-1, 3)
    nf = len(F)
    ok = (F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 2] != F[:, 0])
    if nf:
        tri = V[F]
        area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        diag = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0))) if len(V) else 0.0
        ok &= area2 > 1e-14 * diag * diag
        # Keep the first copy of duplicated faces only.
        key = np.sort(F, axis=1)
        _, first = np.unique(key, axis=0, return_index=True)
        is_first = np.zeros(nf, dtype=bool)
        is_first[first] = True
        ok &= is_first
    tested = np.nonzero(ok)[0]
    Fs = F[tested]
    pairs = candidate_pairs(V, Fs)
    result = {
        "method": "exact",
        "sampled": False,
        "faces_tested": int(len(tested)),
        "faces_skipped": int(nf - len(tested)),
        "candidate_pairs": int(len(pairs)),
        "pairs": 0,
        "pairs_disjoint": 0,
        "pairs_sharing_vertex": 0,
        "pairs_sharing_edge": 0,
        "faces_involved": 0,
        "examples": [],
    }
    if len(pairs) == 0:
        return result
    fa = Fs[pairs[:, 0]]
    fb = Fs[pairs[:, 1]]
    eq = fa[:, :, None] == fb[:, None, :]  # eq[k, i, j]: fa[k,i] == fb[k,j]
    shared = eq.any(axis=2).sum(axis=1)
    hit = np.zeros(len(pairs), dtype=bool)

    # No shared vertex: full test.
    k0 = np.nonzero(shared == 0)[0]
    if k0.size:
        A = V[fa[k0]]
        B = V[fb[k0]]
        hit[k0] = triangles_intersect(A[:, 0], A[:, 1], A[:, 2], B[:, 0], B[:, 1], B[:, 2])

    # One shared vertex: rotate both faces so the shared vertex comes first.
    k1 = np.nonzero(shared == 1)[0]
    if k1.size:
        e = eq[k1]
        ia = np.argmax(e.any(axis=2), axis=1)
        ib = np.argmax(e.any(axis=1), axis=1)
        roll = (np.arange(3)[None, :] + ia[:, None]) % 3
        ra = np.take_along_axis(fa[k1], roll, axis=1)
        roll = (np.arange(3)[None, :] + ib[:, None]) % 3
        rb = np.take_along_axis(fb[k1], roll, axis=1)
        Av = V[ra]
        Bv = V[rb]
        h = segment_triangle_intersect(Av[:, 1], Av[:, 2], Bv[:, 0], Bv[:, 1], Bv[:, 2])
        rest = np.nonzero(~h)[0]
        if rest.size:
            h[rest] = segment_triangle_intersect(
                Bv[rest, 1], Bv[rest, 2], Av[rest, 0], Av[rest, 1], Av[rest, 2]
            )
        hit[k1] = h

    # Shared edge: a fold only when coplanar with both opposite vertices on the same side.
    k2 = np.nonzero(shared == 2)[0]
    if k2.size:
        e = eq[k2]
        ca = np.argmin(e.any(axis=2), axis=1)  # the vertex of fa not in fb
        cb = np.argmin(e.any(axis=1), axis=1)
        roll = (np.arange(3)[None, :] + ca[:, None]) % 3
        ra = np.take_along_axis(fa[k2], roll, axis=1)  # (c, a, b)
        c = V[ra[:, 0]]
        a = V[ra[:, 1]]
        b = V[ra[:, 2]]
        d = V[fb[k2][np.arange(k2.size), cb]]
        cop = orient3d(a, b, c, d) == 0
        h = np.zeros(k2.size, dtype=bool)
        j = np.nonzero(cop)[0]
        if j.size:
            axis = _drop_axis(np.cross(b[j] - a[j], c[j] - a[j]))
            A2, B2, C2, D2 = (_project(v[j], axis) for v in (a, b, c, d))
            sc = orient2d(A2, B2, C2).astype(np.int16)
            sd = orient2d(A2, B2, D2).astype(np.int16)
            h[j] = sc * sd > 0
        hit[k2] = h

    hp = pairs[hit]
    result["pairs"] = int(hit.sum())
    result["pairs_disjoint"] = int(hit[k0].sum()) if k0.size else 0
    result["pairs_sharing_vertex"] = int(hit[k1].sum()) if k1.size else 0
    result["pairs_sharing_edge"] = int(hit[k2].sum()) if k2.size else 0
    orig = tested[hp]
    result["faces_involved"] = int(np.unique(orig).size)
    result["examples"] = orig[:max_report].tolist()
    return result

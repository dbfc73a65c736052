#!/usr/bin/env python3
"""Independent validation of a triangle mesh with trimesh and libigl.

    python validate.py MESH [--reference FILE | --implicit NAME] [--json] [--samples N]

Loads MESH with trimesh (no processing), welds vertices that share a position
(so UV or normal seams of OBJ files do not split the surface), then reports
topology (watertight, edge/vertex manifold, boundary loops, components, Euler
characteristic and genus per component, orientation), an exact
self-intersection test, degenerate/duplicate faces, angle quality and the
radius-edge ratio; with a reference (mesh file or built-in implicit surface)
also the two-sided Hausdorff and RMS distances.  None of this shares code
with the Rust crates.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import igl  # noqa: E402
import trimesh  # noqa: E402
from scipy.sparse import coo_matrix  # noqa: E402
from scipy.sparse.csgraph import connected_components  # noqa: E402

import implicits  # noqa: E402
from intersect import self_intersections  # noqa: E402

# ----------------------------------------------------------------------------- loading


def load_mesh(path: str) -> tuple[np.ndarray, np.ndarray]:
    """Load a triangle mesh with trimesh and weld vertices with exactly equal positions.

    `process=False` keeps every face as written (degenerate and duplicate faces
    are then counted, not silently removed); the welding ignores texture
    coordinates and normals, which is what "closed once merged" means.
    """
    loaded = trimesh.load(path, process=False, force="mesh")
    V = np.asarray(loaded.vertices, dtype=np.float64).reshape(-1, 3)
    F = np.asarray(loaded.faces, dtype=np.int64).reshape(-1, 3)
    return weld(V, F)


def weld(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices with identical coordinates and drop unreferenced vertices."""
    V = np.asarray(V, dtype=np.float64).reshape(-1, 3)
    F = np.asarray(F, dtype=np.int64).reshape(-1, 3)
    if len(F) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    used = np.unique(F)
    uniq, inv = np.unique(V[used], axis=0, return_inverse=True)
    remap = np.full(len(V), -1, dtype=np.int64)
    remap[used] = inv.reshape(-1)
    return uniq, remap[F]


# ----------------------------------------------------------------------------- topology


def _edges(F: np.ndarray):
    """Directed half-edges (3F x 2), their undirected edge id, unique edges, per-edge face counts."""
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=0)
    und = np.sort(he, axis=1)
    uE, emap, counts = np.unique(und, axis=0, return_inverse=True, return_counts=True)
    return he, emap.reshape(-1), uE, counts


def _vertex_components(nv: int, F: np.ndarray) -> tuple[int, np.ndarray]:
    """Components of the vertex graph (faces connect their three vertices)."""
    if len(F) == 0:
        return 0, np.zeros(nv, dtype=np.int64)
    r = np.concatenate([F[:, 0], F[:, 1], F[:, 2]])
    c = np.concatenate([F[:, 1], F[:, 2], F[:, 0]])
    A = coo_matrix((np.ones(len(r)), (r, c)), shape=(nv, nv))
    n, lab = connected_components(A, directed=False)
    return int(n), lab


def _boundary_loops_own(uE: np.ndarray, counts: np.ndarray, nv: int) -> int:
    """Number of connected pieces of the boundary-edge graph."""
    bE = uE[counts == 1]
    if len(bE) == 0:
        return 0
    A = coo_matrix((np.ones(len(bE)), (bE[:, 0], bE[:, 1])), shape=(nv, nv))
    n, lab = connected_components(A, directed=False)
    return int(np.unique(lab[np.unique(bE)]).size)


def _winding_numbers(V, F, P) -> np.ndarray:
    try:
        return np.asarray(igl.winding_number(V, F, P), dtype=np.float64).reshape(-1)
    except Exception:  # pragma: no cover - older bindings
        return np.asarray(igl.fast_winding_number(V, F, P), dtype=np.float64).reshape(-1)


def topology(V: np.ndarray, F: np.ndarray) -> dict:
    """Watertight, manifoldness, boundary loops, components, genus and orientation."""
    nv = len(V)
    nf = len(F)
    rep: dict = {"vertices": int(nv), "faces": int(nf)}
    if nf == 0:
        rep.update(
            watertight=False, edge_manifold=True, vertex_manifold=True, non_manifold_edges=0,
            non_manifold_vertices=0, boundary_edges=0, boundary_loops=0, components=0,
            euler_characteristic=0, genus=None, per_component=[], consistently_oriented=True,
            inconsistent_edges=0, signed_volume=0.0, outward=False, closed=False, manifold=False,
        )
        return rep
    tm = trimesh.Trimesh(vertices=V, faces=F, process=False, validate=False)
    rep["watertight"] = bool(tm.is_watertight)

    he, emap, uE, counts = _edges(F)
    ne = len(uE)
    em = igl.is_edge_manifold(F)
    rep["edge_manifold"] = bool(em[0])
    rep["non_manifold_edges"] = int((counts > 2).sum())
    vm = np.asarray(igl.is_vertex_manifold(F), dtype=bool).reshape(-1)
    referenced = np.zeros(nv, dtype=bool)
    referenced[F.reshape(-1)] = True
    bad_v = referenced & ~vm[:nv] if len(vm) >= nv else referenced
    rep["vertex_manifold"] = bool(not bad_v.any())
    rep["non_manifold_vertices"] = int(bad_v.sum())
    rep["non_manifold_vertex_ids"] = np.nonzero(bad_v)[0][:20].tolist()
    rep["boundary_edges"] = int((counts == 1).sum())

    manifold = rep["edge_manifold"] and rep["vertex_manifold"]
    if manifold:
        loops = igl.boundary_loop_all(F)
        rep["boundary_loops"] = int(len([lp for lp in loops if len(lp) > 0]))
        rep["boundary_loops_source"] = "igl.boundary_loop_all"
    else:
        rep["boundary_loops"] = _boundary_loops_own(uE, counts, nv)
        rep["boundary_loops_source"] = "boundary-edge graph components (mesh not manifold)"

    # Orientation: an edge shared by exactly two faces must be used in opposite directions.
    fwd = he[:, 0] < he[:, 1]
    nfwd = np.bincount(emap, weights=fwd, minlength=ne)
    two = counts == 2
    inconsistent = two & (nfwd != 1)
    rep["inconsistent_edges"] = int(inconsistent.sum())
    rep["consistently_oriented"] = bool(rep["inconsistent_edges"] == 0)
    rep["trimesh_winding_consistent"] = bool(tm.is_winding_consistent)

    # Components (vertex-connected), Euler characteristic and genus per component.
    ncomp, vlab = _vertex_components(nv, F)
    used_labels = np.unique(vlab[referenced])
    flab = vlab[F[:, 0]]
    elab = vlab[uE[:, 0]]
    tri = V[F]
    vol_f = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
    rep["signed_volume"] = float(vol_f.sum())
    bverts = np.unique(uE[counts == 1])
    comps = []
    for c in used_labels:
        fmask = flab == c
        Fc = F[fmask]
        vc = int((referenced & (vlab == c)).sum())
        ec = int((elab == c).sum())
        fc = int(fmask.sum())
        chi = vc - ec + fc
        cm = counts[elab == c]
        b_edges = int((cm == 1).sum())
        if manifold:
            b = len([lp for lp in igl.boundary_loop_all(Fc) if len(lp) > 0]) if b_edges else 0
        else:
            b = _boundary_loops_own(uE[elab == c], cm, nv) if b_edges else 0
        cman = bool((cm <= 2).all()) and not bad_v[vlab == c].any()
        g2 = 2 - chi - b
        genus = g2 // 2 if (cman and g2 % 2 == 0 and g2 >= 0) else None
        closed = b_edges == 0 and cman
        comps.append(
            {
                "vertices": vc, "edges": ec, "faces": fc, "euler_characteristic": int(chi),
                "boundary_loops": int(b), "genus": None if genus is None else int(genus),
                "closed": bool(closed), "manifold": cman,
                "signed_volume": float(vol_f[fmask].sum()),
                "_seed": int(np.nonzero(fmask)[0][0]),
            }
        )
    del bverts
    # Outward normals: a closed component's signed volume is positive unless it is nested
    # inside an odd number of other components (then it bounds a cavity and is negative).
    for i, ci in enumerate(comps):
        if not ci["closed"]:
            ci["outward"] = None
            continue
        depth = 0
        # Nesting by winding numbers costs one query per pair of components: only for a few.
        if 1 < len(comps) <= 64:
            p = V[F[ci["_seed"]]].mean(axis=0)[None, :]
            for j, cj in enumerate(comps):
                if j == i or not cj["closed"]:
                    continue
                w = _winding_numbers(V, F[flab == used_labels[j]], p)[0]
                depth += int(round(abs(w)))
        expect = 1.0 if depth % 2 == 0 else -1.0
        ci["nesting_depth"] = depth
        ci["outward"] = bool(ci["signed_volume"] * expect > 0)
    for ci in comps:
        ci.pop("_seed", None)
    rep["components"] = int(len(comps))
    rep["facet_components"] = int(igl.facet_components(F)[0])
    rep["euler_characteristic"] = int(sum(c["euler_characteristic"] for c in comps))
    genera = [c["genus"] for c in comps]
    rep["genus"] = int(sum(genera)) if all(g is not None for g in genera) else None
    rep["per_component"] = comps
    rep["closed"] = bool(rep["boundary_edges"] == 0 and rep["edge_manifold"])
    rep["manifold"] = bool(manifold)
    closed_comps = [c for c in comps if c["closed"]]
    rep["outward"] = bool(closed_comps) and all(c["outward"] for c in closed_comps)
    return rep


# ----------------------------------------------------------------------------- faces and quality


def face_defects(V: np.ndarray, F: np.ndarray) -> dict:
    """Degenerate faces (repeated index or ~zero area) and duplicate faces (same vertex set)."""
    if len(F) == 0:
        return {"degenerate_faces": 0, "degenerate_index_faces": 0, "zero_area_faces": 0, "duplicate_faces": 0}
    rep_idx = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    tri = V[F]
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    diag = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
    zero = ~rep_idx & (area2 <= 1e-14 * diag * diag)
    key = np.sort(F[~rep_idx], axis=1)
    dup = int(len(key) - len(np.unique(key, axis=0))) if len(key) else 0
    return {
        "degenerate_faces": int(rep_idx.sum() + zero.sum()),
        "degenerate_index_faces": int(rep_idx.sum()),
        "zero_area_faces": int(zero.sum()),
        "duplicate_faces": dup,
    }


def angles_deg(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Interior angles (#F x 3, degrees) from libigl; NaN rows for faces with a zero-length edge."""
    if len(F) == 0:
        return np.zeros((0, 3))
    return np.degrees(np.asarray(igl.internal_angles(V, F), dtype=np.float64))


def quality(V: np.ndarray, F: np.ndarray, angle_bound: float = 30.0) -> dict:
    """Min/mean angle, share of angles below the bound, radius-edge ratio (circumradius / shortest edge)."""
    if len(F) == 0:
        return {"min_angle_deg": None, "mean_angle_deg": None, "share_below_30": None, "max_radius_edge": None}
    A = angles_deg(V, F)
    finite = np.isfinite(A).all(axis=1)
    a = A[finite].reshape(-1)
    tri = V[F]
    l = np.stack(
        [np.linalg.norm(tri[:, 1] - tri[:, 2], axis=1), np.linalg.norm(tri[:, 2] - tri[:, 0], axis=1),
         np.linalg.norm(tri[:, 0] - tri[:, 1], axis=1)], axis=1,
    )
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        R = l.prod(axis=1) / (4.0 * area)
        re = R / l.min(axis=1)
    re = np.where(np.isfinite(re), re, np.inf)
    return {
        "min_angle_deg": float(a.min()) if a.size else None,
        "mean_angle_deg": float(a.mean()) if a.size else None,
        "max_angle_deg": float(a.max()) if a.size else None,
        "share_below_30": float((a < 30.0).mean()) if a.size else None,
        "max_radius_edge": float(re.max()),
        "mean_radius_edge": float(re[np.isfinite(re)].mean()) if np.isfinite(re).any() else None,
    }


# ----------------------------------------------------------------------------- distances


def sample_mesh(V: np.ndarray, F: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """n area-uniform random points on the mesh (libigl) plus all its vertices."""
    pts = [V]
    if n > 0 and len(F):
        _, _, X = igl.random_points_on_mesh(int(n), V, F, seed)
        pts.append(np.asarray(X, dtype=np.float64))
    return np.concatenate(pts, axis=0)


def _dist_to_mesh(P: np.ndarray, V: np.ndarray, F: np.ndarray) -> np.ndarray:
    d2, _, _ = igl.point_mesh_squared_distance(P, V, F)
    return np.sqrt(np.maximum(np.asarray(d2, dtype=np.float64), 0.0))


def _summ(d_ab: np.ndarray, d_ba: np.ndarray, diag: float, method: str, extra: dict) -> dict:
    h = float(max(d_ab.max(initial=0.0), d_ba.max(initial=0.0)))
    rms = float(np.sqrt(0.5 * (np.mean(d_ab**2) + np.mean(d_ba**2))))
    out = {
        "method": method,
        "bbox_diagonal": diag,
        "hausdorff": h,
        "hausdorff_rel": h / diag if diag > 0 else None,
        "rms": rms,
        "rms_rel": rms / diag if diag > 0 else None,
        "mesh_to_ref_max": float(d_ab.max(initial=0.0)),
        "mesh_to_ref_rms": float(np.sqrt(np.mean(d_ab**2))),
        "ref_to_mesh_max": float(d_ba.max(initial=0.0)),
        "ref_to_mesh_rms": float(np.sqrt(np.mean(d_ba**2))),
        "samples_mesh": int(d_ab.size),
        "samples_ref": int(d_ba.size),
    }
    out.update(extra)
    return out


def default_samples(nf: int) -> int:
    return int(min(max(10 * nf, 50_000), 300_000))


def distance_to_mesh(V, F, Vr, Fr, samples: int | None = None, seed: int = 0) -> dict:
    """Two-sided Hausdorff and RMS between (V,F) and a reference mesh, on dense samples of both."""
    n_a = samples or default_samples(len(F))
    n_b = samples or default_samples(len(Fr))
    Pa = sample_mesh(V, F, n_a, seed)
    Pb = sample_mesh(Vr, Fr, n_b, seed + 1)
    d_ab = _dist_to_mesh(Pa, Vr, Fr)
    d_ba = _dist_to_mesh(Pb, V, F)
    diag = float(np.linalg.norm(Vr.max(axis=0) - Vr.min(axis=0)))
    return _summ(d_ab, d_ba, diag, "igl.point_mesh_squared_distance on random samples + vertices", {})


def distance_to_implicit(V, F, name: str, samples: int | None = None, seed: int = 0) -> dict:
    """Two-sided distances to a built-in implicit surface.

    mesh -> surface: each mesh sample is Newton-projected onto f = 0; the
    distance to the projected point (an upper bound of the true distance) is
    used, next to the first-order estimate |f|/|grad f|.
    surface -> mesh: samples of f = 0 from a grid band (independent of the mesh)
    and their exact distance to the mesh.
    """
    imp = implicits.get(name)
    Pa = sample_mesh(V, F, samples or default_samples(len(F)), seed)
    proj, ok = implicits.project(imp, Pa)
    d_first = implicits.first_order_distance(imp, Pa)
    d_ab = np.linalg.norm(proj - Pa, axis=1)
    # A sample whose projection did not converge keeps the first-order estimate.
    d_ab = np.where(ok, d_ab, d_first)
    S = implicits.surface_samples(imp, target=max(samples or 0, 150_000), seed=seed + 1)
    d_ba = _dist_to_mesh(S, V, F)
    diag = float(np.linalg.norm(S.max(axis=0) - S.min(axis=0)))
    return _summ(
        d_ab, d_ba, diag, f"implicit {name}: Newton projection of mesh samples; grid-band samples of f=0",
        {"first_order_max": float(d_first.max(initial=0.0)), "projection_failures": int((~ok).sum())},
    )


# ----------------------------------------------------------------------------- driver


def validate_arrays(
    V: np.ndarray, F: np.ndarray, reference: tuple[np.ndarray, np.ndarray] | None = None,
    implicit: str | None = None, samples: int | None = None, self_intersection: bool = True,
) -> dict:
    """The full report for an in-memory mesh (vertices are welded first)."""
    t0 = time.time()
    V, F = weld(V, F)
    rep = topology(V, F)
    rep.update(face_defects(V, F))
    rep.update(quality(V, F))
    if self_intersection:
        si = self_intersections(V, F)
        rep["self_intersections"] = si
        rep["self_intersecting_pairs"] = si["pairs"]
    if reference is not None:
        Vr, Fr = weld(*reference)
        rep["distance"] = distance_to_mesh(V, F, Vr, Fr, samples)
    elif implicit is not None:
        rep["distance"] = distance_to_implicit(V, F, implicit, samples)
    if len(V):
        lo, hi = V.min(axis=0), V.max(axis=0)
        rep["bbox"] = [lo.tolist(), hi.tolist()]
        rep["bbox_diagonal"] = float(np.linalg.norm(hi - lo))
    rep["valid"] = bool(
        rep.get("closed") and rep.get("manifold") and rep.get("consistently_oriented") and rep.get("outward")
        and rep.get("self_intersecting_pairs", 0) == 0 and rep["degenerate_faces"] == 0 and rep["duplicate_faces"] == 0
    )
    rep["validate_seconds"] = time.time() - t0
    return rep


def validate_file(path: str, reference: str | None = None, implicit: str | None = None,
                  samples: int | None = None) -> dict:
    """Load MESH (and the reference) from files and return the report."""
    V, F = load_mesh(path)
    ref = load_mesh(reference) if reference else None
    rep = validate_arrays(V, F, reference=ref, implicit=implicit, samples=samples)
    rep["file"] = path
    if reference:
        rep["reference"] = reference
    if implicit:
        rep["implicit"] = implicit
    return rep


def _clean(x):
    """JSON-safe copy: non-finite floats become null, numpy scalars become Python numbers."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(float(x)) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def format_text(rep: dict) -> str:
    """Human-readable report."""
    def f(v, fmt="{:.4g}"):
        return "n/a" if v is None else (fmt.format(v) if isinstance(v, float) else str(v))

    lines = [
        f"file               {rep.get('file', '-')}",
        f"vertices / faces   {rep['vertices']} / {rep['faces']}",
        f"watertight         {rep['watertight']}",
        f"edge-manifold      {rep['edge_manifold']}  (non-manifold edges: {rep['non_manifold_edges']})",
        f"vertex-manifold    {rep['vertex_manifold']}  (non-manifold vertices: {rep['non_manifold_vertices']})",
        f"boundary           {rep['boundary_loops']} loops, {rep['boundary_edges']} edges",
        f"components         {rep['components']}  (edge-connected: {rep.get('facet_components', '-')})",
        f"euler / genus      {rep['euler_characteristic']} / {f(rep['genus'])}",
    ]
    for i, c in enumerate(rep.get("per_component", [])):
        lines.append(
            f"  component {i:<3}    V={c['vertices']} F={c['faces']} chi={c['euler_characteristic']} "
            f"b={c['boundary_loops']} genus={f(c['genus'])} closed={c['closed']} volume={c['signed_volume']:.4g} "
            f"outward={c.get('outward')}"
        )
    lines += [
        f"orientation        consistent={rep['consistently_oriented']} (bad edges: {rep['inconsistent_edges']}), "
        f"outward={rep['outward']}, signed volume={rep['signed_volume']:.6g}",
    ]
    if "self_intersections" in rep:
        si = rep["self_intersections"]
        lines.append(
            f"self-intersections {si['pairs']} pairs (disjoint {si['pairs_disjoint']}, sharing a vertex "
            f"{si['pairs_sharing_vertex']}, sharing an edge {si['pairs_sharing_edge']}; exact, not sampled; "
            f"{si['candidate_pairs']} candidate pairs)"
        )
    lines += [
        f"degenerate faces   {rep['degenerate_faces']} (repeated index {rep['degenerate_index_faces']}, "
        f"zero area {rep['zero_area_faces']})",
        f"duplicate faces    {rep['duplicate_faces']}",
        f"angles             min {f(rep['min_angle_deg'], '{:.3f}')}°, mean {f(rep['mean_angle_deg'], '{:.3f}')}°, "
        f"below 30°: {f(rep['share_below_30'], '{:.4%}')}",
        f"radius-edge        max {f(rep['max_radius_edge'], '{:.4f}')}",
    ]
    if "distance" in rep:
        d = rep["distance"]
        lines += [
            f"distance           {d['method']}",
            f"  Hausdorff        {d['hausdorff']:.4e} (rel {f(d['hausdorff_rel'], '{:.3e}')})  "
            f"mesh->ref {d['mesh_to_ref_max']:.3e}, ref->mesh {d['ref_to_mesh_max']:.3e}",
            f"  RMS              {d['rms']:.4e} (rel {f(d['rms_rel'], '{:.3e}')})",
        ]
    lines.append(f"valid              {rep['valid']}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mesh")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--reference", help="reference mesh file for the distance measures")
    g.add_argument("--implicit", choices=sorted(implicits.ALL), help="built-in implicit reference surface")
    ap.add_argument("--samples", type=int, default=None, help="random samples per side (default 10 per face, 50k..300k)")
    ap.add_argument("--json", action="store_true", help="print exactly one JSON object")
    args = ap.parse_args(argv)
    try:
        rep = validate_file(args.mesh, args.reference, args.implicit, args.samples)
    except Exception as e:  # a broken file: say so, in the requested format
        if args.json:
            print(json.dumps({"file": args.mesh, "error": f"{type(e).__name__}: {e}"}))
        else:
            print(f"error: {args.mesh}: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(_clean(rep), allow_nan=False))
    else:
        print(format_text(_clean(rep)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

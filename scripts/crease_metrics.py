#!/usr/bin/env python3
"""Crease fidelity of a remeshed CAD part against its input (issue 13's measures).

  crease distance   distances from dense samples of the input's sharp edges (face normals
                    differing by more than --angle degrees) to the output surface, / diagonal
  normal deviation  angle between each output face's normal and the normal of the input face
                    nearest to its centroid (p99 and max, degrees)
  share below 30    share of output triangles whose smallest angle is under 30 degrees

Prints one JSON line. Needs numpy, trimesh and libigl (validation/requirements.txt).
Usage: crease_metrics.py INPUT OUTPUT [--angle 60] [--spacing 1e-3]
"""
import argparse
import json
import sys

import igl
import numpy as np

sys.path.insert(0, __file__.rsplit("/scripts/", 1)[0] + "/validation")
import validate  # noqa: E402


def sharp_edges(V, F, angle):
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    N /= np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-300)
    edges = {}
    for f, t in enumerate(F):
        for k in range(3):
            a, b = int(t[k]), int(t[(k + 1) % 3])
            edges.setdefault((min(a, b), max(a, b)), []).append(f)
    cos = np.cos(np.radians(angle))
    return [e for e, fs in edges.items() if len(fs) == 2 and N[fs[0]] @ N[fs[1]] < cos]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--angle", type=float, default=60.0)
    ap.add_argument("--spacing", type=float, default=1e-3, help="edge sample spacing / diagonal")
    a = ap.parse_args()
    Vi, Fi = validate.weld(*validate.load_mesh(a.input))
    Vo, Fo = validate.load_mesh(a.output)
    diag = float(np.linalg.norm(Vi.max(0) - Vi.min(0)))
    step = a.spacing * diag
    samples = []
    for i, j in sharp_edges(Vi, Fi, a.angle):
        n = max(1, int(np.ceil(np.linalg.norm(Vi[j] - Vi[i]) / step)))
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        samples.append(Vi[i] * (1 - t) + Vi[j] * t)
    P = np.concatenate(samples) if samples else np.zeros((0, 3))
    d = np.sqrt(igl.point_mesh_squared_distance(P, Vo, Fo)[0]) / diag if len(P) else np.zeros(0)
    C = Vo[Fo].mean(axis=1)
    _, nearest, _ = igl.point_mesh_squared_distance(C, Vi, Fi)
    No = np.cross(Vo[Fo[:, 1]] - Vo[Fo[:, 0]], Vo[Fo[:, 2]] - Vo[Fo[:, 0]])
    Ni = np.cross(Vi[Fi[:, 1]] - Vi[Fi[:, 0]], Vi[Fi[:, 2]] - Vi[Fi[:, 0]])[nearest]
    cosang = (No * Ni).sum(1) / np.maximum(np.linalg.norm(No, axis=1) * np.linalg.norm(Ni, axis=1), 1e-300)
    dev = np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0)))
    mins = np.nanmin(validate.angles_deg(Vo, Fo), axis=1)
    print(json.dumps({
        "output": a.output, "vertices": int(len(Vo)), "faces": int(len(Fo)),
        "crease_samples": int(len(P)),
        "crease_distance_mean": float(d.mean()) if d.size else 0.0,
        "crease_distance_max": float(d.max()) if d.size else 0.0,
        "normal_deviation_p99": float(np.percentile(dev, 99)), "normal_deviation_max": float(dev.max()),
        "share_below_30": float((mins < 30.0).mean()), "min_angle": float(mins.min()),
    }))


if __name__ == "__main__":
    main()

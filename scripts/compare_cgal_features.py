#!/usr/bin/env python3
"""surfmesh against CGAL Mesh_3 with feature protection on any triangle meshes (issue 13's
measures), side by side in one run, one thread each.

  validation/.venv/bin/python scripts/compare_cgal_features.py PART.obj [PART.stl ...]

For each mesh: the release CLI (`surfmesh remesh --threads 1`) and `cgal_polyhedral --method
mesh3 --features ANGLE` (`edge_size` = size) at the same criteria (size and distance as shares
of the input's bounding-box diagonal, angle 30°), wall seconds of the whole command (reading
included; best of --repeat), then scripts/crease_metrics.py on both outputs. Prints one JSON
line per mesh and a Markdown table at the end. The CGAL anchors are built into bench/cgal
when missing (see scripts/bench_features.sh); the metrics need validation/.venv (bash
validation/run.sh creates it).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "validation"))
import validate  # noqa: E402
import numpy as np  # noqa: E402


def wall(cmd, repeat):
    """Best wall time of `cmd` over `repeat` runs, or None when it fails or times out."""
    best = None
    for _ in range(repeat):
        t = time.time()
        try:
            p = subprocess.run(cmd, capture_output=True, timeout=600)
        except subprocess.TimeoutExpired:
            return None
        if p.returncode != 0:
            return None
        best = min(best or 1e300, time.time() - t)
    return best


def metrics(mesh, out, angle):
    p = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "crease_metrics.py"), mesh, out,
                        "--angle", str(angle)], capture_output=True, text=True)
    return json.loads(p.stdout) if p.returncode == 0 else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("meshes", nargs="+")
    ap.add_argument("--size", type=float, default=1.5, help="percent of the diagonal")
    ap.add_argument("--distance", type=float, default=0.15, help="percent of the diagonal")
    ap.add_argument("--angle", type=float, default=60.0, help="feature angle")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--surfmesh", default=os.path.join(ROOT, "target", "release", "surfmesh"))
    ap.add_argument("--cgal", default=os.path.join(ROOT, "bench", "cgal", "bin", "cgal_polyhedral"))
    a = ap.parse_args()
    if not os.path.exists(a.cgal):
        sys.exit(f"no CGAL anchor at {a.cgal}: run scripts/bench_features.sh once (it builds them)")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for mesh in a.meshes:
            V, _ = validate.load_mesh(mesh)
            diag = float(np.linalg.norm(V.max(0) - V.min(0)))
            ours, theirs = os.path.join(tmp, "ours.obj"), os.path.join(tmp, "cgal.off")
            s = wall([a.surfmesh, "remesh", mesh, "-o", ours, "-q", "--threads", "1", "--size", f"{a.size}%",
                      "--distance", f"{a.distance}%", "--angle", "30", "--features", str(a.angle)], a.repeat)
            c = wall([a.cgal, "--in", mesh, "--method", "mesh3", "--angle", "30",
                      "--radius", str(a.size / 100 * diag), "--distance", str(a.distance / 100 * diag),
                      "--features", str(a.angle), "--out", theirs], a.repeat)
            row = {"mesh": os.path.basename(mesh), "surfmesh_s": s, "cgal_s": c,
                   "surfmesh": metrics(mesh, ours, a.angle) if s is not None else None,
                   "cgal": metrics(mesh, theirs, a.angle) if c is not None else None}
            for k in ("surfmesh", "cgal"):
                if row[k]:
                    row[k].pop("output", None)
                    row[k]["percent_below_30"] = 100.0 * row[k]["share_below_30"]
            print(json.dumps(row), flush=True)
            rows.append(row)
            for f in (ours, theirs):
                if os.path.exists(f):
                    os.remove(f)
    print("\n| mesh | vertices | normal dev. p99 | crease dist. mean | crease dist. max | < 30° | wall s (1 thread) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        m, g = r["surfmesh"] or {}, r["cgal"] or {}

        def pair(key, fmt):
            f = lambda d: (fmt % d[key]) if key in d else "—"  # noqa: E731
            return f"{f(m)} / {f(g)}"
        secs = " / ".join("—" if v is None else "%.2f" % v for v in (r["surfmesh_s"], r["cgal_s"]))
        print(f"| {r['mesh']} | {pair('vertices', '%d')} | {pair('normal_deviation_p99', '%.2f°')} | "
              f"{pair('crease_distance_mean', '%.1e')} | {pair('crease_distance_max', '%.1e')} | "
              f"{pair('percent_below_30', '%.2f%%')} | {secs} |")


if __name__ == "__main__":
    main()

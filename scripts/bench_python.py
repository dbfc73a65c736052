"""Measurements of the Python module (numbers in python/README.md).

    validation/.venv/bin/python scripts/bench_python.py [--repeat 3]

1. Overhead: `surfmesh remesh` (the CLI binary, target/fast) against
   read + surfmesh.remesh + write in Python, same input and options.
2. Implicit functions: a Python function against the same expression and the built-in.
3. Batch throughput: Dask LocalCluster with 1 and 2 workers.
"""

import argparse
import json
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import surfmesh

ROOT = Path(__file__).resolve().parents[1]
MESHES = ROOT.parent / "shared" / "meshes"


def overhead(repeat, binary):
    spot = MESHES / "spot.obj"
    opts = ["--size", "2%", "--distance", "0.1%"]
    cli, py, cli_mesh, py_mesh = [], [], [], []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(repeat):
            t = time.perf_counter()
            out = subprocess.run([binary, "remesh", str(spot), "-o", f"{d}/a.obj", *opts, "--json"],
                                 capture_output=True, text=True, check=True).stdout
            cli.append(time.perf_counter() - t)
            cli_mesh.append(json.loads(out)["seconds"])
            t = time.perf_counter()
            V, F = surfmesh.read(spot)
            V2, F2, r = surfmesh.remesh(V, F, size="2%", distance="0.1%", progress=False)
            surfmesh.write(f"{d}/b.obj", V2, F2)
            py.append(time.perf_counter() - t)
            py_mesh.append(r["seconds"])
        a, b = surfmesh.read(f"{d}/a.obj"), surfmesh.read(f"{d}/b.obj")
        same = a[0].shape == b[0].shape and bool(np.array_equal(a[1], b[1]))
    m = statistics.median
    print(f"overhead spot.obj --size 2% --distance 0.1%: CLI wall {m(cli):.3f} s (mesh {m(cli_mesh):.3f}), "
          f"Python wall {m(py):.3f} s (mesh {m(py_mesh):.3f}); ratio wall {m(py) / m(cli):.3f}, "
          f"mesh {m(py_mesh) / m(cli_mesh):.3f}; identical output: {same}")


def implicit(repeat):
    box = (-1.5, -1.5, -1.5, 1.5, 1.5, 1.5)
    stats = {"calls": 0, "points": 0, "seconds": 0.0}

    def f(p):
        t = time.perf_counter()
        v = (p * p).sum(axis=1) - 1.0
        stats["calls"] += 1
        stats["points"] += len(p)
        stats["seconds"] += time.perf_counter() - t
        return v

    for size, dist in ((0.1, 0.01), (0.05, 0.005)):
        rows = {}
        for name, surface, kw in (("built-in sphere", "sphere", {}),
                                  ("expression", "x^2 + y^2 + z^2 - 1", {"bbox": box}),
                                  ("Python function", f, {"bbox": box})):
            times = []
            for _ in range(repeat):
                stats.update(calls=0, points=0, seconds=0.0)
                t = time.perf_counter()
                _, _, r = surfmesh.mesh_implicit(surface, size=size, distance=dist, progress=False, **kw)
                times.append(time.perf_counter() - t)
            rows[name] = (statistics.median(times), r["vertices"], r["complete"])
        t_py = rows["Python function"][0]
        print(f"sphere size {size} distance {dist}: " + "; ".join(
            f"{k} {t:.3f} s ({v} V, complete {c})" for k, (t, v, c) in rows.items())
            + f"; function: {stats['calls']} calls, {stats['points']} points "
              f"({stats['points'] / stats['calls']:.1f} per call), {stats['points'] / t_py:.3g} evaluations/s "
              f"over the run, {t_py / rows['built-in sphere'][0]:.1f}x the built-in")


def dask_throughput():
    import distributed

    models = [MESHES / n for n in ("spot.obj", "rocker-arm.obj", "fandisk.obj")] * 2
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as d, \
                distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                         dashboard_address=None) as cluster, \
                distributed.Client(cluster) as client:
            t = time.perf_counter()
            res = surfmesh.batch(models, d, client=client, size="2%", distance="0.1%")
            dt = time.perf_counter() - t
            ok = sum("report" in r for r in res)
            print(f"dask batch, {workers} worker(s): {len(models)} models ({ok} ok) in {dt:.2f} s, "
                  f"{len(models) / dt:.2f} models/s")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--binary", default=str(ROOT / "target" / "fast" / "surfmesh"))
    a = ap.parse_args()
    overhead(a.repeat, a.binary)
    implicit(a.repeat)
    dask_throughput()

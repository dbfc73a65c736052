#!/usr/bin/env python3
"""Side by side in one run, as a user meets it: the `surfmesh` CLI (default threads
and one thread) against CGAL's Surface_mesher and Mesh_3 (the anchor programs) on
the built-in implicit surfaces and on mesh inputs. Optionally a second surfmesh
binary (OLD=path) for before/after ratios. Prints a Markdown table; every number is
the median of REPEAT runs, the programs of one configuration run back to back.

    python3 scripts/bench_cli_vs_cgal.py --cgal bench/cgal/bin --new target/release/surfmesh \
        [--old path/to/old/surfmesh] [--repeat 3]

"mesh s" is the meshing time each program reports (surfmesh: the library call,
CGAL: make_surface_mesh / make_mesh_3); "wall s" is the whole surfmesh process
(reading, set-up, meshing, writing), as a user waits for it.
"""
import argparse, json, os, statistics, subprocess, tempfile, time

IMPLICIT = ["sphere", "torus", "genus2", "tanglecube"]
# Mesh inputs: (file under ../shared/meshes, size, distance). The rocker-arm size
# 0.017475 is the case where a collinear facet's NaN dual axis once sent every
# face through the exact predicates (0.6 s instead of 0.18 s).
# Sizes are absolute; fandisk's are 2% / 0.1% of its bounding-box diagonal.
MESHES = [("rocker-arm.obj", 0.017475, 0.0017475), ("fandisk.obj", "2%", "0.1%")]


def diagonal(path):
    pts = [tuple(map(float, l.split()[1:4])) for l in open(path) if l.startswith("v ")]
    lo = [min(p[i] for p in pts) for i in range(3)]
    hi = [max(p[i] for p in pts) for i in range(3)]
    return sum((h - l) ** 2 for l, h in zip(lo, hi)) ** 0.5


def absolute(length, diag):
    return float(length[:-1]) / 100 * diag if isinstance(length, str) else length


def run_json(cmd, env=None):
    t = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True).stdout
    wall = time.perf_counter() - t
    line = [l for l in out.splitlines() if l.startswith("{")][-1]
    return json.loads(line), wall


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cgal", required=True)
    ap.add_argument("--new", required=True)
    ap.add_argument("--old")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--size", type=float, default=0.05)
    ap.add_argument("--distance", type=float, default=0.005)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp()
    one = dict(os.environ, RAYON_NUM_THREADS="1")
    bins = [("new", a.new)] + ([("old", a.old)] if a.old else [])
    rows = []
    for s in ([] if os.environ.get("MESHES_ONLY") else IMPLICIT):
        r = {"surface": s}
        for m in ["surface_mesher", "mesh3"]:
            xs = []
            for _ in range(a.repeat):
                j, _ = run_json([f"{a.cgal}/cgal_implicit", "--surface", s, "--method", m, "--angle", "30",
                                 "--radius", str(a.size), "--distance", str(a.distance), "--seed", "0"])
                xs.append(j["seconds"]); r[f"{m}_v"] = j["vertices"]
            r[m] = median(xs)
        for name, b in bins:
            for tag, env in [("all", None), ("1t", one)]:
                mesh, wall = [], []
                for _ in range(a.repeat):
                    j, w = run_json([b, "implicit", s, "-o", f"{tmp}/{s}.obj", "--size", str(a.size),
                                     "--distance", str(a.distance), "--json", "-q"], env)
                    mesh.append(j["seconds"]); wall.append(w); r[f"{name}_v"] = j["vertices"]
                r[f"{name}_{tag}"] = median(mesh); r[f"{name}_{tag}_wall"] = median(wall)
        rows.append(r)
    mesh_rows = []
    meshes = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "meshes")
    for name, size, dist in MESHES:
        path = os.path.join(meshes, name)
        diag = diagonal(path)
        size, dist = absolute(size, diag), absolute(dist, diag)
        r = {"input": name, "size": f"{size:.6g}"}
        xs = []
        for _ in range(a.repeat):
            j, _ = run_json([f"{a.cgal}/cgal_polyhedral", "--in", path, "--method", "mesh3", "--angle", "30",
                             "--radius", str(size), "--distance", str(dist), "--seed", "0"])
            xs.append(j["seconds"]); r["cgal_v"] = j["vertices"]
        r["cgal"] = median(xs)
        for bname, b in bins:
            xs, ws = [], []
            for _ in range(a.repeat):
                j, w = run_json([b, "remesh", path, "-o", f"{tmp}/{name}.obj", "--angle", "30", "--size", str(size),
                                 "--distance", str(dist), "--json", "-q"], one)
                xs.append(j["seconds"]); ws.append(w); r[f"{bname}_v"] = j["vertices"]
            r[bname] = median(xs); r[f"{bname}_wall"] = median(ws)
        mesh_rows.append(r)
    head = "| surface | surfmesh V | mesh s 1 thread / all | wall s 1 thread / all | CGAL SM V | SM s | Mesh_3 V | Mesh_3 s | vs SM (1t / all) | vs Mesh_3 (1t / all) |"
    if a.old:
        head += " old mesh s 1t / all | new vs old (1t / all) |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for r in rows:
        line = (f"| {r['surface']} | {r['new_v']} | {r['new_1t']:.3f} / {r['new_all']:.3f} | "
                f"{r['new_1t_wall']:.3f} / {r['new_all_wall']:.3f} | {r['surface_mesher_v']} | {r['surface_mesher']:.3f} | "
                f"{r['mesh3_v']} | {r['mesh3']:.3f} | {r['surface_mesher']/r['new_1t']:.2f}x / {r['surface_mesher']/r['new_all']:.2f}x | "
                f"{r['mesh3']/r['new_1t']:.2f}x / {r['mesh3']/r['new_all']:.2f}x |")
        if a.old:
            line += (f" {r['old_1t']:.3f} / {r['old_all']:.3f} | {r['old_1t']/r['new_1t']:.2f}x / "
                     f"{r['old_all']/r['new_all']:.2f}x |")
        print(line)
    print()
    head = "| input | size | surfmesh V | mesh s (1 thread) | wall s | CGAL Mesh_3 V | mesh s | vs Mesh_3 |"
    if a.old:
        head += " old mesh s | new vs old |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for r in mesh_rows:
        line = (f"| {r['input']} | {r['size']} | {r['new_v']} | {r['new']:.3f} | {r['new_wall']:.3f} | "
                f"{r['cgal_v']} | {r['cgal']:.3f} | {r['cgal']/r['new']:.2f}x |")
        if a.old:
            line += f" {r['old']:.3f} | {r['old']/r['new']:.2f}x |"
        print(line)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Markdown tables from the JSON lines of scripts/bench_vs_cgal.sh (medians over repeats)."""
import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path


def load(path):
    rows = []
    for line in Path(path).read_text().splitlines():
        line = line.strip()
        if line.startswith("{"):
            rows.append(json.loads(line))
    return rows


def med(xs):
    return statistics.median(xs) if xs else float("nan")


def dt3(rows):
    groups = defaultdict(list)
    for r in rows:
        kind = r.get("points", r.get("dist"))
        groups[(r["n"], kind, r["who"])].append(r)
    print("| n | points | del3d 1 thread s | del3d all cores s | CGAL s (1 thread) | CGAL / del3d 1 thread | CGAL / del3d all cores | del3d bytes/point | finite tets del3d / CGAL |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (n, kind) in sorted({(k[0], k[1]) for k in groups}):
        s, c = groups.get((n, kind, "surfmesh"), []), groups.get((n, kind, "cgal"), [])
        s1 = groups.get((n, kind, "surfmesh-1t"), [])
        if not s or not c:
            continue
        ts, tc = med([r["seconds"] for r in s]), med([r["seconds"] for r in c])
        t1 = med([r["seconds"] for r in s1]) if s1 else float("nan")
        tets = f'{s[0]["tets"]} / {c[0]["tets"]}'
        print(
            f"| {n} | {kind} | {t1:.3f} | {ts:.3f} | {tc:.3f} | {tc / t1:.2f}x | {tc / ts:.2f}x "
            f"| {s[0]['bytes_per_point']:.0f} | {tets} |"
        )


def implicit(rows):
    groups = defaultdict(list)
    for r in rows:
        size = r.get("size", r.get("radius_bound"))
        dist = r.get("distance", r.get("distance_bound"))
        who = r["who"] if r["who"].startswith("surfmesh") else r["method"]
        groups[(r["surface"], float(size), float(dist), who)].append(r)
    print(
        "| surface | size | distance | surfmesh V | s (1 thread) | s (all cores) | min angle "
        "| CGAL SM V | s | CGAL Mesh_3 V | s | speed-up vs SM (1 thread / all) | vs Mesh_3 (1 thread / all) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    keys = sorted({k[:3] for k in groups}, key=lambda k: (-k[1], k[0]))
    for key in keys:
        s = groups.get(key + ("surfmesh",), [])
        s1 = groups.get(key + ("surfmesh-1t",), [])
        sm = groups.get(key + ("surface_mesher",), [])
        m3 = groups.get(key + ("mesh3",), [])
        if not (s and sm and m3):
            continue
        ts = med([r["seconds"] for r in s])
        t1 = med([r["seconds"] for r in s1]) if s1 else float("nan")
        tsm = med([r["seconds"] for r in sm])
        tm3 = med([r["seconds"] for r in m3])
        print(
            f"| {key[0]} | {key[1]} | {key[2]} | {s[0]['vertices']} | {t1:.3f} | {ts:.3f} | {s[0]['min_angle_deg']:.2f} "
            f"| {sm[0]['vertices']} | {tsm:.3f} | {m3[0]['vertices']} | {tm3:.3f} "
            f"| {tsm / t1:.2f}x / {tsm / ts:.2f}x | {tm3 / t1:.2f}x / {tm3 / ts:.2f}x |"
        )


def polyhedral(rows):
    groups = defaultdict(list)
    for r in rows:
        groups[(Path(r["input"]).name, r["who"])].append(r)
    print(
        "| input (faces) | surfmesh V | mesh s (1 thread / all) | set-up s | CGAL Mesh_3 V | mesh s | set-up s "
        "| speed-up, mesh (1 thread / all) | speed-up, total (1 thread / all) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name in sorted({k[0] for k in groups}):
        s, c = groups.get((name, "surfmesh"), []), groups.get((name, "cgal"), [])
        s1 = groups.get((name, "surfmesh-1t"), [])
        if not s or not c:
            continue
        ts, ds = med([r["seconds"] for r in s]), med([r["domain_seconds"] for r in s])
        t1 = med([r["seconds"] for r in s1]) if s1 else float("nan")
        d1 = med([r["domain_seconds"] for r in s1]) if s1 else float("nan")
        tc, dc = med([r["seconds"] for r in c]), med([r["domain_seconds"] for r in c])
        print(
            f"| {name} ({s[0]['in_faces']}) | {s[0]['vertices']} | {t1:.3f} / {ts:.3f} | {ds:.3f} | {c[0]['vertices']} "
            f"| {tc:.3f} | {dc:.3f} | {tc / t1:.2f}x / {tc / ts:.2f}x | {(tc + dc) / (t1 + d1):.2f}x / {(tc + dc) / (ts + ds):.2f}x |"
        )


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "bench/results")
    for title, name, fn in [
        ("3D Delaunay construction", "dt3.jsonl", dt3),
        ("Implicit surfaces (angle 30)", "implicit.jsonl", implicit),
        ("Polyhedral remeshing (size 0.05, distance 0.005)", "polyhedral.jsonl", polyhedral),
    ]:
        p = out / name
        if p.exists():
            print(f"\n### {title}\n")
            fn(load(p))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Run surfmesh over the corpus and validate every output independently.

    python run_corpus.py [--binary target/fast/surfmesh] [--driver python|cli]
                         [--corpus validation/corpus.toml] [--out validation/out]
                         [--only NAME,...] [--list]

For each case of the corpus file: run `surfmesh implicit NAME` or `surfmesh
remesh IN` with the case's arguments and `--json`, through the Python module
(py_driver.py, the default driver: it takes the same arguments) or, for cases
with `driver = "cli"` and with `--driver cli`, the binary; validate the output with
validate.py against its input (the input mesh, or the built-in implicit
surface), and check the case's expectations.  Writes summary.md, summary.csv,
one NAME.report.json and one NAME_angles.png (angle histogram) per case into
the output directory.  Exits 1 when any output breaks an expectation, 2 when
the corpus cannot be run at all (no binary, bad corpus file).
"""

from __future__ import annotations

import argparse
import csv
import glob
import json
import os
import shlex
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import implicits  # noqa: E402
import validate  # noqa: E402

ANGLE_SLACK = 0.01  # degrees: output coordinates are rounded when written
KNOWN_REQUIRE = {"closed", "manifold", "oriented", "outward", "no_self_intersections", "complete", "cli_agrees"}


# ----------------------------------------------------------------------------- corpus


def load_corpus(path: str) -> tuple[list[dict], dict]:
    """Cases (defaults filled in, asset files added) and the defaults table."""
    with open(path, "rb") as f:
        data = tomllib.load(f)
    defaults = {"angle": 30.0, "hausdorff_rel": 0.01, "timeout": 300, "require": ["closed", "manifold"]}
    defaults.update(data.get("defaults", {}))
    bad = set(defaults["require"]) - KNOWN_REQUIRE
    if bad:
        raise ValueError(f"unknown require entries {sorted(bad)}; known: {sorted(KNOWN_REQUIRE)}")
    cases = []
    names = set()
    for c in data.get("cases", []):
        for key in ("name", "kind", "input"):
            if key not in c:
                raise ValueError(f"corpus case {c} lacks {key!r}")
        if c["kind"] not in ("implicit", "remesh"):
            raise ValueError(f"case {c['name']}: kind must be implicit or remesh")
        if c["name"] in names:
            raise ValueError(f"duplicate case name {c['name']}")
        names.add(c["name"])
        cases.append({**defaults, **c})
    assets = data.get("assets")
    if assets:
        listed = {os.path.normpath(c["input"]) for c in cases if c["kind"] == "remesh"}
        pats = assets.get("glob", [])
        pats = [pats] if isinstance(pats, str) else pats
        extra = {k: v for k, v in assets.items() if k != "glob"}
        for pat in pats:
            for p in sorted(glob.glob(os.path.join(ROOT, pat))):
                rel = os.path.relpath(p, ROOT)
                if os.path.normpath(rel) in listed:
                    continue
                name = "asset-" + os.path.splitext(os.path.basename(rel))[0]
                if name in names:
                    continue
                names.add(name)
                cases.append({**defaults, **extra, "name": name, "kind": "remesh", "input": rel, "auto": True})
    return cases, defaults


def resolve_input(case: dict) -> str:
    p = case["input"]
    return p if os.path.isabs(p) else os.path.normpath(os.path.join(ROOT, p))


# ----------------------------------------------------------------------------- one case


def _tail(text: str, n: int = 400) -> str:
    text = (text or "").strip()
    return text[-n:]


def parse_cli_json(stdout: str):
    """The CLI prints one JSON object; tolerate leading non-JSON lines."""
    stdout = stdout.strip()
    if not stdout:
        return None
    try:
        return json.loads(stdout)
    except json.JSONDecodeError:
        for line in reversed(stdout.splitlines()):
            line = line.strip()
            if line.startswith("{"):
                try:
                    return json.loads(line)
                except json.JSONDecodeError:
                    continue
    return None


def read_polylines(path: str) -> list[np.ndarray]:
    """CGAL's polylines format: per line, a point count then x y z per point."""
    out = []
    with open(path) as f:
        for line in f:
            v = line.split()
            if v and not v[0].startswith("#"):
                out.append(np.array(v[1:], dtype=np.float64).reshape(int(v[0]), 3))
    return out


def vertices_on_polylines(V: np.ndarray, polylines: list[np.ndarray], rel_tol: float = 1e-9) -> np.ndarray:
    """Which vertices lie on a polyline segment (within rel_tol of the box diagonal)."""
    diag = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0))) if len(V) else 1.0
    on = np.zeros(len(V), dtype=bool)
    for pl in polylines:
        for a, b in zip(pl[:-1], pl[1:]):
            ab = b - a
            t = np.clip(((V - a) @ ab) / max(float(ab @ ab), 1e-300), 0.0, 1.0)
            d = np.linalg.norm(V - (a + t[:, None] * ab), axis=1)
            on |= d <= rel_tol * diag
    return on


def build_command(binary: str, case: dict, out_mesh: str, ref_diag: float | None) -> list[str]:
    cmd = [binary, case["kind"]]
    cmd.append(case["input"] if case["kind"] == "implicit" else resolve_input(case))
    cmd += ["-o", out_mesh]
    args = list(case.get("args", []))
    if isinstance(case.get("args"), str):
        args = shlex.split(case["args"])
    if ref_diag is not None:
        if "size_rel" in case and "--size" not in args:
            args += ["--size", f"{case['size_rel'] * ref_diag:.6g}"]
        if "distance_rel" in case and "--distance" not in args:
            args += ["--distance", f"{case['distance_rel'] * ref_diag:.6g}"]
    if case.get("bbox") and "--bbox" not in args:
        args += ["--bbox", ",".join(f"{float(x):g}" for x in case["bbox"])]
    if "--angle" not in args:
        args += ["--angle", f"{float(case['angle']):g}"]
    if "--write-features" not in args:
        # The protected feature curves, so the angle check can tell feature triangles apart
        # (remesh inputs' creases, implicit SDF built-ins' and expressions' creases).
        args.append("--write-features")
    cmd += args
    cmd.append("--json")
    return cmd


def implicit_reference(case: dict) -> str | None:
    """The validator's implicit surface for an implicit case: `reference`, else the built-in of that name."""
    if case["kind"] != "implicit":
        return None
    if case.get("reference"):
        return case["reference"]
    return case["input"] if case["input"] in implicits.BUILTINS else None


def expected_topology(case: dict, input_report: dict | None) -> tuple[int | None, int | None]:
    genus = case.get("genus")
    comps = case.get("components")
    ref = implicit_reference(case)
    if ref in implicits.ALL:
        imp = implicits.ALL[ref]
        genus = imp.genus if genus is None else genus
        comps = imp.components if comps is None else comps
    elif input_report is not None:
        genus = input_report.get("genus") if genus is None else genus
        comps = input_report.get("components") if comps is None else comps
    return genus, comps


def angle_histogram(angles: np.ndarray, bound: float, title: str, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.2), dpi=100)
    a = angles[np.isfinite(angles)]
    ax.hist(a, bins=np.arange(0, 181, 1.0), color="#4477aa")
    ax.axvline(bound, color="#cc3311", linestyle="--", linewidth=1, label=f"bound {bound:g}°")
    if a.size:
        ax.axvline(a.min(), color="#228833", linewidth=1, label=f"min {a.min():.2f}°")
    ax.set_xlim(0, 180)
    ax.set_xlabel("triangle angle (degrees)")
    ax.set_ylabel("count")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


PY_DRIVER = os.path.join(HERE, "py_driver.py")


def launcher(binary: str, case: dict, driver: str) -> tuple[list[str], str]:
    """The program that runs a case and its name: the binary, or the module through
    py_driver.py (same arguments, same exit codes, same JSON report)."""
    chosen = case.get("driver", driver)
    if chosen == "cli":
        return [binary], "cli"
    return [sys.executable, PY_DRIVER], "python"


def run_case(binary: str, case: dict, out_dir: str, driver: str = "python") -> dict:
    name = case["name"]
    row = {"case": name, "kind": case["kind"], "input": case["input"], "failures": []}
    fail = row["failures"]
    require = set(case.get("require", []))
    ref_mesh = None
    input_report = None
    ref_diag = None
    if case["kind"] == "remesh":
        path = resolve_input(case)
        if not os.path.exists(path):
            fail.append(f"input {case['input']} not found")
            return row
        ref_mesh = validate.load_mesh(path)
        input_report = validate.topology(*ref_mesh)
        ref_diag = float(np.linalg.norm(ref_mesh[0].max(axis=0) - ref_mesh[0].min(axis=0)))
        row["input_genus"] = input_report.get("genus")
        if case.get("auto") and not (input_report["closed"] and input_report["manifold"]):
            row["skipped"] = "input is not a closed manifold"
            return row
    else:
        ref_name = implicit_reference(case)
        if ref_name is not None and ref_name not in implicits.ALL:
            fail.append(f"unknown reference implicit {ref_name!r} (validator knows {sorted(implicits.ALL)})")
            return row

    out_mesh = os.path.join(out_dir, f"{name}.obj")
    for stale in (out_mesh, out_mesh + ".polylines.txt"):
        if os.path.exists(stale):
            os.remove(stale)
    program, row["driver"] = launcher(binary, case, driver)
    cmd = program + build_command(binary, case, out_mesh, ref_diag)[1:]
    row["command"] = " ".join(shlex.quote(c) for c in cmd)
    t0 = time.time()
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=float(case.get("timeout", 300)))
    except subprocess.TimeoutExpired:
        fail.append(f"timeout after {case.get('timeout')} s")
        return row
    except OSError as e:
        fail.append(f"cannot run {binary}: {e}")
        return row
    row["wall_seconds"] = time.time() - t0
    cli = parse_cli_json(res.stdout)
    row["cli"] = cli
    if "expect_exit" in case:
        # A rejected input: the CLI must exit with this code and explain itself on stderr.
        row["expected_exit"] = int(case["expect_exit"])
        row["stderr"] = _tail(res.stderr, 2000)
        if res.returncode != int(case["expect_exit"]):
            fail.append(f"surfmesh exited {res.returncode}, expected {case['expect_exit']}")
        elif not res.stderr.strip():
            fail.append("surfmesh gave no message on stderr")
        elif case.get("stderr_contains") and case["stderr_contains"] not in res.stderr:
            fail.append(f"stderr lacks {case['stderr_contains']!r}")
        with open(os.path.join(out_dir, f"{name}.report.json"), "w") as f:
            json.dump(validate._clean({"case": case, "command": row["command"], "exit": res.returncode,
                                       "stderr": row["stderr"], "input": input_report, "failures": fail}), f, indent=1)
        return row
    if res.returncode != 0:
        fail.append(f"surfmesh exited {res.returncode}: {_tail(res.stderr) or _tail(res.stdout)}")
    if cli is None:
        fail.append("surfmesh printed no JSON report")
    if not os.path.exists(out_mesh):
        fail.append("no output mesh written")
        return row

    V, F = validate.load_mesh(out_mesh)
    rep = validate.validate_arrays(
        V, F, reference=ref_mesh, implicit=implicit_reference(case), samples=case.get("samples"),
    )
    rep["file"] = out_mesh
    row["report"] = rep

    # Expectations.
    exp_genus, exp_comps = expected_topology(case, input_report)
    row["expected_genus"], row["expected_components"] = exp_genus, exp_comps
    if "closed" in require and not (rep["closed"] and rep["watertight"]):
        fail.append(f"not closed ({rep['boundary_edges']} boundary edges, {rep['boundary_loops']} loops)")
    if "manifold" in require and not rep["manifold"]:
        fail.append(f"not manifold ({rep['non_manifold_edges']} edges, {rep['non_manifold_vertices']} vertices)")
    if "oriented" in require and not rep["consistently_oriented"]:
        fail.append(f"inconsistent orientation ({rep['inconsistent_edges']} edges)")
    if "outward" in require and not rep["outward"]:
        fail.append(f"normals not outward (signed volume {rep['signed_volume']:.4g})")
    if "no_self_intersections" in require and rep["self_intersecting_pairs"]:
        fail.append(f"{rep['self_intersecting_pairs']} self-intersecting face pairs")
    if "complete" in require and cli is not None and cli.get("complete") is False:
        fail.append(f"surfmesh stopped early: {cli.get('stop_reason')}")
    if exp_genus is not None and rep["genus"] != exp_genus:
        fail.append(f"genus {rep['genus']} != expected {exp_genus}")
    if exp_comps is not None and rep["components"] != exp_comps:
        fail.append(f"components {rep['components']} != expected {exp_comps}")
    bound = float(case["angle"])
    row["angle_bound"] = bound
    min_angle = rep["min_angle_deg"]
    polylines = out_mesh + ".polylines.txt"
    if os.path.exists(polylines) and len(F):
        # Protected sharp features: triangles with a vertex on a feature curve may be under
        # the bound (a small input angle leaves no room); every other triangle must meet it.
        on_feature = vertices_on_polylines(V, read_polylines(polylines))
        at_feature = on_feature[F].any(axis=1)
        face_min = np.nanmin(validate.angles_deg(V, F), axis=1)
        row["feature_faces"] = int(at_feature.sum())
        row["feature_faces_below_bound"] = int((face_min[at_feature] < bound - ANGLE_SLACK).sum())
        rest = face_min[~at_feature]
        min_angle = float(rest.min()) if rest.size else None
        row["min_angle_away_from_features"] = min_angle
    # A sealed output (parts of the solid closer than the minimum size) may have a few triangles
    # under the bound where it was sealed: `below_bound_share` allows that share of the
    # triangles away from features, and every other case keeps the strict minimum.
    share = float(case.get("below_bound_share", 0.0))
    if share > 0.0 and len(F):
        face_min = np.nanmin(validate.angles_deg(V, F), axis=1)
        if os.path.exists(polylines):
            face_min = face_min[~at_feature]
        below = int((face_min < bound - ANGLE_SLACK).sum())
        row["faces_below_bound_away_from_features"] = below
        if below > share * max(len(face_min), 1):
            fail.append(f"{below} of {len(face_min)} triangles under the bound {bound:g}, allowed share {share:g}")
    elif min_angle is None or min_angle < bound - ANGLE_SLACK:
        got = "none" if min_angle is None else f"{min_angle:.3f}"
        fail.append(f"min angle {got} < bound {bound:g} (- {ANGLE_SLACK})")
    hb = case.get("hausdorff_rel")
    row["hausdorff_bound"] = hb
    d = rep.get("distance", {})
    if hb is not None and d.get("hausdorff_rel") is not None and d["hausdorff_rel"] > float(hb):
        fail.append(f"Hausdorff/diagonal {d['hausdorff_rel']:.3e} > bound {float(hb):.3e}")
    if "cli_agrees" in require and isinstance(cli, dict):
        for key, mine in (("closed", rep["closed"]), ("manifold", rep["manifold"]), ("genus", rep["genus"]),
                          ("components", rep["components"]), ("faces", rep["faces"]), ("vertices", rep["vertices"])):
            if key in cli and cli[key] is not None and cli[key] != mine:
                fail.append(f"surfmesh reports {key}={cli[key]}, validator finds {mine}")
        if isinstance(cli.get("min_angle_deg"), (int, float)) and rep["min_angle_deg"] is not None:
            if abs(cli["min_angle_deg"] - rep["min_angle_deg"]) > 0.05:
                fail.append(f"surfmesh reports min angle {cli['min_angle_deg']:.3f}, validator {rep['min_angle_deg']:.3f}")

    angles = validate.angles_deg(V, F).reshape(-1)
    png = os.path.join(out_dir, f"{name}_angles.png")
    angle_histogram(angles, bound, f"{name}: {len(F)} faces, min {rep['min_angle_deg'] or 0:.2f}°", png)
    row["histogram"] = os.path.basename(png)
    with open(os.path.join(out_dir, f"{name}.report.json"), "w") as f:
        json.dump(validate._clean({"case": {k: v for k, v in case.items()}, "command": row["command"],
                                   "cli": cli, "validation": rep, "failures": fail}), f, indent=1)
    return row


# ----------------------------------------------------------------------------- summary

COLUMNS = [
    ("case", "case"), ("kind", "kind"), ("driver", "driver"), ("V", "V"), ("F", "F"), ("cli_s", "CLI s"), ("complete", "complete"),
    ("closed", "closed"), ("manifold", "manifold"), ("genus", "genus (exp)"), ("components", "comps (exp)"),
    ("min_angle", "min angle (bound)"), ("below30", "<30° share"), ("max_re", "max R/e"), ("si", "SI pairs"),
    ("hausdorff_rel", "Hausdorff/diag (bound)"), ("rms_rel", "RMS/diag"), ("result", "result"),
]


def summary_fields(row: dict) -> dict:
    rep = row.get("report") or {}
    cli = row.get("cli") or {}
    d = rep.get("distance") or {}

    def fmt(v, f="{:.3g}"):
        return "" if v is None else f.format(v)

    result = "skipped" if row.get("skipped") else ("PASS" if not row["failures"] else "FAIL")
    if "expected_exit" in row and not row["failures"]:
        result = f"PASS (exit {row['expected_exit']})"
    return {
        "case": row["case"],
        "kind": row["kind"],
        "driver": row.get("driver", ""),
        "V": rep.get("vertices", ""),
        "F": rep.get("faces", ""),
        "cli_s": fmt(cli.get("seconds"), "{:.2f}"),
        "complete": cli.get("complete", ""),
        "closed": rep.get("closed", ""),
        "manifold": rep.get("manifold", ""),
        "genus": f"{rep.get('genus', '')} ({row.get('expected_genus', '')})" if rep else "",
        "components": f"{rep.get('components', '')} ({row.get('expected_components', '')})" if rep else "",
        "min_angle": f"{fmt(rep.get('min_angle_deg'), '{:.2f}')} ({fmt(row.get('angle_bound'), '{:g}')})" if rep else "",
        "below30": fmt(rep.get("share_below_30"), "{:.4f}"),
        "max_re": fmt(rep.get("max_radius_edge"), "{:.3f}"),
        "si": rep.get("self_intersecting_pairs", ""),
        "hausdorff_rel": f"{fmt(d.get('hausdorff_rel'), '{:.2e}')} ({fmt(row.get('hausdorff_bound'), '{:.0e}')})" if d else "",
        "rms_rel": fmt(d.get("rms_rel"), "{:.2e}"),
        "result": result,
    }


def write_summary(rows: list[dict], out_dir: str, binary: str, seconds: float) -> str:
    fields = [summary_fields(r) for r in rows]
    with open(os.path.join(out_dir, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=[k for k, _ in COLUMNS] + ["failures", "command"])
        w.writeheader()
        for r, fl in zip(rows, fields):
            w.writerow({**fl, "failures": "; ".join(r["failures"]) or r.get("skipped", ""),
                        "command": r.get("command", "")})
    lines = [
        "| " + " | ".join(h for _, h in COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
    ]
    for fl in fields:
        lines.append("| " + " | ".join(str(fl[k]) for k, _ in COLUMNS) + " |")
    table = "\n".join(lines)
    bad = [r for r in rows if r["failures"]]
    md = [
        "# surfmesh corpus validation",
        "",
        f"Binary: `{os.path.relpath(binary, ROOT) if os.path.isabs(binary) else binary}`; "
        f"{len(rows)} cases in {seconds:.0f} s; {len(bad)} failing.",
        "Checked independently with trimesh + libigl (validation/validate.py); self-intersections are exact, "
        "not sampled. Hausdorff and RMS are relative to the reference's bounding-box diagonal.",
        "",
        table,
        "",
    ]
    if bad:
        md.append("## Failures")
        md.append("")
        for r in bad:
            md.append(f"- **{r['case']}**: " + "; ".join(r["failures"]))
        md.append("")
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(md))
    return table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "fast", "surfmesh"))
    ap.add_argument("--driver", choices=["python", "cli"], default="python",
                    help="run cases through the Python module (py_driver.py; needs `import surfmesh`) "
                         "or the binary; cases with driver = \"cli\" always use the binary")
    ap.add_argument("--corpus", default=os.path.join(HERE, "corpus.toml"))
    ap.add_argument("--out", default=os.path.join(HERE, "out"))
    ap.add_argument("--only", default=None, help="comma-separated case names")
    ap.add_argument("--list", action="store_true", help="print the cases and exit")
    args = ap.parse_args(argv)

    try:
        cases, _ = load_corpus(args.corpus)
    except (OSError, ValueError, tomllib.TOMLDecodeError) as e:
        print(f"run_corpus: bad corpus {args.corpus}: {e}", file=sys.stderr)
        return 2
    if args.only:
        want = set(args.only.split(","))
        unknown = want - {c["name"] for c in cases}
        if unknown:
            print(f"run_corpus: unknown cases {sorted(unknown)}", file=sys.stderr)
            return 2
        cases = [c for c in cases if c["name"] in want]
    if args.list:
        for c in cases:
            print(f"{c['name']:<20} {c['kind']:<9} {c['input']}")
        return 0
    binary = os.path.abspath(args.binary) if os.sep in args.binary else args.binary
    if os.sep in binary and not os.access(binary, os.X_OK):
        print(f"run_corpus: surfmesh binary {binary} not found or not executable "
              "(build it with: cargo build --profile fast -p surfmesh-cli)", file=sys.stderr)
        return 2
    if args.driver == "python" and any(c.get("driver", "python") == "python" for c in cases):
        try:
            import surfmesh  # noqa: F401
        except ImportError as e:
            print(f"run_corpus: the Python driver needs the surfmesh module ({e}); install it "
                  "(pip install ./python) or pass --driver cli", file=sys.stderr)
            return 2
    os.makedirs(args.out, exist_ok=True)
    t0 = time.time()
    rows = []
    for c in cases:
        t = time.time()
        try:
            row = run_case(binary, c, args.out, args.driver)
        except Exception as e:  # a crash of the validator on one case must not hide the others
            row = {"case": c["name"], "kind": c["kind"], "input": c["input"],
                   "failures": [f"validation crashed: {type(e).__name__}: {e}"]}
        rows.append(row)
        status = "skipped" if row.get("skipped") else ("ok" if not row["failures"] else "FAIL")
        print(f"[{status:>7}] {c['name']:<20} {time.time() - t:6.1f}s  " + "; ".join(row["failures"]), flush=True)
    table = write_summary(rows, args.out, binary, time.time() - t0)
    print()
    print(table)
    print(f"\nwrote {os.path.join(args.out, 'summary.md')} and summary.csv")
    failing = [r for r in rows if r["failures"]]
    passed = len([r for r in rows if not r["failures"] and not r.get("skipped")])
    print(f"corpus: {passed} passed, {len(failing)} failed")
    return 1 if failing else 0


if __name__ == "__main__":
    sys.exit(main())

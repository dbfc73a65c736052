#!/usr/bin/env python3
"""surfmesh's command line, run through the Python module: the corpus's Python path.

    python py_driver.py implicit NAME|EXPR -o OUT [options] [--json]
    python py_driver.py remesh IN -o OUT [options] [--json]

Takes the subset of ``surfmesh implicit`` / ``surfmesh remesh`` flags the corpus uses, calls
``surfmesh.mesh_implicit`` / ``surfmesh.read`` + ``surfmesh.remesh``, writes OUT with
``surfmesh.write`` and prints the report dict as JSON, so run_corpus.py can validate a
module run exactly as it validates a CLI run. The exit codes are the CLI's: 2 for bad input
(``ValueError``), 1 for a failed run (``RuntimeError``), 3 for an incomplete run (the mesh is
written), 0 otherwise; the message goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings


def parse(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="py_driver.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("command", choices=["implicit", "remesh"])
    ap.add_argument("input")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--size")
    ap.add_argument("--distance")
    ap.add_argument("--min-size")
    ap.add_argument("--angle", type=float)
    ap.add_argument("--eps", type=float)
    ap.add_argument("--lambda", dest="lam", type=float)
    ap.add_argument("--algo", dest="algorithm")
    ap.add_argument("--max-vertices", type=int)
    ap.add_argument("--threads", type=int)
    ap.add_argument("--seed", type=int)
    ap.add_argument("--bbox")
    ap.add_argument("--features")
    ap.add_argument("--write-features", action="store_true")
    ap.add_argument("--input", dest="input_mode")
    ap.add_argument("--allow-open", action="store_true")
    ap.add_argument("--json", action="store_true")
    # A bounding box starting with a minus sign ("--bbox -1.5,...") reads as a flag to
    # argparse: glue it to its flag.
    glued, i = [], 0
    while i < len(argv):
        if argv[i] == "--bbox" and i + 1 < len(argv):
            glued.append(f"--bbox={argv[i + 1]}")
            i += 2
        else:
            glued.append(argv[i])
            i += 1
    return ap.parse_args(glued)


def length(text: str | None):
    """A length flag as the module takes it: a number, or the string when it is a percentage."""
    if text is None or text.endswith("%"):
        return text
    return float(text)


def options(a: argparse.Namespace) -> dict:
    """The module's keyword arguments for the flags given (the others keep its defaults)."""
    kw = {
        "size": length(a.size), "distance": length(a.distance), "min_size": length(a.min_size),
        "angle": a.angle, "eps": a.eps, "lam": a.lam, "algorithm": a.algorithm,
        "max_vertices": a.max_vertices, "threads": a.threads, "seed": a.seed, "features": a.features,
    }
    kw = {k: v for k, v in kw.items() if v is not None}
    kw["progress"] = False
    if a.write_features:
        kw["features_out"] = a.output + ".polylines.txt"
    if a.command == "implicit":
        if a.bbox:
            kw["bbox"] = [float(x) for x in a.bbox.split(",")]
    else:
        if a.input_mode:
            kw["input"] = a.input_mode
        if a.allow_open:
            kw["allow_open"] = True
    return kw


def run(a: argparse.Namespace) -> int:
    import surfmesh

    kw = options(a)
    with warnings.catch_warnings():
        # An incomplete run warns; here the exit code (3) says it, as the CLI's does.
        warnings.simplefilter("ignore", RuntimeWarning)
        if a.command == "implicit":
            V, F, report = surfmesh.mesh_implicit(a.input, **kw)
        else:
            V0, F0 = surfmesh.read(a.input)
            V, F, report = surfmesh.remesh(V0, F0, **kw)
    surfmesh.write(a.output, V, F)
    report["output"] = a.output
    report["driver"] = "python"
    if a.json:
        print(json.dumps(report))
    if not report.get("complete", True):
        print(f"warning: stopped early: {report.get('stop_reason')}", file=sys.stderr)
        return 3
    return 0


def main(argv: list[str] | None = None) -> int:
    a = parse(sys.argv[1:] if argv is None else argv)
    try:
        return run(a)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except RuntimeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

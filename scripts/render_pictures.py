#!/usr/bin/env python3
"""Regenerates the README's pictures: input and surfmesh output side by side, one PNG
per model, flat-shaded with edges drawn, rendered off-screen with matplotlib.

    python3 scripts/render_pictures.py                      # every model
    python3 scripts/render_pictures.py --only fandisk       # one model
    python3 scripts/render_pictures.py --args fandisk="--size 1% --input auto"
    python3 scripts/render_pictures.py --bin target/release/surfmesh

Dependencies: numpy and matplotlib (the versions pinned in validation/requirements.txt).
When they are not importable, the script creates scripts/.venv-pictures, installs them
there and runs itself again with that interpreter. The surfmesh binary is
target/release/surfmesh or target/fast/surfmesh, whichever is newer, else it is built
with `cargo build --profile fast -p surfmesh-cli`. Meshes come from ../shared/meshes.

For each model the script runs the CLI (`remesh` or `implicit`, with the model's
arguments below or those of --args), then `surfmesh check --json` against the input
for the Hausdorff distance, writes docs/pictures/NAME.png (kept under 300 KB by a
256-colour palette) and docs/pictures/results.json, and prints one README line per
model.
"""
import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MESHES = ROOT.parent / "shared" / "meshes"
OUT = ROOT / "docs" / "pictures"
VENV = ROOT / "scripts" / ".venv-pictures"
PINS = ["numpy==2.4.6", "matplotlib==3.11.2"]
MAX_BYTES = 300_000

# name -> how to mesh it and how to look at it. `input` is a file in ../shared/meshes,
# or None for an implicit surface (then `surface` is its name or expression, and the
# left panel shows a fine mesh of it, `reference_args`, standing in for the function).
# elev/azim: matplotlib's camera angles in degrees (z up); axes: where the model's x, y
# and z go for the picture (spot is y-up, the rocker arm lies along z).
MODELS = {
    "spot": dict(input="spot.obj", args="--size 1.5%", elev=15, azim=125, axes="x,-z,y"),
    "rocker-arm": dict(input="rocker-arm.obj", args="--size 1.5%", elev=50, azim=-75, axes="y,z,x"),
    # Sharp creases are not protected yet; rerun with the feature options when they land.
    "fandisk": dict(input="fandisk.obj", args="--size 1.5%", elev=25, azim=-140),
    "genus2": dict(
        input=None,
        surface="genus2",
        args="--size 1.5%",
        reference_args="--size 0.6% --distance 0.05%",
        elev=40,
        azim=-60,
    ),
}


def ensure_deps():
    """Re-runs the script in scripts/.venv-pictures when numpy/matplotlib are missing."""
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
        return
    except ImportError:
        pass
    py = VENV / "bin" / "python"
    if Path(sys.prefix).resolve() == VENV.resolve():
        sys.exit(f"render_pictures: numpy/matplotlib missing even in {VENV}")
    if not py.exists():
        print(f"render_pictures: creating {VENV}", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
        subprocess.run(
            [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", *PINS],
            check=True,
        )
    os.execv(str(py), [str(py), __file__, *sys.argv[1:]])


def find_binary(explicit):
    if explicit:
        return Path(explicit).resolve()
    found = [ROOT / "target" / p / "surfmesh" for p in ("release", "fast")]
    found = [p for p in found if p.exists()]
    if found:
        return max(found, key=lambda p: p.stat().st_mtime)
    subprocess.run(["cargo", "build", "--profile", "fast", "-p", "surfmesh-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "fast" / "surfmesh"


def surfmesh(binary, *args):
    """Runs the CLI with --json and returns its report; exits on failure (3 = incomplete is kept)."""
    cmd = [str(binary), *map(str, args), "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 3):
        sys.exit(f"render_pictures: {shlex.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    return json.loads(p.stdout)


def read_obj(path):
    """Vertices (n, 3) and triangles (m, 3) of an OBJ; polygons are fanned."""
    import numpy as np

    vs, fs = [], []
    with open(path, encoding="utf-8-sig", errors="replace") as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vs.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                idx = [i - 1 if i > 0 else len(vs) + i for i in idx]
                fs.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return np.asarray(vs, float), np.asarray(fs, int)


def draw(ax, V, F, elev, azim, title, center, radius, edges=True):
    """Flat-shaded, edges drawn (unless not `edges`), back faces culled (the meshes are closed)."""
    import numpy as np
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    tri = V[F]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    e, a = np.radians(elev), np.radians(azim)
    eye = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    front = n @ eye > 0
    tri, n = tri[front], n[front]
    # A key light above the camera's left, plus ambient: every face gets its own shade.
    light = eye + np.array([-0.4 * np.sin(a), 0.4 * np.cos(a), 0.6])
    light /= np.linalg.norm(light)
    shade = 0.25 + 0.75 * np.clip(n @ light, 0, 1)
    base = np.array([0.55, 0.68, 0.85])
    colors = np.clip(shade[:, None] * base, 0, 1)
    edge = (0.1, 0.12, 0.18, 0.55) if edges else "none"
    faces = Poly3DCollection(tri, facecolors=colors, edgecolors=edge, linewidths=0.15)
    ax.add_collection3d(faces)
    for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), center):
        set_lim(c - radius, c + radius)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()
    ax.set_title(title, fontsize=11)


def reorient(V, axes):
    """The vertices in picture coordinates: `axes` names, for each picture axis, the
    model axis it shows ("x,-z,y": x' = x, y' = -z, z' = y, so a y-up model stands
    up). Use rotations only (an even number of swaps and signs), or faces turn inside out."""
    import numpy as np

    cols = []
    for a in axes.split(","):
        sign = -1.0 if a.startswith("-") else 1.0
        cols.append(sign * V[:, "xyz".index(a.lstrip("-"))])
    return np.stack(cols, axis=1)


def render(name, spec, left, right, labels, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from PIL import Image

    axes = spec.get("axes", "x,y,z")
    left = (reorient(left[0], axes), left[1])
    right = (reorient(right[0], axes), right[1])
    V = np.vstack([left[0], right[0]])
    lo, hi = V.min(axis=0), V.max(axis=0)
    # matplotlib leaves a wide margin around a 3D box: zoom in past the extent.
    center, radius = (lo + hi) / 2, (hi - lo).max() / 2 * 0.72
    fig = plt.figure(figsize=(12, 6), dpi=100)
    for k, ((v, f), label) in enumerate(zip((left, right), labels)):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        # The stand-in for an implicit function is shown without its (fine) edges.
        edges = k == 1 or spec["input"] is not None
        draw(ax, v, f, spec["elev"], spec["azim"], label, center, radius, edges)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.93, wspace=0)
    with tempfile.NamedTemporaryFile(suffix=".png") as tmp:
        fig.savefig(tmp.name)
        plt.close(fig)
        # A 256-colour palette keeps flat shading exact enough and the file small.
        Image.open(tmp.name).convert("RGB").quantize(256).save(path, optimize=True)
    size = path.stat().st_size
    if size > MAX_BYTES:
        sys.exit(f"render_pictures: {path} is {size} bytes (> {MAX_BYTES}); coarsen the mesh or shrink the figure")
    return size


def mesh_model(binary, name, spec, args, work):
    """Runs the CLI on one model; returns (left mesh, right mesh, labels, numbers)."""
    out = work / f"{name}.obj"
    if spec["input"]:
        src = MESHES / spec["input"]
        run = surfmesh(binary, "remesh", src, "-o", out, *shlex.split(args))
        check = surfmesh(binary, "check", out, "--reference", src)
        left = read_obj(src)
        left_label = f"input {spec['input']}: {len(left[0])} vertices"
        command = f"surfmesh remesh {spec['input']} {args}"
    else:
        ref = work / f"{name}-reference.obj"
        surfmesh(binary, "implicit", spec["surface"], "-o", ref, *shlex.split(spec["reference_args"]))
        run = surfmesh(binary, "implicit", spec["surface"], "-o", out, *shlex.split(args))
        check = surfmesh(binary, "check", out, "--implicit", spec["surface"])
        left = read_obj(ref)
        left_label = f"implicit surface {spec['surface']} (drawn from a fine mesh)"
        command = f"surfmesh implicit {spec['surface']} {args}"
    right = read_obj(out)
    numbers = dict(
        command=command,
        vertices=run["vertices"],
        faces=run["faces"],
        complete=run["complete"],
        genus=run["genus"],
        min_angle_deg=run["min_angle_deg"],
        seconds=run["seconds"],
        hausdorff_relative=check["distance"]["hausdorff_relative"],
    )
    right_label = f"surfmesh: {run['vertices']} vertices, min angle {run['min_angle_deg']:.1f}°"
    if not run["complete"]:
        right_label += " (incomplete)"
    return left, right, (left_label, right_label), numbers


def main():
    ensure_deps()
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", choices=sorted(MODELS), help="render only these models")
    ap.add_argument(
        "--args",
        action="append",
        default=[],
        metavar="NAME=ARGS",
        help="CLI options for one model instead of its defaults, e.g. fandisk='--size 1%%'",
    )
    ap.add_argument("--bin", help="the surfmesh binary (default: the newest of target/release, target/fast)")
    opts = ap.parse_args()
    overrides = {}
    for item in opts.args:
        name, sep, args = item.partition("=")
        if not sep or name not in MODELS:
            ap.error(f"--args {item!r}: expected NAME=ARGS with NAME one of {', '.join(MODELS)}")
        overrides[name] = args
    binary = find_binary(opts.bin)
    OUT.mkdir(parents=True, exist_ok=True)
    results_path = OUT / "results.json"
    results = json.loads(results_path.read_text()) if results_path.exists() else {}
    with tempfile.TemporaryDirectory() as work:
        for name in opts.only or MODELS:
            spec = MODELS[name]
            args = overrides.get(name, spec["args"])
            left, right, labels, numbers = mesh_model(binary, name, spec, args, Path(work))
            size = render(name, spec, left, right, labels, OUT / f"{name}.png")
            results[name] = numbers
            print(f"{name}: {OUT / (name + '.png')} ({size // 1000} KB)", file=sys.stderr)
    results_path.write_text(json.dumps(results, indent=2, sort_keys=True) + "\n")
    for name in MODELS:
        if name in results:
            r = results[name]
            print(
                f"`{r['command']}`: {r['vertices']} vertices, min angle {r['min_angle_deg']:.1f}°, "
                f"Hausdorff {100 * r['hausdorff_relative']:.3f}% of the diagonal"
                + ("" if r["complete"] else " (incomplete)")
            )


if __name__ == "__main__":
    main()

"""A stand-in for the surfmesh binary (tests of run_corpus.py only).

Implements the CLI contract's shape: `implicit NAME -o OUT [...] --json` and
`remesh IN -o OUT [...] --json`, writing known meshes. FAKE_SURFMESH_MODE:
  good  (default) correct outputs
  hole  drops one face from every output, but still claims closed = true
  crash exits 3 without output
"""

import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))

import numpy as np  # noqa: E402
import trimesh  # noqa: E402

import validate  # noqa: E402
from shapes import torus, write_obj  # noqa: E402


def main(argv):
    mode = os.environ.get("FAKE_SURFMESH_MODE", "good")
    if mode == "crash":
        print("fake surfmesh: crash", file=sys.stderr)
        return 3
    kind, src = argv[0], argv[1]
    out = argv[argv.index("-o") + 1]
    t0 = time.time()
    if kind == "implicit":
        if src == "sphere":
            m = trimesh.creation.icosphere(subdivisions=4)
            V, F = np.asarray(m.vertices), np.asarray(m.faces)
        elif src == "torus":
            V, F = torus(nu=96, nv=40)
        elif src.startswith("min("):  # the two-spheres expression
            m = trimesh.creation.icosphere(subdivisions=4)
            V = np.concatenate([m.vertices, np.asarray(m.vertices) + [3.0, 0.0, 0.0]])
            F = np.concatenate([m.faces, np.asarray(m.faces) + len(m.vertices)])
        else:
            print(f"fake surfmesh: no implicit {src}", file=sys.stderr)
            return 1
    elif kind == "remesh":
        V, F = validate.load_mesh(src)
        r = validate.topology(V, F)
        if not (r["closed"] and r["manifold"]):
            print(f"error: {src}: the input is not closed (hint: close the holes)", file=sys.stderr)
            return 2
    else:
        return 2
    if mode == "hole":
        F = F[1:]
    write_obj(out, V, F)
    rep = validate.topology(*validate.weld(V, F))
    q = validate.quality(V, F)
    print(json.dumps({
        "vertices": rep["vertices"], "faces": rep["faces"], "seconds": time.time() - t0, "complete": True,
        "closed": True, "manifold": rep["manifold"], "genus": rep["genus"], "components": rep["components"],
        "min_angle_deg": q["min_angle_deg"],
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

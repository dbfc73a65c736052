#!/usr/bin/env bash
# Million-face inputs as a user meets them: the whole CLI run (reading, set-up, meshing,
# writing) of surfmesh with its default threads and with one, beside CGAL Mesh_3 with
# feature protection (cgal_polyhedral --features 60), in one run, at surfmesh's default
# criteria (size 2%, distance 0.1% of the diagonal, angle 30).
#
#   CGAL_BIN=/path/to/bin bash scripts/bench_large.sh
#
# Inputs (written by validation/.venv's trimesh and manifold3d into a temporary directory):
# spot.obj subdivided four times (1.5M faces, closed) and a manifold3d sphere of 1.1M faces.
# Prints one line per program and input: wall seconds, best of 2, and the output's vertices.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
CGAL_BIN=${CGAL_BIN:-$ROOT/bench/cgal/bin}
PY=$ROOT/validation/.venv/bin/python
cargo build --quiet --release -p surfmesh-cli
S=$ROOT/target/release/surfmesh
O=$(mktemp -d)
trap 'rm -rf "$O"' EXIT
"$PY" -c 'import manifold3d' 2>/dev/null || "$PY" -m pip install --quiet manifold3d
"$PY" - "$ROOT/../shared/meshes/spot.obj" "$O" <<'EOF'
import sys, trimesh, manifold3d
spot, out = sys.argv[1], sys.argv[2]
m = trimesh.load(spot, force="mesh")
m = trimesh.Trimesh(m.vertices, m.faces)  # one vertex per position: closed
for _ in range(4):
    m = m.subdivide()
m.export(f"{out}/spot_big.obj")
s = manifold3d.Manifold.sphere(1.0, 1500).to_mesh()
trimesh.Trimesh(s.vert_properties[:, :3], s.tri_verts).export(f"{out}/sphere_big.obj")
EOF
best() {
  for _ in 1 2; do /usr/bin/time -f "%e" "$@" >/dev/null 2>"$O/time"; tail -1 "$O/time"; done | sort -n | head -1
}
echo "input faces tool wall_s vertices"
for m in spot_big sphere_big; do
  IN="$O/$m.obj"
  read -r FACES DIAG < <("$PY" -c "
import trimesh, numpy as np
t = trimesh.load('$IN', force='mesh', process=False)
print(len(t.faces), np.linalg.norm(t.bounds[1] - t.bounds[0]))")
  R=$("$PY" -c "print($DIAG * 0.02)"); D=$("$PY" -c "print($DIAG * 0.001)")
  echo "$m $FACES surfmesh $(best "$S" remesh "$IN" -q -o "$O/s.obj") $("$S" check "$O/s.obj" --json | "$PY" -c 'import json,sys; print(json.load(sys.stdin)["vertices"])')"
  echo "$m $FACES surfmesh-1-thread $(best "$S" remesh "$IN" -q --threads 1 -o "$O/s.obj")"
  if [ -x "$CGAL_BIN/cgal_polyhedral" ]; then
    echo "$m $FACES cgal-mesh3 $(cd "$O" && best "$CGAL_BIN/cgal_polyhedral" --in "$IN" --method mesh3 \
      --angle 30 --radius "$R" --distance "$D" --features 60 --out "$O/c.off") $("$S" check "$O/c.off" --json | "$PY" -c 'import json,sys; print(json.load(sys.stdin)["vertices"])')"
  fi
done

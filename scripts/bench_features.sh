#!/usr/bin/env bash
# Sharp features and dirty meshes as a user meets them: the release CLI at its defaults (and
# fandisk side by side with CGAL Mesh_3 with feature protection), wall times best of 3.
#
#   bash scripts/bench_features.sh          # CGAL anchors are built into bench/cgal if missing
#   CGAL_BIN=/path/to/bin bash scripts/bench_features.sh
#
# Prints one line per run; quality of the fandisk outputs from scripts/crease_metrics.py
# (needs validation/.venv: bash validation/run.sh creates it). Numbers in README.md.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
M=$ROOT/../shared/meshes
CGAL_BIN=${CGAL_BIN:-$ROOT/bench/cgal/bin}
if [ ! -x "$CGAL_BIN/cgal_polyhedral" ]; then
  ANCHOR=$ROOT/../shared/anchors/cgal
  mkdir -p "$ROOT/bench/cgal"
  cp -r "$ANCHOR/." "$ROOT/bench/cgal/" && chmod -R u+w "$ROOT/bench/cgal"
  (cd "$ROOT/bench/cgal" && ./build.sh)
  CGAL_BIN=$ROOT/bench/cgal/bin
fi
cargo build --quiet --release -p surfmesh-cli
S=$ROOT/target/release/surfmesh
PY=$ROOT/validation/.venv/bin/python
O=$(mktemp -d)
trap 'rm -rf "$O"' EXIT

# Best of 3 wall times of a command (its output discarded).
best() {
  for _ in 1 2 3; do /usr/bin/time -f "%e" "$@" >/dev/null 2>"$O/time" ; tail -1 "$O/time"; done | sort -n | head -1
}

echo "== fandisk, size 1.5% / distance 0.15% of the diagonal (7.6156), angle 30"
FAN=(remesh "$M/fandisk.obj" --size 1.5% --distance 0.15% --angle 30 -q)
echo "surfmesh default threads: $(best "$S" "${FAN[@]}" -o "$O/fan.obj") s"
echo "surfmesh --threads 1:     $(best "$S" "${FAN[@]}" -o "$O/fan.obj" --threads 1) s"
echo "surfmesh --features off:  $(best "$S" "${FAN[@]}" -o "$O/fan-off.obj" --features off) s"
echo "CGAL Mesh_3 --features 60: $(best "$CGAL_BIN/cgal_polyhedral" --in "$M/fandisk.obj" --method mesh3 \
  --angle 30 --radius 0.11423383 --distance 0.011423383 --features 60 --out "$O/fan-cgal.off") s"
if [ -x "$PY" ]; then
  for f in fan.obj fan-off.obj fan-cgal.off; do "$PY" scripts/crease_metrics.py "$M/fandisk.obj" "$O/$f"; done
fi

echo "== cube-minus-sphere at the defaults"
for f in 60 off; do
  echo "--features $f: $(best "$S" implicit cube-minus-sphere -o "$O/cms.obj" --features "$f" -q) s"
  "$S" implicit cube-minus-sphere -o "$O/cms.obj" --features "$f" --json | python3 -c "
import json, sys
r = json.load(sys.stdin); p = r.get('protection') or {}
print(' complete', r['complete'], 'V', r['vertices'], 'genus', r['genus'], 'links missing',
      p.get('links_missing'), 'corners missing', p.get('corners_missing'), r.get('stop_reason') or '')"
done

echo "== dirty meshes at the defaults (--input auto), unprotected and protected"
for m in teapot suzanne cow stanford-bunny; do
  for f in off 60; do
    "$S" remesh "$M/$m.obj" -o "$O/$m.obj" --features "$f" --json 2>/dev/null | python3 -c "
import json, sys
r = json.load(sys.stdin); p = r.get('protection') or {}
print('$m --features $f: complete', r['complete'], 'V', r['vertices'], 'mesh s %.2f' % r['seconds'],
      'closed', r['closed'], 'genus', r['genus'],
      'bad edges', r['boundary_edges'] + r['non_manifold_edges'],
      'curves', p.get('curves'), 'unprotected', p.get('curves_unprotected'))"
  done
done

# CAD parts and scans surfmesh has never seen (scripts/bench_inputs.py writes them), at
# fandisk's criteria, side by side with CGAL Mesh_3 --features 60 on one thread each. CGAL
# runs in the temporary directory: where it aborts (lens135-scan) it dumps its state into
# the working directory.
if [ -x "$PY" ]; then
  "$PY" -c 'import manifold3d' 2>/dev/null || "$PY" -m pip install --quiet manifold3d
  "$PY" scripts/bench_inputs.py "$S" "$O/in"
  echo "== CAD parts and scans: size 1.5% / distance 0.15% / angle 30, --threads 1 vs CGAL"
  for m in plate lbracket flange wedge twoboxes lens135-fine lens135-scan \
           gear nut thinbox spherebox bushing cone slot notched cross cup; do
    IN="$O/in/$m.obj"
    DIAG=$("$PY" -c "
import sys; sys.path.insert(0, 'validation'); import validate, numpy as np
V, _ = validate.load_mesh('$IN'); print(np.linalg.norm(V.max(0) - V.min(0)))")
    R=$(python3 -c "print($DIAG * 0.015)"); D=$(python3 -c "print($DIAG * 0.0015)")
    echo "$m surfmesh: $(best "$S" remesh "$IN" --size 1.5% --distance 0.15% --angle 30 --threads 1 -q -o "$O/$m.obj") s," \
      "CGAL: $(cd "$O" && best timeout 300 "$CGAL_BIN/cgal_polyhedral" --in "$IN" --method mesh3 --angle 30 \
        --radius "$R" --distance "$D" --features 60 --out "$O/$m-cgal.off") s"
    for f in "$O/$m.obj" "$O/$m-cgal.off"; do
      if [ -s "$f" ]; then
        "$PY" scripts/crease_metrics.py "$IN" "$f" && "$S" check "$f" | grep -E "closed|genus"
      else
        echo "  $(basename "$f"): no output"
      fi
    done
  done
fi

#!/usr/bin/env bash
# How much the normal-deviation p99 of fandisk moves with the criteria, for surfmesh and for
# CGAL Mesh_3 with feature protection: both at size 1.5% and distance 0.15% of the diagonal
# (angle 30, feature angle 60) scaled by 0.96 ... 1.04, side by side in one run.
#
#   CGAL_BIN=/path/to/bin bash scripts/bench_p99_sweep.sh
#
# One line per scale and tool: vertices, normal-deviation p99 (degrees), crease distance mean
# and max (/ diagonal), from scripts/crease_metrics.py (needs validation/.venv). The p99 is the
# top 1% of the faces, which sit on the curved parts whose input facets turn by 22.4° from one
# to the next: it depends on where a few dozen triangles happen to fall.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
IN=$ROOT/../shared/meshes/fandisk.obj
CGAL_BIN=${CGAL_BIN:-$ROOT/bench/cgal/bin}
PY=$ROOT/validation/.venv/bin/python
cargo build --quiet --release -p surfmesh-cli
S=$ROOT/target/release/surfmesh
O=$(mktemp -d)
trap 'rm -rf "$O"' EXIT
cd "$O"  # CGAL writes its state here when it aborts
DIAG=7.6156
metrics() {
  "$PY" "$ROOT/scripts/crease_metrics.py" "$IN" "$2" | "$PY" -c "import json, sys
d = json.load(sys.stdin)
print('$1', d['vertices'], '%.2f' % d['normal_deviation_p99'], '%.2e' % d['crease_distance_mean'], '%.2e' % d['crease_distance_max'])"
}
echo "scale tool vertices p99_deg crease_mean crease_max"
for f in 0.96 0.98 0.99 1.00 1.01 1.02 1.04; do
  r=$("$PY" -c "print(0.015 * $DIAG * $f)")
  d=$("$PY" -c "print(0.0015 * $DIAG * $f)")
  "$CGAL_BIN/cgal_polyhedral" --in "$IN" --method mesh3 --angle 30 --radius "$r" --distance "$d" \
    --features 60 --out "$O/c.off" >/dev/null 2>&1 && metrics "$f cgal" "$O/c.off"
  "$S" remesh "$IN" --size "$r" --distance "$d" --angle 30 -q -o "$O/s.obj" && metrics "$f surfmesh" "$O/s.obj"
done

#!/usr/bin/env bash
# Side-by-side benchmark of surfmesh against CGAL 5.5 (Debian libcgal-dev) on
# this machine, in one run: 3D Delaunay, implicit surface meshing, polyhedral
# remeshing. Writes bench/results/*.jsonl and prints Markdown tables
# (scripts/bench_table.py). About 15 minutes on 2 cores.
#
#   bash scripts/bench_vs_cgal.sh            # needs: apt-get install libcgal-dev
#   REPEAT=5 bash scripts/bench_vs_cgal.sh
#   SKIP_DT3=1 bash scripts/bench_vs_cgal.sh   # keep bench/results/dt3.jsonl
#
# Each configuration runs REPEAT times (FINE_REPEAT times for the fine
# 0.02/0.001 setting, default 2); the tables take the median. Programs of one
# configuration run back to back, so machine noise hits both sides alike.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
ANCHOR=${ANCHOR:-$ROOT/../shared/anchors/cgal}
REPEAT=${REPEAT:-3}
OUT=$ROOT/bench/results
CGAL=$ROOT/bench/cgal
mkdir -p "$OUT" "$CGAL"

if [ ! -x "$CGAL/bin/cgal_implicit" ]; then
  # The anchor folder is read-only: build a copy.
  rm -rf "$CGAL/src"; cp -r "$ANCHOR/." "$CGAL/"; chmod -R u+w "$CGAL"
  (cd "$CGAL" && ./build.sh)
fi
cargo build --release -p del3d --example bench
cargo build --release -p surfmesh --example bench_implicit --example bench_polyhedral
T=$ROOT/target/release/examples

: > "$OUT/implicit.jsonl"; : > "$OUT/polyhedral.jsonl"
if [ -z "${SKIP_DT3:-}" ]; then
: > "$OUT/dt3.jsonl"
for n in 100000 1000000; do
  for d in cube sphere; do
    for i in $(seq 1 "$REPEAT"); do
      "$CGAL/bin/cgal_dt3" --n $n --dist $d --seed 1 --variant default | sed 's/^{/{"who":"cgal",/' >> "$OUT/dt3.jsonl"
      "$T/bench" --n $n --points $d --seed 1 | sed 's/^{/{"who":"surfmesh",/' >> "$OUT/dt3.jsonl"
      "$T/bench" --n $n --points $d --seed 1 --threads 1 | sed 's/^{/{"who":"surfmesh-1t",/' >> "$OUT/dt3.jsonl"
    done
  done
done
fi

for setting in "0.05 0.005" "0.02 0.001"; do
  set -- $setting
  for s in sphere torus genus2 tanglecube; do
    rep=$REPEAT; [ "$1" = 0.02 ] && rep=${FINE_REPEAT:-2}
    for m in surface_mesher mesh3; do
      for i in $(seq 1 $rep); do
        "$CGAL/bin/cgal_implicit" --surface $s --method $m --angle 30 --radius $1 --distance $2 --seed 0 \
          | sed 's/^{/{"who":"cgal",/' >> "$OUT/implicit.jsonl"
      done
    done
    "$T/bench_implicit" --surface $s --size $1 --distance $2 --angle 30 --repeat $rep \
      | sed 's/^{/{"who":"surfmesh",/' >> "$OUT/implicit.jsonl"
    RAYON_NUM_THREADS=1 "$T/bench_implicit" --surface $s --size $1 --distance $2 --angle 30 --repeat $rep \
      | sed 's/^{/{"who":"surfmesh-1t",/' >> "$OUT/implicit.jsonl"
  done
done

# Polyhedral: remesh fine Surface_mesher meshes of genus2 and tanglecube.
for s in genus2 tanglecube; do
  in=$OUT/${s}_fine.off
  [ -f "$in" ] || "$CGAL/bin/cgal_implicit" --surface $s --method surface_mesher --radius 0.02 --distance 0.001 \
      --out "$in" > /dev/null
  for i in $(seq 1 "$REPEAT"); do
    "$CGAL/bin/cgal_polyhedral" --in "$in" --method mesh3 --angle 30 --radius 0.05 --distance 0.005 --seed 0 \
      | sed 's/^{/{"who":"cgal",/' >> "$OUT/polyhedral.jsonl"
  done
  "$T/bench_polyhedral" --in "$in" --size 0.05 --distance 0.005 --angle 30 --repeat "$REPEAT" \
    | sed 's/^{/{"who":"surfmesh",/' >> "$OUT/polyhedral.jsonl"
  RAYON_NUM_THREADS=1 "$T/bench_polyhedral" --in "$in" --size 0.05 --distance 0.005 --angle 30 --repeat "$REPEAT" \
    | sed 's/^{/{"who":"surfmesh-1t",/' >> "$OUT/polyhedral.jsonl"
done

python3 scripts/bench_table.py "$OUT"

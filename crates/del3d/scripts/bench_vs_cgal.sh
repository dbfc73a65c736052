#!/usr/bin/env bash
# Side-by-side construction benchmark: del3d's bench example vs CGAL's cgal_dt3 (EPICK,
# Delaunay_triangulation_3 range insert), same point distributions, interleaved runs.
#   CGAL_DT3=/tmp/cgal-anchor/bin/cgal_dt3 REPEAT=3 crates/del3d/scripts/bench_vs_cgal.sh
# Prints one table row per (n, points) with the best (minimum) wall time of REPEAT runs, for
# from_points (parallel from 200k points on a multi-core machine) and for --threads 1.
set -euo pipefail
cd "$(dirname "$0")/../../.."
CGAL_DT3=${CGAL_DT3:-/tmp/cgal-anchor/bin/cgal_dt3}
REPEAT=${REPEAT:-3}
cargo build --release -p del3d --example bench >&2
OURS=target/release/examples/bench
echo "| n | points | del3d s (from_points) | del3d s (1 thread) | CGAL s | CGAL/del3d | CGAL/del3d 1 thread | del3d tets | CGAL tets | del3d bytes/point |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for n in 100000 1000000; do
  for kind in cube sphere; do
    best_o=999; best_c=999; best_1=999; line_o=""; line_c=""
    for _ in $(seq "$REPEAT"); do
      l1=$($OURS --n "$n" --points "$kind" --seed 1 --threads 1)
      s1=$(echo "$l1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["seconds"])')
      if python3 -c "import sys; sys.exit(0 if $s1 < $best_1 else 1)"; then best_1=$s1; fi
      lo=$($OURS --n "$n" --points "$kind" --seed 1)
      lc=$($CGAL_DT3 --n "$n" --dist "$kind" --seed 1 --variant default)
      so=$(echo "$lo" | python3 -c 'import json,sys; print(json.load(sys.stdin)["seconds"])')
      sc=$(echo "$lc" | python3 -c 'import json,sys; print(json.load(sys.stdin)["seconds"])')
      if python3 -c "import sys; sys.exit(0 if $so < $best_o else 1)"; then best_o=$so; line_o=$lo; fi
      if python3 -c "import sys; sys.exit(0 if $sc < $best_c else 1)"; then best_c=$sc; line_c=$lc; fi
    done
    python3 - "$line_o" "$line_c" "$best_1" <<'PY'
import json, sys
o = json.loads(sys.argv[1]); c = json.loads(sys.argv[2]); s1 = float(sys.argv[3])
print(f"| {o['n']} | {o['points']} | {o['seconds']:.3f} | {s1:.3f} | {c['seconds']:.3f} | {c['seconds']/o['seconds']:.2f} | {c['seconds']/s1:.2f} | {o['tets']} | {c['tets']} | {o['bytes_per_point']:.0f} |")
PY
  done
done

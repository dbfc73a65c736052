#!/usr/bin/env bash
# Vertex and face counts of a fixed set of CLI runs (the corpus settings plus
# DelSmSurf2, lfs-relative and open-surface runs), one line per run, so that a
# refactoring can be checked to leave every output unchanged:
#
#   bash scripts/output_counts.sh > before.txt   # on the old commit
#   bash scripts/output_counts.sh > after.txt    # on the new one
#   diff before.txt after.txt
#
# BIN overrides the binary (default: build target/fast/surfmesh).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --quiet --profile fast -p surfmesh-cli
  BIN="${CARGO_TARGET_DIR:-target}/fast/surfmesh"
fi
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT
M=../shared/meshes

run() {
  local name="$1"; shift
  local json
  json="$("$BIN" "$@" -o "$OUT/$name.obj" --json 2>/dev/null || true)"
  python3 -c '
import json, sys
name = sys.argv[1]
try:
    r = json.loads(sys.argv[2])
except Exception:
    print(f"{name} error"); sys.exit(0)
m = r.get("output", r)
def find(d, k):
    if isinstance(d, dict):
        if k in d: return d[k]
        for v in d.values():
            x = find(v, k)
            if x is not None: return x
    return None
print(name, "V", find(r, "vertices"), "F", find(r, "faces"), "complete", find(r, "complete"), "genus", find(r, "genus"))
' "$name" "$json"
}

for t in 1 2; do
  export RAYON_NUM_THREADS=$t
  for s in sphere torus genus2 tanglecube; do
    run "$s-t$t" implicit "$s" --size 0.1 --distance 0.01
    run "$s-r05-t$t" implicit "$s" --size 0.05 --distance 0.005
  done
  run "two-spheres-t$t" implicit 'min(x^2+y^2+z^2-1, (x-3)^2+y^2+z^2-1)' --bbox=-1.5,-1.5,-1.5,4.5,1.5,1.5 --size 0.1 --distance 0.01
  run "torus-eps-t$t" implicit torus --eps 0.3 --distance 0.01
  run "torus-eps-size-t$t" implicit torus --eps 0.3 --size 0.1
  run "genus2-default-t$t" implicit genus2
  for s in sphere torus genus2; do
    run "$s-dss2-t$t" implicit "$s" --algo delsmsurf2
  done
  for m in spot rocker-arm fandisk; do
    run "$m-t$t" remesh "$M/$m.obj" --size 2% --distance 0.1%
  done
  run "spot-default-t$t" remesh "$M/spot.obj"
  run "bunny-open-t$t" remesh "$M/stanford-bunny.obj" --allow-open --size 3% --distance 0.2%
done

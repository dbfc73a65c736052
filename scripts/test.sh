#!/usr/bin/env bash
# The whole test suite: formatting, lints, docs and layout limits; the Rust
# unit/integration/end-to-end tests; then the independent Python validation
# (trimesh + libigl) of real outputs.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all --check
cargo clippy --workspace --all-targets -- -D warnings
# Library crates only: the CLI binary shares the name `surfmesh` with the library.
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps -p del3d -p mesh -p oracle -p meshio -p surfmesh
python3 scripts/check_sizes.py

cargo test --workspace --profile fast

if [ -f validation/requirements.txt ]; then
  bash validation/run.sh
fi

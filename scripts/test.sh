#!/usr/bin/env bash
# The whole test suite: formatting, lints, docs and layout limits; the Rust
# unit/integration/end-to-end tests; then the independent Python validation
# (trimesh + libigl) of real outputs.
set -euo pipefail
cd "$(dirname "$0")/.."

# Lints and docs in the test profile: the build scripts and proc macros they compile are
# the ones the tests reuse (the dev profile builds them again, at opt-level 3).
cargo fmt --all --check
cargo clippy --profile fast --workspace --all-targets -- -D warnings
# Library crates only: the CLI binary shares the name `surfmesh` with the library.
RUSTDOCFLAGS="-D warnings" cargo doc --profile fast --no-deps -p del3d -p mesh -p oracle -p meshio -p surfmesh
python3 scripts/check_sizes.py

# Every test target and the doc tests; the examples are not linked (clippy above checked
# that they compile; each one is a mesher build of its own).
cargo test --workspace --profile fast --lib --bins --tests
cargo test --workspace --profile fast --doc

if [ -f validation/requirements.txt ]; then
  bash validation/run.sh
fi

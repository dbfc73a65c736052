#!/usr/bin/env bash
# The whole test suite: Rust unit/integration/end-to-end tests, then the
# independent Python validation (trimesh + libigl) of real outputs.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --workspace --profile fast

if [ -f validation/requirements.txt ]; then
  bash validation/run.sh
fi

#!/usr/bin/env bash
# Python validation of surfmesh: pytest on validate.py / run_corpus.py, then the corpus run
# against the real binary. Needs only python3 (>= 3.11, with venv + pip) and cargo.
#
#   bash validation/run.sh            # tests + corpus
#   SURFMESH_CORPUS=0 bash validation/run.sh   # tests only
#   SURFMESH_CORPUS=1 bash validation/run.sh   # the corpus must run (fail if the CLI cannot be built)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$HERE")"
VENV="$HERE/.venv"
PYTHON="${PYTHON:-python3}"
CORPUS="${SURFMESH_CORPUS:-auto}"

if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
  echo "validation: needs Python >= 3.11 as \$PYTHON or python3 (found: $("$PYTHON" --version 2>&1 || echo none))" >&2
  exit 1
fi
if [ ! -x "$VENV/bin/python" ]; then
  echo "validation: creating $VENV"
  "$PYTHON" -m venv "$VENV"
fi
PY="$VENV/bin/python"

# Reinstall only when requirements.txt (or the interpreter) changed.
STAMP="$VENV/.requirements.stamp"
WANT="$( (cat "$HERE/requirements.txt"; "$PY" -c 'import sys; print(sys.version)') | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$STAMP" 2>/dev/null || true)" != "$WANT" ]; then
  echo "validation: installing requirements into $VENV"
  "$PY" -m pip install --quiet --disable-pip-version-check --upgrade pip
  "$PY" -m pip install --quiet --disable-pip-version-check -r "$HERE/requirements.txt"
  echo "$WANT" > "$STAMP"
fi

export MPLBACKEND=Agg

# The Python module: build the abi3 wheel with the workspace's fast profile (it reuses
# target/), install it into the venv, run its tests. SURFMESH_PYTHON=0 skips this.
if [ "${SURFMESH_PYTHON:-1}" != "0" ]; then
  WHEELS="$ROOT/target/wheels"
  rm -f "$WHEELS"/surfmesh-*.whl
  (cd "$ROOT/python" && "$PY" -m maturin build --quiet --profile fast -o "$WHEELS")
  "$PY" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$WHEELS"/surfmesh-*.whl
  # From tests/, so that the source folder python/surfmesh (no extension) does not shadow the install.
  (cd "$ROOT/python/tests" && "$PY" -m pytest -q -p no:cacheprovider .)
fi

cd "$HERE"
"$PY" -m pytest -q -p no:cacheprovider tests

if [ "$CORPUS" = "0" ]; then
  echo "validation: corpus skipped (SURFMESH_CORPUS=0)"
  exit 0
fi

BIN="$ROOT/target/fast/surfmesh"
if ! (cd "$ROOT" && cargo build --quiet --profile fast -p surfmesh-cli); then
  if [ "$CORPUS" = "1" ]; then
    echo "validation: cannot build surfmesh-cli" >&2
    exit 1
  fi
  echo "validation: corpus skipped: surfmesh-cli does not build" >&2
  exit 0
fi
# The CLI must offer the contract's subcommands (it may still be a stub during development).
HELP="$("$BIN" --help 2>&1 || true)"
if ! grep -q "implicit" <<<"$HELP" || ! grep -q "remesh" <<<"$HELP"; then
  if [ "$CORPUS" = "1" ]; then
    echo "validation: $BIN has no implicit/remesh subcommands" >&2
    exit 1
  fi
  echo "validation: corpus skipped: $BIN has no implicit/remesh subcommands yet" >&2
  exit 0
fi
# The cases run through the Python module (py_driver.py) where it was installed above, the
# cases marked driver = "cli" through the binary.
DRIVER=python
if [ "${SURFMESH_PYTHON:-1}" = "0" ]; then DRIVER=cli; fi
"$PY" "$HERE/run_corpus.py" --binary "$BIN" --driver "$DRIVER" --out "$HERE/out"

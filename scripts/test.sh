#!/usr/bin/env bash
# The test command: set-up (idempotent), the import-cycle check, then every test of the
# workspace.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# Module import cycles fail the run before anything is built (the rooms are layered).
python3 scripts/check-module-cycles.py
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
cargo test --workspace --locked --features aerie-sim/window

#!/usr/bin/env bash
# The test command: set-up (idempotent), the import-cycle check, the docs check, then every
# test of the workspace.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# Module import cycles fail the run before anything is built (the rooms are layered).
python3 scripts/check-module-cycles.py
# Every path and verb the docs cite must exist (read from the sources, no build needed).
python3 scripts/check-docs.py
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
cargo test --workspace --locked --features aerie-sim/window

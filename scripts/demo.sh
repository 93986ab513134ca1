#!/usr/bin/env bash
# Sets up (scripts/setup.sh), renders a built-in synthetic scene and pulls its
# matte with no user input; prints where the outputs are.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# --overwrite replaces a previous demo output only, never files the tool did not write
exec .venv/bin/defocusmatte demo --overwrite --out "${1:-demo_out}"

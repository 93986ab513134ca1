#!/usr/bin/env bash
# Sets up (scripts/setup.sh) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cd tests  # import the installed package, not the source tree
exec ../.venv/bin/python -m pytest -q -p no:cacheprovider "$@" .

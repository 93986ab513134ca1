#!/usr/bin/env bash
# Sets up (scripts/setup.sh), lints (ruff) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/ruff check python tests benchmarks scripts  # (pyproject.toml [tool.ruff]: pyflakes and statement errors)
cd tests  # import the installed package, not the source tree
exec ../.venv/bin/python -m pytest -q -p no:cacheprovider "$@" .

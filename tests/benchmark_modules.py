"""Imports of benchmarks/<name>.py for the tests (the folder is scripts, not a package)."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

BENCHMARKS_DIR = Path(__file__).resolve().parents[1] / "benchmarks"


def benchmark_module(name):
    """benchmarks/<name>.py as a module (imported once; the folder goes on sys.path for its own imports)."""
    if name in sys.modules:
        return sys.modules[name]
    if str(BENCHMARKS_DIR) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS_DIR))
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS_DIR / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module

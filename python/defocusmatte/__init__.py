"""defocusmatte: alpha mattes from three images that differ only in focus.

The public API.  Functions backed by the C++ core are imported on first use,
so the pure-Python modules (``reference``, ``metrics``, ``synth``, ``trimap``)
import without the compiled extension.
"""
from __future__ import annotations

import importlib
import os

# The core's OpenMP threads sleep between parallel regions instead of spinning:
# on a loaded machine spinning threads steal the cores that do the work
# (measured 2.5-4x slower solves; BENCHMARKS.md).  Must be set before the
# extension loads libgomp; an explicit user setting wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

__version__ = "0.1.0"

_LAZY = {
    "simulate_sensors": "defocusmatte.model",
    "composite": "defocusmatte.model",
    "Rig": "defocusmatte.model",
    "psf_radius": "defocusmatte.model",
    "disk_kernel": "defocusmatte.model",
    "read_image": "defocusmatte.io",
    "write_image": "defocusmatte.io",
    "solve": "defocusmatte.solver",
    "SolveOptions": "defocusmatte.solver",
    "pull": "defocusmatte.pipeline",
    "PullOptions": "defocusmatte.pipeline",
}

__all__ = sorted(_LAZY)


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'defocusmatte' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(list(globals()) + __all__)

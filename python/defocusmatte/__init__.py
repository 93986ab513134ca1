"""defocusmatte: alpha mattes from three images that differ only in focus.

The public API.  Functions backed by the C++ core are imported on first use,
so the pure-Python modules (``reference``, ``metrics``, ``synth``, ``trimap``)
import without the compiled extension.
"""
from __future__ import annotations

import importlib
import os

# The core's OpenMP threads spin 5000 rounds (tens of microseconds) between
# parallel regions, then sleep.  benchmarks/adhoc/openmp_wait.py (320x240
# solve, 2 cores, session 13): idle 3.95 s against 3.87 s with a 50000-round
# spin and 4.65 s sleeping at once (OMP_WAIT_POLICY=PASSIVE); beside one busy
# process 10.5 s against 28.8 s and 7.2 s.  So PASSIVE or num_threads=1 is
# still best on a loaded machine.  Must be set before the extension loads
# libgomp; an explicit user setting of either variable wins.
if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["GOMP_SPINCOUNT"] = "5000"

try:  # one version number: pyproject.toml's, as installed
    from importlib.metadata import PackageNotFoundError, version as _installed_version
    __version__ = _installed_version("defocusmatte")
except PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "0+unknown"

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
    "refocus": "defocusmatte.layers",
    "filtered_composite": "defocusmatte.layers",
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

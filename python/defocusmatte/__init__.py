"""defocusmatte: alpha mattes from three images that differ only in focus.

The public API.  Functions backed by the C++ core are imported on first use,
so the pure-Python modules (``reference``, ``metrics``, ``synth``, ``trimap``)
import without the compiled extension.
"""
from __future__ import annotations

import importlib
import os

# The core's OpenMP threads spin about half a millisecond between parallel
# regions, then sleep: on an idle machine that measured 27% faster than
# sleeping at once (OMP_WAIT_POLICY=PASSIVE) and 7% faster than libgomp's
# 300 ms spin; with another busy process on the cores PASSIVE is best (2.3x
# faster than this), so set OMP_WAIT_POLICY=PASSIVE or num_threads=1 there
# (benchmarks/adhoc/openmp_wait.py).  Must be set before the extension loads
# libgomp; an explicit user setting of either variable wins.
if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["GOMP_SPINCOUNT"] = "50000"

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

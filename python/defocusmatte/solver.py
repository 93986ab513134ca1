"""The matting solver (paper §7) backed by the C++ core.

``solve`` finds alpha, F and B given the three sensor images, the two blur
radii and a trimap.  Options are the C++ ``SolveOptions`` struct (plain fields
with defaults, see cpp/solver/options.h); pass keyword overrides as a dict.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _core
from .trimap import read_trimap

__all__ = ["solve", "SolveOptions", "SolveResult", "make_options", "options_dict", "preset_options",
           "preset_overrides", "estimate_memory", "available_memory"]

SolveOptions = _core.SolveOptions
RegularizationWeights = _core.RegularizationWeights
InitialEstimate = _core.InitialEstimate
SolverPath = _core.SolverPath
SolvePreset = _core.SolvePreset


def _fields(cls):
    """The option fields a bound options class has (its properties), in binding order."""
    return [name for name, value in vars(cls).items() if isinstance(value, property)]


_REGULARIZATION_FIELDS = tuple(_fields(RegularizationWeights))  # read from the binding: never stale


@dataclass
class SolveResult:
    """alpha (H, W), foreground and background (H, W, C), straight colour,
    plus how the solve went: iterations, why it stopped, costs per term at
    start and end, seconds per stage."""

    alpha: np.ndarray
    foreground: np.ndarray
    background: np.ndarray
    iterations: int
    cg_iterations: int
    termination: str
    initial_costs: dict
    final_costs: dict
    seconds: dict
    cost_history: list = field(default_factory=list)
    level_paths: list = field(default_factory=list)  # minimiser per level, finest first
    # (H, W) standard deviation of alpha from the data's local Gauss-Newton
    # information at the solution (cpp/solver/confidence.h); 0 in known pixels
    alpha_sigma: np.ndarray = None
    noise_variance: float = 0.0  # sigma_n^2 of the weighted data residuals that alpha_sigma used

    def report(self):
        """A JSON-friendly summary (no arrays)."""
        return {"iterations": self.iterations, "cg_iterations": self.cg_iterations,
                "termination": self.termination, "initial_costs": self.initial_costs,
                "final_costs": self.final_costs, "seconds": self.seconds,
                "level_paths": self.level_paths}


def options_dict(options=None):
    """Every field of `options` (anything `make_options` takes) as a flat
    dict that `make_options` turns back into the same options: regularisation
    weights at the top level, enums by name."""
    options = make_options(options)
    out = {}
    for name in _fields(SolveOptions):
        value = getattr(options, name)
        if name == "regularization":
            out.update({key: getattr(value, key) for key in _REGULARIZATION_FIELDS})
        else:
            out[name] = value.name if isinstance(value, (InitialEstimate, SolverPath)) else value
    return out


def preset_options(name):
    """The SolveOptions of a named preset of the C++ core: "model" (the
    defaults) or "camera" (what `pull`, `video` and `defocusmatte-cli solve`
    use; cpp/solver/options.h says what it changes)."""
    preset = SolvePreset.__members__.get(name) if isinstance(name, str) else name
    if not isinstance(preset, SolvePreset):
        raise ValueError(f"unknown solver preset {name!r}: use " + " or ".join(SolvePreset.__members__))
    return _core.preset_options(preset)


def _changed(options):
    """The fields of `options` that differ from the defaults (no log callable)."""
    defaults = options_dict()
    return {k: v for k, v in options_dict(options).items() if k != "log" and defaults[k] != v}


def preset_overrides(name):
    """The fields in which preset `name` differs from the defaults, as a dict for `make_options`."""
    return _changed(preset_options(name))


def _options_state(options):
    state = options_dict(options)
    state.pop("log", None)  # a callable stays in its process
    return state


def _options_repr(options):
    return "SolveOptions(" + ", ".join(f"{k}={v!r}" for k, v in _changed(options).items()) + ")"


# pickling (by value, through make_options), comparison and a repr of the fields that differ from the
# defaults, so options travel to worker processes and read back in logs
SolveOptions.__reduce__ = lambda self: (make_options, (_options_state(self),))
SolveOptions.__eq__ = lambda self, other: (isinstance(other, SolveOptions)
                                           and _options_state(self) == _options_state(other))
SolveOptions.__hash__ = None
SolveOptions.__repr__ = _options_repr


def make_options(options=None):
    """A SolveOptions from None, a SolveOptions, or a dict of field overrides
    (regularisation weights may be given at the top level or under
    ``"regularization"``; ``initial`` as "neutral", "defocus", "estimate" or "noise")."""
    if isinstance(options, SolveOptions):
        return options
    out = SolveOptions()
    if options is None:
        return out
    if not isinstance(options, dict):
        raise ValueError("options must be None, a dict or a SolveOptions")
    options = dict(options)
    nested = options.pop("regularization", None) or {}
    # weights at the top level first, then those under "regularization", which win (pull puts its preset's
    # weights at the top level, a caller's overrides usually come nested)
    reg = {key: options.pop(key) for key in list(options) if key in _REGULARIZATION_FIELDS}
    if isinstance(nested, RegularizationWeights):
        reg.update({key: getattr(nested, key) for key in _REGULARIZATION_FIELDS})
    else:
        reg.update(nested)
    weights = out.regularization
    for key, value in reg.items():
        if key not in _REGULARIZATION_FIELDS:
            raise ValueError(f"unknown regularisation weight {key!r}")
        setattr(weights, key, float(value))
    out.regularization = weights
    for key, value in options.items():
        if not hasattr(out, key):
            raise ValueError(f"unknown solver option {key!r}")
        enum = {"initial": InitialEstimate, "path": SolverPath}.get(key)
        if enum is not None and not isinstance(value, enum):
            # (the binding takes the names too; its constructor says which names there are)
            value = enum(value) if isinstance(value, str) else None
            if value is None:
                raise ValueError(f"{key} must be one of {', '.join(map(repr, enum.__members__))}")
        setattr(out, key, value)
    out.check()
    return out


def estimate_memory(height, width, unknown_share=1.0, options=None, *, channels=3, radius=0.0):
    """Bytes a solve of a `height` x `width` frame needs (peak, the images not
    included) when `unknown_share` of its pixels are unknown; `radius`, the
    largest blur, matters only where the Ceres path runs.  `solve` refuses
    (ValueError) when this exceeds ``memory_limit_bytes`` (0: available_memory())."""
    if not 0.0 <= float(unknown_share) <= 1.0:
        raise ValueError(f"unknown_share must lie in [0, 1], got {unknown_share}")
    unknown = int(round(float(unknown_share) * int(height) * int(width)))
    return _core.estimate_solve_bytes(int(height), int(width), int(channels), unknown, make_options(options),
                                      float(radius))


def check_memory(height, width, unknown_share=1.0, options=None, *, channels=3, radius=0.0):
    """ValueError, naming the estimate and the limit, when a solve of this size
    would need more than ``memory_limit_bytes`` (0: available_memory()); the
    check `solve` makes, for front ends to make before their other stages."""
    if not 0.0 <= float(unknown_share) <= 1.0:
        raise ValueError(f"unknown_share must lie in [0, 1], got {unknown_share}")
    unknown = int(round(float(unknown_share) * int(height) * int(width)))
    _core.check_solve_memory(int(height), int(width), int(channels), unknown, make_options(options), float(radius))


def available_memory():
    """Bytes this process may still allocate: MemAvailable, or less where
    its cgroup (v2) memory limit is lower; 0 where neither can be read."""
    return _core.available_memory_bytes()


def solve(pinhole, foreground, background, trimap, rf, rb, options=None, *, initial=None,
          untextured_alpha=None, pixel_weights=None):
    """Solve for alpha, F and B (paper §7) from the three sensor images.

    Parameters
    ----------
    pinhole, foreground, background : (H, W, C) float32, linear
        The pinhole, foreground-focused and background-focused images.
    trimap : (H, W)
        0 = background, full scale (255 for uint8) = foreground, anything else
        unknown: `trimap.read_trimap`'s rule.
    rf, rb : float
        Blur (px) of the foreground plane in the background-focused image and
        of the background plane in the foreground-focused image.
    options : None, dict or SolveOptions
    initial : None or (alpha, foreground, background)
        A starting point for the free pixels (e.g. the previous video frame);
        replaces the §3 estimate and the coarse levels.
    untextured_alpha : None or (H, W) array in [0, 1]
        Alpha's start where the background shows no texture (the data
        barely move alpha there), in place of 1/2 or of painting the trusted
        estimates in (``paint_untextured``); e.g.
        `trimap.colour_foreground_probability`.
    pixel_weights : None or (pinhole, foreground, background), each None or (H, W) in [0, 1]
        Per-pixel weights on each sensor's data rows (None: 1): 0 drops a
        sensor's rows where it did not see the pinhole's pixel (the border a
        registration warp moved in).  Not with ``path="ceres"``; the automatic
        path then stays matrix-free.

    Returns
    -------
    SolveResult
    """
    out = _core.solve(pinhole, foreground, background, read_trimap(trimap), float(rf), float(rb),
                      make_options(options), initial, untextured_alpha, pixel_weights)
    s = out["summary"]
    return SolveResult(alpha=out["alpha"], foreground=out["foreground"], background=out["background"],
                       iterations=s["iterations"], cg_iterations=s["cg_iterations"],
                       termination=s["termination"], initial_costs=dict(s["initial_costs"]),
                       final_costs=dict(s["final_costs"]), seconds=dict(s["seconds"]),
                       cost_history=list(s["cost_history"]), level_paths=list(s["level_paths"]),
                       alpha_sigma=out["alpha_sigma"], noise_variance=float(out["noise_variance"]))

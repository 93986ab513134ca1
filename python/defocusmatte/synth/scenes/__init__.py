"""Procedural two-plane scenes (alpha, foreground, background) and their ideal images.

Every scene is built from nothing but a seed: no downloaded data.  Images follow
the project conventions (NOTES §1): float32, linear radiance in [0, 1], alpha
H×W, colours H×W×3.  Shapes are drawn on a supersampled canvas and box-filtered
down, so edges are anti-aliased and alpha is the true fractional pixel coverage.

One module per concern: scene, backgrounds, shapes, procedural, photo, sensors.
"""
from __future__ import annotations

from .scene import SCENE_NAMES, BACKGROUND_KINDS, Scene, _check_size  # noqa: F401
from .backgrounds import background_texture  # noqa: F401
from .shapes import rasterise_coverage  # noqa: F401
from .procedural import hair_scene, foreground_layer, noise_scene, square_scene, make_scene  # noqa: F401
from .photo import photo_scene  # noqa: F401
from .sensors import _filter_model, ideal_sensors  # noqa: F401

__all__ = [
    "Scene",
    "SCENE_NAMES",
    "BACKGROUND_KINDS",
    "background_texture",
    "hair_scene",
    "noise_scene",
    "square_scene",
    "photo_scene",
    "make_scene",
    "foreground_layer",
    "rasterise_coverage",
    "ideal_sensors",
]

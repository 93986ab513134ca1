"""The procedural scenes: hair, the noise logo and the square, and their foreground layers."""
from __future__ import annotations

import numpy as np

from .backgrounds import (_background_for, _coloured_texture, _random_background_colour, _smooth_texture,
                          _spectral_noise)
from .scene import SCENE_NAMES, Scene, _check_background_kind, _check_size, _rngs
from .shapes import _hair_shapes, _interval_coverage, _logo_shapes, _rasterise

__all__ = ["hair_scene", "noise_scene", "square_scene", "make_scene", "foreground_layer"]


# Linear-radiance hair tones: dark brown, auburn, blond, black.
_HAIR_TONES = np.array(
    [[0.045, 0.025, 0.012], [0.20, 0.085, 0.03], [0.50, 0.36, 0.17], [0.014, 0.012, 0.011]]
)


_SQUARE_YELLOW = (0.85, 0.72, 0.05)


_SQUARE_GREEN = (0.05, 0.42, 0.08)


def _hair_colour(rng, height, width):
    tone = _HAIR_TONES[rng.integers(len(_HAIR_TONES))]
    cutoff = 6.0 / max(min(height, width), 1)
    low = _spectral_noise(rng, height, width, 2.0, cutoff=cutoff)
    fine = _spectral_noise(rng, height, width, 0.2)
    shine = np.clip(_spectral_noise(rng, height, width, 1.5), 0.0, None)
    rgb = tone[None, None, :] * (1.0 + 0.3 * low[..., None]) * (1.0 + 0.3 * fine[..., None])
    rgb = rgb + 0.025 * shine[..., None] * np.array([1.0, 0.9, 0.75])
    return np.clip(rgb, 0.0, 1.0)


def hair_scene(height=240, width=320, *, seed=0, background="texture", strands=None):
    """Hair: many thin curved strands and an opaque head over a background plane.

    Strands are random smooth curves 0.5–2 px wide (tapering, anti-aliased), so
    alpha is fractional along them; the head is an opaque ellipse at the bottom.
    The foreground colour is a hair tone with fine noise.

    Parameters
    ----------
    height, width : int
        Size in pixels (default 240×320).
    seed : int
        Seed; the same seed gives the same scene.
    background : {"texture", "smooth"}
        Textured (multi-octave coloured noise, strong high frequencies) or smooth.
    strands : int, optional
        How many strands (default: 240 per 320 × 240 pixels, at least 24).

    Returns
    -------
    Scene
    """
    height, width = _check_size(height, width)
    _check_background_kind(background)
    if strands is not None and (not isinstance(strands, (int, np.integer)) or isinstance(strands, bool)
                                or not 0 <= strands <= 100000):
        raise ValueError(f"strands must be an integer in [0, 100000], got {strands!r}")
    shapes, foreground, background_rng = _hair_layer(seed, height, width, strands)
    alpha = _rasterise(shapes, height, width)
    back = _background_for(background_rng, height, width, background)
    return Scene("hair", alpha, foreground.astype(np.float32), back.astype(np.float32), seed)


def _noise_layer(seed, height, width):
    """Shapes, foreground colour and the colour distribution's mean for the noise scene."""
    shape_rng, colour_rng, foreground_rng, background_rng = _rngs(seed, 4)
    shapes = _logo_shapes(shape_rng, height, width)
    mean_colour = _random_background_colour(colour_rng)
    foreground = _coloured_texture(foreground_rng, height, width, mean_colour, contrast=0.45)
    return shapes, foreground, mean_colour, background_rng


def _hair_layer(seed, height, width, strands=None):
    """Shapes, foreground colour and the background's generator for the hair scene."""
    shape_rng, colour_rng, background_rng = _rngs(seed, 3)
    return (_hair_shapes(shape_rng, height, width, strands), _hair_colour(colour_rng, height, width),
            background_rng)


def foreground_layer(name, height=240, width=320, *, seed=0):
    """The foreground of a procedural scene as geometry plus colour (for moving it exactly).

    Parameters
    ----------
    name : {"hair", "noise"}
    height, width : int
    seed : int
        The same seed gives the same layer as ``hair_scene`` / ``noise_scene``.

    Returns
    -------
    shapes : list
        Opaque primitives; :func:`rasterise_coverage` turns them into alpha.
    foreground : ndarray, float32, H×W×3
        The layer's straight colour.
    """
    height, width = _check_size(height, width)
    if name == "hair":
        shapes, colour, _ = _hair_layer(seed, height, width)
    elif name == "noise":
        shapes, colour, _, _ = _noise_layer(seed, height, width)
    else:
        raise ValueError(f"foreground layer must be 'hair' or 'noise', got {name!r}")
    return shapes, colour.astype(np.float32)


def noise_scene(height=240, width=320, *, seed=0, background="texture"):
    """A noise logo over noise: foreground and background share one colour distribution.

    The paper's Fig. 7 corner case: a disc-and-bars shape (binary alpha with
    anti-aliased edges) whose colour is noise drawn from the same distribution as
    the background's, so the pinhole image shows no edge at all.

    Parameters
    ----------
    height, width : int
        Size in pixels (default 240×320).
    seed : int
        Seed; the same seed gives the same scene.
    background : {"texture", "smooth"}
        ``"texture"``: the same noise distribution as the foreground.
        ``"smooth"``: a low-frequency background instead.

    Returns
    -------
    Scene
    """
    height, width = _check_size(height, width)
    _check_background_kind(background)
    shapes, foreground, mean_colour, background_rng = _noise_layer(seed, height, width)
    alpha = _rasterise(shapes, height, width)
    if background == "texture":
        back = _coloured_texture(background_rng, height, width, mean_colour, contrast=0.45)
    else:
        back = _smooth_texture(background_rng, height, width, mean_colour)
    return Scene("noise", alpha, foreground.astype(np.float32), back.astype(np.float32), seed)


def square_scene(height=240, width=320, *, seed=0):
    """A textureless yellow square on green (the paper's Fig. 8).

    The square's edges sit at fractional positions and alpha is the exact
    pixel coverage, so the edge pixels are fractional.

    Parameters
    ----------
    height, width : int
        Size in pixels (default 240×320).
    seed : int
        Seed for the square's sub-pixel placement.

    Returns
    -------
    Scene
    """
    height, width = _check_size(height, width)
    (rng,) = _rngs(seed, 1)
    side = 0.45 * min(height, width)
    x0 = (width - side) / 2.0 + rng.uniform(-0.5, 0.5) * 0.1 * width - 0.5
    y0 = (height - side) / 2.0 + rng.uniform(-0.5, 0.5) * 0.1 * height - 0.5
    alpha = np.outer(_interval_coverage(height, y0, y0 + side), _interval_coverage(width, x0, x0 + side))
    foreground = np.broadcast_to(np.array(_SQUARE_YELLOW), (height, width, 3))
    back = np.broadcast_to(np.array(_SQUARE_GREEN), (height, width, 3))
    return Scene("square", alpha.astype(np.float32), foreground.astype(np.float32),
                 back.astype(np.float32), seed)


def make_scene(name, height=240, width=320, *, seed=0, background="texture"):
    """One of the procedural scenes by name.

    Parameters
    ----------
    name : {"hair", "noise", "square"}
    height, width : int
    seed : int
    background : {"texture", "smooth"}
        Ignored by ``"square"`` (its background is always flat green).

    Returns
    -------
    Scene
    """
    if name == "hair":
        return hair_scene(height, width, seed=seed, background=background)
    if name == "noise":
        return noise_scene(height, width, seed=seed, background=background)
    if name == "square":
        _check_background_kind(background)
        return square_scene(height, width, seed=seed)
    raise ValueError(f"scene must be one of {SCENE_NAMES}, got {name!r}")

"""Short synthetic clips: a moving foreground over a moving, textured background.

The foreground (hair or the noise logo) translates and rotates, the background
plane translates; every frame is rendered through the rig (thin-lens by default)
and comes with its exact ground truth.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Iterator, Tuple

import cv2
import numpy as np

from .degrade import DegradeOptions, degrade
from .scenes import (
    Scene,
    _check_size,
    background_texture,
    foreground_layer,
    ideal_sensors,
    rasterise_coverage,
)
from .thinlens import Camera, render_thin_lens

__all__ = ["Frame", "render_clip"]

_FOREGROUNDS = ("hair", "noise")
_RENDERERS = ("thinlens", "filter")


@dataclass
class Frame:
    """One frame of a clip: its index, ground truth and the rig's three images."""

    index: int
    scene: Scene
    sensors: Tuple[np.ndarray, np.ndarray, np.ndarray]


def _pair(value, what):
    try:
        x, y = value
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a pair (dx, dy), got {value!r}") from None
    if not all(isinstance(v, numbers.Real) and math.isfinite(v) for v in (x, y)):
        raise ValueError(f"{what} must hold two finite numbers, got {value!r}")
    return float(x), float(y)


def _warp(image, matrix, size, border):
    return cv2.warpAffine(np.ascontiguousarray(image, np.float32), matrix, size, flags=cv2.INTER_LINEAR,
                          borderMode=border)


def render_clip(n_frames, height=240, width=320, camera=None, seed=0, *, foreground="hair",
                background="texture", fg_velocity_px=(1.0, -0.5), fg_rotation_deg=0.5,
                bg_velocity_px=(-1.5, 0.25), renderer="thinlens", samples=64, supersample=2,
                degrade_options=None) -> Iterator[Frame]:
    """Render a clip frame by frame.

    Parameters
    ----------
    n_frames : int
        Number of frames (>= 1).
    height, width : int
        Frame size in pixels.
    camera : Camera, optional
        The rig (default ``Camera()``: r ≈ 6.7 px).
    seed : int
        Seed of the foreground, the background and any degradation.
    foreground : {"hair", "noise"}
        The moving layer: hair strands with a head, or the noise logo.
    background : {"texture", "smooth"}
        The background plane's kind.
    fg_velocity_px : (float, float)
        Foreground translation per frame, px.
    fg_rotation_deg : float
        Foreground rotation per frame about the frame centre, degrees.
    bg_velocity_px : (float, float)
        Background translation per frame, px.
    renderer : {"thinlens", "filter"}
        Ray-traced thin lens, or the filter model (Eq. 5) with ``camera.radii()``.
    samples, supersample : int
        Thin-lens sampling (see :func:`render_thin_lens`).
    degrade_options : DegradeOptions, optional
        Imperfections to apply to every frame (each frame draws its own noise).

    Yields
    ------
    Frame
        Frames 0 .. n_frames-1, each with the ground truth it was rendered from.
    """
    if isinstance(n_frames, bool) or not isinstance(n_frames, numbers.Integral) or n_frames < 1:
        raise ValueError(f"n_frames must be a positive integer, got {n_frames!r}")
    if foreground not in _FOREGROUNDS:
        raise ValueError(f"foreground must be one of {_FOREGROUNDS}, got {foreground!r}")
    if renderer not in _RENDERERS:
        raise ValueError(f"renderer must be one of {_RENDERERS}, got {renderer!r}")
    if degrade_options is not None and not isinstance(degrade_options, DegradeOptions):
        raise TypeError("degrade_options must be a DegradeOptions")
    height, width = _check_size(height, width)
    camera = Camera() if camera is None else camera
    fg_velocity = _pair(fg_velocity_px, "fg_velocity_px")
    bg_velocity = _pair(bg_velocity_px, "bg_velocity_px")
    if not isinstance(fg_rotation_deg, numbers.Real) or not math.isfinite(fg_rotation_deg):
        raise ValueError(f"fg_rotation_deg must be a finite number, got {fg_rotation_deg!r}")
    return _frames(int(n_frames), height, width, camera, seed, foreground, background,
                   fg_velocity, float(fg_rotation_deg), bg_velocity, renderer, samples, supersample,
                   degrade_options)


def _frames(n_frames, height, width, camera, seed, foreground, background, fg_velocity, fg_rotation,
            bg_velocity, renderer, samples, supersample, degrade_options):
    fg_seed, bg_seed, degrade_seed = (int(s.generate_state(1)[0])
                                      for s in np.random.SeedSequence(seed).spawn(3))
    last = n_frames - 1
    # The layer is made with a margin so motion and rotation never reveal the edge of its colour;
    # its shapes are redrawn at every frame's position, so alpha stays exactly anti-aliased.
    half_diagonal = math.hypot(height, width) / 2
    reach = math.hypot(*fg_velocity) * last + math.radians(abs(fg_rotation) * last) * half_diagonal
    fg_margin = int(math.ceil(reach)) + 2
    shapes, layer_colour = foreground_layer(foreground, height + 2 * fg_margin, width + 2 * fg_margin,
                                            seed=fg_seed)
    bg_margin_x = int(math.ceil(abs(bg_velocity[0]) * last)) + 2
    bg_margin_y = int(math.ceil(abs(bg_velocity[1]) * last)) + 2
    plane = background_texture(height + 2 * bg_margin_y, width + 2 * bg_margin_x, seed=bg_seed,
                               kind=background)
    size = (width, height)
    centre = ((width - 1) / 2.0, (height - 1) / 2.0)
    (rf, rb) = camera.radii()
    for index in range(n_frames):
        # content moves by +velocity per frame: dst = rotate(src) shifted by (motion - margin)
        fg_matrix = cv2.getRotationMatrix2D((centre[0] + fg_margin, centre[1] + fg_margin),
                                            fg_rotation * index, 1.0)
        fg_matrix[:, 2] += np.array(fg_velocity) * index - fg_margin
        alpha = rasterise_coverage(shapes, height, width, fg_matrix)  # redrawn: exact coverage every frame
        colour = _warp(layer_colour, fg_matrix, size, cv2.BORDER_REPLICATE)
        bg_matrix = np.array([[1.0, 0.0, bg_velocity[0] * index - bg_margin_x],
                              [0.0, 1.0, bg_velocity[1] * index - bg_margin_y]])
        back = _warp(plane, bg_matrix, size, cv2.BORDER_REFLECT_101)
        scene = Scene(foreground, alpha, np.clip(colour, 0.0, 1.0), np.clip(back, 0.0, 1.0), seed)
        if renderer == "thinlens":
            sensors = render_thin_lens(scene, camera, samples=samples, supersample=supersample, seed=index)
        else:
            sensors = ideal_sensors(scene, rf, rb)
        if degrade_options is not None:
            sensors = degrade(sensors, degrade_options, seed=degrade_seed + index)
        yield Frame(index, scene, sensors)

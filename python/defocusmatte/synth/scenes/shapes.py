"""Anti-aliased shapes (strands, the logo) rasterised to fractional coverage."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import cv2
import numpy as np

from .scene import _check_size

__all__ = ["rasterise_coverage"]


@dataclass(frozen=True)
class _Shape:
    """One opaque drawing primitive in scene coordinates (pixel centres at integers).

    ``kind`` is ``"ellipse"`` (``points``: the centre, ``size``: the two semi-axes,
    ``angle_deg``: rotation), ``"polyline"`` (``points``: N×2, ``size``: (width, width))
    or ``"polygon"`` (``points``: N×2, filled).
    """

    kind: str
    points: np.ndarray
    size: Tuple[float, float] = (0.0, 0.0)
    angle_deg: float = 0.0

    def moved(self, matrix):
        """The shape under a rigid 2×3 affine map (``cv2.warpAffine`` convention)."""
        points = np.asarray(self.points, np.float64).reshape(-1, 2)
        moved = points @ matrix[:, :2].T + matrix[:, 2]
        turn = math.degrees(math.atan2(matrix[1, 0], matrix[0, 0]))
        return _Shape(self.kind, moved.reshape(np.shape(self.points)), self.size, self.angle_deg + turn)


_SUBPIXEL_SHIFT = 4  # OpenCV fixed-point bits for sub-pixel coordinates


def _rasterise(shapes, height, width, matrix=None):
    """Fractional pixel coverage of the union of ``shapes``, float32 H×W in [0, 1].

    The shapes are drawn anti-aliased on an 8× (4× above a megapixel) canvas and
    box-filtered down; ``matrix`` (2×3, rigid) moves them first.
    """
    factor = 8 if height * width <= 1_000_000 else 4
    canvas = np.zeros((height * factor, width * factor), np.uint8)
    one = 1 << _SUBPIXEL_SHIFT

    def fixed(points):
        fine = (np.asarray(points, np.float64) + 0.5) * factor - 0.5
        return np.round(fine * one).astype(np.int32)

    for shape in shapes:
        if matrix is not None:
            shape = shape.moved(matrix)
        if shape.kind == "ellipse":
            centre = tuple(int(v) for v in fixed(shape.points))
            axes = tuple(int(round(a * factor * one)) for a in shape.size)
            cv2.ellipse(canvas, centre, axes, shape.angle_deg, 0.0, 360.0, 255, -1, cv2.LINE_AA,
                        _SUBPIXEL_SHIFT)
        elif shape.kind == "polyline":
            # OpenCV's anti-aliased thick line with even thickness t is about t + 1.2 canvas pixels wide
            thickness = 2 * max(1, int(round((shape.size[0] * factor - 1.2) / 2.0)))
            cv2.polylines(canvas, [fixed(shape.points).reshape(-1, 1, 2)], False, 255, thickness,
                          cv2.LINE_AA, _SUBPIXEL_SHIFT)
        elif shape.kind == "polygon":
            cv2.fillPoly(canvas, [fixed(shape.points).reshape(-1, 1, 2)], 255, cv2.LINE_AA, _SUBPIXEL_SHIFT)
        else:
            raise ValueError(f"unknown shape kind {shape.kind!r}")
    fine = canvas.astype(np.float32) / 255.0
    return cv2.resize(fine, (width, height), interpolation=cv2.INTER_AREA)


def _strand(rng, start, heading, length):
    """A smooth random curve: heading integrates a slowly varying curvature."""
    step = 0.5
    count = max(int(length / step), 2)
    arc = np.arange(count) * step
    curvature = rng.uniform(-1.2, 1.2) / length
    for _ in range(2):
        wavelength = rng.uniform(0.4, 1.5) * length
        curvature = curvature + rng.uniform(-2.0, 2.0) / length * np.sin(
            2.0 * math.pi * arc / wavelength + rng.uniform(0.0, 2.0 * math.pi))
    angle = heading + np.concatenate([[0.0], np.cumsum(curvature[:-1] * step)])
    x = start[0] + np.concatenate([[0.0], np.cumsum(np.cos(angle[:-1]) * step)])
    y = start[1] + np.concatenate([[0.0], np.cumsum(np.sin(angle[:-1]) * step)])
    return np.stack([x, y], axis=-1)


def _hair_shapes(rng, height, width, strands=None):
    """An opaque head (ellipse at the bottom) and many tapering strands growing from it
    (`strands` of them; None: 240 per 320 x 240 pixels)."""
    centre = (width * rng.uniform(0.45, 0.55), height * rng.uniform(0.82, 0.9))
    axes = (0.21 * width, 0.33 * height)
    shapes = [_Shape("ellipse", np.array(centre), axes)]
    size = min(height, width)
    count = max(24, int(round(240 * height * width / (320 * 240)))) if strands is None else int(strands)
    for _ in range(count):
        t = rng.uniform(1.03 * math.pi, 1.97 * math.pi)  # the upper half of the head
        start = (centre[0] + 0.93 * axes[0] * math.cos(t), centre[1] + 0.93 * axes[1] * math.sin(t))
        normal = math.atan2(math.sin(t) / axes[1], math.cos(t) / axes[0])
        heading = normal + rng.normal(0.0, 0.45)
        length = rng.uniform(0.15, 0.55) * size + 4.0
        points = _strand(rng, start, heading, length)
        strand_width = rng.uniform(0.5, 2.0)
        # taper towards the tip, never thinner than half a pixel
        for piece_index, piece in enumerate(np.array_split(np.arange(len(points)), 3)):
            lo = max(piece[0] - 1, 0)
            taper = max(0.5, strand_width * (1.0 - 0.25 * piece_index))
            shapes.append(_Shape("polyline", points[lo:piece[-1] + 1], (taper, taper)))
    return shapes


def _logo_shapes(rng, height, width):
    """A disc with three bars beside it: a binary shape."""
    size = min(height, width)
    centre = np.array([width * rng.uniform(0.33, 0.42), height * rng.uniform(0.45, 0.55)])
    radius = 0.24 * size
    shapes = [_Shape("ellipse", centre, (radius, radius))]
    angle = math.radians(rng.uniform(-12.0, 12.0))
    along = np.array([math.cos(angle), math.sin(angle)])
    across = np.array([-math.sin(angle), math.cos(angle)])
    bar_height = 0.085 * size
    for index, offset in enumerate((-1.6, 0.0, 1.6)):
        start = centre + along * (0.6 * radius) + across * (offset * bar_height)
        bar_length = (1.1 - 0.2 * index) * radius + 0.55 * radius
        corners = [start - across * bar_height / 2, start + along * bar_length - across * bar_height / 2,
                   start + along * bar_length + across * bar_height / 2, start + across * bar_height / 2]
        shapes.append(_Shape("polygon", np.array(corners)))
    return shapes


def rasterise_coverage(shapes, height, width, matrix=None):
    """Alpha (exact fractional pixel coverage) of a layer's shapes.

    Parameters
    ----------
    shapes : list
        From :func:`foreground_layer`.
    height, width : int
        Output size.
    matrix : ndarray 2×3, optional
        A rigid motion applied first (``cv2.warpAffine`` convention: dst = M·[x, y, 1]).

    Returns
    -------
    ndarray, float32, H×W in [0, 1]
    """
    height, width = _check_size(height, width)
    matrix = None if matrix is None else np.asarray(matrix, np.float64).reshape(2, 3)
    return _rasterise(shapes, height, width, matrix)


def _interval_coverage(count, low, high):
    """Length of [i - 1/2, i + 1/2] ∩ [low, high] for pixel centres i = 0 .. count-1."""
    centres = np.arange(count, dtype=np.float64)
    return np.clip(np.minimum(centres + 0.5, high) - np.maximum(centres - 0.5, low), 0.0, 1.0)

"""Procedural two-plane scenes (alpha, foreground, background) and their ideal images.

Every scene is built from nothing but a seed: no downloaded data.  Images follow
the project conventions (NOTES §1): float32, linear radiance in [0, 1], alpha
H×W, colours H×W×3.  Shapes are drawn on a supersampled canvas and box-filtered
down, so edges are anti-aliased and alpha is the true fractional pixel coverage.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import cv2
import numpy as np

from .. import reference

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

SCENE_NAMES = ("hair", "noise", "square")
BACKGROUND_KINDS = ("texture", "smooth")

# Linear-radiance hair tones: dark brown, auburn, blond, black.
_HAIR_TONES = np.array(
    [[0.045, 0.025, 0.012], [0.20, 0.085, 0.03], [0.50, 0.36, 0.17], [0.014, 0.012, 0.011]]
)
_SQUARE_YELLOW = (0.85, 0.72, 0.05)
_SQUARE_GREEN = (0.05, 0.42, 0.08)
_RANGE_TOLERANCE = 1e-4


@dataclass
class Scene:
    """A two-plane scene: a foreground layer with coverage over a background plane.

    Attributes
    ----------
    name : str
        What the scene is (``"hair"``, ``"noise"``, ``"square"``, ``"photo"``, ...).
    alpha : ndarray, float32, H×W
        Foreground coverage in [0, 1].
    foreground : ndarray, float32, H×W×3
        Straight (not premultiplied) foreground colour, linear radiance in [0, 1].
        Defined everywhere, also where ``alpha == 0``.
    background : ndarray, float32, H×W×3
        Background colour, linear radiance in [0, 1].
    seed : int or None
        The seed the scene was made from (``None`` for user data).
    """

    name: str
    alpha: np.ndarray
    foreground: np.ndarray
    background: np.ndarray
    seed: Optional[int] = None

    def __post_init__(self):
        self.alpha = _checked_image(self.alpha, "alpha", channels=None)
        self.foreground = _checked_image(self.foreground, "foreground", channels=3)
        self.background = _checked_image(self.background, "background", channels=3)
        if self.foreground.shape[:2] != self.alpha.shape or self.background.shape[:2] != self.alpha.shape:
            raise ValueError(
                f"alpha {self.alpha.shape}, foreground {self.foreground.shape} and background "
                f"{self.background.shape} must share height and width"
            )

    @property
    def shape(self) -> Tuple[int, int]:
        """``(height, width)`` of the scene."""
        return self.alpha.shape


def _checked_image(array, what, channels):
    """Validate one scene plane and return it as C-contiguous float32 clipped to [0, 1]."""
    array = np.asarray(array)
    if not np.issubdtype(array.dtype, np.floating):
        raise TypeError(f"{what} must be a floating-point array (linear values in [0, 1]), got {array.dtype}")
    if channels is None:
        if array.ndim == 3 and array.shape[2] == 1:
            array = array[..., 0]
        if array.ndim != 2:
            raise ValueError(f"{what} must be H×W, got shape {array.shape}")
    elif array.ndim != 3 or array.shape[2] != channels:
        raise ValueError(f"{what} must be H×W×{channels}, got shape {array.shape}")
    if array.shape[0] < 1 or array.shape[1] < 1:
        raise ValueError(f"{what} is empty: shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{what} contains NaN or infinite values")
    low, high = float(array.min()), float(array.max())
    if low < -_RANGE_TOLERANCE or high > 1.0 + _RANGE_TOLERANCE:
        raise ValueError(f"{what} must lie in [0, 1] (linear radiance), got [{low:.4g}, {high:.4g}]")
    return np.ascontiguousarray(np.clip(array, 0.0, 1.0), dtype=np.float32)


def _check_size(height, width):
    for what, value in (("height", height), ("width", width)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{what} must be a positive integer, got {value!r}")
    return int(height), int(width)


def _check_background_kind(kind):
    if kind not in BACKGROUND_KINDS:
        raise ValueError(f"background must be one of {BACKGROUND_KINDS}, got {kind!r}")


def _rngs(seed, count):
    """``count`` independent generators derived from one seed (one per purpose)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(count)]


def _spectral_noise(rng, height, width, exponent, cutoff=None):
    """Zero-mean, unit-variance noise whose amplitude spectrum falls as 1/f**exponent.

    ``exponent`` 0 is white noise, 1 the 1/f statistics of natural images, larger is
    smoother.  ``cutoff`` (cycles per pixel) adds a Gaussian low-pass.
    """
    white = rng.standard_normal((height, width))
    fy = np.fft.fftfreq(height)[:, None]
    fx = np.fft.rfftfreq(width)[None, :]
    frequency = np.hypot(fy, fx)
    lowest = 1.0 / max(height, width)
    amplitude = np.maximum(frequency, lowest) ** (-float(exponent))
    if cutoff is not None:
        amplitude = amplitude * np.exp(-((frequency / cutoff) ** 2))
    amplitude[0, 0] = 0.0
    field = np.fft.irfft2(np.fft.rfft2(white) * amplitude, s=(height, width))
    field -= field.mean()
    std = field.std()
    return field / std if std > 0 else field


def _coloured_texture(rng, height, width, mean_colour, contrast):
    """Multi-octave coloured noise: 1/f structure plus strong pixel-level detail."""
    coarse = _spectral_noise(rng, height, width, 1.0)
    fine = _spectral_noise(rng, height, width, 0.3)
    luminance = 0.8 * coarse + 0.6 * fine
    luminance /= max(luminance.std(), 1e-12)
    chroma = np.stack([_spectral_noise(rng, height, width, 1.3) for _ in range(3)], axis=-1)
    rgb = np.asarray(mean_colour)[None, None, :] * (1.0 + contrast * luminance[..., None]) + 0.06 * chroma
    return np.clip(rgb, 0.0, 1.0)


def _smooth_texture(rng, height, width, mean_colour):
    """A low-frequency coloured field with a gentle gradient: no high frequencies."""
    cutoff = 3.0 / max(min(height, width), 1)
    fields = np.stack([_spectral_noise(rng, height, width, 2.0, cutoff=cutoff) for _ in range(3)], axis=-1)
    yy, xx = np.mgrid[0:height, 0:width]
    direction = rng.uniform(0.0, 2.0 * math.pi)
    ramp = (np.cos(direction) * xx / max(width, 1) + np.sin(direction) * yy / max(height, 1))[..., None]
    rgb = np.asarray(mean_colour)[None, None, :] * (1.0 + 0.25 * fields + 0.3 * (ramp - ramp.mean()))
    return np.clip(rgb, 0.0, 1.0)


def _random_background_colour(rng):
    return rng.uniform(0.25, 0.6, size=3)


def background_texture(height=240, width=320, *, seed=0, kind="texture"):
    """A background plane made from a seed.

    Parameters
    ----------
    height, width : int
        Size in pixels.
    seed : int
        Seed; the same seed gives the same image.
    kind : {"texture", "smooth"}
        ``"texture"``: multi-octave coloured noise, 1/f structure plus strong
        pixel-level detail (what defocus matting needs).  ``"smooth"``: a
        low-frequency field with no high frequencies (the hard case for it).

    Returns
    -------
    ndarray, float32, H×W×3
        Linear radiance in [0, 1].
    """
    height, width = _check_size(height, width)
    _check_background_kind(kind)
    colour_rng, field_rng = _rngs(seed, 2)
    mean_colour = _random_background_colour(colour_rng)
    if kind == "texture":
        rgb = _coloured_texture(field_rng, height, width, mean_colour, contrast=0.45)
    else:
        rgb = _smooth_texture(field_rng, height, width, mean_colour)
    return rgb.astype(np.float32)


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


def _hair_colour(rng, height, width):
    tone = _HAIR_TONES[rng.integers(len(_HAIR_TONES))]
    cutoff = 6.0 / max(min(height, width), 1)
    low = _spectral_noise(rng, height, width, 2.0, cutoff=cutoff)
    fine = _spectral_noise(rng, height, width, 0.2)
    shine = np.clip(_spectral_noise(rng, height, width, 1.5), 0.0, None)
    rgb = tone[None, None, :] * (1.0 + 0.3 * low[..., None]) * (1.0 + 0.3 * fine[..., None])
    rgb = rgb + 0.025 * shine[..., None] * np.array([1.0, 0.9, 0.75])
    return np.clip(rgb, 0.0, 1.0)


def _background_for(rng, height, width, kind):
    mean_colour = _random_background_colour(rng)
    if kind == "texture":
        return _coloured_texture(rng, height, width, mean_colour, contrast=0.45)
    return _smooth_texture(rng, height, width, mean_colour)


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


def _interval_coverage(count, low, high):
    """Length of [i - 1/2, i + 1/2] ∩ [low, high] for pixel centres i = 0 .. count-1."""
    centres = np.arange(count, dtype=np.float64)
    return np.clip(np.minimum(centres + 0.5, high) - np.maximum(centres - 0.5, low), 0.0, 1.0)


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


def _estimate_foreground_ml():
    try:
        from pymatting import estimate_foreground_ml
    except ImportError:
        return None
    return estimate_foreground_ml


def photo_scene(alpha, photo, background, *, name="photo", foreground="auto"):
    """A scene from the user's own matte and photograph over any background.

    Parameters
    ----------
    alpha : array_like, float, H×W (or H×W×1)
        The matte, in [0, 1].
    photo : array_like, float, H×W×3
        The photograph the matte belongs to, linear radiance in [0, 1].
    background : array_like, float, h×w×3 or h×w
        Any background image (linear, [0, 1]); resized to H×W if its size
        differs; a grey image is repeated into three channels.
    name : str
        The scene's name.
    foreground : {"auto", "photo", "ml"}
        How the foreground colour is estimated.  ``"photo"``: the photograph
        itself (right where alpha is 1, tinted by the photo's own background in
        mixed pixels).  ``"ml"``: pymatting's ``estimate_foreground_ml`` (needs
        pymatting).  ``"auto"``: ``"ml"`` if pymatting is importable, else ``"photo"``.

    Returns
    -------
    Scene

    Raises
    ------
    ValueError
        If shapes or values do not fit, or ``foreground`` is unknown.
    ImportError
        If ``foreground="ml"`` and pymatting is not installed.
    """
    alpha = _checked_image(alpha, "alpha", channels=None)
    photo = _checked_image(photo, "photo", channels=3)
    if photo.shape[:2] != alpha.shape:
        raise ValueError(f"photo {photo.shape} and alpha {alpha.shape} must have the same height and width")
    background = np.asarray(background)
    if background.ndim == 2:
        background = np.repeat(background[..., None], 3, axis=2)
    background = _checked_image(background, "background", channels=3)
    height, width = alpha.shape
    if background.shape[:2] != (height, width):
        shrinking = background.shape[0] > height and background.shape[1] > width
        background = cv2.resize(background, (width, height),
                                interpolation=cv2.INTER_AREA if shrinking else cv2.INTER_LINEAR)
    if foreground not in ("auto", "photo", "ml"):
        raise ValueError(f"foreground must be 'auto', 'photo' or 'ml', got {foreground!r}")
    estimator = _estimate_foreground_ml() if foreground in ("auto", "ml") else None
    if foreground == "ml" and estimator is None:
        raise ImportError("foreground='ml' needs pymatting (pip install pymatting)")
    if estimator is not None:
        colour = np.asarray(estimator(photo.astype(np.float64), alpha.astype(np.float64)))
    else:
        colour = photo
    return Scene(name, alpha, np.clip(colour, 0.0, 1.0).astype(np.float32),
                 np.clip(background, 0.0, 1.0), None)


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


def _filter_model(alpha, fg, bg, rf, rb):
    """Eq. 5 for the default three-sensor rig: the C++ core if built, else the reference."""
    try:
        from defocusmatte.model import simulate_sensors
    except ImportError:
        images = reference.composite(alpha, fg, bg, reference.three_sensor_rig(rf, rb))
    else:
        images = simulate_sensors(alpha, fg, bg, rf, rb)
    return tuple(np.ascontiguousarray(image, dtype=np.float32) for image in images)


def _check_radius(what, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{what} must be a number, got {value!r}")
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"{what} must be a finite radius >= 0 px, got {value!r}")
    return float(value)


def ideal_sensors(scene, rf, rb):
    """The paper's ideal images (§8.1): the scene through the filter model of Eq. 5.

    Parameters
    ----------
    scene : Scene
    rf : float
        Blur radius (px) of the foreground plane in the background-focused image.
    rb : float
        Blur radius (px) of the background plane in the foreground-focused image.

    Returns
    -------
    tuple of three ndarray, float32, H×W×3
        ``(pinhole, foreground_focused, background_focused)``.
    """
    rf = _check_radius("rf", rf)
    rb = _check_radius("rb", rb)
    return _filter_model(scene.alpha, scene.foreground, scene.background, rf, rb)

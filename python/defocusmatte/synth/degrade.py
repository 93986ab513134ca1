"""Sensor-rig imperfections for synthetic images: misalignment, gain differences, noise.

The paper (§8.3, Fig. 12) names these as the main sources of error in real data.
Each is optional and off by default; :func:`degrade` applies them in the order
light meets them: the optics' misalignment (a sub-pixel shift and small rotation
per sensor), the sensor's gain (per channel), its colour filter array (a Bayer
mosaic, where asked for), the sensor's noise (photon shot noise plus read
noise; the pinhole, with its small aperture and high gain, is the noisiest),
and finally clipping to the sensor's range [0, 1].

Random misalignment and random gain leave the pinhole (sensor 0) alone: the
ground-truth matte is defined in its frame and colours, and the paper's
calibration aligns the other two sensors to it.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Sequence, Tuple

import cv2
import numpy as np

from ..bayer import PATTERNS, mosaic as bayer_mosaic
from ..calibrate import mirror_matrix

__all__ = ["DegradeOptions", "sensor_transforms", "sensor_gains", "sensor_colour_matrices", "sensor_registration",
           "degrade"]

_SENSOR_COUNT = 3
_NO_SHIFT = ((0.0, 0.0),) * _SENSOR_COUNT
_NO_ROTATION = (0.0,) * _SENSOR_COUNT
_UNIT_GAIN = ((1.0, 1.0, 1.0),) * _SENSOR_COUNT
_UNIT_SCALE = (1.0,) * _SENSOR_COUNT
_NO_MIRROR = ("",) * _SENSOR_COUNT
_MIRRORS = ("", "h", "v")


@dataclass(frozen=True)
class DegradeOptions:
    """What to do to a rig's three images; the defaults change nothing.

    Attributes
    ----------
    shot_noise : float
        Standard deviation of photon shot noise at signal 1.0 in the large-aperture
        sensors; its variance grows linearly with the signal (Poisson).
    read_noise : float
        Standard deviation of additive Gaussian read noise in the large-aperture sensors.
    pinhole_noise_factor : float
        How many times noisier (std) the pinhole sensor is than the other two.
    shift_px : sequence of three (dx, dy)
        Fixed shift of each sensor's image, px (+x right, +y down).
    rotation_deg : sequence of three float
        Fixed rotation of each sensor's image about the image centre, degrees
        (counter-clockwise as seen on screen).
    random_shift_px : float
        Extra shift per axis, uniform in [-a, a], for sensors 1 and 2.
    random_rotation_deg : float
        Extra rotation, uniform in [-a, a] degrees, for sensors 1 and 2.
    gain : sequence of three (r, g, b)
        Fixed multiplicative gain per sensor and channel.
    random_gain : float
        Extra relative gain per channel, uniform in [-a, a], for sensors 1 and 2.
    scale : sequence of three float
        Fixed magnification of each sensor's image about the image centre.
    random_scale : float
        Extra relative magnification, uniform in [-a, a], for sensors 1 and 2.
    random_colour : float
        Cross-talk between channels for sensors 1 and 2: each off-diagonal entry of the sensor's colour
        matrix (applied before its gain) uniform in [-a, a], the diagonal making each row sum to 1.
    mirror : sequence of three str
        "" (none), "h" (left-right) or "v" (up-down): a beam-splitter rig's mirrored sensor, applied last
        to the geometry (``pull --mirror`` undoes it).
    mosaic : sequence of three str
        "" (none) or a Bayer pattern (`defocusmatte.bayer.PATTERNS`): that sensor records a single-channel
        mosaic in its own pixel grid (after the mirror), which :func:`degrade` returns as H x W.
    clip : bool
        Clip the results to [0, 1] (a sensor cannot record below 0 or above saturation).
    """

    shot_noise: float = 0.0
    read_noise: float = 0.0
    pinhole_noise_factor: float = 2.0
    shift_px: Sequence[Tuple[float, float]] = _NO_SHIFT
    rotation_deg: Sequence[float] = _NO_ROTATION
    random_shift_px: float = 0.0
    random_rotation_deg: float = 0.0
    gain: Sequence[Tuple[float, float, float]] = _UNIT_GAIN
    random_gain: float = 0.0
    scale: Sequence[float] = _UNIT_SCALE
    random_scale: float = 0.0
    random_colour: float = 0.0
    mirror: Sequence[str] = _NO_MIRROR
    mosaic: Sequence[str] = _NO_MIRROR
    clip: bool = True

    def __post_init__(self):
        for name in ("shot_noise", "read_noise", "pinhole_noise_factor", "random_shift_px",
                     "random_rotation_deg", "random_gain", "random_scale", "random_colour"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
                    or value < 0:
                raise ValueError(f"DegradeOptions.{name} must be a finite number >= 0, got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.random_gain >= 1.0:
            raise ValueError(f"DegradeOptions.random_gain must be below 1, got {self.random_gain!r}")
        object.__setattr__(self, "shift_px", _per_sensor(self.shift_px, "shift_px", 2))
        rotations = _as_sequence(self.rotation_deg, "rotation_deg")
        object.__setattr__(self, "rotation_deg",
                           tuple(row[0] for row in _per_sensor([[r] for r in rotations], "rotation_deg", 1)))
        gains = _per_sensor(self.gain, "gain", 3)
        if any(g < 0 for row in gains for g in row):
            raise ValueError("DegradeOptions.gain must not be negative")
        object.__setattr__(self, "gain", gains)
        scales = tuple(row[0] for row in _per_sensor([[v] for v in _as_sequence(self.scale, "scale")], "scale", 1))
        if any(v <= 0 for v in scales) or self.random_scale >= 0.5 or self.random_colour >= 0.25:
            raise ValueError("DegradeOptions.scale must be positive, random_scale below 0.5 and random_colour "
                             "below 0.25")
        object.__setattr__(self, "scale", scales)
        mirrors = tuple(_as_sequence(self.mirror, "mirror"))
        if len(mirrors) != _SENSOR_COUNT or any(m not in _MIRRORS for m in mirrors):
            raise ValueError(f"DegradeOptions.mirror needs one of {_MIRRORS} per sensor, got {self.mirror!r}")
        object.__setattr__(self, "mirror", mirrors)
        patterns = tuple(str(p).upper() for p in _as_sequence(self.mosaic, "mosaic"))
        if len(patterns) != _SENSOR_COUNT or any(p and p not in PATTERNS for p in patterns):
            raise ValueError(f"DegradeOptions.mosaic needs '' or one of {PATTERNS} per sensor, "
                             f"got {self.mosaic!r}")
        object.__setattr__(self, "mosaic", patterns)


def _as_sequence(value, name):
    try:
        return list(value)
    except TypeError:
        raise ValueError(f"DegradeOptions.{name} must be a sequence of {_SENSOR_COUNT} entries") from None


def _per_sensor(value, name, width):
    rows = _as_sequence(value, name)
    if len(rows) != _SENSOR_COUNT:
        raise ValueError(
            f"DegradeOptions.{name} needs one entry per sensor ({_SENSOR_COUNT}), got {len(rows)}")
    result = []
    for row in rows:
        row = _as_sequence(row, name)
        if len(row) != width or not all(isinstance(v, numbers.Real) and not isinstance(v, bool)
                                        and math.isfinite(v) for v in row):
            raise ValueError(f"DegradeOptions.{name} entries must be {width} finite numbers, got {row!r}")
        result.append(tuple(float(v) for v in row))
    return tuple(result)


def _streams(seed):
    """Independent generators for misalignment, gain and noise, so one option never shifts another."""
    misalign, gain, noise = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3))
    return misalign, gain, noise


def _optics_stream(seed):
    """The generator of scale and colour cross-talk (a stream of its own: the older draws stay as they were)."""
    return np.random.default_rng(np.random.SeedSequence(seed).spawn(4)[3])


def sensor_transforms(options, shape, seed=0):
    """The 2×3 affine matrix (``cv2.warpAffine`` convention) each sensor's image is moved by.

    Parameters
    ----------
    options : DegradeOptions
    shape : (int, int)
        ``(height, width)`` of the images.
    seed : int
        The same seed as passed to :func:`degrade`.

    Returns
    -------
    list of three ndarray, float64, 2×3
    """
    height, width = shape
    rng, _, _ = _streams(seed)
    random_shift = rng.uniform(-1.0, 1.0, size=(_SENSOR_COUNT, 2)) * options.random_shift_px
    random_rotation = rng.uniform(-1.0, 1.0, size=_SENSOR_COUNT) * options.random_rotation_deg
    random_shift[0] = 0.0
    random_rotation[0] = 0.0
    random_scale = 1.0 + _optics_stream(seed).uniform(-1.0, 1.0, size=_SENSOR_COUNT) * options.random_scale
    random_scale[0] = 1.0
    centre = ((width - 1) / 2.0, (height - 1) / 2.0)
    matrices = []
    for index in range(_SENSOR_COUNT):
        angle = options.rotation_deg[index] + random_rotation[index]
        matrix = cv2.getRotationMatrix2D(centre, angle, options.scale[index] * random_scale[index])
        matrix[:, 2] += np.asarray(options.shift_px[index]) + random_shift[index]
        flip = mirror_matrix(options.mirror[index], width, height)
        matrices.append((flip @ np.vstack([matrix, [0.0, 0.0, 1.0]]))[:2])
    return matrices


def sensor_colour_matrices(options, seed=0):
    """Each sensor's 3x3 channel cross-talk (applied before its gain; identity for the pinhole).

    Returns
    -------
    ndarray, float64, 3 x 3 x 3
    """
    rng = _optics_stream(seed)
    rng.uniform(size=_SENSOR_COUNT)  # the scale's draws come first in this stream
    out = np.repeat(np.eye(3)[None], _SENSOR_COUNT, axis=0)
    for index in range(1, _SENSOR_COUNT):
        cross = rng.uniform(-1.0, 1.0, size=(3, 3)) * options.random_colour
        np.fill_diagonal(cross, 0.0)
        out[index] = cross + np.diag(1.0 - cross.sum(axis=1))
    return out


def sensor_registration(options, shape, seed=0):
    """The truth a calibration should find (CAMERA.json's ``align`` and ``colour``, NOTES §4): per focused
    sensor, the homography taking its pixel coordinates onto the pinhole's and the affine map of its linear
    colours onto the pinhole's (noise and clipping aside)."""
    transforms = [np.vstack([m, [0.0, 0.0, 1.0]]) for m in sensor_transforms(options, shape, seed)]
    gains = sensor_gains(options, seed)
    colours = sensor_colour_matrices(options, seed)
    to_sensor_colour = [np.diag(gains[i]) @ colours[i] for i in range(_SENSOR_COUNT)]
    align, colour = {}, {}
    for index, name in ((1, "foreground"), (2, "background")):
        h = transforms[0] @ np.linalg.inv(transforms[index])
        align[name] = (h / h[2, 2]).tolist()
        a = to_sensor_colour[0] @ np.linalg.inv(to_sensor_colour[index])
        colour[name] = np.hstack([a, np.zeros((3, 1))]).tolist()
    return {"align": align, "colour": colour}


def sensor_gains(options, seed=0):
    """The per-channel gain each sensor's image is multiplied by.

    Parameters
    ----------
    options : DegradeOptions
    seed : int
        The same seed as passed to :func:`degrade`.

    Returns
    -------
    ndarray, float64, 3 × 3
        Row ``s`` holds the (r, g, b) gain of sensor ``s``.
    """
    _, rng, _ = _streams(seed)
    random_gain = 1.0 + rng.uniform(-1.0, 1.0, size=(_SENSOR_COUNT, 3)) * options.random_gain
    random_gain[0] = 1.0
    return np.asarray(options.gain, np.float64) * random_gain


_IDENTITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def _add_noise(image, rng, shot, read):
    if shot > 0:
        # Poisson photon counts: 1/shot² photons at signal 1, so std(signal 1) = shot
        photons_per_unit = 1.0 / (shot * shot)
        image = rng.poisson(np.clip(image, 0.0, None) * photons_per_unit) / photons_per_unit
    if read > 0:
        image = image + rng.normal(0.0, read, size=image.shape)
    return image


def degrade(sensors, options=None, seed=0):
    """Apply misalignment, gain and noise to the rig's three images.

    Parameters
    ----------
    sensors : sequence of three ndarray, H×W×3
        ``(pinhole, foreground_focused, background_focused)``, linear [0, 1].
    options : DegradeOptions, optional
        What to apply (default: nothing; the images come back unchanged).
    seed : int
        Seed of all random draws (misalignment, gains and noise use separate streams).

    Returns
    -------
    tuple of three ndarray, float32, H×W×3 (H×W for a sensor with ``options.mosaic``)
    """
    options = DegradeOptions() if options is None else options
    if not isinstance(options, DegradeOptions):
        raise TypeError(f"options must be a DegradeOptions, got {type(options).__name__}")
    images = [np.asarray(image) for image in sensors]
    if len(images) != _SENSOR_COUNT:
        raise ValueError(f"expected {_SENSOR_COUNT} sensor images, got {len(images)}")
    shape = images[0].shape
    if len(shape) != 3 or shape[2] != 3 or any(image.shape != shape for image in images):
        raise ValueError(f"sensor images must all be H×W×3 of one size, got {[i.shape for i in images]}")
    height, width = shape[:2]
    transforms = sensor_transforms(options, (height, width), seed)
    gains = sensor_gains(options, seed)
    colours = sensor_colour_matrices(options, seed)
    _, _, noise_rng = _streams(seed)
    result = []
    for index, image in enumerate(images):
        image = np.ascontiguousarray(image, np.float32)
        if not np.array_equal(transforms[index], _IDENTITY):
            image = cv2.warpAffine(image, transforms[index], (width, height), flags=cv2.INTER_LINEAR,
                                   borderMode=cv2.BORDER_REPLICATE)
        image = image.astype(np.float64)
        if not np.array_equal(colours[index], np.eye(3)):
            image = image @ colours[index].T
        image = image * gains[index][None, None, :]
        if options.mosaic[index]:
            image = bayer_mosaic(image, options.mosaic[index])
        factor = options.pinhole_noise_factor if index == 0 else 1.0
        image = _add_noise(image, noise_rng, options.shot_noise * factor, options.read_noise * factor)
        if options.clip:
            image = np.clip(image, 0.0, 1.0)
        result.append(image.astype(np.float32))
    return tuple(result)

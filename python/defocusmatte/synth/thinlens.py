"""A physically based thin-lens renderer for two-plane scenes.

This does NOT use the filter model (Eq. 5); it is the independent check of it.
Each sensor pixel is integrated over sub-pixel positions (``supersample`` ×
``supersample``) and over the lens aperture (``samples`` stratified points per
sub-pixel position).  A ray through normalised aperture point ``u`` (|u| <= 1)
meets a plane at depth z at the pinhole-image position ``x + k(z) u``, where
``k(z)`` is that plane's *signed* circle of confusion in pixels: Eq. 2's radius,
positive behind the focus plane and negative in front of it (rays cross at the
focus plane, so near and far planes are met on opposite sides of the axis).
The ray takes the foreground's coverage and premultiplied colour there, and
through what is left, ``1 - alpha``, the background at its own offset.

Scene pixels are uniform squares of their plane (a pixel value is the plane's
average over the pixel), so an in-focus plane is reproduced exactly; lookups are
bilinear on the supersampled grid (``cv2.remap``), with edges extended.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import cv2
import numpy as np

from ..model import check_radius
from ..reference import psf_radius

__all__ = [
    "CAMERA_JSON_KEYS",
    "Camera",
    "SensorSpec",
    "camera_for_radius",
    "aperture_samples",
    "samples_for_radius",
    "render_sensor",
    "render_thin_lens",
]

CAMERA_JSON_KEYS = ("focal_mm", "pixel_um", "fg_depth_m", "bg_depth_m", "lens_fnumber", "pinhole_fnumber")


@dataclass(frozen=True)
class SensorSpec:
    """One sensor of the rig: a name, its aperture and its focus depth."""

    name: str
    fnumber: float
    focus_depth_m: float


@dataclass(frozen=True)
class Camera:
    """The three-sensor thin-lens rig (paper §4) seeing a two-plane scene.

    Attributes
    ----------
    focal_mm : float
        Focal length shared by all sensors, mm.
    pixel_um : float
        Pixel pitch, µm (19.8 µm: the paper's sensor after 2×2 averaging).
    fg_depth_m, bg_depth_m : float
        Depths of the foreground and background planes, m (in front of the lens).
    lens_fnumber : float
        f-number of the foreground- and background-focused sensors.
    pinhole_fnumber : float
        f-number of the pinhole sensor (focused on the foreground; at f/12 it
        still blurs the background a little).
    """

    focal_mm: float = 50.0
    pixel_um: float = 19.8
    fg_depth_m: float = 2.0
    bg_depth_m: float = 3.0
    lens_fnumber: float = 1.6
    pinhole_fnumber: float = 12.0

    def __post_init__(self):
        for name in CAMERA_JSON_KEYS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
                    or value <= 0:
                raise ValueError(f"Camera.{name} must be a positive finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.fg_depth_m <= self.focal_mm * 1e-3:
            raise ValueError(f"fg_depth_m ({self.fg_depth_m} m) must exceed the focal length")
        if self.bg_depth_m <= self.fg_depth_m:
            raise ValueError(f"bg_depth_m ({self.bg_depth_m} m) must exceed fg_depth_m ({self.fg_depth_m} m)")

    def signed_radius(self, fnumber, focus_depth_m, object_depth_m):
        """Signed circle of confusion (px) of a plane at ``object_depth_m``.

        The magnitude is Eq. 2; the sign is that of ``object_depth_m - focus_depth_m``.
        """
        if object_depth_m == focus_depth_m:
            return 0.0
        radius = psf_radius(self.focal_mm, fnumber, self.pixel_um, focus_depth_m, object_depth_m)
        return radius if object_depth_m > focus_depth_m else -radius

    def radii(self):
        """``(rf, rb)`` in px, the filter model's radii (NOTES §1).

        ``rf`` blurs the foreground plane in the background-focused sensor,
        ``rb`` the background plane in the foreground-focused sensor.
        """
        rf = abs(self.signed_radius(self.lens_fnumber, self.bg_depth_m, self.fg_depth_m))
        rb = abs(self.signed_radius(self.lens_fnumber, self.fg_depth_m, self.bg_depth_m))
        return rf, rb

    def pinhole_background_radius(self):
        """Blur (px) of the background plane in the pinhole sensor (not zero!)."""
        return abs(self.signed_radius(self.pinhole_fnumber, self.fg_depth_m, self.bg_depth_m))

    def sensors(self):
        """The rig's sensors in the project's order: pinhole, foreground-, background-focused."""
        return (
            SensorSpec("pinhole", self.pinhole_fnumber, self.fg_depth_m),
            SensorSpec("foreground", self.lens_fnumber, self.fg_depth_m),
            SensorSpec("background", self.lens_fnumber, self.bg_depth_m),
        )

    def plane_offsets(self, fnumber, focus_depth_m):
        """Signed blur radii ``(k_foreground, k_background)`` in px for one sensor."""
        return (self.signed_radius(fnumber, focus_depth_m, self.fg_depth_m),
                self.signed_radius(fnumber, focus_depth_m, self.bg_depth_m))

    def to_dict(self):
        """The CAMERA.json fields (NOTES §4) as a plain dict."""
        return {name: getattr(self, name) for name in CAMERA_JSON_KEYS}

    @classmethod
    def from_dict(cls, mapping):
        """Build from CAMERA.json fields; unknown keys are ignored, pinhole_fnumber is optional."""
        missing = [name for name in CAMERA_JSON_KEYS[:-1] if name not in mapping]
        if missing:
            raise ValueError(f"camera description lacks {', '.join(missing)}")
        values = {name: mapping[name] for name in CAMERA_JSON_KEYS if name in mapping}
        return cls(**values)


def camera_for_radius(rf, rb=None, *, focal_mm=50.0, pixel_um=19.8, fg_depth_m=2.0,
                      lens_fnumber=1.6, pinhole_fnumber=12.0):
    """A camera whose foreground blur in the background-focused sensor is ``rf``.

    Keeps the lens, pixel pitch, apertures and foreground depth and solves Eq. 2
    for the background depth.  With these fixed, ``rb`` follows from ``rf``
    (``rb = rf / (1 + rf / K)``, ``K = f / (2 σ #)``, so ``rb`` is slightly
    smaller than ``rf``); read both back with :meth:`Camera.radii`.

    Parameters
    ----------
    rf : float
        Wanted foreground blur, px; ``0 < rf < K f / (z_fg - f)`` (about 20 px
        for the defaults, the background at infinity).
    rb : float, optional
        If given, the background blur the caller expects; checked against the
        value this camera gives (within max(0.25 px, 5 %)).
    focal_mm, pixel_um, fg_depth_m, lens_fnumber, pinhole_fnumber : float
        The fixed parts of the camera.

    Returns
    -------
    Camera

    Raises
    ------
    ValueError
        If ``rf`` cannot be reached, or ``rb`` does not agree with it.
    """
    rf = check_radius("rf", rf, positive=True)
    focal_m = focal_mm * 1e-3
    scale_px = focal_m / (2.0 * pixel_um * 1e-6 * lens_fnumber)
    rf_max = scale_px * focal_m / (fg_depth_m - focal_m)
    if rf >= rf_max:
        raise ValueError(
            f"rf = {rf:g} px is out of reach: with f = {focal_mm:g} mm, f/{lens_fnumber:g}, "
            f"{pixel_um:g} um pixels and the foreground at {fg_depth_m:g} m the foreground blur "
            f"stays below {rf_max:.2f} px (background at infinity)")
    ratio = 1.0 / (1.0 + rf / scale_px)  # z_b (z_f - f) / (z_f (z_b - f)), from Eq. 2
    bg_depth_m = ratio * fg_depth_m * focal_m / (ratio * fg_depth_m - fg_depth_m + focal_m)
    camera = Camera(focal_mm, pixel_um, fg_depth_m, bg_depth_m, lens_fnumber, pinhole_fnumber)
    if rb is not None:
        if isinstance(rb, bool) or not isinstance(rb, numbers.Real) or not math.isfinite(rb) or rb < 0:
            raise ValueError(f"rb must be a number of pixels >= 0, got {rb!r}")
        achieved_rb = camera.radii()[1]
        if abs(achieved_rb - rb) > max(0.25, 0.05 * rb):
            raise ValueError(
                f"a thin-lens camera that blurs the foreground by rf = {rf:g} px blurs the background "
                f"by rb = {achieved_rb:.2f} px, not {rb:g} px (rb follows from rf for a fixed lens); "
                f"use the filter renderer for independent radii")
    return camera


def _radical_inverse_base2(indices):
    indices = np.asarray(indices, np.uint64)
    result = np.zeros(indices.shape, np.float64)
    place = 0.5
    remaining = indices.copy()
    while np.any(remaining):
        result += (remaining & np.uint64(1)).astype(np.float64) * place
        remaining >>= np.uint64(1)
        place *= 0.5
    return result


def _concentric_disk(x, y):
    """Shirley–Chiu concentric map of the unit square onto the unit disk (area preserving)."""
    a = 2.0 * x - 1.0
    b = 2.0 * y - 1.0
    radius = np.where(np.abs(a) > np.abs(b), a, b)
    safe_a = np.where(a == 0, 1.0, a)
    safe_b = np.where(b == 0, 1.0, b)
    angle = np.where(np.abs(a) > np.abs(b), (math.pi / 4) * (b / safe_a),
                     (math.pi / 2) - (math.pi / 4) * (a / safe_b))
    angle = np.where((a == 0) & (b == 0), 0.0, angle)
    return np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=-1)


def aperture_samples(count, sets=1, seed=0):
    """Stratified points on the unit disk: ``sets`` independent sets of ``count``.

    Each set is a Hammersley point set, randomly shifted on the torus
    (Cranley–Patterson rotation) and mapped to the disk by the concentric map.

    Parameters
    ----------
    count : int
        Points per set (>= 1).
    sets : int
        Number of independent sets (one per sub-pixel position).
    seed : int
        Seed for the random shifts.

    Returns
    -------
    ndarray, float64, sets × count × 2
        ``(x, y)`` of each point, ``x² + y² <= 1``.
    """
    count = _positive_int("samples", count)
    sets = _positive_int("sets", sets)
    rng = np.random.default_rng(seed)
    index = np.arange(count)
    base_x = (index + 0.5) / count
    base_y = _radical_inverse_base2(index)
    result = np.empty((sets, count, 2))
    for set_index in range(sets):
        shift = rng.random(2)
        result[set_index] = _concentric_disk((base_x + shift[0]) % 1.0, (base_y + shift[1]) % 1.0)
    return result


def samples_for_radius(radius, supersample=2, minimum=64):
    """Aperture samples per sub-pixel position that fill a blur disk of ``radius`` px.

    With too few rays a strongly defocused point renders as a disk of separate
    dots (the quadrature shows).  About 1.5 rays per pixel of disk area, shared
    among the ``supersample²`` sub-pixel positions, give a filled disk.

    Parameters
    ----------
    radius : float
        The largest blur radius of the rig, px.
    supersample : int
        Sub-pixel positions per axis.
    minimum : int
        Never fewer than this.

    Returns
    -------
    int
    """
    factor = _positive_int("supersample", supersample)
    return max(int(minimum), int(math.ceil(1.5 * math.pi * float(radius) ** 2 / (factor * factor))))


def _positive_int(what, value, largest=None):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{what} must be a positive integer, got {value!r}")
    if largest is not None and value > largest:
        raise ValueError(f"{what} must be at most {largest}, got {value!r}")
    return int(value)


def _upsample(image, factor):
    """Pixel replication: each scene pixel becomes a factor × factor block."""
    if factor == 1:
        return np.ascontiguousarray(image, np.float32)
    return np.ascontiguousarray(np.repeat(np.repeat(image, factor, axis=0), factor, axis=1), np.float32)


class _PlaneLookup:
    """Bilinear lookups of one supersampled plane at per-sample offsets.

    The plane is stored minus its first pixel's value and that value is added
    back after interpolation, so a constant plane comes back exactly.
    """

    def __init__(self, image, factor, radius_px, aperture):
        self.factor = factor
        self.reference = image[:1, :1].astype(np.float64).reshape(-1)
        self.centred = np.ascontiguousarray(image - image[:1, :1], np.float32)
        self.scale = factor * radius_px  # plane offset in supersampled pixels per unit of aperture
        height, width = image.shape[0] // factor, image.shape[1] // factor
        rows = np.arange(image.shape[0], dtype=np.float32).reshape(height, factor, 1, 1)
        cols = np.arange(image.shape[1], dtype=np.float32).reshape(1, 1, width, factor)
        self.rows, self.cols = rows, cols
        self.shape2d = image.shape[:2]
        self.blocks = (height, factor, width, factor)
        # aperture: (factor², count, 2); the set used by sub-pixel phase (i mod s, j mod s)
        self.offsets = aperture.reshape(factor, factor, -1, 2)

    def centred_sample(self, slot):
        """The centred plane seen through aperture sample ``slot`` (without the reference)."""
        du = (self.scale * self.offsets[:, :, slot, 0]).astype(np.float32)
        dv = (self.scale * self.offsets[:, :, slot, 1]).astype(np.float32)
        map_x = np.broadcast_to(self.cols + du[None, :, None, :], self.blocks).reshape(self.shape2d)
        map_y = np.broadcast_to(self.rows + dv[None, :, None, :], self.blocks).reshape(self.shape2d)
        result = cv2.remap(self.centred, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        return result.reshape(self.centred.shape)


def _trace(premultiplied, background, k_foreground, k_background, aperture, factor):
    """Average over aperture and sub-pixel samples of αF(x + k_F u) + (1 - α(x + k_F u)) B(x + k_B u).

    ``premultiplied`` is H×W×4 (αF, α), ``background`` H×W×3; returns H×W×3 float64.
    """
    height, width = background.shape[:2]
    count = aperture.shape[1]
    fg_fine = _upsample(premultiplied, factor)
    bg_fine = _upsample(background, factor)
    if k_foreground == 0.0 and k_background == 0.0:
        total = fg_fine[..., :3].astype(np.float64) + (1.0 - fg_fine[..., 3:].astype(np.float64)) * bg_fine
    elif k_foreground == 0.0:
        lookup = _PlaneLookup(bg_fine, factor, k_background, aperture)
        summed = np.zeros(bg_fine.shape, np.float64)
        for slot in range(count):
            summed += lookup.centred_sample(slot)
        mean_background = summed / count + lookup.reference
        total = fg_fine[..., :3] + (1.0 - fg_fine[..., 3:].astype(np.float64)) * mean_background
    elif k_background == 0.0:
        lookup = _PlaneLookup(fg_fine, factor, k_foreground, aperture)
        summed = np.zeros(fg_fine.shape, np.float64)
        for slot in range(count):
            summed += lookup.centred_sample(slot)
        mean_foreground = summed / count + lookup.reference
        total = mean_foreground[..., :3] + (1.0 - mean_foreground[..., 3:]) * bg_fine
    else:
        fg_lookup = _PlaneLookup(fg_fine, factor, k_foreground, aperture)
        bg_lookup = _PlaneLookup(bg_fine, factor, k_background, aperture)
        total = np.zeros(bg_fine.shape, np.float64)
        for slot in range(count):
            fg_seen = fg_lookup.centred_sample(slot) + fg_lookup.reference
            bg_seen = bg_lookup.centred_sample(slot) + bg_lookup.reference
            total += fg_seen[..., :3] + (1.0 - fg_seen[..., 3:]) * bg_seen
        total /= count
    return total.reshape(height, factor, width, factor, 3).mean(axis=(1, 3))


def _premultiplied(scene):
    alpha = scene.alpha[..., None]
    return np.concatenate([alpha * scene.foreground, alpha], axis=-1).astype(np.float32)


def render_sensor(scene, camera, fnumber, focus_depth_m, *, samples=64, supersample=2, seed=0,
                  aperture=None):
    """Ray-trace one thin-lens sensor of ``camera`` looking at ``scene``.

    Parameters
    ----------
    scene : Scene
    camera : Camera
        Supplies focal length, pixel pitch and the two plane depths.
    fnumber : float
        This sensor's f-number.
    focus_depth_m : float
        Depth this sensor is focused at, m.
    samples : int
        Aperture samples per sub-pixel position.
    supersample : int
        Sub-pixel positions per axis (1–8).
    seed : int
        Seed of the stratified aperture samples.
    aperture : ndarray, optional
        Explicit unit-disk points, ``count × 2`` (used for every sub-pixel
        position) or ``supersample² × count × 2``; overrides ``samples`` and ``seed``.

    Returns
    -------
    ndarray, float32, H×W×3
    """
    factor = _positive_int("supersample", supersample, largest=8)
    if aperture is None:
        aperture = aperture_samples(_positive_int("samples", samples), factor * factor, seed)
    else:
        aperture = np.asarray(aperture, np.float64)
        if aperture.ndim == 2:
            aperture = np.broadcast_to(aperture, (factor * factor,) + aperture.shape)
        if aperture.ndim != 3 or aperture.shape[0] != factor * factor or aperture.shape[2] != 2 \
                or aperture.shape[1] < 1:
            raise ValueError(f"aperture must be N×2 or {factor * factor}×N×2, got {aperture.shape}")
    if isinstance(fnumber, bool) or not isinstance(fnumber, numbers.Real) or not fnumber > 0:
        raise ValueError(f"fnumber must be positive, got {fnumber!r}")
    if isinstance(focus_depth_m, bool) or not isinstance(focus_depth_m, numbers.Real) \
            or not focus_depth_m > camera.focal_mm * 1e-3:
        raise ValueError(f"focus_depth_m must exceed the focal length, got {focus_depth_m!r}")
    k_foreground, k_background = camera.plane_offsets(fnumber, focus_depth_m)
    image = _trace(_premultiplied(scene), scene.background, k_foreground, k_background, aperture, factor)
    return image.astype(np.float32)


def render_thin_lens(scene, camera, samples=64, supersample=2, seed=0):
    """Ray-trace the rig's three sensors (pinhole, foreground- and background-focused).

    The pinhole is focused on the foreground at ``camera.pinhole_fnumber`` and so
    still blurs the background a little (``camera.pinhole_background_radius()``).

    Parameters
    ----------
    scene : Scene
    camera : Camera
    samples : int
        Aperture samples per sub-pixel position (default 64, enough for blur radii
        up to about 8 px at ``supersample=2``; see :func:`samples_for_radius`).
    supersample : int
        Sub-pixel positions per axis (default 2, i.e. 4 per pixel).
    seed : int
        Seed of the stratified aperture samples.

    Returns
    -------
    tuple of three ndarray, float32, H×W×3
        ``(pinhole, foreground_focused, background_focused)``.
    """
    return tuple(
        render_sensor(scene, camera, sensor.fnumber, sensor.focus_depth_m,
                      samples=samples, supersample=supersample, seed=seed)
        for sensor in camera.sensors())

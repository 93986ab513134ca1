"""What users do with a pulled matte (paper §9): synthetic depth of field and layer filters.

`refocus` re-renders the layers (alpha, straight F, B; linear) by the filter
model with any foreground and background blur, the foreground optionally
shifted and zoomed against the background; `apply_filters` changes one layer's
colours (or blurs it) and `filtered_composite` puts the layers back together.
Premultiplied colour (alpha F) is what moves and blurs, so straight F and the
matte never produce a halo.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from .model import Model, Rig, disk_filter

__all__ = ["refocus", "LayerFilter", "parse_filter", "apply_filters", "filtered_composite", "FILTER_NAMES",
           "Keyframes", "parse_keyframes"]

_LUMA = np.array([0.2126, 0.7152, 0.0722], np.float32)  # Rec. 709 weights on linear RGB
FILTER_NAMES = ("desaturate", "blur", "hue", "gain")


def _layers(result):
    """(alpha (H, W), foreground (H, W, 3), background (H, W, 3)) float32 from a
    PullResult-like object or a tuple, checked."""
    if isinstance(result, (tuple, list)):
        alpha, fg, bg = result
    else:
        alpha, fg, bg = result.alpha, result.foreground, result.background
    alpha = np.asarray(alpha, np.float32)
    fg, bg = np.asarray(fg, np.float32), np.asarray(bg, np.float32)
    if alpha.ndim != 2 or fg.shape != alpha.shape + (3,) or bg.shape != fg.shape:
        raise ValueError(f"layers must be alpha H x W and colours H x W x 3, got {alpha.shape}, {fg.shape}, "
                         f"{bg.shape}")
    for name, a in (("alpha", alpha), ("foreground", fg), ("background", bg)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"the {name} layer holds non-finite values")
    return np.ascontiguousarray(alpha), np.ascontiguousarray(fg), np.ascontiguousarray(bg)


def _move_foreground(alpha, fg, shift, zoom):
    """alpha and straight F of the foreground zoomed by `zoom` about the frame
    centre, then shifted by `shift` = (dx, dy) px; premultiplied while moving."""
    dx, dy = (float(v) for v in shift)
    if not (math.isfinite(dx) and math.isfinite(dy) and math.isfinite(zoom) and zoom > 0):
        raise ValueError(f"shift must be finite and zoom positive, got {shift}, {zoom}")
    if dx == 0 and dy == 0 and zoom == 1:
        return alpha, fg
    h, w = alpha.shape
    cx, cy = (w - 1) / 2.0, (h - 1) / 2.0
    m = np.array([[zoom, 0, cx - zoom * cx + dx], [0, zoom, cy - zoom * cy + dy]], np.float64)
    warp = lambda a: cv2.warpAffine(a, m, (w, h), flags=cv2.INTER_LINEAR,  # noqa: E731
                                    borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    moved_alpha = np.clip(warp(alpha), 0.0, 1.0)
    premultiplied = warp(np.ascontiguousarray(alpha[..., None] * fg))
    moved_fg = np.where(moved_alpha[..., None] > 1e-6, premultiplied / np.maximum(moved_alpha, 1e-6)[..., None],
                        0.0)
    return moved_alpha.astype(np.float32), np.clip(moved_fg, 0.0, None).astype(np.float32)


def refocus(result, rf, rb, shift=(0.0, 0.0), zoom=1.0, *, num_threads=0):
    """The pulled layers re-rendered by the filter model (Eq. 5, one sensor).

    Parameters
    ----------
    result : PullResult or (alpha, foreground, background)
        alpha (H, W), straight colours (H, W, 3), linear.
    rf, rb : float
        Blur (px) of the foreground and of the background plane.  (0, 0) gives
        the pinhole image back, (0, r_B) the foreground-focused one and
        (r_F, 0) the background-focused one.
    shift : (dx, dy), px
        Moves the foreground against the background (parallax); the hidden
        background comes from the recovered B.
    zoom : float
        Scales the foreground about the frame centre before the shift.

    Returns
    -------
    (H, W, 3) float32, linear.
    """
    alpha, fg, bg = _layers(result)
    for name, r in (("rf", rf), ("rb", rb)):
        if not (isinstance(r, (int, float)) and math.isfinite(r) and r >= 0):
            raise ValueError(f"{name} must be a non-negative number of pixels, got {r!r}")
        if r > max(alpha.shape):
            raise ValueError(f"{name} = {r:g} px is larger than the frame ({alpha.shape[1]}x{alpha.shape[0]})")
    alpha, fg = _move_foreground(alpha, fg, shift, zoom)
    model = Model(Rig([(float(rf), float(rb), 1.0)]), *alpha.shape, 3, num_threads)
    model.set_scene(alpha, fg, bg)
    return np.asarray(model.composites()[0], np.float32)


@dataclass(frozen=True)
class Keyframes:
    """A value per video frame, linearly interpolated between keyframes
    ``(frame, value)`` and held beyond the first and last (a focus pull)."""

    frames: tuple
    values: tuple

    def __call__(self, frame):
        return float(np.interp(frame, self.frames, self.values))


def parse_keyframes(text):
    """A float from ``"6.5"``, or Keyframes from ``"0:2,30:12"`` (frame:value
    pairs, frames ascending); ValueError otherwise.  Values must be >= 0."""
    text = str(text).strip()
    if ":" not in text:
        value = float(text)
        if not math.isfinite(value) or value < 0:
            raise ValueError(f"expected a number >= 0, got {text!r}")
        return value
    frames, values = [], []
    for part in text.split(","):
        frame, _, value = part.partition(":")
        try:
            frames.append(int(frame))
            values.append(float(value))
        except ValueError:
            raise ValueError(f"expected FRAME:VALUE pairs such as 0:2,30:12, got {text!r}") from None
    if any(b <= a for a, b in zip(frames, frames[1:])):
        raise ValueError(f"keyframes must ascend, got {text!r}")
    if not all(math.isfinite(v) and v >= 0 for v in values):
        raise ValueError(f"keyframe values must be numbers >= 0, got {text!r}")
    return Keyframes(tuple(frames), tuple(values))


@dataclass(frozen=True)
class LayerFilter:
    """One filter of a layer: ``desaturate``, ``blur`` (value: radius, px),
    ``hue`` (value: rotation, degrees, about the grey axis of linear RGB) or
    ``gain`` (value: factor)."""

    name: str
    value: float = 0.0


def parse_filter(text):
    """A LayerFilter from ``desaturate``, ``blur:R``, ``hue:DEG`` or ``gain:X``; ValueError otherwise."""
    name, _, value = str(text).strip().partition(":")
    name = name.strip().lower()
    if name not in FILTER_NAMES:
        raise ValueError(f"unknown filter {text!r}; use desaturate, blur:R, hue:DEG or gain:X")
    if name == "desaturate":
        if value:
            raise ValueError(f"desaturate takes no value, got {text!r}")
        return LayerFilter(name)
    try:
        number = float(value)
    except ValueError:
        raise ValueError(f"filter {name} needs a number, e.g. {name}:{'2' if name != 'hue' else '30'}, "
                         f"got {text!r}") from None
    if not math.isfinite(number) or (name == "blur" and not 0 <= number <= 256) or (name == "gain"
                                                                                      and number < 0):
        raise ValueError(f"filter {text!r} is out of range (blur 0-256 px, gain >= 0, finite hue)")
    return LayerFilter(name, number)


def _hue_matrix(degrees):
    """Rotation by `degrees` about the grey axis (1, 1, 1) of RGB (Rodrigues)."""
    t = math.radians(degrees)
    k = np.ones(3) / math.sqrt(3.0)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return (np.eye(3) * math.cos(t) + math.sin(t) * kx + (1 - math.cos(t)) * np.outer(k, k)).astype(np.float32)


def _colour_filter(colour, f):
    if f.name == "desaturate":
        return np.repeat((colour @ _LUMA)[..., None], 3, axis=2)
    if f.name == "hue":
        return np.clip(colour @ _hue_matrix(f.value).T, 0.0, None)
    if f.name == "gain":
        return colour * np.float32(f.value)
    raise AssertionError(f.name)


def apply_filters(alpha, colour, filters):
    """(alpha, colour) of a layer after `filters` (LayerFilter or their text, in
    order).  Colour filters act on the straight colour; ``blur`` blurs the
    layer's premultiplied colour and its coverage together (alpha None: an
    opaque layer, the background)."""
    colour = np.asarray(colour, np.float32)
    for f in filters:
        f = f if isinstance(f, LayerFilter) else parse_filter(f)
        if f.name != "blur":
            colour = _colour_filter(colour, f).astype(np.float32)
            continue
        if f.value < 0.5:
            continue
        if alpha is None:
            colour = disk_filter(np.ascontiguousarray(colour), f.value)
            continue
        coverage = disk_filter(np.ascontiguousarray(alpha[..., None]), f.value)[..., 0]
        premultiplied = disk_filter(np.ascontiguousarray(alpha[..., None] * colour), f.value)
        colour = np.where(coverage[..., None] > 1e-6, premultiplied / np.maximum(coverage, 1e-6)[..., None], 0)
        alpha = np.clip(coverage, 0.0, 1.0)
    return alpha, np.asarray(colour, np.float32)


def filtered_composite(alpha, foreground, background, fg_filters=(), bg_filters=()):
    """alpha' F' + (1 - alpha') B' with each layer through its filters (linear, straight F)."""
    alpha = np.asarray(alpha, np.float32)
    alpha, foreground = apply_filters(alpha, foreground, fg_filters)
    _, background = apply_filters(None, background, bg_filters)
    a = alpha[..., None]
    return (a * foreground + (1.0 - a) * background).astype(np.float32)

"""Capture side: the rig's blur radii estimated from the three images themselves (paper §4.1, §8.2).

`estimate_radii` fits the filter model's relations where they hold:

* over the background, the foreground-focused image is the background-focused
  one blurred by r_B: ``I_F ~ I_B (x) disk(r_B)``;
* over the background, the pinhole image is it blurred by the pinhole's own
  background blur p (a real pinhole has a finite f-number):
  ``I_P ~ I_B (x) disk(p)``;
* over the foreground, the background-focused image is the foreground-focused
  one blurred by r_F: ``I_B ~ I_F (x) disk(r_F)``.

Nobody says which pixels are foreground or background, so each relation is
fitted robustly: for a radius r, each pixel's window (Gaussian, sigma 2 px)
scores E_r, the mean squared difference ``blurred - sharp (x) disk(r)``, and
the relation's cost is the sum over the frame of min(E_r, E_0): a window of the
other plane is explained no better by any blur than by none, so it adds about
the same at every r and the minimum falls at the radius of the plane that the
relation holds on.  The cost is scanned on a 0.5 px grid up to `max_radius`,
then on a 0.05 px grid around its minimum, and a parabola through the three
lowest points gives the radius.  The four quadrants of the frame are fitted on
their own too; their spread gives the uncertainty (a standard error).

`calibrate` turns the estimates into the CAMERA.json keys ``rf_px``,
``rb_px``, ``pinhole_bg_radius_px`` and ``fit`` (NOTES §4), on top of a
partial CAMERA.json when one is given; `pull` runs the same estimation when
it is given no lens information.  Registration (``align``) and colour maps
(``colour``) are not estimated yet.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import cv2
import numpy as np

from .model import disk_filter

__all__ = ["RadiusFit", "Calibration", "estimate_radii", "calibrate"]

WINDOW_SIGMA = 2.0  # px: the Gaussian window that scores each pixel's fit
COARSE_STEP = 0.25  # px: the scan of r_F and r_B
FINE_STEP = 0.05  # px: the scan of the pinhole's small background blur (from 0: a true pinhole has none)
# A window votes for its best radius when that blur explains this share of its E_0: most of a window that
# mixes the planes stays unexplained at every radius.
EXPLAINED_SHARE = 0.9
PINHOLE_MAX_RADIUS = 4.0  # px: the largest pinhole background blur considered
# r_F and r_B of one lens focused at two distant planes differ by (z_F - f) z_B / ((z_B - f) z_F), about 1 %
# for f = 50 mm at 2 and 5 m: when the two fits disagree by more than this share, the one fitted on fewer
# windows is taken to be the wrong one (a texture-less or periodic plane) and replaced by the other.
RADII_AGREE = 0.1
# When no window shows the pinhole's blur, it is r_B scaled by the f-numbers' ratio: the partial camera's
# (lens_fnumber / pinhole_fnumber) or the core's default rig (f/1.6 against f/12).
DEFAULT_FNUMBER_RATIO = 1.6 / 12.0


@dataclass
class RadiusFit:
    """One estimated blur radius and how well the relation behind it holds."""

    value: float  # the radius (px)
    uncertainty: float  # standard error (px) from the spread of the four quadrants' fits
    residual: float  # RMS of the relation (linear units) over the windows it explains
    support: float  # share of the frame's windows that voted for this radius and fitted it
    quadrants: tuple = ()  # the four quadrants' own estimates (px); NaN where one has too little support
    source: str = "fit"  # "fit", or where the value came from when the frame could not show it


@dataclass
class Calibration:
    """The three radii `estimate_radii` found."""

    rf: RadiusFit  # blur of the foreground plane in the background-focused image
    rb: RadiusFit  # blur of the background plane in the foreground-focused image
    pinhole_bg: RadiusFit  # the pinhole's own blur of the background plane

    def camera_keys(self):
        """The CAMERA.json keys it sets: ``rf_px``, ``rb_px``, ``pinhole_bg_radius_px`` and ``fit`` (JSON
        values: null where a figure is not defined)."""
        def plain(v):
            if isinstance(v, tuple):
                return [plain(x) for x in v]
            return None if isinstance(v, float) and not math.isfinite(v) else v
        fit = {name: {k: plain(v) for k, v in asdict(f).items()}
               for name, f in (("rf_px", self.rf), ("rb_px", self.rb), ("pinhole_bg_radius_px", self.pinhole_bg))}
        return {"rf_px": self.rf.value, "rb_px": self.rb.value, "pinhole_bg_radius_px": self.pinhole_bg.value,
                "fit": fit}


def _check_images(images):
    out = []
    for name, image in zip(("pinhole", "foreground", "background"), images):
        a = np.asarray(image, np.float32)
        if a.ndim != 3 or a.shape[2] < 1:
            raise ValueError(f"the {name} image must be H x W x C, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"the {name} image holds NaN or infinite values")
        out.append(np.ascontiguousarray(a))
    if len({a.shape for a in out}) != 1:
        raise ValueError("the three images must have one size and channel count, got "
                         + ", ".join(f"{a.shape[1]}x{a.shape[0]}x{a.shape[2]}" for a in out))
    return out


def _window_errors(sharp, blurred, radius):
    """E_r per pixel: the windowed mean over channels of (blurred - sharp (x) disk(r))^2."""
    model = disk_filter(sharp, radius) if radius > 0 else sharp
    d2 = np.mean((blurred - model) ** 2, axis=2).astype(np.float32)
    return cv2.GaussianBlur(d2, (0, 0), WINDOW_SIGMA)


class _Relation:
    """sharp (x) disk(r) ~ blurred over one plane, scored on the frame's interior."""

    def __init__(self, sharp, blurred, margin):
        self.sharp, self.blurred = sharp, blurred
        h, w = sharp.shape[:2]
        self.box = (margin, h - margin, margin, w - margin)
        self.cache = {}
        self.none = self.errors(0.0)

    def errors(self, radius):
        """E_r over the interior (cached)."""
        key = round(float(radius), 4)
        if key not in self.cache:
            y0, y1, x0, x1 = self.box
            self.cache[key] = _window_errors(self.sharp, self.blurred, key)[y0:y1, x0:x1]
        return self.cache[key]


def _refined_argmin(grid, costs):
    """Per pixel (costs: radii x pixels...), the parabola vertex through the lowest grid point and its
    neighbours (the grid point itself at the ends)."""
    k = np.argmin(costs, axis=0)
    inner = np.clip(k, 1, len(grid) - 2)
    take = lambda j: np.take_along_axis(costs, j[None], axis=0)[0]  # noqa: E731
    c0, c1, c2 = take(inner - 1), take(inner), take(inner + 1)
    curvature = c0 - 2 * c1 + c2
    step = grid[1] - grid[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(curvature > 0, 0.5 * (c0 - c2) / curvature, 0.0)
    refined = grid[inner] + step * np.clip(shift, -1.0, 1.0)
    at_end = (k == 0) | (k == len(grid) - 1)
    return np.where(at_end, grid[k], refined)


def _fit(relation, max_radius, step, share):
    """The radius at which the relation holds, from the windows that show it.

    Each window's own best radius r*(x) (a parabola through the scan's lowest
    points) votes with weight E_0 - E_r*, what the blur explains there; a
    window of the other plane is explained best by no blur and has no say, a
    window that mixes the planes votes for a scattered radius.  The mode of
    the votes (a histogram of `step` bins, smoothed) picks the plane's radius;
    the windows within one bin of it then fit it jointly (`_joint_fit`).
    Returns (RadiusFit, those windows), or (None, None) when no window votes."""
    grid = np.arange(0.0, max_radius + 1e-9, step)
    costs = np.stack([relation.errors(r) for r in grid])
    best = _refined_argmin(grid, costs)
    weight = np.maximum(relation.none - costs.min(axis=0), 0.0)
    explained = weight / np.maximum(relation.none, 1e-30)
    voting = (best > 0.5 * step) & (best < grid[-1] - 0.5 * step)  # an end of the scan is no estimate
    voting &= explained >= share
    if not (weight[voting] > 0).any():
        return None, None
    bins = np.arange(0.0, max_radius + step, step)
    votes, _ = np.histogram(best[voting], bins=bins, weights=weight[voting])
    votes = np.convolve(votes, [0.25, 0.5, 0.25], mode="same")
    mode = float(bins[int(np.argmax(votes))] + 0.5 * step)
    chosen = voting & (np.abs(best - mode) <= 1.5 * step) & (weight > 0)
    return _joint_fit(grid, costs, chosen), chosen


def _joint_fit(grid, costs, chosen):
    """The radius that fits the `chosen` windows jointly (least squares over them, the scan refined by a
    parabola), and the same for each quadrant of the frame (their spread: the uncertainty)."""
    joint = costs[:, chosen].sum(axis=1)
    value = float(_refined_argmin(grid, joint[:, None])[0])
    at = int(np.argmin(np.abs(grid - value)))
    residual = float(np.sqrt(costs[at][chosen].mean()))
    h, w = chosen.shape
    quadrants = []
    for rows in (slice(0, h // 2), slice(h // 2, h)):
        for cols in (slice(0, w // 2), slice(w // 2, w)):
            mask = np.zeros_like(chosen)
            mask[rows, cols] = chosen[rows, cols]
            quadrants.append(float(_refined_argmin(grid, costs[:, mask].sum(axis=1)[:, None])[0])
                             if mask.sum() >= 25 else float("nan"))
    good = [q for q in quadrants if np.isfinite(q)]
    uncertainty = float(np.std(good, ddof=1) / math.sqrt(len(good))) if len(good) >= 2 else float("nan")
    return RadiusFit(value=value, uncertainty=uncertainty, residual=residual, support=float(chosen.mean()),
                     quadrants=tuple(quadrants))


def _borrowed(fit, source):
    return RadiusFit(value=fit.value, uncertainty=fit.uncertainty, residual=float("nan"), support=0.0,
                     source=source)


DEFAULT_MAX_RADIUS = 20.0  # px: the largest radius considered, unless the frame allows less


def estimate_radii(pinhole, foreground, background, *, max_radius=None, fnumber_ratio=None):
    """The rig's three blur radii from its three images.

    Parameters
    ----------
    pinhole, foreground, background : (H, W, C) arrays
        The pinhole, foreground-focused and background-focused images
        (linear, pixel-aligned).
    max_radius : float, optional
        The largest radius considered (px); the frame must be larger than
        twice it plus the window.  Default: 20 px, or what the frame allows.
    fnumber_ratio : float, optional
        lens f-number / pinhole f-number, for the pinhole's blur when no
        part of the frame shows it (default: the core's default rig).

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        For images of different sizes, non-finite values, a frame too small
        for `max_radius`, or a frame in which neither plane shows its blur
        (e.g. images with no texture at all).
    """
    p, f, b = _check_images((pinhole, foreground, background))
    h, w = p.shape[:2]
    if max_radius is None:
        max_radius = max(1.0, min(DEFAULT_MAX_RADIUS, (min(h, w) - 16) / 2 - 3 * WINDOW_SIGMA - 1))
    if not (np.isfinite(max_radius) and 1.0 <= max_radius <= 64.0):
        raise ValueError(f"max_radius must lie in [1, 64] px, got {max_radius}")
    margin = int(math.ceil(max_radius + 3 * WINDOW_SIGMA))
    if min(h, w) < 2 * margin + 16:
        raise ValueError(f"the frame ({w}x{h}) is too small to estimate radii up to {max_radius:g} px; "
                         f"it needs at least {2 * margin + 16} px on each side")
    fits, background = {}, None
    for name, sharp, blurred in (("rb", b, f), ("rf", f, b)):
        fits[name], windows = _fit(_Relation(sharp, blurred, margin), max_radius, COARSE_STEP, EXPLAINED_SHARE)
        if name == "rb":
            background = windows  # the windows that showed the background's blur
    rf, rb = fits["rf"], fits["rb"]
    if rf is None and rb is None:
        raise ValueError("no part of the frame shows the blur of either plane (images without texture?); "
                         "give the radii or a camera")
    if rb is None or (rf is not None and abs(rf.value - rb.value) > RADII_AGREE * max(rf.value, rb.value)
                      and rf.support > rb.support):
        fits["rb"] = _borrowed(rf, "rf_px: too few windows show the background's blur, or they disagree")
    elif rf is None or abs(rf.value - rb.value) > RADII_AGREE * max(rf.value, rb.value):
        fits["rf"] = _borrowed(rb, "rb_px: too few windows show the foreground's blur, or they disagree")
    # The pinhole's blur (maybe none) over the background windows of the r_B fit, when that fit stands.
    if fits["rb"].source == "fit":
        pinhole = _Relation(b, p, margin)
        grid = np.arange(0.0, min(PINHOLE_MAX_RADIUS, max_radius) + 1e-9, FINE_STEP)
        fits["pinhole_bg"] = _joint_fit(grid, np.stack([pinhole.errors(r) for r in grid]), background)
    else:
        ratio = fnumber_ratio or DEFAULT_FNUMBER_RATIO  # no background window to measure it on
        fits["pinhole_bg"] = RadiusFit(value=ratio * fits["rb"].value, uncertainty=float("nan"),
                                       residual=float("nan"), support=0.0,
                                       source=f"rb_px x {ratio:.4g} (the f-numbers' ratio): no window shows it")
    return Calibration(rf=fits["rf"], rb=fits["rb"], pinhole_bg=fits["pinhole_bg"])


def calibrate(pinhole, foreground, background, camera=None, *, max_radius=None):
    """CAMERA.json contents for the rig that took the three images.

    `camera` (a partial CAMERA.json mapping, optional) is kept and the
    estimated keys ``rf_px``, ``rb_px``, ``pinhole_bg_radius_px`` and ``fit``
    are set on top (they override the radii its lens keys would give).
    """
    out = dict(camera or {})
    ratio = None
    if all(isinstance(out.get(k), (int, float)) and out.get(k) > 0 for k in ("lens_fnumber", "pinhole_fnumber")):
        ratio = float(out["lens_fnumber"]) / float(out["pinhole_fnumber"])
    out.update(estimate_radii(pinhole, foreground, background, max_radius=max_radius,
                              fnumber_ratio=ratio).camera_keys())
    return out

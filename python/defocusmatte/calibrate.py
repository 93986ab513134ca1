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
fitted robustly (`_fit`): for a radius r, each pixel's window (Gaussian,
sigma 2 px) scores E_r, the mean squared difference
``blurred - sharp (x) disk(r)``, on a 0.25 px scan up to `max_radius`.  A
window votes for its own best radius (a parabola through the scan's lowest
points) when that blur explains at least 90 % of its E_0, weighted by what
it explains: a window of the other plane is explained best by no blur and
has no say, one that mixes the planes stays mostly unexplained.  The mode of
the votes picks the plane; the windows near it fit the radius jointly.  The
pinhole's blur (scanned from 0 in 0.05 px steps) is fitted on the windows
that voted for r_B, each disk's share of I_B's noise taken off its scores.
The four quadrants of the frame are fitted on their own too; their spread
gives the uncertainty (a standard error).  When r_F and
r_B disagree by more than 10 %, both take the value that both planes'
windows accept best (a periodic texture aliases one plane's fit); a plane
that shows nothing borrows the other's radius, and `fit` says so.

`register` aligns the foreground- and background-focused images onto the
pinhole's: an affine map each (OpenCV's ECC on grey images, coarse to fine
over an image pyramid, then once more at full size, without ECC's Gaussian
pre-filter, against the pinhole image made comparable: blurred by disk(r)
where the sensor is defocused, with r measured on the first registration,
and the sensor through the first registration's colour map).  CAMERA.json
keeps it as a homography whose last row is 0 0 1, and `apply_camera` takes
any homography.  Not a
full homography: where little of the frame has texture (a smooth background
behind the background-focused sensor's blurred foreground), its two
perspective terms are what ECC bends to the blur, and they tilt the warp
over the rest of the frame (docs/tuning_history.md, "Session 26"); the rig
faults issue 15 names are shifts, rotations and scales, which an affine map
holds exactly.  Then an affine colour map each, fitted in least squares
(trimmed at three median deviations, twice) between the images smoothed by a
Gaussian of twice the larger blur radius, where defocus no longer tells them
apart.
`apply_camera` warps and colour-maps the two sensors as a CAMERA.json's
``align`` and ``colour`` say and reports which pixels the warp could fill.

`calibrate` turns the estimates into the CAMERA.json keys ``align``,
``colour``, ``rf_px``, ``rb_px``, ``pinhole_bg_radius_px`` and ``fit``
(NOTES §4), on top of a partial CAMERA.json when one is given; `pull` runs
the same estimation of the radii when it is given no lens information, and
the registration with ``PullOptions.align``.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import cv2
import numpy as np

from .model import disk_filter

__all__ = ["RadiusFit", "Calibration", "estimate_radii", "register", "apply_camera", "calibrate", "mirror_matrix"]

WINDOW_SIGMA = 2.0  # px: the Gaussian window that scores each pixel's fit
COARSE_STEP = 0.25  # px: the scan of r_F and r_B
FINE_STEP = 0.05  # px: the scan of the pinhole's small background blur (from 0: a true pinhole has none)
# A window votes for its best radius when that blur explains this share of its E_0: most of a window that
# mixes the planes stays unexplained at every radius.
EXPLAINED_SHARE = 0.9
PINHOLE_MAX_RADIUS = 4.0  # px: the largest pinhole background blur considered
# The pinhole's blur scan has I_B's noise that disk(p) keeps taken off (`estimate_radii`): without it a
# weakly textured background biases p upward (tuning split, 18 scenes whose blur is fitted: median error
# 0.26 -> 0.05 px; docs/tuning_history.md, session 29).
NOISE_CORRECTED_PINHOLE = True
# r_F and r_B of one lens focused at two distant planes differ by (z_F - f) z_B / ((z_B - f) z_F), about 1 %
# for f = 50 mm at 2 and 5 m: when the two fits disagree by more than this share, one of them is taken to be
# misled (a texture-less or periodic plane) and both get the value that both planes' windows accept.
RADII_AGREE = 0.1
# When no window shows the pinhole's blur, it is r_B scaled by the f-numbers' ratio: the partial camera's
# (lens_fnumber / pinhole_fnumber) or the core's default rig (f/1.6 against f/12).
DEFAULT_FNUMBER_RATIO = 1.6 / 12.0


@dataclass
class RadiusFit:
    """One estimated blur radius and how well the relation behind it holds."""

    value: float  # the radius (px)
    uncertainty: float  # standard error (px) from the spread of the four quadrants' fits
    residual: float  # RMS of the relation (linear units) over the windows it explains (the pinhole's: beyond the noise)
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
    """float32 (H, W, 3) copies of the three images, checked as `pull` checks them."""
    from .pipeline import check_sensor_images
    return check_sensor_images(*images)


def _window_errors(sharp, blurred, radius):
    """E_r per pixel: the windowed mean over channels of (blurred - sharp (x) disk(r))^2."""
    model = disk_filter(sharp, radius) if radius > 0 else sharp
    d = blurred - model
    d2 = np.einsum("ijk,ijk->ij", d, d) / np.float32(d.shape[2])
    return cv2.GaussianBlur(d2.astype(np.float32), (0, 0), WINDOW_SIGMA)


class _Relation:
    """sharp (x) disk(r) ~ blurred over one plane, scored on the frame's interior."""

    def __init__(self, sharp, blurred, margin):
        self.sharp, self.blurred, self.margin = sharp, blurred, margin
        h, w = sharp.shape[:2]
        self.box = (margin, h - margin, margin, w - margin)
        self.cache = {}
        self.none = self.errors(0.0)

    def errors(self, radius):
        """E_r over the interior (cached; disk(r) is the impulse below half a pixel, so those share one)."""
        key = round(float(radius), 4) if radius >= 0.5 else 0.0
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


def _fit(relation, max_radius):
    """The radius at which the relation holds, from the windows that show it.

    Each window's own best radius r*(x) (a parabola through the scan's lowest
    points) votes with weight E_0 - E_r*, what the blur explains there; a
    window of the other plane is explained best by no blur and has no say, a
    window that mixes the planes votes for a scattered radius.  The mode of
    the votes (a histogram of COARSE_STEP bins, smoothed) picks the plane's radius;
    the windows within one bin of it then fit it jointly (`_joint_fit`).
    Returns (RadiusFit, those windows), or (None, None) when no window votes."""
    step = COARSE_STEP
    grid = np.arange(0.0, max_radius + 1e-9, step)
    costs = np.stack([relation.errors(r) for r in grid])
    best = _refined_argmin(grid, costs)
    weight = np.maximum(relation.none - costs.min(axis=0), 0.0)
    explained = weight / np.maximum(relation.none, 1e-30)
    voting = (best > 0.5 * step) & (best < grid[-1] - 0.5 * step)  # an end of the scan is no estimate
    voting &= explained >= EXPLAINED_SHARE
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
    residual = float(np.sqrt(max(costs[at][chosen].mean(), 0.0)))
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


def _kernel_energy(radius):
    """sum of squares of disk(radius)'s weights (1 for no blur): the share of a white noise's variance that
    the blur keeps."""
    from .trimap.helpers import _disk, _impulse
    if radius <= 0:
        return 1.0
    return float(np.sum(_disk(_impulse(int(math.ceil(radius)) + 1, np.float32), float(radius)) ** 2))


def _borrowed(fit, source):
    return RadiusFit(value=fit.value, uncertainty=fit.uncertainty, residual=float("nan"), support=0.0,
                     source=source)


def _noise_corrected(pinhole, rb_relation, rb, r):
    """E_p of the pinhole relation with I_B's noise that disk(p) keeps taken off.  E_p holds I_B's noise as
    much as disk(p) keeps of it (the sum of its weights squared): a wider p averages more of it away, which
    a weakly textured background reads as a better fit.  The r_B relation's residual at its fit is the other
    wide-aperture sensor's noise (disk(r_B) keeps next to none of I_B's), taken for I_B's: each p's share of
    it taken off leaves the scan unbiased."""
    if not NOISE_CORRECTED_PINHOLE:
        return pinhole.errors(r)
    return pinhole.errors(r) - _kernel_energy(r) * rb_relation.errors(rb)


def _pinhole_fit(seen, background, rb_relation, rb, windows, max_radius):
    """(the pinhole's own blur of the background: the p at which `seen` (the pinhole image, or as the
    background sensor sees it) ~ I_B (x) disk(p) over the background `windows` of the r_B relation, that
    relation of the pinhole)."""
    pinhole = _Relation(background, seen, rb_relation.margin)
    grid = np.arange(0.0, min(PINHOLE_MAX_RADIUS, max_radius) + 1e-9, FINE_STEP)
    costs = np.stack([_noise_corrected(pinhole, rb_relation, rb, r) for r in grid])
    return _joint_fit(grid, costs, windows), pinhole


MIN_PINHOLE_WINDOWS = 25  # windows (pixels of the window map) `pinhole_blur` needs, as a quadrant's fit does
QUANTUM_VARIANCE = (1.0 / 255.0) ** 2 / 12.0  # an 8-bit code's rounding error: below it no fit is better


@dataclass
class PinholeBlur:
    """The pinhole's own background blur measured against a value given for it (`pinhole_blur`)."""

    fit: RadiusFit | None  # the blur the images show (None: no window shows it)
    given: float  # the value it was measured against (px)
    gain: float  # how much better the fit explains the windows than `given`: the mean error removed over the
                 # windows, in units of their noise variance plus QUANTUM_VARIANCE (0 without a fit)

    @property
    def decisive(self):
        """Whether the images reject `given`: the fit removes more error than the noise holds."""
        return self.fit is not None and self.gain > 1.0


def pinhole_blur(pinhole, foreground, background, rb, given, *, pinhole_as_background=None):
    """The pinhole's own blur of the background measured from the three images when r_B is known (a
    camera's), against the value `given` for it (Eq. 2 with the pinhole's f-number).

    The blur the model needs is the one its disk kernel reproduces, which over texture at the pixel scale
    is not the lens's geometric blur: the scene's own structure within a pixel and the sensor's pixel area
    set it too (a ray tracer's scene of uniform pixel squares seen by area-integrating pixels reads up to
    0.25 px wider at p ~ 0.5 px; docs/tuning_history.md, session 33).  Measured as `estimate_radii`
    measures it, over the windows where the foreground-focused image is the background-focused one blurred
    by disk(rb) (EXPLAINED_SHARE of their difference explained), the noise taken off as there.
    `pinhole_as_background` as there.

    Returns
    -------
    PinholeBlur
    """
    p, f, b = _check_images((pinhole, foreground, background))
    rb, given = float(rb), float(given)
    nothing = PinholeBlur(fit=None, given=given, gain=0.0)
    if not (np.isfinite(rb) and rb > 0):
        return nothing
    margin = int(math.ceil(rb + 1.0 + 3 * WINDOW_SIGMA))
    if min(p.shape[:2]) < 2 * margin + 16:
        return nothing
    relation = _Relation(b, f, margin)
    at_rb = relation.errors(rb)
    windows = (relation.none - at_rb) / np.maximum(relation.none, 1e-30) >= EXPLAINED_SHARE
    if windows.sum() < MIN_PINHOLE_WINDOWS:
        return nothing
    seen = p if pinhole_as_background is None else _check_images((p, pinhole_as_background, b))[1]
    fit, pinhole = _pinhole_fit(seen, b, relation, rb, windows, PINHOLE_MAX_RADIUS)

    def cost(r):
        return float(_noise_corrected(pinhole, relation, rb, r)[windows].mean())

    gain = (cost(min(given, PINHOLE_MAX_RADIUS)) - cost(fit.value)) / (float(at_rb[windows].mean()) + QUANTUM_VARIANCE)
    return PinholeBlur(fit=fit, given=given, gain=gain)


DEFAULT_MAX_RADIUS = 20.0  # px: the largest radius considered, unless the frame allows less


def estimate_radii(pinhole, foreground, background, *, max_radius=None, fnumber_ratio=None,
                   pinhole_as_background=None):
    """The rig's three blur radii from its three images.

    Parameters
    ----------
    pinhole, foreground, background : (H, W, 3) float arrays
        The pinhole, foreground-focused and background-focused images
        (linear, pixel-aligned).
    max_radius : float, optional
        The largest radius considered (px); the frame must be larger than
        twice it plus the window.  Default: 20 px, or what the frame allows.
    fnumber_ratio : float, optional
        lens f-number / pinhole f-number, for the pinhole's blur when no
        part of the frame shows it (default: the core's default rig).
    pinhole_as_background : (H, W, 3) float array, optional
        The pinhole image as a registered background sensor sees it
        (`pinhole_as_registered`), which the pinhole's blur is measured on:
        the registration's resampling spreads that sensor's edges, and the
        pinhole itself would read that spread as less blur of its own.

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
    fits, windows, relations = {}, {}, {}
    for name, sharp, blurred in (("rb", b, f), ("rf", f, b)):
        relations[name] = _Relation(sharp, blurred, margin)
        fits[name], windows[name] = _fit(relations[name], max_radius)
    rf, rb = fits["rf"], fits["rb"]
    if rf is None and rb is None:
        raise ValueError("no part of the frame shows the blur of either plane (images without texture?); "
                         "give the radii or a camera")
    if rb is None:
        fits["rb"] = _borrowed(rf, "rf_px: no window shows the background's blur")
    elif rf is None:
        fits["rf"] = _borrowed(rb, "rb_px: no window shows the foreground's blur")
    elif abs(rf.value - rb.value) > RADII_AGREE * max(rf.value, rb.value):
        # One plane's texture misleads its fit (a periodic texture aliases the radius, a texture-less one
        # leaves a few stray windows): take the radius that both planes' windows accept best, scored by how
        # much worse than its own fit each relation finds the other's value.
        def worse(name, value):
            own = relations[name].errors(fits[name].value)[windows[name]].sum()
            return float(relations[name].errors(value)[windows[name]].sum() / max(own, 1e-30))
        rb_worse_at_rf, rf_worse_at_rb = worse("rb", rf.value), worse("rf", rb.value)
        if rb_worse_at_rf <= rf_worse_at_rb:
            fits["rb"] = _borrowed(rf, f"rf_px: the background's windows accept it ({rb_worse_at_rf:.3g}x their "
                                       f"own fit) where the foreground's reject that fit ({rf_worse_at_rb:.3g}x)")
        else:
            fits["rf"] = _borrowed(rb, f"rb_px: the foreground's windows accept it ({rf_worse_at_rb:.3g}x their "
                                       f"own fit) where the background's reject that fit ({rb_worse_at_rf:.3g}x)")
    background = windows["rb"]
    # The pinhole's blur (maybe none) over the background windows of the r_B fit, when that fit stands.
    if fits["rb"].source == "fit":
        seen = p if pinhole_as_background is None else _check_images((p, pinhole_as_background, b))[1]
        fits["pinhole_bg"] = _pinhole_fit(seen, b, relations["rb"], fits["rb"].value, background, max_radius)[0]
    else:
        ratio = fnumber_ratio or DEFAULT_FNUMBER_RATIO  # no background window to measure it on
        fits["pinhole_bg"] = RadiusFit(value=ratio * fits["rb"].value, uncertainty=float("nan"),
                                       residual=float("nan"), support=0.0,
                                       source=f"rb_px x {ratio:.4g} (the f-numbers' ratio): no window shows it")
    return Calibration(rf=fits["rf"], rb=fits["rb"], pinhole_bg=fits["pinhole_bg"])


SENSORS = ("foreground", "background")  # the sensors registered onto the pinhole, in CAMERA.json's order
ECC_COARSEST = 40  # px: the smallest side of the coarsest pyramid level of the registration
ECC_CRITERIA = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 200, 1e-6)  # 200 iterations or a step below 1e-6
# findTransformECC's gaussFiltSize (its Gaussian pre-filter) in the coarse-to-fine pass (OpenCV's default)
# and in the full-size refinement from it: none (1) there.  The default blurs away the fine texture that pins
# the last tenths of a pixel (tuning split: a fine weave's background sensor 0.18 -> 0.02 px); the correlation
# over the frame averages the noise.  (Off in the coarse-to-fine pass as well: the same alignment, but `pull
# --align` on the tuning split worse, rocket 1.20 -> 1.64: docs/tuning_history.md, session 28.)
ECC_FILTER = 5
ECC_REFINE_FILTER = 1
COLOUR_SMOOTHING = 2.0  # the colour fit's Gaussian, in units of the larger blur radius
REFINE_COLOUR_CORRECTED = True  # the full-size registration compares the sensor colour-corrected (`register`)


def _grey(image):
    return np.ascontiguousarray(np.asarray(image, np.float32).mean(axis=2))


def _affine(reference, moving, start=None):
    """The affine map A (3 x 3, last row 0 0 1) with moving(A x) ~ reference(x) (x in the reference's
    pixels), by ECC from the coarsest pyramid level down, or at full size only from `start`; ValueError
    when ECC does not converge."""
    h, w = reference.shape
    levels = 0 if start is not None else max(0, int(math.floor(math.log2(max(min(h, w), 1) / ECC_COARSEST))))
    warp = np.eye(3, dtype=np.float32) if start is None else np.asarray(start, np.float32)
    for level in range(levels, -1, -1):
        scale = 2 ** level
        size = (max(1, w // scale), max(1, h // scale))
        ref = cv2.resize(reference, size, interpolation=cv2.INTER_AREA) if scale > 1 else reference
        mov = cv2.resize(moving, size, interpolation=cv2.INTER_AREA) if scale > 1 else moving
        down = np.diag([1.0 / scale, 1.0 / scale, 1.0]).astype(np.float32)
        up = np.diag([float(scale), float(scale), 1.0]).astype(np.float32)
        level_warp = np.ascontiguousarray((down @ warp @ up)[:2], np.float32)
        try:
            _, level_warp = cv2.findTransformECC(ref, mov, level_warp, cv2.MOTION_AFFINE, ECC_CRITERIA, None,
                                                 ECC_FILTER if start is None else ECC_REFINE_FILTER)
        except cv2.error as e:
            raise ValueError(f"the registration did not converge ({str(e).strip().splitlines()[-1]})") from None
        warp = (up @ np.vstack([level_warp, [0.0, 0.0, 1.0]]) @ down).astype(np.float32)
    return warp.astype(np.float64)


def _check_matrix(value, shape, what):
    m = np.asarray(value, np.float64)
    if m.shape != shape or not np.all(np.isfinite(m)):
        raise ValueError(f"camera {what} must be a {shape[0]}x{shape[1]} matrix of finite numbers")
    return m


def _warp(image, to_pinhole, size):
    """The image resampled on the pinhole's pixels: out(x) = image(to_pinhole^-1 x).  Lanczos (8x8): a
    bilinear resampling would blur by a fraction of a pixel, which the solver would read as defocus
    (benchmarks/adhoc/align_interpolation.py compares them)."""
    return cv2.warpPerspective(np.ascontiguousarray(image, np.float32), to_pinhole, size,
                               flags=cv2.INTER_LANCZOS4, borderMode=cv2.BORDER_REPLICATE)


def moves_off_the_grid(to_pinhole):
    """Whether the homography `to_pinhole` resamples: False for a flip, a quarter turn or a whole-pixel
    shift (every pixel lands on a pixel), True otherwise."""
    m = np.asarray(to_pinhole, np.float64)
    m = m / m[2, 2]
    linear, shift = m[:2, :2], m[:2, 2]
    on_grid = (np.allclose(m[2, :2], 0.0) and np.allclose(linear, np.round(linear), atol=1e-9)
               and set(np.abs(np.round(linear)).ravel()) <= {0.0, 1.0}
               and abs(abs(np.linalg.det(np.round(linear))) - 1.0) < 1e-9
               and np.allclose(shift, np.round(shift), atol=1e-9))
    return not on_grid


def pinhole_as_registered(pinhole, to_pinhole):
    """The pinhole image as a sensor registered by `to_pinhole` (``align``'s homography) sees it: sampled
    on that sensor's pixels, then resampled back as `apply_camera` resamples the sensor.  A sensor whose
    pixels straddle the pinhole's records each sharp edge spread over two of them (the box each pixel
    integrates, off the pinhole's grid), and no resampling back restores it; the pinhole sent through the
    same round trip shares that spread.  Bilinear onto the sensor's pixels: the box sampling of a scene of
    uniform pixel squares (synth's)."""
    image = np.ascontiguousarray(pinhole, np.float32)
    h, w = image.shape[:2]
    to_pinhole = np.asarray(to_pinhole, np.float64)
    on_sensor = cv2.warpPerspective(image, np.linalg.inv(to_pinhole), (w, h), flags=cv2.INTER_LINEAR,
                                    borderMode=cv2.BORDER_REPLICATE)
    return _warp(on_sensor, to_pinhole, (w, h))


def pinhole_as_seen_by(pinhole, registration, name):
    """`pinhole_as_registered` for sensor `name` ("foreground" / "background") when `registration`'s
    ``align`` resamples it (`moves_off_the_grid`), else None."""
    matrix = ((registration or {}).get("align") or {}).get(name)
    return pinhole_as_registered(pinhole, matrix) if matrix is not None and moves_off_the_grid(matrix) else None


def pinholes_as_registered(pinhole, registration):
    """(the foreground sensor's, the background sensor's) view of the pinhole image under `registration`'s
    ``align``: `pinhole_as_seen_by` for a sensor it resamples, the pinhole itself for one it does not; None
    when it resamples neither (or has no ``align``)."""
    seen = [pinhole_as_seen_by(pinhole, registration, name) for name in SENSORS]
    if all(s is None for s in seen):
        return None
    return tuple(pinhole if s is None else s for s in seen)


def _apply_colour(image, colour):
    return np.ascontiguousarray(image @ colour[:, :3].T + colour[:, 3], np.float32)


def _fit_colour(pinhole, sensor, valid, sigma):
    """The affine map A (3 x 4) with pinhole ~ A [sensor; 1], in least squares over the valid pixels of the
    two images smoothed by a Gaussian of `sigma`, trimmed twice at three median absolute deviations."""
    p = cv2.GaussianBlur(pinhole, (0, 0), sigma)[valid].astype(np.float64)
    x = cv2.GaussianBlur(sensor, (0, 0), sigma)[valid].astype(np.float64)
    design = np.hstack([x, np.ones((len(x), 1))])
    keep = np.ones(len(x), bool)
    for _ in range(3):
        coef, *_ = np.linalg.lstsq(design[keep], p[keep], rcond=None)
        residual = np.abs(design @ coef - p).max(axis=1)
        mad = np.median(np.abs(residual[keep] - np.median(residual[keep]))) + 1e-12
        keep = residual <= np.median(residual[keep]) + 3 * 1.4826 * mad
    return coef.T  # (3, 4)


MIRRORS = ("h", "v")  # a sensor's image flipped left-right or up-down (a beam-splitter rig)


def mirror_matrix(mirror, width, height):
    """The homography of a mirrored image's pixel coordinates: "h" flips x, "v" flips y, "" none."""
    if mirror == "h":
        return np.array([[-1.0, 0.0, width - 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    if mirror == "v":
        return np.array([[1.0, 0.0, 0.0], [0.0, -1.0, height - 1.0], [0.0, 0.0, 1.0]])
    if mirror:
        raise ValueError(f"mirror must be one of {MIRRORS}, got {mirror!r}")
    return np.eye(3)


def register(pinhole, foreground, background, *, radius=None, mirror=None):
    """``align`` and ``colour`` for CAMERA.json: per sensor, the affine map (a 3 x 3 homography with last
    row 0 0 1) taking its pixel coordinates onto the pinhole's and the affine map of its (aligned) linear
    colours onto the pinhole's.

    Each sensor is registered twice: onto the pinhole image itself, then, from there, onto the pinhole
    image made comparable (`_comparable`: blurred by disk(radius) where that explains the sensor better,
    its defocused plane).  `radius` (px, the larger blur radius; default: `estimate_radii` on the images
    as the first registration aligns them and a first colour map corrects them) sets that blur and the
    smoothing of the colour fit.
    `mirror` maps "foreground" / "background" to "h" or "v" for a sensor whose image is mirrored: it is
    flipped before the registration (which starts from no motion), and ``align`` includes the flip.
    ValueError when the images differ in size or the registration does not converge."""
    mirror = dict(mirror or {})
    if set(mirror) - set(SENSORS):
        raise ValueError(f"mirror names sensors foreground / background, got {sorted(mirror)}")
    p, f, b = _check_images((pinhole, foreground, background))
    h, w = p.shape[:2]
    flip = {name: mirror_matrix(mirror.get(name, ""), w, h) for name in SENSORS}
    flipped, to_sensor = {}, {}
    for name, image in zip(SENSORS, (f, b)):
        flipped[name] = _warp(image, flip[name], (w, h)) if mirror.get(name) else image
        to_sensor[name] = _affine(_grey(p), _grey(flipped[name]))
    seen = {name: _warp(flipped[name], np.linalg.inv(to_sensor[name]), (w, h)) for name in SENSORS}
    seen_valid = {name: _valid(np.linalg.inv(to_sensor[name]), (h, w)) for name in SENSORS}
    if radius is None:
        # measured on the sensors as the first registration aligns them and a first colour map (smoothed by
        # the radius the unregistered images suggest) corrects them: the rig's gains alone mislead the fit
        rough = estimate_radii(p, f, b)
        smoothing = max(2.0, COLOUR_SMOOTHING * max(rough.rf.value, rough.rb.value))
        corrected = {name: _apply_colour(seen[name], _fit_colour(p, seen[name], seen_valid[name], smoothing))
                     for name in SENSORS}
        c = estimate_radii(p, corrected["foreground"], corrected["background"])
        radius = max(c.rf.value, c.rb.value)
    blurred = disk_filter(p, float(radius))
    smoothing = max(2.0, COLOUR_SMOOTHING * float(radius))
    align, colour = {}, {}
    for name, image in zip(SENSORS, (f, b)):
        reference = _comparable(p, blurred, seen[name], float(radius))
        # ECC compares grey images: the rig's per-channel gains and cross-talk make the sensor's grey differ
        # from the pinhole's with the local colour, and the warp bends to that; the colour map of the first
        # registration takes them out first (tuning split: worst sensor 0.206 -> 0.156 px)
        moving = flipped[name]
        if REFINE_COLOUR_CORRECTED:
            moving = _apply_colour(moving, _fit_colour(p, seen[name], seen_valid[name], smoothing))
        to_sensor[name] = _affine(_grey(reference), _grey(moving), start=to_sensor[name])
        to_pinhole = np.linalg.inv(to_sensor[name]) @ flip[name]
        warped = _warp(image, to_pinhole, (w, h))
        valid = _valid(to_pinhole, (h, w))
        colour[name] = _fit_colour(p, warped, valid, max(2.0, COLOUR_SMOOTHING * float(radius)))
        align[name] = to_pinhole / to_pinhole[2, 2]
    return {"align": {k: v.tolist() for k, v in align.items()}, "colour": {k: v.tolist() for k, v in colour.items()}}


def _comparable(pinhole, blurred, sensor, radius):
    """The pinhole image as a focused sensor records it: `blurred` (the pinhole (x) disk(radius)) where that
    is closer to the roughly registered `sensor` than the pinhole itself, in a Gaussian window of the radius
    (at least 2 px), the pinhole elsewhere.  A sensor blurs one plane by about the radius and leaves the
    other as the pinhole sees it; against the sharp pinhole, ECC bends the warp to that blur where the
    frame's other plane has little texture."""
    sigma = max(2.0, radius)
    sharp_error = cv2.GaussianBlur(((sensor - pinhole) ** 2).sum(axis=2), (0, 0), sigma)
    blurred_error = cv2.GaussianBlur(((sensor - blurred) ** 2).sum(axis=2), (0, 0), sigma)
    return np.where((blurred_error < sharp_error)[..., None], blurred, pinhole).astype(np.float32)


def _valid(to_pinhole, shape):
    """The pinhole pixels whose source lies inside the sensor's frame (one pixel in)."""
    h, w = shape
    ones = np.ones((h, w), np.float32)
    inside = cv2.warpPerspective(ones, to_pinhole, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                                 borderValue=0.0)
    return cv2.erode((inside >= 1.0 - 1e-4).astype(np.uint8), np.ones((3, 3), np.uint8)) > 0


def apply_camera(pinhole, foreground, background, camera):
    """The three images with the camera's ``align`` and ``colour`` applied to the two focused sensors (each
    that it names), and the mask of pinhole pixels that every warp could fill (False: the border the
    registration moved in; `pull` leaves it unknown).  A camera without those keys changes nothing."""
    images = _check_images((pinhole, foreground, background))
    h, w = images[0].shape[:2]
    valid = np.ones((h, w), bool)
    camera = camera or {}
    align, colour = camera.get("align") or {}, camera.get("colour") or {}
    for key, value in (("align", align), ("colour", colour)):
        if not isinstance(value, dict) or set(value) - set(SENSORS):
            raise ValueError(f"camera {key} must map foreground / background to a matrix")
    out = [images[0]]
    for name, image in zip(SENSORS, images[1:]):
        if name in align:
            to_pinhole = _check_matrix(align[name], (3, 3), f"align.{name}")
            if abs(np.linalg.det(to_pinhole)) < 1e-9:
                raise ValueError(f"camera align.{name} is singular")
            image = _warp(image, to_pinhole, (w, h))
            valid &= _valid(to_pinhole, (h, w))
        if name in colour:
            image = _apply_colour(image, _check_matrix(colour[name], (3, 4), f"colour.{name}"))
        out.append(image)
    return (*out, valid)


def calibrate(pinhole, foreground, background, camera=None, *, max_radius=None, align=True, mirror=None,
              registration=None):
    """CAMERA.json contents for the rig that took the three images.

    `camera` (a partial CAMERA.json mapping, optional) is kept and the
    estimated keys ``rf_px``, ``rb_px``, ``pinhole_bg_radius_px`` and ``fit``
    are set on top (they override the radii its lens keys would give).  With
    `align` (the default) the sensors are registered first (`register`:
    ``align`` and ``colour``; `mirror` as there) and the radii measured on
    the registered images.  `registration` (``align`` / ``colour``, with
    `align` False): the registration the images already went through.  On
    registered images the pinhole's blur is measured against the pinhole as
    the background sensor sees it (`pinhole_as_seen_by`).
    """
    out = dict(camera or {})
    if align:
        registration = register(pinhole, foreground, background, mirror=mirror)
        out.update(registration)
        pinhole, foreground, background, _ = apply_camera(pinhole, foreground, background, out)
    seen = pinhole_as_seen_by(pinhole, registration, "background")
    ratio = None
    if all(isinstance(out.get(k), (int, float)) and out.get(k) > 0 for k in ("lens_fnumber", "pinhole_fnumber")):
        ratio = float(out["lens_fnumber"]) / float(out["pinhole_fnumber"])
    out.update(estimate_radii(pinhole, foreground, background, max_radius=max_radius, fnumber_ratio=ratio,
                              pinhole_as_background=seen).camera_keys())
    return out

"""Trimaps: which pixels are definitely background, definitely foreground, or unknown.

Trimap arrays are ``uint8`` H x W with ``0`` = background (Omega_B),
``255`` = foreground (Omega_F) and ``128`` = unknown (Omega, the pixels the
solver works on).  A trimap read from a user file treats anything other than
0 and 255 as unknown (`read_trimap`).

Two automatic methods (`trimap_from_defocus`):

``"paper"``
    The literal recipe of the paper's Section 6 (Eqs. 8-12): compare Sobel
    gradient magnitudes of the luminance of the foreground- and
    background-focused images, average the comparison over
    ``D = disk(max(rf, rb))``, threshold, close and erode with ``D``, then
    resolve the ambiguous pixels.  Exact on noise-on-noise scenes, but on real
    hair it calls thin strands definite foreground and gaps in hair definite
    background (NOTES Section 2).

``"robust"`` (the default)
    Uses the pinhole image as well.  By the filter model (NOTES Section 1)
    ``I_P - I_F = (1 - alpha)(B - B (x) g)`` vanishes wherever the pixel is
    opaque, and ``I_P - I_B`` vanishes wherever no foreground lies within
    ``r_F`` of the pixel.  Windowed energies of the two differences (and of
    the high-pass part of ``I_P - I_B``, which is foreground structure at
    the pixel rather than blurred spill), in units of the estimated sensor
    noise, are a background cue and a foreground cue that are zero up to
    noise in the pure regions.  A pixel becomes a seed only when one cue is
    clearly present and the other clearly absent; foreground seeds must
    also be sharper in ``I_P`` than in ``I_B``, show no faint background
    over a wide window (translucency), and not repeat the colour of the
    nearest background seed in ``I_P`` (the gaps between strands over a
    smooth background, where no cue sees the translucency).  Texture-less
    pixels stay unknown unless they continue a seed region's own flat area
    (optionally at most ``grow_reach`` from the seeds) or fill a small gap.
    Background grows only where, over a wide window, ``I_P - I_B`` holds no
    more energy than ``I_P - I_F`` (``grow_bg_ratio``): the faint structure
    of a dark body tips that comparison long before either cue clears its
    own threshold.  A real pinhole blurs the background a little
    (``pinhole_bg_radius``); ``I_B`` is blurred as much before the
    comparison with ``I_P``.
    Faint foreground that no energy cue sees - single strands of alpha ~ 0.1
    over a textured background - shows in two differences at once:
    ``I_F - I_B (x) disk(r_B)`` is, like ``I_P - I_B``, noise alone over
    pure background, and a strand at the pixel is sharp in both.  Where
    their high-pass parts correlate (above ``cross_snr`` times the spread
    that white noise at the energy cues' noise level gives the correlation,
    or its own negative half where that shows more), nothing is definite
    background (``cross_margin``).
    The seeds are then shrunk: definite foreground is eroded (more strongly
    against regions that show neither cue), so thin structures - strands,
    fur, twigs - stay unknown, and definite background keeps a margin from
    any foreground structure.  How each
    default was chosen, and what it measured: ``docs/tuning_history.md``.

Last (``segment``), the pixels the cues leave undecided because neither is
present - a texture-less background, a smooth patch of the foreground,
where defocus cannot tell the layers apart (paper Section 8.3) - take the
layer of a colour segmentation of ``I_P`` (OpenCV's GrabCut, seeded by the
definite labels; an undecided pixel starts on the side whose definite
colours explain it better, ``segment_colour_start``; its background label
is also taken where no cue sees foreground structure near, ``segment_visible_bg``),
except within ``segment_band`` of its boundary, where
seeded starts disagree, where the cues saw mixed evidence, and in regions
that hold no evidence of their own layer.  Without it a smooth background
stays unknown as a whole and the solver has nothing to hold its alpha
(BENCHMARKS.md, validation split; ``docs/tuning_history.md``).

`refine_trimap` derives a second, tighter trimap from the alpha of a first
solve (the second pass of an iterative trimap, paper Section 8.3).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy import signal

from .model import disk_filter

__all__ = [
    "disk_footprint",
    "BACKGROUND",
    "UNKNOWN",
    "FOREGROUND",
    "TrimapOptions",
    "trimap_from_defocus",
    "refine_trimap",
    "read_trimap",
    "colour_foreground_probability",
    "validate_trimap",
]

BACKGROUND = 0
UNKNOWN = 128
FOREGROUND = 255

_LUMA = np.array([0.2126, 0.7152, 0.0722])  # Rec. 709 weights on linear RGB


@dataclass
class TrimapOptions:
    """Options of `trimap_from_defocus` and `refine_trimap`.

    Lengths are in pixels.  The robust method's thresholds ("snr") are
    multiples of the noise energy of a difference of two sensor images, so
    they need no retuning for other exposure or noise levels.
    """

    method: str = "robust"  # "robust" (default) or "paper" (literal Eqs. 8-12)
    border: float | None = None  # border strip forced unknown; None: max(rf, rb) for "paper", 0 for "robust"
    # --- "paper" method (Section 6) ---
    fg_threshold: float = 0.6  # Eq. 8: share of D where |grad I_F| > |grad I_B|
    bg_threshold: float = 0.4  # Eq. 9: share of D where |grad I_F| < |grad I_B|
    bg_texture_gain: float = 1.0  # Eq. 9 tests |grad I_F| < gain |grad I_B|; > 1: lower bar for bg texture
    # --- "robust" method: cues ---
    noise_sigma: float | None = None  # per-sensor noise, linear units; None: estimated from the images
    pinhole_bg_radius: float | None = None  # blur (px) of the background in I_P; None: 0, or the solver's in `pull`
    noise_bins: int = 8  # luminance bins of the estimated (signal-dependent) noise; 1: one global level
    min_noise_sigma: float = 2e-4  # floor of the noise level (noise-free synthetic data)
    window_sigma: float = 2.0  # Gaussian window of the local energies
    energy_clip: float = 10.0  # clip each pixel's energy at this x noise before windowing (limits leakage)
    highpass_sigma: float = 2.0  # scale of I - G(I), which removes the smooth spill of nearby fg
    fg_snr: float = 1.7  # foreground cue |I_P - I_B|^2 present above this
    hf_snr: float = 1.5  # ... and its high-pass part (structure at the pixel, not spill) above this
    sharp_share: float = 0.6  # fg seeds: window share where I_P has more high-pass energy than I_B (0: off)
    sharp_sigma: float = 1.0  # high-pass scale of that vote
    sharp_window: float = 2.0  # Gaussian window of that vote
    bg_snr: float = 3.0  # background cue |I_P - I_F|^2 present above this
    absent_snr: float = 1.5  # a cue is absent below this
    cross_snr: float = 2.5  # faint fg where hp(I_P - I_B) and hp(I_F - I_B (x) disk(r_B)) correlate above this x their noise; 0: off
    cross_window: float = 2.0  # Gaussian window of that correlation
    cross_margin: float = 2.0  # definite bg lies farther than this from such faint fg
    translucency_sigma: float = 14.0  # wide window testing fg seeds for faint background (0: off)
    translucency_excess: float = 0.08  # drop fg seeds whose wide mean bg cue exceeds the median by this share
    # --- "robust" method: regions ---
    fill_radius: float = 9.0  # close the seeds with this disk (fills small texture-less gaps); 0: off
    grow_sigma: float = 2.0  # smoothing of I_P before the flatness test of region growing
    grow_fg: float = 1.5  # fg seeds grow through flat pixels (gradient < this x noise), no bg cue; 0: off
    grow_bg: float = 8.0  # the same for bg seeds through pixels with no fg structure (safer)
    grow_reach: float | None = None  # grown pixels lie within this distance of a seed; None: unlimited
    grow_bg_ratio: float = 1.2  # bg grows only where |I_P - I_B|^2 < this x |I_P - I_F|^2 (window means); 0: off
    grow_ratio_sigma: float = 4.0  # Gaussian window of that comparison
    bg_colour_snr: float = 4.0  # no fg seed where I_P is within this x noise of the nearest bg seed's colour; 0: off
    bg_colour_reach: float = 40.0  # ... that lies within this distance
    bg_colour_hf: float = 3.5  # ... and where the high-pass fg cue exceeds this (strands, not a smooth dark body)
    bg_colour_window: float = 8.0  # ... and where the bg cue is absent on average over this Gaussian window
    fg_erosion: float = 7.0  # definite fg lies farther than this from any non-seed pixel
    smooth_erosion: float = 11.0  # ... and farther than this from non-seed pixels with no bg cue
    bg_margin: float = 4.0  # definite bg lies farther than this from any fg structure
    min_region: int = 64  # known components smaller than this (pixels) become unknown
    segment: bool = True  # label the pixels the cues leave undecided by a colour segmentation of I_P (GrabCut)
    segment_band: float = 6.0  # ... except within this distance (px) of the segmentation's boundary
    segment_iterations: int = 5  # GrabCut iterations
    segment_ratio_test: bool = True  # no segmented background far from its foreground where grow_bg_ratio's test fails
    segment_starts: int = 3  # GrabCut runs from different random starts; a pixel they disagree on stays unknown
    segment_visible_bg: bool = True  # take its background label also where no cue sees foreground structure
                                     # near (a definite background's rules, no seed needed), not only where
                                     # both cues are silent
    segment_colour_start: bool = True  # GrabCut starts an undecided pixel as probable foreground where the
                                       # definite foreground's colours explain it better than the background's
    # --- refine_trimap ---
    refine_low: float = 0.02  # alpha below this is background-ish
    refine_high: float = 0.98  # alpha above this is foreground-ish
    refine_margin: float = 4.0  # known pixels lie farther than this from any pixel not of their class

    def check(self) -> None:
        """Raise ValueError for an unusable combination of options."""
        if self.method not in ("robust", "paper"):
            raise ValueError(f"unknown trimap method {self.method!r} (use 'robust' or 'paper')")
        if not 0.0 <= self.bg_threshold <= 1.0 or not 0.0 <= self.fg_threshold <= 1.0:
            raise ValueError("trimap thresholds must lie in [0, 1]")
        if self.bg_texture_gain <= 0:
            raise ValueError("bg_texture_gain must be positive")
        if self.noise_sigma is not None and not self.noise_sigma >= 0:
            raise ValueError("noise_sigma must be non-negative")
        if self.noise_bins < 1:
            raise ValueError("noise_bins must be >= 1")
        for name in ("segment_iterations", "segment_starts"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1")
        for name in ("cross_snr", "cross_window", "cross_margin"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number")
        for name in ("window_sigma", "energy_clip", "highpass_sigma", "sharp_sigma", "sharp_window", "cross_window",
                     "grow_sigma", "grow_ratio_sigma", "absent_snr", "min_noise_sigma"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive")
        for name in ("fg_snr", "hf_snr", "bg_snr"):
            if getattr(self, name) < self.absent_snr:
                raise ValueError(f"{name} must be >= absent_snr")
        for name in ("border", "pinhole_bg_radius", "sharp_share", "translucency_sigma",
                     "translucency_excess", "cross_snr", "cross_margin", "fill_radius",
                     "grow_fg", "grow_bg", "grow_reach", "grow_bg_ratio", "bg_colour_snr", "bg_colour_reach",
                     "bg_colour_hf", "bg_colour_window", "fg_erosion", "smooth_erosion", "bg_margin",
                     "refine_margin", "segment_band"):
            value = getattr(self, name)
            if value is not None and not value >= 0:
                raise ValueError(f"{name} must be non-negative")
        if not 0.0 <= self.refine_low < self.refine_high <= 1.0:
            raise ValueError("need 0 <= refine_low < refine_high <= 1")


# ----------------------------------------------------------------------------
# helpers


def disk_footprint(r):
    """The binary disk ``{(x, y) : x^2 + y^2 <= r^2}`` on integer offsets.

    Parameters
    ----------
    r : float
        Radius in pixels; ``r < 1`` gives the single centre pixel.

    Returns
    -------
    numpy.ndarray
        ``uint8`` array of shape ``(2R + 1, 2R + 1)`` with ``R = floor(r)``.
    """
    R = int(math.floor(max(float(r), 0.0)))
    y, x = np.mgrid[-R:R + 1, -R:R + 1]
    return ((x * x + y * y) <= float(r) ** 2 + 1e-9).astype(np.uint8)


def _luminance(image):
    image = np.asarray(image, np.float64)
    if image.ndim == 2:
        return image
    if image.ndim == 3 and image.shape[2] == 3:
        return image @ _LUMA
    if image.ndim == 3 and image.shape[2] == 1:
        return image[..., 0]
    raise ValueError(f"expected an H x W or H x W x 3 image, got shape {image.shape}")


def _channels(image):
    image = np.asarray(image, np.float64)
    return image[..., None] if image.ndim == 2 else image


def _sobel_magnitude(lum):
    gx = cv2.Sobel(lum, cv2.CV_64F, 1, 0, ksize=3, borderType=cv2.BORDER_REFLECT_101)
    gy = cv2.Sobel(lum, cv2.CV_64F, 0, 1, ksize=3, borderType=cv2.BORDER_REFLECT_101)
    return np.sqrt(gx * gx + gy * gy)


def _erode(mask, footprint):
    """Binary erosion; pixels outside the image count as set (no erosion from the border)."""
    if footprint.shape == (1, 1):
        return mask.copy()
    return cv2.erode(mask.astype(np.uint8), footprint, borderType=cv2.BORDER_CONSTANT,
                     borderValue=1).astype(bool)


def _dilate(mask, footprint):
    """Binary dilation; pixels outside the image count as unset."""
    if footprint.shape == (1, 1):
        return mask.copy()
    return cv2.dilate(mask.astype(np.uint8), footprint, borderType=cv2.BORDER_CONSTANT,
                      borderValue=0).astype(bool)


def distance_to(mask):
    """Euclidean distance (float32 px) of every pixel to the nearest set pixel of ``mask`` (inf if none)."""
    if not mask.any():
        return np.full(mask.shape, np.inf, np.float32)
    return cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def _compose(fg, bg):
    tri = np.full(fg.shape, UNKNOWN, np.uint8)
    tri[bg] = BACKGROUND
    tri[fg] = FOREGROUND
    return tri


def _border_unknown(tri, width):
    w = int(math.ceil(width))
    if w <= 0:
        return tri
    w = min(w, (min(tri.shape) + 1) // 2)
    tri[:w] = UNKNOWN
    tri[-w:] = UNKNOWN
    tri[:, :w] = UNKNOWN
    tri[:, -w:] = UNKNOWN
    return tri


def _check_images(pinhole, foreground_focused, background_focused):
    shapes = {np.shape(pinhole), np.shape(foreground_focused), np.shape(background_focused)}
    if len(shapes) != 1:
        raise ValueError(f"the three images must have the same shape, got {sorted(shapes)}")
    shape = shapes.pop()
    if len(shape) not in (2, 3) or (len(shape) == 3 and shape[2] not in (1, 3)):
        raise ValueError(f"expected H x W or H x W x 3 images, got shape {shape}")
    if shape[0] < 3 or shape[1] < 3:
        raise ValueError(f"images of shape {shape} are too small for a trimap")
    for image in (pinhole, foreground_focused, background_focused):
        if not np.all(np.isfinite(image)):
            raise ValueError("images hold NaN or infinite values")


def _check_radii(rf, rb):
    rf = float(rf)
    rb = float(rb)
    if not (math.isfinite(rf) and math.isfinite(rb)) or rf < 0 or rb < 0:
        raise ValueError(f"PSF radii must be finite and non-negative, got rf={rf}, rb={rb}")
    return rf, rb


# ----------------------------------------------------------------------------
# the paper's recipe


def _paper_trimap(foreground_focused, background_focused, rf, rb, opts):
    r = max(rf, rb)
    footprint = disk_footprint(r)
    kernel = footprint.astype(np.float64) / footprint.sum()
    grad_f = _sobel_magnitude(_luminance(foreground_focused))
    grad_b = _sobel_magnitude(_luminance(background_focused))
    sharp_f = (grad_f > grad_b).astype(np.float64)
    sharp_b = (grad_f < opts.bg_texture_gain * grad_b).astype(np.float64)
    avg_f = cv2.filter2D(sharp_f, cv2.CV_64F, kernel, borderType=cv2.BORDER_REFLECT_101)
    avg_b = cv2.filter2D(sharp_b, cv2.CV_64F, kernel, borderType=cv2.BORDER_REFLECT_101)

    def close_then_erode(mask):
        return _erode(_erode(_dilate(mask, footprint), footprint), footprint)

    omega_f1 = close_then_erode(avg_f > opts.fg_threshold)  # Eq. 8
    omega_b1 = close_then_erode(avg_b > opts.bg_threshold)  # Eq. 9
    omega = (~omega_f1 & ~omega_b1) | (omega_f1 & omega_b1)  # Eq. 10
    tri = _compose(omega_f1 & ~omega, omega_b1 & ~omega)  # Eqs. 11, 12
    return tri, r


# ----------------------------------------------------------------------------
# the robust method


def _drop_small(mask, min_size):
    """Remove 8-connected components with fewer than ``min_size`` pixels."""
    if min_size <= 1 or not mask.any():
        return mask
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    keep = stats[:, cv2.CC_STAT_AREA] >= min_size
    keep[0] = False
    return keep[labels]


def _blur(image, sigma):
    """Gaussian blur of an H x W array (reflect-101 border)."""
    return cv2.GaussianBlur(image, (0, 0), sigma, borderType=cv2.BORDER_REFLECT_101)


def _sq(diff):
    """Per-pixel sum over channels of diff^2."""
    return np.sum(diff * diff, axis=2)


def _highpass(image, sigma):
    """image - G_sigma(image), channel by channel."""
    low = np.stack([_blur(image[..., c], sigma) for c in range(image.shape[2])], axis=-1)
    return image - low


def _impulse(half, dtype=np.float64):
    """A (2 half + 1)^2 x 1 image, 1 at its centre and 0 elsewhere."""
    impulse = np.zeros((2 * half + 1, 2 * half + 1, 1), dtype)
    impulse[half, half, 0] = 1.0
    return impulse


def _highpass_kernel(sigma):
    """The 2-D impulse response of `_highpass` (support +-4 sigma)."""
    return _highpass(_impulse(int(math.ceil(4 * sigma))), sigma)[..., 0]


def _highpass_noise_gain(sigma):
    """Share of white-noise energy that `_highpass` keeps."""
    return float(np.sum(_highpass_kernel(sigma) ** 2))


def _noise_floor(energy, lum, bins, where=None):
    """Per-pixel noise energy of a windowed difference energy (the pixels ``where`` only).

    ``energy`` is the pixelwise minimum of the two difference energies.  In
    every opaque pixel ``I_P - I_F`` is noise only, and in every pixel with no
    foreground within ``r_F`` ``I_P - I_B`` is; so that minimum is
    noise-only almost everywhere except at textured mixed pixels, and its
    median is a robust noise floor.  With ``bins > 1`` the median is taken
    per luminance bin (quantiles of ``lum``) and interpolated, which follows
    signal-dependent (shot) noise and the lower noise of clipped darks.
    (`_faint_foreground` passes the squares of its windowed product instead,
    ``where`` it is negative.)
    """
    if where is None:
        where = np.ones(energy.shape, bool)
    if bins <= 1 or np.count_nonzero(where) < 64 * bins:
        return np.full(energy.shape, float(np.median(energy[where])) if where.any() else 0.0)
    edges = np.quantile(lum[where], np.linspace(0.0, 1.0, bins + 1))
    index = np.clip(np.searchsorted(edges, lum, side="right") - 1, 0, bins - 1)
    centres = []
    levels = []
    for k in range(bins):
        sel = (index == k) & where
        if sel.any():
            centres.append(float(np.median(lum[sel])))
            levels.append(float(np.median(energy[sel])))
    centres = np.array(centres)
    order = np.argsort(centres, kind="stable")
    return np.interp(lum, centres[order], np.array(levels)[order])


def _disk(image, radius):
    """`disk_filter` of an H x W x C float64 array, in float64."""
    return np.asarray(disk_filter(np.ascontiguousarray(image, dtype=np.float32), radius), np.float64)


def _faint_foreground(d_pinhole, d_focused, noise, lum, opts, pinhole_radius, focused_radius):
    """Pixels where the high-pass parts of two foreground differences agree.

    ``d_pinhole`` = I_P - I_B (x) disk(pinhole_radius) and ``d_focused`` =
    I_F - I_B (x) disk(focused_radius) are both noise alone over pure
    background, and any foreground at the pixel is sharp in both.  Their
    windowed product (each pixel's share clipped, as the energy cues are) is
    positive over foreground; over background its mean is the small share
    of I_B's noise that both carry (`_shared_noise_bias`, subtracted).  Its
    noise spread is what white noise at the energy cues' level ``noise``
    gives, or more where its negative half, which foreground hardly reaches,
    shows more (per luminance bin, as the noise floor; a median of squares
    over a half-normal is 0.4549 sigma^2).  It never trusts a lower noise
    than the energy cues do: on noise-free data the tails of strong strands'
    high-pass and window correlate in the two far beyond the strands.  The
    white-noise spread takes I_F's noise as half of ``noise`` (equally noisy
    sensors), so ``cross_snr`` is a nominal z-score: a noisier pinhole makes
    the test stricter than it says.
    """
    hs, ws = opts.highpass_sigma, opts.cross_window
    unit = noise * _highpass_noise_gain(hs)
    product = np.sum(_highpass(d_pinhole, hs) * _highpass(d_focused, hs), axis=2)
    agree = _blur(np.clip(product / unit, -opts.energy_clip, opts.energy_clip), ws)
    agree -= _shared_noise_bias(hs, float(pinhole_radius), float(focused_radius))
    negative = agree < 0
    spread2 = _white_agreement_spread2(hs, ws, d_pinhole.shape[2])
    if negative.any():
        spread2 = np.maximum(spread2, _noise_floor(agree * agree, lum, opts.noise_bins, where=negative) / 0.4549)
    return agree > opts.cross_snr * np.sqrt(spread2)


@functools.lru_cache(maxsize=32)
def _shared_noise_bias(highpass_sigma, pinhole_radius, focused_radius):
    """Mean of `_faint_foreground`'s product over noise alone, in its units.

    Both differences subtract a blur of I_B, so both carry its noise, through
    the kernels k_p = disk(pinhole_radius) and k_F = disk(focused_radius):
    per channel the product's mean is sigma_B^2 <h k_p, h k_F> (h the
    high-pass).  With I_B's noise half of ``noise`` (two equally noisy
    sensors) that is <h k_p, h k_F> / (2 gain): about 2 spreads at
    focused_radius 1, nothing at 3 and more.
    """
    impulse = _impulse(int(math.ceil(pinhole_radius + focused_radius + 4 * highpass_sigma)) + 2, np.float32)
    k_pinhole = _disk(impulse, pinhole_radius) if pinhole_radius > 0 else impulse.astype(np.float64)
    k_focused = _disk(impulse, focused_radius)
    shared = np.sum(_highpass(k_pinhole, highpass_sigma) * _highpass(k_focused, highpass_sigma))
    return float(shared / (2.0 * _highpass_noise_gain(highpass_sigma)))


@functools.lru_cache(maxsize=16)
def _white_agreement_spread2(highpass_sigma, window_sigma, channels):
    """Variance of `_faint_foreground`'s windowed product for white noise, in its
    units (I_P - I_B: two sensors' noise, I_F - I_B (x) disk: one sensor's).

    For independent stationary fields a and b the product's autocovariance is
    R_a R_b; both are the high-pass filter's autocorrelation rho times their
    variances, so the window w leaves sum((w * w)(t) rho(t)^2) of it.
    """
    h = _highpass_kernel(highpass_sigma)
    rho = signal.fftconvolve(h, h[::-1, ::-1])  # autocorrelation (FFT: cheap at any window)
    w = _blur(_impulse(int(math.ceil(4 * window_sigma)))[..., 0], window_sigma)
    ww = signal.fftconvolve(w, w[::-1, ::-1])
    c, r = ww.shape[0] // 2, rho.shape[0] // 2
    gain = rho[r, r]  # sum of h^2: `_highpass_noise_gain`
    if r > c:
        rho, r = rho[r - c:r + c + 1, r - c:r + c + 1], c
    overlap = np.sum(ww[c - r:c + r + 1, c - r:c + r + 1] * rho ** 2)
    return float(overlap / (2 * channels * gain * gain))


def _disk_close(mask, radius):
    """Binary closing with `disk_footprint` (radius); outside the image counts as set."""
    footprint = disk_footprint(radius)
    return _erode(_dilate(mask, footprint), footprint) | mask


def _grow(seed, allowed, flat):
    """4-connected components of ``allowed & flat`` that hold a flat seed pixel.

    Growth only continues a seed region's own flat part, so it never jumps
    from a textured seed across its edge into an adjacent flat area.
    """
    region = allowed & flat
    n, labels = cv2.connectedComponents(region.astype(np.uint8), connectivity=4)
    hit = np.zeros(n, bool)
    hit[np.unique(labels[seed & region])] = True
    hit[0] = False
    return hit[labels]


def _like_nearest_seed(image, seed, energy, reach):
    """Pixels within ``reach`` of ``seed`` whose colour (Gaussian sigma 1)
    differs from that of their nearest seed pixel by less than ``energy``
    (squared, summed over channels; per pixel or scalar)."""
    dist, labels = cv2.distanceTransformWithLabels((~seed).astype(np.uint8), cv2.DIST_L2, 5,
                                                   labelType=cv2.DIST_LABEL_PIXEL)
    ys, xs = np.nonzero(seed)
    index = np.zeros(labels.max() + 1, np.int64)
    index[labels[ys, xs]] = np.arange(len(ys))
    smooth = np.stack([_blur(image[..., c], 1.0) for c in range(image.shape[2])], axis=-1)
    nearest = smooth[ys, xs][index[labels]]
    return (_sq(smooth - nearest) < energy) & (dist <= reach)


def _robust_trimap(pinhole, foreground_focused, background_focused, rf, rb, opts):
    r = max(rf, rb)
    P = _channels(pinhole)
    F = _channels(foreground_focused)
    B = _channels(background_focused)
    nch = P.shape[2]
    ws = opts.window_sigma

    # --- cues (see the module docstring) ---
    # Background visible at the pixel: I_P - I_F = (1 - alpha)(B - B (x) g).
    raw_bg = _sq(P - F)
    # Foreground within r_F: I_P - I_B = alpha F - (alpha F) (x) h - (alpha - alpha (x) h) B,
    # and its high-pass part: foreground structure at the pixel rather than
    # the smooth spill of blurred foreground onto the background next to it.
    B_as_pinhole = B
    if opts.pinhole_bg_radius:
        # A real (stopped-down) pinhole blurs the background a little: compare
        # with the background-focused image blurred as much, or every sharp
        # background edge looks like foreground structure.
        B_as_pinhole = _disk(B, opts.pinhole_bg_radius)
    d_fg = P - B_as_pinhole
    raw_fg = _sq(d_fg)
    raw_hf = _sq(_highpass(d_fg, opts.highpass_sigma))
    lum = _blur(_luminance(P), ws)
    floor_energy = 2.0 * nch * opts.min_noise_sigma ** 2
    if opts.noise_sigma is None:
        noise = _noise_floor(np.minimum(_blur(raw_bg, ws), _blur(raw_fg, ws)), lum, opts.noise_bins)
        noise = np.maximum(noise, floor_energy)
    else:
        noise = np.full(lum.shape, max(2.0 * nch * opts.noise_sigma ** 2, floor_energy))

    def cue(raw, gain=1.0):
        # Windowed energy in units of the noise energy.  Each pixel's share is
        # clipped first, so that very strong texture cannot leak its energy
        # into the window of a neighbour across an edge.
        return _blur(np.minimum(raw / (noise * gain), opts.energy_clip), ws)

    b = cue(raw_bg)
    f = cue(raw_fg)
    hf = cue(raw_hf, _highpass_noise_gain(opts.highpass_sigma))

    fg_ish = hf >= opts.absent_snr  # some foreground structure at the pixel
    # Faint foreground that no energy cue sees (single strands of alpha ~ 0.1
    # over a textured background) is seen by two sensors at once: over pure
    # background I_F - I_B (x) disk(r_B) is noise alone, like I_P - I_B, and
    # a strand at the pixel is sharp in both.
    faint_fg = None
    if opts.cross_snr > 0:
        faint_fg = _faint_foreground(d_fg, F - _disk(B, rb), noise, lum, opts, opts.pinhole_bg_radius or 0.0, rb)
    bg_ish = b >= opts.absent_snr  # some background visible at the pixel

    # --- seeds: one cue clearly present, the other clearly absent ---
    fg_seed = (f > opts.fg_snr) & (hf > opts.hf_snr) & ~bg_ish
    if opts.sharp_share > 0:
        # The structure must be sharper in I_P than in I_B: next to a strongly
        # textured foreground over a smooth background, the blurred
        # foreground spills real high frequencies into I_B while I_P stays
        # smooth.  A windowed vote, so that the strong texture next door
        # cannot outweigh the pixel's own neighbourhood.
        sharper = _sq(_highpass(P, opts.sharp_sigma)) > _sq(_highpass(B, opts.sharp_sigma))
        fg_seed &= _blur(sharper.astype(np.float64), opts.sharp_window) > opts.sharp_share
    bg_seed = (b > opts.bg_snr) & ~fg_ish
    if opts.translucency_sigma > 0 and fg_seed.any():
        # A translucent layer (alpha ~ 0.9) shows the background only faintly:
        # average the bg cue over the seeds of a wide window and compare it
        # with the typical seed.
        m = fg_seed.astype(np.float64)
        ts = opts.translucency_sigma
        wide = _blur(b * m, ts) / np.maximum(_blur(m, ts), 1e-12)
        # (Noise-free data: the noise floor is min_noise_sigma and the typical
        # seed has b ~ 0; compare with half a noise unit then.)
        typical = max(float(np.median(b[fg_seed])), 0.5)
        fg_seed &= wide < (1.0 + opts.translucency_excess) * typical

    # Over a wide window, how much more energy I_P - I_B holds than I_P - I_F:
    # faint foreground structure tips it before either cue clears its own
    # threshold (used by region growing and by the segmentation).
    wide_ratio = None
    growing = opts.grow_fg > 0 or opts.grow_bg > 0
    if opts.grow_bg_ratio > 0 and (growing or (opts.segment and opts.segment_ratio_test)):
        rs = opts.grow_ratio_sigma
        wide_ratio = _blur(raw_fg, rs) / np.maximum(_blur(raw_bg, rs), 1e-30)

    # --- regions ---
    # Texture-less pixels join the seeds they connect to through flat I_P.
    if growing:
        sigma_n = np.sqrt(noise / (2.0 * nch))
        grad2 = np.zeros(lum.shape)
        for c in range(nch):
            smooth = _blur(P[..., c], opts.grow_sigma)
            gx = cv2.Sobel(smooth, cv2.CV_64F, 1, 0, ksize=3, borderType=cv2.BORDER_REFLECT_101)
            gy = cv2.Sobel(smooth, cv2.CV_64F, 0, 1, ksize=3, borderType=cv2.BORDER_REFLECT_101)
            grad2 += gx * gx + gy * gy
        grad = np.sqrt(grad2) / sigma_n
        free = ~fg_seed & ~bg_seed
        grown_f = _grow(fg_seed, fg_seed | (free & ~bg_ish), grad < opts.grow_fg)
        # background grows only where no foreground is near either (the
        # plain fg cue absent), so it cannot flood a dark, faintly textured body
        allowed_b = bg_seed | (free & ~fg_ish & (f < opts.absent_snr))
        flat_b = grad < opts.grow_bg
        colour_b = _grow(bg_seed, allowed_b, flat_b)
        grown_b = colour_b
        if opts.grow_bg_ratio > 0:
            # ... nor where, over a wide window, I_P - I_B holds more energy
            # than I_P - I_F.  Over flat background both are noise alone; a
            # dark body's faint structure, below either cue's own threshold,
            # still tips the comparison of the two window means.
            grown_b = _grow(bg_seed, allowed_b & (bg_seed | (wide_ratio < opts.grow_bg_ratio)), flat_b)
        if opts.grow_reach is not None:
            grown_f &= distance_to(fg_seed) <= opts.grow_reach
            within = distance_to(bg_seed) <= opts.grow_reach
            grown_b &= within
            colour_b &= within
        conflict = grown_f & grown_b
        # The background's colour, for the test below: the ratio test withholds
        # a definite label, not the evidence of what colour the background has.
        colour_b = bg_seed | (colour_b & free & ~grown_f)
        fg_seed = fg_seed | (grown_f & free & ~conflict)
        bg_seed = bg_seed | (grown_b & free & ~conflict)
    else:
        colour_b = bg_seed
    # Over a smooth background neither cue sees translucency, but the gaps
    # between strands show that background's colour in I_P: no definite
    # foreground there (the erosion below then clears the strands around them).
    like_bg = np.zeros(fg_seed.shape, bool)
    if opts.bg_colour_snr > 0 and fg_seed.any():
        # (only where the background is smooth: a textured one shows translucency in its own cue)
        smooth_bg = colour_b & (_blur(b, opts.bg_colour_window) < opts.absent_snr)
        if smooth_bg.any():
            like_bg = _like_nearest_seed(P, smooth_bg, noise * opts.bg_colour_snr, opts.bg_colour_reach)
            like_bg &= hf > opts.bg_colour_hf
            fg_seed &= ~like_bg
    if opts.fill_radius >= 1:
        # Close small texture-less gaps, never over contrary evidence.
        fg_seed = _disk_close(fg_seed, opts.fill_radius) & ~bg_ish & ~like_bg
        bg_seed = _disk_close(bg_seed, opts.fill_radius) & ~fg_ish & ~fg_seed

    # Definite foreground: strongly eroded, so thin structures stay unknown.
    fg = fg_seed & (distance_to(~fg_seed) > opts.fg_erosion)
    if opts.smooth_erosion > opts.fg_erosion:
        # Against a smooth background nothing marks where the foreground
        # ends: the windowed cues run on a few pixels past the edge.
        fg &= distance_to(~fg_seed & ~bg_ish) > opts.smooth_erosion
    # Definite background: away from any foreground structure.
    clear = distance_to(fg_ish) > opts.bg_margin  # no foreground structure near
    if faint_fg is not None and faint_fg.any():
        clear &= distance_to(faint_fg) > opts.cross_margin
    bg = bg_seed & clear
    fg = _drop_small(fg, opts.min_region)
    bg = _drop_small(bg, opts.min_region)
    tri = _compose(fg, bg)
    if opts.segment:
        # neither cue present: the data cannot tell the two layers apart here
        silent = (b < opts.absent_snr) & (hf < opts.absent_snr)
        # and where, over a wide window, I_P - I_B holds more energy than
        # I_P - I_F (the ratio test of region growing), faint foreground
        # structure forbids the background label away from the segmented
        # foreground (a dark body the colours cannot tell from the background)
        may_be_bg = None
        if opts.segment_ratio_test and wide_ratio is not None:
            may_be_bg = wide_ratio < opts.grow_bg_ratio
        # (the background label also where no cue sees foreground structure near: the rules of `bg` above)
        no_fg_structure = clear if opts.segment_visible_bg else silent
        tri = _segment_undecided(P, tri, silent, r, opts, may_be_bg, no_fg_structure)
    return tri, r


def _srgb8(image):
    """H x W x 3 uint8 sRGB of a linear H x W x C image (C = 1 is repeated)."""
    from .io import linear_to_srgb8

    if image.shape[2] == 1:
        image = np.repeat(image, 3, axis=2)
    return np.ascontiguousarray(linear_to_srgb8(image))


COLOUR_COMPONENTS = 5  # Gaussians per layer's colour mixture (GrabCut's own number)
COLOUR_SAMPLES = 20000  # at most this many known pixels fit each mixture


def colour_foreground_probability(pinhole, trimap):
    """P(foreground | colour) per pixel of the linear `pinhole` image, from a
    Gaussian mixture of each layer's colours fitted to the trimap's definite
    pixels (`_colour_log_likelihood_ratio`, equal priors); float32 H x W, or
    None when either layer has too few definite pixels to fit.  The solver's
    start where the background has no texture (`pipeline.PullOptions.colour_start`)."""
    tri = np.asarray(trimap)
    fg, bg = tri == FOREGROUND, tri == BACKGROUND
    if min(fg.sum(), bg.sum()) < 10 * COLOUR_COMPONENTS:
        return None
    ratio = _colour_log_likelihood_ratio(_srgb8(np.asarray(pinhole, np.float32)), fg, bg)
    return (1.0 / (1.0 + np.exp(-np.clip(ratio, -50.0, 50.0)))).astype(np.float32)


def _colour_log_likelihood_ratio(image, fg, bg):
    """log p(colour | foreground) - log p(colour | background) per pixel of
    the 8-bit `image`, each layer a Gaussian mixture (diagonal covariances,
    OpenCV's EM) fitted to its definite pixels only; 0 everywhere when either
    layer has too few pixels to fit.

    GrabCut fits its mixtures to every pixel it currently labels, so a large
    undecided region started as probable background teaches the background
    mixture the foreground's colours (a dark coat left undecided becomes
    background); starting each undecided pixel on the side its colour favours
    keeps both mixtures honest."""
    colours = image.reshape(-1, image.shape[-1]).astype(np.float64)
    scores = []
    for layer in (fg.ravel(), bg.ravel()):
        known = np.flatnonzero(layer)
        if known.size < 10 * COLOUR_COMPONENTS:
            return np.zeros(fg.shape)
        samples = colours[known[:: max(1, known.size // COLOUR_SAMPLES)]]
        cv2.setRNGSeed(0)  # EM starts from k-means: seeded, so the trimap is reproducible
        em = cv2.ml.EM_create()
        em.setClustersNumber(COLOUR_COMPONENTS)
        em.setCovarianceMatrixType(cv2.ml.EM_COV_MAT_DIAGONAL)
        em.setTermCriteria((cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 30, 1e-3))
        em.trainEM(samples.astype(np.float32))
        weights = em.getWeights().ravel()
        per_component = []
        for mean, cov, weight in zip(em.getMeans(), em.getCovs(), weights):
            var = np.diag(cov) + 1.0  # at least one 8-bit level of spread
            per_component.append(np.log(max(weight, 1e-12)) - 0.5 * np.sum(np.log(2 * np.pi * var))
                                 - 0.5 * np.sum((colours - mean) ** 2 / var, axis=1))
        per_component = np.array(per_component)
        top = per_component.max(axis=0)
        scores.append(top + np.log(np.exp(per_component - top).sum(axis=0)))
    return (scores[0] - scores[1]).reshape(fg.shape)


def _segment_undecided(P, tri, silent, r, opts, may_be_bg=None, no_fg_structure=None):
    """Label the undecided pixels of `tri` by a two-layer colour segmentation of the pinhole image.

    Where neither cue is present (`silent`: a texture-less background, a
    smooth patch of the foreground) defocus cannot say which layer a pixel
    belongs to (paper Section 8.3), and leaving all of it unknown hands the
    solver regions it cannot constrain.  OpenCV's GrabCut (colour mixtures
    per layer and a contrast-sensitive smoothness term, solved by graph cut)
    is seeded with the evidence: definite background, definite foreground
    (its core, farther than r from anything else, fixed; the rest probable)
    and the unknown pixels as probable foreground where the definite
    foreground's colours explain them better than the definite background's
    (`segment_colour_start`), else as probable background.  Its labels are
    taken on unknown pixels farther than `segment_band` from its boundary:
    the foreground label where both cues are silent, the background label
    also where `no_fg_structure` (no cue sees foreground structure near:
    the background the cues show agrees with it; `segment_visible_bg`);
    pixels the cues found mixed stay unknown, and so do those it calls
    background where `may_be_bg` (None: everywhere) is false farther from its
    foreground than the spill reaches; a segmentation contradicting a
    definite label leaves that pixel unknown, and a known region must hold
    evidence of its own layer (a background region also counts if it reaches
    the frame border), so enclosed islands stay unknown.
    """
    fg = tri == FOREGROUND
    bg = tri == BACKGROUND
    undecided = tri == UNKNOWN
    quiet_bg = silent if no_fg_structure is None else (silent | no_fg_structure)
    if not fg.any() or not (bg | undecided).any() or not (quiet_bg & undecided).any():
        return tri
    mask = np.full(tri.shape, cv2.GC_PR_BGD, np.uint8)
    mask[fg] = cv2.GC_PR_FGD
    mask[fg & (distance_to(~fg) > r)] = cv2.GC_FGD
    mask[bg] = cv2.GC_BGD
    image = _srgb8(P)
    if opts.segment_colour_start:
        mask[undecided & (_colour_log_likelihood_ratio(image, fg, bg) > 0)] = cv2.GC_PR_FGD
    votes = np.zeros(tri.shape, np.int32)
    for seed in range(opts.segment_starts):
        # GrabCut's colour mixtures start from a random k-means: seeded, so
        # the trimap is reproducible; starts that disagree leave the pixel unknown
        cv2.setRNGSeed(seed)
        labels = mask.copy()
        cv2.grabCut(image, labels, None, np.zeros((1, 65)), np.zeros((1, 65)), opts.segment_iterations,
                    cv2.GC_INIT_WITH_MASK)
        votes += (labels == cv2.GC_FGD) | (labels == cv2.GC_PR_FGD)
    seg = votes == opts.segment_starts
    split = (votes > 0) & ~seg
    from_seg = distance_to(seg)
    from_boundary = np.where(seg, distance_to(~seg), from_seg)
    out = np.where(seg, FOREGROUND, BACKGROUND).astype(np.uint8)
    # undecided pixels take its foreground label where both cues are silent, its
    # background label also where only background shows (no foreground structure)
    keep_unknown = ((from_boundary <= opts.segment_band) | split | (undecided & seg & ~silent)
                    | (undecided & ~seg & ~quiet_bg) | (fg & ~seg) | (bg & seg))
    if may_be_bg is not None:
        # (not within reach of the foreground's spill and the test's window: there I_P - I_B is spill)
        far = from_seg > r + opts.segment_band + 2.0 * opts.grow_ratio_sigma
        keep_unknown |= undecided & ~seg & ~may_be_bg & far
    out[keep_unknown] = UNKNOWN
    border = np.zeros(tri.shape, bool)
    border[0, :] = border[-1, :] = border[:, 0] = border[:, -1] = True
    for value, anchor in ((BACKGROUND, bg | border), (FOREGROUND, fg)):
        layer = out == value
        count, labels = cv2.connectedComponents(layer.astype(np.uint8), connectivity=8)
        anchored = np.zeros(count, bool)
        anchored[np.unique(labels[anchor & layer])] = True
        out[layer & ~anchored[labels]] = UNKNOWN
    return out


# ----------------------------------------------------------------------------
# public API


def trimap_from_defocus(pinhole, foreground_focused, background_focused, rf, rb, options=None):
    """Classify every pixel as definite background, definite foreground or unknown.

    Parameters
    ----------
    pinhole, foreground_focused, background_focused : array_like
        The three pixel-aligned sensor images ``I_P``, ``I_F``, ``I_B``:
        H x W x 3 (or H x W) linear radiance in [0, 1].
    rf : float
        Blur radius in pixels of the foreground plane in the
        background-focused image ``I_B``.
    rb : float
        Blur radius in pixels of the background plane in the
        foreground-focused image ``I_F``.
    options : TrimapOptions, optional
        Method and parameters; defaults to ``TrimapOptions()`` (the robust
        method).

    Returns
    -------
    numpy.ndarray
        ``uint8`` H x W trimap: 0 background, 128 unknown, 255 foreground.
        A strip of ``options.border`` pixels along the image border is
        unknown (by default ``max(rf, rb)`` for ``"paper"``, none for
        ``"robust"``).

    Raises
    ------
    ValueError
        For images of different or unusable shapes, negative radii or bad
        options.

    Notes
    -----
    The ``"paper"`` method ignores the pinhole image; it uses the binary disk
    of `disk_footprint` both as the normalised averaging kernel and as the
    structuring element.
    """
    opts = TrimapOptions() if options is None else options
    opts.check()
    _check_images(pinhole, foreground_focused, background_focused)
    rf, rb = _check_radii(rf, rb)
    if opts.method == "paper":
        tri, r = _paper_trimap(foreground_focused, background_focused, rf, rb, opts)
        border = r if opts.border is None else opts.border
    else:
        tri, r = _robust_trimap(pinhole, foreground_focused, background_focused, rf, rb, opts)
        border = 0.0 if opts.border is None else opts.border
    return _border_unknown(tri, border)


def refine_trimap(alpha, options=None, radius=None):
    """Re-derive a trimap from the alpha matte of a first solve.

    Pixels well inside the ``alpha < options.refine_low`` region become
    background, pixels well inside the ``alpha > options.refine_high`` region
    become foreground, and everything within ``options.refine_margin`` pixels
    of a fractional alpha (or of the other class) is unknown.  This is the
    second pass of an iterative trimap, and also the paper's forward
    propagation of a trimap from one video frame to the next (Section 8.3,
    "at least 10 pixels in": pass ``refine_margin=10``).

    Parameters
    ----------
    alpha : array_like
        H x W alpha matte in [0, 1].
    options : TrimapOptions, optional
        Uses ``refine_low``, ``refine_high``, ``refine_margin``,
        ``min_region`` and ``border``.
    radius : float, optional
        The larger PSF radius.  Unless ``options.border`` says otherwise, a
        strip of this width along the image border is unknown (the first
        solve is least reliable there); ``None``: no strip.

    Returns
    -------
    numpy.ndarray
        ``uint8`` H x W trimap (0 / 128 / 255).
    """
    opts = TrimapOptions() if options is None else options
    opts.check()
    alpha = np.asarray(alpha, np.float64)
    if alpha.ndim != 2:
        raise ValueError(f"alpha must be H x W, got shape {alpha.shape}")
    alpha = np.nan_to_num(alpha, nan=0.5)
    low = alpha < opts.refine_low
    high = alpha > opts.refine_high
    margin = opts.refine_margin
    # Distance to the nearest pixel that is not background-ish / foreground-ish.
    bg = distance_to(~low) > margin
    fg = distance_to(~high) > margin
    bg = _drop_small(bg, opts.min_region)
    fg = _drop_small(fg, opts.min_region)
    border = opts.border if opts.border is not None else (radius or 0.0)
    return _border_unknown(_compose(fg, bg), float(border))


def read_trimap(array):
    """Normalise a user trimap to 0 / 128 / 255: the one rule every reader uses.

    Each value is taken as a share of its type's full scale and rounded to 8
    bits: 0 is background, 255 (full scale) is foreground, anything else is
    unknown.  Files are read this way too (`defocusmatte pull --trimap` and
    `defocusmatte-cli solve`, whose reader in cpp/cli/matte_folder.cc rounds
    the same way).

    Parameters
    ----------
    array : array_like
        H x W, or H x W x C (the first channel is used).  Full scale: 255 for
        ``uint8`` and for other integer types (Python's 0 / 128 / 255),
        65535 for ``uint16`` (16-bit files), True for ``bool``, 1.0 for
        floats (a float array whose maximum exceeds 1 is read on the 0..255
        scale).

    Returns
    -------
    numpy.ndarray
        ``uint8`` H x W trimap with values in {0, 128, 255}.

    Raises
    ------
    ValueError
        For arrays that are not 2-D or 3-D, or hold NaN or infinities.
    """
    a = np.asarray(array)
    if a.ndim == 3:
        a = a[..., 0]
    if a.ndim != 2:
        raise ValueError(f"a trimap must be H x W (or H x W x C), got shape {np.shape(array)}")
    if a.dtype == np.bool_:
        levels = a.astype(np.float64) * 255.0
    elif np.issubdtype(a.dtype, np.integer):
        levels = a.astype(np.float64) * (255.0 / 65535.0 if a.dtype == np.uint16 else 1.0)
    elif np.issubdtype(a.dtype, np.floating):
        if not np.all(np.isfinite(a)):
            raise ValueError("trimap holds NaN or infinite values")
        top = 255.0 if a.size and float(a.max()) > 1.0 else 1.0
        levels = a.astype(np.float64) * (255.0 / top)
    else:
        raise ValueError(f"unsupported trimap dtype {a.dtype}")
    levels = np.rint(levels)
    out = np.full(a.shape, UNKNOWN, np.uint8)
    out[levels == 0] = BACKGROUND
    out[levels == 255] = FOREGROUND
    return out


def validate_trimap(trimap, shape=None):
    """Check that a trimap is usable by the solver.

    Parameters
    ----------
    trimap : array_like
        ``uint8`` H x W array with values in {0, 128, 255} (see `read_trimap`).
    shape : tuple of int, optional
        The expected ``(H, W)``.

    Returns
    -------
    numpy.ndarray
        The trimap as a ``uint8`` array (not a copy when already one).

    Raises
    ------
    ValueError
        ``"trimap must be a 2-D array ..."``, ``"trimap has shape ... but the
        images have ..."``, ``"trimap values must be 0, 128 or 255 ..."``,
        ``"trimap has no unknown pixels"`` or ``"trimap has no known
        pixels"``.
    """
    t = np.asarray(trimap)
    if t.ndim != 2:
        raise ValueError(f"trimap must be a 2-D array, got shape {t.shape}")
    if shape is not None and tuple(t.shape) != tuple(shape)[:2]:
        raise ValueError(f"trimap has shape {t.shape} but the images have {tuple(shape)[:2]}")
    if t.dtype != np.uint8:
        if not np.issubdtype(t.dtype, np.number) or not np.all(np.isin(t, (0, 128, 255))):
            raise ValueError("trimap values must be 0, 128 or 255 (use read_trimap for user files)")
        t = t.astype(np.uint8)
    bad = ~np.isin(t, (BACKGROUND, UNKNOWN, FOREGROUND))
    if bad.any():
        raise ValueError(f"trimap values must be 0, 128 or 255 (use read_trimap for user files); "
                         f"found {sorted(np.unique(t[bad]).tolist())[:5]}")
    if t.size == 0:
        raise ValueError("trimap is empty")
    unknown = t == UNKNOWN
    if not unknown.any():
        raise ValueError("trimap has no unknown pixels")
    if unknown.all():
        raise ValueError("trimap has no known pixels")
    return t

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
    Uses the pinhole image as well.  From the filter model (NOTES Section 1),
    ``I_P - I_F = (1 - alpha) (B - B (x) g)`` vanishes wherever the pixel is
    opaque, and ``I_P - I_B`` vanishes wherever no foreground lies within
    ``r_F`` of the pixel.  Locally averaged energies of the two differences,
    measured against the sensor noise, give a background cue and a
    foreground cue that are exactly zero (up to noise) in the pure regions,
    so a pixel is only called known when one cue is clearly present and the
    other clearly absent, confirmed by the gradient-energy ratio of ``I_F``
    and ``I_B``.  Low-texture pixels stay unknown.  The seeds are then
    shrunk conservatively: every transition between foreground-ish and
    background-ish evidence gets an unknown band of about the larger PSF
    radius plus a margin, and definite foreground is eroded strongly so that
    thin structures (strands, fur, twigs) end up unknown.

`refine_trimap` derives a second, tighter trimap from the alpha of a first
solve (the second pass of an iterative trimap, paper Section 8.3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = [
    "BACKGROUND",
    "UNKNOWN",
    "FOREGROUND",
    "TrimapOptions",
    "trimap_from_defocus",
    "refine_trimap",
    "read_trimap",
    "validate_trimap",
]

BACKGROUND = 0
UNKNOWN = 128
FOREGROUND = 255

_LUMA = np.array([0.2126, 0.7152, 0.0722])  # Rec. 709 weights on linear RGB


@dataclass
class TrimapOptions:
    """Options of `trimap_from_defocus` and `refine_trimap`.

    All lengths are in pixels.  ``None`` for a length means "derived from the
    PSF radii" as described on the field.
    """

    method: str = "robust"  # "robust" (default) or "paper" (literal Eqs. 8-12)
    # --- "paper" method (Section 6) ---
    fg_threshold: float = 0.6  # Eq. 8: share of D where |grad I_F| > |grad I_B|
    bg_threshold: float = 0.4  # Eq. 9: share of D where |grad I_F| < |grad I_B|
    bg_texture_gain: float = 1.0  # Eq. 9 tests |grad I_F| < gain |grad I_B|; > 1 lowers the bar for background texture
    # --- "robust" method ---
    noise_sigma: float | None = None  # sensor noise (linear units); None: estimated from the images
    window_sigma: float = 2.0  # Gaussian window of the local energies
    cue_snr: float = 4.0  # a cue is "present" when its energy exceeds cue_snr x the noise energy
    absent_snr: float = 1.5  # a cue is "absent" when its energy stays below absent_snr x the noise energy
    ratio_threshold: float = 2.0  # gradient-energy ratio I_F : I_B (or I_B : I_F) that confirms a seed
    band_margin: float = 3.0  # unknown band = larger PSF radius + band_margin around every transition
    fg_erosion: float | None = None  # extra erosion of definite fg; None: the larger PSF radius
    min_region: int = 64  # known components smaller than this many pixels become unknown
    border: bool = True  # pixels within the larger PSF radius of the image border are unknown
    # --- refine_trimap ---
    refine_low: float = 0.02  # alpha below this is background-ish
    refine_high: float = 0.98  # alpha above this is foreground-ish
    refine_margin: float = 4.0  # known pixels must lie this far inside the alpha < low / > high regions

    def check(self) -> None:
        """Raise ValueError for an unusable combination of options."""
        if self.method not in ("robust", "paper"):
            raise ValueError(f"unknown trimap method {self.method!r} (use 'robust' or 'paper')")
        if not 0.0 <= self.bg_threshold <= 1.0 or not 0.0 <= self.fg_threshold <= 1.0:
            raise ValueError("trimap thresholds must lie in [0, 1]")
        if self.bg_texture_gain <= 0:
            raise ValueError("bg_texture_gain must be positive")
        if self.noise_sigma is not None and self.noise_sigma < 0:
            raise ValueError("noise_sigma must be non-negative")
        if self.window_sigma <= 0:
            raise ValueError("window_sigma must be positive")
        if self.absent_snr <= 0 or self.cue_snr < self.absent_snr:
            raise ValueError("need 0 < absent_snr <= cue_snr")
        if self.ratio_threshold < 1:
            raise ValueError("ratio_threshold must be >= 1")
        for name in ("band_margin", "refine_margin"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be non-negative")
        if self.fg_erosion is not None and self.fg_erosion < 0:
            raise ValueError("fg_erosion must be non-negative")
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


def _distance_to(mask):
    """Euclidean distance of every pixel to the nearest set pixel of ``mask`` (inf if none)."""
    if not mask.any():
        return np.full(mask.shape, np.inf)
    return cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64)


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
        With ``options.border`` the pixels within ``max(rf, rb)`` of the
        image border are unknown.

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
    else:
        tri, r = _robust_trimap(pinhole, foreground_focused, background_focused, rf, rb, opts)
    if opts.border:
        tri = _border_unknown(tri, r)
    return tri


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
        Uses ``refine_low``, ``refine_high``, ``refine_margin``, ``min_region``
        and ``border``.
    radius : float, optional
        The larger PSF radius; with ``options.border`` the pixels within it of
        the image border are unknown.  ``None`` or 0 keeps the border.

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
    bg = _distance_to(~low) > margin
    fg = _distance_to(~high) > margin
    bg = _drop_small(bg, opts.min_region)
    fg = _drop_small(fg, opts.min_region)
    tri = _compose(fg, bg)
    if opts.border and radius:
        tri = _border_unknown(tri, float(radius))
    return tri


def read_trimap(array):
    """Normalise a user trimap to 0 / 128 / 255.

    Parameters
    ----------
    array : array_like
        H x W, or H x W x C (the first channel is used), of any integer or
        float type.  Integer arrays: exactly 0 is background, the type's
        maximum (255 for ``uint8``, 65535 for ``uint16``) is foreground.
        Float arrays: 0 is background, 1 is foreground (a float array whose
        maximum exceeds 1 is read on the 0..255 scale).  Anything else is
        unknown.

    Returns
    -------
    numpy.ndarray
        ``uint8`` H x W trimap with values in {0, 128, 255}.

    Raises
    ------
    ValueError
        For arrays that are not 2-D or 3-D, or hold NaN.
    """
    a = np.asarray(array)
    if a.ndim == 3:
        a = a[..., 0]
    if a.ndim != 2:
        raise ValueError(f"a trimap must be H x W (or H x W x C), got shape {np.shape(array)}")
    if a.dtype == np.bool_:
        top = True
    elif np.issubdtype(a.dtype, np.integer):
        top = np.iinfo(a.dtype).max
    elif np.issubdtype(a.dtype, np.floating):
        if np.isnan(a).any():
            raise ValueError("trimap holds NaN")
        top = 255.0 if a.size and float(a.max()) > 1.0 else 1.0
    else:
        raise ValueError(f"unsupported trimap dtype {a.dtype}")
    out = np.full(a.shape, UNKNOWN, np.uint8)
    out[a == 0] = BACKGROUND
    out[a == top] = FOREGROUND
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


def _drop_small(mask, min_size):
    """Remove 8-connected components with fewer than ``min_size`` pixels."""
    if min_size <= 1 or not mask.any():
        return mask
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    keep = stats[:, cv2.CC_STAT_AREA] >= min_size
    keep[0] = False
    return keep[labels]


def _estimate_noise_energy(e_bg, e_fg):
    """Noise energy of a windowed difference energy, from the pure regions.

    In every opaque pixel ``I_P - I_F`` is noise only and in every pixel with
    no foreground within ``r_F`` ``I_P - I_B`` is; so the pixelwise minimum of
    the two energies is noise-only almost everywhere except at textured
    mixed pixels, and its median is a robust noise floor.
    """
    return float(np.median(np.minimum(e_bg, e_fg)))


def _robust_trimap(pinhole, foreground_focused, background_focused, rf, rb, opts):
    r = max(rf, rb)
    P = _channels(pinhole)
    F = _channels(foreground_focused)
    B = _channels(background_focused)
    nch = P.shape[2]
    ws = opts.window_sigma
    # Background visible at the pixel: (1 - alpha)(B - B (x) g).
    e_bg = cv2.GaussianBlur(np.sum((P - F) ** 2, axis=2), (0, 0), ws, borderType=cv2.BORDER_REFLECT_101)
    # Foreground within r_F of the pixel: alpha F - (alpha F) (x) h - (alpha - alpha (x) h) B.
    e_fg = cv2.GaussianBlur(np.sum((P - B) ** 2, axis=2), (0, 0), ws, borderType=cv2.BORDER_REFLECT_101)
    if opts.noise_sigma is None:
        noise = _estimate_noise_energy(e_bg, e_fg)
    else:
        noise = 2.0 * nch * opts.noise_sigma ** 2
    noise = max(noise, 1e-12)
    bg_present = e_bg > opts.cue_snr * noise
    fg_present = e_fg > opts.cue_snr * noise
    bg_absent = e_bg < opts.absent_snr * noise
    fg_absent = e_fg < opts.absent_snr * noise
    fg_seed = fg_present & bg_absent
    bg_seed = bg_present & fg_absent
    band = r + opts.band_margin
    fg_ish = ~fg_absent
    bg_ish = ~bg_absent
    bg = bg_seed & (_distance_to(fg_ish) > opts.band_margin)
    fg_erosion = r if opts.fg_erosion is None else opts.fg_erosion
    fg = fg_seed & (_distance_to(bg_ish) > band) & (_distance_to(~fg_seed) > fg_erosion)
    fg = _drop_small(fg, opts.min_region)
    bg = _drop_small(bg, opts.min_region)
    return _compose(fg, bg), r

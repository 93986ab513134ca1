"""Post-processing of a pulled matte (paper Section 8.3).

The paper corrects small amounts of noise by

0. (ours, before the paper's steps) clipping the levels of the matte: alpha
   below a black level becomes 0, above a white level 1, linearly between.
   Fitting noise under the bound alpha >= 0 leaves a faint positive alpha
   over the background wherever the trimap left it unknown (and alpha a
   little under 1 inside opaque foreground);
   the clip removes it, as compositors' "clip black / clip white" does.
   The levels (0.05 / 0.95) are chosen on issue 19's tuning scenes only, by
   ``benchmarks/adhoc/post_levels_tuning.py`` (docs/tuning_history.md),
1. modulating the matte towards black within 3 pixels of Omega_B,
2. removing disconnected components -- tiny, bright alpha regions that do
   not touch the region enclosing Omega_F,
3. filling holes well within objects: the region 12 pixels inside the
   ``alpha < 0.1`` isocurve becomes opaque,

and, because defocus is unreliable at the image edge, crops results by the
larger PSF radius.  `post_process` runs these steps in that order; each can
be switched off in `PostOptions`.  Cropping never changes the shape of the
result: with ``PostOptions.crop`` the border strip is overwritten (see
`post_process`), and `crop_box` gives the box for callers that want to cut
it away.

Before them, `pull` and `video` snap alpha to 0 or 1 where the data cannot tell it from the bound
(`bound_gap`, `snap_to_bounds`), and after them ship `shipped_alpha_sigma`: the solve's spread of alpha
with the snap's evidence folded in, about the alpha that ships.

Trimaps follow `defocusmatte.trimap`: ``uint8`` with 0 = background,
255 = foreground, 128 = unknown.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from .model import disk_filter, simulate_sensors
from .trimap import distance_to

__all__ = ["PostOptions", "post_process", "bound_gap", "snap_to_bounds", "snapped", "shipped_alpha_sigma", "crop_box",
           "refit_foreground"]


SIGMA_CAP = 0.5  # the largest alpha_sigma, as the solve's (kAlphaSigmaCap, cpp/solver/confidence.h)


@dataclass
class PostOptions:
    """Switches and parameters of `post_process`.  Lengths are in pixels."""

    clamp_known: bool = True  # alpha = 0 on Omega_B and 1 on Omega_F
    clip: bool = True  # clip the levels: alpha = (alpha - clip_black) / (clip_white - clip_black) in [0, 1]
    clip_black: float = 0.05  # alpha at or below this becomes 0
    clip_white: float = 0.95  # alpha at or above this becomes 1
    bg_ramp: bool = True  # modulate alpha towards 0 near Omega_B
    bg_ramp_width: float = 3.0  # ... by a smoothstep of the distance to Omega_B, reaching 1 at this distance
    remove_specks: bool = True  # remove bright components not touching the region enclosing Omega_F
    speck_level: float = 0.5  # "bright": alpha above this
    speck_max_area: int | None = 400  # only components up to this many pixels are removed; None: any size
    speck_fringe: float = 2.0  # the faint fringe within this distance of a removed speck goes too
    fill_holes: bool = True  # alpha = 1 deep inside objects
    hole_level: float = 0.1  # objects are bounded by the alpha < hole_level isocurve
    hole_depth: float = 12.0  # ... and filled farther than this inside it
    crop: bool = False  # overwrite the border strip of width ceil(radius) (needs radius)
    # `snap_to_bounds` before the rest (pull and video, which hold the solve's F and B): alpha becomes 0 (1)
    # where the data prefer the solved alpha to 0 (1) by less than this, in units of the noise variance; 0: off
    bound_evidence: float = 32.0

    def check(self) -> None:
        """Raise ValueError for unusable values."""
        if not 0.0 <= self.clip_black < self.clip_white <= 1.0:
            raise ValueError("need 0 <= clip_black < clip_white <= 1")
        if not self.bg_ramp_width >= 0:
            raise ValueError("bg_ramp_width must be non-negative")
        if not 0.0 <= self.speck_level < 1.0:
            raise ValueError("speck_level must lie in [0, 1)")
        if self.speck_max_area is not None and self.speck_max_area < 0:
            raise ValueError("speck_max_area must be non-negative or None")
        if not self.speck_fringe >= 0:
            raise ValueError("speck_fringe must be non-negative")
        if not 0.0 < self.hole_level <= 1.0:
            raise ValueError("hole_level must lie in (0, 1]")
        if not self.hole_depth >= 0:
            raise ValueError("hole_depth must be non-negative")
        if not (math.isfinite(self.bound_evidence) and self.bound_evidence >= 0):
            raise ValueError("bound_evidence must be a finite number >= 0")


def crop_box(shape, radius):
    """The part of a frame that is ``ceil(radius)`` pixels away from its border.

    Parameters
    ----------
    shape : tuple of int
        ``(H, W, ...)`` of the frame.
    radius : float
        The larger PSF radius in pixels.

    Returns
    -------
    tuple of int
        ``(y0, y1, x0, x1)`` such that ``image[y0:y1, x0:x1]`` is the
        reliable part; empty (``y0 == y1`` or ``x0 == x1``) when the frame is
        too small.
    """
    h, w = int(shape[0]), int(shape[1])
    m = max(int(math.ceil(float(radius))), 0)
    y0, x0 = min(m, h // 2), min(m, w // 2)
    return y0, max(h - m, y0), x0, max(w - m, x0)


def post_process(alpha, trimap, options=None, radius=None):
    """Clean up a matte as in the paper's Section 8.3.

    Parameters
    ----------
    alpha : array_like
        H x W matte; values are clipped to [0, 1].
    trimap : array_like or None
        H x W ``uint8`` trimap (0 / 128 / 255).  ``None`` means all unknown:
        no ramp, no clamping, and the largest bright component stands in
        for the region enclosing Omega_F.
    options : PostOptions, optional
        Which steps to run; defaults to ``PostOptions()``.
    radius : float, optional
        The larger PSF radius, needed by ``options.crop``.

    Returns
    -------
    numpy.ndarray
        A new ``float32`` H x W matte in [0, 1]; the input is not modified.

    Raises
    ------
    ValueError
        For non-finite alpha, mismatched shapes, bad options, or
        ``options.crop`` without a radius.

    Notes
    -----
    The steps, in order:

    * *clamp_known*: alpha = 0 on Omega_B, 1 on Omega_F.
    * *clip*: alpha = clamp((alpha - clip_black) / (clip_white - clip_black), 0, 1).
    * *bg_ramp*: alpha is multiplied by ``smoothstep(d / bg_ramp_width)``,
      ``d`` the Euclidean distance to the nearest Omega_B pixel (0 on
      Omega_B itself, 1 from ``bg_ramp_width`` on).
    * *remove_specks*: components (8-connected) of ``alpha > speck_level``
      that do not touch the region enclosing Omega_F -- the components of
      ``(alpha > speck_level) | Omega_F`` that hold an Omega_F pixel -- and
      have at most ``speck_max_area`` pixels are set to 0, together with the
      pixels within ``speck_fringe`` of them that belong to no kept bright
      component.  Without Omega_F the largest component is kept.
    * *fill_holes*: alpha = 1 where the distance to the nearest
      ``alpha < hole_level`` pixel exceeds ``hole_depth`` (pixels outside the
      frame do not count as such).
    * *crop*: the strip within ``ceil(radius)`` of the border takes the
      trimap's value where the trimap is known (0 or 1) and, where it is
      unknown, the value of the nearest pixel inside `crop_box`.
    """
    opts = PostOptions() if options is None else options
    opts.check()
    a = np.array(alpha, dtype=np.float32)  # a copy: never touch the input
    if a.ndim != 2:
        raise ValueError(f"alpha must be H x W, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("alpha holds NaN or infinite values")
    np.clip(a, 0.0, 1.0, out=a)
    if trimap is None:
        t = np.full(a.shape, 128, np.uint8)
    else:
        t = np.asarray(trimap)
        if t.shape != a.shape:
            raise ValueError(f"trimap has shape {t.shape} but alpha has {a.shape}")
    omega_b = t == 0
    omega_f = t == 255
    if opts.crop and radius is None:
        raise ValueError("options.crop needs the PSF radius")

    if opts.clamp_known:
        a[omega_b] = 0.0
        a[omega_f] = 1.0
    if opts.clip:
        a = _clip_levels(a, opts.clip_black, opts.clip_white)
    if opts.bg_ramp and omega_b.any():
        a *= _bg_ramp(omega_b, opts.bg_ramp_width)
    if opts.remove_specks:
        a = _remove_specks(a, omega_f, opts)
    if opts.fill_holes:
        a = _fill_holes(a, opts.hole_level, opts.hole_depth)
    if opts.crop:
        a = _crop_border(a, t, radius)
    return a


def bound_gap(alpha, foreground, background, pinhole, focused, trimap, rf, rb, focused_weights=None):
    """Per unknown pixel, how much better the data fit the solved alpha than the bound on its side.

    With C(a) the local cost of the pinhole and foreground-focused rows in units of each sensor's noise
    variance, at the solve's F and B,

        C(a) = sum_c (I_P - a F - (1 - a) B)^2 / s_P^2 + (I_F - a F - (1 - a) B (x) disk(r_B))^2 / s_F^2,

    the gap is C(0) - C(alpha) where alpha < 1/2 and C(1) - C(alpha) where alpha >= 1/2; +inf off the
    unknown region (128).  s_P, s_F: 1.4826 x the median absolute residual of the filter model
    (`simulate_sensors` at alpha, F, B) over the unknown region, at least 1e-4.

    Parameters
    ----------
    alpha : (H, W); foreground, background : (H, W, C), the solve's (straight colour, linear)
    pinhole, focused : (H, W, C) the pinhole and foreground-focused images
    trimap : (H, W) uint8
    rf, rb : the rig's blur radii (px)
    focused_weights : (H, W) in [0, 1], optional
        The solver's pixel weights on the foreground-focused sensor (`pipeline.sensor_pixel_weights`): its
        row of C(a) is scaled by their square (0: the sensor did not see the pixel) and s_F is taken where
        they are > 0.

    Returns
    -------
    (H, W) float64
    """
    a = np.asarray(alpha, np.float32)
    unknown = np.asarray(trimap) == 128
    gap = np.full(a.shape, np.inf)
    if not unknown.any():
        return gap
    F = np.asarray(foreground, np.float64)
    B = np.asarray(background, np.float64)
    I_P, I_F = np.asarray(pinhole, np.float64), np.asarray(focused, np.float64)
    seen = np.ones(a.shape) if focused_weights is None else np.asarray(focused_weights, np.float64)
    model = simulate_sensors(a, np.asarray(foreground, np.float32), np.asarray(background, np.float32), rf, rb)
    spread = (lambda image, m, where: max(1.4826 * float(np.median(np.abs(image - m)[where])), 1e-4) ** 2
              if where.any() else 1.0)
    var_P = spread(I_P, model[0], unknown)
    var_F = spread(I_F, model[1], unknown & (seen > 0))
    B_blurred = np.asarray(disk_filter(np.asarray(background, np.float32), rb), np.float64)

    def cost(level):
        t = level[..., None]
        return (np.sum((I_P - t * F - (1 - t) * B) ** 2, axis=2) / var_P
                + seen ** 2 * np.sum((I_F - t * F - (1 - t) * B_blurred) ** 2, axis=2) / var_F)

    bound = (a >= 0.5).astype(np.float64)
    gap[unknown] = (cost(bound) - cost(a.astype(np.float64)))[unknown]
    return gap


def snap_to_bounds(alpha, foreground, background, pinhole, focused, trimap, rf, rb, evidence, focused_weights=None):
    """The solved alpha, set to 0 (1) over the unknown region where the data cannot tell it from 0 (1).

    As soon as alpha leaves 0, the free F of a pixel can fit that pixel's noise (B likewise below 1), so least
    squares pays for a small step off the bound wherever the background is truly clear (the foreground
    truly opaque).  Alpha becomes the bound on its side (0 below 1/2, else 1) where `bound_gap` is below
    `evidence` (units of the noise variance; 0 returns alpha unchanged).  The arguments are `bound_gap`'s.

    Returns
    -------
    (H, W) float32
    """
    a = np.asarray(alpha, np.float32)
    if evidence <= 0:
        return a.copy()
    gap = bound_gap(alpha, foreground, background, pinhole, focused, trimap, rf, rb, focused_weights)
    return snapped(a, gap, evidence)


def snapped(alpha, gap, evidence):
    """`alpha` (float32 copy) at the bound on its side where `gap` (`bound_gap`) is below `evidence`; no
    pixel moves when `evidence` <= 0."""
    a = np.array(alpha, np.float32)
    if evidence > 0:
        a[gap < evidence] = (a[gap < evidence] >= 0.5).astype(np.float32)
    return a


def shipped_alpha_sigma(solved_alpha, solved_sigma, alpha, gap, evidence):
    """The spread (RMS) of alpha about the shipped `alpha`, the post step's decision included.

    The solve's figure (`SolveResult.alpha_sigma`, s) is the spread of alpha about the solved alpha a;
    the post step then moves alpha to a' (the snap to the bound b on a's side, the clip levels, ...).
    The posterior behind the snap is a point mass at b against the solve's spread: the data's odds of b over a
    are exp(-gap / 2) (`bound_gap`), and the snap's threshold `evidence` is the prior odds exp(evidence / 2)
    that makes the two equal at the threshold, so b's weight is p = 1 / (1 + exp((gap - evidence) / 2))
    (0 when `evidence` <= 0: no snap, no mass at the bound).  The figure is that mixture's RMS about a',
    the spread's mean taken at a:

        sigma' = sqrt(p (b - a')^2 + (1 - p) (s^2 + (a - a')^2)),

    so a pixel the data leave at its bound is as certain as the evidence says, and one the post step moved
    carries the move; capped at SIGMA_CAP as the solve's figure is.  Where s is 0 (known, or alpha not free)
    and a' = a, sigma' is 0.

    Parameters
    ----------
    solved_alpha, solved_sigma, alpha, gap : (H, W) arrays (gap from `bound_gap`, inf where not unknown)
    evidence : float, `PostOptions.bound_evidence`

    Returns
    -------
    (H, W) float32
    """
    from scipy.special import expit

    a = np.asarray(solved_alpha, np.float64)
    s = np.asarray(solved_sigma, np.float64)
    shipped = np.asarray(alpha, np.float64)
    if not (a.shape == s.shape == shipped.shape == np.shape(gap)):
        raise ValueError("the solved alpha, its sigma, the shipped alpha and the gap must have one frame size")
    p = expit(-(np.asarray(gap, np.float64) - evidence) / 2) if evidence > 0 else np.zeros_like(a)
    bound = (a >= 0.5).astype(np.float64)
    variance = p * (bound - shipped) ** 2 + (1 - p) * (s ** 2 + (a - shipped) ** 2)
    return np.minimum(np.sqrt(variance), SIGMA_CAP).astype(np.float32)


def refit_foreground(alpha, solved_alpha, foreground, background, pinhole, pinhole_bg_radius=0.0):
    """The foreground colour that, with the post-processed `alpha`, explains the pinhole image.

    The solver fits F to its own alpha; where post-processing moved alpha
    (clip levels, filled holes, removed specks), F no longer composites back
    to the photograph, and a composite or a refocus shows it.  There F is
    re-solved per pixel from the pinhole's Eq. 5,
    ``I_P = alpha F + (1 - alpha) (B (x) disk(r_p))``, in least squares with
    a slight pull (weight 1e-4) towards the solver's F, so that F stays put
    as alpha goes to 0; clipped to [0, 1].  Pixels whose alpha did not move
    keep the solver's F.

    Parameters
    ----------
    alpha, solved_alpha : (H, W) arrays
        The post-processed alpha and the solver's.
    foreground, background : (H, W, C) arrays
        The solver's straight F and B (linear).
    pinhole : (H, W, C) array
        The pinhole image (linear).
    pinhole_bg_radius : float
        The pinhole's own blur of the background plane (px).

    Returns
    -------
    (H, W, C) float32 array: a new foreground.
    """
    from .model import disk_filter

    a = np.asarray(alpha, np.float32)
    f = np.asarray(foreground, np.float32)
    b = np.asarray(background, np.float32)
    i = np.asarray(pinhole, np.float32)
    if not (a.shape == np.shape(solved_alpha) == f.shape[:2] == b.shape[:2] == i.shape[:2]) or f.shape != b.shape \
            or f.shape != i.shape:
        raise ValueError("alpha, the solved alpha, F, B and the pinhole image must have one frame size")
    moved = np.abs(a - np.asarray(solved_alpha, np.float32)) > 1e-4
    if not moved.any():
        return f.copy()
    blurred = disk_filter(np.ascontiguousarray(b), float(pinhole_bg_radius)) if pinhole_bg_radius >= 0.5 else b
    weight = np.float32(1e-4)
    am = a[..., None]
    refit = np.clip((am * (i - (1.0 - am) * blurred) + weight * f) / (am * am + weight), 0.0, 1.0)
    return np.where(moved[..., None], refit, f).astype(np.float32)


def _clip_levels(a, black, white):
    if black == 0.0 and white == 1.0:
        return a
    return np.clip((a - np.float32(black)) / np.float32(white - black), 0.0, 1.0).astype(np.float32)


def _bg_ramp(omega_b, width):
    if width <= 0:
        return (~omega_b).astype(np.float32)
    x = np.clip(distance_to(omega_b) / np.float32(width), 0.0, 1.0)
    return (x * x * (3.0 - 2.0 * x)).astype(np.float32)


def _remove_specks(a, omega_f, opts):
    bright = a > opts.speck_level
    if not bright.any():
        return a
    n, labels, stats, _ = cv2.connectedComponentsWithStats(bright.astype(np.uint8), connectivity=8)
    keep = np.zeros(n, bool)
    keep[0] = True  # the background label
    if omega_f.any():
        # The region enclosing Omega_F: bright pixels connected to Omega_F
        # (through bright or Omega_F pixels).
        m, region = cv2.connectedComponents((bright | omega_f).astype(np.uint8), connectivity=8)
        anchored = np.zeros(m, bool)
        anchored[np.unique(region[omega_f])] = True
        anchored[0] = False
        keep[np.unique(labels[bright & anchored[region]])] = True
    else:
        keep[1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))] = True
    if opts.speck_max_area is not None:
        keep |= stats[:, cv2.CC_STAT_AREA] > opts.speck_max_area
    drop = ~keep[labels]
    if not drop.any():
        return a
    if opts.speck_fringe > 0:
        kept_bright = bright & ~drop
        drop = (distance_to(drop) <= opts.speck_fringe) & ~kept_bright
    out = a.copy()
    out[drop] = 0.0
    return out


def _fill_holes(a, level, depth):
    low = a < level
    if not low.any():
        return np.ones_like(a)
    deep = distance_to(low) > depth
    out = a.copy()
    out[deep] = 1.0
    return out


def _crop_border(a, t, radius):
    y0, y1, x0, x1 = crop_box(a.shape, radius)
    if (y0, y1, x0, x1) == (0, a.shape[0], 0, a.shape[1]):
        return a
    out = a.copy()
    if y1 > y0 and x1 > x0:
        inner = a[y0:y1, x0:x1]
        out = cv2.copyMakeBorder(inner, y0, a.shape[0] - y1, x0, a.shape[1] - x1, cv2.BORDER_REPLICATE)
    strip = np.ones(a.shape, bool)
    strip[y0:y1, x0:x1] = False
    out[strip & (t == 0)] = 0.0
    out[strip & (t == 255)] = 1.0
    return out

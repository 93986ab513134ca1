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
    clearly present and the other clearly absent.  Background texture finer
    than the pinhole's own blur is in neither ``I_P`` nor ``I_F``, only in
    ``I_B``; over opaque foreground farther than ``r_F`` from its edge
    ``I_B = I_F (x) disk(r_F)``, so where the high-pass part of
    ``I_B - I_F (x) disk(r_F)`` is present and the foreground cue absent the
    pixel is a background seed as well (``fine_background``).  Foreground seeds must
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
    comparison with ``I_P``.  Sensors a registration resampled record each
    sharp edge spread over two pixels and a fraction of a pixel off: each
    is compared with the pinhole sent through the same round trip
    (`trimap_from_defocus`'s ``pinholes``), and its cue allows
    ``registration_px`` of misalignment at that sensor's own edges.
    Faint foreground that no energy cue sees - single strands of alpha ~ 0.1
    over a textured background - shows in two differences at once:
    ``I_F - I_B (x) disk(r_B)`` is, like ``I_P - I_B``, noise alone over
    pure background, and a strand at the pixel is sharp in both.  Where
    their high-pass parts correlate (above ``cross_snr`` times the spread
    that white noise at the energy cues' noise level gives the correlation,
    or its own negative half where that shows more), the pixel is no
    definite background.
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

Then (``mixed_alpha``) definite foreground near a smooth background
becomes unknown where its colour is a mix of that background's and the
foreground body's: over a background with no texture, defocus cannot tell
translucent hair from opaque foreground of the same colour (both give
``I_P = I_F`` and ``I_B = I_P (x) disk(r_F)``), so only colour can.

`refine_trimap` derives a second, tighter trimap from the alpha of a first
solve (the second pass of an iterative trimap, paper Section 8.3).

The package, one module per stage (every name of the one module it was is
importable from here; the package's own callers look a name up in the
module that defines it, so a patch meant for them goes there):
``options`` (`TrimapOptions`), ``labels`` (the labels, `read_trimap`,
`validate_trimap`), ``helpers``, ``paper``, ``cues``, ``regions``,
``robust``, ``segmentation`` (the colour model,
`colour_foreground_probability`, GrabCut), ``refine`` (`refine_trimap`)
and ``defocus`` (`trimap_from_defocus`).
"""
from __future__ import annotations

from .labels import (  # noqa: F401
    BACKGROUND, FOREGROUND, UNKNOWN, _border_unknown, _compose, read_trimap, validate_trimap,
)
from .options import TrimapOptions  # noqa: F401
from .helpers import (  # noqa: F401
    _LUMA, _blur, _channels, _check_images, _check_radii, _dilate, _disk, _erode, _highpass, _highpass_kernel,
    _highpass_noise_gain, _impulse, _luminance, _sobel_magnitude, _sq, disk_footprint, distance_to,
)
from .paper import _paper_trimap  # noqa: F401
from .cues import _faint_foreground, _noise_floor, _shared_noise_bias, _white_agreement_spread2  # noqa: F401
from .regions import _disk_close, _drop_small, _grow, _like_nearest_seed  # noqa: F401
from .robust import _robust_trimap  # noqa: F401
from .segmentation import (  # noqa: F401
    COLOUR_COMPONENTS, COLOUR_SAMPLES, _colour_log_likelihood_ratio, _segment_undecided, _srgb8,
    colour_foreground_probability,
)
from .refine import refine_trimap  # noqa: F401
from .defocus import trimap_from_defocus  # noqa: F401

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


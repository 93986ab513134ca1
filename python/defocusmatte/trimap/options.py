"""TrimapOptions: every stage's options in one dataclass, grouped by stage."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class TrimapOptions:
    """Options of `trimap_from_defocus` and `refine_trimap`.

    Lengths are in pixels.  The robust method's thresholds ("snr") are
    multiples of the noise energy of a difference of two sensor images, so
    they need no retuning for other exposure or noise levels.  The fields
    are grouped by stage, each group under the module of the package that
    uses it.
    """

    # --- every method (defocus.py; border also refine.py) ---
    method: str = "robust"  # "robust" (default) or "paper" (literal Eqs. 8-12)
    border: float | None = None  # border strip forced unknown; None: max(rf, rb) for "paper", 0 for "robust"
    # --- "paper" method (Section 6; paper.py) ---
    fg_threshold: float = 0.6  # Eq. 8: share of D where |grad I_F| > |grad I_B|
    bg_threshold: float = 0.4  # Eq. 9: share of D where |grad I_F| < |grad I_B|
    bg_texture_gain: float = 1.0  # Eq. 9 tests |grad I_F| < gain |grad I_B|; > 1: lower bar for bg texture
    # --- "robust" method: cues and seeds (cues.py, robust.py) ---
    noise_sigma: float | None = None  # per-sensor noise, linear units; None: estimated from the images
    pinhole_bg_radius: float | None = None  # blur (px) of the background in I_P; None: 0, or the solver's in `pull`
    registration_px: float = 0.2  # misalignment (px) a registration leaves: each registered sensor's cue allows
                                  # its own |grad| times it (with `trimap_from_defocus`'s pinholes only)
    demosaiced: bool = False  # the sensors were demosaiced: the fg cues allow for the aliasing left in I_B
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
    fine_background: bool = True  # bg seeds also where hp(I_B - I_F (x) disk(r_F)) is present and the fg cue
                                  # absent: background texture finer than the pinhole's blur
    absent_snr: float = 1.5  # a cue is absent below this
    cross_snr: float = 2.5  # faint fg where hp(I_P - I_B) and hp(I_F - I_B (x) disk(r_B)) correlate above this x their noise; 0: off
    cross_window: float = 2.0  # Gaussian window of that correlation
    translucency_sigma: float = 14.0  # wide window testing fg seeds for faint background (0: off)
    translucency_excess: float = 0.08  # drop fg seeds whose wide mean bg cue exceeds the median by this share
    # --- "robust" method: regions (regions.py, robust.py) ---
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
    # --- "robust" method: erosion and margins (robust.py; min_region also refine.py) ---
    fg_erosion: float = 7.0  # definite fg lies farther than this from any non-seed pixel
    smooth_erosion: float = 11.0  # ... and farther than this from non-seed pixels with no bg cue
    bg_margin: float = 4.0  # definite bg lies farther than this from any fg structure
    min_region: int = 64  # known components smaller than this (pixels) become unknown
    # --- "robust" method: segmentation of the undecided pixels (segmentation.py) ---
    segment: bool = True  # label the pixels the cues leave undecided by a colour segmentation of I_P (GrabCut)
    segment_band: float = 6.0  # ... except within this distance (px) of the segmentation's boundary
    segment_iterations: int = 5  # GrabCut iterations
    segment_runs: int = 3  # GrabCut runs from different random starts; an undecided pixel's label holds where all agree
    segment_ratio_test: bool = True  # no segmented background far from its foreground where grow_bg_ratio's test fails
    segment_visible_bg: bool = True  # take its background label also where no cue sees foreground structure
                                     # near (a definite background's rules, no seed needed), not only where
                                     # both cues are silent
    segment_colour_start: bool = True  # GrabCut starts an undecided pixel as probable foreground where the
                                       # definite foreground's colours explain it better than the background's
    # --- "robust" method: the mixed-colour test of the definite foreground (robust.py) ---
    mixed_alpha: float = 0.95  # definite fg near smooth bg whose colour a mix a f + (1 - a) b (f a colour of the
                               # fg body, b the bg's) with a below this explains best becomes unknown; 0: off
    mixed_scale: float = 15.0  # the bg's local colour b (Gaussian sigma, px); the body lies this far inside the fg
    # --- refine_trimap (refine.py) ---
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
        for name in ("segment_iterations", "segment_runs"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1")
        for name in ("cross_snr", "cross_window"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number")
        for name in ("window_sigma", "energy_clip", "highpass_sigma", "sharp_sigma", "sharp_window", "cross_window",
                     "grow_sigma", "grow_ratio_sigma", "absent_snr", "min_noise_sigma", "mixed_scale"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive")
        for name in ("fg_snr", "hf_snr", "bg_snr"):
            if getattr(self, name) < self.absent_snr:
                raise ValueError(f"{name} must be >= absent_snr")
        for name in ("border", "pinhole_bg_radius", "registration_px", "sharp_share", "translucency_sigma",
                     "translucency_excess", "cross_snr", "fill_radius",
                     "grow_fg", "grow_bg", "grow_reach", "grow_bg_ratio", "bg_colour_snr", "bg_colour_reach",
                     "bg_colour_hf", "bg_colour_window", "fg_erosion", "smooth_erosion", "bg_margin",
                     "refine_margin", "segment_band", "mixed_alpha"):
            value = getattr(self, name)
            if value is not None and not value >= 0:
                raise ValueError(f"{name} must be non-negative")
        if not self.mixed_alpha <= 1.0:
            raise ValueError("mixed_alpha must lie in [0, 1]")
        if not 0.0 <= self.refine_low < self.refine_high <= 1.0:
            raise ValueError("need 0 <= refine_low < refine_high <= 1")

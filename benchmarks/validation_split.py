"""The tuning / validation split of issue 19: choose on some scenes, judge on others.

Benchmark-only.  This module is the ONE place that says which mattes,
backgrounds and capture conditions belong to which split; it was fixed before
anything was tuned on it and reads no result.  Any default of the product may
be chosen on the TUNING split only; the VALIDATION split is what every change
is judged by, and no choice may look at it.

The rule (by provenance, so that nothing already tuned on leaks into validation):

* Mattes (``../shared/data/alphamatting``, 17).  TUNING: the six the project
  has tuned and benchmarked on since the start (:data:`alphamatting.SCENES`:
  GT01, GT03, GT05, GT10, GT14, GT16).  VALIDATION: the eleven added later,
  which no choice has seen (GT06, GT07, GT09, GT12, GT15, GT17, GT18, GT19,
  GT20, GT22, GT23).  A seeded permutation of all seventeen would have put
  already-tuned mattes into validation and made it optimistic.
* Photographs (every photograph bundled with scikit-image that loads without a
  download; graphics such as ``logo`` / ``colorwheel``, text pages and the
  binary / microscope-cell images left out).  TUNING: the five the project's
  earlier tuning and benchmark used (:data:`alphamatting.BACKGROUNDS`:
  chelsea, coffee, hubble_deep_field, immunohistochemistry, rocket).
  VALIDATION: the unseen ones: astronaut, retina, stereo_motorcycle (left
  image) in colour and the grey texture photographs brick, grass, gravel.
* Procedural backgrounds, one of each kind in each split, drawn from
  split-specific seeds (``PROCEDURAL_SEED[split] + kind index``, disjoint
  between the splits): ``sky`` (a smooth zenith-to-horizon sky, day to dusk,
  with faint clouds), ``gradient`` (the repo's ``synth.background_texture(
  kind="smooth")``: a low-frequency field with a gentle ramp), ``night`` (a
  dim scene at about 4 % of the repo's busy texture with a few small bright
  lights), ``wall`` (a large out-of-focus wall: the busy texture blurred by a
  10 px Gaussian at lower contrast), ``fine`` (a regular two-tone weave of
  period 3-6 px at a random angle).
* Scenes.  ``n = max(#mattes, #backgrounds)`` per split (tuning 10,
  validation 11); mattes and backgrounds are each put in a seeded random order
  (``SPLIT_SEED[split]``) and scene i takes matte ``i mod #mattes`` and
  background ``i mod #backgrounds`` of those orders.  So every background is
  used once, and in tuning four mattes appear twice (over other backgrounds).
* Capture conditions, per scene, by Latin hypercube sampling over the split's
  n scenes (each of n equal strata of every range used exactly once, a seeded
  permutation per quantity, a uniform point within the stratum): the
  background blur r_B of the foreground-focused sensor in [3, 13] px (the
  background depth follows from it, Eq. 2, with the thin-lens rig of
  ``synth.camera_for_radius``: 50 mm, f/1.6, 19.8 um pixels, foreground at
  2 m); sensor noise in [0, 2 %] (shot noise at signal 1; read noise a quarter
  of it; the pinhole twice as noisy, ``synth.DegradeOptions``), the lowest
  stratum noise-free; the pinhole's f-number in [8, 16] (so its own blur of the
  background, r_B * 1.6 / N, varies from 0.3 to 2.6 px).
* The noise-on-noise scene (``synth.noise_scene``), one per split, seed
  ``NOISE_SCENE_SEED[split]``, its r_B / noise / f-number drawn uniformly in
  the same ranges from that seed.

All frames are 320 x 240 (:data:`SIZE`), rendered by the repo's thin-lens ray
tracer (``synth.render_thin_lens`` through ``common.render_thin_lens``).

Nothing here needs ``../shared``, scikit-image or pymatting at import time;
:func:`background_image` needs scikit-image for photographs and
:func:`build_scene` needs the data and pymatting.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "SPLITS",
    "TUNING_MATTES",
    "VALIDATION_MATTES",
    "TUNING_PHOTOS",
    "VALIDATION_PHOTOS",
    "PROCEDURAL_KINDS",
    "SIZE",
    "BackgroundSpec",
    "SceneSpec",
    "mattes",
    "backgrounds",
    "scene_specs",
    "noise_scene_spec",
    "background_image",
    "camera_for_rb",
]

SPLITS = ("tuning", "validation")
SIZE = (320, 240)  # (width, height), as the quality benchmark

TUNING_MATTES = ("GT01", "GT03", "GT05", "GT10", "GT14", "GT16")
VALIDATION_MATTES = ("GT06", "GT07", "GT09", "GT12", "GT15", "GT17", "GT18", "GT19", "GT20",
                     "GT22", "GT23")
TUNING_PHOTOS = ("chelsea", "coffee", "hubble_deep_field", "immunohistochemistry", "rocket")
VALIDATION_PHOTOS = ("astronaut", "retina", "stereo_motorcycle", "brick", "grass", "gravel")
PROCEDURAL_KINDS = ("sky", "gradient", "night", "wall", "fine")

#: Seeds of the orders and the Latin hypercube, per split.
SPLIT_SEED = {"tuning": 19_001, "validation": 19_002}
#: Procedural background i of a split gets seed PROCEDURAL_SEED[split] + i.
PROCEDURAL_SEED = {"tuning": 1_900_100, "validation": 1_900_200}
#: Render (aperture samples) and noise seed of scene i: RENDER_SEED[split] + i.
RENDER_SEED = {"tuning": 1_900_300, "validation": 1_900_400}
NOISE_SCENE_SEED = {"tuning": 1_900_500, "validation": 1_900_600}

RB_RANGE = (3.0, 13.0)          # px
NOISE_RANGE = (0.0, 0.02)       # shot noise std at signal 1
PINHOLE_FNUMBER_RANGE = (8.0, 16.0)

# the fixed parts of the rig (synth.camera_for_radius's defaults)
_FOCAL_MM, _PIXEL_UM, _LENS_FNUMBER, _FG_DEPTH_M = 50.0, 19.8, 1.6, 2.0


def _check_split(split):
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")


def mattes(split):
    """The alphamatting names of a split."""
    _check_split(split)
    return TUNING_MATTES if split == "tuning" else VALIDATION_MATTES


@dataclass(frozen=True)
class BackgroundSpec:
    """One background: a bundled photograph (``kind == "photo"``, ``name``) or a
    procedural kind made from ``seed``."""

    kind: str
    name: str
    seed: int | None = None

    @property
    def key(self):
        """What identifies the image: the photo's name, or (kind, seed)."""
        return ("photo", self.name) if self.kind == "photo" else (self.kind, self.seed)

    @property
    def label(self):
        return self.name if self.kind == "photo" else f"{self.kind} #{self.seed}"


def backgrounds(split):
    """The split's backgrounds: its photographs, then one of each procedural kind."""
    _check_split(split)
    photos = TUNING_PHOTOS if split == "tuning" else VALIDATION_PHOTOS
    out = [BackgroundSpec("photo", name) for name in photos]
    out += [BackgroundSpec(kind, kind, PROCEDURAL_SEED[split] + i) for i, kind in enumerate(PROCEDURAL_KINDS)]
    return tuple(out)


def camera_for_rb(rb, pinhole_fnumber):
    """The thin-lens rig (``synth.camera_for_radius``) whose background blur in the
    foreground-focused sensor is ``rb`` px, with the given pinhole f-number."""
    from defocusmatte import synth

    scale_px = _FOCAL_MM * 1e-3 / (2.0 * _PIXEL_UM * 1e-6 * _LENS_FNUMBER)  # K of rb = rf / (1 + rf / K)
    rf = rb / (1.0 - rb / scale_px)
    return synth.camera_for_radius(rf, focal_mm=_FOCAL_MM, pixel_um=_PIXEL_UM, fg_depth_m=_FG_DEPTH_M,
                                   lens_fnumber=_LENS_FNUMBER, pinhole_fnumber=pinhole_fnumber)


@dataclass(frozen=True)
class SceneSpec:
    """One scene of a split: which matte over which background, under which capture."""

    split: str
    index: int
    matte: str              # alphamatting name, or "noise" for the noise-on-noise scene
    background: BackgroundSpec | None
    rb_px: float
    noise: float            # shot noise std at signal 1 (read noise noise / 4, pinhole x2)
    pinhole_fnumber: float
    seed: int               # render and noise seed

    @property
    def label(self):
        return self.matte if self.background is None else f"{self.matte} / {self.background.label}"

    def camera(self):
        return camera_for_rb(self.rb_px, self.pinhole_fnumber)

    def degrade_options(self):
        from defocusmatte import synth

        return synth.DegradeOptions(shot_noise=self.noise, read_noise=self.noise / 4.0)


def _latin_hypercube(rng, count, low, high, zero_lowest=False):
    strata = rng.permutation(count)
    points = rng.random(count)
    values = low + (high - low) * (strata + points) / count
    if zero_lowest:
        values[strata == 0] = low
    return values


def scene_specs(split):
    """The split's scenes (see the module docstring for the rule), in a fixed order."""
    _check_split(split)
    rng = np.random.default_rng(SPLIT_SEED[split])
    names = [mattes(split)[i] for i in rng.permutation(len(mattes(split)))]
    grounds = [backgrounds(split)[i] for i in rng.permutation(len(backgrounds(split)))]
    count = max(len(names), len(grounds))
    rb = _latin_hypercube(rng, count, *RB_RANGE)
    noise = _latin_hypercube(rng, count, *NOISE_RANGE, zero_lowest=True)
    fnumber = _latin_hypercube(rng, count, *PINHOLE_FNUMBER_RANGE)
    return tuple(SceneSpec(split, i, names[i % len(names)], grounds[i % len(grounds)], float(rb[i]),
                           float(noise[i]), float(fnumber[i]), RENDER_SEED[split] + i)
                 for i in range(count))


def noise_scene_spec(split):
    """The split's noise-on-noise scene (``synth.noise_scene``), drawn from its own seed."""
    _check_split(split)
    rng = np.random.default_rng(NOISE_SCENE_SEED[split])
    rb, noise, fnumber = (float(rng.uniform(*r)) for r in (RB_RANGE, NOISE_RANGE, PINHOLE_FNUMBER_RANGE))
    return SceneSpec(split, -1, "noise", None, rb, noise, fnumber, NOISE_SCENE_SEED[split])


# --------------------------------------------------------------------------
# Background images
# --------------------------------------------------------------------------

def _sky(seed, height, width):
    from defocusmatte import synth

    rng = np.random.default_rng(seed)
    dusk = rng.random()  # 0: clear day, 1: dusk
    zenith = np.array([0.04, 0.10, 0.35]) * (1 - dusk) + np.array([0.02, 0.03, 0.12]) * dusk
    horizon = np.array([0.45, 0.60, 0.80]) * (1 - dusk) + np.array([0.80, 0.40, 0.15]) * dusk
    zenith *= rng.uniform(0.8, 1.2)
    t = np.linspace(0.0, 1.0, height)[:, None, None] ** rng.uniform(0.7, 1.5)
    sky = zenith[None, None, :] * (1.0 - t) + horizon[None, None, :] * t
    clouds = synth.background_texture(height, width, seed=seed, kind="smooth")
    sky = sky * (1.0 + 0.08 * (clouds - clouds.mean(axis=(0, 1))) / max(float(clouds.std()), 1e-6))
    return np.broadcast_to(sky, (height, width, 3))


def _night(seed, height, width):
    import cv2
    from defocusmatte import synth

    rng = np.random.default_rng(seed)
    image = rng.uniform(0.02, 0.06) * synth.background_texture(height, width, seed=seed, kind="texture")
    lights = np.zeros((height, width, 3), np.float32)
    for _ in range(int(rng.integers(8, 17))):
        y, x = rng.uniform(0, height), rng.uniform(0, width)
        colour = np.array([1.0, rng.uniform(0.55, 0.95), rng.uniform(0.2, 0.7)]) * rng.uniform(0.4, 1.0)
        cv2.circle(lights, (int(x * 16), int(y * 16)), int(rng.uniform(1.0, 2.5) * 16), colour.tolist(), -1,
                   cv2.LINE_AA, 4)
    return image + lights


def _wall(seed, height, width):
    import cv2
    from defocusmatte import synth

    texture = synth.background_texture(height, width, seed=seed, kind="texture")
    blurred = cv2.GaussianBlur(texture, (0, 0), 10.0, borderType=cv2.BORDER_REFLECT)
    mean = blurred.mean(axis=(0, 1), keepdims=True)
    return mean + 0.6 * (blurred - mean)


def _fine(seed, height, width):
    rng = np.random.default_rng(seed)
    period = rng.uniform(3.0, 6.0)
    angle = rng.uniform(0.0, math.pi / 4)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    u = np.cos(angle) * xx + np.sin(angle) * yy
    v = -np.sin(angle) * xx + np.cos(angle) * yy
    weave = 0.5 + 0.5 * np.sin(2 * math.pi * u / period) * np.sin(2 * math.pi * v / period)
    dark, light = rng.uniform(0.05, 0.3, 3), rng.uniform(0.35, 0.8, 3)
    return dark[None, None, :] * (1.0 - weave[..., None]) + light[None, None, :] * weave[..., None]


def background_image(spec, size=SIZE):
    """The background of ``spec`` as a float32 H x W x 3 linear image in [0, 1].

    Photographs need scikit-image (``alphamatting.photo_background``); the
    procedural kinds need only NumPy, OpenCV and the package.
    """
    width, height = size
    if spec.kind == "photo":
        import alphamatting

        return alphamatting.photo_background(spec.name, size)
    if spec.kind == "gradient":
        from defocusmatte import synth

        image = synth.background_texture(height, width, seed=spec.seed, kind="smooth")
    elif spec.kind == "sky":
        image = _sky(spec.seed, height, width)
    elif spec.kind == "night":
        image = _night(spec.seed, height, width)
    elif spec.kind == "wall":
        image = _wall(spec.seed, height, width)
    elif spec.kind == "fine":
        image = _fine(spec.seed, height, width)
    else:
        raise ValueError(f"unknown background kind {spec.kind!r}")
    return np.clip(np.asarray(image, np.float32), 0.0, 1.0)


def build_scene(spec, size=SIZE):
    """``(synth.Scene, user trimap or None)`` of a spec; mattes need ``../shared``
    and pymatting (``alphamatting.load_scene``)."""
    from defocusmatte import synth

    width, height = size
    if spec.matte == "noise":
        return synth.noise_scene(height, width, seed=spec.seed, background="texture"), None
    import alphamatting

    loaded = alphamatting.load_scene(spec.matte, size)
    scene = synth.Scene(spec.label, loaded.alpha_gt, loaded.foreground, background_image(spec.background, size))
    return scene, loaded.trimap

"""The real scenes of the alpha matting benchmark, ready for defocus renders.

Benchmark-only (needs pymatting and scikit-image).  The data -- the low
resolution training set of Rhemann et al., CVPR 2009: GT01, GT03, GT05, GT10,
GT14, GT16 (:data:`SCENES`, the "quality" section's) and eleven more
(:data:`ALL_SCENES`) -- is research data and not part of the repository; it is read
from ``<repo>/../shared/data/alphamatting`` (:data:`DATA_DIR`) with

* ``GroundTruth/GTnn.png``: the ground-truth alpha (8-bit, channels equal),
* ``Images/GTnn.png``: the photograph (8-bit sRGB),
* ``Trimap1/GTnn.png``: the benchmark's user trimap (0 / 128 / 255).

Where that folder is absent (a fresh clone), :func:`available` is False and
the loaders raise :class:`DataUnavailable`.

Resizing (``fit``):

* ``"crop"`` (default): cut the largest centred window of the target aspect
  ratio out of the frame, then resize it to the target size.  No distortion
  (hair and blur disks stay round); the frame's edges are lost where the
  aspect ratios differ (GT03, a portrait 640 x 800 frame, keeps its middle
  480 rows for a 4:3 target).
* ``"stretch"``: resize the whole frame to the target size, changing its
  aspect ratio.

All resampling is area averaging (``cv2.INTER_AREA``) in linear light.  The
trimap is resampled conservatively: a pixel stays foreground (background)
only if every source pixel under it was, otherwise it becomes unknown, so
the trimap never contradicts the resized ground truth.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

__all__ = [
    "DataUnavailable",
    "Scene",
    "SCENES",
    "ALL_SCENES",
    "BACKGROUNDS",
    "DEFAULT_SIZE",
    "DATA_DIR",
    "available",
    "load_scene",
    "load_scenes",
    "background",
    "photo_background",
    "srgb_to_linear",
]

REPO_ROOT = Path(__file__).resolve().parents[1]
#: Where the data is looked for; tests may point it elsewhere.
DATA_DIR = REPO_ROOT.parent / "shared" / "data" / "alphamatting"
SCENES = ("GT01", "GT03", "GT05", "GT10", "GT14", "GT16")
#: All seventeen mattes of ``../shared/data/alphamatting``: the six above (the
#: benchmark's and tuning's from the start) and eleven added later (see
#: ``validation_split.py`` for which split each belongs to).  :func:`load_scene`
#: reads any of them; the "quality" section keeps to :data:`SCENES`.
ALL_SCENES = ("GT01", "GT03", "GT05", "GT06", "GT07", "GT09", "GT10", "GT12", "GT14", "GT15",
              "GT16", "GT17", "GT18", "GT19", "GT20", "GT22", "GT23")
#: Target size as (width, height).
DEFAULT_SIZE = (320, 240)
#: Textured colour photographs bundled with scikit-image (no download), none
#: showing a person.
BACKGROUNDS = ("coffee", "chelsea", "rocket", "immunohistochemistry", "hubble_deep_field")
_SUBFOLDERS = ("GroundTruth", "Images", "Trimap1")
_FITS = ("crop", "stretch")
#: Area-averaged mask values above this count as "every source pixel was set".
_FULL_COVERAGE = 1.0 - 1e-4


class DataUnavailable(RuntimeError):
    """The alpha matting benchmark data is not where it is expected."""


@dataclass(frozen=True)
class Scene:
    """One benchmark scene at the requested size.

    Attributes
    ----------
    name : str
        ``"GT01"`` ... ``"GT16"``.
    alpha_gt : numpy.ndarray of float32, shape (H, W)
        Ground-truth alpha in [0, 1].
    photo : numpy.ndarray of float32, shape (H, W, 3)
        The photograph, linear RGB in [0, 1].
    trimap : numpy.ndarray of uint8, shape (H, W)
        The user trimap (Trimap1): 0 background, 255 foreground, 128 unknown.
    foreground : numpy.ndarray of float32, shape (H, W, 3)
        Foreground colour layer, linear RGB in [0, 1], estimated from
        ``photo`` and ``alpha_gt`` by pymatting's ``estimate_foreground_ml``
        (in linear light, at the requested size).  Meaningful where
        ``alpha_gt > 0``.
    """

    name: str
    alpha_gt: np.ndarray
    photo: np.ndarray
    trimap: np.ndarray
    foreground: np.ndarray


# --------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------

def srgb_to_linear(encoded):
    """sRGB values in [0, 1] decoded to linear light in float64: `defocusmatte.io.srgb_to_linear`."""
    from defocusmatte.io import srgb_to_linear as decode
    return decode(np.asarray(encoded, dtype=np.float64))


def _data_dir(data_dir):
    return Path(data_dir) if data_dir is not None else DATA_DIR


def _scene_paths(name, data_dir):
    return {folder: data_dir / folder / f"{name}.png" for folder in _SUBFOLDERS}


def available(data_dir=None, names=SCENES):
    """Whether all the named scenes (default: the six of :data:`SCENES`) can be read.

    Parameters
    ----------
    data_dir : path-like, optional
        Defaults to :data:`DATA_DIR`.
    names : sequence of str, default SCENES
        Which scenes to look for (e.g. :data:`ALL_SCENES`).

    Returns
    -------
    bool
    """
    root = _data_dir(data_dir)
    return all(path.is_file() for name in names for path in _scene_paths(name, root).values())


def _read_png(path, flags):
    image = cv2.imread(str(path), flags)
    if image is None:
        raise DataUnavailable(f"cannot read {path}")
    return image


def _crop_window(shape, size):
    """(top, bottom, left, right) of the largest centred window of size's aspect."""
    height, width = shape[:2]
    target_width, target_height = size
    if width * target_height > height * target_width:  # too wide: trim the sides
        kept = round(height * target_width / target_height)
        left = (width - kept) // 2
        return 0, height, left, left + kept
    kept = round(width * target_height / target_width)
    top = (height - kept) // 2
    return top, top + kept, 0, width


def _resample(image, size, fit):
    """Crop (if fit == "crop") and area-resample ``image`` to ``size`` = (W, H)."""
    if size is None:
        return image
    if fit == "crop":
        top, bottom, left, right = _crop_window(image.shape, size)
        image = image[top:bottom, left:right]
    if (image.shape[1], image.shape[0]) == tuple(size):
        return np.ascontiguousarray(image)
    return cv2.resize(np.ascontiguousarray(image), tuple(size), interpolation=cv2.INTER_AREA)


def _resample_trimap(trimap, size, fit):
    """Resample a 0 / 128 / 255 trimap; pixels not fully fg or bg become 128."""
    foreground = _resample((trimap == 255).astype(np.float32), size, fit)
    background = _resample((trimap == 0).astype(np.float32), size, fit)
    result = np.full(foreground.shape, 128, dtype=np.uint8)
    result[foreground > _FULL_COVERAGE] = 255
    result[background > _FULL_COVERAGE] = 0
    return result


def _check_size_and_fit(size, fit):
    if fit not in _FITS:
        raise ValueError(f"fit must be one of {_FITS}, got {fit!r}")
    if size is not None:
        if len(size) != 2 or min(size) < 1:
            raise ValueError(f"size must be (width, height) in pixels, got {size!r}")
        size = (int(size[0]), int(size[1]))
    return size


# --------------------------------------------------------------------------
# Loaders
# --------------------------------------------------------------------------

def load_scene(name, size=DEFAULT_SIZE, *, fit="crop", data_dir=None):
    """Load one benchmark scene at ``size``.

    Parameters
    ----------
    name : str
        One of :data:`ALL_SCENES` (the six of :data:`SCENES` or the eleven added later).
    size : (int, int) or None, default (320, 240)
        Target (width, height); None keeps the native resolution.
    fit : {"crop", "stretch"}, default "crop"
        How the aspect ratio is matched (see the module docstring).
    data_dir : path-like, optional
        Defaults to :data:`DATA_DIR`.

    Returns
    -------
    Scene

    Raises
    ------
    DataUnavailable
        When the data folder or one of the scene's files is missing.
    ValueError
        For an unknown scene name, size or fit.
    """
    if name not in ALL_SCENES:
        raise ValueError(f"unknown scene {name!r}; expected one of {ALL_SCENES}")
    size = _check_size_and_fit(size, fit)
    root = _data_dir(data_dir)
    if not root.is_dir():
        raise DataUnavailable(
            f"alpha matting benchmark data not found at {root} (it is not part of the "
            "repository; put GroundTruth/, Images/ and Trimap1/ there)")
    paths = _scene_paths(name, root)
    missing = [str(path) for path in paths.values() if not path.is_file()]
    if missing:
        raise DataUnavailable(f"missing files of scene {name}: {', '.join(missing)}")

    alpha_8bit = _read_png(paths["GroundTruth"], cv2.IMREAD_GRAYSCALE)
    photo_8bit = _read_png(paths["Images"], cv2.IMREAD_COLOR)
    trimap_native = _read_png(paths["Trimap1"], cv2.IMREAD_GRAYSCALE)
    if not alpha_8bit.shape == photo_8bit.shape[:2] == trimap_native.shape:
        raise DataUnavailable(f"the files of scene {name} differ in size")

    alpha_gt = _resample(alpha_8bit.astype(np.float32) / 255.0, size, fit)
    photo_srgb = cv2.cvtColor(photo_8bit, cv2.COLOR_BGR2RGB).astype(np.float64) / 255.0
    photo = _resample(srgb_to_linear(photo_srgb).astype(np.float32), size, fit)
    trimap = _resample_trimap(trimap_native, size, fit)
    alpha_gt = np.clip(alpha_gt, 0.0, 1.0)
    photo = np.clip(photo, 0.0, 1.0)

    from pymatting import estimate_foreground_ml  # benchmark dependency

    foreground = estimate_foreground_ml(photo.astype(np.float64), alpha_gt.astype(np.float64))
    foreground = np.clip(foreground, 0.0, 1.0).astype(np.float32)
    return Scene(name=name, alpha_gt=alpha_gt, photo=photo, trimap=trimap, foreground=foreground)


def load_scenes(names=SCENES, size=DEFAULT_SIZE, *, fit="crop", data_dir=None):
    """Load several scenes; arguments as for :func:`load_scene`.

    Returns
    -------
    dict of str to Scene
        In the order of ``names``.
    """
    return {name: load_scene(name, size, fit=fit, data_dir=data_dir) for name in names}


def background(name="coffee", size=DEFAULT_SIZE):
    """A textured background photograph from scikit-image's bundled images.

    Parameters
    ----------
    name : str, default "coffee"
        One of :data:`BACKGROUNDS` (``skimage.data`` function names).
    size : (int, int) or None, default (320, 240)
        Target (width, height), reached by centre-cropping to its aspect
        ratio and area resampling; None keeps the native size.

    Returns
    -------
    numpy.ndarray of float32, shape (H, W, 3)
        Linear RGB in [0, 1] (decoded from 8-bit sRGB).
    """
    if name not in BACKGROUNDS:
        raise ValueError(f"unknown background {name!r}; expected one of {BACKGROUNDS}")
    return photo_background(name, size)


def photo_background(name, size=DEFAULT_SIZE):
    """Any photograph bundled with scikit-image (no download) as a background.

    Parameters
    ----------
    name : str
        A ``skimage.data`` function name: a colour image (its first three
        channels), a grey one (repeated into three channels) or a stereo pair
        such as ``"stereo_motorcycle"`` (its left image).
    size : (int, int) or None, default (320, 240)
        As for :func:`background`.

    Returns
    -------
    numpy.ndarray of float32, shape (H, W, 3)
        Linear RGB in [0, 1] (decoded from 8-bit sRGB).
    """
    size = _check_size_and_fit(size, "crop")
    import skimage.data  # benchmark dependency

    loader = getattr(skimage.data, name, None)
    if not callable(loader):
        raise ValueError(f"skimage.data has no image {name!r}")
    image = loader()
    if isinstance(image, tuple):  # a stereo pair (left, right, disparity)
        image = image[0]
    image = np.asarray(image)
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    photo_8bit = image[:, :, :3]
    linear = srgb_to_linear(photo_8bit.astype(np.float64) / 255.0).astype(np.float32)
    return np.clip(_resample(linear, size, "crop"), 0.0, 1.0)

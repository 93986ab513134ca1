"""A scene from the user's own photograph, matte and background."""
from __future__ import annotations

import cv2
import numpy as np

from .scene import Scene, _checked_image

__all__ = ["photo_scene"]


def _estimate_foreground_ml():
    try:
        from pymatting import estimate_foreground_ml
    except ImportError:
        return None
    return estimate_foreground_ml


def photo_scene(alpha, photo, background, *, name="photo", foreground="auto"):
    """A scene from the user's own matte and photograph over any background.

    Parameters
    ----------
    alpha : array_like, float, H×W (or H×W×1)
        The matte, in [0, 1].
    photo : array_like, float, H×W×3
        The photograph the matte belongs to, linear radiance in [0, 1].
    background : array_like, float, h×w×3 or h×w
        Any background image (linear, [0, 1]); resized to H×W if its size
        differs; a grey image is repeated into three channels.
    name : str
        The scene's name.
    foreground : {"auto", "photo", "ml"}
        How the foreground colour is estimated.  ``"photo"``: the photograph
        itself (right where alpha is 1, tinted by the photo's own background in
        mixed pixels).  ``"ml"``: pymatting's ``estimate_foreground_ml`` (needs
        pymatting).  ``"auto"``: ``"ml"`` if pymatting is importable, else ``"photo"``.

    Returns
    -------
    Scene

    Raises
    ------
    ValueError
        If shapes or values do not fit, or ``foreground`` is unknown.
    ImportError
        If ``foreground="ml"`` and pymatting is not installed.
    """
    alpha = _checked_image(alpha, "alpha", channels=None)
    photo = _checked_image(photo, "photo", channels=3)
    if photo.shape[:2] != alpha.shape:
        raise ValueError(f"photo {photo.shape} and alpha {alpha.shape} must have the same height and width")
    background = np.asarray(background)
    if background.ndim == 2:
        background = np.repeat(background[..., None], 3, axis=2)
    background = _checked_image(background, "background", channels=3)
    height, width = alpha.shape
    if background.shape[:2] != (height, width):
        shrinking = background.shape[0] > height and background.shape[1] > width
        background = cv2.resize(background, (width, height),
                                interpolation=cv2.INTER_AREA if shrinking else cv2.INTER_LINEAR)
    if foreground not in ("auto", "photo", "ml"):
        raise ValueError(f"foreground must be 'auto', 'photo' or 'ml', got {foreground!r}")
    estimator = _estimate_foreground_ml() if foreground in ("auto", "ml") else None
    if foreground == "ml" and estimator is None:
        raise ImportError("foreground='ml' needs pymatting (pip install pymatting)")
    if estimator is not None:
        colour = np.asarray(estimator(photo.astype(np.float64), alpha.astype(np.float64)))
    else:
        colour = photo
    return Scene(name, alpha, np.clip(colour, 0.0, 1.0).astype(np.float32),
                 np.clip(background, 0.0, 1.0), None)

"""The Scene record and the checks every scene builder shares."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

__all__ = ["Scene", "SCENE_NAMES", "BACKGROUND_KINDS"]


SCENE_NAMES = ("hair", "noise", "square")


BACKGROUND_KINDS = ("texture", "smooth")


_RANGE_TOLERANCE = 1e-4


@dataclass
class Scene:
    """A two-plane scene: a foreground layer with coverage over a background plane.

    Attributes
    ----------
    name : str
        What the scene is (``"hair"``, ``"noise"``, ``"square"``, ``"photo"``, ...).
    alpha : ndarray, float32, H×W
        Foreground coverage in [0, 1].
    foreground : ndarray, float32, H×W×3
        Straight (not premultiplied) foreground colour, linear radiance in [0, 1].
        Defined everywhere, also where ``alpha == 0``.
    background : ndarray, float32, H×W×3
        Background colour, linear radiance in [0, 1].
    seed : int or None
        The seed the scene was made from (``None`` for user data).
    """

    name: str
    alpha: np.ndarray
    foreground: np.ndarray
    background: np.ndarray
    seed: Optional[int] = None

    def __post_init__(self):
        self.alpha = _checked_image(self.alpha, "alpha", channels=None)
        self.foreground = _checked_image(self.foreground, "foreground", channels=3)
        self.background = _checked_image(self.background, "background", channels=3)
        if self.foreground.shape[:2] != self.alpha.shape or self.background.shape[:2] != self.alpha.shape:
            raise ValueError(
                f"alpha {self.alpha.shape}, foreground {self.foreground.shape} and background "
                f"{self.background.shape} must share height and width"
            )

    @property
    def shape(self) -> Tuple[int, int]:
        """``(height, width)`` of the scene."""
        return self.alpha.shape


def _checked_image(array, what, channels):
    """Validate one scene plane and return it as C-contiguous float32 clipped to [0, 1]."""
    array = np.asarray(array)
    if not np.issubdtype(array.dtype, np.floating):
        raise TypeError(f"{what} must be a floating-point array (linear values in [0, 1]), got {array.dtype}")
    if channels is None:
        if array.ndim == 3 and array.shape[2] == 1:
            array = array[..., 0]
        if array.ndim != 2:
            raise ValueError(f"{what} must be H×W, got shape {array.shape}")
    elif array.ndim != 3 or array.shape[2] != channels:
        raise ValueError(f"{what} must be H×W×{channels}, got shape {array.shape}")
    if array.shape[0] < 1 or array.shape[1] < 1:
        raise ValueError(f"{what} is empty: shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{what} contains NaN or infinite values")
    low, high = float(array.min()), float(array.max())
    if low < -_RANGE_TOLERANCE or high > 1.0 + _RANGE_TOLERANCE:
        raise ValueError(f"{what} must lie in [0, 1] (linear radiance), got [{low:.4g}, {high:.4g}]")
    return np.ascontiguousarray(np.clip(array, 0.0, 1.0), dtype=np.float32)


def _check_size(height, width):
    for what, value in (("height", height), ("width", width)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{what} must be a positive integer, got {value!r}")
    return int(height), int(width)


def _check_background_kind(kind):
    if kind not in BACKGROUND_KINDS:
        raise ValueError(f"background must be one of {BACKGROUND_KINDS}, got {kind!r}")


def _rngs(seed, count):
    """``count`` independent generators derived from one seed (one per purpose)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(count)]

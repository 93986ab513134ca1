"""The matte folder of ``defocusmatte pull`` (NOTES §4), written atomically.

alpha.png (16-bit grey), foreground.png and background.png (16-bit, straight,
linear), trimap.png (8-bit 0/128/255), rgba.png (16-bit), preview.png (8-bit
sRGB montage), report.json.  Everything is written into a temporary folder
next to the destination and renamed into place, so a failure leaves nothing
half-written.
"""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

import cv2
import numpy as np

from . import io
from .io import _srgb_to_linear

__all__ = ["write_matte_folder", "read_matte_folder", "composite_over", "preview_montage",
           "checkerboard", "atomic_folder"]


def checkerboard(height, width, cell=16):
    """A grey checkerboard (H, W, 3) for showing transparency."""
    yy, xx = np.mgrid[:height, :width]
    board = ((yy // cell + xx // cell) % 2).astype(np.float32)
    return np.repeat((0.25 + 0.5 * board)[..., None], 3, axis=2)


def new_background(height, width):
    """A smooth procedural background (H, W, 3) for the preview composite."""
    yy, xx = np.mgrid[:height, :width].astype(np.float32)
    r = 0.15 + 0.6 * xx / max(width - 1, 1)
    g = 0.3 + 0.3 * np.sin(yy / max(height, 1) * np.pi)
    b = 0.7 - 0.5 * yy / max(height - 1, 1)
    return np.stack([r, g, b], axis=-1).astype(np.float32)


def composite_over(alpha, foreground, background):
    """alpha F + (1 - alpha) B with straight F, all linear."""
    a = np.asarray(alpha, np.float32)[..., None]
    return (a * foreground + (1.0 - a) * background).astype(np.float32)


def preview_montage(pinhole, trimap, alpha, foreground):
    """pinhole | trimap | alpha | F over a checkerboard | F over a new background."""
    h, w = alpha.shape
    grey = lambda x: np.repeat(np.asarray(x, np.float32)[..., None], 3, axis=2)  # noqa: E731
    # trimap and alpha are display values: store them linear so that they read as drawn
    panels = [pinhole, _srgb_to_linear(grey(trimap / 255.0)), _srgb_to_linear(grey(alpha)),
              composite_over(alpha, foreground, checkerboard(h, w)),
              composite_over(alpha, foreground, new_background(h, w))]
    gap = np.ones((h, 4, 3), np.float32)
    row = []
    for k, p in enumerate(panels):
        row.append(np.clip(p, 0, 1))
        if k < len(panels) - 1:
            row.append(gap)
    return np.concatenate(row, axis=1)


class atomic_folder:
    """Context manager: yields a temporary folder next to `dest`; on success
    it replaces `dest`, on error it is removed and `dest` is untouched."""

    def __init__(self, dest):
        self.dest = Path(dest)

    def __enter__(self):
        parent = self.dest.resolve().parent
        if not parent.is_dir():
            raise ValueError(f"output folder's parent does not exist: {parent}")
        if self.dest.exists() and not self.dest.is_dir():
            raise ValueError(f"output path exists and is not a folder: {self.dest}")
        self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.dest.name}.tmp-", dir=parent))
        return self.tmp

    def __exit__(self, kind, value, tb):
        if kind is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            return False
        old = None
        if self.dest.exists():
            old = self.dest.with_name(f".{self.dest.name}.old-{os.getpid()}")
            os.replace(self.dest, old)
        os.replace(self.tmp, self.dest)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return False


def write_matte_folder(dest, result, pinhole, *, extra_report=None):
    """Write a PullResult (or anything with alpha/foreground/background/trimap
    and report()) into `dest` atomically."""
    report = result.report()
    if extra_report:
        report.update(extra_report)
    with atomic_folder(dest) as tmp:
        io.write_image(tmp / "alpha.png", result.alpha, bits=16)
        io.write_image(tmp / "foreground.png", result.foreground, bits=16)
        io.write_image(tmp / "background.png", result.background, bits=16)
        cv2.imwrite(str(tmp / "trimap.png"), np.asarray(result.trimap, np.uint8))
        rgba = np.concatenate([result.foreground, result.alpha[..., None]], axis=2)
        io.write_image(tmp / "rgba.png", rgba, bits=16)
        io.write_image(tmp / "preview.png",
                       preview_montage(pinhole, result.trimap, result.alpha, result.foreground), bits=8)
        (tmp / "report.json").write_text(json.dumps(report, indent=2, default=float) + "\n")
    return Path(dest)


def read_matte_folder(folder):
    """(alpha, foreground) of a matte folder written by `write_matte_folder`."""
    folder = Path(folder)
    for name in ("alpha.png", "foreground.png"):
        if not (folder / name).is_file():
            raise ValueError(f"{folder} is not a matte folder (no {name})")
    alpha = io.read_grey(folder / "alpha.png", encoding="linear")
    foreground = io.read_rgb(folder / "foreground.png", encoding="linear")
    return alpha, foreground

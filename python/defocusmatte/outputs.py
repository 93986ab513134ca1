"""The matte folder of ``defocusmatte pull`` (NOTES §4), written atomically.

alpha.png (16-bit grey), foreground.png and background.png (16-bit, straight,
linear), trimap.png (8-bit 0/128/255), rgba.png (16-bit), preview.png (8-bit
sRGB montage), alpha_sigma.png (16-bit grey, linear: the standard deviation
of alpha, 65535 = 1.0, 0 in the known regions), report.json.  Everything is written into a staging folder
next to the destination and moved into place whole, so a failure leaves nothing
half-written, and nothing the tool did not write is ever removed
(cpp/io/output_folder.h has the rules).
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from . import _core, io

__all__ = ["write_matte_folder", "write_matte_images", "read_matte_folder", "composite_over",
           "new_background", "atomic_folder", "check_output_folder", "check_output_file",
           "open_folder_in_place", "MATTE_FILES", "write_json_atomic", "json_default"]


def new_background(height, width):
    """A smooth procedural background (H, W, 3) for the video preview's composite (as preview.png's)."""
    yy, xx = np.mgrid[:height, :width].astype(np.float32)
    r = 0.15 + 0.6 * xx / max(width - 1, 1)
    g = 0.3 + 0.3 * np.sin(yy / max(height, 1) * np.pi)
    b = 0.7 - 0.5 * yy / max(height - 1, 1)
    return np.stack([r, g, b], axis=-1).astype(np.float32)


def composite_over(alpha, foreground, background):
    """alpha F + (1 - alpha) B with straight F, all linear."""
    a = np.asarray(alpha, np.float32)[..., None]
    return (a * foreground + (1.0 - a) * background).astype(np.float32)


MATTE_FILES = tuple(_core.MATTE_FILES)  # io/matte_images.h: the C++ writer's own list


def _fs(path):
    """A path as bytes for the core: any name the OS accepts (os.fsencode)."""
    return os.fsencode(os.fspath(path))


def check_output_folder(dest, *, kind="matte", owned=MATTE_FILES, inputs=(), overwrite=False, resume=False):
    """'absent', 'empty' or 'previous' (a previous output of this tool that
    `overwrite` or `resume` lets us replace); ValueError with a one-line reason
    when `dest` may not receive the output: a file, a folder holding files the
    tool did not write, the working folder, a folder holding one of `inputs`,
    a missing or read-only parent.  Call it before the work (cpp/io/output_folder.h)."""
    return _core.check_output_folder(_fs(dest), kind, list(owned), [_fs(p) for p in inputs if p is not None],
                                     bool(overwrite), bool(resume))


def check_output_file(dest, *, inputs=(), overwrite=False):
    """ValueError unless a single-file output may be written at `dest` (an
    existing file only with `overwrite`, never one of `inputs` or a folder)."""
    _core.check_output_file(_fs(dest), [_fs(p) for p in inputs if p is not None], bool(overwrite))


def open_folder_in_place(dest, *, kind, owned, inputs=(), resume=False):
    """Create `dest` (or take an empty folder, or with `resume` a previous
    output of the same kind) for files written one by one; its manifest is
    written first.  Returns the absolute Path."""
    path = _core.open_output_folder(_fs(dest), kind, list(owned), [_fs(p) for p in inputs if p is not None],
                                    bool(resume))
    return Path(os.fsdecode(path))


class atomic_folder:
    """Context manager: yields a staging folder beside `dest`; on success it
    takes `dest`'s place whole, on error it is removed and `dest` is untouched.
    `dest` is checked on entry (`check_output_folder`); a previous output of
    this tool is replaced only with `overwrite`, anything else never."""

    def __init__(self, dest, *, kind="matte", owned=MATTE_FILES, inputs=(), overwrite=False):
        self.dest = Path(dest)
        self._args = (_fs(dest), kind, list(owned), [_fs(p) for p in inputs if p is not None], bool(overwrite))

    def __enter__(self):
        self._staged = _core.StagedOutputFolder(*self._args)
        return Path(os.fsdecode(self._staged.path))

    def __exit__(self, kind, value, tb):
        if kind is None:
            self._staged.commit()
        self._staged.discard()
        return False


def write_matte_folder(dest, result, pinhole, *, extra_report=None, inputs=(), overwrite=False):
    """Write a PullResult (or anything with alpha/foreground/background/trimap
    and report()) into `dest` atomically (`atomic_folder`)."""
    report = result.report()
    if extra_report:
        report.update(extra_report)
    with atomic_folder(dest, inputs=inputs, overwrite=overwrite) as tmp:
        write_matte_images(tmp, result.alpha, result.foreground, result.background, result.alpha_sigma, pinhole,
                           result.trimap)
        (tmp / "report.json").write_text(report_json(report))
    return Path(dest)


def write_matte_images(folder, alpha, foreground, background, alpha_sigma, pinhole, trimap, layers="png"):
    """A matte folder's images (MATTE_FILES less report.json) into the existing
    folder `folder`, by the one writer `defocusmatte-cli solve` uses too
    (cpp/io/matte_images.h); pull's matte folders and video's frames are
    written by it.  With `pinhole` None there is no preview.png; with `layers`
    "exr" alpha, foreground, background and rgba are 32-bit float .exr files."""
    _core.write_matte_images(_fs(folder), np.asarray(alpha, np.float32), np.asarray(foreground, np.float32),
                             np.asarray(background, np.float32), np.asarray(alpha_sigma, np.float32),
                             None if pinhole is None else np.asarray(pinhole, np.float32),
                             np.asarray(trimap).astype(np.uint8), layers)


def read_matte_folder(folder):
    """(alpha, foreground) of a matte folder written by `write_matte_folder`."""
    folder = Path(folder)
    for name in ("alpha.png", "foreground.png"):
        if not (folder / name).is_file():
            raise ValueError(f"{folder} is not a matte folder (no {name})")
    alpha = io.read_grey(folder / "alpha.png", encoding="linear")
    foreground = io.read_rgb(folder / "foreground.png", encoding="linear")
    return alpha, foreground


def json_default(value):
    """json.dumps's `default`: NumPy numbers and arrays as plain values, paths as text."""
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    return str(value)


def report_json(report):
    """The text of a report.json (pull's matte folder, a video frame's and a
    run's): indented JSON, NumPy values and paths as plain values
    (`json_default`), a final newline."""
    return json.dumps(report, indent=2, default=json_default) + "\n"


def write_json_atomic(path, data):
    """`data` as indented JSON at `path`, atomically (a temporary file beside it, then a rename)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.tmp-", dir=path.parent)
    try:
        os.fchmod(fd, _core.default_file_mode())  # mkstemp makes it 0600
        with os.fdopen(fd, "w") as f:
            f.write(report_json(data))
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise



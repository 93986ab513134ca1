"""Writing and reading synthetic scenes as folders of 16-bit linear PNGs plus camera.json.

Layout of a scene folder::

    pinhole.png  foreground.png  background.png      the three sensor images
    alpha_gt.png foreground_gt.png background_gt.png the ground truth
    camera.json                                      CAMERA.json keys (NOTES §4) + rf_px, rb_px, scene, seed

PNGs are 16-bit and hold linear values (the project's default for 16-bit files).
A folder is written into a temporary sibling and renamed into place, so it is
never seen half-written.  All file access goes through :func:`_write_png16` and
:func:`_read_png16`.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Tuple

import cv2
import numpy as np

from .scenes import Scene
from .thinlens import CAMERA_JSON_KEYS, Camera

__all__ = ["SENSOR_FILES", "GROUND_TRUTH_FILES", "CAMERA_FILE", "SceneRecord", "write_scene", "read_scene"]

SENSOR_FILES = ("pinhole.png", "foreground.png", "background.png")
GROUND_TRUTH_FILES = ("alpha_gt.png", "foreground_gt.png", "background_gt.png")
CAMERA_FILE = "camera.json"
_WRITTEN_FILES = frozenset(SENSOR_FILES + GROUND_TRUTH_FILES + (CAMERA_FILE,))
_PNG16_MAX = 65535


def _write_png16(path, array):
    """Write a linear [0, 1] H×W or H×W×3 (RGB) array as a 16-bit PNG; values are clipped."""
    array = np.asarray(array, np.float64)
    if not (array.ndim == 2 or (array.ndim == 3 and array.shape[2] == 3)):
        raise ValueError(f"can only write H×W or H×W×3 images, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"refusing to write NaN or infinite values to {path}")
    quantised = np.round(np.clip(array, 0.0, 1.0) * _PNG16_MAX).astype(np.uint16)
    if quantised.ndim == 3:
        quantised = np.ascontiguousarray(quantised[..., ::-1])  # OpenCV stores BGR
    if not cv2.imwrite(str(path), quantised):
        raise OSError(f"could not write {path}")


def _read_png16(path):
    """Read a 16-bit PNG as float32 in [0, 1]: H×W for grey, H×W×3 (RGB) for colour."""
    data = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if data is None:
        raise OSError(f"could not read {path}")
    if data.dtype != np.uint16:
        raise ValueError(f"{path} is not a 16-bit image ({data.dtype})")
    if data.ndim == 3:
        if data.shape[2] != 3:
            raise ValueError(f"{path} has {data.shape[2]} channels; expected 1 or 3")
        data = data[..., ::-1]
    return np.ascontiguousarray(data, np.float32) / np.float32(_PNG16_MAX)


@dataclass
class SceneRecord:
    """A scene folder read back: sensor images, ground truth, camera and all of camera.json."""

    sensors: Tuple[np.ndarray, np.ndarray, np.ndarray]
    scene: Scene
    camera: Camera
    metadata: dict


def _json_number(value, what):
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return value


def _replaceable(directory, overwrite):
    """Whether an existing output directory may be replaced."""
    if not directory.is_dir():
        raise FileExistsError(f"{directory} exists and is not a directory")
    entries = set(os.listdir(directory))
    return overwrite or entries <= _WRITTEN_FILES


def write_scene(out_dir, sensors, scene, camera, *, radii=None, metadata=None, overwrite=False):
    """Write a scene folder atomically.

    Parameters
    ----------
    out_dir : str or Path
        Folder to create.  An existing folder is replaced only if it is empty,
        holds nothing but the files this function writes, or ``overwrite`` is true.
    sensors : sequence of three ndarray, H×W×3
        ``(pinhole, foreground_focused, background_focused)``, linear [0, 1].
    scene : Scene
        The ground truth.
    camera : Camera
        Written as camera.json's CAMERA.json keys.
    radii : (float, float), optional
        ``(rf_px, rb_px)`` the images were made with, if not ``camera.radii()``
        (e.g. the filter renderer with independent radii).
    metadata : dict, optional
        Extra JSON-serialisable keys for camera.json (may not replace the camera's keys).
    overwrite : bool
        Replace an existing folder whatever it holds.

    Returns
    -------
    Path
        The written folder.

    Raises
    ------
    FileExistsError
        If ``out_dir`` exists and may not be replaced.
    ValueError
        If the images do not fit the scene.
    """
    out_dir = Path(out_dir).absolute()
    images = [np.asarray(image) for image in sensors]
    height, width = scene.shape
    if len(images) != 3 or any(image.shape != (height, width, 3) for image in images):
        raise ValueError(f"need three {height}×{width}×3 sensor images, got {[i.shape for i in images]}")
    rf, rb = camera.radii() if radii is None else radii
    info = camera.to_dict()
    info.update({"rf_px": _json_number(rf, "rf_px"), "rb_px": _json_number(rb, "rb_px"),
                 "scene": scene.name, "seed": None if scene.seed is None else int(scene.seed)})
    for key, value in (metadata or {}).items():
        if key in info:
            raise ValueError(f"metadata may not replace camera.json key {key!r}")
        info[key] = value
    text = json.dumps(info, indent=2, sort_keys=False) + "\n"
    if out_dir.exists() and not _replaceable(out_dir, overwrite):
        raise FileExistsError(f"{out_dir} exists and holds other files; choose another folder")
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.tmp-", dir=out_dir.parent))
    try:
        for name, image in zip(SENSOR_FILES, images):
            _write_png16(staging / name, image)
        _write_png16(staging / "alpha_gt.png", scene.alpha)
        _write_png16(staging / "foreground_gt.png", scene.foreground)
        _write_png16(staging / "background_gt.png", scene.background)
        (staging / CAMERA_FILE).write_text(text, encoding="utf-8")
        _move_into_place(staging, out_dir, overwrite)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return out_dir


def _move_into_place(staging, out_dir, overwrite):
    if not out_dir.exists():
        os.rename(staging, out_dir)
        return
    if not _replaceable(out_dir, overwrite):
        raise FileExistsError(f"{out_dir} exists and holds other files; choose another folder")
    retired = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old-", dir=out_dir.parent))
    os.rmdir(retired)
    os.rename(out_dir, retired)
    try:
        os.rename(staging, out_dir)
    except BaseException:
        os.rename(retired, out_dir)
        raise
    shutil.rmtree(retired, ignore_errors=True)


def read_scene(directory):
    """Read a folder written by :func:`write_scene`.

    Parameters
    ----------
    directory : str or Path

    Returns
    -------
    SceneRecord
    """
    directory = Path(directory)
    info = json.loads((directory / CAMERA_FILE).read_text(encoding="utf-8"))
    sensors = tuple(_read_png16(directory / name) for name in SENSOR_FILES)
    scene = Scene(
        str(info.get("scene", directory.name)),
        _read_png16(directory / "alpha_gt.png"),
        _read_png16(directory / "foreground_gt.png"),
        _read_png16(directory / "background_gt.png"),
        info.get("seed"),
    )
    camera = Camera.from_dict({key: info[key] for key in CAMERA_JSON_KEYS if key in info})
    return SceneRecord(sensors, scene, camera, info)

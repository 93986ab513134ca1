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
SCENE_FILES = SENSOR_FILES + GROUND_TRUTH_FILES + (CAMERA_FILE,)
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
    ok, encoded = cv2.imencode(".png", quantised)  # bytes through Python: any file name works
    if not ok:
        raise OSError(f"could not write {path}")
    Path(path).write_bytes(encoded.tobytes())


def _read_png16(path):
    """Read a 16-bit PNG as float32 in [0, 1]: H×W for grey, H×W×3 (RGB) for colour."""
    data = cv2.imdecode(np.fromfile(path, np.uint8), cv2.IMREAD_UNCHANGED) if Path(path).is_file() else None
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


def write_scene(out_dir, sensors, scene, camera, *, radii=None, metadata=None, overwrite=False):
    """Write a scene folder atomically.

    Parameters
    ----------
    out_dir : str or Path
        Folder to create.  An existing folder is taken only if it is empty,
        or, with ``overwrite``, if it is a previous output of this tool
        (`defocusmatte.outputs.atomic_folder`); files the tool did not write
        are never removed.
    sensors : sequence of three ndarray, H×W×3 (or H×W: a raw sensor's Bayer mosaic)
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
        Replace a previous output of this tool.

    Returns
    -------
    Path
        The written folder.

    Raises
    ------
    ValueError
        If ``out_dir`` may not receive the scene, or the images do not fit it.
    """
    out_dir = Path(out_dir).absolute()
    images = [np.asarray(image) for image in sensors]
    height, width = scene.shape
    if len(images) != 3 or any(image.shape not in ((height, width, 3), (height, width)) for image in images):
        raise ValueError(f"need three {height}×{width}×3 (or {height}×{width} mosaic) sensor images, got "
                         f"{[i.shape for i in images]}")
    rf, rb = camera.radii() if radii is None else radii
    info = camera.to_dict()
    info.update({"rf_px": _json_number(rf, "rf_px"), "rb_px": _json_number(rb, "rb_px"),
                 "scene": scene.name, "seed": None if scene.seed is None else int(scene.seed)})
    for key, value in (metadata or {}).items():
        if key in info:
            raise ValueError(f"metadata may not replace camera.json key {key!r}")
        info[key] = value
    text = json.dumps(info, indent=2, sort_keys=False) + "\n"
    from ..outputs import atomic_folder  # the one output-folder rule (cpp/io/output_folder.h)
    with atomic_folder(out_dir, kind="scene", owned=SCENE_FILES, overwrite=overwrite) as staging:
        for name, image in zip(SENSOR_FILES, images):
            _write_png16(staging / name, image)
        _write_png16(staging / "alpha_gt.png", scene.alpha)
        _write_png16(staging / "foreground_gt.png", scene.foreground)
        _write_png16(staging / "background_gt.png", scene.background)
        (staging / CAMERA_FILE).write_text(text, encoding="utf-8")
    return out_dir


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

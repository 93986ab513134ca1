"""The work of one frame as a task a worker process (or Dask) runs."""
from __future__ import annotations

import os
import signal
import threading
import time
from dataclasses import dataclass

import cv2
import numpy as np

from .. import pipeline

from .options import TemporalOptions
from .frame import background_seen, pull_frame
from .files import _write_frame
from ..bayer import SENSOR_NAMES
from .streams import read_frame_file


@dataclass
class FrameTask:
    """Everything a worker needs for one frame (picklable)."""

    number: int  # the frame's number
    images: tuple  # (pinhole, foreground, background): each a file path or an array
    neighbours: list  # [(images as above, alpha or None)] of adjacent frames
    encoding: str  # how to read paths
    rf: float  # blur radii (px)
    rb: float
    pull: pipeline.PullOptions  # per-frame options (solve dict holds num_threads)
    temporal: TemporalOptions  # temporal help
    camera: dict | None = None  # CAMERA.json contents, when the radii came from one
    previous: dict | None = None  # the previous frame's matte (sequential modes)
    out: str | None = None  # write the frame here (shared filesystem); None: return the arrays
    format: str = "png"  # image format of the outputs
    return_arrays: bool = False  # also return the matte arrays (sequential modes)
    limit_threads: int | None = None  # set OpenCV's thread count in the worker process
    bayer: tuple = (None, None, None)  # per sensor: the Bayer pattern of its mosaic files, or None


@dataclass
class FrameOutcome:
    """What a worker returns: the frame's report, and arrays when asked for."""

    number: int
    report: dict
    arrays: dict | None = None
    written: bool = False


def _load(ref, encoding, bayer=None, name="pinhole"):
    if isinstance(ref, (str, os.PathLike)):
        return read_frame_file(ref, encoding, bayer, name)
    return np.ascontiguousarray(ref, dtype=np.float32)


def _load_all(refs, task):
    return tuple(_load(r, task.encoding, p, n) for r, p, n in zip(refs, task.bayer, SENSOR_NAMES))


def _init_worker(threads, parent):
    """Worker process set-up: Ctrl-C is the parent's business; bounded
    threads; the worker ends itself when its parent `parent` (a pid) is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ["OMP_NUM_THREADS"] = str(threads)
    cv2.setNumThreads(int(threads))
    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True, name="parent-watch").start()


def _exit_with_parent(parent, period=0.25):
    """Ends this process as soon as `parent` is no longer its parent (killed)."""
    while os.getppid() == parent:
        time.sleep(period)
    os._exit(3)


def run_frame_task(task):
    """Pull one frame as a worker does; returns a `FrameOutcome`."""
    if task.limit_threads:
        cv2.setNumThreads(int(task.limit_threads))
    started = time.perf_counter()
    images = _load_all(task.images, task)
    neighbours = []
    if task.temporal.background_frames > 0:
        trimap_options = pipeline.trimap_options_for(   # as the frame's own pull makes its trimap
            task.pull.trimap, pipeline.real_camera_solve_options(task.pull.solve, task.camera))
        for refs, alpha in task.neighbours:
            other = _load_all(refs, task)
            seen = background_seen(other, task.rf, task.rb, trimap_options, alpha=alpha,
                                   temporal=task.temporal, camera=task.camera, mirror=task.pull.mirror)
            neighbours.append((other[0], seen))
    frame = pull_frame(*images, rf=task.rf, rb=task.rb, camera=task.camera, options=task.pull,
                       temporal=task.temporal, neighbours=neighbours, previous=task.previous)
    result = frame.pull
    report = {"frame": task.number, **result.report(), "temporal": frame.info,
              "wall_seconds": time.perf_counter() - started}
    report["trimap"]["source"] = frame.info["trimap_source"]
    arrays = {"alpha": result.alpha, "raw_alpha": result.raw_alpha, "foreground": result.foreground,
              "background": result.background, "trimap": result.trimap, "alpha_sigma": result.alpha_sigma}
    written = False
    if task.out is not None:
        _write_frame(task.out, task.number, task.format, arrays, report)
        written = True
    keep = task.return_arrays or not written
    return FrameOutcome(task.number, report, arrays if keep else None, written)



"""Video: three synchronised streams in, matte sequences out (paper §8, §8.3, §10).

`pull_video` pulls a matte for every frame of three pixel-aligned streams
(pinhole, foreground-focused, background-focused) and writes them as image
sequences, one folder per kind::

    OUT/alpha/alpha_0000.png           16-bit grey (``format="exr"``: 32-bit float .exr)
    OUT/foreground/foreground_0000.png 16-bit linear RGB, straight colour
    OUT/background/background_0000.png 16-bit linear RGB
    OUT/rgba/rgba_0000.png             16-bit linear RGBA (straight)
    OUT/trimap/trimap_0000.png         8-bit 0 / 128 / 255
    OUT/alpha_sigma/alpha_sigma_0000.png 16-bit grey: the standard deviation of alpha (65535 = 1), 0 where known
    OUT/frames/frame_0000.json         the frame's report (written last: the frame is done)
    OUT/preview.mp4                    matte beside the pinhole, or a composite
    OUT/report.json                    the run: frames, timings, iterations, options

Frames are numbered as the pinhole stream numbers them: the number in an
image sequence's file names, the 0-based position in a video file.

Streams
    A video file (anything ``cv2.VideoCapture`` opens; 8-bit frames are
    sRGB-decoded to linear floats, BGR turned into RGB), an image-sequence
    pattern such as ``shots/pinhole_%04d.png`` (read with
    :mod:`defocusmatte.io`, so 16-bit and float files are linear), or a list
    of (H, W, 3) linear float arrays.  The three streams must agree in size
    and length.

Writing
    Every file is written atomically (a temporary name, then a rename), and
    a frame's files are written into a staging folder first and moved into
    place together, its report last.  A frame is done when all its files
    exist; ``resume`` skips done frames.

Running
    By default frames are independent: ``jobs`` local worker processes
    (``spawn`` context) or the workers of a Dask cluster
    (:mod:`defocusmatte.distributed`) pull them in parallel, each solve
    using ``threads`` cores.  A crash loses at most the frames in flight.
    Ctrl-C stops cleanly between frames: the frames in flight are finished
    and written, nothing is left half-written, `KeyboardInterrupt` is raised
    after the report is written; a second Ctrl-C aborts the frames in flight
    (their files never appear).

Temporal help (`TemporalOptions`, all off by default, all measured in
``benchmarks/bench_video.py``)
    *Background from adjacent frames* (§3, §10): where the background is
    hidden in frame t (trimap not 0), pixels that frames t±1 .. t±K saw as
    definite background (their automatic trimap says 0, or a solved
    neighbour's alpha is below ``background_alpha``) fill the initial
    background B0 before the solver's inpainting would: B0 there is the mean
    of those frames' pinhole values.  This assumes a static camera and a
    static background (pixel (x, y) shows the same background point in every
    frame); with a moving camera it is wrong.  The solver starts from its
    own estimate (alpha0, F0 and, elsewhere, B0) with that B0, seeding every
    coarse-to-fine level (`solve_from`, the core's ``start_at_every_level``).
    *Start from the previous frame* (§10): the solve starts from the previous
    frame's raw solve (alpha, F, B), through `solve_from` as well.
    *Trimap propagation* (§8.3): pixels at least ``propagate_margin`` (10)
    pixels inside alpha = 0 / alpha = 1 of frame i's final matte are known in
    frame i+1 (`defocusmatte.trimap.refine_trimap`).  ``propagate_merge =
    "both"`` keeps a pixel known only where the propagated and frame i+1's
    own automatic trimap agree on its class (the propagation can only remove
    known pixels, so it guards against a wrong automatic trimap);
    ``"paper"`` uses the propagated trimap alone, as the paper did for a scene
    where the automatic trimap failed.  It propagates matte errors forward.
    The last two make frames sequential: one frame at a time, each solve on
    all ``threads``.
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import json
import multiprocessing
import os
import re
import shutil
import signal
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from . import _core, io
from . import outputs as outputs_module
from . import pipeline
from . import post as post_module
from . import solver
from . import trimap as trimap_module

__all__ = [
    "VIDEO_SOLVE",
    "TemporalOptions",
    "VideoOptions",
    "VideoResult",
    "FrameResult",
    "Clip",
    "ImageSequence",
    "VideoFile",
    "ArrayStream",
    "open_stream",
    "open_streams",
    "parse_frame_range",
    "background_seen",
    "background_fill",
    "estimate",
    "initial_background",
    "propagated_trimap",
    "pull_frame",
    "pull_video",
    "solve_from",
    "run_frame_task",
    "FrameTask",
    "FrameOutcome",
    "frame_paths",
    "frame_done",
    "available_cores",
]

FORMATS = ("png", "exr")
PREVIEWS = ("side", "composite", "none")
PROPAGATE_MERGES = ("both", "paper")
ENCODINGS = ("auto", "srgb", "linear")
OUTPUT_KINDS = ("alpha", "foreground", "background", "rgba", "trimap", "alpha_sigma")
STAGING = ".staging"
# What a video run may leave in its folder (the manifest of outputs.open_folder_in_place).
VIDEO_FILES = tuple(f"{kind}/*" for kind in (*OUTPUT_KINDS, "frames")) + (
    "report.json", ".report.json.tmp-*", "preview.mp4", "preview.avi", ".preview-*", f"{STAGING}/*",
    f"{STAGING}/*/*")
# What a video run changes from `pull`'s solver settings, for throughput:
# looser stopping (alpha step and CG residual) and at most 20 CG iterations
# per step.  Every third frame of the benchmark's 30-frame clip, 1 thread
# (benchmarks/adhoc/video_preset.py): the two tolerances 2.7x faster than
# pull's settings for a 1.3 % higher mean SAD (single frames swing by more
# either way: the solve amplifies small changes); the CG cap then another
# 0.76x the time at the same mean SAD (2.991 vs 2.996).
# Solver options in VideoOptions.pull.solve override these.
VIDEO_SOLVE = {"alpha_tolerance": 5e-3, "cg_tolerance": 3e-3, "max_cg_iterations": 20}


# ----------------------------------------------------------------------------
# options and results


def _is_count(value, minimum):
    """An integer (not a bool) >= minimum."""
    return not isinstance(value, bool) and isinstance(value, (int, np.integer)) and value >= minimum


@dataclass
class TemporalOptions:
    """Temporal help between frames (see the module docstring); all off by default."""

    background_frames: int = 0  # K: fill B0 from frames t-K .. t+K that saw the background (0: off)
    background_alpha: float = 0.02  # a solved neighbour saw the background where its alpha is below this
    background_margin: float = 2.0  # ... shrunk by this many pixels (px)
    start_from_previous: bool = False  # start the solve from the previous frame's (alpha, F, B)
    propagate_trimap: bool = False  # §8.3: frame i's matte, 10 px in, gives frame i+1 known pixels
    propagate_margin: float = 10.0  # known pixels lie at least this far inside alpha = 0 / 1 (px)
    propagate_merge: str = "both"  # "both": known where propagated and automatic agree; "paper": propagated only
    coarse_to_fine: bool = True  # a given start still goes through the coarse levels (`solve_from`)

    @property
    def sequential(self) -> bool:
        """True when a frame needs the previous frame's result."""
        return bool(self.start_from_previous or self.propagate_trimap)

    def check(self) -> None:
        """Raise ValueError for unusable values."""
        if not _is_count(self.background_frames, 0):
            raise ValueError(f"background_frames must be an integer >= 0, got {self.background_frames!r}")
        if not 0.0 < self.background_alpha < 1.0:
            raise ValueError(f"background_alpha must lie in (0, 1), got {self.background_alpha}")
        for name in ("background_margin", "propagate_margin"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a non-negative number of pixels, got {value}")
        if self.propagate_merge not in PROPAGATE_MERGES:
            raise ValueError(f"propagate_merge must be one of {PROPAGATE_MERGES}, got {self.propagate_merge!r}")


@dataclass
class VideoOptions:
    """Options of `pull_video`."""

    pull: pipeline.PullOptions = field(default_factory=pipeline.PullOptions)  # per frame (progress unused)
    temporal: TemporalOptions = field(default_factory=TemporalOptions)  # help between frames
    format: str = "png"  # "png" (16-bit) or "exr" (32-bit float); trimaps are always 8-bit PNG
    preview: str = "side"  # preview.mp4: "side" (pinhole | alpha), "composite" (over a new background), "none"
    preview_fps: float | None = None  # None: the pinhole video's rate, 24 for image sequences
    encoding: str = "auto"  # input files: "auto" (8-bit sRGB, 16-bit / float linear), "srgb", "linear"
    jobs: int = 1  # local worker processes (1: in this process)
    threads: int | None = None  # solver threads per frame; None: cores // jobs locally, 1 on a cluster
    scheduler: str | None = None  # "tcp://host:port": run the frames on this Dask cluster
    shared: bool | None = None  # cluster: workers read and write paths directly; None: test it, False: ship arrays
    connect_timeout: float = 30.0  # seconds to wait for the scheduler
    resume: bool = False  # go on with a previous run at `out`: skip frames whose outputs all exist
    overwrite: bool = False  # replace a previous run at `out` (staged beside it, swapped in at the end)
    quiet: bool = False  # no progress bar or messages

    def check(self) -> None:
        """Raise ValueError for unusable values."""
        if self.format not in FORMATS:
            raise ValueError(f"format must be one of {FORMATS}, got {self.format!r}")
        if self.preview not in PREVIEWS:
            raise ValueError(f"preview must be one of {PREVIEWS}, got {self.preview!r}")
        if self.encoding not in ENCODINGS:
            raise ValueError(f"encoding must be one of {ENCODINGS}, got {self.encoding!r}")
        if self.preview_fps is not None and not (np.isfinite(self.preview_fps) and self.preview_fps > 0):
            raise ValueError(f"preview_fps must be positive, got {self.preview_fps}")
        if not _is_count(self.jobs, 1):
            raise ValueError(f"jobs must be an integer >= 1, got {self.jobs!r}")
        if self.threads is not None and not _is_count(self.threads, 1):
            raise ValueError(f"threads must be an integer >= 1, got {self.threads!r}")
        if self.scheduler is not None and (not isinstance(self.scheduler, str) or not self.scheduler.strip()):
            raise ValueError(f"scheduler must be an address such as tcp://host:8786, got {self.scheduler!r}")
        if self.scheduler is not None and self.jobs != 1:
            raise ValueError("give jobs (local processes) or a scheduler (a Dask cluster), not both")
        if self.resume and self.overwrite:
            raise ValueError("give resume (go on with a previous run) or overwrite (replace it), not both")
        if not isinstance(self.pull, pipeline.PullOptions):
            raise ValueError("pull must be a PullOptions")
        if self.pull.solve is not None and not isinstance(self.pull.solve, dict):
            raise ValueError("for video, give the solver options as a dict (they travel to worker processes)")
        self.pull.trimap.check()
        self.temporal.check()


@dataclass
class FrameResult:
    """One frame of `pull_frame`: the matte (a `PullResult`) and what the
    temporal help did (``info``: trimap source, start, filled share)."""

    pull: pipeline.PullResult
    info: dict


@dataclass
class VideoResult:
    """What `pull_video` did.  Arrays stay on disk; `read_alpha` and
    `alphas` read them back."""

    out: Path  # the output folder
    numbers: list  # frame numbers of the range, in order
    computed: list  # frames pulled by this run
    skipped: list  # frames skipped by resume (their outputs existed)
    frames: list  # per-frame reports in frame order (the frames done)
    report: dict  # the run's report (also OUT/report.json)
    preview: Path | None  # the preview video, None if not written
    status: str  # "complete" (a run that stops early raises instead; its report.json says why)
    format: str = "png"  # the image format of the sequences

    def paths(self, number):
        """The output paths of one frame (see `frame_paths`)."""
        return frame_paths(self.out, number, self.format)

    def read_alpha(self, number):
        """The alpha matte (H, W) of one frame, read from disk."""
        return io.read_grey(self.paths(number)["alpha"], encoding="linear")

    def alphas(self):
        """All alpha mattes of the range, (N, H, W)."""
        return np.stack([self.read_alpha(n) for n in self.numbers])


# ----------------------------------------------------------------------------
# streams

def _decode_8bit(bgr, encoding):
    """Linear float32 RGB from an 8-bit BGR video frame."""
    rgb = np.ascontiguousarray(bgr[..., ::-1])
    if encoding == "linear":
        return (rgb.astype(np.float32) / 255.0)
    return io.srgb8_to_linear(rgb)


class ImageSequence:
    """Frames of an image-sequence pattern such as ``pinhole_%04d.png``.

    Parameters
    ----------
    pattern : str or Path
        A path whose file name holds one printf integer field (``%d``,
        ``%04d``); ``%%`` is a literal percent sign.  The frames are the
        existing files that match, numbered by that field.
    name : str
        The stream's name in messages ("pinhole", ...).
    encoding : {"auto", "srgb", "linear"}
        How `defocusmatte.io.read_rgb` decodes the files.
    """

    kind = "sequence"

    def __init__(self, pattern, name="pinhole", encoding="auto"):
        self.name = name
        self.pattern = str(pattern)
        self.encoding = encoding
        folder, base = os.path.split(self.pattern)
        if "%" in folder.replace("%%", ""):
            raise ValueError(f"{name} pattern {self.pattern}: the frame number must be in the file name")
        fields = re.findall(r"%(0?\d*)d", base.replace("%%", ""))
        if len(fields) != 1 or re.search(r"%(?!%|0?\d*d)", base.replace("%%", "")):
            raise ValueError(f"{name} pattern {self.pattern} must hold exactly one %d or %0Nd field")
        regex = ""
        for part in re.split(r"(%%|%0?\d*d)", base):
            if part == "%%":
                regex += "%"
            elif re.fullmatch(r"%0?\d*d", part):
                width = part[1:-1]
                regex += r"(\d{%d,})" % int(width) if width else r"(\d+)"
            else:
                regex += re.escape(part)
        folder = folder or "."
        if not os.path.isdir(folder):
            raise ValueError(f"{name} stream: folder not found: {folder}")
        found = {}
        for entry in os.listdir(folder):
            match = re.fullmatch(regex, entry)
            if match and os.path.isfile(os.path.join(folder, entry)):
                found.setdefault(int(match.group(1)), os.path.join(folder, entry))
        if not found:
            raise ValueError(f"{name} stream: no file matches {self.pattern}")
        self.numbers = sorted(found)
        self._paths = found
        first = io.read_rgb(found[self.numbers[0]], encoding=encoding)
        self.size = (first.shape[1], first.shape[0])  # width, height
        self.fps = None

    def __len__(self):
        return len(self.numbers)

    def path(self, position):
        """The file of the frame at `position` (0-based)."""
        return self._paths[self.numbers[position]]

    def read(self, position):
        """The frame at `position` as (H, W, 3) linear float32."""
        path = self.path(position)
        image = io.read_rgb(path, encoding=self.encoding)
        if (image.shape[1], image.shape[0]) != self.size:
            raise ValueError(f"{self.name} stream: {path} is {image.shape[1]}x{image.shape[0]}, "
                             f"the stream's first frame {self.size[0]}x{self.size[1]}")
        return image

    def close(self):
        """Nothing to release."""


class VideoFile:
    """Frames of a video file, read with ``cv2.VideoCapture``.

    8-bit frames are turned from BGR into RGB and decoded from sRGB to
    linear values (``encoding="linear"``: divided by 255 only).  Frames are
    numbered 0, 1, ... in file order; reading is sequential (reading an
    earlier frame reopens the file and decodes forward, so it is exact).
    """

    kind = "video"

    def __init__(self, path, name="pinhole", encoding="auto"):
        self.name = name
        self.file = str(path)
        self.encoding = encoding
        self._cap = None
        self._open()
        cap = self._cap
        width = int(round(cap.get(cv2.CAP_PROP_FRAME_WIDTH)))
        height = int(round(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)))
        count = int(round(cap.get(cv2.CAP_PROP_FRAME_COUNT)))
        if count <= 0:  # no count in the container: decode through once
            count = 0
            while cap.grab():
                count += 1
            self._open()
        fps = cap.get(cv2.CAP_PROP_FPS)
        self.fps = float(fps) if fps and np.isfinite(fps) and fps > 0 else None
        self.size = (width, height)
        self.numbers = list(range(count))
        if count == 0 or width <= 0 or height <= 0:
            raise ValueError(f"{name} stream: {self.file} holds no readable video frames")

    def _open(self):
        if self._cap is not None:
            self._cap.release()
        self._cap = cv2.VideoCapture(io.opencv_path(self.file))
        if not self._cap.isOpened():
            raise ValueError(f"{self.name} stream: cannot open video {self.file}")
        self._next = 0

    def __len__(self):
        return len(self.numbers)

    def path(self, position):
        """None: frames of a video are not files."""
        return None

    def read(self, position):
        """The frame at `position` as (H, W, 3) linear float32."""
        if position < 0 or position >= len(self.numbers):
            raise ValueError(f"{self.name} stream: no frame {position} (the video has {len(self.numbers)})")
        if position < self._next:
            self._open()
        while self._next < position:
            if not self._cap.grab():
                raise ValueError(f"{self.name} stream: {self.file} ended at frame {self._next}")
            self._next += 1
        ok, frame = self._cap.read()
        if not ok or frame is None:
            raise ValueError(f"{self.name} stream: {self.file} ended at frame {position}")
        self._next += 1
        if frame.ndim == 2:
            frame = np.repeat(frame[..., None], 3, axis=2)
        if frame.dtype != np.uint8:
            raise ValueError(f"{self.name} stream: only 8-bit video frames are supported, got {frame.dtype}")
        return _decode_8bit(frame[..., :3], self.encoding)

    def close(self):
        """Release the capture."""
        if self._cap is not None:
            self._cap.release()
            self._cap = None


class ArrayStream:
    """Frames given as a list of (H, W, 3) linear float arrays, numbered 0, 1, ..."""

    kind = "arrays"

    def __init__(self, frames, name="pinhole"):
        self.name = name
        self._frames = [np.asarray(f) for f in frames]
        if not self._frames:
            raise ValueError(f"{name} stream holds no frames")
        for k, f in enumerate(self._frames):
            if f.ndim != 3 or f.shape[2] != 3 or not np.issubdtype(f.dtype, np.floating):
                raise ValueError(f"{name} stream: frame {k} must be an H x W x 3 float array, "
                                 f"got {f.dtype} {f.shape}")
        self.size = (self._frames[0].shape[1], self._frames[0].shape[0])
        for k, f in enumerate(self._frames):
            if (f.shape[1], f.shape[0]) != self.size:
                raise ValueError(f"{name} stream: frame {k} is {f.shape[1]}x{f.shape[0]}, "
                                 f"frame 0 {self.size[0]}x{self.size[1]}")
        self.numbers = list(range(len(self._frames)))
        self.fps = None

    def __len__(self):
        return len(self._frames)

    def path(self, position):
        """None: the frames are in memory."""
        return None

    def read(self, position):
        """The frame at `position` as float32."""
        return np.ascontiguousarray(self._frames[position], dtype=np.float32)

    def close(self):
        """Nothing to release."""


def open_stream(source, name="pinhole", encoding="auto"):
    """A stream from a video file, an image-sequence pattern or a list of arrays.

    Parameters
    ----------
    source : str, Path or sequence of arrays
        A path holding ``%`` is an image-sequence pattern (`ImageSequence`);
        any other path is a video file (`VideoFile`); a list or tuple of
        arrays is an `ArrayStream`.
    name : str
        The stream's name in messages.
    encoding : {"auto", "srgb", "linear"}

    Returns
    -------
    ImageSequence, VideoFile or ArrayStream
    """
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
    if isinstance(source, (list, tuple)):
        return ArrayStream(source, name)
    if not isinstance(source, (str, os.PathLike)):
        raise ValueError(f"{name} stream must be a video file, an image-sequence pattern or a list of arrays")
    text = os.fspath(source)
    if "%" in os.path.basename(text):
        return ImageSequence(text, name, encoding)
    if not os.path.isfile(text):
        raise ValueError(f"{name} stream not found: {text}")
    return VideoFile(text, name, encoding)


def parse_frame_range(text):
    """``"A:B"`` -> (A, B): frames A <= n < B; either end may be left out
    (``"A:"``, ``":B"``); ``"N"`` is frame N alone.  None -> (None, None)."""
    if text is None:
        return None, None
    if isinstance(text, (tuple, list)) and len(text) == 2:
        start, stop = text
    else:
        match = re.fullmatch(r"\s*(-?\d*)\s*(:\s*(-?\d*))?\s*", str(text))
        if not match or (match.group(2) is None and not match.group(1)):
            raise ValueError(f"frame range must look like A:B (frames A to B-1), got {text!r}")
        start = int(match.group(1)) if match.group(1) else None
        if match.group(2) is None:
            stop = start + 1
        else:
            stop = int(match.group(3)) if match.group(3) else None
    for v in (start, stop):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0):
            raise ValueError(f"frame numbers must be integers >= 0, got {text!r}")
    if start is not None and stop is not None and stop <= start:
        raise ValueError(f"frame range {text!r} is empty (B must be larger than A)")
    return start, stop


class Clip:
    """Three streams that agree in size and length, and the frames chosen.

    ``positions`` are the chosen frames' 0-based positions in the streams,
    ``numbers`` their frame numbers (the pinhole stream's).
    """

    def __init__(self, streams, positions):
        self.streams = tuple(streams)
        self.positions = list(positions)
        self.all_numbers = list(self.streams[0].numbers)
        self.numbers = [self.all_numbers[p] for p in self.positions]
        self.size = self.streams[0].size
        self.length = len(self.streams[0])
        self.fps = next((s.fps for s in self.streams if s.fps), None)
        self._cache = {}

    def read(self, position):
        """(pinhole, foreground, background) at `position`, float32 linear (cached)."""
        if position not in self._cache:
            self._cache[position] = tuple(s.read(position) for s in self.streams)
        return self._cache[position]

    def refs(self, position, paths_allowed=True):
        """Per stream a file path (image sequences, when allowed) or the frame array."""
        out = []
        for k, s in enumerate(self.streams):
            path = s.path(position) if paths_allowed else None
            out.append(path if path is not None else self.read(position)[k])
        return tuple(out)

    def forget_before(self, position):
        """Drop cached frames before `position`."""
        for p in [p for p in self._cache if p < position]:
            del self._cache[p]

    def close(self):
        """Release the streams."""
        self._cache.clear()
        for s in self.streams:
            s.close()


def open_streams(pinhole, foreground, background, *, frames=None, encoding="auto"):
    """Open the three streams, check that they agree, choose the frames.

    Parameters
    ----------
    pinhole, foreground, background : str, Path or list of arrays
        See `open_stream`.
    frames : str or (int, int), optional
        ``"A:B"``: frames numbered A <= n < B (see `parse_frame_range`);
        None: all.
    encoding : {"auto", "srgb", "linear"}

    Returns
    -------
    Clip

    Raises
    ------
    ValueError
        Naming the stream that differs in size or length, or a range that
        selects no frame.
    """
    start, stop = parse_frame_range(frames)
    streams = []
    try:
        for name, source in (("pinhole", pinhole), ("foreground", foreground), ("background", background)):
            streams.append(open_stream(source, name, encoding))
        first = streams[0]
        for s in streams[1:]:
            if s.size != first.size:
                raise ValueError(f"the {s.name} stream is {s.size[0]}x{s.size[1]} but the pinhole stream "
                                 f"is {first.size[0]}x{first.size[1]}")
        for s in streams[1:]:
            if len(s) != len(first):
                raise ValueError(f"the {s.name} stream has {len(s)} frames but the pinhole stream has "
                                 f"{len(first)}")
        positions = [p for p, n in enumerate(first.numbers)
                     if (start is None or n >= start) and (stop is None or n < stop)]
        if not positions:
            raise ValueError(f"frame range {frames!r} selects no frame (the streams hold frames "
                             f"{first.numbers[0]}..{first.numbers[-1]})")
        return Clip(streams, positions)
    except BaseException:
        for s in streams:
            s.close()
        raise


# ----------------------------------------------------------------------------
# one frame


def background_seen(images, rf, rb, trimap_options=None, *, alpha=None, temporal=None):
    """Where a frame shows its background for sure: (H, W) bool.

    With a solved matte (`alpha`), the pixels with alpha below
    ``temporal.background_alpha``, shrunk by ``temporal.background_margin``;
    otherwise the frame's automatic trimap's definite background.
    """
    temporal = temporal or TemporalOptions()
    if alpha is not None:
        seen = np.asarray(alpha) < temporal.background_alpha
        margin = temporal.background_margin
        if margin >= 1:
            seen = cv2.erode(seen.astype(np.uint8), trimap_module.disk_footprint(margin),
                             borderType=cv2.BORDER_CONSTANT, borderValue=1).astype(bool)
        return seen
    tri = trimap_module.trimap_from_defocus(*images, rf, rb, trimap_options)
    return tri == trimap_module.BACKGROUND


def background_fill(trimap, neighbours):
    """The background that adjacent frames saw where this frame hides it.

    Parameters
    ----------
    trimap : (H, W) uint8
        This frame's trimap; its background is hidden wherever it is not 0.
    neighbours : sequence of (pinhole, seen)
        Other frames' pinhole images and where they saw the background
        (`background_seen`).  Static camera and background assumed: pixel
        (x, y) shows the same background point in every frame.

    Returns
    -------
    filled : (H, W) bool
        Hidden here and seen by at least one neighbour.
    values : (H, W, 3) float32
        The mean of those neighbours' pinhole values (0 elsewhere).
    """
    hidden = np.asarray(trimap) != trimap_module.BACKGROUND
    total = None
    count = np.zeros(hidden.shape, np.float64)
    for pinhole, seen in neighbours:
        pinhole = np.asarray(pinhole, np.float64)
        if total is None:
            total = np.zeros(pinhole.shape, np.float64)
        seen = np.asarray(seen, bool) & hidden
        total[seen] += pinhole[seen]
        count += seen
    filled = count > 0
    values = np.zeros(hidden.shape + (3,) if total is None else total.shape, np.float32)
    if total is not None:
        values[filled] = (total[filled] / count[filled, None]).astype(np.float32)
    return filled, values


def estimate(images, trimap, rf, rb, solve_options=None):
    """The solver's own start (alpha0, F0, B0) at this size: a solve with
    ``max_iterations=0, levels=1`` (``initial`` of the options honoured)."""
    result = solver.solve(*images, trimap, rf, rb, {**(solve_options or {}), "max_iterations": 0, "levels": 1})
    return result.alpha, result.foreground, result.background


def initial_background(images, trimap, rf, rb, neighbours, *, solve_options=None, start=None):
    """The solver's start with the background filled from adjacent frames.

    Parameters
    ----------
    images : (pinhole, foreground, background)
        Frame t's sensor images, float32 linear.
    trimap : (H, W) uint8
        Frame t's trimap.
    rf, rb : float
        Blur radii (px).
    neighbours : sequence of (pinhole, seen)
        See `background_fill`.
    solve_options : dict, optional
        Solver options of the estimate.
    start : (alpha, F, B), optional
        A start to fill instead of the solver's estimate (e.g. the previous
        frame's matte).

    Returns
    -------
    alpha0, F0, B0 : arrays
        The start at full size; B0 comes from the neighbours where `filled`,
        from the solver's estimate (the background-focused sensor, painted
        behind definite foreground) elsewhere.
    filled : (H, W) bool
        Where B0 came from the neighbours.
    """
    if start is None:
        start = estimate(images, trimap, rf, rb, solve_options)
    alpha0, f0, b0 = (np.array(a, np.float32, copy=True) for a in start)
    filled, values = background_fill(trimap, neighbours)
    b0[filled] = values[filled]
    return alpha0, f0, b0, filled


def propagated_trimap(previous_alpha, own_trimap, rf, rb, temporal=None, trimap_options=None):
    """Frame i+1's trimap from frame i's final matte (paper §8.3).

    Returns the merged trimap (see `TemporalOptions.propagate_merge`), or
    `own_trimap` when the merge leaves no usable trimap.
    """
    temporal = temporal or TemporalOptions()
    opts = dataclasses.replace(trimap_options or trimap_module.TrimapOptions(),
                               refine_margin=temporal.propagate_margin)
    prop = trimap_module.refine_trimap(previous_alpha, opts, radius=max(rf, rb))
    if temporal.propagate_merge == "both":
        merged = np.where(prop == own_trimap, own_trimap, trimap_module.UNKNOWN).astype(np.uint8)
    else:
        merged = prop
    try:
        trimap_module.validate_trimap(merged, own_trimap.shape)
    except ValueError:
        return own_trimap
    return merged


def solve_from(images, tri, rf, rb, solve_options=None, start=None, *, fill=None, coarse_to_fine=True):
    """`defocusmatte.solver.solve` from a given start, keeping coarse-to-fine.

    The start (None: the solver's own estimate at full size) with ``fill``
    applied to its background goes to the core with
    ``start_at_every_level``: the core averages it down to seed every
    pyramid level and lays each coarser level's solve onto it (its
    prolongation, ``start + up(coarse - down(start))``).  With neither a
    start nor a fill this is `defocusmatte.solver.solve` itself.

    Parameters
    ----------
    images, tri, rf, rb, solve_options
        As `defocusmatte.solver.solve`.
    start : (alpha, F, B), optional
        Full-size start (e.g. the previous frame's matte).
    fill : (mask, values), optional
        Background values that replace B0 where ``mask`` (`background_fill`).
    coarse_to_fine : bool
        False: the full size only (what the core does with a plain start).

    Returns
    -------
    SolveResult
        With iterations summed over the levels.
    """
    if start is None and fill is None:
        return solver.solve(*images, tri, rf, rb, solve_options)
    own = start if start is not None else estimate(images, tri, rf, rb, solve_options)
    own = tuple(np.array(a, np.float32, copy=True) for a in own)
    if fill is not None:
        mask = np.asarray(fill[0], bool)
        own[2][mask] = np.asarray(fill[1], np.float32)[mask]
    options = solver.SolveOptions(solver.make_options(solve_options))  # a copy: the caller's stays as it was
    options.start_at_every_level = bool(coarse_to_fine)
    return solver.solve(*images, tri, rf, rb, options, initial=own)


def pull_frame(pinhole, foreground, background, *, rf, rb, camera=None, options=None, temporal=None,
               neighbours=(), previous=None):
    """Pull one video frame's matte, with optional help from other frames.

    Parameters
    ----------
    pinhole, foreground, background : (H, W, 3) float arrays, linear
        The frame's three sensor images.
    rf, rb : float
        Blur radii (px), as in `defocusmatte.pipeline.pull`.
    camera : dict, optional
        CAMERA.json contents, if the radii came from one: `pipeline.pull`
        takes more from it (the pinhole's own background blur).
    options : PullOptions, optional
    temporal : TemporalOptions, optional
    neighbours : sequence of (pinhole, seen)
        For ``temporal.background_frames``: adjacent frames' pinhole images
        and where they saw the background (`background_seen`).
    previous : dict, optional
        The previous frame's ``alpha`` (final), ``raw_alpha``,
        ``foreground`` and ``background``, for ``start_from_previous`` and
        ``propagate_trimap``.

    Returns
    -------
    FrameResult
        With no temporal help this is exactly `defocusmatte.pipeline.pull`.
    """
    opts = dataclasses.replace(options or pipeline.PullOptions(), progress=None)
    temporal = temporal or TemporalOptions()
    use_previous = previous is not None and temporal.start_from_previous
    use_propagation = previous is not None and temporal.propagate_trimap
    use_neighbours = temporal.background_frames > 0 and len(neighbours) > 0
    info = {"trimap_source": "defocus", "start": "default", "background_filled_share": 0.0,
            "neighbours": len(neighbours) if use_neighbours else 0}
    if not (use_previous or use_propagation or use_neighbours):
        if camera is not None:
            result = pipeline.pull(pinhole, foreground, background, camera=camera, options=opts)
        else:
            result = pipeline.pull(pinhole, foreground, background, rf=rf, rb=rb, options=opts)
        info["unknown_share"] = float(np.mean(result.trimap == trimap_module.UNKNOWN))
        return FrameResult(result, info)
    images = pipeline.check_sensor_images(pinhole, foreground, background)
    solve_options = pipeline.real_camera_solve_options(opts.solve, camera)  # as `pull` solves
    extra = {}
    t0 = time.perf_counter()
    trimap_options = pipeline.trimap_options_for(opts.trimap, solve_options)
    tri = trimap_module.trimap_from_defocus(*images, rf, rb, trimap_options)
    trimap_module.validate_trimap(tri, images[0].shape[:2])
    source = "defocus"
    if use_propagation:
        merged = propagated_trimap(previous["alpha"], tri, rf, rb, temporal, opts.trimap)
        if merged is not tri:
            tri, source = merged, f"propagated ({temporal.propagate_merge})"
    extra["trimap"] = time.perf_counter() - t0
    start = fill = None
    if use_previous:
        start = (previous["raw_alpha"], previous["foreground"], previous["background"])
        info["start"] = "previous"
    if use_neighbours:
        t0 = time.perf_counter()
        fill = background_fill(tri, neighbours)
        unknown = tri == trimap_module.UNKNOWN
        info["background_filled_share"] = float(fill[0][unknown].mean()) if unknown.any() else 0.0
        info["start"] = info["start"] + "+background from neighbours"
        extra["background_fill"] = time.perf_counter() - t0
    result = pipeline.finish_pull(
        images, rf, rb, tri, source, opts, solve_options, seconds=extra,
        solve=lambda: solve_from(images, tri, rf, rb, solve_options, start, fill=fill,
                                 coarse_to_fine=temporal.coarse_to_fine))
    info["trimap_source"] = source
    info["unknown_share"] = float(np.mean(tri == trimap_module.UNKNOWN))
    return FrameResult(result, info)


# ----------------------------------------------------------------------------
# output files


def frame_paths(out, number, fmt="png"):
    """The files of frame `number` in output folder `out` (a dict kind -> Path)."""
    out = Path(out)
    ext = "exr" if fmt == "exr" else "png"
    paths = {kind: out / kind / f"{kind}_{number:04d}.{ext}" for kind in ("alpha", "foreground", "background",
                                                                         "rgba")}
    paths["trimap"] = out / "trimap" / f"trimap_{number:04d}.png"
    paths["alpha_sigma"] = out / "alpha_sigma" / f"alpha_sigma_{number:04d}.png"
    paths["report"] = out / "frames" / f"frame_{number:04d}.json"
    return paths


def frame_done(out, number, fmt="png"):
    """True when all of frame `number`'s output files exist."""
    return all(p.is_file() for p in frame_paths(out, number, fmt).values())


def _write_frame(out, number, fmt, arrays, report):
    """Write one frame's files: into a staging folder, then renamed into
    place, the report last.  On any error (or Ctrl-C) none of them stays."""
    out = Path(out)
    final = frame_paths(out, number, fmt)
    for p in final.values():
        p.parent.mkdir(parents=True, exist_ok=True)
    (out / STAGING).mkdir(exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f"frame_{number:04d}-", dir=out / STAGING))
    moved = []
    try:
        bits = 32 if fmt == "exr" else 16
        staged = {k: stage / p.name for k, p in final.items()}
        alpha = np.asarray(arrays["alpha"], np.float32)
        io.write_image(staged["alpha"], alpha, bits=bits)
        io.write_image(staged["foreground"], arrays["foreground"], bits=bits)
        io.write_image(staged["background"], arrays["background"], bits=bits)
        io.write_image(staged["rgba"], np.concatenate([arrays["foreground"], alpha[..., None]], axis=2),
                       bits=bits)
        io.write_trimap(staged["trimap"], arrays["trimap"])
        io.write_image(staged["alpha_sigma"], np.asarray(arrays["alpha_sigma"], np.float32), bits=16,
                       encoding="linear")
        staged["report"].write_text(json.dumps(report, indent=2, default=_json_default) + "\n")
        for kind in (*OUTPUT_KINDS, "report"):
            os.replace(staged[kind], final[kind])
            moved.append(final[kind])
    except BaseException:
        for p in moved:
            try:
                p.unlink()
            except OSError:
                pass
        raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _remove_frame(out, number, fmt):
    """Remove whatever exists of a frame that did not finish (report first)."""
    paths = frame_paths(out, number, fmt)
    for kind in ("report", *OUTPUT_KINDS):
        try:
            paths[kind].unlink()
        except OSError:
            pass


def _read_previous(out, number, fmt):
    """A done frame's matte, read back, in the form `pull_frame` takes as `previous`."""
    paths = frame_paths(out, number, fmt)
    alpha = io.read_grey(paths["alpha"], encoding="linear")
    return {"alpha": alpha, "raw_alpha": alpha,
            "foreground": io.read_rgb(paths["foreground"], encoding="linear"),
            "background": io.read_rgb(paths["background"], encoding="linear")}


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    return str(value)


def _write_json_atomic(path, data):
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.tmp-", dir=path.parent)
    try:
        os.fchmod(fd, _core.default_file_mode())  # mkstemp makes it 0600
        with os.fdopen(fd, "w") as f:
            f.write(json.dumps(data, indent=2, default=_json_default) + "\n")
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


# ----------------------------------------------------------------------------
# the work of one frame, run in a worker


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


@dataclass
class FrameOutcome:
    """What a worker returns: the frame's report, and arrays when asked for."""

    number: int
    report: dict
    arrays: dict | None = None
    written: bool = False


def _load(ref, encoding):
    if isinstance(ref, (str, os.PathLike)):
        return io.read_rgb(ref, encoding=encoding)
    return np.ascontiguousarray(ref, dtype=np.float32)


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
    images = tuple(_load(r, task.encoding) for r in task.images)
    neighbours = []
    if task.temporal.background_frames > 0:
        trimap_options = pipeline.trimap_options_for(   # as the frame's own pull makes its trimap
            task.pull.trimap, pipeline.real_camera_solve_options(task.pull.solve, task.camera))
        for refs, alpha in task.neighbours:
            other = tuple(_load(r, task.encoding) for r in refs)
            seen = background_seen(other, task.rf, task.rb, trimap_options, alpha=alpha,
                                   temporal=task.temporal)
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


# ----------------------------------------------------------------------------
# executors


class _InlineExecutor:
    """Runs each task at once in this process; futures come back done."""

    slots = 1
    mode = "inline"

    def submit(self, fn, *args):
        future = cf.Future()
        try:
            future.set_result(fn(*args))
        except Exception as e:  # KeyboardInterrupt passes through
            future.set_exception(e)
        return future

    def abort(self):
        """Nothing runs in the background."""

    def close(self):
        """Nothing to release."""


class _ProcessExecutor:
    """`jobs` spawned worker processes."""

    mode = "processes"

    def __init__(self, jobs, threads):
        self.slots = jobs
        self.pool = cf.ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                           initializer=_init_worker, initargs=(threads, os.getpid()))

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    def abort(self):
        """Stop the workers now (the frames in flight are lost)."""
        processes = list(getattr(self.pool, "_processes", {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            try:
                p.terminate()
            except Exception:
                pass
        for p in processes:
            try:
                p.join(5)
            except Exception:
                pass

    def close(self):
        """Wait for the workers to exit."""
        self.pool.shutdown(wait=True)


def available_cores():
    """CPU cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


class _StopOnInterrupt:
    """First Ctrl-C: finish the frames in flight, then stop; second: abort."""

    def __init__(self, say):
        self.requested = False
        self._say = say
        self._previous = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        self._say("stopping after the frames in flight (Ctrl-C again to abort them)")

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
        return False


class _Bar:
    """tqdm progress: frames done, frames per minute, time left."""

    def __init__(self, total, skipped, quiet):
        self.bar = None
        self.started = time.perf_counter()
        self.done = 0
        if not quiet:
            from tqdm import tqdm
            desc = "video" if not skipped else f"video ({skipped} done before)"
            self.bar = tqdm(total=total, desc=desc, unit="frame", file=sys.stderr, dynamic_ncols=True,
                            bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} frames [{elapsed}<{remaining}{postfix}]")

    def update(self):
        self.done += 1
        if self.bar is not None:
            minutes = (time.perf_counter() - self.started) / 60.0
            self.bar.set_postfix_str(f"{self.done / max(minutes, 1e-9):.2f} frames/min", refresh=False)
            self.bar.update(1)

    def write(self, message):
        if self.bar is not None:
            self.bar.write(message, file=sys.stderr)

    def close(self):
        if self.bar is not None:
            self.bar.close()


# ----------------------------------------------------------------------------
# the run


def _options_report(opts, threads, executor):
    pull = dataclasses.asdict(dataclasses.replace(opts.pull, progress=None))
    pull.pop("progress", None)
    return {"pull": pull, "temporal": dataclasses.asdict(opts.temporal), "format": opts.format,
            "preview": opts.preview, "encoding": opts.encoding, "resume": opts.resume,
            "execution": {"mode": executor.mode, "jobs": opts.jobs,
                          "parallel_frames": 1 if opts.temporal.sequential else executor.slots,
                          "threads_per_frame": threads, "scheduler": opts.scheduler,
                          "shared": getattr(executor, "shared", True),
                          "sequential": opts.temporal.sequential}}


def _inputs_report(sources):
    out = {}
    for name, source in zip(("pinhole", "foreground", "background"), sources):
        out[name] = f"<{len(source)} arrays>" if isinstance(source, (list, tuple)) else os.fspath(source)
    return out


def pull_video(pinhole, foreground, background, out, *, rf=None, rb=None, camera=None, frames=None,
               options=None, on_frame=None):
    """Pull the matte of every frame of three synchronised streams.

    Parameters
    ----------
    pinhole, foreground, background : str, Path or list of arrays
        The three streams: video files, image-sequence patterns
        (``pinhole_%04d.png``) or lists of (H, W, 3) linear float arrays
        (see `open_stream`).
    out : str or Path
        Output folder (created; see the module docstring for its layout).
    rf, rb : float, optional
        Blur radii (px); or give `camera`.
    camera : dict or Camera, optional
        CAMERA.json contents (the radii follow from Eq. 2).
    frames : str or (int, int), optional
        ``"A:B"``: frames numbered A <= n < B; None: all.
    options : VideoOptions, optional
    on_frame : callable, optional
        Called in this process with each finished frame's report (dict), in
        the order frames finish.

    Returns
    -------
    VideoResult

    Raises
    ------
    ValueError
        Streams that disagree in size or length, a range that selects no
        frame, bad radii or options.
    KeyboardInterrupt
        After Ctrl-C, once the frames in flight are written (or aborted, on
        a second Ctrl-C) and report.json says so.
    """
    if options is not None and not isinstance(options, VideoOptions):
        raise ValueError("options must be a VideoOptions")
    opts = dataclasses.replace(options) if options is not None else VideoOptions()
    if not isinstance(opts.pull, pipeline.PullOptions):
        raise ValueError("options.pull must be a PullOptions")
    opts.pull = dataclasses.replace(opts.pull, progress=None)  # per-stage progress is not used here
    opts.check()
    # throughput: VIDEO_SOLVE beneath the user's own solver options
    opts.pull = dataclasses.replace(opts.pull, solve={**VIDEO_SOLVE, **(opts.pull.solve or {})})
    rf, rb, camera = pipeline.resolve_radii(rf, rb, camera)
    sources = (pinhole, foreground, background)
    inputs = [str(p) for p in sources if isinstance(p, (str, os.PathLike))]
    state = outputs_module.check_output_folder(out, kind="video", owned=VIDEO_FILES, inputs=inputs,
                                               overwrite=opts.overwrite, resume=opts.resume)
    clip = open_streams(pinhole, foreground, background, frames=frames, encoding=opts.encoding)
    try:
        width, height = clip.size
        if min(width, height) < 8:
            raise ValueError(f"the frames are too small ({width}x{height})")
        pipeline.check_radii(rf, rb, (height, width))  # the same limits as a single pull
        if state == "previous" and not opts.resume:  # replace a previous run whole, at the end
            with outputs_module.atomic_folder(out, kind="video", owned=VIDEO_FILES, inputs=inputs,
                                              overwrite=True) as staging:
                result = _run(clip, rf, rb, camera, staging, opts, on_frame, sources)
            result.out = Path(out)
            return result
        folder = outputs_module.open_folder_in_place(out, kind="video", owned=VIDEO_FILES, inputs=inputs,
                                                     resume=opts.resume)
        return _run(clip, rf, rb, camera, folder, opts, on_frame, sources)
    finally:
        clip.close()


def _make_executor(opts, sequential):
    cores = available_cores()
    if opts.scheduler is not None:
        from . import distributed
        threads = opts.threads or 1
        return distributed.ClusterExecutor(opts.scheduler, shared=opts.shared,
                                           timeout=opts.connect_timeout), threads
    if sequential or opts.jobs == 1:
        return _InlineExecutor(), opts.threads or cores
    threads = opts.threads or max(1, cores // opts.jobs)
    return _ProcessExecutor(opts.jobs, threads), threads


def _run(clip, rf, rb, camera, out, opts, on_frame, sources):
    fmt = opts.format
    temporal = opts.temporal
    sequential = temporal.sequential
    shutil.rmtree(out / STAGING, ignore_errors=True)  # left by a killed run
    reports = {}
    skipped = []
    for number in clip.numbers:
        if opts.resume and frame_done(out, number, fmt):
            try:
                reports[number] = json.loads(frame_paths(out, number, fmt)["report"].read_text())
                skipped.append(number)
            except (OSError, ValueError):
                pass  # an unreadable report: pull the frame again
    todo = [p for p, n in zip(clip.positions, clip.numbers) if n not in reports]
    say = (lambda m: None) if opts.quiet else (lambda m: print(f"defocusmatte video: {m}", file=sys.stderr))

    executor, threads = _make_executor(opts, sequential)
    status, error, computed = "complete", None, []
    started = time.perf_counter()
    try:
        shared = getattr(executor, "check_shared", lambda paths: True)(
            [str(out)] + [p for p in clip.refs(clip.positions[0]) if isinstance(p, str)])
        write_in_worker = shared
        limit = 1 if sequential else max(1, executor.slots)
        pull_opts = dataclasses.replace(opts.pull, progress=None,
                                        solve={**(opts.pull.solve or {}), "num_threads": threads})
        recent = {}  # sequential modes: number -> matte arrays of recent frames
        bar = _Bar(len(todo), len(skipped), opts.quiet)
        in_flight = {}
        with _StopOnInterrupt(bar.write if not opts.quiet else (lambda m: None)) as stop:
            try:
                queue = list(todo)
                while queue or in_flight:
                    while queue and len(in_flight) < limit and not stop.requested and error is None:
                        position = queue.pop(0)
                        task = _task(clip, position, rf, rb, camera, pull_opts, opts, out, shared,
                                     write_in_worker, sequential, recent, executor.mode)
                        in_flight[executor.submit(run_frame_task, task)] = task.number
                        clip.forget_before(position - temporal.background_frames)
                    if not in_flight:
                        break
                    done, _ = cf.wait(list(in_flight), return_when=cf.FIRST_COMPLETED)
                    for future in done:
                        number = in_flight.pop(future)
                        try:
                            outcome = future.result()
                        except Exception as e:  # a failed frame (or a crashed worker): stop
                            if error is None:
                                error = e
                            if not frame_done(out, number, fmt):
                                _remove_frame(out, number, fmt)
                            continue
                        if not outcome.written:
                            _write_frame(out, number, fmt, outcome.arrays, outcome.report)
                        if sequential:
                            recent[number] = outcome.arrays
                            for old in [n for n in recent if n < number - max(1, temporal.background_frames)]:
                                del recent[old]
                        reports[number] = outcome.report
                        computed.append(number)
                        bar.update()
                        if on_frame is not None:
                            on_frame(outcome.report)
                    if stop.requested and not in_flight:
                        break
            except KeyboardInterrupt:
                status = "aborted"
                executor.abort()
                for number in in_flight.values():
                    if not frame_done(out, number, fmt):
                        _remove_frame(out, number, fmt)
                shutil.rmtree(out / STAGING, ignore_errors=True)
            finally:
                bar.close()
        if status == "complete":
            if error is not None:
                status = "failed"
            elif stop.requested:
                status = "interrupted"
    finally:
        if status != "aborted":
            executor.close()
        else:
            try:
                executor.close()
            except Exception:
                pass
    wall = time.perf_counter() - started
    shutil.rmtree(out / STAGING, ignore_errors=True)

    preview = None
    if status == "complete" and opts.preview != "none":
        preview = _write_preview(out, clip, fmt, opts)
    report = _run_report(clip, rf, rb, reports, computed, skipped, wall, status, error, opts, threads,
                         executor, sources, preview)
    _write_json_atomic(out / "report.json", report)
    result = VideoResult(out=out, numbers=list(clip.numbers), computed=sorted(computed), skipped=skipped,
                         frames=[reports[n] for n in clip.numbers if n in reports], report=report,
                         preview=preview, status=status, format=fmt)
    if error is not None:
        raise error
    if status in ("interrupted", "aborted"):
        say(f"{status}: {len(result.frames)} of {len(clip.numbers)} frames done; --resume goes on")
        raise KeyboardInterrupt
    return result


def _task(clip, position, rf, rb, camera, pull_opts, opts, out, shared, write_in_worker, sequential, recent,
          mode):
    number = clip.all_numbers[position]
    temporal = opts.temporal
    paths_allowed = shared
    neighbours = []
    for step in range(1, temporal.background_frames + 1):
        for other in (position - step, position + step):
            if 0 <= other < clip.length:
                other_number = clip.all_numbers[other]
                alpha = None
                if sequential and other_number in recent:
                    alpha = recent[other_number]["alpha"]
                elif sequential and other < position and other_number in clip.numbers and \
                        frame_done(out, other_number, opts.format):
                    alpha = _read_previous(out, other_number, opts.format)["alpha"]
                neighbours.append((clip.refs(other, paths_allowed), alpha))
    previous = None
    if sequential and position > 0:
        prev_number = clip.all_numbers[position - 1]
        if prev_number in recent:
            previous = recent[prev_number]
        elif prev_number in clip.numbers and frame_done(out, prev_number, opts.format):
            previous = _read_previous(out, prev_number, opts.format)
    return FrameTask(number=number, images=clip.refs(position, paths_allowed), neighbours=neighbours,
                     encoding=opts.encoding, rf=rf, rb=rb, pull=pull_opts, temporal=temporal, camera=camera,
                     previous=previous, out=str(out) if write_in_worker else None, format=opts.format,
                     return_arrays=sequential,
                     limit_threads=None if mode == "inline" else pull_opts.solve["num_threads"])


def _run_report(clip, rf, rb, reports, computed, skipped, wall, status, error, opts, threads, executor,
                sources, preview):
    per_frame = []
    for n in clip.numbers:
        r = reports.get(n)
        if r is None:
            continue
        per_frame.append({"frame": n, "resumed": n in skipped, "seconds": r["seconds"]["total"],
                          "wall_seconds": r.get("wall_seconds"), "iterations": r["iterations"],
                          "termination": r["termination"], "trimap": r["trimap"],
                          "temporal": r.get("temporal", {})})
    done_now = [p for p in per_frame if not p["resumed"]]
    iterations = [p["iterations"] for p in per_frame]
    width, height = clip.size
    return {
        "status": status,
        "error": None if error is None else f"{type(error).__name__}: {error}",
        "frames": {"first": clip.numbers[0], "last": clip.numbers[-1], "count": len(clip.numbers),
                   "done": len(per_frame), "computed": len(done_now), "skipped": len(skipped)},
        "width": width, "height": height, "rf_px": rf, "rb_px": rb,
        "wall_seconds": wall,
        "seconds_per_frame": wall / len(done_now) if done_now else None,
        "frames_per_minute": 60.0 * len(done_now) / wall if done_now and wall > 0 else None,
        "solve_seconds_per_frame": (float(np.mean([p["seconds"] for p in done_now])) if done_now else None),
        "iterations": {"total": int(sum(iterations)),
                       "mean": float(np.mean(iterations)) if iterations else None},
        "termination": {str(p["frame"]): p["termination"] for p in per_frame},
        "per_frame": per_frame,
        "options": _options_report(opts, threads, executor),
        "inputs": _inputs_report(sources),
        "preview": None if preview is None else preview.name,
    }


def _write_preview(out, clip, fmt, opts):
    """preview.mp4 (mp4v; MJPG .avi where mp4 cannot be written), atomically."""
    width, height = clip.size
    frame_width = 2 * width if opts.preview == "side" else width
    fps = opts.preview_fps or clip.fps or 24.0
    background = outputs_module.new_background(height, width)
    for fourcc, name in (("mp4v", "preview.mp4"), ("MJPG", "preview.avi")):
        tmp = out / f".{Path(name).stem}-{os.getpid()}.tmp{Path(name).suffix}"
        writer = cv2.VideoWriter(io.opencv_path(tmp), cv2.VideoWriter_fourcc(*fourcc), float(fps), (frame_width, height))
        if writer.isOpened():
            break
        writer.release()
    else:
        return None
    try:
        for position, number in zip(clip.positions, clip.numbers):
            paths = frame_paths(out, number, fmt)
            alpha = io.read_grey(paths["alpha"], encoding="linear")
            if opts.preview == "side":
                pinhole = clip.read(position)[0]
                clip.forget_before(position + 1)
                matte = np.repeat(alpha[..., None], 3, axis=2)
                # the matte is a display value: encode it as drawn (not as a linear radiance)
                image = np.concatenate([io.linear_to_srgb8(pinhole),
                                        np.clip(np.rint(matte * 255.0), 0, 255).astype(np.uint8)], axis=1)
            else:
                fg = io.read_rgb(paths["foreground"], encoding="linear")
                image = io.linear_to_srgb8(outputs_module.composite_over(alpha, fg, background))
            writer.write(np.ascontiguousarray(image[..., ::-1]))
        writer.release()
        final = out / name
        os.replace(tmp, final)
        return final
    except BaseException:
        writer.release()
        try:
            tmp.unlink()
        except OSError:
            pass
        raise

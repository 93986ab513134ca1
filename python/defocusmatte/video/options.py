"""Options, constants and results of a video run."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import io
from .. import layers
from .. import pipeline


FORMATS = ("png", "exr")
PREVIEWS = ("side", "composite", "none")
PROPAGATE_MERGES = ("both", "paper")
ENCODINGS = ("auto", "srgb", "linear")
LAYER_KINDS = ("alpha", "foreground", "background", "rgba")  # stored as --format says (PNG or EXR)
OUTPUT_KINDS = (*LAYER_KINDS, "trimap", "alpha_sigma")  # (the last two always PNG)
FILTERED = "filtered"  # OUT/filtered/filtered_NNNN: the layers through their filters (when any is given)
STAGING = ".staging"
# What a video run may leave in its folder (the manifest of outputs.open_folder_in_place).
VIDEO_FILES = tuple(f"{kind}/*" for kind in (*OUTPUT_KINDS, "frames", FILTERED)) + (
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
    fg_filters: tuple = ()  # filters of the foreground layer (layers.LayerFilter or text such as "blur:2")
    bg_filters: tuple = ()  # ... of the background layer; either set: OUT/filtered/ holds each frame's composite
    recalibrate_every: int | None = None  # with no lens information: measure the radii again every N frames
    bayer: dict | None = None  # {sensor: pattern}: those image sequences hold Bayer mosaics (demosaiced on read)

    @property
    def filtered(self) -> bool:
        """True when the run writes OUT/filtered/ (a layer filter is given)."""
        return bool(self.fg_filters or self.bg_filters)

    def check(self) -> None:
        """Raise ValueError for unusable values."""
        for f in (*self.fg_filters, *self.bg_filters):
            if not isinstance(f, layers.LayerFilter):
                layers.parse_filter(f)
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
        if self.recalibrate_every is not None and not _is_count(self.recalibrate_every, 1):
            raise ValueError(f"recalibrate_every must be an integer >= 1, got {self.recalibrate_every!r}")
        if self.bayer is not None:
            from .. import bayer
            bayer.check_sensor_patterns(self.bayer)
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
        from .files import frame_paths
        return frame_paths(self.out, number, self.format)

    def read_alpha(self, number):
        """The alpha matte (H, W) of one frame, read from disk."""
        return io.read_grey(self.paths(number)["alpha"], encoding="linear")

    def alphas(self):
        """All alpha mattes of the range, (N, H, W)."""
        return np.stack([self.read_alpha(n) for n in self.numbers])



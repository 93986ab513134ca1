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
    OUT/filtered/filtered_0000.png     16-bit linear RGB: the layers through ``fg_filters`` / ``bg_filters``,
                                       composited (only when a filter is given; written once every frame is done)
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
    (:mod:`defocusmatte.video.cluster`) pull them in parallel, each solve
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

from .options import ENCODINGS, FILTERED, FORMATS, FrameResult, OUTPUT_KINDS, PREVIEWS, PROPAGATE_MERGES, STAGING, TemporalOptions, VIDEO_FILES, VIDEO_SOLVE, VideoOptions, VideoResult  # noqa: F401
from .streams import ArrayStream, Clip, ImageSequence, VideoFile, open_stream, open_streams, parse_frame_range  # noqa: F401
from .frame import background_fill, background_seen, estimate, initial_background, propagated_trimap, pull_frame, solve_from  # noqa: F401
from .run import pull_video  # noqa: F401
from .worker import FrameOutcome, FrameTask, run_frame_task  # noqa: F401
from .files import _write_frame, frame_done, frame_paths  # noqa: F401
from .executors import available_cores  # noqa: F401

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

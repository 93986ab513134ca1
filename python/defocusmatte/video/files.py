"""Per-frame output files, written atomically (staging folder, then rename)."""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path


from .. import io
from ..outputs import write_json_atomic as _write_json_atomic  # noqa: F401  (run.py imports it from here)
from ..outputs import report_json, write_matte_images

from .options import LAYER_KINDS, OUTPUT_KINDS, STAGING


def frame_paths(out, number, fmt="png"):
    """The files of frame `number` in output folder `out` (a dict kind -> Path)."""
    out = Path(out)
    ext = "exr" if fmt == "exr" else "png"
    paths = {kind: out / kind / f"{kind}_{number:04d}.{ext}" for kind in LAYER_KINDS}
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
        staged = _stage_images(stage, fmt, arrays)
        staged["report"] = stage / final["report"].name
        staged["report"].write_text(report_json(report))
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


def _stage_images(stage, fmt, arrays):
    """The frame's images, written into `stage` by the one matte-image writer
    (`outputs.write_matte_images`, cpp/io/matte_images.h) under its names
    (alpha.png or alpha.exr, ...); returns {kind: staged file}.  No pinhole:
    a video frame has no preview.png."""
    write_matte_images(stage, arrays["alpha"], arrays["foreground"], arrays["background"], arrays["alpha_sigma"],
                       None, arrays["trimap"], layers=fmt)
    return {kind: stage / f"{kind}.{fmt if kind in LAYER_KINDS else 'png'}" for kind in OUTPUT_KINDS}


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

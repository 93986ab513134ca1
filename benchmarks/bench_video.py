"""Video benchmark: frames per minute locally and on a Dask cluster, and the
background-from-adjacent-frames option against the default.

    .venv/bin/python benchmarks/bench_video.py [--quick] [--frames N] [--max-iterations K]

Writes ``benchmarks/_results/video.md`` (a BENCHMARKS.md section) and prints
it.  ``run(quick)`` returns the section body, for ``run_all.py``.

The clip: ``synth.render_clip`` at 320 x 240, the hair foreground moving
3 px per frame over a static textured background (static camera: what
background-from-adjacent-frames assumes), the filter renderer, noise-free,
the default camera (r_F = r_B ~ 6.7 px); written as 16-bit PNG sequences,
which every run reads (workers read their own frames).  Every run pulls
the same frames with the same options, unassisted (automatic trimaps).
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import common  # noqa: E402
from common import RESULTS_DIR, SKIPPED, fmt, log, now, provenance, table  # noqa: E402

from defocusmatte import io, metrics, pipeline, solver, synth, trimap, video  # noqa: E402

TITLE = "Video: frames per minute, local workers and a Dask cluster"
HEIGHT, WIDTH = 240, 320
FG_VELOCITY = (3.0, 0.0)
SEED = 7
BAR_FRAMES = 30
BAR_SECONDS = 120.0        # the video bar: 30 frames in under 2 minutes
SPEED_BAR_SECONDS = 40.0   # issue 16's: the same 30 frames with two local processes in at most 40 s


def _clip(n_frames, camera):
    return list(synth.render_clip(n_frames, HEIGHT, WIDTH, camera, seed=SEED, renderer="filter",
                                  fg_velocity_px=FG_VELOCITY, bg_velocity_px=(0.0, 0.0)))


def _write_sequences(folder, frames):
    for frame in frames:
        for name, image in zip(("pinhole", "foreground", "background"), frame.sensors):
            io.write_image(folder / f"{name}_{frame.index:04d}.png", image, bits=16)
    return [str(folder / f"{name}_%04d.png") for name in ("pinhole", "foreground", "background")]


def _run(patterns, out, radii, solve, **kw):
    temporal = kw.pop("temporal", None) or video.TemporalOptions()
    opts = video.VideoOptions(pull=pipeline.PullOptions(solve=dict(solve)), temporal=temporal, quiet=True,
                              preview="none", **kw)
    t0 = time.perf_counter()
    result = video.pull_video(*patterns, out, rf=radii[0], rb=radii[1], options=opts)
    return result, time.perf_counter() - t0


def _sads(result, frames):
    return [metrics.sad(result.read_alpha(n), frames[n].scene.alpha) for n in result.numbers]


def _b0_errors(frames, radii, k, solve):
    """Mean |B0 - B_gt| over each frame's unknown region, without / with the fill."""
    rf, rb = radii
    temporal = video.TemporalOptions(background_frames=k)
    tris = [trimap.trimap_from_defocus(*f.sensors, rf, rb) for f in frames]
    seen = [video.background_seen(f.sensors, rf, rb, temporal=temporal) for f in frames]
    rows = []
    for t, frame in enumerate(frames):
        neighbours = [(frames[s].sensors[0], seen[s]) for s in range(max(0, t - k), min(len(frames), t + k + 1))
                      if s != t]
        unknown = tris[t] == trimap.UNKNOWN
        _, _, plain, _ = video.initial_background(frame.sensors, tris[t], rf, rb, [], solve_options=solve)
        _, _, filled_b, filled = video.initial_background(frame.sensors, tris[t], rf, rb, neighbours,
                                                          solve_options=solve)
        truth = frame.scene.background
        rows.append((float(np.abs(plain - truth)[unknown].mean()), float(np.abs(filled_b - truth)[unknown].mean()),
                     float(filled[unknown].mean())))
    return rows


def _bar_run(tmp, camera, radii, solve, quick):
    """The bar, run rather than extrapolated: 30 frames, 2 local processes."""
    label = "- 30 frames of 320×240 in under 2 minutes (2 local processes, the defaults)"
    if quick or common.over_budget():
        return f"{label}: {SKIPPED}" + (" (--quick)." if quick else ".")
    log("video: the 30-frame bar run")
    frames = _clip(BAR_FRAMES, camera)
    folder = tmp / "bar"
    folder.mkdir()
    patterns = _write_sequences(folder, frames)
    result, wall = _run(patterns, folder / "out", radii, solve, jobs=2)
    sad = float(np.mean(_sads(result, frames)))
    return (f"{label}: {wall:.1f} s ({result.report['frames_per_minute']:.2f} frames/min, mean SAD "
            f"{sad:.3f}) → {'**met**' if wall < BAR_SECONDS else '**not met**'}.\n"
            f"- Issue 16's bar, the same run in ≤ {SPEED_BAR_SECONDS:g} s: {wall:.1f} s → "
            f"{'**met**' if wall <= SPEED_BAR_SECONDS else '**not met**'}.")


def _background_from_neighbours(patterns, tmp, frames, radii, solve, k, base):
    """The section's lines on `video.TemporalOptions.background_frames` (K = `k`), against the
    default 2-process run `base`."""
    lines = []
    log("video: background from adjacent frames")
    result, wall = _run(patterns, tmp / "outb", radii, solve, jobs=2,
                        temporal=video.TemporalOptions(background_frames=k))
    with_bg = _sads(result, frames)
    without = _sads(base, frames)
    b0 = _b0_errors(frames, radii, k, solve)
    # the option's code path (a given start seeding every level) with nothing filled: how much
    # of the difference is the path itself (the solve amplifies rounding-level changes of its start)
    log("video: the same path with nothing filled")
    temporal = video.TemporalOptions(background_frames=k)
    nofill = []
    for frame in frames:
        empty = [(frame.sensors[0], np.zeros(frame.sensors[0].shape[:2], bool))]
        pulled = video.pull_frame(*frame.sensors, rf=radii[0], rb=radii[1],
                                  options=pipeline.PullOptions(solve=dict(solve)), temporal=temporal,
                                  neighbours=empty)
        nofill.append(metrics.sad(pulled.pull.alpha, frame.scene.alpha))
    filled = [f["temporal"]["background_filled_share"] for f in result.frames]
    lines += [f"### Background from adjacent frames (K = {k})", "",
              "B0 = the solver's initial background; without the option it is the background-focused "
              "sensor in the unknown region, painted behind definite foreground; with it, where frames "
              f"t−{k}..t+{k} saw definite background (their automatic trimap says 0), the mean of their "
              "pinhole values. 'B0 error' = mean |B0 − B_gt| over the frame's unknown region; 'filled' = "
              "share of the unknown region filled from neighbours. SAD: the default run above; the option's own "
              "code path (`video.solve_from`: a given start seeding every coarse-to-fine level, "
              "`start_at_every_level`) with nothing filled, one frame at a time in this process; the option (2 processes). "
              "The middle column shows how much of a difference is noise: the solve amplifies "
              "rounding-level changes of its start.", ""]
    b0_rows = [(n, a, b, s, w, y, x)
               for n, ((a, b, s), w, y, x) in enumerate(zip(b0, without, nofill, with_bg))]
    b0_rows.append(("mean", np.mean([r[0] for r in b0]), np.mean([r[1] for r in b0]),
                    np.mean([r[2] for r in b0]), np.mean(without), np.mean(nofill), np.mean(with_bg)))
    lines += [table(["frame", "B0 error, default", "B0 error, from neighbours", "filled",
                     "SAD, default", "SAD, same path, nothing filled", "SAD, from neighbours"], b0_rows), ""]
    lines.append(f"- Frames per minute with the option: {fmt(result.report['frames_per_minute'])} "
                 f"(default: {fmt(base.report['frames_per_minute'])}); mean filled share "
                 f"in the run {fmt(float(np.mean(filled)))}.")
    return lines


def run(quick=False, n_frames=None, max_iterations=None):
    """The section body (markdown)."""
    n_frames = n_frames or (2 if quick else 6)
    solve = {} if max_iterations is None else {"max_iterations": int(max_iterations)}
    if quick and max_iterations is None:
        solve = {"max_iterations": 10}
    k = 2
    camera = synth.Camera()
    radii = camera.radii()
    cores = video.available_cores()
    frames = _clip(n_frames, camera)
    from defocusmatte import _core
    core_stamp = os.stat(_core.__file__).st_mtime_ns  # others may rebuild the core during a long run
    lines = [
        f"Clip: `synth.render_clip`, {n_frames} frames of {WIDTH}×{HEIGHT}, hair foreground moving "
        f"{FG_VELOCITY[0]:g} px per frame over a static textured background, filter renderer, noise-free, "
        f"r_F / r_B = {radii[0]:.2f} / {radii[1]:.2f} px; read from 16-bit PNG sequences. Unassisted "
        f"(automatic trimaps), post-processed; solver options: pull's with the video preset "
        f"`video.VIDEO_SOLVE` ({common.options_text(video.VIDEO_SOLVE)})"
        f"{'' if not solve else ', and ' + common.options_text(solve)}. "
        f"{cores} cores. 'frames/min' = frames pulled ÷ wall time of the run (worker start-up included, "
        f"preview not written). One run at a time; other work on the machine shows in the load average "
        f"above.", ""]
    rows, results = [], {}
    with tempfile.TemporaryDirectory(prefix="bench_video_") as tmp:
        tmp = Path(tmp)
        patterns = _write_sequences(tmp, frames)
        # pull's own stopping rules instead of the video preset (video.VIDEO_SOLVE)
        defaults = solver.SolveOptions()
        pull_stopping = {key: getattr(defaults, key) for key in video.VIDEO_SOLVE}
        configs = [("1 process, all cores per frame", {"jobs": 1}, {}),
                   (f"2 local processes ({max(1, cores // 2)} thread each)", {"jobs": 2}, {}),
                   (f"2 local processes, pull's stopping rules ({common.options_text(pull_stopping)}) instead of "
                    f"VIDEO_SOLVE", {"jobs": 2}, pull_stopping)]
        for label, kw, extra in configs:
            if common.over_budget():
                rows.append((f"{label}: {SKIPPED}", n_frames, None, None, None, None, None))
                continue
            log(f"video: {label}")
            result, wall = _run(patterns, tmp / f"out{len(results)}", radii, {**solve, **extra}, **kw)
            results[label] = result
            rows.append((label, n_frames, wall, result.report["frames_per_minute"],
                         result.report["solve_seconds_per_frame"], result.report["iterations"]["mean"],
                         float(np.mean(_sads(result, frames)))))
        bar_line = _bar_run(tmp, camera, radii, solve, quick)
        log("video: LocalCluster(n_workers=2, threads_per_worker=1)")
        from dask.distributed import LocalCluster
        base_label = configs[1][0]
        if common.over_budget() or base_label not in results:
            lines += [table(["run", "frames", "wall s", "frames/min", "solve s per frame", "iterations per frame",
                             "mean SAD"], rows), "", bar_line, f"- Dask cluster and background-from-neighbours "
                      f"runs: {SKIPPED}.", ""]
            return "\n".join(lines) + "\n"
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster:
            label = f"Dask LocalCluster, 2 workers × 1 task ({max(1, cores // 2)} solver thread each)"
            result, wall = _run(patterns, tmp / "outd", radii, solve, scheduler=cluster.scheduler_address,
                                threads=max(1, cores // 2))
            results[label] = result
            rows.append((label, n_frames, wall, result.report["frames_per_minute"],
                         result.report["solve_seconds_per_frame"], result.report["iterations"]["mean"],
                         float(np.mean(_sads(result, frames)))))
        same = all(np.array_equal(results[label].read_alpha(n), results[base_label].read_alpha(n))
                   for n in range(n_frames))
        lines += [table(["run", "frames", "wall s", "frames/min", "solve s per frame", "iterations per frame",
                         "mean SAD"], rows), ""]
        lines.append(f"- Dask alphas identical to the 2-process run (both {max(1, cores // 2)} solver "
                     f"thread(s) per frame): {fmt(same)}.")
        lines.append(f"- Video preset `VIDEO_SOLVE` ({common.options_text(video.VIDEO_SOLVE)}) against pull's "
                     f"stopping rules: the first two rows against the third.")
        lines.append(bar_line)
        lines.append("")

        if common.over_budget():
            lines.append(f"- Background from adjacent frames: {SKIPPED}.")
            return "\n".join(lines) + "\n"
        lines += _background_from_neighbours(patterns, tmp, frames, radii, solve, k, results[base_label])
    if os.stat(_core.__file__).st_mtime_ns != core_stamp:
        lines.append("- **The core library was rebuilt during this run: its numbers mix two builds; run it "
                     "again.**")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 frames, max_iterations 10")
    parser.add_argument("--frames", type=int, default=None, help="frames in the clip (default 6; quick 4)")
    parser.add_argument("--max-iterations", type=int, default=None, help="solver max_iterations (default: "
                                                                         "the solver's)")
    args = parser.parse_args(argv)
    started = now()
    load = os.getloadavg()[0]
    clock = time.monotonic()
    body = run(quick=args.quick, n_frames=args.frames, max_iterations=args.max_iterations)
    seconds = time.monotonic() - clock
    command = " ".join([".venv/bin/python", "benchmarks/bench_video.py", *(argv if argv is not None else sys.argv[1:])])
    mode = " (--quick: 2 frames, 10 iterations)" if args.quick else ""
    text = (f"## {TITLE}{mode}\n\n<a id=\"video\"></a>\n\n{provenance(command, started, seconds, load)}\n\n"
            f"{body.strip()}\n")
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    (RESULTS_DIR / "video.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

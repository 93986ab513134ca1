"""The run: `pull_video` and its loop over frames, the run report and the preview."""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import json
import os
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from .. import io
from .. import layers
from .. import outputs as outputs_module
from .. import pipeline
from ..bayer import SENSOR_NAMES

from .options import FILTERED, STAGING, VIDEO_FILES, VIDEO_SOLVE, VideoOptions, VideoResult
from .streams import open_streams
from .files import _read_previous, _remove_frame, _write_frame, _write_json_atomic, frame_done, frame_paths
from .worker import FrameTask, run_frame_task
from .executors import _Bar, _InlineExecutor, _ProcessExecutor, _StopOnInterrupt, available_cores


def _options_report(opts, threads, executor):
    pull = dataclasses.asdict(dataclasses.replace(opts.pull, progress=None))
    pull.pop("progress", None)
    return {"pull": pull, "temporal": dataclasses.asdict(opts.temporal), "format": opts.format,
            "preview": opts.preview, "encoding": opts.encoding, "resume": opts.resume,
            "filters": {"foreground": [_filter_text(f) for f in opts.fg_filters],
                        "background": [_filter_text(f) for f in opts.bg_filters]},
            "execution": {"mode": executor.mode, "jobs": opts.jobs,
                          "parallel_frames": 1 if opts.temporal.sequential else executor.slots,
                          "threads_per_frame": threads, "scheduler": opts.scheduler,
                          "shared": getattr(executor, "shared", True),
                          "sequential": opts.temporal.sequential}}


def _filter_text(f):
    f = f if isinstance(f, layers.LayerFilter) else layers.parse_filter(f)
    return f.name if f.name == "desaturate" else f"{f.name}:{f.value:g}"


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
        Blur radii (px); or give `camera`; with neither, they are measured
        on the clip's first frame (`defocusmatte.calibrate`) and report.json's
        ``camera`` holds what was found.
    camera : dict or Camera, optional
        CAMERA.json contents (the radii follow from Eq. 2).  With
        ``options.pull.align`` the clip is registered once, on the frame
        its radii come from (`calibrate.register`), and every frame applies
        that registration (report.json's ``camera`` holds it).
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
    estimate = rf is None and rb is None and camera is None
    if opts.recalibrate_every is not None and not estimate:
        raise ValueError("recalibrate_every re-measures the radii: give no rf / rb / camera with it")
    if not estimate:
        rf, rb, camera = pipeline.resolve_radii(rf, rb, camera)
    sources = (pinhole, foreground, background)
    inputs = [str(p) for p in sources if isinstance(p, (str, os.PathLike))]
    state = outputs_module.check_output_folder(out, kind="video", owned=VIDEO_FILES, inputs=inputs,
                                               overwrite=opts.overwrite, resume=opts.resume)
    if opts.bayer is None and camera is not None:  # a CAMERA.json from calibrate --bayer names its raw sensors
        opts.bayer = pipeline.camera_dict(camera).get("bayer")
        opts.check()
    if opts.bayer:  # (the trimap allows for the aliasing a demosaic leaves in the background image)
        opts.pull.trimap = dataclasses.replace(opts.pull.trimap, demosaiced=True)
    clip = open_streams(pinhole, foreground, background, frames=frames, encoding=opts.encoding, bayer=opts.bayer)
    try:
        width, height = clip.size
        if min(width, height) < 8:
            raise ValueError(f"the frames are too small ({width}x{height})")
        if estimate:  # the paper calibrates once per rig set-up: here once per clip (or every N frames)
            schedule = _calibrations(clip, opts.recalibrate_every, opts.pull.align, opts.pull.mirror)
        else:
            schedule = [ClipCalibration(clip.positions[0], rf, rb, camera)]
            if opts.pull.align:
                schedule = [_registered(clip, schedule[0], opts.pull.mirror)]
            schedule = [_with_measured_pinhole_blur(clip, schedule[0], opts.pull)]
        if opts.pull.align:  # each calibration's camera holds its registration (a mirror's flip included)
            opts.pull = dataclasses.replace(opts.pull, align=False, mirror=None)
        for c in schedule:
            pipeline.check_radii(c.rf, c.rb, (height, width))  # the same limits as a single pull
        if state == "previous" and not opts.resume:  # replace a previous run whole, at the end
            with outputs_module.atomic_folder(out, kind="video", owned=VIDEO_FILES, inputs=inputs,
                                              overwrite=True) as staging:
                result = _run(clip, schedule, staging, opts, on_frame, sources)
            result.out = Path(out)
            return result
        folder = outputs_module.open_folder_in_place(out, kind="video", owned=VIDEO_FILES, inputs=inputs,
                                                     resume=opts.resume)
        return _run(clip, schedule, folder, opts, on_frame, sources)
    finally:
        clip.close()


#: A re-check replaces the clip's radii only when one moves by more than this share, or by more than three
#: times the two estimates' combined uncertainty where `calibrate` gives one: within that the estimates' own
#: scatter (a few % on small frames) would only make the frames flicker.
RECALIBRATE_TOLERANCE = 0.05


@dataclass
class ClipCalibration:
    """The radii (and CAMERA.json) the frames from clip position `start` on are pulled with; `checked`:
    the positions whose re-check kept them."""

    start: int
    rf: float
    rb: float
    camera: dict | None
    checked: list = field(default_factory=list)
    pinhole_blur: dict | None = None  # the pinhole's background blur measured on `start`'s frame (or None)


def _calibrations(clip, every, align=False, mirror=None):
    """The radii measured on the clip's first frame and, with `every`, re-checked on every `every`-th
    frame to be pulled: a check that moves r_F or r_B past RECALIBRATE_TOLERANCE (or the estimates'
    uncertainty) starts a new ClipCalibration from its frame on.  With `align` or `mirror` (PullOptions'),
    the radii are measured on the frame registered (or flipped) as `pull` does it before its own estimate
    (`pipeline.registered_images`), not on the misaligned sensors; with `align` the calibration's camera
    keeps that registration, which every frame of its stretch then applies (the paper registers once
    per rig set-up)."""
    def measure(position):
        images = pipeline.check_sensor_images(*clip.read(position))
        images, registration, _ = pipeline.registered_images(images, None, None, None, align, mirror)
        rf, rb, found = pipeline.resolve_radii(None, None, None, images=images, registration=registration)
        return ClipCalibration(position, rf, rb, {**found, **registration} if align else found)

    def moved(found, current, key):
        a, b = found.camera[key], current.camera[key]
        spread = [f.get("uncertainty") for f in (found.camera["fit"][key], current.camera["fit"][key])]
        tolerance = RECALIBRATE_TOLERANCE * b
        if None not in spread:
            tolerance = max(tolerance, 3.0 * float(np.hypot(*spread)))
        return abs(a - b) > tolerance

    schedule = [measure(clip.positions[0])]
    for position in (clip.positions[every::every] if every else []):
        found, current = measure(position), schedule[-1]
        if moved(found, current, "rf_px") or moved(found, current, "rb_px"):
            schedule.append(found)
        else:
            current.checked.append(position)
    return schedule


def _camera_of(calibration):
    """`calibration`'s CAMERA.json as a new dict: its camera, or its radii as ``rf_px`` / ``rb_px``."""
    if calibration.camera is not None:
        return pipeline.camera_dict(calibration.camera)
    return {"rf_px": calibration.rf, "rb_px": calibration.rb}


def _registered(clip, calibration, mirror):
    """`calibration` (radii given, not measured) with the registration of its first frame
    (`calibrate.register`, `mirror` as there) in its camera, for every frame of the clip to apply."""
    from ..calibrate import register
    images = pipeline.check_sensor_images(*clip.read(calibration.start))
    registration = register(*images, radius=max(calibration.rf, calibration.rb), mirror=mirror)
    return dataclasses.replace(calibration, camera={**_camera_of(calibration), **registration})


def _with_measured_pinhole_blur(clip, calibration, options):
    """`calibration` (radii given, not measured) with the pinhole's own background blur that `pull` would
    take on its first frame (`pipeline.measured_pinhole_blur`) in its camera, for every frame of the clip
    to take (the paper calibrates once per rig set-up); unchanged where the camera or `options`
    (PullOptions) give that blur (`pipeline.pinhole_blur_is_given`)."""
    camera = _camera_of(calibration)
    if pipeline.pinhole_blur_is_given(camera, options):
        return calibration
    images = pipeline.check_sensor_images(*clip.read(calibration.start))
    images, registration, _ = pipeline.registered_images(images, calibration.rf, calibration.rb, camera, False)
    given = pipeline.real_camera_solve_options(options.solve, camera).get("pinhole_bg_radius", 0.0)
    value, report = pipeline.measured_pinhole_blur(images, calibration.rb, given, registration)
    return dataclasses.replace(calibration, camera={**camera, "pinhole_bg_radius_px": value}, pinhole_blur=report)


def _calibration_at(schedule, position):
    return [c for c in schedule if c.start <= position][-1]


def _make_executor(opts, sequential):
    cores = available_cores()
    if opts.scheduler is not None:
        from .cluster import ClusterExecutor
        threads = opts.threads or 1
        return ClusterExecutor(opts.scheduler, shared=opts.shared,
                                           timeout=opts.connect_timeout), threads
    if sequential or opts.jobs == 1:
        return _InlineExecutor(), opts.threads or cores
    threads = opts.threads or max(1, cores // opts.jobs)
    return _ProcessExecutor(opts.jobs, threads), threads


@dataclass
class _Progress:
    """What the run has done so far."""

    reports: dict  # number -> frame report (resumed or pulled)
    skipped: list  # numbers whose outputs a resumed run found done
    computed: list = field(default_factory=list)  # numbers pulled by this run, in the order they finished
    recent: dict = field(default_factory=dict)  # sequential modes: number -> matte arrays of recent frames
    error: BaseException | None = None  # the first failed frame's error


def _resumed(clip, out, opts):
    """A `_Progress` holding, with ``resume``, the reports of the frames already done."""
    progress = _Progress(reports={}, skipped=[])
    for number in clip.numbers:
        if opts.resume and frame_done(out, number, opts.format):
            try:
                progress.reports[number] = json.loads(frame_paths(out, number, opts.format)["report"].read_text())
                progress.skipped.append(number)
            except (OSError, ValueError):
                pass  # an unreadable report: pull the frame again
    return progress


def _collect(future, number, progress, out, opts, bar, on_frame):
    """One finished frame task: its files written (unless the worker did), its report kept; a failure is
    recorded in `progress` and whatever the frame left is removed."""
    fmt, temporal = opts.format, opts.temporal
    try:
        outcome = future.result()
    except Exception as e:  # a failed frame (or a crashed worker): stop
        if progress.error is None:
            progress.error = e
        if not frame_done(out, number, fmt):
            _remove_frame(out, number, fmt)
        return
    if not outcome.written:
        _write_frame(out, number, fmt, outcome.arrays, outcome.report)
    if temporal.sequential:
        progress.recent[number] = outcome.arrays
        for old in [n for n in progress.recent if n < number - max(1, temporal.background_frames)]:
            del progress.recent[old]
    progress.reports[number] = outcome.report
    progress.computed.append(number)
    bar.update()
    if on_frame is not None:
        on_frame(outcome.report)


def _dispatch(clip, todo, make_task, executor, progress, in_flight, out, opts, bar, stop, on_frame):
    """Submits the frames at `todo` positions, at most as many at once as the executor has slots (one in the
    sequential modes), until all are done, one failed, or Ctrl-C asked to stop.  `in_flight` (future ->
    number, filled here) holds the frames still running when a second Ctrl-C (KeyboardInterrupt) cuts the
    loop short."""
    limit = 1 if opts.temporal.sequential else max(1, executor.slots)
    queue = list(todo)
    while queue or in_flight:
        while queue and len(in_flight) < limit and not stop.requested and progress.error is None:
            position = queue.pop(0)
            task = make_task(position)
            in_flight[executor.submit(run_frame_task, task)] = task.number
            clip.forget_before(position - opts.temporal.background_frames)
        if not in_flight:
            break
        done, _ = cf.wait(list(in_flight), return_when=cf.FIRST_COMPLETED)
        for future in done:
            _collect(future, in_flight.pop(future), progress, out, opts, bar, on_frame)
        if stop.requested and not in_flight:
            break


def _run(clip, schedule, out, opts, on_frame, sources):
    fmt = opts.format
    sequential = opts.temporal.sequential
    shutil.rmtree(out / STAGING, ignore_errors=True)  # left by a killed run
    progress = _resumed(clip, out, opts)
    todo = [p for p, n in zip(clip.positions, clip.numbers) if n not in progress.reports]
    say = (lambda m: None) if opts.quiet else (lambda m: print(f"defocusmatte video: {m}", file=sys.stderr))

    executor, threads = _make_executor(opts, sequential)
    status = "complete"
    started = time.perf_counter()
    try:
        shared = getattr(executor, "check_shared", lambda paths: True)(
            [str(out)] + [p for p in clip.refs(clip.positions[0]) if isinstance(p, str)])
        pull_opts = dataclasses.replace(opts.pull, progress=None,
                                        solve={**(opts.pull.solve or {}), "num_threads": threads})
        def make_task(position):
            c = _calibration_at(schedule, position)
            return _task(clip, position, c.rf, c.rb, c.camera, pull_opts, opts, out, shared, shared, sequential,
                         progress.recent, executor.mode)
        bar = _Bar(len(todo), len(progress.skipped), opts.quiet)
        in_flight = {}
        with _StopOnInterrupt(bar.write if not opts.quiet else (lambda m: None)) as stop:
            try:
                _dispatch(clip, todo, make_task, executor, progress, in_flight, out, opts, bar, stop, on_frame)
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
            if progress.error is not None:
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
    return _finish(clip, schedule, out, opts, progress, wall, status, threads, executor, sources, say)


def _finish(clip, schedule, out, opts, progress, wall, status, threads, executor, sources, say):
    """The run's closing outputs (filtered frames, the preview, report.json) and its result or exception."""
    fmt = opts.format
    if status == "complete" and opts.filtered:
        _write_filtered(out, clip, fmt, opts)
    preview = None
    if status == "complete" and opts.preview != "none":
        preview = _write_preview(out, clip, fmt, opts)
    first = schedule[0]
    report = _run_report(clip, first.rf, first.rb, progress.reports, progress.computed, progress.skipped, wall,
                         status, progress.error, opts, threads, executor, sources, preview)
    report["camera"] = first.camera  # CAMERA.json as given, or what calibrate measured on the first frame
    report["pinhole_blur"] = first.pinhole_blur  # the pinhole's blur measured on the first frame, if it was
    if opts.recalibrate_every is not None:  # each re-measured stretch of the clip, from its first frame on
        report["calibrations"] = [{"frame": clip.all_numbers[c.start], "rf_px": c.rf, "rb_px": c.rb,
                                   "camera": c.camera, "checked": [clip.all_numbers[p] for p in c.checked]}
                                  for c in schedule]
    _write_json_atomic(out / "report.json", report)
    result = VideoResult(out=out, numbers=list(clip.numbers), computed=sorted(progress.computed),
                         skipped=progress.skipped,
                         frames=[progress.reports[n] for n in clip.numbers if n in progress.reports],
                         report=report, preview=preview, status=status, format=fmt)
    if progress.error is not None:
        raise progress.error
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
                     limit_threads=None if mode == "inline" else pull_opts.solve["num_threads"],
                     bayer=tuple((opts.bayer or {}).get(n) for n in SENSOR_NAMES))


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


def _filtered_frame(paths, opts):
    """One frame's layers through the run's filters, composited (linear)."""
    alpha = io.read_grey(paths["alpha"], encoding="linear")
    foreground = io.read_rgb(paths["foreground"], encoding="linear")
    background = io.read_rgb(paths["background"], encoding="linear")
    return layers.filtered_composite(alpha, foreground, background, opts.fg_filters, opts.bg_filters)


def _write_filtered(out, clip, fmt, opts):
    """OUT/filtered/filtered_NNNN (the sequences' format, linear) for every frame of the range; each file
    atomic, made from the frame's written layers (so a resumed run's frames get them too)."""
    folder = Path(out) / FILTERED
    folder.mkdir(exist_ok=True)
    bits = 32 if fmt == "exr" else 16
    for number in clip.numbers:
        image = _filtered_frame(frame_paths(out, number, fmt), opts)
        io.write_image(folder / f"{FILTERED}_{number:04d}.{fmt}", image, bits=bits, encoding="linear")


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
            elif opts.filtered:  # the filtered layers, as OUT/filtered/ holds them
                image = io.linear_to_srgb8(_filtered_frame(paths, opts))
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

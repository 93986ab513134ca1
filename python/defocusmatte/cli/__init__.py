"""The ``defocusmatte`` command: pull, calibrate, composite, refocus, synth, demo and video.

Every sub-command only parses its arguments and calls the library.  Bad input
gives one line on stderr and exit code 2; Ctrl-C exits 130.  An output is
either written whole or not at all, and nothing at ``--out`` that the tool did
not write is ever removed (`defocusmatte.outputs`); ``--out`` is checked before
any work starts.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
from pathlib import Path

import numpy as np

from ..bayer import SENSOR_NAMES
from .arguments import UsageError, _version, bayer_argument, build_parser, mirror_argument

__all__ = ["main", "UsageError", "mirror_argument", "bayer_argument"]


def _print_error(text):
    """One line on stderr; paths with any bytes (surrogate-escaped) survive."""
    sys.stderr.flush()
    try:
        sys.stderr.buffer.write(os.fsencode(text) + b"\n")
        sys.stderr.buffer.flush()
    except (AttributeError, ValueError):  # a text-only stream (e.g. a test's capture)
        print(text.encode("utf-8", "backslashreplace").decode("utf-8"), file=sys.stderr)


def _input_file(path, what):
    """`path` as a Path, or UsageError naming `what` if it is not a file."""
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"{what} not found: {path}" if not path.exists() else f"{what} is not a file: {path}")
    return path


def _file_record(path):
    """{path, bytes, sha256} of an input file, for report.json."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return {"path": os.fsdecode(path), "bytes": Path(path).stat().st_size, "sha256": digest.hexdigest()}


class _Progress:
    """Stage display on stderr (tqdm); silent with --quiet or off a terminal."""

    def __init__(self, stages, quiet):
        self.bar = None
        self.started = False
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=len(stages), desc="defocusmatte", unit="stage", leave=False,
                            file=sys.stderr)

    def __call__(self, stage):
        """Marks the previous stage done and shows `stage` as running."""
        if self.bar is not None:
            if self.started:
                self.bar.update(1)
            self.started = True
            self.bar.set_postfix_str(stage)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _encoding(args):
    return "linear" if args.linear else "srgb" if args.srgb else "auto"


def _bayer_patterns(args, camera=None):
    """{sensor: pattern} of the raw sensors: --bayer (a bare pattern is all three's), else the camera
    file's ``bayer`` key ({sensor: pattern})."""
    given = getattr(args, "bayer", None) or []
    if not given and camera and "bayer" in camera:
        from ..bayer import check_sensor_patterns
        try:
            return check_sensor_patterns(camera["bayer"])
        except ValueError as e:
            raise UsageError(f"the camera file's bayer: {e}") from None
    out = {}
    for sensor, pattern in given:
        for name in SENSOR_NAMES if sensor is None else (sensor,):
            out[name] = pattern
    return out


def _read_images(args, camera=None):
    """The three sensor images as linear float32 H x W x 3; a raw sensor's mosaic demosaiced."""
    from .. import bayer, io
    enc = _encoding(args)
    patterns = _bayer_patterns(args, camera)
    images = []
    for name in SENSOR_NAMES:
        path = _input_file(getattr(args, name), f"{name} image")
        if name in patterns:
            try:
                images.append(bayer.read_mosaic(path, patterns[name], encoding=enc, what=f"{name} image"))
            except ValueError as e:
                raise UsageError(str(e)) from None
            continue
        image = io.read_image(path, encoding=enc)
        if image.shape[2] not in (3, 4):
            hint = " (a raw mosaic? give --bayer PATTERN)" if image.shape[2] == 1 else ""
            raise UsageError(f"{name} image must be RGB, got {image.shape[2]} channel(s){hint}: {path}")
        images.append(np.ascontiguousarray(image[..., :3]))
    return images


def _read_camera(path):
    path = _input_file(path, "camera file")
    try:
        camera = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise UsageError(f"camera file {path} is not valid JSON ({e.msg if hasattr(e, 'msg') else e})")
    if not isinstance(camera, dict):
        raise UsageError(f"camera file {path} must hold a JSON object")
    return camera


def _read_trimap(path):
    from .. import io
    path = _input_file(path, "trimap")
    from ..trimap import read_trimap
    return read_trimap(io.read_image(path, encoding="linear"))  # a share of full scale, as the C++ reads it


def _memory_option(args):
    """The solver options --max-memory sets (None: the defaults)."""
    return None if args.max_memory is None else {"memory_limit_bytes": args.max_memory * 1e9}


def _pull_inputs(args):
    """The files `pull` reads (checked to exist), in report order."""
    names = [("pinhole", "pinhole image"), ("foreground", "foreground image"),
             ("background", "background image"), ("camera", "camera file"), ("trimap", "trimap")]
    return {k: _input_file(getattr(args, k), what) for k, what in names if getattr(args, k) is not None}


def _check_lens_arguments(args):
    """UsageError unless `pull` / `video` got --rf and --rb together, or --camera, or neither."""
    if args.camera is None and (args.rf is None) != (args.rb is None):
        raise UsageError("give --rf and --rb together, or --camera (or neither: the radii are then estimated)")
    if args.camera is not None and (args.rf is not None or args.rb is not None):
        raise UsageError("give either --rf/--rb or --camera, not both")


def run_pull(args):
    from .. import outputs, pipeline
    _check_lens_arguments(args)
    inputs = _pull_inputs(args)
    outputs.check_output_folder(args.out, inputs=inputs.values(), overwrite=args.overwrite)  # before the work
    camera = _read_camera(args.camera) if args.camera else None
    images = _read_images(args, camera)
    trimap = _read_trimap(args.trimap) if args.trimap else None
    if trimap is not None and trimap.shape != images[0].shape[:2]:
        raise UsageError(f"trimap is {trimap.shape[1]}x{trimap.shape[0]} but the images are "
                         f"{images[0].shape[1]}x{images[0].shape[0]}")
    progress = _Progress(["trimap", "solve", "post-process", "write"], args.quiet)
    options = pipeline.PullOptions(post_process=not args.no_post, progress=progress, align=args.align,
                                   mirror=dict(args.mirror) or None,
                                   second_pass=args.second_pass, solve=_memory_option(args))
    patterns = _bayer_patterns(args, camera)
    # (demosaiced sensors: the trimap allows for the aliasing a demosaic leaves in the background image)
    options.trimap.demosaiced = bool(patterns)
    try:
        result = pipeline.pull(*images, rf=args.rf, rb=args.rb, camera=camera, trimap=trimap,
                               options=options)
        progress("write")
        report = {"version": _version(),
                  "command": {"encoding": _encoding(args), "post_process": not args.no_post,
                              "second_pass": args.second_pass, "align": args.align, "rf": args.rf,
                              "rb": args.rb, "bayer": patterns or None},
                  "inputs": {k: _file_record(p) for k, p in inputs.items()}}
        outputs.write_matte_folder(args.out, result, images[0], extra_report=report,
                                   inputs=inputs.values(), overwrite=args.overwrite)
    finally:
        progress.close()
    if not args.quiet:
        print(f"matte written to {args.out} ({result.seconds['total']:.1f} s, "
              f"{result.solve.iterations} iterations, stopped: {result.solve.termination})")
    return 0


def run_calibrate(args):
    """CAMERA.json for the rig that took three images: its blur radii measured from them."""
    from .. import calibrate, outputs
    inputs = {k: _input_file(getattr(args, k), what) for k, what in
              (("pinhole", "pinhole image"), ("foreground", "foreground image"),
               ("background", "background image"), ("camera", "camera file")) if getattr(args, k) is not None}
    outputs.check_output_file(args.out, inputs=inputs.values(), overwrite=args.overwrite)  # before the work
    partial = _read_camera(args.camera) if args.camera else None
    images = _read_images(args, partial)
    if args.no_align and args.mirror:
        raise UsageError("--mirror needs the registration (drop --no-align)")
    camera = calibrate.calibrate(*images, partial, max_radius=args.max_radius, align=not args.no_align,
                                 mirror=dict(args.mirror))
    patterns = _bayer_patterns(args, partial)
    if patterns:
        camera["bayer"] = patterns  # so that pull --camera demosaics the same sensors
    outputs.write_json_atomic(args.out, camera)
    if not args.quiet:
        print(f"{args.out}: rf {camera['rf_px']:.2f} px, rb {camera['rb_px']:.2f} px, pinhole background blur "
              f"{camera['pinhole_bg_radius_px']:.2f} px")
    return 0


def run_composite(args):
    """The matte over a new background (or its own pulled one), each layer
    through its filters; sRGB unless --linear."""
    from .. import io, layers, outputs
    matte = Path(args.matte)
    over = _input_file(args.over, "background image") if args.over else None
    out = Path(args.out)
    suffix = out.suffix.lower()
    if args.linear and suffix in (".jpg", ".jpeg"):
        raise UsageError("--linear needs a 16-bit or float file (.png, .tif, .exr), not JPEG")
    outputs.check_output_file(out, inputs=[matte / n for n in outputs.MATTE_FILES] + [over],
                              overwrite=args.overwrite)
    alpha, foreground, background = _matte_layers(matte, need_background=over is None)
    if over is not None:
        background = io.read_rgb(over)
    if background.shape[:2] != alpha.shape:
        raise UsageError(f"the background is {background.shape[1]}x{background.shape[0]} but the matte is "
                         f"{alpha.shape[1]}x{alpha.shape[0]}; resize it first")
    image = layers.filtered_composite(alpha, foreground, background, args.fg_filter, args.bg_filter)
    _write_picture(out, image, args)
    return 0


def _write_picture(out, image, args):
    """An image for people to look at: sRGB unless --linear (EXR: always linear floats)."""
    from .. import io
    suffix = Path(out).suffix.lower()
    bits = 8 if suffix in (".jpg", ".jpeg") else 32 if suffix == ".exr" else 16
    encoding = "linear" if args.linear or bits == 32 else "srgb"
    io.write_image(out, image, bits=bits, encoding=encoding)
    if not args.quiet:
        print(f"{args.command} written to {out} ({'linear' if encoding == 'linear' else 'sRGB'}, {bits}-bit)")


def _matte_layers(matte, need_background=True):
    """(alpha, foreground, background or None) of a matte folder written by pull."""
    from .. import io, outputs
    alpha, foreground = outputs.read_matte_folder(matte)
    if not (Path(matte) / "background.png").is_file():
        if need_background:
            raise UsageError(f"{matte} has no background.png")
        return alpha, foreground, None
    return alpha, foreground, io.read_rgb(Path(matte) / "background.png", encoding="linear")


def run_refocus(args):
    """The pulled layers re-rendered with new blurs (synthetic depth of field):
    one image from a pull folder, or a sequence from a video folder (radii
    per frame as keyframes)."""
    from .. import layers, outputs
    matte = Path(args.matte)
    if (matte / "alpha").is_dir():
        return _refocus_video(args, matte)
    if not all(isinstance(r, float) for r in (args.rf, args.rb)):
        raise UsageError("radii per frame (FRAME:VALUE,...) need a video output folder as --matte")
    outputs.check_output_file(args.out, inputs=[matte / n for n in outputs.MATTE_FILES], overwrite=args.overwrite)
    if args.linear and Path(args.out).suffix.lower() in (".jpg", ".jpeg"):
        raise UsageError("--linear needs a 16-bit or float file (.png, .tif, .exr), not JPEG")
    image = layers.refocus(_matte_layers(matte), args.rf, args.rb, shift=args.shift, zoom=args.zoom)
    _write_picture(args.out, image, args)
    return 0


def _refocus_video(args, matte):
    """refocus_NNNN.png for every frame of a video output folder, into the folder --out."""
    import re

    from .. import io, layers, outputs, video
    numbers = sorted(int(m.group(1)) for p in (matte / "alpha").iterdir()
                     if (m := re.fullmatch(r"alpha_(\d+)\.(png|exr)", p.name)))
    if not numbers:
        raise UsageError(f"{matte} holds no video frames (alpha/alpha_NNNN.png)")
    fmt = "exr" if (matte / "alpha" / f"alpha_{numbers[0]:04d}.exr").is_file() else "png"
    owned = ("refocus_*.png",)
    outputs.check_output_folder(args.out, kind="refocus", owned=owned, inputs=[matte / "alpha"],
                                overwrite=args.overwrite)
    radius = lambda spec, n: spec(n) if callable(spec) else spec  # noqa: E731
    with outputs.atomic_folder(args.out, kind="refocus", owned=owned, inputs=[matte / "alpha"],
                               overwrite=args.overwrite) as staging:
        for n in numbers:
            paths = video.frame_paths(matte, n, fmt)
            frame = (io.read_grey(paths["alpha"], encoding="linear"),
                     io.read_rgb(paths["foreground"], encoding="linear"),
                     io.read_rgb(paths["background"], encoding="linear"))
            image = layers.refocus(frame, radius(args.rf, n), radius(args.rb, n), shift=args.shift,
                                   zoom=args.zoom)
            io.write_image(staging / f"refocus_{n:04d}.png", image, bits=16,
                           encoding="linear" if args.linear else "srgb")
    if not args.quiet:
        print(f"refocus: {len(numbers)} frames written to {args.out}")
    return 0


def run_demo(args):
    """Render a built-in thin-lens hair scene, pull its matte unassisted, report the error."""
    from .. import metrics, outputs, pipeline, synth
    out = Path(args.out)
    demo_files = ("inputs/*", "matte/*")
    outputs.check_output_folder(out, kind="demo", owned=demo_files, overwrite=args.overwrite)  # before the work
    pipeline.check_radii(args.radius, args.radius, (args.height, args.width))
    from .. import solver
    solve = _memory_option(args)
    solver.check_memory(args.height, args.width, 1.0, pipeline.real_camera_solve_options(solve),
                        radius=args.radius)  # before the scene is made
    scene = synth.hair_scene(args.height, args.width, seed=args.seed)
    camera = synth.camera_for_radius(args.radius)
    if not args.quiet:
        print(f"rendering a {args.width}x{args.height} hair scene (thin-lens, r = {args.radius} px)...")
    sensors = synth.render_thin_lens(scene, camera, samples=synth.samples_for_radius(args.radius),
                                     seed=args.seed)
    progress = _Progress(["trimap", "solve", "post-process", "write"], args.quiet)
    try:
        result = pipeline.pull(*sensors, camera=camera.to_dict(),
                               options=pipeline.PullOptions(progress=progress, solve=solve))
    finally:
        progress.close()
    sad = metrics.sad(result.alpha, scene.alpha)
    with outputs.atomic_folder(out, kind="demo", owned=demo_files, overwrite=args.overwrite) as tmp:
        synth.write_scene(tmp / "inputs", sensors, scene, camera)
        outputs.write_matte_folder(tmp / "matte", result, sensors[0],
                                   extra_report={"version": _version(), "ground_truth_sad": sad})
    if not args.quiet:
        print(f"inputs (three sensor images, camera.json, ground truth): {out / 'inputs'}")
        print(f"matte (alpha, foreground, background, trimap, rgba, preview, report): {out / 'matte'}")
        print(f"SAD against ground truth: {sad:.2f} (thousands), {result.seconds['total']:.1f} s")
    return 0


def run_video(args):
    """Pull mattes for every frame of three synchronised streams (video files or sequences)."""
    from .. import pipeline, video
    if args.resume and args.overwrite:
        raise UsageError("give --resume (go on with a previous run) or --overwrite (replace it), not both")
    _check_lens_arguments(args)
    if args.scheduler is not None and args.jobs is not None:
        raise UsageError("give --jobs (local processes) or --scheduler (a Dask cluster), not both")
    camera = _read_camera(args.camera) if args.camera else None
    temporal = video.TemporalOptions(background_frames=args.temporal_background or 0,
                                     propagate_trimap=args.propagate_trimap,
                                     start_from_previous=args.start_from_previous)
    options = video.VideoOptions(pull=pipeline.PullOptions(post_process=not args.no_post, align=args.align,
                                                           mirror=dict(args.mirror) or None,
                                                           solve=_memory_option(args)), temporal=temporal,
                                 bayer=_bayer_patterns(args, camera) or None,
                                 format=args.format, preview=args.preview, encoding=_encoding(args),
                                 jobs=args.jobs or 1, threads=args.threads, scheduler=args.scheduler,
                                 resume=args.resume, overwrite=args.overwrite, quiet=args.quiet,
                                 fg_filters=tuple(args.fg_filter), bg_filters=tuple(args.bg_filter),
                                 recalibrate_every=args.recalibrate_every)
    result = video.pull_video(args.pinhole, args.foreground, args.background, args.out, rf=args.rf, rb=args.rb,
                              camera=camera, frames=args.frames, options=options)
    if not args.quiet:
        fpm = result.report["frames_per_minute"]
        rate = f", {fpm:.2f} frames/min" if fpm else ""
        print(f"{len(result.frames)} frames written to {args.out} ({len(result.computed)} pulled, "
              f"{len(result.skipped)} skipped{rate})")
    return 0


def run_synth(args):
    from .. import synth
    try:
        synth.run(args)
    except synth.SynthUsageError as e:
        raise UsageError(str(e)) from None
    return 0


def _parser():
    return build_parser({"pull": run_pull, "calibrate": run_calibrate, "composite": run_composite,
                         "refocus": run_refocus, "demo": run_demo, "video": run_video, "synth": run_synth})


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    name = argv[0] if argv and not argv[0].startswith("-") else ""
    try:
        parser = _parser()
        args = parser.parse_args(argv)
        if not getattr(args, "command", None):
            parser.print_help(sys.stderr)
            return 2
        return int(args.run(args) or 0)
    except SystemExit as stop:  # --help, --version
        return int(stop.code or 0)
    except (UsageError, ValueError, OSError) as e:
        message = " ".join(str(e).split()) or type(e).__name__
        _print_error(f"defocusmatte{' ' + name if name else ''}: {message}")
        return 2
    except KeyboardInterrupt:
        _print_error("defocusmatte: interrupted")
        return 130


"""The ``defocusmatte`` command: pull, composite, synth, demo and video.

Every sub-command only parses its arguments and calls the library.  Bad input
gives one line on stderr and exit code 2; an output folder is either written
whole or not at all.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

__all__ = ["main"]


class UsageError(ValueError):
    """A user mistake: reported in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's own code for usage errors)
        raise UsageError(message)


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


def _read_images(args):
    from . import io
    enc = _encoding(args)
    images = []
    for name in ("pinhole", "foreground", "background"):
        path = Path(getattr(args, name))
        if not path.is_file():
            raise UsageError(f"{name} image not found: {path}")
        image = io.read_image(path, encoding=enc)
        if image.shape[2] not in (3, 4):
            raise UsageError(f"{name} image must be RGB, got {image.shape[2]} channel(s): {path}")
        images.append(np.ascontiguousarray(image[..., :3]))
    return images


def _read_camera(path):
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"camera file not found: {path}")
    try:
        camera = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise UsageError(f"camera file {path} is not valid JSON ({e.msg if hasattr(e, 'msg') else e})")
    if not isinstance(camera, dict):
        raise UsageError(f"camera file {path} must hold a JSON object")
    return camera


def _read_trimap(path):
    from . import io
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"trimap not found: {path}")
    from .solver import as_trimap
    values = io.read_image(path, encoding="linear")[..., 0]
    return as_trimap(np.rint(values * 255.0).astype(np.int64))  # 0 / 255 known, else unknown


def run_pull(args):
    from . import outputs, pipeline
    images = _read_images(args)
    camera = _read_camera(args.camera) if args.camera else None
    trimap = _read_trimap(args.trimap) if args.trimap else None
    if trimap is not None and trimap.shape != images[0].shape[:2]:
        raise UsageError(f"trimap is {trimap.shape[1]}x{trimap.shape[0]} but the images are "
                         f"{images[0].shape[1]}x{images[0].shape[0]}")
    progress = _Progress(["trimap", "solve", "post-process", "write"], args.quiet)
    options = pipeline.PullOptions(post_process=not args.no_post, progress=progress,
                                   second_pass=args.second_pass)
    try:
        result = pipeline.pull(*images, rf=args.rf, rb=args.rb, camera=camera, trimap=trimap,
                               options=options)
        progress("write")
        outputs.write_matte_folder(args.out, result, images[0],
                                   extra_report={"inputs": {k: str(getattr(args, k)) for k in
                                                            ("pinhole", "foreground", "background")}})
    finally:
        progress.close()
    if not args.quiet:
        print(f"matte written to {args.out} ({result.seconds['total']:.1f} s, "
              f"{result.solve.iterations} iterations, stopped: {result.solve.termination})")
    return 0


def run_composite(args):
    from . import io, outputs
    alpha, foreground = outputs.read_matte_folder(args.matte)
    over = Path(args.over)
    if not over.is_file():
        raise UsageError(f"background image not found: {over}")
    background = io.read_rgb(over)
    if background.shape[:2] != alpha.shape:
        import cv2
        background = cv2.resize(background, (alpha.shape[1], alpha.shape[0]), interpolation=cv2.INTER_AREA)
    out = Path(args.out)
    bits = 8 if out.suffix.lower() in (".jpg", ".jpeg") else 16 if out.suffix.lower() != ".exr" else 32
    io.write_image(out, outputs.composite_over(alpha, foreground, background), bits=bits)
    if not args.quiet:
        print(f"composite written to {out}")
    return 0


def run_demo(args):
    """Render a built-in thin-lens hair scene, pull its matte unassisted, report the error."""
    from . import metrics, outputs, pipeline, synth
    out = Path(args.out)
    scene = synth.hair_scene(args.height, args.width, seed=args.seed)
    camera = synth.camera_for_radius(args.radius)
    if not args.quiet:
        print(f"rendering a {args.width}x{args.height} hair scene (thin-lens, r = {args.radius} px)...")
    sensors = synth.render_thin_lens(scene, camera, samples=synth.samples_for_radius(args.radius),
                                     seed=args.seed)
    progress = _Progress(["trimap", "solve", "post-process", "write"], args.quiet)
    try:
        result = pipeline.pull(*sensors, camera=camera.to_dict(),
                               options=pipeline.PullOptions(progress=progress))
    finally:
        progress.close()
    sad = metrics.sad(result.alpha, scene.alpha)
    with outputs.atomic_folder(out) as tmp:
        synth.write_scene(tmp / "inputs", sensors, scene, camera)
        outputs.write_matte_folder(tmp / "matte", result, sensors[0],
                                   extra_report={"ground_truth_sad": sad})
    if not args.quiet:
        print(f"inputs (three sensor images, camera.json, ground truth): {out / 'inputs'}")
        print(f"matte (alpha, foreground, background, trimap, rgba, preview, report): {out / 'matte'}")
        print(f"SAD against ground truth: {sad:.2f} (thousands), {result.seconds['total']:.1f} s")
    return 0


def run_video(args):
    """Pull mattes for every frame of three synchronised streams (video files or sequences)."""
    from . import pipeline, video
    if args.camera is None and (args.rf is None or args.rb is None):
        raise UsageError("give --rf and --rb, or --camera")
    if args.camera is not None and (args.rf is not None or args.rb is not None):
        raise UsageError("give either --rf/--rb or --camera, not both")
    if args.scheduler is not None and args.jobs is not None:
        raise UsageError("give --jobs (local processes) or --scheduler (a Dask cluster), not both")
    camera = _read_camera(args.camera) if args.camera else None
    temporal = video.TemporalOptions(background_frames=args.temporal_background or 0,
                                     propagate_trimap=args.propagate_trimap,
                                     start_from_previous=args.start_from_previous)
    options = video.VideoOptions(pull=pipeline.PullOptions(post_process=not args.no_post), temporal=temporal,
                                 format=args.format, preview=args.preview, encoding=_encoding(args),
                                 jobs=args.jobs or 1, threads=args.threads, scheduler=args.scheduler,
                                 resume=args.resume, quiet=args.quiet)
    result = video.pull_video(args.pinhole, args.foreground, args.background, args.out, rf=args.rf, rb=args.rb,
                              camera=camera, frames=args.frames, options=options)
    if not args.quiet:
        fpm = result.report["frames_per_minute"]
        rate = f", {fpm:.2f} frames/min" if fpm else ""
        print(f"{len(result.frames)} frames written to {args.out} ({len(result.computed)} pulled, "
              f"{len(result.skipped)} skipped{rate})")
    return 0


def _count(minimum):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {text!r}")
        return value
    return parse


def _parser():
    p = _Parser(prog="defocusmatte", description="Alpha mattes from defocus (three sensors).")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)

    q = sub.add_parser("pull", help="pull a matte from three images with no user input")
    q.add_argument("--pinhole", required=True)
    q.add_argument("--foreground", required=True, help="foreground-focused image")
    q.add_argument("--background", required=True, help="background-focused image")
    q.add_argument("--rf", type=float, help="blur (px) of the foreground plane in the background-focused image")
    q.add_argument("--rb", type=float, help="blur (px) of the background plane in the foreground-focused image")
    q.add_argument("--camera", help="CAMERA.json (instead of --rf/--rb)")
    q.add_argument("--trimap", help="user trimap: 0 background, 255 foreground, else unknown")
    enc = q.add_mutually_exclusive_group()
    enc.add_argument("--linear", action="store_true", help="input files hold linear values")
    enc.add_argument("--srgb", action="store_true", help="input files are sRGB-encoded")
    q.add_argument("--no-post", action="store_true", help="write the raw solve")
    q.add_argument("--second-pass", action="store_true", help="refine the trimap from a first solve")
    q.add_argument("--quiet", action="store_true")
    q.add_argument("--out", required=True)
    q.set_defaults(run=run_pull)

    c = sub.add_parser("composite", help="composite a pulled matte over a new background")
    c.add_argument("--matte", required=True, help="a folder written by pull")
    c.add_argument("--over", required=True, help="the new background image")
    c.add_argument("--out", required=True)
    c.add_argument("--quiet", action="store_true")
    c.set_defaults(run=run_composite)

    d = sub.add_parser("demo", help="render a built-in scene and pull its matte")
    d.add_argument("--out", default="demo_out")
    d.add_argument("--width", type=int, default=320)
    d.add_argument("--height", type=int, default=240)
    d.add_argument("--radius", type=float, default=6.7)
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--quiet", action="store_true")
    d.set_defaults(run=run_demo)

    v = sub.add_parser("video", help="pull mattes for every frame of three synchronised streams")
    v.add_argument("--pinhole", required=True, help="video file or image-sequence pattern (pinhole_%%04d.png)")
    v.add_argument("--foreground", required=True, help="foreground-focused stream")
    v.add_argument("--background", required=True, help="background-focused stream")
    v.add_argument("--rf", type=float, help="blur (px) of the foreground plane in the background-focused image")
    v.add_argument("--rb", type=float, help="blur (px) of the background plane in the foreground-focused image")
    v.add_argument("--camera", help="CAMERA.json (instead of --rf/--rb)")
    v.add_argument("--out", required=True, help="output folder (sequences, preview.mp4, report.json)")
    v.add_argument("--frames", help="A:B: frames numbered A to B-1 (either end may be left out)")
    v.add_argument("--jobs", type=_count(1), help="local worker processes (default 1)")
    v.add_argument("--threads", type=_count(1), help="solver threads per frame (default: cores / jobs)")
    v.add_argument("--scheduler", help="tcp://HOST:PORT of a Dask cluster to run the frames on")
    v.add_argument("--resume", action="store_true", help="skip frames whose outputs all exist")
    v.add_argument("--format", choices=("png", "exr"), default="png", help="16-bit PNG or 32-bit float EXR")
    v.add_argument("--preview", choices=("side", "composite", "none"), default="side",
                   help="preview.mp4: matte beside the pinhole, composite over a new background, or none")
    v.add_argument("--temporal-background", type=_count(0), metavar="K",
                   help="fill the hidden background from frames t-K..t+K (static camera)")
    v.add_argument("--propagate-trimap", action="store_true",
                   help="frame i's matte (10 px in) limits frame i+1's known pixels (sequential)")
    v.add_argument("--start-from-previous", action="store_true",
                   help="start each solve from the previous frame's matte (sequential)")
    venc = v.add_mutually_exclusive_group()
    venc.add_argument("--linear", action="store_true", help="input files hold linear values")
    venc.add_argument("--srgb", action="store_true", help="input files are sRGB-encoded")
    v.add_argument("--no-post", action="store_true", help="write the raw solves")
    v.add_argument("--quiet", action="store_true")
    v.set_defaults(run=run_video)

    s = sub.add_parser("synth", help="render a synthetic scene (see defocusmatte synth --help)",
                       add_help=False)
    s.add_argument("rest", nargs=argparse.REMAINDER)
    s.set_defaults(run=lambda a: __import__("defocusmatte.synth", fromlist=["synth_main"]).synth_main(a.rest))
    return p


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    name = argv[0] if argv else ""
    try:
        args = _parser().parse_args(argv)
        if not getattr(args, "command", None):
            _parser().print_help()
            return 2
        if args.command == "pull" and args.camera is None and (args.rf is None or args.rb is None):
            raise UsageError("give --rf and --rb, or --camera")
        if args.command == "pull" and args.camera is not None and (args.rf is not None or args.rb is not None):
            raise UsageError("give either --rf/--rb or --camera, not both")
        return int(args.run(args) or 0)
    except (UsageError, ValueError, OSError) as e:
        message = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        print(f"defocusmatte {name}: {message}".replace("  ", " "), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("defocusmatte: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

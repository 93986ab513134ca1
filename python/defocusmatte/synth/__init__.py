"""Synthetic scenes and sensor images for testing and benchmarking defocus matting.

* :mod:`~defocusmatte.synth.scenes`: procedural scenes (hair, noise logo, square,
  the user's own photo) and their ideal images through the filter model (Eq. 5).
* :mod:`~defocusmatte.synth.thinlens`: a ray-traced thin-lens camera that does
  not use Eq. 5, the independent check of the model.
* :mod:`~defocusmatte.synth.degrade`: misalignment, gain differences and noise.
* :mod:`~defocusmatte.synth.writer`: scene folders of 16-bit PNGs + camera.json.
* :mod:`~defocusmatte.synth.video`: short clips with moving layers.

``synth_main`` is the ``defocusmatte synth`` sub-command.
"""
from __future__ import annotations

import argparse
import re
import sys
from typing import List, Optional

from .degrade import DegradeOptions, degrade, sensor_gains, sensor_registration, sensor_transforms
from .scenes import (
    BACKGROUND_KINDS,
    SCENE_NAMES,
    Scene,
    background_texture,
    foreground_layer,
    hair_scene,
    ideal_sensors,
    make_scene,
    noise_scene,
    photo_scene,
    rasterise_coverage,
    square_scene,
)
from .thinlens import (
    Camera,
    SensorSpec,
    aperture_samples,
    camera_for_radius,
    render_sensor,
    render_thin_lens,
    samples_for_radius,
)
from .video import Frame, render_clip
from .writer import SCENE_FILES, SceneRecord, read_scene, write_scene

__all__ = [
    "BACKGROUND_KINDS",
    "Camera",
    "DegradeOptions",
    "Frame",
    "SCENE_NAMES",
    "Scene",
    "SceneRecord",
    "SensorSpec",
    "aperture_samples",
    "background_texture",
    "camera_for_radius",
    "degrade",
    "foreground_layer",
    "hair_scene",
    "ideal_sensors",
    "make_scene",
    "noise_scene",
    "photo_scene",
    "rasterise_coverage",
    "read_scene",
    "render_clip",
    "render_sensor",
    "render_thin_lens",
    "samples_for_radius",
    "sensor_gains",
    "sensor_registration",
    "sensor_transforms",
    "square_scene",
    "synth_main",
    "add_arguments",
    "run",
    "SynthUsageError",
    "write_scene",
]

_PROG = "defocusmatte synth"
_MAX_SIDE = 8192
_DEFAULT_RF = 6.7  # the paper's worked example: foreground 2 m, background 3 m


class SynthUsageError(ValueError):
    """A mistake in the command line; reported in one line, exit code 2."""


_UsageError = SynthUsageError
DESCRIPTION = "Render a synthetic three-sensor scene with its ground truth."


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise _UsageError(message)


def _size(text):
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"--size must look like 320x240 (width x height), got {text!r}")
    width, height = int(match.group(1)), int(match.group(2))
    if not (1 <= width <= _MAX_SIDE and 1 <= height <= _MAX_SIDE):
        raise argparse.ArgumentTypeError(f"--size sides must be 1..{_MAX_SIDE} px, got {text!r}")
    return width, height


def _non_negative(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return value


def _positive(text):
    value = _non_negative(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def _seed(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer seed, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"the seed must be >= 0, got {text!r}")
    return value


def _mirror(text):
    from ..cli import mirror_argument  # the one parser of --mirror
    return mirror_argument(text)


def _bayer(text):
    from ..cli import bayer_argument  # the one parser of --bayer
    sensor, pattern = bayer_argument(text)
    if sensor is not None:
        raise argparse.ArgumentTypeError(f"synth --bayer takes a bare pattern (every sensor's), got {text!r}")
    return pattern


def build_parser():
    """The ``defocusmatte synth`` argument parser (errors raise instead of exiting)."""
    parser = _Parser(prog=_PROG, description=DESCRIPTION)
    add_arguments(parser)
    return parser


def add_arguments(parser):
    """Adds the ``synth`` options to `parser` (also the ``defocusmatte synth`` sub-parser)."""
    parser.add_argument("--scene", required=True, choices=SCENE_NAMES, help="which procedural scene")
    parser.add_argument("--size", type=_size, default=(320, 240), metavar="WxH",
                        help="image size, width x height (default 320x240)")
    parser.add_argument("--rf", type=_positive, default=_DEFAULT_RF, metavar="PX",
                        help="foreground blur in the background-focused image, px (default 6.7)")
    parser.add_argument("--rb", type=_non_negative, default=None, metavar="PX",
                        help="background blur in the foreground-focused image, px (default: what the "
                             "camera for --rf gives; with --renderer thinlens it must agree with --rf)")
    parser.add_argument("--renderer", choices=("thinlens", "filter"), default="thinlens",
                        help="ray-traced thin lens (default) or the filter model of Eq. 5")
    parser.add_argument("--background", choices=BACKGROUND_KINDS, default="texture",
                        help="background plane for hair and noise scenes (default texture)")
    parser.add_argument("--noise", type=_non_negative, default=0.0, metavar="LEVEL",
                        help="shot-noise std at signal 1 (read noise LEVEL/4; the pinhole twice as noisy)")
    parser.add_argument("--misalign", action="store_true",
                        help="misalign the focused sensors: up to 0.5 px shift and 0.25 deg rotation each")
    parser.add_argument("--faults", action="store_true",
                        help="a misregistered rig: each focused sensor shifted up to 6 px, rotated up to 2.5 deg, "
                             "scaled up to 1.5 %%, gained up to 5 %% per channel, with 3 %% channel cross-talk; "
                             "camera.json holds the true align and colour")
    parser.add_argument("--mirror", type=_mirror, action="append", default=[], metavar="SENSOR:h|v",
                        help="a beam-splitter rig: that focused sensor's image is mirrored left-right (h) or "
                             "up-down (v); camera.json's align holds the flip (repeat for both)")
    parser.add_argument("--bayer", type=_bayer, default=None, metavar="PATTERN",
                        help="raw sensors: write each image as a single-channel Bayer mosaic "
                             "(RGGB, BGGR, GRBG or GBRG) in the sensor's own pixel grid; camera.json's bayer "
                             "holds the pattern")
    parser.add_argument("--samples", type=_positive_int, default=None, metavar="N",
                        help="thin-lens aperture samples per sub-pixel position (default: at least 64, "
                             "more for large radii so blur disks are filled)")
    parser.add_argument("--supersample", type=_positive_int, default=2, metavar="S",
                        help="thin-lens sub-pixel positions per axis (default 2)")
    parser.add_argument("--seed", type=_seed, default=0, metavar="N", help="random seed (default 0)")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace a previous output of defocusmatte at --out (files it did not write "
                             "are never removed)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (written atomically)")
    parser.add_argument("--quiet", action="store_true", help="no summary line")


def run(args):
    """Render and write the scene `args` (parsed by `add_arguments`) describes."""
    from ..outputs import check_output_folder
    check_output_folder(args.out, kind="scene", owned=SCENE_FILES, overwrite=args.overwrite)  # before the work
    _run(args)


def _run(args):
    width, height = args.size
    if args.renderer == "thinlens":
        if args.supersample > 8:
            raise _UsageError(f"--supersample must be at most 8, got {args.supersample}")
        camera = camera_for_radius(args.rf, args.rb)
        radii = camera.radii()
    else:
        camera = camera_for_radius(args.rf)
        radii = (args.rf, camera.radii()[1] if args.rb is None else args.rb)
    scene = make_scene(args.scene, height, width, seed=args.seed, background=args.background)
    if args.renderer == "thinlens":
        samples = args.samples or samples_for_radius(max(radii), args.supersample)
        sensors = render_thin_lens(scene, camera, samples=samples, supersample=args.supersample,
                                   seed=args.seed)
    else:
        sensors = ideal_sensors(scene, *radii)
    if args.faults and args.misalign:
        raise _UsageError("give --misalign (sub-pixel) or --faults (a misregistered rig), not both")
    misregistration = dict(random_shift_px=0.5, random_rotation_deg=0.25) if args.misalign else {}
    if args.faults:
        misregistration = dict(random_shift_px=6.0, random_rotation_deg=2.5, random_scale=0.015,
                               random_gain=0.05, random_colour=0.03)
    mirror = dict(args.mirror)
    options = DegradeOptions(shot_noise=args.noise, read_noise=args.noise / 4.0,
                             mirror=("", mirror.get("foreground", ""), mirror.get("background", "")),
                             mosaic=(args.bayer or "",) * 3, **misregistration)
    sensors = degrade(sensors, options, seed=args.seed)
    metadata = {"renderer": args.renderer, "background": args.background, "noise": args.noise,
                "misalign": bool(args.misalign), "faults": bool(args.faults)}
    if args.faults or mirror:  # the truth, in the keys pull --camera applies (NOTES §4)
        metadata.update(sensor_registration(options, (height, width), seed=args.seed))
    if args.bayer:
        metadata["bayer"] = {name: args.bayer for name in ("pinhole", "foreground", "background")}
    if args.scene == "square":
        metadata["background"] = "flat"
    out = write_scene(args.out, sensors, scene, camera, radii=radii, metadata=metadata,
                      overwrite=args.overwrite)
    if not args.quiet:
        print(f"{_PROG}: wrote {out} ({args.scene}, {width}x{height}, {args.renderer}, "
              f"rf={radii[0]:.2f} px, rb={radii[1]:.2f} px)")


def synth_main(argv: Optional[List[str]] = None) -> int:
    """Run ``defocusmatte synth`` with the given arguments.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``synth`` (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 for bad input (one line on stderr, no traceback).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(sys.argv[1:] if argv is None else list(argv))
    except _UsageError as error:
        print(f"{_PROG}: error: {error}", file=sys.stderr)
        return 2
    except SystemExit as stop:  # --help
        return int(stop.code or 0)
    try:
        run(args)
    except (_UsageError, ValueError, FileExistsError) as error:
        print(f"{_PROG}: error: {_one_line(error)}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"{_PROG}: error: cannot write {args.out}: {_one_line(error)}", file=sys.stderr)
        return 2
    return 0


def _one_line(error):
    return " ".join(str(error).split())

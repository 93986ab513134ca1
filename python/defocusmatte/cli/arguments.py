"""The ``defocusmatte`` command's arguments: their types and the parser, one function per sub-command."""
from __future__ import annotations

import argparse

import numpy as np

from ..bayer import SENSOR_NAMES


class UsageError(ValueError):
    """A user mistake: reported in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, exit 2 (argparse's own code for usage errors)
        raise UsageError(message)


def _version():
    from .. import __version__
    return __version__


def _pair(text):
    try:
        dx, dy = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected DX,DY (two numbers), got {text!r}") from None
    if not all(np.isfinite([dx, dy])):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    return dx, dy


def _argument_type(parse):
    """An argparse type from a parser that raises ValueError (lazily imported: "module.function")."""
    module, name = parse.rsplit(".", 1)

    def convert(text):
        import importlib
        try:
            return getattr(importlib.import_module(f"defocusmatte.{module}"), name)(text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None
    return convert


_filter = _argument_type("layers.parse_filter")
_radius_or_keyframes = _argument_type("layers.parse_keyframes")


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


def _number(minimum=None, *, above=False, integer=False):
    """An argparse type: a finite number (or integer) >= minimum (> with `above`)."""
    def parse(text):
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {'an integer' if integer else 'a number'}, "
                                             f"got {text!r}") from None
        if not integer and value != value or value in (float("inf"), float("-inf")):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
        if minimum is not None and (value <= minimum if above else value < minimum):
            raise argparse.ArgumentTypeError(f"expected a number {'>' if above else '>='} {minimum:g}, "
                                             f"got {text!r}")
        return value
    return parse


_RADIUS = _number(0, above=True)


def _add_out(parser, help_text):
    parser.add_argument("--out", required=True, metavar="DIR", help=help_text)
    parser.add_argument("--overwrite", action="store_true",
                        help="replace a previous output of defocusmatte at --out (files it did not write "
                             "are never removed)")
    parser.add_argument("--quiet", action="store_true", help="no progress display or summary line")


def _add_picture_options(parser):
    """--overwrite, --linear / --srgb and --quiet of a command that writes one image for people."""
    parser.add_argument("--overwrite", action="store_true", help="replace an existing file at --out")
    _add_encoding(parser, "write linear 16-bit values", "write sRGB-encoded values (the default)")
    parser.add_argument("--quiet", action="store_true", help="no summary line")


def _add_memory(parser):
    parser.add_argument("--max-memory", type=_number(0, above=True), metavar="GB",
                        help="refuse a frame whose solve is estimated to need more (default: the memory "
                             "available)")


def _add_encoding(parser, linear_help, srgb_help):
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--linear", action="store_true", help=linear_help)
    group.add_argument("--srgb", action="store_true", help=srgb_help)


def mirror_argument(text):
    """``--mirror SENSOR:h|v`` (pull, calibrate, synth): (sensor, "h" or "v")."""
    sensor, _, how = str(text).partition(":")
    if sensor not in ("foreground", "background") or how not in ("h", "v"):
        raise argparse.ArgumentTypeError(f"expected foreground:h, foreground:v, background:h or background:v, "
                                         f"got {text!r}")
    return sensor, how


def bayer_argument(text):
    """``--bayer [SENSOR:]PATTERN`` (pull, calibrate; synth takes the bare pattern): (sensor or None for
    all three, pattern)."""
    from ..bayer import PATTERNS
    sensor, _, pattern = str(text).rpartition(":")
    if sensor not in ("", *SENSOR_NAMES) or pattern.upper() not in PATTERNS:
        raise argparse.ArgumentTypeError(f"expected a Bayer pattern ({', '.join(PATTERNS)}), optionally after "
                                         f"pinhole:, foreground: or background:, got {text!r}")
    return sensor or None, pattern.upper()


def _add_mirror(parser):
    parser.add_argument("--mirror", type=mirror_argument, action="append", default=[], metavar="SENSOR:h|v",
                        help="that sensor's image is mirrored left-right (h) or up-down (v), as a beam "
                             "splitter does: flipped before anything else (repeat for both)")


def _add_bayer(parser):
    parser.add_argument("--bayer", type=bayer_argument, action="append", default=[],
                        metavar="[SENSOR:]PATTERN",
                        help="raw sensors: the images are single-channel Bayer mosaics (RGGB, BGGR, GRBG or "
                             "GBRG), demosaiced (Malvar-He-Cutler) before anything else; a bare pattern is "
                             "every sensor's, SENSOR:PATTERN one sensor's (repeatable; default: the "
                             "camera file's bayer key)")


def _add_filters(parser):
    parser.add_argument("--fg-filter", type=_filter, action="append", default=[], metavar="F",
                        help="filter the foreground layer: desaturate, blur:R, hue:DEG, gain:X (repeat for more)")
    parser.add_argument("--bg-filter", type=_filter, action="append", default=[], metavar="F",
                        help="filter the background layer: desaturate, blur:R, hue:DEG, gain:X (repeat for more)")


def _add_lens(parser):
    parser.add_argument("--rf", type=_RADIUS, metavar="PX",
                        help="blur (px) of the foreground plane in the background-focused image")
    parser.add_argument("--rb", type=_RADIUS, metavar="PX",
                        help="blur (px) of the background plane in the foreground-focused image")
    parser.add_argument("--camera", metavar="CAMERA.json",
                        help="lens and depths, or radii measured by calibrate (instead of --rf/--rb)")


def _add_pull_command(sub, run):
    q = sub.add_parser("pull", help="pull a matte from three images with no user input",
                       description="Pull a matte (alpha, F, B) from three pixel-aligned images that differ "
                                   "only in focus; the trimap comes from defocus unless --trimap is given.")
    q.add_argument("--pinhole", required=True, metavar="IMAGE", help="small-aperture (pinhole) image")
    q.add_argument("--foreground", required=True, metavar="IMAGE", help="foreground-focused image")
    q.add_argument("--background", required=True, metavar="IMAGE", help="background-focused image")
    _add_lens(q)
    q.add_argument("--trimap", metavar="IMAGE", help="user trimap: 0 background, 255 foreground, else unknown")
    _add_encoding(q, "input files hold linear values", "input files are sRGB-encoded "
                  "(default: 8-bit files sRGB, 16-bit and float linear)")
    q.add_argument("--no-post", action="store_true", help="write the raw solve (no post-processing)")
    q.add_argument("--second-pass", action="store_true", help="refine the trimap from a first solve")
    q.add_argument("--align", action="store_true",
                   help="register the focused images (geometry and colour) onto the pinhole image first")
    _add_mirror(q)
    _add_bayer(q)
    _add_memory(q)
    _add_out(q, "output folder: alpha.png, foreground.png, background.png, trimap.png, rgba.png, "
                "preview.png, report.json")
    q.set_defaults(run=run)


def _add_calibrate_command(sub, run):
    k = sub.add_parser("calibrate", help="measure the rig's blur radii from three images (CAMERA.json)",
                       description="Register the focused images onto the pinhole's (align: an affine map "
                                   "each, as a 3x3 homography; colour: an affine colour map each), estimate "
                                   "the rig's blur radii from the registered images (rf_px, rb_px and the "
                                   "pinhole's own background blur pinhole_bg_radius_px, with their fit) and "
                                   "write a "
                                   "CAMERA.json that pull --camera and video --camera accept.")
    k.add_argument("--pinhole", required=True, metavar="IMAGE", help="small-aperture (pinhole) image")
    k.add_argument("--foreground", required=True, metavar="IMAGE", help="foreground-focused image")
    k.add_argument("--background", required=True, metavar="IMAGE", help="background-focused image")
    k.add_argument("--camera", metavar="PARTIAL.json", help="a CAMERA.json to complete (its keys are kept)")
    _add_mirror(k)
    _add_bayer(k)
    k.add_argument("--no-align", action="store_true",
                   help="the sensors are registered already: measure the radii only (no align / colour keys)")
    k.add_argument("--max-radius", type=_number(1, above=False), metavar="PX",
                   help="the largest blur radius considered (default 20 px, or what the frame allows)")
    _add_encoding(k, "input files hold linear values", "input files are sRGB-encoded "
                  "(default: 8-bit files sRGB, 16-bit and float linear)")
    k.add_argument("--out", required=True, metavar="CAMERA.json", help="the camera file to write")
    k.add_argument("--overwrite", action="store_true", help="replace an existing file at --out")
    k.add_argument("--quiet", action="store_true", help="no summary line")
    k.set_defaults(run=run)


def _add_composite_command(sub, run):
    c = sub.add_parser("composite", help="composite a pulled matte over a background",
                       description="Composite a pulled matte's foreground over a new background (or over "
                                   "its own pulled background).")
    c.add_argument("--matte", required=True, metavar="DIR", help="a folder written by pull")
    c.add_argument("--over", metavar="IMAGE", help="the new background (default: the pulled background)")
    c.add_argument("--out", required=True, metavar="FILE",
                   help="image to write (.png 16-bit, .jpg 8-bit, .exr float)")
    _add_filters(c)
    _add_picture_options(c)
    c.set_defaults(run=run)


def _add_refocus_command(sub, run):
    r = sub.add_parser("refocus", help="re-render a pulled matte with new blurs (synthetic depth of field)",
                       description="Re-render the pulled layers by the filter model: the foreground blurred "
                                   "by --rf, the background by --rb (0 0 gives the pinhole image back), the "
                                   "foreground optionally shifted and zoomed against the background.")
    r.add_argument("--matte", required=True, metavar="DIR", help="a folder written by pull")
    r.add_argument("--rf", required=True, type=_radius_or_keyframes, metavar="PX",
                   help="blur of the foreground plane, px; for a video folder also per frame: 0:2,30:12")
    r.add_argument("--rb", required=True, type=_radius_or_keyframes, metavar="PX",
                   help="blur of the background plane, px; for a video folder also per frame: 0:2,30:12")
    r.add_argument("--shift", type=_pair, default=(0.0, 0.0), metavar="DX,DY",
                   help="move the foreground by DX,DY px against the background")
    r.add_argument("--zoom", type=_number(0, above=True), default=1.0, metavar="Z",
                   help="scale the foreground about the frame centre")
    r.add_argument("--out", required=True, metavar="FILE",
                   help="image to write (.png 16-bit, .jpg 8-bit, .exr float); for a video folder, a folder "
                        "of refocus_NNNN.png")
    _add_picture_options(r)
    r.set_defaults(run=run)


def _add_demo_command(sub, run):
    d = sub.add_parser("demo", help="render a built-in scene and pull its matte",
                       description="Render a built-in thin-lens hair scene, pull its matte unassisted and "
                                   "report the error against the ground truth.")
    d.add_argument("--width", type=_number(8, integer=True), default=320, help="frame width, px")
    d.add_argument("--height", type=_number(8, integer=True), default=240, help="frame height, px")
    d.add_argument("--radius", type=_RADIUS, default=6.7, help="blur radius of both planes, px")
    d.add_argument("--seed", type=_number(0, integer=True), default=0, help="random seed")
    _add_memory(d)
    d.add_argument("--out", default="demo_out", metavar="DIR",
                   help="output folder: inputs/ (sensor images, camera.json, truth) and matte/")
    d.add_argument("--overwrite", action="store_true", help="replace a previous demo output at --out")
    d.add_argument("--quiet", action="store_true", help="no progress display or summary")
    d.set_defaults(run=run)


def _add_video_command(sub, run):
    v = sub.add_parser("video", help="pull mattes for every frame of three synchronised streams",
                       description="Pull a matte for every frame of three synchronised streams (video files "
                                   "or image sequences).")
    v.add_argument("--pinhole", required=True, metavar="STREAM",
                   help="video file or image-sequence pattern (pinhole_%%04d.png)")
    v.add_argument("--foreground", required=True, metavar="STREAM", help="foreground-focused stream")
    v.add_argument("--background", required=True, metavar="STREAM", help="background-focused stream")
    _add_lens(v)
    v.add_argument("--frames", metavar="A:B", help="frames numbered A to B-1 (either end may be left out)")
    v.add_argument("--recalibrate-every", type=_count(1), metavar="N",
                   help="with no lens information: measure the radii again on every N-th frame and use the "
                        "new ones from there when they moved by more than 3 %% (report.json: calibrations)")
    v.add_argument("--jobs", type=_count(1), help="local worker processes (default 1)")
    v.add_argument("--threads", type=_count(1), help="solver threads per frame (default: cores / jobs)")
    v.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a Dask cluster to run the frames on")
    v.add_argument("--resume", action="store_true", help="go on with a previous run at --out: skip done frames")
    v.add_argument("--format", choices=("png", "exr"), default="png", help="16-bit PNG or 32-bit float EXR")
    v.add_argument("--preview", choices=("side", "composite", "none"), default="side",
                   help="preview.mp4: matte beside the pinhole, composite over a new background, or none")
    v.add_argument("--temporal-background", type=_count(0), metavar="K",
                   help="fill the hidden background from frames t-K..t+K (static camera)")
    v.add_argument("--propagate-trimap", action="store_true",
                   help="frame i's matte (10 px in) limits frame i+1's known pixels (sequential)")
    v.add_argument("--start-from-previous", action="store_true",
                   help="start each solve from the previous frame's matte (sequential)")
    _add_encoding(v, "input files hold linear values", "input files are sRGB-encoded")
    v.add_argument("--no-post", action="store_true", help="write the raw solves")
    v.add_argument("--align", action="store_true",
                   help="register the focused streams (geometry and colour) onto the pinhole stream: once, "
                        "on the clip's first frame (and at each --recalibrate-every change), for every frame")
    _add_mirror(v)
    _add_bayer(v)  # (image sequences)
    _add_filters(v)  # OUT/filtered/: each frame's layers through them, over its recovered background
    _add_memory(v)
    _add_out(v, "output folder (sequences, preview.mp4, report.json)")
    v.set_defaults(run=run)


def _add_synth_command(sub, run):
    from .. import synth
    s = sub.add_parser("synth", help="render a synthetic scene with its ground truth",
                       description=synth.DESCRIPTION)
    synth.add_arguments(s)
    s.set_defaults(run=run)


def build_parser(runners):
    """The ``defocusmatte`` argument parser; `runners` maps each sub-command's
    name to the function that runs it (``args.run``)."""
    p = _Parser(prog="defocusmatte", description="Alpha mattes from defocus (three sensors).")
    p.add_argument("--version", action="version", version=f"defocusmatte {_version()}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    _add_pull_command(sub, runners["pull"])
    _add_calibrate_command(sub, runners["calibrate"])
    _add_composite_command(sub, runners["composite"])
    _add_refocus_command(sub, runners["refocus"])
    _add_demo_command(sub, runners["demo"])
    _add_video_command(sub, runners["video"])
    _add_synth_command(sub, runners["synth"])
    return p

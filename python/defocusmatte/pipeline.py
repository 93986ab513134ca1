"""Unassisted matting end to end: trimap from defocus, solve, post-process.

`pull` is the one-call API behind ``defocusmatte pull``; both call the same
functions.  Inputs are checked here, before the C++ core sees them.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from . import _core
from . import post as post_module
from . import geodesic, solver, trimap as trimap_module
from . import model
from .model import camera_radii

__all__ = ["PullOptions", "PullResult", "pull", "check_sensor_images", "radii_from_camera",
           "pinhole_background_radius", "real_camera_solve_options", "trimap_options_for", "check_radii",
           "resolve_radii", "finish_pull", "registered_images", "sensor_pixel_weights",
           "CAMERA_KEYS", "camera_values"]

CAMERA_KEYS = ("focal_mm", "pixel_um", "fg_depth_m", "bg_depth_m", "lens_fnumber")

# What `pull` changes from the solver's defaults for images from a real (or
# ray-traced) camera: the C++ core's "camera" preset (cpp/solver/options.h
# says what and why), the one `defocusmatte-cli solve` selects by default.
REAL_CAMERA_SOLVE = solver.preset_overrides("camera")


OPTIONAL_CAMERA_KEYS = ("pinhole_fnumber",)
# Radii measured by `calibrate` (NOTES §4): when present they override what the lens keys give, and with
# rf_px and rb_px the lens keys are not needed.
CALIBRATED_KEYS = ("rf_px", "rb_px", "pinhole_bg_radius_px")


def camera_values(camera):
    """The CAMERA.json numbers as floats (required keys, and the optional
    ones present), or ValueError naming the key: missing, not a number (true
    and "2" are not numbers), not finite, or not positive (the pinhole's
    measured blur may be 0).  The lens keys are required unless the
    calibrated radii rf_px and rb_px are given.  Unknown keys are ignored
    (NOTES §4)."""
    if not isinstance(camera, dict):
        raise ValueError("camera must be a mapping with keys " + ", ".join(CAMERA_KEYS))
    calibrated = "rf_px" in camera and "rb_px" in camera
    missing = [k for k in CAMERA_KEYS if k not in camera]
    if missing and not calibrated:
        raise ValueError("camera file is missing " + ", ".join(missing) + " (or the measured rf_px and rb_px)")
    values = {}
    present = [k for k in CAMERA_KEYS + OPTIONAL_CAMERA_KEYS + CALIBRATED_KEYS if k in camera]
    for k in present:
        v = camera[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"camera value {k} must be a number, got {json_repr(v)}")
        if not np.isfinite(v) or v < 0 or (v == 0 and k != "pinhole_bg_radius_px"):
            raise ValueError(f"camera value {k} must be a positive number, got {v!r}")
        values[k] = float(v)
    if "fg_depth_m" in values and "bg_depth_m" in values and values["bg_depth_m"] <= values["fg_depth_m"]:
        raise ValueError(f"background depth ({values['bg_depth_m']} m) must be behind the "
                         f"foreground ({values['fg_depth_m']} m)")
    return values


def json_repr(value):
    """`value` as it reads in a JSON file (for messages)."""
    import json
    try:
        return json.dumps(value)
    except (TypeError, ValueError):
        return repr(value)


def pinhole_background_radius(camera):
    """Blur (px) of the background in the pinhole image: the camera's measured
    pinhole_bg_radius_px, else that of a real f/N lens focused on the
    foreground (Eq. 2 with the camera's pinhole_fnumber), or 0; below half a
    pixel it counts as none."""
    if not isinstance(camera, dict):
        return 0.0
    if "pinhole_bg_radius_px" in camera:
        r = camera_values(camera)["pinhole_bg_radius_px"]
        return r if r >= 0.5 else 0.0
    if "pinhole_fnumber" not in camera or not all(k in camera for k in CAMERA_KEYS):
        return 0.0
    from .model import psf_radius
    c = camera_values(camera)
    r = psf_radius(c["focal_mm"], c["pinhole_fnumber"], c["pixel_um"], c["fg_depth_m"], c["bg_depth_m"])
    return r if r >= 0.5 else 0.0


def real_camera_solve_options(user=None, camera=None):
    """Solver options for `pull`: REAL_CAMERA_SOLVE, the pinhole's background
    blur from the camera, then the user's own overrides (a dict) on top."""
    if user is not None and not isinstance(user, dict):
        return user  # a SolveOptions object: taken as it is
    options = dict(REAL_CAMERA_SOLVE)
    if camera is not None:
        options["pinhole_bg_radius"] = pinhole_background_radius(camera)
    options.update(user or {})
    return options


def pinhole_blur_is_given(camera, options):
    """Whether the pinhole's background blur is given, so that `pull` measures none: by the camera's
    ``pinhole_bg_radius_px`` (calibrate's), or by `options` (PullOptions: its solve options or a
    SolveOptions object, its trimap options)."""
    solve, trimap = options.solve, options.trimap
    return (isinstance(camera, dict) and "pinhole_bg_radius_px" in camera
            or not (solve is None or isinstance(solve, dict)) or "pinhole_bg_radius" in (solve or {})
            or (trimap is not None and trimap.pinhole_bg_radius is not None))


def measured_pinhole_blur(images, rb, given, registration=None):
    """(the pinhole's own background blur `pull` takes, what was measured) when nothing measured that blur
    (a camera without ``pinhole_bg_radius_px``, or radii alone) and `given` is the value it would take
    (Eq. 2 with the camera's pinhole f-number, or none): `calibrate.pinhole_blur`'s fit over the
    background where the images reject `given` (`PinholeBlur.decisive`: the fit removes more error than
    the noise holds), else `given`.  The model's kernel needs the blur it reproduces, which over texture
    at the pixel scale is wider than the lens's geometric one (docs/tuning_history.md, session 33).  The
    report (report.json's ``pinhole_blur``) names both values, the gain and which was taken."""
    from . import calibrate
    seen = calibrate.pinhole_as_seen_by(images[0], registration, "background")
    found = calibrate.pinhole_blur(*images, rb, given, pinhole_as_background=seen)
    report = {"given_px": round(float(given), 4),
              "measured_px": None if found.fit is None else round(found.fit.value, 4),
              "gain": round(found.gain, 4), "taken": "measured" if found.decisive else "given"}
    return (float(found.fit.value) if found.decisive else float(given)), report


@dataclass
class PullOptions:
    """Options of `pull`; each stage has its own options object."""

    trimap: trimap_module.TrimapOptions = field(default_factory=trimap_module.TrimapOptions)
    solve: object = None            # None / dict: overrides of real_camera_solve_options; or a SolveOptions
    post: post_module.PostOptions = field(default_factory=post_module.PostOptions)
    post_process: bool = True       # False: the raw solve (CLI --no-post)
    align: bool = False  # register the focused sensors onto the pinhole (calibrate.register) before the solve
    mirror: dict = None  # {"foreground" / "background": "h" or "v"}: that sensor's image is mirrored
    untextured_start: str = "geodesic"  # with the automatic trimap, alpha where the background has no texture
                                        # starts at: "geodesic" (geodesic.geodesic_foreground_probability),
                                        # "colour" (trimap.colour_foreground_probability) or "paint" (none
                                        # given: the solver's own start there, painted in from its
                                        # surroundings with paint_untextured, else 1/2)
    second_pass: bool = False       # re-derive the trimap from a first solve and solve again
    progress: object = None         # callable(stage_name) called as each stage starts


def _sigma_report(sigma, trimap, noise_variance):
    """report.json's summary of alpha_sigma: the noise level it used and its mean over the unknown region."""
    if sigma is None:
        return None
    unknown = (trimap != 0) & (trimap != 255)
    return {"noise_sigma": float(np.sqrt(max(noise_variance, 0.0))),
            "mean_unknown": float(np.mean(sigma[unknown])) if unknown.any() else 0.0}


@dataclass
class PullResult:
    """The matte and how it was made.  alpha (H, W) and straight colours
    (H, W, 3) in linear [0, 1]; trimap uint8 0/128/255; raw_alpha is the
    solver's alpha before post-processing."""

    alpha: np.ndarray
    foreground: np.ndarray
    background: np.ndarray
    trimap: np.ndarray
    raw_alpha: np.ndarray
    rf: float
    rb: float
    seconds: dict
    solve: solver.SolveResult
    trimap_source: str
    alpha_sigma: np.ndarray = None  # (H, W) spread of alpha about `alpha` (post.shipped_alpha_sigma of the
                                    # solve's SolveResult.alpha_sigma; the solve's own without the post step)
    calibration: dict = None  # what `calibrate` measured when pull was given no lens information (else None)
    registration: dict = None  # the sensors' align / colour applied before the solve (PullOptions.align, camera)
    pinhole_blur: dict = None  # the pinhole's background blur measured from the images (`measured_pinhole_blur`)

    def report(self):
        """A JSON-friendly report: radii, size, seconds per stage, the solve."""
        height, width = self.alpha.shape
        unknown = float(np.mean((self.trimap != 0) & (self.trimap != 255)))
        return {"rf_px": round(self.rf, 4), "rb_px": round(self.rb, 4), "width": width, "height": height,
                "trimap": {"source": self.trimap_source, "unknown_share": unknown},
                "seconds": self.seconds, "iterations": self.solve.iterations,
                "cg_iterations": self.solve.cg_iterations, "termination": self.solve.termination,
                "initial_costs": self.solve.initial_costs, "final_costs": self.solve.final_costs,
                "alpha_sigma": _sigma_report(self.alpha_sigma, self.trimap, self.solve.noise_variance),
                "calibration": self.calibration, "registration": self.registration,
                "pinhole_blur": self.pinhole_blur}


def trimap_options_for(trimap_options, solve_options):
    """`trimap_options` with the pinhole's background blur of `solve_options`
    (a dict or SolveOptions) where the trimap options leave it unset (None)."""
    opts = trimap_options or trimap_module.TrimapOptions()
    if opts.pinhole_bg_radius is not None:
        return opts
    radius = solver.make_options(solve_options).pinhole_bg_radius
    return dataclasses.replace(opts, pinhole_bg_radius=float(radius))


def check_sensor_images(pinhole, foreground, background):
    """float32 (H, W, 3) copies of the three sensor images, or ValueError."""
    out = []
    for name, image in (("pinhole", pinhole), ("foreground", foreground), ("background", background)):
        a = np.asarray(image)
        if not np.issubdtype(a.dtype, np.floating):
            raise ValueError(f"{name} image must hold floating-point linear values, got {a.dtype}")
        if a.ndim != 3 or a.shape[2] != 3:
            raise ValueError(f"{name} image must be H x W x 3, got shape {a.shape}")
        if min(a.shape[:2]) < 8:
            raise ValueError(f"{name} image is too small ({a.shape[1]}x{a.shape[0]})")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} image holds non-finite values")
        out.append(np.ascontiguousarray(a, dtype=np.float32))
    if not (out[0].shape == out[1].shape == out[2].shape):
        raise ValueError("the three images differ in size: "
                         + ", ".join(f"{a.shape[1]}x{a.shape[0]}" for a in out))
    return out


def radii_from_camera(camera):
    """(r_F, r_B) from a CAMERA.json mapping (its measured rf_px and rb_px
    when present, else the lens keys); ValueError naming what is wrong."""
    values = camera_values(camera)
    if "rf_px" in values and "rb_px" in values:
        return values["rf_px"], values["rb_px"]
    return camera_radii(values)


def camera_dict(camera):
    """A CAMERA.json mapping as a new dict (from a mapping or an object with ``to_dict``)."""
    return dict(camera.to_dict() if hasattr(camera, "to_dict") else camera)


def resolve_radii(rf, rb, camera, images=None, registration=None):
    """(rf, rb, camera as a dict or None) from either the radii or a camera
    (a CAMERA.json mapping or an object with ``to_dict``); ValueError when
    both are given.  With neither, the radii are estimated from `images`
    (`calibrate.calibrate`, told the `registration` they went through; the
    camera returned holds what it found), or ValueError when there are none."""
    if camera is None and rf is None and rb is None and images is not None:
        from .calibrate import calibrate
        # (pull registers the sensors itself, with PullOptions.align)
        camera = calibrate(*images, align=False, registration=registration)
    if camera is not None:
        if rf is not None or rb is not None:
            raise ValueError("give either rf/rb or camera, not both")
        camera = camera_dict(camera)
        return (*radii_from_camera(camera), camera)
    if rf is None or rb is None:
        raise ValueError("the blur radii are needed: give rf and rb, or a camera")
    return float(rf), float(rb), None


def check_radii(rf, rb, shape):
    """ValueError unless both radii are positive (the trimap needs blur) and
    pass the solver's own check (at most a quarter of the image), so that
    `pull` fails before its trimap stage."""
    for name, r in (("rf", rf), ("rb", rb)):
        _core.check_blur_radius(name, model.check_radius(name, r, positive=True), int(shape[0]), int(shape[1]))


def pull(pinhole, foreground, background, *, rf=None, rb=None, camera=None, trimap=None,
         options=None):
    """Pull a matte from the three sensor images with no user input.

    Parameters
    ----------
    pinhole, foreground, background : (H, W, 3) float arrays, linear [0, 1]
        The pinhole, foreground-focused and background-focused images.
    rf, rb : float, optional
        Blur radii (px); r_F blurs the foreground plane in the
        background-focused image, r_B the background plane in the
        foreground-focused image.  Give them or `camera`; with neither,
        they are estimated from the images (`defocusmatte.calibrate`) and
        the result's ``calibration`` says what was found.
    camera : dict, optional
        CAMERA.json contents (focal_mm, pixel_um, fg_depth_m, bg_depth_m,
        lens_fnumber); the radii follow from Eq. 2.  Where neither it
        (``pinhole_bg_radius_px``) nor `options` give the pinhole's own
        background blur, it is measured over the background and taken where
        the images reject the value Eq. 2 gives (`measured_pinhole_blur`;
        the result's ``pinhole_blur`` says what was measured).
    trimap : (H, W) array, optional
        A user trimap (0 = background, 255 = foreground, else unknown);
        replaces the automatic trimap from defocus.
    options : PullOptions, optional

    Returns
    -------
    PullResult
    """
    opts = options or PullOptions()
    notify = opts.progress or (lambda stage: None)
    images = check_sensor_images(pinhole, foreground, background)
    t0 = time.perf_counter()
    images, registration, valid = registered_images(images, rf, rb, camera, opts.align, opts.mirror)
    estimated = camera is None and rf is None and rb is None
    rf, rb, camera = resolve_radii(rf, rb, camera, images=images, registration=registration)
    calibration = {**camera, **(registration or {})} if estimated else None
    seconds = {"calibrate": time.perf_counter() - t0} if estimated or opts.align else {}
    check_radii(rf, rb, images[0].shape)

    solve_options = real_camera_solve_options(opts.solve, camera)
    pinhole_blur = None
    if not estimated and not pinhole_blur_is_given(camera, opts):
        t1 = time.perf_counter()
        solve_options["pinhole_bg_radius"], pinhole_blur = measured_pinhole_blur(
            images, rb, solve_options.get("pinhole_bg_radius", 0.0), registration)
        seconds["pinhole_blur"] = time.perf_counter() - t1
    trimap_options = trimap_options_for(opts.trimap, solve_options)
    # before any stage: the automatic trimap may leave any share unknown
    user_trimap = None if trimap is None else trimap_module.read_trimap(trimap)
    share = 1.0 if user_trimap is None else float(np.mean(user_trimap == trimap_module.UNKNOWN))
    solver.check_memory(*images[0].shape[:2], share, solve_options, radius=max(rf, rb))
    t0 = time.perf_counter()
    notify("trimap")
    if trimap is not None:
        tri = _unknown_outside(user_trimap, valid)
        source = "user"
    else:
        tri = automatic_trimap(images, rf, rb, trimap_options, valid, registration)
        source = "defocus"
    seconds["trimap"] = time.perf_counter() - t0

    result = finish_pull(images, rf, rb, tri, source, opts, solve_options, seconds=seconds,
                         trimap_options=trimap_options, valid=valid)
    result.calibration = calibration
    result.registration = registration
    result.pinhole_blur = pinhole_blur
    return result


def automatic_trimap(images, rf, rb, trimap_options, valid, registration=None):
    """`pull`'s trimap from defocus, unknown outside `valid` and validated
    (`_unknown_outside`); ValueError when it found no definite pixel of
    either layer.  With a `registration` whose ``align`` resampled a focused
    sensor (`calibrate.moves_off_the_grid`: not a mirror's flip), each is
    compared with the pinhole as it sees it (`calibrate.pinhole_as_registered`)
    and the cues allow for ``TrimapOptions.registration_px``."""
    tri = registered_trimap(images, rf, rb, trimap_options, registration)
    if not np.any((tri == 0) | (tri == 255)):
        height, width = tri.shape
        raise ValueError(f"the automatic trimap found no definite foreground or background in this "
                         f"{width}x{height} frame (the background needs texture, and the frame must be "
                         f"several blur radii wide); give a trimap (--trimap)")
    return _unknown_outside(tri, valid)


def registered_trimap(images, rf, rb, trimap_options, registration=None):
    """The trimap from defocus of `images` that `registration` (or None) registered, each resampled
    sensor compared with the pinhole as it sees it (`automatic_trimap`, before its checks)."""
    from . import calibrate
    pinholes = calibrate.pinholes_as_registered(images[0], registration)
    return trimap_module.trimap_from_defocus(*images, rf, rb, trimap_options, pinholes=pinholes)


def _unknown_outside(tri, valid):
    """`tri` unknown outside `valid` (the border a registration moved in: no
    sensor saw it as the pinhole did; the solve drops the focused sensors'
    rows there, `sensor_pixel_weights`), validated."""
    if not valid.all():
        tri = np.where(valid, tri, trimap_module.UNKNOWN).astype(np.uint8)
    return trimap_module.validate_trimap(tri, valid.shape)


def registered_images(images, rf, rb, camera, align, mirror=None):
    """(images, the registration applied or None, the pixels it could fill): with `align` the sensors are
    registered here (`calibrate.register`, on top of the camera's lens keys; `mirror` flips a sensor
    first); with `mirror` alone they are only flipped; else the camera's own ``align`` / ``colour`` are
    applied where it has them."""
    from . import calibrate
    camera = camera_dict(camera) if camera is not None else {}
    if align:
        radius = max(rf, rb) if rf is not None and rb is not None else None
        registration = calibrate.register(*images, radius=radius, mirror=mirror)
    elif mirror:
        h, w = images[0].shape[:2]
        registration = {"align": {k: calibrate.mirror_matrix(v, w, h).tolist() for k, v in mirror.items()}}
    elif "align" in camera or "colour" in camera:
        registration = {k: camera[k] for k in ("align", "colour") if k in camera}
    else:
        return images, None, np.ones(images[0].shape[:2], bool)
    *registered, valid = calibrate.apply_camera(*images, registration)
    return tuple(registered), registration, valid


UNTEXTURED_STARTS = ("geodesic", "colour", "paint")


def check_untextured_start(kind):
    """ValueError unless `kind` is one of UNTEXTURED_STARTS."""
    if kind not in UNTEXTURED_STARTS:
        raise ValueError(f"untextured_start must be one of {', '.join(UNTEXTURED_STARTS)}, not {kind!r}")


def untextured_alpha_start(pinhole, trimap, kind):
    """The solver's alpha start where the background shows no texture
    (`PullOptions.untextured_start`): P(foreground) per pixel of the trimap's
    undecided region, or None to let the solver paint it in ("paint", or no
    definite pixels of one layer)."""
    check_untextured_start(kind)
    if kind == "geodesic":
        return geodesic.geodesic_foreground_probability(pinhole, trimap)
    if kind == "colour":
        return trimap_module.colour_foreground_probability(pinhole, trimap)
    return None


def solver_untextured_start(images, tri, source, opts):
    """The untextured start (`untextured_alpha_start`) `pull` hands the
    solver: for an automatic trimap only (`pull --trimap` stays the twin of
    defocusmatte-cli solve, whose start there is 1/2: a user's trimap leaves a
    narrow band, where a start painted in from the opaque side makes
    translucent hair too opaque); else None."""
    if source == "user":
        return None
    return untextured_alpha_start(images[0], tri, opts.untextured_start)


def sensor_pixel_weights(valid):
    """`solver.solve`'s ``pixel_weights`` for registered images: the focused sensors' rows dropped outside
    `valid` (the border the registration warp moved in, where they saw nothing); None when all is valid."""
    if valid is None or np.all(valid):
        return None
    seen = np.ascontiguousarray(valid, np.float32)
    return (None, seen, seen)


def finish_pull(images, rf, rb, tri, source, opts, solve_options, *, solve=None, seconds=None,
                trimap_options=None, valid=None):
    """The stages of `pull` after its trimap, for callers that made the
    trimap themselves (`video`): the solve (``solve()``, by default
    `solver.solve` on the images and `tri`), the second pass where
    ``opts.second_pass`` asks for it and the trimap is not the user's
    (`source` != "user"), post-processing; a PullResult whose seconds add
    to `seconds` (the stages before).  `trimap_options` (default
    ``opts.trimap``) refine the trimap in the second pass; `valid` (default
    all) is where the registered focused sensors saw the pinhole's pixels
    (`sensor_pixel_weights`)."""
    check_untextured_start(opts.untextured_start)  # before any solve
    weights = sensor_pixel_weights(valid)
    notify = opts.progress or (lambda stage: None)
    seconds = dict(seconds or {})
    t0 = time.perf_counter()
    notify("solve")
    if solve is None:
        result = solver.solve(*images, tri, rf, rb, solve_options,
                              untextured_alpha=solver_untextured_start(images, tri, source, opts),
                              pixel_weights=weights)
    else:
        result = solve()
    seconds["solve"] = time.perf_counter() - t0
    if opts.second_pass and source != "user":
        t0 = time.perf_counter()
        notify("second pass")
        refined = trimap_module.refine_trimap(result.alpha, trimap_options or opts.trimap, max(rf, rb))
        # the refinement may only shrink what was called known, never invent new known pixels
        refined = np.where((tri == 0) | (tri == 255), tri, refined).astype(np.uint8)
        try:
            trimap_module.validate_trimap(refined, images[0].shape[:2])
            result = solver.solve(*images, refined, rf, rb, solve_options,
                                  initial=(result.alpha, result.foreground, result.background),
                                  pixel_weights=weights)
            tri = refined
        except ValueError:
            pass  # nothing left unknown: keep the first solve
        seconds["second_pass"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    alpha, foreground, alpha_sigma = result.alpha, result.foreground, result.alpha_sigma
    if opts.post_process:
        notify("post-process")
        opts.post.check()
        evidence = opts.post.bound_evidence
        gap = (post_module.bound_gap(result.alpha, result.foreground, result.background, images[0], images[1], tri,
                                     rf, rb, focused_weights=None if weights is None else weights[1])
               if evidence > 0 else np.full(result.alpha.shape, np.inf))  # no snap: no evidence needed
        alpha = post_module.snapped(result.alpha, gap, evidence)
        alpha = post_module.post_process(alpha, tri, opts.post, radius=max(rf, rb))
        # the spread about the alpha that ships, the snap's decision included
        alpha_sigma = post_module.shipped_alpha_sigma(result.alpha, result.alpha_sigma, alpha, gap, evidence)
        # F to the alpha it ships with, so that the layers composite back to the photograph
        foreground = post_module.refit_foreground(alpha, result.alpha, result.foreground, result.background,
                                                  images[0], solver.make_options(solve_options).pinhole_bg_radius)
    seconds["post"] = time.perf_counter() - t0
    seconds["total"] = sum(v for k, v in seconds.items() if k != "total")
    return PullResult(alpha=np.asarray(alpha, np.float32), foreground=foreground,
                      background=result.background, trimap=tri, raw_alpha=result.alpha, rf=rf,
                      rb=rb, seconds=seconds, solve=result, trimap_source=source, alpha_sigma=alpha_sigma)

"""One frame's matte, with optional help from other frames (temporal starts)."""
from __future__ import annotations

import dataclasses
import time

import cv2
import numpy as np

from .. import pipeline
from .. import solver
from .. import trimap as trimap_module

from .options import FrameResult, TemporalOptions


def background_seen(images, rf, rb, trimap_options=None, *, alpha=None, temporal=None, camera=None,
                    mirror=None):
    """Where a frame shows its background for sure: (H, W) bool.

    With a solved matte (`alpha`), the pixels with alpha below
    ``temporal.background_alpha``, shrunk by ``temporal.background_margin``;
    otherwise the definite background of the automatic trimap `pull` makes
    of the frame: with the `camera`'s ``align`` / ``colour`` (a registered
    clip) or `mirror` (``PullOptions.mirror``) applied to its sensors first,
    as `pull` applies them (`pipeline.registered_images`,
    `pipeline.registered_trimap`), and only where the registration filled
    the pixel.
    """
    temporal = temporal or TemporalOptions()
    if alpha is not None:
        seen = np.asarray(alpha) < temporal.background_alpha
        margin = temporal.background_margin
        if margin >= 1:
            seen = cv2.erode(seen.astype(np.uint8), trimap_module.disk_footprint(margin),
                             borderType=cv2.BORDER_CONSTANT, borderValue=1).astype(bool)
        return seen
    registered, registration, valid = pipeline.registered_images(tuple(images), rf, rb, camera, False, mirror)
    tri = pipeline.registered_trimap(registered, rf, rb, trimap_options, registration)
    return (tri == trimap_module.BACKGROUND) & valid


def background_fill(trimap, neighbours):
    """The background that adjacent frames saw where this frame hides it.

    Parameters
    ----------
    trimap : (H, W) uint8
        This frame's trimap; its background is hidden wherever it is not 0.
    neighbours : sequence of (pinhole, seen)
        Other frames' pinhole images and where they saw the background
        (`background_seen`).  Static camera and background assumed: pixel
        (x, y) shows the same background point in every frame.

    Returns
    -------
    filled : (H, W) bool
        Hidden here and seen by at least one neighbour.
    values : (H, W, 3) float32
        The mean of those neighbours' pinhole values (0 elsewhere).
    """
    hidden = np.asarray(trimap) != trimap_module.BACKGROUND
    total = None
    count = np.zeros(hidden.shape, np.float64)
    for pinhole, seen in neighbours:
        pinhole = np.asarray(pinhole, np.float64)
        if total is None:
            total = np.zeros(pinhole.shape, np.float64)
        seen = np.asarray(seen, bool) & hidden
        total[seen] += pinhole[seen]
        count += seen
    filled = count > 0
    values = np.zeros(hidden.shape + (3,) if total is None else total.shape, np.float32)
    if total is not None:
        values[filled] = (total[filled] / count[filled, None]).astype(np.float32)
    return filled, values


def estimate(images, trimap, rf, rb, solve_options=None, untextured_alpha=None):
    """The solver's own start (alpha0, F0, B0) at this size: a solve with
    ``max_iterations=0, levels=1`` (``initial`` of the options honoured;
    `untextured_alpha` as `defocusmatte.solver.solve` takes it)."""
    result = solver.solve(*images, trimap, rf, rb, {**(solve_options or {}), "max_iterations": 0, "levels": 1},
                          untextured_alpha=untextured_alpha)
    return result.alpha, result.foreground, result.background


def initial_background(images, trimap, rf, rb, neighbours, *, solve_options=None, start=None):
    """The solver's start with the background filled from adjacent frames.

    Parameters
    ----------
    images : (pinhole, foreground, background)
        Frame t's sensor images, float32 linear.
    trimap : (H, W) uint8
        Frame t's trimap.
    rf, rb : float
        Blur radii (px).
    neighbours : sequence of (pinhole, seen)
        See `background_fill`.
    solve_options : dict, optional
        Solver options of the estimate.
    start : (alpha, F, B), optional
        A start to fill instead of the solver's estimate (e.g. the previous
        frame's matte).

    Returns
    -------
    alpha0, F0, B0 : arrays
        The start at full size; B0 comes from the neighbours where `filled`,
        from the solver's estimate (the background-focused sensor, painted
        behind definite foreground) elsewhere.
    filled : (H, W) bool
        Where B0 came from the neighbours.
    """
    if start is None:
        start = estimate(images, trimap, rf, rb, solve_options)
    alpha0, f0, b0 = (np.array(a, np.float32, copy=True) for a in start)
    filled, values = background_fill(trimap, neighbours)
    b0[filled] = values[filled]
    return alpha0, f0, b0, filled


def propagated_trimap(previous_alpha, own_trimap, rf, rb, temporal=None, trimap_options=None):
    """Frame i+1's trimap from frame i's final matte (paper §8.3).

    Returns the merged trimap (see `TemporalOptions.propagate_merge`), or
    `own_trimap` when the merge leaves no usable trimap.
    """
    temporal = temporal or TemporalOptions()
    opts = dataclasses.replace(trimap_options or trimap_module.TrimapOptions(),
                               refine_margin=temporal.propagate_margin)
    prop = trimap_module.refine_trimap(previous_alpha, opts, radius=max(rf, rb))
    if temporal.propagate_merge == "both":
        merged = np.where(prop == own_trimap, own_trimap, trimap_module.UNKNOWN).astype(np.uint8)
    else:
        merged = prop
    try:
        trimap_module.validate_trimap(merged, own_trimap.shape)
    except ValueError:
        return own_trimap
    return merged


def solve_from(images, tri, rf, rb, solve_options=None, start=None, *, fill=None, coarse_to_fine=True,
               untextured_alpha=None, pixel_weights=None):
    """`defocusmatte.solver.solve` from a given start, keeping coarse-to-fine.

    The start (None: the solver's own estimate at full size) with ``fill``
    applied to its background goes to the core with
    ``start_at_every_level``: the core averages it down to seed every
    pyramid level and lays each coarser level's solve onto it (its
    prolongation, ``start + up(coarse - down(start))``).  With neither a
    start nor a fill this is `defocusmatte.solver.solve` itself.

    Parameters
    ----------
    images, tri, rf, rb, solve_options
        As `defocusmatte.solver.solve`.
    start : (alpha, F, B), optional
        Full-size start (e.g. the previous frame's matte).
    fill : (mask, values), optional
        Background values that replace B0 where ``mask`` (`background_fill`).
    coarse_to_fine : bool
        False: the full size only (what the core does with a plain start).
    untextured_alpha : (H, W) array, optional
        As `defocusmatte.solver.solve`: the solver's own start (no `start`
        given) takes it.
    pixel_weights : optional
        As `defocusmatte.solver.solve` (`pipeline.sensor_pixel_weights`).

    Returns
    -------
    SolveResult
        With iterations summed over the levels.
    """
    if start is None and fill is None:
        return solver.solve(*images, tri, rf, rb, solve_options, untextured_alpha=untextured_alpha,
                            pixel_weights=pixel_weights)
    own = start if start is not None else estimate(images, tri, rf, rb, solve_options, untextured_alpha)
    own = tuple(np.array(a, np.float32, copy=True) for a in own)
    if fill is not None:
        mask = np.asarray(fill[0], bool)
        own[2][mask] = np.asarray(fill[1], np.float32)[mask]
    options = solver.SolveOptions(solver.make_options(solve_options))  # a copy: the caller's stays as it was
    options.start_at_every_level = bool(coarse_to_fine)
    return solver.solve(*images, tri, rf, rb, options, initial=own, pixel_weights=pixel_weights)


def pull_frame(pinhole, foreground, background, *, rf, rb, camera=None, options=None, temporal=None,
               neighbours=(), previous=None):
    """Pull one video frame's matte, with optional help from other frames.

    Parameters
    ----------
    pinhole, foreground, background : (H, W, 3) float arrays, linear
        The frame's three sensor images.
    rf, rb : float
        Blur radii (px), as in `defocusmatte.pipeline.pull`.
    camera : dict, optional
        CAMERA.json contents, if the radii came from one: `pipeline.pull`
        takes more from it (the pinhole's own background blur).
    options : PullOptions, optional
    temporal : TemporalOptions, optional
    neighbours : sequence of (pinhole, seen)
        For ``temporal.background_frames``: adjacent frames' pinhole images
        and where they saw the background (`background_seen`).
    previous : dict, optional
        The previous frame's ``alpha`` (final), ``raw_alpha``,
        ``foreground`` and ``background``, for ``start_from_previous`` and
        ``propagate_trimap``.

    Returns
    -------
    FrameResult
        With no temporal help this is exactly `defocusmatte.pipeline.pull`.
    """
    opts = dataclasses.replace(options or pipeline.PullOptions(), progress=None)
    temporal = temporal or TemporalOptions()
    use_previous = previous is not None and temporal.start_from_previous
    use_propagation = previous is not None and temporal.propagate_trimap
    use_neighbours = temporal.background_frames > 0 and len(neighbours) > 0
    info = {"trimap_source": "defocus", "start": "default", "background_filled_share": 0.0,
            "neighbours": len(neighbours) if use_neighbours else 0}
    if not (use_previous or use_propagation or use_neighbours):
        if camera is not None:
            result = pipeline.pull(pinhole, foreground, background, camera=camera, options=opts)
        else:
            result = pipeline.pull(pinhole, foreground, background, rf=rf, rb=rb, options=opts)
        info["unknown_share"] = float(np.mean(result.trimap == trimap_module.UNKNOWN))
        return FrameResult(result, info)
    # the stages of `pull` up to its trimap, as `pull` runs them
    images = pipeline.check_sensor_images(pinhole, foreground, background)
    images, registration, valid = pipeline.registered_images(images, rf, rb, camera, opts.align, opts.mirror)
    solve_options = pipeline.real_camera_solve_options(opts.solve, camera)
    solver.check_memory(*images[0].shape[:2], 1.0, solve_options, radius=max(rf, rb))
    extra = {}
    t0 = time.perf_counter()
    trimap_options = pipeline.trimap_options_for(opts.trimap, solve_options)
    tri = pipeline.automatic_trimap(images, rf, rb, trimap_options, valid, registration)
    source = "defocus"
    if use_propagation:
        merged = propagated_trimap(previous["alpha"], tri, rf, rb, temporal, opts.trimap)
        if merged is not tri:
            tri, source = merged, f"propagated ({temporal.propagate_merge})"
    extra["trimap"] = time.perf_counter() - t0
    start = fill = None
    if use_previous:
        start = (previous["raw_alpha"], previous["foreground"], previous["background"])
        info["start"] = "previous"
    if use_neighbours:
        t0 = time.perf_counter()
        fill = background_fill(tri, neighbours)
        unknown = tri == trimap_module.UNKNOWN
        info["background_filled_share"] = float(fill[0][unknown].mean()) if unknown.any() else 0.0
        info["start"] = info["start"] + "+background from neighbours"
        extra["background_fill"] = time.perf_counter() - t0
    result = pipeline.finish_pull(
        images, rf, rb, tri, source, opts, solve_options, seconds=extra, valid=valid,
        solve=lambda: solve_from(
            images, tri, rf, rb, solve_options, start, fill=fill, coarse_to_fine=temporal.coarse_to_fine,
            untextured_alpha=pipeline.solver_untextured_start(images, tri, source, opts),
            pixel_weights=pipeline.sensor_pixel_weights(valid)))
    info["trimap_source"] = source
    info["unknown_share"] = float(np.mean(tri == trimap_module.UNKNOWN))
    return FrameResult(result, info)



"""Tuning scenes only (issue 19 §3-§4): the automatic trimap and the solver's
start over large texture-less regions.

Scenes: the tuning split's ten (``t0``..``t9``), the 30 extended tuning scenes
over procedural backgrounds (``smooth``, as in pull_options_tuning.py) and the
twelve ``g`` scenes of `wide_blur_specs`: every tuning matte over the tuning
gradient (r_B 10 px) and sky (r_B 12 px) at 0.4 % noise, pinhole f/10, where a
wide blur leaves most of a smooth background undecided.  ``all`` is the 52.
``fine`` is six more, ``f0``..``f5`` of `fine_blur_specs`: every tuning matte
over the tuning split's fine weave at r_B 9 px, 0.4 % noise and pinhole f/9.6,
whose own background blur (1.5 px) leaves a tenth of the weave's contrast in
I_P and none in I_F: a background textured in I_B alone.  ``all+fine`` is the 58.
``weave`` is twelve more, ``w0``..``w11`` of `weave_specs`: the tuning mattes (two
each) over weaves of fresh tuning seeds (period 3-6 px as each seed draws it),
each capture by Latin hypercube over the split's ranges of r_B, noise and
pinhole f-number: the split had one weave, these are its kind drawn as the
split draws a scene.  ``all+fine+weave`` is the 70.

    .venv/bin/python benchmarks/adhoc/untextured_regions.py trimap CACHE all '{}' '{"fill_radius":0}'
    .venv/bin/python benchmarks/adhoc/untextured_regions.py pull CACHE all \
        '{"pull":{"untextured_start":"colour"}}' '{}'

(The session-13 figures of docs/tuning_history.md with ``fill_density`` need
docs/experiments/trimap_fill_density.patch applied.)

    .venv/bin/python benchmarks/adhoc/untextured_regions.py start CACHE all '{"sharpness":4,"sigma":1.5}' \
        '{"sharpness":4,"sigma":1.5,"power":1}' '{"sharpness":8,"sigma":2,"image":1}'

``start``: the solver's start alone, no solve: SAD (/1000) over the automatic
trimap's unknown pixels of the colour model's P(foreground) and of geodesic
starts (``sigma`` of `geodesic.edge_cost`, ``power`` the exponent of the
gradient norm in the step cost (2: the product's), ``sharpness``, ``image``
the sensor the cost is read from: 0 pinhole, 1 foreground-focused).
``trimap``: wrong known pixels and the unknown share (%, `metrics.trimap_errors`)
and the SAD (/1000) of the wrong foreground labels, per TrimapOptions override set.
``breakdown``: `pull`'s shipped frame SAD (default options) over closed form's given the user trimap, split
by the automatic trimap's label and the truth: known background that is not (alpha_gt > 0.05), known
foreground that is not (< 0.95), and unknown pixels that are background (alpha_gt < 0.02), opaque (> 0.98)
or mixed; per scene and the mean share over the scenes.
``oracle``: `pull` (shipped, over closed form given the user trimap) with the
automatic trimap as it is, and with its wrong known pixels (called foreground
where alpha_gt < 0.999, background where alpha_gt > 0.001; dilated by 3 px)
made unknown, the same solve options and start (of the option sets, only the
first one's ``"trimap"`` overrides are read).  ``pull``: shipped and raw frame SAD over
pymatting closed form given the benchmark's user trimap, per option set as in
pull_options_tuning.py (``{"pull": {...}, "trimap": {...}, "solve": {...}}``, and
``"user_trimap": true`` for the benchmark's user trimap instead of the automatic one);
an option set whose automatic trimap equals the previous set's on a scene and
whose pull options are the same is not pulled twice.  Renders and user
trimaps are cached in CACHE.  With ``UR_BAYER=RGGB`` (or another pattern) in the environment, every
sensor image is first recorded as that Bayer mosaic and demosaiced (`bayer.demosaic`, Malvar), for `pull`
and the peer alike.  Never run on the validation split.
"""
from __future__ import annotations

import dataclasses
import json
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_validation  # noqa: E402
import peers  # noqa: E402
import pull_options_tuning as tuning  # noqa: E402
import validation_split  # noqa: E402
from defocusmatte import bayer, geodesic, metrics, pipeline, trimap  # noqa: E402

WIDE_BLUR = (("gradient", 10.0), ("sky", 12.0))


def wide_blur_specs():
    """The ``g`` scenes: each tuning matte over the tuning split's gradient and sky at a wide blur."""
    grounds = {b.kind: b for b in validation_split.backgrounds("tuning") if b.kind != "photo"}
    specs = []
    for j, (kind, rb) in enumerate(WIDE_BLUR):
        for i, matte in enumerate(validation_split.TUNING_MATTES):
            specs.append(validation_split.SceneSpec("tuning", 900 + 10 * j + i, matte, grounds[kind], rb, 0.004,
                                                    10.0, 7_700_000 + 10 * j + i))
    return specs


FINE_BLUR = (9.0, 9.6)  # r_B (px) and the pinhole's f-number of the ``f`` scenes
WEAVE_DRAWS = 12  # the ``w`` scenes: weaves of fresh tuning seeds


def weave_specs():
    """The ``w`` scenes: the tuning mattes (two each) over weaves drawn from fresh tuning seeds (the
    procedural ``fine`` kind, period 3-6 px and angle as its seed draws them), each capture by Latin
    hypercube over the split's ranges, as `validation_split.scene_specs` draws them."""
    rng = np.random.default_rng(7_900_100)
    rb = validation_split._latin_hypercube(rng, WEAVE_DRAWS, *validation_split.RB_RANGE)
    noise = validation_split._latin_hypercube(rng, WEAVE_DRAWS, *validation_split.NOISE_RANGE, zero_lowest=True)
    fnumber = validation_split._latin_hypercube(rng, WEAVE_DRAWS, *validation_split.PINHOLE_FNUMBER_RANGE)
    mattes = validation_split.TUNING_MATTES
    return [validation_split.SceneSpec("tuning", 960 + i, mattes[i % len(mattes)],
                                       validation_split.BackgroundSpec("fine", "fine", 7_900_000 + i),
                                       float(rb[i]), float(noise[i]), float(fnumber[i]), 7_900_200 + i)
            for i in range(WEAVE_DRAWS)]


def fine_blur_specs():
    """The ``f`` scenes: each tuning matte over the tuning split's fine weave, the pinhole's own blur near
    the first zero of its disk's response at the weave's frequency."""
    ground = next(b for b in validation_split.backgrounds("tuning") if b.kind == "fine")
    rb, fnumber = FINE_BLUR
    return [validation_split.SceneSpec("tuning", 950 + i, matte, ground, rb, 0.004, fnumber, 7_800_000 + i)
            for i, matte in enumerate(validation_split.TUNING_MATTES)]


def scene_names(arg):
    if arg == "all":
        return [f"t{k}" for k in range(10)] + tuning.scene_names("smooth") + [f"g{k}" for k in range(12)]
    if arg == "fine":
        return [f"f{k}" for k in range(len(validation_split.TUNING_MATTES))]
    if arg == "all+fine":
        return scene_names("all") + scene_names("fine")
    if arg == "weave":
        return [f"w{k}" for k in range(WEAVE_DRAWS)]
    if arg == "all+fine+weave":
        return scene_names("all+fine") + scene_names("weave")
    return tuning.scene_names(arg)


def scene_spec(name):
    """The SceneSpec of a scene name: ``gN`` (`wide_blur_specs`), ``fN`` (`fine_blur_specs`), ``wN``
    (`weave_specs`), else pull_options_tuning.py's."""
    if name[0] in "gfw":
        return {"g": wide_blur_specs, "f": fine_blur_specs, "w": weave_specs}[name[0]]()[int(name[1:])]
    return tuning.scene_spec(name)


def render_to_cache(spec, path):
    """Render the scene of `spec` (a validation_split.SceneSpec) and cache it at `path` as `load` reads it."""
    scene, user = validation_split.build_scene(spec)
    sensors, camera = bench_validation._render(scene, spec)
    _save(path, spec.label, sensors, camera.to_dict(), scene.alpha, user)


def _save(path, label, sensors, camera, gt, user):
    np.savez_compressed(path, label=label, sensors=np.stack(sensors), gt=gt, camera=json.dumps(camera), user=user)


def load(name, cache):
    path = os.path.join(cache, f"{name}.npz")
    if not os.path.exists(path):
        if name[0] in "gfw":
            render_to_cache(scene_spec(name), path)
        else:
            _save(path, *tuning.load(name))
    data = np.load(path)
    sensors = list(data["sensors"])
    pattern = os.environ.get("UR_BAYER")
    if pattern:  # each sensor recorded as a Bayer mosaic and demosaiced (Malvar) before anything reads it
        sensors = [bayer.demosaic(bayer.mosaic(np.ascontiguousarray(s, np.float32), pattern), pattern)
                   for s in sensors]
    return str(data["label"]), sensors, json.loads(str(data["camera"])), data["gt"], data["user"]


def automatic_trimap(sensors, camera, overrides):
    rf, rb = pipeline.radii_from_camera(camera)
    base = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, camera))
    return trimap.trimap_from_defocus(*sensors, rf, rb, dataclasses.replace(base, **overrides))


def _summary(tag, values, names):
    values = np.array(values)
    for label, keep in (("all", slice(None)), ("t + smooth", [n[0] in "tx" for n in names]),
                        ("g", [n[0] == "g" for n in names]), ("f", [n[0] == "f" for n in names]),
                        ("w", [n[0] == "w" for n in names])):
        v = values[keep]
        if v.size:
            yield tag, label, v


def trimap_main(cache, names, option_sets):
    rows = [[] for _ in option_sets]
    for name in names:
        label, sensors, camera, gt, _ = load(name, cache)
        line = f"{name:4s} {label:30s}"
        for k, overrides in enumerate(option_sets):
            tri = automatic_trimap(sensors, camera, overrides)
            e = metrics.trimap_errors(tri, gt)
            fg_cost = float(np.sum((tri == 255) * (1.0 - gt))) / 1000  # SAD of the wrong foreground labels
            rows[k].append((100 * e["known_wrong"], 100 * e["unknown_share"], fg_cost))
            line += f" | {100 * e['known_wrong']:5.2f} {100 * e['unknown_share']:4.1f} {fg_cost:6.3f}"
        print(line, flush=True)
    for k, r in enumerate(rows):
        r = np.array(r)
        for tag, label, v in _summary(json.dumps(option_sets[k]), r, names):
            print(f"{tag} {label}: wrong mean {v[:, 0].mean():.3f} worst {v[:, 0].max():.2f} "
                  f"over 2 %: {int(np.sum(v[:, 0] > 2))} of {len(v)}, unknown mean {v[:, 1].mean():.1f}, "
                  f"wrong-foreground SAD sum {v[:, 2].sum():.2f}")


def closed_form_sad(sensors, user, gt):
    """The peer's frame SAD (/1000): pymatting closed form on the pinhole image given the user trimap."""
    closed_form, _ = peers.PEERS["closed_form"](sensors[0], user)
    return metrics.sad(closed_form, gt)


def pull_main(cache, names, option_sets):
    ratios = [[] for _ in option_sets]
    for name in names:
        label, sensors, camera, gt, user = load(name, cache)
        peer = closed_form_sad(sensors, user, gt)
        line = f"{name:4s} {label:30s} closed form {peer:6.3f}"
        previous = None
        for k, option_set in enumerate(option_sets):
            opts = pipeline.PullOptions(solve=option_set.get("solve") or None, **option_set.get("pull", {}))
            opts.trimap = dataclasses.replace(opts.trimap, **option_set.get("trimap", {}))
            given = user if option_set.get("user_trimap") else None  # the benchmark's trimap instead of ours
            tri = given if given is not None else automatic_trimap(sensors, camera, option_set.get("trimap", {}))
            key = (option_set.get("pull"), option_set.get("solve"), given is None)
            if previous is not None and previous[0] == key and np.array_equal(previous[1], tri):
                shipped, raw = previous[2]
            else:
                result = pipeline.pull(*sensors, camera=camera, trimap=given, options=opts)
                shipped, raw = metrics.sad(result.alpha, gt) / peer, metrics.sad(result.raw_alpha, gt) / peer
            previous = (key, tri, (shipped, raw))
            ratios[k].append(shipped)
            line += f" | set {k}: shipped {shipped:6.2f} raw {raw:6.2f}"
        print(line, flush=True)
    for k, r in enumerate(ratios):
        for tag, label, v in _summary(json.dumps(option_sets[k]), r, names):
            print(f"{tag} {label}: mean {v.mean():.2f} geometric mean {np.exp(np.log(v).mean()):.3f} "
                  f"median {np.median(v):.2f} worst {v.max():.2f} wins {int(np.sum(v < 1))} of {len(v)}")


def _geodesic_start(images, tri, sigma=2.0, power=2.0, sharpness=8.0, image=0):
    cost = geodesic.edge_cost(images[image], sigma) ** (power / 2.0)
    return geodesic.probability_from_distances(*geodesic.geodesic_distances(cost, tri == 255, tri == 0), sharpness)


def start_main(cache, names, option_sets):
    sums = [[] for _ in range(len(option_sets) + 1)]
    for name in names:
        label, sensors, camera, gt, _ = load(name, cache)
        tri = automatic_trimap(sensors, camera, {})
        unknown = (tri != 0) & (tri != 255)
        colour = trimap.colour_foreground_probability(sensors[0], tri)
        starts = [np.full(gt.shape, 0.5) if colour is None else colour]
        starts += [_geodesic_start(sensors, tri, **o) for o in option_sets]
        line = f"{name:4s} {label:30s} unknown {unknown.mean():.2f} colour"
        for k, start in enumerate(starts):
            sums[k].append(np.abs(start - gt)[unknown].sum() / 1000)
            line += f" {sums[k][-1]:6.2f}"
        print(line, flush=True)
    for tag, v in zip(["colour"] + [json.dumps(o) for o in option_sets], sums):
        print(f"{tag}: sum {np.sum(v):.1f} mean {np.mean(v):.2f} worst {np.max(v):.2f}")


BREAKDOWN_PARTS = {
    "known bg wrong": lambda tri, gt: (tri == 0) & (gt > 0.05),
    "known fg wrong": lambda tri, gt: (tri == 255) & (gt < 0.95),
    "unknown bg": lambda tri, gt: (tri == 128) & (gt < 0.02),
    "unknown opaque": lambda tri, gt: (tri == 128) & (gt > 0.98),
    "unknown mixed": lambda tri, gt: (tri == 128) & (gt >= 0.02) & (gt <= 0.98),
}


def breakdown_main(cache, names, option_sets):
    shares = {part: [] for part in BREAKDOWN_PARTS}
    totals = []
    for name in names:
        label, sensors, camera, gt, user = load(name, cache)
        peer = closed_form_sad(sensors, user, gt)
        result = pipeline.pull(*sensors, camera=camera)
        error = np.abs(result.alpha - gt) / 1000  # as metrics.sad counts
        totals.append(float(error.sum()) / peer)
        line = f"{name:4s} {label:30s} closed form {peer:6.3f} | shipped {totals[-1]:6.2f} |"
        for part, where in BREAKDOWN_PARTS.items():
            shares[part].append(float(error[where(result.trimap, gt)].sum()) / peer)
            line += f" {part} {shares[part][-1]:5.2f}"
        print(line, flush=True)
    print(f"mean over {len(names)} scenes: shipped {np.mean(totals):.3f} | "
          + " | ".join(f"{part} {np.mean(v):.3f}" for part, v in shares.items()))


def oracle_main(cache, names, option_sets):
    for name in names:
        label, sensors, camera, gt, user = load(name, cache)
        peer = closed_form_sad(sensors, user, gt)
        opts = pipeline.PullOptions()
        opts.trimap = dataclasses.replace(opts.trimap, **option_sets[0].get("trimap", {}))
        result = pipeline.pull(*sensors, camera=camera, options=opts)
        tri = result.trimap.copy()
        wrong = ((tri == 255) & (gt < 0.999)) | ((tri == 0) & (gt > 0.001))
        tri[cv2.dilate(wrong.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0] = 128
        oracle = pipeline.finish_pull(sensors, result.rf, result.rb, tri, "auto", opts,
                                      pipeline.real_camera_solve_options(None, camera))
        print(f"{name:4s} {label:30s} closed form {peer:6.3f} | automatic {metrics.sad(result.alpha, gt) / peer:6.2f} "
              f"(unknown {np.mean(result.trimap == 128):.2f}) | wrong known made unknown "
              f"{metrics.sad(oracle.alpha, gt) / peer:6.2f} (unknown {np.mean(tri == 128):.2f})", flush=True)


def main(argv):
    mode, cache, which = argv[:3]
    os.makedirs(cache, exist_ok=True)
    option_sets = [json.loads(a) for a in argv[3:]] or [{}]
    {"trimap": trimap_main, "pull": pull_main, "start": start_main, "oracle": oracle_main,
     "breakdown": breakdown_main}[mode](cache, scene_names(which), option_sets)


if __name__ == "__main__":
    main(sys.argv[1:])

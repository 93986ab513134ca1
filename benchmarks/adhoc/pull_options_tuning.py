"""`pull` under option sets on TUNING scenes only (issue 19): per scene the
shipped (post-processed) and raw frame SAD over pymatting closed form given
the benchmark's user trimap, then mean / median / worst / wins per set.

Scenes: ``tN`` is scene N of ``validation_split.scene_specs("tuning")``;
``xN`` is scene N of the extended tuning scenes (every tuning matte over
every tuning background, ``trimap_segment.extended_specs``); ``smooth`` is
the 30 extended scenes over the procedural backgrounds (sky, gradient,
night, wall, fine).  Each option set is JSON: ``{"solve": {...}, "trimap":
{...}, "pull": {...}}`` (solver overrides of `pull`'s preset; TrimapOptions
fields; PullOptions fields); ``"user_trimap": true`` pulls with the
benchmark's user trimap instead of the automatic one.

    .venv/bin/python benchmarks/adhoc/pull_options_tuning.py t0,t1,t2,t3,t4,t5,t6,t7,t8,t9 \
        '{}' '{"trimap": {"segment_visible_bg": false}}'
    .venv/bin/python benchmarks/adhoc/pull_options_tuning.py smooth \
        '{}' '{"trimap": {"segment_visible_bg": false}}'

Never run this on the validation split: that split only judges.
"""
from __future__ import annotations

import dataclasses
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_validation  # noqa: E402
import peers  # noqa: E402
import trimap_segment  # noqa: E402
import validation_split  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402

PROCEDURAL = ("sky", "gradient", "night", "wall", "fine")


def scene_names(arg):
    if arg == "smooth":
        return [f"x{s.index}" for s in trimap_segment.extended_specs()
                if any(s.label.split(" / ")[1].startswith(k) for k in PROCEDURAL)]
    return arg.split(",")


def scene_spec(name):
    """The SceneSpec of a scene name: ``tN`` (the tuning split's) or ``xN`` (the extended tuning scenes)."""
    specs = validation_split.scene_specs("tuning") if name[0] == "t" else trimap_segment.extended_specs()
    return specs[int(name[1:])]


def load(name):
    spec = scene_spec(name)
    scene, user = validation_split.build_scene(spec)
    sensors, camera = bench_validation._render(scene, spec)
    return spec.label, sensors, camera.to_dict(), scene.alpha, user


def main(argv):
    names = scene_names(argv[0])
    option_sets = [json.loads(a) for a in argv[1:]] or [{}]
    ratios = [[] for _ in option_sets]
    for name in names:
        label, sensors, camera, gt, user = load(name)
        closed_form, _ = peers.PEERS["closed_form"](sensors[0], user)
        peer = metrics.sad(closed_form, gt)
        line = f"{name:4s} {label:30s} closed form {peer:6.3f}"
        for k, option_set in enumerate(option_sets):
            opts = pipeline.PullOptions(solve=option_set.get("solve") or None, **option_set.get("pull", {}))
            opts.trimap = dataclasses.replace(opts.trimap, **option_set.get("trimap", {}))
            given = user if option_set.get("user_trimap") else None  # the benchmark's trimap instead of ours
            result = pipeline.pull(*sensors, camera=camera, trimap=given, options=opts)
            shipped, raw = metrics.sad(result.alpha, gt) / peer, metrics.sad(result.raw_alpha, gt) / peer
            ratios[k].append(shipped)
            line += f" | set {k}: shipped {shipped:6.2f} raw {raw:6.2f}"
        print(line, flush=True)
    for k, r in enumerate(ratios):
        r = np.array(r)
        print(f"set {k} {json.dumps(option_sets[k])}: mean {r.mean():.2f} median {np.median(r):.2f} "
              f"worst {r.max():.2f} wins {int(np.sum(r < 1))} of {len(r)}")


if __name__ == "__main__":
    main(sys.argv[1:])

"""Random search over the robust trimap's options, on a tuning set kept apart
from the quality benchmark: the six alphamatting mattes over the NEXT
background in alphamatting.BACKGROUNDS and other noise seeds, plus the two
procedural scenes with other seeds; thin-lens renders, mild noise, r = 6.7.
Prints one JSON line per configuration (the defaults first): mean and worst
share of wrong known pixels and mean unknown share over the six mattes, and
(known wrong, unknown share) of the noise and hair scenes.
Arguments: number of random configurations, random seed."""
import json
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import numpy as np  # noqa: E402

import alphamatting
import bench_quality
import common  # noqa: E402
from defocusmatte import metrics, pipeline, synth  # noqa: E402
from defocusmatte import trimap as T  # noqa: E402

SIZE = (320, 240)
SPACE = dict(grow_fg=[0, 0.75, 1.5], grow_bg=[2, 3.5, 5, 8], grow_reach=[None, 10, 15, 20, 30, 40],
             fill_radius=[0, 3, 5, 7, 9], fg_erosion=[2, 3, 4, 5], smooth_erosion=[5, 7, 9, 11],
             bg_margin=[1, 2, 3, 4], bg_snr=[2, 3, 4], fg_snr=[1.7, 2.5])
# (strand_snr=[2.5, 3.5] was searched too; the stray-strand band it set was removed in session 12:
# it changed no tuning trimap, benchmarks/adhoc/trimap_ablation.py)


def scene_set(backdrop_shift, matte_seed, procedural_seed):
    """The six alphamatting mattes, matte i over BACKGROUNDS[(i + backdrop_shift) % 5]
    with noise seed i + matte_seed, and the procedural scenes with seed + procedural_seed;
    thin-lens renders with mild noise as bench_quality makes them.  Returns
    (scenes, rf, rb, camera), scenes a list of (sensors, alpha_gt)."""
    rf, rb, camera = common.camera_radii_for(bench_quality.RADIUS)
    scenes = []
    for index, name in enumerate(alphamatting.SCENES):
        loaded = alphamatting.load_scene(name, SIZE)
        backdrop = alphamatting.BACKGROUNDS[(index + backdrop_shift) % len(alphamatting.BACKGROUNDS)]
        scene = synth.Scene(name, loaded.alpha_gt, loaded.foreground, alphamatting.background(backdrop, SIZE))
        sensors, _ = bench_quality._render(scene, camera, rf, rb, seed=index + matte_seed)
        scenes.append((sensors, loaded.alpha_gt))
    for kind, background, seed in bench_quality.PROCEDURAL:
        seed += procedural_seed
        scene = synth.make_scene(kind, SIZE[1], SIZE[0], seed=seed, background=background)
        sensors = common.mild_noise(common.render_thin_lens(scene, camera, seed=seed), seed=seed)
        scenes.append((sensors, scene.alpha))
    return scenes, rf, rb, camera


def tuning_set():
    """The tuning set: the next background and other noise seeds than the benchmark's."""
    return scene_set(1, 100, 7)


def holdout_set():
    """A third set, used to pick nothing: the background after next, other seeds again."""
    return scene_set(2, 200, 14)


def bench_set():
    """The quality benchmark's own scenes, as bench_quality.run renders them."""
    return scene_set(0, 0, 0)


SETS = {"bench": bench_set, "tuning": tuning_set, "holdout": holdout_set}
SCENE_NAMES = list(alphamatting.SCENES) + [kind for kind, _, _ in bench_quality.PROCEDURAL]  # order of scene_set


def trimap_options(camera, overrides):
    """TrimapOptions(**overrides) with the camera's pinhole blur of the background
    unless the overrides set it, as `pull` makes them."""
    return pipeline.trimap_options_for(T.TrimapOptions(**overrides),
                                       {"pinhole_bg_radius": float(camera.pinhole_background_radius())})


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 150
    random.seed(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    scenes, rf, rb, camera = tuning_set()
    configs = [{}] + [{k: random.choice(v) for k, v in SPACE.items()} for _ in range(count)]
    for config in configs:
        rows = []
        for sensors, alpha in scenes:
            tri = T.trimap_from_defocus(*sensors, rf, rb, trimap_options(camera, config))
            e = metrics.trimap_errors(tri, alpha)
            rows.append((e["known_wrong"], e["unknown_share"]))
        r = np.array(rows)
        print(json.dumps({"options": config, "known_wrong": r[:6, 0].mean(), "worst": r[:6, 0].max(),
                          "unknown": r[:6, 1].mean(), "noise": list(r[6]), "hair": list(r[7])}), flush=True)


if __name__ == "__main__":
    main()

"""Synthetic scenes (issues 17 and 19 §2): the automatic trimap on the repo's own thin-lens scenes (hair and
noise over a textured and a smooth background, at two radii and two noise levels; 120 x 160, seed 3 or the
seeds given, the pinhole's f/12 blur passed on as `pull` does) with the TrimapOptions overrides of each option set: wrong
known pixels (%) and the unknown share (%) per scene.  Where a stage's test scene was found
(tests/test_trimap.py::STAGES).

    .venv/bin/python benchmarks/adhoc/trimap_stage_search.py '{}' '{"translucency_sigma":0}' ...
    .venv/bin/python benchmarks/adhoc/trimap_stage_search.py --radii 4.5,10 --noise 0.003,0.02 '{}' ...
    .venv/bin/python benchmarks/adhoc/trimap_stage_search.py --scenes hair --seeds 3,4,5 --radii 6.7,10,12 \
        --noise 0.002,0.004 '{}' '{"cross_margin":0}'     # hair over a smooth background with mild noise
"""
import argparse
import dataclasses
import itertools
import json

from defocusmatte import metrics, synth, trimap


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--radii", default="3,6.7")
    parser.add_argument("--noise", default="0,0.01")
    parser.add_argument("--scenes", default="hair,noise,square")
    parser.add_argument("--seeds", default="3")
    parser.add_argument("sets", nargs="*", default=["{}"])
    args = parser.parse_args(argv)
    sets = [json.loads(s) for s in args.sets]
    radii = [float(r) for r in args.radii.split(",")]
    noises = [float(n) for n in args.noise.split(",")]
    seeds = [int(s) for s in args.seeds.split(",")]
    for name, seed, background, r, noise in itertools.product(args.scenes.split(","), seeds, ("texture", "smooth"),
                                                              radii, noises):
        if name == "square" and background == "smooth":
            continue  # (the square scene has its own flat background)
        scene = synth.make_scene(name, 120, 160, seed=seed, background=background)
        camera = synth.camera_for_radius(r)
        sensors = synth.render_thin_lens(scene, camera, seed=seed)
        if noise:
            sensors = synth.degrade(sensors, synth.DegradeOptions(shot_noise=noise, read_noise=noise / 4),
                                    seed=seed)
        rf, rb = camera.radii()
        base = trimap.TrimapOptions(pinhole_bg_radius=rb * 1.6 / 12)
        line = f"{name:6s} seed {seed} {background:7s} r {r} n {noise}"
        for overrides in sets:
            tri = trimap.trimap_from_defocus(*sensors, rf, rb, dataclasses.replace(base, **overrides))
            e = metrics.trimap_errors(tri, scene.alpha)
            line += f" | {100 * e['known_wrong']:5.2f} {100 * e['unknown_share']:4.1f}"
        print(line, flush=True)


if __name__ == "__main__":
    main()

"""Issue 16's first step: where a whole `pull` spends its time, stage by stage.

    .venv/bin/python benchmarks/bench_profile.py [--scenes 3] [--repeats 3]

Per scene (the first N of the tuning split, `validation_split.scene_specs("tuning")`, 320x240, rendered as
bench_validation.py renders them; timing only, nothing is chosen on it): `pull` with the camera's CAMERA.json
and its automatic trimap, `repeats` times in this process, and pymatting's closed form on the pinhole image
with the user trimap for scale.  Medians over the repeats of: report.json's seconds per stage (trimap, solve,
post) and the solver's own per-level seconds (initial_levelK: the start at level K, solve_levelK: its
minimisation, K = 0 the full size; alpha_sigma), LM steps and CG iterations of the whole solve, and the
unknown share.  Absolute seconds on the shared 2-core machine are noisy: read the shares and ratios.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import alphamatting  # noqa: E402
from common import fmt, table  # noqa: E402
import validation_split as split_module  # noqa: E402
from bench_validation import _render  # noqa: E402


def profile_scene(spec, repeats):
    import peers
    from defocusmatte import pipeline

    scene, user = split_module.build_scene(spec)
    sensors, camera = _render(scene, spec)
    runs, walls = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        result = pipeline.pull(*sensors, camera=camera.to_dict())
        walls.append(time.perf_counter() - start)
        stages = {k: v for k, v in result.seconds.items() if k != "total"}
        solver = {k: v for k, v in result.solve.seconds.items() if k != "total"}
        runs.append((stages, solver, result.solve.iterations, result.solve.cg_iterations))
    peer_seconds = []
    for _ in range(repeats):
        _, seconds = peers.PEERS["closed_form"](sensors[0], user)
        peer_seconds.append(seconds)
    keys_stage = sorted({k for r in runs for k in r[0]})
    keys_solver = sorted({k for r in runs for k in r[1]})
    median = lambda values: float(np.median(values))  # noqa: E731
    return {"scene": spec.label, "wall": median(walls), "peer": median(peer_seconds),
            "stages": {k: median([r[0].get(k, 0.0) for r in runs]) for k in keys_stage},
            "solver": {k: median([r[1].get(k, 0.0) for r in runs]) for k in keys_solver},
            "iterations": median([r[2] for r in runs]), "cg": median([r[3] for r in runs]),
            "unknown": float(np.mean(result.trimap == 128))}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if not alphamatting.available(names=alphamatting.ALL_SCENES):
        print("bench_profile: ../shared/data/alphamatting is absent; nothing to measure")
        return 0
    rows = [profile_scene(spec, args.repeats) for spec in split_module.scene_specs("tuning")[:args.scenes]]
    for r in rows:
        print(f"\n{r['scene']}: pull {r['wall']:.2f} s wall (closed form {r['peer']:.2f} s, ratio "
              f"{r['wall'] / max(r['peer'], 1e-9):.0f}x), {r['unknown']:.0%} unknown, {r['iterations']:.0f} LM "
              f"steps, {r['cg']:.0f} CG iterations ({r['cg'] / max(r['iterations'], 1):.0f} per step)")
        body = [[f"pull: {k}", fmt(v), f"{v / r['wall']:.0%}"] for k, v in r["stages"].items()]
        body += [[f"solver: {k}", fmt(v), f"{v / r['wall']:.0%}"] for k, v in r["solver"].items()]
        print(table(["stage", "seconds (median)", "share of the wall time"], body))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Issue 16's first step: where a whole `pull` spends its time, stage by stage.

    .venv/bin/python benchmarks/bench_profile.py [--scenes 3] [--repeats 3]
    .venv/bin/python benchmarks/run_all.py --only speed   # the BENCHMARKS.md section (run())

Per scene (the first N of the tuning split, `validation_split.scene_specs("tuning")`, 320x240, rendered as
bench_validation.py renders them; timing only, nothing is chosen on it): `pull` with the camera's CAMERA.json
and its automatic trimap, `repeats` times in this process, and pymatting's closed form on the pinhole image
with the user trimap for scale.  Medians over the repeats of: report.json's seconds per stage (trimap, solve,
post) and the solver's own per-level seconds (initial_levelK: the start at level K, solve_levelK: its
minimisation, K = 0 the full size; alpha_sigma), LM steps and CG iterations of the whole solve, and the
unknown share.  Absolute seconds on the shared 2-core machine are noisy: read the shares and ratios.
Then `frame_sizes`: the first tuning scene rendered at each of `SIZES` (the same camera, so the same radii: a
wider view, not a finer one), one `pull` per size in a fresh process (`common.run_solve_worker`: wall and CPU
seconds, peak memory), against issue 16's bars, and a chart of seconds against frame size and against the
unknown share (benchmarks/plots/speed_seconds.png).
The section ends with `physical_limit`: the arithmetic of one J^T J product against what the cores sustain.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import alphamatting  # noqa: E402
import common  # noqa: E402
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
    return {"scene": spec.label, "rb": spec.rb_px, "wall": median(walls), "peer": median(peer_seconds),
            "stages": {k: median([r[0].get(k, 0.0) for r in runs]) for k in keys_stage},
            "solver": {k: median([r[1].get(k, 0.0) for r in runs]) for k in keys_solver},
            "iterations": median([r[2] for r in runs]), "cg": median([r[3] for r in runs]),
            "unknown": float(np.mean(result.trimap == 128))}


#: The bars of issue 16 at 320x240.
BAR_SECONDS = 2.0
BAR_OVER_CLOSED_FORM = 13.0
#: Its bars at larger frames: (width, height) -> (seconds, MiB of the pull's process at its peak).
SIZE_BARS = {(640, 480): (10.0, 1024.0), (1280, 720): (30.0, 3072.0)}
SIZES = ((320, 240), (640, 480), (1280, 720))


def frame_size_row(spec, size):
    """One `pull` of `spec` rendered at `size` (width, height) with the spec's camera (its radii and the
    pinhole's own blur, as CAMERA.json gives them) and its automatic trimap, in a fresh process."""
    from defocusmatte import pipeline

    scene, _ = split_module.build_scene(spec, size)
    sensors, camera = _render(scene, spec)
    rf, rb = pipeline.radii_from_camera(camera.to_dict())
    options = {"pinhole_bg_radius": pipeline.pinhole_background_radius(camera.to_dict())}
    stats = common.run_solve_worker(sensors, None, rf, rb, options, mode="pull")
    return {"size": size, "wall": stats["wall_s"], "cpu": stats["cpu_s"], "peak_mb": stats["peak_rss_mb"],
            "own_mb": stats["solve_own_mb"], "unknown": float(np.mean(stats["trimap"] == 128)),
            "iterations": stats["iterations"], "cg": stats["cg_iterations"],
            "trimap": stats["seconds"].get("pull_trimap", 0.0), "solve": stats["seconds"].get("pull_solve", 0.0)}


def frame_sizes(spec, scene_rows, sizes=SIZES):
    """The frame-size part of the section (markdown) and its chart: seconds against the frame's pixels (the
    rows of `frame_size_row`) and against the unknown share (those rows and `scene_rows`, the 320x240 table's)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [frame_size_row(spec, size) for size in sizes]
    body = [[f"{r['size'][0]}×{r['size'][1]}", f"{r['unknown']:.0%}", fmt(r["wall"]), fmt(r["cpu"]),
             fmt(r["trimap"]), fmt(r["solve"]), f"{r['iterations']}", f"{r['cg']}",
             fmt(1000 * r["solve"] / max(r["cg"], 1)), f"{r['peak_mb']:.0f}",
             "—" if r["own_mb"] is None else f"{r['own_mb']:.0f}"] for r in rows]
    verdicts = []
    for r in rows:
        if r["size"] not in SIZE_BARS:
            continue
        seconds, megabytes = SIZE_BARS[r["size"]]
        met = r["wall"] <= seconds and r["peak_mb"] <= megabytes
        verdicts.append(f"- Bar: {r['size'][0]}×{r['size'][1]} in ≤ {seconds:g} s within {megabytes / 1024:g} GB: "
                        f"{fmt(r['wall'])} s, process peak {r['peak_mb']:.0f} MiB -> **{'met' if met else 'not met'}**.")
    common.PLOTS_DIR.mkdir(parents=True, exist_ok=True)
    name = "speed_seconds.png"
    figure, (by_size, by_share) = plt.subplots(1, 2, figsize=(10, 4))
    pixels = [r["size"][0] * r["size"][1] / 1e6 for r in rows]
    by_size.plot(pixels, [r["wall"] for r in rows], "o-", label="pull, end to end")
    by_size.plot(pixels, [r["solve"] for r in rows], "s--", label="its solve")
    for r, x in zip(rows, pixels):
        by_size.annotate(f"{r['size'][0]}×{r['size'][1]}", (x, r["wall"]), textcoords="offset points",
                         xytext=(4, -12), fontsize=8)
    bars = [(r["size"][0] * r["size"][1] / 1e6, SIZE_BARS[r["size"]][0]) for r in rows if r["size"] in SIZE_BARS]
    bars.insert(0, (sizes[0][0] * sizes[0][1] / 1e6, BAR_SECONDS))
    by_size.plot(*zip(*bars), "x:", color="grey", label="issue 16's bars")
    by_size.set_xlabel("frame (megapixels)")
    by_size.set_ylabel("seconds (wall, both cores)")
    by_size.set_title(f"{spec.label}: the same camera at each size", fontsize=10)
    by_size.legend(fontsize=8)
    by_size.grid(True, alpha=0.3)
    by_share.plot([r["unknown"] for r in scene_rows], [r["wall"] for r in scene_rows], "o",
                  label="tuning scenes, 320×240 (the table above)")
    by_share.plot([rows[0]["unknown"]], [rows[0]["wall"]], "s", label=f"{spec.label}, 320×240, fresh process")
    by_share.set_xlabel("unknown share of the automatic trimap")
    by_share.set_ylabel("seconds (wall, both cores)")
    by_share.set_title("320×240: seconds against the unknown share", fontsize=10)
    by_share.legend(fontsize=8)
    by_share.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(common.PLOTS_DIR / name, dpi=110)
    plt.close(figure)
    return "\n".join([
        f"Frame size: {spec.label} (the first tuning scene) rendered at each size with the same camera (r_F / r_B "
        "as at 320×240: a wider view, not a finer one), `pull` with its automatic trimap, one run per size, each in "
        "a fresh process (wall and CPU seconds of the call; 'peak MiB' = the process's ru_maxrss over its life, "
        "'own MiB' = its high-water mark during the pull less its size before).",
        "",
        table(["frame", "unknown", "pull s", "CPU s", "trimap s", "solve s", "LM steps", "CG iterations",
               "ms per CG", "peak MiB", "own MiB"], body),
        "",
        *verdicts,
        "",
        f"![seconds against frame size and unknown share](benchmarks/plots/{name})",
    ])


def measure(scenes=5, repeats=3, sizes=SIZES):
    """The section's markdown: one row per scene, then where the bars stand and how many CG iterations
    they leave room for at the measured cost of one, then the frame sizes (`frame_sizes`)."""
    rows = [profile_scene(spec, repeats) for spec in split_module.scene_specs("tuning")[:scenes]]
    body = []
    for r in rows:
        stages, solver = r["stages"], r["solver"]
        levels = sorted(k for k in solver if k.startswith("solve_level"))
        body.append([r["scene"], fmt(r["rb"]), f"{r['unknown']:.0%}", fmt(r["wall"]), fmt(stages.get("trimap", 0.0)),
                     fmt(stages.get("solve", 0.0)), " / ".join(fmt(solver[k]) for k in levels),
                     fmt(stages.get("post", 0.0)), f"{r['iterations']:.0f}", f"{r['cg']:.0f}",
                     fmt(1000 * stages.get("solve", 0.0) / max(r["cg"], 1)), fmt(r["peer"]),
                     f"{r['wall'] / max(r['peer'], 1e-9):.0f}"])
    median = lambda key: float(np.median([key(r) for r in rows]))  # noqa: E731
    wall = median(lambda r: r["wall"])
    ratio = median(lambda r: r["wall"] / max(r["peer"], 1e-9))
    fixed = median(lambda r: r["wall"] - r["stages"].get("solve", 0.0))
    per_cg = median(lambda r: r["stages"].get("solve", 0.0) / max(r["cg"], 1))
    cg = median(lambda r: r["cg"])
    room = max(BAR_SECONDS - fixed, 0.0) / per_cg
    lines = [
        f"The first {len(rows)} scenes of the tuning split (`validation_split.scene_specs(\"tuning\")`, 320×240, "
        "rendered as the validation benchmark renders them; timing only, nothing is chosen on it): `pull` with the "
        "scene's CAMERA.json and its automatic trimap, the median of "
        f"{repeats} runs in one process, every stage from report.json's `seconds` (the solve's levels finest first: "
        "level 0 is the full frame). Closed form: pymatting's `estimate_alpha_cf` on the pinhole image with the "
        "user trimap, the same frame. 'ms per CG' = the solve's seconds over its CG iterations (each CG iteration "
        "is one J^T J product; the LM steps' gradients, block diagonals and cost evaluations are in it too).",
        "",
        table(["scene", "r_B (px)", "unknown", "pull s", "trimap s", "solve s", "levels s (0 / 1 / 2)", "post s",
               "LM steps", "CG iterations", "ms per CG", "closed form s", "pull / closed form"], body),
        "",
        f"- Bar: 320×240 end to end in ≤ {BAR_SECONDS:g} s: median {fmt(wall)} s -> "
        f"**{'met' if wall <= BAR_SECONDS else 'not met'}**.",
        f"- Bar: ≤ {BAR_OVER_CLOSED_FORM:g}× closed form on the same frame: median {ratio:.0f}× -> "
        f"**{'met' if ratio <= BAR_OVER_CLOSED_FORM else 'not met'}**.",
        f"- What the bar leaves the solve: {fmt(max(BAR_SECONDS - fixed, 0.0))} s after the trimap and post step "
        f"(median {fmt(fixed)} s); at {fmt(1000 * per_cg)} ms per CG iteration that is {room:.0f} CG iterations, "
        f"against a median of {cg:.0f} now.",
        "",
        physical_limit(1000 * per_cg, cg, max(BAR_SECONDS - fixed, 0.0)),
        "",
        frame_sizes(split_module.scene_specs("tuning")[0], rows, sizes),
    ]
    return "\n".join(lines)


def filter_flops(radius):
    """Floating-point operations per pixel and channel of one `DiskFilter` pass (cpp/core/convolve.cc): the box
    sums S_1..S_a of each source row (2 adds per width), then each of the kernel's 2R+1 rows adds
    w_inner S_a + w_outer S_(a+1) to its output row (2 multiplies, 2 adds)."""
    from defocusmatte import model

    extent = (model.disk_kernel(float(radius)).shape[0] - 1) // 2
    return 2 * extent + 4 * (2 * extent + 1)


def sgemm_gflops(n=1024, repeats=5):
    """What these cores sustain on the friendliest float32 work there is: NumPy's BLAS matrix product (all
    cores), GFLOP/s, the median of `repeats`."""
    a = np.random.default_rng(0).random((n, n), dtype=np.float32)
    a @ a  # warm-up
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        a @ a
        seconds.append(time.perf_counter() - start)
    return 2.0 * n ** 3 / float(np.median(seconds)) / 1e9


def normal_product_setup(width=320, height=240, radius=6.7, pinhole_radius=0.9, num_threads=0):
    """(model, direction) for timing J^T J v: the solver's rig (pinhole with its own background blur, both
    focused sensors at `radius`) on a random full-frame scene, and a random direction (alpha, F, B);
    `num_threads` as `model.Model`'s (0: all cores)."""
    from defocusmatte import model

    rng = np.random.default_rng(0)
    m = model.Model([(0.0, pinhole_radius, 1.0), (0.0, radius, 1.0), (radius, 0.0, 1.0)], height, width,
                    num_threads=num_threads)
    alpha = rng.random((height, width), dtype=np.float32)
    fg, bg = (rng.random((height, width, 3), dtype=np.float32) for _ in range(2))
    m.set_scene(alpha, fg, bg)
    v = (rng.random((height, width), dtype=np.float32), rng.random((height, width, 3), dtype=np.float32),
         rng.random((height, width, 3), dtype=np.float32))
    return m, v


def normal_product_ms(width=320, height=240, radius=6.7, pinhole_radius=0.9, repeats=21, num_threads=0):
    """Milliseconds of one J^T J v (`normal_product_setup`), all cores unless `num_threads`, the median of
    `repeats` after a warm-up."""
    m, v = normal_product_setup(width, height, radius, pinhole_radius, num_threads)
    m.normal_times(*v)
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        m.normal_times(*v)
        seconds.append(time.perf_counter() - start)
    return 1000.0 * float(np.median(seconds))


def physical_limit(per_cg_ms, cg, budget_s, width=320, height=240, radius=6.7, pinhole_radius=0.9):
    """The section's paragraph on issue 16's physical limit: the disk filters' arithmetic in one J^T J product,
    what these cores sustain, one product measured, and what that means for the CG count."""
    # J v filters alpha F and alpha (4 channels) at r_F for the background-focused sensor, B (3) at r_B for the
    # foreground-focused one and B (3) at the pinhole's own blur; J^T w runs the same filters' adjoints.
    per_pixel = 2 * (4 * filter_flops(radius) + 3 * filter_flops(radius) + 3 * filter_flops(pinhole_radius))
    flops = per_pixel * width * height
    # the product first: BLAS's threads keep spinning for a while after the matrix product, on the same cores
    product = normal_product_ms(width, height, radius, pinhole_radius)
    roof = sgemm_gflops()
    at_roof = 1000.0 * flops / (roof * 1e9)
    products_at_roof = 1000.0 * budget_s / at_roof
    verdict = ("so products at that rate would meet the bar with today's count" if products_at_roof >= cg else
               "so even products at that rate would not meet the bar: the count must fall")
    return "\n".join([
        f"The physical limit (`physical_limit`; {width}×{height}, r_F = r_B = {radius:g} px, the pinhole's own blur "
        f"{pinhole_radius:g} px): one J^T J product runs {flops / 1e6:.0f} M floating-point operations in its disk "
        f"filters alone ({per_pixel} per pixel: J v filters αF and α at r_F, B at r_B and B at the pinhole's "
        "blur, each in O(r) per pixel; J^T w their adjoints). These cores sustain "
        f"{roof:.0f} GFLOP/s on NumPy's float32 matrix product (compute-bound and cache-friendly, so an upper "
        f"bound for a filter), which would take {at_roof:.2f} ms per product; one product (`Model.normal_times`, "
        f"full frame) measures {product:.2f} ms ({at_roof / product:.0%} of that rate), and a CG iteration "
        f"inside `pull` {per_cg_ms:.2f} ms (the table's median, all levels, with the LM steps' other work).",
        f"- The {budget_s:.2f} s the bar leaves the solve hold {1000.0 * budget_s / per_cg_ms:.0f} CG iterations "
        f"at today's cost and {products_at_roof:.0f} full-frame products at the sgemm rate, against a median "
        f"of {cg:.0f} CG iterations now: {verdict}.",
    ])


def run(quick=False):
    """The run_all section."""
    if not alphamatting.available(names=alphamatting.ALL_SCENES):
        return (f"**Skipped:** the alphamatting mattes are not at `{alphamatting.DATA_DIR}` "
                "(research data, not part of the repository).\n")
    return measure(scenes=2 if quick else 5, repeats=1 if quick else 3,
                   sizes=SIZES[:2] if quick else SIZES) + "\n"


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

"""Section "solver": time, peak memory and accuracy of ``defocusmatte.solver.solve``.

Every solve runs in a fresh Python process (``common.run_solve_worker``):
its wall time is the ``solve`` call alone, its peak memory the worker's
ru_maxrss (which, unlike tracemalloc, counts the C++ core's allocations;
it includes the interpreter, imports and inputs, shown separately).
"""
from __future__ import annotations

import numpy as np

import common
from common import fmt, log, table, verdict

BAR_320_S = 5.0
BAR_640_S = 40.0
BAR_640_MB = 2048.0
TTQ_ITERATIONS = (0, 2, 5, 10, 20, 40, 80)


def _scene(kind, height, width, seed=0, background="texture"):
    from defocusmatte import synth

    return synth.make_scene(kind, height, width, seed=seed, background=background)


def _own_data(scene, rf, rb):
    import defocusmatte

    return defocusmatte.simulate_sensors(scene.alpha, scene.foreground, scene.background, rf, rb)


def _measure(images, trimap, rf, rb, alpha_gt, options=None):
    """One solve in a worker; adds band error and SAD to its stats."""
    from defocusmatte import metrics

    stats = common.run_solve_worker(images, trimap, rf, rb, options)
    region = common.unknown_of(trimap)
    stats["band"] = metrics.band_error(stats["alpha"], alpha_gt, region)
    stats["sad"] = metrics.sad(stats["alpha"], alpha_gt)
    stats["unknown_share"] = float(region.mean())
    return stats


def _default_options():
    from defocusmatte import solver

    defaults = solver.make_options(None)
    return {"initial": defaults.initial.name, "levels": int(defaults.levels),
            "pinhole_weight": float(defaults.pinhole_weight),
            "max_iterations": int(defaults.max_iterations),
            "alpha_coherence": float(defaults.regularization.alpha_coherence),
            "foreground_coherence": float(defaults.regularization.foreground_coherence)}


# --------------------------------------------------------------------------
# Parts
# --------------------------------------------------------------------------

def part_bars(quick):
    cases = ([(160, 120, 3.0), (160, 120, 6.7), (160, 120, 13.0), (320, 240, 6.7)] if quick else
             [(320, 240, 3.0), (320, 240, 6.7), (320, 240, 13.0), (640, 480, 6.7)])
    rows, results = [], {}
    for width, height, r in cases:
        log(f"solver: hair {width}x{height} r={r}")
        rf, rb, _ = common.camera_radii_for(r)
        scene = _scene("hair", height, width)
        images = _own_data(scene, rf, rb)
        trimap, grow, share = common.trimap_for_share(scene.alpha, 0.40)
        stats = _measure(images, trimap, rf, rb, scene.alpha)
        results[(width, height, r)] = stats
        rows.append([f"{width}×{height}", f"{rf:.2f} / {rb:.2f}", f"{100 * share:.0f}%", grow,
                     stats["iterations"], stats["termination"], stats["wall_s"], stats["cpu_s"],
                     stats["peak_rss_mb"], stats["solve_peak_mb"],
                     stats["solve_peak_mb"] - stats["rss_before_mb"],
                     stats["band"], stats["sad"]])
    # the 320x240 bar case once more on one thread: how much do the two cores buy?
    one_thread = None
    if (320, 240, 6.7) in results:
        log("solver: hair 320x240 r=6.7, one thread")
        rf, rb, _ = common.camera_radii_for(6.7)
        scene = _scene("hair", 240, 320)
        trimap, _, _ = common.trimap_for_share(scene.alpha, 0.40)
        one_thread = _measure(_own_data(scene, rf, rb), trimap, rf, rb, scene.alpha,
                              {"num_threads": 1})
    before = float(np.median([stats["rss_before_mb"] for stats in results.values()]))
    out = ["### Time and memory on the hair scene\n",
           "Hair scene (`synth.hair_scene`, seed 0), own data: the three images made by the "
           "filter model (`simulate_sensors`), noise-free; r_F from `camera_for_radius(r)`, r_B "
           "what that camera gives. Trimap: mixed pixels (0.004 < α < 0.996) grown by the "
           "smallest g ≥ 4 px (a (2g+1)² square) that makes ≥ 40% of the frame unknown. On the "
           "hair scene the 4-px band alone already covers about 60% of the frame (its strands "
           "spread over most of it), so these solves carry more unknowns than the ~40% the "
           "bars were set for. Default options, all cores. Band error = mean |α − α_gt| over "
           "the unknown region; SAD over the frame, /1000. Memory (MiB, resident): 'process peak' "
           "= ru_maxrss of the solve's own fresh process (from wait4; the whole life of that "
           "process); 'peak in solve' = its VmHWM, reset just before the solve; 'solve's own' "
           "= that minus the resident size before the solve (interpreter, imports, inputs: "
           f"{before:.0f} MiB here).\n",
           table(["size", "r_F / r_B (px)", "unknown", "grow (px)", "iterations", "stopped by",
                  "seconds", "CPU s", "process peak (MB)", "peak in solve (MB)",
                  "solve's own (MB)", "band error", "SAD"], rows), ""]
    bar = results.get((320, 240, 6.7))
    if bar is not None:
        out.append(f"- Bar: 320×240, r = 6.7 in ≤ {BAR_320_S:g} s: {bar['wall_s']:.1f} s → "
                   f"{verdict(bar['wall_s'] <= BAR_320_S)} (band error {bar['band']:.4f}, "
                   f"{100 * bar['unknown_share']:.0f}% unknown).")
        if one_thread is not None:
            out.append(f"- Same solve on one thread: {one_thread['wall_s']:.1f} s "
                       f"({one_thread['wall_s'] / bar['wall_s']:.2f}× the all-core time; CPU "
                       f"{one_thread['cpu_s']:.1f} s against {bar['cpu_s']:.1f} s). Wall time far "
                       "above CPU time / cores means the threads waited (another process held "
                       "a core).")
    big = results.get((640, 480, 6.7))
    if big is not None:
        met = big["wall_s"] <= BAR_640_S and big["peak_rss_mb"] <= BAR_640_MB
        out.append(f"- Bar: 640×480 in ≤ {BAR_640_S:g} s within 2 GB: {big['wall_s']:.1f} s, "
                   f"process peak {big['peak_rss_mb']:.0f} MiB (solve's own "
                   f"{big['solve_peak_mb'] - big['rss_before_mb']:.0f} MiB) → {verdict(met)}.")
    else:
        out.append("- Bar: 640×480 in ≤ 40 s within 2 GB: not measured in --quick.")
    out.append("")
    return "\n".join(out)


def part_time_to_quality(quick):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    width, height = (160, 120) if quick else (320, 240)
    rf, rb, _ = common.camera_radii_for(6.7)
    scene = _scene("hair", height, width)
    images = _own_data(scene, rf, rb)
    trimap, grow, share = common.trimap_for_share(scene.alpha, 0.40)
    rows, points = [], []
    for iterations in TTQ_ITERATIONS:
        log(f"solver: time-to-quality max_iterations={iterations}")
        stats = _measure(images, trimap, rf, rb, scene.alpha, {"max_iterations": iterations})
        rows.append([iterations, stats["iterations"], stats["termination"], stats["wall_s"],
                     stats["cpu_s"], stats["band"], stats["sad"]])
        points.append((stats["wall_s"], stats["sad"], iterations))
    common.PLOTS_DIR.mkdir(parents=True, exist_ok=True)
    name = "solver_time_to_quality.png"
    figure, axes = plt.subplots(figsize=(6, 4))
    xs, ys, labels = zip(*points)
    axes.plot(xs, ys, "o-")
    for x, y, label in points:
        axes.annotate(str(label), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    axes.set_xlabel("solve wall time (s)")
    axes.set_ylabel("SAD (/1000, whole frame)")
    axes.set_yscale("log")
    axes.set_title(f"hair {width}×{height}, r = 6.7, own data; labels: max_iterations")
    axes.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(common.PLOTS_DIR / name, dpi=110)
    plt.close(figure)
    return "\n".join([
        "### Time to quality\n",
        f"Hair {width}×{height}, r = 6.7, own data, the trimap above ({100 * share:.0f}% unknown); "
        "`max_iterations` (per coarse-to-fine level) capped, everything else default. "
        "'iterations' counts accepted and rejected LM steps over all levels.\n",
        table(["max_iterations", "iterations", "stopped by", "seconds", "CPU s", "band error", "SAD"],
              rows),
        "",
        f"![SAD against seconds](benchmarks/plots/{name})",
        ""])


def _variants():
    defaults = _default_options()
    variants = [("defaults", "—", {})]
    from defocusmatte import solver

    initials = tuple(getattr(solver.InitialEstimate, "__members__", {}) or
                     ("neutral", "estimate", "noise"))
    for key, values in (("initial", initials), ("levels", (1, 2, 3)),
                        ("pinhole_weight", (0.25, 1.0))):
        for value in values:
            if value != defaults[key]:
                variants.append((key, value, {key: value}))
    return defaults, variants


def part_options(quick):
    width, height = (160, 120) if quick else (320, 240)
    rf, rb, _ = common.camera_radii_for(6.7)
    defaults, variants = _variants()
    scenes = {}
    for kind in ("hair", "noise"):
        scene = _scene(kind, height, width)
        scenes[kind] = (scene, _own_data(scene, rf, rb), common.true_trimap(scene.alpha, 4))
    rows = []
    for key, value, options in variants:
        row = [key, value]
        for kind, (scene, images, trimap) in scenes.items():
            log(f"solver: options {key}={value} on {kind}")
            try:
                stats = _measure(images, trimap, rf, rb, scene.alpha, options)
                row += [stats["band"], stats["sad"], stats["wall_s"]]
            except RuntimeError as error:
                log(f"solver: failed: {error}")
                row += ["failed", None, None]
        rows.append(row)
    strong = {"alpha_coherence": 0.01, "foreground_coherence": 0.01}
    smooth_rows = []
    for kind in ("hair", "noise"):
        scene = _scene(kind, height, width, background="smooth")
        images = _own_data(scene, rf, rb)
        trimap = common.true_trimap(scene.alpha, 4)
        row = [kind]
        for label, options in (("default", {}), ("strong", strong)):
            log(f"solver: smooth background, {kind}, {label} regularisation")
            try:
                stats = _measure(images, trimap, rf, rb, scene.alpha, options)
                row += [stats["band"], stats["sad"], stats["wall_s"]]
            except RuntimeError as error:
                log(f"solver: failed: {error}")
                row += ["failed", None, None]
        smooth_rows.append(row)
    shares = {kind: float(np.mean(common.unknown_of(t))) for kind, (_, _, t) in scenes.items()}
    default_text = ", ".join(f"{k} = {v}" for k, v in defaults.items())
    return "\n".join([
        "### Options\n",
        f"Hair and noise scenes, {width}×{height}, r = 6.7, own data, true trimap (mixed pixels "
        f"grown by 4 px: {100 * shares['hair']:.0f}% / {100 * shares['noise']:.0f}% unknown). "
        f"Each row changes one option from the defaults ({default_text}).\n",
        table(["option", "value", "hair band error", "hair SAD", "hair s", "noise band error",
               "noise SAD", "noise s"], rows),
        "",
        "Smooth background (`background=\"smooth\"`): little high-frequency background to "
        "separate α from F and B, so the priors decide. Default regularisation against "
        f"stronger (alpha_coherence = foreground_coherence = 0.01; defaults "
        f"{defaults['alpha_coherence']:g} / {defaults['foreground_coherence']:g}).\n",
        table(["scene", "default band error", "default SAD", "default s", "strong band error",
               "strong SAD", "strong s"], smooth_rows),
        ""])


def part_thin_lens(quick):
    from defocusmatte import metrics
    import peers

    width, height = (160, 120) if quick else (320, 240)
    rf, rb, camera = common.camera_radii_for(6.7)
    cases = [("hair", "texture"), ("noise", "texture")]
    if not quick:
        cases += [("hair", "smooth"), ("noise", "smooth")]
    peers.closed_form(*_tiny_case())  # numba warm-up
    rows = []
    for seed, (kind, background) in enumerate(cases):
        log(f"solver: thin-lens {kind}/{background}")
        scene = _scene(kind, height, width, background=background)
        sensors = common.mild_noise(common.render_thin_lens(scene, camera, seed=seed), seed=seed)
        trimap = common.true_trimap(scene.alpha, 4)
        region = common.unknown_of(trimap)
        row = [f"{kind} / {background}", f"{100 * region.mean():.0f}%"]
        try:
            stats = _measure(sensors, trimap, rf, rb, scene.alpha)
            row += [stats["band"], stats["sad"], stats["wall_s"]]
        except RuntimeError as error:
            log(f"solver: failed: {error}")
            row += ["failed", None, None]
        alpha, seconds = peers.closed_form(sensors[0], trimap)
        row += [metrics.band_error(alpha, scene.alpha, region), metrics.sad(alpha, scene.alpha),
                seconds]
        rows.append(row)
    return "\n".join([
        "### Ray-traced scenes: ours against closed-form matting\n",
        f"{width}×{height} scenes ray-traced through a thin-lens camera (`render_thin_lens`, "
        f"`camera_for_radius(6.7)`: r_F = {rf:.2f}, r_B = {rb:.2f} px, the f/12 pinhole blurring "
        f"the background by {camera.pinhole_background_radius():.2f} px), then mild noise "
        f"(`DegradeOptions(shot_noise={common.MILD_NOISE['shot_noise']}, "
        f"read_noise={common.MILD_NOISE['read_noise']})`, pinhole twice as noisy). Both "
        "methods get the true trimap (mixed pixels grown by 4 px). Closed form: pymatting's "
        "`estimate_alpha_cf` on the sRGB-encoded pinhole image (`benchmarks/peers.py`).\n",
        table(["scene", "unknown", "ours band error", "ours SAD", "ours s", "closed-form band error",
               "closed-form SAD", "closed-form s"], rows),
        ""])


def _tiny_case():
    size = 48
    rows, columns = np.mgrid[0:size, 0:size] / (size - 1.0)
    image = np.stack([columns, rows, np.full((size, size), 0.5)], axis=2)
    trimap = np.full((size, size), 128, np.uint8)
    trimap[:, :12] = 0
    trimap[:, -12:] = 255
    return image, trimap


def run(quick=False):
    parts = [
        common.guarded("solver time and memory", part_bars, quick),
        common.guarded("time to quality", part_time_to_quality, quick),
        common.guarded("options comparison", part_options, quick),
        common.guarded("thin-lens comparison", part_thin_lens, quick),
    ]
    return "\n".join(parts)

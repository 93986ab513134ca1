"""Section "solver": time, peak memory and accuracy of ``defocusmatte.solver.solve``.

Every solve runs in a fresh Python process (``common.run_solve_worker``):
its wall time is the ``solve`` call alone, its peak memory the worker's own
(ru_maxrss from wait4 and VmHWM, which, unlike tracemalloc, count the C++
core's allocations).  Solves run one at a time with default options (all
cores) unless a table says otherwise.  The whole section lives within a time
budget (run_all.py); parts that do not fit are marked as skipped.
"""
from __future__ import annotations

import re

import numpy as np

import common
from common import SKIPPED, fmt, log, table, verdict

BAR_320_S = 5.0
BAR_640_S = 40.0
BAR_640_MB = 2048.0
#: The 640x480 solve is stopped after this long (the bar is 40 s; 4.5x that is "not met").
BAR_640_TIMEOUT_S = 120.0
TTQ_ITERATIONS = (0, 2, 5, 10, 20, 40, 80)
STRONG = {"alpha_coherence": 0.01, "foreground_coherence": 0.01}


def _scene(kind, height, width, seed=0, background="texture"):
    from defocusmatte import synth

    return synth.make_scene(kind, height, width, seed=seed, background=background)


def _own_data(scene, rf, rb):
    import defocusmatte

    return defocusmatte.simulate_sensors(scene.alpha, scene.foreground, scene.background, rf, rb)


def _job(images, trimap, rf, rb, options=None, timeout=900):
    return {"images": images, "trimap": trimap, "rf": rf, "rb": rb, "options": dict(options or {}),
            "timeout": timeout}


def _scored(outcome, alpha_gt, trimap):
    """Stats of a finished job with band error and SAD, or the exception."""
    from defocusmatte import metrics

    if isinstance(outcome, Exception):
        return outcome
    region = common.unknown_of(trimap)
    outcome["band"] = metrics.band_error(outcome["alpha"], alpha_gt, region)
    outcome["sad"] = metrics.sad(outcome["alpha"], alpha_gt)
    outcome["unknown_share"] = float(region.mean())
    return outcome


def _measure(images, trimap, rf, rb, alpha_gt, options=None, timeout=900):
    outcome = common.run_jobs([_job(images, trimap, rf, rb, options, timeout)])[0]
    return _scored(outcome, alpha_gt, trimap)


def _cells(stats, *keys):
    """Table cells of a stats dict, or a failure note and dashes."""
    if isinstance(stats, Exception):
        stopped = re.search(r"ran past (\d+) s and was killed", str(stats))
        if isinstance(stats, common.OverBudget):
            note = SKIPPED
        elif stopped:
            note = f"stopped after {stopped.group(1)} s (time budget)"
        else:
            note = "failed: " + (str(stats).splitlines() or [type(stats).__name__])[0][:60]
        return [note] + [None] * (len(keys) - 1)
    return [stats[key] for key in keys]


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
    cases = ([(160, 120, 3.0), (160, 120, 6.7), (160, 120, 13.0)] if quick else
             [(320, 240, 3.0), (320, 240, 6.7), (320, 240, 13.0)])
    rows, results = [], {}
    for width, height, r in cases:
        log(f"solver: hair {width}x{height} r={r}")
        rf, rb, _ = common.camera_radii_for(r)
        scene = _scene("hair", height, width)
        images = _own_data(scene, rf, rb)
        trimap, grow, share = common.trimap_for_share(scene.alpha, 0.40)
        _BAR_RESULTS[(width, height, r)] = (images, trimap, rf, rb, scene.alpha, None)
        stats = _measure(images, trimap, rf, rb, scene.alpha)
        results[(width, height, r)] = stats
        _BAR_RESULTS[(width, height, r)] = _BAR_RESULTS[(width, height, r)][:5] + (stats,)
        rows.append([f"{width}×{height}", f"{rf:.2f} / {rb:.2f}", f"{100 * share:.0f}%", grow]
                    + _cells(stats, "iterations", "termination", "wall_s", "cpu_s", "peak_rss_mb",
                             "solve_peak_mb", "solve_own_mb", "band", "sad"))
    ok = [s for s in results.values() if not isinstance(s, Exception)]
    before = float(np.median([s["rss_before_mb"] for s in ok])) if ok else float("nan")
    out = ["### Time and memory on the hair scene\n",
           "Hair scene (`synth.hair_scene`, seed 0), own data: the three images made by the "
           "filter model (`simulate_sensors`), noise-free; r_F from `camera_for_radius(r)`, r_B "
           "what that camera gives. Trimap: mixed pixels (0.004 < α < 0.996) grown by the "
           "smallest g ≥ 4 px (a (2g+1)² square) that makes ≥ 40% of the frame unknown. On the "
           "hair scene the 4-px band alone already covers about 60% of the frame (its strands "
           "spread over most of it), so these solves carry more unknowns than the ~40% the "
           "bars were set for. Default options, all cores, one solve at a time. Band error = "
           "mean |α − α_gt| over the unknown region; SAD over the frame, /1000. 'CPU s' = CPU "
           "time of all the solve's threads; wall time well above CPU time / 2 means threads "
           "waited. Memory (MiB, resident): 'process peak' = ru_maxrss of the solve's own "
           "fresh process (from wait4, its whole life); 'peak in solve' = its VmHWM, reset "
           "just before the solve; 'solve's own' = that minus the resident size before the "
           f"solve (interpreter, imports, inputs: {before:.0f} MiB here).\n",
           table(["size", "r_F / r_B (px)", "unknown", "grow (px)", "iterations", "stopped by",
                  "seconds", "CPU s", "process peak (MiB)", "peak in solve (MiB)",
                  "solve's own (MiB)", "band error", "SAD"], rows), ""]
    bar = results.get((320, 240, 6.7))
    if isinstance(bar, dict):
        out.append(f"- Bar: 320×240, r = 6.7 in ≤ {BAR_320_S:g} s: {bar['wall_s']:.1f} s → "
                   f"{verdict(bar['wall_s'] <= BAR_320_S)} (band error {bar['band']:.4f}, "
                   f"{100 * bar['unknown_share']:.0f}% unknown).")
    else:
        out.append("- Bar: 320×240, r = 6.7 in ≤ 5 s: not measured" +
                   (" in --quick (160×120 only)." if quick else f" ({_cells(bar, 'x')[0]})."))
    if not quick:
        out.append("- Bar: 640×480 in ≤ 40 s within 2 GB: see 640×480 below.")
    out.append("")
    return "\n".join(out)


_BAR_RESULTS = {}   # (W, H, r) -> (images, trimap, rf, rb, alpha_gt, stats) of part_bars


def part_threads(quick):
    """The bar case once more on one thread: how much do the two cores buy?"""
    case = (160, 120, 6.7) if quick else (320, 240, 6.7)
    if case not in _BAR_RESULTS:
        return ""
    images, trimap, rf, rb, alpha_gt, base = _BAR_RESULTS[case]
    log(f"solver: hair {case} on one thread")
    one = _measure(images, trimap, rf, rb, alpha_gt, {"num_threads": 1})
    out = ["### One thread against all cores\n"]
    if isinstance(base, dict) and isinstance(one, dict):
        out.append(f"- {case[0]}×{case[1]}, r = 6.7 (the first table's case) on one thread: "
                   f"{one['wall_s']:.1f} s against {base['wall_s']:.1f} s on all cores "
                   f"(all-core speed-up {one['wall_s'] / base['wall_s']:.2f}×; CPU {one['cpu_s']:.1f} s "
                   f"against {base['cpu_s']:.1f} s; run last, minutes later, so the load may "
                   "differ).")
    else:
        out.append(f"- not measured ({_cells(one, 'x')[0]}).")
    out.append("")
    return "\n".join(out)


def part_bar_640(quick):
    if quick:
        return "### 640×480\n\n- Bar: 640×480 in ≤ 40 s within 2 GB: not measured in --quick.\n"
    log("solver: hair 640x480 r=6.7")
    rf, rb, _ = common.camera_radii_for(6.7)
    scene = _scene("hair", 480, 640)
    images = _own_data(scene, rf, rb)
    trimap, grow, share = common.trimap_for_share(scene.alpha, 0.40)
    stats = _measure(images, trimap, rf, rb, scene.alpha, timeout=BAR_640_TIMEOUT_S)
    out = ["### 640×480\n",
           f"Hair scene at 640×480 (seed 0), r = 6.7, own data, trimap as above ({100 * share:.0f}% "
           f"unknown), default options, all cores, alone; stopped after {BAR_640_TIMEOUT_S:.0f} s "
           f"({BAR_640_TIMEOUT_S / BAR_640_S:.1f}× the bar) to leave time for the rest.\n"]
    if isinstance(stats, dict):
        met = stats["wall_s"] <= BAR_640_S and stats["peak_rss_mb"] <= BAR_640_MB
        out.append(table(["iterations", "stopped by", "seconds", "CPU s", "process peak (MiB)",
                          "peak in solve (MiB)", "solve's own (MiB)", "band error", "SAD"],
                         [_cells(stats, "iterations", "termination", "wall_s", "cpu_s",
                                 "peak_rss_mb", "solve_peak_mb", "solve_own_mb", "band", "sad")]))
        out.append("")
        out.append(f"- Bar: 640×480 in ≤ {BAR_640_S:g} s within 2 GB: {stats['wall_s']:.1f} s, "
                   f"process peak {stats['peak_rss_mb']:.0f} MiB (solve's own "
                   f"{stats['solve_own_mb']:.0f} MiB) → {verdict(met)}.")
    elif "killed" in str(stats):
        out.append(f"- Bar: 640×480 in ≤ {BAR_640_S:g} s within 2 GB: {str(stats).splitlines()[0]} "
                   f"→ {verdict(False)}.")
    else:
        out.append(f"- Bar: 640×480 in ≤ {BAR_640_S:g} s within 2 GB: not measured "
                   f"({_cells(stats, 'x')[0]}).")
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
        rows.append([iterations] + _cells(stats, "iterations", "termination", "wall_s", "cpu_s",
                                          "band", "sad"))
        if isinstance(stats, dict):
            points.append((stats["wall_s"], stats["sad"], iterations))
    common.PLOTS_DIR.mkdir(parents=True, exist_ok=True)
    name = "solver_time_to_quality.png"
    figure, axes = plt.subplots(figsize=(6, 4))
    if points:
        xs, ys, _ = zip(*points)
        axes.plot(xs, ys, "o-")
        for x, y, label in points:
            axes.annotate(str(label), (x, y), textcoords="offset points", xytext=(4, 4),
                          fontsize=8)
        axes.set_yscale("log")
    axes.set_xlabel("solve wall time (s)")
    axes.set_ylabel("SAD (/1000, whole frame)")
    axes.set_title(f"hair {width}×{height}, r = 6.7, own data; labels: max_iterations",
                   fontsize=10)
    axes.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(common.PLOTS_DIR / name, dpi=110)
    plt.close(figure)
    return "\n".join([
        "### Time to quality\n",
        f"Hair {width}×{height}, r = 6.7, own data, the trimap above ({100 * share:.0f}% "
        "unknown); `max_iterations` (per coarse-to-fine level) capped, everything else "
        "default; one solve at a time, all cores. 'iterations' counts accepted and rejected "
        "LM steps over all levels.\n",
        table(["max_iterations", "iterations", "stopped by", "seconds", "CPU s", "band error",
               "SAD"], rows),
        "",
        f"![SAD against seconds](benchmarks/plots/{name})",
        ""])


def _variants():
    from defocusmatte import solver

    defaults = _default_options()
    initials = tuple(getattr(solver.InitialEstimate, "__members__", {}) or
                     ("neutral", "estimate", "noise"))
    variants = [("defaults", "—", {})]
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
    common_options = {}
    if quick:
        common_options["max_iterations"] = 15
    scenes = {}
    for kind in ("hair", "noise"):
        for background in ("texture", "smooth"):
            scene = _scene(kind, height, width, background=background)
            scenes[(kind, background)] = (scene, _own_data(scene, rf, rb),
                                          common.true_trimap(scene.alpha, 4))
    plan = []   # (table, row key, scene key)
    jobs = []
    for key, value, options in variants:
        for kind in ("hair", "noise"):
            scene, images, trimap = scenes[(kind, "texture")]
            plan.append(("options", (key, value), (kind, "texture"), options))
    for kind in ("hair", "noise"):
        for label, options in (("default", {}), ("strong", STRONG)):
            plan.append(("smooth", label, (kind, "smooth"), options))
    for _, _, scene_key, options in plan:
        scene, images, trimap = scenes[scene_key]
        jobs.append(_job(images, trimap, rf, rb, {**common_options, **options}))
    log(f"solver: {len(jobs)} option / scene solves")
    outcomes = common.run_jobs(jobs)
    scored = {}
    for (kind_of_table, row_key, scene_key, _), outcome in zip(plan, outcomes):
        scene, _, trimap = scenes[scene_key]
        scored[(kind_of_table, row_key, scene_key[0])] = _scored(outcome, scene.alpha, trimap)
    rows = []
    for key, value, _ in variants:
        row = [key, value]
        for kind in ("hair", "noise"):
            row += _cells(scored[("options", (key, value), kind)], "band", "sad", "wall_s")
        rows.append(row)
    smooth_rows = []
    for kind in ("hair", "noise"):
        row = [kind]
        for label in ("default", "strong"):
            row += _cells(scored[("smooth", label, kind)], "band", "sad", "wall_s")
        smooth_rows.append(row)
    share = {kind: float(np.mean(common.unknown_of(scenes[(kind, "texture")][2])))
             for kind in ("hair", "noise")}
    default_text = ", ".join(f"{k} = {v}" for k, v in defaults.items())
    cap = " All with max_iterations = 15 (--quick)." if quick else ""
    return "\n".join([
        "### Options\n",
        f"Hair and noise scenes, {width}×{height}, r = 6.7, own data, true trimap (mixed pixels "
        f"grown by 4 px: {100 * share['hair']:.0f}% / {100 * share['noise']:.0f}% unknown). "
        f"Each row changes one option from the defaults ({default_text}).{cap}\n",
        table(["option", "value", "hair band error", "hair SAD", "hair s", "noise band error",
               "noise SAD", "noise s"], rows),
        "",
        "Smooth background (`background=\"smooth\"`): little high-frequency background to "
        "separate α from F and B, so the priors decide. Default regularisation against "
        f"stronger (alpha_coherence = foreground_coherence = 0.01; defaults "
        f"{defaults['alpha_coherence']:g} / {defaults['foreground_coherence']:g}); same "
        "conditions as the table above.\n",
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
    prepared, jobs = [], []
    for seed, (kind, background) in enumerate(cases):
        log(f"solver: thin-lens render {kind}/{background}")
        scene = _scene(kind, height, width, background=background)
        sensors = common.mild_noise(common.render_thin_lens(scene, camera, seed=seed), seed=seed)
        trimap = common.true_trimap(scene.alpha, 4)
        prepared.append((kind, background, scene, sensors, trimap))
        jobs.append(_job(sensors, trimap, rf, rb))
    log(f"solver: {len(jobs)} thin-lens solves")
    outcomes = common.run_jobs(jobs)
    rows = []
    for (kind, background, scene, sensors, trimap), outcome in zip(prepared, outcomes):
        region = common.unknown_of(trimap)
        stats = _scored(outcome, scene.alpha, trimap)
        alpha, seconds = peers.closed_form(sensors[0], trimap)
        rows.append([f"{kind} / {background}", f"{100 * region.mean():.0f}%"]
                    + _cells(stats, "band", "sad", "wall_s")
                    + [metrics.band_error(alpha, scene.alpha, region),
                       metrics.sad(alpha, scene.alpha), seconds])
    return "\n".join([
        "### Ray-traced scenes: ours against closed-form matting\n",
        f"{width}×{height} scenes ray-traced through a thin-lens camera (`render_thin_lens`, "
        f"`camera_for_radius(6.7)`: r_F = {rf:.2f}, r_B = {rb:.2f} px, the f/12 pinhole blurring "
        f"the background by {camera.pinhole_background_radius():.2f} px), then mild noise "
        f"(`DegradeOptions(shot_noise={common.MILD_NOISE['shot_noise']}, "
        f"read_noise={common.MILD_NOISE['read_noise']})`, pinhole twice as noisy). Both "
        "methods get the true trimap (mixed pixels grown by 4 px). Ours: default options. "
        "Closed form: pymatting's `estimate_alpha_cf` on the sRGB-encoded pinhole image "
        "(`benchmarks/peers.py`).\n",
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
    parts = []
    for what, part in (("solver time and memory", part_bars),
                       ("time to quality", part_time_to_quality),
                       ("thin-lens comparison", part_thin_lens),
                       ("640×480 bar", part_bar_640),
                       ("options comparison", part_options),
                       ("one-thread comparison", part_threads)):
        if common.over_budget():
            parts.append(f"**{what}:** {SKIPPED}.\n")
            continue
        parts.append(common.guarded(what, part, quick))
    return "\n".join(parts)

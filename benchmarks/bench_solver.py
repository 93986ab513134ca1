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
from common import SKIPPED, log, table, verdict

BAR_320_S = 5.0
BAR_640_S = 40.0
BAR_640_MB = 2048.0
#: The 640x480 solve is stopped after this long (the bar is 40 s; 4.5x that is "not met").
BAR_640_TIMEOUT_S = 120.0
TTQ_ITERATIONS = (0, 2, 5, 10, 20, 40, 80)
STRONG = {"alpha_coherence": 0.01, "foreground_coherence": 0.01}
#: The smooth-background table: the defaults, the matting Laplacian prior, stronger coherence.
SMOOTH_VARIANTS = (("default", {}), ("Laplacian", {"matting_laplacian": 0.1}), ("strong coherence", STRONG))


def _scene(kind, height, width, seed=0, background="texture"):
    from defocusmatte import synth

    return synth.make_scene(kind, height, width, seed=seed, background=background)


#: Strands of the bar scene per 320 x 240 pixels: its 4-px band makes about 41% of
#: the frame unknown, the share the bars name (the default hair scene's 240 make 60%).
BAR_STRANDS = 60
#: The 320 x 240, r = 6.7 bar case is solved this many times; its median counts.
BAR_REPEATS = 3


def _bar_scene(height, width):
    """The hair scene of the bars: seed 0, BAR_STRANDS per 320 x 240 pixels."""
    from defocusmatte import synth

    strands = max(1, int(round(BAR_STRANDS * height * width / (320 * 240))))
    return synth.hair_scene(height, width, seed=0, strands=strands), strands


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


def _measure(images, trimap, rf, rb, alpha_gt, options=None, timeout=900, repeats=1):
    """Stats of one solve in a fresh process; with repeats > 1 the run of median
    wall time out of that many (its 'wall_runs' lists them all)."""
    outcomes = common.run_jobs([_job(images, trimap, rf, rb, options, timeout)] * repeats)
    done = [o for o in outcomes if not isinstance(o, Exception)]
    if not done:
        return _scored(outcomes[0], alpha_gt, trimap)
    done.sort(key=lambda o: o["wall_s"])
    outcome = done[(len(done) - 1) // 2]
    outcome["wall_runs"] = [o["wall_s"] for o in done]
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
            "block_preconditioner": bool(defaults.block_preconditioner),
            "max_iterations": int(defaults.max_iterations),
            "alpha_coherence": float(defaults.regularization.alpha_coherence),
            "foreground_coherence": float(defaults.regularization.foreground_coherence),
            "matting_laplacian": float(defaults.regularization.matting_laplacian),
            "discrimination": float(defaults.regularization.discrimination)}


# --------------------------------------------------------------------------
# Parts
# --------------------------------------------------------------------------

def part_bars(quick):
    cases = ([(160, 120, 3.0), (160, 120, 6.7), (160, 120, 13.0)] if quick else
             [(320, 240, 3.0), (320, 240, 6.7), (320, 240, 13.0)])
    rows, results = [], {}
    dense_case = cases[1] + ("dense",)  # the default (denser) hair scene once, for reference
    for case in cases + [dense_case]:
        width, height, r = case[:3]
        dense = len(case) > 3
        if common.over_budget():
            rows.append([f"{width}×{height}", None, None, None, None, SKIPPED] + [None] * 8)
            continue
        log(f"solver: hair {width}x{height} r={r}{' (default scene)' if dense else ''}")
        rf, rb, _ = common.camera_radii_for(r)
        scene, strands = (_scene("hair", height, width), None) if dense else _bar_scene(height, width)
        images = _own_data(scene, rf, rb)
        trimap, grow, share = common.trimap_for_share(scene.alpha, 0.40)
        is_bar = (width, height, r) == (320, 240, 6.7) and not dense
        stats = _measure(images, trimap, rf, rb, scene.alpha, repeats=BAR_REPEATS if is_bar else 1)
        if not dense:
            results[(width, height, r)] = stats
            _BAR_RESULTS[(width, height, r)] = (images, trimap, rf, rb, scene.alpha, stats)
        label = "default (240 per 320×240)" if dense else f"{strands}"
        rows.append([f"{width}×{height}", label, f"{rf:.2f} / {rb:.2f}", f"{100 * share:.0f}%", grow]
                    + _cells(stats, "iterations", "termination", "wall_s", "cpu_s", "peak_rss_mb",
                             "solve_peak_mb", "solve_own_mb", "band", "sad"))
    ok = [s for s in results.values() if not isinstance(s, Exception)]
    before = float(np.median([s["rss_before_mb"] for s in ok])) if ok else float("nan")
    out = ["### Time and memory on the hair scene\n",
           f"Hair scene (`synth.hair_scene`, seed 0, `strands` = {BAR_STRANDS} per 320×240 pixels, "
           "so that the unknown region is the ≈ 40% of the frame the bars name), own data: the three "
           "images made by the filter model (`simulate_sensors`), noise-free; r_F from "
           "`camera_for_radius(r)`, r_B what that camera gives. Trimap: mixed pixels "
           "(0.004 < α < 0.996) grown by the smallest g ≥ 4 px (a (2g+1)² square) that makes ≥ 40% "
           "of the frame unknown. The last row is the default hair scene (240 strands, whose 4-px "
           "band alone covers about 60% of the frame) for reference. Default options, all cores, "
           "one solve at a time. Band error = "
           "mean |α − α_gt| over the unknown region; SAD over the frame, /1000. 'CPU s' = CPU "
           "time of all the solve's threads; wall time well above CPU time / 2 means threads "
           "waited. Memory (MiB, resident): 'process peak' = ru_maxrss of the solve's own "
           "fresh process (from wait4, its whole life); 'peak in solve' = its VmHWM, reset "
           "just before the solve; 'solve's own' = that minus the resident size before the "
           f"solve (interpreter, imports, inputs: {before:.0f} MiB here).\n",
           table(["size", "strands", "r_F / r_B (px)", "unknown", "grow (px)", "iterations", "stopped by",
                  "seconds", "CPU s", "process peak (MiB)", "peak in solve (MiB)",
                  "solve's own (MiB)", "band error", "SAD"], rows), ""]
    bar = results.get((320, 240, 6.7))
    if isinstance(bar, dict):
        runs = ", ".join(f"{t:.2f}" for t in bar["wall_runs"])
        out.append(f"- Bar: 320×240, r = 6.7 in ≤ {BAR_320_S:g} s: {bar['wall_s']:.2f} s, the median of "
                   f"{len(bar['wall_runs'])} solves in fresh processes ({runs} s; the table shows that run) → "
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
    scene, strands = _bar_scene(480, 640)
    images = _own_data(scene, rf, rb)
    trimap, grow, share = common.trimap_for_share(scene.alpha, 0.40)
    stats = _measure(images, trimap, rf, rb, scene.alpha, timeout=BAR_640_TIMEOUT_S)
    out = ["### 640×480\n",
           f"The bar's hair scene at 640×480 (seed 0, {strands} strands), r = 6.7, own data, trimap as "
           f"above ({100 * share:.0f}% "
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
    scene, _ = _bar_scene(height, width)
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
        f"The bar's hair scene, {width}×{height}, r = 6.7, own data, the trimap above ({100 * share:.0f}% "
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
                        ("pinhole_weight", (0.25, 1.0)), ("block_preconditioner", (False,)),
                        ("matting_laplacian", (0.1,)),
                        ("discrimination", (0.03,))):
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
        for label, options in SMOOTH_VARIANTS:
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
        for label, _ in SMOOTH_VARIANTS:
            row += _cells(scored[("smooth", label, kind)], "band", "sad", "wall_s")
        smooth_rows.append(row)
    share = {kind: float(np.mean(common.unknown_of(scenes[(kind, "texture")][2])))
             for kind in ("hair", "noise")}
    default_text = common.options_text(defaults)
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
        "separate α from F and B, so the priors decide. Default regularisation against the "
        f"stronger prior, the closed-form matting Laplacian (matting_laplacian = "
        f"{SMOOTH_VARIANTS[1][1]['matting_laplacian']:g}; default 0), and against stronger "
        f"coherence (alpha_coherence = foreground_coherence = 0.01; defaults "
        f"{defaults['alpha_coherence']:g} / {defaults['foreground_coherence']:g}); same "
        "conditions as the table above.\n",
        table(["scene"] + [f"{label} {what}" for label, _ in SMOOTH_VARIANTS
                           for what in ("band error", "SAD", "s")], smooth_rows),
        ""])


def part_thin_lens(quick):
    from defocusmatte import metrics
    import peers

    width, height = (160, 120) if quick else (320, 240)
    rf, rb, camera = common.camera_radii_for(6.7)
    from defocusmatte import pipeline
    camera_options = pipeline.real_camera_solve_options(
        {"pinhole_bg_radius": float(camera.pinhole_background_radius())})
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
        jobs.append(_job(sensors, trimap, rf, rb, camera_options))
    log(f"solver: {len(jobs)} thin-lens solves")
    outcomes = common.run_jobs(jobs)
    rows = []
    for index, (kind, background, scene, sensors, trimap) in enumerate(prepared):
        region = common.unknown_of(trimap)
        plain = _scored(outcomes[2 * index], scene.alpha, trimap)
        tuned = _scored(outcomes[2 * index + 1], scene.alpha, trimap)
        alpha, seconds = peers.closed_form(sensors[0], trimap)
        rows.append([f"{kind} / {background}", f"{100 * region.mean():.0f}%"]
                    + _cells(plain, "band", "sad") + _cells(tuned, "band", "sad", "wall_s")
                    + [metrics.band_error(alpha, scene.alpha, region),
                       metrics.sad(alpha, scene.alpha), seconds])
    return "\n".join([
        "### Ray-traced scenes: ours against closed-form matting\n",
        f"{width}×{height} scenes ray-traced through a thin-lens camera (`render_thin_lens`, "
        f"`camera_for_radius(6.7)`: r_F = {rf:.2f}, r_B = {rb:.2f} px, the f/12 pinhole blurring "
        f"the background by {camera.pinhole_background_radius():.2f} px), then mild noise "
        f"(`DegradeOptions(shot_noise={common.MILD_NOISE['shot_noise']}, "
        f"read_noise={common.MILD_NOISE['read_noise']})`, pinhole twice as noisy). Both "
        "methods get the true trimap (mixed pixels grown by 4 px). Ours, default: the solver's "
        "defaults (tuned on the model's own data); ours, camera: the options `pull` uses for camera "
        "data (`pipeline.real_camera_solve_options`: "
        + common.options_text(camera_options) + "). "
        "Closed form: pymatting's `estimate_alpha_cf` on the sRGB-encoded pinhole image "
        "(`benchmarks/peers.py`).\n",
        table(["scene", "unknown", "ours, default: band error", "SAD", "ours, camera: band error", "SAD",
               "s", "closed-form band error", "closed-form SAD", "closed-form s"], rows),
        ""])


def _tiny_case():
    size = 48
    rows, columns = np.mgrid[0:size, 0:size] / (size - 1.0)
    image = np.stack([columns, rows, np.full((size, size), 0.5)], axis=2)
    trimap = np.full((size, size), 128, np.uint8)
    trimap[:, :12] = 0
    trimap[:, -12:] = 255
    return image, trimap


#: Paths compared in part_paths: label -> options.
PATHS = (("matrix-free LM (default)", {"path": "matrix_free"}, (1, 2, 5, 10, 20, 40)),
         ("Ceres LM, CGNR + block Jacobi", {"path": "ceres"}, (1, 2, 5, 10, 20, 40)),
         ("paper §7.1 projected gradient", {"path": "projected_gradient", "function_tolerance": 0.0},
          (10, 40, 160, 640)))


def part_paths(quick):
    """SAD against seconds for each path on a frame small enough for Ceres' explicit Jacobian."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    width, height, r = 64, 48, 3.0
    rf, rb, _ = common.camera_radii_for(r)
    scene = _scene("hair", height, width)
    images = _own_data(scene, rf, rb)
    trimap = common.true_trimap(scene.alpha, 4)
    rows, curves = [], {}
    for label, options, caps in PATHS:
        for cap in caps[:3] if quick else caps:
            if common.over_budget():
                rows.append([label, cap, SKIPPED] + [None] * 4)
                continue
            log(f"solver: path {label}, max_iterations={cap}")
            stats = _measure(images, trimap, rf, rb, scene.alpha,
                             {**options, "max_iterations": cap, "levels": 1}, timeout=300)
            rows.append([label, cap] + _cells(stats, "iterations", "termination", "wall_s", "band", "sad"))
            if isinstance(stats, dict):
                curves.setdefault(label, []).append((stats["wall_s"], stats["sad"]))
    figure, axes = plt.subplots(figsize=(6, 4))
    for label, points in curves.items():
        xs, ys = zip(*points)
        axes.plot(xs, ys, "o-", label=label)
    axes.set_xscale("log")
    axes.set_yscale("log")
    axes.set_xlabel("solve wall time (s)")
    axes.set_ylabel("SAD (/1000, whole frame)")
    axes.set_title(f"hair {width}×{height}, r = {r:g}, own data; points: max_iterations", fontsize=10)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    common.PLOTS_DIR.mkdir(parents=True, exist_ok=True)
    figure.savefig(common.PLOTS_DIR / "solver_paths.png", dpi=110)
    plt.close(figure)
    share = float(common.unknown_of(trimap).mean())
    return "\n".join([
        "### SAD against seconds for each path\n",
        f"The hair scene (seed 0, the default 24 strands at this size) at {width}×{height}, r = {r:g}, "
        "own data, true trimap "
        f"({100 * share:.0f}% unknown), one level (no coarse-to-fine, so both paths solve the same "
        "problem), `max_iterations` capped, everything else default; a frame this small because "
        "the Ceres path's explicit Jacobian grows as r² per pixel (`ceres_memory_limit_mb`). "
        "The paper's projected gradient runs without its 0.1% stop (function_tolerance = 0) so that "
        "the cap decides. `path=\"auto\"` picks the matrix-free LM.\n",
        table(["path", "max_iterations", "iterations", "stopped by", "seconds", "band error", "SAD"], rows),
        "",
        "- Lowest SAD per path: " + "; ".join(
            f"{label}: {min(points, key=lambda p: p[1])[1]:.3g} after {min(points, key=lambda p: p[1])[0]:.2f} s"
            for label, points in curves.items()) + ".",
        "",
        "![SAD against seconds per path](benchmarks/plots/solver_paths.png)",
        ""])


def run(quick=False):
    parts = []
    for what, part in (("solver time and memory", part_bars),
                       ("time to quality", part_time_to_quality),
                       ("SAD against seconds per path", part_paths),
                       ("thin-lens comparison", part_thin_lens),
                       ("640×480 bar", part_bar_640),
                       ("options comparison", part_options),
                       ("one-thread comparison", part_threads)):
        if common.over_budget():
            parts.append(f"**{what}:** {SKIPPED}.\n")
            continue
        parts.append(common.guarded(what, part, quick))
    return "\n".join(parts)

"""Problems for the solver and trimap tests (test_solver_safety's subprocesses import them too)."""
import math

import numpy as np
from scipy import ndimage

from defocusmatte import simulate_sensors, synth


def long_solve():
    """A 320 x 240 noise scene with a wide unknown band and options under which
    one Levenberg-Marquardt step runs hundreds of CG iterations (about 9 s a
    step on one core of the development machine): (images, trimap, options)."""
    scene = synth.noise_scene(240, 320, seed=1)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 6.7, 6.7)
    low = ndimage.minimum_filter(scene.alpha, 25)
    high = ndimage.maximum_filter(scene.alpha, 25)
    trimap = np.where(high <= 0, 0, np.where(low >= 1, 255, 128)).astype(np.uint8)
    options = dict(levels=1, num_threads=1, max_iterations=1000, max_cg_iterations=10000,
                   cg_tolerance=1e-9, function_tolerance=0, alpha_tolerance=0, step_tolerance=0)
    return images, trimap, options


def small_problem(height=48, width=64, r=3.0):
    """A noise scene, unknown but for 4 columns of background: (images, trimap)."""
    scene = synth.noise_scene(height, width, seed=1)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, r, r)
    trimap = np.full((height, width), 128, np.uint8)
    trimap[:, :4] = 0
    return images, trimap


def arch_over_fine_weave(noise, gap_width=40, period=3.9):
    """A flat, faintly mottled brown arch (two 30 px legs and a bar, `gap_width` px between the legs) over a
    two-tone weave of `period` px, rendered at r_F = r_B = 9 px with the pinhole at f/9.6: its own background
    blur (1.48 px) sits near the first zero of its disk's response at a 3.9 px weave's frequency, so I_P keeps
    about a tenth of the weave's contrast and I_F none.  Returns (alpha, sensors, camera, gap mask)."""
    from defocusmatte.synth.scenes.scene import Scene
    height, width = 120, 160
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    u, v = np.cos(0.3) * xx + np.sin(0.3) * yy, np.cos(0.3) * yy - np.sin(0.3) * xx
    weave = (0.5 + 0.5 * np.sin(2 * math.pi * u / period) * np.sin(2 * math.pi * v / period))[..., None]
    bg = np.float32([0.15, 0.2, 0.25]) * (1 - weave) + np.float32([0.6, 0.65, 0.55]) * weave
    left, leg = 20, 30
    right = left + leg + gap_width
    alpha = np.zeros((height, width), np.float32)
    alpha[20:, left:left + leg] = alpha[20:, right:right + leg] = alpha[20:45, left:right + leg] = 1.0
    gap = np.zeros((height, width), bool)
    gap[45:, left + leg:right] = True
    rng = np.random.default_rng(0)
    fg = np.float32([0.45, 0.3, 0.2]) * (1 + 0.05 * rng.standard_normal((height, width, 1)))
    scene = Scene("arch", alpha, np.clip(fg, 0, 1).astype(np.float32), bg.astype(np.float32), 3)
    camera = synth.camera_for_radius(9.0, pinhole_fnumber=9.6)
    sensors = synth.render_thin_lens(scene, camera, seed=3)
    sensors = synth.degrade(sensors, synth.DegradeOptions(shot_noise=noise, read_noise=noise / 4), seed=3)
    return alpha, sensors, camera, gap

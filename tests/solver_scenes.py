"""Problems for test_solver_safety, importable by its subprocesses too."""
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

"""The geodesic start over texture-less background (defocusmatte.geodesic)."""
import heapq

import numpy as np
import pytest

from defocusmatte import geodesic


def _dijkstra_reference(cost, seeds):
    """Textbook Dijkstra over the 8-connected grid, one heap, plain Python."""
    h, w = cost.shape
    c = cost + 1e-6
    dist = np.full((h, w), np.inf)
    heap = []
    for y, x in zip(*np.nonzero(seeds)):
        dist[y, x] = 0.0
        heap.append((0.0, y, x))
    heapq.heapify(heap)
    while heap:
        d, y, x = heapq.heappop(heap)
        if d > dist[y, x]:
            continue
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                ny, nx = y + dy, x + dx
                if (dy or dx) and 0 <= ny < h and 0 <= nx < w:
                    nd = d + np.hypot(dy, dx) * 0.5 * (c[y, x] + c[ny, nx])
                    if nd < dist[ny, nx]:
                        dist[ny, nx] = nd
                        heapq.heappush(heap, (nd, ny, nx))
    return dist


def test_geodesic_distances_match_a_textbook_dijkstra():
    rng = np.random.default_rng(3)
    cost = rng.random((13, 17)) ** 3
    seeds = np.zeros(cost.shape, bool)
    seeds[2, 3] = seeds[10, 15] = True
    (ours,) = geodesic.geodesic_distances(cost, seeds)
    np.testing.assert_allclose(ours, _dijkstra_reference(cost, seeds), rtol=1e-12, atol=1e-12)


def test_an_empty_seed_mask_is_infinitely_far():
    (d,) = geodesic.geodesic_distances(np.ones((4, 5)), np.zeros((4, 5), bool))
    assert np.isinf(d).all()


def _ramp_beside_a_patch(height=40, width=120):
    """A smooth colour ramp (background, definite only at its far left end)
    running into a flat patch of another colour (foreground, definite at its
    centre), joined by a sharp edge at x = 90: linear RGB."""
    x = np.arange(width) / (width - 1.0)
    ramp = np.stack([0.1 + 0.8 * x, 0.8 - 0.6 * x, 0.5 + 0.0 * x], axis=-1)  # cyan-ish to pink-ish
    image = np.repeat(ramp[None], height, axis=0).astype(np.float32)
    image[:, 90:] = (0.9, 0.45, 0.05)  # orange, an edge of modest contrast against the ramp's end
    trimap = np.full((height, width), 128, np.uint8)
    trimap[:, :6] = 0
    trimap[:, 105:] = 255
    return image, trimap


def test_a_slow_ramp_is_nearer_its_own_layer_than_an_edge_away():
    image, trimap = _ramp_beside_a_patch()
    p = geodesic.geodesic_foreground_probability(image, trimap)
    assert p[:, 10:85].max() < 0.1   # the whole ramp, even beside the edge, goes with its far seeds
    assert p[:, 93:105].min() > 0.9  # the patch goes with the foreground


def test_the_plain_gradient_norm_would_charge_the_ramp_like_an_edge():
    # Why the cost is the squared gradient: with the gradient's norm, the ramp's
    # total colour change (about 1) outweighs the edge (about 0.6), and the
    # ramp's end beside the edge is taken for foreground.
    image, trimap = _ramp_beside_a_patch()
    cost = np.sqrt(geodesic.edge_cost(image))
    d_fg, d_bg = geodesic.geodesic_distances(cost, trimap == 255, trimap == 0)
    assert (d_fg < d_bg)[:, 84:88].all()
    d_fg, d_bg = geodesic.geodesic_distances(geodesic.edge_cost(image), trimap == 255, trimap == 0)
    assert (d_bg < d_fg)[:, 10:88].all()


@pytest.mark.parametrize("missing", [0, 255])
def test_no_probability_without_both_layers(missing):
    image, trimap = _ramp_beside_a_patch()
    trimap[trimap == missing] = 128
    assert geodesic.geodesic_foreground_probability(image, trimap) is None


def _textured_wall_ramping_into_the_sky(height=40, width=80, seed=0):
    """Filter-model images of an orange, textured foreground (right) over a
    background that is textured cyan on the left and ramps smoothly to magenta
    beside the foreground; the trimap knows the textured background and the
    foreground's inside only, so the magenta end is a colour neither layer's
    definite pixels show."""
    from defocusmatte import simulate_sensors

    rng = np.random.default_rng(seed)
    x = np.arange(width) / (width - 1.0)
    t = np.clip((x - 0.25) / 0.45, 0, 1)[None, :, None]
    background = np.repeat((1 - t) * np.array([0.1, 0.6, 0.7]) + t * np.array([0.7, 0.2, 0.5]), height, 0)
    textured = (x < 0.25)[None, :, None]
    background = np.where(textured, background * (0.8 + 0.4 * rng.random((height, width, 1))), background)
    foreground = np.array([0.9, 0.45, 0.05]) * (0.6 + 0.8 * rng.random((height, width, 1)))
    alpha = np.zeros((height, width), np.float32)
    alpha[:, int(0.75 * width):] = 1
    trimap = np.full((height, width), 128, np.uint8)
    trimap[:, : int(0.25 * width)] = 0
    trimap[:, int(0.85 * width):] = 255
    images = simulate_sensors(alpha, foreground.astype(np.float32), background.astype(np.float32), 4.0, 4.0)
    noise = np.random.default_rng(seed + 1)
    images = [np.clip(i + noise.normal(0, 0.005, i.shape), 0, 1).astype(np.float32) for i in images]
    return alpha, images, trimap


def test_the_geodesic_start_keeps_a_smooth_background_clear_where_the_colour_model_cannot():
    # issue 19 §4: over texture-less background the data barely move alpha, so the start decides;
    # the colour model calls the unseen magenta foreground, the geodesic start follows the ramp
    from defocusmatte import pipeline, solver

    alpha, images, trimap = _textured_wall_ramping_into_the_sky()
    options = dict(pipeline.real_camera_solve_options(), num_threads=1)
    clear = (trimap == 128) & (alpha == 0)
    errors = {}
    for kind in ("geodesic", "colour"):
        start = pipeline.untextured_alpha_start(images[0], trimap, kind)
        result = solver.solve(*images, trimap, 4.0, 4.0, options, untextured_alpha=start)
        errors[kind] = float(np.abs(result.alpha - alpha)[clear].mean())
    assert errors["geodesic"] < 0.1 < 0.3 < errors["colour"], errors  # measured 0.049 against 0.47

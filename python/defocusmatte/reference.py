"""Plain NumPy/SciPy transcription of the defocus model: the oracle for tests.

Nothing here is fast and nothing here is used by the product; the C++ core
(`defocusmatte._core`) must agree with it.  Conventions (NOTES §1):

* A rig is a list of sensors ``(fg_radius, bg_radius, weight)``: ``fg_radius``
  blurs the foreground plane (the paper's ``h``), ``bg_radius`` the background
  plane (``g``).  The default three-sensor rig is
  ``[(0, 0, 0.25), (0, rb, 1), (rf, 0, 1)]`` -- pinhole, foreground-focused,
  background-focused.
* The composite of a sensor is Eq. 5:
  ``C = (alpha F) (x) h + (1 - alpha (x) h) (B (x) g)``.
* Residual rows are ``e_s = weight_s * (C_s - I_s)`` and the cost is
  ``Q = 1/2 sum |e|^2``; the gradient is ``J^T e``.
* Convolution extends edge values (paper §5.1); its adjoint is the
  zero-extended ("full") convolution folded back onto the border pixels.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage, signal

__all__ = [
    "disk_kernel",
    "convolve",
    "convolve_adjoint",
    "three_sensor_rig",
    "composite",
    "residuals",
    "cost",
    "gradient",
    "jacobian_times",
    "jacobian_transpose_times",
    "psf_radius",
    "matting_laplacian",
    "regularization",
]


def psf_radius(focal_mm, fnumber, pixel_um, focus_depth_m, object_depth_m):
    """Eq. 2: the circle-of-confusion radius in pixels."""
    f = focal_mm * 1e-3
    sigma = pixel_um * 1e-6
    zf = focus_depth_m
    zr = object_depth_m
    return f / (2.0 * sigma * fnumber) * abs(zr * (zf - f) / (zf * (zr - f)) - 1.0)


def _capped_chord_integral(r, t, x):
    """Integral over u in [0, x] (x >= 0) of min(t, c(u)), c(u) = sqrt(r^2 - u^2) within the disk, 0 beyond."""
    def chord_integral(u):
        return 0.5 * (u * math.sqrt(max(r * r - u * u, 0.0)) + r * r * math.asin(min(u / r, 1.0)))
    x = min(x, r)
    crossing = 0.0 if t >= r else math.sqrt(r * r - t * t)
    if x <= crossing:
        return t * x
    return t * crossing + chord_integral(x) - chord_integral(crossing)


def _strip_area(r, dy, x):
    """Area of the disk of radius r inside the strip [dy - 1/2, dy + 1/2] (dy >= 0) and the columns [-x, x]."""
    if dy == 0:
        return 4.0 * _capped_chord_integral(r, 0.5, x)
    return 2.0 * (_capped_chord_integral(r, dy + 0.5, x) - _capped_chord_integral(r, dy - 0.5, x))


def disk_kernel(r):
    """The normalised, anti-aliased disk of radius r as a dense (2R+1)^2 array.

    Row dy holds exactly the disk's area inside the strip [dy-1/2, dy+1/2];
    within the row that mass is spread as a run of constant weight with one
    fractional pixel at each end, its half-width chosen so that the run has the
    spread (second moment over dx) of the disk's exact area per pixel in that
    row.  An impulse for r < 0.5; continuous in r.
    """
    r = float(r)
    if r < 0.5:
        return np.ones((1, 1), np.float64)
    R = math.ceil(r + 0.5) - 1
    k = np.zeros((2 * R + 1, 2 * R + 1), np.float64)
    dx = np.arange(-R, R + 1)
    for dy in range(-R, R + 1):
        row = abs(dy)
        if max(row - 0.5, 0.0) >= r:
            continue
        # the disk's area in the pixel dx = 0, then in the two pixels +-dx together
        cells = np.array([_strip_area(r, row, 0.5)] + [_strip_area(r, row, d + 0.5) - _strip_area(r, row, d - 0.5)
                                                       for d in range(1, R + 1)])
        mass, moment = cells.sum(), (cells * np.arange(R + 1) ** 2).sum()
        if not mass > 0:
            continue
        lo, hi = 0.0, R + 0.5
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            profile = np.clip(mid - np.abs(dx) + 0.5, 0.0, 1.0)
            if (profile * dx * dx).sum() / profile.sum() < moment / mass:
                lo = mid
            else:
                hi = mid
        profile = np.clip(0.5 * (lo + hi) - np.abs(dx) + 0.5, 0.0, 1.0)
        k[dy + R] = mass * profile / profile.sum()
    return k / k.sum()


def convolve(image, r):
    """image (x) disk(r) with edge extension; image is HxW or HxWxC."""
    k = disk_kernel(r)
    if k.shape == (1, 1):
        return np.array(image, np.float64)
    image = np.asarray(image, np.float64)
    if image.ndim == 2:
        return ndimage.correlate(image, k, mode="nearest")
    return np.stack([ndimage.correlate(image[..., c], k, mode="nearest")
                     for c in range(image.shape[2])], axis=-1)


def _adjoint_2d(w, k):
    H, W = w.shape
    R = k.shape[0] // 2
    full = signal.convolve2d(w, k, mode="full")  # rows -R..H+R-1
    ys = np.clip(np.arange(-R, H + R), 0, H - 1)
    xs = np.clip(np.arange(-R, W + R), 0, W - 1)
    out = np.zeros((H, W), np.float64)
    np.add.at(out, (ys[:, None], xs[None, :]), full)
    return out


def convolve_adjoint(image, r):
    """The exact adjoint of `convolve` (differs from it near the border)."""
    k = disk_kernel(r)
    image = np.asarray(image, np.float64)
    if k.shape == (1, 1):
        return image.copy()
    if image.ndim == 2:
        return _adjoint_2d(image, k)
    return np.stack([_adjoint_2d(image[..., c], k)
                     for c in range(image.shape[2])], axis=-1)


def three_sensor_rig(rf, rb, pinhole_weight=0.25):
    """The paper's rig: pinhole, foreground-focused, background-focused."""
    return [(0.0, 0.0, pinhole_weight), (0.0, float(rb), 1.0), (float(rf), 0.0, 1.0)]


def composite(alpha, fg, bg, rig):
    """Eq. 5 for every sensor of the rig; returns a list of HxWxC arrays."""
    alpha = np.asarray(alpha, np.float64)
    fg = np.asarray(fg, np.float64)
    bg = np.asarray(bg, np.float64)
    out = []
    for rh, rg, _ in rig:
        a_h = convolve(alpha, rh)
        p_h = convolve(alpha[..., None] * fg, rh)
        b_g = convolve(bg, rg)
        out.append(p_h + (1.0 - a_h)[..., None] * b_g)
    return out


def residuals(alpha, fg, bg, images, rig):
    """Weighted residual rows e_s = w_s (C_s - I_s)."""
    comps = composite(alpha, fg, bg, rig)
    return [w * (c - np.asarray(i, np.float64)) for c, i, (_, _, w) in zip(comps, images, rig)]


def cost(alpha, fg, bg, images, rig):
    """Q = 1/2 sum of squared weighted residuals."""
    return 0.5 * sum(float(np.sum(e * e)) for e in residuals(alpha, fg, bg, images, rig))


def jacobian_times(alpha, fg, bg, rig, d_alpha, d_fg, d_bg):
    """J v: the change of every weighted residual for a step (d_alpha, d_fg, d_bg)."""
    alpha = np.asarray(alpha, np.float64)
    fg = np.asarray(fg, np.float64)
    bg = np.asarray(bg, np.float64)
    out = []
    for rh, rg, w in rig:
        a_h = convolve(alpha, rh)
        b_g = convolve(bg, rg)
        dp = convolve(d_alpha[..., None] * fg + alpha[..., None] * d_fg, rh)
        da = convolve(d_alpha, rh)
        db = convolve(d_bg, rg)
        out.append(w * (dp - da[..., None] * b_g + (1.0 - a_h)[..., None] * db))
    return out


def jacobian_transpose_times(alpha, fg, bg, rig, ys):
    """J^T y for one array y_s per sensor; returns (g_alpha, g_fg, g_bg)."""
    alpha = np.asarray(alpha, np.float64)
    fg = np.asarray(fg, np.float64)
    bg = np.asarray(bg, np.float64)
    g_a = np.zeros_like(alpha)
    g_f = np.zeros_like(fg)
    g_b = np.zeros_like(bg)
    for (rh, rg, w), y in zip(rig, ys):
        y = w * np.asarray(y, np.float64)
        a_h = convolve(alpha, rh)
        b_g = convolve(bg, rg)
        t_f = convolve_adjoint(y, rh)
        t_a = convolve_adjoint(np.sum(y * b_g, axis=-1), rh)
        g_f += alpha[..., None] * t_f
        g_a += np.sum(fg * t_f, axis=-1) - t_a
        g_b += convolve_adjoint(y * (1.0 - a_h)[..., None], rg)
    return g_a, g_f, g_b


def gradient(alpha, fg, bg, images, rig):
    """The gradient of Q: J^T e (Eqs. 18-23)."""
    return jacobian_transpose_times(alpha, fg, bg, rig, residuals(alpha, fg, bg, images, rig))


def background_texture(background_focused, rb):
    """How far the background shows texture (the solver's BackgroundTexture):
    d2 / (d2 + 1e-3 C), d2 the Gaussian-windowed (sigma 1, reflected edges)
    |D|^2, D = I_B - I_B (x) disk(r_B); H x W."""
    image = np.asarray(background_focused, np.float64)
    detail = image - convolve(image, rb)
    energy = ndimage.gaussian_filter(np.sum(detail * detail, axis=2), 1.0, mode="mirror", truncate=4.0)
    return energy / (energy + 1e-3 * image.shape[2])


def matting_laplacian(image, free, epsilon, window_scale=None):
    """The closed-form matting Laplacian (Levin, Lischinski and Weiss 2008) of
    an H x W x C `image` over the 3 x 3 windows that hold a `free` pixel, as
    the solver builds it: a SciPy CSR matrix, (H W) x (H W), row-major pixels.
    `window_scale` (H x W) scales each window's share by its centre's value."""
    from scipy import sparse

    image = np.asarray(image, np.float64)
    H, W, C = image.shape
    flat = image.reshape(-1, C)
    rows, cols, vals = [], [], []
    for cy in range(1, H - 1):
        for cx in range(1, W - 1):
            if not free[cy - 1:cy + 2, cx - 1:cx + 2].any():
                continue
            idx = (np.arange(cy - 1, cy + 2)[:, None] * W + np.arange(cx - 1, cx + 2)[None, :]).ravel()
            centred = flat[idx] - flat[idx].mean(axis=0)
            cov = centred.T @ centred / 9 + np.eye(C) * epsilon / 9
            affinity = centred @ np.linalg.solve(cov, centred.T) + 1.0
            rows.append(np.repeat(idx, 9))
            cols.append(np.tile(idx, 9))
            scale = 1.0 if window_scale is None else float(window_scale[cy, cx])
            vals.append(scale * (np.eye(9) - affinity / 9).ravel())
    if not rows:
        return sparse.csr_matrix((H * W, H * W))
    return sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(H * W, H * W))


def _pair_rows(plane, weights, targets, axis):
    """Rows w (u[j] - u[i] - t) between each entry and its next neighbour
    along `axis` (1: right, 0: down); returns (rows, gradient of 1/2 |rows|^2)."""
    n = plane.shape[axis]
    first = np.take(plane, np.arange(n - 1), axis=axis)
    second = np.take(plane, np.arange(1, n), axis=axis)
    rows = weights * (second - first - targets)
    grad = np.zeros_like(plane)
    index = [slice(None)] * plane.ndim
    index[axis] = slice(1, None)
    grad[tuple(index)] += weights * rows
    index[axis] = slice(None, -1)
    grad[tuple(index)] -= weights * rows
    return rows, grad


def regularization(alpha, fg, bg, images, rf, weights):
    """The regularisation rows of the solver (cpp/solver/regularization.h) at
    (alpha, fg, bg) with every entry free: per term the cost 1/2 |rows|^2 and
    the gradient (g_alpha, g_fg, g_bg) of the sum of the terms.

    `weights` maps the RegularizationWeights fields (alpha_coherence,
    foreground_coherence, background_coherence, discrimination,
    background_frequency, edge_scale, alpha_edge; missing terms are off) and
    `images` is (pinhole, foreground-focused, background-focused).  Rows join
    each pixel to its right and lower neighbour:
    alpha coherence w_a / (1 + (|d I_P|_max / edge_scale)^2) d alpha;
    F coherence w_F d F, x10 where |d alpha| > alpha_edge;
    B coherence w_B d B; background frequency w (d B - d G) with
    G = I_B - I_F (x) disk(r_F); discrimination w (alpha - alpha^2) per pixel.
    """
    alpha = np.asarray(alpha, np.float64)
    fg, bg = np.asarray(fg, np.float64), np.asarray(bg, np.float64)
    pinhole = np.asarray(images[0], np.float64)
    w = lambda key: float(weights.get(key, 0.0))  # noqa: E731
    costs = {}
    g_alpha, g_fg, g_bg = np.zeros_like(alpha), np.zeros_like(fg), np.zeros_like(bg)
    target = None
    if w("background_frequency") > 0:
        target = np.asarray(images[2], np.float64) - convolve(images[1], rf)
    for axis in (1, 0):
        n = alpha.shape[axis]
        step = lambda a: np.take(a, np.arange(1, n), axis=axis) - np.take(a, np.arange(n - 1), axis=axis)  # noqa: E731
        edge = np.abs(step(pinhole)).max(axis=2)
        relax = 1.0 / (1.0 + (edge / weights.get("edge_scale", 0.05)) ** 2)
        terms = [("alpha_coherence", alpha, w("alpha_coherence") * relax, 0.0, g_alpha)]
        jump = np.abs(step(alpha)) > weights.get("alpha_edge", 0.1)
        terms.append(("foreground_coherence", fg, w("foreground_coherence") * np.where(jump, 10.0, 1.0)[..., None],
                      0.0, g_fg))
        terms.append(("background_coherence", bg, w("background_coherence"), 0.0, g_bg))
        if target is not None:
            terms.append(("background_frequency", bg, w("background_frequency"), step(target), g_bg))
        for name, plane, weight, tgt, grad in terms:
            rows, g = _pair_rows(plane, np.broadcast_to(weight, step(plane).shape), tgt, axis)
            costs[name] = costs.get(name, 0.0) + 0.5 * float(np.sum(rows ** 2))
            grad += g
    d = w("discrimination")
    rows = d * (alpha - alpha ** 2)
    costs["discrimination"] = 0.5 * float(np.sum(rows ** 2))
    g_alpha += d * (1 - 2 * alpha) * rows
    return costs, (g_alpha, g_fg, g_bg)


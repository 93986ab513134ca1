"""Single-image matting peers, run on the pinhole image with a trimap.

Benchmark-only: pymatting and a C++ OpenCV with contrib are benchmark
dependencies, never needed by the product.

Every peer takes

* ``image``: the pinhole image, LINEAR float RGB, H x W x 3, values in [0, 1]
  (values outside are clipped);
* ``trimap``: H x W integer codes, 0 = background, 255 = foreground, anything
  else unknown (NOTES §4),

converts the image to display-referred sRGB -- what the peers were designed
and tuned for -- and returns ``(alpha, seconds)``: a float32 H x W matte in
[0, 1] and the wall time of the matting call alone (no conversion or file
I/O).  pymatting compiles its kernels with numba on first use and caches them
on disk; call :func:`warm_up` once before timing.

Peers: :func:`closed_form` (Levin et al. 2008), :func:`knn` (Chen et al.
2013), :func:`large_kernel` (He et al. 2010), all from pymatting, and
:func:`info_flow` (Aksoy et al. 2017, OpenCV's ``cv::alphamat::infoFlow``)
through the small C++ tool in ``benchmarks/infoflow``, built on demand into
``benchmarks/_work/infoflow-build``.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

__all__ = [
    "linear_to_srgb",
    "closed_form",
    "knn",
    "large_kernel",
    "info_flow",
    "build_info_flow",
    "InfoFlowUnavailable",
    "warm_up",
    "PEERS",
]

BENCHMARKS_DIR = Path(__file__).resolve().parent
INFOFLOW_SOURCE_DIR = BENCHMARKS_DIR / "infoflow"
INFOFLOW_BUILD_DIR = BENCHMARKS_DIR / "_work" / "infoflow-build"
_INFOFLOW_SECONDS_LINE = re.compile(r"^infoflow_seconds\s+(\S+)\s*$", re.MULTILINE)


class InfoFlowUnavailable(RuntimeError):
    """The information-flow tool could not be built or run."""


# --------------------------------------------------------------------------
# Inputs
# --------------------------------------------------------------------------

def linear_to_srgb(linear):
    """Linear RGB encoded as sRGB in float64 (the peers' input): `defocusmatte.io.linear_to_srgb`,
    values clipped to [0, 1]."""
    from defocusmatte.io import linear_to_srgb as encode
    return encode(np.asarray(linear, dtype=np.float64))


def _check_inputs(image, trimap):
    """Return (sRGB float64 image, integer trimap), or raise ValueError."""
    image = np.asarray(image)
    trimap = np.asarray(trimap)
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image must be H x W x 3, got shape {image.shape}")
    if trimap.shape != image.shape[:2]:
        raise ValueError(f"trimap has shape {trimap.shape}, the image {image.shape[:2]}")
    if not np.issubdtype(trimap.dtype, np.integer):
        raise ValueError(f"trimap must hold integer codes 0 / 255 / other, got {trimap.dtype}")
    if not np.all(np.isfinite(image)):
        raise ValueError("image contains NaN or infinite values")
    if not np.any((trimap != 0) & (trimap != 255)):
        raise ValueError("trimap has no unknown pixels")
    return linear_to_srgb(image), trimap


def _pymatting_trimap(trimap):
    """0 / 255 / other codes -> pymatting's 0.0 / 1.0 / 0.5."""
    result = np.full(trimap.shape, 0.5)
    result[trimap == 0] = 0.0
    result[trimap == 255] = 1.0
    return result


def _run_pymatting(estimator_name, image, trimap):
    srgb, codes = _check_inputs(image, trimap)
    try:
        import pymatting
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("the pymatting peers need pymatting (pip install pymatting)") from error
    estimator = getattr(pymatting, estimator_name)
    start = time.perf_counter()
    alpha = estimator(srgb, _pymatting_trimap(codes))
    seconds = time.perf_counter() - start
    return np.clip(alpha, 0.0, 1.0).astype(np.float32), seconds


# --------------------------------------------------------------------------
# pymatting peers
# --------------------------------------------------------------------------

def closed_form(image, trimap):
    """Closed-form matting (pymatting ``estimate_alpha_cf``, default settings).

    Parameters
    ----------
    image : array_like, shape (H, W, 3)
        Linear RGB in [0, 1].
    trimap : array_like of int, shape (H, W)
        0 = background, 255 = foreground, other = unknown.

    Returns
    -------
    alpha : numpy.ndarray of float32, shape (H, W)
    seconds : float
        Wall time of the pymatting call.
    """
    return _run_pymatting("estimate_alpha_cf", image, trimap)


def knn(image, trimap):
    """KNN matting (pymatting ``estimate_alpha_knn``, default settings).

    Parameters and returns as for :func:`closed_form`.
    """
    return _run_pymatting("estimate_alpha_knn", image, trimap)


#: pymatting's large-kernel Laplacian (window radius 10) needs a side of 4 * 10 + 1.
_LARGE_KERNEL_MIN_SIDE = 41


def large_kernel(image, trimap):
    """Large-kernel matting (pymatting ``estimate_alpha_lkm``, default settings).

    Parameters and returns as for :func:`closed_form`; both sides of the
    image must be at least 41 pixels (pymatting's window radius is 10).
    """
    if min(np.shape(image)[:2]) < _LARGE_KERNEL_MIN_SIDE:
        raise ValueError(f"large_kernel needs an image of at least {_LARGE_KERNEL_MIN_SIDE} "
                         f"pixels a side, got {np.shape(image)[:2]}")
    return _run_pymatting("estimate_alpha_lkm", image, trimap)


# --------------------------------------------------------------------------
# OpenCV information-flow matting (C++ tool)
# --------------------------------------------------------------------------

def _cmake_program():
    beside_python = Path(sys.executable).parent / "cmake"
    if beside_python.exists():
        return str(beside_python)
    return shutil.which("cmake")


def build_info_flow(build_dir=None):
    """Build the ``infoflow`` tool once and return its path.

    The build is cached: cmake runs only when the executable is missing or
    older than its sources.

    Parameters
    ----------
    build_dir : path-like, optional
        Build folder; default ``benchmarks/_work/infoflow-build``.

    Returns
    -------
    pathlib.Path
        The executable.

    Raises
    ------
    InfoFlowUnavailable
        When cmake is missing or configuring / compiling fails (for example
        no OpenCV with the contrib ``alphamat`` module is installed).
    """
    build_dir = Path(build_dir) if build_dir is not None else INFOFLOW_BUILD_DIR
    executable = build_dir / "infoflow"
    sources = [INFOFLOW_SOURCE_DIR / "CMakeLists.txt", INFOFLOW_SOURCE_DIR / "infoflow.cc"]
    if executable.exists() and all(
            executable.stat().st_mtime >= source.stat().st_mtime for source in sources):
        return executable
    cmake = _cmake_program()
    if cmake is None:
        raise InfoFlowUnavailable("cmake not found: cannot build the infoflow tool")
    steps = [
        [cmake, "-S", str(INFOFLOW_SOURCE_DIR), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release"],
        [cmake, "--build", str(build_dir), "--parallel"],
    ]
    for command in steps:
        completed = subprocess.run(command, capture_output=True, text=True, check=False)
        if completed.returncode != 0:
            tail = (completed.stdout + completed.stderr).strip().splitlines()[-15:]
            raise InfoFlowUnavailable(
                "building the infoflow tool failed (is libopencv-contrib-dev installed?):\n"
                + "\n".join(tail))
    if not executable.exists():
        raise InfoFlowUnavailable(f"the build did not produce {executable}")
    return executable


def info_flow(image, trimap, *, build_dir=None):
    """Information-flow matting (OpenCV ``cv::alphamat::infoFlow``).

    Runs the C++ tool of ``benchmarks/infoflow`` (built on first use) on an
    8-bit sRGB PNG of the image and a 0 / 128 / 255 PNG of the trimap.

    Parameters
    ----------
    image : array_like, shape (H, W, 3)
        Linear RGB in [0, 1].
    trimap : array_like of int, shape (H, W)
        0 = background, 255 = foreground, other = unknown.
    build_dir : path-like, optional
        Where to build the tool; default ``benchmarks/_work/infoflow-build``.

    Returns
    -------
    (alpha, seconds) or None
        ``alpha``: float32 H x W in [0, 1] (OpenCV returns 8-bit steps);
        ``seconds``: wall time of the ``infoFlow`` call as measured by the
        tool.  None, with the reason printed to stderr, when the tool cannot
        be built or fails.
    """
    import cv2  # the product's dependency; only used here for PNG I/O

    srgb, codes = _check_inputs(image, trimap)
    try:
        executable = build_info_flow(build_dir)
    except InfoFlowUnavailable as error:
        print(f"info_flow unavailable: {error}", file=sys.stderr)
        return None
    trimap_codes = np.full(codes.shape, 128, dtype=np.uint8)
    trimap_codes[codes == 0] = 0
    trimap_codes[codes == 255] = 255
    srgb_8bit = np.round(srgb * 255.0).astype(np.uint8)
    with tempfile.TemporaryDirectory(prefix="defocusmatte-infoflow-") as work:
        work = Path(work)
        image_path, trimap_path, alpha_path = (work / "image.png", work / "trimap.png",
                                               work / "alpha.png")
        cv2.imwrite(str(image_path), cv2.cvtColor(srgb_8bit, cv2.COLOR_RGB2BGR))
        cv2.imwrite(str(trimap_path), trimap_codes)
        completed = subprocess.run(
            [str(executable), str(image_path), str(trimap_path), str(alpha_path)],
            capture_output=True, text=True, check=False)
        timing = _INFOFLOW_SECONDS_LINE.search(completed.stdout)
        if completed.returncode != 0 or timing is None or not alpha_path.exists():
            print(f"info_flow failed (exit {completed.returncode}): "
                  f"{completed.stderr.strip()}", file=sys.stderr)
            return None
        alpha_8bit = cv2.imread(str(alpha_path), cv2.IMREAD_UNCHANGED)
    return (alpha_8bit.astype(np.float32) / 255.0), float(timing.group(1))


# --------------------------------------------------------------------------

#: Peer name -> function, in the order the benchmark tables list them.
PEERS = {
    "closed_form": closed_form,
    "knn": knn,
    "large_kernel": large_kernel,
    "info_flow": info_flow,
}


def warm_up():
    """Run each pymatting peer on a tiny image so that later timings exclude
    numba compilation and cache loading; also builds the infoflow tool.

    Returns
    -------
    bool
        Whether the infoflow tool is available.
    """
    size = _LARGE_KERNEL_MIN_SIDE
    rows, columns = np.mgrid[0:size, 0:size] / (size - 1.0)
    image = np.stack([columns, rows, np.full((size, size), 0.5)], axis=2)
    trimap = np.full((size, size), 128, dtype=np.uint8)
    trimap[:, :size // 4] = 0
    trimap[:, -size // 4:] = 255
    for peer in (closed_form, knn, large_kernel):
        peer(image, trimap)
    try:
        build_info_flow()
    except InfoFlowUnavailable as error:
        print(f"info_flow unavailable: {error}", file=sys.stderr)
        return False
    return True

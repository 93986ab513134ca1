# Type stubs of the C++ extension defocusmatte._core (its test hooks, _core._testing, are not
# stubbed).  Regenerate after changing cpp/bindings:
#   .venv/bin/pip install pybind11-stubgen && .venv/bin/pybind11-stubgen defocusmatte._core -o /tmp/stubs
#   and copy /tmp/stubs/defocusmatte/_core/__init__.pyi here without its "from . import _testing" line.
"""
defocusmatte C++ core: the defocus model, its derivatives, the solver and image I/O
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['InitialEstimate', 'Interrupted', 'MATTE_FILES', 'Model', 'OUTPUT_MANIFEST', 'RegularizationWeights', 'SolveOptions', 'SolvePreset', 'SolverPath', 'StagedOutputFolder', 'available_memory_bytes', 'camera_radii', 'check_blur_radius', 'check_output_file', 'check_output_folder', 'check_solve_memory', 'default_file_mode', 'disk_filter', 'disk_kernel', 'estimate_solve_bytes', 'open_output_folder', 'preset_options', 'psf_radius', 'read_image', 'simulate_sensors', 'solve', 'three_sensor_rig', 'write_image', 'write_matte_images']
class Model:
    def __init__(self, sensors: collections.abc.Sequence[tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]], height: typing.SupportsInt | typing.SupportsIndex, width: typing.SupportsInt | typing.SupportsIndex, channels: typing.SupportsInt | typing.SupportsIndex = 3, num_threads: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def composites(self) -> list:
        ...
    def gradient(self, images: collections.abc.Sequence) -> tuple:
        ...
    def jacobian_times(self, d_alpha: typing.Any, d_foreground: typing.Any, d_background: typing.Any) -> list:
        ...
    def jacobian_transpose_times(self, y: collections.abc.Sequence) -> tuple:
        ...
    def normal_times(self, d_alpha: typing.Any, d_foreground: typing.Any, d_background: typing.Any) -> tuple:
        ...
    def residuals(self, images: collections.abc.Sequence) -> tuple:
        ...
    def set_scene(self, alpha: typing.Any, foreground: typing.Any, background: typing.Any) -> None:
        ...
class StagedOutputFolder:
    """
    A folder output staged beside its destination (io/output_folder.h).
    """
    def __init__(self, dest: str, kind: str, owned: collections.abc.Sequence[str], inputs: collections.abc.Sequence[str], overwrite: bool = False) -> None:
        ...
    def commit(self) -> None:
        ...
    def discard(self) -> None:
        ...
    @property
    def dest(self) -> bytes:
        ...
    @property
    def path(self) -> bytes:
        ...
class Interrupted(KeyboardInterrupt):
    pass
class RegularizationWeights:
    def __init__(self) -> None:
        ...
    @property
    def alpha_coherence(self) -> float:
        """
        d alpha / dx, dy (relaxed at pinhole edges) (default: 0.001)
        """
    @alpha_coherence.setter
    def alpha_coherence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def alpha_edge(self) -> float:
        """
        |grad alpha| above which F coherence is x10 (default: 0.1)
        """
    @alpha_edge.setter
    def alpha_edge(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def background_coherence(self) -> float:
        """
        d B / dx, dy (default: 0.001)
        """
    @background_coherence.setter
    def background_coherence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def background_frequency(self) -> float:
        """
        d B - d G, G = I_B - I_F (x) disk(r_F) (default: 0.0)
        """
    @background_frequency.setter
    def background_frequency(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def discrimination(self) -> float:
        """
        alpha - alpha^2 (default: 0.001)
        """
    @discrimination.setter
    def discrimination(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def edge_scale(self) -> float:
        """
        |grad I_P| at which alpha coherence is halved (default: 0.05)
        """
    @edge_scale.setter
    def edge_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foreground_coherence(self) -> float:
        """
        d F / dx, dy (x10 where |grad alpha| is large) (default: 0.001)
        """
    @foreground_coherence.setter
    def foreground_coherence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def laplacian_textured(self) -> float:
        """
        share of that weight kept in windows where the background shows texture (BackgroundTexture; 1: the same weight everywhere) (default: 1.0)
        """
    @laplacian_textured.setter
    def laplacian_textured(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def laplacian_epsilon(self) -> float:
        """
        window covariance regulariser of that L (default: 1e-7)
        """
    @laplacian_epsilon.setter
    def laplacian_epsilon(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def matting_laplacian(self) -> float:
        """
        1/2 w^2 alpha^T L alpha, L of Levin et al. 2008 on I_P (default: 0.0)
        """
    @matting_laplacian.setter
    def matting_laplacian(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class InitialEstimate:
    """
    Members:
    
      neutral
    
      defocus
    
      estimate
    
      noise
    """
    __members__: typing.ClassVar[dict[str, InitialEstimate]]
    defocus: typing.ClassVar[InitialEstimate]
    estimate: typing.ClassVar[InitialEstimate]
    neutral: typing.ClassVar[InitialEstimate]
    noise: typing.ClassVar[InitialEstimate]
    @typing.overload
    def __eq__(self, other: InitialEstimate) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    @typing.overload
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @typing.overload
    def __init__(self, name: str) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: InitialEstimate) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SolverPath:
    """
    Members:
    
      auto
    
      matrix_free
    
      ceres
    
      projected_gradient
    """
    __members__: typing.ClassVar[dict[str, SolverPath]]
    auto: typing.ClassVar[SolverPath]
    ceres: typing.ClassVar[SolverPath]
    matrix_free: typing.ClassVar[SolverPath]
    projected_gradient: typing.ClassVar[SolverPath]
    @typing.overload
    def __eq__(self, other: SolverPath) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    @typing.overload
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @typing.overload
    def __init__(self, name: str) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SolverPath) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SolveOptions:
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, other: SolveOptions) -> None:
        """
        A copy of `other`.
        """
    def check(self) -> None:
        ...
    @property
    def adaptive_cg(self) -> bool:
        """
        loosen it while far from the minimum (inexact Newton) (default: false)
        """
    @adaptive_cg.setter
    def adaptive_cg(self, arg0: bool) -> None:
        ...
    @property
    def alpha_step_weight(self) -> float:
        """
        beta_alpha: alpha's share of a projected-gradient step (paper: 3) (default: 3.0)
        """
    @alpha_step_weight.setter
    def alpha_step_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def alpha_tolerance(self) -> float:
        """
        stop when a step moves alpha by less on average over the free pixels (default: 3e-4)
        """
    @alpha_tolerance.setter
    def alpha_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def backtracking_steps(self) -> int:
        """
        a failed step is halved up to this often before the damping grows (default: 0)
        """
    @backtracking_steps.setter
    def backtracking_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def block_preconditioner(self) -> bool:
        """
        CG preconditioner: each pixel's (1 + 2C) block; false: scalar Jacobi (default: true)
        """
    @block_preconditioner.setter
    def block_preconditioner(self, arg0: bool) -> None:
        ...
    @property
    def bound_margin(self) -> float:
        """
        a variable this close to a bound, pushed towards it, is held for the step (default: 0.0)
        """
    @bound_margin.setter
    def bound_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ceres_dogleg(self) -> bool:
        """
        dogleg instead of LM (needs sparse_normal_cholesky) (default: false)
        """
    @ceres_dogleg.setter
    def ceres_dogleg(self, arg0: bool) -> None:
        ...
    @property
    def ceres_linear_solver(self) -> str:
        """
        "cgnr" (block-Jacobi CG) or "sparse_normal_cholesky" (default: "cgnr")
        """
    @ceres_linear_solver.setter
    def ceres_linear_solver(self, arg0: str) -> None:
        ...
    @property
    def ceres_max_radius(self) -> float:
        """
        kAuto uses Ceres only up to this blur (0: never, measured slower) (default: 0.0)
        """
    @ceres_max_radius.setter
    def ceres_max_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ceres_memory_limit_mb(self) -> float:
        """
        ... and only while its Jacobian fits in this many MB (default: 1500)
        """
    @ceres_memory_limit_mb.setter
    def ceres_memory_limit_mb(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cg_tolerance(self) -> float:
        """
        relative residual at which CG stops (default: 1e-3)
        """
    @cg_tolerance.setter
    def cg_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def coarse_tolerance_scale(self) -> float:
        """
        alpha_tolerance grows by this factor per coarser level (default: 4.0)
        """
    @coarse_tolerance_scale.setter
    def coarse_tolerance_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def damping_floor(self) -> float:
        """
        D >= this share of the mean diagonal of alpha / F / B (default: 0.0)
        """
    @damping_floor.setter
    def damping_floor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def function_tolerance(self) -> float:
        """
        stop when 3 accepted steps in a row lower the cost by less (0.1%) (default: 1e-3)
        """
    @function_tolerance.setter
    def function_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def initial(self) -> InitialEstimate:
        """
        measured best: BENCHMARKS.md (default: InitialEstimate::kDefocus)
        """
    @initial.setter
    def initial(self, arg0: InitialEstimate) -> None:
        ...
    @property
    def initial_damping(self) -> float:
        """
        LM damping, relative to the block diagonal (default: 1e-3)
        """
    @initial_damping.setter
    def initial_damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def levels(self) -> int:
        """
        coarse-to-fine levels (1 = the full size only) (default: 3)
        """
    @levels.setter
    def levels(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def log(self) -> collections.abc.Callable[[str], None]:
        """
        callable(line) for the log_iterations lines (None: stderr); called with the GIL held
        """
    @log.setter
    def log(self, arg0: collections.abc.Callable[[str], None]) -> None:
        ...
    @property
    def log_iterations(self) -> bool:
        """
        one line per LM step (cost, damping, CG, step), to `log` (default: false)
        """
    @log_iterations.setter
    def log_iterations(self, arg0: bool) -> None:
        ...
    @property
    def max_cg_iterations(self) -> int:
        """
        inner preconditioned CG iterations (default: 100)
        """
    @max_cg_iterations.setter
    def max_cg_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        outer Levenberg-Marquardt iterations per level (default: 60)
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def memory_limit_bytes(self) -> float:
        """
        refuse a solve estimated to need more (0: what the process may still allocate; see solver/memory.h) (default: 0)
        """
    @memory_limit_bytes.setter
    def memory_limit_bytes(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_level_size(self) -> int:
        """
        no level smaller than this (pixels, shorter side) (default: 48)
        """
    @min_level_size.setter
    def min_level_size(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def num_threads(self) -> int:
        """
        <= 0: all cores; more than the cores: the cores (default: 0)
        """
    @num_threads.setter
    def num_threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def paint_untextured(self) -> bool:
        """
        kDefocus: alpha where B shows no texture painted in from its surroundings (known and textured pixels) instead of 1/2, unless the caller gives that start (untextured_alpha) (default: false)
        """
    @paint_untextured.setter
    def paint_untextured(self, arg0: bool) -> None:
        ...
    @property
    def path(self) -> SolverPath:
        """
        which minimiser runs each level (default: SolverPath::kAuto)
        """
    @path.setter
    def path(self, arg0: SolverPath) -> None:
        ...
    @property
    def pinhole_bg_radius(self) -> float:
        """
        blur of the background in the pinhole image (a real f/12 lens) (default: 0.0)
        """
    @pinhole_bg_radius.setter
    def pinhole_bg_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pinhole_weight(self) -> float:
        """
        beta_P: residual weight of the pinhole rows (paper: 1/4) (default: 1.0)
        """
    @pinhole_weight.setter
    def pinhole_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def regularization(self) -> RegularizationWeights:
        """
        weights of the regularisation rows (RegularizationWeights)
        """
    @regularization.setter
    def regularization(self, arg0: RegularizationWeights) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        for InitialEstimate::kNoise (default: 0)
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def start_at_every_level(self) -> bool:
        """
        a given start seeds every level (averaged down), not only the full size (default: false)
        """
    @start_at_every_level.setter
    def start_at_every_level(self, arg0: bool) -> None:
        ...
    @property
    def step_tolerance(self) -> float:
        """
        stop when the largest change of a variable is below (default: 1e-6)
        """
    @step_tolerance.setter
    def step_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SolvePreset:
    """
    Members:
    
      model
    
      camera
    """
    __members__: typing.ClassVar[dict[str, SolvePreset]]
    camera: typing.ClassVar[SolvePreset]
    model: typing.ClassVar[SolvePreset]
    @typing.overload
    def __eq__(self, other: SolvePreset) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SolvePreset) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
def available_memory_bytes() -> float:
    ...
def camera_radii(focal_mm: typing.SupportsFloat | typing.SupportsIndex, pixel_um: typing.SupportsFloat | typing.SupportsIndex, fg_depth_m: typing.SupportsFloat | typing.SupportsIndex, bg_depth_m: typing.SupportsFloat | typing.SupportsIndex, lens_fnumber: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float]:
    """
    (r_F, r_B) of the three-sensor camera.
    """
def check_blur_radius(name: str, radius: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, width: typing.SupportsInt | typing.SupportsIndex) -> None:
    """
    ValueError unless `radius` is finite, >= 0 and at most a quarter of the shorter side (the solver's own rule).
    """
def check_output_file(dest: str, inputs: collections.abc.Sequence[str], overwrite: bool = False) -> None:
    """
    ValueError when a single-file output may not be written there.
    """
def check_output_folder(dest: str, kind: str, owned: collections.abc.Sequence[str], inputs: collections.abc.Sequence[str], overwrite: bool = False, resume: bool = False) -> str:
    """
    'absent', 'empty' or 'previous'; ValueError when the folder may not receive the output.
    """
def check_solve_memory(height: typing.SupportsInt | typing.SupportsIndex, width: typing.SupportsInt | typing.SupportsIndex, channels: typing.SupportsInt | typing.SupportsIndex, unknown_pixels: typing.SupportsInt | typing.SupportsIndex, options: SolveOptions, max_radius: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
    """
    ValueError (one line, both figures in GB) when the solve's estimate exceeds the limit.
    """
def default_file_mode() -> int:
    """
    File mode bits a new file gets from the umask.
    """
def disk_filter(image: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex, adjoint: bool = False, num_threads: typing.SupportsInt | typing.SupportsIndex = 0) -> numpy.typing.NDArray[numpy.float32]:
    """
    image (x) disk(radius) with edge extension, or its exact adjoint.
    """
def hot_loops_fuse_multiply_add() -> bool:
    """
    Whether the core's hot loops run their x86-64-v3 (AVX2, FMA) clone on this CPU.
    """
def disk_kernel(radius: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
    """
    The dense (2R+1)^2 anti-aliased disk kernel disk(r).
    """
def estimate_solve_bytes(height: typing.SupportsInt | typing.SupportsIndex, width: typing.SupportsInt | typing.SupportsIndex, channels: typing.SupportsInt | typing.SupportsIndex, unknown_pixels: typing.SupportsInt | typing.SupportsIndex, options: SolveOptions, max_radius: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> float:
    ...
def open_output_folder(dest: str, kind: str, owned: collections.abc.Sequence[str], inputs: collections.abc.Sequence[str], resume: bool = False) -> bytes:
    """
    Creates (or takes) a folder written in place, its manifest first; returns its absolute path.
    """
def preset_options(preset: SolvePreset) -> SolveOptions:
    """
    The SolveOptions of a named preset (cpp/solver/options.h): 'model' is the defaults, 'camera' what `pull`, `video` and `defocusmatte-cli solve` use.
    """
def psf_radius(focal_mm: typing.SupportsFloat | typing.SupportsIndex, fnumber: typing.SupportsFloat | typing.SupportsIndex, pixel_um: typing.SupportsFloat | typing.SupportsIndex, focus_depth_m: typing.SupportsFloat | typing.SupportsIndex, object_depth_m: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Eq. 2: circle-of-confusion radius in pixels.
    """
def read_image(path: str, encoding: str = 'auto') -> numpy.typing.NDArray[numpy.float32]:
    """
    Reads an image as linear float32 H x W x C.
    """
def simulate_sensors(alpha: typing.Any, foreground: typing.Any, background: typing.Any, rf: typing.SupportsFloat | typing.SupportsIndex, rb: typing.SupportsFloat | typing.SupportsIndex, num_threads: typing.SupportsInt | typing.SupportsIndex = 0) -> tuple:
    ...
def solve(pinhole: typing.Any, foreground: typing.Any, background: typing.Any, trimap: typing.Any, rf: typing.SupportsFloat | typing.SupportsIndex, rb: typing.SupportsFloat | typing.SupportsIndex, options: SolveOptions, initial: typing.Any = None, untextured_alpha: typing.Any = None, pixel_weights: typing.Any = None) -> dict:
    ...
def write_image(path: str, image: typing.Any, bits: typing.SupportsInt | typing.SupportsIndex = 16, encoding: str = 'auto') -> None:
    """
    Writes linear float32 H x W (x C) values; atomically (temporary file, then rename).
    """
def three_sensor_rig(rf: typing.SupportsFloat, rb: typing.SupportsFloat, pinhole_weight: typing.SupportsFloat = 0.25) -> list[tuple[float, float, float]]:
    """
    The paper's rig (Rig::ThreeSensor) as (fg_radius, bg_radius, weight) per sensor: pinhole, foreground-focused, background-focused.
    """
def write_matte_images(dir: str, alpha: typing.Any, foreground: typing.Any, background: typing.Any, alpha_sigma: typing.Any, pinhole: typing.Any, trimap: typing.Any, layers: str = 'png') -> None:
    """
    Writes a matte folder's images (all but report.json) into the existing folder `dir`; with pinhole None, all but preview.png too; with layers 'exr', alpha, foreground, background and rgba as 32-bit float EXR files.
    """
MATTE_FILES: list = ['alpha.png', 'foreground.png', 'background.png', 'trimap.png', 'rgba.png', 'preview.png', 'alpha_sigma.png', 'report.json']
OUTPUT_MANIFEST: str = '.defocusmatte-output'

"""Video frames on an existing Dask distributed cluster: `defocusmatte.video.cluster` (this name is kept for
callers of the package's first layout)."""
from .video.cluster import ClusterExecutor, paths_visible

__all__ = ["ClusterExecutor", "paths_visible"]

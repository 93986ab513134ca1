"""Video frames on an existing Dask distributed cluster.

``defocusmatte video --scheduler tcp://HOST:PORT`` (or
``VideoOptions(scheduler=...)``) sends every frame to the cluster's workers
as one task (`defocusmatte.video.run_frame_task`); nothing else changes, so
the mattes are identical to a local run with the same ``threads``.

Two ways of moving data, chosen per run:

shared path (``shared=None`` tests it, ``True`` forces it)
    Every worker can see the output folder (and the input image sequences):
    a task carries file paths, the worker reads its frame, pulls the matte
    and writes its output files itself (atomically, as a local run does);
    only the frame's report comes back.
arrays (``shared=False``, or a worker cannot see the paths)
    Tasks carry the frames' arrays (video files are always decoded by the
    client, which reads them sequentially), workers return the mattes and
    the client writes them.

Workers need ``defocusmatte`` installed (the same version).  Each task's
solver uses ``threads`` cores (default 1: one frame per worker thread, so
start workers with ``--nthreads`` = their cores).
"""
from __future__ import annotations

import os

__all__ = ["ClusterExecutor", "paths_visible"]


def paths_visible(paths):
    """True when every path exists here (run on a worker)."""
    return all(os.path.exists(p) for p in paths)


class ClusterExecutor:
    """A `concurrent.futures`-style executor over a Dask cluster.

    Parameters
    ----------
    address : str
        The scheduler, e.g. ``tcp://10.0.0.5:8786``.
    shared : bool or None
        Whether workers read and write the run's paths themselves (see the
        module docstring); None: test it with `check_shared`.
    timeout : float
        Seconds to wait for the scheduler.

    Attributes
    ----------
    slots : int
        Worker threads of the cluster: how many frames run at once.
    """

    mode = "dask"

    def __init__(self, address, shared=None, timeout=30.0):
        try:
            from dask.distributed import Client
        except ImportError as e:  # pragma: no cover - dask is an optional dependency
            raise ValueError("--scheduler needs dask[distributed] (pip install 'defocusmatte[video]')") from e
        self.address = address
        self._shared_option = shared
        self.shared = bool(shared) if shared is not None else True
        try:
            self.client = Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError) as e:
            raise ValueError(f"cannot reach the Dask scheduler at {address}: {e}") from None
        try:
            workers = self.client.scheduler_info().get("workers", {})
            self.slots = max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))
            if not workers:
                raise ValueError(f"the Dask cluster at {address} has no workers")
            self._executor = self.client.get_executor(pure=False)
        except BaseException:
            self.client.close()
            raise

    def check_shared(self, paths):
        """Decide whether the workers see `paths` (unless given); returns the decision."""
        if self._shared_option is None:
            seen = self.client.run(paths_visible, list(paths))
            self.shared = bool(seen) and all(seen.values())
        return self.shared

    def submit(self, fn, task):
        """Run ``fn(task)`` on a worker; returns a `concurrent.futures.Future`.

        A task holding arrays is scattered to the cluster first, so that
        large frames do not travel inside the task graph."""
        if not _holds_arrays(task):
            return self._executor.submit(fn, task)
        data = self.client.scatter(task, hash=False)
        return self._executor.submit(fn, data)

    def abort(self):
        """Cancel the frames in flight."""
        try:
            self._executor.shutdown(wait=False)
        except Exception:
            pass

    def close(self):
        """Disconnect from the scheduler (the cluster keeps running)."""
        try:
            self._executor.shutdown(wait=True)
        finally:
            self.client.close()


def _holds_arrays(task):
    refs = list(task.images) + [r for refs, _ in task.neighbours for r in refs]
    return any(not isinstance(r, (str, os.PathLike)) for r in refs) or task.previous is not None

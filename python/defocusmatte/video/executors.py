"""Where frame tasks run: inline, local processes (a Dask cluster: `cluster`); Ctrl-C handling and the progress bar."""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import sys
import threading
import time

from .worker import _init_worker


class _InlineExecutor:
    """Runs each task at once in this process; futures come back done."""

    slots = 1
    mode = "inline"

    def submit(self, fn, *args):
        future = cf.Future()
        try:
            future.set_result(fn(*args))
        except Exception as e:  # KeyboardInterrupt passes through
            future.set_exception(e)
        return future

    def abort(self):
        """Nothing runs in the background."""

    def close(self):
        """Nothing to release."""


class _ProcessExecutor:
    """`jobs` spawned worker processes."""

    mode = "processes"

    def __init__(self, jobs, threads):
        self.slots = jobs
        self.pool = cf.ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                           initializer=_init_worker, initargs=(threads, os.getpid()))

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    def abort(self):
        """Stop the workers now (the frames in flight are lost)."""
        processes = list(getattr(self.pool, "_processes", {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            try:
                p.terminate()
            except Exception:
                pass
        for p in processes:
            try:
                p.join(5)
            except Exception:
                pass

    def close(self):
        """Wait for the workers to exit."""
        self.pool.shutdown(wait=True)


def available_cores():
    """CPU cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


class _StopOnInterrupt:
    """First Ctrl-C: finish the frames in flight, then stop; second: abort."""

    def __init__(self, say):
        self.requested = False
        self._say = say
        self._previous = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        self._say("stopping after the frames in flight (Ctrl-C again to abort them)")

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
        return False


class _Bar:
    """tqdm progress: frames done, frames per minute, time left."""

    def __init__(self, total, skipped, quiet):
        self.bar = None
        self.started = time.perf_counter()
        self.done = 0
        if not quiet:
            from tqdm import tqdm
            desc = "video" if not skipped else f"video ({skipped} done before)"
            self.bar = tqdm(total=total, desc=desc, unit="frame", file=sys.stderr, dynamic_ncols=True,
                            bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} frames [{elapsed}<{remaining}{postfix}]")

    def update(self):
        self.done += 1
        if self.bar is not None:
            minutes = (time.perf_counter() - self.started) / 60.0
            self.bar.set_postfix_str(f"{self.done / max(minutes, 1e-9):.2f} frames/min", refresh=False)
            self.bar.update(1)

    def write(self, message):
        if self.bar is not None:
            self.bar.write(message, file=sys.stderr)

    def close(self):
        if self.bar is not None:
            self.bar.close()



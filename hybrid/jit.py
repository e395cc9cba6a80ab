"""How the package compiles: numba's settings shared by every compiled kernel.

* :data:`jit`: ``njit(cache=True, nogil=True, error_model="numpy")``, compiled on first use and
  cached on disk; a division by zero gives inf or NaN, as in C, instead of raising;
* the threading layer of the parallel kernels is numba's own work queue (unless the user chose
  one with ``NUMBA_THREADING_LAYER``): unlike GNU OpenMP it survives a ``fork`` (sweeps run their
  chunks in forked processes);
* the work queue is not re-entrant, so every parallel kernel runs under :data:`PARALLEL_LOCK`
  (one at a time per process; each uses all the cores). A process forked while another of its
  threads holds the lock starts with it released (the thread that held it is not in the child).
"""

from __future__ import annotations

import os
import threading

import numba
from numba import njit

__all__ = ["jit", "PARALLEL_LOCK"]

if numba.config.THREADING_LAYER == "default":
    numba.config.THREADING_LAYER = "workqueue"

jit = njit(cache=True, nogil=True, error_model="numpy")
"""The decorator of the package's compiled scalar kernels."""

PARALLEL_LOCK = threading.Lock()
"""Held while a parallel kernel runs (numba's work queue serves one at a time)."""


def _release_in_child() -> None:
    """In a forked child: release the lock a thread of the parent held at the fork (only the forking
    thread is in the child, so no kernel of the child holds it; kept, it blocks the child's first
    parallel kernel forever)."""
    if PARALLEL_LOCK.locked():
        PARALLEL_LOCK.release()


os.register_at_fork(after_in_child=_release_in_child)

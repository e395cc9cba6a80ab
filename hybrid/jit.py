"""How the package compiles: numba's settings shared by every compiled kernel.

* :data:`jit`: ``njit(cache=True, nogil=True, error_model="numpy")``, compiled on first use and
  cached on disk; a division by zero gives inf or NaN, as in C, instead of raising;
* the threading layer of the parallel kernels is numba's own work queue (unless the user chose
  one with ``NUMBA_THREADING_LAYER``): unlike GNU OpenMP it survives a ``fork`` (sweeps run their
  chunks in forked processes);
* the work queue is not re-entrant, so every parallel kernel runs under :data:`PARALLEL_LOCK`
  (one at a time per process; each uses all the cores).
"""

from __future__ import annotations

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

"""How the package compiles: numba's settings shared by every compiled kernel.

* :data:`jit`: ``njit(cache=True, nogil=True, error_model="numpy")``, compiled on first use and
  cached on disk; a division by zero gives inf or NaN, as in C, instead of raising. A kernel is
  compiled once per *argument types*: a call ``select(p, fl, True, ...)`` from another kernel
  uses the ``bool`` version, not one specialised for the constant ``True`` (numba's default
  compiles a version per constant: ``select`` nine times, half of the engine's first compile);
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
from collections.abc import Callable
from typing import Any

import numba
from numba import types
from numba.core.registry import CPUDispatcher

__all__ = ["jit", "PARALLEL_LOCK"]

if numba.config.THREADING_LAYER == "default":
    numba.config.THREADING_LAYER = "workqueue"


class KernelDispatcher(CPUDispatcher):
    """numba's dispatcher, typing a call from another kernel by its arguments' types only.

    numba types a constant argument (``True``, ``0``, ``0.0``) as a literal and compiles the
    callee once per combination of constants at its call sites; here the callee is compiled (and
    cached) once per plain type, and the constant is an ordinary argument. The results are the
    same: the literal versions differ only in which branches the compiler saw as dead.
    """

    def get_call_template(self, args: tuple, kws: dict) -> tuple:
        """numba's call template for ``args`` and ``kws`` with every literal type replaced by its plain
        type (:func:`numba.core.types.unliteral`): one compiled version per plain signature."""
        return super().get_call_template(tuple(types.unliteral(a) for a in args),
                                         {k: types.unliteral(v) for k, v in kws.items()})


def jit(func: Callable[..., Any]) -> KernelDispatcher:
    """The decorator of the package's compiled scalar kernels: ``njit(cache=True, nogil=True,
    error_model="numpy")`` with :class:`KernelDispatcher`."""
    if numba.config.DISABLE_JIT:
        return func  # type: ignore[return-value]
    disp = KernelDispatcher(py_func=func, locals={},
                            targetoptions={"nopython": True, "nogil": True, "error_model": "numpy"})
    disp.enable_caching()
    return disp

PARALLEL_LOCK = threading.Lock()
"""Held while a parallel kernel runs (numba's work queue serves one at a time)."""


def _release_in_child() -> None:
    """In a forked child: release the lock a thread of the parent held at the fork (only the forking
    thread is in the child, so no kernel of the child holds it; kept, it blocks the child's first
    parallel kernel forever)."""
    if PARALLEL_LOCK.locked():
        PARALLEL_LOCK.release()


os.register_at_fork(after_in_child=_release_in_child)

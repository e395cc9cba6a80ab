"""How the package runs its kernels: compiled by numba, or interpreted while compiling would cost more.

* :data:`jit`: ``njit(cache=True, nogil=True, error_model="numpy")``, compiled on first use and
  cached on disk; a division by zero gives inf or NaN, as in C, instead of raising. A kernel is
  compiled once per *argument types*: a call ``select(p, fl, True, ...)`` from another kernel
  uses the ``bool`` version, not one specialised for the constant ``True`` (numba's default
  compiles a version per constant: ``select`` nine times, half of the engine's first compile);
* **tiers.** A kernel called from Python runs its own source, interpreted (``py_func``, its
  callees interpreted too), until the interpreted time of the process reaches what switching to
  the compiled kernel costs: :data:`LOAD_BUDGET_S` when numba's cache holds the kernel (loading it
  starts numba's compiler, about 0.6 s), :data:`COMPILE_BUDGET_S` when it must be compiled. So a
  one-shot command (``impswitch sliding``, a first :func:`hybrid.simulate`) pays neither, and a
  loop of runs pays at most about twice the better choice made in hindsight (the rent-or-buy
  rule). The results are the same bit for bit (``tests/test_hybrid/test_tiers.py``): the kernels
  use no operation whose interpreted and compiled results differ (``x ** n`` is ``math.pow``).
  The callees of an interpreted kernel are interpreted, except one already compiled in the
  automatic tier (a :class:`CompiledKernel`, called by numba directly), which gives the same bits.
  An interpreted call that raises where numba's error model gives inf or NaN (``1.0 / 0.0``,
  ``math.exp(1e3)``) is run again compiled, on its array arguments as they were, and so is one
  during which the budget is spent (each call of a callee checks the time);
  ``IMPSWITCH_TIER`` (``auto``, ``compiled`` or ``interpreted``; :func:`engine` in code) fixes
  the tier; ``parallel`` kernels are always compiled;
* the threading layer of the parallel kernels is numba's own work queue (unless the user chose
  one with ``NUMBA_THREADING_LAYER``): unlike GNU OpenMP it survives a ``fork`` (sweeps run their
  chunks in forked processes);
* the work queue is not re-entrant, so every parallel kernel runs under :data:`PARALLEL_LOCK`
  (one at a time per process; each uses all the cores). A process forked while another of its
  threads holds the lock starts with it released (the thread that held it is not in the child).
"""

from __future__ import annotations

import hashlib
import math
import os
import threading
import time
import weakref
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numba import types
from numba.core.registry import CPUDispatcher

from . import runtime
from .runtime import TIER_VARIABLE, TIERS

__all__ = ["jit", "KernelDispatcher", "CompiledKernel", "PARALLEL_LOCK", "tier", "tier_in_force", "on_disk", "COUNTERS",
           "TIER_VARIABLE", "TIERS", "LOAD_BUDGET_S", "COMPILE_BUDGET_S", "MAX_INTERPRETED_ELEMENTS"]

LOAD_BUDGET_S = 0.5
"""Interpreted seconds per process before a kernel held in numba's cache is loaded (loading the
first one starts numba's compiler: about 0.6 s on 2 cores, ``benchmarks/bench_cold_start.py``)."""
COMPILE_BUDGET_S = 20.0
"""Interpreted seconds per process before a kernel is compiled (the engine's first compile: about
20 s on 2 cores)."""
MAX_INTERPRETED_ELEMENTS = 1_048_576
"""A call with a larger array argument is compiled (a loop over it could not be stopped at the budget
if it called no other kernel). Any other interpreted call is stopped, and run again compiled, when
the budget is spent during it: each callee's call checks the time."""
FALLBACK_ERRORS = (ArithmeticError, ValueError, TypeError, IndexError)
"""What an interpreted call may raise where the compiled kernel returns inf, NaN or a status."""

if numba.config.THREADING_LAYER == "default":
    numba.config.THREADING_LAYER = "workqueue"


class CompiledKernel(CPUDispatcher):
    """numba's dispatcher, typing a call from another kernel by its arguments' types only.

    numba types a constant argument (``True``, ``0``, ``0.0``) as a literal and compiles the
    callee once per combination of constants at its call sites; here the callee is compiled (and
    cached) once per plain type, and the constant is an ordinary argument. The results are the
    same: the literal versions differ only in which branches the compiler saw as dead.
    """

    interpretable: bool = True
    """Whether a call from Python may run interpreted (``False`` for ``parallel`` kernels)."""

    def get_call_template(self, args: tuple, kws: dict) -> tuple:
        """numba's call template for ``args`` and ``kws`` with every literal type replaced by its plain
        type (:func:`numba.core.types.unliteral`): one compiled version per plain signature."""
        return super().get_call_template(tuple(types.unliteral(a) for a in args),
                                         {k: types.unliteral(v) for k, v in kws.items()})


class KernelDispatcher(CompiledKernel):
    """A kernel that chooses its tier at each call from Python (the module's rules). Once it is
    compiled in the automatic tier it becomes a :class:`CompiledKernel`, which numba calls without
    a Python frame in between (the choice costs about 0.6 us a call); :func:`tier` turns every
    kernel back into a :class:`KernelDispatcher` while it is in force."""

    def __init__(self, *args: Any, **kws: Any) -> None:
        super().__init__(*args, **kws)
        _KERNELS.add(self)

    def __call__(self, *args: Any, **kws: Any) -> Any:
        """Run the kernel: interpreted inside an interpreted kernel, or when :func:`_interpret_now`
        says so; otherwise compiled (loaded from the cache, or compiled first)."""
        if _THREAD.interpreting:
            if time.perf_counter() > _THREAD.deadline:  # the budget is spent inside a long call: compile
                raise _OverBudget
            return self.py_func(*args, **kws)
        if _interpret_now(self, args):
            result = _interpret(self, args, kws)
            if result is not _FALLBACK:
                return result
        if not self.overloads and runtime.has_callback() and not on_disk(self):
            runtime.fire_compile_notice(self)
        result = super().__call__(*args, **kws)
        if not _OVERRIDES[0] and _ENV_TIER in ("auto", "compiled"):
            self.__class__ = CompiledKernel  # compiled from now on: numba's own call
        return result


def jit(func: Callable[..., Any] | None = None, *, parallel: bool = False) -> Any:
    """The decorator of the package's kernels: ``njit(cache=True, nogil=True, error_model="numpy")``
    (and ``parallel=True`` with ``@jit(parallel=True)``) with :class:`KernelDispatcher`."""
    if func is None:
        return lambda f: jit(f, parallel=parallel)
    if numba.config.DISABLE_JIT:
        return func
    options = {"nopython": True, "nogil": True, "error_model": "numpy"}
    if parallel:
        options["parallel"] = True
    disp = KernelDispatcher(py_func=func, locals={}, targetoptions=options)
    disp.interpretable = not parallel
    disp.enable_caching()
    return disp


# -- tiers -------------------------------------------------------------------------------------------
class _OverBudget(Exception):
    """Raised inside an interpreted call when the budget is spent (the call is then run compiled)."""


class _Thread(threading.local):
    interpreting = False  # inside an interpreted kernel: its callees are interpreted too
    deadline = float("inf")  # perf_counter() at which the interpreted call in progress is stopped
    mode: str | None = None  # set by tier()


_THREAD = _Thread()
_FALLBACK = object()
_COUNT_LOCK = threading.Lock()
_ON_DISK: dict[int, bool] = {}
_ENV_TIER: str | None = None  # IMPSWITCH_TIER, read by the first tier_in_force()
_OVERRIDES = [0]  # tier() blocks in force, in every thread
_KERNELS: weakref.WeakSet = weakref.WeakSet()  # every KernelDispatcher made


@dataclass
class Counters:
    """What the kernels called from Python did in this process."""

    interpreted_calls: int = 0
    interpreted_s: float = 0.0
    fallbacks: int = 0  # interpreted calls that raised and were run again compiled


COUNTERS = Counters()


def tier_in_force() -> str:
    """The tier in force: :func:`tier`'s, else ``IMPSWITCH_TIER``'s (read once per process, at the
    first call), else ``"auto"``."""
    global _ENV_TIER
    if _THREAD.mode is not None:
        return _THREAD.mode
    if _ENV_TIER is None:
        _ENV_TIER = runtime.tier_variable()
    return _ENV_TIER


@contextmanager
def tier(mode: str) -> Iterator[None]:
    """Run the block's kernel calls (of this thread) in the tier ``mode``: ``"compiled"``,
    ``"interpreted"`` or ``"auto"``.

    Examples
    --------
    >>> from hybrid import load_scenario, simulate
    >>> from hybrid.jit import tier
    >>> sc = load_scenario("example:paper_mass")
    >>> with tier("interpreted"):
    ...     a = simulate(sc)
    >>> with tier("compiled"):
    ...     b = simulate(sc)
    >>> a.final == b.final  # bit for bit
    True
    """
    if mode not in TIERS:
        raise ValueError(f"tier: expected one of {', '.join(TIERS)}, got {mode!r}")
    with _COUNT_LOCK:
        _OVERRIDES[0] += 1
        for kernel in list(_KERNELS):
            kernel.__class__ = KernelDispatcher  # choose again at each call
    before, _THREAD.mode = _THREAD.mode, mode
    try:
        yield
    finally:
        _THREAD.mode = before
        with _COUNT_LOCK:
            _OVERRIDES[0] -= 1


def on_disk(disp: Any) -> bool:
    """Whether numba's disk cache index holds a version of ``disp`` for this machine (the codegen's
    magic tuple: CPU name and features) and this source (the index's source stamp, checked by
    numba, and the bytecode's hash in the key). Read once per kernel and process, through numba's
    private cache objects: ``False`` when they are not there (caching off, another numba)."""
    key = id(disp)
    if key not in _ON_DISK:
        try:
            cache_file = disp._cache._cache_file
            index = cache_file._load_index()  # {} when missing, of another numba version, or stale
            magic = disp.targetctx.codegen().magic_tuple()
            code = hashlib.sha256(disp.py_func.__code__.co_code).hexdigest()
            _ON_DISK[key] = any(k[1] == magic and k[2][0] == code for k in index)
        except (AttributeError, TypeError, IndexError, KeyError, OSError, ValueError):
            _ON_DISK[key] = False
    return _ON_DISK[key]


def _interpret_now(disp: KernelDispatcher, args: tuple) -> bool:
    """Whether a call of ``disp`` from Python runs interpreted (the rules of the module's docstring)."""
    mode = tier_in_force()
    if mode == "compiled" or not disp.interpretable:
        return False
    if mode == "interpreted":
        return True
    if disp.overloads:
        return False
    if any(isinstance(a, np.ndarray) and a.size > MAX_INTERPRETED_ELEMENTS for a in args):
        return False
    return COUNTERS.interpreted_s < _budget(disp)


def _budget(disp: KernelDispatcher) -> float:
    """The interpreted seconds a process may spend before ``disp`` is compiled (or loaded)."""
    return LOAD_BUDGET_S if on_disk(disp) else COMPILE_BUDGET_S


def _plain(value: Any) -> Any:
    """A compiled kernel's return types: Python scalars for numpy's (in tuples too)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return tuple(_plain(v) for v in value)
    return value


def _interpret(disp: KernelDispatcher, args: tuple, kws: dict) -> Any:
    """``disp.py_func(*args, **kws)`` with its callees interpreted and numpy's warnings off;
    :data:`_FALLBACK`, with every array argument restored, if it raised one of
    :data:`FALLBACK_ERRORS`."""
    saved = [(a, a.copy()) for a in (*args, *kws.values()) if isinstance(a, np.ndarray) and a.flags.writeable]
    start = time.perf_counter()
    _THREAD.deadline = math.inf if tier_in_force() == "interpreted" else start + _budget(disp) - COUNTERS.interpreted_s
    _THREAD.interpreting = True
    failed = False
    try:
        with np.errstate(all="ignore"):
            return _plain(disp.py_func(*args, **kws))
    except (*FALLBACK_ERRORS, _OverBudget):
        failed = True
        for array, copy in saved:
            array[...] = copy
        return _FALLBACK
    finally:
        _THREAD.interpreting, _THREAD.deadline = False, math.inf
        with _COUNT_LOCK:
            COUNTERS.interpreted_s += time.perf_counter() - start
            COUNTERS.interpreted_calls += 1
            COUNTERS.fallbacks += failed

PARALLEL_LOCK = threading.Lock()
"""Held while a parallel kernel runs (numba's work queue serves one at a time)."""


def _release_in_child() -> None:
    """In a forked child: release the locks a thread of the parent held at the fork (only the forking
    thread is in the child, so no kernel of the child holds them; kept, the parallel lock blocks the
    child's first parallel kernel forever, and the count lock its first interpreted call)."""
    global _COUNT_LOCK
    if PARALLEL_LOCK.locked():
        PARALLEL_LOCK.release()
    _COUNT_LOCK = threading.Lock()


os.register_at_fork(after_in_child=_release_in_child)

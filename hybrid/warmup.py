"""Compile (or load from numba's cache) the engine's kernels before they are first needed.

The kernels of :mod:`hybrid.kernel` and :mod:`hybrid.sampled_kernel` are compiled on first use
and cached on disk (``cache=True``): the first process after an install pays the compilation,
every later one loads them (a fraction of a second). Each entry point compiles only what it
calls: one exact run (:func:`hybrid.simulate`, ``impswitch sliding``) compiles
:func:`hybrid.kernel.run_into` and its callees, never the ``prange`` batch kernel
:func:`hybrid.kernel.run_rows` of :func:`hybrid.simulate_batch`.

* :func:`warm_up` runs every entry point once on tiny runs (``impswitch warmup``, the test
  session), so that a CI job or a service pays that cost up front, once;
* :func:`needs_compile` tells, from numba's cache index files, whether an entry point's kernels
  are cached for this machine and this source (``impswitch`` then says so on stderr);
* :func:`cache_dirs` names where the cache lives: ``NUMBA_CACHE_DIR`` when set, otherwise the
  ``__pycache__`` folders next to the kernels' sources (numba's default, or a folder in the
  user's cache directory when those are not writable).
"""

from __future__ import annotations

import importlib
import time
from typing import Any

from .jit import on_disk, tier

__all__ = ["warm_up", "needs_compile", "cache_dirs", "ENTRY_POINTS", "COMPILE_SECONDS", "compile_message", "entry_of"]

ENTRY_POINTS: dict[str, tuple[str, ...]] = {
    "simulate": ("hybrid.kernel:run_into", "hybrid.kernel:run_peaks"),
    "sampled": ("hybrid.sampled_kernel:init_state", "hybrid.sampled_kernel:run_block",
                "hybrid.sampled_kernel:peak_table", "hybrid.sampled_kernel:run_seeds"),
    "batch": ("hybrid.kernel:run_rows",),
}
"""The kernels each entry point calls from Python (``module:name``): ``simulate``, one exact run
(the peaks included: ``impswitch sliding``); ``sampled``, one sampled-data run; ``batch``,
:func:`hybrid.simulate_batch` and :func:`hybrid.simulate_grid`."""

COMPILE_SECONDS: dict[str, int] = {"simulate": 40, "sampled": 15, "batch": 45, "all": 60}
"""First-compile times on 2 busy cores, rounded up: the ``N`` of :func:`compile_message`. Measured by
``benchmarks/bench_cold_start.py --busy 2`` in a fresh clone (a command in the compiled tier:
36-39 s; the batch kernel after one exact run: 14 s, so about 45 s from an empty cache)."""


def _kernel(ref: str) -> Any:
    module, name = ref.split(":")
    return getattr(importlib.import_module(module), name)


def _cached(disp: Any) -> bool:
    """Whether ``disp`` has a version in memory or in numba's disk cache (:func:`hybrid.jit.on_disk`)."""
    return bool(disp.signatures) or on_disk(disp)


def needs_compile(entry: str) -> bool:
    """Whether the entry point ``entry`` (a key of :data:`ENTRY_POINTS`, or ``"all"``) will compile
    a kernel: one of its kernels is neither compiled in this process nor in numba's cache. The index is
    read through numba's private cache objects: if a numba version changes them, the answer is
    ``False`` (the note is information only; a command never fails for it)."""
    names = [n for refs in ENTRY_POINTS.values() for n in refs] if entry == "all" else ENTRY_POINTS[entry]
    try:
        return not all(_cached(_kernel(ref)) for ref in names)
    except (AttributeError, TypeError, IndexError, KeyError, OSError, ValueError):
        return False


def entry_of(kernel: Any) -> str:
    """The entry point (a key of :data:`ENTRY_POINTS`) whose kernels include ``kernel``; ``"simulate"``
    for a kernel of no entry point (a helper called from Python compiles part of the single-run
    engine)."""
    ref = f"{kernel.py_func.__module__}:{kernel.py_func.__name__}"
    return next((entry for entry, refs in ENTRY_POINTS.items() if ref in refs), "simulate")


def compile_message(entry: str) -> str:
    """The line ``impswitch`` prints on stderr before a compile."""
    return f"impswitch: compiling the engine (once per install, about {COMPILE_SECONDS[entry]} s)"


def cache_dirs() -> list[str]:
    """The folders of numba's cache of the engine's kernels (``NUMBA_CACHE_DIR`` when set)."""
    dirs = []
    for refs in ENTRY_POINTS.values():
        for ref in refs:
            path = _kernel(ref)._cache.cache_path
            if path not in dirs:
                dirs.append(path)
    return dirs


def warm_up() -> float:
    """Run every compiled entry point once, compiled (the exact engine, a batch, the object layer's
    calls, a sampled run and a noise Monte Carlo): each kernel is compiled, or loaded from numba's
    cache; returns the seconds it took."""
    start = time.perf_counter()
    with tier("compiled"):
        _run_every_entry_point()
    return time.perf_counter() - start


def _run_every_entry_point() -> None:
    from .automaton import build_automaton
    from .grid import simulate_batch
    from .model import Environment, FeedforwardSwitching, Impedance, MassSwitching
    from .scenario import Scenario
    from .simulate import simulate

    scs = [Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0), (MassSwitching(10.0, 20.0),),
                    0.01),
           Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0),
                    (FeedforwardSwitching(1000.0, 1200.0),), 0.01, 0.0, 0.5)]
    for sc in scs:
        traj = simulate(sc)
        _ = traj.peaks, traj.settling_time(0.05), traj.events, traj.segments
        auto = build_automaton(sc)
        _ = auto.transitions
    simulate_batch(scs, settling_band=0.05)
    simulate_batch(scs, record=False)
    from dataclasses import replace

    from .model import Sampling
    from .noise import AccelerometerNoise
    from .sampled import noise_monte_carlo

    sampled = replace(scs[0], duration=0.002, sampling=Sampling(1.0e5, 10.0))
    traj = simulate(sampled)
    _ = traj.peaks, traj.settling_time(0.05), traj.sample([0.0, 0.001])
    noise_monte_carlo(replace(sampled, noise=AccelerometerNoise("z", 1.0e5, 0)), [0, 1])

"""Compile (or load from numba's cache) the engine's kernels before they are first needed.

The kernels of :mod:`hybrid.kernel` are compiled on first use and cached on disk (``cache=True``):
the first process after an install pays the compilation (about a minute on 2 cores), every later
one loads them (a fraction of a second). :func:`warm_up` runs each entry point once on tiny runs,
so that a test session or a service can pay that cost up front, once.
"""

from __future__ import annotations

import time

__all__ = ["warm_up"]


def warm_up() -> float:
    """Run every compiled entry point once (the exact engine, a batch, the object layer's calls);
    returns the seconds it took."""
    from .automaton import build_automaton
    from .grid import simulate_batch
    from .model import Environment, FeedforwardSwitching, Impedance, MassSwitching
    from .scenario import Scenario
    from .simulate import simulate

    start = time.perf_counter()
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
    return time.perf_counter() - start

"""Benchmark: how the cost of ``hybrid.simulate_batch`` grows with duration, events and batch size.

Three tables on one core, each row with the baseline (a loop of ``hybrid.simulate`` over a sample
of the same scenarios) measured in the same run:

* ``duration``: the paper's mass case (law (39), 10/20 kg, +-1 % parameter perturbations) for
  durations from 0.05 s to 5 s, with the cycle fast-forward (the default, as ``simulate``) and
  without it (every event computed from its predecessor);
* ``events``: the same runs without the fast-forward, as the cost per event;
* ``batch_size``: 0.5 s runs of the mass case and of the feedforward case (law (56), sliding),
  from 1 to 30,000 trajectories per call.

Prints one JSON object (times in microseconds per trajectory unless said; each timing the median
of its runs with its range, ``{"median", "min", "max", "runs"}``).

Usage (from the repository root)::

    python benchmarks/bench_scaling.py
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import timed  # noqa: E402

from hybrid import Environment, FeedforwardSwitching, Impedance, MassSwitching, Scenario, simulate, simulate_batch

N_DURATION = 2_000
BASELINE_SAMPLE = 200


def mass_case(n: int, duration: float, seed: int = 0) -> list[Scenario]:
    rng = np.random.default_rng(seed)
    f = 1.0 + 0.01 * rng.uniform(-1.0, 1.0, (n, 7))
    return [Scenario(Impedance(10.0 * a, 10.0 * b, 0.0, 1000.0 * c), Environment(1.0e5 * d, 10.0 * e, 0.0),
                     (MassSwitching(10.0 * g, 20.0 * h),), duration) for a, b, c, d, e, g, h in f]


def feedforward_case(n: int, duration: float, seed: int = 0) -> list[Scenario]:
    rng = np.random.default_rng(seed)
    ff_max = rng.uniform(1000.0, 2000.0, n)
    ff_min = rng.uniform(500.0, 1000.0, n)
    return [Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                     (FeedforwardSwitching(lo, hi),), duration) for lo, hi in zip(ff_min, ff_max, strict=True)]


def per_trajectory(fn, n: int, repeats: int = 3) -> dict[str, float]:
    """The median of ``repeats`` runs with its range (the machine may be shared), in microseconds
    per trajectory: ``{"median", "min", "max", "runs"}``."""
    t = timed(fn, repeats, warmup=0)
    return {key: (1e6 * value / n if key != "runs" else value) for key, value in t.items()}


def baseline(scs: list[Scenario], **kw) -> dict[str, float]:
    sample = scs[:BASELINE_SAMPLE]
    return per_trajectory(lambda: [simulate(sc, **kw) for sc in sample], len(sample), repeats=1)


def main() -> None:
    simulate_batch(mass_case(100, 0.5))  # warm-up
    duration_rows, event_rows = [], []
    for duration in (0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 5.0):
        scs = mass_case(N_DURATION, duration)
        res = simulate_batch(scs)
        fast = per_trajectory(lambda scs=scs: simulate_batch(scs), len(scs))
        stepped = per_trajectory(lambda scs=scs: simulate_batch(scs, fast_forward=False), len(scs), repeats=1)
        events = float(res.counts.mean())
        loop_fast, loop_stepped = baseline(scs), baseline(scs, fast_forward=False)
        duration_rows.append({"duration_s": duration, "events_per_trajectory": events,
                              "batch_us": fast, "batch_stepped_us": stepped,
                              "simulate_us": loop_fast, "simulate_stepped_us": loop_stepped,
                              "ratio_simulate_over_batch": loop_fast["median"] / fast["median"],
                              "ratio_stepped": loop_stepped["median"] / stepped["median"]})
        event_rows.append({"events_per_trajectory": events, "batch_us_per_event": stepped["median"] / events,
                           "simulate_us_per_event": loop_stepped["median"] / events})
    size_rows = []
    for case, make in (("mass", mass_case), ("feedforward_sliding", feedforward_case)):
        pool = make(30_000, 0.5)
        loop = baseline(pool)
        for n in (1, 10, 100, 1_000, 10_000, 30_000):
            scs = pool[:n]
            cost = per_trajectory(lambda scs=scs: simulate_batch(scs), n, repeats=3 if n <= 10_000 else 1)
            size_rows.append({"case": case, "batch_size": n, "batch_us": cost, "simulate_us": loop,
                              "ratio_simulate_over_batch": loop["median"] / cost["median"]})
    print(json.dumps({
        "machine_load_average_1min": os.getloadavg()[0],
        "cores": 1,
        "duration": duration_rows,
        "events": event_rows,
        "batch_size": size_rows,
    }, indent=2))


if __name__ == "__main__":
    main()

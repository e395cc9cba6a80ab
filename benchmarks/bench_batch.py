"""Benchmark: batched exact simulation (``hybrid.simulate_batch``) against a loop of ``simulate``.

The paper's 0.5 s mass case (law (39), m_min = 10, m_max = 20; M_d, B_d, ff, K_e, B_e of section
3.2.1) with every parameter perturbed by up to +-1 % (seeded), so that no two trajectories are the
same. Both are run on 2 cores (two processes, each with its own share): the batched engine on
``PER_PROCESS`` scenarios per process, the baseline loop of ``simulate`` on ``BASELINE_PER_PROCESS``.
The scenarios are built before the clock starts (their validation costs about as much as a batched
trajectory; it is reported separately). A sample of the batched runs is checked against ``simulate``.

Each is run ``REPEATS`` times (the seeds differ): the rates are the medians with their range.
Writes ``benchmarks/results/bench_batch.json`` (and prints it). Target: >= 50,000 trajectories per
second on 2 cores.

Usage (from the repository root)::

    python benchmarks/bench_batch.py
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import summary, write_results  # noqa: E402

from hybrid import Environment, Impedance, MassSwitching, Scenario, simulate, simulate_batch  # noqa: E402

PROCESSES = 2
PER_PROCESS = 40_000
CHUNK = 10_000
BASELINE_PER_PROCESS = 1_000
PERTURBATION = 0.01
TARGET = 50_000.0
REPEATS = 3


def scenarios(seed: int, n: int) -> list[Scenario]:
    """The paper's mass case with each parameter scaled by a factor in [1 - 1 %, 1 + 1 %]."""
    rng = np.random.default_rng(seed)
    f = 1.0 + PERTURBATION * rng.uniform(-1.0, 1.0, (n, 7))
    return [Scenario(Impedance(10.0 * a, 10.0 * b, 0.0, 1000.0 * c), Environment(1.0e5 * d, 10.0 * e, 0.0),
                     (MassSwitching(10.0 * g, 20.0 * h),), 0.5) for a, b, c, d, e, g, h in f]


def batched(seed: int) -> dict:
    build = time.perf_counter()
    scs = scenarios(seed, PER_PROCESS)
    build = time.perf_counter() - build
    simulate_batch(scs[:200])  # warm-up
    start = time.perf_counter()
    events = 0
    for k in range(0, len(scs), CHUNK):
        res = simulate_batch(scs[k:k + CHUNK])
        events += int(res.counts.sum())
    return {"n": len(scs), "seconds": time.perf_counter() - start, "build_seconds": build, "events": events,
            "start": start, "end": time.perf_counter()}


def looped(seed: int) -> dict:
    scs = scenarios(seed, BASELINE_PER_PROCESS)
    simulate(scs[0])
    start = time.perf_counter()
    events = sum(len(simulate(sc).events) for sc in scs)
    return {"n": len(scs), "seconds": time.perf_counter() - start, "events": events, "start": start,
            "end": time.perf_counter()}


def _wall(parts: list[dict]) -> float:
    """Wall time of the parallel part: from the first start to the last end (same clock on Linux)."""
    return max(p["end"] for p in parts) - min(p["start"] for p in parts)


def check(seed: int, n: int = 200) -> dict:
    scs = scenarios(seed, n)
    res = simulate_batch(scs)
    worst_t, same = 0.0, True
    for i, sc in enumerate(scs):
        traj = simulate(sc)
        ours = res.events(i)
        same &= [(e.kind, e.surface, e.mode_after) for e in ours] == [(e.kind, e.surface, e.mode_after)
                                                                     for e in traj.events]
        if len(ours) == len(traj.events):
            worst_t = max([worst_t] + [abs(a.t - b.t) for a, b in zip(ours, traj.events, strict=True)])
    return {"checked": n, "same_events": bool(same), "max_event_time_difference_s": worst_t}


def main() -> None:
    with ProcessPoolExecutor(PROCESSES) as pool:
        list(pool.map(check, [0, 0]))  # start both workers (imports) before timing
        batch_runs, loop_runs = [], []
        for r in range(REPEATS):
            batch_runs.append(list(pool.map(batched, range(1 + 10 * r, PROCESSES + 1 + 10 * r))))
            loop_runs.append(list(pool.map(looped, range(101 + 10 * r, 101 + PROCESSES + 10 * r))))
    batch_parts, loop_parts = batch_runs[0], loop_runs[0]
    n_batch = sum(p["n"] for p in batch_parts)
    n_loop = sum(p["n"] for p in loop_parts)
    batch_rates = summary([n_batch / _wall(parts) for parts in batch_runs])
    loop_rates = summary([n_loop / _wall(parts) for parts in loop_runs])
    batch_rate, loop_rate = batch_rates["median"], loop_rates["median"]
    build_rate = n_batch / sum(p["build_seconds"] for p in batch_parts) * PROCESSES
    out = {
        "case": "paper mass case, law (39) m_min=10 m_max=20, 0.5 s, every parameter perturbed by +-1 %",
        "cores": PROCESSES,
        "batched_trajectories": n_batch,
        "batched_seconds": _wall(batch_parts),
        "batched_trajectories_per_second": batch_rate,
        "batched_trajectories_per_second_median_and_range": batch_rates,
        "batched_events_per_trajectory": sum(p["events"] for p in batch_parts) / n_batch,
        "batch_size": CHUNK,
        "baseline": "loop of hybrid.simulate, the same cores",
        "baseline_trajectories": n_loop,
        "baseline_seconds": _wall(loop_parts),
        "baseline_trajectories_per_second": loop_rate,
        "baseline_trajectories_per_second_median_and_range": loop_rates,
        "ratio_batched_over_baseline": batch_rate / loop_rate,
        "scenario_construction_per_second_2_cores": build_rate,
        "end_to_end_per_second_2_cores": 1.0 / (1.0 / batch_rate + 1.0 / build_rate),
        "target_trajectories_per_second": TARGET,
        "meets_target": bool(batch_rate >= TARGET),
        "check_against_simulate": check(7),
        "machine_load_average_1min": os.getloadavg()[0],
    }
    def rate(r: dict[str, float]) -> str:
        return f"{r['median']:,.0f}/s ({r['min']:,.0f}-{r['max']:,.0f}, {r['runs']} runs)"

    doc = [(f"`simulate_batch`, {n_batch:,} trajectories on {PROCESSES} processes (target >= {TARGET:,.0f}/s)",
            rate(batch_rates)),
           (f"a loop of `simulate`, {n_loop:,} trajectories on {PROCESSES} processes", rate(loop_rates)),
           ("batched / loop (medians)", f"{batch_rate / loop_rate:,.1f}x"),
           ("building the `Scenario` objects (one run)", f"{build_rate:,.0f}/s"),
           ("a sample of the batched runs equals `simulate`", str(out["check_against_simulate"]["same_events"]))]
    write_results("bench_batch", out, doc)


if __name__ == "__main__":
    main()

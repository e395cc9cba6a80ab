"""Benchmark of the one engine (P11): the targets, against baselines measured in the same run.

Prints one JSON object:

* ``simulate`` on the paper's mass case (``examples/paper_mass.toml``) against a correct
  ``solve_ivp`` (DOP853, rtol 1e-10, atol 1e-12, restarted at every event: ``bench_simulate.baseline``)
  and against a hand-written closed form of that one case (:func:`hand_closed_form`: plain Python,
  no validation, no records), with the event-time error of each against the 40-digit reference;
* ``simulate_grid`` end to end (validation of the columns, the runs, the first peak and the exact
  settling time) for N = 100,000 points of the mass case, per trajectory, against ``solve_ivp`` per
  trajectory;
* the compile cost: the first call in a fresh process with an empty numba cache (compilation), and
  with the cache filled (loading).

Usage (from the repository root)::

    python benchmarks/bench_engine.py
"""

from __future__ import annotations

import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))

from bench_simulate import _max_error, baseline  # noqa: E402
from reference_mpmath import mass_case_event_times  # noqa: E402

from hybrid import EventKind, load_scenario, simulate, simulate_grid  # noqa: E402

SCENARIO = ROOT / "examples" / "paper_mass.toml"
N_GRID = 100_000
GRID_REPEATS = 7
TARGETS = {"simulate_over_solve_ivp": 300.0, "simulate_over_hand_closed_form_at_most": 5.0,
           "grid_over_solve_ivp_per_trajectory": 5000.0, "event_time_error_s": 1e-15}


def hand_closed_form(m_min: float, m_max: float, B: float, K: float, ff: float, x0: float, v0: float,
                     T: float) -> list[tuple[float, str, float]]:
    """Law (39) on one underdamped contact mode, by hand: the state as the deviation from ``ff / K``,
    the next zero of ``xdot`` and of ``xddot`` in closed form (``atan2``), the mass switched by the
    sign of ``xdot xddot``. Only this case (contact throughout, underdamped); returns the switches
    as ``(t, surface, mass)``."""
    t, w, v = 0.0, x0 - ff / K, v0
    a0 = -K * w  # M xddot at the start (B v0 aside when v0 = 0)
    sv = ((v0 > 0) - (v0 < 0)) if v0 != 0.0 else (a0 > 0) - (a0 < 0)
    mass, on = (m_max if sv * ((a0 > 0) - (a0 < 0)) > 0 else m_min), "v=0" if v0 == 0.0 else ""
    events = []
    while True:
        beta, k = B / mass, K / mass
        sigma, omega = -0.5 * beta, math.sqrt(k - 0.25 * beta * beta)
        a = -k * w - beta * v
        best, surface = T - t, ""
        for name, q0, q1 in (("v=0", v, a), ("a=0", a, -k * v - beta * a)):
            lo = 0.0
            if name == on:  # leaving the surface: its zero at t = 0 is not an event, the next is pi/w on
                q0, lo = 0.0, 0.5 * math.pi / omega
            base = math.atan2((q1 - sigma * q0) / omega, q0) + 0.5 * math.pi  # g = e^{st}(q0 C + (q1 - s q0) S)
            tz = (base + math.ceil((omega * lo - base) / math.pi) * math.pi) / omega
            if tz <= lo:
                tz += math.pi / omega
            if tz < best:
                best, surface = tz, name
        e = math.exp(sigma * best)
        c, s = e * math.cos(omega * best), e * math.sin(omega * best) / omega
        h = 0.5 * beta
        w, v = c * w + s * (h * w + v), c * v + s * (-k * w - h * v)
        t += best
        if not surface:
            return events
        if surface == "v=0":
            v = 0.0
        a = -k * w - beta * v
        jerk = -k * v - beta * a
        sv = (a > 0) - (a < 0) if surface == "v=0" else (v > 0) - (v < 0)
        sa = (jerk > 0) - (jerk < 0) if surface == "a=0" else (a > 0) - (a < 0)
        prod = sv * sa
        mass = m_max if prod > 0 else m_min if prod < 0 else mass
        on = surface
        events.append((t, surface, mass))


def _median(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _first_call(cache_dir: str) -> float:
    code = ("import time; t = time.perf_counter(); from hybrid import load_scenario, simulate; "
            f"simulate(load_scenario({str(SCENARIO)!r})); print(time.perf_counter() - t)")
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    sc = load_scenario(SCENARIO)
    imp, env, law = sc.impedance, sc.environment, sc.mass_law
    args = (law.m_min, law.m_max, imp.damping + env.damping, imp.stiffness + env.stiffness, imp.feedforward,
            sc.initial_position, sc.initial_velocity, sc.duration)
    reference = mass_case_event_times(*args)
    ours = [(e.t, e.surface.value, e.mode_after.mass) for e in simulate(sc).events if e.kind is EventKind.SWITCH]
    hand = hand_closed_form(*args)
    t_sim = _median(lambda: simulate(sc), 2000)
    t_sim_events = _median(lambda: simulate(sc).events, 500)  # with the records built
    t_hand = _median(lambda: hand_closed_form(*args), 2000)
    t_ivp = _median(lambda: baseline(sc), 5)

    rng = np.random.default_rng(0)
    values = {"switching.mass.min": rng.uniform(2.0, 20.0, N_GRID),
              "environment.stiffness": 10.0 ** rng.uniform(4.0, 6.0, N_GRID)}
    values["switching.mass.max"] = values["switching.mass.min"] * rng.uniform(1.0, 5.0, N_GRID)
    simulate_grid(sc, {k: v[:100] for k, v in values.items()})  # warm-up (compiled kernels loaded)
    grid_times = []
    for _ in range(GRID_REPEATS):  # the median of repeated end-to-end runs (this machine is noisy)
        start = time.perf_counter()
        res = simulate_grid(sc, values)
        grid_times.append(time.perf_counter() - start)
    t_grid = statistics.median(grid_times)
    ivp_times, ivp_failures = [], 0
    for i in rng.choice(N_GRID, 40, replace=False):  # solve_ivp per trajectory on a random sample
        if len(ivp_times) == 5:
            break
        try:
            ivp_times.append(_median(lambda i=i: baseline(res.scenario(int(i))), 1))
        except AssertionError:  # the baseline re-triggered an event at a restart: not a correct run
            ivp_failures += 1
    t_ivp_grid = statistics.median(ivp_times)

    with tempfile.TemporaryDirectory() as cache:
        cold = _first_call(cache)
        warm = _first_call(cache)
    out = {
        "scenario": SCENARIO.relative_to(ROOT).as_posix(),
        "simulate_median_s": t_sim,
        "simulate_with_event_records_median_s": t_sim_events,
        "solve_ivp_median_s": t_ivp,
        "hand_closed_form_median_s": t_hand,
        "ratio_solve_ivp_over_simulate": t_ivp / t_sim,
        "ratio_simulate_over_hand_closed_form": t_sim / t_hand,
        "ratio_simulate_with_records_over_hand_closed_form": t_sim_events / t_hand,
        "grid_points": N_GRID,
        "grid_ok": int(res.ok.sum()),
        "grid_seconds_end_to_end": t_grid,
        "grid_seconds_per_trajectory": t_grid / N_GRID,
        "grid_seconds_end_to_end_min_max": [min(grid_times), max(grid_times)],
        "grid_repeats": GRID_REPEATS,
        "solve_ivp_seconds_per_grid_trajectory": t_ivp_grid,
        "solve_ivp_grid_sample": len(ivp_times),
        "solve_ivp_grid_sample_failures": ivp_failures,
        "ratio_solve_ivp_over_grid_per_trajectory": t_ivp_grid / (t_grid / N_GRID),
        "max_event_time_error_simulate_s": _max_error(ours, reference),
        "max_event_time_error_hand_closed_form_s": _max_error(hand, reference),
        "max_event_time_error_solve_ivp_s": _max_error(baseline(sc), reference),
        "first_call_compile_s": cold,
        "first_call_cached_s": warm,
        "targets": TARGETS,
        "cores": os.cpu_count(),
        "machine_load_average_1min": os.getloadavg()[0],
    }
    out["meets"] = {
        "simulate_over_solve_ivp": out["ratio_solve_ivp_over_simulate"] >= TARGETS["simulate_over_solve_ivp"],
        "simulate_over_hand_closed_form": out["ratio_simulate_over_hand_closed_form"]
        <= TARGETS["simulate_over_hand_closed_form_at_most"],
        "grid_over_solve_ivp": out["ratio_solve_ivp_over_grid_per_trajectory"]
        >= TARGETS["grid_over_solve_ivp_per_trajectory"],
        "event_times": (out["max_event_time_error_simulate_s"] or math.inf) <= TARGETS["event_time_error_s"],
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

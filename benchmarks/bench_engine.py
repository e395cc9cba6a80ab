"""Benchmark of the one engine (P11): the targets, against baselines measured in the same run.

Writes ``benchmarks/results/bench_engine.json`` (and prints it); every timing is the median of
repeated runs with its range (:mod:`timing`):

* ``simulate`` on the paper's mass case (``examples/paper_mass.toml``), the bare run and
  ``simulate(sc).events`` (the run with its event records built), against a correct
  ``solve_ivp`` (DOP853, rtol 1e-10, atol 1e-12, restarted at every event:
  ``bench_simulate.baseline``) and against a hand-written closed form of that one case
  (:func:`closed_form_events`: no validation, no records) **compiled with numba** -- the limit an
  engine of this case could reach -- and, for reference, the same function interpreted by CPython;
  the event-time error of each against the 40-digit reference;
* ``simulate_grid`` end to end (validation of the columns, the runs, the first peak and the exact
  settling time) for N = 100,000 points of the mass case, per trajectory, against ``solve_ivp`` per
  trajectory; ``simulate_grid`` runs on every core (numba's threads), ``solve_ivp`` on one, so the
  ratio is also given per core;
* the compile cost: the first call in a fresh process with an empty numba cache (compilation), and
  with the cache filled (loading), one run each.

Usage (from the repository root)::

    python benchmarks/bench_engine.py
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))

from bench_simulate import _max_error, baseline  # noqa: E402
from reference_mpmath import mass_case_event_times  # noqa: E402
from timing import ratio, seconds, summary, timed, times, write_results  # noqa: E402

from hybrid import EventKind, load_scenario, simulate, simulate_grid  # noqa: E402

SCENARIO = ROOT / "examples" / "paper_mass.toml"
N_GRID = 100_000
GRID_REPEATS = 7
TARGETS = {"simulate_over_solve_ivp": 300.0, "simulate_over_compiled_closed_form_at_most": 5.0,
           "grid_over_solve_ivp_per_trajectory": 5000.0, "event_time_error_s": 1e-15}
SURFACES = ("v=0", "a=0")


def closed_form_events(m_min: float, m_max: float, B: float, K: float, ff: float, x0: float, v0: float, T: float,
                       t_out: np.ndarray, s_out: np.ndarray, m_out: np.ndarray) -> int:
    """Law (39) on one underdamped contact mode, by hand: the state as the deviation from ``ff / K``,
    the next zero of ``xdot`` and of ``xddot`` in closed form (``atan2``), the mass switched by the
    sign of ``xdot xddot``. Only this case (contact throughout, underdamped). Writes the switches
    into ``t_out`` (time), ``s_out`` (0: ``xdot = 0``, 1: ``xddot = 0``), ``m_out`` (the mass after)
    and returns their number. Plain Python that numba compiles as it is (:data:`closed_form_jit`)."""
    t, w, v = 0.0, x0 - ff / K, v0
    a0 = -K * w  # M xddot at the start (B v0 aside when v0 = 0)
    sv = ((v0 > 0.0) - (v0 < 0.0)) if v0 != 0.0 else ((a0 > 0.0) - (a0 < 0.0))
    mass = m_max if sv * ((a0 > 0.0) - (a0 < 0.0)) > 0 else m_min
    on = 0 if v0 == 0.0 else -1
    n = 0
    while True:
        beta, k = B / mass, K / mass
        sigma, omega = -0.5 * beta, math.sqrt(k - 0.25 * beta * beta)
        a = -k * w - beta * v
        best, surface = T - t, -1
        for which in range(2):
            q0, q1 = (v, a) if which == 0 else (a, -k * v - beta * a)
            lo = 0.0
            if which == on:  # leaving the surface: its zero at t = 0 is not an event, the next is pi/w on
                q0, lo = 0.0, 0.5 * math.pi / omega
            base = math.atan2((q1 - sigma * q0) / omega, q0) + 0.5 * math.pi  # g = e^{st}(q0 C + (q1 - s q0) S)
            tz = (base + math.ceil((omega * lo - base) / math.pi) * math.pi) / omega
            if tz <= lo:
                tz += math.pi / omega
            if tz < best:
                best, surface = tz, which
        e = math.exp(sigma * best)
        c, s = e * math.cos(omega * best), e * math.sin(omega * best) / omega
        h = 0.5 * beta
        w, v = c * w + s * (h * w + v), c * v + s * (-k * w - h * v)
        t += best
        if surface < 0:
            return n
        if surface == 0:
            v = 0.0
        a = -k * w - beta * v
        jerk = -k * v - beta * a
        sv = ((a > 0.0) - (a < 0.0)) if surface == 0 else ((v > 0.0) - (v < 0.0))
        sa = ((jerk > 0.0) - (jerk < 0.0)) if surface == 1 else ((a > 0.0) - (a < 0.0))
        prod = sv * sa
        mass = m_max if prod > 0 else m_min if prod < 0 else mass
        on = surface
        if n < t_out.size:
            t_out[n], s_out[n], m_out[n] = t, surface, mass
        n += 1


closed_form_jit = numba.njit(closed_form_events)
"""The same function, compiled."""


def _as_events(n: int, t_out: np.ndarray, s_out: np.ndarray, m_out: np.ndarray) -> list[tuple[float, str, float]]:
    return [(float(t_out[i]), SURFACES[int(s_out[i])], float(m_out[i])) for i in range(n)]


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
    bufs = (np.empty(4 * len(reference)), np.empty(4 * len(reference), dtype=np.int64), np.empty(4 * len(reference)))
    hand_jit = _as_events(closed_form_jit(*args, *bufs), *bufs)
    hand_py = _as_events(closed_form_events(*args, *bufs), *bufs)
    t_sim = timed(lambda: simulate(sc), 2000)
    t_sim_events = timed(lambda: simulate(sc).events, 500)  # with the records built
    t_jit = timed(lambda: closed_form_jit(*args, *bufs), 2000)
    t_py = timed(lambda: closed_form_events(*args, *bufs), 500)
    t_ivp = timed(lambda: baseline(sc), 5)

    rng = np.random.default_rng(0)
    values = {"switching.mass.min": rng.uniform(2.0, 20.0, N_GRID),
              "environment.stiffness": 10.0 ** rng.uniform(4.0, 6.0, N_GRID)}
    values["switching.mass.max"] = values["switching.mass.min"] * rng.uniform(1.0, 5.0, N_GRID)
    simulate_grid(sc, {k: v[:100] for k, v in values.items()})  # warm-up (compiled kernels loaded)
    grid_times = []
    for _ in range(GRID_REPEATS):  # repeated end-to-end runs (this machine is noisy)
        start = time.perf_counter()
        res = simulate_grid(sc, values)
        grid_times.append(time.perf_counter() - start)
    t_grid = summary(grid_times)
    t_grid_per = summary([g / N_GRID for g in grid_times])
    threads = numba.get_num_threads()
    t_grid_core = summary([g * threads / N_GRID for g in grid_times])  # core-seconds per trajectory
    ivp_times, ivp_failures = [], 0
    for i in rng.choice(N_GRID, 40, replace=False):  # solve_ivp per trajectory on a random sample
        if len(ivp_times) == 5:
            break
        try:
            ivp_times.append(timed(lambda i=i: baseline(res.scenario(int(i))), 1, warmup=0)["median"])
        except AssertionError:  # the baseline re-triggered an event at a restart: not a correct run
            ivp_failures += 1
    t_ivp_grid = summary(ivp_times)

    with tempfile.TemporaryDirectory() as cache:
        cold = _first_call(cache)
        warm = _first_call(cache)
    err_sim = _max_error(ours, reference)
    figures = {
        "scenario": SCENARIO.relative_to(ROOT).as_posix(),
        "simulate_s": t_sim,
        "simulate_with_event_records_s": t_sim_events,
        "closed_form_compiled_s": t_jit,
        "closed_form_interpreted_s": t_py,
        "solve_ivp_s": t_ivp,
        "ratio_solve_ivp_over_simulate": ratio(t_ivp, t_sim),
        "ratio_solve_ivp_over_simulate_with_records": ratio(t_ivp, t_sim_events),
        "ratio_simulate_over_compiled_closed_form": ratio(t_sim, t_jit),
        "ratio_simulate_with_records_over_compiled_closed_form": ratio(t_sim_events, t_jit),
        "ratio_simulate_over_interpreted_closed_form": ratio(t_sim, t_py),
        "grid_points": N_GRID,
        "grid_ok": int(res.ok.sum()),
        "grid_threads": threads,
        "grid_end_to_end_s": t_grid,
        "grid_per_trajectory_s": t_grid_per,
        "grid_core_seconds_per_trajectory": t_grid_core,
        "solve_ivp_per_grid_trajectory_s": t_ivp_grid,
        "solve_ivp_grid_sample_failures": ivp_failures,
        "ratio_solve_ivp_over_grid_per_trajectory": ratio(t_ivp_grid, t_grid_per),
        "ratio_solve_ivp_over_grid_per_trajectory_per_core": ratio(t_ivp_grid, t_grid_core),
        "max_event_time_error_simulate_s": err_sim,
        "max_event_time_error_closed_form_s": _max_error(hand_jit, reference),
        "max_event_time_error_closed_form_interpreted_s": _max_error(hand_py, reference),
        "max_event_time_error_solve_ivp_s": _max_error(baseline(sc), reference),
        "first_call_compile_s": cold,
        "first_call_cached_s": warm,
        "targets": TARGETS,
    }
    figures["meets"] = {
        "simulate_over_solve_ivp": figures["ratio_solve_ivp_over_simulate"]
        >= TARGETS["simulate_over_solve_ivp"],
        "simulate_over_compiled_closed_form": figures["ratio_simulate_over_compiled_closed_form"]
        <= TARGETS["simulate_over_compiled_closed_form_at_most"],
        "grid_over_solve_ivp": figures["ratio_solve_ivp_over_grid_per_trajectory"]
        >= TARGETS["grid_over_solve_ivp_per_trajectory"],
        "event_times": (err_sim or math.inf) <= TARGETS["event_time_error_s"],
    }
    r = figures
    doc = [
        ("`simulate` on `paper_mass`, bare run", seconds(t_sim)),
        ("`simulate(sc).events` (with the event records)", seconds(t_sim_events)),
        ("the hand-written closed form of the case, compiled (numba)", seconds(t_jit)),
        ("the same closed form, interpreted (CPython)", seconds(t_py)),
        ("`solve_ivp` (DOP853, rtol 1e-10, restarted at each event)", seconds(t_ivp)),
        ("`solve_ivp` / `simulate`, bare run (medians; target >= 300)", times(r["ratio_solve_ivp_over_simulate"])),
        ("`solve_ivp` / `simulate(sc).events`", times(r["ratio_solve_ivp_over_simulate_with_records"])),
        ("`simulate` / compiled closed form (medians; target <= 5)",
         times(r["ratio_simulate_over_compiled_closed_form"])),
        ("`simulate(sc).events` / compiled closed form",
         times(r["ratio_simulate_with_records_over_compiled_closed_form"])),
        (f"`simulate_grid`, {N_GRID:,} points end to end, {threads} threads", seconds(t_grid)),
        ("`simulate_grid` per trajectory", seconds(t_grid_per)),
        (f"`solve_ivp` per grid trajectory ({len(ivp_times)} sampled rows)", seconds(t_ivp_grid)),
        ("`solve_ivp` / `simulate_grid` per trajectory (medians; target >= 5,000)",
         times(r["ratio_solve_ivp_over_grid_per_trajectory"])),
        (f"the same per core (`simulate_grid` on {threads} cores, `solve_ivp` on 1)",
         times(r["ratio_solve_ivp_over_grid_per_trajectory_per_core"])),
        ("largest event-time error: `simulate` / closed form / `solve_ivp` (target 1e-15 s)",
         " / ".join(f"{x:.2g} s" if x is not None else "mismatch" for x in
                    (err_sim, r["max_event_time_error_closed_form_s"], r["max_event_time_error_solve_ivp_s"]))),
        ("first call, empty numba cache (compilation; one run)", f"{cold:.3g} s"),
        ("first call, filled numba cache (one run)", f"{warm:.3g} s"),
    ]
    write_results("bench_engine", figures, doc)


if __name__ == "__main__":
    main()

"""Benchmark: ``hybrid.simulate`` against a scipy ``solve_ivp`` baseline on the paper's mass case.

Writes ``benchmarks/results/bench_simulate.json`` (and prints it): the median wall times (with their
range), their ratio, the number of switching events
each found and the largest absolute event-time error of each against the 40-digit mpmath
reference (``tests/reference_mpmath.py``). ``simulate`` is timed as a user calls it repeatedly
(the automaton of a scenario is cached, ``hybrid.simulate.automaton_for``), cold (cache
cleared at every run) and without the exact cycle fast-forward.

Usage (from the repository root)::

    python benchmarks/bench_simulate.py
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from mpmath import mp
from scipy.integrate import solve_ivp

from hybrid import EventKind, Scenario, load_scenario, simulate

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))
from reference_mpmath import DPS, VELOCITY, mass_case_event_times  # noqa: E402
from timing import seconds, timed, write_results  # noqa: E402

TIMINGS: list[dict[str, float]] = []
"""The median, range and number of runs of every timing of :func:`main`, in order."""

SCENARIO = ROOT / "examples" / "paper_mass.toml"
REPEATS_SIMULATE = 200
REPEATS_BASELINE = 10
TARGET_RATIO = 100
RTOL, ATOL = 1e-10, 1e-12


def _sign(value: float) -> int:
    return (value > 0.0) - (value < 0.0)


def baseline(sc: Scenario) -> list[tuple[float, str, float]]:
    """Law (39) with ``solve_ivp`` (DOP853), restarted at every event with the new mass.

    Returns the events as ``(t, surface, new mass)``.

    Not re-triggering the surface just left: every event function is *directional*, with
    the direction of its next crossing, which is the opposite of the sign the signal takes
    just after the restart (for the surface just left, the sign of its first non-vanishing
    time derivative: ``xddot`` for ``xdot = 0``, the jerk for ``xddot = 0``). The departure
    from the surface, or a round-off residual of the wrong sign at ``t0`` (``xddot`` is not
    exactly 0 after an ``xddot = 0`` event), is then a crossing in the wrong direction and is
    ignored. On ``xdot = 0`` the velocity is also reset to exactly 0. Every event is checked
    to lie after the restart time.
    """
    imp, env, law = sc.impedance, sc.environment, sc.mass_law
    assert law is not None and env.surface == 0.0
    B, K, ff = imp.damping + env.damping, imp.stiffness + env.stiffness, imp.feedforward
    T = sc.duration
    t0, y0 = 0.0, np.array([sc.initial_position, sc.initial_velocity])
    left: str | None = VELOCITY if y0[1] == 0.0 else None
    mass = law.m_min
    restarted = False  # the start on xdot = 0 at t = 0 is not an event
    events: list[tuple[float, str, float]] = []
    while t0 < T:
        x, v = float(y0[0]), float(y0[1])
        # signs just after t0 (the mass does not change them: xddot = (ff - B v - K x) / M)
        a = ff - B * v - K * x
        jerk = -B * a - K * v
        sv = _sign(a) if left == VELOCITY else _sign(v)
        sa = _sign(jerk) if left == "a=0" else _sign(a)
        prod = sv * sa
        mass = law.m_max if prod > 0 else law.m_min if prod < 0 else mass
        if restarted:
            events.append((t0, left, mass))
        M = mass

        def rhs(t, y, M=M):
            return (y[1], (ff - B * y[1] - K * y[0]) / M)

        def on_velocity(t, y):
            return y[1]

        def on_acceleration(t, y, M=M):
            return (ff - B * y[1] - K * y[0]) / M

        on_velocity.terminal, on_velocity.direction = True, -sv
        on_acceleration.terminal, on_acceleration.direction = True, -sa
        sol = solve_ivp(rhs, (t0, T), y0, method="DOP853", rtol=RTOL, atol=ATOL,
                        events=(on_velocity, on_acceleration))
        if sol.status != 1:
            break
        hits = [(te[0], i) for i, te in enumerate(sol.t_events) if te.size]
        t_event, index = min(hits)
        assert t_event > t0, "an event was re-triggered at the restart"
        y0 = np.array(sol.y_events[index][0], dtype=float)
        left = VELOCITY if index == 0 else "a=0"
        if left == VELOCITY:
            y0[1] = 0.0
        t0, restarted = float(t_event), True
    return events


def _median_time(fn, repeats: int) -> float:
    """The median of ``repeats`` runs after a warm-up; the median and range go to ``TIMINGS``."""
    t = timed(fn, repeats)
    TIMINGS.append(t)
    return t["median"]


def _max_error(events, reference) -> float | None:
    """Largest |t - t_ref| over events matched one by one (None if count or surfaces differ)."""
    if len(events) != len(reference) or any(e[1] != r[1] for e, r in zip(events, reference, strict=True)):
        return None
    with mp.workdps(DPS):
        return float(max(abs(mp.mpf(e[0]) - r[0]) for e, r in zip(events, reference, strict=True)))


def main() -> None:
    sc = load_scenario(SCENARIO)
    imp, env, law = sc.impedance, sc.environment, sc.mass_law
    reference = mass_case_event_times(law.m_min, law.m_max, imp.damping + env.damping,
                                      imp.stiffness + env.stiffness, imp.feedforward,
                                      sc.initial_position, sc.initial_velocity, sc.duration)
    ours = [(e.t, e.surface.value, e.mode_after.mass) for e in simulate(sc).events
            if e.kind is EventKind.SWITCH]
    theirs = baseline(sc)
    from hybrid.simulate import automaton_for

    t_ours = _median_time(lambda: simulate(sc), REPEATS_SIMULATE)  # automaton cached after the first run

    def cold() -> None:
        automaton_for.cache_clear()  # rebuild the automaton and its memos at every run
        simulate(sc)

    t_cold = _median_time(cold, REPEATS_SIMULATE)
    t_stepped = _median_time(lambda: simulate(sc, fast_forward=False), REPEATS_SIMULATE // 4)
    t_theirs = _median_time(lambda: baseline(sc), REPEATS_BASELINE)
    ratio = t_theirs / t_ours
    out = {
        "scenario": SCENARIO.relative_to(ROOT).as_posix(),
        "simulate_median_s": t_ours,
        "simulate_repeats": REPEATS_SIMULATE,
        "baseline_median_s": t_theirs,
        "baseline_repeats": REPEATS_BASELINE,
        "baseline_method": f"solve_ivp DOP853 rtol={RTOL:g} atol={ATOL:g}, directional terminal events, "
                           "restarted at each event",
        "ratio_baseline_over_simulate": ratio,
        "simulate_cold_median_s": t_cold,
        "ratio_baseline_over_simulate_cold": t_theirs / t_cold,
        "simulate_no_fast_forward_median_s": t_stepped,
        "ratio_baseline_over_simulate_no_fast_forward": t_theirs / t_stepped,
        "target_ratio": TARGET_RATIO,
        "meets_target": bool(math.isfinite(ratio) and ratio >= TARGET_RATIO),
        "events_reference": len(reference),
        "events_simulate": len(ours),
        "events_baseline": len(theirs),
        "max_event_time_error_simulate_s": _max_error(ours, reference),
        "max_event_time_error_baseline_s": _max_error(theirs, reference),
        "masses_match_reference_simulate": [e[2] for e in ours] == [r[2] for r in reference],
        "masses_match_reference_baseline": [e[2] for e in theirs] == [r[2] for r in reference],
    }
    names = ("simulate", "simulate, automaton rebuilt", "simulate without the fast-forward", "solve_ivp")
    out["timings_median_and_range"] = dict(zip(names, TIMINGS, strict=True))
    doc = [(f"`{name}`" if name == "solve_ivp" else name, seconds(t)) for name, t in zip(names, TIMINGS, strict=True)]
    doc += [("`solve_ivp` / `simulate` (medians)", f"{ratio:,.0f}x"),
            ("largest event-time error, `simulate` / `solve_ivp`",
             " / ".join(f"{x:.2g} s" if x is not None else "mismatch" for x in
                        (out["max_event_time_error_simulate_s"], out["max_event_time_error_baseline_s"])))]
    write_results("bench_simulate", out, doc)


if __name__ == "__main__":
    main()

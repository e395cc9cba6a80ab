"""Benchmark: ``impswitch tune`` on the shipped specs (``spec:paper``, ``spec:stiff``, ``spec:soft``).

Per spec:

* **screening**: ``CANDIDATES`` decision vectors drawn uniformly in the decision ranges (seeded),
  screened by :func:`analysis.tune.screen` (one vectorised :func:`hybrid.simulate_grid` over
  candidates x grid points; the median of ``REPEATS`` runs with their range): candidates screened
  per second. The baseline, measured in the same run, screens the first ``BASELINE`` candidates by a
  loop of :func:`hybrid.simulate` over the same grid points (one scenario built per run), extrapolated;
  the two must agree on the largest first peak of those candidates.
* **tune**: one serial :func:`analysis.tune` (screening with differential evolution, then the
  certification of the picked candidates and of section 2.4's design): its time, split into screening
  and certification, the certification's time per candidate, the exit code and the chosen figures.

Writes ``benchmarks/results/bench_tune.json`` (and prints it).

Usage (from the repository root)::

    python benchmarks/bench_tune.py [paper stiff soft]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import seconds, summary, write_results  # noqa: E402

from analysis import load_spec, tune  # noqa: E402
from analysis.tune import candidate_document, candidate_values, grid_points, screen  # noqa: E402
from hybrid import scenario_from_dict, simulate  # noqa: E402
from hybrid.scenario import edit_document  # noqa: E402

CANDIDATES = 200
BASELINE = 10
REPEATS = 3
SEED = 5


def _loop_peaks(spec, values: list[dict[str, float]]) -> list[float]:
    """The largest first peak (or final force) over the grid of each candidate, by one hybrid.simulate per run."""
    grid = grid_points(spec)
    out = []
    for v in values:
        doc = candidate_document(spec, v, box=False)
        doc["simulation"] = {k: x for k, x in doc["simulation"].items() if k not in ("sample_rate", "robot_mass")}
        doc.pop("noise", None)
        peak = -np.inf
        for i in range(len(grid["environment.stiffness"])):
            run = simulate(scenario_from_dict(edit_document(doc, {k: float(c[i]) for k, c in grid.items()})))
            first = run.peaks[0].force if run.peaks else np.nan
            peak = max(peak, np.fmax(first, run.final.force))
        out.append(float(peak))
    return out


def bench(name: str) -> dict:
    spec = load_spec(f"spec:{name}")
    free = spec.decision.free()
    rng = np.random.default_rng(SEED)
    xs = [np.array([rng.uniform(lo, hi) for _, (lo, hi) in free]) for _ in range(CANDIDATES)]
    values = [candidate_values(spec, x) for x in xs]
    G = len(grid_points(spec)["environment.stiffness"])
    screen(spec, values[:2])  # warm: the kernels from numba's cache
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        res = screen(spec, values)
        times.append(time.perf_counter() - t0)
    vec = summary(times)
    t0 = time.perf_counter()
    loop = _loop_peaks(spec, values[:BASELINE])
    loop_s = (time.perf_counter() - t0) / BASELINE * CANDIDATES
    agree = bool(np.allclose(loop, res.peak[:BASELINE], rtol=1e-9, equal_nan=True))
    t0 = time.perf_counter()
    result = tune(spec)
    total = time.perf_counter() - t0
    certified = len(result.candidates) + (result.rules is not None)
    c = result.chosen
    fig = {
        "grid_points": G, "candidates": CANDIDATES, "screen_s": vec,
        "screen_candidates_per_s": CANDIDATES / vec["median"],
        "screen_rows_per_s": CANDIDATES * G / vec["median"], "loop_s_extrapolated": loop_s,
        "loop_candidates_per_s": CANDIDATES / loop_s, "ratio_loop_over_screen": loop_s / vec["median"],
        "agree_on_baseline_candidates": agree, "tune_s": total, "tune_screened": result.screened,
        "tune_screen_s": result.screen_seconds, "tune_certify_s": result.certify_seconds,
        "certified": certified, "certify_s_per_candidate": result.certify_seconds / certified,
        "exit_code": result.exit_code, "reason": result.reason,
        "chosen": None if c is None else {"values": c.values, "force_bound": c.force_bound, "rate": c.rate,
                                          "simulated_peak": c.screening["peak"]},
        "rules": None if result.rules is None else {"values": result.rules.values,
                                                    "force_bound": result.rules.force_bound,
                                                    "rate": result.rules.rate,
                                                    "simulated_peak": result.rules.screening["peak"]},
    }
    return fig


def doc_rows(name: str, fig: dict) -> list[tuple[str, str]]:
    """The rows of the benchmarks page for one spec's figures."""
    def design(d: dict | None) -> str:
        if d is None:
            return "none"
        v = d["values"]
        mass = f"{v['m_min']:.4g}" + (f"..{v['m_max']:.4g}" if v.get("m_max", v["m_min"]) > v["m_min"] else "")
        fb = "none" if d["force_bound"] is None else f"{d['force_bound']:.4g} N"
        rate = "none" if d["rate"] is None else f"{d['rate']:.4g} 1/s"
        return (f"M_d {mass} kg, B_d {v['damping']:.4g} N s/m: certified bound {fb}, certified rate {rate}, "
                f"simulated peak {d['simulated_peak']:.4g} N")

    G, n = fig["grid_points"], fig["candidates"]
    closest = "" if fig["exit_code"] != 1 else f" ({fig['reason']})"
    return [
        (f"`{name}`: screening, {n} candidates x {G} runs (`screen`, one `simulate_grid` per structure)",
         seconds(fig["screen_s"])),
        (f"`{name}`: candidates screened per second (median)", f"{fig['screen_candidates_per_s']:,.0f}"),
        (f"`{name}`: the same by a loop of `simulate` ({BASELINE} candidates, extrapolated) / `screen` (median)",
         f"{fig['ratio_loop_over_screen']:,.0f}x (peaks agree: {fig['agree_on_baseline_candidates']})"),
        (f"`{name}`: `tune` (serial): {fig['tune_screened']} candidates screened, {fig['certified']} certified",
         f"{fig['tune_s']:.3g} s (screening {fig['tune_screen_s']:.3g} s, certification "
         f"{fig['tune_certify_s']:.3g} s, {fig['certify_s_per_candidate']:.3g} s per candidate); "
         f"exit {fig['exit_code']}{closest}"),
        (f"`{name}`: tune's chosen design", design(fig["chosen"])),
        (f"`{name}`: section 2.4's design", design(fig["rules"])),
    ]


def main() -> None:
    names = sys.argv[1:] or ["paper", "stiff", "soft"]
    figures, doc = {}, []
    for name in names:
        figures[name] = bench(name)
        rows = doc_rows(name, figures[name])
        doc += rows
        print(name, rows, flush=True)
    write_results("bench_tune", figures, doc)


if __name__ == "__main__":
    main()

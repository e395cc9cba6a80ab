"""Time of `certify` against the number of sectors, on the paper's mass case.

Prints one JSON object: for N = 4, 8, 16, 32 sectors the wall time of the whole certificate
(CQLF search, compiled rate bisection, exact rational re-check, exact rate), the number of
solves, the certified rate and its ratio to the exact rate; and, as a baseline measured in the
same run, the bisection with the problem rebuilt at every step (no cvxpy Parameter) at 32
sectors (and the default, 40). Target: the default sectors in under 2 s.

Issue P9 section 4 (strength at large mass ratios): the certified / exact rate ratio over the grid
zeta in {0.01, 0.1, 0.5, 0.99, 1.5, 2} x mu = m_max / m_min in {1, 2, 5, 10, 20, 50} (normalised
problems: m_min = 1, K = 1, B = 2 zeta) with the default adaptive rays and, measured in the same
run, the old uniform rays (32 sectors, 8 per quadrant); the exact rate is the half-cycle map, or
the slow eigenvalue of the m_min mode for zeta >= 1 (``exact_rate_source``). Timings: the whole
``search_pwq`` (compile of the constant problem + bisection + exact re-check), and, separated, the
one compile of the parametric problem and the bisection on it. Robust boxes: the certified
normalised rate against the least exact normalised rate over the box's zeta interval (what the box
itself forces on a certificate of this form) and the physical rate against ``exact_rate(problem,
grid=9)``. ``--quick``: the grid only at the hard points.
"""

from __future__ import annotations

import inspect
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hybrid import load_scenario  # noqa: E402
from proofs.certificates.issuers.certify import certify  # noqa: E402
from proofs.certificates.issuers.search import _Compiled, build_problem  # noqa: E402

DEFAULT_SECTORS = inspect.signature(certify).parameters["sectors"].default


ZETAS = (0.01, 0.1, 0.5, 0.99, 1.5, 2.0)
MUS = (1, 2, 5, 10, 20, 50)
HARD = ((0.01, 50), (0.5, 50), (0.99, 20), (0.99, 50), (1.5, 50), (2.0, 20))


def _normalised(mu: float, zeta: float, sectors: int, placement: str):
    from fractions import Fraction

    from proofs.certificates.issuers.search import MassSwitchingProblem

    z = Fraction(zeta)
    return MassSwitchingProblem(Fraction(1), Fraction(mu), (z, z), (1.0, 1.0), (2 * zeta, 2 * zeta), sectors, placement)


def rate_grid(points) -> dict:
    """Certified / exact over ``points`` (zeta, mu): adaptive (default) vs the old uniform rays."""
    from proofs.certificates.issuers.search import compiled_problem, exact_rate_and_source, search_pwq

    sectors = DEFAULT_SECTORS
    t0 = time.perf_counter()
    comp = compiled_problem(sectors, 1)
    comp.load(_normalised(2, 0.5, sectors, "adaptive"))
    comp.solve(0.1)  # cvxpy compiles the parametric problem at its first solve
    compile_s = time.perf_counter() - t0
    rows = []
    for zeta, mu in points:
        row: dict = {"zeta": zeta, "mu": mu}
        for placement, n in (("adaptive", sectors), ("uniform", 32)):
            problem = _normalised(mu, zeta, n, placement)
            exact, source = exact_rate_and_source(problem)
            t0 = time.perf_counter()
            res = search_pwq(problem)
            dt = time.perf_counter() - t0
            row[placement] = {"sectors": n, "split": list(problem.split), "status": res.status,
                              "ratio": res.alpha / exact if res.alpha and exact else None, "seconds": dt,
                              "solves": res.solves}
            row["exact_rate"], row["exact_rate_source"] = exact, source
        t0 = time.perf_counter()
        res = search_pwq(_normalised(mu, zeta, sectors, "adaptive"), compiled=comp)
        row["adaptive"]["seconds_on_compiled"] = time.perf_counter() - t0
        ua = row["uniform"]["ratio"]
        row["adaptive_over_uniform"] = row["adaptive"]["ratio"] / ua if ua and row["adaptive"]["ratio"] else None
        rows.append(row)
    ratios = [r["adaptive"]["ratio"] or 0.0 for r in rows]
    return {"sectors": sectors, "parametric_compile_s": compile_s, "rows": rows,
            "min_ratio_adaptive": min(ratios), "min_ratio_uniform": min(r["uniform"]["ratio"] or 0.0 for r in rows),
            "below_0.9": [(r["zeta"], r["mu"], r["adaptive"]["ratio"]) for r in rows
                          if not (r["adaptive"]["ratio"] or 0.0) >= 0.9],
            "max_seconds_adaptive": max(r["adaptive"]["seconds"] for r in rows),
            "max_seconds_on_compiled": max(r["adaptive"]["seconds_on_compiled"] for r in rows)}


def robust_boxes() -> list[dict]:
    """Boxes of (K_e, B_e) around the paper's scenario with m_max / m_min = 2 and 20."""
    from hybrid import EnvironmentBox, MassSwitching
    from proofs.certificates.issuers.search import build_problem, exact_rate, search_pwq

    sc = load_scenario(ROOT / "examples" / "paper_mass.toml")
    out = []
    for m_max, box in ((20.0, EnvironmentBox((1.0e4, 1.0e6), (5.0, 50.0))),
                       (200.0, EnvironmentBox((1.0e4, 1.0e6), (5.0, 50.0))),
                       (200.0, EnvironmentBox((1.0e3, 1.0e4), (100.0, 400.0)))):
        s = type(sc)(sc.impedance, sc.environment, (MassSwitching(10.0, m_max),), sc.duration)
        problem = build_problem(s, box)
        t0 = time.perf_counter()
        res = search_pwq(problem)
        dt = time.perf_counter() - t0
        z = np.linspace(float(problem.zeta[0]), float(problem.zeta[1]), 201)
        forced = min(rate for rate in (_normalised_rate(float(problem.m_max / problem.m_min), x) for x in z))
        exact = exact_rate(problem, grid=9)
        phys = res.alpha * problem.worst_time_scale if res.alpha else None
        out.append({"m_min": 10.0, "m_max": m_max, "K_e": list(box.stiffness), "B_e": list(box.damping),
                    "zeta": [float(x) for x in problem.zeta], "status": res.status, "seconds": dt,
                    "alpha_normalised": res.alpha, "box_forced_normalised": forced,
                    "ratio_to_box_forced": res.alpha / forced if res.alpha else None,
                    "physical_rate": phys, "exact_rate_grid9": exact,
                    "ratio_to_exact_grid9": phys / exact if phys and exact else None})
    return out


def _normalised_rate(mu: float, zeta: float) -> float:
    from hybrid.return_map import exact_decay_rate

    return exact_decay_rate(1.0, mu, 1.0, 2.0 * zeta)[0]


def main() -> None:
    if "--quick" in sys.argv:
        print(json.dumps({"rate_grid": rate_grid(HARD)}, indent=2))
        return
    sc = load_scenario(ROOT / "examples" / "paper_mass.toml")
    certify(sc, sectors=4)  # warm-up: imports, solver loading
    rows = []
    for n in (4, 8, 16, 32, DEFAULT_SECTORS):
        t0 = time.perf_counter()
        cert = certify(sc, sectors=n)
        dt = time.perf_counter() - t0
        doc = cert.document
        rows.append({"sectors": n, "seconds": dt, "status": cert.status, "solves": doc["solves"],
                     "alpha": doc["alpha"], "exact_rate": doc["exact_rate"], "ratio": doc["rate_ratio"],
                     "conditions_checked": doc["exact_check"]["conditions"] if doc["exact_check"] else None})
    # baseline: the same bisection, rebuilding (and so recompiling) the problem at each step
    problem = build_problem(sc, sectors=32)
    solves = rows[-1]["solves"]
    t0 = time.perf_counter()
    nverts = len(dict.fromkeys(problem.zeta))
    for _ in range(solves):
        _Compiled(problem.sectors, nverts, problem).solve(0.05)
    rebuilt = time.perf_counter() - t0
    compiled = _Compiled(problem.sectors, nverts, problem)
    t0 = time.perf_counter()
    for _ in range(solves):
        compiled.solve(0.05)
    reused = time.perf_counter() - t0
    # certificate map: one compiled problem for the whole (m_min, m_max) grid, vs a problem per point
    from analysis.sweep import certificate_map
    from hybrid import MassSwitching
    from proofs.certificates.issuers.search import search_pwq

    m_min, m_max = [5.0, 10.0, 15.0, 20.0], [20.0, 30.0, 40.0, 50.0]
    t0 = time.perf_counter()
    grid = certificate_map(sc, m_min, m_max, sectors=16)
    map_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    for a in m_min[:2]:
        for b in m_max[:2]:
            search_pwq(build_problem(type(sc)(sc.impedance, sc.environment, (MassSwitching(a, b),), 0.5),
                                     sectors=16))
    per_point = (time.perf_counter() - t0) / 4
    grid_rows = rate_grid([(z, m) for z in ZETAS for m in MUS])
    boxes = robust_boxes()
    print(json.dumps({
        "rate_grid": grid_rows,
        "robust_boxes": boxes,
        "scenario": "examples/paper_mass.toml",
        "rows": rows,
        "target_seconds_default_sectors": 2.0,
        "meets_target": rows[-1]["seconds"] < 2.0,  # the whole certify (CQLF, compile, bisection, checks)
        "bisection_32_rebuilt_each_step_s": rebuilt,
        "bisection_32_compiled_once_s": reused,
        "ratio_rebuilt_over_compiled": rebuilt / reused,
        "certificate_map_16_sectors": {"points": grid.size, "seconds": map_s, "points_per_second": grid.size / map_s,
                                       "certified": int((grid == grid).sum()),
                                       "baseline_per_point_search_s": per_point,
                                       "ratio_baseline_over_map_per_point": per_point / (map_s / grid.size)},
    }, indent=2))


if __name__ == "__main__":
    main()

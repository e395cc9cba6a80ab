"""Time of `certify` against the number of sectors, on the paper's mass case.

Prints one JSON object: for N = 4, 8, 16, 32 sectors the wall time of the whole certificate
(CQLF search, compiled rate bisection, exact rational re-check, exact rate), the number of
solves, the certified rate and its ratio to the exact rate; and, as a baseline measured in the
same run, the bisection with the problem rebuilt at every step (no cvxpy Parameter) at 32
sectors. Target: 32 sectors in under 2 s.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hybrid import load_scenario  # noqa: E402
from proofs.certificates import _Compiled, build_problem  # noqa: E402
from proofs.certify import certify  # noqa: E402


def main() -> None:
    sc = load_scenario(ROOT / "examples" / "paper_mass.toml")
    certify(sc, sectors=4)  # warm-up: imports, solver loading
    rows = []
    for n in (4, 8, 16, 32):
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
    from proofs.certificates import search_pwq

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
    print(json.dumps({
        "scenario": "examples/paper_mass.toml",
        "rows": rows,
        "target_seconds_32_sectors": 2.0,
        "meets_target": rows[-1]["seconds"] < 2.0,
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

"""Contact loss under law (39) alone: the factor per impact against the exact engine (P13 section 3).

Runs ``hybrid.simulate`` on a grid of multi-impact scenarios (law (39) alone, ``K_d = 0``, a
constant ``ff > 0``, ``K_e = 1e6`` N/m): masses ``(m_min, m_max)``, ``ff``, ``B_d``, ``B_e``, the
contact model and the first impact velocity. For every pair of consecutive impacts it takes the
ratio ``v_(n+1)/v_n`` and reports the worst one against the certified factor ``r = m_min/m_max``
(the factor the scope decides on, :func:`proofs.certificates.checkers.scope.mass_loss_conditions`), separately for the
undamped runs (``B_d = B_e = 0``, where the theory says it is approached) and the damped ones, and
against ``sqrt(m_min/m_max)`` (the factor of the flight alone). It also checks the stated bound on
the number of impacts, ``2 + max(0, ln(v_1/V_0))/ln(1/r)``
(:func:`proofs.certificates.checkers.exact_loss.no_loss_speed_squared`).
Writes ``benchmarks/results/bench_contact_loss.json`` (and prints it).

    python benchmarks/bench_contact_loss.py
"""

from __future__ import annotations

import itertools
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from timing import seconds, timed, write_results  # noqa: E402

from hybrid import Environment, EventKind, Impedance, MassSwitching, Scenario, simulate  # noqa: E402
from proofs.certificates.checkers.exact_loss import no_loss_speed_squared  # noqa: E402
from proofs.certificates.checkers.scope import mass_loss_conditions, point_box  # noqa: E402

MASSES = ((1.0, 4.0), (1.0, 2.0), (2.0, 3.0), (1.0, 10.0))
FF = (10.0, 20.0, 60.0)
DAMPING = ((0.0, 0.0), (5.0, 0.0), (0.0, 200.0), (5.0, 200.0), (50.0, 200.0))
CONTACT = ("linear", "unilateral")
V0 = (1.0, 3.0)


def main() -> None:
    worst = {"undamped": 0.0, "damped": 0.0}
    worst_sqrt = 0.0
    impacts = runs = count_violations = 0
    start = time.perf_counter()
    for m, ff, (B_d, B_e), contact, v0 in itertools.product(MASSES, FF, DAMPING, CONTACT, V0):
        scenario = Scenario(Impedance(m[0], B_d, 0.0, ff), Environment(1.0e6, B_e, 0.0, contact),
                            (MassSwitching(*m),), 2.0, -0.001, v0)
        r = float(mass_loss_conditions(scenario, point_box(scenario))[-1][2])
        v = [e.velocity for e in simulate(scenario).events if e.kind == EventKind.CONTACT and e.velocity > 0.0]
        ratios = [b / a for a, b in itertools.pairwise(v)]
        runs += 1
        impacts += len(v)
        if ratios:
            key = "undamped" if B_d == B_e == 0.0 else "damped"
            worst[key] = max(worst[key], max(ratios) / r)
            worst_sqrt = max(worst_sqrt, max(ratios) / math.sqrt(r))
        V_0 = math.sqrt(float(no_loss_speed_squared(scenario, point_box(scenario))))
        bound = 2 + max(0.0, math.log(v[0] / V_0)) / math.log(1 / r)
        count_violations += len(v) > bound
    total = time.perf_counter() - start
    one = Scenario(Impedance(1.0, 5.0, 0.0, 20.0), Environment(1.0e6, 200.0, 0.0, "unilateral"),
                   (MassSwitching(1.0, 4.0),), 2.0, -0.001, 3.0)
    per_run = timed(lambda: simulate(one), 5)
    figures = {"runs": runs, "impacts": impacts, "worst_ratio_over_r_undamped": worst["undamped"],
               "worst_ratio_over_r_damped": worst["damped"], "worst_ratio_over_sqrt_r": worst_sqrt,
               "impact_count_bound_violations": count_violations, "seconds_all_runs": total,
               "one_run": per_run}
    doc = [("runs (masses x ff x damping x contact x v_1), impacts", f"{runs}, {impacts}"),
           ("worst v_(n+1)/v_n over r = m_min/m_max, B_d = B_e = 0 (sharp: approaches 1)", f"{worst['undamped']:.6f}"),
           ("worst v_(n+1)/v_n over r, damped", f"{worst['damped']:.6f}"),
           ("worst v_(n+1)/v_n over sqrt(m_min/m_max) (the flight's factor alone)", f"{worst_sqrt:.6f}"),
           ("runs with more impacts than 2 + max(0, ln(v_1/V_0))/ln(1/r)", str(count_violations)),
           ("one multi-impact run (simulate, m 1..4 kg, unilateral, v_1 = 3 m/s)", seconds(per_run))]
    write_results("bench_contact_loss", figures, doc)
    assert worst["undamped"] <= 1.0 and worst["damped"] <= 1.0 and count_violations == 0


if __name__ == "__main__":
    main()

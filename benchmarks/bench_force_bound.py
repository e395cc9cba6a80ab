"""The certified force bound: how tight it is, and what it costs.

Writes ``benchmarks/results/bench_force_bound.json`` (and prints it). For the paper's set (K_e = 1e5 N/m,
B_e = 10 N s/m), its robust box (K_e in [1e4, 1e6], B_e in [5, 50]) and the feedforward band of Fig. 9a,
impacts at the surface with a velocity in [0, 0.3] m/s, 40 sectors:

* the certified ``force_bound`` against the largest force peak the exact engine finds over a 9 x 9 x 31
  grid of the box and the velocities (:func:`analysis.force_study.force_tightness`): their ratio;
* for the piecewise-quadratic kind, the same with ``objective="force"`` (the function of the smallest
  bound at a fraction of the largest rate), with both rates;
* the time of ``certify`` with and without the bound (the baseline: the same certificate with no initial
  set, measured in the same run), and of the bound's exact rebuild alone (what ``verify`` adds).

    python benchmarks/bench_force_bound.py
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis.force_study import force_tightness  # noqa: E402
from hybrid import load_scenario_box  # noqa: E402
from proofs import certify  # noqa: E402
from proofs.certificates.checkers.force_bound import InitialSet, rebuild  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from timing import ratio, seconds, timed, times, write_results  # noqa: E402

CASES = [("paper's set", "examples/paper_mass.toml", 0.9), ("robust box", "examples/paper_mass_robust.toml", 0.5),
         ("Fig. 9a band", "examples/fig09a_ffmax1000.toml", None)]
V0 = 0.3


def main() -> None:
    figures, doc = {}, []
    for label, path, fraction in CASES:
        scenario, box = load_scenario_box(path)
        first = force_tightness(scenario, box, V0)
        entry = {"rate_objective": first.to_dict()}
        doc.append((f"{label}: certified force bound / largest simulated peak ({first.rows} runs)",
                    f"{first.bound:.1f} N / {first.peak:.1f} N = {first.ratio:.3f} (rate {first.rate:.4g} 1/s)"))
        if fraction is not None:
            cert = certify(scenario, box, impact_velocity=V0, objective="force", rate_fraction=fraction)
            second = force_tightness(scenario, box, V0, document=cert.document)
            entry["force_objective"] = {**second.to_dict(), "rate_fraction": fraction}
            doc.append((f"{label}, objective force at {fraction:g} of the rate",
                        f"{second.bound:.1f} N / {second.peak:.1f} N = {second.ratio:.3f} "
                        f"(rate {second.rate:.4g} 1/s)"))
        away = dataclasses.replace(scenario, initial_position=scenario.environment.surface - 0.01)
        without = timed(lambda: certify(away, box), 3)  # noqa: B023 - no initial set in contact: no bound
        with_bound = timed(lambda: certify(scenario, box, impact_velocity=V0), 3)  # noqa: B023
        initial = InitialSet.impact_at(V0, scenario.environment.surface)
        rebuilt = timed(lambda: rebuild(first.document, scenario, box, initial), 5)  # noqa: B023
        entry["times"] = {"certify_without_bound": without, "certify_with_bound": with_bound, "rebuild": rebuilt}
        doc.append((f"{label}: certify with the bound", seconds(with_bound)))
        doc.append((f"{label}: certify without it (no initial set in contact: the baseline)", seconds(without)))
        doc.append((f"{label}: with / without", times(ratio(with_bound, without))))
        doc.append((f"{label}: the bound's exact rebuild (verify)", seconds(rebuilt)))
        figures[label] = entry
    write_results("bench_force_bound", figures, doc)


if __name__ == "__main__":
    main()

"""The certified force bound of the sampled certificate (P16 section 1,
:mod:`proofs.certificates.checkers.sampled_force`).

The paper's set (law (39), M_d in [10, 20] kg, B_d = 10 N s/m, ff = 1000 N, K_e = 1e5 N/m, B_e = 10 N s/m),
a robot of 20 kg sampled at 1 kHz and at 10 kHz, impacts at the surface with 0 to 0.3 m/s
(``certify(..., impact_velocity=0.3)``): the bound against the largest force the exact simulation of the
sampled loop finds (:func:`hybrid.simulate_sampled`, its samples and its exact peaks between them) over
61 impact velocities in [0, 0.3] m/s, and the time of ``verify`` with the bound against the time of
``verify`` of the same document without it (the kind's own checks, the baseline, measured in the same run).

Usage: ``python benchmarks/bench_sampled_force_bound.py``; prints one JSON object and writes it to
``benchmarks/results/bench_sampled_force_bound.json``.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from timing import ratio, seconds, timed, times, write_results  # noqa: E402

from hybrid import Environment, Impedance, MassSwitching, Sampling, Scenario, simulate_sampled  # noqa: E402
from proofs import certify, verify_certificate  # noqa: E402


def _scenario(rate: float) -> Scenario:
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    0.3, sampling=Sampling(rate, 20.0))


def _largest(scenario: Scenario, velocities: np.ndarray) -> float:
    worst = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for v0 in velocities:
            run = simulate_sampled(dataclasses.replace(scenario, initial_velocity=float(v0)))
            worst = max([worst, float(run.forces.max())] + [p.force for p in run.peaks])
    return worst


def main() -> None:
    figures, rows = {}, []
    for rate in (1000.0, 10000.0):
        scenario = _scenario(rate)
        doc = json.loads(json.dumps(certify(scenario, impact_velocity=0.3).document))
        bare = dict(doc, force_bound=None, force_bound_proof=None, kind=doc["kind"])
        from proofs.certificates.checkers import force_bound as fb

        with_bound = timed(lambda d=doc: verify_certificate(d), 3)
        kinds = fb.FORCE_KINDS
        fb.FORCE_KINDS = tuple(k for k in kinds if k != doc["kind"])  # the baseline: the kind's own checks
        try:
            without = timed(lambda d=bare: verify_certificate(d), 3)
        finally:
            fb.FORCE_KINDS = kinds
        worst = _largest(scenario, np.linspace(0.0, 0.3, 61))
        key = f"{rate:g} Hz"
        figures[key] = {"force_bound": doc["force_bound"], "largest_simulated": worst,
                        "tightness": doc["force_bound"] / worst, "verify": with_bound,
                        "verify_without_bound": without, "verify_ratio": ratio(with_bound, without)}
        head = f"paper's set, 20 kg robot, {key}, impacts 0-0.3 m/s"
        rows += [(f"{head}: certified force bound / largest simulated force",
                  f"{doc['force_bound']:.6g} N / {worst:.6g} N = {doc['force_bound'] / worst:.3g}"),
                 (f"{head}: verify with the force bound", seconds(with_bound)),
                 (f"{head}: verify without it (the kind's own checks)", seconds(without)),
                 (f"{head}: with / without", times(ratio(with_bound, without)))]
    write_results("bench_sampled_force_bound", figures, rows)


if __name__ == "__main__":
    main()

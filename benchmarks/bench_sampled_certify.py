"""Time of the sampled-data certificate (P9 section 1) on the paper's mass case.

Prints one JSON object: for the paper's set (law (39), M_d in [10, 20] kg, K_e = 1e5 N/m) with a
robot mass of 20 kg and 50 kg, the wall time of ``certify`` (LMI bisection on the rate with the
exact re-check of the best candidate, the simulated decay rate), of ``verify_certificate`` (the exact
checker on the JSON document) and of ``find_min_sample_rate``; as a baseline measured in the same
run, the time of :func:`hybrid.sampled_stability` (the modes' eigenvalues), and the ratios.

The rates: the sector certificate's ``rate`` against the simulated decay (``exact_rate``), the
ideal (continuous) loop's certificate (``ideal_alpha``, same sectors) and the earlier 4-piece
form's rate (``four_piece_rate``, :func:`proofs.certificates.issuers.sampled.four_piece_rate`, bisection of
its LMI, not re-checked), computed in the same run. The lowest sample rates of the 4-piece form
(its LMI feasible, bisection to 5 %) were 843 Hz for 20 kg and 1794 Hz for 50 kg; the sector form's
``find_sample_rate`` below replaces them.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from timing import summary  # noqa: E402

from hybrid import Sampling, load_scenario, sampled_stability  # noqa: E402
from proofs import find_min_sample_rate, verify_certificate  # noqa: E402
from proofs.certificates.issuers.certify import certify  # noqa: E402
from proofs.certificates.issuers.sampled import build_sampled_problem, four_piece_rate  # noqa: E402

RANGES: list[dict] = []
"""Every timing's median, range and number of runs, in the order measured."""


def _timed(fn, *args, repeat: int = 1):  # noqa: ANN001, ANN202
    """``(result, the median time of repeat runs)``; the runs' range goes to ``RANGES``."""
    runs, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*args)
        runs.append(time.perf_counter() - t0)
    RANGES.append({"function": getattr(fn, "__name__", "?"), **summary(runs)})
    return out, summary(runs)["median"]


def main() -> None:
    warnings.simplefilter("ignore")
    base = load_scenario(ROOT / "examples" / "paper_mass.toml")
    certify(dataclasses.replace(base, sampling=Sampling(1.0e4, 20.0)))  # warm-up: imports, solver loading
    rows = []
    for robot_mass, rate in ((20.0, 1.0e4), (20.0, 1.0e3), (20.0, 1.0e5), (50.0, 1.0e3), (50.0, 1.0e4),
                             (50.0, 1.0e2), (20.0, 1.0e7)):
        sc = dataclasses.replace(base, sampling=Sampling(rate, robot_mass))
        _, t_eig = _timed(sampled_stability, sc, repeat=5)
        cert, t_cert = _timed(certify, sc)
        doc = json.loads(json.dumps(cert.document))
        problem = build_sampled_problem(sc)
        old = four_piece_rate(problem)
        old = None if old is None else old * problem.w
        ideal = certify(dataclasses.replace(sc, sampling=None)).document.get("alpha")
        row = {"robot_mass": robot_mass, "sample_rate": rate, "status": cert.status, "rate": doc.get("rate"),
               "exact_rate": doc.get("exact_rate"), "ideal_alpha": ideal, "four_piece_rate": old,
               "rate_over_exact": (doc["rate"] / doc["exact_rate"]) if doc.get("rate") and doc.get("exact_rate")
               else None,
               "rate_over_ideal": (doc["rate"] / ideal) if doc.get("rate") and ideal else None,
               "rate_over_four_piece": (doc["rate"] / old) if doc.get("rate") and old else None,
               "solves": doc.get("solves"), "lmi_s": doc.get("seconds"), "transitions": len(doc["transitions"] or [])
               if doc.get("transitions") else None,
               "certify_s": t_cert, "eigenvalue_check_s": t_eig, "certify_over_eigenvalues": t_cert / t_eig}
        if cert.certified:
            check, t_ver = _timed(verify_certificate, doc, repeat=3)
            row.update(verify_s=t_ver, verified=check.ok, verify_over_eigenvalues=t_ver / t_eig)
        rows.append(row)
    searches = []
    for robot_mass in (20.0, 50.0):
        sc = dataclasses.replace(base, sampling=Sampling(1.0e3, robot_mass))
        search, t_find = _timed(find_min_sample_rate, sc)
        _, t_eig = _timed(sampled_stability, sc, repeat=5)
        searches.append({"robot_mass": robot_mass, "certified_sample_rate": search.certified_rate,
                         "bracket": search.bracket, "rates_tried": len(search.tried), "seconds": t_find,
                         "eigenvalue_check_s": t_eig, "ratio": t_find / t_eig})
    print(json.dumps({"certify": rows, "find_sample_rate": searches, "timings_median_and_range": RANGES}, indent=1))


if __name__ == "__main__":
    main()

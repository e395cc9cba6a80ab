"""How fast a stored certificate is re-checked, against the search that produced it.

Writes ``benchmarks/results/bench_verify.json`` (and prints it): for 8, 16 and 32 sectors, the
median time (with its range) of the model-bound exact checker (``proofs.verify_certificate``, in
process), of ``impswitch verify CERT.json SCENARIO`` as a CI
job runs it (a fresh process: interpreter start, imports, reading, checking), and of
``proofs.certify`` in process (the baseline: LMI search, exact check, exact rate), measured in the
same run, with the ratios. Target: ``impswitch verify`` under 1 s at 32 sectors.

With ``--forgeries``: the time to decide (parse, bound and check, in process; median of 3) 128-sector
documents, honest and forged (issue 20, section 4): the honest piecewise-quadratic and sampled
certificates, the honest one with P and its multipliers scaled by 1e160 (still valid), its rays as
4,000-digit JSON integers, the sampled one with every possible transition listed (8,192) with
150-digit integer multipliers, its rays bunched within 1e-42 rad around an eigen-direction of an
overdamped one-sample map (300 Hz, B_e = 1e4: 2,209 transitions, over the budget), one with every
rational of its sectors at the bit bound, one with its
rays and multipliers as JSON integers at the bound, a 20 MiB ``generator`` and 10 million zeros
in it. Target: each decided in at most 2 s.

    python benchmarks/bench_verify.py
    python benchmarks/bench_verify.py --forgeries
"""

from __future__ import annotations

import copy
import json
import statistics
import subprocess
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hybrid import load_scenario_box  # noqa: E402
from proofs import certify, verify_certificate  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from timing import seconds, summary, write_results  # noqa: E402

sys.path.insert(0, str(ROOT / "tests"))
from forgeries import rational_text as _q  # noqa: E402
from forgeries import scaled_certificate  # noqa: E402

RANGES: list[dict] = []
"""Every timing's median, range and number of runs, in the order measured."""


def _median(fn, repeat: int) -> float:
    """The median of ``repeat`` runs; its range goes to ``RANGES``."""
    runs = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - start)
    RANGES.append(summary(runs))
    return statistics.median(runs)


def main() -> None:
    scenario, box = load_scenario_box(ROOT / "examples" / "paper_mass.toml")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for sectors in (8, 16, 32):
            cert_time = _median(lambda s=sectors: certify(scenario, box, sectors=s), 3)
            doc = certify(scenario, box, sectors=sectors).document
            path = Path(tmp) / f"cert{sectors}.json"
            path.write_text(json.dumps(doc))
            check = verify_certificate(doc, scenario, box)
            assert check.ok, check.failures
            in_process = _median(lambda d=doc: verify_certificate(d, scenario, box), 20)
            cmd = [sys.executable, "-m", "analysis.cli", "verify", str(path), "example:paper_mass"]

            def cli(c=cmd) -> None:
                proc = subprocess.run(c, capture_output=True, cwd=ROOT)
                assert proc.returncode == 0, proc.stderr

            cli_time = _median(cli, 7)
            rows.append({"sectors": sectors, "conditions": check.checked, "verify_in_process_s": in_process,
                         "median_and_range_certify_verify_cli": RANGES[-3:],
                         "impswitch_verify_s": cli_time, "impswitch_certify_s": cert_time,
                         "certify_over_verify_process": cert_time / cli_time,
                         "certify_over_verify_in_process": cert_time / in_process,
                         "target_verify_under_1s": cli_time < 1.0})
    doc = []
    for row in rows:
        cert, in_process, cli = row["median_and_range_certify_verify_cli"]
        n = row["sectors"]
        doc += [(f"{n} sectors: `verify_certificate` in process", seconds(in_process)),
                (f"{n} sectors: `impswitch verify CERT.json SCENARIO`, a fresh process"
                 + (" (target < 1 s)" if n == 32 else ""), seconds(cli)),
                (f"{n} sectors: `proofs.certify` in process (the baseline)", seconds(cert))]
    write_results("bench_verify", {"rows": rows}, doc)


def _decide(text: str) -> str:
    from proofs.certificates.checkers.checking import CertificateFormatError, parse_document

    try:
        check = verify_certificate(parse_document(text))
    except CertificateFormatError as err:
        return f"bad input: {str(err)[:90]}"
    return "verified" if check.ok else f"rejected: {check.failures[0][:90]}"


def _integer_rays(doc: dict, digits: int) -> dict:
    doc = copy.deepcopy(doc)
    scale = 10 ** (digits - 1)
    lyap = doc["lyapunov"]
    for s in lyap["sectors"]:
        s["rays"] = [[int(Fraction(x) * scale) for x in r] for r in s["rays"]]
    for item in lyap["boundaries"] + lyap["continuity"]:
        item["ray"] = [int(Fraction(x) * scale) for x in item["ray"]]
    return doc


def _all_transitions(doc: dict, digits: int) -> dict:
    from proofs.certificates.checkers.exact_sampled import sector_mode

    n = doc["sectors"]
    half = n // 2
    big = [int("7" * digits), int("3" * digits)]
    trans = [{"from": a, "to": b, "t": big} for a in range(n)
             for b in range(sector_mode(n, a % half) * half, (sector_mode(n, a % half) + 1) * half)]
    return {**doc, "transitions": trans}


def _max_bits(doc: dict, bits: int) -> dict:
    doc = copy.deepcopy(doc)
    q = (1 << bits) - 1
    for s in doc["lyapunov"]["sectors"]:
        s["P"] = [[_q(Fraction(round(Fraction(x) * q), q)) for x in row] for row in s["P"]]
        s["mu"] = _q(Fraction(round(Fraction(s["mu"]) * q), q))
        s["lambda"] = [_q(Fraction(round(Fraction(x) * q), q)) for x in s["lambda"]]
    return doc


def _max_integers(doc: dict, bits: int) -> dict:
    """Rays, mu and lambda as JSON integers of ``bits`` bits (not counted by MAX_COST, which counts
    strings): the checker reaches the conditions."""
    import random

    rnd = random.Random(2)
    doc = copy.deepcopy(doc)
    memo: dict = {}

    def ray(r: list) -> list:
        key = tuple(r)
        if key not in memo:
            memo[key] = [int(Fraction(x) * 2 ** (bits - 100)) + (rnd.randrange(1, 2**900) if Fraction(x) else 0)
                         for x in r]
        return memo[key]

    lyap = doc["lyapunov"]
    for s in lyap["sectors"]:
        s["rays"] = [ray(r) for r in s["rays"]]
        s["mu"] = rnd.randrange(2 ** (bits - 1), 2**bits)
        s["lambda"] = [rnd.randrange(2 ** (bits - 1), 2**bits) for _ in s["lambda"]]
    for item in lyap["boundaries"] + lyap["continuity"]:
        item["ray"] = ray(item["ray"])
    return doc


def bunched_rays(scenario, n: int, digits: int = 42) -> list[tuple[Fraction, Fraction]]:
    """The ``n/2`` upper rays of a forged sector layout: in each open quadrant whose law mode has a
    one-sample map of the measured plane with a real eigen-direction there, the quadrant's rays
    bunched within ``10^-digits`` rad around it (the enclosure cannot tell them apart, so every
    bunched sector may reach every other: issue 20's 3.5 s document at 128 sectors)."""
    import math

    import mpmath

    from proofs.certificates.checkers import exact_sampled as es

    As, _, _, Cs = es.enclosed_maps(scenario)
    Hs = es.h_rows(As, Cs)
    q = n // 4
    with mpmath.workdps(120):
        centre: dict[int, Any] = {}
        for p in (0, 1):
            for s in (0, 1):
                C = Hs[p][0]
                adjugate = es._exact([[C[1][1], -C[0][1]], [-C[1][0], C[0][0]]])
                F = es.interval_matmul(es.interval_matmul(Hs[s], As[p]), adjugate)[0]
                _, V = mpmath.eig(mpmath.matrix([[mpmath.mpf(x.numerator) / x.denominator for x in r] for r in F]))
                for i in range(2):
                    if max(abs(mpmath.im(V[0, i])), abs(mpmath.im(V[1, i]))) > 1e-50:
                        continue
                    a = mpmath.atan2(mpmath.re(V[1, i]), mpmath.re(V[0, i]))
                    a = a + mpmath.pi if a < 0 else a
                    quad = 0 if a < mpmath.pi / 2 else 1
                    if quad == s and min(a, abs(a - mpmath.pi / 2), mpmath.pi - a) > 1e-6:
                        centre.setdefault(quad, a)
        eps = mpmath.mpf(10) ** -digits

        def quadrant(k: int) -> list[tuple[Fraction, Fraction]]:
            sign = 1 if k == 0 else -1
            if k not in centre:
                return [(Fraction(sign), Fraction(sign * math.tan(math.pi * j / (n // 2))).limit_denominator(10**9))
                        for j in range(k * q + 1, k * q + q)]
            return [(Fraction(sign), sign * Fraction(mpmath.nstr(mpmath.tan(centre[k] + (j - (q - 1) // 2) * eps), 70)))
                    for j in range(q - 1)]

        return [(Fraction(1), Fraction(0)), *quadrant(0), (Fraction(0), Fraction(1)), *quadrant(1)]


def _bunched(doc: dict, rate: float, damping: float) -> dict:
    """The sampled document moved to an overdamped loop (``rate`` Hz, ``damping`` N s/m) with
    :func:`bunched_rays` and every transition they make listed (identity P, unit multipliers)."""
    from hybrid import Environment, Impedance, MassSwitching, Sampling, Scenario
    from proofs.certificates.checkers import exact_sampled as es

    n = doc["sectors"]
    loop = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, damping, 0.0),
                    (MassSwitching(10.0, 20.0),), 1.0, sampling=Sampling(rate, 20.0))
    half = bunched_rays(loop, n)
    rays = half + [(-a, -b) for a, b in half]
    As, _, _, Cs = es.enclosed_maps(loop)
    budget, es.MAX_TRANSITIONS_PER_SECTOR = es.MAX_TRANSITIONS_PER_SECTOR, n  # the forger lists them all
    try:
        need = es.required_transitions(n, rays, As, es.h_rows(As, Cs))
    finally:
        es.MAX_TRANSITIONS_PER_SECTOR = budget
    doc = copy.deepcopy(doc)
    doc["scenario"]["simulation"]["sample_rate"] = doc["sample_rate"] = rate
    doc["scenario"]["environment"]["damping"] = damping
    doc["environment_box"]["damping"] = [damping, damping]
    doc["rays"] = [[_q(a), _q(b)] for a, b in half]
    for piece in doc["pieces"]:
        piece["P"], piece["t"] = [[1, 0], [0, 1]], 1
    doc["P_float"] = [[[1.0, 0.0], [0.0, 1.0]]] * n
    doc["transitions"] = [{"from": a, "to": b, "t": [1, 1]} for a, b in sorted(need)]
    return doc


def forgeries() -> None:
    from hybrid import Environment, Impedance, MassSwitching, Sampling, Scenario
    from proofs.certificates.checkers.checking import MAX_BITS

    scenario, box = load_scenario_box(ROOT / "examples" / "paper_mass.toml")
    pwq = json.loads(json.dumps(certify(scenario, box, sectors=128).document))
    loop = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    1.0, sampling=Sampling(1.0e4, 20.0))
    sampled = json.loads(json.dumps(certify(loop, sectors=128).document))
    docs = {"honest piecewise-quadratic, 128 sectors": pwq,
            "honest sampled, 128 sectors": sampled,
            "P and multipliers scaled by 1e160 (valid)": scaled_certificate(pwq, 10**160),
            "rays as 4,000-digit JSON integers": _integer_rays(pwq, 4000),
            "8,192 transitions of 150-digit integers": _all_transitions(sampled, 150),
            "rays bunched around an eigen-direction (300 Hz, B_e = 1e4)": _bunched(sampled, 300.0, 1.0e4),
            f"every sector rational at {MAX_BITS} bits": _max_bits(pwq, MAX_BITS - 1),
            f"rays and multipliers as {MAX_BITS - 1}-bit JSON integers": _max_integers(pwq, MAX_BITS - 1),
            "a 20 MiB generator": {**pwq, "generator": "x" * (20 << 20)}}
    texts = {name: json.dumps(doc) for name, doc in docs.items()}
    zeros = ",".join(["0"] * 10_000_000)
    texts["10 million zeros in a record field"] = json.dumps({**pwq, "generator": "ZEROS"}).replace('"ZEROS"',
                                                                                                 f"[{zeros}]")
    rows = []
    for name, text in texts.items():
        outcome = _decide(text)
        rows.append({"document": name, "MiB": round(len(text) / 2**20, 3),
                     "decide_s": _median(lambda t=text: _decide(t), 3), "outcome": outcome})
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    forgeries() if "--forgeries" in sys.argv[1:] else main()

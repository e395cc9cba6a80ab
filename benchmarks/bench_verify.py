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
150-digit integer multipliers, one with every rational of its sectors at the bit bound, one with its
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

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hybrid import load_scenario_box  # noqa: E402
from proofs import certify, verify_certificate  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from timing import seconds, summary, write_results  # noqa: E402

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
    from proofs.checking import CertificateFormatError, parse_document

    try:
        check = verify_certificate(parse_document(text))
    except CertificateFormatError as err:
        return f"bad input: {str(err)[:90]}"
    return "verified" if check.ok else f"rejected: {check.failures[0][:90]}"


def _scaled(doc: dict, factor: int) -> dict:
    doc = copy.deepcopy(doc)
    for s in doc["lyapunov"]["sectors"]:
        s["P"] = [[_q(Fraction(x) * factor) for x in row] for row in s["P"]]
        s["P_float"] = [[float(Fraction(x)) for x in row] for row in s["P"]]
        s["mu"] = _q(Fraction(s["mu"]) * factor)
        s["lambda"] = [_q(Fraction(x) * factor) for x in s["lambda"]]
    doc["margins"] = {k: v * float(factor) for k, v in doc["margins"].items()}
    return doc


def _q(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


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
    from proofs.exact_sampled import sector_mode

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


def forgeries() -> None:
    from hybrid import Environment, Impedance, MassSwitching, Sampling, Scenario
    from proofs.checking import MAX_BITS

    scenario, box = load_scenario_box(ROOT / "examples" / "paper_mass.toml")
    pwq = json.loads(json.dumps(certify(scenario, box, sectors=128).document))
    loop = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    1.0, sampling=Sampling(1.0e4, 20.0))
    sampled = json.loads(json.dumps(certify(loop, sectors=128).document))
    docs = {"honest piecewise-quadratic, 128 sectors": pwq,
            "honest sampled, 128 sectors": sampled,
            "P and multipliers scaled by 1e160 (valid)": _scaled(pwq, 10**160),
            "rays as 4,000-digit JSON integers": _integer_rays(pwq, 4000),
            "8,192 transitions of 150-digit integers": _all_transitions(sampled, 150),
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

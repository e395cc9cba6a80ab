"""How fast a stored certificate is re-checked, against the search that produced it.

Writes ``benchmarks/results/bench_verify.json`` (and prints it): for 8, 16 and 32 sectors, the
median time (with its range) of the model-bound exact checker (``proofs.verify_certificate``, in
process), of ``impswitch verify CERT.json SCENARIO`` as a CI
job runs it (a fresh process: interpreter start, imports, reading, checking), and of
``proofs.certify`` in process (the baseline: LMI search, exact check, exact rate), measured in the
same run, with the ratios. Target: ``impswitch verify`` under 1 s at 32 sectors.

    python benchmarks/bench_verify.py
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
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


if __name__ == "__main__":
    main()

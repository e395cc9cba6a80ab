"""How fast the command line answers: start-up and the light commands, in fresh processes.

Writes ``benchmarks/results/bench_cli.json`` (and prints it): the median wall time, with its range,
of ``impswitch --help``, ``--version``, ``examples``,
``sliding example:paper_mass`` and ``verify CERT.json`` (a certificate issued once, before the
timing), each against the bare interpreter start (``python -c pass``) measured in the same run, and
whether the targets of P10 hold (on 2 cores: ``--help`` < 0.5 s, ``sliding`` < 1.0 s, ``verify``
< 1.0 s). Each command imports what it needs when it runs (``analysis.cli``).

    python benchmarks/bench_cli.py [--repeat N]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import seconds, timed, write_results  # noqa: E402

TARGETS = {"--help": 0.5, "sliding": 1.0, "verify": 1.0}


def _median(argv: list[str], repeat: int) -> dict[str, float]:
    """The median of ``repeat`` fresh processes with its range."""
    return timed(lambda: subprocess.run(argv, capture_output=True, check=False), repeat, warmup=0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    repeat = parser.parse_args().repeat
    cli = [sys.executable, "-m", "analysis.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        cert = Path(tmp) / "cert.json"
        subprocess.run([*cli, "certify", "example:paper_mass", "--json", str(cert)], capture_output=True, check=True)
        commands = {"--help": ["--help"], "--version": ["--version"], "examples": ["examples"],
                    "sliding": ["sliding", "example:paper_mass"], "verify": ["verify", str(cert)]}
        baseline = _median([sys.executable, "-c", "pass"], repeat)
        rows = {name: _median([*cli, *args], repeat) for name, args in commands.items()}
    figures = {
        "repeat": repeat, "python_start_s": baseline,
        "commands": {name: {"seconds": s, "ratio_to_python_start": s["median"] / baseline["median"],
                            "target_s": TARGETS.get(name),
                            "meets_target": s["median"] < TARGETS[name] if name in TARGETS else None}
                     for name, s in rows.items()},
    }
    doc = [("`python -c pass` (the interpreter's start)", seconds(baseline))]
    for name, s in rows.items():
        label = "`impswitch verify CERT.json`" if name == "verify" else f"`impswitch {' '.join(commands[name])}`"
        doc.append((label + (f" (target < {TARGETS[name]} s)" if name in TARGETS else ""), seconds(s)))
    write_results("bench_cli", figures, doc)


if __name__ == "__main__":
    main()

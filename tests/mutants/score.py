"""The mutation score of a mutmut run, per module (docs/reliability.md, "Mutation testing").

Run from the repository root after ``mutmut run`` (it reads mutmut's results in ``mutants/``)::

    python tests/mutants/score.py              # the table
    python tests/mutants/score.py --survivors  # and the name of every surviving mutant
    mutmut run $(python tests/mutants/score.py --sample 7)  # every 7th mutant of each module, by name

``--sample K`` prints the names of a reproducible sample (every ``K``-th mutant of each module in
sorted order, starting at the first) instead of the table; ``--only-sample K`` scores that sample.

``killed`` counts mutmut's "killed" (a test failed) and "caught by type check"; ``timeout`` is a
mutant whose tests ran past mutmut's limit (an infinite loop: counted as killed in the score, as
mutmut does); ``no tests`` is a mutant in a function that no selected test calls; ``not run`` one
the run did not reach.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

STATUS = {1: "killed", 3: "killed", 37: "killed", 0: "survived", 5: "no tests", 33: "no tests", 34: "skipped",
          36: "timeout", -24: "timeout", 24: "timeout", 152: "timeout", 255: "timeout", None: "not run"}
COLUMNS = ("killed", "timeout", "survived", "no tests", "not run", "other")


def results(mutants_dir: Path) -> dict[str, dict[str, str]]:
    """``{module: {mutant name: status}}`` from mutmut's ``*.meta`` files."""
    out: dict[str, dict[str, str]] = {}
    for meta in sorted(mutants_dir.rglob("*.py.meta")):
        module = meta.relative_to(mutants_dir).as_posix().removesuffix(".meta")
        codes = json.loads(meta.read_text(encoding="utf-8")).get("exit_code_by_key", {})
        out[module] = {name: STATUS.get(code, "other") for name, code in sorted(codes.items())}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mutants-dir", type=Path, default=Path("mutants"))
    parser.add_argument("--survivors", action="store_true", help="list the surviving mutants")
    parser.add_argument("--sample", type=int, metavar="K", help="print the names of every K-th mutant")
    parser.add_argument("--only-sample", type=int, metavar="K", help="score the sample of every K-th mutant")
    args = parser.parse_args()
    table = results(args.mutants_dir)
    if not table:
        raise SystemExit(f"no mutmut results under {args.mutants_dir}/: run 'mutmut run' first")
    k = args.sample or args.only_sample
    if k:
        table = {module: {name: statuses[name] for name in sorted(statuses)[::k]} for module, statuses in table.items()}
    if args.sample:
        print("\n".join(name for statuses in table.values() for name in statuses))
        return
    print("| module | mutants | " + " | ".join(COLUMNS) + " | score (killed + timeout) / run |")
    print("| --- " * (len(COLUMNS) + 3) + "|")
    total: Counter[str] = Counter()
    for module, statuses in table.items():
        counts = Counter(s if s in COLUMNS else "other" for s in statuses.values())
        total.update(counts)
        _row(module, len(statuses), counts)
    _row("all", sum(len(s) for s in table.values()), total)
    if args.survivors:
        for statuses in table.values():
            for name, status in statuses.items():
                if status == "survived":
                    print(name)


def _row(name: str, n: int, counts: Counter[str]) -> None:
    run = n - counts["not run"]
    score = f"{(counts['killed'] + counts['timeout']) / run:.1%}" if run else "-"
    print(f"| {name} | {n} | " + " | ".join(str(counts[c]) for c in COLUMNS) + f" | {score} |")


if __name__ == "__main__":
    main()

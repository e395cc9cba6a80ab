"""The committed list of killed mutants (``tests/mutants/killed.json``) stays killed.

Each entry is a textual patch of one checker module (its original text, present exactly once in the
source, and the mutated text) with the tests that guard it. For every entry this applies the patch
to a copy of ``proofs/`` in a temporary directory, runs the guarding tests with that copy first on
``PYTHONPATH`` (in a subprocess, from the temporary directory, so the repository's own ``proofs``
is not on the path) and requires them to *fail* (pytest exit code 1: a test failed, not an
import or collection error). It also requires the original text to be present in the real source,
so that an edit of the checker cannot turn the list stale silently: update the entry with it.

This needs no mutation tool; ``docs/reliability.md`` ("Mutation testing") describes the mutmut
run that found the mutants and the list of the survivors.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MUTANTS = json.loads((ROOT / "tests" / "mutants" / "killed.json").read_text(encoding="utf-8"))["mutants"]
IDS = [m["id"] for m in MUTANTS]


def test_the_mutant_list_is_well_formed() -> None:
    assert len(set(IDS)) == len(IDS)
    for m in MUTANTS:
        assert set(m) == {"id", "file", "original", "mutated", "tests", "breaks"}, m["id"]
        assert m["file"].startswith("proofs/") and m["original"] != m["mutated"] and m["tests"], m["id"]
        for node in m["tests"]:
            assert (ROOT / node.split("::")[0]).is_file(), (m["id"], node)


@pytest.mark.parametrize("mutant", MUTANTS, ids=IDS)
def test_the_original_text_of_each_mutant_is_in_the_source(mutant: dict) -> None:
    text = (ROOT / mutant["file"]).read_text(encoding="utf-8")
    assert text.count(mutant["original"]) == 1, (
        f"{mutant['id']}: the original text is no longer (or not once) in {mutant['file']}: update "
        "tests/mutants/killed.json")


@pytest.mark.slow
@pytest.mark.parametrize("mutant", MUTANTS, ids=IDS)
def test_each_listed_mutant_is_killed_by_its_guarding_tests(mutant: dict, tmp_path: Path) -> None:
    copy = tmp_path / "proofs"
    shutil.copytree(ROOT / "proofs", copy, ignore=shutil.ignore_patterns("__pycache__"))
    target = tmp_path / mutant["file"]
    text = target.read_text(encoding="utf-8")
    assert text.count(mutant["original"]) == 1, mutant["id"]
    target.write_text(text.replace(mutant["original"], mutant["mutated"]), encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), *filter(None, [os.environ.get("PYTHONPATH")])]),
           "PYTHONDONTWRITEBYTECODE": "1"}
    # a probe first: the subprocess must import the mutated copy, not the repository's proofs
    probe = subprocess.run([sys.executable, "-c", "import proofs; print(proofs.__file__)"], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=120)
    assert Path(probe.stdout.strip()).resolve() == (copy / "__init__.py").resolve(), probe.stdout + probe.stderr
    proc = subprocess.run([sys.executable, "-m", "pytest", *(str(ROOT / node) for node in mutant["tests"]),
                           "-x", "-q", "-n", "0", "-p", "no:cacheprovider"],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 1 and " failed" in proc.stdout, (
        f"{mutant['id']} ({mutant['breaks']}) survived its guarding tests (exit {proc.returncode}):\n"
        f"{proc.stdout[-3000:]}\n{proc.stderr[-2000:]}")


def test_the_reliability_page_states_the_number_of_mutants() -> None:
    """docs/reliability.md says how many mutants the kill run applies: the committed list's length."""
    import re

    page = (ROOT / "docs" / "reliability.md").read_text(encoding="utf-8")
    stated = [int(n) for n in re.findall(r"\((\d+) mutants,", page)]
    assert stated == [len(MUTANTS)], stated

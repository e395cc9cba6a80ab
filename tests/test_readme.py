"""The README's own snippets: its Python runs as printed, and what its commands write is ignored by git."""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_the_first_look_runs_as_printed() -> None:
    """Every Python block of the README runs in a fresh namespace: each name it uses is defined in it
    (``traj.sample(ts)`` with ``ts`` defined), and the sample has a value per time."""
    blocks = re.findall(r"^```python\n(.*?)^```", README, flags=re.S | re.M)
    assert blocks
    for code in blocks:
        namespace: dict = {}
        exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - the README's own code
    sample = namespace["traj"].sample(namespace["ts"])
    assert len(sample["force"]) == len(namespace["ts"])


def test_the_output_of_the_readme_command_is_ignored_by_git() -> None:
    """The directory the README's ``reproduce --out DIR`` writes in the checkout is in .gitignore."""
    command = next(line for line in README.splitlines() if "impswitch reproduce --out" in line)
    words = shlex.split(command)
    out = words[words.index("--out") + 1]
    if shutil.which("git") is None:
        pytest.skip("git is not available")
    inside = subprocess.run(["git", "rev-parse", "--is-inside-work-tree"], cwd=ROOT, capture_output=True, text=True)
    if inside.returncode != 0:
        pytest.skip("not a git checkout")
    for name in ("report.html", "report.md", "derivations/errata.json"):
        proc = subprocess.run(["git", "check-ignore", "-q", "--no-index", f"{out}/{name}"], cwd=ROOT)
        assert proc.returncode == 0, f"{out}/{name} is not ignored by .gitignore"

"""Imports point one way (analysis -> proofs -> hybrid); hybrid needs only numpy and scipy."""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ALLOWED = {
    "hybrid": {"numpy", "scipy", "hybrid"},
    "proofs": {"numpy", "scipy", "sympy", "cvxpy", "clarabel", "hybrid", "proofs", "mpmath"},
    "analysis": None,  # may import anything
}
# the optional `robot` extra, imported on first use (importlib) by hybrid/arm.py alone
OPTIONAL = {"hybrid/arm.py": {"pinocchio", "mujoco", "example_robot_data"}}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_import_direction() -> None:
    stdlib = set(sys.stdlib_module_names) | {"__future__"}
    checked = 0
    for package, allowed in ALLOWED.items():
        for path in (ROOT / package).rglob("*.py"):
            imported = _imports(path) - stdlib
            checked += 1
            if package == "hybrid":
                assert imported <= allowed, (path, imported - allowed)
                dynamic = set(re.findall(r'_import\("([a-z_]+)"', path.read_text(encoding="utf-8")))
                extra = OPTIONAL.get(str(path.relative_to(ROOT)), set())
                assert dynamic <= extra, (path, dynamic - extra)
            if package == "proofs":
                assert "analysis" not in imported, path
                assert imported <= allowed | {"numpy"}, (path, imported - allowed)
    assert checked >= 10


def test_bare_pytest_collects_the_suite() -> None:
    """``pytest`` (the entry point, without ``python -m``, so the working tree is not on sys.path)
    must import the packages, not a test folder of the same name (P10)."""
    import subprocess
    import sys

    pytest_bin = Path(sys.executable).with_name("pytest")
    proc = subprocess.run([str(pytest_bin), "--collect-only", "-q", "-p", "no:cacheprovider", "tests"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert " tests collected" in proc.stdout or "tests collected" in proc.stdout

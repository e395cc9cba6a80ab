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

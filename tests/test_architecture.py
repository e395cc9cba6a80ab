"""Imports point one way (analysis -> proofs -> hybrid); hybrid needs only numpy and scipy."""

from __future__ import annotations

import ast
import re
import sys
import textwrap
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


# exempt from a docstring: @overload stubs (the implementation carries it) and a property's setter/deleter
_NO_DOCSTRING_NEEDED = {"overload", "setter", "deleter"}


def _decorator_names(node: ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef) -> set[str]:
    names = set()
    for dec in node.decorator_list:
        dec = dec.func if isinstance(dec, ast.Call) else dec
        names.add(dec.attr if isinstance(dec, ast.Attribute) else getattr(dec, "id", ""))
    return names


def _undocumented(tree: ast.Module, where: str) -> tuple[list[str], int]:
    """Public module-level functions and classes, and public methods (properties included) of public
    classes, that have no docstring; and how many public definitions were looked at."""
    definitions = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)
    missing: list[str] = []
    checked = 0

    def check(node: ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef, name: str) -> bool:
        nonlocal checked
        if node.name.startswith("_") or _decorator_names(node) & _NO_DOCSTRING_NEEDED:
            return False  # private, dunder, or exempt
        checked += 1
        if ast.get_docstring(node) is None:
            missing.append(f"{where}:{node.lineno} {name}")
        return True

    for node in tree.body:
        if isinstance(node, definitions) and check(node, node.name) and isinstance(node, ast.ClassDef):
            for member in node.body:
                if isinstance(member, definitions):
                    check(member, f"{node.name}.{member.name}")
    return missing, checked


def test_public_definitions_have_docstrings() -> None:
    """Every public function, class and method of hybrid/, proofs/ and analysis/ has a docstring (P10);
    modules whose name starts with "_" are private and not scanned."""
    sample = ast.parse(textwrap.dedent("""\
        def f():
            pass

        class C:
            "Documented."

            @property
            def p(self):
                return 1

            @p.setter
            def p(self, value):
                pass

            def _q(self):
                pass
        """))
    assert _undocumented(sample, "sample") == (["sample:1 f", "sample:8 C.p"], 3)  # the scan itself
    missing: list[str] = []
    checked = 0
    for package in ALLOWED:
        for path in sorted((ROOT / package).rglob("*.py")):
            if path.name.startswith("_") and path.name != "__init__.py":
                continue
            found, n = _undocumented(ast.parse(path.read_text(encoding="utf-8")), str(path.relative_to(ROOT)))
            missing += found
            checked += n
    assert checked >= 300, checked
    assert not missing, f"{len(missing)} public definition(s) without a docstring:\n" + "\n".join(missing)

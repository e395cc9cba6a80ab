"""No code execution on anything a user supplies: the forbidden calls are absent from the code."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN_CALLS = {"eval", "exec", "sympify", "parse_expr", "__import__", "compile"}  # as bare names
FORBIDDEN_METHODS = {"eval", "exec", "sympify", "parse_expr", "S"}  # sympy.sympify, sp.S("...") parses
FORBIDDEN_MODULES = {"pickle", "cPickle", "marshal", "shelve", "dill", "cloudpickle"}


def _violations(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            fn = node.func
            bare = isinstance(fn, ast.Name) and fn.id in FORBIDDEN_CALLS
            method = isinstance(fn, ast.Attribute) and fn.attr in FORBIDDEN_METHODS and (
                fn.attr != "S" or any(isinstance(a, ast.Constant) and isinstance(a.value, str) for a in node.args))
            if bare or method:
                name = fn.id if isinstance(fn, ast.Name) else fn.attr
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}: call to {name}()")
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            for n in names:
                if n.split(".")[0] in FORBIDDEN_MODULES:
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: import of {n}")
    return found


def test_no_eval_exec_sympify_or_pickle_in_the_packages() -> None:
    files = [p for pkg in ("hybrid", "proofs", "analysis") for p in (ROOT / pkg).rglob("*.py")]
    assert len(files) > 20
    problems = [v for f in files for v in _violations(f)]
    assert problems == []


def test_the_checker_catches_a_violation(tmp_path: Path) -> None:
    """The scan itself can fail: a planted violation is reported."""
    bad = ROOT / "tests" / "_planted_violation_tmp.py"
    bad.write_text("import pickle\nx = eval('1')\n")
    try:
        assert len(_violations(bad)) == 2
    finally:
        bad.unlink()

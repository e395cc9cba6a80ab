"""Imports point one way (analysis -> proofs -> hybrid); hybrid needs only numpy, scipy and numba (its compiled
kernels)."""

from __future__ import annotations

import ast
import re
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ALLOWED = {
    "hybrid": {"numpy", "scipy", "numba", "hybrid"},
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


# -- no import cycles, no private names across modules (P11) ----------------------------------------
PACKAGES = ("hybrid", "proofs", "analysis")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """The absolute module an ``ImportFrom`` names (``from .x import y`` inside ``hybrid.z``)."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """The ids of the nodes inside ``if TYPE_CHECKING:`` blocks (no import at run time)."""
    inside: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            inside |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
    return inside


def _package_imports(source: str, module: str, is_package: bool, known: set[str]):
    """``(imported module, names imported from it)`` for every run-time import of a package module,
    at any depth (a function's lazy import counts: it closes a cycle just the same)."""
    tree = ast.parse(source)
    skip = _type_checking_nodes(tree)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in known:
                    yield alias.name, ()
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, is_package, node)
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in known:  # `from . import scenario`: the module itself (a private one is a private name)
                    yield sub, (alias.name,) if alias.name.startswith("_") else ()
                elif target in known:
                    yield target, (alias.name,)


def _graph() -> tuple[dict[str, set[str]], list[tuple[str, str, str]]]:
    files = {_module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}
    known = set(files)
    edges: dict[str, set[str]] = {m: set() for m in files}
    private: list[tuple[str, str, str]] = []
    for module, path in files.items():
        is_package = path.name == "__init__.py"
        for target, names in _package_imports(path.read_text(encoding="utf-8"), module, is_package, known):
            if target != module:
                edges[module].add(target)
            private += [(module, target, n) for n in names if n.startswith("_") and not n.startswith("__")]
    return edges, private


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_and_private_name_checks_can_fail() -> None:
    known = {"pkg", "pkg.a", "pkg.b"}
    got = list(_package_imports("from .b import _hidden, shown\ndef f():\n    from . import a\n", "pkg.a", False,
                                known))
    assert got == [("pkg.b", ("_hidden",)), ("pkg.b", ("shown",)), ("pkg.a", ())]
    assert list(_package_imports("from . import _util as u\n", "pkg.a", False, known | {"pkg._util"})) == [
        ("pkg._util", ("_util",))]
    typed = "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .b import X\n"
    assert list(_package_imports(typed, "pkg.a", False, known)) == []
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles() -> None:
    """No two modules of the packages import each other, directly or around a loop, at run time
    (a lazy import inside a function counts; ``if TYPE_CHECKING`` imports do not)."""
    edges, _ = _graph()
    assert sum(len(e) for e in edges.values()) > 50  # the scan sees the imports
    assert _cycles(edges) == []


def test_no_private_names_across_modules() -> None:
    """A module imports no ``_private`` name (function, constant or module) of another module:
    what is shared is public, with a docstring."""
    _, private = _graph()
    assert private == [], "\n".join(f"{m} imports {t}.{n}" for m, t, n in private)


# -- the certificates: issuers and checkers (P13) ----------------------------------------------------
SOLVERS = {"cvxpy", "clarabel", "sympy"}
CHECKERS = "proofs.certificates.checkers"
ISSUERS = "proofs.certificates.issuers"


def _checker_violations(edges: dict[str, set[str]], third_party: dict[str, set[str]]) -> list[str]:
    """What a checker module must not do: import a solver or sympy, an issuer, or the symbolic part."""
    bad = []
    for module, targets in edges.items():
        if not module.startswith(CHECKERS):
            continue
        bad += [f"{module} imports {t}" for t in sorted(targets)
                if t.startswith((ISSUERS, "proofs.symbolic")) or t == "proofs"]
        bad += [f"{module} imports {t}" for t in sorted(third_party.get(module, set()) & SOLVERS)]
    return bad


def test_the_checker_rule_can_fail() -> None:
    edges = {f"{CHECKERS}.verify": {f"{ISSUERS}.certify", f"{CHECKERS}.exact"}, f"{CHECKERS}.exact": set(),
             f"{ISSUERS}.search": {CHECKERS}}
    assert _checker_violations(edges, {f"{CHECKERS}.exact": {"numpy", "cvxpy"}}) == [
        f"{CHECKERS}.verify imports {ISSUERS}.certify", f"{CHECKERS}.exact imports cvxpy"]


def test_checkers_import_no_solver_and_no_issuer() -> None:
    """The solver-free half of the certificates (``impswitch verify``): no cvxpy, clarabel or sympy,
    nothing from the issuers or the symbolic subsystem, at run time or lazily inside a function."""
    edges, _ = _graph()
    files = {_module_name(p): p for p in (ROOT / "proofs").rglob("*.py")}
    third_party = {m: _imports(p) for m, p in files.items()}
    assert sum(m.startswith(CHECKERS) for m in edges) >= 9  # the scan sees the checkers
    assert _checker_violations(edges, third_party) == []


def test_every_package_directory_is_installed() -> None:
    """Each directory of the three packages with an ``__init__.py`` is listed in pyproject's
    ``packages`` (setuptools installs only those: a missing one imports in the tree, not in a wheel)."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]["packages"])
    found = {_module_name(p) for pkg in PACKAGES for p in (ROOT / pkg).rglob("__init__.py")}
    assert found - listed == set()

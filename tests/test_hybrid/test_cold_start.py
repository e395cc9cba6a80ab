"""The cold start (P14 section 1): what a first run compiles, and what it says while it does.

The compile itself is timed by ``benchmarks/bench_cold_start.py``, never here.
"""

from __future__ import annotations

import importlib
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import hybrid.kernel as K
import hybrid.warmup as W
from analysis.cli import main
from hybrid.jit import KernelDispatcher, tier

ROOT = Path(__file__).resolve().parents[2]
MESSAGE = re.compile(r"^impswitch: compiling the engine \(once per install, about \d+ s\)$", re.M)


def _python(code: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False, cwd=ROOT,
                          env={**os.environ, "PYTHONPATH": str(ROOT), **env}, timeout=600)


def test_a_constant_argument_does_not_specialise_a_kernel() -> None:
    """A kernel called with the constants True and False from another kernel is compiled once, for
    ``bool`` (numba's own dispatcher compiles one version per literal)."""
    opts = {"nopython": True, "nogil": True, "error_model": "numpy"}

    def callee(x, flag):
        return x + 1.0 if flag else x - 1.0

    inner = KernelDispatcher(py_func=callee, locals={}, targetoptions=opts)

    def caller(x):
        return inner(x, True) * inner(x, False)

    outer = KernelDispatcher(py_func=caller, locals={}, targetoptions=opts)
    with tier("compiled"):
        assert outer(3.0) == 8.0
    assert [str(s) for s in inner.signatures] == ["(float64, bool)"]


def test_one_run_does_not_run_the_batch_kernel() -> None:
    """``impswitch sliding`` and ``hybrid.simulate`` call the single-run kernel only: compiled, the
    ``prange`` batch kernel is neither compiled nor loaded in that process; in the default tier,
    a one-shot ``sliding`` runs interpreted and loads no kernel at all."""
    code = ("import io, contextlib, json; from analysis.cli import main; import hybrid.kernel as K\n"
            "with contextlib.redirect_stdout(io.StringIO()): main(['sliding', 'example:paper_mass', '--quiet'])\n"
            "print(json.dumps({'rows': len(K.run_rows.signatures), 'one': len(K.run_into.signatures)}))")
    proc = _python(code, IMPSWITCH_TIER="compiled")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout.splitlines()[-1]) == {"rows": 0, "one": 1}
    proc = _python(code, IMPSWITCH_TIER="auto")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout.splitlines()[-1]) == {"rows": 0, "one": 0}


def test_an_empty_cache_needs_a_compile(tmp_path: Path) -> None:
    """With an empty ``NUMBA_CACHE_DIR`` every entry point needs a compile; with the session's cache
    (warmed by conftest) none does."""
    code = ("import json; from hybrid.warmup import needs_compile, ENTRY_POINTS\n"
            "print(json.dumps({e: needs_compile(e) for e in [*ENTRY_POINTS, 'all']}))")
    empty = _python(code, NUMBA_CACHE_DIR=str(tmp_path))
    assert empty.returncode == 0, empty.stderr
    assert json.loads(empty.stdout) == {e: True for e in [*W.ENTRY_POINTS, "all"]}
    warm = _python(code)
    assert warm.returncode == 0, warm.stderr
    assert json.loads(warm.stdout) == {e: False for e in [*W.ENTRY_POINTS, "all"]}


@pytest.mark.parametrize("command", ["sliding", "simulate"])
def test_the_compile_is_announced_and_quiet_silences_it(command: str, monkeypatch: pytest.MonkeyPatch,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    """When a compile starts (here: the dispatcher's notice, given as :mod:`hybrid.jit` gives it before
    compiling ``run_into``) the command says so on stderr, once, in the issue's words, with the
    compile time of the kernel's entry point; ``--quiet`` silences it; when none starts it says
    nothing."""
    from hybrid.runtime import fire_compile_notice

    S = importlib.import_module("hybrid.simulate")  # the module (``hybrid.simulate`` is the function)

    real = S.simulate

    def compiling(*args, **kws):  # noqa: ANN002, ANN003, ANN202
        fire_compile_notice(K.run_into)
        fire_compile_notice(K.run_into)  # a second compile in the same command: no second line
        return real(*args, **kws)

    monkeypatch.setattr(S, "simulate", compiling)
    assert main([command, "example:paper_mass"]) == 0
    assert MESSAGE.findall(capsys.readouterr().err) == [f"impswitch: compiling the engine (once per install, about "
                                                        f"{W.COMPILE_SECONDS['simulate']} s)"]
    assert main([command, "example:paper_mass", "--quiet"]) == 0
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(S, "simulate", real)
    assert main([command, "example:paper_mass"]) == 0
    assert capsys.readouterr().err == ""


def test_warmup_reports_the_time_and_the_cache(capsys: pytest.CaptureFixture[str]) -> None:
    """``impswitch warmup`` compiles (here: loads) every kernel and names the folder that holds
    the cache index of the single-run kernel."""
    assert main(["warmup"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"every kernel of the engine in \d+\.\d s", out)
    folder = re.search(r"^numba cache: (.+?) \(", out, re.M).group(1)
    assert folder == K.run_into._cache.cache_path
    assert list(Path(folder).glob("kernel.run_into-*.nbi"))


def test_pytest_prints_its_header_before_the_compile() -> None:
    """The warm-up of the test session comes after pytest's header, as one progress line."""
    proc = subprocess.run([sys.executable, "-m", "pytest", "tests/test_hybrid/test_fork.py", "-n", "0",
                           "-p", "no:cacheprovider"], capture_output=True, text=True, check=False, cwd=ROOT,
                          env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=600)
    lines = proc.stdout.splitlines()
    header = next(i for i, line in enumerate(lines) if "test session starts" in line)
    engine = [i for i, line in enumerate(lines) if line.startswith("engine: ")]
    assert len(engine) == 1 and engine[0] > header, proc.stdout
    assert re.search(r"\.\.\. \d+\.\d s$", lines[engine[0]])


@pytest.mark.slow
def test_a_cold_compiled_sliding_says_it_compiles_once(tmp_path: Path) -> None:
    """End to end on an empty ``NUMBA_CACHE_DIR``, in the compiled tier (``IMPSWITCH_TIER=compiled``;
    the default tier interprets a one-shot run and compiles nothing: ``test_tiers.py``): ``sliding``
    says it compiles, once; the next run finds the cache and says nothing. (``--quiet`` on a compile:
    ``test_the_compile_is_announced_and_quiet_silences_it``; one compile here, not two, for the
    suite's time.)"""
    cli = [sys.executable, "-m", "analysis.cli", "sliding", "example:paper_mass"]

    def run(*extra: str, cache: Path) -> subprocess.CompletedProcess:
        return subprocess.run([*cli, *extra], capture_output=True, text=True, check=False, cwd=ROOT, timeout=900,
                              env={**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_CACHE_DIR": str(cache),
                                   "IMPSWITCH_TIER": "compiled"})

    loud = run(cache=tmp_path / "a")
    assert loud.returncode == 0
    assert MESSAGE.fullmatch(loud.stderr.strip()), loud.stderr
    assert list((tmp_path / "a").rglob("*.nbi"))  # it did compile, into the cache it names
    again = run(cache=tmp_path / "a")
    assert again.returncode == 0 and again.stderr == ""


def test_a_changed_numba_cache_api_gives_no_note_and_no_failure(monkeypatch) -> None:
    """``needs_compile`` reads numba's private cache objects; if a numba version changes them, it says
    ``False`` (no note) instead of failing the command."""
    from hybrid import warmup

    def changed(disp):  # noqa: ANN001, ANN202
        raise AttributeError("'Dispatcher' object has no attribute '_cache'")

    monkeypatch.setattr(warmup, "_cached", changed)
    assert warmup.needs_compile("simulate") is False

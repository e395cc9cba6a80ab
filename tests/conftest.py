"""Shared fixtures: the paper's parameter set (section 3.2.1)."""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from hypothesis import settings

from hybrid import Environment, Impedance, Scenario

# CI runs the property tests on a fixed, reproducible set of examples (the same as `CI=true pytest`
# locally); elsewhere hypothesis explores new examples on every run.
settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
if os.environ.get("CI") == "true":
    settings.load_profile("ci")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def need_robot_extra(name: str = "pinocchio"):  # noqa: ANN201 - the module
    """Import ``name``, a package of the ``robot`` extra: skipped when missing locally, a failure when missing
    in CI (``CI=true``: never skip silently there). Call it at a test module's top, or in a test."""
    if os.environ.get("CI") == "true":
        try:
            return importlib.import_module(name)
        except ImportError as err:
            pytest.fail(f"CI=true but the robot extra is missing ({name}: {err}); install '.[robot]'", pytrace=False)
    return pytest.importorskip(name)


def pytest_configure(config: pytest.Config) -> None:
    if os.environ.get("IMPSWITCH_MUTATION_RUN") == "1":
        _memoize_certify()


def _warm_up(config: pytest.Config) -> None:
    """Compile the engine's kernels once, in the main process, after pytest's header and before
    the xdist workers start: they and the CLI processes the tests start then load them from
    numba's cache instead of each compiling. One progress line (a compile takes about a minute)."""
    if hasattr(config, "workerinput") or getattr(config, "_impswitch_warm", False):
        return
    config._impswitch_warm = True  # type: ignore[attr-defined]
    from hybrid.warmup import COMPILE_SECONDS, cache_dirs, needs_compile, warm_up

    reporter = config.pluginmanager.get_plugin("terminalreporter")
    compiling = needs_compile("all")
    line = (f"engine: compiling the kernels into numba's cache {', '.join(cache_dirs())} (once per install, about "
            f"{COMPILE_SECONDS['all']} s) ..." if compiling else "engine: loading the kernels from numba's cache ...")
    if reporter is not None:
        reporter.write(line, flush=True)
    seconds = warm_up()
    if reporter is not None:
        reporter.write_line(f" {seconds:.1f} s")


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_setupnodes(config: pytest.Config, specs: list) -> None:
    """With xdist: the warm-up, before the workers are created (after the header)."""
    _warm_up(config)


def pytest_collection(session: pytest.Session) -> None:
    """Without xdist: the warm-up, after the header, before the collection."""
    _warm_up(session.config)


SHARED_FIXTURES = {"docs_build": "docs-build", "docs_site": "docs-build", "reproduced": "report",
                   "report_dir": "report"}
"""Session fixtures that build something long once (the Sphinx site: minutes; ``reproduce --quick``: about a
minute): every test that uses one goes to the same xdist worker (``--dist loadgroup``, pyproject's addopts),
so that one worker builds it while the other runs the rest of the suite, instead of both building it (or one
waiting for the other's build)."""


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        groups = {SHARED_FIXTURES[name] for name in getattr(item, "fixturenames", ()) if name in SHARED_FIXTURES}
        if groups:
            item.add_marker(pytest.mark.xdist_group(sorted(groups)[0]))


def _memoize_certify() -> None:
    """Mutation runs only (``IMPSWITCH_MUTATION_RUN=1``, docs/reliability.md "Mutation testing"):
    ``proofs.certificates.issuers.certify.certify`` returns a deep copy of its first result for the same arguments.
    mutmut
    forks every mutant's test run from the process that ran the unmutated suite, so the mutants'
    runs re-check the *honest* documents of that run instead of solving the SDPs again (seconds per
    document and per mutant); a mutant of the checkers is then judged on what it must accept or
    reject. Off in every other run."""
    import copy
    import importlib

    import proofs

    module = importlib.import_module("proofs.certificates.issuers.certify")

    original = module.certify
    if getattr(original, "memoized", False):
        return
    memo: dict[str, object] = {}

    def certify(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        key = repr((args, sorted(kwargs.items())))
        if key not in memo:
            memo[key] = original(*args, **kwargs)
        return copy.deepcopy(memo[key])

    certify.memoized = True  # type: ignore[attr-defined]
    module.certify = certify
    if callable(proofs.__dict__.get("certify")):  # the package's lazy export, once resolved
        proofs.certify = certify


def edited(base: dict, path: str, value: object) -> dict:
    """A deep copy of the scenario document ``base`` with the dotted ``path`` set to ``value``
    (deleted when ``value`` is ``KeyError``)."""
    import copy

    doc = copy.deepcopy(base)
    node = doc
    *parents, last = path.split(".")
    for p in parents:
        node = node[p]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value
    return doc


def paper_scenario(*laws, duration: float = 0.5, **sim) -> Scenario:
    """M_d = 10, B_d = 10, K_d = 0, ff = 1000, K_e = 1e5, B_e = 10, x_e = 0, from rest at the surface."""
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), tuple(laws),
                    duration, sim.get("x0", 0.0), sim.get("v0", 0.0))


@pytest.fixture
def examples_dir() -> Path:
    return EXAMPLES


# -- one `impswitch reproduce --quick` for the session (the report tests, the browser test) ----------------
# While it runs, every matplotlib figure that is closed has its legend texts recorded (the report's
# figures are closed right after they are saved), so the legend tests read the very figures that the
# report shows, at no extra cost.


@dataclass
class Reproduced:
    """The output directory of the session's ``reproduce --quick`` and what its figures showed."""

    out: Path
    legends: dict[str, list[str]] = field(default_factory=dict)  # axes title -> legend texts


def legend_texts(fig) -> dict[str, list[str]]:
    """``{axes title: legend texts}`` of every axes of ``fig`` that has a legend."""
    out = {}
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None:
            out[ax.get_title() or f"axes {len(out)}"] = [t.get_text() for t in legend.get_texts()]
    return out


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory: pytest.TempPathFactory) -> Reproduced:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.cli import main

    rep = Reproduced(tmp_path_factory.mktemp("report"))
    real_close = plt.close

    def close(fig=None):
        if fig is not None and hasattr(fig, "axes"):
            rep.legends.update(legend_texts(fig))
        return real_close(fig)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(plt, "close", close)
        assert main(["reproduce", "--out", str(rep.out), "--quick", "--quiet"]) == 0
    return rep


@pytest.fixture(scope="session")
def report_dir(reproduced: Reproduced) -> Path:
    return reproduced.out

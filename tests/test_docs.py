"""The documentation: it builds with warnings as errors, lists the API, runs every tutorial.

The build (``python -m sphinx -W -b html docs OUT``) needs the ``docs`` extra (and the ``robot``
extra for the arm tutorial). Where Sphinx is missing the build test is skipped with the reason,
except in CI (``CI`` set), where a missing documentation toolchain is a failure: CI installs
``.[test,robot,docs]``.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _require(module: str, extra: str) -> None:
    if importlib.util.find_spec(module) is not None:
        return
    message = f"{module} is not installed: pip install '.[{extra}]' to build the documentation"
    if os.environ.get("CI"):
        pytest.fail(f"CI must build the documentation, but {message}")
    pytest.skip(message)


def test_scenario_page_documents_every_key() -> None:
    """Every table and key the scenario readers accept is named on the scenario page (the build
    checks it too; this is the fast form of the check)."""
    from hybrid import scenario
    from hybrid.arm import task as arm

    keys = [f"{table}.{key}" for table, names in scenario._SCHEMA.items() for key in names]
    for key in arm._ROBOT_KEYS:
        keys += [f"robot.{key}.{sub}" for sub in arm._SUB_KEYS[key]] if key in arm._SUB_KEYS else [f"robot.{key}"]
    page = (DOCS / "guide" / "scenarios.md").read_text(encoding="utf-8")
    missing = [key for key in keys if f"`{key}`" not in page]
    assert not missing, f"docs/guide/scenarios.md does not document {missing}"


def test_every_tutorial_is_a_gallery_example() -> None:
    """sphinx-gallery runs ``docs/tutorials/plot_*.py`` (its ``filename_pattern``); a tutorial named
    otherwise would be rendered without being run."""
    scripts = sorted(p.name for p in (DOCS / "tutorials").glob("*.py"))
    assert scripts and all(re.fullmatch(r"plot_\d\d_\w+\.py", name) for name in scripts), scripts
    assert (DOCS / "tutorials" / "README.rst").is_file()


@pytest.mark.slow
def test_docs_build_with_warnings_as_errors(tmp_path: Path) -> None:
    for module in ("sphinx", "furo", "myst_parser", "sphinx_gallery"):
        _require(module, "docs")
    _require("pinocchio", "robot")  # the arm tutorial runs hybrid.arm
    out = tmp_path / "html"
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-j", "1", "-b", "html",
           "-d", str(tmp_path / "doctrees"), "-D", "sphinx_gallery_conf.run_stale_examples=True",
           str(DOCS), str(out)]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=1800, check=False,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, f"sphinx failed (exit {done.returncode}):\n{done.stderr[-6000:]}"

    api = (out / "api" / "generated" / "hybrid.html").read_text(encoding="utf-8")
    for name in ("hybrid.simulate", "hybrid.load_scenario", "hybrid.Scenario", "hybrid.switch_verdict"):
        assert name in api, f"the API page of hybrid does not list {name}"
    for package in ("proofs", "analysis"):
        page = (out / "api" / "generated" / f"{package}.html").read_text(encoding="utf-8")
        pkg = __import__(package)
        missing = [name for name in pkg.__all__ if f"{package}.{name}" not in page]
        assert not missing, f"the API page of {package} does not list {missing}"
    assert (out / "api" / "generated" / "proofs.certify.html").is_file()
    sys.path.insert(0, str(DOCS / "_ext"))
    import impswitch_docs

    index = (out / "api" / "index.html").read_text(encoding="utf-8")
    for title, _, names in impswitch_docs.TASKS:  # the index page: one table per task, every name linked
        assert f"{title}<a class=\"headerlink\"" in index, title
        unlinked = [name for name in names if f'#{name}"' not in index]
        assert not unlinked, f"the task table {title!r} does not link {unlinked}"
    page = (out / "api" / "generated" / "hybrid.simulate.html").read_text(encoding="utf-8")
    assert "See also" in page and "Examples" in page and "&gt;&gt;&gt;" in page

    tutorials = sorted((DOCS / "tutorials").glob("plot_*.py"))
    assert len(tutorials) >= 4
    for script in tutorials:
        images = sorted((out / "_images").glob(f"sphx_glr_{script.stem}_[0-9][0-9][0-9].png"))
        assert images, f"the tutorial {script.name} produced no figure"
        page = (out / "auto_tutorials" / f"{script.stem}.html").read_text(encoding="utf-8")
        assert images[0].name in page

    findings = (out / "findings.html").read_text(encoding="utf-8")
    assert "(39)" in findings and "contradicted" in findings  # the errata tables, generated from errata.json


# -- the tutorials assert what they print (P14) -------------------------------------------------------
def _run_tutorial(script: Path) -> None:
    import runpy

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        plt.close("all")


@pytest.mark.slow  # 3 to 10 s each
@pytest.mark.parametrize("script", sorted((DOCS / "tutorials").glob("plot_*.py")), ids=lambda p: p.stem)
def test_a_tutorial_runs_and_its_printed_claims_hold(script: Path, tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """Every tutorial asserts each fact it prints (a forged certificate fails, a scenario outside the box
    is not covered, the two verdicts agree in every run, the CSV is identical on 2 processes, ...) before
    printing it: running it here runs those asserts, as the documentation build does."""
    if script.stem == "plot_04_arm":
        _require("pinocchio", "robot")
        _require("mujoco", "robot")
    monkeypatch.chdir(tmp_path)
    _run_tutorial(script)


@pytest.mark.slow  # issues the tutorial's box certificate: about 7 s
def test_a_verifier_that_accepts_forgeries_breaks_the_certify_tutorial(monkeypatch: pytest.MonkeyPatch) -> None:
    """The tutorial's "a forged certificate fails" is asserted, not only printed: with a verifier that
    calls every document valid the tutorial stops with an AssertionError."""
    import dataclasses

    import proofs

    real = proofs.verify_certificate

    def accepts_everything(*args: object, **kwargs: object) -> object:
        return dataclasses.replace(real(*args, **kwargs), ok=True, valid=True, failures=())

    monkeypatch.setattr(proofs, "verify_certificate", accepts_everything)
    with pytest.raises(AssertionError):
        _run_tutorial(DOCS / "tutorials" / "plot_02_certify.py")


# -- the figures of the sampled-data certificates (P12: they had gone stale) ----------------------
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[+-]?\d+)?")


def figure_mismatches(stated: str, computed: str) -> list[str]:
    """Where the page's block ``stated`` differs from the block ``computed`` now: the words must be the
    same, and each number equal within one unit of its last printed digit (so that a figure that
    sits on a rounding edge does not flake, while a figure off by two units fails)."""
    out = []
    if _NUMBER.sub("#", stated) != _NUMBER.sub("#", computed):
        out.append("the text differs:\n" + stated + "\n---\n" + computed)
        return out
    for a, b in zip(_NUMBER.findall(stated), _NUMBER.findall(computed), strict=True):
        decimals = len(a.split(".")[1].split("e")[0]) if "." in a else 0
        scale = 10.0 ** int(a.split("e")[1]) if "e" in a else 1.0
        if abs(float(a) - float(b)) > 1.000001 * 10.0**-decimals * scale:
            out.append(f"{a} is stated, {b} is computed")
    return out


@pytest.mark.slow  # recomputes the block: about 3 minutes
def test_the_certificate_figures_are_the_computed_ones() -> None:
    """Every figure of the generated block of docs/guide/certificates.md is what the code computes now
    (``python docs/_ext/certificate_figures.py`` rewrites the block)."""
    sys.path.insert(0, str(DOCS / "_ext"))
    import certificate_figures

    computed = certificate_figures.block(certificate_figures.compute())
    mismatches = figure_mismatches(certificate_figures.stated(), computed)
    assert not mismatches, "stale figures in docs/guide/certificates.md:\n" + "\n".join(mismatches)


def test_the_figure_comparison_catches_a_stale_figure_and_tolerates_a_rounding_edge() -> None:
    stated = "| 20 kg, 1000 Hz | 9.03 1/s | 1.00050 |"
    assert figure_mismatches(stated, stated) == []
    assert figure_mismatches(stated, "| 20 kg, 1000 Hz | 9.04 1/s | 1.00050 |") == []  # one unit: an edge
    stale = "| 20 kg, 1000 Hz | 9.09 1/s | 1.00050 |"
    assert figure_mismatches(stated, stale) == ["9.03 is stated, 9.09 is computed"]
    stale = "| 20 kg, 1000 Hz | 9.03 1/s | 1.00052 |"
    assert figure_mismatches(stated, stale) == ["1.00050 is stated, 1.00052 is computed"]
    assert figure_mismatches(stated, "| 20 kg, 1000 Hz | not certified | 1.00050 |")


def test_the_noise_sentence_names_the_accelerometer_axis() -> None:
    """P12, finding 9: the noise figure (0.787 m, 78.7 times) depends on the axis's density (eq. 49):
    the generated sentence and the guide say which axis ("z")."""
    sys.path.insert(0, str(DOCS / "_ext"))
    import certificate_figures

    nb = {"position_bound": 0.787, "bound_to_penetration": 78.7, "static_penetration": 0.01, "leaves_contact": True}
    text = certificate_figures.block({"rows": [], "ideal_alpha": 1.0, "noise": nb})
    assert certificate_figures.NOISE_AXIS == "z"
    assert "With accelerometer noise on the z axis, 1e+06 Hz bandwidth (20 kg, 1000 Hz), the ultimate bound is " \
           "`|y - y*| <= 0.787 m`, 78.7 times" in text
    assert "accelerometer noise on the z axis" in certificate_figures.stated()
    assert "on the z axis" in certificate_figures.block({"rows": [], "ideal_alpha": 1.0, "noise": None})


def test_a_stale_api_stub_of_a_previous_build_is_removed(tmp_path: Path) -> None:
    """A stub that autosummary wrote for a module that has since moved (``proofs.scope`` before P13)
    fails ``sphinx -W``: the API pages' generation removes every stub it does not write, and keeps
    its own pages."""
    sys.path.insert(0, str(DOCS / "_ext"))
    import impswitch_docs

    target = tmp_path / "api" / "generated"
    target.mkdir(parents=True)
    (target / "proofs.scope.rst").write_text("proofs.scope\n============\n", encoding="utf-8")
    impswitch_docs.write_api_pages(tmp_path)
    assert sorted(p.name for p in target.iterdir()) == sorted(
        [f"{p}.rst" for p in impswitch_docs.PACKAGES] + ["modules.rst", "tasks.rst.inc"])


@pytest.mark.slow  # issues the worked example's box certificate again: about a minute
def test_the_box_example_states_the_computed_figures() -> None:
    """The worked example of the box certificate (docs/guide/certificates.md, written by
    ``python docs/_ext/box_figure.py``) states what the issuer and the checker compute now: status,
    cells, uncertified cells, box rate, certified fraction, verdict and condition count (the time
    excepted: it is a measurement)."""
    sys.path.insert(0, str(DOCS / "_ext"))
    import box_figure

    page = box_figure.PAGE.read_text(encoding="utf-8")
    stated = page.split(box_figure.BEGIN, 1)[1].split(box_figure.END, 1)[0].strip()
    figures = box_figure.compute()
    computed = box_figure.block({**figures, "seconds": 0.0})
    timing = re.compile(r", \d+ s on 2 processes")
    assert timing.sub("", stated) == timing.sub("", computed)

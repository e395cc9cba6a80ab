"""The documentation: it builds with warnings as errors, lists the API, runs every tutorial.

The build (``python -m sphinx -W -b html docs OUT``) needs the ``docs`` extra (and the ``robot``
extra for the arm tutorial). Where Sphinx is missing the build test is skipped with the reason,
except in CI (``CI`` set), where a missing documentation toolchain is a failure: CI installs
``.[test,robot,docs]``. The site is built once per test session; the checks of its pages in headless
Chromium (``tests/chromium.py``: math typeset with the network blocked, one equation number, no code
block wider than the page) read it, or the site that ``IMPSWITCH_DOCS_HTML`` names.
"""

from __future__ import annotations

import fcntl
import html
import importlib.util
import json
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import chromium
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


@dataclass(frozen=True)
class Build:
    """The documentation built once per test session: ``out`` the HTML, the exit code and stderr of sphinx."""

    out: Path
    returncode: int
    stderr: str


@pytest.fixture(scope="session")
def docs_build(tmp_path_factory: pytest.TempPathFactory) -> Build:
    """``python -m sphinx -W -b html docs OUT``, once for all the tests that read the built site (the
    xdist workers of one run share it, under a lock)."""
    for module in ("sphinx", "furo", "myst_parser", "sphinx_gallery", "sphinx-mathjax-offline"):
        _require(module, "docs")
    _require("pinocchio", "robot")  # the arm tutorial runs hybrid.arm
    base = tmp_path_factory.getbasetemp()
    root = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "docs-build"
    root.mkdir(exist_ok=True)
    out, status = root / "html", root / "status.json"
    with open(root / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # one worker builds, the others wait for its result
        if not status.exists():
            cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-j", "1", "-b", "html",
                   "-d", str(root / "doctrees"), "-D", "sphinx_gallery_conf.run_stale_examples=True",
                   str(DOCS), str(out)]
            done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=1800, check=False,
                                  env={**os.environ, "MPLBACKEND": "Agg"})
            status.write_text(json.dumps({"returncode": done.returncode, "stderr": done.stderr[-6000:]}))
    result = json.loads(status.read_text())
    return Build(out, result["returncode"], result["stderr"])


@pytest.fixture(scope="session")
def docs_site(request: pytest.FixtureRequest) -> Path:
    """The built HTML that the page checks read: ``IMPSWITCH_DOCS_HTML`` names an already built site
    (the ``OUT`` of ``python -m sphinx -b html docs OUT``), else the session's build,
    which must have succeeded."""
    named = os.environ.get("IMPSWITCH_DOCS_HTML")
    if named:
        return Path(named)
    build = request.getfixturevalue("docs_build")
    if build.returncode != 0:
        pytest.fail(f"the documentation did not build (sphinx exit {build.returncode}):\n{build.stderr}")
    return build.out


@pytest.mark.slow
def test_docs_build_with_warnings_as_errors(docs_build: Build) -> None:
    out = docs_build.out
    assert docs_build.returncode == 0, f"sphinx failed (exit {docs_build.returncode}):\n{docs_build.stderr}"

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


@pytest.mark.slow  # the documentation build (shared, tests/conftest.py SHARED_FIXTURES)
@pytest.mark.parametrize("script", sorted((DOCS / "tutorials").glob("plot_*.py")), ids=lambda p: p.stem)
def test_a_tutorial_runs_and_its_printed_claims_hold(script: Path, docs_site: Path) -> None:
    """Every tutorial asserts each fact it prints (a forged certificate fails, a scenario outside the box
    is not covered, the two verdicts agree in every run, the CSV is identical on 2 processes, ...) before
    printing it. The documentation build runs every tutorial to its end, asserts included, and stops at
    the first error (``abort_on_example_error``, docs/conf.py): its page with the script's running time is
    the proof that the tutorial ran and its asserts held (running the tutorials a second time here cost
    about a minute of the suite)."""
    page = docs_site / "auto_tutorials" / f"{script.stem}.html"
    assert page.is_file(), f"the documentation build did not render {script.name}"
    html = page.read_text(encoding="utf-8")
    assert "Total running time of the script" in html and "Traceback" not in html, script.name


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


# -- P14: the built site in a browser, offline --------------------------------------------------------
MATH_PAGES = ("theory.html", "findings.html")
"""The pages whose math must render with the network blocked: the model and the errata tables."""

RAW_TEX = ("\\begin", "\\frac", "\\(")
"""TeX that a reader sees only when the math renderer did not run."""

CODE_PAGES = ("getting-started.html", "guide/cli.html", "guide/ci.html",
              "guide/json.html", "guide/scenarios.html", "guide/certificates.html", "guide/sweeps.html",
              "auto_tutorials/plot_01_sliding.html")
"""Pages with long code blocks (the command line's output among them)."""


@pytest.fixture(scope="module")
def browser():
    yield from chromium.launch()


def math_problems(browser, page_path: Path) -> list[str]:
    """What a reader of ``page_path`` sees wrong with no network: requests that would leave the machine,
    raw TeX in the visible text, math elements that were not typeset, TeX errors."""
    page = chromium.open_offline(browser, page_path)
    try:
        text = page.inner_text("body")
        found = page.evaluate("""() => {
            const math = Array.from(document.querySelectorAll('.math'));
            return {math: math.length,
                    typeset: math.filter(e => e.querySelector('mjx-container')).length,
                    errors: Array.from(document.querySelectorAll('mjx-merror'), e => e.textContent)};
        }""")
        problems = [f"a request leaves the machine: {url}" for url in page.blocked]
        problems += [f"raw {tex!r} visible: ...{text[text.index(tex) - 40:text.index(tex) + 40]!r}..."
                     for tex in RAW_TEX if tex in text]
        if found["math"] == 0:
            problems.append("no math element (.math) on the page")
        if found["typeset"] < found["math"]:
            problems.append(f"{found['math'] - found['typeset']} of {found['math']} math elements not rendered")
        problems += [f"TeX error: {e}" for e in found["errors"]]
        return problems
    finally:
        page.close()


@pytest.mark.slow  # the documentation's build: about 3 minutes
@pytest.mark.parametrize("name", MATH_PAGES)
def test_math_renders_with_the_network_blocked(browser, docs_site: Path, name: str) -> None:
    """P14: the theory page and the findings tables show typeset math, not ``\\begin{equation}``, with
    every request that would leave the machine aborted: the renderer is in the built site."""
    problems = math_problems(browser, docs_site / name)
    assert not problems, f"{name}:\n" + "\n".join(problems)


def test_the_command_line_output_is_wrapped_to_the_code_width() -> None:
    """``impswitch-run`` wraps what it shows as a terminal of :data:`CODE_WIDTH` columns would: no line
    is longer, no word is lost or reordered, a continued line is indented, a command stays one command
    (`` \\``), a table's rule is cut."""
    sys.path.insert(0, str(DOCS / "_ext"))
    import impswitch_docs

    width = impswitch_docs.CODE_WIDTH
    words = [f"w{i:03d}" for i in range(60)]
    text = "\n".join(["$ impswitch sweep " + " ".join(words[:30]), "  " + " ".join(words[30:]), "-" * 140,
                      "short", "x" * (width + 7)])
    wrapped = impswitch_docs.wrap_output(text, width)
    lines = wrapped.split("\n")
    assert max(map(len, lines)) == width
    assert [w for w in wrapped.split() if w.startswith("w")] == words  # every word, in order
    command = wrapped.split("\n  w030")[0]
    assert command.startswith("$ impswitch sweep w000") and all(line.endswith(" \\") for line in command.split(
        "\n")[:-1]) and all(line.startswith("    ") for line in command.split("\n")[1:])
    i = next(k for k, line in enumerate(lines) if line.startswith("  w030"))
    assert lines[i + 1].startswith("    w")  # continued: two more spaces than its line
    assert "-" * width in lines and "-" * (width + 1) not in wrapped
    assert "short" in lines and lines[-2:] == ["x" * width, "  " + "x" * 7]
    assert impswitch_docs.wrap_output("a b\n", width) == "a b\n"


@pytest.mark.slow  # the documentation's build
def test_no_command_output_is_wider_than_the_page(docs_site: Path) -> None:
    """P14: every code line of the command-line and JSON guides, and every line the command line prints
    on any page (``impswitch-run``), fits :data:`CODE_WIDTH` characters: the content column of the
    theme, where a longer line would scroll sideways (``_static/code.css`` wraps any other)."""
    sys.path.insert(0, str(DOCS / "_ext"))
    import impswitch_docs

    width = impswitch_docs.CODE_WIDTH
    too_long = []
    for path in sorted(docs_site.rglob("*.html")):
        name = path.relative_to(docs_site).as_posix()
        text = path.read_text(encoding="utf-8")
        blocks = re.findall(r"<pre[^>]*>(.*?)</pre>", text, flags=re.S)
        for block in blocks:
            lines = html.unescape(re.sub(r"<[^>]+>", "", block)).split("\n")
            if name in ("guide/cli.html", "guide/json.html", *MATH_PAGES) or lines[0].startswith("$ impswitch"):
                too_long += [f"{name}: {len(line)} characters: {line[:60]}..." for line in lines if len(line) > width]
    assert not too_long, "\n".join(too_long)


@pytest.mark.slow  # the documentation's build
@pytest.mark.parametrize("width", [1280, 390])  # a desktop screen, a phone
def test_no_code_block_overflows_the_page(browser, docs_site: Path, width: int) -> None:
    """P14: no code block of the pages with long ones scrolls sideways (its content is no wider than the
    block) on a desktop screen or a phone."""
    overflowing = []
    for name in CODE_PAGES:
        page = chromium.open_offline(browser, docs_site / name, width=width)
        try:
            found = page.evaluate("() => Array.from(document.querySelectorAll('pre'), p => "
                                  "[p.scrollWidth, p.clientWidth, p.textContent.split('\\n')[0].slice(0, 50)])")
        finally:
            page.close()
        assert found, f"{name} has no code block"
        overflowing += [f"{name}: {s} px in {c} px: {first!r}" for s, c, first in found if s > c + 1]
    assert not overflowing, "\n".join(overflowing)


@pytest.mark.slow  # the documentation's build
def test_each_equation_shows_the_papers_number_once(browser, docs_site: Path) -> None:
    """P14: a formula of the theory page carries the paper's ``\\tag{11}`` and nothing else: Sphinx adds no
    ``(2)`` of its own (which an untagged formula would show, read as the paper's equation 2), and the
    rendered page shows exactly one label for each ``\\tag`` of docs/theory.md."""
    page_html = (docs_site / "theory.html").read_text(encoding="utf-8")
    blocks = re.findall(r'<div class="[^"]*\bamsmath math\b[^"]*"[^>]*>(.*?)</div>', page_html, flags=re.S)
    source_tags = re.findall(r"\\tag\{([^}]*)\}", (DOCS / "theory.md").read_text(encoding="utf-8"))
    assert len(source_tags) >= 15 and len(blocks) >= len(source_tags)
    sphinx_numbers = [re.sub(r"<[^>]+>|¶", "", m) for b in blocks for m in re.findall(
        r'<span class="eqno">(.*?)</span>', b, flags=re.S)]
    assert not sphinx_numbers, f"Sphinx numbers the paper's equations too: {sphinx_numbers[:5]}"
    tags = [len(re.findall(r"\\tag\{", b)) for b in blocks]
    assert sum(tags) == len(source_tags) and max(tags) == 1

    page = chromium.open_offline(browser, docs_site / "theory.html")
    try:
        shown = page.evaluate("() => Array.from(document.querySelectorAll('div.math.amsmath'), "
                              "d => Array.from(d.querySelectorAll('mjx-labels mjx-mtd'), l => l.textContent))")
    finally:
        page.close()
    assert [len(labels) for labels in shown] == tags  # one label for each \\tag, none for an untagged formula

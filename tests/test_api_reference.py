"""The API reference: the task groups of the index page, whole-sentence summaries, and the Examples
of the names a user calls, run as doctests.

The task groups and the list of names that need Examples live in ``docs/_ext/impswitch_docs.py``
(:data:`TASKS`, :data:`EXAMPLED`), which writes the index page from them; these tests keep both true:
every public name sits in exactly one group, every listed name's docstring has an Examples section
(run here) and a See Also section, and every summary that autosummary shows is a whole sentence.
"""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import inspect
import os
import re
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

import impswitch_docs  # noqa: E402

SLOW_EXAMPLES = {"proofs.check_all", "proofs.check_equations", "proofs.find_min_sample_rate", "analysis.tune",
                 "analysis.plot_pareto"}
"""Examples that take more than a few seconds: every equation of the paper (10 to 30 s), a search over
sample rates (about 5 s), a tune of ``spec:quick`` (about 5 s)."""

ROBOT_EXAMPLES = {name for name in impswitch_docs.EXAMPLED if name.startswith("hybrid.arm.")}
"""Examples that need the ``robot`` extra (Pinocchio, MuJoCo)."""


def resolve(qualified: str) -> Any:
    """``hybrid.simulate`` -> the object (the longest importable module prefix, then attributes)."""
    parts = qualified.split(".")
    for cut in range(len(parts) - 1, 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for attr in parts[cut:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(qualified)


def public_names() -> list[str]:
    """Every name of the packages' ``__all__`` and of the public modules' (:data:`impswitch_docs.MODULES`)."""
    out = []
    for package in impswitch_docs.PACKAGES:
        modules = (package, *impswitch_docs.MODULES.get(package, ()))
        for module in modules:
            if module == "analysis.cli":  # the command line: its page is the CLI guide
                continue
            if module == "hybrid.arm" and importlib.util.find_spec("pinocchio") is None:
                continue
            out += [f"{module}.{name}" for name in importlib.import_module(module).__all__]
    return out


def callables(names: list[str]) -> list[str]:
    return [name for name in names if inspect.isclass(obj := resolve(name)) or inspect.isfunction(obj)]


# -- the task groups --------------------------------------------------------------------------------------
def test_every_public_name_is_in_exactly_one_task_group() -> None:
    grouped = [name for _, _, names in impswitch_docs.TASKS for name in names]
    duplicates = sorted({name for name in grouped if grouped.count(name) > 1})
    assert not duplicates, f"in more than one task group: {duplicates}"
    names = public_names()
    missing = sorted(set(names) - set(grouped))
    assert not missing, f"public names in no task group of docs/_ext/impswitch_docs.py TASKS: {missing}"
    unknown = sorted(name for name in set(grouped) - set(names) if not name.startswith("hybrid.arm.")
                     or importlib.util.find_spec("pinocchio") is not None)
    assert not unknown, f"TASKS names what is not public: {unknown}"
    titles = [title for title, _, _ in impswitch_docs.TASKS]
    for task in ("Simulate", "Check sliding", "Certify and verify", "Derive", "Sweep", "Arms"):
        assert any(title.startswith(task) for title in titles), (task, titles)
    assert set(impswitch_docs.EXAMPLED) <= set(grouped)


def test_the_index_page_lists_the_task_groups_with_a_table_each() -> None:
    page = "\n" + impswitch_docs.tasks_page()
    for title, _, names in impswitch_docs.TASKS:
        assert f"\n{title}\n{'-' * len(title)}\n" in page
        block = page.split(f"\n{title}\n", 1)[1].split("\n\n.. autosummary::\n", 1)[1]
        assert all(f"   {name}\n" in block for name in names), title
    index = (ROOT / "docs" / "api" / "index.md").read_text(encoding="utf-8")
    assert impswitch_docs.TASKS_INCLUDE in index


# -- whole-sentence summaries -----------------------------------------------------------------------------
_ABBREVIATION = re.compile(r"(?:\b(?:eqs?|figs?|e\.g|i\.e|cf|vs|etc|r\.m\.s|approx|resp|sec|ref|no)|\s|\b[A-Za-z])\.$",
                           re.IGNORECASE)


def summary_problem(summary: str) -> str | None:
    """Why ``summary`` (as autosummary extracts it) is not a whole sentence, or ``None``."""
    if not summary.endswith((".", "?")):
        return "does not end with a period"
    if len(summary.split()) <= 3:
        return "has 3 words or fewer"
    if _ABBREVIATION.search(summary):
        return "ends with an abbreviation (autosummary cut it at its period)"
    return None


def test_the_summary_rule_catches_cut_summaries() -> None:
    for cut in ("The r.m.s.", "Eqs.", "Desired impedance of eq.", "the end effector is ``x = n .",
                "One checked claim.", "Simulate a scenario exactly"):
        assert summary_problem(cut), cut
    for whole in ("Simulate a scenario exactly, event by event.", "Does one ``P`` serve every mode at every vertex?",
                  "The environment of equation (9), a spring and a damper."):
        assert summary_problem(whole) is None, whole


def _summaries() -> dict[str, str]:
    if importlib.util.find_spec("sphinx") is None:
        message = "sphinx is not installed: pip install '.[docs]' to check the API summaries"
        if os.environ.get("CI"):
            pytest.fail(f"CI must check the API summaries, but {message}")
        pytest.skip(message)
    from docutils.frontend import get_default_settings
    from docutils.parsers.rst import Parser
    from sphinx.ext.autosummary import extract_summary

    settings = get_default_settings(Parser)
    return {name: extract_summary((inspect.getdoc(resolve(name)) or "").splitlines(), settings)
            for name in callables(public_names())}


def test_every_public_summary_is_a_whole_sentence() -> None:
    """autosummary shows the first sentence of a docstring, cut at the first period followed by a space:
    ``noise_rms`` showed "The r.m.s." and ``predicts_acceleration_surface_sliding`` "Eqs."."""
    bad = {name: f"{summary!r} {problem}" for name, summary in _summaries().items()
           if (problem := summary_problem(summary))}
    assert not bad, "summaries that are not whole sentences:\n" + "\n".join(f"  {k}: {v}" for k, v in bad.items())


# -- Examples and See Also --------------------------------------------------------------------------------
def _sections(doc: str) -> dict[str, str]:
    """The numpydoc sections of ``doc``: title -> body."""
    out, title, body = {}, None, []
    lines = doc.splitlines()
    for i, line in enumerate(lines):
        if i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1].strip()) and line.strip():
            if title is not None:
                out[title] = "\n".join(body)
            title, body = line.strip(), []
        elif title is not None and not re.fullmatch(r"-{3,}", line.strip()):
            body.append(line)
    if title is not None:
        out[title] = "\n".join(body)
    return out


def test_the_section_reader_finds_examples_and_see_also() -> None:
    doc = "Summary.\n\nSee Also\n--------\nsimulate : one run.\n\nExamples\n--------\n>>> 1 + 1\n2\n"
    sections = _sections(doc)
    assert "simulate : one run." in sections["See Also"] and ">>> 1 + 1" in sections["Examples"]
    assert _sections("Summary.\n\nParameters\n----------\nx : int\n") == {"Parameters": "x : int"}


@pytest.mark.parametrize("name", impswitch_docs.EXAMPLED)
def test_every_listed_name_has_examples_and_see_also(name: str) -> None:
    if name in ROBOT_EXAMPLES and importlib.util.find_spec("pinocchio") is None:
        pytest.skip("the arm needs the robot extra")
    sections = _sections(inspect.getdoc(resolve(name)) or "")
    assert ">>>" in sections.get("Examples", ""), f"{name}: no Examples section with a >>> example"
    see_also = sections.get("See Also", "")
    assert re.search(r"^\S", see_also, re.MULTILINE), f"{name}: no See Also section naming a related name"


def test_every_public_function_of_the_packages_has_examples_or_a_reason() -> None:
    """A new public function of ``hybrid``, ``proofs`` or ``analysis`` needs Examples (:data:`EXAMPLED`) or
    a stated reason (:data:`NOT_EXAMPLED`)."""
    functions = [f"{package}.{name}" for package in impswitch_docs.PACKAGES
                 for name in importlib.import_module(package).__all__
                 if inspect.isfunction(obj := getattr(importlib.import_module(package), name))
                 or hasattr(obj, "cache_info")]  # functools.lru_cache wrappers (proofs.rebound)
    assert "proofs.rebound" in functions and "hybrid.simulate" in functions
    missing = sorted(set(functions) - set(impswitch_docs.EXAMPLED) - set(impswitch_docs.NOT_EXAMPLED))
    assert not missing, f"public functions without Examples (docs/_ext/impswitch_docs.py EXAMPLED): {missing}"
    assert set(impswitch_docs.NOT_EXAMPLED) <= set(functions)
    assert not set(impswitch_docs.NOT_EXAMPLED) & set(impswitch_docs.EXAMPLED)


def _run_examples(name: str) -> None:
    obj = resolve(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    runner = doctest.DocTestRunner(optionflags=flags)
    tests = [t for t in finder.find(obj, name, globs={}) if t.examples]
    assert tests, f"{name}: no doctest found"
    out: list[str] = []
    for test in tests:
        runner.run(test, out=out.append)
    assert runner.failures == 0, f"{name}: {runner.failures} failing example(s)\n" + "".join(out)


_PARAMS = [pytest.param(name, marks=[pytest.mark.slow] if name in SLOW_EXAMPLES else [])
           for name in impswitch_docs.EXAMPLED]


@pytest.mark.parametrize("name", _PARAMS)
def test_the_examples_run(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each listed name's Examples run under doctest (in a temporary working directory: an example
    that writes a file writes it there)."""
    if name in ROBOT_EXAMPLES and importlib.util.find_spec("pinocchio") is None:
        pytest.skip("the arm needs the robot extra")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    _run_examples(name)


def test_a_wrong_example_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    """The doctest runner above reports a failing example (it is not merely collected)."""
    def sample() -> None:
        """A function.

        Examples
        --------
        >>> 1 + 1
        3
        """

    monkeypatch.setattr(sys.modules[__name__], "resolve", lambda name: sample)
    with pytest.raises(AssertionError, match="1 failing example"):
        _run_examples("sample")

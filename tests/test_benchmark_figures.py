"""The figures of ``docs/guide/benchmarks.md`` are those the benchmarks wrote
(``benchmarks/results/*.json``), laid out by ``benchmarks/render_docs.py``: none is typed in."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import render_docs  # noqa: E402


def test_page_figures_are_the_committed_results() -> None:
    page = render_docs.PAGE.read_text(encoding="utf-8")
    assert render_docs.BEGIN in page and render_docs.END in page
    assert render_docs.updated(page, render_docs.render()) == page, "run python benchmarks/render_docs.py"


def test_every_results_file_is_a_timed_run_of_a_benchmark() -> None:
    """Each results file names an existing script and gives its timings as a median with a range."""
    files = sorted(render_docs.RESULTS.glob("*.json"))
    assert any(f.stem == "bench_engine" for f in files)
    for path in files:
        doc = json.loads(path.read_text(encoding="utf-8"))
        assert (ROOT / doc["benchmark"]).is_file(), path.name
        assert doc["doc"], path.name
        timings = [v for _, v in doc["doc"] if "runs)" in v]
        assert timings, f"{path.name}: no timing with its range"
        for value in timings:
            assert re.fullmatch(r"[\d.,]+ ?(s|ms|µs|/s) \([\d.,]+-[\d.,]+, \d+ runs\)", value), value


def test_no_measured_figure_outside_the_generated_block() -> None:
    """Outside the generated block the page has no timings or ratios (a number of µs or ms, or a
    ratio such as ``300x``; durations of the runs, in s, are parameters and may appear)."""
    page = render_docs.PAGE.read_text(encoding="utf-8")
    outside = page[:page.find(render_docs.BEGIN)] + page[page.find(render_docs.END):]
    assert not re.findall(r"\d\s*(?:µs|us|ms)\b|\d[\d,.]*x\b|\babout \d", outside)


def test_a_changed_figure_is_detected(tmp_path: Path) -> None:
    """The check compares figures: a results file with another value renders another page."""
    for path in render_docs.RESULTS.glob("*.json"):
        (tmp_path / path.name).write_text(path.read_text(encoding="utf-8"), encoding="utf-8")
    doc = json.loads((tmp_path / "bench_engine.json").read_text(encoding="utf-8"))
    doc["doc"][0][1] = "1.0 µs (1.0-1.0, 1 runs)"
    (tmp_path / "bench_engine.json").write_text(json.dumps(doc), encoding="utf-8")
    page = render_docs.PAGE.read_text(encoding="utf-8")
    assert render_docs.updated(page, render_docs.render(tmp_path)) != page


def test_the_ci_guide_states_the_measured_gate_times() -> None:
    """docs/guide/ci.md states the cold, warm and compiled-tier times of ``gate.sh`` and the number of
    spinning processes that bench_cold_start.py measured with (medians, rounded as printed)."""
    page = (ROOT / "docs" / "guide" / "ci.md").read_text(encoding="utf-8")
    gate = json.loads((render_docs.RESULTS / "bench_cold_start.json").read_text(encoding="utf-8"))
    busy = gate["figures"]["busy_processes"]
    gate = gate["figures"]["commands"]["gate.sh"]
    text = " ".join(page.split())
    stated = re.search(r"with (\d+) other processes spinning on the 2 cores "
                       r"\(`benchmarks/bench_cold_start.py --busy (\d+)`\), .*? took ([\d.]+) s with an empty "
                       r"`NUMBA_CACHE_DIR` and ([\d.]+) s with the cache \(medians\); forcing the compile "
                       r"\(`IMPSWITCH_TIER=compiled`\) took ([\d.]+) s", text)
    assert stated, "ci.md: the sentence with the gate's cold and warm times"
    assert int(stated.group(1)) == int(stated.group(2)) == busy
    assert float(stated.group(3)) == round(gate["cold_s"]["median"], 1)
    assert float(stated.group(4)) == round(gate["warm_s"]["median"], 1)
    assert float(stated.group(5)) == round(gate["cold_compiled_s"]["median"])


def test_the_cli_guide_states_the_tiers_as_built_and_measured() -> None:
    """docs/guide/cli.md states the two budgets of :mod:`hybrid.jit` and that a cold one-shot
    ``sliding`` and ``simulate`` take under a second on busy cores, as bench_cold_start.py measured."""
    from hybrid import jit

    text = " ".join((ROOT / "docs" / "guide" / "cli.md").read_text(encoding="utf-8").split())
    budgets = re.search(r"reaches what the switch would cost \(([\d.]+) s when the cache holds the kernels, "
                        r"([\d.]+) s when they must be compiled\)", text)
    assert budgets, "cli.md: the sentence with the two budgets"
    assert (float(budgets.group(1)), float(budgets.group(2))) == (jit.LOAD_BUDGET_S, jit.COMPILE_BUDGET_S)
    ci = " ".join((ROOT / "docs" / "guide" / "ci.md").read_text(encoding="utf-8").split())
    stated = re.search(r"reaches what compiling would cost \(about ([\d.]+) s; ([\d.]+) s when the cache holds", ci)
    assert stated, "ci.md: the sentence with the two budgets"
    assert (float(stated.group(2)), float(stated.group(1))) == (jit.LOAD_BUDGET_S, jit.COMPILE_BUDGET_S)
    assert "a first `sliding` or `simulate` after an install takes under a second, as a later one does, even on " \
           "2 busy cores" in text
    bench = json.loads((render_docs.RESULTS / "bench_cold_start.json").read_text(encoding="utf-8"))["figures"]
    assert bench["busy_processes"] >= 2
    for name in ("sliding", "simulate"):
        assert bench["commands"][name]["cold_s"]["median"] < 1.0
        assert bench["commands"][name]["warm_s"]["median"] < 1.0

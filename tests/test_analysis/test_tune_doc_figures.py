"""The verdicts and figures docs/guide/tune.md states about the three shipped specs are those
benchmarks/bench_tune.py measured (benchmarks/results/bench_tune.json, committed) and agree with the
specs' own requirements: tune meets all three, section 2.4's design meets spec:paper only."""

from __future__ import annotations

import json
from pathlib import Path

from analysis import load_spec

ROOT = Path(__file__).resolve().parents[2]
PAGE = (ROOT / "docs" / "guide" / "tune.md").read_text(encoding="utf-8")
FIGURES = json.loads((ROOT / "benchmarks" / "results" / "bench_tune.json").read_text(encoding="utf-8"))["figures"]


def _requirements(name: str):
    return load_spec(f"spec:{name}").requirements


def test_tune_meets_the_three_specs_as_the_page_says() -> None:
    assert "tune meets all three specs" in PAGE
    for name in ("paper", "stiff", "soft"):
        fig, req = FIGURES[name], _requirements(name)
        assert fig["exit_code"] == 0, name
        assert fig["chosen"]["force_bound"] <= req.force_max and fig["chosen"]["rate"] >= req.rate_min


def test_section_2_4_meets_paper_only_with_the_stated_figures() -> None:
    paper, req = FIGURES["paper"]["rules"], _requirements("paper")
    assert paper["force_bound"] <= req.force_max and paper["rate"] >= req.rate_min
    assert (f"certified bound {paper['force_bound']:.0f} N <= {req.force_max:.0f} N, rate {paper['rate']:.1f} 1/s"
            in PAGE)
    for name in ("stiff", "soft"):
        rules, req = FIGURES[name]["rules"], _requirements(name)
        assert rules["force_bound"] > req.force_max, name
    soft, req = FIGURES["soft"]["rules"], _requirements("soft")
    assert soft["rate"] < req.rate_min and f"its rate, {soft['rate']:.2f} 1/s, is below `rate_min`" in PAGE
    assert f"{FIGURES['paper']['rules']['values']['damping']:.0f} N s/m for 1000 N at 0.3 m/s" in PAGE

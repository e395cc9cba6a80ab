"""Timing and results of the benchmarks: medians with their range, and the JSON the docs show.

Every benchmark reports a timing as :func:`timed` measures it: the **median** of repeated runs
with its range (``min`` and ``max``) and the number of runs, never the best of N (the machine
may be shared: the range shows how noisy a figure is). :func:`write_results` stores the figures
of a run as ``benchmarks/results/<name>.json`` with a ``doc`` table (rows of a figure's label
and its value as text) that ``benchmarks/render_docs.py`` puts into ``docs/guide/benchmarks.md``
-- the page's figures are the benchmarks' own, never typed in.
"""

from __future__ import annotations

import datetime
import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

RESULTS = Path(__file__).resolve().parent / "results"


def timed(fn: Callable[[], Any], repeats: int, *, warmup: int = 1) -> dict[str, float]:
    """``fn()`` run ``warmup`` times untimed, then ``repeats`` times: ``{"median", "min", "max",
    "runs"}`` in seconds."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return summary(times)


def summary(times: list[float]) -> dict[str, float]:
    """The median, the range and the count of measured ``times``."""
    if not times:
        raise ValueError("times: expected at least one measurement, got none")
    return {"median": statistics.median(times), "min": min(times), "max": max(times), "runs": len(times)}


def ratio(a: dict[str, float], b: dict[str, float]) -> float:
    """``a / b`` of two timings: the ratio of their medians (each timing keeps its own range; a
    ratio of the extremes would be set by one outlier of a shared machine)."""
    return a["median"] / b["median"]


def seconds(t: dict[str, float], unit: str = "auto") -> str:
    """A timing as text: ``median (min-max) unit``."""
    scale, name = {"s": (1.0, "s"), "ms": (1e3, "ms"), "us": (1e6, "µs")}.get(unit, (None, None))
    if scale is None:
        m = t["median"]
        scale, name = (1.0, "s") if m >= 1.0 else (1e3, "ms") if m >= 1e-3 else (1e6, "µs")
    return f"{_g(t['median'] * scale)} {name} ({_g(t['min'] * scale)}-{_g(t['max'] * scale)}, {int(t['runs'])} runs)"


def times(r: float) -> str:
    """A ratio of medians as text: ``Nx``."""
    return f"{_g(r)}x"


def _g(x: float) -> str:
    return f"{x:,.0f}" if abs(x) >= 100 else f"{x:.3g}"


def write_results(name: str, figures: dict[str, Any], doc: list[tuple[str, str]]) -> dict[str, Any]:
    """Write ``benchmarks/results/<name>.json`` (the figures, the ``doc`` rows, when and on how
    many cores, the load) and print it."""
    out = {
        "benchmark": f"benchmarks/{name}.py",
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"),
        "cores": os.cpu_count(),
        "machine_load_average_1min": round(os.getloadavg()[0], 2),
        "python": sys.version.split()[0],
        "figures": figures,
        "doc": [list(row) for row in doc],
    }
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / f"{name}.json").write_text(json.dumps(out, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    print(json.dumps(out, indent=2, ensure_ascii=False))
    return out

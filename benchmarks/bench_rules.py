"""Benchmark: vectorised validation (``hybrid.validate_columns``) against building one Scenario per row.

The Fig. 9b scenario (law (56), ``ff_min`` = 1000 N, ``ff_max`` = 1200 N, the reference ff = 1000 N)
with ``switching.feedforward.max`` drawn uniformly in [900, 2000] N and ``environment.stiffness`` in
[-1e4, 1e6] N/m (seeded): about a tenth of the rows break ``ff_min <= ff_max`` and about a hundredth
``K_e >= 0``, so the invalid rows' messages are part of the cost. ``validate_columns`` runs on
``N`` = 100,000 rows (the median of ``REPEATS`` runs, with their range); the baseline edits the base document and calls
``hybrid.scenario_from_dict`` row by row (what ``impswitch sweep`` does today) on the first 2,000 rows,
extrapolated to ``N``. The two must agree on those rows (validity and message). The same ``N`` rows all
inside the valid ranges give the cost of the vectorised part alone (no message to build).

Writes ``benchmarks/results/bench_rules.json`` (and prints it).

Usage (from the repository root)::

    python benchmarks/bench_rules.py
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import seconds, summary, write_results  # noqa: E402

from hybrid import ScenarioError, load_scenario, scenario_from_dict, validate_columns  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "examples" / "fig09b_ffmax1200.toml"
N = 100_000
BASELINE_N = 2_000
REPEATS = 5
SEED = 11


def edited(base: dict[str, Any], keys: list[str], row: list[float]) -> dict[str, Any]:
    """A copy of ``base`` with ``row`` at the dotted ``keys`` (the tables on the paths copied)."""
    doc = dict(base)
    for key, value in zip(keys, row, strict=True):
        *path, leaf = key.split(".")
        table = doc
        for name in path:
            table[name] = dict(table[name])
            table = table[name]
        table[leaf] = value
    return doc


def _timed(run: Any) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start


def main() -> None:
    """Run both, check that they agree on the baseline rows, print the JSON."""
    base = load_scenario(BASE)
    rng = np.random.default_rng(SEED)
    values = {"switching.feedforward.max": rng.uniform(900.0, 2000.0, N),
              "environment.stiffness": rng.uniform(-1.0e4, 1.0e6, N)}
    validate_columns(base, {k: v[:100] for k, v in values.items()})  # warm-up
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        cols = validate_columns(base, values)
        times.append(time.perf_counter() - start)
    columns = summary(times)
    columns_s = columns["median"]
    inside = {"switching.feedforward.max": rng.uniform(1000.0, 2000.0, N),
              "environment.stiffness": rng.uniform(0.0, 1.0e6, N)}
    all_valid = summary([_timed(lambda: validate_columns(base, inside)) for _ in range(REPEATS)])
    all_valid_s = all_valid["median"]

    doc = base.to_dict()
    keys = list(values)
    rows = np.column_stack([values[k][:BASELINE_N] for k in keys]).tolist()
    messages: list[str | None] = []
    start = time.perf_counter()
    for row in rows:
        try:
            scenario_from_dict(edited(doc, keys, row))
            messages.append(None)
        except ScenarioError as err:
            messages.append(str(err))
    baseline_s = time.perf_counter() - start
    agree = messages == [cols.message(i) for i in range(BASELINE_N)]
    baseline_extrapolated = baseline_s * N / BASELINE_N
    out = {
        "base": str(BASE.relative_to(ROOT)),
        "keys": keys,
        "rows": N,
        "invalid_rows": int(cols.invalid.size),
        "validate_columns_s": columns_s,
        "validate_columns_s_median_and_range": columns,
        "validate_columns_per_row_ns": columns_s / N * 1e9,
        "validate_columns_all_valid_s": all_valid_s,
        "validate_columns_all_valid_s_median_and_range": all_valid,
        "validate_columns_all_valid_per_row_ns": all_valid_s / N * 1e9,
        "scenario_from_dict_rows_measured": BASELINE_N,
        "scenario_from_dict_s_measured": baseline_s,
        "scenario_from_dict_per_row_us": baseline_s / BASELINE_N * 1e6,
        "scenario_from_dict_s_extrapolated": baseline_extrapolated,
        "ratio_scenario_from_dict_over_validate_columns": baseline_extrapolated / columns_s,
        "agree_on_measured_rows": agree,
        "machine_load_average_1min": os.getloadavg()[0],
    }
    doc = [
        (f"`validate_columns`, {N:,} rows ({out['invalid_rows']:,} invalid)", seconds(columns)),
        (f"`validate_columns`, {N:,} rows all valid", seconds(all_valid)),
        (f"`scenario_from_dict` row by row ({BASELINE_N:,} rows, one run), per row",
         f"{out['scenario_from_dict_per_row_us']:.3g} µs"),
        ("`scenario_from_dict` extrapolated / `validate_columns` (median)",
         f"{out['ratio_scenario_from_dict_over_validate_columns']:,.0f}x"),
        ("the two agree on the measured rows (validity and message)", str(agree)),
    ]
    write_results("bench_rules", out, doc)


if __name__ == "__main__":
    main()

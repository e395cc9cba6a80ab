"""Section 3 of P16: section 2.4's rules against ``impswitch tune`` on the shipped specs
(:func:`compare_specs`): the same certified force bound, certified rate and simulated peak."""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .tune_spec import COMPARED_SPECS

if TYPE_CHECKING:
    from .tune_spec import TuneSpec

__all__ = ["compare_specs", "COMPARED_SPECS", "COLUMNS"]

COLUMNS = ("spec", "design", "exit_code", "m_min", "m_max", "damping", "feedforward", "status", "kind",
           "force_bound", "rate", "simulated_peak", "meets", "misses", "tune_seconds")


def _row(name: str, label: str, code: int, c: Any, seconds: float) -> dict[str, Any]:
    v = c.values
    return {"spec": name, "design": label, "exit_code": code, "m_min": v["m_min"], "m_max": v.get("m_max", v["m_min"]),
            "damping": v["damping"], "feedforward": v.get("feedforward", f"{v.get('ff_min')}..{v.get('ff_max')}"),
            "status": c.status, "kind": c.kind, "force_bound": c.force_bound, "rate": c.rate,
            "simulated_peak": c.screening["peak"], "meets": c.meets, "misses": "; ".join(c.misses),
            "tune_seconds": seconds}


def _cell(x: Any) -> str:
    if x is None:
        return "none"
    if isinstance(x, float):
        return f"{x:.5g}"
    return str(x).replace("|", "\\|")


def compare_specs(out: str | Path, names: Sequence[str | TuneSpec] = COMPARED_SPECS, *,
                  workers: int | None = None, dask: Any = None,
                  progress: Callable[[str], None] | None = None) -> list[dict[str, Any]]:
    """Run :func:`analysis.tune.tune` on each shipped spec (the NAME of ``spec:NAME``, or a spec) and write
    to ``out``: ``tune_comparison.csv``, ``tune_comparison.md`` (one row per spec and design: tune's chosen
    design, or its closest candidate when none meets, and section 2.4's) and ``pareto_NAME.png``
    (:func:`analysis.tune_figure.plot_pareto`).

    Returns
    -------
    list of dict
        The rows of the table (:data:`COLUMNS`).
    """
    from .tune import tune, worst_certified
    from .tune_figure import plot_pareto
    from .tune_spec import load_spec

    out = Path(out)
    rows = []
    for item in names:
        spec = load_spec(f"spec:{item}") if isinstance(item, str) else item
        name = spec.name
        result = tune(spec, workers=workers, dask=dask, progress=progress)
        seconds = result.screen_seconds + result.certify_seconds
        best = result.chosen or min(result.candidates, key=lambda c: (len(c.misses), worst_certified(spec, c)))
        rows.append(_row(name, f"tune ({'chosen' if result.chosen else 'closest'})", result.exit_code, best, seconds))
        if result.rules is not None:
            rows.append(_row(name, "section 2.4", result.exit_code, result.rules, seconds))
        plot_pareto(result, out / f"pareto_{name}.png")
    with open(out / "tune_comparison.csv", "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        w.writerows(rows)
    head = ["spec", "design", "M_d [kg]", "B_d [N s/m]", "certified force bound [N]", "certified rate [1/s]",
            "simulated peak [N]", "meets", "misses"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        mass = _cell(r["m_min"]) if r["m_max"] == r["m_min"] else f"{_cell(r['m_min'])}..{_cell(r['m_max'])}"
        lines.append("| " + " | ".join(_cell(x) for x in (r["spec"], r["design"], mass, r["damping"],
                                                              r["force_bound"], r["rate"], r["simulated_peak"],
                                                              "yes" if r["meets"] else "no", r["misses"] or "-"))
                     + " |")
    (out / "tune_comparison.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return rows

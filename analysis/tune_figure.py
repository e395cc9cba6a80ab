"""The Pareto figure of ``impswitch tune``: certified force bound against certified rate."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .tune import TuneResult

__all__ = ["plot_pareto"]


def plot_pareto(result: TuneResult, path: str | Path) -> Path:
    """Certified force bound [N] against certified rate [1/s] over the certified candidates of ``result``,
    the chosen design and section 2.4's design marked, ``force_max`` and ``rate_min`` as lines; written
    as PNG, SVG or PDF by the extension of ``path`` (:func:`analysis.outputs.save_figure`).

    Candidates without a certified bound or rate are left out (the title counts them).

    See Also
    --------
    analysis.tune : The result it draws.

    Examples
    --------
    >>> from analysis import load_spec, plot_pareto, tune
    >>> path = plot_pareto(tune(load_spec("spec:quick")), "pareto.png")
    >>> path.name, path.stat().st_size > 0
    ('pareto.png', True)
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .outputs import save_figure

    r = result.spec.requirements
    fig, ax = plt.subplots(figsize=(6.4, 4.6), constrained_layout=True)
    pts = [c for c in result.candidates if c.force_bound is not None and c.rate is not None]
    meet = [c for c in pts if c.meets]
    miss = [c for c in pts if not c.meets]
    if miss:
        ax.plot([c.rate for c in miss], [c.force_bound for c in miss], "o", mfc="none", color="0.45",
                label="tune candidates (miss)")
    if meet:
        ax.plot([c.rate for c in meet], [c.force_bound for c in meet], "o", color="tab:blue",
                label="tune candidates (meet)")
    c = result.chosen
    if c is not None and c.force_bound is not None and c.rate is not None:
        ax.plot([c.rate], [c.force_bound], "*", ms=16, color="tab:green", label=f"chosen ({c.label})", zorder=5)
    d = result.rules
    if d is not None and d.force_bound is not None and d.rate is not None:
        ax.plot([d.rate], [d.force_bound], "s", ms=9, color="tab:red", label="section 2.4 design", zorder=4)
    if r.force_max is not None:
        ax.axhline(r.force_max, color="k", lw=0.8, ls="--", label=f"force_max = {r.force_max:g} N")
    if r.rate_min is not None:
        ax.axvline(r.rate_min, color="k", lw=0.8, ls=":", label=f"rate_min = {r.rate_min:g} 1/s")
    left = sum(1 for x in (*result.candidates, *(() if d is None else (d,))) if x.force_bound is None or x.rate is None)
    ax.set_yscale("log")
    ax.set_xlabel("certified rate [1/s]")
    ax.set_ylabel(f"certified force bound [N] (impacts up to {r.impact_velocity:g} m/s)")
    ax.set_title(f"tune {result.spec.name}: {len(pts)} certified candidates"
                 + (f" ({left} without a certified bound or rate)" if left > 0 else ""), fontsize=10)
    ax.legend(fontsize=8)
    out = save_figure(fig, path)
    plt.close(fig)
    return out

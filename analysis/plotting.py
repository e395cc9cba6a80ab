"""Figures of a trajectory (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hybrid import EventKind, Trajectory

__all__ = ["plot_trajectory"]


def plot_trajectory(traj: Trajectory, path: str | Path, *, points: int = 4000) -> Path:
    """Force, velocity and phase plane of ``traj`` with its events, written as PNG, SVG or PDF by the
    extension of ``path`` (:func:`analysis.outputs.save_figure`).

    See Also
    --------
    hybrid.simulate : The run it draws.
    hybrid.Trajectory.sample : The samples it plots.

    Examples
    --------
    >>> from analysis import plot_trajectory
    >>> from hybrid import load_scenario, simulate
    >>> path = plot_trajectory(simulate(load_scenario("example:paper_mass")), "paper_mass.png")
    >>> path.name, path.stat().st_size > 0
    ('paper_mass.png', True)
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, traj.scenario.duration, points)
    t = np.union1d(t, [e.t for e in traj.events])
    s = traj.sample(t)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
    ax = axes[0]
    ax.plot(t * 1e3, s["force"], lw=1.2, label="contact force")
    if traj.scenario.feedforward_law:
        ax.plot(t * 1e3, s["feedforward"], lw=1.0, ls="--", label="feedforward")
    ax.plot([p.t * 1e3 for p in traj.peaks], [p.force for p in traj.peaks], "v", ms=5, label="peaks")
    if traj.sliding is not None:
        ax.axvline(traj.sliding.t * 1e3, color="r", lw=0.8, ls=":", label="sliding starts")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=8)
    ax = axes[1]
    ax.plot(t * 1e3, s["velocity"], lw=1.2)
    for e in traj.events:
        if e.kind is EventKind.SWITCH:
            ax.axvline(e.t * 1e3, color="0.8", lw=0.5, zorder=0)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("velocity [m/s]")
    ax = axes[2]
    ax.plot(s["position"] * 1e3, s["velocity"], lw=1.0)
    ev = [e for e in traj.events if e.kind is EventKind.SWITCH]
    ax.plot([e.position * 1e3 for e in ev], [e.velocity for e in ev], ".", ms=4, label="switches")
    ax.set_xlabel("position [mm]")
    ax.set_ylabel("velocity [m/s]")
    ax.set_title("phase plane")
    ax.legend(fontsize=8)
    from .outputs import save_figure

    try:
        return save_figure(fig, path)  # png, svg or pdf by the extension of the name as given
    finally:
        plt.close(fig)

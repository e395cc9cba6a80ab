"""The paper's figures (2-6, 8-17) and ours, as PNG with the data as CSV next to each.

Every function takes the output directory, writes ``figNN_*.png`` and ``figNN_*.csv`` and
returns a :class:`Figure` record (paths, caption) for the report.

The CSV columns (:func:`write_csv`) follow the convention of :mod:`analysis.columns`: snake_case
with the unit as suffix, SI symbols in their own case (``time_s``, ``force_m_min_5_N``,
``velocity_m_max_20_m_per_s``), ``_norm`` for a normalised (dimensionless) quantity. Every value
in a legend carries its unit (``m_min = 5 kg``, ``ff_max = 1200 N``).
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hybrid import FeedforwardSwitching, MassSwitching, Trajectory, simulate

from .columns import check_columns, column
from .studies import ReboundRow, ellipse, paper_case, quadrant_switching_portrait

__all__ = ["Figure", "write_csv", "force_cases", "phase_ellipses", "quadrant_portrait", "feedforward_policy",
           "rebound_figure", "sliding_phase_plane", "certified_decay", "noise_figure", "PAPER_FORCE_CASES",
           "box_map", "sampled_box_figure", "arm_payload_figure"]


@dataclass(frozen=True)
class Figure:
    """A written figure: its PNG, its CSV and a caption."""

    name: str
    png: Path
    csv: Path
    caption: str


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_csv(path: Path, columns: dict[str, Sequence[float]]) -> Path:
    """Columns of equal length (padded with empty cells) as CSV.

    The names must follow :mod:`analysis.columns` (snake_case, the unit as suffix: ``time_s``,
    ``force_N``, ``velocity_m_per_s``); :func:`analysis.columns.check_columns` raises otherwise.
    """
    names = check_columns(columns)
    n = max(len(c) for c in columns.values())
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for i in range(n):
            w.writerow([f"{columns[k][i]:.12g}" if i < len(columns[k]) else "" for k in names])
    return path


def _save(fig, out: Path, stem: str, name: str, title: str, columns: dict[str, Sequence[float]]) -> Figure:
    """Write ``stem.png`` and its data ``stem.csv``, close the figure, return its record."""
    plt = _plt()
    png = out / f"{stem}.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return Figure(name, png, write_csv(out / f"{stem}.csv", columns), " ".join(title.split()))  # one line


_MARKERS = ["-", "o", "x", "D", "s"]


def _plot_cases(ax, t: np.ndarray, series: list[tuple[str, np.ndarray]], markevery: int) -> None:
    for i, (label, y) in enumerate(series):
        style = _MARKERS[i % len(_MARKERS)]
        if style == "-":
            ax.plot(t, y, "-", lw=1.4, label=label)
        else:
            ax.plot(t, y, "-", lw=0.8, marker=style, markevery=markevery, ms=4, mfc="none", label=label)


def _case(letter: str, param: str, value: float, unit: str, law) -> tuple[str, object, str]:
    """``(legend label with the unit, law, CSV column)`` of one case of Figs. 5, 6, 9, 13."""
    return f"{letter}) {param} = {value:g} {unit}", law, column(f"force {param} {value:g}", "N")


PAPER_FORCE_CASES = {
    "fig05": ("Fig. 5: force when switching m_min (m_max = 10 kg)",
              [_case("a", "m_min", 10, "kg", MassSwitching(10.0, 10.0)),
               _case("b", "m_min", 5, "kg", MassSwitching(5.0, 10.0)),
               _case("c", "m_min", 1, "kg", MassSwitching(1.0, 10.0))]),
    "fig06": ("Fig. 6: force when switching m_max (m_min = 10 kg)",
              [_case("a", "m_max", 10, "kg", MassSwitching(10.0, 10.0)),
               _case("b", "m_max", 20, "kg", MassSwitching(10.0, 20.0)),
               _case("c", "m_max", 50, "kg", MassSwitching(10.0, 50.0))]),
    "fig09": ("Fig. 9: force when switching ff_max (ff_min = 1000 N)",
              [_case("a", "ff_max", 1000, "N", FeedforwardSwitching(1000.0, 1000.0)),
               _case("b", "ff_max", 1200, "N", FeedforwardSwitching(1000.0, 1200.0)),
               _case("c", "ff_max", 2000, "N", FeedforwardSwitching(1000.0, 2000.0))]),
    "fig13": ("Fig. 13: force when switching ff_min (ff_max = 1000 N)",
              [_case("a", "ff_min", 1000, "N", FeedforwardSwitching(1000.0, 1000.0)),
               _case("b", "ff_min", 800, "N", FeedforwardSwitching(800.0, 1000.0)),
               _case("c", "ff_min", 600, "N", FeedforwardSwitching(600.0, 1000.0))]),
}
"""Per figure: its title and its cases ``(legend label, switching law, CSV column)``."""


def force_cases(out: Path, name: str, *, duration: float = 0.5, points: int = 5001) -> tuple[Figure, dict]:
    """Figs. 5, 6, 9, 13: the contact force of the paper's cases. Returns the trajectories too."""
    plt = _plt()
    title, cases = PAPER_FORCE_CASES[name]
    t = np.linspace(0.0, duration, points)
    trajs = {label: simulate(paper_case(law, duration=duration)) for label, law, _ in cases}
    series = [(label, trajs[label].sample(t)["force"]) for label, _, _ in cases]
    fig, ax = plt.subplots(figsize=(7.5, 4.2), constrained_layout=True)
    _plot_cases(ax, t * 1e3, series, markevery=points // 60)
    for label, traj in trajs.items():
        if traj.sliding is not None:
            ax.annotate(f"sliding ({label.split(')')[0]})", (traj.sliding.t * 1e3, traj.sliding.force),
                        xytext=(10, 18), textcoords="offset points", arrowprops={"arrowstyle": "->"}, fontsize=8)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("contact force [N]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    cols = {"time_s": t, **{col: y for (_, _, col), (_, y) in zip(cases, series, strict=True)}}
    return _save(fig, out, f"{name}_force", name, title, cols), trajs


def phase_ellipses(out: Path) -> list[Figure]:
    """Figs. 2-3: phase ellipses (26)-(30) for three energies, stiffness above / below the mass."""
    plt = _plt()
    figs = []
    for name, k, m, title, size in (
            ("fig02", 4.0, 1.0, "Fig. 2: stiffness higher than the mass (k = 4, m = 1)", (5.2, 4.6)),
            ("fig03", 1.0, 4.0, "Fig. 3: mass higher than the stiffness (k = 1, m = 4)", (6.4, 3.8))):  # wide
        fig, ax = plt.subplots(figsize=size, constrained_layout=True)
        cols = {}
        for E in (0.5, 1.0, 2.0):
            x, v = ellipse(E, k, m)
            ax.plot(x, v, label=f"E = {E:g} (normalised)")
            cols[column(f"position energy {E:g} norm")], cols[column(f"velocity energy {E:g} norm")] = x, v
        ax.set_xlabel("position x (normalised)")
        ax.set_ylabel("velocity xdot (normalised)")
        ax.set_aspect("equal")
        ax.axhline(0, color="0.7", lw=0.5)
        ax.axvline(0, color="0.7", lw=0.5)
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=8)
        figs.append(_save(fig, out, f"{name}_ellipses", name, title, cols))
    return figs


def quadrant_portrait(out: Path) -> Figure:
    """Fig. 4: quadrant switching of mass and stiffness makes a conservative system dissipative."""
    plt = _plt()
    x, v, crossings = quadrant_switching_portrait(4.0, 1.0, 4.0, 1.0, 0.0, 0.1)
    title = ("Fig. 4: high mass and low stiffness in the even quadrants (k = 1, m = 4),\n"
             "the opposite in the odd ones (k = 4, m = 1); start (0, 0.1)")  # the caption is one line (_save)
    fig, ax = plt.subplots(figsize=(5.6, 4.8), constrained_layout=True)
    ax.plot(x, v, lw=1.2)
    ax.plot([c[0] for c in crossings], [c[1] for c in crossings], "o", ms=4, label="axis crossings")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.axvline(0, color="0.7", lw=0.5)
    ax.set_xlabel("position x (normalised)")
    ax.set_ylabel("velocity xdot (normalised)")
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=8)
    return _save(fig, out, "fig04_quadrant_switching", "fig04", title, {"position_norm": x, "velocity_norm": v})


def feedforward_policy(out: Path, name: str, policy: str, title: str, *, duration: float = 0.5,
                       points: int = 5001) -> tuple[Figure, Trajectory]:
    """Figs. 10-12: force and feedforward for ff 1000/1200 N under a sliding policy."""
    plt = _plt()
    traj = simulate(paper_case(FeedforwardSwitching(1000.0, 1200.0, policy), duration=duration))
    t = np.union1d(np.linspace(0.0, duration, points), [e.t for e in traj.events])
    s = traj.sample(t)
    fig, ax = plt.subplots(figsize=(7.5, 4.2), constrained_layout=True)
    ax.plot(t * 1e3, s["force"], "--", lw=1.2, label="contact force")
    ax.plot(t * 1e3, s["feedforward"], "-", lw=1.2, label="feedforward")
    if traj.sliding is not None:
        ax.axvline(traj.sliding.t * 1e3, color="r", lw=0.8, ls=":", label=f"sliding from {traj.sliding.t*1e3:.1f} ms")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("force [N]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    cols = {"time_s": t, "force_N": s["force"], "feedforward_N": s["feedforward"]}
    return _save(fig, out, name, name.split("_")[0], title, cols), traj


def rebound_figure(out: Path, name: str, rows: list[ReboundRow], title: str, unit: str) -> Figure:
    """Figs. 14-17: velocity from the contact loss at -0.1 m/s to the next impact."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.2, 4.2), constrained_layout=True)
    cols: dict[str, Sequence[float]] = {}
    for i, r in enumerate(rows):
        hit = r.return_time_sim
        t = np.linspace(0.0, hit, 400)
        v = r.trajectory.sample(t)["velocity"]
        style = _MARKERS[i % len(_MARKERS)]
        label = f"{r.label} = {r.parameter:g} {unit}: impact {r.impact_velocity_sim:.4f} m/s"
        if style == "-":
            ax.plot(t * 1e3, v, "-", lw=1.4, label=label)
        else:
            ax.plot(t * 1e3, v, "-", lw=0.8, marker=style, markevery=40, ms=4, mfc="none", label=label)
        cols[column(f"time {r.label} {r.parameter:g}", "s")] = t
        cols[column(f"velocity {r.label} {r.parameter:g}", "m/s")] = v
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_xlabel("time since the contact loss [ms]")
    ax.set_ylabel("velocity [m/s]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7)
    return _save(fig, out, name, name.split("_")[0], title, cols)


def sliding_phase_plane(out: Path, traj: Trajectory) -> Figure:
    """Ours: the Fig. 9b run on the phase plane, with the sliding band of law (56)."""
    plt = _plt()
    sc = traj.scenario
    law = sc.feedforward_law
    K = sc.impedance.stiffness + sc.environment.stiffness
    t = np.union1d(np.linspace(0.0, sc.duration, 8001), [e.t for e in traj.events])
    s = traj.sample(t)
    fig, ax = plt.subplots(figsize=(6.4, 4.6), constrained_layout=True)
    ax.plot(s["position"] * 1e3, s["velocity"], lw=1.0, label="trajectory")
    lo, hi = law.ff_min / K, law.ff_max / K  # K_d = 0, x_e = 0: force between ff_min and ff_max
    ax.plot([lo * 1e3, hi * 1e3], [0, 0], lw=5, alpha=0.4, color="r", label="sliding band (rest points)")
    if traj.sliding is not None:
        ax.plot(traj.sliding.position * 1e3, 0, "k*", ms=10, label=f"caught at t = {traj.sliding.t*1e3:.1f} ms")
    ax.set_xlabel("position [mm]")
    ax.set_ylabel("velocity [m/s]")
    title = "Sliding regime of law (56) on the phase plane (ff 1000/1200 N, Fig. 9b)"
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    cols = {"time_s": t, "position_m": s["position"], "velocity_m_per_s": s["velocity"]}
    return _save(fig, out, "sliding_phase_plane", "sliding", title, cols)


def certified_decay(out: Path, cert_doc: dict, traj: Trajectory) -> Figure:
    """Ours: the certified Lyapunov function along the paper's mass run, against the
    certified bound ``V(0) exp(-2 alpha t)`` and the exact rate of the half-cycle map."""
    from proofs import lyapunov_value

    plt = _plt()
    sc = traj.scenario
    w_K = np.sqrt((sc.impedance.stiffness + sc.environment.stiffness) / cert_doc["m_min"])
    t = np.linspace(0.0, sc.duration, 4001)[1:]
    s = traj.sample(t)
    V = lyapunov_value(cert_doc["lyapunov"], float(w_K), s["velocity"], s["acceleration"])
    alpha = cert_doc["alpha_normalized"] * w_K
    bound = V[0] * np.exp(-2 * alpha * (t - t[0]))
    exact = V[0] * np.exp(-2 * cert_doc["exact_rate"] * (t - t[0]))
    fig, ax = plt.subplots(figsize=(7.2, 4.2), constrained_layout=True)
    ax.semilogy(t * 1e3, V, lw=1.2, label="V along the run (certificate)")
    ax.semilogy(t * 1e3, bound, "--", label=f"certified bound, alpha = {alpha:.3f} 1/s")
    source = cert_doc["exact_rate_source"]
    ax.semilogy(t * 1e3, exact, ":", label=f"exact rate {cert_doc['exact_rate']:.3f} 1/s ({source})")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("V (normalised)")
    title = "Energy decay of the mass-switched run (m 10/20 kg) with the certified rate"
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    cols = {"time_s": t, "lyapunov_norm": V, "certified_bound_norm": bound, "exact_rate_envelope_norm": exact}
    return _save(fig, out, "certified_decay", "decay", title, cols)


def noise_figure(out: Path, t: np.ndarray, ideal: np.ndarray, noisy_mean: np.ndarray, noisy_lo: np.ndarray,
                 noisy_hi: np.ndarray, no_switch: np.ndarray, seeds: int, bandwidth: float) -> Figure:
    """Fig. 8: force of the ideal switched run, the noisy runs (mean and spread over seeds),
    and the unswitched run."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.2), constrained_layout=True)
    ax.plot(t * 1e3, ideal, "-", lw=1.3, label="ideal (no noise), m 10/20 kg")
    ax.fill_between(t * 1e3, noisy_lo, noisy_hi, alpha=0.3, color="C1", label=f"noise, min-max over {seeds} seeds")
    ax.plot(t * 1e3, noisy_mean, "x", ms=3, markevery=max(1, len(t) // 80), color="C1",
            label=f"noise {bandwidth/1e6:g} MHz, mean")
    ax.plot(t * 1e3, no_switch, ":", lw=1.2, label="no switching (10 kg)")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("contact force [N]")
    title = f"Fig. 8: accelerometer noise (ADXL330 z, {bandwidth / 1e6:g} MHz) on the mass switching"
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    cols = {"time_s": t, "force_ideal_N": ideal, "force_noisy_mean_N": noisy_mean, "force_noisy_min_N": noisy_lo,
            "force_noisy_max_N": noisy_hi, "force_no_switching_N": no_switch}
    return _save(fig, out, "fig08_noise", "fig08", title, cols)


def box_map(doc: dict, path: str | Path) -> Path:
    """The map of a box certificate of the sampled loop (``sampled-piecewise-quadratic-box``): the box
    in ``log K_e`` x ``B_e``, each certified cell coloured by its certified rate [1/s], each uncertified
    cell hatched (``xx`` where it diverges in simulation, ``//`` where it is not certified at the
    minimum width), with the box's rate and certified fraction in the title. Written with
    :func:`analysis.outputs.save_figure` (the format of the extension)."""
    from matplotlib.colors import Normalize
    from matplotlib.patches import Rectangle
    from matplotlib.ticker import FuncFormatter, NullFormatter

    from .outputs import save_figure

    plt = _plt()
    from fractions import Fraction

    def span(pair: list) -> tuple[float, float]:
        return float(Fraction(pair[0])), float(Fraction(pair[1]))

    cells = doc["cells"]
    rates = [c["rate"] for c in cells if c["status"] == "certified"]
    norm = Normalize(vmin=min(rates), vmax=max(rates) if max(rates) > min(rates) else min(rates) * 1.01) if rates \
        else None
    cmap = plt.get_cmap("viridis")
    fig, ax = plt.subplots(figsize=(7.2, 4.4), constrained_layout=True)
    kb, bb = doc["environment_box"]["stiffness"], doc["environment_box"]["damping"]
    flat = bb[0] == bb[1]
    for c in cells:
        (k0, k1), (b0, b1) = span(c["stiffness"]), span(c["damping"])
        if flat:
            b0, b1 = 0.0, 1.0
        if c["status"] == "certified":
            ax.add_patch(Rectangle((k0, b0), k1 - k0, b1 - b0, facecolor=cmap(norm(c["rate"])), edgecolor="white",
                                   lw=0.4))
        else:
            hatch = "xx" if c["reason"].startswith("diverges") else "//"
            ax.add_patch(Rectangle((k0, b0), k1 - k0, b1 - b0, facecolor="0.85", edgecolor="0.3", hatch=hatch,
                                   lw=0.4))
    ax.set_xscale("log")
    ax.set_xlim(kb[0], kb[1])
    ticks = np.geomspace(kb[0], kb[1], 5)
    ax.set_xticks(ticks)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:.4g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_ylim(*((0.0, 1.0) if flat else bb))
    ax.set_xlabel("environment stiffness K_e [N/m] (log)")
    ax.set_ylabel(f"B_e = {bb[0]:g} N s/m (a point)" if flat else "environment damping B_e [N s/m]")
    if flat:
        ax.set_yticks([])
    if norm is not None:
        bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax)
        bar.set_label("certified rate sigma of the cell [1/s]")
    from matplotlib.patches import Patch

    handles = [Patch(facecolor="0.85", hatch="xx", label="not certified: diverges in simulation"),
               Patch(facecolor="0.85", hatch="//", label="not certified at the minimum width")]
    if any(c["status"] != "certified" for c in cells):
        ax.legend(handles=handles, fontsize=8, loc="upper left")
    rate = "none" if doc.get("rate") is None else f"{doc['rate']:.4g} 1/s"
    ax.set_title(f"Sampled loop at {doc['sample_rate']:g} Hz, robot {doc['robot_mass']:g} kg: {len(cells)} cells, box "
                 f"rate {rate},\ncertified part >= {doc['covered_fraction']:.4g} of the area in log K_e x B_e",
                 fontsize=9)
    out = save_figure(fig, path)
    plt.close(fig)
    return out


def sampled_box_figure(out: Path, doc: dict) -> Figure:
    """Ours: the map of a box certificate of the sampled loop (:func:`box_map`) as a report figure,
    with its cells as CSV (bounds, status, certified rate)."""
    from fractions import Fraction

    png = box_map(doc, out / "sampled_box_map.png")
    cells = doc["cells"]

    def bound(c: dict, key: str, i: int) -> float:
        return float(Fraction(c[key][i]))

    cols = {"stiffness_lo_N_per_m": [bound(c, "stiffness", 0) for c in cells],
            "stiffness_hi_N_per_m": [bound(c, "stiffness", 1) for c in cells],
            "damping_lo_N_s_per_m": [bound(c, "damping", 0) for c in cells],
            "damping_hi_N_s_per_m": [bound(c, "damping", 1) for c in cells],
            "certified_norm": [float(c["status"] == "certified") for c in cells],
            "rate_per_s": [c.get("rate") if c.get("rate") is not None else float("nan") for c in cells]}
    title = (f"Certificate of the sampled loop ({doc['sample_rate']:g} Hz, robot {doc['robot_mass']:g} kg) over "
             f"an environment box: {len(cells)} cells, box rate {doc.get('rate')} 1/s, certified part >= "
             f"{doc['covered_fraction']:.4g}")
    return Figure("sampled_box_map", png, write_csv(out / "sampled_box_map.csv", cols), title)


def _against_payload(out: Path, series: dict[str, list[dict]], arm: tuple[str, str, str, float],
                     loop: tuple[str, str, str], ylabel: str, title: str, stem: str) -> Figure:
    """One quantity of the arm and of its 1-DOF loop against the payload, per robot: ``arm`` = (row key,
    legend, CSV column stem, plot scale), ``loop`` = (row key, legend, CSV column stem)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.2), constrained_layout=True)
    cols: dict[str, list[float]] = {}
    (a_key, a_label, a_col, scale), (l_key, l_label, l_col) = arm, loop
    for i, (robot, rows) in enumerate(series.items()):
        pct = [100 * r["fraction"] for r in rows]
        ax.plot(pct, [scale * r[a_key] for r in rows], "o-", color=f"C{i}", label=f"{robot} {a_label}")
        ax.plot(pct, [scale * r[l_key] for r in rows], "x--", color=f"C{i}", label=f"{robot}: {l_label}")
        cols[f"payload_{robot}_norm"] = [r["fraction"] for r in rows]  # of lambda(q0)
        cols[a_col.format(robot=robot)] = [r[a_key] for r in rows]
        cols[l_col.format(robot=robot)] = [r[l_key] for r in rows]
    ax.set_xlabel("payload unknown to the controller [% of lambda(q0)]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, out, stem, stem, title, cols)


def arm_sliding_figure(out: Path, series: dict[str, list[dict]]) -> Figure:
    """The sliding onset of the continuous arm (law 56) against the payload, and of the equivalent 1-DOF
    loop (masses over the normal gain, the weight as feedforward), per robot (:mod:`analysis.arm_study`)."""
    return _against_payload(
        out, series, ("onset_s", "(Pinocchio)", "onset_{robot}_s", 1e3),
        ("equivalent_onset_s", "1-DOF loop, masses / gain, weight as feedforward", "onset_1dof_{robot}_s"),
        "onset of the sliding regime on xdot = 0 [ms]",
        "Continuous arm, law (56): the sliding onset against a payload the controller does not know", "arm_sliding")


def arm_payload_figure(out: Path, series: dict[str, list[dict]]) -> Figure:
    """The first force peak of the sampled arm against the payload, and of the 1-DOF loop with the
    masses over the normal gain, per robot (:mod:`analysis.arm_study`)."""
    return _against_payload(
        out, series, ("peak_N", "(Pinocchio, sampled)", "peak_{robot}_N", 1.0),
        ("scaled_peak_N", "1-DOF loop, masses / normal gain", "peak_scaled_1dof_{robot}_N"),
        "first force peak [N]", "Arm at 1 kHz: the first force peak against a payload the controller does not know",
        "arm_payload")

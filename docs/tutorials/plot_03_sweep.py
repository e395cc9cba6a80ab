"""
Sweep a design space
====================

Which pair ``(ff_min, ff_max)`` of the feedforward law (56) limits the force peaks without
falling into a sliding regime, and how fast does the contact settle? :func:`analysis.sweep.sweep`
varies a base scenario at dotted keys over linear grids, runs every parameter set as columns
through :func:`hybrid.simulate_grid` (the compiled engine of :func:`hybrid.simulate`, run over the
rows in parallel) and computes the metrics of
:data:`analysis.sweep.METRICS` -- what ``impswitch sweep`` writes as ``sweep.csv`` and heatmaps.
"""

# %%
# The grid
# --------
# The base is Fig. 9b (``ff_min = 1000``, ``ff_max = 1200 N``). :func:`analysis.sweep.parse_vary`
# reads the ``--vary KEY=START:STOP:NUM`` syntax of the command line against the base's keys.
import time

import matplotlib.pyplot as plt
import numpy as np

from analysis.sweep import METRICS, parse_vary, sweep
from hybrid import load_scenario

base = load_scenario("example:fig09b_ffmax1200")
keys = base.to_dict()
axes = [parse_vary("switching.feedforward.max=1000:2000:41", keys),
        parse_vary("switching.feedforward.min=500:1000:21", keys)]
metrics = ["first_peak", "sliding_time", "settling_time", "final_force_error"]
print({m: METRICS[m] for m in metrics})

start = time.perf_counter()
result = sweep(base, axes, metrics=metrics, progress=False)
assert len(result.status) == 41 * 21 and set(result.status) == {"ok"}
print(f"{len(result.status)} parameter sets in {time.perf_counter() - start:.2f} s; "
      f"statuses: {sorted(set(result.status))}")

# %%
# The same chunks run in local processes (``--workers N``) or on a dask cluster
# (``--dask tcp://scheduler:8786``) give the same rows, byte for byte:
parallel = sweep(base, axes, metrics=metrics, progress=False, workers=2, chunk_size=256)
assert parallel.csv_text() == result.csv_text()
print("CSV identical with 2 worker processes:", parallel.csv_text() == result.csv_text())
print(result.csv_text().splitlines()[0])
print(result.csv_text().splitlines()[1])

# %%
# Heatmaps
# --------
# :meth:`analysis.sweep.SweepResult.grid` reshapes a metric to the grid. The first force peak
# does not depend on ``ff_max`` (law (56) acts only after the first velocity reversal) and
# rises with ``ff_min`` (the feedforward while the robot presses in); the sliding regime starts
# earlier the wider the band; grey cells have no value (no sliding regime in 0.5 s: the
# narrowest bands, at most 50 N wide).
peaks = result.grid("first_peak")
assert np.allclose(peaks, peaks[:1, :], rtol=1e-12)  # the same along the ff_max axis
assert np.all(np.diff(peaks[0]) > 0)  # rises with ff_min
onset = result.grid("sliding_time")
caught = np.isfinite(onset)
assert np.all(np.diff(onset, axis=0)[caught[1:] & caught[:-1]] <= 0)  # earlier as ff_max grows
assert np.all(np.diff(onset, axis=1)[caught[:, 1:] & caught[:, :-1]] >= 0)  # later as ff_min grows
band = axes[0].values[:, None] - axes[1].values[None, :]
assert (~caught).any() and np.all(band[~caught] <= 50.0)  # the grey cells: the narrowest bands
f0, f1 = axes[0].values, axes[1].values
extent = (f0[0], f0[-1], f1[0], f1[-1])
fig, axs = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
cmap = plt.get_cmap("viridis").with_extremes(bad="0.85")
for ax, metric, scale, unit in ((axs[0], "first_peak", 1.0, "N"), (axs[1], "sliding_time", 1e3, "ms"),
                                (axs[2], "settling_time", 1e3, "ms")):
    data = np.ma.masked_invalid(result.grid(metric).T * scale)
    image = ax.imshow(data, origin="lower", aspect="auto", extent=extent, cmap=cmap, interpolation="nearest")
    fig.colorbar(image, ax=ax, label=f"{metric} [{unit}]")
    ax.set_xlabel(axes[0].label)
    ax.set_ylabel(axes[1].label)
    ax.set_title(metric)
plt.show()

# %%
# A certified rate over the mass law's design space
# -------------------------------------------------
# The metric ``certified_rate`` [1/s] is the decay rate proved by a piecewise-quadratic Lyapunov
# function of the contact dynamics (the certificate of ``impswitch certify``, exactly re-checked),
# where that certificate applies (law (39) or no switching; NaN elsewhere, with the reason in
# ``certified_rate_note``). One compiled cvxpy problem serves the whole grid; each point is an
# LMI bisection, so this grid is kept small.
mass_base = load_scenario("example:paper_mass")
mass_keys = mass_base.to_dict()
mass_axes = [parse_vary("switching.mass.max=10:50:5", mass_keys), parse_vary("environment.damping=0:100:3", mass_keys)]
start = time.perf_counter()
rates = sweep(mass_base, mass_axes, metrics=["certified_rate", "settling_time"], progress=False)
certified = rates.grid("certified_rate")
assert set(rates.notes) == {"certified: ideal loop, contact dynamics, 16 sectors"} and np.isfinite(certified).all()
assert np.all(np.diff(certified, axis=0) > 0)  # a larger m_max speeds up the certified decay (title below)
print(f"{len(rates.status)} certificates in {time.perf_counter() - start:.1f} s; notes: {sorted(set(rates.notes))}")

fig, ax = plt.subplots(figsize=(6.5, 4), constrained_layout=True)
for j, damping in enumerate(mass_axes[1].values):
    ax.plot(mass_axes[0].values, rates.grid("certified_rate")[:, j], "o-", label=f"B_e = {damping:g} N s/m")
ax.set_xlabel(mass_axes[0].label + " (m_min = 10 kg)")
ax.set_ylabel("certified decay rate [1/s]")
ax.set_title("a larger m_max speeds up the certified decay")
ax.legend(fontsize=8)
plt.show()

# %%
# From the command line the first grid is::
#
#     impswitch sweep examples/fig09b_ffmax1200.toml \
#         --vary switching.feedforward.max=1000:2000:41 --vary switching.feedforward.min=500:1000:21 \
#         --metric first_peak --metric sliding_time --metric settling_time --workers 2 --out sweep_ff

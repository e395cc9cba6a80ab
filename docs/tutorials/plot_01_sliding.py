"""
Check my parameter set for sliding
==================================

The feedforward law (56) switches ``ff`` between ``ff_min`` and ``ff_max`` where the velocity
changes sign. At such an instant the paper's condition (63) (``xdot`` from + to -) or (68)
(from - to +) predicts whether the state is caught on the surface ``xdot = 0``: a *sliding
regime*, in which the robot stops at a force that is neither reference. This tutorial takes a
parameter set, runs the exact hybrid simulation, and puts the analytic prediction beside the
Filippov verdict computed from the vector fields at every switching instant -- what
``impswitch sliding`` prints, here from Python.
"""

# %%
# A parameter set
# ---------------
# The paper's set of section 3.2.1 (``M_d = 10 kg``, ``B_d = 10 N s/m``, ``K_d = 0``,
# ``K_e = 1e5 N/m``, ``B_e = 10 N s/m``, impact at ``t = 0`` from rest on the surface) with the
# feedforward switched between 1000 and 1200 N, policy ``allow`` (Fig. 10). The same scenario is
# embedded as ``example:fig10_allow``; here it is built from the dict of its TOML tables, as
# :func:`hybrid.scenario_from_dict` validates it (an invalid field raises
# :class:`hybrid.ScenarioError` naming it).
from pprint import pprint

import matplotlib.pyplot as plt
import numpy as np

from hybrid import (
    EventKind,
    build_automaton,
    feedforward_sliding_margin,
    load_scenario,
    scenario_from_dict,
    simulate,
    switch_verdict,
)

mine = scenario_from_dict({
    "impedance": {"mass": 10.0, "damping": 10.0, "stiffness": 0.0, "feedforward": 1000.0},
    "environment": {"stiffness": 1.0e5, "damping": 10.0, "surface": 0.0, "contact": "linear"},
    "switching": {"feedforward": {"min": 1000.0, "max": 1200.0, "sliding": "allow"}},
    "simulation": {"duration": 0.5},
})
assert mine == load_scenario("example:fig10_allow")
pprint(mine.to_dict(), width=88, sort_dicts=False)

# %%
# Simulate, and compare the two verdicts
# ---------------------------------------
# :func:`hybrid.simulate` isolates every event exactly (closed-form modes, no time step). Each
# switching event carries the paper's analytic prediction (``predicted_sliding``, with the
# equation that made it) and the Filippov verdict (``filippov_sliding``).
# :func:`hybrid.switch_verdict` recomputes both from the automaton alone, and
# :func:`hybrid.feedforward_sliding_margin` gives the number behind (63)/(68): ``M_d xddot`` just
# after the switch, ``ff_after - K_d x - f``. The state slides when that acceleration points back
# to the side it came from.
traj = simulate(mine)
auto = build_automaton(mine)
print(f"{'t [ms]':>9} {'dir':>4} {'force [N]':>10} {'ff after':>9} {'margin [N]':>11} "
      f"{'analytic':>14} {'Filippov':>9}")
rows = []
for e in traj.events:
    if e.kind is not EventKind.SWITCH:
        continue
    side_before = -e.direction  # a crossing: the guard's sign before is the opposite of after
    verdict = switch_verdict(auto, e.mode_before, e.surface, e.position, e.velocity, side_before,
                             frozenset({e.surface}))
    margin = feedforward_sliding_margin(verdict.nominal_after.feedforward, e.position,
                                        mine.impedance.stiffness, e.force)
    assert (verdict.predicted, verdict.equation, verdict.filippov) == (
        e.predicted_sliding, e.predicted_by, e.filippov_sliding)
    rows.append((e.t, e.force, verdict.predicted, verdict.filippov, side_before))
    word = "SLIDING" if verdict.predicted else "crossing"
    print(f"{e.t * 1e3:9.4f} {'+-' if side_before > 0 else '-+':>4} {e.force:10.3f} "
          f"{verdict.nominal_after.feedforward:9.1f} {margin:11.3f} {word + ' ' + verdict.equation:>14} "
          f"{'SLIDING' if verdict.filippov else 'crossing':>9}")
assert traj.sliding is not None and traj.sliding.t == rows[-1][0]  # the regime starts at the last switch
assert [predicted for _, _, predicted, _, _ in rows] == [False] * (len(rows) - 1) + [True]
print("sliding regime:", traj.sliding)

# %%
# The regime starts at the last switch, a ``+ -> -`` crossing where the force is *below*
# ``ff_max``: switching to ``ff_max`` pushes the robot back into the environment, while
# ``ff_min`` (on the other side) lets it withdraw, so it stays at rest on ``xdot = 0``. The
# sentence after (63) says sliding happens when the feedforward is *lower* than the force; the
# algebra and the simulation say higher (see :doc:`/findings`).
last = rows[-1]
assert last[2] and last[3] and last[4] > 0 and last[1] < mine.feedforward_law.ff_max  # + -> -, f < ff_max
print(f"caught at t = {last[0] * 1e3:.4f} ms with f = {last[1]:.2f} N < ff_max = {mine.feedforward_law.ff_max:g} N")

# %%
# The run, with the switching instants marked by their verdict:
t = np.linspace(0.0, mine.duration, 4000)
s = traj.sample(t)
fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
ax0.plot(t * 1e3, s["force"], lw=1.2, label="contact force")
ax0.plot(t * 1e3, s["feedforward"], lw=1.0, ls="--", label="feedforward")
for t_sw, f_sw, predicted, _, _ in rows:
    ax0.plot(t_sw * 1e3, f_sw, "o", color="tab:red" if predicted else "tab:green", ms=6)
ax0.plot([], [], "o", color="tab:green", label="switch: crossing")
ax0.plot([], [], "o", color="tab:red", label="switch: sliding")
ax0.set_xlim(0, 250)
ax0.set_xlabel("time [ms]")
ax0.set_ylabel("force [N]")
ax0.set_title("Fig. 10: ff 1000/1200 N, policy allow")
ax0.legend(fontsize=8)
ax1.plot(s["position"] * 1e3, s["velocity"], lw=1.0)
ax1.axhline(0.0, color="0.6", lw=0.6)
ax1.plot(traj.sliding.position * 1e3, 0.0, "o", color="tab:red", label="caught on xdot = 0")
ax1.set_xlabel("position [mm]")
ax1.set_ylabel("velocity [m/s]")
ax1.set_title("phase plane")
ax1.legend(fontsize=8)
plt.show()

# %%
# Which ``ff_max`` is safe?
# -------------------------
# Condition (63) with ``K_d = 0`` reads "sliding iff ``ff_max > f``" at a ``+ -> -`` switch.
# A sweep of ``ff_max`` shows where the regime begins; the prediction and the simulation agree
# at every instant of every run (``impswitch sliding`` exits 1 as soon as a regime occurs). The
# policies ``skip`` and ``readjust-midpoint`` of :class:`hybrid.FeedforwardSwitching` avoid the
# regime (63) instead of entering it. (At ``ff_max = ff_min = 1000 N`` nothing switches and there
# is no regime: no point on the curve. Any band ``ff_max > ff_min`` is entered eventually, since
# the force converges to ``ff`` inside it, but the narrowest ones, ``ff_max`` up to 1050 N, not
# within the run's 0.5 s; a larger band is entered sooner.)
ff_max_values = np.linspace(1000.0, 2000.0, 41)
onset, agree = [], True
for ff_max in ff_max_values:
    doc = mine.to_dict()
    doc["switching"]["feedforward"]["max"] = float(ff_max)
    run = simulate(scenario_from_dict(doc))
    onset.append(np.nan if run.sliding is None else run.sliding.t)
    agree &= all(e.predicted_sliding == e.filippov_sliding for e in run.events if e.kind is EventKind.SWITCH)
assert agree
onset = np.array(onset)
entered = ff_max_values > 1050.0
assert np.isnan(onset[~entered]).all() and np.isfinite(onset[entered]).all()  # none in 0.5 s up to 1050 N
assert np.all(np.diff(onset[entered]) <= 0)  # a larger band is entered sooner
print("analytic and Filippov verdicts agree in every run:", agree)

fig, ax = plt.subplots(figsize=(6, 3.6), constrained_layout=True)
ax.plot(ff_max_values, onset * 1e3, ".-")
ax.set_xlabel("ff_max [N] (ff_min = 1000 N)")
ax.set_ylabel("onset of sliding [ms]")
ax.set_title("sliding onset against ff_max")
plt.show()

"""
Certify my controller over an environment box
=============================================

The environment's stiffness is rarely known. A scenario may give ``environment.stiffness`` and
``environment.damping`` as intervals; :func:`proofs.certify` then searches one piecewise-quadratic
Lyapunov function (LMIs, cvxpy + Clarabel) that proves an exponential decay of the contact
dynamics of the mass law (39) for **every constant environment of the box**, and re-checks the
finished document exactly, in rational arithmetic, before calling it certified.
:func:`proofs.verify_certificate` is that re-check on its own: no solver, well under a second,
what ``impswitch verify`` runs in CI.
"""

# %%
# The scenario and its box
# ------------------------
# ``example:paper_mass_robust`` is the paper's mass case (``m_min = 10``, ``m_max = 20 kg``)
# against any constant ``K_e`` in [1e4, 1e6] N/m and ``B_e`` in [5, 50] N s/m.
# :func:`hybrid.load_scenario_box` returns the scenario at the box's nominal point and the box.
import copy
import dataclasses
import json
import math
import time
from fractions import Fraction

import matplotlib.pyplot as plt
import numpy as np

from hybrid import Environment, load_scenario_box, simulate
from proofs import certify, lyapunov_value, verify_certificate

scenario, box = load_scenario_box("example:paper_mass_robust")
print("box:", box)
print("nominal environment:", scenario.environment)

# %%
# Certify
# -------
# The status maps to the exit code of ``impswitch certify`` (0 certified, 1 infeasible or not
# stable, 3 cannot decide). The summary states what was proved, for which system and box, at
# which rate, beside the exact rate of the worst environment, and what is *not* covered.
start = time.perf_counter()
cert = certify(scenario, box)
assert (cert.status, cert.exit_code, cert.kind) == ("certified", 0, "piecewise-quadratic")
print(f"{cert.status} (exit {cert.exit_code}, kind {cert.kind}) in {time.perf_counter() - start:.1f} s")
print(cert.summary)
doc = cert.document
assert cert.summary.startswith("certified and exactly verified") and "not covered:" in cert.summary
assert 0 < doc["alpha"] <= doc["exact_rate"] and math.isclose(doc["rate_ratio"], doc["alpha"] / doc["exact_rate"])
print(f"alpha = {doc['alpha']:.6g} 1/s, the exact rate of the worst vertex {doc['exact_rate']:.6g} 1/s "
      f"({100 * doc['rate_ratio']:.1f} %), {doc['sectors']} sectors")

# %%
# Verify it exactly, as CI would
# ------------------------------
# The document is plain JSON. The checker trusts none of its problem data: from the document's
# scenario and box it rebuilds the masses, the zeta interval, the vertex matrices, the sectors
# and the jumps, then checks every LMI in rational arithmetic (leading minors). With a scenario
# it also checks that the certificate covers it.
text = json.dumps(doc)
start = time.perf_counter()
check = verify_certificate(json.loads(text), scenario, box)
assert check.ok and check.valid and check.checked > 0
# the exact rate is the document's rational bound; its float "alpha" is that rational rounded toward zero
assert check.rate == Fraction(doc["alpha_lower_bound"]) and 0 < Fraction(doc["alpha"]) <= check.rate
print(f"verified: {check.ok}, {check.checked} exact conditions, {time.perf_counter() - start:.2f} s")
print(f"certified rate >= {check.rate} 1/s exactly, {float(check.rate):.9g} 1/s "
      f"(the document's alpha = {doc['alpha']!r} is this rational rounded toward zero)")

# %%
# A forged certificate fails, naming what is wrong. Here one sector's matrix is scaled down
# (its rational entries and their float copies alike): its decrease condition and the continuity
# of ``V`` at its rays no longer hold exactly.
forged = copy.deepcopy(doc)
sector = forged["lyapunov"]["sectors"][3]
sector["P"] = [[str(Fraction(c) / 2) for c in row] for row in sector["P"]]
sector["P_float"] = [[float(Fraction(c)) for c in row] for row in sector["P"]]
bad = verify_certificate(forged)
assert not bad.ok and not bad.valid and bad.failures
assert any(failure.startswith("sector 3") for failure in bad.failures)  # it names the forged sector
assert any("not continuous" in failure for failure in bad.failures)  # and the broken continuity of V
print(f"verified: {bad.ok}; {len(bad.failures)} failure(s), e.g.:")
for failure in bad.failures[:3]:
    print("  ", failure)

# %%
# And a scenario outside the box is not covered (a stiffer environment than 1e6 N/m):
stiffer = dataclasses.replace(scenario, environment=Environment(5.0e6, 10.0))
outside = verify_certificate(doc, stiffer)
# the certificate itself is valid; what fails is only that it does not cover this scenario
assert not outside.ok and outside.valid and outside.failures
assert all(failure.startswith("SCENARIO:") for failure in outside.failures)
print("covers K_e = 5e6:", outside.failures[:1])

# %%
# The certificate along simulated runs
# ------------------------------------
# In the coordinates ``y = (xdot, xddot / w_K)``, ``w_K = sqrt((K_d + K_e) / m_min)``, the
# function ``V`` is quadratic on each sector of the plane. Along a run in any environment of the
# box, ``V(t) <= V(0) exp(-2 alpha_normalized w_K t)``; the stiffest environments have the
# largest ``w_K``, so every run decays at least as ``exp(-2 alpha t)``, ``alpha`` the physical
# rate of the document (``alpha_normalized`` times the ``w_K`` of the lowest stiffness).
# Simulated at the four corners of the box (:func:`hybrid.simulate`) and measured with
# :func:`proofs.lyapunov_value`:
fig, ax0 = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
t = np.linspace(0.0, scenario.duration, 3000)[1:]
for K_e, B_e in box.vertices:
    run = simulate(dataclasses.replace(scenario, environment=Environment(K_e, B_e)))
    s = run.sample(t)
    w_K = math.sqrt((scenario.impedance.stiffness + K_e) / doc["m_min"])
    V = lyapunov_value(doc["lyapunov"], w_K, s["velocity"], s["acceleration"])
    bound = np.exp(-2.0 * doc["alpha"] * (t - t[0]))
    assert np.all(V / V[0] <= bound * (1 + 1e-9)), (K_e, B_e)  # the certified decay holds at this corner
    ax0.semilogy(t, V / V[0], lw=0.8, label=f"K_e = {K_e:.0e}, B_e = {B_e:g}")
ax0.semilogy(t, np.exp(-2.0 * doc["alpha"] * (t - t[0])), "k--", lw=1.5, label="certified bound exp(-2 alpha t)")
ax0.set_ylim(1e-6, 3)
ax0.set_xlabel("time [s]")
ax0.set_ylabel("V(t) / V(0)")
ax0.set_title("every corner of the box decays at least at alpha")
ax0.legend(fontsize=7)
plt.show()

# %%
# The sectors and a level set of ``V`` (``V(y) = 1``) in the plane: the axes are the switching
# surfaces of law (39), ``m_max`` in the quadrants where ``xdot xddot > 0``.
fig, ax1 = plt.subplots(figsize=(6, 6), constrained_layout=True)
theta = np.linspace(0.0, 2 * np.pi, 2000)
unit = lyapunov_value(doc["lyapunov"], 1.0, np.cos(theta), np.sin(theta))
r = 1.0 / np.sqrt(unit)
ax1.plot(r * np.cos(theta), r * np.sin(theta), lw=1.5, color="k", label="V(y) = 1")
colors = {"m_max": "tab:red", "m_min": "tab:blue"}
for sector in doc["lyapunov"]["sectors"]:
    ray = [float(Fraction(c)) for c in sector["rays"][0]]  # rationals "p/q" in the document
    length = 1.15 * r.max()
    ax1.plot([0, length * ray[0]], [0, length * ray[1]], lw=0.6, color=colors[sector["mode"]])
ax1.plot([], [], color="tab:red", label="ray of an m_max sector")
ax1.plot([], [], color="tab:blue", label="ray of an m_min sector")
ax1.set_aspect("equal")
ax1.set_xlabel("y1 = xdot")
ax1.set_ylabel("y2 = xddot / w_K")
ax1.set_title(f"{doc['sectors']} sectors")
ax1.legend(fontsize=7, loc="lower left")
plt.show()

"""
Choose parameters for my robot
==============================

A robot must press a part with 200 N. The part's stiffness is known only to lie in
``[5e4, 2e5]`` N/m (damping 10 N s/m), the robot reaches it at up to 0.1 m/s, and the contact
force must never exceed 450 N while the contact converges at 5 1/s or faster. Which masses of law
(39) and which damping? :func:`analysis.tune` screens candidates by simulation over the box,
optimises with :func:`scipy.optimize.differential_evolution`, and certifies the best ones: the
answer comes with a certificate that :func:`proofs.verify_certificate` re-checks
(``impswitch tune SPEC.toml`` runs the same from a file, :doc:`../guide/tune`).
"""

# %%
# The spec
# --------
# The tables of a spec file (``docs/guide/tune.md``), here as a dict: the environment box, the
# requirements (a certified force bound for every impact up to 0.1 m/s, a certified rate, the final
# force in a band), and the decision ranges (a number is fixed, ``[lo, hi]`` is searched).
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from analysis import plot_pareto, tune
from analysis.tune_spec import spec_from_dict
from proofs import verify_certificate

spec = spec_from_dict({
    "environment": {"stiffness": [5.0e4, 2.0e5], "damping": 10.0, "contact": "linear"},
    "requirements": {"impact_velocity": 0.1, "force_max": 450.0, "rate_min": 5.0, "final_force": [198.0, 202.0]},
    "decision": {"m_min": [0.5, 10.0], "m_max": [0.5, 30.0], "damping": [20.0, 400.0], "feedforward": 200.0},
    "search": {"maxiter": 4, "popsize": 4, "candidates": 3, "sectors": 8, "grid_stiffness": 3, "grid_velocity": 2},
}, "my robot")

# %%
# Tune
# ----
result = tune(spec)
print(f"screened {result.screened} candidates x {result.grid_points} runs in {result.screen_seconds:.2f} s, "
      f"certified {len(result.candidates)} + section 2.4's design in {result.certify_seconds:.1f} s")
assert result.exit_code == 0, result.reason
c = result.chosen
print(f"chosen: m_min = {c.values['m_min']:.3g} kg, m_max = {c.values.get('m_max', c.values['m_min']):.3g} kg, "
      f"B_d = {c.values['damping']:.3g} N s/m")

# %%
# What is certified
# -----------------
# The chosen certificate is re-checked exactly, from the model, without a solver; its force bound
# and rate meet the spec over the whole box.
assert verify_certificate(c.document).ok
assert c.force_bound <= 450.0 and c.rate >= 5.0
print(f"certified: f <= {c.force_bound:.1f} N for every impact up to 0.1 m/s and every K_e in "
      f"[5e4, 2e5] N/m; rate {c.rate:.2f} 1/s; verify_certificate: ok")

# %%
# The bound holds in every run
# ----------------------------
# Every screening run starts in the bound's initial set (an impact at the surface, up to 0.1 m/s,
# an environment of the box), so no simulated peak may exceed a certified bound.
for cand in (*result.candidates, *([result.rules] if result.rules else [])):
    if cand.force_bound is not None and cand.screening["peak"] is not None:
        assert cand.screening["peak"] <= cand.force_bound
        print(f"{cand.label:11}: simulated peak {cand.screening['peak']:7.1f} N <= certified bound "
              f"{cand.force_bound:9.1f} N, rate {cand.rate:.3g} 1/s, {'meets' if cand.meets else 'misses'} the spec")

# %%
# Section 2.4's rules (``B_d = F / v``, ``M_d`` from eq. 25) give a strongly overdamped contact for the
# same spec; the figure puts its certified bound and rate beside tune's candidates.
print(result.rules_note)
with tempfile.TemporaryDirectory() as tmp:  # plot_pareto writes a file; the page shows it
    image = plt.imread(plot_pareto(result, Path(tmp) / "pareto.png"))
fig, ax = plt.subplots(figsize=(6.4, 4.6))
ax.imshow(image)
ax.axis("off")
plt.show()

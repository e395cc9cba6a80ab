"""
An arm in MuJoCo
================

Section 2.1 of the paper argues that the inverse-dynamics controller of eq. (14) makes a robot
arm behave, along each task axis, exactly as the 1-DOF impedance of eq. (11), so that the rest
of the paper can study one axis. :mod:`hybrid.arm` checks that claim twice on real rigid-body
models (the ``robot`` extra: Pinocchio, example-robot-data, MuJoCo): the arm under eq. (14),
integrated with its own dynamics, against :func:`hybrid.simulate` (*decoupling*), and the same
task in MuJoCo, an independent physics engine with its own import of the URDF and a soft contact
(*cross-check*) -- what ``impswitch arm SCENARIO --mujoco`` runs.
"""

# %%
# The task
# --------
# ``example:arm_planar2`` is a planar two-link arm that approaches a horizontal plane 2.04 mm
# below its end effector at the free speed ``ff / B_d = 0.25 m/s``, impacts, and regulates the
# force at ``ff = 10 N`` with the mass switched by law (39). Its ``[robot]`` table gives the
# robot, the initial configuration, the plane (normal into the environment and a point) and the
# tangential hold; the other tables are a scenario of the normal axis.
import dataclasses
import time

import matplotlib.pyplot as plt
import numpy as np

from hybrid import example_path, simulate_sampled
from hybrid.arm import MujocoSettings, load_arm_task, run_checks

print(example_path("arm_planar2").read_text(encoding="utf-8").split("[impedance]")[0])
task = load_arm_task(example_path("arm_planar2"))
print("robot:", task.robot, "q0 =", task.q0, "plane normal", task.plane.normal, "point", task.plane.point)
print("normal axis:", task.scenario.impedance, task.scenario.switching)

# %%
# Both checks
# -----------
# :func:`hybrid.arm.run_checks` simulates the arm (Pinocchio's dynamics, eq. (14), events on the
# arm's own normal-axis state, modes chosen by the scenario's automaton), the 1-DOF reference,
# and, with :class:`~hybrid.arm.MujocoSettings`, the task in MuJoCo at a time step of 10 us.
start = time.perf_counter()
result = run_checks(task, mujoco=MujocoSettings(timestep=1.0e-5))
print(f"ran in {time.perf_counter() - start:.1f} s")
arm, ref, dec = result["arm"], result["reference"], result["decoupling"]
print(f"decoupling: position {dec.position_error:.2e}, velocity {dec.velocity_error:.2e}, "
      f"event times {dec.event_time_error:.2e}, peaks {dec.peak_force_error:.2e} (relative; tolerance "
      f"{dec.tolerance:g}); events {dec.events_arm} vs {dec.events_reference}: "
      f"{'passed' if dec.passed else 'FAILED'}")
cmp = result["mujoco_comparison"]
print(f"MuJoCo: peak forces within {cmp.peak_error:.2e} (tolerance {cmp.peak_tolerance:g}): "
      f"{'passed' if cmp.passed else 'FAILED'}")
for t_ref, f_ref, t_mj, f_mj, rel in cmp.peaks:
    print(f"  peak at {t_ref * 1e3:8.4f} ms: {f_ref:9.5f} N (arm, eq. 14) vs {f_mj:9.5f} N at {t_mj * 1e3:8.4f} ms "
          "(MuJoCo), "
          f"relative {rel:.1e}")
assert dec.passed and cmp.passed
ff = task.scenario.impedance.feedforward
assert arm.peaks[0].force > ff  # the first peak overshoots the force reference (below)
assert abs(arm.final.force - ff) < 1e-3 * ff
print(f"first force peak {arm.peaks[0].force:.4g} N against the reference ff = {ff:g} N; "
      f"final force {arm.final.force:.6g} N")

# %%
# The mass law damps the impact, but the contact is still underdamped: the first peak overshoots
# the force reference. The three runs on one figure, and the difference between the arm and the
# 1-DOF model (the errors printed above are relative; here absolute), which stays at the level of
# the integrator's tolerance while the tangential hold stays at rounding level:
assert dec.position_error < dec.tolerance and dec.tangential_deviation < 1e-12  # tolerance / rounding level
print(f"largest tangential deviation {dec.tangential_deviation:.2e} m")
t = np.linspace(0.0, task.scenario.duration, 2000)
a, r = arm.sample(t), ref.sample(t)
assert np.max(np.abs(a["position"] - r["position"])) <= dec.tolerance * np.max(np.abs(r["position"]))
run = result["mujoco"]
fig, axs = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
for ax, key, unit, scale in ((axs[0], "position", "mm", 1e3), (axs[1], "force", "N", 1.0)):
    ax.plot(t * 1e3, r[key] * scale, lw=3, color="0.75", label="1-DOF model (hybrid.simulate)")
    ax.plot(t * 1e3, a[key] * scale, lw=1.0, label="planar arm, eq. (14) (Pinocchio)")
    ax.plot(run.t * 1e3, getattr(run, key) * scale, lw=0.8, ls="--", label="MuJoCo")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel(f"normal {key} [{unit}]")
    ax.legend(fontsize=8)
axs[1].set_xlim(0, 120)
axs[2].semilogy(t * 1e3, np.maximum(np.abs(a["position"] - r["position"]), 1e-18), lw=0.8)
axs[2].set_xlabel("time [ms]")
axs[2].set_ylabel("|x_arm - x_model| [m]")
axs[2].set_title("the arm against the 1-DOF model")
plt.show()

# %%
# The same on the command line, with its exit code (0: both checks pass; 1: one fails; 3: the
# end effector never reached the surface, so the contact phase was not checked)::
#
#     impswitch arm example:arm_planar2 --mujoco --plot arm.png
#
# ``example:arm_panda`` runs the 7-joint Franka Panda (dynamically consistent inverse and a
# null-space posture term) with the feedforward law (56) and its sliding regime.

# %%
# The controller as deployed: sampled at 1 kHz, with a noisy accelerometer
# ------------------------------------------------------------------------
# A real controller runs at a sample rate and holds its torque between samples (zero-order hold).
# With ``simulation.sample_rate`` the arm runs that loop: eq. (14) at each sample, on the
# measured ``q``, ``qdot`` and contact force, the mass law (39) reading the sampled velocity and
# the measured acceleration with the accelerometer noise of ``[noise]`` (eq. 49). Between samples
# Pinocchio's rigid-body dynamics are integrated under the held torque, and the contact is located
# inside the interval. ``example:arm_panda_1khz`` is the Panda at 1 kHz; its ``robot_mass`` is
# not in the file: it is the arm's inertia along the normal at ``q0``, computed from the model.
from hybrid.arm import check_sampled_decoupling, simulate_arm_sampled  # noqa: E402

panda = load_arm_task("example:arm_panda_1khz")
sampled = simulate_arm_sampled(panda)
report = check_sampled_decoupling(sampled)
lam = panda.scenario.sampling.robot_mass
print(f"lambda(q0) = {lam:.4g} kg; over the run {sampled.task_masses.min():.4g} to {sampled.task_masses.max():.4g} kg")
print(f"first peak {sampled.peaks[0].force:.4g} N; against the 1-DOF sampled loop: first peak "
      f"{report.first_peak_force_error:.1e}, forces at the samples {report.force_error:.1e} (relative)")

# %%
# Along the normal the sampled arm is the 1-DOF sampled loop of :func:`hybrid.simulate_sampled`
# with ``robot_mass = lambda(q0)``: the forces agree within the spread of the arm's inertia
# along the normal over the run (the posture changes; the 1-DOF loop has one mass):
assert report.passed and report.force_error <= report.lambda_range < 0.01
switches = int(np.count_nonzero(sampled.masses[1:] != sampled.masses[:-1]))
quiet = simulate_arm_sampled(dataclasses.replace(panda, scenario=dataclasses.replace(panda.scenario, noise=None)))
assert not np.array_equal(quiet.masses, sampled.masses)  # the noise changes when the mass law switches
print(f"{switches} switches of M_k at the samples; without the noise the law switches at other samples")
fig, axs = plt.subplots(1, 2, figsize=(11, 4.0), constrained_layout=True)
tt = sampled.sample_times
axs[0].plot(tt * 1e3, sampled.forces, lw=1.0, label="Panda at 1 kHz, eq. (14) held (Pinocchio)")
axs[0].plot(tt * 1e3, simulate_sampled(panda.scenario).forces, lw=2.5, color="0.75", ls=":",
            label="1-DOF sampled loop, robot_mass = lambda(q0)")
axs[0].set_xlabel("time [ms]")
axs[0].set_ylabel("contact force at the samples [N]")
axs[0].legend(fontsize=8)
axs[1].step(tt * 1e3, sampled.masses, where="post", lw=1.0, label="with noise")
axs[1].step(tt * 1e3, quiet.masses, where="post", lw=1.0, ls="--", label="without")
axs[1].set_xlabel("time [ms]")
axs[1].set_ylabel("M_k [kg], law (39) at the samples")
axs[1].legend(fontsize=8)
plt.show()

# %%
# The same on the command line; ``--mujoco`` runs the controller at the same 1 kHz in MuJoCo, its
# torque held over the sample's physics steps, and compares the force peaks with this run::
#
#     impswitch arm example:arm_panda_1khz --mujoco --plot panda_1khz.png

# %%
# A model the controller does not know exactly
# --------------------------------------------
# ``[robot.model_error]`` gives the plant what the controller's model lacks: a payload (its mass
# and offset from the end-effector frame) or a scale of every link's inertia. The controller of
# eq. (14) keeps the nominal model. Along the normal it then commands with ``lambda_hat`` while
# the arm has ``lambda``: :func:`hybrid.arm.model_error_along_run` gives ``gamma = lambda_hat /
# lambda``, the gain ``(Lambda^-1 Lambda_hat)_nn`` that multiplies the commanded normal
# acceleration, and the coupling of the other task axes. ``example:arm_panda_1khz_payload`` is
# the Panda above carrying 0.5 kg it does not know:
from hybrid.arm import model_error_along_run  # noqa: E402

loaded_task = load_arm_task("example:arm_panda_1khz_payload")
loaded = simulate_arm_sampled(loaded_task)
err = model_error_along_run(loaded)
print(f"gamma {err.gamma.min():.4f} to {err.gamma.max():.4f}; normal gain {err.normal_gain.min():.4f} to "
      f"{err.normal_gain.max():.4f}; off-axis coupling up to {err.coupling.max():.3f}")
print(f"first peak {loaded.peaks[0].force:.4g} N with the payload, {sampled.peaks[0].force:.4g} N without")
assert err.gamma.max() < 1.0 and loaded.peaks[0].force > sampled.peaks[0].force  # a harder impact

# %%
# The payload's inertia is not compensated (``gamma < 1``), so the impact is harder, and its weight
# is not either, which adds to the contact force. ``impswitch arm example:arm_panda_1khz_payload``
# prints these figures and exits 3 (cannot decide): its plant is not the controller's model, so the
# comparison with the nominal 1-DOF loop measures the error's effect and decides nothing.

# %%
# A certificate of the contact axis
# ---------------------------------
# ``impswitch certify ARM.toml`` (:func:`proofs.certify_arm`) certifies the arm's contact axis over
# the region of joint space that ``[robot.region]`` states (here the box ``q0 +- 0.01`` rad of the
# planar arm at 1 kHz). Pinocchio gives the intervals of the plant's inertia along the normal and of
# the normal gain over the region (a grid with a stated margin: not a proof between its points);
# the sampled 1-DOF certificate then holds for every inertia and gain of the intervals, each free to
# change from one sample to the next, and is re-checked exactly without Pinocchio.
# ``impswitch verify CERT.json --robot`` recomputes the intervals with Pinocchio.
from proofs import certify_arm, verify_certificate  # noqa: E402

cert = certify_arm("example:arm_planar2_1khz", sectors=16)
doc = cert.document
lo, hi = doc["intervals"]["plant_mass"]
print(f"{cert.status}: lambda in [{lo:.4f}, {hi:.4f}] kg over the region, rate {doc['rate']:.4g} 1/s")
for item in doc["covers"]["not_covered"]:
    print("not covered:", item)
assert cert.status == "certified" and verify_certificate(doc).ok
assert lo < doc["axis"]["scenario"]["simulation"]["robot_mass"] < hi  # lambda(q0) inside its interval

# %%
# What the certificate leaves out matters. A payload's weight is an acceleration ``d_n`` along the
# normal that eq. (14) does not compensate; with the mass law (39) each virtual mass ``M`` then
# rests at its own force ``ff + M d_n / g`` (:func:`hybrid.arm.weight_effect`), so the axis has no
# single rest point. The UR5 with 0.5 kg it does not know rests at 25.2 N with ``M_d = 4`` kg and at
# 30.4 N with 8 kg, and the noise-free arm keeps oscillating between the two, while the same arm
# without the payload converges:
from hybrid.arm import simulate_arm, weight_effect  # noqa: E402

ur5 = load_arm_task("example:arm_ur5_1khz_payload")
ur5 = dataclasses.replace(ur5, scenario=dataclasses.replace(ur5.scenario, noise=None, duration=1.5))
low, high = weight_effect(ur5).rest_forces
heavy = simulate_arm(ur5)
light = simulate_arm(dataclasses.replace(ur5, model_error=None))
late = heavy.sample_times > 1.0
print(f"rest forces {low:.1f} N and {high:.1f} N; the arm's force after 1 s: {heavy.forces[late].min():.1f} to "
      f"{heavy.forces[late].max():.1f} N (without the payload: {light.forces[late].min():.3f} to "
      f"{light.forces[late].max():.3f} N)")
assert (round(low, 1), round(high, 1)) == (25.2, 30.4)  # the figures of the text above
assert heavy.forces[late].min() < low < high < heavy.forces[late].max()
fig, ax = plt.subplots(figsize=(7, 3.6), constrained_layout=True)
ax.plot(heavy.sample_times, heavy.forces, lw=1.0, label="UR5 with 0.5 kg unknown to eq. (14)")
ax.plot(light.sample_times, light.forces, lw=1.0, label="without the payload")
for f, M in zip((low, high), (4, 8), strict=True):
    ax.axhline(f, color="0.5", ls=":", lw=1.0)
    ax.annotate(f"rest force with M_d = {M} kg", (1.5, f), ha="right", va="bottom", fontsize=8)
ax.set_xlabel("time [s]")
ax.set_ylabel("contact force at the samples [N]")
ax.legend(fontsize=8)
plt.show()

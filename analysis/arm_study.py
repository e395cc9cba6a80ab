"""A payload the controller does not know (P15 section 2): the first force peak of the sampled arm
against the payload, 0-20 % of the arm's inertia along the normal, on Panda and UR5; and the onset of
the sliding regime of the continuous arm with law (56) (``examples/arm_{robot}.toml``) against the same
payloads (:func:`sliding_rows`).

Each run is ``examples/arm_{robot}_1khz.toml`` (eq. (14) at 1 kHz, law (39), accelerometer noise)
with a point payload at the end-effector frame on the plant only (:class:`hybrid.arm.ModelError`).
Beside each run: ``gamma = lambda_hat / lambda`` and the normal gain ``(Lambda^-1 Lambda_hat)_nn``
at ``q0`` (:func:`hybrid.arm.axis_ratios`), and the first peak of the 1-DOF sampled loop that the
contact axis would be if the gain were the only effect: ``robot_mass`` the true ``lambda(q0)``
and the controller's masses divided by the gain (so that its actuator force is the nominal
``lambda_hat u + f``). The payload's weight, which eq. (14) does not compensate either, is not in
that loop: the difference of the two peaks is what the weight and the coupling add.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np

from . import figures as F
from .report import Report

__all__ = ["payload_study", "sliding_rows", "equivalent_loop", "FRACTIONS", "ROBOTS"]

FRACTIONS = (0.0, 0.05, 0.1, 0.15, 0.2)
"""The payloads, as fractions of the arm's inertia along the normal at ``q0``."""
ROBOTS = ("panda", "ur5")


def payload_rows(robot: str, fractions: tuple[float, ...]) -> list[dict]:
    """One row per payload fraction: payload, gamma and gain at q0, the arm's first peak (force, time),
    the scaled 1-DOF loop's first peak, the final force."""
    from hybrid import simulate_sampled
    from hybrid.arm import ModelError, axis_ratios, load_arm_task, load_robot, simulate_arm_sampled

    task = load_arm_task(f"example:arm_{robot}_1khz")
    lam = task.scenario.sampling.robot_mass
    nominal = load_robot(task.robot)
    q0, E = np.array(task.q0), task.frame().E
    rows = []
    for frac in fractions:
        err = ModelError(payload=frac * lam) if frac else None
        t = dataclasses.replace(task, model_error=err)
        true = nominal.plant(t.model_error)
        gamma, gain, coupling = axis_ratios(nominal, true, q0, E)
        run = simulate_arm_sampled(t)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # an unstable scaled loop is reported by its figures
            loop = simulate_sampled(equivalent_loop(task.scenario, gain, 0.0, true.task_space_mass(q0, E[0])))
        rows.append({"fraction": frac, "payload_kg": frac * lam, "gamma": gamma, "gain": gain,
                     "coupling": coupling, "peak_N": run.peaks[0].force, "peak_t_s": run.peaks[0].t,
                     "scaled_peak_N": loop.peaks[0].force, "final_N": run.final.force})
    return rows


def equivalent_loop(scenario, gain: float, acceleration: float, robot_mass: float | None = None):
    """The 1-DOF loop the contact axis is with a model error, to first order: every virtual mass (the
    impedance's and law (39)'s) over the normal gain ``g`` (the plant multiplies the command by ``g``), the
    uncompensated normal acceleration ``d_n`` as feedforward (``M d_n / g`` added to ``ff`` and to law (56)'s
    band: one mass only, :func:`hybrid.arm.weight_effect`: with law (39) each mass rests elsewhere), and for a
    sampled loop the plant's inertia ``robot_mass`` (the true ``lambda(q0)``)."""
    from hybrid import FeedforwardSwitching, MassSwitching

    M = scenario.impedance.mass
    if acceleration and scenario.mass_law is not None:
        raise ValueError("acceleration: law (39) has no single equivalent feedforward (each mass rests at "
                         "ff + M d_n / g); give 0 (the inertia alone)")
    shift = M * acceleration / gain
    laws = tuple(FeedforwardSwitching(s.ff_min + shift, s.ff_max + shift, s.sliding)
                 if isinstance(s, FeedforwardSwitching) else
                 MassSwitching(s.m_min / gain, s.m_max / gain) if isinstance(s, MassSwitching) else s
                 for s in scenario.switching)
    imp = dataclasses.replace(scenario.impedance, mass=M / gain, feedforward=scenario.impedance.feedforward + shift)
    sampling = scenario.sampling if robot_mass is None else dataclasses.replace(scenario.sampling,
                                                                               robot_mass=robot_mass)
    return dataclasses.replace(scenario, impedance=imp, switching=laws, sampling=sampling)


def sliding_rows(robot: str, fractions: tuple[float, ...]) -> list[dict]:
    """One row per payload fraction of the continuous arm with law (56) (``examples/arm_{robot}.toml``): the
    onset of its sliding regime on ``xdot = 0`` (time, force), the first peak, and the same of the
    equivalent 1-DOF loop (:func:`equivalent_loop`, simulated by :func:`hybrid.simulate`, whose analytic
    verdict of eq. (63) is beside its Filippov one)."""
    from hybrid import simulate
    from hybrid.arm import ModelError, load_arm_task, simulate_arm, weight_effect

    task = load_arm_task(f"example:arm_{robot}")
    lam = _lambda_q0(task)
    rows = []
    for frac in fractions:
        t = dataclasses.replace(task, model_error=ModelError(payload=frac * lam) if frac else None)
        run = simulate_arm(t)
        effect = weight_effect(t)
        gain, acc = (1.0, 0.0) if effect is None else (effect.gain, effect.acceleration)
        one = simulate(equivalent_loop(t.scenario, gain, acc))
        rows.append({"fraction": frac, "payload_kg": frac * lam, "gain": gain, "acceleration": acc,
                     "onset_s": None if run.sliding is None else run.sliding.t,
                     "onset_force_N": None if run.sliding is None else run.sliding.force,
                     "peak_N": run.peaks[0].force,
                     "equivalent_onset_s": None if one.sliding is None else one.sliding.t,
                     "equivalent_peak_N": one.peaks[0].force,
                     "analytic_agrees": _agrees(one)})
    return rows


def _agrees(traj) -> bool | None:
    """Whether eq. (63)'s analytic verdicts agree with the Filippov ones at every switch of ``traj`` that
    has one; ``None`` (not checkable) when no switch has an analytic verdict."""
    pairs = [(e.predicted_sliding, e.filippov_sliding) for e in traj.events if e.predicted_sliding is not None]
    return None if not pairs else all(p == f for p, f in pairs)


def _lambda_q0(task) -> float:
    """``lambda(q0)`` of the nominal model along the normal [kg]."""
    from hybrid.arm import load_robot

    return load_robot(task.robot).task_space_mass(np.array(task.q0), task.frame().E[0])


def payload_study(rep: Report, quick: bool) -> None:
    """The table and the figure of the study (``quick``: Panda only, 0 and 20 %)."""
    fractions = (0.0, 0.2) if quick else FRACTIONS
    robots = ROBOTS[:1] if quick else ROBOTS
    head = ["robot", "payload [kg] (% of lambda)", "gamma = lambda_hat/lambda", "normal gain",
            "off-axis coupling", "first peak [N]", "1-DOF loop with masses / gain [N]", "final force [N]"]
    table, series = [], {}
    for robot in robots:
        rows = payload_rows(robot, fractions)
        series[robot] = rows
        for r in rows:
            table.append([robot, f"{r['payload_kg']:.3g} ({100 * r['fraction']:.0f} %)", f"{r['gamma']:.4f}",
                          f"{r['gain']:.4f}", f"{r['coupling']:.3g}", f"{r['peak_N']:.4g}",
                          f"{r['scaled_peak_N']:.4g}", f"{r['final_N']:.4g}"])
    rep.tables["Arm with a payload its controller does not know (P15): eq. (14) at 1 kHz, law (39), noise"] = (
        head, table)
    rep.figures.append(F.arm_payload_figure(rep.out, series))
    head = ["robot", "payload [kg] (% of lambda)", "normal gain", "d_n [m/s^2]", "sliding onset [s]",
            "force there [N]", "1-DOF equivalent onset [s]", "first peak, arm / 1-DOF [N]", "eq. (63) agrees"]
    table, series = [], {}
    for robot in robots:
        rows = sliding_rows(robot, fractions)
        series[robot] = rows
        for r in rows:
            table.append([robot, f"{r['payload_kg']:.3g} ({100 * r['fraction']:.0f} %)", f"{r['gain']:.4f}",
                          f"{r['acceleration']:.4g}", f"{r['onset_s']:.5g}", f"{r['onset_force_N']:.5g}",
                          f"{r['equivalent_onset_s']:.5g}", f"{r['peak_N']:.5g} / {r['equivalent_peak_N']:.5g}",
                          {True: "yes", False: "no", None: "not checkable (no prediction)"}[r["analytic_agrees"]]])
    rep.tables["Continuous arm, law (56), with a payload its controller does not know (P15): the sliding onset"] = (
        head, table)
    rep.figures.append(F.arm_sliding_figure(rep.out, series))

"""A payload the controller does not know (P15 section 2): the first force peak of the sampled arm
against the payload, 0-20 % of the arm's inertia along the normal, on Panda and UR5.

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

__all__ = ["payload_study", "FRACTIONS", "ROBOTS"]

FRACTIONS = (0.0, 0.05, 0.1, 0.15, 0.2)
"""The payloads, as fractions of the arm's inertia along the normal at ``q0``."""
ROBOTS = ("panda", "ur5")


def _scaled_loop(scenario, gain: float, true_mass: float):
    """The 1-DOF sampled loop with ``robot_mass = true_mass`` and the controller's masses over ``gain``."""
    from hybrid import MassSwitching

    imp = dataclasses.replace(scenario.impedance, mass=scenario.impedance.mass / gain)
    laws = tuple(MassSwitching(s.m_min / gain, s.m_max / gain) if isinstance(s, MassSwitching) else s
                 for s in scenario.switching)
    return dataclasses.replace(scenario, impedance=imp, switching=laws,
                               sampling=dataclasses.replace(scenario.sampling, robot_mass=true_mass))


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
            loop = simulate_sampled(_scaled_loop(task.scenario, gain, true.task_space_mass(q0, E[0])))
        rows.append({"fraction": frac, "payload_kg": frac * lam, "gamma": gamma, "gain": gain,
                     "coupling": coupling, "peak_N": run.peaks[0].force, "peak_t_s": run.peaks[0].t,
                     "scaled_peak_N": loop.peaks[0].force, "final_N": run.final.force})
    return rows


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

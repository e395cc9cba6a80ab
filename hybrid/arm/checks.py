"""The checks of :mod:`hybrid.arm`: the decoupling of the arm's normal axis from the rest (check 1,
:func:`check_decoupling`, against :func:`hybrid.simulate`), and :func:`run_checks`, which runs it with
the MuJoCo comparison (check 2, :mod:`hybrid.arm.mujoco_run`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..automaton import Surface
from ..errors import ScenarioError
from ..records import Event, Peak
from ..simulate import Trajectory, simulate
from .model_error import model_error_along_run
from .mujoco_run import MujocoSettings, compare_mujoco, simulate_mujoco
from .run import ArmTrajectory, simulate_arm
from .task import ArmTask

__all__ = [
    "DecouplingReport",
    "check_decoupling",
    "run_checks",
]

@dataclass(frozen=True)
class DecouplingReport:
    """The arm's normal axis against :func:`hybrid.simulate` (section 2.1: linearised and decoupled).

    Errors are relative: position to the range of the reference position, velocity to its
    largest magnitude, peak forces to the largest reference force and peak times to the
    duration. ``event_time_error`` is the largest mismatch of an event's guard signal that the
    time difference causes, ``|t_arm - t_ref| |dh/dt|``, relative to the signal's range (so
    an event is judged on the time scale of its own crossing); ``event_time_max`` is the largest
    ``|t_arm - t_ref|`` [s]. ``events_beyond_resolution`` reference events (switches on an
    oscillation decayed below the arm's resolution, :func:`simulate_arm`) are not compared.
    ``tangential_deviation`` is absolute [m].
    """

    position_error: float
    velocity_error: float
    event_time_error: float
    event_time_max: float
    peak_force_error: float
    events_arm: int
    events_reference: int
    events_beyond_resolution: int
    events_matched: bool
    tangential_deviation: float
    tolerance: float

    @property
    def passed(self) -> bool:
        """The events matched and the position, velocity, event-time and peak-force errors are within ``tolerance``."""
        return self.events_matched and max(self.position_error, self.velocity_error, self.event_time_error,
                                           self.peak_force_error) <= self.tolerance

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON: every field and :attr:`passed`."""
        return {"position_error": self.position_error, "velocity_error": self.velocity_error,
                "event_time_error": self.event_time_error, "event_time_max": self.event_time_max,
                "peak_force_error": self.peak_force_error, "events_arm": self.events_arm,
                "events_reference": self.events_reference, "events_beyond_resolution": self.events_beyond_resolution,
                "events_matched": self.events_matched, "tangential_deviation": self.tangential_deviation,
                "tolerance": self.tolerance, "passed": self.passed}


def _resolved(ref: Trajectory, eta: float, vmax: float, amax: float) -> tuple[list[Event], list[Peak]]:
    """The reference's events and peaks within the arm's resolution (the criterion of
    :func:`simulate_arm`, with the arm's scales)."""
    events: list[Event] = []
    switching = (Surface.VELOCITY, Surface.ACCELERATION)
    frozen = False
    h = 1e-9 * ref.scenario.duration
    for e in ref.events:
        if e.surface in switching and e.kind.value == "switch":
            a = float(np.max(np.abs(ref.sample(np.array([e.t - h, e.t + h]))["acceleration"])))
            if frozen or (e.surface is Surface.VELOCITY and a < eta * amax) or (
                    e.surface is Surface.ACCELERATION and abs(e.velocity) < eta * vmax):
                frozen = True
                continue
        events.append(e)
    peaks = [p for p in ref.peaks if abs(float(ref.sample(p.t)["acceleration"][0])) >= eta * amax]
    return events, peaks


def _guard_rate(ref: Trajectory, e: Event, T: float) -> tuple[float, float]:
    """``|dh/dt|`` of the event's guard just after it and the range of ``h`` (reference run)."""
    env = ref.scenario.environment
    h = 1e-7 * T
    s = ref.sample(np.array([e.t, e.t + h, e.t + 2 * h]))
    grid = ref.sample(np.linspace(0.0, T, 2001))
    v, a = s["velocity"][0], s["acceleration"][0]
    if e.surface is Surface.VELOCITY:
        return abs(a), float(np.max(np.abs(grid["velocity"])))
    if e.surface is Surface.ACCELERATION:
        return abs(s["acceleration"][2] - s["acceleration"][1]) / h, float(np.max(np.abs(grid["acceleration"])))
    if e.surface is Surface.FORCE:
        return abs(env.stiffness * v + env.damping * a), float(np.max(np.abs(grid["force"])))
    return abs(v), float(np.ptp(grid["position"]))


def check_decoupling(arm: ArmTrajectory, reference: Trajectory | None = None, *, samples: int = 2001,
                     tolerance: float = 1.0e-6) -> DecouplingReport:
    """Compare the arm's normal axis with the exact 1-DOF run of the same scenario.

    Positions and velocities on ``samples`` times, the events (the same sequence of kinds and
    surfaces, and their times) and the force peaks (their number, forces and times).

    See Also
    --------
    hybrid.arm.simulate_arm : The arm's run.
    hybrid.simulate : The 1-DOF reference.

    Examples
    --------
    >>> import dataclasses
    >>> from hybrid.arm import load_arm_task
    >>> task = load_arm_task("example:arm_planar2")
    >>> task = dataclasses.replace(task, scenario=dataclasses.replace(task.scenario, duration=0.05))  # quick
    >>> from hybrid.arm import check_decoupling, simulate_arm
    >>> report = check_decoupling(simulate_arm(task))
    >>> report.passed, report.events_arm == report.events_reference
    (True, True)
    >>> report.position_error < report.tolerance
    True
    """
    ref = reference if reference is not None else simulate(arm.task.scenario)
    T = arm.task.scenario.duration
    grid = np.linspace(0.0, T, samples)
    a, r = arm.sample(grid), ref.sample(grid)
    span = max(float(np.ptp(r["position"])), 1e-300)
    vmax = max(float(np.max(np.abs(r["velocity"]))), 1e-300)
    pos = float(np.max(np.abs(a["position"] - r["position"]))) / span
    vel = float(np.max(np.abs(a["velocity"] - r["velocity"]))) / vmax
    ref_events, ref_peaks = _resolved(ref, arm.resolution, *arm.scales)
    same = len(arm.events) == len(ref_events) and all(
        (e.kind, e.surface) == (g.kind, g.surface) for e, g in zip(arm.events, ref_events, strict=False))
    dt_err, dt_max = 0.0, 0.0
    for e, g in zip(arm.events, ref_events, strict=False):
        rate, rng = _guard_rate(ref, g, T)
        dt_max = max(dt_max, abs(e.t - g.t))
        dt_err = max(dt_err, abs(e.t - g.t) * rate / max(rng, 1e-300))
    fmax = max((abs(p.force) for p in ref_peaks), default=1.0) or 1.0
    same = same and len(arm.peaks) == len(ref_peaks)
    dpk = max((max(abs(p.force - q.force) / fmax, abs(p.t - q.t) / T)
               for p, q in zip(arm.peaks, ref_peaks, strict=False)), default=0.0)
    tan = float(np.max(np.linalg.norm(a["tangential"], axis=1))) if a["tangential"].size else 0.0
    return DecouplingReport(pos, vel, dt_err, dt_max, dpk, len(arm.events), len(ref_events),
                            len(ref.events) - len(ref_events), same, tan, tolerance)


def run_checks(task: ArmTask, *, mujoco: MujocoSettings | None = None) -> dict[str, Any]:
    """Both checks on ``task``: the arm, its decoupling report and (when ``mujoco``) the MuJoCo comparison.

    With ``simulation.sample_rate``: the sampled arm (:func:`~hybrid.arm.simulate_arm_sampled`), the
    1-DOF sampled loop and their comparison (``"sampled_decoupling"``,
    :func:`~hybrid.arm.check_sampled_decoupling`), and MuJoCo at the same controller rate against
    the sampled arm. With a model error (``task.model_error``) also ``"model_error"``
    (:func:`~hybrid.arm.model_error_along_run`); the comparisons are then against the controller's
    nominal model, which the plant is not: they measure the error's effect and decide nothing.

    See Also
    --------
    hybrid.arm.check_decoupling : The decoupling check.
    hybrid.arm.compare_mujoco : The MuJoCo cross-check.

    Examples
    --------
    >>> import dataclasses
    >>> from hybrid.arm import load_arm_task
    >>> task = load_arm_task("example:arm_planar2")
    >>> task = dataclasses.replace(task, scenario=dataclasses.replace(task.scenario, duration=0.05))  # quick
    >>> from hybrid.arm import run_checks
    >>> result = run_checks(task)  # without MujocoSettings: the decoupling check only
    >>> sorted(result)
    ['arm', 'decoupling', 'reference']
    >>> result["decoupling"].passed
    True
    """
    if mujoco is not None and task.model_error is not None:  # never a silent default: MuJoCo has the nominal model
        raise ScenarioError("--mujoco", "a task without robot.model_error (MuJoCo runs the nominal model only)",
                            "a [robot.model_error] table")
    if task.scenario.sampling is not None:  # the sampled loop against the 1-DOF sampled loop
        from ..sampled import simulate_sampled
        from .sampled_run import check_sampled_decoupling, simulate_arm_sampled

        run = simulate_arm_sampled(task)
        ref = simulate_sampled(task.scenario)
        out = {"arm": run, "reference": ref, "sampled_decoupling": check_sampled_decoupling(run, reference=ref)}
        if task.model_error is not None:
            out["model_error"] = model_error_along_run(run)
        if mujoco is not None:
            out["mujoco"] = simulate_mujoco(task, mujoco)
            out["mujoco_comparison"] = compare_mujoco(run, out["mujoco"])
        return out
    arm = simulate_arm(task)
    ref = simulate(task.scenario)
    out: dict[str, Any] = {"arm": arm, "reference": ref, "decoupling": check_decoupling(arm, ref)}
    if task.model_error is not None:
        out["model_error"] = model_error_along_run(arm)
    if mujoco is not None:
        run = simulate_mujoco(task, mujoco)
        out["mujoco"] = run
        out["mujoco_comparison"] = compare_mujoco(arm, run)
    return out


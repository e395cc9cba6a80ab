"""The arm's sampled-data loop: the controller of eq. (14) at ``simulation.sample_rate``, its torque
held between samples (zero-order hold), on the Pinocchio model (:func:`simulate_arm_sampled`).

At each sample ``t_k = k T_s`` the controller reads ``q_k``, ``qdot_k`` and the contact force
``f_k`` (0 in free motion), and the normal acceleration ``a_k = n . (J qddot + Jdot qdot)`` at
``t_k^-`` (the plant's, under the torque held over the interval before) plus one draw of the
accelerometer noise of ``[noise]`` (eq. 49, the 1-DOF loop's stream, :mod:`hybrid.noise`). It
selects ``M_k`` and ``ff_k`` by the laws of the 1-DOF sampled loop
(:func:`hybrid.sampled_kernel.sampled_laws`, from ``k = 1``; ``M_0``, ``ff_0`` and the contact
at the start as :func:`hybrid.sampled_kernel.init_state` decides them) and holds the torque of
eq. (14) with ``(M_k, ff_k, f_k)`` until ``t_k+1``. Between samples the rigid-body dynamics
(eq. 2, Pinocchio's ABA) are integrated with DOP853 under that torque and the environment's
continuous force (eq. 15); a contact or a separation inside an interval is located as an event
of the integration, as in :func:`hybrid.arm.simulate_arm`, and the contact switched there.

Along the normal the arm is then the 1-DOF sampled loop of :func:`hybrid.simulate_sampled` with
``robot_mass`` the arm's task-space inertia along the normal, ``lambda(q) = 1 / (n^T J D^-1 J^T
n)`` (:meth:`hybrid.arm.robots.Robot.task_space_mass`), which varies with the posture. A sampled
arm scenario carries ``lambda(q0)`` as its ``robot_mass`` (:func:`hybrid.arm.load_arm_task`
computes it; a file must not give it). :func:`check_sampled_decoupling` compares the two.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from .. import sampled_kernel as SK
from ..errors import EventLimitError, HybridModelError
from ..records import Peak, State
from ..sampled import SampledLoop, SampledTrajectory, simulate_sampled
from .controller import Controller, ControlParams, initial_state
from .robots import Robot, load_robot
from .task import ArmTask

__all__ = ["ArmSampledTrajectory", "SampledDecouplingReport", "check_sampled_decoupling", "simulate_arm_sampled"]

_SURFACE_TOL = 1.0e-12
"""|x - x_e| [m] below which the end effector is on the surface at a sample (its contact is then
decided by the direction of motion)."""


@dataclass(frozen=True, eq=False)
class ArmSampledTrajectory:
    """The result of :func:`simulate_arm_sampled`, per sample and at the located contact changes.

    Per-sample arrays (index k, time ``sample_times[k] = k T_s``) along the normal: ``positions``,
    ``velocities``, ``forces`` (measured, 0 in free motion), ``accelerations`` (``xddot(t_k^-)``;
    at ``k = 0`` the acceleration under the first torque), ``accel_measured`` (plus the noise),
    ``masses``, ``feedforwards``, ``in_contact``, ``task_masses`` (``lambda(q_k)`` of the plant). ``changes``
    are the contact changes ``(t, made)``; ``peaks`` the local maxima of the contact force (roots
    of ``df/dt`` and kinks at the samples); ``dense`` the solver's pieces ``(t0, t1, contact,
    sol)``. ``sliding`` is always ``None``: a sampled loop chatters.
    """

    task: ArmTask
    sample_times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    forces: np.ndarray
    accelerations: np.ndarray
    accel_measured: np.ndarray
    masses: np.ndarray
    feedforwards: np.ndarray
    in_contact: np.ndarray
    task_masses: np.ndarray
    changes: tuple[tuple[float, bool], ...]
    peaks: tuple[Peak, ...]
    final: State
    wall_time: float
    dense: tuple[tuple[float, float, bool, Any], ...]
    plant: Any

    @property
    def sliding(self) -> None:
        """Always ``None`` (a sampled loop cannot slide)."""
        return None

    @property
    def events(self) -> tuple:
        """The contact changes ``(t, made)`` (the switches are at samples: :attr:`masses`, :attr:`feedforwards`)."""
        return self.changes

    @property
    def touched(self) -> bool:
        """Whether the end effector was in contact at some time of the run."""
        return bool(self.in_contact.any() or any(made for _, made in self.changes))

    def to_dict(self) -> dict[str, Any]:
        """The run as JSON: task, sampling, contact changes, peaks, final state, switches and timing."""
        sc = self.task.scenario
        switched = np.flatnonzero((self.masses[1:] != self.masses[:-1])
                                  | (self.feedforwards[1:] != self.feedforwards[:-1])) + 1
        return {
            "robot": self.task.robot_name, "q0": list(self.task.q0),
            "plane": {"normal": list(self.task.plane.normal), "point": list(self.task.plane.point)},
            "scenario": sc.to_dict(),
            "sampling": {"rate": sc.sampling.rate, "robot_mass": sc.sampling.robot_mass,
                         "samples": int(len(self.sample_times)),
                         "noise": None if sc.noise is None else {**sc.noise.to_dict(), "rms": sc.noise.rms},
                         "lambda_min": float(self.task_masses.min()), "lambda_max": float(self.task_masses.max())},
            "contact_changes": [{"t": t, "contact": made} for t, made in self.changes],
            "switch_times": [float(self.sample_times[k]) for k in switched],
            "peaks": [{"t": p.t, "force": p.force} for p in self.peaks],
            "final": {"t": self.final.t, "position": self.final.position, "velocity": self.final.velocity,
                      "force": self.final.force},
            "wall_time": self.wall_time,
        }

    def sample(self, t: np.ndarray | float) -> dict[str, np.ndarray]:
        """The normal axis at times ``t``: position, velocity and contact force, and ``q`` (from the pieces)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        starts = np.array([p[0] for p in self.dense])
        index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.dense) - 1)
        env = self.task.scenario.environment
        out = {key: np.empty(t.shape) for key in ("position", "velocity", "force")}
        nv = self.plant.robot.nv
        out["q"] = np.empty((t.size, nv))
        for i, ti in enumerate(t):
            t0, t1, contact, sol = self.dense[index[i]]
            y = sol(min(max(ti, t0), t1))
            out["q"][i] = y[:nv]
            x, v = self.plant.normal(y)
            out["position"][i], out["velocity"][i] = x, v
            out["force"][i] = env.force(x, v) if contact else 0.0
        return out

    def settling_time(self, band: float = 0.05, samples: int = 20_001) -> float:
        """The last time ``|f - f(T)| > band |f(T)|`` on a grid of ``samples`` times (NaN if ``f(T) = 0``)."""
        f_end = self.final.force
        if f_end == 0.0:
            return math.nan
        t = np.linspace(0.0, self.task.scenario.duration, samples)
        out = np.flatnonzero(np.abs(self.sample(t)["force"] - f_end) > band * abs(f_end))
        return float(t[out[-1]]) if out.size else 0.0


@dataclass(frozen=True, eq=False)
class _HeldPlant:
    """The arm under a held torque (eq. 2) and the environment's force (eq. 15) along the normal."""

    task: ArmTask
    robot: Robot
    ctrl: Controller

    def normal(self, y: np.ndarray) -> tuple[float, float]:
        """``x`` and ``xdot`` along the normal."""
        nv = self.robot.nv
        kin = self.robot.kinematics(y[:nv], y[nv:])
        E = self.ctrl.frame.E
        return float(E[0] @ (kin.p - self.ctrl.frame.point)) + self.ctrl.frame.surface, float(E[0] @ (kin.J @ y[nv:]))

    def state(self, y: np.ndarray, tau: np.ndarray, contact: bool) -> tuple[float, float, float, float, np.ndarray]:
        """``(x, xdot, xddot, f, qddot)`` under the held torque ``tau``."""
        nv = self.robot.nv
        q, v = y[:nv], y[nv:]
        kin = self.robot.kinematics(q, v)
        E = self.ctrl.frame.E
        x = float(E[0] @ (kin.p - self.ctrl.frame.point)) + self.ctrl.frame.surface
        xd = float(E[0] @ (kin.J @ v))
        f = self.task.scenario.environment.force(x, xd) if contact else 0.0
        qdd = self.robot.forward_dynamics(q, v, tau - kin.J.T @ (E[0] * f))
        return x, xd, float(E[0] @ (kin.J @ qdd + kin.dJv)), f, qdd


def simulate_arm_sampled(task: ArmTask, *, rtol: float = 1.0e-10, atol: float = 1.0e-12,
                         max_events: int = 10_000) -> ArmSampledTrajectory:
    """Run the arm's sampled-data loop on the Pinocchio model, its torque held between samples.

    The controller of eq. (14) runs at the scenario's sample rate (the module's docstring).

    Parameters
    ----------
    task
        An arm task whose scenario has ``sampling`` (and, optionally, ``noise``).
    rtol, atol
        Tolerances of scipy's DOP853 on ``(q, qdot)`` between samples.
    max_events
        Bound on the number of contact changes (:class:`~hybrid.EventLimitError` beyond it).

    Returns
    -------
    ArmSampledTrajectory

    See Also
    --------
    hybrid.simulate_sampled : The 1-DOF sampled loop.
    hybrid.arm.check_sampled_decoupling : The two compared.

    Examples
    --------
    >>> from hybrid.arm import load_arm_task, simulate_arm_sampled
    >>> task = load_arm_task("example:arm_planar2_1khz")
    >>> run = simulate_arm_sampled(task)
    >>> round(run.peaks[0].force, 1), len(run.sample_times)  # [N], samples at 1 kHz over 0.2 s
    (18.6, 200)
    """
    sc = task.scenario
    if sc.sampling is None:
        raise HybridModelError("simulate_arm_sampled needs a scenario with simulation.sample_rate")
    start = time.perf_counter()
    lp = SampledLoop(sc)
    robot = load_robot(task.robot)
    frame = task.frame()
    y = initial_state(task, robot, frame)
    nv = robot.nv
    xi0 = frame.E @ (robot.kinematics(y[:nv], y[nv:]).p - frame.point)
    ctrl = Controller(task, frame, xi0[1:])
    true = robot.plant(task.model_error)  # the controller keeps `robot`, the plant is integrated on `true`
    plant = _HeldPlant(task, true, ctrl)
    env, normal = sc.environment, frame.E[0]
    st = lp.initial_state()  # M_0, ff_0 and the contact at the start, as the 1-DOF loop decides them
    mass, ff, contact = float(st[SK.S_M]), float(st[SK.S_FF]), bool(st[SK.S_CONTACT])
    n = lp.n
    noise = sc.noise.samples(n) if sc.noise is not None else np.zeros(n)
    rec = {key: np.empty(n) for key in ("x", "v", "f", "a", "am", "m", "ff", "lam")}
    touch = np.zeros(n, dtype=bool)
    changes: list[tuple[float, bool]] = []
    peaks: list[Peak] = []
    dense: list[tuple[float, float, bool, Any]] = []
    tau_prev: np.ndarray | None = None
    slope_end = math.nan  # df/dt at the end of the last interval (for a kink at the sample)
    for k in range(n):
        t_k = k / lp.rate
        x, v = plant.normal(y)
        on_surface = abs(x - env.surface) <= _SURFACE_TOL
        if on_surface and v != 0.0:  # on the surface at a sample: in contact when moving into it
            contact = v > 0.0
        f = env.force(x, v) if contact else 0.0
        read = contact
        a = plant.state(y, tau_prev, contact)[2] if k else math.nan  # xddot(t_k^-), under the held torque
        if k:
            mass, ff = SK.sampled_laws(lp.mass_law, lp.ff_law, lp.m_lo, lp.m_hi, lp.ff_lo, lp.ff_hi, mass, ff, v,
                                       a + noise[k])
        kin = robot.kinematics(y[:nv], y[nv:])
        D, h = robot.dynamics(y[:nv], y[nv:])
        tau = ctrl.torque(y[:nv], y[nv:], kin, D, h, f, ControlParams(contact, mass, ff, sc.impedance.stiffness), t_k)
        if on_surface and v == 0.0:  # at rest on it (f = 0 either way): in contact when pushed into it
            contact = plant.state(y, tau, False)[2] > 0.0
        if not k or contact != read:  # k = 0: under the first torque; a contact decided at rest: again
            a = plant.state(y, tau_prev if k else tau, contact)[2]
        rec["x"][k], rec["v"][k], rec["f"][k], rec["a"][k], rec["am"][k] = x, v, f, a, a + noise[k]
        rec["m"][k], rec["ff"][k] = mass, ff
        rec["lam"][k] = true.task_space_mass(y[:nv], normal)
        touch[k] = contact
        if contact:
            s_new = env.stiffness * v + env.damping * plant.state(y, tau, contact)[2]
            if slope_end > 0.0 > s_new:
                peaks.append(Peak(t_k, f))
        t_end = min(t_k + 1.0 / lp.rate, sc.duration) if k < n - 1 else sc.duration
        y, contact, slope_end = _interval(plant, y, tau, contact, t_k, t_end, rtol, atol, changes, peaks, dense)
        if len(changes) > max_events:
            window = changes[-1][0] - changes[-min(100, len(changes))][0]
            raise EventLimitError(max_events, "x=x_e", changes[-1][0], window)
        tau_prev = tau
    x, v = plant.normal(y)
    final = State(sc.duration, x, v, env.force(x, v) if contact else 0.0)
    peaks.sort(key=lambda p: p.t)
    return ArmSampledTrajectory(task, np.arange(n) / lp.rate, rec["x"], rec["v"], rec["f"], rec["a"], rec["am"],
                                rec["m"], rec["ff"], touch, rec["lam"], tuple(changes), tuple(peaks), final,
                                time.perf_counter() - start, tuple(dense), plant)


def _interval(plant: _HeldPlant, y: np.ndarray, tau: np.ndarray, contact: bool, t0: float, t1: float, rtol: float,
              atol: float, changes: list, peaks: list, dense: list) -> tuple[np.ndarray, bool, float]:
    """Integrate the held torque over ``[t0, t1]``, switching the contact at its located changes;
    the state, the contact and ``df/dt`` at ``t1``."""
    env = plant.task.scenario.environment
    nv = plant.robot.nv
    unilateral = env.contact == "unilateral"
    while True:
        def rhs(tt: float, yy: np.ndarray, contact: bool = contact) -> np.ndarray:
            return np.concatenate([yy[nv:], plant.state(yy, tau, contact)[4]])

        def surface(tt: float, yy: np.ndarray) -> float:
            return plant.normal(yy)[0] - env.surface

        surface.terminal, surface.direction = True, (-1 if contact else 1)
        events = [surface]
        if contact and unilateral:
            def pull(tt: float, yy: np.ndarray) -> float:
                x, v = plant.normal(yy)
                return env.force(x, v)

            pull.terminal, pull.direction = True, -1
            events.append(pull)
        if contact:
            def slope(tt: float, yy: np.ndarray, contact: bool = contact) -> float:
                x, v, a, _, _ = plant.state(yy, tau, contact)
                return env.stiffness * v + env.damping * a

            slope.terminal, slope.direction = False, -1
            events.append(slope)
        sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=rtol, atol=atol, events=events, dense_output=True)
        if sol.status == -1:
            raise HybridModelError(f"the arm's integration failed at t = {sol.t[-1]:.9g} s: {sol.message}")
        t_stop = float(sol.t[-1])
        dense.append((t0, t_stop, contact, sol.sol))
        if contact:
            for te, ye in zip(sol.t_events[-1], sol.y_events[-1], strict=True):
                x, v = plant.normal(ye)
                peaks.append(Peak(float(te), env.force(x, v)))
        y = sol.y[:, -1].copy()
        if sol.status == 0 or t_stop >= t1:
            x, v, a, _, _ = plant.state(y, tau, contact)
            return y, contact, (env.stiffness * v + env.damping * a) if contact else math.nan
        contact = not contact
        changes.append((t_stop, contact))
        t0 = t_stop


@dataclass(frozen=True)
class SampledDecouplingReport:
    """The sampled arm along its normal against :func:`hybrid.simulate_sampled` with ``robot_mass`` the
    arm's ``lambda(q0)``.

    ``first_peak_force_error`` is the difference of the first force peaks relative to the
    reference's, ``first_peak_time_error`` the difference of their times [s]; ``force_error`` the
    largest difference of the forces at the samples relative to the reference's first peak;
    ``settling_error`` the difference of the settling times (5 % band) [s]; ``lambda_range`` the
    relative spread ``(max - min) / lambda(q0)`` of the arm's ``lambda(q_k)`` over the run: the
    change of posture that the 1-DOF loop, with one ``robot_mass``, does not have. ``tolerance``
    is that spread (at least 1e-6): a force of the arm's loop scales with a power <= 1 of its
    inertia, so a relative difference beyond the inertia's own spread is not explained by it.
    """

    peaks_arm: int
    peaks_reference: int
    first_peak_force_error: float
    first_peak_time_error: float
    force_error: float
    settling_error: float
    lambda_range: float
    tolerance: float

    @property
    def passed(self) -> bool:
        """The first peaks and the sampled forces agree within :attr:`tolerance`."""
        return self.first_peak_force_error <= self.tolerance and self.force_error <= self.tolerance

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON, with :attr:`passed`."""
        return {**self.__dict__, "passed": self.passed}


def check_sampled_decoupling(run: ArmSampledTrajectory, *, reference: SampledTrajectory | None = None
                             ) -> SampledDecouplingReport:
    """Compare a sampled arm run with the 1-DOF sampled loop of its scenario (``robot_mass`` =
    ``lambda(q0)``, which the task carries): first peak, forces at the samples, settling.

    See Also
    --------
    hybrid.arm.simulate_arm_sampled : The run compared.
    hybrid.arm.check_decoupling : The same comparison for the continuous controller.

    Examples
    --------
    >>> from hybrid.arm import check_sampled_decoupling, load_arm_task, simulate_arm_sampled
    >>> report = check_sampled_decoupling(simulate_arm_sampled(load_arm_task("example:arm_planar2_1khz")))
    >>> report.passed, report.force_error < 1e-3
    (True, True)
    """
    ref = simulate_sampled(run.task.scenario) if reference is None else reference
    if not ref.peaks or not run.peaks:
        scale = max(1e-300, float(np.max(np.abs(ref.forces))))
        pf, pt = (0.0, 0.0) if not ref.peaks and not run.peaks else (math.inf, math.inf)
    else:
        scale = ref.peaks[0].force
        pf, pt = abs(run.peaks[0].force - scale) / scale, abs(run.peaks[0].t - ref.peaks[0].t)
    lam = run.task_masses
    spread = float((lam.max() - lam.min()) / lam[0])
    return SampledDecouplingReport(len(run.peaks), len(ref.peaks), pf, pt,
                                   float(np.max(np.abs(run.forces - ref.forces))) / scale,
                                   abs(run.settling_time(0.05) - ref.settling_time(0.05)), spread,
                                   max(spread, 1.0e-6))

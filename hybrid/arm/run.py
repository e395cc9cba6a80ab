"""The Pinocchio run of :mod:`hybrid.arm`: the closed loop of eqs. (2) and (14) through the events of
the scenario's hybrid automaton (:func:`simulate_arm`, its result :class:`ArmTrajectory`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

from .. import validate as check
from ..automaton import HybridAutomaton, Mode, Surface, build_automaton, sign_after
from ..errors import EventLimitError, HybridModelError
from ..records import Event, Peak, SlidingMode, State
from ..simulate import handle_event, start_sliding
from .controller import Controller, ControlParams, control_params, initial_state
from .robots import Robot, load_robot
from .task import ArmTask

if TYPE_CHECKING:
    from .sampled_run import ArmSampledTrajectory

__all__ = [
    "ArmSegment",
    "ArmTrajectory",
    "simulate_arm",
]

class _Eval(NamedTuple):
    x: float
    v: float
    a: float
    f: float
    xi_t: np.ndarray
    qdd: np.ndarray


class ArmSegment(NamedTuple):
    """A piece of the run in one mode: ``sol`` is solve_ivp's dense output of ``(q, qdot)``."""

    t0: float
    t1: float
    mode: Mode | SlidingMode
    sol: Any


@dataclass(frozen=True, eq=False)
class _Plant:
    """The closed loop: plant (eq. 2, ABA) driven by the controller (eq. 14)."""

    task: ArmTask
    robot: Robot
    ctrl: Controller
    true: Robot  # the plant's model: ``robot`` with the task's model error (``robot`` itself without one)

    def evaluate(self, y: np.ndarray, par: ControlParams, t: float | None = None) -> _Eval:
        nv = self.robot.nv
        q, v = y[:nv], y[nv:]
        kin = self.robot.kinematics(q, v)
        E, env = self.ctrl.frame.E, self.task.scenario.environment
        xi = E @ (kin.p - self.ctrl.frame.point)
        x = float(xi[0]) + self.ctrl.frame.surface
        xd = float(E[0] @ (kin.J @ v))
        f = env.force(x, xd) if par.contact else 0.0  # eq. (15) along n
        D, h = self.robot.dynamics(q, v)
        tau = self.ctrl.torque(q, v, kin, D, h, f, par, t)
        qdd = self.true.forward_dynamics(q, v, tau - kin.J.T @ (E[0] * f))  # eq. (2), on the true model
        a = float(E[0] @ (kin.J @ qdd + kin.dJv))
        return _Eval(x, xd, a, f, xi[1:] - self.ctrl.xi_ref, qdd)


@dataclass(frozen=True, eq=False)
class ArmTrajectory:
    """The result of :func:`simulate_arm`, in the normal-axis vocabulary of :class:`hybrid.Trajectory`.

    ``events`` are :class:`hybrid.Event` records, ``peaks`` the local maxima of the contact
    force, ``wall_time`` the integration time [s], ``resolution_time`` the instant after which
    the normal motion was below the resolution and the laws were no longer applied (or ``None``).
    """

    task: ArmTask
    segments: tuple[ArmSegment, ...]
    events: tuple[Event, ...]
    peaks: tuple[Peak, ...]
    sliding: State | None
    final: State
    wall_time: float
    plant: _Plant = field(repr=False)
    resolution_time: float | None = None
    resolution: float = 1.0e-9
    scales: tuple[float, float] = (0.0, 0.0)  # the run's largest |xdot| and |xddot|

    @property
    def time_per_simulated_second(self) -> float:
        """Integration wall time per second of simulated time [s/s]."""
        return self.wall_time / self.task.scenario.duration

    def sample(self, t: np.ndarray | float) -> dict[str, np.ndarray]:
        """Dense output at ``t``: position, velocity, acceleration, force, mass, feedforward of the
        normal axis, ``tangential`` (deviations from the reference, one column per axis) and ``q``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        nv, k = self.plant.robot.nv, self.plant.ctrl.frame.E.shape[0]
        out = {key: np.full(t.shape, np.nan) for key in
               ("position", "velocity", "acceleration", "force", "mass", "feedforward")}
        out["tangential"] = np.full((t.size, k - 1), np.nan)
        out["q"] = np.full((t.size, nv), np.nan)
        starts = np.array([s.t0 for s in self.segments])
        index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.segments) - 1)
        for i, ti in enumerate(t):
            seg = self.segments[index[i]]
            par = control_params(seg.mode)
            y = seg.sol(min(max(ti, seg.t0), seg.t1))
            ev = self.plant.evaluate(y, par)
            for key, val in (("position", ev.x), ("velocity", ev.v), ("acceleration", ev.a), ("force", ev.f),
                             ("mass", par.mass), ("feedforward", par.feedforward)):
                out[key][i] = val
            out["tangential"][i] = ev.xi_t
            out["q"][i] = y[:nv]
        return out

    def tangential_deviation(self, samples: int = 2001) -> float:
        """Largest distance of the end effector from its tangential reference on a time grid [m]."""
        tan = self.sample(np.linspace(0.0, self.task.scenario.duration, samples))["tangential"]
        return float(np.max(np.linalg.norm(tan, axis=1))) if tan.size else 0.0

    def to_dict(self) -> dict[str, Any]:
        """The run as JSON: task, events, force peaks, sliding and final states, resolution and timing."""
        return {
            "robot": self.task.robot_name, "q0": list(self.task.q0),
            "plane": {"normal": list(self.task.plane.normal), "point": list(self.task.plane.point)},
            "scenario": self.task.scenario.to_dict(),
            "events": [e.to_dict() for e in self.events],
            "peaks": [{"t": p.t, "force": p.force} for p in self.peaks],
            "sliding": None if self.sliding is None else
            {"t": self.sliding.t, "position": self.sliding.position, "force": self.sliding.force},
            "final": {"t": self.final.t, "position": self.final.position, "velocity": self.final.velocity,
                      "force": self.final.force},
            "resolution_time": self.resolution_time,
            "wall_time": self.wall_time, "time_per_simulated_second": self.time_per_simulated_second,
        }


def _guard_value(g: Any, ev: _Eval) -> float:
    return ev.a if g.surface is Surface.ACCELERATION else g.cx * ev.x + g.cv * ev.v + g.d


def simulate_arm(task: ArmTask, *, rtol: float = 1.0e-12, atol: float = 1.0e-14, resolution: float = 1.0e-9,
                 max_events: int = 10_000) -> ArmTrajectory | ArmSampledTrajectory:
    """Integrate the arm under equation (14) through the events of the scenario's hybrid automaton
    (with ``simulation.sample_rate``: the sampled-data loop, :func:`hybrid.arm.simulate_arm_sampled`).

    Parameters
    ----------
    task
        The robot, plane and normal-axis scenario.
    rtol, atol
        Tolerances of scipy's DOP853 on ``(q, qdot)``.
    resolution
        The smallest motion the switching laws act on, relative to the run's largest velocity
        and acceleration (see Notes).
    max_events
        Bound on the number of events (:class:`EventLimitError` beyond it).

    Returns
    -------
    ArmTrajectory

    Notes
    -----
    Each mode's guards are event functions of the arm's own normal-axis state: ``xdot``, the
    arm's acceleration ``n . (J qddot + Jdot qdot)`` (``qddot`` from ABA), ``x - x_e`` and the
    force ``K_e (x - x_e) + B_e xdot``; a guard the state has just left may only fire again by
    returning (its ``direction`` is set to the crossing back), so no event repeats at a restart.
    At an event the next mode is chosen by :meth:`HybridAutomaton.select` from the arm's state,
    and when no mode is consistent on ``xdot = 0`` the run continues on the Filippov sliding
    dynamics (the equivalent feedforward). Force peaks are located as the non-terminal roots of
    ``df/dt = K_e xdot + B_e xddot`` falling through 0, plus the switching instants at which
    ``df/dt`` jumps from positive to negative.

    A numerical solution resolves motion down to its rounding level only (about 1e-13 of the
    largest velocity here), below which the signs the laws read are noise: a crossing of
    ``xdot = 0`` with ``|xddot| < resolution * max|xddot|``, or of ``xddot = 0`` with
    ``|xdot| < resolution * max|xdot|``, means the normal motion has decayed below the
    resolution; from then on (``ArmTrajectory.resolution_time``) the mode is kept and only the
    contact guards are watched. Force maxima with ``|xddot| < resolution * max|xddot|`` are not
    reported either. (The exact engine :func:`hybrid.simulate` goes on switching on ever smaller
    oscillations; :func:`check_decoupling` leaves those events out, by the same criterion.)

    See Also
    --------
    hybrid.arm.check_decoupling : The run against the 1-DOF model.
    hybrid.arm.run_checks : Both checks of a task.

    Examples
    --------
    >>> import dataclasses
    >>> from hybrid.arm import load_arm_task
    >>> task = load_arm_task("example:arm_planar2")
    >>> task = dataclasses.replace(task, scenario=dataclasses.replace(task.scenario, duration=0.05))  # quick
    >>> from hybrid.arm import simulate_arm
    >>> arm = simulate_arm(task)
    >>> round(arm.peaks[0].force, 2)  # [N]: above the reference ff = 10 N
    18.16
    """
    if task.scenario.sampling is not None:  # the sampled-data loop (simulation.sample_rate)
        from .sampled_run import simulate_arm_sampled

        return simulate_arm_sampled(task, rtol=rtol, atol=atol, max_events=max_events)
    eta = check.number("resolution", resolution, positive=True)
    start = time.perf_counter()
    robot = load_robot(task.robot)
    frame = task.frame()
    y = initial_state(task, robot, frame)
    xi0 = frame.E @ (robot.kinematics(y[: robot.nv], y[robot.nv:]).p - frame.point)
    plant = _Plant(task, robot, Controller(task, frame, xi0[1:]), robot.plant(task.model_error))
    sc = task.scenario
    env, T = sc.environment, sc.duration
    auto = build_automaton(sc)
    t, x, v = 0.0, sc.initial_position, sc.initial_velocity
    segments: list[ArmSegment] = []
    events: list[Event] = []
    peaks: list[Peak] = []
    scratch: list = []
    on0 = {Surface.CONTACT} if x == env.surface else set()
    if v == 0.0 and sc.switching:
        on0.add(Surface.VELOCITY)
    if env.contact == "unilateral" and env.force(x, v) == 0.0:
        on0.add(Surface.FORCE)
    mode: Mode | SlidingMode | None = auto.select(None, x, v, frozenset()).mode
    if mode is None:
        mode = _sliding_mode(auto, None, x, v, 0.0, events, scratch, T)
    on = frozenset(on0)
    scale = {"v": abs(v), "a": 0.0}  # running maxima of |xdot| and |xddot|
    resolved_until: float | None = None
    while True:
        par = control_params(mode)
        cache: dict = {}

        def ev_at(tt: float, yy: np.ndarray, par: ControlParams = par, cache: dict = cache) -> _Eval:
            key = (tt, yy.tobytes())
            hit = cache.get(key)
            if hit is None:
                hit = plant.evaluate(yy, par, tt)
                cache.clear()
                cache[key] = hit
                scale["v"], scale["a"] = max(scale["v"], abs(hit.v)), max(scale["a"], abs(hit.a))
            return hit

        def rhs(tt: float, yy: np.ndarray) -> np.ndarray:
            return np.concatenate([yy[robot.nv:], ev_at(tt, yy).qdd])

        guards = _event_guards(auto, mode, on, x, v, switching=resolved_until is None)
        funcs = []
        for g, direction in guards:
            def fn(tt: float, yy: np.ndarray, g: Any = g) -> float:
                return _guard_value(g, ev_at(tt, yy))
            fn.terminal, fn.direction = True, direction
            funcs.append(fn)
        with_peaks = par.contact and not isinstance(mode, SlidingMode)
        if with_peaks:
            def slope(tt: float, yy: np.ndarray) -> float:
                e = ev_at(tt, yy)
                return env.stiffness * e.v + env.damping * e.a
            slope.terminal, slope.direction = False, -1
            funcs.append(slope)
        sol = solve_ivp(rhs, (t, T), y, method="DOP853", rtol=rtol, atol=atol, events=funcs or None,
                        dense_output=True)
        if sol.status == -1:
            raise HybridModelError(f"the arm's integration failed at t = {sol.t[-1]:.9g} s: {sol.message}")
        t_end = float(sol.t[-1])
        segments.append(ArmSegment(t, t_end, mode, sol.sol))
        if with_peaks:
            for te, ye in zip(sol.t_events[-1], sol.y_events[-1], strict=True):
                e = ev_at(float(te), ye)
                if abs(e.a) >= eta * scale["a"]:
                    peaks.append(Peak(float(te), e.f))
        y = sol.y[:, -1].copy()
        if sol.status == 0 or t_end >= T or isinstance(mode, SlidingMode):
            break
        t = t_end
        before = ev_at(t, y)
        fired = {g.surface for (g, _), te in zip(guards, sol.t_events[: len(guards)], strict=True) if len(te)}
        on = frozenset(fired)
        if not on & {Surface.CONTACT, Surface.FORCE} and (
                (Surface.VELOCITY in on and abs(before.a) < eta * scale["a"])
                or (Surface.ACCELERATION in on and abs(before.v) < eta * scale["v"])):
            resolved_until, on = t, frozenset()  # the motion is below the resolution: keep the mode
            x, v = before.x, before.v
            continue
        x = env.surface if Surface.CONTACT in on else before.x
        v = 0.0 if Surface.VELOCITY in on else before.v
        flow = auto.flow(mode)
        new_mode, sliding = handle_event(auto, mode, x, v, (flow.origin, x - flow.origin), t, on, events, scratch, T)
        if sliding is not None:
            new_mode = scratch[-1].mode
        assert new_mode is not None
        after = plant.evaluate(y, control_params(new_mode), t)
        if par.contact and control_params(new_mode).contact:
            s0 = env.stiffness * before.v + env.damping * before.a
            s1 = env.stiffness * after.v + env.damping * after.a
            if s0 > 0.0 > s1:
                peaks.append(Peak(t, before.f))
        mode = new_mode
        if len(events) > max_events:
            raise EventLimitError(max_events, events[-1].surface.value, t, t - events[-min(100, len(events))].t)
    last = segments[-1]
    ev = plant.evaluate(last.sol(last.t1), control_params(last.mode))
    sliding_state = next((State(e.t, e.position, 0.0, e.force) for e in events if e.kind.value == "sliding_start"),
                         None)
    final = State(T, ev.x, ev.v, ev.f)
    peaks.sort(key=lambda p: p.t)
    return ArmTrajectory(task, tuple(segments), tuple(events), tuple(peaks), sliding_state, final,
                         time.perf_counter() - start, plant, resolved_until, eta, (scale["v"], scale["a"]))


def _sliding_mode(auto: HybridAutomaton, before: Mode | None, x: float, v: float, t: float, events: list,
                  scratch: list, T: float) -> SlidingMode:
    start_sliding(auto, before, x, v, t, scratch, events, T)
    return scratch[-1].mode


def _event_guards(auto: HybridAutomaton, mode: Mode | SlidingMode, on: frozenset, x: float,
                  v: float, *, switching: bool = True) -> list[tuple[Any, int]]:
    """``(guard, direction)`` for the event functions of ``mode``: a guard the state is on may only
    be crossed back (its direction is minus the sign it takes along the new mode's flow).
    ``switching=False`` leaves out the surfaces of the switching laws."""
    if isinstance(mode, SlidingMode):
        return []  # the sliding regime lasts to the end of the run, as in hybrid.simulate
    flow = auto.flow(mode)
    out = []
    for g in auto.guards(mode):
        if not switching and g.surface in (Surface.VELOCITY, Surface.ACCELERATION, Surface.STIFFNESS):
            continue
        if g.surface not in on:
            out.append((g, 0))
            continue
        s = sign_after(flow, g.cx, g.cv, 0.0, x - flow.origin, v)
        if s != 0:
            out.append((g, -s))
    return out


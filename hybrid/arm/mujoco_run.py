"""The MuJoCo comparison of :mod:`hybrid.arm` (check 2): the same task in MuJoCo as an independent
physics check (:func:`simulate_mujoco`), and its force peaks and sliding onset against a reference
run (:func:`compare_mujoco`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import sampled_kernel as SK
from .. import validate as check
from ..automaton import Signs, build_automaton
from ..errors import HybridModelError, ScenarioError
from ..sampled import SampledLoop
from ..simulate import Trajectory
from .controller import Controller, ControlParams, initial_state
from .robots import Kinematics, Robot, load_robot, optional_import
from .run import ArmTrajectory
from .task import ArmTask, TaskFrame

__all__ = [
    "MujocoComparison",
    "MujocoRun",
    "MujocoSettings",
    "compare_mujoco",
    "simulate_mujoco",
]

@dataclass(frozen=True)
class MujocoSettings:
    """How the task is run in MuJoCo.

    Parameters
    ----------
    timestep
        MuJoCo's time step [s]; the controller runs once per step (zero-order hold).
    impedance
        The constraint impedance d of the contact (``solimp = (d, d, ...)``, MuJoCo's minimum is
        1e-4). A small d makes MuJoCo's soft contact a force law (see :func:`simulate_mujoco`).
    radius
        Radius of the end-effector sphere that touches the plane [m].
    integrator
        MuJoCo's integrator: ``"Euler"`` (semi-implicit), ``"RK4"``, ``"implicit"`` or ``"implicitfast"``.
    """

    timestep: float = 1.0e-5
    impedance: float = 1.0e-4
    radius: float = 0.01
    integrator: str = "Euler"

    def __post_init__(self) -> None:
        object.__setattr__(self, "timestep", check.number("mujoco.timestep", self.timestep, positive=True))
        object.__setattr__(self, "impedance", check.number("mujoco.impedance", self.impedance, positive=True))
        if not 1.0e-4 <= self.impedance < 1.0:
            raise ScenarioError("mujoco.impedance", "a number in [1e-4, 1)", self.impedance)
        object.__setattr__(self, "radius", check.number("mujoco.radius", self.radius, positive=True))
        check.choice("mujoco.integrator", self.integrator, ("Euler", "RK4", "implicit", "implicitfast"))


@dataclass(frozen=True, eq=False)
class MujocoRun:
    """The task run in MuJoCo: normal-axis samples (one per step), switching and check data.

    ``inertia_mismatch`` and ``bias_mismatch`` compare MuJoCo's D and H + G with Pinocchio's at
    ``q0`` (the same URDF); ``force_law_error`` is the largest deviation of MuJoCo's contact force
    from eq. (15) relative to the largest force; ``calibration`` the factor applied to solref.
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    feedforward: np.ndarray
    mass: np.ndarray
    tangential_deviation: float
    switch_times: tuple[float, ...]
    sliding_onset: float | None
    inertia_mismatch: float
    bias_mismatch: float
    force_law_error: float
    calibration: float
    settings: MujocoSettings
    wall_time: float

    @property
    def time_per_simulated_second(self) -> float:
        """MuJoCo's wall time per second of simulated time [s/s]."""
        return self.wall_time / float(self.t[-1] + self.settings.timestep)


def _mujoco_model(task: ArmTask, robot: Robot, frame: TaskFrame, settings: MujocoSettings) -> tuple:
    """MuJoCo's import of the robot's URDF text, with the end-effector sphere and the plane geom
    (the only two geoms: nothing else collides). solref is set later (calibration)."""
    mj = optional_import("mujoco")
    try:
        spec = mj.MjSpec.from_string(robot.urdf)
    except ValueError as err:  # only one's own URDF can be refused: the shipped ones load
        raise ScenarioError("robot.urdf", "a URDF that MuJoCo loads", f"'{robot.spec.urdf}' ({err})") from err
    link, offset = robot.link_of_frame()
    body = spec.body(link)
    if body is None:
        raise HybridModelError(f"robot '{task.robot_name}': MuJoCo has no body '{link}' for the end effector")
    n = frame.E[0]
    sphere = body.add_geom()
    sphere.type, sphere.size = mj.mjtGeom.mjGEOM_SPHERE, [settings.radius, 0.0, 0.0]
    sphere.pos, sphere.density = offset, 0.0
    plane = spec.worldbody.add_geom()
    plane.type, plane.size = mj.mjtGeom.mjGEOM_PLANE, [0.0, 0.0, 1.0]
    plane.pos = frame.point + settings.radius * n  # the sphere touches it when the point reaches the plane
    quat = np.zeros(4)
    mj.mju_quatZ2Vec(quat, -n)  # the plane's normal (local z) points out of the environment
    plane.quat = quat
    d_imp = settings.impedance
    for g in (sphere, plane):
        g.condim = 1  # frictionless, as eq. (15)
        g.solimp = [d_imp, d_imp, 0.001, 0.5, 2.0]
        g.solref = [-1.0, -1.0]
    spec.option.timestep = settings.timestep
    spec.option.integrator = getattr(mj.mjtIntegrator, f"mjINT_{settings.integrator.upper()}")
    try:
        model = spec.compile()
    except ValueError as err:
        raise ScenarioError("robot.urdf", "a URDF that MuJoCo compiles", f"'{robot.spec.urdf}' ({err})") from err
    return mj, model, model.body(link).id, offset


def simulate_mujoco(task: ArmTask, settings: MujocoSettings | None = None) -> MujocoRun:
    """Run the task in MuJoCo with the controller of equation (14) in MuJoCo's loop.

    The robot is MuJoCo's own import of the same URDF text that Pinocchio loads; the controller
    uses **MuJoCo's** D (``mj_fullM``), H + G (``qfrc_bias``), J (``mj_jac``) and Jdot
    (``mj_jacDot``) at the end-effector point, the contact force MuJoCo computes at the current
    state (``mj_forward`` before each step) as the force measurement, and the switching laws on
    the measured normal-axis ``x, xdot, xddot`` (the acceleration MuJoCo computes at the current
    state). The torque is applied as ``qfrc_applied`` for one step (zero-order hold). With
    ``simulation.sample_rate`` the controller runs at the samples only (the time step must divide
    the sample period) and its torque is held over the sample's steps; the laws are the 1-DOF
    sampled loop's (:func:`hybrid.sampled_kernel.sampled_laws`) on the sampled velocity and the
    acceleration MuJoCo computes under the held torque, plus the noise of ``[noise]``.

    The plane is a MuJoCo plane geom with frictionless contact (condim 1) and *direct* solref
    (negative values). MuJoCo's direct solref is a reference acceleration: with
    impedance ``d`` and the approximate inverse effective mass ``A~`` it uses in the
    regulariser (``efc_diagA``, from ``body_invweight0``), a single contact carries the force
    ``f = (s_K pen + s_B pen_dot - d a0) / (d A + (1 - d) A~)`` for ``solref = (-s_K, -s_B)``,
    with ``A = n J D^-1 J^T n`` the exact inverse effective mass and ``a0`` the unconstrained
    normal acceleration. ``solref = (-K_e, -B_e)`` would thus give ``(K_e pen + B_e pen_dot) / A~``
    (N per m/s^2, not eq. 15); with ``s = K_e c, B_e c``, ``c = (1 - d) A~ + d A(q0)`` (the
    ``calibration``) and the smallest ``d`` (1e-4) the contact force is eq. (15) up to
    ``O(d)``. MuJoCo's contact is unilateral (it cannot pull), like ``contact = "unilateral"``.

    See Also
    --------
    hybrid.arm.compare_mujoco : The run against a reference.
    hybrid.arm.MujocoSettings : The time step and contact model.

    Examples
    --------
    >>> import dataclasses
    >>> from hybrid.arm import load_arm_task
    >>> task = load_arm_task("example:arm_planar2")
    >>> task = dataclasses.replace(task, scenario=dataclasses.replace(task.scenario, duration=0.05))  # quick
    >>> from hybrid.arm import MujocoSettings, simulate_mujoco
    >>> run = simulate_mujoco(task, MujocoSettings(timestep=1.0e-5))
    >>> round(float(run.t[-1]), 3)
    0.05
    """
    settings = settings or MujocoSettings()
    start = time.perf_counter()
    robot = load_robot(task.robot)
    frame = task.frame()
    mj, m, bid, offset = _mujoco_model(task, robot, frame, settings)
    d = mj.MjData(m)
    sc = task.scenario
    env = sc.environment
    y0 = initial_state(task, robot, frame)
    nv = robot.nv
    d.qpos[:], d.qvel[:] = y0[:nv], y0[nv:]
    n = frame.E[0]
    jacp, jacd, M = np.zeros((3, nv)), np.zeros((3, nv)), np.zeros((nv, nv))

    def measure() -> tuple[Kinematics, float, float, float, float]:
        mj.mj_forward(m, d)
        R = d.xmat[bid].reshape(3, 3)
        p = d.xpos[bid] + R @ offset
        mj.mj_jac(m, d, jacp, None, p, bid)
        mj.mj_jacDot(m, d, jacd, None, p, bid)
        kin = Kinematics(p, jacp.copy(), jacd @ d.qvel)
        x = frame.normal_position(p)
        xd = float(n @ (kin.J @ d.qvel))
        a = float(n @ (kin.J @ d.qacc + kin.dJv))
        f = 0.0
        for i in range(d.ncon):
            f += float(d.efc_force[d.contact[i].efc_address])
        return kin, x, xd, a, f

    # calibration of the direct solref to eq. (15) (see the docstring)
    mj.mj_forward(m, d)
    mj.mj_fullM(m, d, M)
    kin0 = measure()[0]
    A0 = float(n @ kin0.J @ np.linalg.solve(M, kin0.J.T) @ n)
    At = float(m.body_invweight0[bid, 0])
    dimp = settings.impedance
    c = (1.0 - dimp) * At + dimp * A0
    for gid in range(m.ngeom):
        m.geom_solref[gid] = [-env.stiffness * c, -max(env.damping, 1e-12) * c]
    # D and H + G of MuJoCo against Pinocchio's at (q0, qdot0)
    Dp, hp = robot.dynamics(y0[:nv], y0[nv:])
    mj.mj_forward(m, d)
    mj.mj_fullM(m, d, M)
    inertia_mismatch = float(np.max(np.abs(M - Dp)) / np.max(np.abs(Dp)))
    bias_mismatch = float(np.max(np.abs(d.qfrc_bias - hp)) / max(np.max(np.abs(hp)), 1e-300))

    ctrl = Controller(task, frame, (frame.E @ (kin0.p - frame.point))[1:])
    auto = build_automaton(sc)
    mode = auto.select(None, sc.initial_position, sc.initial_velocity, frozenset()).mode
    if mode is None:
        mode = auto.select(None, sc.initial_position, sc.initial_velocity, frozenset(), nominal=True,
                           forced={"v": 1}).mode
    steps = int(math.ceil(sc.duration / settings.timestep - 1e-9))
    sub, sampled = _sample_steps(sc, settings), sc.sampling is not None
    if sampled:  # the 1-DOF sampled loop's M_0, ff_0 and laws (hybrid.sampled_kernel), its noise stream
        lp = SampledLoop(sc)
        st = lp.initial_state()
        mass, ff = float(st[SK.S_M]), float(st[SK.S_FF])
        noise = sc.noise.samples(lp.n) if sc.noise is not None else np.zeros(lp.n)
    rec = np.zeros((steps, 6))
    tan_dev, switches, law_err, fmax = 0.0, [], 0.0, 0.0
    for k in range(steps):
        kin, x, xd, a, f = measure()
        if d.ncon:
            pen_force = env.force(x, xd)
            law_err = max(law_err, abs(f - max(pen_force, 0.0)))
        fmax = max(fmax, abs(f))
        if sampled:
            if k % sub == 0:  # a sample: the laws on v_k and the measured a_k (under the held torque)
                j = k // sub
                if j:
                    new_mass, new_ff = SK.sampled_laws(lp.mass_law, lp.ff_law, lp.m_lo, lp.m_hi, lp.ff_lo, lp.ff_hi,
                                                       mass, ff, xd, a + noise[j])
                    if new_mass != mass or new_ff != ff:
                        switches.append(k * settings.timestep)
                    mass, ff = new_mass, new_ff
                mj.mj_fullM(m, d, M)
                par = ControlParams(bool(d.ncon), mass, ff, sc.impedance.stiffness)
                d.qfrc_applied[:] = ctrl.torque(d.qpos.copy(), d.qvel.copy(), kin, M, d.qfrc_bias.copy(), f, par,
                                                k * settings.timestep)
            xi_t = (frame.E @ (kin.p - frame.point))[1:] - ctrl.xi_ref
            tan_dev = max(tan_dev, float(np.linalg.norm(xi_t)) if xi_t.size else 0.0)
            rec[k] = (k * settings.timestep, x, xd, f, ff, mass)
            mj.mj_step(m, d)  # qfrc_applied is held until the next sample
            continue
        signs = Signs(_sign(xd), _sign(a), _sign(x - env.surface), _sign(f), 0)
        new, _ = auto._law(mode, signs, x, xd, False)
        if new.feedforward != mode.feedforward or new.mass != mode.mass:
            switches.append(k * settings.timestep)
        mode = new
        mj.mj_fullM(m, d, M)
        par = ControlParams(bool(d.ncon), mode.mass, mode.feedforward, mode.stiffness)
        d.qfrc_applied[:] = ctrl.torque(d.qpos.copy(), d.qvel.copy(), kin, M, d.qfrc_bias.copy(), f, par,
                                        k * settings.timestep)
        xi_t = (frame.E @ (kin.p - frame.point))[1:] - ctrl.xi_ref
        tan_dev = max(tan_dev, float(np.linalg.norm(xi_t)) if xi_t.size else 0.0)
        rec[k] = (k * settings.timestep, x, xd, f, mode.feedforward, mode.mass)
        mj.mj_step(m, d)
    onset = _chatter_onset(switches, settings.timestep)
    return MujocoRun(rec[:, 0], rec[:, 1], rec[:, 2], rec[:, 3], rec[:, 4], rec[:, 5], tan_dev, tuple(switches),
                     onset, inertia_mismatch, bias_mismatch, law_err / max(fmax, 1e-300), c, settings,
                     time.perf_counter() - start)


def _sign(x: float) -> int:
    return (x > 0.0) - (x < 0.0)


def _sample_steps(sc: Any, settings: MujocoSettings) -> int:
    """MuJoCo steps per controller sample (1 without ``simulation.sample_rate``); the time step must
    divide the sample period (to 1e-6)."""
    if sc.sampling is None:
        return 1
    ratio = sc.sampling.period / settings.timestep
    sub = round(ratio)
    if sub < 1 or abs(ratio - sub) > 1e-6 * ratio:
        raise ScenarioError("mujoco.timestep", f"a divisor of the sample period {sc.sampling.period:g} s "
                            f"(simulation.sample_rate = {sc.sampling.rate:g} Hz)", f"{settings.timestep:g} s")
    return sub


def _chatter_onset(switches: Sequence[float], dt: float, count: int = 10, window: int = 20) -> float | None:
    """The first switching instant followed by ``count`` switches each within ``window`` steps of
    the previous one: the discrete-time picture of a sliding regime (chattering)."""
    s = np.asarray(switches)
    if s.size <= count:
        return None
    close = np.diff(s) <= window * dt * (1.0 + 1e-9)
    for i in range(s.size - count):
        if close[i: i + count].all():
            return float(s[i])
    return None


@dataclass(frozen=True)
class MujocoComparison:
    """MuJoCo's force peaks and sliding onset against a reference run.

    ``peaks`` rows are ``(t_ref, f_ref, t_mujoco, f_mujoco, relative force difference)``; the
    tolerances are the ones stated in :func:`compare_mujoco`.
    """

    peaks: tuple[tuple[float, float, float, float, float], ...]
    peak_error: float
    peak_tolerance: float
    sliding_onset_reference: float | None
    sliding_onset_mujoco: float | None
    sliding_onset_error: float | None
    onset_tolerance: float
    final_force_error: float

    @property
    def passed(self) -> bool:
        """Every compared peak within ``peak_tolerance`` and the sliding onsets agree.

        Either both runs slide, with onsets within ``onset_tolerance``, or neither does.
        """
        onset_ok = (self.sliding_onset_reference is None) == (self.sliding_onset_mujoco is None) and (
            self.sliding_onset_error is None or self.sliding_onset_error <= self.onset_tolerance)
        return self.peak_error <= self.peak_tolerance and onset_ok

    def to_dict(self) -> dict[str, Any]:
        """The comparison as JSON: the peak rows by name, the errors, tolerances and :attr:`passed`."""
        return {"peaks": [dict(zip(("t_reference", "force_reference", "t_mujoco", "force_mujoco", "relative_error"),
                                   row, strict=True)) for row in self.peaks],
                "peak_error": self.peak_error, "peak_tolerance": self.peak_tolerance,
                "sliding_onset_reference": self.sliding_onset_reference,
                "sliding_onset_mujoco": self.sliding_onset_mujoco, "sliding_onset_error": self.sliding_onset_error,
                "onset_tolerance": self.onset_tolerance, "final_force_error": self.final_force_error,
                "passed": self.passed}


def compare_mujoco(reference: Trajectory | ArmTrajectory, run: MujocoRun, *, peaks: int = 3,
                   peak_tolerance: float | None = None, onset_tolerance: float | None = None) -> MujocoComparison:
    """Compare the first ``peaks`` force peaks and the sliding onset of ``run`` with ``reference``.

    Each reference peak is matched with the largest MuJoCo force within a window of half the
    distance to the neighbouring reference peaks (at most 5 ms). The default tolerances:

    * peak force, ``20 d`` relative (2e-3 at the default impedance ``d = 1e-4``). Two effects:
      MuJoCo's soft contact adds ``d a0 / A~`` to eq. (15) (:func:`simulate_mujoco`; ``a0`` the
      unconstrained normal acceleration, which contains ``ff / M_d`` and the compensation
      ``A f`` of eq. 14), 1-3 ``d`` of the peak force in the tests, proportional to ``d``; and the
      semi-implicit Euler step with the torque held for one step, ``O(omega dt)`` in phase
      (``omega = sqrt(K_e/M_d)``, 1e-3 rad for 100 rad/s at dt = 1e-5 s) but second order in the
      value of a maximum, so that halving or doubling dt hardly moves the peaks. Because the
      soft-contact term jumps with ``a0`` when the law switches at ``xdot = 0``, MuJoCo's sampled
      maximum can sit at that switch, which follows the true maximum by about ``B_e / K_e``
      (0.1 ms in the tests): peak *times* are reported, not checked.
    * sliding onset, ``10 dt + 1e-4 T``: the discrete law sees ``xdot = 0`` within a step, the
      chattering is recognised at the first switch of the regime, and the trajectory itself is
      ``O(dt)`` away from the exact one.

    See Also
    --------
    hybrid.arm.simulate_mujoco : The MuJoCo run.
    hybrid.arm.run_checks : Both checks of a task.

    Examples
    --------
    >>> import dataclasses
    >>> from hybrid.arm import load_arm_task
    >>> task = load_arm_task("example:arm_planar2")
    >>> task = dataclasses.replace(task, scenario=dataclasses.replace(task.scenario, duration=0.05))  # quick
    >>> from hybrid.arm import MujocoSettings, compare_mujoco, simulate_arm, simulate_mujoco
    >>> comparison = compare_mujoco(simulate_arm(task), simulate_mujoco(task, MujocoSettings(timestep=1.0e-5)), peaks=1)
    >>> comparison.passed, bool(comparison.peak_error < comparison.peak_tolerance)
    (True, True)
    """
    T = float(run.t[-1] + run.settings.timestep)
    ref_peaks = list(reference.peaks)[:peaks]
    rows = []
    times = [p.t for p in reference.peaks]
    for i, p in enumerate(ref_peaks):
        lo = (p.t - times[i - 1]) / 2 if i > 0 else 5e-3
        hi = (times[i + 1] - p.t) / 2 if i + 1 < len(times) else 5e-3
        sel = (run.t >= p.t - min(lo, 5e-3)) & (run.t <= p.t + min(hi, 5e-3))
        if not sel.any():
            rows.append((p.t, p.force, math.nan, math.nan, math.inf))
            continue
        j = np.flatnonzero(sel)[np.argmax(run.force[sel])]
        rows.append((p.t, p.force, float(run.t[j]), float(run.force[j]), abs(run.force[j] - p.force) / abs(p.force)))
    err = max((r[4] for r in rows), default=0.0)
    if peak_tolerance is None:
        peak_tolerance = 20.0 * run.settings.impedance
    ref_onset = reference.sliding.t if reference.sliding is not None else None
    onset_err = None if ref_onset is None or run.sliding_onset is None else abs(run.sliding_onset - ref_onset)
    tol = onset_tolerance if onset_tolerance is not None else 10 * run.settings.timestep + 1e-4 * T
    f_ref = reference.final.force
    final_err = abs(float(run.force[-1]) - f_ref) / max(abs(f_ref), 1e-300)
    return MujocoComparison(tuple(rows), err, peak_tolerance, ref_onset, run.sliding_onset, onset_err, tol,
                            final_err)


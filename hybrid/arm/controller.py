"""The controller of eq. (14) of :mod:`hybrid.arm`, on given D, H + G, J and Jdot qdot.

One implementation for both runs: :mod:`hybrid.arm.run` feeds it Pinocchio's model,
:mod:`hybrid.arm.mujoco_run` MuJoCo's. It also gives the initial state of a task
(:func:`initial_state`) and raises :class:`SingularConfigurationError` where eq. (13) has no
well-defined ``J^-1``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..automaton import Mode
from ..errors import HybridModelError
from ..records import SlidingMode
from .robots import Kinematics, Robot
from .task import ArmTask, TaskFrame

__all__ = [
    "ControlParams",
    "Controller",
    "SingularConfigurationError",
    "control_params",
    "initial_state",
]

class SingularConfigurationError(HybridModelError):
    """The task Jacobian is (near) singular: equation (13) has no well-defined ``J^-1``.

    Attributes
    ----------
    sigma_min, threshold
        Its smallest singular value and the threshold it fell below.
    t
        Time of the run [s] (``None`` outside a run).
    """

    def __init__(self, sigma_min: float, threshold: float, t: float | None, q: np.ndarray) -> None:
        self.sigma_min, self.threshold, self.t = sigma_min, threshold, t
        at = "" if t is None else f" at t = {t:.9g} s"
        super().__init__(f"singular configuration{at}: sigma_min(J) = {sigma_min:.3g} < singular_threshold = "
                         f"{threshold:.3g} (q = {np.array2string(np.asarray(q), precision=4)}); "
                         f"choose q0 or the plane away from the singularity")


class ControlParams(NamedTuple):
    """What the controller reads of the current mode: in contact or not, ``M_d``, ``FF`` and ``K_d``
    of eq. (12) (the normal axis)."""

    contact: bool
    mass: float
    feedforward: float
    stiffness: float


def control_params(mode: Mode | SlidingMode) -> ControlParams:
    """The :class:`ControlParams` of a mode of the automaton, or of a Filippov sliding mode (its
    equivalent feedforward, which keeps ``xddot = 0``)."""
    if isinstance(mode, SlidingMode):  # Filippov: the equivalent feedforward keeps xddot = 0
        return ControlParams(mode.contact, mode.plus.mass, mode.equivalent_feedforward, mode.plus.stiffness)
    return ControlParams(mode.contact, mode.mass, mode.feedforward, mode.stiffness)


@dataclass(frozen=True, eq=False)
class Controller:
    """Eq. (14) on given D, H + G, J, Jdot qdot (from Pinocchio or from MuJoCo)."""

    task: ArmTask
    frame: TaskFrame
    xi_ref: np.ndarray  # tangential reference (initial tangential coordinates)

    def torque(self, q: np.ndarray, v: np.ndarray, kin: Kinematics, D: np.ndarray, h: np.ndarray, f: float,
               par: ControlParams, t: float | None = None) -> np.ndarray:
        """``tau`` of eq. (14) given the measured contact force ``f`` on the environment."""
        E, sc, tan, post = self.frame.E, self.task.scenario, self.task.tangential, self.task.posture
        Jt = E @ kin.J
        xi = E @ (kin.p - self.frame.point)
        xid = Jt @ v
        a_d = np.empty(E.shape[0])
        x = xi[0] + self.frame.surface
        # eq. (12): F_ext = -f on the normal axis, 0 on the (frictionless) tangential axes
        a_d[0] = (par.feedforward - f - sc.impedance.damping * xid[0] - par.stiffness * x) / par.mass
        a_d[1:] = (-tan.damping * xid[1:] - tan.stiffness * (xi[1:] - self.xi_ref)) / tan.mass
        sigma = np.linalg.svd(Jt, compute_uv=False)
        if sigma[-1] < self.task.singular_threshold:
            raise SingularConfigurationError(float(sigma[-1]), self.task.singular_threshold, t, q)
        rhs = a_d - E @ kin.dJv
        if Jt.shape[0] == Jt.shape[1]:
            qdd = np.linalg.solve(Jt, rhs)  # eq. (13), J^-1
        else:  # eq. (13) with the dynamically consistent inverse and the null-space posture term
            DinvJT = np.linalg.solve(D, Jt.T)
            Jbar = DinvJT @ np.linalg.inv(Jt @ DinvJT)
            qdd0 = -post.stiffness * (q - np.array(self.task.q0)) - post.damping * v
            qdd = Jbar @ rhs + qdd0 - Jbar @ (Jt @ qdd0)
        return D @ qdd + h + kin.J.T @ (self.frame.E[0] * f)  # eq. (14): F = n f


def initial_state(task: ArmTask, robot: Robot, frame: TaskFrame) -> np.ndarray:
    """``(q0, qdot0)`` with the end effector moving at ``initial_velocity`` along n."""
    q0 = np.array(task.q0)
    kin = robot.kinematics(q0, np.zeros(robot.nv))
    Jt = frame.E @ kin.J
    sigma = np.linalg.svd(Jt, compute_uv=False)
    if sigma[-1] < task.singular_threshold:
        raise SingularConfigurationError(float(sigma[-1]), task.singular_threshold, 0.0, q0)
    xid = np.zeros(frame.E.shape[0])
    xid[0] = task.scenario.initial_velocity
    D, _ = robot.dynamics(q0, np.zeros(robot.nv))
    DinvJT = np.linalg.solve(D, Jt.T)
    qd0 = DinvJT @ np.linalg.solve(Jt @ DinvJT, xid)  # Jbar xdot: the least kinetic energy
    return np.concatenate([q0, qd0])


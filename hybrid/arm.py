"""The n-DOF impedance controller of section 2.1 on rigid-body robot models, and its contact task.

The arm obeys eq. (1), ``tau - J^T F = D(q) qddot + H(q, qdot) + G(q)``, with D, H, G and the
end-effector Jacobian J from Pinocchio (a URDF). The controller is eq. (14)::

    tau = D Jinv (Xddot_d - Jdot qdot) + H + G + J^T F,          (13), (14)
    Xddot_d = M_d^-1 (F_ext + FF - B_d Xdot - K_d X)             (12)

in a task frame ``(n, t_1, t_2)`` whose first axis is the plane's normal n. The normal axis
carries the impedance of the scenario (with its switching laws, :mod:`hybrid.model`); the
tangential axes a stiff position hold at their initial position (:class:`TaskImpedance`). F is
the force the end effector applies to the plane, ``F = n f`` with the spring-damper of eq. (15)
``f = K_e (d - d_e) + B_e d_dot`` (``d = n . x``) in contact and 0 otherwise; the
environment's reaction enters (12) as ``F_ext = -F``.

``Jinv`` is ``J^-1`` for a square task Jacobian (the planar arm). For a redundant arm (Panda:
7 joints, 3 task coordinates) it is the **dynamically consistent generalized inverse**
``Jbar = D^-1 J^T (J D^-1 J^T)^-1``, and eq. (13) becomes
``qddot_d = Jbar (Xddot_d - Jdot qdot) + (I - Jbar J) qddot_0`` with the null-space posture
term ``qddot_0 = -K_n (q - q_0) - B_n qdot`` (:class:`Posture`); since ``J (I - Jbar J) = 0``
the posture term cannot disturb the task axes. When the smallest singular value of the task
Jacobian falls below ``ArmTask.singular_threshold`` the run stops with
:class:`SingularConfigurationError` (no damped least squares: a silently wrong torque would
break the decoupling that eq. 14 promises).

:func:`simulate_arm` integrates the closed loop with scipy's DOP853 at tight tolerances; the
events (contact plane, force sign, ``xdot = 0``, ``xddot = 0``) are roots of the arm's own
normal-axis state (its acceleration from the forward dynamics, Pinocchio's ABA), and the mode
that follows each event is chosen by the hybrid automaton of the scenario
(:mod:`hybrid.automaton`), exactly as in :func:`hybrid.simulate`. :func:`check_decoupling`
compares the result with :func:`hybrid.simulate` (section 2.1: the controlled arm is the 1-DOF
model along the normal). :func:`simulate_mujoco` runs the same task in MuJoCo as an independent
physics check, and :func:`compare_mujoco` compares its force peaks and sliding onset.

A robot is a name of :data:`ROBOTS` or a :class:`RobotSpec` of one's own URDF
(:func:`urdf_robot`, ``[robot] urdf = "my_arm.urdf"`` in a scenario file).

Pinocchio (``pin``), ``example-robot-data`` and ``mujoco`` are the optional ``robot`` extra;
they are imported on first use only.
"""

from __future__ import annotations

import functools
import importlib
import math
import os
import time
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

from . import validate as check
from .automaton import HybridAutomaton, Mode, Signs, Surface, build_automaton, sign_after
from .errors import EventLimitError, HybridModelError, ScenarioError
from .records import Event, Peak, SlidingMode, State
from .scenario import Scenario, read_toml, scenario_from_dict, scenario_source
from .simulate import Trajectory, handle_event, simulate, start_sliding

__all__ = [
    "ROBOTS",
    "ArmTask",
    "ArmTrajectory",
    "DecouplingReport",
    "MujocoComparison",
    "MujocoRun",
    "MujocoSettings",
    "Plane",
    "Posture",
    "Robot",
    "RobotSpec",
    "SingularConfigurationError",
    "TaskImpedance",
    "arm_task_from_dict",
    "check_decoupling",
    "compare_mujoco",
    "load_arm_task",
    "load_robot",
    "place_plane",
    "run_checks",
    "simulate_arm",
    "simulate_mujoco",
    "urdf_robot",
]

_ROBOT_DIR = Path(__file__).resolve().parent / "robots"
_ERD = "example-robot-data:"
_EXTRA = "install the 'robot' extra: pip install 'impedance-switching[robot]'"


class SingularConfigurationError(HybridModelError):
    """The task Jacobian is (near) singular: eq. (13) has no well-defined ``J^-1``.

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


_OPTIONAL_MODULES = frozenset({"pinocchio", "mujoco", "example_robot_data"})


def _import(name: str) -> Any:
    """Import an optional dependency (the ``robot`` extra) on first use, so that ``import hybrid.arm``
    needs numpy and scipy only. (A dynamic import: the static check of tests/test_architecture.py
    does not see it; pinocchio and mujoco are used by this module alone.)"""
    if name not in _OPTIONAL_MODULES:  # never a name from the user's input
        raise ValueError(f"module: expected one of {sorted(_OPTIONAL_MODULES)}, got {name!r}")
    try:
        return importlib.import_module(name)
    except ImportError as err:
        raise ImportError(f"hybrid.arm needs the Python package '{name}': {_EXTRA}") from err


# -- robot models -------------------------------------------------------------------------------
@dataclass(frozen=True)
class RobotSpec:
    """Where a robot's URDF is and how it is used.

    Parameters
    ----------
    name
        The name used by ``--robot`` and ``[robot].name`` (for one's own URDF, a label).
    urdf
        A file of ``hybrid/robots/``, ``"example-robot-data:<path under robots/>"``, or the
        absolute path of one's own URDF (:func:`urdf_robot`).
    end_effector
        The Pinocchio frame whose origin is the task point.
    task_axes
        Orthonormal world directions spanned by the task coordinates: ``e_x, e_z`` for the
        planar arm (motion in the x-z plane), the identity for a spatial arm.
    q0
        A default, non-singular initial configuration [rad].
    locked
        Joints made fixed before loading (the Panda's fingers).
    """

    name: str
    urdf: str
    end_effector: str
    task_axes: tuple[tuple[float, float, float], ...]
    q0: tuple[float, ...]
    locked: tuple[str, ...] = ()


_I3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
ROBOTS: dict[str, RobotSpec] = {
    "planar2": RobotSpec("planar2", "planar2.urdf", "ee", ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)), (0.2, 1.4)),
    "panda": RobotSpec("panda", _ERD + "panda_description/urdf/panda.urdf", "panda_hand_tcp", _I3,
                       (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785), ("panda_finger_joint1", "panda_finger_joint2")),
    "ur5": RobotSpec("ur5", _ERD + "ur_description/urdf/ur5_robot.urdf", "tool0", _I3,
                     (0.0, -1.2, 1.6, -1.97, -1.5708, 0.0)),
}


def _urdf_text(spec: RobotSpec) -> str:
    """The URDF of ``spec`` with what eq. (1) does not model removed: visual and collision
    geometry (meshes), transmissions, joint ``<dynamics>`` (friction, damping); ``locked``
    joints become fixed. Pinocchio and MuJoCo both load this same text."""
    if spec.urdf.startswith(_ERD):
        import importlib.metadata as md

        try:
            dist = md.distribution("example-robot-data")
        except md.PackageNotFoundError as err:
            raise ImportError(f"robot '{spec.name}' needs the package 'example-robot-data': {_EXTRA}") from err
        path = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))) / spec.urdf[len(_ERD):]
    elif Path(spec.urdf).is_absolute():  # one's own URDF (urdf_robot): its errors are the input's
        return _user_urdf_text(spec)
    else:
        path = _ROBOT_DIR / spec.urdf
    return _strip_urdf(ET.fromstring(path.read_text(encoding="utf-8")), spec)


MAX_URDF_BYTES = 16 << 20


def _user_urdf_text(spec: RobotSpec) -> str:
    """:func:`_urdf_text` of a user's file, every problem a :class:`ScenarioError` of ``robot.urdf``."""
    path = Path(spec.urdf)
    raw = check.read_bounded(path, "robot.urdf", "URDF file", MAX_URDF_BYTES)
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as err:
        raise ScenarioError("robot.urdf", "a URDF file (XML)", f"'{path}' ({err})") from err
    if root.tag != "robot":
        raise ScenarioError("robot.urdf", "a URDF file (root element <robot>)", f"'{path}' (root <{root.tag}>)")
    joints = [j.get("name") for j in root.findall("joint")]
    for i, name in enumerate(spec.locked):
        if name not in joints:
            import difflib

            close = difflib.get_close_matches(name, [j for j in joints if j], n=1)
            raise ScenarioError(f"robot.locked[{i}]", f"a joint of '{path.name}'", repr(name),
                                f"did you mean '{close[0]}'?" if close else "")
    return _strip_urdf(root, spec)


def _strip_urdf(root: ET.Element, spec: RobotSpec) -> str:
    """The URDF text without geometry, transmissions and joint dynamics; locked joints fixed."""
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in ("visual", "collision", "transmission", "gazebo") or (
                    parent.tag == "joint" and child.tag == "dynamics"):
                parent.remove(child)
    for joint in root.findall("joint"):
        if joint.get("name") in spec.locked:
            joint.set("type", "fixed")
            for child in list(joint):
                if child.tag in ("limit", "mimic", "axis"):
                    joint.remove(child)
    return ET.tostring(root, encoding="unicode")


class Kinematics(NamedTuple):
    """End-effector position ``p``, linear Jacobian ``J`` (3 x nv, world frame) and ``Jdot qdot``."""

    p: np.ndarray
    J: np.ndarray
    dJv: np.ndarray


@dataclass(frozen=True, eq=False)
class Robot:
    """A URDF loaded into Pinocchio: the D, H + G, J and Jdot qdot of eqs. (1)-(4).

    Build with :func:`load_robot`. ``data`` is Pinocchio's workspace (mutated by every call).
    """

    spec: RobotSpec
    urdf: str
    model: Any
    data: Any
    frame_id: int

    @property
    def nv(self) -> int:
        """Number of velocity coordinates (joints) of the Pinocchio model."""
        return int(self.model.nv)

    @property
    def task_axes(self) -> np.ndarray:
        """The robot's task axes (``spec.task_axes``) as the rows of an array."""
        return np.array(self.spec.task_axes, dtype=float)

    def kinematics(self, q: np.ndarray, v: np.ndarray) -> Kinematics:
        """``p``, ``J`` and ``Jdot qdot`` (the classical acceleration of the point at ``qddot = 0``)."""
        pin = _import("pinocchio")
        model, data, fid = self.model, self.data, self.frame_id
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacement(model, data, fid)
        p = data.oMf[fid].translation.copy()
        dJv = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear.copy()
        pin.computeJointJacobians(model, data, q)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3].copy()
        return Kinematics(p, J, dJv)

    def dynamics(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``D(q)`` (CRBA) and ``H(q, qdot) + G(q)`` (RNEA at zero acceleration) of eq. (1)."""
        pin = _import("pinocchio")
        D = pin.crba(self.model, self.data, q)
        D = np.triu(D) + np.triu(D, 1).T
        return D, pin.nonLinearEffects(self.model, self.data, q, v).copy()

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``qddot`` of eq. (2) (Pinocchio's ABA; ``tau`` already includes ``-J^T F``)."""
        pin = _import("pinocchio")
        return pin.aba(self.model, self.data, q, v, tau).copy()

    def link_of_frame(self) -> tuple[str, np.ndarray]:
        """The link moved by the end effector's parent joint and the end effector's offset in it."""
        frame = self.model.frames[self.frame_id]
        pin = _import("pinocchio")
        for f in self.model.frames:
            if f.parentJoint == frame.parentJoint and f.type == pin.FrameType.BODY:
                return f.name, frame.placement.translation.copy()
        raise HybridModelError(f"robot '{self.spec.name}': no link for joint {frame.parentJoint}")


def load_robot(name: str | RobotSpec) -> Robot:
    """Load the robot ``name`` of :data:`ROBOTS` (``planar2``, ``panda``, ``ur5``), or a
    :class:`RobotSpec` (one's own URDF, :func:`urdf_robot`), into Pinocchio.

    Raises
    ------
    ScenarioError
        For an unknown name (the closest one is suggested); for one's own URDF, a file that
        cannot be read or loaded, an unknown end-effector frame or locked joint, or more task
        axes than joints (``robot.urdf``, ``robot.frame``, ``robot.locked``, ``robot.task_axes``).
    ImportError
        When Pinocchio (or example-robot-data for a real arm) is not installed.
    """
    if isinstance(name, RobotSpec):
        if name.name in ROBOTS and ROBOTS[name.name] == name:
            return _load_robot(name.name)
        return _load_spec(name)
    spec = ROBOTS.get(name) if isinstance(name, str) else None
    if spec is None:
        import difflib

        close = difflib.get_close_matches(str(name), list(ROBOTS), n=1, cutoff=0.4)
        raise ScenarioError("robot.name", "one of " + ", ".join(ROBOTS), repr(name)[:80],
                            f"did you mean '{close[0]}'?" if close else "")
    return _load_robot(name)


def _spec(robot: str | RobotSpec) -> RobotSpec:
    """The :class:`RobotSpec` of a name of :data:`ROBOTS` or of a spec."""
    return robot if isinstance(robot, RobotSpec) else load_robot(robot).spec


def urdf_robot(urdf: str | Path, frame: str, q0: Sequence[float], *, name: str | None = None,
               task_axes: Sequence[Sequence[float]] = _I3, locked: Sequence[str] = (),
               base: str | Path | None = None) -> RobotSpec:
    """The :class:`RobotSpec` of one's own URDF (``[robot] urdf = ...`` of a scenario file).

    Parameters
    ----------
    urdf
        Path of the URDF file; a relative path is resolved against ``base`` (the scenario
        file's directory; default the working directory). Meshes are not needed: visual and
        collision geometry is dropped (eq. 1 needs the kinematics and the ``<inertial>`` data).
    frame
        The link (or joint) whose origin is the task point, the end effector.
    q0
        The initial configuration [rad, m], one value per moving joint (the URDF's order).
    name
        A label for the outputs (default: the file's stem).
    task_axes
        Orthonormal world directions spanned by the task coordinates (default the identity,
        a spatial arm; ``[[1, 0, 0], [0, 0, 1]]`` for an arm moving in the x-z plane).
    locked
        Joints made fixed before loading (grippers, fingers).

    Returns
    -------
    RobotSpec
        Checked when loaded (:func:`load_robot`, done by :class:`ArmTask`).
    """
    if not isinstance(urdf, (str, Path)) or not str(urdf).strip():
        raise ScenarioError("robot.urdf", "the path of a URDF file (a string)", repr(urdf)[:200])
    path = Path(urdf).expanduser()
    if not path.is_absolute():
        path = Path(base if base is not None else Path.cwd()) / path
    path = Path(os.path.abspath(path))
    if not isinstance(frame, str) or not frame:
        raise ScenarioError("robot.frame", "the name of the end-effector link (a string)", repr(frame)[:200])
    if name is None:
        name = path.stem
    elif not isinstance(name, str) or not name.strip():
        raise ScenarioError("robot.name", "a label for the robot (a string)", repr(name)[:200])
    if isinstance(locked, str) or not isinstance(locked, Sequence) or not all(
            isinstance(j, str) for j in locked):
        raise ScenarioError("robot.locked", "a list of joint names (strings)", repr(locked)[:200])
    if isinstance(task_axes, np.ndarray):
        task_axes = task_axes.tolist()
    if isinstance(task_axes, str) or not isinstance(task_axes, Sequence) or not 1 <= len(task_axes) <= 3:
        raise ScenarioError("robot.task_axes", "a list of 1 to 3 directions (lists of 3 numbers)",
                            repr(task_axes)[:200])
    axes = np.array([_vector(f"robot.task_axes[{i}]", a, 3) for i, a in enumerate(task_axes)])
    if np.max(np.abs(axes @ axes.T - np.eye(len(axes)))) > 1e-9:
        raise ScenarioError("robot.task_axes", "orthonormal directions (unit length, mutually perpendicular)",
                            np.array2string(axes, precision=4).replace("\n", ""))
    return RobotSpec(name, str(path), frame, tuple(tuple(float(c) for c in a) for a in axes),
                     _vector("robot.q0", q0), tuple(locked))


def _load_spec(spec: RobotSpec) -> Robot:
    """One's own URDF, loaded again when the file changed (cached on its path, size and time)."""
    try:
        st = Path(spec.urdf).stat()
        stamp = (st.st_size, st.st_mtime_ns)
    except OSError:
        stamp = None  # _user_urdf_text reports it
    return _load_user_robot(spec, stamp)


class _StderrCapture:
    """Redirect file descriptor 2 (what C++ libraries print) into a temporary file while active;
    ``text`` is then the first ``Error:`` line (or the first line) of what was printed."""

    text = ""

    def __enter__(self) -> _StderrCapture:
        import sys
        import tempfile

        sys.stderr.flush()
        self._tmp = tempfile.TemporaryFile()
        self._saved = os.dup(2)
        os.dup2(self._tmp.fileno(), 2)
        return self

    def __exit__(self, *exc: object) -> None:
        os.dup2(self._saved, 2)
        os.close(self._saved)
        self._tmp.seek(0)
        lines = [ln.strip() for ln in self._tmp.read(1 << 16).decode("utf-8", "replace").splitlines() if ln.strip()]
        self._tmp.close()
        errors = [ln for ln in lines if ln.startswith("Error:")]
        self.text = (errors or lines or [""])[0].removeprefix("Error:").strip()[:200]


@functools.lru_cache(maxsize=8)
def _load_user_robot(spec: RobotSpec, stamp: tuple[int, int] | None) -> Robot:
    pin = _import("pinocchio")
    urdf = _urdf_text(spec)
    try:
        with _StderrCapture() as said:  # urdfdom prints its diagnosis on the C stderr: into the one line
            model = pin.buildModelFromXML(urdf)
    except (RuntimeError, ValueError) as err:
        why = "; ".join(filter(None, [said.text, str(err)]))
        raise ScenarioError("robot.urdf", "a URDF that Pinocchio loads", f"'{spec.urdf}' ({why})") from err
    frames = [f.name for f in model.frames]
    if not model.existFrame(spec.end_effector):
        import difflib

        close = difflib.get_close_matches(spec.end_effector, frames, n=1)
        raise ScenarioError("robot.frame", f"a link or joint of '{Path(spec.urdf).name}'", repr(spec.end_effector),
                            f"did you mean '{close[0]}'?" if close else "")
    if len(spec.task_axes) > model.nv:
        raise ScenarioError("robot.task_axes", f"at most {model.nv} axes (the robot's joints)",
                            f"{len(spec.task_axes)} axes")
    if model.nq != model.nv:
        raise ScenarioError("robot.urdf", "a URDF of revolute and prismatic joints (one coordinate each)",
                            f"'{spec.urdf}' ({model.nq} coordinates, {model.nv} velocities: a continuous, "
                            "spherical or free joint)")
    robot = Robot(spec, urdf, model, model.createData(), int(model.getFrameId(spec.end_effector)))
    D, _ = robot.dynamics(np.array(spec.q0, dtype=float) if len(spec.q0) == model.nv else
                          pin.neutral(model), np.zeros(model.nv))
    if not np.all(np.linalg.eigvalsh(D) > 1e-12 * max(1.0, float(np.max(np.abs(D))))):
        raise ScenarioError("robot.urdf", "a URDF whose joint-space inertia D(q) is positive definite "
                            "(an <inertial> with a positive mass and inertia on every moving link)",
                            f"'{spec.urdf}'")
    return robot


@functools.lru_cache(maxsize=8)
def _load_robot(name: str) -> Robot:
    spec = ROBOTS[name]
    pin = _import("pinocchio")
    urdf = _urdf_text(spec)
    model = pin.buildModelFromXML(urdf)
    if not model.existFrame(spec.end_effector):
        raise HybridModelError(f"robot '{name}': the URDF has no frame '{spec.end_effector}'")
    return Robot(spec, urdf, model, model.createData(), int(model.getFrameId(spec.end_effector)))


# -- the task ---------------------------------------------------------------------------------
def _vector(field_name: str, value: object, size: int | None = None) -> tuple[float, ...]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, Sequence) or isinstance(value, str):
        raise ScenarioError(field_name, "a list of numbers", f"{type(value).__name__} {value!r}"[:200])
    if size is not None and len(value) != size:
        raise ScenarioError(field_name, f"a list of {size} numbers", f"{len(value)} numbers")
    return tuple(check.number(f"{field_name}[{i}]", x) for i, x in enumerate(value))


@dataclass(frozen=True)
class Plane:
    """The contact plane: ``normal`` n points **into** the environment (the direction of approach),
    ``point`` lies on its surface; the normal coordinate of the end effector is
    ``x = n . (p - point) + x_e`` (``x_e``: the scenario's ``environment.surface``)."""

    normal: tuple[float, float, float]
    point: tuple[float, float, float]

    def __post_init__(self) -> None:
        n = np.array(_vector("robot.normal", self.normal, 3))
        norm = float(np.linalg.norm(n))
        if not norm > 1e-12:
            raise ScenarioError("robot.normal", "a non-zero vector", list(self.normal))
        object.__setattr__(self, "normal", tuple(float(c) for c in n / norm))
        object.__setattr__(self, "point", _vector("robot.point", self.point, 3))


@dataclass(frozen=True)
class TaskImpedance:
    """The impedance of the tangential axes (eq. 12 with ``X_ref`` their initial position).

    Defaults: a stiff, critically damped position hold, ``M = 1 kg``, ``K = 1e4 N/m``,
    ``B = 2 sqrt(K M) = 200 N s/m``. The plane is frictionless, so ``F_ext`` is 0 on these axes.
    """

    mass: float = 1.0
    damping: float = 200.0
    stiffness: float = 1.0e4

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", check.number("robot.tangential.mass", self.mass, positive=True))
        object.__setattr__(self, "damping", check.number("robot.tangential.damping", self.damping, nonnegative=True))
        object.__setattr__(self, "stiffness",
                           check.number("robot.tangential.stiffness", self.stiffness, nonnegative=True))


@dataclass(frozen=True)
class Posture:
    """Null-space posture term of a redundant arm, ``qddot_0 = -K_n (q - q_0) - B_n qdot``.

    Gains in joint-acceleration units (1/s^2, 1/s); default critically damped at 10 rad/s.
    It is projected by ``I - Jbar J`` and so has no effect on the task axes.
    """

    stiffness: float = 100.0
    damping: float = 20.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness",
                           check.number("robot.nullspace.stiffness", self.stiffness, nonnegative=True))
        object.__setattr__(self, "damping", check.number("robot.nullspace.damping", self.damping, nonnegative=True))


@dataclass(frozen=True)
class ArmTask:
    """The contact task of the arm: the 1-DOF scenario along the plane's normal, on a robot.

    Parameters
    ----------
    scenario
        Impedance, environment, switching laws and duration of the normal axis. Its
        ``initial_position`` must be the arm's: ``n . (p(q0) - point) + x_e`` (to 1e-9 m); its
        ``initial_velocity`` is given to the end effector along n (``qdot_0 = Jbar n v_0``).
    robot
        A name of :data:`ROBOTS`, or a :class:`RobotSpec` (one's own URDF, :func:`urdf_robot`).
    q0
        Initial configuration [rad], one value per joint.
    plane
        The contact plane; its normal must lie in the span of the robot's task axes.
    tangential, posture, singular_threshold
        Tangential impedance, null-space posture term, and the smallest admissible singular
        value of the task Jacobian [m/rad].
    """

    scenario: Scenario
    robot: str | RobotSpec
    q0: tuple[float, ...]
    plane: Plane
    tangential: TaskImpedance = field(default_factory=TaskImpedance)
    posture: Posture = field(default_factory=Posture)
    singular_threshold: float = 1.0e-3

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, Scenario):
            raise ScenarioError("scenario", "a Scenario", type(self.scenario).__name__)
        if self.scenario.stiffness_law is not None:
            raise ScenarioError("switching.stiffness", "no stiffness law on the arm (law 52 needs K_e: analysis only)",
                                "a [switching.stiffness] table")
        unsimulated = "the arm runs the continuous controller of eq. (14); the sampled loop is not simulated on the arm"
        if self.scenario.noise is not None:  # never a silent default: refused until simulated on the arm
            raise ScenarioError("noise", f"no [noise] table ({unsimulated}, nor its accelerometer noise)",
                                "a [noise] table")
        if self.scenario.sampling is not None:
            raise ScenarioError("simulation.sample_rate", f"no sample_rate ({unsimulated})",
                                f"{self.scenario.sampling.rate:g} Hz")
        rob = load_robot(self.robot)
        object.__setattr__(self, "q0", _vector("robot.q0", self.q0, rob.nv))
        object.__setattr__(self, "singular_threshold",
                           check.number("robot.singular_threshold", self.singular_threshold, positive=True))
        axes = rob.task_axes
        n = np.array(self.plane.normal)
        if np.linalg.norm(n - axes.T @ (axes @ n)) > 1e-9:
            raise ScenarioError("robot.normal", f"a direction in the span of the task axes of '{self.robot_name}' "
                                f"({', '.join(str(list(a)) for a in self.robot_axes())})", list(self.plane.normal))
        x0 = self.frame().normal_position(rob.kinematics(np.array(self.q0), np.zeros(rob.nv)).p)
        if abs(x0 - self.scenario.initial_position) > 1e-9:
            raise ScenarioError("robot.point", f"a plane at which the end effector starts at x = "
                                f"simulation.initial_position = {self.scenario.initial_position:.9g} m",
                                f"x(q0) = {x0:.9g} m", "omit robot.point to place the plane from the scenario")

    @property
    def spec(self) -> RobotSpec:
        """The robot's :class:`RobotSpec`."""
        return _spec(self.robot)

    @property
    def robot_name(self) -> str:
        """The robot's name (for one's own URDF, its label)."""
        return self.spec.name

    def robot_axes(self) -> list[tuple[float, ...]]:
        """The task axes of the task's robot (for messages)."""
        return list(self.spec.task_axes)

    def frame(self) -> TaskFrame:
        """The task frame (rows ``n, t_1, ...``) of this task."""
        return TaskFrame.build(np.array(self.plane.normal), np.array(self.plane.point), self.spec,
                               self.scenario.environment.surface)


@dataclass(frozen=True, eq=False)
class TaskFrame:
    """Rows ``E = [n; t_1; ...]``: the normal, then an orthonormal basis of the rest of the task span."""

    E: np.ndarray
    point: np.ndarray
    surface: float

    @staticmethod
    def build(n: np.ndarray, point: np.ndarray, spec: RobotSpec, surface: float) -> TaskFrame:
        """Build the task frame of the normal ``n`` from the task axes of ``spec``.

        The tangents are an orthonormal basis (by SVD, so deterministic) of the task axes with ``n``
        projected out, each signed so that its largest component is positive.

        Parameters
        ----------
        n
            The unit normal of the contact plane; it must lie in the span of ``spec.task_axes``.
        point
            A point of the plane [m].
        spec
            The robot whose task axes span the frame.
        surface
            ``x_e``: the normal coordinate of the plane [m].

        Returns
        -------
        TaskFrame
            Rows ``n, t_1, ...``: one per task axis.
        """
        axes = np.array(spec.task_axes, dtype=float)
        rest = axes - np.outer(axes @ n, n)  # project out n, then orthonormalise (SVD: deterministic)
        u, s, vt = np.linalg.svd(rest)
        tangents = vt[: axes.shape[0] - 1]
        for i, t in enumerate(tangents):  # a fixed sign: the largest component positive
            if t[np.argmax(np.abs(t))] < 0:
                tangents[i] = -t
        return TaskFrame(np.vstack([n, tangents]), point, surface)

    def normal_position(self, p: np.ndarray) -> float:
        """The normal coordinate ``x = n . (p - point) + x_e`` of the end-effector position ``p`` [m]."""
        return float(self.E[0] @ (p - self.point)) + self.surface


def place_plane(robot: str | RobotSpec, q0: Sequence[float], normal: Sequence[float], scenario: Scenario) -> Plane:
    """The plane of normal ``normal`` at which the arm at ``q0`` starts at ``scenario.initial_position``."""
    rob = load_robot(robot)
    n = np.array(Plane(tuple(normal), (0.0, 0.0, 0.0)).normal)
    p0 = rob.kinematics(np.array(_vector("robot.q0", q0, rob.nv)), np.zeros(rob.nv)).p
    offset = scenario.initial_position - scenario.environment.surface
    return Plane(tuple(n), tuple(float(c) for c in p0 - n * offset))


_ROBOT_KEYS = ("name", "urdf", "frame", "task_axes", "locked", "q0", "normal", "point", "singular_threshold",
               "tangential", "nullspace")
_URDF_KEYS = ("frame", "task_axes", "locked")
_SUB_KEYS = {"tangential": ("mass", "damping", "stiffness"), "nullspace": ("stiffness", "damping")}


def arm_task_from_dict(data: Mapping[str, Any], *, robot: str | None = None,
                       base: str | Path | None = None) -> ArmTask:
    """An :class:`ArmTask` from a scenario dict with a ``[robot]`` table.

    The ``[robot]`` table: ``name`` (or the ``robot`` argument), ``q0`` (default: the robot's),
    ``normal``, ``point`` (optional: placed from ``simulation.initial_position`` when omitted;
    when given without ``initial_position``, that is taken from the geometry),
    ``singular_threshold``, ``[robot.tangential]`` (mass, damping, stiffness) and
    ``[robot.nullspace]`` (stiffness, damping). The rest goes to :func:`hybrid.scenario_from_dict`.
    Unknown keys are rejected with the closest name.

    One's own robot: ``urdf`` (a path, relative to ``base``: the scenario file's directory),
    ``frame`` (the end-effector link, required), ``q0`` (required), ``task_axes`` (default the
    identity) and ``locked`` (joints made fixed); ``name`` is then a label (default the file's
    stem). See :func:`urdf_robot` and ``examples/template_own_robot.toml``.
    """
    if not isinstance(data, Mapping):
        raise ScenarioError("scenario", "a table", type(data).__name__)
    data = dict(data)
    table = data.pop("robot", None)
    if not isinstance(table, Mapping):
        raise ScenarioError("[robot]", "a table", "nothing (the table is missing)" if table is None
                            else type(table).__name__)
    check.reject_unknown("robot", table, _ROBOT_KEYS)
    for sub, keys in _SUB_KEYS.items():
        if sub in table:
            if not isinstance(table[sub], Mapping):
                raise ScenarioError(f"robot.{sub}", "a table", type(table[sub]).__name__)
            check.reject_unknown(f"robot.{sub}", table[sub], keys)
    which: str | RobotSpec | None
    if "urdf" in table:
        for key, what in (("frame", "the end-effector link"), ("q0", "the initial configuration")):
            if key not in table:
                raise ScenarioError(f"robot.{key}", f"a value with robot.urdf ({what})", "nothing (the key is missing)")
        which = urdf_robot(table["urdf"], table["frame"], table["q0"], name=table.get("name"),
                           task_axes=table.get("task_axes", _I3), locked=table.get("locked", ()), base=base)
        label: object = which.name
    else:
        for key in _URDF_KEYS:
            if key in table:
                raise ScenarioError(f"robot.{key}", "no such key without robot.urdf (the named robots define it)",
                                    repr(table[key])[:80], "add robot.urdf to load your own robot")
        which = label = table.get("name", robot)
    if robot is not None and label != robot:
        raise ScenarioError("--robot", f"the scenario's robot.name '{label}'", f"'{robot}'")
    if which is None:
        raise ScenarioError("robot.name", "a robot name (" + ", ".join(ROBOTS) + ") or robot.urdf",
                            "nothing (the key is missing)")
    spec = load_robot(which).spec  # rejects an unknown name, a bad URDF
    q0 = table.get("q0", spec.q0)
    if "normal" not in table:
        raise ScenarioError("robot.normal", "the plane's normal, a list of 3 numbers", "nothing (the key is missing)")
    sim = data.get("simulation")
    if "point" in table and isinstance(sim, Mapping) and "initial_position" not in sim:
        plane = Plane(table["normal"], table["point"])
        frame = TaskFrame.build(np.array(plane.normal), np.array(plane.point), spec,
                                float((data.get("environment") or {}).get("surface", 0.0)))
        rob = load_robot(which)
        x0 = frame.normal_position(rob.kinematics(np.array(_vector("robot.q0", q0, rob.nv)), np.zeros(rob.nv)).p)
        data["simulation"] = {**sim, "initial_position": x0}
    scenario = scenario_from_dict(data)
    plane = Plane(table["normal"], table["point"]) if "point" in table else place_plane(
        which, q0, table["normal"], scenario)
    return ArmTask(scenario, which, q0, plane, TaskImpedance(**table.get("tangential", {})),
                   Posture(**table.get("nullspace", {})), table.get("singular_threshold", 1.0e-3))


def load_arm_task(path: str | Path, *, robot: str | None = None) -> ArmTask:
    """Read an arm scenario TOML file (a scenario with a ``[robot]`` table, :func:`arm_task_from_dict`),
    or the embedded example ``"example:NAME"``; ``robot.urdf`` is relative to the file's directory."""
    source = scenario_source(path)
    return arm_task_from_dict(read_toml(source), robot=robot, base=source.resolve().parent)


# -- the controller of eq. (14) -----------------------------------------------------------------
class _Params(NamedTuple):
    contact: bool
    mass: float
    feedforward: float
    stiffness: float


def _params(mode: Mode | SlidingMode) -> _Params:
    if isinstance(mode, SlidingMode):  # Filippov: the equivalent feedforward keeps xddot = 0
        return _Params(mode.contact, mode.plus.mass, mode.equivalent_feedforward, mode.plus.stiffness)
    return _Params(mode.contact, mode.mass, mode.feedforward, mode.stiffness)


@dataclass(frozen=True, eq=False)
class _Controller:
    """Eq. (14) on given D, H + G, J, Jdot qdot (from Pinocchio or from MuJoCo)."""

    task: ArmTask
    frame: TaskFrame
    xi_ref: np.ndarray  # tangential reference (initial tangential coordinates)

    def torque(self, q: np.ndarray, v: np.ndarray, kin: Kinematics, D: np.ndarray, h: np.ndarray, f: float,
               par: _Params, t: float | None = None) -> np.ndarray:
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


# -- the arm's hybrid simulation ----------------------------------------------------------------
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
    ctrl: _Controller

    def evaluate(self, y: np.ndarray, par: _Params, t: float | None = None) -> _Eval:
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
        qdd = self.robot.forward_dynamics(q, v, tau - kin.J.T @ (E[0] * f))  # eq. (2)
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
            par = _params(seg.mode)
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


def _initial_state(task: ArmTask, robot: Robot, frame: TaskFrame) -> np.ndarray:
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


def _guard_value(g: Any, ev: _Eval) -> float:
    return ev.a if g.surface is Surface.ACCELERATION else g.cx * ev.x + g.cv * ev.v + g.d


def simulate_arm(task: ArmTask, *, rtol: float = 1.0e-12, atol: float = 1.0e-14, resolution: float = 1.0e-9,
                 max_events: int = 10_000) -> ArmTrajectory:
    """Integrate the arm under eq. (14) through the events of the scenario's hybrid automaton.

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
    """
    eta = check.number("resolution", resolution, positive=True)
    start = time.perf_counter()
    robot = load_robot(task.robot)
    frame = task.frame()
    y = _initial_state(task, robot, frame)
    xi0 = frame.E @ (robot.kinematics(y[: robot.nv], y[robot.nv:]).p - frame.point)
    plant = _Plant(task, robot, _Controller(task, frame, xi0[1:]))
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
        par = _params(mode)
        cache: dict = {}

        def ev_at(tt: float, yy: np.ndarray, par: _Params = par, cache: dict = cache) -> _Eval:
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
        after = plant.evaluate(y, _params(new_mode), t)
        if par.contact and _params(new_mode).contact:
            s0 = env.stiffness * before.v + env.damping * before.a
            s1 = env.stiffness * after.v + env.damping * after.a
            if s0 > 0.0 > s1:
                peaks.append(Peak(t, before.f))
        mode = new_mode
        if len(events) > max_events:
            raise EventLimitError(max_events, events[-1].surface.value, t, t - events[-min(100, len(events))].t)
    last = segments[-1]
    ev = plant.evaluate(last.sol(last.t1), _params(last.mode))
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


# -- check 1: decoupling --------------------------------------------------------------------------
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


# -- check 2: MuJoCo ------------------------------------------------------------------------------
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
    mj = _import("mujoco")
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
    """Run the task in MuJoCo with the controller of eq. (14) in MuJoCo's loop.

    The robot is MuJoCo's own import of the same URDF text that Pinocchio loads; the controller
    uses **MuJoCo's** D (``mj_fullM``), H + G (``qfrc_bias``), J (``mj_jac``) and Jdot
    (``mj_jacDot``) at the end-effector point, the contact force MuJoCo computes at the current
    state (``mj_forward`` before each step) as the force measurement, and the switching laws on
    the measured normal-axis ``x, xdot, xddot`` (the acceleration MuJoCo computes at the current
    state). The torque is applied as ``qfrc_applied`` for one step (zero-order hold).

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
    """
    settings = settings or MujocoSettings()
    start = time.perf_counter()
    robot = load_robot(task.robot)
    frame = task.frame()
    mj, m, bid, offset = _mujoco_model(task, robot, frame, settings)
    d = mj.MjData(m)
    sc = task.scenario
    env = sc.environment
    y0 = _initial_state(task, robot, frame)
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

    ctrl = _Controller(task, frame, (frame.E @ (kin0.p - frame.point))[1:])
    auto = build_automaton(sc)
    mode = auto.select(None, sc.initial_position, sc.initial_velocity, frozenset()).mode
    if mode is None:
        mode = auto.select(None, sc.initial_position, sc.initial_velocity, frozenset(), nominal=True,
                           forced={"v": 1}).mode
    steps = int(math.ceil(sc.duration / settings.timestep - 1e-9))
    rec = np.zeros((steps, 6))
    tan_dev, switches, law_err, fmax = 0.0, [], 0.0, 0.0
    for k in range(steps):
        kin, x, xd, a, f = measure()
        if d.ncon:
            pen_force = env.force(x, xd)
            law_err = max(law_err, abs(f - max(pen_force, 0.0)))
        fmax = max(fmax, abs(f))
        signs = Signs(_sign(xd), _sign(a), _sign(x - env.surface), _sign(f), 0)
        new, _ = auto._law(mode, signs, x, xd, False)
        if new.feedforward != mode.feedforward or new.mass != mode.mass:
            switches.append(k * settings.timestep)
        mode = new
        mj.mj_fullM(m, d, M)
        par = _Params(bool(d.ncon), mode.mass, mode.feedforward, mode.stiffness)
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


def run_checks(task: ArmTask, *, mujoco: MujocoSettings | None = None) -> dict[str, Any]:
    """Both checks on ``task``: the arm, its decoupling report and (when ``mujoco``) the MuJoCo comparison."""
    arm = simulate_arm(task)
    ref = simulate(task.scenario)
    out: dict[str, Any] = {"arm": arm, "reference": ref, "decoupling": check_decoupling(arm, ref)}
    if mujoco is not None:
        run = simulate_mujoco(task, mujoco)
        out["mujoco"] = run
        out["mujoco_comparison"] = compare_mujoco(arm, run)
    return out


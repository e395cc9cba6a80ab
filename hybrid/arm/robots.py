"""The robots of :mod:`hybrid.arm`: their URDFs and their loading into Pinocchio.

A robot is a name of :data:`ROBOTS` (``planar2``, shipped in ``hybrid/robots/``; ``panda`` and ``ur5``
of example-robot-data) or a :class:`RobotSpec` of one's own URDF (:func:`urdf_robot`,
``[robot] urdf = "my_arm.urdf"`` in a scenario file). The URDF text is stripped of what eq. (1) does
not model, and :func:`load_robot` gives a :class:`Robot`: the D, H + G, J and Jdot qdot of
eqs. (1)-(4) from Pinocchio.

Pinocchio (``pin``), ``example-robot-data`` and ``mujoco`` are the optional ``robot`` extra; they are
imported on first use only (:func:`optional_import`).
"""

from __future__ import annotations

import functools
import importlib
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .. import validate as check
from ..errors import HybridModelError, ScenarioError

__all__ = [
    "MAX_URDF_BYTES",
    "ROBOTS",
    "SPATIAL_AXES",
    "Kinematics",
    "Robot",
    "RobotSpec",
    "load_robot",
    "optional_import",
    "urdf_robot",
    "vector",
]

_ROBOT_DIR = Path(__file__).resolve().parents[1] / "robots"  # hybrid/robots/ (this module is hybrid/arm/robots.py)
_ERD = "example-robot-data:"
_EXTRA = "install the 'robot' extra: pip install 'impedance-switching[robot]'"


_OPTIONAL_MODULES = frozenset({"pinocchio", "mujoco", "example_robot_data"})


def optional_import(name: str) -> Any:
    """Import an optional dependency (the ``robot`` extra) on first use, so that ``import hybrid.arm``
    needs numpy and scipy only.

    A dynamic import: the static check of tests/test_architecture.py does not see it, and lists the
    modules of :mod:`hybrid.arm` that call it with each name (pinocchio: :mod:`hybrid.arm.robots`;
    mujoco: :mod:`hybrid.arm.mujoco_run`).

    Parameters
    ----------
    name
        ``"pinocchio"``, ``"mujoco"`` or ``"example_robot_data"`` (never a name from the user's input).

    Returns
    -------
    module
        The imported module.

    Raises
    ------
    ImportError
        When the package is not installed, with how to install the extra.
    """
    if name not in _OPTIONAL_MODULES:  # never a name from the user's input
        raise ValueError(f"module: expected one of {sorted(_OPTIONAL_MODULES)}, got {name!r}")
    try:
        return importlib.import_module(name)
    except ImportError as err:
        raise ImportError(f"hybrid.arm needs the Python package '{name}': {_EXTRA}") from err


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


SPATIAL_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
"""The task axes of a spatial arm (the identity): the default of :func:`urdf_robot` and ``robot.task_axes``."""

ROBOTS: dict[str, RobotSpec] = {
    "planar2": RobotSpec("planar2", "planar2.urdf", "ee", ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)), (0.2, 1.4)),
    "panda": RobotSpec("panda", _ERD + "panda_description/urdf/panda.urdf", "panda_hand_tcp", SPATIAL_AXES,
                       (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785), ("panda_finger_joint1", "panda_finger_joint2")),
    "ur5": RobotSpec("ur5", _ERD + "ur_description/urdf/ur5_robot.urdf", "tool0", SPATIAL_AXES,
                     (0.0, -1.2, 1.6, -1.97, -1.5708, 0.0)),
}
"""The named robots of ``[robot] name`` (:func:`load_robot`): the planar two-link arm shipped with the
package, and the Franka Panda and the UR5 of example-robot-data."""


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
    """A URDF loaded into Pinocchio: the D, H + G, J and Jdot qdot of equations (1)-(4).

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
        pin = optional_import("pinocchio")
        model, data, fid = self.model, self.data, self.frame_id
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacement(model, data, fid)
        p = data.oMf[fid].translation.copy()
        dJv = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear.copy()
        return Kinematics(p, self.jacobian(q), dJv)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """The linear Jacobian ``J(q)`` of the end-effector point (3 x nv, world frame) of eq. (3)."""
        pin = optional_import("pinocchio")
        pin.computeJointJacobians(self.model, self.data, q)
        return pin.getFrameJacobian(self.model, self.data, self.frame_id, pin.LOCAL_WORLD_ALIGNED)[:3].copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """``D(q)`` of eq. (1) (Pinocchio's CRBA, made symmetric)."""
        pin = optional_import("pinocchio")
        D = pin.crba(self.model, self.data, q)
        return np.triu(D) + np.triu(D, 1).T

    def dynamics(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``D(q)`` (CRBA) and ``H(q, qdot) + G(q)`` (RNEA at zero acceleration) of eq. (1)."""
        pin = optional_import("pinocchio")
        return self.mass_matrix(q), pin.nonLinearEffects(self.model, self.data, q, v).copy()

    def task_space_mass(self, q: np.ndarray, normal: np.ndarray) -> float:
        """The inertia along the unit ``normal`` at ``q``, ``lambda(q) = 1 / (n^T J D^-1 J^T n)`` [kg]:
        a force ``f n`` at the end effector gives it the acceleration ``f / lambda`` along n (the
        ``robot_mass`` of the 1-DOF sampled loop that the arm's normal axis is)."""
        q = np.asarray(q, dtype=float)
        J = self.kinematics(q, np.zeros(self.nv)).J
        D, _ = self.dynamics(q, np.zeros(self.nv))
        Jn = np.asarray(normal, dtype=float) @ J
        return float(1.0 / (Jn @ np.linalg.solve(D, Jn)))

    def with_model_error(self, error: Any) -> Robot:
        """This robot as the plant of a :class:`~hybrid.arm.task.ModelError`: every link's inertia
        scaled by ``error.inertia_scale``, a point mass ``error.payload`` at ``error.offset`` in the
        end-effector frame added to the link that carries it (a copy: this one is unchanged)."""
        pin = optional_import("pinocchio")
        model = self.model.copy()
        s = error.inertia_scale
        for j in range(1, model.njoints):
            inertia = model.inertias[j]
            model.inertias[j] = pin.Inertia(inertia.mass * s, inertia.lever.copy(), inertia.inertia * s)
        if error.payload > 0.0:
            frame = model.frames[self.frame_id]
            at = frame.placement.translation + frame.placement.rotation @ np.asarray(error.offset, dtype=float)
            joint = frame.parentJoint
            model.inertias[joint] = model.inertias[joint] + pin.Inertia(error.payload, at, np.zeros((3, 3)))
        return Robot(self.spec, self.urdf, model, model.createData(), self.frame_id)

    def plant(self, error: Any | None) -> Robot:
        """The model a plant with the model error ``error`` is integrated on: :meth:`with_model_error`,
        or this robot itself when ``error`` is ``None``."""
        return self if error is None else self.with_model_error(error)

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``qddot`` of eq. (2) (Pinocchio's ABA; ``tau`` already includes ``-J^T F``)."""
        pin = optional_import("pinocchio")
        return pin.aba(self.model, self.data, q, v, tau).copy()

    def link_of_frame(self) -> tuple[str, np.ndarray]:
        """The link moved by the end effector's parent joint and the end effector's offset in it."""
        frame = self.model.frames[self.frame_id]
        pin = optional_import("pinocchio")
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

    See Also
    --------
    hybrid.arm.ROBOTS : The named robots.
    hybrid.arm.urdf_robot : One's own URDF.

    Examples
    --------
    >>> from hybrid.arm import load_robot
    >>> robot = load_robot("planar2")
    >>> robot.spec.name, robot.nv  # two joints
    ('planar2', 2)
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


def urdf_robot(urdf: str | Path, frame: str, q0: Sequence[float], *, name: str | None = None,
               task_axes: Sequence[Sequence[float]] = SPATIAL_AXES, locked: Sequence[str] = (),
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
    axes = np.array([vector(f"robot.task_axes[{i}]", a, 3) for i, a in enumerate(task_axes)])
    if np.max(np.abs(axes @ axes.T - np.eye(len(axes)))) > 1e-9:
        raise ScenarioError("robot.task_axes", "orthonormal directions (unit length, mutually perpendicular)",
                            np.array2string(axes, precision=4).replace("\n", ""))
    return RobotSpec(name, str(path), frame, tuple(tuple(float(c) for c in a) for a in axes),
                     vector("robot.q0", q0), tuple(locked))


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
    pin = optional_import("pinocchio")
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
    pin = optional_import("pinocchio")
    urdf = _urdf_text(spec)
    model = pin.buildModelFromXML(urdf)
    if not model.existFrame(spec.end_effector):
        raise HybridModelError(f"robot '{name}': the URDF has no frame '{spec.end_effector}'")
    return Robot(spec, urdf, model, model.createData(), int(model.getFrameId(spec.end_effector)))


def vector(field_name: str, value: object, size: int | None = None) -> tuple[float, ...]:
    """``value`` (a sequence or an array of numbers) as a tuple of finite floats.

    Parameters
    ----------
    field_name
        The scenario key it was read from (``robot.q0``, ``robot.normal``, ...), for the message.
    value
        The value given.
    size
        The required length, or ``None`` for any.

    Raises
    ------
    ScenarioError
        Naming ``field_name`` (or ``field_name[i]``) when ``value`` is not a list of numbers of that size.
    """
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, Sequence) or isinstance(value, str):
        raise ScenarioError(field_name, "a list of numbers", f"{type(value).__name__} {value!r}"[:200])
    if size is not None and len(value) != size:
        raise ScenarioError(field_name, f"a list of {size} numbers", f"{len(value)} numbers")
    return tuple(check.number(f"{field_name}[{i}]", x) for i, x in enumerate(value))


"""The contact task of :mod:`hybrid.arm`: the plane, the task frame, and the ``[robot]`` table.

An :class:`ArmTask` is the 1-DOF scenario along the normal n of a contact :class:`Plane`, on a robot
(:mod:`hybrid.arm.robots`), with the tangential impedance (:class:`TaskImpedance`) and the
null-space posture term of a redundant arm (:class:`Posture`). :class:`TaskFrame` is the frame
``(n, t_1, t_2)`` of eq. (12). :func:`arm_task_from_dict` and :func:`load_arm_task` read a scenario
with a ``[robot]`` table (docs/guide/scenarios.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import validate as check
from ..errors import ScenarioError
from ..scenario import Scenario, read_toml, scenario_from_dict, scenario_source
from .robots import ROBOTS, SPATIAL_AXES, RobotSpec, load_robot, urdf_robot, vector

__all__ = [
    "ArmTask",
    "ModelError",
    "Plane",
    "Posture",
    "PostureRegion",
    "TaskFrame",
    "TaskImpedance",
    "arm_task_from_dict",
    "load_arm_task",
    "place_plane",
]

def _spec(robot: str | RobotSpec) -> RobotSpec:
    """The :class:`RobotSpec` of a name of :data:`ROBOTS` or of a spec."""
    return robot if isinstance(robot, RobotSpec) else load_robot(robot).spec


@dataclass(frozen=True)
class Plane:
    """The contact plane: a unit ``normal`` into the environment and a ``point`` on its surface.

    The normal ``n`` points **into** the environment (the direction of approach); the normal
    coordinate of the end effector is ``x = n . (p - point) + x_e`` (``x_e``: the scenario's
    ``environment.surface``)."""

    normal: tuple[float, float, float]
    point: tuple[float, float, float]

    def __post_init__(self) -> None:
        n = np.array(vector("robot.normal", self.normal, 3))
        norm = float(np.linalg.norm(n))
        if not norm > 1e-12:
            raise ScenarioError("robot.normal", "a non-zero vector", list(self.normal))
        object.__setattr__(self, "normal", tuple(float(c) for c in n / norm))
        object.__setattr__(self, "point", vector("robot.point", self.point, 3))


@dataclass(frozen=True)
class TaskImpedance:
    """The impedance of the tangential axes (equation (12) with ``X_ref`` their initial position).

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
class ModelError:
    """What the plant has that the controller's model does not (``[robot.model_error]``).

    The controller of eq. (14) keeps the nominal model (its D, H + G); the plant integrated is the
    nominal one with every link's inertia (mass and rotational inertia) scaled by
    ``inertia_scale`` and a point ``payload`` [kg] added at ``offset`` [m] from the end-effector
    frame (in that frame). Along the normal the controller then sees
    ``gamma(q) = lambda_hat(q) / lambda(q)``, its inertia over the true one
    (:func:`hybrid.arm.model_error_along_run`).
    """

    payload: float = 0.0
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia_scale: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "payload", check.number("robot.model_error.payload", self.payload,
                                                         nonnegative=True))
        object.__setattr__(self, "offset", vector("robot.model_error.offset", self.offset, 3))
        object.__setattr__(self, "inertia_scale", check.number("robot.model_error.inertia_scale",
                                                               self.inertia_scale, positive=True))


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
class PostureRegion:
    """The region of joint space that the contact-axis intervals cover (``[robot.region]``,
    :func:`hybrid.arm.axis_intervals`): the box ``q0 +- radius`` (every joint), or the tube of the
    postures within ``radius`` (infinity norm) of the postures of the task's own run.

    Parameters
    ----------
    radius
        Half-width of the box in every joint [rad], or the tube's radius around the run's postures
        (infinity norm) [rad]; >= 0 (0: the posture q0 alone, or the run's postures alone).
    points
        For the box: grid points per joint over ``[q0 - radius, q0 + radius]``, an odd integer from 1
        to 9 (so that q0 is one of them; with 3 or more the box's corners are too); 1 only with radius
        0; default 3. For the tube: none (refused: the tube is evaluated at the run's postures, not on
        a grid).
    around
        ``"q0"`` (the box, the default) or ``"run"`` (the tube around the run of
        :func:`hybrid.arm.simulate_arm`, which the region is then defined by).
    """

    radius: float
    points: int | None = None
    around: str = "q0"

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check.number("robot.region.radius", self.radius, nonnegative=True))
        if self.radius > math.pi:  # a joint angle's whole turn: beyond, the box repeats itself
            raise ScenarioError("robot.region.radius", "a radius from 0 to pi rad (a joint's half turn)", self.radius)
        if not isinstance(self.around, str) or self.around not in ("q0", "run"):
            raise ScenarioError("robot.region.around", '"q0" (the box q0 +- radius) or "run" (the tube of radius '
                                "radius around the postures of the task's run)", repr(self.around))
        p = self.points
        if self.around == "run":
            if p is not None:
                raise ScenarioError("robot.region.points", 'no value with around = "run" (the tube is evaluated at '
                                    "the postures of the run, not on a grid)", p)
            return
        if p is None:
            object.__setattr__(self, "points", p := 3)
        if isinstance(p, bool) or not isinstance(p, int) or not 1 <= p <= 9 or p % 2 == 0:
            raise ScenarioError("robot.region.points", "an odd integer from 1 to 9 (grid points per joint, "
                                "q0 among them)", p)
        if p == 1 and self.radius > 0.0:
            raise ScenarioError("robot.region.points", "3 or more with a radius > 0 (one point, q0, samples no "
                                "gradient across the box: its margin would rest on the slope at q0 alone)", p)

    def to_dict(self) -> dict[str, Any]:
        """The ``[robot.region]`` table: ``{"radius", "points", "around"}`` (the box) or
        ``{"radius", "around"}`` (the tube around the run); ``around`` always stated."""
        if self.around == "run":
            return {"radius": self.radius, "around": self.around}
        return {"radius": self.radius, "points": self.points, "around": self.around}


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
    model_error
        What the plant has that the controller's model does not (:class:`ModelError`), or ``None``.
    region
        The region of joint space (the box around q0, or the tube around the run) that the
        contact-axis intervals cover (:class:`PostureRegion`, :func:`hybrid.arm.axis_intervals`), or
        ``None``. It does not change a run.
    """

    scenario: Scenario
    robot: str | RobotSpec
    q0: tuple[float, ...]
    plane: Plane
    tangential: TaskImpedance = field(default_factory=TaskImpedance)
    posture: Posture = field(default_factory=Posture)
    singular_threshold: float = 1.0e-3
    model_error: ModelError | None = None
    region: PostureRegion | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, Scenario):
            raise ScenarioError("scenario", "a Scenario", type(self.scenario).__name__)
        if self.scenario.stiffness_law is not None:
            raise ScenarioError("switching.stiffness", "no stiffness law on the arm (law 52 needs K_e: analysis only)",
                                "a [switching.stiffness] table")
        if self.region is not None and not isinstance(self.region, PostureRegion):
            raise ScenarioError("robot.region", "a PostureRegion (radius, points) or None", type(self.region).__name__)
        rob = load_robot(self.robot)
        object.__setattr__(self, "q0", vector("robot.q0", self.q0, rob.nv))
        object.__setattr__(self, "singular_threshold",
                           check.number("robot.singular_threshold", self.singular_threshold, positive=True))
        axes = rob.task_axes
        n = np.array(self.plane.normal)
        if np.linalg.norm(n - axes.T @ (axes @ n)) > 1e-9:
            raise ScenarioError("robot.normal", f"a direction in the span of the task axes of '{self.robot_name}' "
                                f"({', '.join(str(list(a)) for a in self.robot_axes())})", list(self.plane.normal))
        if self.scenario.sampling is not None:
            lam = rob.task_space_mass(np.array(self.q0), self.frame().E[0])
            if abs(self.scenario.sampling.robot_mass - lam) > 1e-9 * lam:
                raise ScenarioError("simulation.robot_mass", f"the arm's inertia along the normal at q0, lambda(q0) = "
                                    f"{lam:.9g} kg (omit robot_mass in the file: it is computed from the model)",
                                    f"{self.scenario.sampling.robot_mass:.9g} kg")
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
    p0 = rob.kinematics(np.array(vector("robot.q0", q0, rob.nv)), np.zeros(rob.nv)).p
    offset = scenario.initial_position - scenario.environment.surface
    return Plane(tuple(n), tuple(float(c) for c in p0 - n * offset))


_ROBOT_KEYS = ("name", "urdf", "frame", "task_axes", "locked", "q0", "normal", "point", "singular_threshold",
               "tangential", "nullspace", "model_error", "region")
_URDF_KEYS = ("frame", "task_axes", "locked")
_SUB_KEYS = {"tangential": ("mass", "damping", "stiffness"), "nullspace": ("stiffness", "damping"),
             "model_error": ("payload", "offset", "inertia_scale"), "region": ("radius", "points", "around")}


def arm_task_from_dict(data: Mapping[str, Any], *, robot: str | None = None,
                       base: str | Path | None = None) -> ArmTask:
    """An :class:`ArmTask` from a scenario dict with a ``[robot]`` table.

    The ``[robot]`` table: ``name`` (or the ``robot`` argument), ``q0`` (default: the robot's),
    ``normal``, ``point`` (optional: placed from ``simulation.initial_position`` when omitted;
    when given without ``initial_position``, that is taken from the geometry),
    ``singular_threshold``, ``[robot.tangential]`` (mass, damping, stiffness) and
    ``[robot.nullspace]`` (stiffness, damping), ``[robot.model_error]`` (payload, offset,
    inertia_scale: :class:`ModelError`), ``[robot.region]`` (radius, points, around: :class:`PostureRegion`).
    The rest goes to :func:`hybrid.scenario_from_dict`.
    Unknown keys are rejected with the closest name.

    One's own robot: ``urdf`` (a path, relative to ``base``: the scenario file's directory),
    ``frame`` (the end-effector link, required), ``q0`` (required), ``task_axes`` (default the
    identity) and ``locked`` (joints made fixed); ``name`` is then a label (default the file's
    stem). See :func:`urdf_robot` and ``examples/template_own_robot.toml``.

    See Also
    --------
    hybrid.arm.load_arm_task : The same, from a TOML file or an embedded example.
    hybrid.scenario_from_dict : The 1-DOF part of the dict.

    Examples
    --------
    >>> import tomllib
    >>> from hybrid import example_path
    >>> from hybrid.arm import arm_task_from_dict, load_arm_task
    >>> doc = tomllib.loads(example_path("arm_planar2").read_text(encoding="utf-8"))
    >>> task = arm_task_from_dict(doc)
    >>> task.robot, task.q0
    ('planar2', (0.2, 1.4))
    >>> task == load_arm_task("example:arm_planar2")
    True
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
                           task_axes=table.get("task_axes", SPATIAL_AXES), locked=table.get("locked", ()), base=base)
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
        x0 = frame.normal_position(rob.kinematics(np.array(vector("robot.q0", q0, rob.nv)), np.zeros(rob.nv)).p)
        data["simulation"] = {**sim, "initial_position": x0}
    sim = data.get("simulation")
    if isinstance(sim, Mapping) and "sample_rate" in sim:
        if "robot_mass" in sim:
            raise ScenarioError("simulation.robot_mass", "no robot_mass on an arm (the inertia along the normal is the "
                                "model's, lambda(q0), computed)", sim["robot_mass"])
        rob = load_robot(which)
        normal = Plane(table["normal"], (0.0, 0.0, 0.0)).normal
        data["simulation"] = {**sim, "robot_mass": rob.task_space_mass(np.array(vector("robot.q0", q0, rob.nv)),
                                                                       np.array(normal))}
    scenario = scenario_from_dict(data)
    plane = Plane(table["normal"], table["point"]) if "point" in table else place_plane(
        which, q0, table["normal"], scenario)
    error = ModelError(**table["model_error"]) if "model_error" in table else None
    if error is not None and error.payload == 0.0 and error.inertia_scale == 1.0:
        error = None  # the plant is the model: no error (the table's defaults, as in the template)
    if "region" in table and "radius" not in table["region"]:
        raise ScenarioError("robot.region.radius", "the box's half-width in every joint (or the tube's radius "
                            "around the run) [rad], a number >= 0",
                            "nothing (the key is missing)")
    region = PostureRegion(**table["region"]) if "region" in table else None
    return ArmTask(scenario, which, q0, plane, TaskImpedance(**table.get("tangential", {})),
                   Posture(**table.get("nullspace", {})), table.get("singular_threshold", 1.0e-3), error, region)


def load_arm_task(path: str | Path, *, robot: str | None = None) -> ArmTask:
    """Read an arm scenario TOML file (a scenario with a ``[robot]`` table, :func:`arm_task_from_dict`),
    or the embedded example ``"example:NAME"``; ``robot.urdf`` is relative to the file's directory.

    See Also
    --------
    hybrid.arm.arm_task_from_dict : The same, from a dict.
    hybrid.arm.run_checks : Run the task's checks.

    Examples
    --------
    >>> from hybrid.arm import load_arm_task
    >>> task = load_arm_task("example:arm_planar2")
    >>> task.robot, task.scenario.impedance.feedforward
    ('planar2', 10.0)
    """
    source = scenario_source(path)
    return arm_task_from_dict(read_toml(source), robot=robot, base=source.resolve().parent)


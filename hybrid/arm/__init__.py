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

The subpackage, by what each module does (each imports only the ones above it):

* :mod:`hybrid.arm.robots`: the robot models, their URDFs and their loading into Pinocchio;
* :mod:`hybrid.arm.task`: the contact task, its plane and task frame, and the ``[robot]`` table;
* :mod:`hybrid.arm.controller`: the controller of eq. (14), shared by both runs;
* :mod:`hybrid.arm.run`: the Pinocchio run, :func:`simulate_arm`;
* :mod:`hybrid.arm.sampled_run`: the sampled-data loop on the Pinocchio model,
  :func:`simulate_arm_sampled`, and its comparison with the 1-DOF sampled loop;
* :mod:`hybrid.arm.model_error`: what a model error of the plant does along the normal;
* :mod:`hybrid.arm.region`: the intervals of the contact axis over a box of postures
  (``[robot.region]``), :func:`axis_intervals`, and their re-check;
* :mod:`hybrid.arm.mujoco_run`: the MuJoCo run and its comparison (check 2);
* :mod:`hybrid.arm.checks`: the decoupling check (check 1) and :func:`run_checks` (both).

The names of ``__all__`` are importable from ``hybrid.arm`` itself, as before the split, and so are
:class:`~hybrid.arm.robots.Kinematics`, :data:`~hybrid.arm.robots.MAX_URDF_BYTES`,
:class:`~hybrid.arm.task.TaskFrame` and :class:`~hybrid.arm.run.ArmSegment` (public, not in ``__all__``).
"""

from __future__ import annotations

from .checks import DecouplingReport, check_decoupling, run_checks
from .controller import SingularConfigurationError
from .model_error import ModelErrorReport, WeightEffect, axis_ratios, model_error_along_run, weight_effect
from .mujoco_run import MujocoComparison, MujocoRun, MujocoSettings, compare_mujoco, simulate_mujoco
from .region import AxisIntervals, axis_intervals, recheck_intervals
from .robots import MAX_URDF_BYTES as MAX_URDF_BYTES
from .robots import ROBOTS, Robot, RobotSpec, load_robot, urdf_robot
from .robots import Kinematics as Kinematics
from .run import ArmSegment as ArmSegment
from .run import ArmTrajectory, simulate_arm
from .sampled_run import ArmSampledTrajectory, SampledDecouplingReport, check_sampled_decoupling, simulate_arm_sampled
from .task import (
    ArmTask,
    ModelError,
    Plane,
    Posture,
    PostureRegion,
    TaskImpedance,
    arm_task_from_dict,
    load_arm_task,
    place_plane,
)
from .task import TaskFrame as TaskFrame

__all__ = [
    "ROBOTS",
    "ArmSampledTrajectory",
    "ArmTask",
    "ArmTrajectory",
    "AxisIntervals",
    "DecouplingReport",
    "ModelError",
    "ModelErrorReport",
    "MujocoComparison",
    "MujocoRun",
    "MujocoSettings",
    "Plane",
    "Posture",
    "PostureRegion",
    "Robot",
    "RobotSpec",
    "SampledDecouplingReport",
    "SingularConfigurationError",
    "TaskImpedance",
    "arm_task_from_dict",
    "axis_intervals",
    "axis_ratios",
    "check_decoupling",
    "check_sampled_decoupling",
    "compare_mujoco",
    "load_arm_task",
    "load_robot",
    "model_error_along_run",
    "WeightEffect",
    "weight_effect",
    "place_plane",
    "recheck_intervals",
    "run_checks",
    "simulate_arm",
    "simulate_arm_sampled",
    "simulate_mujoco",
    "urdf_robot",
]

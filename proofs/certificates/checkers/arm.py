"""The checker of the arm's contact-axis certificate (kind ``arm-contact-axis``, P15), solver-free and
Pinocchio-free.

What the certificate states
---------------------------
Under the controller of eq. (14) the arm's contact axis is the 1-DOF loop of the paper with two
inertias that the arm's posture sets (:mod:`hybrid.arm.model_error`): the plant's ``lambda(q)`` along
the normal and the one the controller's model assigns it, ``lambda_hat(q)``. The document carries

* ``arm_scenario``: the arm scenario file as read (its ``[robot]`` table, the posture region
  ``[robot.region]`` among it, and the 1-DOF tables);
* ``intervals``: the intervals of these inertias, of the normal gain ``(Lambda^-1 Lambda_hat)_nn``, and
  of the task Jacobian's smallest singular value over the region, with how they were obtained
  (computed with Pinocchio: :func:`hybrid.arm.region.axis_intervals`);
* ``axis``: a complete 1-DOF certificate of the contact axis over those intervals:

  - the sampled loop (``simulation.sample_rate``): a ``sampled-piecewise-quadratic`` document with
    ``mass_intervals`` = the plant's inertia and the normal gain intervals (the controller's inertia is
    their product), each free to change from one sample to the next
    (:func:`proofs.certificates.checkers.exact_sampled.first_order_mass_maps`);
  - the continuous loop: any 1-DOF kind, only without a model error: then ``Lambda_hat = Lambda`` at
    every posture and eq. (14) makes the task acceleration exactly the commanded one wherever the
    task Jacobian has full rank, so the gain is exactly 1 (no interval is sampled). With a model
    error the gain ``g(q(t))`` varies along the run and its derivative enters the continuous
    functions (in ``(xdot, xddot)`` coordinates, or the energy of law 56): not covered.

What this checker rebuilds (never trusting the document)
--------------------------------------------------------
* the ``axis`` document, re-checked whole by :func:`proofs.certificates.checkers.verify.verify_certificate`;
* the 1-DOF scenario of the axis from ``arm_scenario`` (the tables other than ``[robot]``, through
  :func:`hybrid.scenario.scenario_from_dict`): only ``simulation.robot_mass`` (``lambda_hat(q0)``,
  Pinocchio's) is taken from the axis, and it must lie in the model's interval;
* the agreement of the axis' ``mass_intervals`` with ``intervals`` (exactly: ``plant_mass`` and ``gain``), the
  continuous axis' exact gain 1, the rank
  condition (``singular`` above ``robot.singular_threshold``), the region and ``q0`` with the file's;
* the statement ``covers`` (:func:`arm_covers`), the rate and the force bound (the axis'; the force
  bound's proof is the axis' ``force_bound_proof``).

What it cannot rebuild without Pinocchio is the intervals themselves: that the region's postures
keep the inertias inside them. ``impswitch verify --robot`` recomputes them
(:func:`hybrid.arm.region.recheck_intervals`) and fails when a posture leaves them. Standard library,
numpy and :mod:`hybrid.scenario` only.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from fractions import Fraction
from typing import Any

from hybrid.errors import ScenarioError
from hybrid.scenario import scenario_from_dict

from .checking import Collector, Rejected, check_keys, frac, json_equal

__all__ = ["ARM_CONTACT_AXIS", "ARM_KEYS", "ARM_INFORMATIONAL", "arm_covers", "check_arm", "interval_of",
           "has_model_error"]

ARM_CONTACT_AXIS = "arm-contact-axis"
ARM_KEYS = {"format", "kind", "status", "reason", "rate", "force_bound", "generator", "arm_scenario", "urdf_sha256",
            "intervals",
            "axis", "covers",
            "measured", "seconds", "informational"}
ARM_INFORMATIONAL = ("generator", "seconds", "measured", "intervals.method")
"""Not re-checked by ``verify``: how the document was produced, the measured sizes of what it does not cover
(the off-axis coupling, the payload's weight), and the sentence saying how the intervals were computed:
records of the issuer's Pinocchio run, stated, proving nothing (``verify --robot`` recomputes the intervals;
the statement ``covers`` says, in the checker's own words, that they are sampled, not proved)."""
_INTERVAL_KEYS = ("plant_mass", "model_mass", "gain")
SINGULAR_THRESHOLD = 1.0e-3  # robot.singular_threshold's default (hybrid.arm.ArmTask)


def has_model_error(robot: Mapping[str, Any]) -> bool:
    """Whether the ``[robot]`` table states a model error (``[robot.model_error]`` with a payload > 0 or an
    inertia scale other than 1, read by :class:`hybrid.arm.ModelError` as :func:`hybrid.arm.arm_task_from_dict`
    reads it: a table that is not one is rejected, naming it)."""
    from hybrid.arm.task import ModelError  # numpy only

    table = robot.get("model_error")
    if table is None:
        return False
    if not isinstance(table, Mapping) or set(table) - {"payload", "offset", "inertia_scale"}:
        raise Rejected(f"arm_scenario.robot.model_error: expected a table of payload, offset, inertia_scale, got "
                       f"{str(table)[:80]}")
    try:
        error = ModelError(**table)
    except (ScenarioError, TypeError) as err:
        raise Rejected(f"arm_scenario.{err}") from None
    return error.payload != 0.0 or error.inertia_scale != 1.0


def interval_of(intervals: Mapping[str, Any], key: str) -> tuple[Fraction, Fraction]:
    """``intervals[key]`` as exact rationals ``0 < lo <= hi`` (rejected otherwise, naming the key)."""
    pair = intervals.get(key)
    if not isinstance(pair, list) or len(pair) != 2:
        raise Rejected(f"intervals.{key}: expected [lo, hi], got {str(pair)[:80]}")
    lo, hi = frac(pair[0]), frac(pair[1])
    if not 0 < lo <= hi:
        raise Rejected(f"intervals.{key}: expected 0 < lo <= hi, got [{pair[0]!r}, {pair[1]!r}]")
    return lo, hi


def arm_covers(axis_kind: str, intervals: Mapping[str, Any], model_error: bool) -> dict[str, Any]:
    """The statement of an arm certificate: what it covers and what it leaves out (rebuilt by the checker)."""
    region = intervals["region"]
    if region.get("around") == "run":
        shape = (f"every posture q within {region['radius']!r} rad (infinity norm) of a posture of the scenario's "
                 "own run (robot.region, around = \"run\")")
    else:
        shape = f"every posture q of the box q0 +- {region['radius']!r} rad in each joint (robot.region)"
    where = (f"{shape}, the intervals computed over it with Pinocchio by sampling with a stated margin, not a proof "
             "between the sampled postures (how: intervals.method, the issuer's record; impswitch verify --robot "
             "recomputes them)")
    if axis_kind.startswith("sampled"):
        (p_lo, p_hi), (g_lo, g_hi) = intervals["plant_mass"], intervals["gain"]
        loop = (f"the arm's contact axis as the sampled 1-DOF loop of eq. (14) whose plant inertia along the normal "
                f"is any value in [{p_lo!r}, {p_hi!r}] kg and whose normal gain (Lambda^-1 Lambda_hat)_nn (the "
                f"controller's inertia over the plant's) is any value in [{g_lo!r}, {g_hi!r}] at each sample, "
                "independently, held over the sample")
    else:
        loop = ("the arm's contact axis as the continuous 1-DOF loop of eq. (14): the controller's model is the "
                "plant's (no model error), so the normal gain (Lambda^-1 Lambda_hat)_nn is exactly 1 wherever the "
                "task Jacobian has full rank")
    not_covered = [
        "the off-axis coupling of Lambda^-1 Lambda_hat (the tangential commands' effect on the normal axis; its "
        "measured size is the document's measured.coupling_max)" if model_error else
        "tangential motion: the tangential axes' own impedance (decoupled from the normal exactly by eq. 14)",
        "what eq. (14) does not compensate with a model error: the payload's weight and velocity terms "
        "(J D^-1 (H_hat + G_hat - H - G)), a normal acceleration d_n; with law (39) the two virtual masses then "
        "rest at different forces ff + M d_n / g, so the axis has no single rest point (measured.bias)"
        if model_error else
        "joint limits, actuator limits and friction (not in the model)",
        "postures outside the region, and the change of the inertias within one sample (the arm's held joint "
        "torque is not a held task force)" if axis_kind.startswith("sampled") else
        "postures outside the region (the rank condition is checked over it only)",
    ]
    return {"arm": f"{loop}; for {where}", "not_covered": not_covered}


def check_arm(doc: Mapping[str, Any], out: Collector, verify: Any) -> tuple[Fraction | None, int]:
    """Re-check an ``arm-contact-axis`` document (module docstring); ``verify`` is
    :func:`proofs.certificates.checkers.verify.verify_certificate` (for the axis document). Returns the
    axis' rate and the number of exact conditions."""
    check_keys("document", doc, ARM_KEYS if "generator" in doc else ARM_KEYS - {"generator"}, out)  # written on output
    if doc.get("informational") != list(ARM_INFORMATIONAL):
        out.fail(f"informational: expected {list(ARM_INFORMATIONAL)!r}")
    if doc.get("status") != "certified":
        out.fail(f"status: the document says {doc.get('status')!r}, a verified certificate is 'certified'")
    axis, arm, intervals = doc.get("axis"), doc.get("arm_scenario"), doc.get("intervals")
    if not isinstance(axis, Mapping) or axis.get("kind") == ARM_CONTACT_AXIS:
        raise Rejected("axis: expected the 1-DOF certificate of the contact axis (a document, not an arm's)")
    if not isinstance(arm, Mapping) or not isinstance(arm.get("robot"), Mapping):
        raise Rejected("arm_scenario: expected the arm scenario (a table with a [robot] table)")
    if not isinstance(intervals, Mapping):
        raise Rejected("intervals: expected the intervals of the contact axis over the region (a table)")
    robot = arm["robot"]
    digest = doc.get("urdf_sha256")
    if ("urdf" in robot) != (digest is not None) or (
            digest is not None and not (isinstance(digest, str) and re.fullmatch(r"[0-9a-f]{64}", digest))):
        out.fail("urdf_sha256: expected the sha256 (64 hex digits) of robot.urdf for one's own robot, null for a "
                 f"named one; got {str(digest)[:80]!r}")
    inner = verify(axis)
    for failure in inner.failures:
        out.fail(f"axis: {failure}")
    kind = str(axis.get("kind"))
    sampled = kind.startswith("sampled")
    # the 1-DOF scenario of the axis, rebuilt from the arm's file (robot_mass is Pinocchio's lambda_hat(q0))
    one = {key: value for key, value in arm.items() if key != "robot"}
    stated = axis.get("scenario")
    sim_stated = stated.get("simulation") if isinstance(stated, Mapping) else None
    if not isinstance(sim_stated, Mapping):
        raise Rejected("axis.scenario: expected the 1-DOF scenario with its [simulation] table")
    sim = dict(one.get("simulation") or {})
    if sampled:
        sim["robot_mass"] = sim_stated.get("robot_mass")
    sim.setdefault("initial_position", sim_stated.get("initial_position"))
    one["simulation"] = sim
    try:
        rebuilt = scenario_from_dict(one).to_dict()
    except ScenarioError as err:
        raise Rejected(f"arm_scenario: its 1-DOF tables are not a scenario ({err})") from None
    if not json_equal(rebuilt, stated):
        out.fail("axis.scenario: not the 1-DOF part of arm_scenario (the impedance, environment, laws, simulation "
                 "and noise of the arm's file)")
    from hybrid.arm.task import PostureRegion  # numpy only: Pinocchio is imported on first use, not here

    region = robot.get("region")
    stated_region = intervals.get("region")
    try:
        expected_region = PostureRegion(**region).to_dict() if isinstance(region, Mapping) else None
    except (ScenarioError, TypeError) as err:
        raise Rejected(f"arm_scenario.robot.region: {err}") from None
    if expected_region is None or not json_equal(expected_region, stated_region):
        out.fail(f"intervals.region: expected the file's robot.region {expected_region!r}, got {stated_region!r}")
    if "q0" in robot and not json_equal([float(x) for x in robot["q0"]], intervals.get("q0")):
        out.fail("intervals.q0: not the file's robot.q0")
    from hybrid.arm.region import AxisIntervals  # numpy only: Pinocchio is imported on first use, not here

    try:
        AxisIntervals.from_dict(intervals)  # the block's shape (numbers, keys, region); its values: --robot
    except (ScenarioError, ValueError, TypeError) as err:
        raise Rejected(str(err)) from None
    plant, model, gain = (interval_of(intervals, key) for key in _INTERVAL_KEYS)
    singular = frac(intervals.get("singular"))
    threshold_value = robot.get("singular_threshold", SINGULAR_THRESHOLD)
    if isinstance(threshold_value, bool) or not isinstance(threshold_value, int | float) or not threshold_value > 0:
        raise Rejected(f"arm_scenario.robot.singular_threshold: expected a number > 0, got {threshold_value!r}")
    threshold = Fraction(threshold_value)
    if not singular > threshold:
        out.fail(f"intervals.singular: the task Jacobian's smallest singular value over the region, {singular}, is "
                 f"not above robot.singular_threshold = {threshold}: the task is not of full rank there")
    error = has_model_error(robot)
    if not error and not (gain == (1, 1) and plant == model and interval_of(intervals, "gamma") == (1, 1)
                          and intervals.get("coupling") == 0):
        out.fail("intervals: without a model error the controller's model is the plant: the gain and gamma are "
                 "exactly [1, 1], plant_mass is model_mass and the coupling is 0")
    if sampled:
        from .exact_sampled import parse_mass_intervals

        masses = parse_mass_intervals(axis.get("mass_intervals"))
        if masses != (plant, gain):
            out.fail("axis.mass_intervals: expected exactly the intervals' plant_mass and gain")
        mass = frac(sim_stated.get("robot_mass"))
        if not model[0] <= mass <= model[1]:
            out.fail(f"axis.scenario.simulation.robot_mass: lambda_hat(q0) = {float(mass)!r} kg is not in the "
                     "model's interval")
    else:
        if error:
            out.fail("axis: a continuous contact axis with a model error is not covered (the gain varies with the "
                     "posture and its derivative enters the continuous functions)")
    try:
        expected = arm_covers(kind, intervals, error)
    except (KeyError, TypeError) as err:
        raise Rejected(f"intervals: incomplete ({err})") from None
    if not json_equal(doc.get("covers"), expected):
        out.fail("covers: not what the certificate covers (rebuilt from the axis' kind and the intervals)")
    if not json_equal(doc.get("rate"), axis.get("rate")):
        out.fail(f"rate: expected the axis' rate {axis.get('rate')!r}, got {doc.get('rate')!r}")
    if not json_equal(doc.get("force_bound"), axis.get("force_bound")):  # its proof is the axis' force_bound_proof
        out.fail(f"force_bound: expected the axis' force bound {axis.get('force_bound')!r} N, got "
                 f"{doc.get('force_bound')!r}")
    return (inner.rate if inner.ok else None), inner.checked

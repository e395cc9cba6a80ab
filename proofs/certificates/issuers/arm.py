"""``certify_arm``: the certificate of an arm's contact axis (kind ``arm-contact-axis``, P15 section 3).

The contact axis of an arm under eq. (14) is the 1-DOF loop of the paper with two inertias along the
normal that the posture sets: the plant's ``lambda(q)`` and the controller's model's ``lambda_hat(q)``
(:mod:`hybrid.arm.model_error`). The certificate covers every posture of a region of joint space
stated in the scenario (``[robot.region]``: the box ``q0 +- radius``):

1. the intervals of the two inertias, of the normal gain and of the task Jacobian's smallest singular
   value over the region, computed with Pinocchio (:func:`hybrid.arm.region.axis_intervals`: a grid
   with a first-order margin, stated in the document);
2. the 1-DOF certificate of the axis over those intervals:

   - **sampled loop** (law (39) alone or no switching, one environment, with or without the noise of
     eq. 49): the discrete-time piecewise-quadratic function of
     :func:`proofs.certificates.issuers.sampled.issue_sampled` with ``masses`` = the two intervals, one
     function for every pair of inertias, each free to change from sample to sample (so a posture that
     moves during the run is covered); checked on first-order enclosures of every map
     (:func:`proofs.certificates.checkers.exact_sampled.first_order_mass_maps`);
   - **continuous loop without a model error**: the gain is exactly 1 at every posture where the task
     Jacobian has full rank, and the axis is the 1-DOF scenario itself: :func:`proofs.certify`, any kind;
   - **continuous loop with a model error**: refused (not covered, exit 3): the gain ``g(q(t))`` varies
     along the run, and its derivative enters the continuous functions.

3. the wrapper (:mod:`proofs.certificates.checkers.arm`) states what is covered and what is not, with
   the measured size of what is not (the coupling bound over the region, the payload's weight), and is
   re-checked by :func:`proofs.verify_certificate` before it is called certified.
"""

from __future__ import annotations

import hashlib
import os
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

from hybrid.errors import ScenarioError

from ..checkers.arm import ARM_CONTACT_AXIS, ARM_INFORMATIONAL, arm_covers
from ..checkers.checking import FORMAT
from ..checkers.scope import SAMPLED_PIECEWISE_QUADRATIC, certificate_scope, point_box
from ..checkers.verify import verify_certificate
from .outcome import Certificate
from .search import DEFAULT_SECTORS

__all__ = ["certify_arm", "read_arm_scenario", "GRAVITY"]

GRAVITY = 9.81  # [m/s^2], the payload's weight in the measured record (Pinocchio's default gravity, 9.81)


def read_arm_scenario(path: str | os.PathLike[str]) -> tuple[dict[str, Any], Any]:
    """The arm scenario file ``path`` (or ``"example:NAME"``) as its TOML dict and its
    :class:`hybrid.arm.ArmTask` (``robot.urdf`` relative to the file's directory)."""
    from hybrid.arm import arm_task_from_dict
    from hybrid.scenario import read_toml, scenario_source

    source = scenario_source(path)
    data = read_toml(source)
    return data, arm_task_from_dict(data, base=source.resolve().parent)


def _refused(status: str, reason: str, head: dict[str, Any]) -> Certificate:
    word = "not stable" if status == "not-stable" else ("cannot decide" if status in ("not-covered", "inconclusive")
                                                        else status)
    doc = {**head, "status": status, "reason": reason, "axis": None, "covers": None, "rate": None,
           "force_bound": None}
    return Certificate(status, ARM_CONTACT_AXIS, f"{word}: {reason}", doc)


def _measured(task: Any, intervals: Any) -> dict[str, Any]:
    """The sizes of what the certificate leaves out (records): the coupling bound over the region, the
    payload's weight, and what the uncompensated bias does at rest (:func:`hybrid.arm.weight_effect`: the
    normal acceleration and the rest force of each virtual mass)."""
    from hybrid.arm import weight_effect

    error = task.model_error
    payload = 0.0 if error is None else error.payload
    effect = weight_effect(task)
    return {"coupling_max": intervals.coupling, "gamma": list(intervals.gamma),
            "payload_weight": payload * GRAVITY,
            "bias": None if effect is None else effect.to_dict(),
            "note": "measured with Pinocchio (coupling: over the region, the grid's largest with its margin; bias: "
                    "at q0): the payload's weight and the inertia error's gravity term are a normal acceleration "
                    "d_n that eq. (14) does not compensate; with law (39) the two virtual masses then rest at "
                    "different forces (bias.rest_forces), so the axis has no single rest point and oscillates "
                    "between them: not covered"}


def certify_arm(path: str | os.PathLike[str], *, sectors: int = DEFAULT_SECTORS) -> Certificate:
    """Certify the contact axis of the arm scenario ``path`` over its posture region (module docstring).

    Parameters
    ----------
    path
        An arm scenario file (a ``[robot]`` table with ``[robot.region]``) or ``"example:NAME"``.
    sectors
        Sectors of the axis' piecewise-quadratic function (a multiple of 4).

    Returns
    -------
    Certificate
        ``kind`` ``arm-contact-axis``; status ``certified`` (exactly re-checked, Pinocchio-free),
        ``infeasible``/``inconclusive`` (the axis' search), or ``not-covered`` with the reason.

    Raises
    ------
    hybrid.ScenarioError
        A bad file, or no ``[robot.region]`` (the region the certificate is about must be stated).

    See Also
    --------
    proofs.verify_certificate : Re-checks the document (``impswitch verify``; ``--robot`` recomputes the intervals).
    hybrid.arm.axis_intervals : The intervals over the region.

    Examples
    --------
    >>> from proofs import certify_arm, verify_certificate
    >>> cert = certify_arm("example:arm_planar2_1khz", sectors=8)  # the robot extra (Pinocchio)
    >>> cert.status, cert.document["axis"]["kind"]
    ('certified', 'sampled-piecewise-quadratic')
    >>> lo, hi = cert.document["intervals"]["plant_mass"]  # lambda over q0 +- 0.01 rad [kg]
    >>> round(lo, 3), round(hi, 3), verify_certificate(cert.document).ok
    (1.646, 1.719, True)
    """
    from hybrid.arm import axis_intervals

    began = time.perf_counter()
    data, task = read_arm_scenario(path)
    if task.region is None:
        raise ScenarioError("robot.region", "a table with radius [rad] (the box q0 +- radius of joint space the "
                            "contact-axis certificate covers) for a certificate of the arm", "nothing (no table)")
    scenario = task.scenario
    urdf = task.spec.urdf if "urdf" in data["robot"] else None  # one's own robot: pinned (verify --robot)
    digest = None if urdf is None else hashlib.sha256(Path(urdf).read_bytes()).hexdigest()
    head = {"format": FORMAT, "kind": ARM_CONTACT_AXIS, "arm_scenario": data, "urdf_sha256": digest,
            "intervals": None, "measured": None, "informational": list(ARM_INFORMATIONAL)}
    error = task.model_error is not None
    if scenario.sampling is None and error:
        return _refused("not-covered", "the continuous contact axis with a model error is the 1-DOF loop with both "
                        "masses scaled by 1/g(q(t)), a gain that varies with the posture along the run: the continuous "
                        "certificates' functions (in (xdot, xddot) coordinates, or the energy of law 56) do not cover "
                        "a time-varying gain (its derivative enters them); the sampled loop does "
                        "(simulation.sample_rate)", head)
    if scenario.sampling is not None:
        scope = certificate_scope(scenario, point_box(scenario))
        if not scope.covered or scope.kind != SAMPLED_PIECEWISE_QUADRATIC:
            return _refused("not-covered", "the sampled contact axis, whose inertia along the normal ranges over an "
                            "interval, is certified for mass law (39) alone or no switching, one environment "
                            f"(sampled-piecewise-quadratic); this scenario: {scope.reason}", head)
    intervals = axis_intervals(task)
    head = head | {"intervals": intervals.to_dict(), "measured": _measured(task, intervals)}
    if not intervals.singular > task.singular_threshold:
        return _refused("not-covered", f"the task Jacobian's smallest singular value falls to {intervals.singular:.3g} "
                        f"over the region (robot.singular_threshold = {task.singular_threshold:g}): eq. (14) is not "
                        "defined at every posture of it; choose a smaller robot.region", head)
    from .certify import certify, document_base

    if scenario.sampling is None:
        axis = certify(scenario, sectors=sectors)
    else:
        from .sampled import issue_sampled

        box = point_box(scenario)
        scope = certificate_scope(scenario, box)
        masses = tuple((Fraction(lo), Fraction(hi)) for lo, hi in (intervals.plant_mass, intervals.gain))
        axis = issue_sampled(scenario, box, scope, document_base(scenario, box, scope), sectors=sectors,
                             masses=masses)
    doc = {**head, "status": axis.status, "reason": axis.document.get("reason"), "axis": axis.document,
           "rate": axis.document.get("rate"), "force_bound": axis.document.get("force_bound"), "seconds": None}
    if axis.status != "certified":
        doc["covers"] = None
        doc["seconds"] = time.perf_counter() - began
        return Certificate(axis.status, ARM_CONTACT_AXIS, f"{axis.status}: the contact axis over the region: "
                           f"{axis.summary}", doc)
    doc["covers"] = arm_covers(axis.kind, doc["intervals"], error)
    doc["seconds"] = time.perf_counter() - began
    check = verify_certificate(doc)
    if not check.ok:
        doc["status"] = "inconclusive"
        doc["reason"] = "inconclusive: the document failed the exact re-check: " + "; ".join(check.failures)
        return Certificate("inconclusive", ARM_CONTACT_AXIS, doc["reason"], doc)
    where = (f"within {task.region.radius:g} rad of its run" if task.region.around == "run"
             else f"q0 +- {task.region.radius:g} rad")
    summary = (f"certified and exactly verified, the contact axis of {task.robot_name} over the region {where}: "
               f"{doc['covers']['arm']}; the axis: {axis.summary}")
    return Certificate("certified", ARM_CONTACT_AXIS, summary, doc)

"""``verify_certificate``: re-check any certificate document against the model it names.

The document's ``kind`` picks the checker (:data:`CHECKERS`); each one rebuilds from the model
everything the document states and checks every condition in exact rational arithmetic, with
no solver. What this module adds is the part common to every kind: the document is parsed as
the whole certificate, its own scenario and environment box are validated as a scenario file
is, the scope of that scenario (:func:`proofs.certificates.checkers.scope.certificate_scope`) must name the same
kind, and, when a ``scenario`` is given, that scenario must be in scope for the same kind and
covered by the certificate (the kind's ``covers`` function).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from fractions import Fraction
from typing import Any, NamedTuple

from hybrid.scenario import EnvironmentBox, Scenario

from . import arm, exact, exact_energy, exact_loss, exact_sampled, exact_sampled_band, exact_sampled_box
from .checking import (
    CertificateFormatError,
    Collector,
    ExactCheck,
    Rejected,
    check_bounds,
    check_format,
    check_stated_rate,
    document_model,
    field_error,
)
from .force_bound import check_force_bound
from .rate_search import check_search_record
from .scope import (
    FEEDFORWARD_BAND,
    KINDS,
    MASS_FEEDFORWARD_BAND,
    PIECEWISE_QUADRATIC,
    SAMPLED_FEEDFORWARD_BOUND,
    SAMPLED_PIECEWISE_QUADRATIC,
    SAMPLED_PIECEWISE_QUADRATIC_BOX,
    certificate_scope,
    point_box,
)

__all__ = ["verify_certificate", "CHECKERS", "KindChecker", "RECORD_TYPES", "check_records", "check_rate"]

Check = Callable[[Mapping[str, Any], Scenario, EnvironmentBox, Any, Collector], "tuple[Fraction | None, int]"]
Covers = Callable[[Mapping[str, Any], Scenario, EnvironmentBox, Scenario, EnvironmentBox, Collector],
                  "Fraction | None"]


class KindChecker(NamedTuple):
    """How one certificate kind is re-checked."""

    check: Check
    """``check(doc, doc_scenario, doc_box, scope, out) -> (rate of its box or None, number of exact conditions)``"""
    covers: Covers
    """``covers(doc, doc_scenario, doc_box, scenario, box, out) -> rate of that scenario or None`` (in scope
    for the same kind already)"""
    informational: tuple[str, ...]
    """The fields that record how the certificate was produced and decide nothing: not re-checked."""


CHECKERS: dict[str, KindChecker] = {
    PIECEWISE_QUADRATIC: KindChecker(exact_loss.check_with_contact_loss, exact_loss.covers_with_contact_loss,
                                     exact.INFORMATIONAL),
    FEEDFORWARD_BAND: KindChecker(exact_energy.check_feedforward_band, exact_energy.covers_feedforward_band,
                                  exact.BAND_INFORMATIONAL),
    SAMPLED_PIECEWISE_QUADRATIC: KindChecker(exact_sampled.check_sampled, exact_sampled.covers_sampled,
                                             exact_sampled.SAMPLED_INFORMATIONAL),
    MASS_FEEDFORWARD_BAND: KindChecker(exact_energy.check_mass_feedforward_band,
                                       exact_energy.covers_mass_feedforward_band, exact.BAND_INFORMATIONAL),
    SAMPLED_FEEDFORWARD_BOUND: KindChecker(exact_sampled_band.check_sampled_bound,
                                           exact_sampled_band.covers_sampled_bound,
                                           exact_sampled_band.BOUND_INFORMATIONAL),
    SAMPLED_PIECEWISE_QUADRATIC_BOX: KindChecker(exact_sampled_box.check_sampled_box,
                                                 exact_sampled_box.covers_sampled_box,
                                                 exact_sampled_box.BOX_INFORMATIONAL),
}
"""For each certificate kind: its checker, its coverage test and its informational fields."""

_NUMBER = (int, float)
RECORD_TYPES: dict[str, tuple[tuple[type | None, ...], str]] = {
    "generator": ((str,), "a text ('impswitch VERSION')"), "solver": ((str,), "a text"),
    "solver_status": ((str,), "a text"), "solves": ((int,), "a count (an integer >= 0)"),
    "seconds": (_NUMBER, "a number >= 0 [s]"), "exact_rate": ((*_NUMBER, None), "a number [1/s] or null"),
    "exact_rate_source": ((str,), "a text"), "rate_ratio": ((*_NUMBER, None), "a number or null"),
    "mode_stability": ((str,), "a text"), "cqlf.sdp_status": ((str,), "a text"),
    "cqlf.margin": ((*_NUMBER, None), "a number or null"), "rate_to_band.note": ((str,), "a text"),
    "sample_rate_search": ((dict,), "the record of --find-sample-rate"),
    "min_width": ((dict,), "the record of the cover's branch and bound"),
    "cell_seconds": ((list,), "a list of the cells' times [s]"),
    "measured": ((dict,), "the measured sizes of what an arm certificate does not cover"),
    "intervals.method": ((str,), "a text (how the issuer computed the intervals)"),
    "force_objective": ((dict, None), "the record of objective 'force' (or null)"),
}
"""The shape the issuer writes for each informational record (:attr:`KindChecker.informational`): a
record proves nothing, but it is what the issuer writes or the document is refused."""


def check_records(doc: Mapping[str, Any], names: tuple[str, ...], out: Collector) -> None:
    """Type-check the informational records ``names`` of ``doc`` (:data:`RECORD_TYPES`); the record of
    ``--find-sample-rate`` is rebuilt whole from its rates tried
    (:func:`proofs.certificates.checkers.rate_search.check_search_record`)."""
    for name in names:
        *parents, last = name.split(".")
        node: Any = doc
        for key in parents:
            node = node.get(key) if isinstance(node, Mapping) else None
        if not isinstance(node, Mapping) or last not in node:
            continue  # a missing record (or its parent) is the checker's business (missing fields)
        value, (types, expected) = node[last], RECORD_TYPES[name]
        if name == "force_objective" and doc.get("force_objective") is not None:
            problem = force_objective_problem(doc["force_objective"])
            if problem:
                out.fail(f"force_objective: {problem}")
            continue
        if name == "sample_rate_search" and doc.get("sample_rate_search") is not None:
            problem = check_search_record(value, doc.get("certified_sample_rate", doc.get("min_sample_rate")))
            if problem:
                out.fail(f"sample_rate_search: {problem}")
            continue
        if value is None and None in types:
            continue
        kinds = tuple(t for t in types if t is not None)
        if isinstance(value, bool) or not isinstance(value, kinds) or (
                isinstance(value, _NUMBER) and types[0] is not str and value < 0 and name in ("solves", "seconds")):
            out.fail(f"{name}: expected {expected} (a record, as the issuer writes it), got {str(value)[:60]!r}")



_OUTCOMES = ("used the force-optimal function", "kept the rate-optimal function: ", "not searched: ")


def force_objective_problem(record: Any) -> str | None:
    """What is wrong with the shape of a ``force_objective`` record (``None``: it is what the issuer
    writes). Its numbers are a record of the search and prove nothing; its shape is checked."""
    if not isinstance(record, Mapping) or set(record) != {"rate_fraction", "rate_optimal", "outcome"}:
        return "expected {rate_fraction, rate_optimal, outcome} (the record of objective 'force')"
    fraction, first, outcome = record["rate_fraction"], record["rate_optimal"], record["outcome"]
    if isinstance(fraction, bool) or not isinstance(fraction, _NUMBER) or not 0 < fraction <= 1:
        return f"rate_fraction: expected a number in (0, 1], got {str(fraction)[:40]!r}"
    if first is not None and not (isinstance(first, Mapping) and set(first) == {"rate", "force_bound"} and all(
            v is None or (not isinstance(v, bool) and isinstance(v, _NUMBER) and v > 0) for v in first.values())):
        return "rate_optimal: expected null or {rate, force_bound} (numbers > 0 or null)"
    if not isinstance(outcome, str) or not any(outcome.startswith(o) for o in _OUTCOMES) or len(outcome) > 200:
        return f"outcome: expected one of the issuer's outcomes, got {str(outcome)[:60]!r}"
    if outcome == _OUTCOMES[0] and (first is None or first["force_bound"] is None):
        return "outcome: the force-optimal function is used only beside a rate-optimal one"
    return None


def check_rate(doc: Mapping[str, Any], rate: Fraction | None, out: Collector) -> None:
    """The common ``rate`` [1/s] of every kind: present, and the float rounded toward zero of the rate the
    kind's checker rebuilt from the model (``rate``, its rational lower bound), or null where the kind claims
    none (:func:`proofs.certificates.checkers.checking.check_stated_rate`)."""
    if "rate" not in doc:
        out.fail("rate: missing (the certified rate [1/s], or null where none is claimed)")
    else:
        check_stated_rate("rate", doc["rate"], rate, out)


def verify_certificate(doc: Any, scenario: Scenario | None = None, box: EnvironmentBox | None = None) -> ExactCheck:
    """Re-check a certificate document against the model it names, and optionally a scenario.

    Parameters
    ----------
    doc
        The whole document written by ``impswitch certify --json`` (not only its ``lyapunov``).
    scenario
        A scenario the certificate must cover (law, parameters, loop and environment box).
    box
        The environment box of ``scenario`` (default: its own point values).

    Returns
    -------
    ExactCheck
        ``ok`` only when everything rebuilt from the model matches the document, every condition
        holds exactly and (with ``scenario``) the scenario is covered.

    Raises
    ------
    CertificateFormatError
        If ``doc`` is not a certificate document at all: not an object, no known ``format``
        (:func:`proofs.certificates.checkers.checking.check_format`) or ``kind``, a value beyond the bounds of
        :func:`proofs.certificates.checkers.checking.check_bounds`, or a number that cannot be read
        (:func:`proofs.certificates.checkers.checking.frac`).

    See Also
    --------
    proofs.certify : Issues the documents it checks.
    proofs.ExactCheck : The result.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import certify
    >>> scenario = load_scenario("example:paper_mass")
    >>> cert = certify(scenario, sectors=8)  # 8 sectors: quick; the default is 40
    >>> import json
    >>> from fractions import Fraction
    >>> from proofs import verify_certificate
    >>> doc = json.loads(json.dumps(cert.document))  # a plain JSON document
    >>> check = verify_certificate(doc, scenario)
    >>> check.ok, Fraction(doc["alpha"]) <= check.rate  # alpha: the exact rational rate rounded toward zero
    (True, True)

    A forged document fails: one sector's matrix halved breaks its exact conditions.

    >>> sector = doc["lyapunov"]["sectors"][3]
    >>> sector["P"] = [[str(Fraction(c) / 2) for c in row] for row in sector["P"]]
    >>> sector["P_float"] = [[float(Fraction(c)) for c in row] for row in sector["P"]]
    >>> forged = verify_certificate(doc)
    >>> forged.ok, len(forged.failures) > 0
    (False, True)
    """
    if not isinstance(doc, Mapping):
        raise CertificateFormatError(f"expected a certificate document (a JSON object), got {type(doc).__name__}")
    if "kind" not in doc and "sectors" in doc and "alpha" in doc:
        raise CertificateFormatError("expected the whole certificate document (with 'kind', 'scenario', "
                                     "'environment_box', 'zeta', 'lyapunov', ...), got only its 'lyapunov' part")
    check_bounds(doc)
    check_format(doc)
    if doc.get("kind") == arm.ARM_CONTACT_AXIS:
        return _verify_arm(doc, scenario)
    if doc.get("kind") not in KINDS:
        raise CertificateFormatError(f"kind: expected one of {', '.join(KINDS)}, got {doc.get('kind')!r}")
    out = Collector()
    valid = False
    rate = scenario_rate = None
    covers: dict[str, Any] = {}
    checked = 0
    try:
        if doc["kind"] not in CHECKERS:
            raise Rejected(f"the document certifies nothing (kind '{doc['kind']}': "
                           f"{doc.get('reason', 'no reason given')})")
        check, covered_by, _ = CHECKERS[doc["kind"]]
        doc_scenario, doc_box = document_model(doc)
        scope = certificate_scope(doc_scenario, doc_box)
        covers = scope.to_dict()
        if not scope.covered or scope.kind != doc["kind"]:
            raise Rejected(f"the document's own scenario is not covered by a {doc['kind']} certificate: {scope.reason}")
        rate, checked = check(doc, doc_scenario, doc_box, scope, out)
        check_rate(doc, rate, out)
        if not out.failures:  # the bound is the maximum over a level set of the function just verified
            checked += check_force_bound(doc, doc_scenario, doc_box, out)
        check_records(doc, CHECKERS[doc["kind"]].informational, out)
        valid = not out.failures
        if scenario is not None and not out.failures:
            box = box or point_box(scenario)
            other = certificate_scope(scenario, box)
            if not other.covered:
                out.fail(f"SCENARIO is not covered: {other.reason}")
            elif other.kind != doc["kind"] and not (doc["kind"] == SAMPLED_PIECEWISE_QUADRATIC_BOX
                                                    and other.kind == SAMPLED_PIECEWISE_QUADRATIC):
                out.fail(f"SCENARIO needs a {other.kind} certificate, the document is a {doc['kind']} certificate")
            else:
                scenario_rate = covered_by(doc, doc_scenario, doc_box, scenario, box, out)
    except Rejected as err:
        out.fail(str(err))
    except CertificateFormatError as err:  # a number that cannot be read: bad input, not a failed check
        raise field_error(doc, err) from None
    except (TypeError, KeyError, ValueError) as err:
        out.fail(f"malformed document: {err}")
    except ArithmeticError as err:  # e.g. a value beyond double precision where a float is needed
        out.fail(f"a value of the document is out of range: {type(err).__name__}: {err}")
    return ExactCheck(not out.failures, checked or len(out.conditions), tuple(out.failures), out.margins,
                      tuple(out.conditions), rate if not out.failures else None,
                      scenario_rate if not out.failures else None, covers, valid)


def _verify_arm(doc: Mapping[str, Any], scenario: Scenario | None) -> ExactCheck:
    """:func:`verify_certificate` of an ``arm-contact-axis`` document (:mod:`proofs.certificates.checkers.arm`):
    its axis re-checked whole, the rest rebuilt from its arm scenario. Another SCENARIO is never covered
    (the certificate is about its own arm task)."""
    out = Collector()
    rate, checked, covers = None, 0, {}
    try:
        rate, checked = arm.check_arm(doc, out, verify_certificate)
        check_records(doc, arm.ARM_INFORMATIONAL, out)
        covers = dict(doc.get("axis", {}).get("covers") or {}) | {"arm": doc.get("covers")}
    except Rejected as err:
        out.fail(str(err))
    except CertificateFormatError as err:
        raise field_error(doc, err) from None
    except (TypeError, KeyError, ValueError, AttributeError) as err:
        out.fail(f"malformed document: {err}")
    except ArithmeticError as err:
        out.fail(f"a value of the document is out of range: {type(err).__name__}: {err}")
    valid = not out.failures
    if scenario is not None and valid:
        out.fail("SCENARIO: an arm-contact-axis certificate covers its own arm task only (verify it without SCENARIO, "
                 "with --robot to recompute its intervals)")
    return ExactCheck(not out.failures, checked or len(out.conditions), tuple(out.failures), out.margins,
                      tuple(out.conditions), rate if not out.failures else None, None, covers, valid)

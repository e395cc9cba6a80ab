"""``certify``: the certificate of a scenario, as a self-contained document.

Which certificate a scenario gets is decided in one place, :func:`proofs.certificates.checkers.scope.certificate_scope`,
and issued by the kind's function in :data:`ISSUERS`:

* mass law (39) alone, or no switching: a piecewise-quadratic Lyapunov function of the
  contact dynamics with a certified decay rate (:mod:`proofs.certificates.issuers.search`), beside the
  common-quadratic-function verdict and the exact rate; for law (39) with ``K_d = 0`` and a
  constant ``ff > 0`` also over contact loss (``contact_loss``,
  :mod:`proofs.certificates.checkers.exact_loss`: the factor ``m_min/m_max`` per impact);
* feedforward law (56) alone with the ``allow`` policy and ``B > 0`` or a band > 0: convergence
  to the band of rest points by the energy argument (:mod:`proofs.certificates.issuers.band`);
* laws (39) and (56) together, same conditions: convergence to the band by the energy with
  the active mass (:mod:`proofs.certificates.checkers.exact_energy`, issued by :mod:`proofs.certificates.issuers.band`);
* both band kinds carry a rate toward the band (``rate_to_band``, :func:`band_rate`): the
  piecewise-quadratic function of law (39)'s masses (or the constant mass);
* the sampled-data loop (``simulation.sample_rate``) with law (39) alone or no law, one
  environment: a discrete-time piecewise-quadratic function of the exact one-sample maps
  (:mod:`proofs.certificates.issuers.sampled`); over an environment box, cells of rational
  bounds, each with its own function checked on an enclosure of every map of the cell
  (:mod:`proofs.certificates.issuers.sampled_box`; status ``partial`` when some cells are not
  certified);
* the sampled-data loop with law (56) alone, one environment, a stable one-sample map: an
  ultimate bound, never convergence to the band (the loop's period-2 orbit;
  :mod:`proofs.certificates.issuers.sampled_band`);
* an undamped oscillator (law (56) with ``B = 0`` and ``ff_min = ff_max``): not stable;
* anything else (law (52), the skip/readjust policies, the sampled loop with both laws, with law
  (56) and an unstable map or a box, the sampled loop with noise over a box): not covered --
  "cannot decide", never a certificate of a different system.

Every finished document is re-checked by the model-bound checker
:func:`proofs.certificates.checkers.verify.verify_certificate` (what ``impswitch verify`` runs) before it is called
certified. The document's ``covers`` says what a certificate is about and what it leaves out; the
band certificates extend over contact loss and re-impact where
:func:`proofs.certificates.checkers.scope.contact_loss_conditions` hold (``covers_contact_loss``), with the factor per
impact of section 4.

Statuses and the exit codes of ``impswitch certify``: ``certified`` 0; ``infeasible`` (no
function of this form exists for these sectors) and ``not-stable`` 1; ``inconclusive`` (solver
failure) and ``not-covered`` 3.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import numpy as np

from hybrid import EnvironmentBox, Scenario, simulate
from hybrid.scenario import as_scenario

from ..checkers.checking import FORMAT, float_up
from ..checkers.exact import (
    BAND_RATE,
    COORDINATES,
    EXACT_RATE_GRID,
    NO_BAND_RATE,
    NO_RATE_NOTES,
    float_toward_zero,
    frac,
    rate_lower_bound,
)
from ..checkers.force_bound import InitialSet, force_bound_fields, pwq_force_bound
from ..checkers.force_bound import sectors_of as force_sectors
from ..checkers.scope import (
    FEEDFORWARD_BAND,
    MASS_FEEDFORWARD_BAND,
    PIECEWISE_QUADRATIC,
    SAMPLED_FEEDFORWARD_BOUND,
    SAMPLED_PIECEWISE_QUADRATIC,
    SAMPLED_PIECEWISE_QUADRATIC_BOX,
    Scope,
    certificate_scope,
    point_box,
)
from ..checkers.verify import verify_certificate
from .band import certify_feedforward_band
from .force_search import ALPHA_FRACTION, search_force_function
from .outcome import EXIT_CODES, Certificate, box_text, force_clause
from .sampled import issue_sampled
from .sampled_band import issue_sampled_bound
from .sampled_box import issue_sampled_box
from .search import (
    DEFAULT_SECTORS,
    SOLVER,
    MassSwitchingProblem,
    PwqResult,
    build_problem,
    exact_rate_and_source,
    search_cqlf,
    search_pwq,
)

__all__ = ["Certificate", "certify", "lyapunov_value", "check_along_trajectory", "EXIT_CODES"]

def _sampled_note(scenario: Scenario) -> str:
    """What the exact one-sample maps say about the sampled loop's modes (information only)."""
    from hybrid import ScenarioError, sampled_stability

    try:
        modes = sampled_stability(scenario)
    except ScenarioError as err:
        return f"; the modes of the sampled loop in contact cannot be computed ({err})"
    parts = []
    for mode in modes:
        parts.append(f"M_d = {mode.mass:g} kg: {mode.status.value} (spectral radius {mode.spectral_radius:.6g} "
                     "per sample)")
    return "; the modes of the sampled loop in contact: " + ", ".join(parts)


def certify(scenario: Scenario | str | os.PathLike[str], box: EnvironmentBox | None = None, *,
            sectors: int = DEFAULT_SECTORS, map: Callable[..., Any] | None = None,
            impact_velocity: float | None = None, initial_set: InitialSet | None = None,
            objective: str = "rate", rate_fraction: float = ALPHA_FRACTION) -> Certificate:
    """Certify the stability of ``scenario``'s contact dynamics over the environment ``box``.

    Parameters
    ----------
    scenario
        The scenario (its environment is the nominal point of the box), or a scenario file path or
        ``"example:NAME"`` (:func:`hybrid.scenario.as_scenario`: anything else is a TypeError).
    box
        Intervals of K_e and B_e; default the intervals of the scenario file (``environment.stiffness`` /
        ``damping`` as ``[lo, hi]``), else the scenario's point values.
    sectors
        Number of sectors of the piecewise-quadratic function (a multiple of 4).
    map
        The sampled loop over a box only: ``map(f, *iterables) -> list`` that runs its cells (a process
        pool's or a Dask client's, e.g. :func:`analysis.sweep.parallel_map`); default the builtin.
    impact_velocity, initial_set
        The runs the certified force bound is about (``force_bound``,
        :mod:`proofs.certificates.checkers.force_bound`): every impact at the surface with a velocity in
        ``[0, impact_velocity]`` [m/s], or a box of contact states; default (both ``None``) the
        scenario's own initial state when it is in contact (else no force bound). At most one of the two.
    objective, rate_fraction
        ``"rate"`` (default): the piecewise-quadratic function of the largest certified rate.
        ``"force"``: then, at ``rate_fraction`` of that rate, the function of the smallest force bound
        (:mod:`proofs.certificates.issuers.force_search`), used when its exact bound is lower; the
        document's ``force_objective`` records both (piecewise-quadratic kind only).

    Returns
    -------
    Certificate
        Its ``status`` (see :data:`EXIT_CODES`), ``summary`` and JSON ``document``.

    See Also
    --------
    proofs.verify_certificate : The exact re-check of the document, without a solver.
    proofs.Certificate : The result.
    hybrid.load_scenario_box : A scenario with an environment box.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import certify
    >>> scenario = load_scenario("example:paper_mass")
    >>> cert = certify(scenario, sectors=8)  # 8 sectors: quick; the default is 40
    >>> cert.status, cert.kind, cert.exit_code
    ('certified', 'piecewise-quadratic', 0)
    >>> round(cert.document["alpha"], 1), round(cert.document["exact_rate"], 1)  # [1/s]
    (7.9, 9.8)
    """
    if isinstance(scenario, str | os.PathLike) and box is None:  # a file's intervals are its box
        from hybrid.scenario import load_scenario_box

        scenario, box = load_scenario_box(scenario)
    scenario = as_scenario(scenario)
    box = box or point_box(scenario)
    initial = _initial_set(scenario, impact_velocity, initial_set)
    if objective not in ("rate", "force"):
        raise ValueError(f"objective: expected 'rate' or 'force', got {objective!r}")
    if isinstance(rate_fraction, bool) or not isinstance(rate_fraction, int | float) or not 0 < rate_fraction <= 1:
        raise ValueError(f"rate_fraction: expected a number in (0, 1], got {rate_fraction!r}")
    scope = certificate_scope(scenario, box)
    base = document_base(scenario, box, scope)
    if not scope.covered:
        status = "not-stable" if scope.verdict == "not-stable" else "not-covered"
        reason = scope.reason + (_sampled_note(scenario) if scenario.sampling is not None else "")
        word = "not stable" if status == "not-stable" else "cannot decide"
        summary = f"{word}: {reason}"
        return Certificate(status, "not-covered", summary, {**base, "kind": "not-covered", "status": status,
                                                           "reason": reason})
    if scope.kind not in ISSUERS:
        reason = f"cannot decide: no issuer of {scope.kind} certificates is installed"
        return Certificate("not-covered", "not-covered", reason, {**base, "kind": "not-covered",
                                                                  "status": "not-covered", "reason": reason})
    if scope.kind == SAMPLED_PIECEWISE_QUADRATIC_BOX:
        return issue_sampled_box(scenario, box, scope, base, sectors=sectors, map=map, initial=initial)
    if scope.kind == PIECEWISE_QUADRATIC:
        return _issue_pwq(scenario, box, scope, base, sectors=sectors, initial=initial,
                          objective=(objective, rate_fraction))
    return ISSUERS[scope.kind](scenario, box, scope, base, sectors=sectors, initial=initial)  # every kind has a bound


def _initial_set(scenario: Scenario, impact_velocity: float | None, initial_set: InitialSet | None
                 ) -> InitialSet | None:
    """The initial set of the force bound: the one given, the impacts up to ``impact_velocity``, or the
    scenario's own initial state in contact (``None`` when it starts in free motion)."""
    if impact_velocity is not None and initial_set is not None:
        raise ValueError("impact_velocity, initial_set: expected at most one of the two, got both")
    if impact_velocity is not None:
        if isinstance(impact_velocity, bool) or not isinstance(impact_velocity, int | float) or not (
                math.isfinite(impact_velocity) and impact_velocity >= 0):
            raise ValueError(f"impact_velocity: expected a finite number >= 0 [m/s], got {impact_velocity!r}")
        return InitialSet.impact_at(impact_velocity, scenario.environment.surface)
    if initial_set is not None:
        if not isinstance(initial_set, InitialSet):
            raise TypeError(f"initial_set: expected an InitialSet, got {type(initial_set).__name__}")
        return initial_set.for_surface(scenario.environment.surface)  # in contact; `impact` from the surface
    return InitialSet.of_scenario(scenario)


def _with_force_bound(doc: dict[str, Any], scenario: Scenario, box: EnvironmentBox, initial: InitialSet | None
                      ) -> None:
    """Add ``force_bound`` and ``force_bound_proof`` to a document before its re-check (which rebuilds them)."""
    doc.update(force_bound_fields(doc, scenario, box, initial))


def document_base(scenario: Scenario, box: EnvironmentBox, scope: Scope) -> dict[str, Any]:
    """The fields every document has (format, rate, scenario, environment_box, solver, covers,
    covers_contact_loss, scope); the scenario states the box's nominal point (the box is what counts).

    ``rate`` [1/s] is the one name of the certified rate across kinds, null here: a kind that claims a
    rate sets it to the float rounded toward zero of its rational lower bound (``alpha`` of a
    piecewise-quadratic function, ``rate_to_band.alpha`` of the band kinds, ``rate`` of the sampled
    kinds), and ``verify`` checks it against the rate it rebuilds
    (:func:`proofs.certificates.checkers.verify.check_rate`)."""
    stated = scenario.to_dict()
    stated["environment"]["stiffness"], stated["environment"]["damping"] = box.nominal()
    return {"format": FORMAT, "rate": None, "force_bound": None, "force_bound_proof": None, "scenario": stated,
            "environment_box": box.to_dict(), "solver": SOLVER,
            "covers": scope.to_dict(), "covers_contact_loss": scope.covers_contact_loss, "scope": scope.reason}


def pwq_function(scenario: Scenario, box: EnvironmentBox, sectors: int
                 ) -> tuple[MassSwitchingProblem, PwqResult, dict[str, Any]]:
    """Search the piecewise-quadratic function of the contact dynamics of law (39) (or the constant
    mass) over ``box`` and return the problem, the result and the document's fields of the function
    (:data:`proofs.certificates.checkers.exact.PWQ_FUNCTION_KEYS`; the rates are ``None`` unless certified)."""
    problem = build_problem(scenario, box, sectors=sectors)
    result = search_pwq(problem)
    return problem, result, function_fields(scenario, box, problem, result.alpha_exact, result.alpha,
                                            result.document, result.check)


def function_fields(scenario: Scenario, box: EnvironmentBox, problem: MassSwitchingProblem,
                    alpha_exact: Fraction | None, alpha_float: float | None, lyapunov: dict[str, Any] | None,
                    check: Any) -> dict[str, Any]:
    """The document's fields of a piecewise-quadratic function of normalised rate ``alpha_exact``
    (:data:`proofs.certificates.checkers.exact.PWQ_FUNCTION_KEYS`; the rates are ``None`` without one)."""
    sectors = problem.sectors
    K_lo = Fraction(scenario.impedance.stiffness) + Fraction(box.stiffness[0])  # exactly, as the checker adds
    bound = None if alpha_exact is None else rate_lower_bound(alpha_exact, K_lo, problem.m_min)
    return {"coordinates": COORDINATES,
            "zeta": [f"{z.numerator}/{z.denominator}" for z in problem.zeta],
            "zeta_float": [float(z) for z in problem.zeta],
            "m_min": float(problem.m_min), "m_max": float(problem.m_max), "sectors": sectors,
            "alpha_normalized": alpha_float,  # floats rounded toward zero
            "alpha": None if bound is None else float_toward_zero(bound),
            "alpha_lower_bound": None if bound is None else f"{bound.numerator}/{bound.denominator}",
            "lyapunov": lyapunov, "margins": dict(check.margins) if check else None}


def band_rate(scenario: Scenario, box: EnvironmentBox, sectors: int) -> dict[str, Any]:
    """The ``rate_to_band`` of the band certificates: the piecewise-quadratic function of law (39)'s
    masses (or the constant mass), which also bounds the decay toward the band of law (56)
    (:data:`proofs.certificates.checkers.exact.BAND_RATE`), or ``{"statement": NO_BAND_RATE, "note": why}`` when none
    is found."""
    try:
        _, result, function = pwq_function(scenario, box, sectors)
    except (ArithmeticError, ValueError) as err:
        return {"statement": NO_BAND_RATE, "note": NO_RATE_NOTES["failed"].format(error=type(err).__name__)}
    if result.status != "certified":
        return {"statement": NO_BAND_RATE, "note": result.reason}
    return {"statement": BAND_RATE, **function}


def _rate_text(part: dict[str, Any]) -> str:
    if "alpha" not in part:
        return f"{part['statement']} ({part['note']})"
    return (f"toward the band at a rate >= {part['alpha']:.6g} 1/s in contact ({part['sectors']} sectors, "
            "the piecewise-quadratic function of the masses, exactly verified)")


def _loss_text(loss: dict[str, Any], formula: str) -> str:
    """The summary's clause on contact loss: the factor per impact of section 4."""
    return (f"; covers contact loss ({loss['contact_model']} contact): impact velocities decrease at least "
            f"geometrically, v_(n+1) <= r v_n with r = {formula} <= "
            f"{loss['factor_per_impact']['r_upper_float']:.6g} per impact")


def _rechecked(doc: dict[str, Any], scenario: Scenario, box: EnvironmentBox) -> str:
    """The status of a finished document once :func:`verify_certificate` has re-checked it, as
    ``impswitch verify`` does: a certified document that fails it is ``inconclusive`` (with why)."""
    if doc["status"] == "certified":
        check = verify_certificate(doc, scenario, box)
        if not check.ok:
            doc["status"] = "inconclusive"
            doc["reason"] = "inconclusive: the document failed the exact re-check: " + "; ".join(check.failures)
    return doc["status"]


def _issue_band(scenario: Scenario, box: EnvironmentBox, scope: Scope, base: dict[str, Any], *,
                sectors: int, initial: InitialSet | None = None) -> Certificate:
    """Law (56) alone: convergence to the band by the energy argument (:mod:`proofs.certificates.issuers.band`)."""
    left_out = "; not covered: " + "; ".join(scope.not_covered)
    from ..checkers.exact_energy import contact_loss_fields
    from .band import energy_identities_hold

    band = certify_feedforward_band(scenario, box)
    loss = contact_loss_fields(scenario, scope)
    status = band.status
    if loss is not None and not all(energy_identities_hold()[k] for k in ("free", "free_inside")):
        status = "inconclusive"  # pragma: no cover - the identities are parameter-free
    doc = {**base, "kind": FEEDFORWARD_BAND, "status": status, **band.to_dict(), "contact_loss": loss,
           "rate_to_band": band_rate(scenario, box, sectors)}
    doc["rate"] = doc["rate_to_band"].get("alpha")  # the rate toward the band, or null (convergence only)
    _with_force_bound(doc, scenario, box, initial)
    status = _rechecked(doc, scenario, box)
    tail = "" if loss is None else _loss_text(loss, "sqrt(ff_min/ff_max)")
    summary = (f"{status}: law (56) with ff in [{scenario.feedforward_law.ff_min:g}, "
               f"{scenario.feedforward_law.ff_max:g}] N, policy 'allow', ideal continuous loop, {box_text(box)}: "
               f"{doc['reason']}; {_rate_text(doc['rate_to_band'])}{tail}{force_clause(doc)}{left_out}")
    return Certificate(status, FEEDFORWARD_BAND, summary, doc)


def _issue_mass_feedforward_band(scenario: Scenario, box: EnvironmentBox, scope: Scope, base: dict[str, Any], *,
                                 sectors: int, initial: InitialSet | None = None) -> Certificate:
    """Laws (39) and (56) together: convergence to the band by the energy argument with the active mass
    (:func:`proofs.certificates.issuers.band.certify_mass_feedforward_band`), over contact loss when the
    scope says so; the finished document is re-checked by :func:`verify_certificate`, as ``impswitch
    verify`` does."""
    from .band import certify_mass_feedforward_band

    status, fields = certify_mass_feedforward_band(scenario, box, scope)
    doc = {**base, "kind": MASS_FEEDFORWARD_BAND, "status": status, **fields,
           "rate_to_band": band_rate(scenario, box, sectors)}
    doc["rate"] = doc["rate_to_band"].get("alpha")  # the rate toward the band, or null (convergence only)
    _with_force_bound(doc, scenario, box, initial)
    status = _rechecked(doc, scenario, box)
    ml, fl = scenario.mass_law, scenario.feedforward_law
    laws = (f"laws (39) and (56): M in {{{ml.m_min:g}, {ml.m_max:g}}} kg, ff in [{fl.ff_min:g}, {fl.ff_max:g}] N, "
            f"policy 'allow', ideal continuous loop, {box_text(box)}")
    if status != "certified":
        return Certificate(status, MASS_FEEDFORWARD_BAND, f"{doc['reason']}; {laws}", doc)
    loss = doc["contact_loss"]
    tail = "; covers_contact_loss: false" if loss is None else _loss_text(loss, "sqrt(m_min ff_min/(m_max ff_max))")
    summary = (f"certified: convergence to the band {{{doc['band']['set']}}} (a set of rest points), "
               f"{laws}: {doc['reason']}; {_rate_text(doc['rate_to_band'])}{tail}{force_clause(doc)}; "
               f"not covered: {'; '.join(scope.not_covered)}")
    return Certificate(status, MASS_FEEDFORWARD_BAND, summary, doc)


def _issue_pwq(scenario: Scenario, box: EnvironmentBox, scope: Scope, base: dict[str, Any], *,
               sectors: int, initial: InitialSet | None = None,
               objective: tuple[str, float] = ("rate", ALPHA_FRACTION)) -> Certificate:
    """Law (39) alone or no switching: a piecewise-quadratic function by LMI
    (:mod:`proofs.certificates.issuers.search`)."""
    left_out = "; not covered: " + "; ".join(scope.not_covered)
    try:
        problem, result, function = pwq_function(scenario, box, sectors)
        record = None
        if objective[0] == "force":
            function, record = _force_objective(scenario, box, problem, result, function, initial, objective[1])
        cqlf = search_cqlf(problem)
    except (ArithmeticError, ValueError) as err:  # e.g. a normalised damping beyond double precision
        reason = (f"cannot decide: the normalised problem is beyond what the solver can represent "
                  f"({type(err).__name__}: {err})")
        return Certificate("inconclusive", PIECEWISE_QUADRATIC, reason,
                           {**base, "kind": "not-covered", "status": "inconclusive", "reason": reason})
    rate, rate_source = exact_rate_and_source(problem, grid=EXACT_RATE_GRID if not box.is_point else 1)
    alpha_n, alpha = function["alpha_normalized"], function["alpha"]
    m_text = (f"law (39) with m_min = {float(problem.m_min):g}, m_max = {float(problem.m_max):g} kg"
              if scenario.mass_law else f"constant mass {float(problem.m_min):g} kg")
    doc = {**base, "rate": alpha, "kind": PIECEWISE_QUADRATIC, "status": result.status, "reason": result.reason,
           **function,
           "exact_rate": rate, "rate_ratio": (alpha / rate) if alpha and rate else None,
           "exact_rate_source": rate_source,
           "solver_status": result.solver_status, "solves": result.solves, "seconds": result.seconds,
           "cqlf": cqlf.to_dict(), "exact_check": None, "contact_loss": _mass_loss(scenario, box, scope),
           "force_objective": record}
    status = result.status
    if status == "certified":  # the model-bound checker on the finished document, as `impswitch verify` runs it
        doc["exact_check"] = {"ok": True, "conditions": result.check.checked, "failures": []}
        _with_force_bound(doc, scenario, box, initial)
        check = verify_certificate(doc, scenario, box)
        if not check.ok:
            status = doc["status"] = "inconclusive"
            doc["exact_check"] = {"ok": False, "conditions": check.checked, "failures": list(check.failures)}
            doc["reason"] = "inconclusive: the document failed the model-bound re-check: " + "; ".join(check.failures)
    if status == "certified":
        ratio = (f" ({100 * alpha / rate:.1f}% of the exact rate {rate:.6g} 1/s{_estimated(box, scenario)})"
                 if rate else "")
        summary = (f"certified and exactly verified ({doc['exact_check']['conditions']} conditions in rational "
                   f"arithmetic, rebuilt from the model): {m_text}, ideal continuous loop, every constant "
                   f"environment with {box_text(box)}: V(t) <= V(0) exp(-2 alpha t) with alpha = {alpha:.6g} 1/s"
                   f"{ratio} (normalised: {alpha_n:.6g} w_K), {sectors} sectors; {cqlf.summary}"
                   f"{_mass_loss_text(doc['contact_loss'])}{force_clause(doc)}{_objective_text(record)}{left_out}")
    else:
        rate_text = "" if rate is None else f"; exact rate {rate:.6g} 1/s{_estimated(box, scenario)}"
        summary = f"{doc['reason']}; {m_text}, {box_text(box)}{rate_text}; {cqlf.summary}"
    return Certificate(status, PIECEWISE_QUADRATIC, summary, doc)


def _force_objective(scenario: Scenario, box: EnvironmentBox, problem: MassSwitchingProblem, result: PwqResult,
                     function: dict[str, Any], initial: InitialSet | None, fraction: float
                     ) -> tuple[dict[str, Any], dict[str, Any]]:
    """``objective="force"``: the function of the smallest force bound at ``fraction`` of the largest rate,
    when its exact bound is below the rate-optimal function's; the record states both (it proves nothing:
    the document's own function and bound are what ``verify`` rebuilds)."""
    record: dict[str, Any] = {"rate_fraction": fraction, "rate_optimal": None, "outcome": ""}
    if result.status != "certified" or initial is None:
        record["outcome"] = "not searched: " + ("no initial set in contact" if initial is None else "no function")
        return function, record
    sectors = force_sectors(result.document, problem.m_min, problem.m_max)
    first = pwq_force_bound(sectors, scenario, box, initial, problem.m_min).upper
    record["rate_optimal"] = {"rate": function["alpha"], "force_bound": float_up(first)}
    alpha_hat = Fraction(fraction).limit_denominator(1000) * result.alpha_exact
    alpha_hat = Fraction(math.floor(alpha_hat * 10**9), 10**9)
    found = search_force_function(problem, scenario, box, initial, alpha_hat)
    if found.status != "certified":
        record["outcome"] = f"kept the rate-optimal function: {found.reason}"
        return function, record
    if not found.bound < first:
        record["outcome"] = ("kept the rate-optimal function: the force-optimal one bounds "
                             f"{float_up(found.bound):.6g} N, no lower")
        return function, record
    record["outcome"] = "used the force-optimal function"
    return function_fields(scenario, box, problem, found.alpha, float_toward_zero(found.alpha), found.lyapunov,
                           found.check), record


def _objective_text(record: dict[str, Any] | None) -> str:
    """The summary's clause on ``objective="force"``: both functions' rate and bound."""
    if record is None:
        return ""
    first = record["rate_optimal"]
    both = "" if first is None else (f" (the rate-optimal function: rate {first['rate']:.6g} 1/s, force bound "
                                     f"{first['force_bound']:.6g} N)")
    return f"; objective force at {record['rate_fraction']:g} of the largest rate{both}: {record['outcome']}"


def _mass_loss(scenario: Scenario, box: EnvironmentBox, scope: Scope) -> dict[str, Any] | None:
    """The ``contact_loss`` of a ``piecewise-quadratic`` document (law (39) alone,
    :mod:`proofs.certificates.checkers.exact_loss`), once the identities of its argument are proved in sympy with every
    parameter symbolic (:func:`proofs.certificates.issuers.band.fixed_mass_identities_hold`)."""
    from ..checkers.exact_loss import mass_loss_fields
    from .band import fixed_mass_identities_hold

    loss = mass_loss_fields(scenario, box, scope)
    failed = [] if loss is None else [k for k, ok in fixed_mass_identities_hold().items() if not ok]
    if failed:  # pragma: no cover - polynomial identities in symbolic parameters
        loss["steps"] = ["inconclusive: sympy did not prove the identities " + ", ".join(failed)]  # re-check fails
    return loss


def _mass_loss_text(loss: dict[str, Any] | None) -> str:
    """The summary's clause on contact loss under law (39) alone."""
    if loss is None:
        return "; covers_contact_loss: false"
    f, v0 = loss["factor_per_impact"], loss["no_loss_below"]
    return (f"; covers contact loss ({loss['contact_model']} contact): v_(n+1) <= r v_n per impact with "
            f"r = m_min/m_max = {f['r_float']:.6g}, no contact loss after an impact below "
            f"{v0['V0_float']:.6g} m/s, convergence to the rest point in contact")


def _estimated(box: EnvironmentBox, scenario: Scenario) -> str:
    """The label of the exact rate of a box that is not a point: the minimum over a grid of it
    (:func:`hybrid.return_map.box_exact_rate`), an estimate of the box's minimum, beside the proven
    bounds of that minimum (:func:`proofs.certificates.checkers.rates.box_rate_bounds`)."""
    if box.is_point:
        return ""
    from ..checkers.exact import contact_intervals, masses
    from ..checkers.rates import box_rate_bounds

    bounds = box_rate_bounds(*masses(scenario), *contact_intervals(scenario, box))  # K, B summed exactly
    proven = "" if bounds is None else f"; the box's least rate is proven in [{bounds[0]:.6g}, {bounds[1]:.6g}]"
    return f", estimated: the least over a {EXACT_RATE_GRID} x {EXACT_RATE_GRID} grid of the box{proven}"


Issuer = Callable[..., Certificate]
ISSUERS: dict[str, Issuer] = {PIECEWISE_QUADRATIC: _issue_pwq, FEEDFORWARD_BAND: _issue_band,
                              SAMPLED_PIECEWISE_QUADRATIC: issue_sampled,
                              SAMPLED_PIECEWISE_QUADRATIC_BOX: issue_sampled_box,
                              MASS_FEEDFORWARD_BAND: _issue_mass_feedforward_band,
                              SAMPLED_FEEDFORWARD_BOUND: issue_sampled_bound}
"""For each certificate kind of :func:`proofs.certificates.checkers.scope.certificate_scope`: the function that issues
it,
``issue(scenario, box, scope, base, *, sectors) -> Certificate``; ``base`` holds the fields every
document has (format, scenario, environment_box, solver, covers, covers_contact_loss, scope)."""


def lyapunov_value(lyapunov: dict[str, Any], w_K: float, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``V(y)`` of a piecewise-quadratic certificate at ``y = (v, a / w_K)`` (floats).

    See Also
    --------
    proofs.check_along_trajectory : The value along a simulated run.
    proofs.certify : Issues the function.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import certify
    >>> scenario = load_scenario("example:paper_mass")
    >>> cert = certify(scenario, sectors=8)  # 8 sectors: quick; the default is 40
    >>> import numpy as np
    >>> from proofs import lyapunov_value
    >>> V = lyapunov_value(cert.document["lyapunov"], 1.0, np.array([1.0, 2.0]), np.array([0.0, 0.0]))
    >>> round(float(V[1] / V[0]), 9)  # quadratic on each sector: V(2 y) = 4 V(y)
    4.0
    """
    y1, y2 = np.asarray(v, float), np.asarray(a, float) / w_K
    rays = [[float(frac(c)) for c in s["rays"][0]] for s in lyapunov["sectors"]]
    angles = np.array([math.atan2(r[1], r[0]) % (2 * math.pi) for r in rays])
    theta = np.arctan2(y2, y1) % (2 * math.pi)
    idx = np.searchsorted(angles, theta, side="right") - 1
    out = np.empty_like(y1)
    for s, sector in enumerate(lyapunov["sectors"]):
        sel = idx == s
        P = np.array(sector["P_float"])
        out[sel] = P[0, 0] * y1[sel] ** 2 + 2 * P[0, 1] * y1[sel] * y2[sel] + P[1, 1] * y2[sel] ** 2
    return out


def check_along_trajectory(scenario: Scenario, cert: Certificate, *, points: int = 4000) -> float:
    """Simulate ``scenario`` (its environment must lie in the certificate's box) with
    :func:`hybrid.simulate` and return the largest ``V(t) / (V(0) exp(-2 alpha w_K t))`` along
    the run: at most 1 when the certified rate holds. For a band certificate the function is its
    ``rate_to_band`` (``V`` of the active mode's acceleration, 0 at rest in the band).

    See Also
    --------
    proofs.lyapunov_value : The function it evaluates.
    hybrid.simulate : The run.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import certify
    >>> scenario = load_scenario("example:paper_mass")
    >>> cert = certify(scenario, sectors=8)  # 8 sectors: quick; the default is 40
    >>> import dataclasses
    >>> from proofs import check_along_trajectory
    >>> check_along_trajectory(dataclasses.replace(scenario, duration=0.1), cert, points=400) <= 1.0
    True
    """
    doc = cert.document
    part = doc.get("rate_to_band", doc)
    if "lyapunov" not in part:
        raise ValueError(f"certificate: expected a certified rate, got {part.get('statement', doc['status'])!r}")
    imp, env = scenario.impedance, scenario.environment
    w_K = math.sqrt((imp.stiffness + env.stiffness) / part["m_min"])
    traj = simulate(scenario)
    t = np.linspace(0.0, scenario.duration, points)[1:]
    s = traj.sample(t)
    V = lyapunov_value(part["lyapunov"], w_K, s["velocity"], s["acceleration"])
    return float(np.max(V / (V[0] * np.exp(-2 * part["alpha_normalized"] * w_K * (t - t[0])))))

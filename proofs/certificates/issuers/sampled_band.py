"""The ultimate bound of the sampled loop with law (56) (kind ``sampled-feedforward-bound``), by LMI.

The sampled loop does not converge to the band of rest points (its period-2 orbit,
:func:`proofs.certificates.checkers.exact_sampled_band.period_two_orbit`). What it does is stay
near it. In contact, about the midpoint rest point, it is ``z_k+1 = A z_k - Delta g sign(v_k)``
(module docstring of the checker). A quadratic ``V(z) = z^T P z`` bounds it when
``V(A z - Delta g) <= lambda V(z) + mu`` on the half-plane ``v >= 0``, where law (56) applies
``ff_min``. The other half-plane is its mirror, since the map is odd. By the S-procedure on the
sign of ``v`` (a multiplier ``tau >= 0`` of the linear constraint ``v >= 0``), it suffices that

    Q = [[lambda P - A^T P A,  Delta A^T P g - tau e_v / 2],
         [        .         ,  mu - Delta^2 g^T P g       ]]  >= 0,

which is linear in ``(P, mu, tau)`` for a fixed ``lambda``. Then ``V_k - level <= lambda^k (V_0 -
level)`` with ``level = mu / (1 - lambda)``. The search fixes ``level = 1`` (``mu = 1 - lambda``)
and minimises ``(P^-1)_vv``, the square of the bound on ``|xdot|``, over a grid of ``lambda`` in
``(rho(A)^2, 1)``. The solutions, best first, are rounded to rationals, and ``mu`` is raised until the exact
checker (:func:`proofs.certificates.checkers.exact_sampled_band.check_sampled_bound`) accepts the
document. A bound exists only when ``A`` is stable, because ``A^T P A <= lambda P`` is needed; the
scope checks this (Jury) before any search.
"""

from __future__ import annotations

import math
import time
import warnings
from fractions import Fraction
from typing import Any

import numpy as np

from hybrid import EnvironmentBox, Scenario

__all__ = ["issue_sampled_bound", "search_bound", "LAMBDA_GRID"]

LAMBDA_GRID = (0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7)
"""The fractions ``t`` of ``lambda = rho^2 + t (1 - rho^2)`` the search tries."""
SEARCH_MARGINS = (0.0, 0.05, 0.2, 0.5)
"""The margins of :func:`search_bound`, tried in turn (each only when no point of the previous ones passes)."""
MU_RAISES = (1 + 1e-9, 1 + 1e-6, 1 + 1e-4, 1 + 1e-2, 1.1, 1.5)
"""The factors by which ``mu`` is raised over the float Schur bound until the exact check passes."""


def _scaled(scenario: Scenario) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The float centers of ``A``, ``g`` (unscaled), ``Delta`` and the scale ``w`` of ``y``."""
    from ..checkers.exact_sampled_band import one_sample_maps

    A_iv, g_iv = one_sample_maps(scenario)
    A = np.array([[float(x[0]) for x in row] for row in A_iv])
    g = np.array([float(x[0]) for x in g_iv])
    law = scenario.feedforward_law
    delta = 0.5 * (law.ff_max - law.ff_min)
    w = math.sqrt((scenario.impedance.stiffness + scenario.environment.stiffness) / scenario.sampling.robot_mass)
    return A, g, delta, w


def search_bound(scenario: Scenario, margin: float = 0.0) -> list[tuple[np.ndarray, float, float, str]]:
    """The feasible ``(P, lambda, tau, solver status)`` of the grid (``P`` unscaled, for ``level = 1``),
    best first (least ``(P^-1)_vv``); empty when no ``lambda`` of the grid is feasible. The issuer tries
    them in this order: an optimum on the boundary ``lambda P = A^T P A`` may fail the exact check once
    rounded where another point of the grid passes. With ``margin > 0`` the LMI is solved at
    ``lambda - margin (lambda - rho^2)`` and ``lambda`` is returned: ``lambda P - A^T P A`` is then at
    least ``margin (lambda - rho^2) P``, which survives the rounding (near the stability edge every
    optimum of the grid lies on the boundary)."""
    import cvxpy as cp

    A, g, delta, w = _scaled(scenario)
    S = np.diag([w, 1.0])
    As, gs = S @ A @ np.linalg.inv(S), S @ g
    rho2 = float(max(abs(np.linalg.eigvals(A)))) ** 2
    ev = np.array([[0.0], [1.0]])
    found = []
    for t in LAMBDA_GRID:
        lam = rho2 + t * (1.0 - rho2)
        lam_solve = lam - margin * (lam - rho2)
        P = cp.Variable((2, 2), symmetric=True)
        tau = cp.Variable(nonneg=True)
        s = cp.Variable()
        q = -delta * As.T @ P @ gs.reshape(2, 1) + tau * ev / 2
        M = cp.bmat([[As.T @ P @ As - lam_solve * P, q], [q.T, delta**2 * gs.reshape(1, 2) @ P @ gs.reshape(2, 1)
                                                            - (1.0 - lam) * np.ones((1, 1))]])
        cons = [(M + M.T) / 2 << 0, P >> 0, cp.bmat([[P, ev], [ev.T, cp.reshape(s, (1, 1), order="C")]]) >> 0]
        prob = cp.Problem(cp.Minimize(s), cons)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # an inaccurate solve is not used (status below)
                prob.solve(solver="CLARABEL")
        except (cp.SolverError, ArithmeticError, ValueError):
            continue
        if prob.status != "optimal" or P.value is None or not np.all(np.linalg.eigvalsh(P.value) > 0):
            continue
        found.append((float(s.value), S @ P.value @ S, lam, max(0.0, float(tau.value)), prob.status))
    return [f[1:] for f in sorted(found, key=lambda f: f[0])]


def _mu_needed(scenario: Scenario, P: np.ndarray, lam: float, tau: float) -> float | None:
    """The least ``mu`` with ``Q >= 0`` at the float centers (Schur complement), ``None`` if the block
    ``lambda P - A^T P A`` is not positive definite there."""
    A, g, delta, _ = _scaled(scenario)
    Q11 = lam * P - A.T @ P @ A
    if not np.all(np.linalg.eigvalsh(0.5 * (Q11 + Q11.T)) > 0):
        return None
    q = delta * A.T @ P @ g - np.array([0.0, tau / 2])
    return float(delta**2 * g @ P @ g + q @ np.linalg.solve(Q11, q))


def issue_sampled_bound(scenario: Scenario, box: EnvironmentBox, scope: Any, base: dict[str, Any], *,
                        sectors: int, initial: Any = None) -> Any:
    """Issue the ultimate bound of the sampled loop with law (56) alone (``sectors`` is not used).

    The document is re-checked by :func:`proofs.verify_certificate` before it is returned, as
    ``impswitch verify`` does; a search that finds no bound gives ``infeasible`` (exit 1), which
    proves no instability. ``initial``: the runs of the certified force bound
    (:mod:`proofs.certificates.checkers.sampled_force`); default the scenario's own initial state when it
    is in contact.
    """
    from ..checkers.checking import Rejected

    try:
        with np.errstate(all="ignore"):
            return _issue(scenario, box, scope, base, initial)
    except (Rejected, np.linalg.LinAlgError, ArithmeticError, ValueError) as err:
        reason = (f"inconclusive: the bound of this sampled loop cannot be computed or checked reliably "
                  f"({type(err).__name__}: {err}); parameters this extreme are out of the certificate's reach")
    from ..checkers.exact_sampled_band import BOUND_KEYS
    from ..checkers.scope import SAMPLED_FEEDFORWARD_BOUND
    from .outcome import Certificate

    doc = {key: None for key in BOUND_KEYS - {"generator"}} | base | {
        "kind": SAMPLED_FEEDFORWARD_BOUND, "status": "inconclusive", "reason": reason}
    return Certificate("inconclusive", SAMPLED_FEEDFORWARD_BOUND, "cannot decide: " + reason, doc)


def _candidates(scenario: Scenario, found: list[tuple[np.ndarray, float, float, str]]) -> Any:
    """The points of :func:`search_bound`, margin after margin of :data:`SEARCH_MARGINS` (the next margin's
    search runs only when the issuer asks for more), each also appended to ``found``."""
    for margin in SEARCH_MARGINS:
        for point in search_bound(scenario, margin):
            found.append(point)
            yield point


def _issue(scenario: Scenario, box: EnvironmentBox, scope: Any, base: dict[str, Any], initial: Any = None) -> Any:
    from ..checkers.checking import Collector
    from ..checkers.exact_sampled_band import (
        BOUND_COORDINATES,
        BOUND_INFORMATIONAL,
        BOUND_KEYS,
        BOUND_STATEMENT,
        bound_fields,
        check_sampled_bound,
    )
    from ..checkers.force_bound import InitialSet, force_bound_fields
    from ..checkers.scope import SAMPLED_FEEDFORWARD_BOUND
    from ..checkers.verify import verify_certificate
    from .outcome import Certificate, force_clause

    t0 = time.perf_counter()
    smp = scenario.sampling
    head = {key: None for key in BOUND_KEYS - {"generator"}} | base | {
        "kind": SAMPLED_FEEDFORWARD_BOUND, "coordinates": BOUND_COORDINATES, "statement": BOUND_STATEMENT,
        "sample_rate": smp.rate, "robot_mass": smp.robot_mass, "M_d": scenario.impedance.mass,
        "informational": list(BOUND_INFORMATIONAL)}
    loop = f"law (56) alone, sampled-data loop at {smp.rate:g} Hz, robot mass {smp.robot_mass:g} kg"
    found: list[tuple[np.ndarray, float, float, str]] = []
    for P_f, lam_f, tau_f, status in _candidates(scenario, found):
        P = [[Fraction(float(P_f[0, 0])), Fraction(float(P_f[0, 1]))],
             [Fraction(float(P_f[0, 1])), Fraction(float(P_f[1, 1]))]]
        lam, tau = Fraction(lam_f).limit_denominator(10**15), Fraction(tau_f)
        need = _mu_needed(scenario, np.array([[float(x) for x in r] for r in P]), float(lam), float(tau))
        for factor in MU_RAISES if need is not None else ():
            mu = Fraction(need * factor)
            doc = head | {"status": "certified", "reason": "certified", "P": [[f"{x.numerator}/{x.denominator}"
                                                                              for x in r] for r in P],
                          "lambda": f"{lam.numerator}/{lam.denominator}", "mu": f"{mu.numerator}/{mu.denominator}",
                          "tau": f"{tau.numerator}/{tau.denominator}", **bound_fields(scenario, P, lam, mu),
                          "solver_status": status, "seconds": time.perf_counter() - t0, "exact_check": None}
            out = Collector()
            check_sampled_bound(doc, scenario, box, scope, out)
            if out.failures:
                continue
            doc["exact_check"] = {"ok": True, "conditions": len(out.conditions), "failures": []}
            doc.update(force_bound_fields(doc, scenario, box, initial or InitialSet.of_scenario(scenario)))
            check = verify_certificate(doc, scenario, box)
            if not check.ok:
                doc["status"] = "inconclusive"
                doc["reason"] = "inconclusive: the document failed the exact re-check: " + "; ".join(check.failures)
                return Certificate("inconclusive", SAMPLED_FEEDFORWARD_BOUND, f"cannot decide: {doc['reason']}", doc)
            where = ("inside the contact, at the samples and between them" if doc["inside_contact"] else
                     "not proved inside the contact region, at the samples or between them: the bound is for "
                     "trajectories that stay in contact")
            law = scenario.feedforward_law
            zero_band = law.ff_min == law.ff_max
            what = ("an ultimate bound (ff_min = ff_max: law (56) is a constant feedforward, no switching and no "
                    "period-2 orbit; the convergence to the rest point is not what this kind states)" if zero_band
                    else "an ultimate bound, not convergence to the band")
            orbit = doc["no_convergence_to_band"] or ("" if zero_band else "no period-2 orbit is proved")
            summary = (f"certified: {what} ({loop}): every trajectory that "
                       f"stays in contact ends with |xdot| <= {doc['velocity_bound']:.4g} m/s and |f - "
                       f"{doc['force_mid']:g} N| <= {doc['force_deviation_bound']:.4g} N at the samples ({where}); "
                       f"V_k - level <= lambda^k (V_0 - level), lambda = {float(lam):.9g} per sample"
                       f"{force_clause(doc)}; " + (orbit + "; " if orbit else "") + "not covered: "
                       + "; ".join(scope.not_covered))
            return Certificate("certified", SAMPLED_FEEDFORWARD_BOUND, summary, doc)
    reason = ("infeasible: no quadratic ultimate bound found on the grid of lambda (a failed search proves no "
              "instability)")
    doc = head | {"status": "infeasible", "reason": reason, "seconds": time.perf_counter() - t0,
                  "solver_status": "rounding failed" if found else "infeasible"}
    return Certificate("infeasible", SAMPLED_FEEDFORWARD_BOUND, f"{reason}; {loop}", doc)

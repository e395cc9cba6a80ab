"""A piecewise-quadratic function chosen for the smallest force bound (issue P16, the second objective).

The function of :func:`proofs.certificates.issuers.search.search_pwq` maximises the decay rate; its
level sets are then whatever the rate needs, and the force bound they give
(:mod:`proofs.certificates.checkers.force_bound`) can be loose. Here the rate is fixed at a fraction of
the largest one and, over the same sectors and decrease conditions (one compiled cvxpy problem,
Clarabel), the function minimises ``gamma`` subject to

* ``V(y_0) <= 1`` at the points of the initial set (per sector, where the set meets it: V is convex
  there, so its vertices and its crossings of the rays suffice), and
* ``(c_s^T y)^2 <= gamma V(y)`` on each sector (``[[Q - nu E, g], [g^T, gamma]] >= 0``, ``nu >= 0``:
  the S-procedure on the sector's cone), ``c_s`` the force of the sector's mode,

at a few environments of the box (its corners and the geometric middle of ``K_e``), so that
``sqrt(gamma)`` bounds ``f - f*`` there. Those samples only steer the search: the bound the
certificate states is computed afterwards, exactly over the whole box, by the same function the checker
runs, and the function itself is re-checked exactly like any other.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import cvxpy as cp
import numpy as np

from hybrid.scenario import EnvironmentBox, Scenario

from ..checkers.exact import check_lyapunov
from ..checkers.force_bound import InitialSet, Sector, clip_to_sector, pwq_force_bound, sectors_of
from .search import CONE, SOLVER, CompiledSearch, MassSwitchingProblem, lyapunov_document, ray_matrix

__all__ = ["ForceSearch", "search_force_function", "ALPHA_FRACTION"]

ALPHA_FRACTION = 0.5
"""The default rate of the force-optimal function, as a fraction of the largest certified rate."""


@dataclass(frozen=True)
class ForceSearch:
    """The outcome: a verified function (its ``lyapunov`` document and normalised rate) or why not."""

    status: str
    reason: str
    lyapunov: dict[str, Any] | None
    alpha: Fraction | None
    bound: Fraction | None
    solver_status: str
    check: Any = None


def _samples(box: EnvironmentBox) -> list[tuple[float, float]]:
    (k0, k1), (b0, b1) = box.stiffness, box.damping
    ks = sorted({k0, math.sqrt(k0 * k1), k1})
    return [(k, b) for k in ks for b in sorted({b0, b1})]


def search_force_function(problem: MassSwitchingProblem, scenario: Scenario, box: EnvironmentBox,
                          initial: InitialSet, alpha_hat: Fraction) -> ForceSearch:
    """Minimise the force bound over the functions that decay at the normalised rate ``alpha_hat``.

    Returns
    -------
    ForceSearch
        ``status`` ``"certified"`` with the exactly verified function and its exact force bound over the
        box and ``initial``, or ``"inconclusive"`` / ``"infeasible"`` with the solver's status.
    """
    imp = scenario.impedance
    Kd, Bd, ff, xe = imp.stiffness, imp.damping, imp.feedforward, scenario.environment.surface
    m_min = float(problem.m_min)
    N = problem.sectors
    comp = CompiledSearch(N, len(dict.fromkeys(problem.zeta)), problem, normalise=False)
    comp.alpha.value = float(alpha_hat)
    gamma = cp.Variable(nonneg=True)
    cons = list(comp.constraints) + [comp.t >= 1e-7]
    masses = [float(problem.quadrant_mass(problem.sector_quadrant(s))) for s in range(N)]
    frames = []
    for s in range(N):
        R, _, _ = ray_matrix(*problem.sector_rays(s))
        lengths = np.array([float(x) for x in problem.scales[s]])
        frames.append(np.array(R, dtype=float) * lengths)  # y = (R L) c
    sigma_ref = math.sqrt((Kd + math.sqrt(box.stiffness[0] * box.stiffness[1])) * m_min)
    scale = max(abs(ff), 1.0)
    zero = Fraction(0)
    for Ke, Be in _samples(box):
        K, B = Kd + Ke, Bd + Be
        sigma = math.sqrt(K * m_min)
        lam = sigma / sigma_ref  # V(lam y0) sup(c / lam)^2 = V(y0) sup(c)^2: both factors near 1
        corners = []
        for x in initial.position:
            for v in initial.velocity:
                corners.append((float(x), float(v)))
        for s in range(N):
            M = masses[s]
            pts = [(lam * v, lam * (ff - Kd * xe - K * (x - xe) - B * v) * m_min / (M * sigma)) for x, v in corners]
            hull = [pts[0], pts[1], pts[3], pts[2]] if len(pts) == 4 else pts
            a, b = problem.sector_rays(s)
            cone = Sector(a, b, ((zero, zero), (zero, zero)), zero)  # only its rays are used
            piece = clip_to_sector([(Fraction(p), Fraction(q)) for p, q in hull], cone)
            inv = np.linalg.inv(frames[s])
            for y in piece:
                c = inv @ np.array([float(y[0]), float(y[1])])
                cons.append(c @ comp.Q[s] @ c <= 1)
            force = np.array([(Be * Kd - Ke * Bd) / K, -M * Ke / sigma]) / lam / scale
            g = frames[s].T @ force
            nu = cp.Variable(nonneg=True)
            block = cp.bmat([[comp.Q[s] - nu * CONE, g.reshape(2, 1)],
                             [g.reshape(1, 2), cp.reshape(gamma, (1, 1), order="C")]])
            cons.append((block + block.T) / 2 >> 0)
    problem_cp = cp.Problem(cp.Minimize(gamma), cons)
    try:
        with warnings.catch_warnings():  # "solution may be inaccurate": the exact check decides
            warnings.simplefilter("ignore")
            problem_cp.solve(solver=SOLVER)
    except cp.SolverError as err:
        return ForceSearch("inconclusive", f"the solver failed: {err}", None, None, None, "solver_error")
    status = str(problem_cp.status)
    if status not in ("optimal", "optimal_inaccurate"):  # an inaccurate solution may still pass the exact check
        verdict = "infeasible" if status.startswith("infeasible") else "inconclusive"
        return ForceSearch(verdict, f"no function at this rate (solver status {status})", None, None, None, status)
    doc = lyapunov_document(problem, comp, alpha_hat)
    check = check_lyapunov(doc, problem.m_min, problem.m_max, problem.zeta)
    if not check.ok:
        return ForceSearch("inconclusive", "the solution failed the exact re-check: " + "; ".join(check.failures[:2]),
                           None, None, None, status)
    sectors = sectors_of(doc, problem.m_min, problem.m_max)
    bound = pwq_force_bound(sectors, scenario, box, initial, problem.m_min).upper
    return ForceSearch("certified", "exactly verified", doc, alpha_hat, bound, status, check)

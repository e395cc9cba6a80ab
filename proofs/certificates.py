"""Stability certificates of the mass-switched contact dynamics (law 39) by LMI search.

Coordinates
-----------
For a contact stiffness ``K = K_d + K_e`` and damping ``B = B_d + B_e``, let
``w_K = sqrt(K / m_min)``, the normalised time ``tau = w_K t`` and ``y = (xdot, xddot / w_K)``.
The contact flow of mass ``M`` is then linear, ``dy/dtau = A(M, zeta) y`` with::

    A(M, zeta) = [[0, 1], [-m_min / M, -2 zeta m_min / M]],   zeta = B / (2 sqrt(K m_min)),

so the environment enters only through ``zeta``, and **affinely**. The switching surfaces
``xdot = 0`` and ``xddot = 0`` are the axes; law (39) uses ``m_max`` in the first and third
quadrants (``xdot xddot > 0``), ``m_min`` in the others; the flow turns clockwise, and where
``xdot`` changes sign ``xddot`` jumps by ``m_min / m_max`` (``M xddot`` is continuous); where
``xddot`` changes sign nothing jumps.

Why conditions at the ends of the ``zeta`` interval are exact for the whole box
--------------------------------------------------------------------------
For fixed ``P``, ``alpha`` and multiplier the decrease condition
``-(A^T P + P A + 2 alpha P) - lambda E >= 0`` is affine in ``(A, lambda)``, and ``A`` is affine in
``zeta``: holding at ``zeta_lo`` and ``zeta_hi`` (multipliers ``lambda_lo, lambda_hi``) it holds
at every ``zeta`` in between (multiplier the same convex combination: a sum of positive
semidefinite matrices). Everything else -- the sectors (axes and fixed rays), the crossing
directions (``dv/dtau = y_2`` on ``v = 0``; ``dy_2/dtau = -(m_min/M) v`` on ``y_2 = 0``), the jumps
and positivity -- does not depend on the environment. Every ``(K_e, B_e)`` of the box maps to a
``zeta`` in ``[B_lo / (2 sqrt(K_hi m_min)), B_hi / (2 sqrt(K_lo m_min))]`` (enclosed by
rationals, outwards), so one certificate covers every constant environment of the box:
``V(t) <= V(0) exp(-2 alpha w_K t)``, i.e. a physical rate of at least
``alpha sqrt(K_lo / m_min)``.

The plain vertex argument in the physical ``(xdot, xddot)`` coordinates would certify every
*time-varying* stiffness ``K(t)`` in the box; for light damping and a wide box that is false
(switching ``K`` at the right instants pumps energy, as law (52) reversed would), and the LMIs
are then rightly infeasible. Normalising time by ``w_K`` keeps the environment constant, which
is the physical question (an unknown but fixed environment).

Certificate
-----------
A piecewise-quadratic ``V(y) = y^T P_s y`` on ``N`` sectors (each quadrant split into ``N / 4``
cones), Johansson-Rantzer style: positive on each cone and decreasing at rate ``2 alpha`` by
the S-procedure; continuous across the rays inside a quadrant -- exactly, by construction: the
next matrix is the previous one plus ``a S1(r) + b S2(r)``, which vanish on the ray ``r``; and
not increasing across each switching ray in the direction of the flow, jump included. The
largest ``alpha`` is found by bisection on one compiled cvxpy problem (``alpha`` a Parameter,
margins maximised). The solution counts only after the exact re-check of :mod:`proofs.exact`.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import cvxpy as cp
import numpy as np

from hybrid import EnvironmentBox, Scenario
from hybrid.return_map import box_decay_rate

from .exact import (
    ExactCheck,
    Matrix,
    analytic_cqlf_verdict,
    check_lyapunov,
    cone_matrix,
    contact_intervals,
    cqlf_oracle,
    cqlf_verdict,
    float_toward_zero,
    frac,
    is_common_quadratic,
    shorten_narendra,
    zeta_enclosure,
)

__all__ = ["MassSwitchingProblem", "PwqResult", "CqlfResult", "build_problem", "search_pwq",
           "search_cqlf", "shorten_narendra", "exact_rate"]

SOLVER = "CLARABEL"


def _q(x: float) -> Fraction:
    return Fraction(x)


def _s(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


@dataclass(frozen=True)
class MassSwitchingProblem:
    """The data of the certificate search, exactly (rationals).

    Attributes
    ----------
    m_min, m_max
        The masses of law (39) (``m_min == m_max``: no switching).
    zeta
        A rational enclosure of the normalised damping ``B / (2 sqrt(K m_min))`` over the box.
    stiffness, damping
        The box of the contact ``K = K_d + K_e`` and ``B = B_d + B_e`` (floats, for rates).
    sectors
        Total number of sectors ``N`` (a multiple of 4).
    """

    m_min: Fraction
    m_max: Fraction
    zeta: tuple[Fraction, Fraction]
    stiffness: tuple[float, float]
    damping: tuple[float, float]
    sectors: int
    rays: tuple[tuple[Fraction, Fraction], ...] = field(init=False)

    def __post_init__(self) -> None:
        if self.sectors < 4 or self.sectors % 4:
            raise ValueError(f"sectors: expected a multiple of 4 (>= 4), got {self.sectors}")
        n = self.sectors // 4
        rays = []
        for q in range(4):
            for j in range(n):
                theta = (q + j / n) * math.pi / 2
                if j == 0:
                    rays.append(((1, 0), (0, 1), (-1, 0), (0, -1))[q])
                else:  # a rational ray near the angle: only its exactness matters
                    rays.append((Fraction(math.cos(theta)).limit_denominator(10**6),
                                 Fraction(math.sin(theta)).limit_denominator(10**6)))
        object.__setattr__(self, "rays", tuple((Fraction(a), Fraction(b)) for a, b in rays))

    def quadrant_mass(self, q: int) -> Fraction:
        """Law (39): ``m_max`` in quadrants 0 and 2 (``v a > 0``), ``m_min`` in 1 and 3."""
        return self.m_max if q % 2 == 0 else self.m_min

    def vertex_matrices(self, mass: Fraction) -> list[tuple[tuple[Fraction, Fraction], ...]]:
        """``A(M, zeta)`` at the ends of the ``zeta`` interval (duplicates removed)."""
        r = self.m_min / mass
        return [((Fraction(0), Fraction(1)), (-r, -2 * z * r)) for z in dict.fromkeys(self.zeta)]

    def sector_rays(self, s: int) -> tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]:
        return self.rays[s], self.rays[(s + 1) % self.sectors]

    @property
    def jump(self) -> Fraction:
        """``xddot+ / xddot-`` where ``xdot`` changes sign: ``m_min / m_max``."""
        return self.m_min / self.m_max

    def time_scale(self, stiffness: float) -> float:
        """``w_K = sqrt(K / m_min)`` [1/s]: the normalised time is ``w_K t``."""
        return math.sqrt(stiffness / float(self.m_min))

    @property
    def worst_time_scale(self) -> float:
        return self.time_scale(self.stiffness[0])


def build_problem(scenario: Scenario, box: EnvironmentBox | None = None, *,
                  sectors: int = 32) -> MassSwitchingProblem:
    """The certificate problem of ``scenario``'s contact dynamics over the environment ``box``.

    Without a mass law the two masses are equal (a single mode).
    """
    env = scenario.environment
    law = scenario.mass_law
    m_min, m_max = (_q(law.m_min), _q(law.m_max)) if law else (_q(scenario.impedance.mass),) * 2
    box = box or EnvironmentBox((env.stiffness, env.stiffness), (env.damping, env.damping))
    K_exact, B_exact = contact_intervals(scenario, box)  # K_d + K_e, B_d + B_e added exactly
    if not K_exact[0] > 0:
        raise ValueError("environment.stiffness: expected K_d + K_e > 0 for a contact certificate, got 0")
    zeta = zeta_enclosure(K_exact, B_exact, m_min)  # rational, rounded outwards (re-checked by proofs.exact)
    K = (float(K_exact[0]), float(K_exact[1]))
    B = (float(B_exact[0]), float(B_exact[1]))
    return MassSwitchingProblem(m_min, m_max, zeta, K, B, sectors)


def exact_rate(problem: MassSwitchingProblem, grid: int = 1) -> float | None:
    """The exact decay rate (half-cycle map, :func:`hybrid.half_cycle_map`) in 1/s, the
    minimum over a ``grid x grid`` sampling of the box (corners included); ``None`` if a mode
    does not oscillate somewhere in the box (:func:`hybrid.return_map.box_decay_rate`)."""
    return box_decay_rate(float(problem.m_min), float(problem.m_max), problem.stiffness, problem.damping, grid)


# -- common quadratic Lyapunov function -------------------------------------------------------
CQLF_TOLERANCE = 1e-7
"""SDP margins within this distance of zero are solver noise: the SDP alone is then undecided."""


@dataclass(frozen=True)
class CqlfResult:
    """Does one ``P`` serve every mode at every vertex? The SDP beside the exact pairwise test.

    Attributes
    ----------
    verdict
        ``"exists"``, ``"none"`` or ``"undecided"``: ``exists`` only when a solution passes the
        exact rational check (or the exact Shorten-Narendra test proves it for a single pair),
        ``none`` only when the exact Shorten-Narendra test fails for a vertex pair, ``undecided``
        when the SDP and the exact test disagree, or neither decides.
    sdp_verdict
        The SDP alone: ``exists`` (margin above :data:`CQLF_TOLERANCE` and exactly re-checked),
        ``none`` (margin below ``-CQLF_TOLERANCE``) or ``undecided``.
    analytic_verdict
        Shorten-Narendra in rational arithmetic on each vertex pair (``m_max``, ``m_min``):
        ``none`` if one pair has no common function; ``exists`` if the only pair has one; else
        ``undecided`` (the pairwise test does not decide four matrices).
    """

    verdict: str
    sdp_verdict: str
    sdp_status: str
    margin: float
    analytic_verdict: str
    analytic_detail: str
    normalized: dict[str, Any]
    P: list[list[str]] | None = None

    @property
    def sdp_exists(self) -> bool:
        return self.sdp_verdict == "exists"

    @property
    def summary(self) -> str:
        """One clause for the certificate's summary."""
        head = {"exists": "a common quadratic function exists",
                "none": "no common quadratic function exists",
                "undecided": "whether a common quadratic function exists is undecided"}[self.verdict]
        sdp = (f"SDP margin {self.margin:.2g}" + (", within solver tolerance" if self.sdp_verdict == "undecided"
                                                   else "") + f": {self.sdp_verdict}")
        return f"{head} (exact Shorten-Narendra: {self.analytic_verdict}; {sdp}; {self.normalized['oracle']})"

    def to_dict(self) -> dict[str, Any]:
        return {"verdict": self.verdict, "sdp_verdict": self.sdp_verdict, "sdp_status": self.sdp_status,
                "margin": self.margin, "analytic_verdict": self.analytic_verdict, "analytic": self.analytic_detail,
                "normalized": self.normalized, "P": self.P}


def _sym_exact(P: np.ndarray) -> Matrix:
    p00, p01, p11 = (frac(float(P[i, j])) for i, j in ((0, 0), (0, 1), (1, 1)))
    return (p00, p01), (p01, p11)


def search_cqlf(problem: MassSwitchingProblem) -> CqlfResult:
    """SDP for a common quadratic ``V = y^T P y`` of every mode at every vertex (maximised margin,
    exactly re-checked), and the exact Shorten-Narendra test for each pair of masses at each vertex."""
    exact_mats = [A for q in (0, 1) for A in problem.vertex_matrices(problem.quadrant_mass(q))]
    mats = [np.array(A, dtype=float) for A in exact_mats]
    P = cp.Variable((2, 2), symmetric=True)
    t = cp.Variable()
    cons = [P >> t * np.eye(2), cp.trace(P) <= 1]
    for A in mats:
        L = A.T @ P + P @ A
        cons.append(-(L + L.T) / 2 >> t * np.eye(2))
    prob = cp.Problem(cp.Maximize(t), cons)
    try:
        prob.solve(solver=SOLVER)
        status = prob.status
    except cp.SolverError as err:
        status = f"solver_error: {err}"
    margin = float(t.value) if status == "optimal" and t.value is not None else float("nan")
    if status == "optimal" and margin > CQLF_TOLERANCE and is_common_quadratic(_sym_exact(P.value), exact_mats):
        sdp = "exists"
    elif status == "optimal" and margin < -CQLF_TOLERANCE:
        sdp = "none"
    else:
        sdp = "undecided"
    analytic, pairs = analytic_cqlf_verdict(problem.m_min, problem.m_max, problem.zeta)
    verdict = cqlf_verdict(sdp, analytic)
    normalized = cqlf_oracle(problem.m_min, problem.m_max, problem.zeta[0])
    detail = f"Shorten-Narendra (exact) on each vertex pair (m_max, m_min): {pairs}"
    P_exact = None if sdp != "exists" else [[_s(x) for x in row] for row in _sym_exact(P.value)]
    return CqlfResult(verdict, sdp, str(status), margin, analytic, detail, normalized, P_exact)


# -- piecewise quadratic ----------------------------------------------------------------------
@dataclass(frozen=True)
class PwqResult:
    """The outcome of :func:`search_pwq`.

    ``status`` is ``"certified"`` (exactly verified), ``"infeasible"`` or ``"inconclusive"``.
    ``alpha`` is the certified rate in normalised time (``None`` unless certified): the physical
    rate is ``alpha w_K`` for the environment's ``w_K = sqrt(K / m_min)``.
    """

    status: str
    reason: str
    alpha: float | None
    document: dict[str, Any] | None
    check: ExactCheck | None
    solver_status: str
    solves: int
    seconds: float
    alpha_exact: Fraction | None = None


class _Compiled:
    """The cvxpy problem of a sector count, compiled once, ``alpha_hat`` a Parameter.

    With ``problem`` the data are constants (the fastest compile, for one certificate); without,
    the stiffness ratio ``m_min / M`` of the ``m_max`` quadrants, the damping entries
    ``2 zeta m_min / M`` of every mode and vertex and the squared jump are cvxpy Parameters (DPP):
    one compiled problem then serves every ``(m_min, m_max, zeta)`` of a certificate map or a sweep
    (:meth:`load` sets them). The constraints are built by the same code either way.
    """

    def __init__(self, sectors: int, vertices: int, problem: MassSwitchingProblem | None = None) -> None:
        probe = MassSwitchingProblem(Fraction(1), Fraction(1), (Fraction(1), Fraction(1)), (1.0, 1.0), (1.0, 1.0),
                                     sectors)  # the rays depend on the number of sectors only
        self.sectors, self.n_vertices = sectors, vertices
        N, n = sectors, sectors // 4
        self.alpha = cp.Parameter(nonneg=True)
        self.rho = cp.Parameter(nonneg=True)
        self.jump2 = cp.Parameter(nonneg=True)
        self.damping = {(q, v): cp.Parameter() for q in (0, 1) for v in range(vertices)}  # q 0: m_max, 1: m_min
        self.t = cp.Variable()
        self.P0 = [cp.Variable((2, 2), symmetric=True) for _ in range(4)]
        self.ab = [[cp.Variable(2) for _ in range(n - 1)] for _ in range(4)]
        self.mu = cp.Variable(N, nonneg=True)
        self.lam = [cp.Variable(vertices, nonneg=True) for _ in range(N)]
        self.vertices: list = []
        I2 = np.eye(2)
        self.P: list[Any] = []
        for q in range(4):
            P = self.P0[q]
            self.P.append(P)
            for j in range(1, n):
                S1, S2 = _ray_basis(probe.rays[q * n + j])
                a, b = self.ab[q][j - 1][0], self.ab[q][j - 1][1]
                P = P + a * S1 + b * S2
                self.P.append(P)
        cons = [self.t <= 1]
        for s in range(N):
            r1, r2 = probe.sector_rays(s)
            E = np.array(cone_matrix(r1, r2), dtype=float)
            P = self.P[s]
            cons += [cp.trace(P) <= 1, _sym(P - self.mu[s] * E) >> self.t * I2]
            q = (s // n) % 2  # law (39): m_max in quadrants 0 and 2
            for v in range(vertices):
                A = self._A(q, v, problem)
                L = A.T @ P + P @ A + 2 * self.alpha * P
                cons.append(_sym(-L - self.lam[s][v] * E) >> self.t * I2)
        for b in _boundaries(probe):
            r = np.array(b["ray"], dtype=float)
            if b["ray"][0] == 0:  # on xdot = 0, J = diag(1, m_min / m_max): (J r)^T P (J r) = jump^2 P_11
                jump2 = self.jump2 if problem is None else float(problem.jump) ** 2
                cons.append(r @ self.P[b["before"]] @ r - jump2 * self.P[b["after"]][1, 1] >= self.t)
            else:
                cons.append(r @ self.P[b["before"]] @ r - r @ self.P[b["after"]] @ r >= self.t)
        self.cp_problem = cp.Problem(cp.Maximize(self.t), cons)
        if problem is not None:
            self.vertices = [problem.vertex_matrices(problem.quadrant_mass(s // n)) for s in range(N)]

    def _A(self, q: int, v: int, problem: MassSwitchingProblem | None) -> Any:
        """The mode matrix of quadrant parity ``q`` (0: m_max, 1: m_min) at zeta end ``v``."""
        if problem is not None:
            return np.array(problem.vertex_matrices(problem.m_max if q == 0 else problem.m_min)[v], dtype=float)
        return cp.bmat([[0.0, 1.0], [-self.rho if q == 0 else -1.0, -self.damping[(q, v)]]])

    def load(self, problem: MassSwitchingProblem) -> None:
        """Set the Parameters from ``problem`` (same sectors and number of zeta ends)."""
        zetas = list(dict.fromkeys(problem.zeta))  # as MassSwitchingProblem.vertex_matrices
        if problem.sectors != self.sectors or len(zetas) != self.n_vertices:
            raise ValueError(f"problem: expected {self.sectors} sectors and {self.n_vertices} zeta ends, got "
                             f"{problem.sectors} and {len(zetas)}")
        r = problem.m_min / problem.m_max
        self.rho.value = float(r)
        self.jump2.value = float(problem.jump) ** 2
        for v, z in enumerate(zetas):
            self.damping[(1, v)].value = float(2 * z)
            self.damping[(0, v)].value = float(2 * z * r)
        n = problem.sectors // 4
        self.vertices = [problem.vertex_matrices(problem.quadrant_mass(s // n)) for s in range(problem.sectors)]

    def solve(self, alpha_hat: float) -> tuple[str, float]:
        self.alpha.value = alpha_hat
        try:
            self.cp_problem.solve(solver=SOLVER)
        except cp.SolverError as err:
            return f"solver_error: {err}", float("nan")
        t = self.t.value
        return self.cp_problem.status, float(t) if t is not None else float("nan")


@functools.lru_cache(maxsize=16)
def compiled_problem(sectors: int, vertices: int) -> _Compiled:
    """The parametric compiled problem for ``sectors`` and ``vertices`` zeta ends, built once per
    process (certificate maps and sweeps; see :func:`search_pwq`'s ``compiled``)."""
    return _Compiled(sectors, vertices)


def _sym(M: Any) -> Any:
    return (M + M.T) / 2


def _ray_basis(r: tuple[Fraction, Fraction]) -> tuple[np.ndarray, np.ndarray]:
    """``S1 = r p^T + p r^T``, ``S2 = p p^T`` with ``p`` normal to ``r``: ``r^T S r = 0``."""
    R = np.array([float(r[0]), float(r[1])])
    p = np.array([-R[1], R[0]])
    return np.outer(R, p) + np.outer(p, R), np.outer(p, p)


def _ray_basis_exact(r: tuple[Fraction, Fraction]) -> tuple[Any, Any]:
    p = (-r[1], r[0])
    S1 = tuple(tuple(r[i] * p[j] + p[i] * r[j] for j in range(2)) for i in range(2))
    S2 = tuple(tuple(p[i] * p[j] for j in range(2)) for i in range(2))
    return S1, S2


def _boundaries(problem: MassSwitchingProblem) -> list[dict[str, Any]]:
    """The four switching rays with the sectors before and after (clockwise flow) and the jump."""
    N, n = problem.sectors, problem.sectors // 4
    one, zero, jump = Fraction(1), Fraction(0), problem.jump
    J_v = ((one, zero), (zero, jump))  # xdot changes sign: xddot scales by m_min / m_max
    J_a = ((one, zero), (zero, one))
    last = n - 1
    return [
        # ray, from (clockwise) sector, to sector, jump
        {"ray": (one, zero), "before": 0, "after": 3 * n + last, "J": J_a},            # a: + to -
        {"ray": (zero, one), "before": n, "after": last, "J": J_v},                   # v: - to +
        {"ray": (-one, zero), "before": 2 * n, "after": n + last, "J": J_a},          # a: - to +
        {"ray": (zero, -one), "before": 3 * n, "after": 2 * n + last, "J": J_v},      # v: + to -
    ][: 4 if N else 0]


def _document(problem: MassSwitchingProblem, comp: _Compiled, alpha_hat: Fraction) -> dict[str, Any]:
    """The exact certificate document from the float solution (its exact binary values)."""
    N, n = problem.sectors, problem.sectors // 4
    P_exact = []
    for q in range(4):
        P = tuple(tuple(frac(float(x)) for x in row) for row in comp.P0[q].value)
        P = ((P[0][0], P[0][1]), (P[0][1], P[1][1]))  # symmetric by construction
        P_exact.append(P)
        for j in range(1, n):
            S1, S2 = _ray_basis_exact(problem.rays[q * n + j])
            a, b = (frac(float(x)) for x in comp.ab[q][j - 1].value)
            P = tuple(tuple(P[i][k] + a * S1[i][k] + b * S2[i][k] for k in range(2)) for i in range(2))
            P_exact.append(P)
    sectors = []
    for s in range(N):
        r1, r2 = problem.sector_rays(s)
        lam = comp.lam[s].value
        sectors.append({
            "rays": [[_s(r1[0]), _s(r1[1])], [_s(r2[0]), _s(r2[1])]],
            "mode": "m_max" if (s // n) % 2 == 0 else "m_min",
            "P": [[_s(x) for x in row] for row in P_exact[s]],
            "P_float": [[float(x) for x in row] for row in P_exact[s]],
            "mu": _s(frac(max(float(comp.mu.value[s]), 0.0))),
            "vertices": [[[_s(x) for x in row] for row in A] for A in comp.vertices[s]],
            "lambda": [_s(frac(max(float(x), 0.0))) for x in lam],
        })
    boundaries = [{"ray": [_s(b["ray"][0]), _s(b["ray"][1])], "before": b["before"], "after": b["after"],
                   "J": [[_s(x) for x in row] for row in b["J"]]} for b in _boundaries(problem)]
    continuity = [{"ray": [_s(problem.rays[q * n + j][0]), _s(problem.rays[q * n + j][1])],
                   "left": q * n + j - 1, "right": q * n + j} for q in range(4) for j in range(1, n)]
    return {"alpha": _s(alpha_hat), "sectors": sectors, "boundaries": boundaries, "continuity": continuity}


def search_pwq(problem: MassSwitchingProblem, *, rel_tol: float = 1e-3, max_solves: int = 60,
               compiled: _Compiled | None = None) -> PwqResult:
    """Largest certified decay rate of a piecewise-quadratic function, exactly verified.

    Bisection on ``alpha`` over one compiled problem; a step counts as feasible only when the
    solver reports ``optimal`` (not ``optimal_inaccurate``) with a positive margin. The best
    solution is re-checked exactly; if rounding-free re-checking fails (it uses the exact
    binary values of the solution), a slightly smaller ``alpha`` is tried.
    """
    start = time.perf_counter()
    if compiled is None:
        comp = _Compiled(problem.sectors, len(dict.fromkeys(problem.zeta)), problem)
    else:
        comp = compiled
        comp.load(problem)
    solves = 0
    status, margin = comp.solve(0.0)
    solves += 1
    if status != "optimal" or not margin > 1e-9:
        reason = ("infeasible: no piecewise-quadratic function with these sectors decreases along "
                  f"the flow (solver status {status}, margin {margin:.3g})")
        verdict = "infeasible" if status in ("optimal", "infeasible", "infeasible_inaccurate") else "inconclusive"
        if verdict == "inconclusive":
            reason = f"inconclusive: the solver did not reach an optimal solution (status {status})"
        return PwqResult(verdict, reason, None, None, None, str(status), solves, time.perf_counter() - start)
    rate = exact_rate(problem)
    hi = 1.05 * rate / problem.worst_time_scale if rate else 10.0
    lo = 0.0
    while solves < max_solves and hi - lo > rel_tol * max(hi, 1e-12):
        mid = 0.5 * (lo + hi)
        status, margin = comp.solve(mid)
        solves += 1
        if status == "optimal" and margin > 1e-9:
            lo = mid
        else:
            hi = mid
    last_status = status
    if not lo > 0:
        return PwqResult("infeasible", "infeasible: no decay rate alpha > 0 is certified by a piecewise-quadratic "
                         "function with these sectors (alpha = 0 proves boundedness only)", None, None, None,
                         str(last_status), solves, time.perf_counter() - start)
    candidate = lo
    for _ in range(6):
        alpha_hat = Fraction(candidate).limit_denominator(10**9)
        if alpha_hat > Fraction(candidate):
            alpha_hat -= Fraction(1, 10**9)
        if not alpha_hat > 0:
            break  # alpha = 0 proves boundedness, not decay: no certificate
        status, margin = comp.solve(float(alpha_hat))
        solves += 1
        if status == "optimal" and margin > 1e-9:
            doc = _document(problem, comp, alpha_hat)
            check = check_lyapunov(doc, problem.m_min, problem.m_max, problem.zeta)
            if check.ok:
                return PwqResult("certified", "exactly verified", float_toward_zero(alpha_hat), doc, check,
                                 str(status), solves, time.perf_counter() - start, alpha_hat)
        candidate *= 0.98
    return PwqResult("inconclusive", f"inconclusive: no solution passed the exact re-check (last solver status "
                     f"{last_status})", None, None, None, str(last_status), solves, time.perf_counter() - start)

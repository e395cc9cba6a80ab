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
-------------------------------------------------------------------------------
For fixed ``P``, ``alpha`` and multiplier the decrease condition
``-(A^T P + P A + 2 alpha P) - lambda E >= 0`` is affine in ``(A, lambda)``, and ``A`` is affine in
``zeta``: holding at ``zeta_lo`` and ``zeta_hi`` (multipliers ``lambda_lo, lambda_hi``) it holds
at every ``zeta`` in between (multiplier the same convex combination: a sum of positive
semidefinite matrices). Everything else -- the sectors (the axes and rays, fixed once for the whole box), the crossing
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
A piecewise-quadratic ``V(y) = y^T P_s y`` on ``N`` sectors (each quadrant split into cones),
Johansson-Rantzer style: positive on each cone and decreasing at rate ``2 alpha`` by the
S-procedure; continuous across the rays inside a quadrant; and not increasing across each
switching ray in the direction of the flow, jump included. The largest ``alpha`` is found by
bisection on one compiled cvxpy problem (``alpha`` a Parameter, margins maximised). The solution
counts only after the exact re-check of :mod:`proofs.certificates.checkers.exact`.

Rays (issue P9, large mass ratios)
----------------------------------
With ``mu = m_max / m_min`` large the ``m_max`` mode is strongly anisotropic in ``y``: near
``xddot = 0`` its flow turns at angular speed ``m_min / m_max`` against about 1 elsewhere, and a
(nearly) overdamped ``m_min`` mode almost stops turning near its (almost) real eigenvector. Equal
angles then waste most sectors (at 32 sectors 42-58 % of the exact rate for ``mu >= 20``). The
default rays (:func:`place_rays`) split each quadrant into equal *flow times* of its own mode
(law 39), the four axes always among them, and give three fifths of each half turn to the
``m_max`` quadrants (:func:`quadrant_split`); with the default :data:`DEFAULT_SECTORS` = 40 the
certified rate is at least 90 % of the exact one for every ``mu <= 50`` and ``zeta <= 2``
(``benchmarks/bench_certify.py``; 32 sectors reach 88 % at ``mu = 50, zeta = 0.99``).

The LMIs are written in each sector's own ray coordinates ``y = c_1 l_1 r_1 + c_2 l_2 r_2``
(:class:`CompiledSearch`): the cone is then a constant matrix, continuity a shared variable (exact by
construction) and the rays enter only through the flow matrices ``(R L)^{-1} A (R L)``, which are
cvxpy Parameters -- one compiled problem of a sector count serves every mass ratio, damping and
placement of a sweep. The lengths ``l`` (:func:`ray_scales`, powers of two) follow the growth of
the state along the half cycle, so that ``V`` is of order one on every scaled ray: for a large
``mu``, ``V`` on the unit circle spans many orders of magnitude, and one absolute margin would
otherwise drown the small sectors in solver noise. The document states ``P_s`` in ``y``
(``P_s = R^{-T} L^{-1} Q_s L^{-1} R^{-1}``, exactly): its format is unchanged.

Exact rate
----------
:func:`exact_rate` is the half-cycle map where both modes oscillate and, where the ``m_min`` mode
does not (``zeta >= 1``), the slow eigenvalue of the ``m_min`` mode: the trajectory then ends in
an ``m_min`` quadrant on that eigenvector (:mod:`hybrid.return_map`). The document says which
(``exact_rate_source``); the checker rebuilds both.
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
from hybrid.return_map import box_exact_rate

from ..checkers.exact import (
    DEFAULT_SECTORS,
    NO_RATE_NOTES,
    ExactCheck,
    Matrix,
    analytic_cqlf_verdict,
    check_lyapunov,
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
           "search_cqlf", "shorten_narendra", "exact_rate", "exact_rate_and_source", "place_rays", "ray_scales",
           "DEFAULT_SECTORS"]

SOLVER = "CLARABEL"


def _q(x: float) -> Fraction:
    return Fraction(x)


def _s(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


RAY_DENOMINATOR = 10**6
"""Rays are rationals within ``1 / RAY_DENOMINATOR`` of the angle placed (only exactness matters)."""

FLOW_FLOOR = 0.005
"""The angular speed of the flow is floored at this fraction of its maximum over the quadrant
before it is inverted into a ray density (a mode with a real eigenvector stops turning there)."""

_QUADRATURE = 512


def angular_speed(theta: np.ndarray, r: float, zeta: float) -> np.ndarray:
    """``-dtheta/dtau`` of the flow ``dy/dtau = A(M, zeta) y`` at the angle ``theta`` of ``y``.

    With ``y = (cos theta, sin theta)`` and ``r = m_min / M``:
    ``omega = r cos^2 + 2 zeta r sin cos + sin^2`` (positive: clockwise; zero on a real eigenvector).
    """
    c, s = np.cos(theta), np.sin(theta)
    return r * c * c + 2.0 * zeta * r * s * c + s * s


def quadrant_split(sectors: int, placement: str = "adaptive") -> tuple[int, int]:
    """Sectors per quadrant ``(n_max, n_min)`` for ``m_max`` (quadrants 0, 2) and ``m_min`` (1, 3).

    ``"uniform"``: ``N / 4`` each. ``"adaptive"``: three fifths of each half turn to the ``m_max``
    quadrants, ``n_max = floor((3 N / 2 + 2) / 5)`` (32 sectors: 10 and 6; 40: 12 and 8), where a
    large mass ratio makes the function vary fastest (:func:`ray_scales`). A function of the
    sector count only, so one compiled problem serves every ``(m_min, m_max, zeta)`` of a sector
    count (the rays themselves are Parameters of it)."""
    if sectors < 4 or sectors % 4:
        raise ValueError(f"sectors: expected a multiple of 4 (>= 4), got {sectors}")
    half = sectors // 2
    if placement == "uniform":
        return half // 2, half // 2
    n_max = (3 * half + 2) // 5
    return n_max, half - n_max


def place_rays(m_min: Fraction, m_max: Fraction, zeta: tuple[Fraction, Fraction], sectors: int,
               placement: str = "adaptive") -> tuple[tuple[Fraction, Fraction], ...]:
    """The rays of the ``sectors`` cones, counter-clockwise from ``(1, 0)``, exact rationals.

    ``"uniform"``: equal angles. ``"adaptive"``: in each quadrant the rays split the *flow time*
    of the quadrant's mode (law (39)) into equal parts: the angular density is
    ``1 / max(|omega(theta)|, FLOW_FLOOR max omega)`` with :func:`angular_speed` ``omega``
    (the largest over the ends of the ``zeta`` interval), so the rays crowd where the flow turns
    slowly -- near ``xddot = 0`` in the ``m_max`` quadrants of a large mass ratio, near a real or
    almost real eigenvector of a (nearly) overdamped ``m_min`` mode. The four axes are always rays.
    """
    n_max, n_min = quadrant_split(sectors, placement)
    axes = ((Fraction(1), Fraction(0)), (Fraction(0), Fraction(1)), (Fraction(-1), Fraction(0)),
            (Fraction(0), Fraction(-1)))
    rays: list[tuple[Fraction, Fraction]] = []
    for q in range(4):
        n = n_max if q % 2 == 0 else n_min
        rays.append(axes[q])
        if n == 1:
            continue
        base = q * math.pi / 2
        if placement == "uniform":
            angles = base + np.arange(1, n) * (math.pi / 2) / n
        elif placement == "adaptive":
            r = float(m_min / (m_max if q % 2 == 0 else m_min))
            grid = base + np.linspace(0.0, math.pi / 2, _QUADRATURE + 1)
            speed = np.min([np.abs(angular_speed(grid, r, float(z))) for z in dict.fromkeys(zeta)], axis=0)
            density = 1.0 / np.maximum(speed, FLOW_FLOOR * float(speed.max()))
            mid = 0.5 * (density[1:] + density[:-1])
            cum = np.concatenate(([0.0], np.cumsum(mid)))
            angles = np.interp(np.arange(1, n) / n * cum[-1], cum, grid)
        else:
            raise ValueError(f"placement: expected 'adaptive' or 'uniform', got {placement!r}")
        for theta in angles:
            rays.append((Fraction(math.cos(theta)).limit_denominator(RAY_DENOMINATOR),
                         Fraction(math.sin(theta)).limit_denominator(RAY_DENOMINATOR)))
    return tuple(rays)



def _log_scale(theta: np.ndarray, r: float, zeta: float, alpha: float, floor: float) -> np.ndarray:
    """``d ln l / d(-theta)`` of :func:`ray_scales` on a quadrant grid (``theta`` increasing)."""
    c, s = np.cos(theta), np.sin(theta)
    growth = (1.0 - r) * s * c - 2.0 * zeta * r * s * s  # u^T A u: d ln|y| / dtau on the direction u
    speed = np.abs(angular_speed(theta, r, zeta))
    return (growth + alpha) / np.maximum(speed, floor * float(speed.max()))


def ray_scales(m_min: Fraction, m_max: Fraction, zeta: tuple[Fraction, Fraction], split: tuple[int, int],
               rays: tuple[tuple[Fraction, Fraction], ...]) -> tuple[tuple[Fraction, Fraction], ...]:
    """Lengths ``(l_1, l_2)`` of the first and last ray of each sector for the solver's coordinates.

    The solver writes sector ``s``'s function in the coordinates ``y = c_1 l_1 r_1 + c_2 l_2 r_2``
    (:class:`CompiledSearch`). Any positive lengths give the same certificates; these make ``V`` of
    order one on every scaled ray, so that one absolute margin suits every sector (the function
    of a large mass ratio varies by many orders of magnitude around the circle). They follow
    the half cycle of law (39) from ``(0, 1)``: ``ln l = ln|y| + alpha tau`` along the flow
    (``d ln|y| / dtau = u^T A u`` on the direction ``u``, ``dtau = d(-theta) / omega``, ``omega``
    floored as in :func:`place_rays`), the jump ``m_min / m_max`` on ``xdot = 0`` included, with the
    ``alpha`` that closes the half cycle (for an oscillating pair of modes close to the exact rate). The
    lengths are powers of two (short exact rationals); ``l_2`` differs from the next sector's
    ``l_1`` only on an axis (the jump).
    """
    z = float(sum(dict.fromkeys(zeta), Fraction(0))) / len(dict.fromkeys(zeta))
    grid = np.linspace(0.0, math.pi / 2, _QUADRATURE + 1)
    parts = []
    for q, mass in ((0, m_max), (3, m_min)):  # the half cycle: quadrant 0 (m_max), then 3 (m_min)
        theta = q * math.pi / 2 + grid
        r = float(m_min / mass)
        parts.append((theta, r))

    def integrals(alpha: float) -> list[np.ndarray]:
        out = []
        for theta, r in parts:
            f = _log_scale(theta, r, z, alpha, FLOW_FLOOR)
            step = 0.5 * (f[1:] + f[:-1]) * (theta[1] - theta[0])
            out.append(np.concatenate((np.cumsum(step[::-1])[::-1], [0.0])))  # from theta to the top
        return out

    def total(ints: list[np.ndarray]) -> float:
        """``ln l`` at the end of the half cycle, before the jump (linear in ``alpha``)."""
        return float(ints[0][0] + ints[1][0])

    jump = math.log(float(m_min / m_max))
    lo, hi = total(integrals(0.0)), total(integrals(1.0))
    alpha = -(lo + jump) / (hi - lo) if hi != lo else 0.0
    ints = integrals(alpha)
    q0 = ints[0]  # quadrant 0 from its top (0, 1), ln l = 0 there
    q3 = q0[0] + ints[1]  # quadrant 3 from its top (1, 0)

    def log_length(ray: tuple[Fraction, Fraction], q: int) -> float:
        """``ln l`` of ``ray`` seen from quadrant ``q`` (an axis: the end of the quadrant it bounds)."""
        local = (math.atan2(float(ray[1]), float(ray[0])) - q * math.pi / 2) % (2 * math.pi)
        if local > math.pi:  # just below the quadrant's first axis by rounding
            local -= 2 * math.pi
        local = min(max(local, 0.0), math.pi / 2)
        return float(np.interp(local, grid, q0 if q % 2 == 0 else q3))  # quadrants 0, 2 and 1, 3 alike

    def power_of_two(x: float) -> Fraction:
        return Fraction(2) ** int(round(min(max(x, -40.0), 40.0) / math.log(2)))

    quadrants = _sector_quadrants(split)
    out = []
    N = len(rays)
    for s in range(N):
        q = quadrants[s]
        out.append((power_of_two(log_length(rays[s], q)), power_of_two(log_length(rays[(s + 1) % N], q))))
    return tuple(out)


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
    placement
        How the rays are placed (:func:`place_rays`): ``"adaptive"`` (equal flow time of each
        quadrant's mode, the default) or ``"uniform"`` (equal angles).
    rays
        The ``N`` rays, counter-clockwise from ``(1, 0)``, computed from the above: sector ``s``
        is the cone from ``rays[s]`` to ``rays[s + 1]``.
    """

    m_min: Fraction
    m_max: Fraction
    zeta: tuple[Fraction, Fraction]
    stiffness: tuple[float, float]
    damping: tuple[float, float]
    sectors: int
    placement: str = "adaptive"
    rays: tuple[tuple[Fraction, Fraction], ...] = field(init=False)
    scales: tuple[tuple[Fraction, Fraction], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        rays = place_rays(self.m_min, self.m_max, self.zeta, self.sectors, self.placement)
        object.__setattr__(self, "rays", rays)
        object.__setattr__(self, "scales", ray_scales(self.m_min, self.m_max, self.zeta, self.split, rays))

    @property
    def split(self) -> tuple[int, int]:
        """Sectors per quadrant of ``m_max`` and of ``m_min`` (:func:`quadrant_split`)."""
        return quadrant_split(self.sectors, self.placement)

    def sector_quadrant(self, s: int) -> int:
        """The quadrant (0..3, counter-clockwise from ``(1, 0)``) of sector ``s``."""
        return _sector_quadrants(self.split)[s]

    def quadrant_mass(self, q: int) -> Fraction:
        """Law (39): ``m_max`` in quadrants 0 and 2 (``v a > 0``), ``m_min`` in 1 and 3."""
        return self.m_max if q % 2 == 0 else self.m_min

    def vertex_matrices(self, mass: Fraction) -> list[tuple[tuple[Fraction, Fraction], ...]]:
        """``A(M, zeta)`` at the ends of the ``zeta`` interval (duplicates removed)."""
        r = self.m_min / mass
        return [((Fraction(0), Fraction(1)), (-r, -2 * z * r)) for z in dict.fromkeys(self.zeta)]

    def sector_rays(self, s: int) -> tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]:
        """The two rays that bound sector ``s``: ``rays[s]`` and ``rays[s + 1]`` (cyclically)."""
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
        """``w_K`` at the box's lowest stiffness: a normalised rate ``alpha`` is a physical rate of at
        least ``alpha`` times this [1/s].
        """
        return self.time_scale(self.stiffness[0])


def build_problem(scenario: Scenario, box: EnvironmentBox | None = None, *,
                  sectors: int = DEFAULT_SECTORS, placement: str = "adaptive") -> MassSwitchingProblem:
    """The certificate problem of ``scenario``'s contact dynamics over the environment ``box``.

    Without a mass law the two masses are equal (a single mode). ``placement``: the rays
    (:func:`place_rays`).

    See Also
    --------
    proofs.search_pwq : The search on the problem.
    proofs.certify : The whole certificate.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import build_problem
    >>> problem = build_problem(load_scenario("example:paper_mass"), sectors=8)
    >>> problem.m_min, problem.m_max, problem.sectors
    (Fraction(10, 1), Fraction(20, 1), 8)
    """
    env = scenario.environment
    law = scenario.mass_law
    m_min, m_max = (_q(law.m_min), _q(law.m_max)) if law else (_q(scenario.impedance.mass),) * 2
    box = box or EnvironmentBox((env.stiffness, env.stiffness), (env.damping, env.damping))
    K_exact, B_exact = contact_intervals(scenario, box)  # K_d + K_e, B_d + B_e added exactly
    if not K_exact[0] > 0:
        raise ValueError("environment.stiffness: expected K_d + K_e > 0 for a contact certificate, got 0")
    zeta = zeta_enclosure(K_exact, B_exact, m_min)  # rational, rounded outwards (re-checked by checkers.exact)
    K = (float(K_exact[0]), float(K_exact[1]))
    B = (float(B_exact[0]), float(B_exact[1]))
    return MassSwitchingProblem(m_min, m_max, zeta, K, B, sectors, placement)


def exact_rate(problem: MassSwitchingProblem, grid: int = 1) -> float | None:
    """The exact decay rate in 1/s, the minimum over a ``grid x grid`` sampling of the box (corners
    included): of the half-cycle map (:func:`hybrid.half_cycle_map`) where both modes oscillate,
    the slow eigenvalue of the ``m_min`` mode where it does not
    (:func:`hybrid.return_map.exact_decay_rate`); ``None`` if neither applies somewhere. A float for
    information (no error bound: :func:`proofs.certificates.checkers.rates.rate_enclosure` encloses it), and for
    ``grid > 1`` an estimate of the box's minimum (an upper bound of it).

    See Also
    --------
    proofs.rate_enclosure : A rigorous enclosure of the same rate.
    hybrid.half_cycle_map : The return map it reads.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import build_problem, exact_rate
    >>> round(exact_rate(build_problem(load_scenario("example:paper_mass"), None)), 3)  # [1/s]
    9.847
    """
    return exact_rate_and_source(problem, grid)[0]


def exact_rate_and_source(problem: MassSwitchingProblem, grid: int = 1) -> tuple[float | None, str | None]:
    """:func:`exact_rate` and its source (``"half-cycle map"``, ``"slow eigenvalue"`` or both,
    :func:`hybrid.return_map.box_exact_rate`): the document's ``exact_rate_source``."""
    return box_exact_rate(float(problem.m_min), float(problem.m_max), problem.stiffness, problem.damping, grid)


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
        """The SDP alone found a common quadratic function (``sdp_verdict == "exists"``)."""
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
        """The result as JSON (``analytic_detail`` under the key ``analytic``)."""
        return {"verdict": self.verdict, "sdp_verdict": self.sdp_verdict, "sdp_status": self.sdp_status,
                "margin": self.margin, "analytic_verdict": self.analytic_verdict, "analytic": self.analytic_detail,
                "normalized": self.normalized, "P": self.P}


def _sym_exact(P: np.ndarray) -> Matrix:
    p00, p01, p11 = (frac(float(P[i, j])) for i, j in ((0, 0), (0, 1), (1, 1)))
    return (p00, p01), (p01, p11)


def search_cqlf(problem: MassSwitchingProblem) -> CqlfResult:
    """SDP for a common quadratic ``V = y^T P y`` of every mode at every vertex (maximised margin,
    exactly re-checked), and the exact Shorten-Narendra test for each pair of masses at each vertex.

    See Also
    --------
    proofs.shorten_narendra : The exact pairwise test.
    proofs.search_pwq : The piecewise-quadratic search, which succeeds where this fails.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import build_problem, search_cqlf
    >>> result = search_cqlf(build_problem(load_scenario("example:paper_mass"), sectors=8))
    >>> result.verdict, result.analytic_verdict  # no common quadratic function for the paper's masses
    ('none', 'none')
    """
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


def _sector_quadrants(split: tuple[int, int]) -> tuple[int, ...]:
    """The quadrant of each sector for ``split = (n_max, n_min)`` sectors per quadrant."""
    return tuple(q for q in range(4) for _ in range(split[q % 2]))


def _axis_sectors(split: tuple[int, int]) -> tuple[int, int, int, int]:
    """The sector that starts on each axis ``(1, 0), (0, 1), (-1, 0), (0, -1)``."""
    n_max, n_min = split
    return 0, n_max, n_max + n_min, 2 * n_max + n_min


def ray_matrix(r1: tuple[Fraction, Fraction], r2: tuple[Fraction, Fraction]) -> tuple[Matrix, Matrix, Fraction]:
    """``R = [r1 r2]`` (columns), ``R^{-1}`` and ``det R`` (``> 0``: an opening in ``(0, pi)``), exactly."""
    det = r1[0] * r2[1] - r2[0] * r1[1]
    R = ((r1[0], r2[0]), (r1[1], r2[1]))
    Rinv = ((r2[1] / det, -r2[0] / det), (-r1[1] / det, r1[0] / det))
    return R, Rinv, det


def _sector_flow(problem: MassSwitchingProblem, s: int) -> list[np.ndarray]:
    """``(R L)^{-1} A (R L)`` of sector ``s`` at each ``zeta`` end, ``L = diag(l_1, l_2)``
    (:func:`ray_scales`): the flow in the sector's scaled ray coordinates."""
    R, Rinv, _ = ray_matrix(*problem.sector_rays(s))
    lengths = np.array([float(x) for x in problem.scales[s]])
    Rf, Rif = np.array(R, dtype=float) * lengths, np.array(Rinv, dtype=float) / lengths[:, None]
    return [Rif @ np.array(A, dtype=float) @ Rf
            for A in problem.vertex_matrices(problem.quadrant_mass(problem.sector_quadrant(s)))]


def _boundary_gains(problem: MassSwitchingProblem) -> np.ndarray:
    """``(j l_1(k) / l_2(k - 1))^2`` on each axis (sector ``k`` starts there, ``j`` the jump of the
    ray): ``V_k(r) >= V_{k-1}(J r)`` is ``d_k >= gain e_{k-1}`` in the scaled coordinates."""
    N = problem.sectors
    out = []
    for q, k in enumerate(_axis_sectors(problem.split)):
        j = problem.jump if q % 2 else Fraction(1)
        out.append(float((j * problem.scales[k][0] / problem.scales[(k - 1) % N][1]) ** 2))
    return np.array(out)


CONE = np.array([[0.0, 0.5], [0.5, 0.0]])
"""The cone of a sector in its ray coordinates ``c`` (``y = c_1 r_1 + c_2 r_2``): ``c_1 c_2 >= 0``."""


class CompiledSearch:
    """The cvxpy problem of a sector count, compiled once, ``alpha_hat`` a Parameter.

    Every sector's function is written in its own ray coordinates, ``y = c_1 r_1 + c_2 r_2``
    (``R = [r_1 r_2]``): ``V = c^T Q_s c`` with ``Q_s = [[d_s, p_s], [p_s, e_s]]``, so ``d_s = V(r_1)``
    and ``e_s = V(r_2)``; continuity across an internal ray is the *shared variable*
    ``e_s = d_{s+1}`` (exact by construction), the cone is ``c_1 c_2 >= 0`` (a constant matrix) and
    the flow ``dc/dtau = R^{-1} A R c``. The rays then enter only through the flow matrices
    ``R^{-1} A(M, zeta) R`` of each sector and vertex, which are cvxpy Parameters (DPP: Parameter
    times Variable) when no ``problem`` is given: one compiled problem serves every ``(m_min,
    m_max, zeta)`` and every ray placement of a sector count (:meth:`load` sets them). With
    ``problem`` they are constants (the fastest compile, for one certificate). The constraints are
    built by the same code either way. :func:`_document` maps the solution back to
    ``P_s = R^{-T} Q_s R^{-1}`` exactly (a congruence: definiteness is preserved exactly).
    """

    def __init__(self, sectors: int, vertices: int, problem: MassSwitchingProblem | None = None,
                 placement: str = "adaptive", normalise: bool = True) -> None:
        self.sectors, self.n_vertices = sectors, vertices
        split = problem.split if problem is not None else quadrant_split(sectors, placement)
        self.split = split
        N = sectors
        quadrants, axes = _sector_quadrants(split), _axis_sectors(split)
        self.alpha = cp.Parameter(nonneg=True)
        self.gain = cp.Parameter(4, nonneg=True)
        if problem is None:
            self.flow: list[list[Any]] = [[cp.Parameter((2, 2)) for _ in range(vertices)] for _ in range(N)]
        else:
            self.flow = [_sector_flow(problem, s) for s in range(N)]
        self.t = cp.Variable()
        self.d = cp.Variable(N)  # V on the first ray of each sector
        self.p = cp.Variable(N)
        self.e_axis = cp.Variable(4)  # V on each axis, seen from the sector that ends there
        self.mu = cp.Variable(N, nonneg=True)
        self.lam = [cp.Variable(vertices, nonneg=True) for _ in range(N)]
        self.vertices: list = []
        I2 = np.eye(2)
        self.Q: list[Any] = []
        for s in range(N):
            k = (s + 1) % N
            end = self.e_axis[axes.index(k)] if k in axes else self.d[k]
            self.Q.append(cp.bmat([[self.d[s], self.p[s]], [self.p[s], end]]))
        cons = [self.t <= 1] if normalise else []  # without: the caller fixes the scale (a level set)
        for s in range(N):
            Q = self.Q[s]
            cons += ([cp.trace(Q) <= 1] if normalise else []) + [Q - self.mu[s] * CONE >> self.t * I2]
            for v in range(vertices):
                F = self.flow[s][v]
                L = F.T @ Q + Q @ F + 2 * self.alpha * Q
                cons.append(_sym(-L - self.lam[s][v] * CONE) >> self.t * I2)
        for q, k in enumerate(axes):  # the flow turns clockwise: from sector k across its first ray into k - 1
            # on xdot = 0, J = diag(1, m_min / m_max) maps the ray to jump times itself; on xddot = 0, J = I
            gain = self.gain[q] if problem is None else _boundary_gains(problem)[q]
            cons.append(self.d[k] - gain * self.e_axis[q] >= self.t)
        self.constraints = cons
        self.cp_problem = cp.Problem(cp.Maximize(self.t), cons)
        self.quadrants = quadrants
        if problem is not None:
            self.vertices = [problem.vertex_matrices(problem.quadrant_mass(quadrants[s])) for s in range(N)]

    def load(self, problem: MassSwitchingProblem) -> None:
        """Set the Parameters from ``problem`` (same sectors and number of zeta ends)."""
        zetas = list(dict.fromkeys(problem.zeta))  # as MassSwitchingProblem.vertex_matrices
        if problem.sectors != self.sectors or len(zetas) != self.n_vertices or problem.split != self.split:
            raise ValueError(f"problem: expected {self.sectors} sectors ({self.split} per quadrant) and "
                             f"{self.n_vertices} zeta ends, got {problem.sectors} ({problem.split}) and {len(zetas)}")
        self.gain.value = _boundary_gains(problem)
        for s in range(problem.sectors):
            for param, F in zip(self.flow[s], _sector_flow(problem, s), strict=True):
                param.value = F
        self.vertices = [problem.vertex_matrices(problem.quadrant_mass(self.quadrants[s]))
                         for s in range(problem.sectors)]

    def solve(self, alpha_hat: float) -> tuple[str, float]:
        """Solve at the normalised rate ``alpha_hat``: the solver status and the margin ``t``."""
        self.alpha.value = alpha_hat
        try:
            self.cp_problem.solve(solver=SOLVER)
        except cp.SolverError as err:
            return f"solver_error: {err}", float("nan")
        t = self.t.value
        return self.cp_problem.status, float(t) if t is not None else float("nan")


@functools.lru_cache(maxsize=16)
def compiled_problem(sectors: int, vertices: int, placement: str = "adaptive") -> CompiledSearch:
    """The parametric compiled problem for ``sectors`` and ``vertices`` zeta ends, built once per
    process (certificate maps and sweeps; see :func:`search_pwq`'s ``compiled``). The rays are
    data of it (the flow Parameters), so it serves every problem of ``sectors`` and ``placement``
    (the placement fixes the sectors per quadrant, :func:`quadrant_split`)."""
    return CompiledSearch(sectors, vertices, placement=placement)


def _sym(M: Any) -> Any:
    return (M + M.T) / 2


def _boundaries(problem: MassSwitchingProblem) -> list[dict[str, Any]]:
    """The four switching rays with the sectors before and after (clockwise flow) and the jump."""
    N = problem.sectors
    one, zero, jump = Fraction(1), Fraction(0), problem.jump
    J_v = ((one, zero), (zero, jump))  # xdot changes sign: xddot scales by m_min / m_max
    J_a = ((one, zero), (zero, one))
    rays = ((one, zero), (zero, one), (-one, zero), (zero, -one))  # a: + to -, v: - to +, a: - to +, v: + to -
    return [{"ray": rays[q], "before": k, "after": (k - 1) % N, "J": J_v if q % 2 else J_a}
            for q, k in enumerate(_axis_sectors(problem.split))]


def _mat_mul(A: Matrix, B: Matrix) -> Matrix:
    return tuple(tuple(sum((A[i][k] * B[k][j] for k in range(2)), Fraction(0)) for j in range(2))
                 for i in range(2))  # type: ignore[return-value]


def lyapunov_document(problem: MassSwitchingProblem, comp: CompiledSearch, alpha_hat: Fraction) -> dict[str, Any]:
    """The exact certificate document from the float solution (its exact binary values).

    With ``L = diag(l_1, l_2)`` the ray lengths: ``P_s = R^{-T} L^{-1} Q_s L^{-1} R^{-1}`` and the
    multipliers divided by ``l_1 l_2 det(R)^2`` (``(R L)^T E (R L) = l_1 l_2 det(R)^2`` times the cone
    matrix of the ray coordinates, ``E`` = :func:`proofs.certificates.checkers.exact.cone_matrix`).
    """
    N = problem.sectors
    d, p, e_axis = (np.asarray(x.value, dtype=float) for x in (comp.d, comp.p, comp.e_axis))
    axes = _axis_sectors(problem.split)
    sectors = []
    for s in range(N):
        r1, r2 = problem.sector_rays(s)
        k = (s + 1) % N
        end = e_axis[axes.index(k)] if k in axes else d[k]
        l1, l2 = problem.scales[s]
        Q = ((frac(float(d[s])) / (l1 * l1), frac(float(p[s])) / (l1 * l2)),
             (frac(float(p[s])) / (l1 * l2), frac(float(end)) / (l2 * l2)))  # V in the unscaled ray coordinates
        _, Rinv, det = ray_matrix(r1, r2)
        RinvT = ((Rinv[0][0], Rinv[1][0]), (Rinv[0][1], Rinv[1][1]))
        P = _mat_mul(_mat_mul(RinvT, Q), Rinv)
        P = ((P[0][0], P[0][1]), (P[0][1], P[1][1]))  # symmetric: a congruence of a symmetric matrix
        det2 = det * det * l1 * l2
        sectors.append({
            "rays": [[_s(r1[0]), _s(r1[1])], [_s(r2[0]), _s(r2[1])]],
            "mode": "m_max" if problem.sector_quadrant(s) % 2 == 0 else "m_min",
            "P": [[_s(x) for x in row] for row in P],
            "P_float": [[float(x) for x in row] for row in P],
            "mu": _s(frac(max(float(comp.mu.value[s]), 0.0)) / det2),
            "vertices": [[[_s(x) for x in row] for row in A] for A in comp.vertices[s]],
            "lambda": [_s(frac(max(float(x), 0.0)) / det2) for x in comp.lam[s].value],
        })
    boundaries = [{"ray": [_s(b["ray"][0]), _s(b["ray"][1])], "before": b["before"], "after": b["after"],
                   "J": [[_s(x) for x in row] for row in b["J"]]} for b in _boundaries(problem)]
    continuity = [{"ray": [_s(problem.rays[k][0]), _s(problem.rays[k][1])], "left": k - 1, "right": k}
                  for k in range(N) if k not in axes]
    return {"alpha": _s(alpha_hat), "sectors": sectors, "boundaries": boundaries, "continuity": continuity}


def search_pwq(problem: MassSwitchingProblem, *, rel_tol: float = 1e-3, max_solves: int = 60,
               compiled: CompiledSearch | None = None) -> PwqResult:
    """Largest certified decay rate of a piecewise-quadratic function, exactly verified.

    Bisection on ``alpha`` over one compiled problem; a step counts as feasible only when the
    solver reports ``optimal`` (not ``optimal_inaccurate``) with a positive margin. The best
    solution is re-checked exactly; if rounding-free re-checking fails (it uses the exact
    binary values of the solution), a slightly smaller ``alpha`` is tried.

    See Also
    --------
    proofs.build_problem : The problem it searches.
    proofs.certify : The search and the final exact check.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import build_problem, search_pwq
    >>> result = search_pwq(build_problem(load_scenario("example:paper_mass"), sectors=8))
    >>> result.status, round(result.alpha, 3)  # the rate in units of w_K
    ('certified', 0.079)
    """
    start = time.perf_counter()
    if compiled is None:
        comp = CompiledSearch(problem.sectors, len(dict.fromkeys(problem.zeta)), problem)
    else:
        comp = compiled
        comp.load(problem)
    solves = 0
    status, margin = comp.solve(0.0)
    solves += 1
    if status != "optimal" or not margin > 1e-9:
        reason = NO_RATE_NOTES["no-function"].format(status=status, margin=f"{margin:.3g}")
        verdict = "infeasible" if status in ("optimal", "infeasible", "infeasible_inaccurate") else "inconclusive"
        if verdict == "inconclusive":
            reason = NO_RATE_NOTES["not-optimal"].format(status=status)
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
        return PwqResult("infeasible", NO_RATE_NOTES["no-decay"], None, None, None,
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
            doc = lyapunov_document(problem, comp, alpha_hat)
            check = check_lyapunov(doc, problem.m_min, problem.m_max, problem.zeta)
            if check.ok:
                return PwqResult("certified", "exactly verified", float_toward_zero(alpha_hat), doc, check,
                                 str(status), solves, time.perf_counter() - start, alpha_hat)
        candidate *= 0.98
    return PwqResult("inconclusive", NO_RATE_NOTES["rejected"].format(status=last_status), None, None, None,
                     str(last_status), solves, time.perf_counter() - start)

"""Certificates of the sampled-data loop (:mod:`hybrid.sampled`): discrete-time piecewise-quadratic
Lyapunov functions, found by LMI and re-checked exactly by :mod:`proofs.certificates.checkers.exact_sampled`.

The system
----------
In contact and with the controller mass ``M_k`` the loop of eqs. (12), (14), (15) is, about the
rest point ``y* = (ff - K_d x_e)/(K_d + K_e)`` and with ``x_k = (y_k - y*, v_k)``, exactly
(:func:`hybrid.sampled.contact_step`)::

    x_k+1 = A_M x_k,      a_k+1 = xddot(t_k+1^-) = c_M . x_k

so the acceleration measured at ``t_k`` is a linear function of the previous sample and of the
previous mode. The state of the certificate is ``w_k = x_k-1`` with the discrete state
``(p, s) = (M_k-1, M_k)``: then ``x_k = A_p w_k``, ``v_k a_k = w^T G_p w`` with
``G_p = sym(A_p^T e_v c_p^T)``, and law (39) chooses ``s = m_max`` on ``{w^T G_p w >= 0}`` and
``m_min`` on ``{w^T G_p w <= 0}`` (closed cones: the boundary, where the law keeps the mode,
belongs to both). The pieces are the four pairs ``(p, s)``; a piece ``(p, s)`` maps ``w`` to
``A_p w`` in a piece ``(s, s')``. Without a law both masses are ``M_d`` (one mode).

The certificate (Johansson--Rantzer, discrete time)
---------------------------------------------------
Law (39) decides in the plane of the MEASURED samples ``u_k = (v_k, a_k / w_K) = H_p w_k`` with
``H_p = [e_v^T A_p ; c_p]`` (invertible), and ``u_k+1 = F_(p,s) u_k`` with ``F_(p,s) = H_s A_p H_p^-1``.
That plane is cut into ``N`` sectors by rays that include the four axes (:func:`half_rays`:
uniform angles, the ideal certificate's placement, exact rationals), so the mode ``s`` is constant
on each sector. ``V`` and the maps are even, so a sector and its negative are one piece (a double
cone, matrix ``E`` with ``u^T E u = (n1 . u)(n2 . u)``): the pieces are ``i = (p, sector)``, ``p``
the previous mode, ``sector`` one of the ``N/2`` of the upper half plane, ``N`` pieces in all, with
``V(w) = w^T P_i w`` and the cone ``{w^T C_i w >= 0}``, ``C_i = H_p^T E_sector H_p``. A piece ``i``
may be followed by ``j = (s, sector')`` when the image cone ``F(sector)`` meets ``sector'`` (closed
cones; :func:`proofs.certificates.checkers.exact_sampled.required_transitions` lists every such ``j`` for every map of
the rigorous enclosure, and the issuer uses that same list). For every piece and listed ``i -> j``::

    P_i - t_i C_i                                                 > 0        (positive)
    rho^2 P_i - A_p^T P_j A_p - t1 C_i - t2 A_p^T C_j A_p        >= 0       (decrease)

``t >= 0`` (S-procedure terms) and ``rho^2 = 1 - 2 sigma T_s``. In discrete time no continuity
across the rays is needed. Along every run in contact (from the first sample on, ``k >= 1``, where
``a_k`` is the acceleration of an interval of the loop) the piece of sample ``k`` is ``(M_k-1, a
sector of u_k whose mode is M_k)`` (on an axis the law keeps the mode, and one of the two sectors
has it) and ``V_k+1 <= rho^2 V_k``, so ``V_k <= V_1 exp(-2 sigma (t_k - t_1))`` since
``-ln(1 - x) >= x``: the certified rate is ``sigma`` [1/s] itself. The coordinates are scaled
(``w_K = sqrt((K_d + K_e)/m_min)``, position times ``w_K``, acceleration over ``w_K``) and the
conditions are divided by ``w_K T_s`` (the "delta" form), so that the LMIs stay conditioned from
1 Hz to 1e7 Hz; ``sigma`` is bisected (a parameter of the problem compiled once), not ``rho``.

Noise (eq. 49)
--------------
The accelerometer noise enters only the mode decision, ``sign(v_k (a_k + n_k))``. With
``|n_k| <= 3 sigma`` the noisy decision lies in the cones enlarged by ``eps |w|^2`` outside a ball
of radius ``R``; on the 4-piece form (pieces (previous, current mode), cones ``{sg(s) w^T G_p w >= 0}``,
``G_p = sym(A_p^T e_v c_p^T)``, :func:`_lmi`: the noisy decision is not constant on the sectors next
to ``a = 0``, so the sector pieces do not carry the noise) the same conditions on the enlarged
cones (a second solve that also minimises the condition bound of ``P``, at a quarter of the 4-piece
form's own rate) give ``V_k+1 <= max(rho^2 V_k, level)`` and so an ultimate bound of the
state, exactly re-checked (:func:`proofs.certificates.checkers.exact_sampled.noise_bounds`). It is a statement about
noise bounded by 3 sigma, not about the Gaussian's tails.

What a failed search means
--------------------------
"infeasible" says that no function of this form was found: it proves no instability (the
simulated loop of a 50 kg robot at 1 kHz, whose modes are both unstable, converges from the
paper's initial state); this certificate never issues "not-stable".
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
import warnings
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from hybrid.sampled import contact_step, sampled_stability, simulate_sampled
from hybrid.scenario import Scenario, as_scenario

from ..checkers.rate_search import ASSUMPTION, RATE_RANGE, RATE_TOLERANCE, SampleRateSearch

__all__ = ["SampledProblem", "SampledResult", "build_sampled_problem", "search_sampled", "simulated_rate",
           "find_min_sample_rate", "SampleRateSearch", "ASSUMPTION", "is_certifiable", "issue_sampled",
           "MARGIN", "SIGNS", "SECTORS", "scan_rates", "half_rays", "build_layout", "SectorLayout", "four_piece_rate"]

SIGNS = (1, -1)  # sg(m_max), sg(m_min): the index 0 is m_max, 1 is m_min
MARGIN = 1e-7  # the solver's margin of every condition (normalised), room for the exact re-check


@dataclass(frozen=True)
class SampledProblem:
    """The scaled one-sample maps of the loop in contact (floats, for the search)."""

    scenario: Scenario
    masses: tuple[float, float]  # (m_max, m_min)
    w: float  # w_K, the scale
    tn: float  # w_K T_s
    A: tuple[np.ndarray, np.ndarray]  # scaled A_M, index as masses
    F: tuple[np.ndarray, np.ndarray]  # (A_M - I) / tn
    G: tuple[np.ndarray, np.ndarray]  # sym(A^T e_v c^T), scaled
    mode_rates: tuple[float, float]  # -ln(spectral radius) / T_s of each mode [1/s]


def scale_of(scenario: Scenario) -> float:
    """``w_K = sqrt((K_d + K_e) / m_min)`` rounded to a float: the checker uses the same float."""
    law = scenario.mass_law
    m_min = law.m_min if law is not None else scenario.impedance.mass
    return math.sqrt((scenario.impedance.stiffness + scenario.environment.stiffness) / m_min)


def build_sampled_problem(scenario: Scenario, w: float | None = None,
                          model_mass: float | None = None) -> SampledProblem:
    """The maps of the sampled loop of ``scenario`` in contact (its own sample rate), scaled by ``w``
    (default :func:`scale_of`; a cell of a box uses its own, :func:`proofs.exact_sampled.cell_scale`);
    ``model_mass``: the controller's inertia when it is not the plant's (:func:`hybrid.sampled.contact_step`)."""
    law = scenario.mass_law
    masses = (law.m_max, law.m_min) if law is not None else (scenario.impedance.mass,) * 2
    rate = scenario.sampling.rate
    w = scale_of(scenario) if w is None else w
    S, Si = np.diag([w, 1.0]), np.diag([1.0 / w, 1.0])
    tn = w / rate
    As, Fs, Gs, rates = [], [], [], []
    for m in masses:
        A, c = contact_step(scenario, m, rate, model_mass)
        a = S @ A @ Si
        cs = (c @ Si) / w
        G = np.outer(a[1], cs)
        As.append(a)
        Fs.append((a - np.eye(2)) / tn)
        Gs.append(0.5 * (G + G.T))
        rho = float(max(abs(np.linalg.eigvals(A))))
        rates.append(-math.log(rho) * rate if rho > 0 else math.inf)
    return SampledProblem(scenario, masses, w, tn, tuple(As), tuple(Fs), tuple(Gs), tuple(rates))


PIECES = ((0, 0), (0, 1), (1, 0), (1, 1))  # (p, s): previous and current mode


def transitions() -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """Every pair ``(p, s) -> (s, s')`` the law allows."""
    return [(i, (i[1], s2)) for i in PIECES for s2 in (0, 1)]


# -- the sector certificate (pieces: previous mode x double-cone sector of the measured plane) ---------
SECTORS = 32  # default number of sectors of the measured plane (a multiple of 4)


def half_rays(sectors: int) -> list[tuple[Fraction, Fraction]]:
    """The ``N/2`` rays of the upper half of the measured plane ``u = (v, a / w_K)``: uniform angles
    ``2 pi k / N`` with the axes exact at ``k = 0`` and ``N/4``, others rational (denominators <= 10^6)
    near the angle -- only their exactness matters (the placement of the ideal certificate,
    :class:`proofs.certificates.issuers.search.MassSwitchingProblem`); the lower half are their negatives."""
    if sectors < 4 or sectors % 4:
        raise ValueError(f"sectors: expected a multiple of 4 (>= 4), got {sectors}")
    out = []
    for k in range(sectors // 2):
        if k == 0:
            out.append((Fraction(1), Fraction(0)))
        elif 4 * k == sectors:
            out.append((Fraction(0), Fraction(1)))
        else:
            th = 2 * math.pi * k / sectors
            out.append((Fraction(math.cos(th)).limit_denominator(10**6),
                        Fraction(math.sin(th)).limit_denominator(10**6)))
    return out


@dataclass(frozen=True)
class SectorLayout:
    """The pieces of the sector certificate: ``N`` sectors, the listed transitions (the exact
    checker's own :func:`proofs.certificates.checkers.exact_sampled.required_transitions`), the cones in ``w``
    (floats)."""

    sectors: int
    rays: tuple[tuple[Fraction, Fraction], ...]  # the N/2 rays of the upper half plane
    transitions: tuple[tuple[int, int], ...]
    cones: tuple[np.ndarray, ...]  # H_p^T E H_p, piece order p * N/2 + sector


def build_layout(scenario: Scenario, sectors: int = SECTORS, cell: Any = None, masses: Any = None) -> SectorLayout:
    """The sector layout of the sampled loop of ``scenario``.

    Parameters
    ----------
    scenario
        A scenario with a sample rate (the loop of :mod:`hybrid.sampled`).
    sectors
        ``N``, the number of sectors of the measured plane: a multiple of 4.
    cell
        ``((K_lo, K_hi), (B_lo, B_hi))`` (rationals): the transitions and cones of every map of the
        cell's enclosure (:func:`proofs.exact_sampled.enclosed_maps`); default the scenario's point.
    masses
        :data:`proofs.certificates.checkers.exact_sampled.MassIntervals`: the same, for every plant and
        controller inertia of the intervals; default the scenario's ``robot_mass`` (both).

    Returns
    -------
    SectorLayout
        The rays of :func:`half_rays`, and the transitions and cones exactly as the checker
        (:mod:`proofs.certificates.checkers.exact_sampled`) derives them from those rays.

    Raises
    ------
    ValueError
        When ``sectors`` is not a multiple of 4 (at least 4).
    """
    from ..checkers.exact_sampled import enclosed_maps, h_rows, parse_rays, required_transitions, sector_cones

    half = half_rays(sectors)
    doc = {"sectors": sectors, "rays": [[_fr_q(a), _fr_q(b)] for a, b in half]}
    n, rays = parse_rays(doc)
    As, _, _, Cs = enclosed_maps(scenario, cell, masses)
    Hs = h_rows(As, Cs)
    trans = tuple(sorted(required_transitions(n, rays, As, Hs)))
    cones = tuple(np.array([[float(x) for x in row] for row in c[0]]) for c in sector_cones(n, rays, Hs))
    return SectorLayout(n, tuple(half), trans, cones)


def _fr_q(q: Fraction) -> str:
    return f"{q.numerator}/{q.denominator}"


_BASIS = (np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[0.0, 1.0], [1.0, 0.0]]), np.array([[0.0, 0.0], [0.0, 1.0]]))
"""The basis of the symmetric 2x2 matrices: ``P = p0 E0 + p1 E1 + p2 E2``."""


def _soc_rows(M: np.ndarray) -> tuple[float, float, float]:
    """The second-order-cone rows of a symmetric 2x2 matrix: ``M >= 0`` iff ``t >= |(x1, x2)|`` with
    ``t = m11 + m22``, ``x = (m11 - m22, 2 m12)`` (its eigenvalues are ``(t +- |x|) / 2``)."""
    S = 0.5 * (M + M.T)
    return S[0, 0] + S[1, 1], S[0, 0] - S[1, 1], 2.0 * S[0, 1]


class _SectorLMI:
    """The sector conditions, compiled once with the rate ``sigma`` as a parameter (DPP).

    Every condition is a symmetric 2x2 matrix affine in the unknowns (the entries of each ``P_i`` and
    the multipliers), ``M = M0 + sum_k z_k M_k``; ``M >= margin I`` is written as the second-order cone
    of :func:`_soc_rows` (equivalent for 2x2 matrices), and all the conditions as ONE cone constraint
    on a stacked affine expression: the problem compiles in a few matrix products, whatever the
    number of points and transitions (one 2x2 PSD constraint per condition compiled ~20 times slower).
    """

    def __init__(self, problem: SampledProblem, layout: SectorLayout,
                 points: tuple[tuple[SampledProblem, tuple[np.ndarray, ...]], ...] = (),
                 margin: float = MARGIN, cap: float = 1e6, mixed: bool = False) -> None:
        import cvxpy as cp

        n, half, tn = layout.sectors, layout.sectors // 2, problem.tn
        trans = list(layout.transitions)
        nz = 3 * n + n + 2 * len(trans)  # P entries, positivity multipliers, decrease multipliers
        tp0, td0 = 3 * n, 4 * n
        rows0: list[np.ndarray] = []  # per condition: 3 x nz coefficients (t, x1, x2) in the unknowns
        rows1: list[np.ndarray] = []  # the coefficients of sigma (the rate term)
        consts: list[tuple[float, float, float]] = []
        zero = np.zeros((3, nz))

        def add(terms: list[tuple[int, np.ndarray]], const: np.ndarray, sigma_terms: list[tuple[int, np.ndarray]] = ()
                ) -> None:
            r0, r1 = zero.copy(), zero.copy()
            for k, M in terms:
                r0[:, k] += _soc_rows(M)
            for k, M in sigma_terms:
                r1[:, k] += _soc_rows(M)
            rows0.append(r0)
            rows1.append(r1)
            consts.append(_soc_rows(const))

        eye = np.eye(2)
        for i in range(n):
            for cones in (layout.cones, *(c for _, c in points)):
                # P_i - tp_i C_i >= I
                add([(3 * i + k, E) for k, E in enumerate(_BASIS)] + [(tp0 + i, -cones[i])], -eye)
            add([(3 * i + k, -E) for k, E in enumerate(_BASIS)], cap * eye)  # P_i <= cap I
        # the maps of the layout (one environment, or a cell's center), then those of the extra points
        # (environments of a cell, each with its own cones, the same function and multipliers):
        # (P_a - P_b)/tn - F^T P_b - P_b F - tn F^T P_b F - 2 sigma P_a - t1 C_a - t2 A^T C_b A >= margin I
        # ``mixed`` (inertias that change from one sample to the next): the next piece's cone of every point
        # with this sample's map of every point
        every = ((problem, layout.cones), *points)
        for pr, cones in every:
            for later in ([c for _, c in every] if mixed else [cones]):
                for m, (a, b) in enumerate(trans):
                    F, A = pr.F[a // half], pr.A[a // half]
                    terms = [(3 * a + k, E / tn) for k, E in enumerate(_BASIS)]
                    terms += [(3 * b + k, -(E / tn + F.T @ E + E @ F + tn * (F.T @ E @ F)))
                              for k, E in enumerate(_BASIS)]
                    terms += [(td0 + 2 * m, -cones[a]), (td0 + 2 * m + 1, -(A.T @ later[b] @ A))]
                    add(terms, -margin * eye, [(3 * a + k, -2.0 * E) for k, E in enumerate(_BASIS)])
        L0, L1, c0 = np.vstack(rows0), np.vstack(rows1), np.array(consts).reshape(-1)
        self.n, self.trans = n, trans
        self.sigma = cp.Parameter(nonneg=True)
        self.p = cp.Variable(3 * n)
        self.t = cp.Variable(n + 2 * len(trans), nonneg=True)
        z = cp.hstack([self.p, self.t])
        expr = L0 @ z + self.sigma * (L1 @ z) + c0  # (t, x1, x2) of each condition, interleaved
        count = len(consts)
        idx = np.arange(count) * 3
        soc = cp.SOC(expr[idx], cp.vstack([expr[idx + 1], expr[idx + 2]]), axis=0)
        self.prob = cp.Problem(cp.Minimize(0), [soc])

    def solve(self, sigma: float) -> tuple[bool, Any]:
        import cvxpy as cp

        self.sigma.value = sigma
        try:
            with warnings.catch_warnings():  # an inaccurate solve is a failed step: its status says so
                warnings.simplefilter("ignore", UserWarning)
                self.prob.solve(solver="CLARABEL")
        except cp.error.SolverError:
            return False, None
        if self.prob.status != "optimal":
            return False, None
        p, t, n = np.asarray(self.p.value), np.asarray(self.t.value), self.n
        Ps = [np.array([[p[3 * i], p[3 * i + 1]], [p[3 * i + 1], p[3 * i + 2]]]) for i in range(n)]
        return True, (Ps, [float(x) for x in t[:n]],
                      {ij: (float(t[n + 2 * m]), float(t[n + 2 * m + 1])) for m, ij in enumerate(self.trans)})


@dataclass
class SampledResult:
    """The outcome of :func:`search_sampled`.

    Attributes
    ----------
    status
        ``"certified"``, ``"infeasible"`` or ``"inconclusive"`` (the exact re-check failed).
    sigma
        The certified normalised rate (the physical rate divided by ``w_K``), or ``None``.
    P, t_pos, t_dec
        The solver's solution, or ``None``: the matrix of each piece (order ``p * N/2 + sector``),
        the multiplier of each positivity condition, and the two multipliers of the decrease
        condition of each listed transition (of the conditions divided by ``w_K T_s``).
    solves
        The number of SDP solves.
    seconds
        Wall time of the search [s].
    reason
        One sentence: what was found, or why not.
    """

    status: str
    sigma: float | None  # normalised rate sigma / w_K
    P: list[np.ndarray] | None  # piece order p * N/2 + sector
    t_pos: list[float] | None
    t_dec: dict[tuple[int, int], tuple[float, float]] | None
    solves: int
    seconds: float
    reason: str


def search_sampled(problem: SampledProblem, layout: SectorLayout, *, steps: int = 8, check: Any = None,
                   bisect: bool = True, points: tuple = (), margin: float = MARGIN,
                   start: float | None = None, cap: float = 1e6, mixed: bool = False) -> SampledResult:
    """The largest normalised rate ``sigma`` of the sector conditions: one solve at a tiny rate, then
    doubling from 1 1/s and ``steps`` bisections (relative precision ~ 2^-steps), the rate a
    parameter of the compiled problem.

    ``check(sigma, sol) -> bool`` (the exact re-check) is applied to the best feasible point, then
    to the lower ones if it fails; when a lower one passes, the rates between it and the lowest
    rejected one are bisected again (``steps`` solves, each re-checked), so that a solver point that
    fails the check just above the true rate does not leave the result at the first, tiny rate.
    With ``bisect=False`` only the smallest rate is tried. ``points``: the maps of more environments
    (a cell of a box, :mod:`proofs.sampled_box`), each ``(problem, cones)``, on which the same function
    must decrease too; ``margin``: of every decrease condition (normalised), room for an enclosure's
    radius. ``start`` [1/s]: a rate the search tries first (a cell's parent's): feasible, the doubling
    starts there; infeasible, the rate is halved from there until feasible (each then bisected).
    """
    began = time.perf_counter()
    lmi = _SectorLMI(problem, layout, points, margin, cap, mixed)
    cap = 0.5 / problem.tn * (1 - 1e-9)  # rho^2 = 1 - 2 sigma T_s > 0
    floor = 1e-6 / problem.w
    solves = 0
    ok, sol, hi = False, None, None
    if start is not None and bisect and floor < start / problem.w < cap:
        top = start / problem.w  # halve from the hint down to the first feasible rate
        while top > floor:
            ok, sol = lmi.solve(top)
            solves += 1
            if ok:
                break
            hi, top = top, 0.5 * top
        lo = top
    if not ok:
        lo, hi = floor, None
        ok, sol = lmi.solve(lo)
        solves += 1
    feasible = [(lo, sol)] if ok else []
    if ok and bisect:
        if hi is None:  # no bracket yet: double from the feasible rate (from 1 1/s above the floor)
            hi = min(2 * lo, cap) if lo > floor else min(1.0 / problem.w, cap)
            while True:
                ok2, sol2 = lmi.solve(hi)
                solves += 1
                if not ok2:
                    break
                feasible.append((hi, sol2))
                lo = hi
                if hi >= cap:
                    hi = None  # feasible up to rho^2 -> 0: nothing to bisect
                    break
                hi = min(2 * hi, cap)
        if hi is not None:
            for _ in range(steps):
                mid = math.sqrt(lo * hi) if hi / lo > 4 else 0.5 * (lo + hi)
                ok2, sol2 = lmi.solve(mid)
                solves += 1
                if ok2:
                    lo = mid
                    feasible.append((mid, sol2))
                else:
                    hi = mid
    if not feasible:
        return SampledResult("infeasible", None, None, None, None, solves, time.perf_counter() - began,
                             "infeasible: no discrete-time piecewise-quadratic function of this form "
                             f"({layout.sectors} pieces by the previous mode and the sector of the measured plane) "
                             "decreases over every transition the sampled law (39) allows")
    rejected = None  # the lowest rate whose solver point failed the exact re-check, above the accepted one
    for sigma, sol in sorted(feasible, key=lambda f: -f[0])[:4]:
        if check is None or check(sigma, sol):
            break
        rejected = sigma
    else:
        return SampledResult("inconclusive", None, None, None, None, solves, time.perf_counter() - began,
                             "inconclusive: the solver's function failed the exact re-check")
    if rejected is not None and bisect:
        # a solver point the exact check rejects (a rate just above the true one, reported optimal) is
        # no bound: bisect again between the accepted rate and it, each step solved and re-checked, so
        # that a near-miss at the top does not leave the certificate at the search's floor
        lo, hi = sigma, rejected
        for _ in range(steps):
            mid = math.sqrt(lo * hi) if hi / lo > 4 else 0.5 * (lo + hi)
            ok2, sol2 = lmi.solve(mid)
            solves += 1
            if ok2 and check(mid, sol2):
                lo, sigma, sol = mid, mid, sol2
            else:
                hi = mid
    return SampledResult("certified", sigma, *sol, solves, time.perf_counter() - began, "certified")


def _lmi(problem: SampledProblem, sigma: float, eps: float = 0.0, points: tuple[SampledProblem, ...] = (),
         margin: float = MARGIN) -> tuple[bool, Any]:
    """Feasibility of the conditions at the normalised rate ``sigma``; ``eps > 0`` enlarges every cone
    ``{sg w^T G w >= 0}`` to ``{sg w^T G w + eps |w|^2 >= 0}`` (the noise bound) and then minimises
    the condition bound ``kappa`` (``P <= kappa I``), on which the ultimate bound grows. ``points``: the
    maps of more loops (the corners of the inertias' intervals) on which the same function and
    multipliers must hold; ``margin``: of every decrease condition (normalised)."""
    import cvxpy as cp

    tn = problem.tn
    P = {i: cp.Variable((2, 2), symmetric=True) for i in PIECES}
    tp = {i: cp.Variable(nonneg=True) for i in PIECES}
    td = {ij: (cp.Variable(nonneg=True), cp.Variable(nonneg=True)) for ij in transitions()}
    cons = []
    eye = np.eye(2)
    kappa = cp.Variable()
    for i in PIECES:
        cons.append(P[i] << (kappa if eps > 0 else 1e6) * eye)
    for pb in (problem, *points):
        for i in PIECES:
            p, s = i
            cons.append(P[i] - tp[i] * (SIGNS[s] * pb.G[p] + eps * eye) >> eye)
        for later in (problem, *points) if points else (pb,):  # the next sample's inertias: any corner's
            for (i, j) in transitions():
                p, s = i
                s2 = j[1]
                F, A = pb.F[p], pb.A[p]
                # (rho^2 P_i - A^T P_j A) / tn with A = I + tn F, rho^2 = 1 - 2 sigma tn
                D = ((P[i] - P[j]) / tn - F.T @ P[j] - P[j] @ F - tn * (F.T @ P[j] @ F) - 2 * sigma * P[i]
                     - td[(i, j)][0] * (SIGNS[s] * pb.G[p] + eps * eye)
                     - td[(i, j)][1] * (A.T @ (SIGNS[s2] * later.G[s] + eps * eye) @ A))
                cons.append(0.5 * (D + D.T) >> margin * eye)
    prob = cp.Problem(cp.Minimize(kappa if eps > 0 else 0), cons + ([kappa <= 1e6] if eps > 0 else []))
    try:
        prob.solve(solver="CLARABEL")
    except cp.error.SolverError:
        return False, None
    if prob.status not in ("optimal", "optimal_inaccurate") or prob.status == "optimal_inaccurate":
        return False, None
    sol = ({i: np.array(P[i].value) for i in PIECES}, {i: float(tp[i].value) for i in PIECES},
           {ij: (float(a.value), float(b.value)) for ij, (a, b) in td.items()})
    return True, sol


def four_piece_rate(problem: SampledProblem, *, steps: int = 14, points: tuple[SampledProblem, ...] = (),
                    margin: float = MARGIN) -> float | None:
    """The normalised rate of the 4-piece form (pieces (previous, current mode), :func:`_lmi`), by
    bisection, not re-checked: the starting point of the noise bound, and the earlier form's figure
    (``points``, ``margin``: as :func:`_lmi`)."""
    hi = max(1e-12, 1.05 * max(r for r in problem.mode_rates) / problem.w)
    if not math.isfinite(hi):
        hi = 1.0
    lo = hi * 1e-6
    if not _lmi(problem, lo, 0.0, points, margin)[0]:
        return None
    if _lmi(problem, hi, 0.0, points, margin)[0]:
        return hi
    for _ in range(steps):
        mid = math.sqrt(lo * hi) if hi / lo > 4 else 0.5 * (lo + hi)
        if _lmi(problem, mid, 0.0, points, margin)[0]:
            lo = mid
        else:
            hi = mid
    return lo


def simulated_rate(scenario: Scenario, *, periods: float = 40.0,
                   max_samples: int = 400_000) -> tuple[float | None, str]:
    """The decay rate [1/s] of the exact simulation (:func:`hybrid.simulate_sampled`) of ``scenario``
    (its own initial state), from a least-squares fit of ``ln`` of the energy-like norm
    ``M v^2 + K (y - y*)^2`` over the run (past the first contact period, down to 1e-24 of its start), halved.

    Returns ``(rate, source)``; ``rate`` is ``None`` (and ``source`` says why) when the run would
    need more than ``max_samples`` samples to cover ``periods`` contact periods, or leaves contact.
    """
    import dataclasses

    rate = scenario.sampling.rate
    law = scenario.mass_law
    m_max = law.m_max if law is not None else scenario.impedance.mass
    K = scenario.impedance.stiffness + scenario.environment.stiffness
    period = 2 * math.pi * math.sqrt(m_max / K)
    B = scenario.impedance.damping + scenario.environment.damping
    duration = max(periods * period, 3.0 * (2 * m_max / B) if B > 0 else 0.0)
    if duration * rate > max_samples:
        duration = max_samples / rate
        if duration < 10 * period:
            return None, (f"not computed: the simulation would need more than {max_samples} samples to cover 10 "
                          f"contact periods at {rate:g} Hz")
    sc = dataclasses.replace(scenario, duration=duration, noise=None)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = simulate_sampled(sc)
    if not np.all(traj.in_contact):
        return None, "not computed: the simulated run leaves contact (the certificate covers the contact dynamics)"
    ystar = (scenario.impedance.feedforward - scenario.impedance.stiffness * scenario.environment.surface) / K
    y = traj.positions - scenario.environment.surface - ystar
    E = traj.masses * traj.velocities ** 2 + K * y ** 2
    t = traj.sample_times
    with np.errstate(divide="ignore"):
        logE = np.log(E)
    # past the first contact period, and above double precision's floor (1e-24 of the start)
    keep = (t >= period) & np.isfinite(logE) & (logE >= logE[0] - 55.0)
    idx = np.nonzero(keep)[0]
    if len(idx) < 10 or t[idx[-1]] - t[idx[0]] < 2.0 * period:
        return None, "not computed: the simulated energy falls to double precision's floor within two periods"
    sel = slice(idx[0], idx[-1] + 1)
    if not np.all(keep[sel]):
        sel = slice(idx[0], idx[0] + int(np.argmin(keep[idx[0]:])))
    tt, ll = t[sel], logE[sel]
    slope = float(np.polyfit(tt, ll, 1)[0])
    return -0.5 * slope, f"simulation (simulate_sampled, {duration:.4g} s, log-linear fit of the energy-like norm)"


def mode_stability_text(scenario: Scenario) -> str:
    """The modes' spectral radii (information)."""
    return ", ".join(f"M_d = {m.mass:g} kg: {m.status.value} (spectral radius {m.spectral_radius:.9g} per sample)"
                     for m in sampled_stability(scenario))


def to_fraction(x: float) -> Fraction:
    """The exact rational value of the float ``x``."""
    return Fraction(float(x))


# -- the document and the issuer ----------------------------------------------------------------
def _fr(x: float) -> str:
    q = Fraction(float(x))
    return f"{q.numerator}/{q.denominator}"


def sector_body(problem: SampledProblem, layout: SectorLayout, sigma_n: float, sol: Any) -> dict[str, Any]:
    """The certificate's own fields (rationals of the solver's floats)."""
    from ..checkers.exact_sampled import PIECE_NAMES, sector_mode

    P, tp, td = sol
    n, half = layout.sectors, layout.sectors // 2
    pieces = []
    for i, Pi in enumerate(P):
        off = 0.5 * (Pi[0, 1] + Pi[1, 0])
        pieces.append({"previous": PIECE_NAMES[i // half], "sector": i % half,
                       "current": PIECE_NAMES[sector_mode(n, i % half)],
                       "P": [[_fr(Pi[0, 0]), _fr(off)], [_fr(off), _fr(Pi[1, 1])]], "t": _fr(max(tp[i], 0.0))})
    # the LMI is the decrease condition divided by w_K T_s: so are its multipliers
    trans = [{"from": a, "to": b, "t": [_fr(max(td[(a, b)][0], 0.0) * problem.tn),
                                        _fr(max(td[(a, b)][1], 0.0) * problem.tn)]}
             for (a, b) in layout.transitions]
    sigma = Fraction(float(sigma_n * problem.w))
    return {"sectors": n, "rays": [[_fr_q(a), _fr_q(b)] for a, b in layout.rays], "pieces": pieces,
            "transitions": trans, "rate_lower_bound": f"{sigma.numerator}/{sigma.denominator}",
            "P_float": [Pi.tolist() for Pi in P]}


def _body(problem: SampledProblem, sigma_n: float, sol: Any) -> dict[str, Any]:
    """The noise bound's fields, 4-piece form (rationals of the solver's floats)."""
    from ..checkers.exact_sampled import PIECE_NAMES

    P, tp, td = sol
    pieces = []
    for i in PIECES:
        Pi = P[i]
        off = 0.5 * (Pi[0, 1] + Pi[1, 0])
        pieces.append({"previous": PIECE_NAMES[i[0]], "current": PIECE_NAMES[i[1]],
                       "P": [[_fr(Pi[0, 0]), _fr(off)], [_fr(off), _fr(Pi[1, 1])]], "t": _fr(max(tp[i], 0.0))})
    trans = []
    for (i, j) in transitions():
        a, b = PIECES.index(i), PIECES.index(j)
        t1, t2 = td[(i, j)]
        # the LMI is the decrease condition divided by w_K T_s: so are its multipliers
        trans.append({"from": a, "to": b, "t": [_fr(max(t1, 0.0) * problem.tn), _fr(max(t2, 0.0) * problem.tn)]})
    trans.sort(key=lambda t: (t["from"], t["to"]))
    sigma = Fraction(float(sigma_n * problem.w))
    return {"pieces": pieces, "transitions": trans, "rate_lower_bound": f"{sigma.numerator}/{sigma.denominator}",
            "P_float": {f"{PIECE_NAMES[i[0]]}->{PIECE_NAMES[i[1]]}": P[i].tolist() for i in PIECES}}


def _head(scenario: Scenario, problem: SampledProblem, base: dict[str, Any]) -> dict[str, Any]:
    from ..checkers.exact_sampled import COORDINATES, SAMPLED_INFORMATIONAL
    from ..checkers.scope import SAMPLED_PIECEWISE_QUADRATIC

    smp = scenario.sampling
    m_max, m_min = problem.masses
    return {**base, "kind": SAMPLED_PIECEWISE_QUADRATIC, "coordinates": COORDINATES, "sample_rate": smp.rate,
            "robot_mass": smp.robot_mass, "m_max": m_max, "m_min": m_min, "w_K": problem.w,
            "informational": list(SAMPLED_INFORMATIONAL), "noise_bound": None,
            "mode_stability": mode_stability_text(scenario), "mass_intervals": None}


def _full(problem: SampledProblem, layout: SectorLayout, head: dict[str, Any], sigma_n: float,
          sol: Any) -> dict[str, Any]:
    from ..checkers.checking import float_toward_zero

    body = sector_body(problem, layout, sigma_n, sol)
    sigma = Fraction(body["rate_lower_bound"])
    return {**head, "status": "certified", "reason": "certified", **body, "rate": float_toward_zero(sigma)}


def _checker(scenario: Scenario, box: Any, scope: Any, problem: SampledProblem, layout: SectorLayout,
             head: dict[str, Any]) -> Any:
    """``check(sigma_n, sol)``: does the candidate document pass the exact checker?"""
    from ..checkers.checking import Collector
    from ..checkers.exact_sampled import check_sampled

    def check(sigma_n: float, sol: Any) -> bool:
        out = Collector()
        try:
            check_sampled(_full(problem, layout, head, sigma_n, sol) | _INFO_PLACEHOLDER, scenario, box, scope, out,
                          sector_only=True)
        except Exception:  # noqa: BLE001 - a rejected candidate is simply not feasible
            return False
        return not out.failures

    return check


def _base(scenario: Scenario) -> tuple[Any, Any, dict[str, Any]]:
    from ..checkers.checking import FORMAT
    from ..checkers.scope import certificate_scope, point_box

    box = point_box(scenario)
    scope = certificate_scope(scenario, box)
    base = {"format": FORMAT, "force_bound": None, "force_bound_proof": None, "scenario": scenario.to_dict(),
            "environment_box": box.to_dict(), "solver": "CLARABEL",
            "covers": scope.to_dict(), "covers_contact_loss": scope.covers_contact_loss, "scope": scope.reason}
    return box, scope, base


def is_certifiable(scenario: Scenario, sectors: int = SECTORS) -> bool:
    """Whether the sampled loop of ``scenario`` (in scope for this certificate) gets a certificate at
    some rate ``sigma > 0``: one LMI solve at a small rate and the exact re-check of its document."""
    box, scope, base = _base(scenario)
    problem = build_sampled_problem(scenario)
    layout = build_layout(scenario, sectors)
    check = _checker(scenario, box, scope, problem, layout, _head(scenario, problem, base))
    return search_sampled(problem, layout, check=check, bisect=False).status == "certified"


def issue_sampled(scenario: Scenario, box: Any, scope: Any, base: dict[str, Any], *, sectors: int,
                  masses: Any = None, initial: Any = None) -> Any:
    """The sampled-data loop, law (39) alone or no switching: a discrete-time PWQ function by LMI.

    ``sectors``: the number of sectors of the measured plane (a multiple of 4; pieces: previous mode x
    double-cone sector, ``sectors`` in all). Parameters beyond what the maps can be computed for
    (e.g. 1e300, a singular measured plane on the enclosure) give "inconclusive" (cannot decide).
    ``masses`` (:data:`proofs.certificates.checkers.exact_sampled.MassIntervals`): one function for every
    plant inertia and gain of the intervals, each free to change from sample to sample (the arm's
    contact axis, :mod:`proofs.certificates.issuers.arm`): searched on the maps at the intervals'
    corners with the margins and caps of :data:`MASS_LADDER`, checked on the enclosure of every map.
    ``initial`` (:class:`~proofs.certificates.checkers.force_bound.InitialSet`): the runs of the certified
    force bound (:mod:`proofs.certificates.checkers.sampled_force`); default the scenario's own initial
    state when it is in contact.
    """
    from ..checkers.checking import Rejected
    from ..checkers.exact_sampled import COORDINATES, SAMPLED_INFORMATIONAL, SAMPLED_KEYS, TransitionBudget
    from ..checkers.scope import SAMPLED_PIECEWISE_QUADRATIC
    from .outcome import Certificate

    try:
        with np.errstate(all="ignore"):
            return _issue_sampled(scenario, box, scope, base, sectors=sectors, masses=masses, initial=initial)
    except TransitionBudget as err:  # a layout the checker would refuse is never issued
        reason = f"inconclusive: the sector layout is not issued: {err}"
    except (Rejected, np.linalg.LinAlgError, ArithmeticError, ValueError) as err:
        reason = (f"inconclusive: the one-sample maps of this sampled loop cannot be computed or enclosed reliably "
                  f"({type(err).__name__}: {err}); parameters this extreme are out of the certificate's reach")
    doc = {key: None for key in SAMPLED_KEYS} | base | {
        "kind": SAMPLED_PIECEWISE_QUADRATIC, "status": "inconclusive", "reason": reason,
        "coordinates": COORDINATES, "informational": list(SAMPLED_INFORMATIONAL), "sectors": sectors}
    return Certificate("inconclusive", SAMPLED_PIECEWISE_QUADRATIC, "cannot decide: " + reason, doc)


def mass_problems(scenario: Scenario, masses: Any, layout: SectorLayout) -> tuple[SampledProblem, tuple]:
    """The maps the LMI searches on for :data:`~proofs.certificates.checkers.exact_sampled.MassIntervals`
    (plant inertia ``m_r`` and gain ``g``; the controller's inertia ``g m_r``): the problem at the
    intervals' midpoints and, as ``points`` of :func:`search_sampled`, the problems and cones at their four
    corners (floats; the exact check covers everything between)."""
    (r_lo, r_hi), (g_lo, g_hi) = ((float(a), float(b)) for a, b in masses)

    def at(plant: float) -> Scenario:
        return dataclasses.replace(scenario, sampling=dataclasses.replace(scenario.sampling, robot_mass=plant))

    w = scale_of(scenario)
    r_c, g_c = 0.5 * (r_lo + r_hi), 0.5 * (g_lo + g_hi)
    centre = build_sampled_problem(at(r_c), w, g_c * r_c)
    corners = tuple(dict.fromkeys((r, g) for r in (r_lo, r_hi) for g in (g_lo, g_hi)))
    points = tuple((build_sampled_problem(at(r), w, g * r), piece_cones(at(r), w, centre, layout, g * r))
                   for r, g in corners)
    return centre, points


def piece_cones(scenario: Scenario, w: float, problem: Any, layout: Any,
           model_mass: float | None = None) -> tuple[np.ndarray, ...]:
    """The pieces' cones ``H_p^T E H_p`` of one environment's maps (floats, scaled by ``w``; ``model_mass``
    the controller's inertia when it is not the plant's, :func:`hybrid.sampled.contact_step`)."""
    from ..checkers.exact_sampled import sector_matrix

    half = layout.sectors // 2
    rays = list(layout.rays) + [(-a, -b) for a, b in layout.rays]
    out = []
    Si = np.diag([1.0 / w, 1.0])
    for p, m in enumerate(problem.masses):
        A, c = contact_step(scenario, m, scenario.sampling.rate, model_mass)
        a_s = np.diag([w, 1.0]) @ A @ Si
        c_s = (c @ Si) / w
        H = np.array([a_s[1], c_s])
        for sec in range(half):
            E = np.array([[float(x) for x in row] for row in sector_matrix(rays[sec], rays[sec + 1])])
            out.append(H.T @ E @ H)
        del p
    return tuple(out)


MASS_LADDER = ((0.1, 30.0), (0.3, 30.0), (0.3, 10.0), (1.0, 10.0))
"""The ``(margin, cap)`` pairs the LMI tries in turn when the inertias are intervals, until the exact check
passes: the decrease margin (normalised) on the corners' maps, room for the enclosure of the maps between
them, and the bound ``P <= cap I`` of the pieces (``P >= I``): the margin is absolute, and a function whose
``P`` reaches 1e6 leaves it no room relative to the second-order rest of the enclosure, which grows with
``P``. A larger margin and a smaller cap cost rate; wider intervals need them (the certified rates of the
Panda's and the UR5's axes: ``benchmarks/bench_arm_certify.py``)."""


def mass_intervals_document(masses: Any) -> dict[str, list[str]] | None:
    """``mass_intervals`` as the document states it (exact ``"p/q"`` strings), or ``None``."""
    if masses is None:
        return None
    (r_lo, r_hi), (m_lo, m_hi) = masses
    return {"robot_mass": [_fr_q(Fraction(r_lo)), _fr_q(Fraction(r_hi))],
            "gain": [_fr_q(Fraction(m_lo)), _fr_q(Fraction(m_hi))]}


def _issue_sampled(scenario: Scenario, box: Any, scope: Any, base: dict[str, Any], *, sectors: int,
                   masses: Any = None, initial: Any = None) -> Any:
    from ..checkers.checking import Collector
    from ..checkers.exact_sampled import check_sampled
    from ..checkers.scope import SAMPLED_PIECEWISE_QUADRATIC
    from .outcome import Certificate, force_clause

    smp = scenario.sampling
    problem = build_sampled_problem(scenario)
    m_max, m_min = problem.masses
    head = _head(scenario, problem, base) | {"mass_intervals": mass_intervals_document(masses)}
    modes = head["mode_stability"]
    layout = build_layout(scenario, sectors, masses=masses)
    if masses is None:
        check = _checker(scenario, box, scope, problem, layout, head)
        result = search_sampled(problem, layout, check=check)
        points, noise_margin = (), MARGIN
    else:
        problem, points = mass_problems(scenario, masses, layout)
        check = _checker(scenario, box, scope, problem, layout, head)
        for noise_margin, cap in MASS_LADDER:
            result = search_sampled(problem, layout, check=check, points=points, margin=noise_margin, cap=cap,
                                    mixed=True)
            if result.status != "inconclusive":
                break
    exact, source = simulated_rate(scenario)
    laws = (f"law (39) with m_min = {m_min:g}, m_max = {m_max:g} kg" if scenario.mass_law
            else f"constant mass {m_min:g} kg")
    loop = f"sampled-data loop at {smp.rate:g} Hz, robot mass {smp.robot_mass:g} kg"
    info = {"exact_rate": exact, "exact_rate_source": source, "solver_status": result.status,
            "solves": result.solves, "seconds": result.seconds}
    noise_text = ""
    if result.status != "certified":
        reason = result.reason.removeprefix(result.status + ": ") + f" (modes in contact: {modes})"
        doc = {**head, "status": result.status, "reason": reason, "sectors": sectors, "rays": None, "pieces": None,
               "transitions": None,
               "rate": None, "rate_lower_bound": None, "rate_ratio": None, "exact_check": None, **info}
        exact_text = "" if exact is None else f"; the simulated loop decays at {exact:.4g} 1/s ({source})"
        summary = (f"{result.status}: {reason}; {laws}, {loop}{exact_text}; "
                   "a failed search proves no instability")
        return Certificate(result.status, SAMPLED_PIECEWISE_QUADRATIC, summary, doc)
    doc = _full(problem, layout, head, result.sigma, (result.P, result.t_pos, result.t_dec))
    if scenario.noise is not None:
        nb = None
        for margin in ((MARGIN,) if masses is None else dict.fromkeys((noise_margin, 1e-2, 1e-3))):
            nb = noise_bound_document(problem, scenario, masses, tuple(pb for pb, _ in points), margin)
            if nb is not None:
                break
        doc["noise_bound"] = nb
        if nb is None:
            noise_text = ("; accelerometer noise (49) given: its ultimate bound could NOT be certified (no function "
                          "of this form decreases on the cones enlarged for the noise's 3-sigma bound)")
        else:
            noise_text = (f"; accelerometer noise (49), sigma = {nb['noise_rms']:.4g} m/s^2, bounded by 3 sigma: "
                          f"ultimate bound |y - y*| <= {nb['position_bound']:.4g} m, |v| <= "
                          f"{nb['velocity_bound']:.4g} m/s, |a| <= {nb['acceleration_bound']:.4g} m/s^2 (exactly "
                          "re-checked; a statement about noise bounded by 3 sigma, not about the Gaussian's tails); "
                          + reach_text(nb))
    rate = doc["rate"]
    if scenario.noise is not None:
        # the sector function's rate holds for noise-free decisions only: kept as information, labelled
        doc["rate_without_noise"] = rate
        doc["rate_lower_bound_without_noise"] = doc["rate_lower_bound"]
        doc["rate"] = doc["rate_lower_bound"] = None
        if doc["noise_bound"] is None:
            reason = (f"infeasible: the noise-free loop would be certified at sigma = {rate:.6g} 1/s, but the noisy "
                      "loop (accelerometer noise (49) in the mode decision) is not: no ultimate bound of this form "
                      "was found on the cones enlarged for the noise's 3-sigma bound")
            doc.update(info, status="infeasible", reason=reason, rate_ratio=None, exact_check=None,
                       pieces=None, transitions=None, rays=None, rate_without_noise=None,
                       rate_lower_bound_without_noise=None, P_float=None)
            return Certificate("infeasible", SAMPLED_PIECEWISE_QUADRATIC,
                               f"{reason}; {laws}, {loop}; a failed search proves no instability", doc)
    doc.update(info, rate_ratio=(rate / exact) if exact and scenario.noise is None else None, exact_check=None)
    out = Collector()
    check_sampled(doc, scenario, box, scope, out)
    doc["exact_check"] = {"ok": not out.failures, "conditions": len(out.conditions), "failures": out.failures}
    status = "certified" if not out.failures else "inconclusive"
    doc["status"] = status
    force_text = ""
    if status == "certified":  # the bound over the level set of the function just checked (verify rebuilds it)
        from ..checkers.force_bound import InitialSet, force_bound_fields

        doc.update(force_bound_fields(doc, scenario, box, initial or InitialSet.of_scenario(scenario)))
        force_text = force_clause(doc)
    exact_text = ("" if exact is None else f", the simulated decay is {exact:.6g} 1/s ({source})")
    if exact is not None and exact > 0 and scenario.noise is None and doc["rate"] is not None:
        ratio = doc["rate"] / exact
        exact_text += (f"; certified/simulated = {ratio:.3g}"
                       + (" (a weak certificate: far below the decay simulated)" if ratio < 0.5 else ""))
    left_out = "; not covered: " + "; ".join(scope.not_covered)
    if status == "certified":
        if scenario.noise is None:
            rate_text = f"V_k <= V_1 exp(-2 sigma (t_k - t_1)) with sigma = {rate:.6g} 1/s{exact_text}"
        else:
            outside = float(Fraction(doc["noise_bound"]["rate_lower_bound"]))
            rate_text = (f"with the noise, only the ultimate bound below (V decays at {outside:.6g} 1/s outside its "
                         "ball); no exponential rate of the noisy loop is claimed (rate: null); without the noise "
                         f"V would decay at sigma = {rate:.6g} 1/s (rate_without_noise, information)")
        summary = (f"certified and exactly verified ({len(out.conditions)} conditions in rational arithmetic on "
                   f"rigorous enclosures of the one-sample maps): {laws}, {loop}, K_e = "
                   f"{scenario.environment.stiffness:g} N/m, B_e = {scenario.environment.damping:g} N s/m: "
                   f"{rate_text}; discrete-time "
                   f"piecewise-quadratic function, {layout.sectors} pieces (previous mode x double-cone sector of the "
                   f"measured plane (v_k, a_k / w_K)){noise_text}{force_text}{left_out}")
    else:
        doc["reason"] = "inconclusive: the document failed the exact re-check: " + "; ".join(out.failures)
        summary = doc["reason"]
    return Certificate(status, SAMPLED_PIECEWISE_QUADRATIC, summary, doc)


def reach_text(nb: dict[str, Any]) -> str:
    """The clause on how far the noise bound ``nb`` reaches, with the ratio of the bound to the static
    penetration (:func:`proofs.certificates.checkers.exact_sampled.contact_reach`)."""
    ratio = (f"the bound is {nb['bound_to_penetration']:.3g} times the static penetration y* - x_e = "
             f"{nb['static_penetration']:.4g} m")
    if nb["leaves_contact"]:
        return (f"vacuous: the bound leaves the contact region ({ratio}; nearly every state inside it is out of "
                "contact, where the statement does not apply)")
    return f"the bound stays inside the contact region ({ratio})"


_INFO_PLACEHOLDER = {"exact_rate": None, "exact_rate_source": "", "solver_status": "", "solves": 0, "seconds": 0.0,
                     "rate_ratio": None, "exact_check": None}


# -- a low certified sample rate (not the lowest: certification is not monotone) ---------------------

def find_min_sample_rate(scenario: Scenario | str | os.PathLike[str], *, sectors: int = SECTORS) -> SampleRateSearch:
    """Search [1 Hz, 1e7 Hz] downward for a low sample rate at which the sampled loop of ``scenario``
    (law (39) alone or no switching, its robot mass, its environment) is certified.

    It finds a certified rate within 5 % of one the search found not certified, not the lowest
    certified rate: certification is not monotone in the rate (for a 20 kg robot on the paper's set
    it returns 107.6 Hz, while 99.98 Hz is certified and 118.4 Hz is not). Each rate tried is
    decided by one LMI solve and the exact re-check (:func:`is_certifiable`); the rates tried are
    chosen as :data:`ASSUMPTION` says, and :meth:`SampleRateSearch.statement` says what is proved.

    Parameters
    ----------
    scenario
        The scenario of the sampled loop (its own sample rate is not used), or a scenario file path
        or ``"example:NAME"`` (:func:`hybrid.scenario.as_scenario`: anything else is a TypeError).
    sectors
        The number of sectors of the certificates tried (as ``certify --sectors``).

    Raises
    ------
    ValueError
        When the scenario has no sampled loop (``simulation.sample_rate`` and ``robot_mass``).

    See Also
    --------
    hybrid.sampled_stability : The spectral verdict at one sample rate.
    proofs.certify : Certifies the loop at the scenario's own sample rate.

    Examples
    --------
    >>> from hybrid import load_scenario, scenario_from_dict
    >>> doc = load_scenario("example:paper_mass").to_dict()
    >>> doc["simulation"].update(sample_rate=1000.0, robot_mass=20.0, duration=0.05)
    >>> from proofs import find_min_sample_rate
    >>> search = find_min_sample_rate(scenario_from_dict(doc), sectors=8)
    >>> search.tried[-1][1], search.certified_rate == search.tried[-1][0]
    (True, True)
    >>> round(search.certified_rate)  # [Hz]
    134
    """
    import dataclasses

    from hybrid.model import Sampling

    scenario = as_scenario(scenario)
    if scenario.sampling is None:
        raise ValueError("simulation.sample_rate: --find-sample-rate needs a sampled loop (sample_rate and "
                         "robot_mass) in the scenario")
    def ok(rate: float) -> bool:
        sc = dataclasses.replace(scenario, sampling=Sampling(rate, scenario.sampling.robot_mass), noise=None)
        return is_certifiable(sc, sectors)

    return scan_rates(ok)


def scan_rates(certified: Any) -> SampleRateSearch:
    """The search of :data:`ASSUMPTION` over [1 Hz, 1e7 Hz] with ``certified(rate) -> bool`` deciding
    each rate tried (a point's certificate, :func:`find_min_sample_rate`, or a whole box's,
    :func:`proofs.certificates.issuers.sampled_box.find_min_box_sample_rate`): the record of the rates
    tried, the bracket and the lowest certified rate among them."""
    tried: list[tuple[float, bool]] = []

    def ok(rate: float) -> bool:
        res = bool(certified(rate))
        tried.append((rate, res))
        return res

    prev, rate = None, RATE_RANGE[0]
    while True:
        if ok(rate):
            break
        if rate >= RATE_RANGE[1]:
            return SampleRateSearch(None, (rate, None), tuple(tried), ASSUMPTION)
        prev, rate = rate, min(2 * rate, RATE_RANGE[1])
    if prev is None:
        return SampleRateSearch(rate, (None, rate), tuple(tried), ASSUMPTION)
    lo, hi = prev, rate
    while hi / lo > RATE_TOLERANCE:
        mid = math.sqrt(lo * hi)
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return SampleRateSearch(hi, (lo, hi), tuple(tried), ASSUMPTION)


# -- the noise of eq. (49) as a bounded disturbance ---------------------------------------------
NOISE_EPS = (0.3, 0.1, 0.03, 0.01, 0.003, 0.001)


def noise_bound_document(problem: SampledProblem, scenario: Scenario, masses: Any = None,
                         points: tuple[SampledProblem, ...] = (), margin: float = MARGIN) -> dict[str, Any] | None:
    """The ultimate bound of the state for accelerometer noise bounded by 3 sigma (eq. 49), or ``None``.

    The 4-piece form (pieces (previous, current mode), :func:`_lmi`): the sector pieces do not carry
    the noise (the noisy decision is not constant on a sector next to ``a = 0``). For each
    enlargement ``eps`` of :data:`NOISE_EPS` (normalised) the conditions are solved on the enlarged
    cones at a quarter of the 4-piece form's noise-free rate; the bounds are computed
    exactly by :func:`proofs.certificates.checkers.exact_sampled.noise_bounds` and re-checked; the smallest bound wins.
    """
    from ..checkers.checking import Collector, float_up
    from ..checkers.exact_sampled import (
        NOISE_SIGMAS,
        NOISE_STATEMENT,
        check_noise_bound,
        contact_reach,
        enclosed_maps,
        first_order_mass_maps,
        noise_bounds,
        parse_pieces,
    )

    As, Gs, h, Cs = enclosed_maps(scenario, masses=masses)
    first_order = None if masses is None else first_order_mass_maps(scenario, masses)
    best = None
    sigma_n = four_piece_rate(problem, points=points, margin=margin)
    if sigma_n is None:
        return None
    for eps in NOISE_EPS:
        ok, sol = _lmi(problem, 0.25 * sigma_n, eps, points, margin)
        if not ok:
            continue
        body = _body(problem, 0.25 * sigma_n, sol)
        body.pop("P_float")
        e, lam = Fraction(eps), Fraction(1, 2)
        P, _, _ = parse_pieces(body, "")
        bounds = noise_bounds(scenario, P, e, lam, As, Cs)
        stated = {k: float_up(v) for k, v in bounds.items()}
        nb = {"noise_rms": scenario.noise.rms, "sigmas": NOISE_SIGMAS, "eps": f"{e.numerator}/{e.denominator}",
              "lambda": "1/2", **body, **stated, "statement": NOISE_STATEMENT,
              **contact_reach(scenario, stated["position_bound"])}
        out = Collector()
        try:
            check_noise_bound(nb, scenario, As, Gs, h, Cs, out, first_order)
        except Exception:  # noqa: BLE001 - a candidate the checker rejects is no bound
            continue
        if not out.failures and (best is None or nb["state_bound"] < best["state_bound"]):
            best = nb
    return best

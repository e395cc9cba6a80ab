"""The exact checker of the sampled-data certificate (kind ``sampled-piecewise-quadratic``).

It rebuilds the one-sample maps of the loop in contact (:mod:`proofs.certificates.issuers.sampled`,
:func:`hybrid.sampled.contact_step`) from the document's own scenario, as rigorous enclosures:
the zero-order-hold step of eq. (15) is the exponential of the augmented matrix
``X = [[0, h, 0], [-K_e h/m_r, -B_e h/m_r, h/m_r], [0, 0, 0]]``, ``h = 1/sample_rate`` (exact
rationals of the scenario's floats). Its enclosure is a midpoint-radius interval matrix with
rational entries: scaling ``Y = X / 2^s`` (``||Y||_inf <= 1/2``), the Taylor polynomial of degree
:data:`TAYLOR_DEGREE` (or lower: the first degree whose tail bound is below :data:`TAIL_FLOOR`,
``2^-(GRID_BITS + 8)``, for a small ``||Y||``) with the remainder bound
``||Y||^(N+1)/(N+1)! / (1 - ||Y||/(N+2))`` added to every radius,
then ``s`` squarings in interval arithmetic; every center is rounded to the dyadic
grid ``2^-GRID_BITS`` and the rounding error added to the radius (outward), so the Fractions stay
small. The force of eqs. (12), (14) (``L``), the next measured acceleration ``c`` and the cone
forms ``G_p`` follow by interval products.

Over a cell of environments (the box kind, :mod:`proofs.certificates.checkers.exact_sampled_box`) the
maps are also enclosed to first order (:func:`first_order_maps`, :data:`Form`): the mean-value theorem
with the Jacobians of ``exp(X)`` in ``K_e`` and ``B_e`` enclosed over the whole cell
(:func:`expm_derivative_enclosure`, Van Loan's block exponential), carried through ``Phi``, ``Gam``,
``L``, ``c`` and the scaling by affine arithmetic in the two normalised offsets ``e``; the conditions
are then tested at the cell's vertices (:func:`vertex_positive_definite`).

The sectors (:func:`parse_rays`): the document's ``N/2`` rays of the measured plane's upper half
(the axes among them, each strictly inside its quadrant otherwise, turning counterclockwise, every
opening in (0, pi)) and their negatives; the modes follow from the quadrants (:func:`sector_mode`);
the pieces' cones ``H_p^T E H_p`` are enclosed; and every transition a map of the enclosure may
make must be listed (:func:`required_transitions`: interval cross products of the image rays
against the sector rays, conservative).

Each condition of the certificate is a 2x2 symmetric matrix ``M(A)`` that must be positive
definite for every ``A`` of the enclosure: its center ``M_c`` is computed exactly and
``M_c - r I`` is tested positive definite exactly (leading minors), with ``r`` a rational upper
bound of the Frobenius norm of the radius matrix (which bounds the spectral norm of the
perturbation: Weyl). The rate: ``rho^2 = 1 - 2 sigma T_s`` exactly, and ``V_k+1 <= rho^2 V_k``
gives ``V_k <= V_1 exp(-2 sigma (t_k - t_1))`` because ``-ln(1 - x) >= x`` on ``[0, 1)``: the
stated rate ``sigma`` is itself the rigorous bound (no logarithm is evaluated).

Standard library and numpy only (no scipy, sympy, cvxpy).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping
from fractions import Fraction
from typing import Any, NamedTuple

from hybrid.scenario import EnvironmentBox, Scenario

from .checking import (
    Collector,
    Rejected,
    check_common_fields,
    check_stated_rate,
    differences,
    float_up,
    frac,
    integer,
    json_equal,
    min_eigenvalue,
    safe_float,
    sqrt_bounds,
)

__all__ = ["MassIntervals", "parse_mass_intervals", "MASS_INTERVAL_KEYS", "first_order_mass_maps", "inverse_form",
           "expm_second_derivative_enclosure", "next_sample",
           "Form", "first_order_maps", "first_order_cones", "expm_derivative_enclosure", "vertex_positive_definite",
           "SAMPLED_KEYS", "SAMPLED_INFORMATIONAL", "check_sampled", "covers_sampled", "enclosed_maps", "contact_reach",
           "TAYLOR_DEGREE", "GRID_BITS", "PIECE_NAMES", "COORDINATES", "parse_rays", "sector_mode",
           "required_transitions", "sector_cones", "h_rows", "MAX_TRANSITIONS_PER_SECTOR", "TransitionBudget"]

TAYLOR_DEGREE = 26
GRID_BITS = 110
TAIL_FLOOR = Fraction(1, 1 << (GRID_BITS + 8))  # the Taylor series stops once its tail bound is below it
MAX_STEP_NORM = 2**40  # of the augmented step matrix: beyond, exp(X) is not enclosed (2^40 squarings' cost)
MAX_TRANSITIONS_PER_SECTOR = 4
"""The budget of :func:`required_transitions`: at most this many transitions per sector. Each sector's
image is an arc, and the arcs of a piecewise-linear direction map cover the circle about once, plus
the boundary overlaps: the issuer's layouts need at most 2.94 N (measured over robot mass 10-50 kg,
50 Hz-100 kHz, B_e 0-1e5, K_e 1e3-1e5, N = 8, 32, 128). Rays bunched around an eigen-direction of a
one-sample map make every bunched sector reach every other (N^2 / 8 at 128 sectors, each a full exact
decrease check): such a layout is refused, by the checker and by the issuer, before any condition."""
PIECE_NAMES = ("m_max", "m_min")
COORDINATES = ("w = x_(k-1) = (w_K (y_(k-1) - y*), v_(k-1)), w_K = sqrt((K_d + K_e)/m_min); pieces (previous mode "
               "p, double-cone sector of the measured plane u = (v_k, a_k / w_K) = H_p w, H_p = [e_v^T A_p; c_p]), "
               "index p * N/2 + sector; x_k = A_p w; the noise bound's pieces: (previous mode, current mode), "
               "v_k a_k = w^T G_p w")
SAMPLED_INFORMATIONAL = ("generator", "solver", "solver_status", "solves", "seconds", "exact_rate",
                         "exact_rate_source", "rate_ratio", "mode_stability", "sample_rate_search")
"""Fields of a sampled certificate that are not re-checked: how it was produced, and the exact rate
of the loop, which comes from the simulation (scipy's matrix exponential), for comparison only, and
the record of ``--find-sample-rate`` (its failing lower rate is not re-checked; ``certified_sample_rate``
must be the document's own, certified, sample rate)."""
SAMPLED_KEYS = {"generator", "covers_contact_loss", "scenario", "environment_box", "solver", "covers", "scope",
                "kind", "status", "reason", "coordinates", "sample_rate", "robot_mass", "m_max", "m_min", "w_K",
                "pieces", "transitions", "rate", "rate_lower_bound", "exact_rate", "exact_rate_source", "rate_ratio",
                "mode_stability", "solver_status", "solves", "seconds", "exact_check", "informational",
                "noise_bound", "P_float", "sectors", "rays", "mass_intervals"}

Interval = tuple[list[list[Fraction]], list[list[Fraction]]]  # (center, radius)
_ONE = 1 << GRID_BITS


def _round(c: Fraction) -> tuple[Fraction, Fraction]:
    """``c`` to the grid, and the error (>= 0)."""
    n = round(c * _ONE)
    r = Fraction(n, _ONE)
    return r, abs(c - r)


def _up(r: Fraction) -> Fraction:
    """``r >= 0`` rounded up to the grid."""
    return Fraction(-((-r.numerator * _ONE) // r.denominator), _ONE)


def tidy(m: Interval) -> Interval:
    """An interval matrix with its rationals shortened (rounded outward)."""
    C, R = m
    Cn = [[Fraction(0)] * len(C[0]) for _ in C]
    Rn = [[Fraction(0)] * len(C[0]) for _ in C]
    for i, row in enumerate(C):
        for j, c in enumerate(row):
            Cn[i][j], e = _round(c)
            Rn[i][j] = _up(R[i][j] + e)
    return Cn, Rn


def interval_matmul(a: Interval, b: Interval) -> Interval:
    """The product of two interval matrices: center ``Ac Bc``, radius ``|Ac| Br + Ar |Bc| + Ar Br``; the
    zero entries are skipped (the step matrices are sparse: a row of zeros, Van Loan's zero block)."""
    (Ac, Ar), (Bc, Br) = a, b
    n, k, m = len(Ac), len(Bc), len(Bc[0])
    zero = Fraction(0)
    C = [[zero] * m for _ in range(n)]
    R = [[zero] * m for _ in range(n)]
    for i in range(n):
        Ci, Ri = C[i], R[i]
        for t in range(k):
            ac, ar = Ac[i][t], Ar[i][t]
            if not (ac or ar):
                continue
            aa = abs(ac)
            Bct, Brt = Bc[t], Br[t]
            for j in range(m):
                bc, br = Bct[j], Brt[j]
                if bc:
                    Ci[j] += ac * bc
                    Ri[j] += ar * abs(bc)
                if br:
                    Ri[j] += (aa + ar) * br
    return C, R


def _add(a: Interval, b: Interval, sb: int = 1) -> Interval:
    return ([[x + sb * y for x, y in zip(r1, r2, strict=True)] for r1, r2 in zip(a[0], b[0], strict=True)],
            [[x + y for x, y in zip(r1, r2, strict=True)] for r1, r2 in zip(a[1], b[1], strict=True)])


def _scale(a: Interval, q: Fraction) -> Interval:
    return [[q * x for x in r] for r in a[0]], [[abs(q) * x for x in r] for r in a[1]]


def _exact(M: list[list[Fraction]]) -> Interval:
    return [list(r) for r in M], [[Fraction(0)] * len(M[0]) for _ in M]


def _transpose(a: Interval) -> Interval:
    return [list(r) for r in zip(*a[0], strict=True)], [list(r) for r in zip(*a[1], strict=True)]


def expm_enclosure(X: list[list[Fraction]], radius: list[list[Fraction]] | None = None) -> Interval:
    """A rigorous interval enclosure of ``exp(X)`` for every matrix within ``radius`` (entrywise) of
    the center ``X`` (module docstring; ``radius`` None: the point ``X``). The Taylor terms are
    interval products, so they enclose every matrix of the input; the remainder is bounded with the
    norm of ``|X| + radius``, which bounds every matrix of the input."""
    n = len(X)
    R = radius if radius is not None else [[Fraction(0)] * n for _ in range(n)]
    norm = max(sum(abs(x) + r for x, r in zip(row, rr, strict=True)) for row, rr in zip(X, R, strict=True))
    if norm > MAX_STEP_NORM:
        raise Rejected(f"the one-sample map: ||X||_inf = {float(norm):.3g} > {MAX_STEP_NORM:.3g} (sample time, "
                       "stiffness or damping over the robot mass too large to enclose exp(X) reliably)")
    s = 0
    while norm / (1 << s) > Fraction(1, 2):
        s += 1
    Ye = ([[x / (1 << s) for x in row] for row in X], [[r / (1 << s) for r in row] for row in R])
    ny = norm / (1 << s)
    eye = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    term = _exact(eye)
    total = _exact(eye)

    def tail(k: int) -> Fraction:  # the bound of the Taylor tail after degree k
        return ny ** (k + 1) / math.factorial(k + 1) / (1 - ny / (k + 2))

    N = TAYLOR_DEGREE
    for k in range(1, TAYLOR_DEGREE + 1):
        term = tidy(_scale(interval_matmul(term, Ye), Fraction(1, k)))
        total = _add(total, term)
        if tail(k) <= TAIL_FLOOR:  # the rest is below the grid: more terms would not narrow the result
            N = k
            break
    rem = tail(N)
    total = tidy((total[0], [[r + rem for r in row] for row in total[1]]))
    for _ in range(s):
        total = tidy(interval_matmul(total, total))
    return total


def masses_of(scenario: Scenario) -> tuple[float, float]:
    """The masses ``(m_max, m_min)`` of law (39), or the constant mass twice."""
    law = scenario.mass_law
    return (law.m_max, law.m_min) if law is not None else (scenario.impedance.mass,) * 2


def scale_of(scenario: Scenario) -> float:
    """``w_K = sqrt((K_d + K_e)/m_min)`` as a float (``math.sqrt`` is correctly rounded: deterministic)."""
    return math.sqrt((scenario.impedance.stiffness + scenario.environment.stiffness) / masses_of(scenario)[1])


Cell = tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]
"""A cell of environments: ``((K_lo, K_hi), (B_lo, B_hi))``, exact rationals [N/m], [N s/m]."""


def cell_scale(scenario: Scenario, k_lo: Fraction) -> float:
    """``w_K`` of a cell: ``sqrt((K_d + K_lo)/m_min)`` as a float, ``K_lo`` the cell's lowest stiffness
    (a float's exact value: the issuer's bounds are floats). Any fixed scale is a change of coordinates;
    this one keeps the conditions conditioned on the cell."""
    return math.sqrt((scenario.impedance.stiffness + float(k_lo)) / masses_of(scenario)[1])


MassIntervals = tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]
"""The inertia of a loop whose controller's model is not its plant (the arm's contact axis, P15):
``((m_r,lo, m_r,hi), (g_lo, g_hi))``, exact rationals, ``0 < lo <= hi``: the plant's inertia ``m_r``
along the normal [kg] and the gain ``g`` by which the plant multiplies the commanded acceleration (the
arm's normal gain ``(Lambda^-1 Lambda_hat)_nn``, :mod:`hybrid.arm.model_error`), so that the
controller's force of eq. (14) is ``tau = g m_r u + f`` (``m_hat = g m_r``; ``g = 1``: the model is the
plant). Both may take any value of their intervals at each sample (held over the sample)."""


def _span(lo: Fraction, hi: Fraction) -> Interval:
    """The interval ``[lo, hi]`` as a 1x1 midpoint-radius interval matrix."""
    return [[(lo + hi) / 2]], [[(hi - lo) / 2]]


def step_exponential(scenario: Scenario, cell: Cell | None = None, masses: MassIntervals | None = None,
                     hold: tuple[Fraction, Fraction] | None = None) -> Interval:
    """The enclosure of ``exp(X)`` of :func:`enclosed_maps` (its ``cell``, ``masses`` and ``hold``) alone:
    ``exp(X s)`` for every ``s`` of ``hold`` (default the sample time) and every environment and inertia."""
    return enclosed_maps(scenario, cell, masses, hold, exponential_only=True)  # type: ignore[return-value]


def enclosed_maps(scenario: Scenario, cell: Cell | None = None, masses: MassIntervals | None = None,
                  hold: tuple[Fraction, Fraction] | None = None, exponential: Interval | None = None,
                  exponential_only: bool = False
                  ) -> tuple[list[Interval], list[Interval], Fraction, list[Interval]]:
    """Enclosures of the scaled ``A_M`` and ``G_M`` (index 0 m_max, 1 m_min), ``T_s``, and the scaled
    rows ``c_M`` (1x2) of the next measured acceleration.

    With ``hold = (s_lo, s_hi)`` (``0 <= s_lo <= s_hi <= T_s``) the maps are those of the state a time
    ``s`` after the sample, for every ``s`` of the interval (the held command's flow, between the
    samples: ``x(t_k + s) = A_M(s) x_k``; ``h`` below is then the interval ``[s_lo, s_hi]``, and ``c_M``
    the acceleration at ``t_k + s``); the returned ``T_s`` is still the sample time. ``exponential``: an
    enclosure of that ``exp(X)`` computed elsewhere (:func:`step_exponential` and interval products, the
    flow between the samples of :mod:`proofs.certificates.checkers.sampled_force`), used instead of computing
    it; ``exponential_only``: return the enclosure alone (:func:`step_exponential`).

    With ``cell`` (``((K_lo, K_hi), (B_lo, B_hi))``) every map of every environment of the cell is
    enclosed: ``K_e`` and ``B_e`` enter the midpoint-radius arithmetic as the intervals of the cell
    (center and radius), through the matrix exponential (:func:`expm_enclosure`), the force ``L`` and
    the acceleration row ``c``; the scale is :func:`cell_scale`. Without it, the scenario's own
    environment (a point) and :func:`scale_of`.

    With ``masses`` (:data:`MassIntervals`) every map of every plant inertia ``m_r`` and gain ``g`` of the
    intervals is enclosed: ``1/m_r`` (the interval ``[1/m_r,hi, 1/m_r,lo]``) enters the step's exponential
    (``X = [[0, h, 0], [-K_e h/m_r, -B_e h/m_r, h/m_r], [0, 0, 0]]``) and the acceleration row
    ``c = (L - (K_e, B_e) A) / m_r``, the controller's ``m_hat = g m_r`` the force
    ``L = (K_e, B_e) (1 - m_hat/M) - m_hat (K_d, B_d)/M`` (eqs. 12, 14); each interval independently
    (the box of the maps: for the transitions and the noise bound's norms; the conditions use the
    first-order forms of :func:`first_order_mass_maps`, which keep the dependence). Without it,
    ``m_r = m_hat =`` the scenario's ``robot_mass``."""
    env, imp, smp = scenario.environment, scenario.impedance, scenario.sampling
    zero, one = Fraction(0), Fraction(1)
    if cell is None:
        ke, be, rk, rb = Fraction(env.stiffness), Fraction(env.damping), zero, zero
        w = Fraction(scale_of(scenario))
    else:
        (k0, k1), (b0, b1) = cell
        ke, be, rk, rb = (k0 + k1) / 2, (b0 + b1) / 2, (k1 - k0) / 2, (b1 - b0) / 2
        w = Fraction(cell_scale(scenario, k0))
    mr = Fraction(smp.robot_mass)
    (r_lo, r_hi), (g_lo, g_hi) = ((mr, mr), (Fraction(1), Fraction(1))) if masses is None else masses
    inv_mass = _span(1 / r_hi, 1 / r_lo)  # 1/m_r, a 1x1 interval
    model = interval_matmul(_span(g_lo, g_hi), _span(r_lo, r_hi))  # m_hat = g m_r
    kd, bd = Fraction(imp.stiffness), Fraction(imp.damping)
    h = 1 / Fraction(smp.rate)
    KB = ([[ke, be]], [[rk, rb]])  # the environment's row (K_e, B_e), an interval on a cell
    if exponential is not None:
        E = exponential
    elif hold is None:
        # (-K_e h, -B_e h, h) / m_r
        row = interval_matmul(inv_mass, ([[-ke * h, -be * h, h]], [[rk * h, rb * h, zero]]))
        E = expm_enclosure([[zero, h, zero], row[0][0], [zero] * 3], [[zero] * 3, row[1][0], [zero] * 3])
    else:  # the flow over a time s in [s_lo, s_hi]: X(s) = s X(1), every s of the interval
        s_int = _span(*hold)
        row = interval_matmul(interval_matmul(inv_mass, s_int), ([[-ke, -be, one]], [[rk, rb, zero]]))
        E = expm_enclosure([[zero, s_int[0][0][0], zero], row[0][0], [zero] * 3],
                           [[zero, s_int[1][0][0], zero], row[1][0], [zero] * 3])
    if exponential_only:
        return E  # type: ignore[return-value]
    Phi = ([r[:2] for r in E[0][:2]], [r[:2] for r in E[1][:2]])
    Gam = ([[r[2]] for r in E[0][:2]], [[r[2]] for r in E[1][:2]])
    S, Si = _exact([[w, zero], [zero, one]]), _exact([[1 / w, zero], [zero, one]])
    As, Gs, Cs = [], [], []
    for m in masses_of(scenario):
        M = Fraction(m)
        q = _add(_exact([[one]]), _scale(model, 1 / M), -1)  # 1 - m_hat/M
        L = _add(interval_matmul(q, KB), interval_matmul(model, _exact([[-kd / M, -bd / M]])))
        A = _add(Phi, interval_matmul(Gam, L))
        c = interval_matmul(inv_mass, _add(L, interval_matmul(KB, A), -1))  # 1x2
        a_s = tidy(interval_matmul(interval_matmul(S, A), Si))
        c_s = tidy(_scale(interval_matmul(c, Si), 1 / w))
        row_v = ([a_s[0][1]], [a_s[1][1]])  # 1x2: v_k = e_v^T A w
        G = interval_matmul(_transpose(row_v), c_s)  # 2x2 outer product
        Gt = _transpose(G)
        Gsym = tidy(_scale(_add(G, Gt), Fraction(1, 2)))
        As.append(a_s)
        Gs.append(Gsym)
        Cs.append(c_s)
    return As, Gs, h, Cs


# -- the first-order (mean-value) enclosure of a cell's maps ----------------------------------------
Form = tuple[list[list[Fraction]], tuple[list[list[Fraction]], ...], Interval]
"""A first-order form ``(C, (G_K, G_B), Z)`` of a matrix function ``X(theta)`` of the cell's environment
``theta = (K_e, B_e)``: for every environment of the cell, ``X(theta) = C + e_K G_K + e_B G_B + z`` with
``e = ((K_e - K_c) / r_K, (B_e - B_c) / r_B)`` in ``[-1, 1]^2`` (the environment's offset from the cell's
centre ``(K_c, B_c)`` over the cell's radii; ``e = 0`` along a point axis) and some ``z`` in the interval
matrix ``Z`` (center, radius). ``C`` and ``G`` are point matrices: the dependence on ``theta`` is kept
to first order exactly (affine arithmetic in the two symbols ``e``), and only what is ``O(r^2)``
(products of two symbols, the enclosure of the Jacobians' variation over the cell) goes into ``Z``."""


def _zeros(n: int, m: int) -> list[list[Fraction]]:
    return [[Fraction(0)] * m for _ in range(n)]


def _pmul(a: list[list[Fraction]], b: list[list[Fraction]]) -> list[list[Fraction]]:
    """The exact product of two rational matrices, the zero entries skipped."""
    m = len(b[0])
    out = [[Fraction(0)] * m for _ in a]
    for row, orow in zip(a, out, strict=True):
        for x, brow in zip(row, b, strict=True):
            if x:
                for j, y in enumerate(brow):
                    if y:
                        orow[j] += x * y
    return out


def _padd(a: list[list[Fraction]], b: list[list[Fraction]], sb: int = 1) -> list[list[Fraction]]:
    if sb not in (1, -1):
        return [[x + sb * y for x, y in zip(r1, r2, strict=True)] for r1, r2 in zip(a, b, strict=True)]
    return [[(x + y if sb == 1 else x - y) if y else x for x, y in zip(r1, r2, strict=True)]
            for r1, r2 in zip(a, b, strict=True)]


def _pabs(a: list[list[Fraction]]) -> list[list[Fraction]]:
    return [[abs(x) for x in row] for row in a]


def _f_point(M: list[list[Fraction]]) -> Form:
    n, m = len(M), len(M[0])
    return [list(r) for r in M], (_zeros(n, m), _zeros(n, m)), (_zeros(n, m), _zeros(n, m))


SQUARE_SYMBOL = {3: {0: 2}, 6: {0: 2, 3: 5}}
"""Forms of three symbols (the inertias' forms, :func:`first_order_mass_maps`) carry the square of their first
symbol as their third: ``e_p^2 = (1 + s)/2`` with ``s`` in ``[-1, 1]`` (so a quadratic term stays a symbol,
tested at the vertices, instead of going into the remainder; the vertices of the box of ``(e_p, s)`` hold the
curve ``s = 2 e_p^2 - 1``). Forms of six symbols are the products of one sample's forms (symbols 0-2) with
the next sample's (3-5, :func:`next_sample`), whose inertias are independent. Forms of two symbols (a cell
of environments, constant along a run) have none."""


def next_sample(form: Form) -> Form:
    """A form of the inertias' three symbols as a form of the NEXT sample's (symbols 3-5 of six): the
    inertias may change from one sample to the next, so a quantity of the next sample (the cone of the next
    piece, ``H_s(theta_k)^T E H_s(theta_k)``) has its own symbols, independent of the current sample's."""
    C, G, Z = form
    return C, tuple(_zeros(len(C), len(C[0])) for _ in range(3)) + tuple(G), Z


def _padded(a: Form, n: int) -> tuple:
    """The symbols' matrices of ``a``, with zero matrices up to ``n`` symbols (a point form has two)."""
    G = a[1]
    return G if len(G) >= n else G + tuple(_zeros(len(a[0]), len(a[0][0])) for _ in range(n - len(G)))


def _f_add(a: Form, b: Form, sb: int = 1) -> Form:
    n = max(len(a[1]), len(b[1]))
    return (_padd(a[0], b[0], sb), tuple(_padd(x, y, sb) for x, y in zip(_padded(a, n), _padded(b, n), strict=True)),
            _add(a[2], b[2], sb))


def _f_scale(a: Form, q: Fraction) -> Form:
    return [[q * x for x in r] for r in a[0]], tuple([[q * x for x in r] for r in g] for g in a[1]), _scale(a[2], q)


def _f_transpose(a: Form) -> Form:
    def t(m: list[list[Fraction]]) -> list[list[Fraction]]:
        return [list(r) for r in zip(*m, strict=True)]

    return t(a[0]), tuple(t(g) for g in a[1]), (t(a[2][0]), t(a[2][1]))


def _f_block(a: Form, rows: slice, cols: slice) -> Form:
    def b(m: list[list[Fraction]]) -> list[list[Fraction]]:
        return [r[cols] for r in m[rows]]

    return b(a[0]), tuple(b(g) for g in a[1]), (b(a[2][0]), b(a[2][1]))


def _f_hull(a: Form) -> Interval:
    """The interval hull of the affine part ``C + e_K G_K + e_B G_B`` over ``e`` in ``[-1, 1]^2``."""
    R = _zeros(len(a[0]), len(a[0][0]))
    for g in a[1]:
        R = _padd(R, _pabs(g))
    return [list(r) for r in a[0]], R


def _f_mul(a: Form, b: Form) -> Form:
    """The product of two forms: the affine part exactly, ``C_a C_b + e_i (C_a G_b,i + G_a,i C_b)``; into
    ``Z``: the products of two symbols (``e_i^2`` in ``[0, 1]``, ``e_K e_B`` in ``[-1, 1]``) and every
    product with a remainder (``A_a Z_b + Z_a A_b + Z_a Z_b``, ``A`` the affine part as its hull); with
    :data:`SQUARE_SYMBOL`, the square of the first symbol goes to its symbol instead: ``Q e_p^2 = Q/2 +
    (Q/2) s``."""
    n_sym = max(len(a[1]), len(b[1]))
    (Ca, _, Za), (Cb, _, Zb) = a, b
    Ga, Gb = _padded(a, n_sym), _padded(b, n_sym)
    square = SQUARE_SYMBOL.get(n_sym, {})
    n, m = len(Ca), len(Cb[0])
    C = _pmul(Ca, Cb)
    G = [_padd(_pmul(Ca, gb), _pmul(ga, Cb)) for ga, gb in zip(Ga, Gb, strict=True)]
    Qc, Qr = _zeros(n, m), _zeros(n, m)
    half = Fraction(1, 2)
    for i, (ga, gb) in enumerate(zip(Ga, Gb, strict=True)):  # e_i^2 in [0, 1]: center 1/2, radius 1/2
        sq = _pmul(ga, gb)
        Qc = _padd(Qc, [[half * x for x in r] for r in sq])
        if i in square:
            G[square[i]] = _padd(G[square[i]], [[half * x for x in r] for r in sq])
        else:
            Qr = _padd(Qr, [[half * abs(x) for x in r] for r in sq])
        for j in range(i + 1, len(Ga)):  # e_i e_j in [-1, 1]
            Qr = _padd(Qr, _pabs(_padd(_pmul(ga, Gb[j]), _pmul(Ga[j], gb))))
    Z = _add(_add(_add((Qc, Qr), interval_matmul(_f_hull(a), Zb)), interval_matmul(Za, _f_hull(b))),
             interval_matmul(Za, Zb))
    return C, tuple(G), Z


def _f_tidy(a: Form) -> Form:
    """Every center rounded to the grid; the errors added to the radius of ``Z`` (``|e| <= 1``)."""
    C, G, (Zc, Zr) = a
    Cn, Gn, Zcn, Zrn = _zeros(len(C), len(C[0])), [], _zeros(len(C), len(C[0])), _zeros(len(C), len(C[0]))
    extra = _zeros(len(C), len(C[0]))
    for g in G:
        gn = _zeros(len(C), len(C[0]))
        for i, row in enumerate(g):
            for j, x in enumerate(row):
                gn[i][j], e = _round(x)
                extra[i][j] += e
        Gn.append(gn)
    for i, row in enumerate(C):
        for j, c in enumerate(row):
            Cn[i][j], e1 = _round(c)
            Zcn[i][j], e2 = _round(Zc[i][j])
            Zrn[i][j] = _up(Zr[i][j] + e1 + e2 + extra[i][j])
    return Cn, tuple(Gn), (Zcn, Zrn)


def expm_derivative_enclosure(X: list[list[Fraction]], radius: list[list[Fraction]],
                              V: list[list[Fraction]]) -> Interval:
    """A rigorous enclosure of the derivative ``d/ds exp(Y + s V)`` at ``s = 0`` for every matrix ``Y``
    within ``radius`` (entrywise) of ``X``: Van Loan's block form (C. F. Van Loan, Computing integrals
    involving the matrix exponential, IEEE TAC 23, 1978), the top-right block of
    ``exp([[Y, V], [0, Y]])``, enclosed by :func:`expm_enclosure` of the doubled matrix with ``radius`` on
    both diagonal blocks (which holds every ``[[Y, V], [0, Y']]``, so ``Y' = Y`` too)."""
    n = len(X)
    zero = _zeros(n, n)
    big = [X[i] + V[i] for i in range(n)] + [zero[i] + X[i] for i in range(n)]
    rad = [radius[i] + zero[i] for i in range(n)] + [zero[i] + radius[i] for i in range(n)]
    E = expm_enclosure(big, rad)
    return [row[n:] for row in E[0][:n]], [row[n:] for row in E[1][:n]]


def expm_second_derivative_enclosure(X: list[list[Fraction]], radius: list[list[Fraction]],
                                     V: list[list[Fraction]]) -> Interval:
    """A rigorous enclosure of ``(1/2) d^2/ds^2 exp(Y + s V)`` at ``s = 0`` for every ``Y`` within ``radius``
    (entrywise) of ``X``: the top-right block of ``exp([[Y, V, 0], [0, Y, V], [0, 0, Y]])`` (the block form
    of the Frechet derivatives: Najfeld and Havel, Derivatives of the matrix exponential and their
    computation, Adv. Appl. Math. 16, 1995), enclosed by :func:`expm_enclosure` with ``radius`` on the three
    diagonal blocks. With it, ``exp(X + e V) = exp(X) + e D + e^2 R``, ``D`` the derivative at ``X``
    (:func:`expm_derivative_enclosure` with no radius) and ``R`` in the enclosure over ``|e| <= 1``
    (Taylor's theorem with the integral remainder, whose weight ``1 - s`` integrates to 1/2)."""
    n = len(X)
    zero = _zeros(n, n)
    big = ([X[i] + V[i] + zero[i] for i in range(n)] + [zero[i] + X[i] + V[i] for i in range(n)]
           + [zero[i] + zero[i] + X[i] for i in range(n)])
    rad = ([radius[i] + zero[i] + zero[i] for i in range(n)] + [zero[i] + radius[i] + zero[i] for i in range(n)]
           + [zero[i] + zero[i] + radius[i] for i in range(n)])
    E = expm_enclosure(big, rad)
    return [row[2 * n:] for row in E[0][:n]], [row[2 * n:] for row in E[1][:n]]


def first_order_maps(scenario: Scenario, cell: Cell) -> tuple[list[Form], list[Form]]:
    """First-order forms (:data:`Form`) of the scaled ``A_M`` and ``c_M`` (index 0 m_max, 1 m_min) over
    every environment of ``cell``, in the coordinates of :func:`enclosed_maps` with the cell.

    The step's exponential ``E(theta) = exp(X(theta))`` (module docstring: ``X`` affine in ``K_e``,
    ``B_e``) by the mean-value theorem: ``E(theta) - E(theta_c) = int_0^1 (d_K dE/dK + d_B dE/dB)(theta_c +
    s d) ds`` lies in ``d_K [J_K] + d_B [J_B]`` for every ``theta = theta_c + d`` of the cell, where the
    intervals ``[J]`` enclose the Jacobians over the WHOLE cell (:func:`expm_derivative_enclosure` with the
    cell's radii, the interval of a convex set holding the integral's mean). With ``e = d / r`` and
    ``[J] = J_c +- J_r``: ``E = E_c + e_K r_K J_K,c + e_B r_B J_B,c + z``, ``|z| <= rad(E_c) + r_K J_K,r +
    r_B J_B,r`` (``O(r^2)``). ``Phi`` and ``Gam`` are its blocks; ``L`` (eqs. 12, 14) and the row
    ``(K_e, B_e)`` are affine in ``e``; ``A = Phi + Gam L``, ``c = (L - (K_e, B_e) A) / m_r`` and the scaling
    ``S A S^-1`` follow by the products of forms (:func:`_f_mul`), all rigorous."""
    smp = scenario.sampling
    zero = Fraction(0)
    (k0, k1), (b0, b1) = cell
    ke, be, rk, rb = (k0 + k1) / 2, (b0 + b1) / 2, (k1 - k0) / 2, (b1 - b0) / 2
    w = Fraction(cell_scale(scenario, k0))
    mr = Fraction(smp.robot_mass)
    h = 1 / Fraction(smp.rate)
    X = [[zero, h, zero], [-ke / mr * h, -be / mr * h, h / mr], [zero] * 3]
    R = [[zero] * 3, [rk / mr * h, rb / mr * h, zero], [zero] * 3]
    E0 = expm_enclosure(X)
    G, Zr = [], E0[1]
    for r, col in ((rk, 0), (rb, 1)):
        V = _zeros(3, 3)
        V[1][col] = -r / mr * h  # r dX/dK_e (or dX/dB_e): the derivative in e
        if r == 0:
            G.append(_zeros(3, 3))
            continue
        Jc, Jr = expm_derivative_enclosure(X, R, V)
        G.append(Jc)
        Zr = _padd(Zr, Jr)
    E = _f_tidy((E0[0], tuple(G), (_zeros(3, 3), Zr)))
    KB = ([[ke, be]], ([[rk, zero]], [[zero, rb]]), (_zeros(1, 2), _zeros(1, 2)))
    return _closed_loop_forms(scenario, E, KB, _f_point([[1 / mr]]), _f_point([[mr]]), w)


def _closed_loop_forms(scenario: Scenario, E: Form, KB: Form, inv_mass: Form, model: Form, w: Fraction
                       ) -> tuple[list[Form], list[Form]]:
    """The scaled ``A_M`` and ``c_M`` (index 0 m_max, 1 m_min) as forms, from the forms of the step's
    exponential ``E`` (3x3), the environment's row ``KB = (K_e, B_e)``, ``1/m_r`` and the controller's
    ``m_hat`` (1x1): ``L = KB (1 - m_hat/M) - m_hat (K_d, B_d)/M`` (eqs. 12, 14), ``A = Phi + Gam L``,
    ``c = (L - KB A) / m_r``, and the scaling ``S A S^-1``, ``c S^-1 / w``."""
    imp = scenario.impedance
    zero, one = Fraction(0), Fraction(1)
    kd, bd = Fraction(imp.stiffness), Fraction(imp.damping)
    Phi, Gam = _f_block(E, slice(0, 2), slice(0, 2)), _f_block(E, slice(0, 2), slice(2, 3))
    S, Si = _f_point([[w, zero], [zero, one]]), _f_point([[1 / w, zero], [zero, one]])
    As, Cs = [], []
    for m in masses_of(scenario):
        M = Fraction(m)
        q = _f_add(_f_point([[one]]), _f_scale(model, 1 / M), -1)  # 1 - m_hat/M
        L = _f_add(_f_mul(q, KB), _f_mul(model, _f_point([[-kd / M, -bd / M]])))
        A = _f_tidy(_f_add(Phi, _f_mul(Gam, L)))
        c = _f_mul(inv_mass, _f_add(L, _f_mul(KB, A), -1))  # 1x2
        As.append(_f_tidy(_f_mul(_f_mul(S, A), Si)))
        Cs.append(_f_tidy(_f_scale(_f_mul(c, Si), 1 / w)))
    return As, Cs


def first_order_mass_maps(scenario: Scenario, masses: MassIntervals) -> tuple[list[Form], list[Form]]:
    """First-order forms (:data:`Form`) of the scaled ``A_M`` and ``c_M`` (index 0 m_max, 1 m_min) over
    every plant inertia ``m_r`` and gain ``g`` of ``masses`` (:data:`MassIntervals`), the scenario's point
    environment, in the coordinates of :func:`enclosed_maps` with the masses.

    The two symbols are ``e_p = (1/m_r - p_c)/r_p`` (``1/m_r`` in ``[1/m_r,hi, 1/m_r,lo]``, centre ``p_c``,
    radius ``r_p``) and ``e_g = (g - g_c)/r_g``. The step matrix ``X = [[0, h, 0], [-K_e h/m_r, -B_e h/m_r,
    h/m_r], [0, 0, 0]]`` is affine in ``1/m_r``, so its exponential is ``E_c + e_p r_p J_c + e_p^2 R`` with the
    Jacobian ``J_c = dE/d(1/m_r)`` at the centre (:func:`expm_derivative_enclosure`, no interval) and ``R`` the
    second-order rest enclosed over the whole interval (:func:`expm_second_derivative_enclosure`): the force
    compensation cancels most of the first-order dependence on ``m_r`` in ``A = Phi + Gam L``, so the rest
    must be second order, not the mean-value theorem's first-order interval of :func:`first_order_maps`
    (whose wrapping would exceed the map's own variation). ``m_r = 1/(p_c + r_p e_p)`` is
    ``1/p_c - (r_p/p_c^2) e_p + z`` with ``|z| <= (r_p/p_c)^2 / (p_c - r_p)`` (the geometric series'
    remainder), and ``m_hat = g m_r`` is their product of forms. ``L`` and the rest follow by
    :func:`_closed_loop_forms`, all rigorous. Tested at the symbols' vertices
    (:func:`vertex_positive_definite`), a condition then holds for every pair ``(m_r, g)`` of the
    intervals, whichever each sample takes."""
    env, smp = scenario.environment, scenario.sampling
    zero = Fraction(0)
    ke, be = Fraction(env.stiffness), Fraction(env.damping)
    (r_lo, r_hi), (g_lo, g_hi) = masses
    p_lo, p_hi = 1 / r_hi, 1 / r_lo
    pc, rp, gc, rg = (p_lo + p_hi) / 2, (p_hi - p_lo) / 2, (g_lo + g_hi) / 2, (g_hi - g_lo) / 2
    w = Fraction(scale_of(scenario))
    h = 1 / Fraction(smp.rate)
    dX = [[zero] * 3, [-ke * h, -be * h, h], [zero] * 3]  # dX/d(1/m_r)
    X = [[zero, h, zero], [pc * x for x in dX[1]], [zero] * 3]
    E0 = expm_enclosure(X)
    Gp, Hs, Zc, Zr = _zeros(3, 3), _zeros(3, 3), _zeros(3, 3), E0[1]
    if rp:
        V = [[rp * x for x in row] for row in dX]
        Jc, Jr = expm_derivative_enclosure(X, _zeros(3, 3), V)  # at the centre: no interval to wrap
        Hc, Hr = expm_second_derivative_enclosure(X, [[rp * abs(x) for x in row] for row in dX], V)
        # the rest e_p^2 [H] = e_p^2 H_c + e_p^2 [-H_r, H_r]: e_p^2 = (1 + s)/2 (SQUARE_SYMBOL) for H_c
        Gp, Zc, Hs = Jc, [[x / 2 for x in row] for row in Hc], [[x / 2 for x in row] for row in Hc]
        Zr = _padd(_padd(Zr, Jr), Hr)
    E = _f_tidy((E0[0], (Gp, _zeros(3, 3), Hs), (Zc, Zr)))
    KB = _f_point([[ke, be]])
    inv_mass = ([[pc]], ([[rp]], [[zero]], [[zero]]), (_zeros(1, 1), _zeros(1, 1)))
    gain = ([[gc]], ([[zero]], [[rg]], [[zero]]), (_zeros(1, 1), _zeros(1, 1)))
    return _closed_loop_forms(scenario, E, KB, inv_mass, _f_mul(gain, inverse_form(pc, rp)), w)


def inverse_form(pc: Fraction, rp: Fraction) -> Form:
    """``1/p`` for ``p = pc + rp e_p`` (``0 <= rp < pc``, ``e_p`` in ``[-1, 1]``) as a 1x1 form of the three
    symbols of :data:`SQUARE_SYMBOL`: ``1/pc - (rp/pc^2) e_p + (rp^2/pc^3) e_p^2 + z``, the square as the
    symbol ``s`` (``e_p^2 = (1 + s)/2``), ``|z| <= rp^3 / (pc^3 (pc - rp))``: the remainder of the geometric
    series ``1/(pc + d) = (1/pc) sum (-d/pc)^k`` after its quadratic term, attained at ``e_p = -1``."""
    zero = Fraction(0)
    quad = rp**2 / pc**3
    rest = rp**3 / (pc**3 * (pc - rp))
    return [[1 / pc + quad / 2]], ([[-rp / pc**2]], [[zero]], [[quad / 2]]), ([[zero]], [[rest]])


def vertex_positive_definite(M: Form) -> tuple[bool, float]:
    """Is every symmetric matrix ``M(e) = C + e_K G_K + e_B G_B + z`` (``e`` in ``[-1, 1]^2``, ``z`` in ``Z``)
    positive definite? Sufficient test: the interval test (:func:`_pd_margin`) of ``C + v_K G_K + v_B G_B +
    Z`` at the vertices ``v`` in ``{-1, 1}^2`` (of the symbols that occur). For each fixed ``z`` the smallest
    eigenvalue of the symmetric part of ``C + e G + z``, affine in ``e``, is concave in ``e``: positive at the
    vertices, it is positive on their hull. The float margin is the least over the vertices."""
    C, G, (Zc, Zr) = M
    active = [g for g in G if any(x for row in g for x in row)]
    ok_all, low = True, math.inf
    for signs in itertools.product((1, -1), repeat=len(active)):
        center = _padd(C, Zc)
        for s, g in zip(signs, active, strict=True):
            center = _padd(center, g, s)
        ok, margin = _pd_margin(_sym_interval((center, Zr)))
        ok_all, low = ok_all and ok, min(low, margin)
    return ok_all, low


def first_order_cones(n: int, rays: list[tuple[Fraction, Fraction]], As: list[Form], Cs: list[Form]
                      ) -> list[Form]:
    """The pieces' cones ``H_p^T E_sector H_p`` as forms (:func:`sector_cones` on :func:`first_order_maps`),
    ``H_p = [e_v^T A_p ; c_p]``."""
    out = []
    for A, c in zip(As, Cs, strict=True):
        H = (_f_block(A, slice(1, 2), slice(0, 2)), c)
        Hf = ([H[0][0][0], H[1][0][0]], tuple([g1[0], g2[0]] for g1, g2 in zip(H[0][1], H[1][1], strict=True)),
              ([H[0][2][0][0], H[1][2][0][0]], [H[0][2][1][0], H[1][2][1][0]]))
        Ht = _f_transpose(Hf)
        for sec in range(n // 2):
            out.append(_f_tidy(_f_mul(_f_mul(Ht, _f_point(sector_matrix(rays[sec], rays[sec + 1]))), Hf)))
    return out


def _pd_margin(M: Interval) -> tuple[bool, float]:
    """Is every symmetric matrix of ``M`` positive definite (sufficient test)? And a float margin."""
    (C, R) = M
    rr = sum(r * r for row in R for r in row)
    r = sqrt_bounds(rr)[1]
    a, b, d = C[0][0] - r, (C[0][1] + C[1][0]) / 2, C[1][1] - r
    if C[0][1] != C[1][0]:
        raise Rejected("internal: an unsymmetric center")
    ok = a > 0 and a * d - b * b > 0
    return ok, min_eigenvalue(a, b, d)  # information: never an overflow


def _matrix(value: Any, what: str) -> list[list[Fraction]]:
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(r, list) and len(r) == 2 for r in value)):
        raise Rejected(f"{what}: expected a 2x2 matrix of rationals 'p/q'")
    P = [[frac(x) for x in r] for r in value]
    if P[0][1] != P[1][0]:
        raise Rejected(f"{what}: expected a symmetric matrix")
    return P


def _nonneg(value: Any, what: str) -> Fraction:
    t = frac(value)
    if t < 0:
        raise Rejected(f"{what}: expected a multiplier >= 0, got {t}")
    return t


PIECES = ((0, 0), (0, 1), (1, 0), (1, 1))
SIGNS = (1, -1)


def parse_pieces(doc: Mapping[str, Any], where: str) -> tuple[dict, dict, dict]:
    """The pieces' ``P`` and multipliers, and the transitions' multipliers, of ``doc``
    (the ``pieces`` of a sampled certificate or of its ``noise_bound``); ``where`` prefixes the
    field names in messages. Raises :class:`~proofs.certificates.checkers.checking.Rejected` on a malformed piece."""
    pieces = doc.get("pieces")
    if not isinstance(pieces, list) or len(pieces) != 4:
        raise Rejected(f"{where}pieces: expected 4 pieces (previous mode, current mode)")
    P, tpos = {}, {}
    for n, (i, piece) in enumerate(zip(PIECES, pieces, strict=True)):
        if not isinstance(piece, Mapping) or set(piece) != {"previous", "current", "P", "t"}:
            raise Rejected(f"{where}pieces[{n}]: expected the fields previous, current, P, t")
        if (piece["previous"], piece["current"]) != (PIECE_NAMES[i[0]], PIECE_NAMES[i[1]]):
            raise Rejected(f"{where}pieces[{n}]: expected previous {PIECE_NAMES[i[0]]}, current {PIECE_NAMES[i[1]]}")
        P[i] = _matrix(piece["P"], f"{where}pieces[{n}].P")
        tpos[i] = _nonneg(piece["t"], f"{where}pieces[{n}].t")
    trans = doc.get("transitions")
    expected = [(a, b) for a in range(4) for b in range(4) if PIECES[a][1] == PIECES[b][0]]
    if not isinstance(trans, list) or len(trans) != len(expected):
        raise Rejected(f"{where}transitions: expected the {len(expected)} transitions (p, s) -> (s, s') the law "
                       "allows")
    tdec = {}
    for n, tr in enumerate(trans):  # in any order, as the sector form's transitions (parse_sector_pieces)
        if not isinstance(tr, Mapping) or set(tr) != {"from", "to", "t"}:
            raise Rejected(f"{where}transitions[{n}]: expected the fields from, to, t")
        ab = (integer(tr["from"]), integer(tr["to"]))
        if ab not in expected or ab in tdec or not isinstance(tr["t"], list) or len(tr["t"]) != 2:
            raise Rejected(f"{where}transitions[{n}]: expected a transition (from, to) the law allows, each once "
                           f"({', '.join(f'{a} -> {b}' for a, b in expected)}), with two multipliers t")
        tdec[ab] = (_nonneg(tr["t"][0], f"{where}transitions[{n}].t[0]"),
                    _nonneg(tr["t"][1], f"{where}transitions[{n}].t[1]"))
    return P, tpos, tdec


def _conditions(P: dict, tpos: dict, tdec: dict, rho2: Fraction, eps: Fraction, lam: Fraction, As: list[Interval],
                Gs: list[Interval], h: Fraction, out: Collector, where: str,
                first_order: tuple[list[Form], list[Form]] | None = None) -> int:
    """Positivity (``P_i - t (sg G_p + eps I) - lam I`` > 0) and decrease over every transition, on the
    cones enlarged by ``eps`` (0: the law's own cones); the number of conditions. With ``first_order``
    (:func:`first_order_mass_maps`: the forms of ``A_p`` and ``c_p``) the conditions are built as forms and
    tested at the symbols' vertices (:data:`FORMS`), else on the intervals ``As``, ``Gs``."""
    alg = INTERVALS if first_order is None else FORMS
    if first_order is not None:
        As, Gs = first_order[0], [g_form(A, C) for A, C in zip(*first_order, strict=True)]
    eye = alg.point([[Fraction(1), Fraction(0)], [Fraction(0), Fraction(1)]])
    cone = [[alg.add(alg.scale(Gs[p], Fraction(SIGNS[s])), alg.scale(eye, eps)) for s in (0, 1)] for p in (0, 1)]
    # the next sample's cone has its own inertias (next_sample): in A^T cone A below
    later = cone if first_order is None else [[next_sample(c) for c in row] for row in cone]
    count = 0
    for i in PIECES:
        p, s = i
        M = alg.add(alg.add(alg.point(P[i]), alg.scale(cone[p][s], -tpos[i])), alg.scale(eye, -lam))
        ok, margin = alg.positive_definite(M)
        count += 1
        out.condition(f"{where}positive {PIECE_NAMES[p]}->{PIECE_NAMES[s]}", "positive", ok, margin,
                      f"{where}positive: P of piece ({PIECE_NAMES[p]}, {PIECE_NAMES[s]}) is not positive definite "
                      "on its cone")
    for (a, b), (t1, t2) in tdec.items():
        i, j = PIECES[a], PIECES[b]
        p, s, s2 = i[0], i[1], j[1]
        A = As[p]
        At = alg.transpose(A)
        APA = alg.mul(alg.mul(At, alg.point(P[j])), A)
        AGA = alg.mul(alg.mul(At, later[s][s2]), A)
        M = alg.add(alg.scale(alg.point(P[i]), rho2), APA, -1)
        M = alg.add(M, alg.scale(cone[p][s], -t1))
        M = alg.add(M, alg.scale(AGA, -t2))
        ok, margin = alg.positive_definite(M)
        count += 1
        name = f"({PIECE_NAMES[p]},{PIECE_NAMES[s]})->({PIECE_NAMES[s]},{PIECE_NAMES[s2]})"
        out.condition(f"{where}decrease {name}", "decrease", ok, margin / safe_float(h),
                      f"{where}decrease: V does not decrease by rho^2 = 1 - 2 sigma T_s over the transition {name}")
    return count


def g_form(A: Form, c: Form) -> Form:
    """``G_p = sym(A^T e_v c)`` as a form (``v_k a_k = w^T G_p w``, scaled), from the forms of ``A_p`` and
    ``c_p`` (as :func:`enclosed_maps` builds its interval)."""
    row_v = _f_block(A, slice(1, 2), slice(0, 2))
    G = _f_mul(_f_transpose(row_v), c)
    return _f_tidy(_f_scale(_f_add(G, _f_transpose(G)), Fraction(1, 2)))


NOISE_FREE_KEYS = {"rate_without_noise", "rate_lower_bound_without_noise"}
"""With ``[noise]`` the sector function's rate holds for noise-free decisions only: it is stated under
these keys (re-checked as the noise-free loop's rate, information about the noisy loop), and
``rate`` / ``rate_lower_bound`` are null: the noisy loop's certificate is its ultimate bound."""


def check_sampled(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                  out: Collector, *, sector_only: bool = False) -> tuple[Fraction | None, int]:
    """Re-check a ``sampled-piecewise-quadratic`` document against its own scenario (module docstring).

    The returned rate is the exponential rate of the loop; with accelerometer noise (``[noise]``) it
    is ``None``: the document must then carry a verified ``noise_bound`` (ultimate bound), and the
    sector rate, which holds for noise-free decisions only, is under :data:`NOISE_FREE_KEYS`.
    ``sector_only`` (the issuer's search): re-check the sector function alone, as if noise-free."""
    noisy = scenario.noise is not None and not sector_only
    search_keys = {"certified_sample_rate", "sample_rate_search"} & set(doc)  # written by --find-sample-rate
    keys = SAMPLED_KEYS if "mass_intervals" in doc else SAMPLED_KEYS - {"mass_intervals"}  # absent: null (P14's)
    check_common_fields(doc, keys | search_keys | (NOISE_FREE_KEYS if noisy else set()), scope, out)
    smp = scenario.sampling
    if search_keys and (search_keys != {"certified_sample_rate", "sample_rate_search"}
                        or doc["certified_sample_rate"] != smp.rate):
        out.fail("certified_sample_rate: expected the document's own sample rate (the rate that --find-sample-rate "
                 f"certifies), with sample_rate_search; got {doc.get('certified_sample_rate')!r}")
    m_max, m_min = masses_of(scenario)
    stated = {"reason": "certified", "sample_rate": smp.rate, "robot_mass": smp.robot_mass, "m_max": m_max,
              "m_min": m_min,
              "w_K": scale_of(scenario), "coordinates": COORDINATES, "informational": list(SAMPLED_INFORMATIONAL)}
    for key, value in stated.items():
        if not json_equal(doc.get(key), value):
            out.fail(f"{key}: expected {value!r} (rebuilt from the scenario), got {doc.get(key)!r}")
    # the top-level `rate` is the common one: checked against the returned rate by verify_certificate
    if noisy:
        if doc.get("rate_lower_bound") is not None:
            out.fail("rate_lower_bound: expected null with accelerometer noise (49) (the sector function's rate "
                     "holds for noise-free decisions only: rate_without_noise; the noisy loop's certificate is "
                     "noise_bound)")
        sigma = frac(doc.get("rate_lower_bound_without_noise"))
    else:
        sigma = frac(doc.get("rate_lower_bound"))
    if not sigma > 0:
        raise Rejected(f"rate_lower_bound: expected a rate > 0, got {sigma}")
    if noisy:
        check_stated_rate("rate_without_noise", doc.get("rate_without_noise"), sigma, out)
    masses = parse_mass_intervals(doc.get("mass_intervals"))
    As, Gs, h, Cs = enclosed_maps(scenario, masses=masses)
    first_order = None if masses is None else first_order_mass_maps(scenario, masses)
    count, P = check_sector_function(doc, sigma, As, Cs, h, out, first_order=first_order)
    nb = doc.get("noise_bound")
    if sector_only:
        return sigma, count
    if scenario.noise is None and nb is not None:
        out.fail("noise_bound: expected null (the scenario has no [noise])")
    elif scenario.noise is not None and nb is None:
        out.fail("noise_bound: the scenario has accelerometer noise (49) in the mode decision: without an ultimate "
                 "bound the noisy loop is not certified (the sector rate holds for noise-free decisions only)")
    elif scenario.noise is not None:
        count += check_noise_bound(nb, scenario, As, Gs, h, Cs, out, first_order)
    if not json_equal(doc.get("P_float"), [[[float(x) for x in row] for row in Pi] for Pi in P]):
        out.fail("P_float: not the float values of the pieces' P")
    stated = doc.get("exact_check")  # null claims nothing; a stated check must be this one
    if stated is not None and stated != {"ok": not out.failures, "conditions": len(out.conditions),
                                         "failures": list(out.failures)}:
        out.fail(f"exact_check: expected {{'ok': true, 'conditions': {len(out.conditions)}, 'failures': []}} "
                 "(as this check finds it)")
    return (None if noisy else sigma), count


MASS_INTERVAL_KEYS = ("robot_mass", "gain")


def parse_mass_intervals(value: Any) -> MassIntervals | None:
    """The document's ``mass_intervals`` (``null``, or ``{"robot_mass": [lo, hi], "gain": [lo, hi]}``, the
    plant's inertia [kg] and the gain, numbers or ``"p/q"`` strings read exactly): :data:`MassIntervals`;
    anything else is rejected naming the field."""
    if value is None:
        return None
    if not isinstance(value, Mapping) or set(value) != set(MASS_INTERVAL_KEYS):
        raise Rejected(f"mass_intervals: expected null or {{'robot_mass': [lo, hi], 'gain': [lo, hi]}}, got "
                       f"{str(value)[:120]}")
    out = []
    for key in MASS_INTERVAL_KEYS:
        pair = value[key]
        if not isinstance(pair, list) or len(pair) != 2:
            raise Rejected(f"mass_intervals.{key}: expected [lo, hi], got {str(pair)[:80]}")
        lo, hi = frac(pair[0]), frac(pair[1])
        if not 0 < lo <= hi:
            raise Rejected(f"mass_intervals.{key}: expected 0 < lo <= hi, got [{pair[0]!r}, {pair[1]!r}]")
        out.append((lo, hi))
    return out[0], out[1]


def check_sector_function(part: Mapping[str, Any], sigma: Fraction, As: list[Interval], Cs: list[Interval],
                          h: Fraction, out: Collector, where: str = "",
                          first_order: tuple[list[Form], list[Form]] | None = None,
                          memo: dict | None = None) -> tuple[int, list]:
    """Re-check the sector function of ``part`` (its ``sectors``, ``rays``, ``pieces`` and ``transitions``)
    at the rate ``sigma`` on the enclosed maps ``As``, ``Cs`` (of one environment, or of every
    environment of a cell): the rays (:func:`parse_rays`), the listed transitions against the rebuilt
    ones (:func:`required_transitions`) and every condition (:func:`sector_conditions`). ``where``
    prefixes the failures (a cell of a box). ``first_order`` (a cell: :func:`first_order_maps`): the
    conditions are checked on these forms at the cell's vertices (:func:`vertex_positive_definite`), the transitions
    still on the box enclosure ``As``, ``Cs`` (conservative: more transitions listed). Returns the number of
    conditions and the pieces' ``P``. ``memo``: see :func:`sector_conditions`."""
    try:
        n, rays = parse_rays(part)
        P, tpos, tdec = parse_sector_pieces(part, n)
        rho2 = 1 - 2 * sigma * h
        if not rho2 > 0:
            raise Rejected("rate_lower_bound: 2 sigma T_s >= 1 (rho^2 <= 0)")
        Hs = h_rows(As, Cs)
        required = required_transitions(n, rays, As, Hs)
    except TransitionBudget as err:
        raise TransitionBudget(where + str(err)) from None
    except Rejected as err:
        raise Rejected(where + str(err)) from None
    missing = sorted(required - set(tdec))
    if missing:
        out.fail(f"{where}transitions: {len(missing)} transitions a map of the enclosure may make are not listed, "
                 f"e.g. {missing[0][0]} -> {missing[0][1]}")
    extra = sorted(set(tdec) - required)
    if extra:  # a condition no map needs proves nothing and costs time: the list is the rebuilt one
        raise Rejected(f"{where}transitions: {len(extra)} listed transitions no map of the enclosure makes (the list "
                       f"must be the rebuilt one), e.g. {extra[0][0]} -> {extra[0][1]}")
    forms = None
    if first_order is not None:
        key = ("cones", n, tuple(rays))
        if memo is None or key not in memo:
            cones = first_order_cones(n, rays, *first_order)
            if memo is not None:
                memo[key] = cones
        cones = cones if memo is None else memo[key]
        # the inertias' forms (three symbols): the next piece's cone is the next sample's, with its own symbols
        nxt = [next_sample(c) for c in cones] if len(first_order[0][0][1]) == 3 else None
        forms = (first_order[0], cones, nxt)
    count = sector_conditions(n, P, tpos, tdec, rho2, As, sector_cones(n, rays, Hs), h, out, where, forms, memo)
    return count, P


def covers_sampled(doc: Mapping[str, Any], doc_scenario: Scenario, doc_box: EnvironmentBox, scenario: Scenario,
                   box: EnvironmentBox, out: Collector) -> Fraction | None:
    """The certificate covers exactly its own sampled loop: the same maps (the laws' masses, the
    impedance's K_d and B_d, the point environment, the sample rate and the robot mass). A noise
    bound that stays in the contact region of its own scenario covers SCENARIO only where it stays
    in SCENARIO's contact region too (:func:`contact_reach` for SCENARIO's static penetration): else
    it is vacuous there and SCENARIO is not covered."""
    a, b = doc_scenario, scenario
    # the noise: the bound is for |n_k| <= 3 sigma, so what must agree is sigma of eq. (49) (rms, from
    # axis, bandwidth and density); the seed (which draws) is irrelevant
    (M_a, m_a), (M_b, m_b) = masses_of(a), masses_of(b)
    sa, sb = a.sampling, b.sampling
    fields = [("m_max", M_a, M_b, "kg"), ("m_min", m_a, m_b, "kg"),
              ("K_d", a.impedance.stiffness, b.impedance.stiffness, "N/m"),
              ("B_d", a.impedance.damping, b.impedance.damping, "N s/m"),
              ("K_e", a.environment.stiffness, b.environment.stiffness, "N/m"),
              ("B_e", a.environment.damping, b.environment.damping, "N s/m"),
              ("sample_rate", sa.rate if sa else None, sb.rate if sb else None, "Hz"),
              ("robot_mass", sa.robot_mass if sa else None, sb.robot_mass if sb else None, "kg"),
              ("noise (49) sigma", a.noise.rms if a.noise else None, b.noise.rms if b.noise else None, "m/s^2")]
    if not differences(fields, out) or a.sampling != b.sampling:
        if not out.failures:
            out.fail("SCENARIO: not the certificate's sampled loop (its sampling differs)")
        return None
    if a.noise is not None:
        # the bound is |y - y*| <= position_bound whatever the feedforward and the surface; whether
        # it stays in contact depends on SCENARIO's static penetration (contact_reach, as for the document):
        # a document that says it stays in contact covers only a SCENARIO where it does (one that says
        # "vacuous" states no more for SCENARIO than for itself)
        nb = doc.get("noise_bound")
        if not isinstance(nb, Mapping):  # a checked noisy document has one; covers claims nothing without it
            out.fail("SCENARIO: the certificate states no noise bound for its noise (49)")
            return None
        reach = contact_reach(b, nb["position_bound"])
        if reach["leaves_contact"] and nb["leaves_contact"] is False:
            out.fail(f"SCENARIO: the noise bound |y - y*| <= {doc['noise_bound']['position_bound']!r} m leaves the "
                     f"contact region of SCENARIO ({reach['bound_to_penetration']:.3g} times its static penetration "
                     f"{reach['static_penetration']:.3g} m): vacuous there")
        return None
    return frac(doc["rate_lower_bound"])


# -- the accelerometer noise (49) as a bounded disturbance --------------------------------------
NOISE_SIGMAS = 3
NOISE_KEYS = {"noise_rms", "sigmas", "eps", "lambda", "rate_lower_bound", "pieces", "transitions", "radius", "level",
              "state_bound", "position_bound", "velocity_bound", "acceleration_bound", "statement",
              "static_penetration", "bound_to_penetration", "leaves_contact"}
NOISE_STATEMENT = ("if every accelerometer noise draw satisfies |n_k| <= 3 sigma (sigma of eq. 49; a Gaussian draw "
                   "exceeds it with probability 0.27 % per sample, so this is a statement about the bounded noise, "
                   "not about the Gaussian's tails), every run of the sampled loop that stays in contact enters "
                   "and stays in {V <= level}: then |y - y*| <= position_bound [m], |v| <= velocity_bound [m/s] "
                   "and |xddot(t_k^-)| <= acceleration_bound [m/s^2] at the samples (ultimate bound)")



def _frob_up(m: Interval) -> Fraction:
    """A rational upper bound of the Frobenius norm (so of the spectral norm) of every matrix of ``m``."""
    C, R = m
    return sqrt_bounds(sum((abs(c) + r) ** 2 for rc, rr in zip(C, R, strict=True)
                           for c, r in zip(rc, rr, strict=True)))[1]


def noise_bounds(scenario: Scenario, P: dict, eps: Fraction, lam: Fraction, As: list[Interval],
                 Cs: list[Interval]) -> dict[str, Fraction]:
    """The rigorous radius, level and bounds of the ultimate-bound argument (rationals).

    With ``c = 3 sigma / w_K`` (the noise in the scaled acceleration), ``|v_k| <= alpha_p |w|``
    (``alpha_p`` bounds the velocity row of ``A_p``): the noisy decision ``sign(v (a + n))`` lies
    in the enlarged cone ``{sg w^T G_p w + eps |w|^2 >= 0}`` whenever ``|w| >= R = max alpha_p c / eps``.
    So ``V_k+1 <= rho^2 V_k`` when ``|w_k|, |w_k+1| >= R``; else ``V_k+1 <= level = R^2 max(max
    lambda_max(A_p^T P_j A_p), max lambda_max(P_j))``: ``V_k+1 <= max(rho^2 V_k, level)``. On an
    enlarged cone ``V >= lam |w|^2``, so eventually ``|w| <= max(R, sqrt(level / lam))``.
    """
    w = Fraction(scale_of(scenario))
    c = NOISE_SIGMAS * Fraction(scenario.noise.rms) / w
    alpha = max(_frob_up(([A[0][1]], [A[1][1]])) for A in As)
    R = alpha * c / eps
    beta = Fraction(0)
    for (p, s) in PIECES:
        for s2 in (0, 1):
            A = As[p]
            beta = max(beta, _frob_up(interval_matmul(interval_matmul(_transpose(A), _exact(P[(s, s2)])), A)))
    top = max(_frob_up(_exact(P[i])) for i in PIECES)
    level = R * R * max(beta, top)
    state = max(R, sqrt_bounds(level / lam)[1])
    accel = w * max(_frob_up(C) for C in Cs) * state
    return {"radius": R, "level": level, "state_bound": state, "position_bound": state / w,
            "velocity_bound": state, "acceleration_bound": accel}


def contact_reach(scenario: Scenario, position_bound: float) -> dict[str, Any]:
    """How far the ultimate bound reaches compared with the contact region (its three fields).

    The rest point lies ``p = y* - x_e = (ff - K_d x_e)/(K_d + K_e) > 0`` inside the surface (the
    static penetration, ``ff / K_e`` when ``K_d = 0``;
    :func:`proofs.certificates.checkers.scope.rest_point_outside_contact`
    refuses ``p <= 0``). The ball ``|y - y*| <= position_bound`` stays in contact only when
    ``position_bound < p``; otherwise it leaves the contact region, where the statement (runs that stay in
    contact) does not apply, and the bound is vacuous for most of the states it contains.

    Returns
    -------
    dict
        ``static_penetration`` [m] (nearest float), ``bound_to_penetration`` (``position_bound / p``,
        rounded up) and ``leaves_contact`` (``position_bound >= p``, decided exactly).
    """
    imp, env = scenario.impedance, scenario.environment
    p = ((Fraction(imp.feedforward) - Fraction(imp.stiffness) * Fraction(env.surface))
         / (Fraction(imp.stiffness) + Fraction(env.stiffness)))
    if not p > 0:
        raise Rejected("noise_bound: the rest point is not inside the contact region (x* <= x_e)")
    ratio = Fraction(position_bound) / p
    return {"static_penetration": float(p), "bound_to_penetration": float_up(ratio), "leaves_contact": ratio >= 1}


def check_noise_bound(nb: Any, scenario: Scenario, As: list[Interval], Gs: list[Interval], h: Fraction,
                      Cs: list[Interval], out: Collector,
                      first_order: tuple[list[Form], list[Form]] | None = None) -> int:
    """Re-check the document's ``noise_bound`` (enlarged-cone conditions and every stated bound); with
    ``first_order`` (inertias in intervals, :func:`first_order_mass_maps`) the conditions on the forms."""
    if not isinstance(nb, Mapping) or set(nb) != NOISE_KEYS:
        raise Rejected(f"noise_bound: expected the fields {', '.join(sorted(NOISE_KEYS))}")
    if nb["noise_rms"] != scenario.noise.rms or nb["sigmas"] != NOISE_SIGMAS or nb["statement"] != NOISE_STATEMENT:
        out.fail(f"noise_bound: expected noise_rms = {scenario.noise.rms!r} m/s^2 (eq. 49, from the scenario), "
                 f"sigmas = {NOISE_SIGMAS} and the fixed statement")
    eps, lam, sigma = frac(nb["eps"]), frac(nb["lambda"]), frac(nb["rate_lower_bound"])
    if not (eps > 0 and lam > 0 and sigma > 0 and 2 * sigma * h < 1):  # rho^2 < 1: else no ultimate bound
        raise Rejected(f"noise_bound: expected eps > 0, lambda > 0 and a rate_lower_bound sigma with "
                       f"0 < 2 sigma T_s < 1, got eps = {eps}, lambda = {lam}, sigma = {sigma}")
    P, tpos, tdec = parse_pieces(nb, "noise_bound.")
    count = _conditions(P, tpos, tdec, 1 - 2 * sigma * h, eps, lam, As, Gs, h, out, "noise_bound.", first_order)
    bounds = {key: float_up(value) for key, value in noise_bounds(scenario, P, eps, lam, As, Cs).items()}
    for key, value in bounds.items():
        if nb[key] != value:
            out.fail(f"noise_bound.{key}: expected {value!r} (rebuilt, rounded up), got {nb[key]!r}")
    for key, value in contact_reach(scenario, bounds["position_bound"]).items():
        if not json_equal(nb[key], value):
            out.fail(f"noise_bound.{key}: expected {value!r} (rebuilt from the scenario and the bound), "
                     f"got {nb[key]!r}")
    return count


# -- the sectors of the measured plane u = (v_k, a_k / w_K) --------------------------------------
def h_rows(As: list[Interval], Cs: list[Interval]) -> list[Interval]:
    """``H_p = [e_v^T A_p ; c_p]`` (2x2): ``u_k = (v_k, a_k / w_K) = H_p x_(k-1)`` (scaled)."""
    return [([list(A[0][1]), list(C[0][0])], [list(A[1][1]), list(C[1][0])]) for A, C in zip(As, Cs, strict=True)]


def _primitive(r: tuple[Fraction, Fraction]) -> tuple[int, int]:
    """The direction of the ray ``r`` as coprime integers (``r`` times a positive number)."""
    scale = math.lcm(r[0].denominator, r[1].denominator)
    x, y = int(r[0] * scale), int(r[1] * scale)
    g = math.gcd(x, y)
    return x // g, y // g


def _cross_exact(r: tuple[Any, Any], d: tuple[tuple[Any, Any], tuple[Any, Any]]) -> tuple[Any, Any]:
    """``r x d = r0 d1 - r1 d0`` for the exact ray ``r`` and the interval vector ``d = (center, radius)``:
    (center, radius)."""
    (c0, c1), (e0, e1) = d
    return r[0] * c1 - r[1] * c0, abs(r[0]) * e1 + abs(r[1]) * e0


def parse_rays(doc: Mapping[str, Any]) -> tuple[int, list[tuple[Fraction, Fraction]]]:
    """The sectors' structure: ``N`` (a multiple of 4, >= 4) and the ``N`` rays of the measured plane,
    the document's ``N/2`` rays of the upper half plane and their negatives (the pieces are double
    cones: ``V`` is quadratic and the maps linear). The rays must be the axes at the indices 0 and
    ``N/4``, lie strictly inside their quadrants otherwise, and turn counterclockwise with each
    opening in (0, pi): then they cover the plane once and law (39) is constant on every sector."""
    from .exact import MAX_COST, MAX_SECTORS

    n = integer(doc.get("sectors"))
    if not (n is not None and n >= 4 and n % 4 == 0):
        raise Rejected(f"sectors: expected a multiple of 4 (>= 4), got {doc.get('sectors')!r}")
    if n > MAX_SECTORS:
        raise Rejected(f"sectors: expected at most {MAX_SECTORS} sectors (what impswitch certify --sectors "
                       f"allows), got {n}")
    cost = sum(len(x) ** 2 for key in ("rays", "pieces", "transitions", "noise_bound") for x in _strings(doc.get(key)))
    if cost > MAX_COST:
        raise Rejected(f"rays, pieces, transitions: the rationals are too long to check in reasonable time (cost "
                       f"{cost:.3g} > {MAX_COST:.3g}: an honest certificate of at most {MAX_SECTORS} sectors stays "
                       "far below)")
    raw = doc.get("rays")
    if not (isinstance(raw, list) and len(raw) == n // 2
            and all(isinstance(r, list) and len(r) == 2 for r in raw)):
        raise Rejected(f"rays: expected the {n // 2} rays (v, a / w_K) of the upper half plane as pairs 'p/q'")
    half = [(frac(r[0]), frac(r[1])) for r in raw]
    q = n // 4
    if half[0] != (1, 0) or half[q] != (0, 1):
        raise Rejected(f"rays: expected the axes (1, 0) at index 0 and (0, 1) at index {q}")
    for k, (a, b) in enumerate(half):
        if k not in (0, q) and not ((a > 0 if k < q else a < 0) and b > 0):
            raise Rejected(f"rays[{k}]: expected a ray strictly inside quadrant {0 if k < q else 1}")
    rays = half + [(-a, -b) for a, b in half]
    for k in range(n):
        r1, r2 = rays[k], rays[(k + 1) % n]
        if not r1[0] * r2[1] - r1[1] * r2[0] > 0:
            raise Rejected(f"rays: the sector {k} does not open counterclockwise in (0, pi)")
    return n, rays


def _strings(value: Any) -> list[str]:
    """Every string inside ``value`` (lists and objects, iteratively)."""
    out, stack = [], [value]
    while stack:
        v = stack.pop()
        if isinstance(v, str):
            out.append(v)
        elif isinstance(v, Mapping):
            stack.extend(v.values())
        elif isinstance(v, list):
            stack.extend(v)
    return out


def sector_mode(n: int, sector: int) -> int:
    """Law (39) on the sector (of the upper half plane; its negative has the same mode): ``v a >= 0``
    in quadrant 0 (``m_max``, index 0), ``<= 0`` in quadrant 1 (``m_min``, index 1)."""
    return 0 if (sector % (n // 2)) < n // 4 else 1


def _imul(x: tuple[Fraction, Fraction], y: tuple[Fraction, Fraction]) -> tuple[Fraction, Fraction]:
    return x[0] * y[0], abs(x[0]) * y[1] + x[1] * abs(y[0]) + x[1] * y[1]


def _det(M: Interval) -> tuple[Fraction, Fraction]:
    (C, R) = M
    a, b = _imul((C[0][0], R[0][0]), (C[1][1], R[1][1])), _imul((C[0][1], R[0][1]), (C[1][0], R[1][0]))
    return a[0] - b[0], a[1] + b[1]


def _excludes_zero(x: tuple[Fraction, Fraction]) -> int:
    """The sign of every value of the interval, 0 when it may vanish."""
    return 1 if x[0] > x[1] else -1 if x[0] < -x[1] else 0


class TransitionBudget(Rejected):
    """The rays make more transitions than :data:`MAX_TRANSITIONS_PER_SECTOR` per sector."""


def required_transitions(n: int, rays: list[tuple[Fraction, Fraction]], As: list[Interval],
                         Hs: list[Interval]) -> set[tuple[int, int]]:
    """Every transition ``(p, sector) -> (s, sector')`` that a map of the enclosure may make: piece
    index ``p * N/2 + sector``, ``s`` the sector's mode.

    With ``F = H_s A_p H_p^-1`` (``u_k+1 = F u_k``) the image of the sector ``cone(r1, r2)`` is the cone
    spanned by ``F' r1, F' r2``, ``F' = H_s A_p adj(H_p) = det(H_p) F`` (the same double cone), turning
    counterclockwise from ``F' r1`` when ``det F' > 0`` and from ``F' r2`` else (the sign must be
    certain). Two closed convex cones meet iff the start ray of one lies in the other, and a ray
    ``d`` lies in ``cone(a, b)`` iff ``a x d >= 0`` and ``d x b >= 0``: each test is done on the
    enclosure (interval cross products), and a test that may hold counts as holding, so every
    possible transition is listed (and some impossible ones may be). Every test is a sign, unchanged
    when a ray or an image is scaled by a positive number: the rays are reduced to primitive integer
    directions (divided by their gcd) and the maps brought to integers, so the ``O(N^2)`` tests are
    integer products of bounded size.

    Raises
    ------
    TransitionBudget
        When more than ``MAX_TRANSITIONS_PER_SECTOR * n`` transitions are possible.
    """
    half = n // 2
    irays = [_primitive(r) for r in rays]
    adj = []
    for p, H in enumerate(Hs):
        if _excludes_zero(_det(H)) == 0:
            raise Rejected(f"H_{PIECE_NAMES[p]} = [e_v^T A; c] may be singular on the enclosure")
        (C, R) = H
        adj.append(([[C[1][1], -C[0][1]], [-C[1][0], C[0][0]]], [[R[1][1], R[0][1]], [R[1][0], R[0][0]]]))
    need: set[tuple[int, int]] = set()
    for p in (0, 1):
        for s in (0, 1):
            Fp = tidy(interval_matmul(interval_matmul(Hs[s], As[p]), adj[p]))
            orient = _excludes_zero(_det(Fp))
            if orient == 0:
                raise Rejected("the one-sample map of the measured plane may be singular on the enclosure")
            scale = math.lcm(*(x.denominator for M in Fp for row in M for x in row))
            C, R = ([[int(x * scale) for x in row] for row in M] for M in Fp)  # Fp scaled by scale > 0
            for sec in range(half):
                if sector_mode(n, sec) != s:
                    continue
                imgs = []
                for r in (irays[sec], irays[sec + 1]):
                    c = (C[0][0] * r[0] + C[0][1] * r[1], C[1][0] * r[0] + C[1][1] * r[1])
                    e = (R[0][0] * abs(r[0]) + R[0][1] * abs(r[1]), R[1][0] * abs(r[0]) + R[1][1] * abs(r[1]))
                    imgs.append((c, e))
                start, end = imgs if orient > 0 else imgs[::-1]
                for j in range(n):
                    a, b = irays[j], irays[(j + 1) % n]
                    # start in cone(a, b): a x start >= 0 and start x b >= 0 (may hold)
                    x1, x2 = _cross_exact(a, start), _cross_exact(b, start)
                    hit = x1[0] + x1[1] >= 0 and -x2[0] + x2[1] >= 0
                    if not hit:  # a in cone(start, end): start x a >= 0 and a x end >= 0
                        y1, y2 = _cross_exact(a, start), _cross_exact(a, end)
                        hit = -y1[0] + y1[1] >= 0 and y2[0] + y2[1] >= 0
                    if hit:
                        need.add((p * half + sec, s * half + j % half))
    if len(need) > MAX_TRANSITIONS_PER_SECTOR * n:
        budget = MAX_TRANSITIONS_PER_SECTOR * n
        raise TransitionBudget(f"transitions: the rays make {len(need)} transitions, over the budget of {budget} "
                               f"({MAX_TRANSITIONS_PER_SECTOR} per sector, {n} sectors; an honest layout needs about 2 "
                               "per sector): rays bunched where the maps cannot tell them apart are refused before any "
                               "condition is checked")
    return need


def sector_matrix(r1: tuple[Fraction, Fraction], r2: tuple[Fraction, Fraction]) -> list[list[Fraction]]:
    """``E`` with ``u^T E u = (n1 . u)(n2 . u) >= 0`` exactly on the double cone of ``r1, r2``."""
    n1, n2 = (-r1[1], r1[0]), (r2[1], -r2[0])
    off = (n1[0] * n2[1] + n1[1] * n2[0]) / 2
    return [[n1[0] * n2[0], off], [off, n1[1] * n2[1]]]


def sector_cones(n: int, rays: list[tuple[Fraction, Fraction]], Hs: list[Interval]) -> list[Interval]:
    """The pieces' cones in the certificate's state ``w = x_(k-1)``: ``H_p^T E_sector H_p``."""
    out = []
    for p in (0, 1):
        Ht = _transpose(Hs[p])
        for sec in range(n // 2):
            cone = _exact(sector_matrix(rays[sec], rays[sec + 1]))
            out.append(tidy(interval_matmul(interval_matmul(Ht, cone), Hs[p])))
    return out


def _sym_interval(M: Interval) -> Interval:
    C, R = M
    off = (C[0][1] + C[1][0]) / 2
    asym = abs(C[0][1] - C[1][0]) / 2
    ro = max(R[0][1], R[1][0]) + asym
    return [[C[0][0], off], [off, C[1][1]]], [[R[0][0], ro], [ro, R[1][1]]]


def parse_sector_pieces(doc: Mapping[str, Any], n: int) -> tuple[list, list, dict]:
    """The pieces' ``P`` and multipliers, and the listed transitions with theirs."""
    half = n // 2
    pieces = doc.get("pieces")
    if not isinstance(pieces, list) or len(pieces) != n:
        raise Rejected(f"pieces: expected {n} pieces (previous mode, sector of the measured plane)")
    P, tpos = [], []
    for i, piece in enumerate(pieces):
        p, sec = divmod(i, half)
        if not isinstance(piece, Mapping) or set(piece) != {"previous", "sector", "current", "P", "t"}:
            raise Rejected(f"pieces[{i}]: expected the fields previous, sector, current, P, t")
        want = (PIECE_NAMES[p], sec, PIECE_NAMES[sector_mode(n, sec)])
        if (piece["previous"], piece["sector"], piece["current"]) != want:
            raise Rejected(f"pieces[{i}]: expected previous {want[0]}, sector {want[1]}, current {want[2]}")
        P.append(_matrix(piece["P"], f"pieces[{i}].P"))
        tpos.append(_nonneg(piece["t"], f"pieces[{i}].t"))
    trans = doc.get("transitions")
    if not isinstance(trans, list):
        raise Rejected("transitions: expected a list")
    tdec: dict[tuple[int, int], tuple[Fraction, Fraction]] = {}
    for k, tr in enumerate(trans):
        if not isinstance(tr, Mapping) or set(tr) != {"from", "to", "t"}:
            raise Rejected(f"transitions[{k}]: expected the fields from, to, t")
        a, b = integer(tr["from"]), integer(tr["to"])
        if not (a is not None and b is not None and 0 <= a < n and 0 <= b < n) or (a, b) in tdec:
            raise Rejected(f"transitions[{k}]: expected distinct piece indices in [0, {n})")
        if b // half != sector_mode(n, a % half):
            raise Rejected(f"transitions[{k}]: the piece {b} does not have the current mode of {a} as its previous")
        if not isinstance(tr["t"], list) or len(tr["t"]) != 2:
            raise Rejected(f"transitions[{k}]: expected two multipliers t")
        tdec[(a, b)] = (_nonneg(tr["t"][0], f"transitions[{k}].t[0]"), _nonneg(tr["t"][1], f"transitions[{k}].t[1]"))
    return P, tpos, tdec


def sector_conditions(n: int, P: list, tpos: list, tdec: dict, rho2: Fraction, As: list[Interval],
                      cones: list[Interval], h: Fraction, out: Collector, where: str = "",
                      forms: tuple[list[Form], list[Form]] | None = None, memo: dict | None = None) -> int:
    """Positivity of every piece on its cone and the decrease over every listed transition.

    ``forms`` (a cell of a box): the maps ``A_p`` and the cones as first-order forms
    (:func:`first_order_maps`, :func:`first_order_cones`); every condition ``M(theta)`` is then built as a
    form (affine in the normalised environment ``e``, the ``O(r^2)`` rest in ``Z``) and tested at the
    vertices of the cell (:func:`vertex_positive_definite`) instead of on the interval box of ``As`` and ``cones``.

    Every condition is homogeneous in ``(P, multipliers)``: they are first multiplied by one power of
    two (exact), chosen so that their largest entry is in ``[1/2, 2)``, so that the products rounded
    to the grid ``2^-GRID_BITS`` stay far above it whatever the document's scale (a valid certificate
    divided by 1e35 or multiplied by 1e160 is decided as the original). The margins are reported in
    the document's units (``inf`` or ``0`` beyond the float range: information only).

    ``memo`` (the issuer's own checks of ONE cell's candidates at several rates): a dict that keeps the
    products ``A_p^T P_b A_p`` (keyed by ``P_b``'s exact entries) and ``A_p^T C_b A_p`` between calls on
    the same maps and rays; only the rate differs from one call to the next. ``verify`` passes none."""
    entries = [abs(x) for Pi in P for row in Pi for x in row] + list(tpos) + [t for ts in tdec.values() for t in ts]
    top = max(entries, default=Fraction(0))
    e = top.numerator.bit_length() - top.denominator.bit_length() if top else 0
    unit = Fraction(1, 1 << e) if e >= 0 else Fraction(1 << -e)  # 2^-e: the largest entry in [1/2, 2)
    P = [[[x * unit for x in row] for row in Pi] for Pi in P]
    tpos = [t * unit for t in tpos]
    tdec = {ab: (t1 * unit, t2 * unit) for ab, (t1, t2) in tdec.items()}

    def shown(margin: float) -> float:  # the margin of the document's own (unnormalised) conditions
        try:
            return math.ldexp(margin, e)
        except OverflowError:
            return math.copysign(math.inf, margin)

    if forms is None:
        return _piece_conditions(INTERVALS, n, P, tpos, tdec, rho2, As, cones, h, out, where, shown, memo)
    return _piece_conditions(FORMS, n, P, tpos, tdec, rho2, forms[0], forms[1], h, out, where, shown, memo,
                             forms[2] if len(forms) > 2 else None)


class Algebra(NamedTuple):
    """The operations the conditions of :func:`sector_conditions` are written in: midpoint-radius
    interval matrices (:data:`INTERVALS`, one environment, or a cell's box enclosure), or first-order
    forms over a cell tested at its vertices (:data:`FORMS`)."""

    point: Callable[[list[list[Fraction]]], Any]
    add: Callable[..., Any]
    scale: Callable[[Any, Fraction], Any]
    mul: Callable[[Any, Any], Any]
    transpose: Callable[[Any], Any]
    tidy: Callable[[Any], Any]
    positive_definite: Callable[[Any], tuple[bool, float]]


def _interval_positive_definite(M: Interval) -> tuple[bool, float]:
    return _pd_margin(_sym_interval(M))


def _piece_conditions(alg: Algebra, n: int, P: list, tpos: list, tdec: dict, rho2: Fraction, As: list, cones: list,
                      h: Fraction, out: Collector, where: str, shown: Any, memo: dict | None = None,
                      next_cones: list | None = None) -> int:
    """The conditions of :func:`sector_conditions` in the algebra ``alg`` (``P`` and the multipliers
    already normalised): positivity of every piece on its cone, decrease over every transition.
    ``next_cones``: the cones of the next sample's pieces when its maps may differ from this sample's
    (:func:`next_sample`), used in ``A_p^T C_b A_p``; default ``cones``."""
    half = n // 2
    count = 0
    for i in range(n):
        ok, margin = alg.positive_definite(alg.add(alg.point(P[i]), alg.scale(cones[i], -tpos[i])))
        count += 1
        out.condition(f"{where}positive {i}", "positive", ok, shown(margin),
                      f"{where}positive: P of piece {i} (previous {PIECE_NAMES[i // half]}, sector {i % half}) is not "
                      "positive definite on its cone")
    kept: dict = {} if memo is None else memo
    for (a, b), (t1, t2) in sorted(tdec.items()):
        p = a // half
        A = As[p]
        apa_key = ("apa", alg.point.__name__, p, b, tuple(x for row in P[b] for x in row))
        aea_key = ("aea", alg.point.__name__, p, b)
        if apa_key not in kept:
            kept[apa_key] = alg.tidy(alg.mul(alg.mul(alg.transpose(A), alg.point(P[b])), A))
        if aea_key not in kept:
            cone_b = cones[b] if next_cones is None else next_cones[b]
            kept[aea_key] = alg.tidy(alg.mul(alg.mul(alg.transpose(A), cone_b), A))
        M = alg.add(alg.scale(alg.point(P[a]), rho2), kept[apa_key], -1)
        M = alg.add(M, alg.scale(cones[a], -t1))
        M = alg.add(M, alg.scale(kept[aea_key], -t2))
        ok, margin = alg.positive_definite(M)
        count += 1
        out.condition(f"{where}decrease {a}->{b}", "decrease", ok, shown(margin) / safe_float(h),
                      f"{where}decrease: V does not decrease by rho^2 = 1 - 2 sigma T_s over the transition {a} -> {b}")
    return count


INTERVALS = Algebra(_exact, _add, _scale, interval_matmul, _transpose, tidy, _interval_positive_definite)
"""Midpoint-radius interval matrices, the positive-definite test on the symmetric part."""
FORMS = Algebra(_f_point, _f_add, _f_scale, _f_mul, _f_transpose, _f_tidy, vertex_positive_definite)
"""First-order forms over a cell, the positive-definite test at the cell's vertices."""

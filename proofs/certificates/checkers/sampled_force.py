"""The certified force bound of the sampled kinds (:mod:`proofs.certificates.checkers.force_bound`'s fields).

``sampled-piecewise-quadratic`` (and each certified cell of ``sampled-piecewise-quadratic-box``)
-----------------------------------------------------------------------------------------------
The certificate's function is ``V_k = w_k^T P_i w_k`` with ``w_k = S x_(k-1)`` (the state of the
PREVIOUS sample, ``x = (y - y*, v)``, ``S = diag(w_K, 1)``) and the piece ``i = (M_(k-1), sector of
u_k)`` (:mod:`proofs.certificates.issuers.sampled`); it proves ``V_(k+1) <= rho^2 V_k`` for ``k >= 1``
along every run in contact, so ``V_k <= V_1 = V(S x_0)`` for every ``k >= 1``. A run that starts at a
sample ``t_0`` in the initial set (:class:`~proofs.certificates.checkers.force_bound.InitialSet`: an
impact at the surface is the loop started at a sample with ``x_0 = x_e``, ``xdot_0`` in ``[0, v0]``)
therefore has ``V_1 <= L``, ``L`` the largest ``w^T P_i w`` over the initial box and over EVERY piece
(both previous modes: whichever mode ``M_0`` is held over the first sample -- the simulator's is
``m_min`` -- and whichever sector ``u_1`` lies in), computed exactly (:func:`box_quadratic_max`).

The force of eq. (15) is ``f = f* + k^T w`` with ``f* = K_e y*`` and ``k = (K_e / w_K, B_e)``. Between
the samples the held command's exact flow is ``x(t_(k-1) + s) = A_p(s) x_(k-1)`` for ``s`` in
``[0, T_s]`` (``p = M_(k-1)``, the piece's previous mode), so ``f(t_(k-1) + s) = f* + (A_p(s)^T k)^T w_k``
with ``w_k`` in the piece ``i``. The maps ``A_p(s)`` are enclosed over :data:`HOLD_PIECES` sub-intervals
of ``[0, T_s]`` (:func:`proofs.certificates.checkers.exact_sampled.enclosed_maps` with ``hold``: the
rigorous matrix exponential over an interval of time), which gives a box of rows ``c = A_p(s)^T k``
(``s = 0``, the sample itself, is in the first; ``exp(X s)`` on the ``j``-th is ``exp(X d)^j exp(X [0, d])``,
interval products of two enclosures). On the piece, ``w^T P_i w <= L`` and ``w^T C w >= 0`` for the piece's
cone ``C = H_p^T E H_p`` (every ``C`` of its enclosure is below ``C_c + r I``: Weyl), so for every
``tau >= 0`` with ``Q(tau) = P_i - tau (C_c + r I)`` positive definite, ``w^T Q(tau) w <= L`` there (the
S-procedure), and ``max{c^T w : w^T Q w <= L} = sqrt(L c^T Q^-1 c)``. ``c^T Q(tau)^-1 c`` is convex in
``tau`` and in ``c``: its largest value over the box of rows is at a vertex (computed exactly,
:func:`support_squared`), and ``tau`` is chosen near its least value for the samples' row ``k`` by a
deterministic search in Python floats (:func:`_float_tau`), the same ``tau`` for the rows between the
samples (any ``tau`` gives a valid bound, then computed exactly; the least value is the support over the
cone itself, the S-procedure being lossless for two quadratic forms in the plane). Hence::

    f <= f*_hi + sqrt(L max_(i, s, vertex) c^T Q_i^-1 c)

at every sample ``t_k``, ``k >= 0``, and between them, while the run stays in contact. The box kind
takes the largest of its cells' bounds, each from the cell's own function and scale, with ``K_e``,
``B_e`` (so ``y*``, ``f*`` and ``k``) as the cell's intervals; a ``partial`` box states none.

With ``mass_intervals`` (an arm's axis) the same holds: ``V`` is proved for every inertia sequence and
the flow is enclosed over the intervals too. With accelerometer noise (49) no bound is stated
(:data:`NOISE_REFUSAL`): the sector function's decrease holds for noise-free decisions only, and the
noise bound is an ultimate bound without a level through the initial set.

``sampled-feedforward-bound``
-----------------------------
``V(z) = z^T P z``, ``z = (y - y_mid, v)``, ``V_(k+1) <= lambda V_k + mu`` at every sample in contact from
``k = 0`` (law (56) reads ``v_0``), so ``V_k - level <= lambda^k (V_0 - level)`` and ``V_k <= max(V_0,
level)``; with ``V_0 <=`` the largest ``z^T P z`` over the initial box, ``f_k <= force_mid + sqrt(max(V_0,
level) k^T P^-1 k)``, ``k = (K_e, B_e)``, at the samples (between them not claimed).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from fractions import Fraction
from typing import Any

from hybrid.scenario import Scenario

from .checking import Rejected, frac, sqrt_bounds
from .force_common import (
    ForceBound,
    InitialSet,
    Interval,
    interval_add,
    interval_mul,
    interval_scale,
    rest_force,
    round_down,
    round_up,
)

__all__ = ["HOLD_PIECES", "box_quadratic_max", "support_squared", "sampled_force_bound", "sampled_box_force_bound",
           "band_force_bound", "sampled_refusal", "coverage", "NOISE_REFUSAL", "SAMPLED_STATEMENT",
           "SAMPLED_BOX_STATEMENT", "BAND_STATEMENT", "PARTIAL_REFUSAL"]

HOLD_PIECES = 16
"""The sub-intervals of ``[0, T_s]`` on which the flow between two samples is enclosed."""

Matrix = Sequence[Sequence[Fraction]]


def _quad(P: Matrix, w: Sequence[Fraction]) -> Fraction:
    return P[0][0] * w[0] * w[0] + 2 * P[0][1] * w[0] * w[1] + P[1][1] * w[1] * w[1]


def box_quadratic_max(P: Matrix, box: Sequence[Interval]) -> Fraction:
    """``max(0, max{w^T P w : w in box})`` exactly (``P`` symmetric, any sign): the largest of the values
    at the vertices and at the stationary points of the edges (a quadratic form has no other interior
    maximum than 0)."""
    (a0, a1), (b0, b1) = box
    best = Fraction(0)
    for w in ((a0, b0), (a0, b1), (a1, b0), (a1, b1)):
        best = max(best, _quad(P, w))
    # along an edge w0 fixed: d/dw1 = 2 (P01 w0 + P11 w1) = 0; w1 fixed: 2 (P00 w0 + P01 w1) = 0
    for w0 in (a0, a1):
        if P[1][1] != 0:
            w1 = -P[0][1] * w0 / P[1][1]
            if b0 < w1 < b1:
                best = max(best, _quad(P, (w0, w1)))
    for w1 in (b0, b1):
        if P[0][0] != 0:
            w0 = -P[0][1] * w1 / P[0][0]
            if a0 < w0 < a1:
                best = max(best, _quad(P, (w0, w1)))
    return best


def _positive_definite(Q: Matrix) -> bool:
    return Q[0][0] > 0 and Q[0][0] * Q[1][1] - Q[0][1] * Q[1][0] > 0


def support_squared(Q: Matrix, c: Sequence[Interval]) -> Fraction:
    """An upper bound of ``max{c^T Q^-1 c}`` over the box ``c`` (``Q`` positive definite): the exact
    largest value at the box's vertices (``c^T Q^-1 c`` is convex in ``c``), rounded up to 64 bits.
    ``sqrt(L c^T Q^-1 c)`` is ``max{c^T w : w^T Q w <= L}``."""
    # in integers over common denominators (the vertices share the denominator det): q = Q dq, v = c dc
    dq = math.lcm(Q[0][0].denominator, Q[0][1].denominator, Q[1][1].denominator)
    q0, q1, q2 = (int(x * dq) for x in (Q[0][0], Q[0][1], Q[1][1]))
    dc = math.lcm(*(x.denominator for pair in c for x in pair))
    a, b = [int(x * dc) for x in c[0]], [int(x * dc) for x in c[1]]
    top = max(q2 * x * x - 2 * q1 * x * y + q0 * y * y for x in a for y in b)
    # c^T Q^-1 c = (c^T adj(Q) c) / det(Q) = (top / dc^2 / dq) / ((q0 q2 - q1^2) / dq^2)
    return round_up(Fraction(max(top, 0) * dq, dc * dc * (q0 * q2 - q1 * q1)))


Form = tuple[Matrix, Matrix, Fraction, Fraction, tuple[float, ...]]
"""A piece's ``(P, C, r, tau_0, floats)``: see :func:`_cone_form`."""


def _cone_form(i: int, P: Matrix, t: Fraction, cone: Any) -> Form:
    """``(P_i, C, r, tau_0, floats)`` of a piece: ``C + r I`` above (Loewner) every cone matrix of the
    enclosure ``{w^T C' w >= 0}`` (its centre rounded to short rationals, ``r`` a Frobenius bound of its
    radius plus twice the rounding error: Weyl and Gershgorin), a multiplier ``tau_0`` at which ``Q(tau) =
    P - tau (C + r I)`` is positive definite (0 when ``P`` is, else the positivity condition's ``t_i``;
    Rejected if neither), and the floats of ``P`` and ``C + r I`` for :func:`_float_tau`."""
    Cc, Cr = cone
    centre = (Cc[0][0], (Cc[0][1] + Cc[1][0]) / 2, Cc[1][1])
    short = [round_down(x) for x in centre]
    e = max(abs(x - y) for x, y in zip(centre, short, strict=True))
    r = round_up(sqrt_bounds(sum((x * x for row in Cr for x in row), Fraction(0)))[1] + 2 * e)
    C = ((short[0], short[1]), (short[1], short[2]))
    floats = (float(P[0][0]), float(P[0][1]), float(P[1][1]), float(C[0][0] + r), float(C[0][1]), float(C[1][1] + r))
    for tau in (Fraction(0), t):
        if _positive_definite(_lowered(P, C, r, tau)):
            return P, C, r, tau, floats
    raise Rejected(f"pieces[{i}]: neither P nor P - t C (on the cone's enclosure) is positive definite: no ellipse "
                   "holds the piece's level set")


def _lowered(P: Matrix, C: Matrix, r: Fraction, tau: Fraction) -> Matrix:
    """``P - tau (C + r I)`` rounded down in the Loewner order to about 64 bits: below ``P - tau C'`` for every
    cone matrix ``C'`` of the enclosure (Weyl), so ``w^T Q w <= w^T P w`` on the cone ``w^T C' w >= 0``
    (``tau >= 0``). The entries are rounded to nearby short rationals and ``2 e I`` subtracted, ``e`` the
    largest rounding error (the error matrix's eigenvalues are within ``2 e``: Gershgorin)."""
    exact = (P[0][0] - tau * (C[0][0] + r), P[0][1] - tau * C[0][1], P[1][1] - tau * (C[1][1] + r))
    short = [round_down(x) for x in exact]
    e = max(abs(x - y) for x, y in zip(exact, short, strict=True))
    e = round_up(2 * e) if e else e
    return ((short[0] - e, short[1]), (short[1], short[2] - e))


def _float_tau(form: Form, c: Sequence[Interval]) -> Fraction:
    """A multiplier ``tau`` that nearly minimises the largest ``c^T Q(tau)^-1 c`` over the vertices of ``c``
    (golden section in Python floats, correctly rounded per operation: the checker finds the same number).
    ``c^T Q(tau)^-1 c`` is convex in ``tau`` (the matrix-fractional function of an affine matrix), and its
    least value is the support over the cone exactly (the S-procedure is lossless for two quadratic forms in
    the plane); any ``tau`` gives a valid bound, which is then computed exactly."""
    tau0 = form[3]
    p0, p1, p2, d0, d1, d2 = form[4]
    vertices = [(float(a), float(b)) for a in c[0] for b in c[1]]

    def phi(tau: float) -> float:
        q0, q1, q2 = p0 - tau * d0, p1 - tau * d1, p2 - tau * d2
        det = q0 * q2 - q1 * q1
        if not (q0 > 0 and det > 0):
            return math.inf
        return max((q2 * a * a - 2 * q1 * a * b + q0 * b * b) / det for a, b in vertices)

    # the domain {Q(tau) > 0} is an interval containing tau0: it ends at q0 = 0 or at the root of
    # det Q(tau) = det P - tau (p0 d2 + p2 d0 - 2 p1 d1) + tau^2 (d0 d2 - d1^2) above tau0
    if not math.isfinite(phi(float(tau0))):
        return tau0
    ends = [p0 / d0] if d0 > 0 else []
    qa, qb, qc = d0 * d2 - d1 * d1, -(p0 * d2 + p2 * d0 - 2 * p1 * d1), p0 * p2 - p1 * p1
    if qa != 0:
        disc = qb * qb - 4 * qa * qc
        if disc >= 0:
            ends += [x for x in ((-qb - math.sqrt(disc)) / (2 * qa), (-qb + math.sqrt(disc)) / (2 * qa))
                     if x > tau0]
    elif qb != 0:
        ends += [x for x in (-qc / qb,) if x > tau0]
    above = [x for x in ends if x > tau0]
    lo = (1 - 1e-9) * min(above) if above else 1e6 * max(1.0, float(tau0), abs(p0) + abs(p2))
    a, b = float(tau0), lo
    g = (math.sqrt(5.0) - 1) / 2
    x1, x2 = b - g * (b - a), a + g * (b - a)
    f1, f2 = phi(x1), phi(x2)
    for _ in range(32):
        if f1 <= f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - g * (b - a)
            f1 = phi(x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + g * (b - a)
            f2 = phi(x2)
    best = x1 if f1 <= f2 else x2
    return Fraction(best) if phi(best) <= phi(float(tau0)) else tau0


def cone_matrix(form: Form, c: Sequence[Interval]) -> Matrix:
    """``Q(tau)`` of a piece at the multiplier of :func:`_float_tau` for the rows ``c`` (or at ``tau_0``
    should it not be positive definite there, tested exactly)."""
    P, C, r, tau0, _ = form
    Q = _lowered(P, C, r, _float_tau(form, c))
    return Q if _positive_definite(Q) else _lowered(P, C, r, tau0)


def cone_support_squared(form: Form, c: Sequence[Interval]) -> Fraction:
    """An upper bound of ``max{(c^T w)^2 : w^T P w <= 1, w in the piece's cone}`` over the box ``c``:
    :func:`support_squared` of :func:`cone_matrix`."""
    return support_squared(cone_matrix(form, c), c)


def _normalised(P: list, multipliers: list) -> tuple[list, list]:
    """``P`` and the multipliers divided by the largest ``|P|`` entry, exactly: the bound is a function of
    ``V`` up to its scale (``L`` and ``c^T Q^-1 c`` scale inversely), and the same document scaled by any
    factor gives the same numbers to the last digit (the roundings and the float search see the same
    values)."""
    top = max(abs(x) for Pi in P for row in Pi for x in row)
    if not top > 0:
        raise Rejected("pieces: every P is zero")
    return ([[[x / top for x in row] for row in Pi] for Pi in P], [t / top for t in multipliers])


def _env(scenario: Scenario, cell: Any) -> tuple[Interval, Interval]:
    if cell is None:
        ke, be = Fraction(scenario.environment.stiffness), Fraction(scenario.environment.damping)
        return (ke, ke), (be, be)
    return cell


def _hold_rows(scenario: Scenario, cell: Any, masses: Any, Ke: Interval, Be: Interval, w: Fraction
               ) -> list[list[tuple[Interval, Interval]]]:
    """Per mode (0 m_max, 1 m_min), the boxes of ``c = A_p(s)^T k``, ``k = (K_e / w_K, B_e)``, over each of the
    :data:`HOLD_PIECES` sub-intervals of ``[0, T_s]`` (scaled coordinates)."""
    from .exact_sampled import enclosed_maps, interval_matmul, step_exponential, tidy

    d = 1 / (Fraction(scenario.sampling.rate) * HOLD_PIECES)
    k = (interval_scale(Ke, 1 / w), Be)
    rows: list[list[tuple[Interval, Interval]]] = [[], []]
    # exp(X s) for s in [j d, (j + 1) d] is exp(X d)^j exp(X [0, d]): two enclosures and interval products
    step, start = step_exponential(scenario, cell, masses, (d, d)), step_exponential(scenario, cell, masses, (0, d))
    power = None
    for _ in range(HOLD_PIECES):
        E = start if power is None else tidy(interval_matmul(power, start))
        As, _, _, _ = enclosed_maps(scenario, cell, masses, exponential=E)
        power = step if power is None else tidy(interval_matmul(power, step))
        for p, (C, R) in enumerate(As):
            col = []
            for m in range(2):  # c_m = sum_n k_n A[n][m]
                total = (Fraction(0), Fraction(0))
                for n in range(2):
                    total = interval_add(total, interval_mul(k[n], (C[n][m] - R[n][m], C[n][m] + R[n][m])))
                col.append(total)
            rows[p].append((col[0], col[1]))
    return rows


def _part_bound(part: Mapping[str, Any], scenario: Scenario, initial: InitialSet, cell: Any, masses: Any,
                w: Fraction) -> tuple[Fraction, Fraction]:
    """``(bound, bound at the samples alone)`` of one sector function (the document, or a cell of a box)."""
    from .exact_sampled import enclosed_maps, h_rows, parse_rays, parse_sector_pieces, sector_cones

    imp, env = scenario.impedance, scenario.environment
    n, rays = parse_rays(part)
    P, tpos, _ = parse_sector_pieces(part, n)
    P, tpos = _normalised(P, tpos)
    As, _, _, Cs = enclosed_maps(scenario, cell, masses)
    forms = [_cone_form(i, Pi, t, cone) for i, (Pi, t, cone)
             in enumerate(zip(P, tpos, sector_cones(n, rays, h_rows(As, Cs)), strict=True))]
    Ke, Be = _env(scenario, cell)
    Kd, xe = Fraction(imp.stiffness), Fraction(env.surface)
    p = Fraction(imp.feedforward) - Kd * xe
    # y* = p / (K_d + K_e), monotone in K_e; the initial states in scaled coordinates w = (w_K (y0 - y*), v0)
    ends = (p / (Kd + Ke[0]), p / (Kd + Ke[1]))
    star = (min(ends), max(ends))
    y0 = (initial.position[0] - xe, initial.position[1] - xe)
    w0 = (round_down(w * (y0[0] - star[1])), round_up(w * (y0[1] - star[0])))
    level = max(box_quadratic_max(Pi, (w0, initial.velocity)) for Pi in P)
    half = n // 2
    rows = _hold_rows(scenario, cell, masses, Ke, Be, w)
    k = (interval_scale(Ke, 1 / w), Be)
    Qs = [cone_matrix(f, k) for f in forms]  # tau for the samples' row, used for the rows between them too
    at_samples = max(support_squared(Q, k) for Q in Qs)
    between = max(support_squared(Q, c) for i, Q in enumerate(Qs) for c in rows[i // half])
    rest = rest_force(Ke, Kd, p)[1]

    def total(s: Fraction) -> Fraction:
        return round_up(rest + sqrt_bounds(round_up(level * s))[1])

    return total(max(between, at_samples)), total(at_samples)


NOISE_REFUSAL = ("no force bound: with accelerometer noise (49) the sector function decreases for noise-free "
                 "decisions only, and the noise bound is an ultimate bound with no level through the initial set "
                 "(not claimed)")
PARTIAL_REFUSAL = ("no force bound: the box is certified in part only (a partial document); the cells that are not "
                   "certified bound nothing")
SAMPLED_STATEMENT = (
    "f = K_e (x - x_e) + B_e xdot <= force_bound at every sample t_k, k >= 0, and between the samples, along every run "
    "of the sampled loop in contact that starts at a sample t_0 in the initial set (an impact at a sample instant), "
    "whichever mode M_0 is held over the first sample: V_k <= V_1 for k >= 1 (V the certified discrete-time "
    "piecewise-quadratic function of w_k = S x_(k-1), so V_1 = V(S x_0)), V_1 <= L = the largest w^T P w over the "
    "initial set and every piece, and force_bound >= f* + sqrt(L c^T Q^-1 c) for every piece (Q = P - tau (C + r I) "
    "on the piece's cone w^T C w >= 0 by the S-procedure, tau >= 0) and every row c = A_p(s)^T k of the held "
    "command's exact flow over s in [0, T_s] (enclosed on 16 sub-intervals)")
SAMPLED_BOX_STATEMENT = SAMPLED_STATEMENT + (", for every constant environment of the box: the largest of the cells' "
                                             "bounds, each from the cell's own function over its K_e and B_e")
BAND_STATEMENT = (
    "f = K_e (x - x_e) + B_e xdot <= force_bound at every sample t_k, k >= 0, of every run of the sampled loop that "
    "starts at a sample t_0 in the initial set: V_k <= max(V_0, level) (V_k - level <= lambda^k (V_0 - level)), "
    "V_0 <= the largest z^T P z over the initial set, and force_bound >= force_mid + sqrt(max(V_0, level) k^T P^-1 "
    "k), k = (K_e, B_e); at the samples only (between them not claimed)")
IN_CONTACT = "; while the run stays in contact (what follows a contact loss is not claimed)"


def sampled_refusal(doc: Mapping[str, Any], scenario: Scenario) -> str | None:
    """Why a sampled document of a force kind states no bound (``None``: it states one)."""
    if doc.get("status") == "partial":
        return PARTIAL_REFUSAL
    if doc.get("kind") == "sampled-piecewise-quadratic" and scenario.noise is not None:
        return NOISE_REFUSAL
    return None


def sampled_force_bound(doc: Mapping[str, Any], scenario: Scenario, initial: InitialSet) -> ForceBound:
    """The bound of a verified ``sampled-piecewise-quadratic`` document (module docstring)."""
    from .exact_sampled import parse_mass_intervals, scale_of

    bound, samples = _part_bound(doc, scenario, initial, None, parse_mass_intervals(doc.get("mass_intervals")),
                                 Fraction(scale_of(scenario)))
    return ForceBound(bound, samples, HOLD_PIECES)


def sampled_box_force_bound(doc: Mapping[str, Any], scenario: Scenario, initial: InitialSet) -> ForceBound:
    """The bound of a verified, wholly certified ``sampled-piecewise-quadratic-box`` document: the largest
    of its cells' (module docstring)."""
    from .exact_sampled import cell_scale
    from .exact_sampled_box import cell_bounds

    best = samples = Fraction(0)
    for cell in doc["cells"]:
        bounds = cell_bounds(cell, "")
        b, s = _part_bound(cell, scenario, initial, bounds, None, Fraction(cell_scale(scenario, bounds[0][0])))
        best, samples = max(best, b), max(samples, s)
    return ForceBound(best, samples, HOLD_PIECES * len(doc["cells"]))


def band_force_bound(doc: Mapping[str, Any], scenario: Scenario, initial: InitialSet) -> ForceBound:
    """The bound of a verified ``sampled-feedforward-bound`` document, at the samples (module docstring)."""
    env, imp, law = scenario.environment, scenario.impedance, scenario.feedforward_law
    ke, be, kd, xe = (Fraction(env.stiffness), Fraction(env.damping), Fraction(imp.stiffness),
                      Fraction(env.surface))
    y_mid = ((Fraction(law.ff_min) + Fraction(law.ff_max)) / 2 - kd * xe) / (kd + ke)
    (P,), (level,) = _normalised([[[frac(x) for x in row] for row in doc["P"]]], [frac(doc["level"])])
    z0 = (initial.position[0] - xe - y_mid, initial.position[1] - xe - y_mid)
    v0 = box_quadratic_max(P, (z0, initial.velocity))
    s = support_squared(P, ((ke, ke), (be, be)))
    bound = round_up(ke * y_mid + sqrt_bounds(round_up(max(v0, level) * s))[1])
    return ForceBound(bound, bound, 1)


def coverage(kind: str) -> str:
    """Where a sampled kind's bound holds along the run, in words (the summaries' and ``verify``'s clause)."""
    where = "at the samples only" if kind == "sampled-feedforward-bound" else "at the samples and between them"
    return f"the loop started at a sample in the set, {where}"


def statement(kind: str) -> str:
    """The statement of a sampled kind's bound (with its contact clause)."""
    from .scope import SAMPLED_FEEDFORWARD_BOUND, SAMPLED_PIECEWISE_QUADRATIC_BOX

    text = {SAMPLED_FEEDFORWARD_BOUND: BAND_STATEMENT,
            SAMPLED_PIECEWISE_QUADRATIC_BOX: SAMPLED_BOX_STATEMENT}.get(kind, SAMPLED_STATEMENT)
    return text + IN_CONTACT

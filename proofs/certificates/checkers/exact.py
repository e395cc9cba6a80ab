"""The model-bound checker of the ideal loop's piecewise-quadratic certificate, in exact rational
arithmetic, with no solver.

:func:`check_piecewise_quadratic` (called by :func:`proofs.certificates.checkers.verify.verify_certificate` with the
whole document written by ``impswitch certify``) trusts none of the problem data it carries. It
**rebuilds** from the model:

* the scenario and the environment box (from the document's ``scenario`` and
  ``environment_box``, validated like a scenario file) and what certificate covers them
  (:func:`proofs.certificates.checkers.scope.certificate_scope`);
* ``m_min`` and ``m_max`` from the mass law (or the constant mass);
* the normalised-damping range ``zeta = (B_d + B_e) / (2 sqrt((K_d + K_e) m_min))`` of the box,
  which the document's rational interval must enclose (decided without a square root:
  ``4 zeta_lo^2 K_hi m_min <= B_lo^2`` and ``4 zeta_hi^2 K_lo m_min >= B_hi^2``);
* the mode matrices ``A(M, zeta) = [[0, 1], [-m_min/M, -2 zeta m_min/M]]`` at the ends of the
  zeta interval, the mode of every sector (``m_max`` where ``xdot xddot > 0``, law 39);
* the sectors: consecutive, each opening in ``(0, pi)``, together turning once around the
  origin, the four switching rays (the axes ``xdot = 0`` and ``xddot = 0``) among their rays;
* the switching rays with the sectors before and after them in the direction of the flow
  (clockwise) and the jump ``J = diag(1, M_before / M_after)`` on ``xdot = 0`` (``M xddot`` is
  continuous), ``J = I`` on ``xddot = 0``; the internal rays with the two sectors they join;
* the physical rate: ``alpha sqrt((K_d + K_e,lo) / m_min)`` as a rational bound rounded toward
  zero (:func:`rate_lower_bound`); the document's float ``alpha`` may not exceed it.

Anything missing, extra or different in the document is a failure naming it. Then every
condition is checked with :class:`fractions.Fraction`:

* ``positive``   ``P_s - mu_s E_s`` is positive definite (leading minors), ``mu_s >= 0``;
* ``decrease``   ``-(A^T P_s + P_s A + 2 alpha P_s) - lambda E_s`` is positive semidefinite for
  every rebuilt vertex matrix ``A`` of the sector's mode, ``lambda >= 0``;
* ``boundary``   ``r^T P_before r - (J r)^T P_after (J r) >= 0`` on every switching ray;
* ``continuity`` ``r^T P_j r = r^T P_k r`` on every internal ray (exact equality);

where ``E_s = (n1 n2^T + n2 n1^T) / 2`` is the S-procedure matrix of the cone ``s`` between
its rays ``r1, r2`` (``n1 = (-r1_y, r1_x)``, ``n2 = (r2_y, -r2_x)``), so ``z^T E_s z >= 0`` on it.
Together: ``V(t) <= V(0) exp(-2 alpha w_K t)`` along every solution of the contact dynamics,
for every constant environment of the box (see :mod:`proofs.certificates.issuers.search` for why the ends of
the zeta interval suffice). On a switching ray ``V`` has two values, before and after the switch;
``V`` there is the one before (the larger: the boundary condition), so a start on a surface, such
as an impact from rest, is covered too.

Every other field the document states (status, covers, scope, coordinates, the float copies,
the rational rate bound, the exact rate of the half-cycle map, the margins, the exact check, the
common-quadratic verdict) is rebuilt and compared; only :data:`INFORMATIONAL` fields,
which record how the certificate was produced, are not. Input is bounded before this checker
runs (:func:`proofs.certificates.checkers.checking.check_bounds`: integers of at most
:data:`proofs.certificates.checkers.checking.MAX_BITS`
bits, finite floats, texts of at most :data:`proofs.certificates.checkers.checking.MAX_TEXT` characters): rationals are
plain ``p/q`` strings of at most :data:`MAX_DIGITS` characters (``Fraction("1e-10000000")`` alone
takes minutes), at most :data:`MAX_SECTORS` sectors, and :func:`parse_document` refuses repeated
keys and non-finite constants. Numbers compare by value (``alpha_lower_bound`` ``"2p/2q"`` is
``"p/q"``; a count ``8.0`` is 8, :func:`proofs.certificates.checkers.checking.integer`), and the float margins, which
are
information, are computed without overflow (:func:`_min_eig`).

The same function check (:func:`check_pwq_function`) re-checks the rate toward the band of the
band certificates (``rate_to_band``, :data:`BAND_RATE`); their energy argument is checked by
:mod:`proofs.certificates.checkers.exact_energy`, the sampled-data loop's certificate by
:mod:`proofs.certificates.checkers.exact_sampled`, and
:func:`proofs.certificates.checkers.verify.verify_certificate` dispatches on the kind.

This module imports only the standard library and :mod:`hybrid.scenario` (numpy), so that
``impswitch verify`` re-checks a stored certificate in well under a second.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from fractions import Fraction
from typing import Any

from hybrid.scenario import EnvironmentBox, Scenario

from .checking import (
    MAX_DIGITS,
    CertificateFormatError,
    Collector,
    ExactCheck,
    Rejected,
    check_common_fields,
    check_keys,
    close,
    differences,
    float_toward_zero,
    frac,
    index_in,
    integer,
    json_equal,
    min_eigenvalue,
    rate_lower_bound,
    safe_float,
    sqrt_bounds,
)

__all__ = ["Matrix", "frac", "frac_matrix", "cone_matrix", "is_positive_definite", "is_positive_semidefinite",
           "ExactCheck", "CertificateFormatError", "check_lyapunov", "sqrt_bounds", "MAX_DIGITS",
           "zeta_enclosure", "encloses_zeta", "rate_lower_bound", "float_toward_zero", "masses",
           "mode_matrix", "contact_intervals", "shorten_narendra", "is_common_quadratic",
           "analytic_cqlf_verdict", "cqlf_verdict", "cqlf_oracle", "COORDINATES", "check_piecewise_quadratic",
           "covers_piecewise_quadratic", "PWQ_KEYS", "INFORMATIONAL", "DEFAULT_SECTORS", "MAX_SECTORS",
           "PWQ_FUNCTION_KEYS", "check_pwq_function", "covers_pwq_function", "check_band_rate", "BAND_RATE",
           "NO_BAND_RATE", "BAND_INFORMATIONAL", "NO_RATE_NOTES", "is_no_rate_note"]

Matrix = tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]
Ray = tuple[Fraction, Fraction]

_AXES: tuple[Ray, ...] = tuple((Fraction(a), Fraction(b)) for a, b in ((1, 0), (0, 1), (-1, 0), (0, -1)))
_SECTOR_KEYS = {"rays", "mode", "P", "P_float", "mu", "vertices", "lambda"}
_BOUNDARY_KEYS = {"ray", "before", "after", "J"}
_CONTINUITY_KEYS = {"ray", "left", "right"}
_LYAPUNOV_KEYS = {"alpha", "sectors", "boundaries", "continuity"}
MAX_SECTORS = 128  # as `impswitch certify --sectors` allows
DEFAULT_SECTORS = 40
"""The default number of sectors: with the adaptive rays at least 90 % of the exact rate for every
``m_max / m_min <= 50`` and ``zeta <= 2`` (32 sectors reach 88 % at ``mu = 50, zeta = 0.99``;
``benchmarks/bench_certify.py``)."""
MAX_COST = 150_000_000  # sum over the sectors' rationals of len^2: the exact arithmetic's cost, about 1.5 s
COORDINATES = ("w_K = sqrt((K_d + K_e) / m_min), tau = w_K t, y = (xdot, xddot / w_K); "
               "dy/dtau = A(mode, zeta) y with A(M, zeta) = [[0, 1], [-m_min/M, -2 zeta m_min/M]], "
               "zeta = (B_d + B_e) / (2 sqrt((K_d + K_e) m_min)); V(y) = y^T P_s y on sector s")
"""The coordinates of a piecewise-quadratic certificate, as its document states them."""


# -- exact numbers ---------------------------------------------------------------------------
def frac_matrix(rows: Any) -> Matrix:
    """A 2x2 matrix of :class:`Fraction` from nested lists of numbers or ``"p/q"`` strings."""
    if not (isinstance(rows, Sequence) and len(rows) == 2
            and all(isinstance(r, Sequence) and not isinstance(r, str) and len(r) == 2 for r in rows)):
        raise TypeError("expected a 2x2 matrix [[a, b], [c, d]]")
    (a, b), (c, d) = rows
    return (frac(a), frac(b)), (frac(c), frac(d))


def _ray(value: Any) -> Ray:
    if not (isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 2):
        raise TypeError("expected a ray [x, y]")
    r = (frac(value[0]), frac(value[1]))
    if r == (0, 0):
        raise TypeError("expected a non-zero ray, got [0, 0]")
    return r


def _mul(A: Matrix, B: Matrix) -> Matrix:
    return tuple(tuple(sum(A[i][k] * B[k][j] for k in range(2)) for j in range(2)) for i in range(2))  # type: ignore[return-value]


def _t(A: Matrix) -> Matrix:
    return (A[0][0], A[1][0]), (A[0][1], A[1][1])


def _add(*ms: tuple[Fraction, Matrix]) -> Matrix:
    return tuple(tuple(sum(c * m[i][j] for c, m in ms) for j in range(2)) for i in range(2))  # type: ignore[return-value]


def _quad(P: Matrix, r: Sequence[Fraction]) -> Fraction:
    return sum(r[i] * P[i][j] * r[j] for i in range(2) for j in range(2))


def _cross(a: Ray, b: Ray) -> Fraction:
    return a[0] * b[1] - a[1] * b[0]


def _same_direction(a: Ray, b: Ray) -> bool:
    return _cross(a, b) == 0 and a[0] * b[0] + a[1] * b[1] > 0


def _half_turn(r: Ray) -> int:
    """0 for angles in [0, pi), 1 for [pi, 2 pi): with the cross product, an exact angular order."""
    return 0 if r[1] > 0 or (r[1] == 0 and r[0] > 0) else 1


def _angle_before(a: Ray, b: Ray) -> bool:
    """``angle(a) < angle(b)`` in ``[0, 2 pi)``, exactly."""
    ha, hb = _half_turn(a), _half_turn(b)
    return ha < hb or (ha == hb and _cross(a, b) > 0)


def cone_matrix(r1: Sequence[Fraction], r2: Sequence[Fraction]) -> Matrix:
    """``E`` with ``z^T E z = (n1 . z)(n2 . z) >= 0`` on the cone from ``r1`` to ``r2``."""
    n1 = (-r1[1], r1[0])
    n2 = (r2[1], -r2[0])
    half = Fraction(1, 2)
    return ((n1[0] * n2[0], half * (n1[0] * n2[1] + n1[1] * n2[0])),
            (half * (n1[0] * n2[1] + n1[1] * n2[0]), n1[1] * n2[1]))


def is_positive_definite(M: Matrix) -> bool:
    """Exact test of a symmetric 2x2 rational matrix (leading principal minors)."""
    return M[0][1] == M[1][0] and M[0][0] > 0 and M[0][0] * M[1][1] - M[0][1] * M[1][0] > 0


def is_positive_semidefinite(M: Matrix) -> bool:
    """Exact test of a symmetric 2x2 rational matrix (all principal minors >= 0)."""
    return M[0][1] == M[1][0] and M[0][0] >= 0 and M[1][1] >= 0 and M[0][0] * M[1][1] - M[0][1] * M[1][0] >= 0


def _min_eig(M: Matrix) -> float:
    """The smallest eigenvalue of a symmetric 2x2 matrix, as a float (information: a margin;
    :func:`proofs.certificates.checkers.checking.min_eigenvalue`: no overflow, no cancellation)."""
    return min_eigenvalue(M[0][0], M[0][1], M[1][1])


def contact_intervals(scenario: Scenario, box: EnvironmentBox) -> tuple[tuple[Fraction, Fraction],
                                                                          tuple[Fraction, Fraction]]:
    """``K = K_d + K_e`` and ``B = B_d + B_e`` over the box, added exactly (no float rounding)."""
    imp = scenario.impedance
    Kd, Bd = Fraction(imp.stiffness), Fraction(imp.damping)
    return ((Kd + Fraction(box.stiffness[0]), Kd + Fraction(box.stiffness[1])),
            (Bd + Fraction(box.damping[0]), Bd + Fraction(box.damping[1])))


def zeta_enclosure(stiffness: tuple[Fraction | float, Fraction | float],
                   damping: tuple[Fraction | float, Fraction | float],
                   m_min: float | Fraction) -> tuple[Fraction, Fraction]:
    """A rational interval that encloses ``B / (2 sqrt(K m_min))`` for every ``K`` in
    ``stiffness`` (> 0) and ``B`` in ``damping`` (>= 0), rounded outwards (relative 1e-12)."""
    m = Fraction(m_min)
    (K_lo, K_hi), (B_lo, B_hi) = (Fraction(k) for k in stiffness), (Fraction(b) for b in damping)
    if not K_lo > 0:
        raise ValueError("stiffness: expected K_d + K_e > 0 for a contact certificate")
    _, hi_root = sqrt_bounds(K_hi * m)
    lo_root, _ = sqrt_bounds(K_lo * m)
    lo, hi = B_lo / (2 * hi_root), B_hi / (2 * lo_root)
    return _round(lo, down=True), _round(hi, down=False)


def _round(x: Fraction, down: bool) -> Fraction:
    """``x >= 0`` rounded to about 13 significant decimals, down (``down``) or up."""
    if x == 0:
        return x
    bits = abs(x.numerator).bit_length() - x.denominator.bit_length()  # log2 |x| within 1
    exponent = bits * 30103 // 100000 - 13
    scale = Fraction(10) ** -exponent
    return Fraction(math.floor(x * scale) if down else math.ceil(x * scale)) / scale


def encloses_zeta(zeta: tuple[Fraction, Fraction], stiffness: tuple[Fraction | float, Fraction | float],
                  damping: tuple[Fraction | float, Fraction | float], m_min: float | Fraction) -> bool:
    """Exactly: ``zeta[0] <= B_lo / (2 sqrt(K_hi m)) and zeta[1] >= B_hi / (2 sqrt(K_lo m))``
    (squared, no square root)."""
    m = Fraction(m_min)
    (K_lo, K_hi), (B_lo, B_hi) = (Fraction(k) for k in stiffness), (Fraction(b) for b in damping)
    low_ok = zeta[0] <= 0 or 4 * zeta[0] ** 2 * K_hi * m <= B_lo**2
    high_ok = zeta[1] >= 0 and 4 * zeta[1] ** 2 * K_lo * m >= B_hi**2
    return low_ok and high_ok and zeta[0] <= zeta[1]


def masses(scenario: Scenario) -> tuple[float, float]:
    """``(m_min, m_max)`` of law (39), or the constant mass twice."""
    law = scenario.mass_law
    return (law.m_min, law.m_max) if law else (scenario.impedance.mass, scenario.impedance.mass)


def mode_matrix(m_min: Fraction, mass: Fraction, zeta: Fraction) -> Matrix:
    """``A(M, zeta) = [[0, 1], [-m_min/M, -2 zeta m_min/M]]``: the contact flow in normalised time."""
    r = m_min / mass
    return (Fraction(0), Fraction(1)), (-r, -2 * zeta * r)


# -- common quadratic Lyapunov functions, exactly ---------------------------------------------
def _has_negative_real_eigenvalue(M: Matrix) -> bool:
    """Exactly, for a rational 2x2 matrix: real roots of ``s^2 - tr s + det`` with one below 0."""
    tr, det = M[0][0] + M[1][1], M[0][0] * M[1][1] - M[0][1] * M[1][0]
    return tr * tr - 4 * det >= 0 and (det < 0 or tr < 0)


def _inverse(A: Matrix) -> Matrix:
    det = A[0][0] * A[1][1] - A[0][1] * A[1][0]
    return (A[1][1] / det, -A[0][1] / det), (-A[1][0] / det, A[0][0] / det)


def shorten_narendra(A1: Any, A2: Any) -> bool:
    """Shorten-Narendra: two Hurwitz 2x2 matrices have a common quadratic Lyapunov function iff
    ``A1 A2`` and ``A1 A2^{-1}`` have no negative real eigenvalue. Decided in rational
    arithmetic on the exact values of the entries (floats are taken as their binary values).

    See Also
    --------
    proofs.search_cqlf : Uses it on each pair of modes.

    Examples
    --------
    >>> from proofs import shorten_narendra
    >>> A = [[0, 1], [-1, -1]]
    >>> shorten_narendra(A, A)
    True
    >>> shorten_narendra([[0, 1], [-1, -0.01]], [[0, 1], [-100, -0.01]])  # light damping, far apart
    False
    """
    M1, M2 = (tuple(tuple(x if isinstance(x, Fraction) else frac(float(x)) for x in row) for row in A)
              for A in (A1, A2))
    return not any(_has_negative_real_eigenvalue(M) for M in (_mul(M1, M2), _mul(M1, _inverse(M2))))


def is_common_quadratic(P: Matrix, matrices: Sequence[Matrix]) -> bool:
    """``P > 0`` and ``-(A^T P + P A) > 0`` for every ``A``, exactly."""
    if not is_positive_definite(P):
        return False
    for A in matrices:
        L = _add((Fraction(1), _mul(_t(A), P)), (Fraction(1), _mul(P, A)))
        if not is_positive_definite(_add((Fraction(-1), L))):
            return False
    return True


def analytic_cqlf_verdict(m_min: Fraction, m_max: Fraction, zeta: tuple[Fraction, Fraction]
                          ) -> tuple[str, list[bool]]:
    """Exact Shorten-Narendra on each pair ``(A(m_max, z), A(m_min, z))`` at the zeta ends: ``none``
    if a pair has no common function, ``exists`` if the only pair has one, else ``undecided``."""
    zetas = list(dict.fromkeys(zeta))
    pairs = [shorten_narendra(mode_matrix(m_min, m_max, z), mode_matrix(m_min, m_min, z)) for z in zetas]
    if not all(pairs):
        return "none", pairs
    return ("exists" if len(pairs) == 1 or m_min == m_max else "undecided"), pairs


def cqlf_verdict(sdp: str, analytic: str) -> str:
    """``exists`` only from an exactly checked SDP solution or the exact test, ``none`` only from the
    exact test (an SDP margin below zero is a solver's number, not a proof); a disagreement, or
    nothing decisive, is ``undecided``."""
    proved = {v for v in ({"exists"} & {sdp}) | ({analytic} - {"undecided"})}
    return proved.pop() if len(proved) == 1 else "undecided"


def cqlf_oracle(m_min: Fraction, m_max: Fraction, zeta_lo: Fraction) -> dict[str, Any]:
    """The normalized oracle ``mu = m_max/m_min`` against ``(1 + 2 zeta)^2`` at the worst vertex,
    with the relation that holds."""
    mu, bound = m_max / m_min, (1 + 2 * zeta_lo) ** 2
    relation = "<" if mu < bound else ">="
    return {"mu": float(mu), "zeta": float(zeta_lo), "bound": float(bound),
            "oracle": f"normalized oracle at the worst vertex: mu = m_max/m_min = {float(mu):.6g} {relation} "
                      f"(1 + 2 zeta)^2 = {float(bound):.6g}"}


# -- the piecewise-quadratic function ----------------------------------------------------------
def check_lyapunov(lyapunov: Any, m_min: Fraction, m_max: Fraction, zeta: tuple[Fraction, Fraction]
                   ) -> ExactCheck:
    """Rebuild the structure of a piecewise-quadratic certificate from the model data and check it.

    Parameters
    ----------
    lyapunov
        The ``"lyapunov"`` part of a certificate document.
    m_min, m_max
        The masses of law (39) (equal: no switching).
    zeta
        The normalised-damping interval the certificate must hold on (its ends are the vertices).

    Returns
    -------
    ExactCheck
        ``ok`` when the document's sectors, rays, jumps, vertex matrices and sector pairs are the
        rebuilt ones and every condition holds exactly.
    """
    out = Collector()
    try:
        _check_lyapunov(lyapunov, Fraction(m_min), Fraction(m_max), zeta, out)
    except (TypeError, KeyError, Rejected) as err:
        out.fail(f"lyapunov: {err}")
    return ExactCheck(not out.failures, len(out.conditions), tuple(out.failures), out.margins, tuple(out.conditions))


def _check_lyapunov(doc: Any, m_min: Fraction, m_max: Fraction, zeta: tuple[Fraction, Fraction],
                    out: Collector) -> None:
    if not check_keys("lyapunov", doc, _LYAPUNOV_KEYS, out):
        raise Rejected("cannot check an incomplete document")
    alpha = frac(doc["alpha"])
    if not alpha > 0:
        out.fail(f"lyapunov.alpha: expected a decay rate > 0 (alpha = 0 proves boundedness, not convergence), "
                 f"got {float(alpha):g}")
    sectors = doc["sectors"]
    if not isinstance(sectors, list) or len(sectors) < 4:
        raise Rejected(f"sectors: expected a list of at least 4 sectors (the axes are switching surfaces), "
                   f"got {len(sectors) if isinstance(sectors, list) else type(sectors).__name__}")
    N = len(sectors)
    if N > MAX_SECTORS:
        raise Rejected(f"sectors: expected at most {MAX_SECTORS} sectors, got {N}")
    cost = sum(len(x) ** 2 for s in sectors if isinstance(s, Mapping) for x in _strings(s))
    if cost > MAX_COST:
        raise Rejected(f"sectors: the rationals are too long to check in reasonable time (cost {cost:.3g} > "
                   f"{MAX_COST:.3g}: an honest certificate of at most {MAX_SECTORS} sectors stays far below)")
    rays: list[tuple[Ray, Ray]] = []
    for i, s in enumerate(sectors):
        if not check_keys(f"sector {i}", s, _SECTOR_KEYS, out):
            raise Rejected(f"sector {i} is incomplete")
        if not (isinstance(s["rays"], list) and len(s["rays"]) == 2):
            raise Rejected(f"sector {i}: expected two rays")
        rays.append((_ray(s["rays"][0]), _ray(s["rays"][1])))
    # the sectors: consecutive, openings in (0, pi), one turn, the axes among the rays
    for i in range(N):
        r1, r2 = rays[i]
        if not _cross(r1, r2) > 0:
            out.fail(f"sector {i}: expected an opening strictly between 0 and pi (counter-clockwise rays), "
                     f"got rays {_txt(r1)} -> {_txt(r2)}")
        if rays[(i + 1) % N][0] != r2:
            out.fail(f"sectors {i} and {(i + 1) % N}: expected consecutive sectors (the end ray of one is the start "
                     f"ray of the next), got {_txt(r2)} and {_txt(rays[(i + 1) % N][0])}")
    wraps = sum(1 for i in range(N) if not _angle_before(rays[i][0], rays[(i + 1) % N][0]))
    if wraps != 1:
        out.fail(f"sectors: expected to cover the plane exactly once (one turn around the origin), got {wraps} turns")
    starts = [r[0] for r in rays]
    axis_at = {}
    for axis in _AXES:
        hit = [i for i, r in enumerate(starts) if _same_direction(r, axis)]
        if len(hit) != 1:
            out.fail(f"sectors: expected the switching ray {_txt(axis)} (axis of xdot = 0 or xddot = 0) among the rays "
                     f"once, got it {len(hit)} times")
        else:
            axis_at[axis] = hit[0]
    if out.failures:
        raise Rejected("the sectors are not a valid cover of the plane for this model; conditions not checked")
    # the modes and their vertex matrices, rebuilt
    zetas = list(dict.fromkeys(zeta))
    sector_mass, P, E = [], [], []
    for i, s in enumerate(sectors):
        mid = (rays[i][0][0] + rays[i][1][0], rays[i][0][1] + rays[i][1][1])
        mass = m_max if mid[0] * mid[1] > 0 else m_min  # law (39): m_max where xdot xddot > 0
        sector_mass.append(mass)
        name = "m_max" if mid[0] * mid[1] > 0 else "m_min"
        if s["mode"] != name:
            out.fail(f"sector {i}: expected mode '{name}' (law (39) in its quadrant), got {s['mode']!r}")
        Pi = frac_matrix(s["P"])
        if Pi[0][1] != Pi[1][0]:
            out.fail(f"sector {i}: expected a symmetric P")
        P.append(Pi)
        pf = s["P_float"]
        try:
            pf_ok = all(abs(float(pf[a][b]) - safe_float(Pi[a][b])) <= 1e-12 * (abs(safe_float(Pi[a][b])) + 1e-300)
                        for a in range(2) for b in range(2))
        except (TypeError, ValueError, IndexError, KeyError):
            pf_ok = False
        if not pf_ok:
            out.fail(f"sector {i}: P_float is not the float value of P")
        E.append(cone_matrix(*rays[i]))
        expected = [mode_matrix(m_min, mass, z) for z in zetas]
        given = s["vertices"]
        if not isinstance(given, list) or [frac_matrix(A) for A in given] != expected:
            out.fail(f"sector {i}: expected the vertex matrices A({name}, zeta) at zeta = "
                     f"{', '.join(f'{float(z):.12g}' for z in zetas)} (rebuilt from m_min, m_max and the zeta "
                     "interval), "
                     f"got other matrices")
        if not isinstance(s["lambda"], list) or len(s["lambda"]) != len(zetas):
            raise Rejected(f"sector {i}: expected one multiplier lambda per vertex ({len(zetas)})")
    # switching rays and internal rays, rebuilt
    expected_b = {}
    for axis, k in axis_at.items():
        before, after = k, (k - 1) % N  # the flow turns clockwise
        jump = sector_mass[before] / sector_mass[after] if axis[0] == 0 else Fraction(1)
        expected_b[axis] = (before, after, ((Fraction(1), Fraction(0)), (Fraction(0), jump)))
    boundaries = doc["boundaries"]
    seen = set()
    if not isinstance(boundaries, list):
        raise Rejected("boundaries: expected a list")
    for j, b in enumerate(boundaries):
        if not check_keys(f"boundary {j}", b, _BOUNDARY_KEYS, out):
            continue
        r = _ray(b["ray"])
        axis = next((a for a in _AXES if _same_direction(a, r)), None)
        if axis is None or axis in seen:
            out.fail(f"boundary {j}: expected one of the four switching rays, each once, got {_txt(r)}"
                     + (" again" if axis in seen else ""))
            continue
        seen.add(axis)
        before, after, J = expected_b[axis]
        if (index_in(b["before"], N), index_in(b["after"], N)) != (before, after):
            out.fail(f"boundary {_txt(axis)}: expected the sectors before/after it along the flow ({before}, {after}), "
                     f"got ({b['before']}, {b['after']})")
        if frac_matrix(b["J"]) != J:
            out.fail(f"boundary {_txt(axis)}: expected the jump J = {_mtxt(J)} (M xddot continuous), "
                     f"got {_mtxt(frac_matrix(b['J']))}")
    for axis in expected_b:
        if axis not in seen:
            out.fail(f"boundaries: missing the switching ray {_txt(axis)}")
    internal = {i: starts[i] for i in range(N) if i not in axis_at.values()}
    internal_at = {r: i for i, r in internal.items()}
    continuity = doc["continuity"]
    if not isinstance(continuity, list):
        raise Rejected("continuity: expected a list")
    seen_c: set[int] = set()
    for j, c in enumerate(continuity):
        if not check_keys(f"continuity {j}", c, _CONTINUITY_KEYS, out):
            continue
        r = _ray(c["ray"])
        k = internal_at.get(r)
        if k is None or k in seen_c:
            out.fail(f"continuity {j}: expected an internal ray shared by two sectors, each once, got {_txt(r)}")
            continue
        seen_c.add(k)
        if (index_in(c["left"], N), index_in(c["right"], N)) != ((k - 1) % N, k):
            out.fail(f"continuity {_txt(r)}: expected the sectors ({(k - 1) % N}, {k}) that share it, got "
                     f"({c['left']}, {c['right']})")
    for k, r in internal.items():
        if k not in seen_c:
            out.fail(f"continuity: missing the internal ray {_txt(r)} between sectors {(k - 1) % N} and {k}")
    if out.failures:
        raise Rejected("the document is not the certificate of this model; conditions not checked")
    # the conditions, on the rebuilt data
    for i, s in enumerate(sectors):
        mu = frac(s["mu"])
        pos = _add((Fraction(1), P[i]), (-mu, E[i]))
        out.condition(f"sector {i}: P - mu E > 0", "positive", mu >= 0 and is_positive_definite(pos), _min_eig(pos),
                      f"sector {i}: P - mu E is not positive definite (or mu < 0)")
        for v, z in enumerate(zetas):
            A = mode_matrix(m_min, sector_mass[i], z)
            lam = frac(s["lambda"][v])
            lyap = _add((Fraction(1), _mul(_t(A), P[i])), (Fraction(1), _mul(P[i], A)), (2 * alpha, P[i]))
            dec = _add((Fraction(-1), lyap), (-lam, E[i]))
            out.condition(f"sector {i}, zeta = {float(z):.6g}: -(A^T P + P A + 2 alpha P) - lambda E >= 0", "decrease",
                          lam >= 0 and is_positive_semidefinite(dec), _min_eig(dec),
                          f"sector {i}, vertex {v}: -(A^T P + P A + 2 alpha P) - lambda E is not positive "
                          f"semidefinite (or lambda < 0)")
    for axis, (before, after, J) in expected_b.items():
        jr = (J[0][0] * axis[0] + J[0][1] * axis[1], J[1][0] * axis[0] + J[1][1] * axis[1])
        gap = _quad(P[before], axis) - _quad(P[after], jr)
        out.condition(f"switching ray {_txt(axis)}: V(r) - V(J r) >= 0", "boundary", gap >= 0, safe_float(gap),
                      f"switching ray {_txt(axis)}: V increases across the switch ({safe_float(gap):.3g})")
    for k in sorted(internal):
        r = internal[k]
        gap = _quad(P[(k - 1) % N], r) - _quad(P[k], r)
        out.condition(f"internal ray {_txt(r)}: V continuous", "continuity", gap == 0, abs(safe_float(gap)),
                      f"internal ray {_txt(r)}: V is not continuous")


def _strings(node: Any) -> list[str]:
    """Every string inside a nested structure of lists and dicts (the rationals of a sector)."""
    if isinstance(node, str):
        return [node]
    if isinstance(node, Mapping):
        return [x for v in node.values() for x in _strings(v)]
    if isinstance(node, list):
        return [x for v in node for x in _strings(v)]
    return []


def _txt(r: Ray) -> str:
    return f"({safe_float(r[0]):.6g}, {safe_float(r[1]):.6g})"


def _mtxt(M: Matrix) -> str:
    return "[[" + "], [".join(", ".join(f"{safe_float(x):.6g}" for x in row) for row in M) + "]]"


PWQ_KEYS = {"generator", "covers_contact_loss",
            "scenario", "environment_box", "solver", "covers", "scope", "kind", "status", "reason",
            "coordinates", "zeta", "zeta_float", "m_min", "m_max", "sectors", "alpha_normalized", "alpha",
            "alpha_lower_bound", "exact_rate", "rate_ratio", "solver_status", "solves", "seconds", "cqlf",
            "lyapunov", "margins", "exact_check", "exact_rate_source", "contact_loss", "force_objective"}
INFORMATIONAL = ("generator", "solver", "solver_status", "solves", "seconds", "cqlf.sdp_status", "cqlf.margin",
                 "force_objective")
"""Fields that record how the certificate was produced and decide nothing (the SDP's margin never
decides the common-quadratic verdict by itself); they are not re-checked."""


PWQ_FUNCTION_KEYS = {"coordinates", "zeta", "zeta_float", "m_min", "m_max", "sectors", "alpha_normalized", "alpha",
                     "alpha_lower_bound", "lyapunov", "margins"}
"""The fields of a piecewise-quadratic function with its certified rate, in a ``piecewise-quadratic``
document and in the ``rate`` part of the band certificates."""


def check_pwq_function(part: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, out: Collector
                       ) -> tuple[Fraction | None, ExactCheck | None, tuple[Fraction, Fraction]]:
    """Rebuild and check a piecewise-quadratic function of the contact dynamics (the fields of
    :data:`PWQ_FUNCTION_KEYS`): masses, the zeta enclosure of the box, the coordinates, the
    Lyapunov function (:func:`check_lyapunov`), the rate bound and the margins.

    Returns
    -------
    rate, lyapunov check, zeta
        The certified physical rate (``None`` when a condition fails), the exact check of the
        function and the zeta interval it holds on.
    """
    m_min, m_max = masses(scenario)
    if part.get("m_min") != m_min or part.get("m_max") != m_max:
        out.fail(f"m_min, m_max: expected {m_min:g}, {m_max:g} kg (from the scenario), got "
                 f"{part.get('m_min')!r}, {part.get('m_max')!r}")
    z = part.get("zeta")
    if not (isinstance(z, list) and len(z) == 2):
        raise Rejected("zeta: expected the interval [lo, hi] of the normalised damping")
    zeta = (frac(z[0]), frac(z[1]))
    if part.get("zeta_float") != [float(zeta[0]), float(zeta[1])]:
        out.fail("zeta_float: not the float values of zeta")
    if part.get("coordinates") != COORDINATES:
        out.fail("coordinates: not the coordinates of this certificate")
    K, B = contact_intervals(scenario, box)
    if not encloses_zeta(zeta, K, B, m_min):
        out.fail(f"zeta: the interval [{float(zeta[0]):.9g}, {float(zeta[1]):.9g}] does not enclose the normalised "
                 f"damping B / (2 sqrt(K m_min)) of the box (K in [{float(K[0]):g}, {float(K[1]):g}], "
                 f"B in [{float(B[0]):g}, {float(B[1]):g}])")
    lyap = check_lyapunov(part.get("lyapunov"), Fraction(m_min), Fraction(m_max), zeta)
    count = part.get("sectors")
    sectors = part["lyapunov"].get("sectors") if isinstance(part.get("lyapunov"), Mapping) else None
    if isinstance(sectors, list) and integer(count) != len(sectors):
        out.fail(f"sectors: the document says {count!r} sectors, its Lyapunov function has {len(sectors)}")
    out.failures += list(lyap.failures)
    out.conditions += list(lyap.conditions)
    out.margins.update(lyap.margins)
    if not lyap.ok:
        return None, lyap, zeta
    alpha_n = frac(part["lyapunov"]["alpha"])
    rate = rate_lower_bound(alpha_n, K[0], m_min)
    for name, bound in (("alpha", rate), ("alpha_normalized", alpha_n)):
        value = part.get(name)  # > 0 (bound > 0 by check_lyapunov) and its rational bound's float, as written
        number = not isinstance(value, bool) and isinstance(value, (int, float))
        if not (number and 0 < value == float_toward_zero(bound)):
            out.fail(f"{name}: expected {float_toward_zero(bound)!r} (the exactly certified rate, a rational > 0, "
                     f"rounded toward zero), the document claims {value!r}")
    stated = part.get("alpha_lower_bound")
    if not (isinstance(stated, str) and frac(stated) == rate):  # by value: '2p/2q' is 'p/q'
        out.fail("alpha_lower_bound: not the rational rate bound rebuilt from alpha, K_d + K_e and m_min")
    if not json_equal(part.get("margins"), dict(lyap.margins)) and not _margins_close(part.get("margins"),
                                                                                     lyap.margins):
        out.fail("margins: not the margins of the exact check")
    return rate, lyap, zeta


BAND_RATE = ("in contact, with a = (ff + K_e x_e - B xdot - K x)/M the acceleration of the active mode (ff and "
             "M of laws (56) and (39)) and y = (xdot, a/w_K): V(y) <= V(y_0) exp(-2 alpha t) until the state rests "
             "in the band (V = 0 there). The (xdot, a) flow is the one of law (39) alone; where xdot changes sign, "
             "M a jumps by 2 Delta toward 0 (or the state comes to rest), which only lowers V on that axis "
             "(V = P_22 a^2 there, P_22 > 0). The distance of K_d x + K_e (x - x_e) = ff - B xdot - M a to "
             "[ff_min, ff_max] is at most B |xdot| + M |a|: it decays at the rate alpha")
"""The statement of the rate toward the band (``rate_to_band``) of the two band certificates."""
NO_BAND_RATE = "no rate: convergence only"
"""The statement of a ``rate_to_band`` that claims no rate; why the search found none is its ``note``,
a record that proves nothing (listed in :data:`BAND_INFORMATIONAL`)."""
BAND_INFORMATIONAL = ("generator", "solver", "rate_to_band.note")
"""Fields of the band certificates that record how they were produced and decide nothing."""
NO_RATE_NOTES = {
    "no-function": ("infeasible: no piecewise-quadratic function with these sectors decreases along the flow "
                    "(solver status {status}, margin {margin})"),
    "not-optimal": "inconclusive: the solver did not reach an optimal solution (status {status})",
    "no-decay": ("infeasible: no decay rate alpha > 0 is certified by a piecewise-quadratic function with these "
                 "sectors (alpha = 0 proves boundedness only)"),
    "rejected": "inconclusive: no solution passed the exact re-check (last solver status {status})",
    "failed": "the rate search failed: {error}",
}
"""Every reason the rate search can give for finding no rate (the ``note`` of a ``rate_to_band`` without
rate, and the reason of a piecewise-quadratic search that fails): the issuer formats these, the checker
accepts a note only of one of these forms (the slots: a solver status, a margin as ``:.3g``, an
exception's name), so the note can say why no rate was found and nothing else."""
_NOTE_SLOTS = {"status": r"[A-Za-z_]{1,40}", "margin": r"[-+0-9.e]{1,12}|-?inf|nan",
               "error": r"[A-Z][A-Za-z]{0,40}"}
_NOTE_FORMS = [re.compile("".join(f"(?:{_NOTE_SLOTS[part]})" if i % 2 else re.escape(part)
                                  for i, part in enumerate(re.split(r"\{(\w+)\}", text))))
               for text in NO_RATE_NOTES.values()]


def is_no_rate_note(note: Any) -> bool:
    """Whether ``note`` is one of :data:`NO_RATE_NOTES` (its slots filled as the issuer fills them)."""
    return isinstance(note, str) and any(form.fullmatch(note) for form in _NOTE_FORMS)


def check_band_rate(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, out: Collector
                    ) -> tuple[Fraction | None, int]:
    """The ``rate_to_band`` of a band certificate: ``{"statement": NO_BAND_RATE, "note": "..."}``, which
    claims nothing (the statement compared whole; the note, why no rate was found, is a record), or
    the :data:`BAND_RATE` statement with a piecewise-quadratic function of the masses of law (39) (or
    the constant mass) re-checked by :func:`check_pwq_function`."""
    part = doc.get("rate_to_band")
    if not isinstance(part, Mapping):
        out.fail("rate_to_band: expected an object")
        return None, 0
    if "lyapunov" not in part:
        if set(part) != {"statement", "note"} or part["statement"] != NO_BAND_RATE:
            out.fail(f"rate_to_band: expected {{'statement': {NO_BAND_RATE!r}, 'note': why}} (no rate) or the "
                     "certified rate's fields")
        elif not is_no_rate_note(part["note"]):
            out.fail("rate_to_band.note: expected one of the reasons the rate search gives for finding no rate "
                     f"(proofs.certificates.checkers.exact.NO_RATE_NOTES), got {str(part['note'])[:80]!r}")
        return None, 0
    if not check_keys("rate_to_band", part, PWQ_FUNCTION_KEYS | {"statement"}, out):
        return None, 0
    if part["statement"] != BAND_RATE:
        out.fail("rate_to_band.statement: not the statement of the rate toward the band")
    rate, lyap, _ = check_pwq_function(part, scenario, box, out)
    return rate, lyap.checked if lyap else 0


def check_piecewise_quadratic(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                              out: Collector) -> tuple[Fraction | None, int]:
    """The ``piecewise-quadratic`` document: its function (:func:`check_pwq_function`), the exact rate
    of the half-cycle map (or the slow eigenvalue) beside it, and the common-quadratic verdict. Its
    ``contact_loss`` is checked by the kind's checker,
    :func:`proofs.certificates.checkers.exact_loss.check_with_contact_loss`, which calls this one."""
    check_common_fields(doc, PWQ_KEYS, scope, out)
    rate, lyap, zeta = check_pwq_function(doc, scenario, box, out)
    if rate is None:
        return None, lyap.checked if lyap else 0
    m_min, m_max = masses(scenario)
    K, B = contact_intervals(scenario, box)
    from hybrid.return_map import box_exact_rate  # pure math: half-cycle map, or the slow eigenvalue

    exact, source = box_exact_rate(m_min, m_max, (float(K[0]), float(K[1])), (float(B[0]), float(B[1])),
                                   grid=1 if box.is_point else EXACT_RATE_GRID)
    if not close(doc.get("exact_rate"), exact):
        out.fail(f"exact_rate: the document says {doc.get('exact_rate')!r}, the {source} gives {exact!r}")
    if doc.get("exact_rate_source") != source:
        out.fail(f"exact_rate_source: the document says {doc.get('exact_rate_source')!r}, expected {source!r}")
    claimed = doc.get("alpha")
    ratio = (claimed / exact) if isinstance(claimed, (int, float)) and claimed and exact else None
    if not close(doc.get("rate_ratio"), ratio):
        out.fail(f"rate_ratio: the document says {doc.get('rate_ratio')!r}, alpha / exact_rate is {ratio!r}")
    if doc.get("exact_check") != {"ok": True, "conditions": lyap.checked, "failures": []}:
        out.fail(f"exact_check: expected {{'ok': true, 'conditions': {lyap.checked}, 'failures': []}}")
    if doc.get("reason") != "exactly verified":
        out.fail(f"reason: expected 'exactly verified', got {doc.get('reason')!r}")
    _verify_cqlf(doc.get("cqlf"), Fraction(m_min), Fraction(m_max), zeta, out)
    return rate, lyap.checked


EXACT_RATE_GRID = 9
"""The exact rate of a box is the minimum of the half-cycle rate over this grid of it (per axis): an
estimate of the box's minimum (an upper bound of it), informational like the rate itself."""


def _margins_close(given: Any, margins: Mapping[str, float]) -> bool:
    if not isinstance(given, Mapping) or set(given) != set(margins):
        return False
    return all(close(given[k], margins[k], 1e-9) or given[k] == margins[k] for k in margins)


def _verify_cqlf(doc: Any, m_min: Fraction, m_max: Fraction, zeta: tuple[Fraction, Fraction], out: Collector) -> None:
    """The common-quadratic verdict: the exact test rebuilt, the SDP's ``exists`` re-checked on its P."""
    keys = {"verdict", "sdp_verdict", "sdp_status", "margin", "analytic_verdict", "analytic", "normalized", "P"}
    if not isinstance(doc, Mapping) or set(doc) != keys:
        out.fail(f"cqlf: expected the fields {', '.join(sorted(keys))}")
        return
    analytic, pairs = analytic_cqlf_verdict(m_min, m_max, zeta)
    if doc["analytic_verdict"] != analytic:
        out.fail(f"cqlf.analytic_verdict: the exact Shorten-Narendra test gives {analytic!r}, the document says "
                 f"{doc['analytic_verdict']!r}")
    sdp = doc["sdp_verdict"]
    if sdp not in ("exists", "none", "undecided"):
        out.fail(f"cqlf.sdp_verdict: expected exists, none or undecided, got {sdp!r}")
    elif sdp == "exists":
        mats = [mode_matrix(m_min, mass, z) for mass in (m_max, m_min) for z in dict.fromkeys(zeta)]
        try:
            P = frac_matrix(doc["P"])
        except TypeError:
            P = None
        if P is None or not is_common_quadratic(P, mats):
            out.fail("cqlf: the SDP's 'exists' is not backed by a P that passes the exact check")
    elif doc["P"] is not None:
        out.fail("cqlf.P: expected null unless the SDP's verdict is 'exists'")
    if doc["analytic"] != f"Shorten-Narendra (exact) on each vertex pair (m_max, m_min): {pairs}":
        out.fail("cqlf.analytic: not the exact Shorten-Narendra results of these vertex pairs")
    if doc["verdict"] != cqlf_verdict(sdp, analytic):
        out.fail(f"cqlf.verdict: from the SDP ({sdp}) and the exact test ({analytic}) the verdict is "
                 f"{cqlf_verdict(sdp, analytic)!r}, the document says {doc['verdict']!r}")
    if not json_equal(doc["normalized"], cqlf_oracle(m_min, m_max, zeta[0])):
        out.fail("cqlf.normalized: not the normalized oracle of these masses and zeta")


def covers_piecewise_quadratic(doc: Mapping[str, Any], doc_scenario: Scenario, doc_box: EnvironmentBox,
                               scenario: Scenario, box: EnvironmentBox, out: Collector) -> Fraction | None:
    """Does the certificate of ``doc_scenario`` cover ``scenario`` over ``box`` (already in scope for
    the same kind)? The same masses and a zeta range inside the certificate's. Its rate if so."""
    (m_a, M_a), (m_b, M_b) = masses(doc_scenario), masses(scenario)
    same = differences([("m_min", m_a, m_b, "kg"), ("m_max", M_a, M_b, "kg")], out)
    rate = covers_pwq_function(doc, scenario, box, out)
    return rate if same else None


def covers_pwq_function(part: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, out: Collector
                        ) -> Fraction | None:
    """The rate that a checked piecewise-quadratic function (:data:`PWQ_FUNCTION_KEYS`) of the same
    masses certifies for ``scenario`` over ``box``: ``None``, with a failure, if the box's zeta range
    is not inside the function's."""
    m_min = masses(scenario)[0]
    imp = scenario.impedance
    K, B = contact_intervals(scenario, box)
    zeta = (frac(part["zeta"][0]), frac(part["zeta"][1]))
    if not encloses_zeta(zeta, K, B, m_min):
        out.fail(f"SCENARIO: its environment box (K_e in [{box.stiffness[0]:g}, {box.stiffness[1]:g}] N/m, B_e in "
                 f"[{box.damping[0]:g}, {box.damping[1]:g}] N s/m, with K_d = {imp.stiffness:g}, "
                 f"B_d = {imp.damping:g}) has normalised damping outside the certificate's "
                 f"[{float(zeta[0]):.6g}, {float(zeta[1]):.6g}]")
        return None
    return rate_lower_bound(frac(part["lyapunov"]["alpha"]), K[0], m_min)



"""The exact decay rate of law (39) in contact as a rigorous enclosure.

:mod:`hybrid.return_map` gives the rate as a float, without an error bound; here the same formulas
(:func:`hybrid.return_map.half_cycle_formulas`) are evaluated in outward-rounded interval arithmetic
(``mpmath.iv``), the branch (half-cycle map or slow eigenvalue) decided in exact rationals. Where a
verdict depends on the exact rate (the report's "switching dissipates faster"), it uses these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from hybrid.return_map import HALF_CYCLE, SLOW_EIGENVALUE, grid_points, half_cycle_formulas

__all__ = ["ENCLOSURE_BITS", "RateEnclosure", "rate_enclosure", "box_rate_enclosure", "box_rate_bounds"]

ENCLOSURE_BITS = 80
"""Working precision [bits] of :func:`rate_enclosure` (``mpmath.iv``; the width of an enclosure is
then about ``1e-20`` relative; it is an enclosure at any precision)."""


@dataclass(frozen=True)
class RateEnclosure:
    """A rigorous enclosure ``lo <= rate <= hi`` [1/s] of the exact decay rate and its source."""

    lo: float
    hi: float
    source: str

    def __contains__(self, x: float) -> bool:
        return self.lo <= x <= self.hi


def _exact(x: float | Fraction) -> Fraction:
    return x if isinstance(x, Fraction) else Fraction(x)


def rate_enclosure(m_min: float | Fraction, m_max: float | Fraction, stiffness: float | Fraction,
                   damping: float | Fraction) -> RateEnclosure | None:
    """The exact decay rate of :func:`hybrid.return_map.exact_decay_rate` as a rigorous enclosure.

    The inputs are taken as exact rationals (a float is its binary value); which formula applies
    (half-cycle map, or the slow eigenvalue when ``B^2 >= 4 K m_min``) is decided exactly in
    rationals, and the formula (:func:`_half_cycle`, or ``2 K / (B + sqrt(B^2 - 4 K m_min))``) is
    evaluated in outward-rounded interval arithmetic (``mpmath.iv`` at :data:`ENCLOSURE_BITS` bits);
    the bounds are then widened by one float step. So ``lo <= rate <= hi`` holds for the exact rate
    of these inputs, with ``hi - lo`` a few units in the last place of a double.

    Returns
    -------
    RateEnclosure or None
        ``None`` where :func:`hybrid.return_map.exact_decay_rate` has no rate (a non-oscillating ``m_max`` mode with
        an oscillating ``m_min`` mode, or masses, ``K`` or ``B`` not positive).

    See Also
    --------
    proofs.exact_rate : The same rate over a box, as a float.
    hybrid.half_cycle_map : The map whose rate it encloses.

    Examples
    --------
    >>> from proofs import rate_enclosure
    >>> enclosure = rate_enclosure(10.0, 20.0, 1.0e5, 10.0)
    >>> enclosure.source, enclosure.lo <= enclosure.hi, round(enclosure.lo, 6)
    ('half-cycle map', True, 9.492828)
    """
    from mpmath import iv

    m1, m2, K, B = (_exact(x) for x in (m_min, m_max, stiffness, damping))
    if not (m1 > 0 and m2 > 0 and K > 0):
        return None
    old = iv.prec
    iv.prec = ENCLOSURE_BITS
    try:
        def q(x: Fraction) -> Any:
            return iv.mpf(x.numerator) / iv.mpf(x.denominator)

        if 4 * K * m1 > B * B and 4 * K * m2 > B * B:
            rate, source = half_cycle_formulas(iv, q(m1), q(m2), q(K), q(B))[3], HALF_CYCLE
        elif B * B >= 4 * K * m1 and B > 0:
            rate, source = 2 * q(K) / (q(B) + iv.sqrt(q(B * B - 4 * K * m1))), SLOW_EIGENVALUE
        else:
            return None
        lo, hi = float(rate.a), float(rate.b)
    finally:
        iv.prec = old
    return RateEnclosure(math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf), source)


def box_rate_enclosure(m_min: float, m_max: float, stiffness: tuple[float, float], damping: tuple[float, float],
                       grid: int = 1) -> RateEnclosure | None:
    """The smallest :func:`rate_enclosure` over the grid of :func:`hybrid.return_map.box_exact_rate`:
    ``lo`` and ``hi`` enclose the minimum over the grid points (the sources joined as there), and
    ``hi`` is a rigorous upper bound of the smallest rate of the box (the grid points lie in it). As
    the box's minimum (``grid > 1``) it is an **estimate**: the grid may miss a lower rate between
    its points. On a point box it encloses the rate."""
    lo, hi, sources = math.inf, math.inf, []
    for K in grid_points(*stiffness, grid, geometric=True):
        for B in grid_points(*damping, grid, geometric=False):
            found = rate_enclosure(m_min, m_max, K, B)
            if found is None:
                return None
            lo, hi = min(lo, found.lo), min(hi, found.hi)
            sources.append(found.source)
    return RateEnclosure(lo, hi, " and ".join(s for s in (HALF_CYCLE, SLOW_EIGENVALUE) if s in sources))


def _lo(x: Any) -> Fraction:
    """The lower end of an ``mpmath.iv`` interval, exactly."""
    from mpmath.libmp import to_rational

    return Fraction(*to_rational(x._mpi_[0]))


def _hi(x: Any) -> Fraction:
    """The upper end of an ``mpmath.iv`` interval, exactly."""
    from mpmath.libmp import to_rational

    return Fraction(*to_rational(x._mpi_[1]))


def _iv(x: Fraction) -> Any:
    from mpmath import iv

    return iv.mpf(x.numerator) / iv.mpf(x.denominator)


def _normalized_rate_lower(mu: Fraction, z1: Fraction, z2: Fraction) -> Fraction:
    """A rigorous lower bound of the normalised rate ``r(mu, zeta)`` (``m_min = K = 1``,
    ``B = 2 zeta``) over ``zeta in [z1, z2]``, ``0 <= z1 <= z2``, ``mu >= 1`` (``mpmath.iv`` at the
    caller's precision). With ``sigma_i`` the decay and ``tau_i`` the time of each phase, the
    half-cycle rate is ``r = (sigma_1 tau_1 + sigma_2 tau_2 + ln(mu)/2) / (tau_1 + tau_2)`` (the
    sines of :func:`hybrid.return_map.half_cycle_formulas` at the phase ends are ``w_i / sqrt(k_i)``),
    i.e. ``sigma_2 + C / (tau_1 + tau_2)`` with ``C = tau_1 (sigma_1 - sigma_2) + ln(mu)/2``, which
    stays bounded where ``tau_2 -> inf`` (``zeta -> 1``; ``tau_2 >= (pi/2) / w_2``); for
    ``zeta >= 1`` the slow eigenvalue ``zeta - sqrt(zeta^2 - 1)`` decreases, so its least value is at
    ``z2``."""
    from mpmath import iv

    bounds = []
    if z2 >= 1:
        z = _iv(z2)
        bounds.append(_lo(1 / (z + iv.sqrt(z * z - 1))))
    if z1 < 1:
        top = min(z2, Fraction(1))
        z = iv.mpf([_iv(z1).a, _iv(top).b])
        m = _iv(mu)
        s1, s2 = z / m, z
        w1 = iv.sqrt(1 / m - s1 * s1)
        tau1 = iv.atan2(w1, s1) / w1
        c = tau1 * (s1 - s2) + iv.log(m) / 2
        tau2_lo = _lo(iv.pi / 2 / iv.sqrt(1 - _iv(z1) * _iv(z1)))  # tau_2 = (pi - atan2(w_2, sigma_2)) / w_2
        t_lo = _lo(tau1) + tau2_lo
        candidates = [_lo(s2) + min(Fraction(0), _lo(c) / t_lo)]
        if top < 1:  # tau_2 bounded above: the whole formula, and C / (tau_1 + tau_2) with its upper end
            w2 = iv.sqrt(1 - z * z)
            tau2 = (iv.pi - iv.atan2(w2, s2)) / w2
            candidates.append(_lo((s1 * tau1 + s2 * tau2 + iv.log(m) / 2) / (tau1 + tau2)))
            if _lo(c) >= 0:
                candidates.append(_lo(s2) + _lo(c) / (_hi(tau1) + _hi(tau2)))
        bounds.append(max(candidates))
    return min(bounds)


def box_rate_bounds(m_min: float | Fraction, m_max: float | Fraction, stiffness: tuple[float | Fraction, ...],
                    damping: tuple[float | Fraction, ...], *, rel: float = 1e-3, budget: int = 200
                    ) -> tuple[float, float] | None:
    """A proven enclosure ``(lo, hi)`` of the least exact rate over a box of ``K`` and ``B`` [1/s].

    The physical rate is ``sqrt(K / m_min) r(mu, zeta)`` with ``zeta = B / (2 sqrt(K m_min))`` and
    ``r >= 0`` (law (39): ``mu = m_max / m_min >= 1``), so over a sub-box it is at least
    ``sqrt(K_lo / m_min)`` times a lower bound of ``r`` on the sub-box's zeta interval
    (:func:`_normalized_rate_lower`, interval arithmetic). Branch and bound: the sub-box of the least
    lower bound is halved (``K`` geometrically, then ``B``, in turn) until that bound is within
    ``rel`` of the least rate found at a corner of a sub-box (:func:`rate_enclosure`, its upper end) or
    ``budget`` sub-boxes were split (or the two are within ``1e-15 sqrt(K_hi / m_min)``, a rate of
    0 to double precision). ``lo`` is then a proven lower bound and ``hi`` a proven upper bound of
    the box's minimum. ``None`` for the reversed law or a box with ``K <= 0`` or ``B < 0``.
    """
    import heapq

    from mpmath import iv

    m1, m2 = Fraction(m_min), Fraction(m_max)
    K1, K2 = Fraction(stiffness[0]), Fraction(stiffness[1])
    B1, B2 = Fraction(damping[0]), Fraction(damping[1])
    if not (0 < m1 <= m2 and 0 < K1 <= K2 and 0 <= B1 <= B2):
        return None
    old = iv.prec
    iv.prec = ENCLOSURE_BITS
    try:
        def lower(k1: Fraction, k2: Fraction, b1: Fraction, b2: Fraction) -> Fraction:
            """``sqrt(k1 / m_min)`` times the least ``r`` on the sub-box's zeta interval (outward)."""
            z_lo = _lo(_iv(b1) / (2 * iv.sqrt(_iv(k2) * _iv(m1))))
            z_hi = _hi(_iv(b2) / (2 * iv.sqrt(_iv(k1) * _iv(m1))))
            r = _normalized_rate_lower(m2 / m1, max(z_lo, Fraction(0)), z_hi)
            return max(Fraction(0), _lo(iv.sqrt(_iv(k1) / _iv(m1)) * _iv(r)))

        best = math.inf
        scale = Fraction(1, 10**15) * (1 + _hi(iv.sqrt(_iv(K2) / _iv(m1))))  # rates below it are 0 to us
        heap = [(lower(K1, K2, B1, B2), K1, K2, B1, B2, 0)]
        for _ in range(budget):
            lo_n, k1, k2, b1, b2, depth = heapq.heappop(heap)
            for corner in ((k1, b1), (k1, b2), (k2, b1), (k2, b2)):
                found = rate_enclosure(m1, m2, *corner)
                if found is not None:
                    best = min(best, found.hi)
            if lo_n >= Fraction(best) * (1 - Fraction(rel)) or Fraction(best) - lo_n <= scale:
                heapq.heappush(heap, (lo_n, k1, k2, b1, b2, depth))
                break
            if (depth % 2 == 0 or b1 == b2) and k2 > k1:
                km = min(max(_lo(iv.sqrt(_iv(k1) * _iv(k2))), k1), k2)  # the geometric midpoint
                halves = [(k1, km, b1, b2), (km, k2, b1, b2)]
            else:
                bm = (b1 + b2) / 2
                halves = [(k1, k2, b1, bm), (k1, k2, bm, b2)]
            for h in halves:
                heapq.heappush(heap, (lower(*h), *h, depth + 1))
        least = min(h[0] for h in heap)
    finally:
        iv.prec = old
    f = float(least)
    return (math.nextafter(f, -math.inf) if Fraction(f) > least else f), best

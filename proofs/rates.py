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

__all__ = ["ENCLOSURE_BITS", "RateEnclosure", "rate_enclosure", "box_rate_enclosure"]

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

"""The exact decay rate of law (39) as a rigorous enclosure (issue P12 section 5), against an
independent 50-digit reference: the half-cycle map rebuilt from ``mpmath.expm`` of the contact
flow and a bisection on its switching surfaces (no closed form of :mod:`hybrid.return_map`), and
the slow eigenvalue from the characteristic polynomial."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mpmath import mp

from hybrid.return_map import box_exact_rate, exact_decay_rate
from proofs.certificates.checkers.rates import box_rate_enclosure, rate_enclosure


def reference_rate(m_min: float, m_max: float, K: float, B: float) -> mp.mpf:
    """The exact rate at 50 digits: one half cycle of ``d/dt (v, a) = A_M (v, a)`` from ``(0, 1)``."""
    with mp.workdps(50):
        m_min, m_max, K, B = (mp.mpf(x) for x in (m_min, m_max, K, B))
        if B * B >= 4 * K * m_min:  # the m_min mode does not oscillate: its slow eigenvalue
            return (B - mp.sqrt(B * B - 4 * K * m_min)) / (2 * m_min)

        def flow(M, t, y):  # noqa: ANN001, ANN202
            A = mp.matrix([[0, 1], [-K / M, -B / M]])
            return mp.expm(A * t) * y

        def first_zero(M, y, i):  # noqa: ANN001, ANN202
            w = mp.sqrt(K / M - (B / (2 * M)) ** 2)
            lo, hi = mp.mpf(0), mp.pi / w  # the component changes sign once in (0, pi / w): bisection
            s_lo = mp.sign(flow(M, lo, y)[i])
            assert s_lo != 0 and mp.sign(flow(M, hi, y)[i]) == -s_lo
            for _ in range(110):  # 2^-110 of the bracket: far below the enclosure width
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if mp.sign(flow(M, mid, y)[i]) == s_lo else (lo, mid)
            return (lo + hi) / 2

        y0 = mp.matrix([0, 1])
        t1 = first_zero(m_max, y0, 1)  # m_max while v a > 0, until a = 0
        y1 = flow(m_max, t1, y0)
        t2 = first_zero(m_min, y1, 0)  # m_min while v a < 0, until v = 0
        a2 = flow(m_min, t2, y1)[1]
        rho = abs(a2) * m_min / m_max  # M a continuous across the jump
        return -mp.log(rho) / (t1 + t2)


CASES = [(10.0, 20.0, 1.0e5, 20.0), (10.0, 10.0, 1.0e5, 20.0), (1.0, 50.0, 1.0, 1.98), (1.0, 3.0, 2.0e4, 0.5),
         (10.0, 20.0, 1.0e5, 3000.0), (1.0, 4.0, 1.0, 2.0), (5.0, 5.5, 1.0e6, 1.0e-3),
         (1.0, 4.0, 1.0, 0.0)]  # B = 0: the switching alone dissipates


@pytest.mark.parametrize("case", CASES)
def test_the_enclosure_contains_the_50_digit_reference_and_is_a_few_ulps_wide(case) -> None:
    found = rate_enclosure(*case)
    ref = reference_rate(*case)
    assert found is not None and found.lo <= ref <= found.hi, (found, ref)
    assert found.hi - found.lo <= 8 * math.ulp(found.hi)  # the stated width: a few units in the last place


@settings(max_examples=12, deadline=None)
@given(m_min=st.floats(0.5, 20.0), ratio=st.floats(1.0, 50.0), K=st.floats(1.0, 1.0e6), zeta=st.floats(0.0, 3.0))
def test_the_enclosure_contains_the_reference_on_drawn_cases(m_min: float, ratio: float, K: float,
                                                             zeta: float) -> None:
    B = 2.0 * zeta * math.sqrt(K * m_min)
    if B == 0.0 or abs(B * B - 4 * K * m_min) < 1e-9 * B * B:
        return  # B = 0: no rate; critical damping: the two formulas meet (tested above at the point (1, 4, 1, 2))
    found = rate_enclosure(m_min, m_min * ratio, K, B)
    assert found is not None
    ref = reference_rate(m_min, m_min * ratio, K, B)
    assert found.lo <= ref <= found.hi


def test_the_float_rate_has_no_error_bound_the_enclosure_has() -> None:
    """Equal masses: the rate is B / (2 M) = 1 exactly; the float formula misses it, the enclosure
    contains it."""
    found = rate_enclosure(10.0, 10.0, 1.0e5, 20.0)
    assert 1.0 in found and exact_decay_rate(10.0, 10.0, 1.0e5, 20.0)[0] != 1.0


def test_the_inputs_are_exact_rationals_and_the_branch_is_decided_exactly() -> None:
    # critical damping of the m_min mode exactly: B^2 = 4 K m_min, the slow eigenvalue 2 K / B = sqrt(K / m_min)
    found = rate_enclosure(Fraction(1), Fraction(4), Fraction(1), Fraction(2))
    assert found.source == "slow eigenvalue" and 1.0 in found
    assert rate_enclosure(2.0, 1.0, 1.0, 2.5) is None  # reversed law, non-oscillating m_max mode


def test_the_box_enclosure_is_the_grid_minimum_and_an_upper_bound_of_the_box_minimum() -> None:
    box = ((1.0e4, 1.0e6), (5.0, 50.0))
    found = box_rate_enclosure(10.0, 20.0, *box, grid=9)
    estimate, source = box_exact_rate(10.0, 20.0, *box, grid=9)
    assert found.lo <= estimate <= found.hi or abs(estimate - found.hi) <= 4 * math.ulp(found.hi)
    assert found.source == source
    # every point of the box has a rate >= the box minimum, so no grid point is below hi's minimum
    ref = min(reference_rate(10.0, 20.0, K, B) for K in (1.0e4, 1.0e6) for B in (5.0, 50.0))
    assert found.lo <= ref or found.hi <= ref


@pytest.mark.parametrize(("m_min", "m_max", "K", "B"), [
    (10.0, 20.0, (1.0e4, 1.0e6), (15.0, 60.0)),
    (10.0, 200.0, (1.0e5, 4.0e5), (1500.0, 3000.0)),  # both sources: zeta across 1
    (1.0, 4.0, (0.5, 2.0), (1.9, 2.1)),  # around critical damping of the m_min mode
])
def test_the_proven_bounds_of_the_box_minimum_hold_on_a_fine_grid(m_min, m_max, K, B) -> None:
    from proofs.certificates.checkers.rates import box_rate_bounds

    lo, hi = box_rate_bounds(m_min, m_max, K, B)
    assert lo <= hi <= lo * (1 + 2e-3)  # within the requested 1e-3 (and the float steps)
    points = [rate_enclosure(m_min, m_max, k, b) for k in np.geomspace(*K, 12) for b in np.linspace(*B, 12)]
    assert all(lo <= p.hi for p in points)  # no point of the box below the proven lower bound
    ref = reference_rate(m_min, m_max, K[0], B[0])
    assert lo <= ref


def test_the_normalised_lower_bound_is_below_the_reference_near_critical_damping() -> None:
    from mpmath import iv

    from proofs.certificates.checkers.rates import ENCLOSURE_BITS, _normalized_rate_lower

    iv.prec = ENCLOSURE_BITS
    for mu in (2.0, 50.0):
        for z1, z2 in ((0.99, 1.0), (0.999, 1.01), (1.0, 1.5), (0.0, 0.2)):
            lower = _normalized_rate_lower(Fraction(mu), Fraction(z1), Fraction(z2))
            for z in (z1, (z1 + z2) / 2, z2):
                ref = reference_rate(1.0, mu, 1.0, 2.0 * float(z))
                assert mp.mpf(lower.numerator) / lower.denominator <= ref + mp.mpf(10) ** -30, (mu, z1, z2, z)

"""The report's certificate verdict compares rigorous enclosures of the exact rates (issue P12
section 5): "contradicted" only when the switched rate is provably not above the baseline,
"not checkable" when the enclosures overlap."""

from __future__ import annotations

import math

from analysis.report import certificate_verdict
from hybrid.return_map import half_cycle_map
from proofs.certificates.checkers.rates import rate_enclosure

K, B = 1.0e5, 20.0  # the paper's contact: K_d + K_e, B_d + B_e


def _pair(m_min: float, m_max: float) -> tuple[float, float]:
    found = rate_enclosure(m_min, m_max, K, B)
    assert found is not None
    return found.lo, found.hi


def test_equal_rates_are_not_checkable_where_the_floats_would_decide() -> None:
    """m_min = m_max: the switched rate is the baseline (B / 2M = 1 exactly); the bare float
    comparison said 'contradicted' on rounding alone."""
    assert half_cycle_map(10.0, 10.0, K, B).rate <= half_cycle_map(10.0, 10.0, K, B).rate  # the old test's input
    assert certificate_verdict("certified", 0.5, _pair(10.0, 10.0), _pair(10.0, 10.0)) == "not_checkable"


def test_enclosures_that_overlap_by_one_ulp_are_not_checkable() -> None:
    one = 1.0
    up = math.nextafter(one, 2.0)
    assert certificate_verdict("certified", 3.0, (one, math.nextafter(up, 2.0)), (up, up)) == "not_checkable"
    assert certificate_verdict("certified", 3.0, (one, up), (up, up)) == "contradicted"  # at or below: not faster


def test_the_paper_case_is_confirmed_and_the_reversed_law_contradicted() -> None:
    switched, base = _pair(10.0, 20.0), _pair(10.0, 10.0)
    assert switched[0] > base[1]
    assert certificate_verdict("certified", 9.0, switched, base) == "confirmed"
    assert certificate_verdict("certified", base[1], switched, base) == "not_checkable"  # alpha must exceed hi
    assert certificate_verdict("certified", None, _pair(20.0, 10.0), base) == "contradicted"  # rho > 1

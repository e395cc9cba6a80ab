"""Derivations against independent numerics: the sliding margin of :mod:`hybrid` and the
rebound of section 4 against numerical integration (scipy ``solve_ivp``, DOP853)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from hybrid import feedforward_sliding_margin
from proofs import derive_all, feedforward_rebound, feedforward_sliding_margin_symbolic, mass_rebound, rebound
from proofs.symbolic import symbols as S

finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
positive = st.floats(min_value=1e-3, max_value=1e5, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(ff_after=finite, x=finite, x_e=finite, k_d=st.floats(min_value=0, max_value=1e4), k_e=positive)
def test_general_sliding_margin_equals_hybrid(
    ff_after: float, x: float, x_e: float, k_d: float, k_e: float
) -> None:
    """(57)-(68) in general form: M_d xddot(t_sw+) on xdot = 0 is hybrid's margin, any K_d, x_e."""
    expr = feedforward_sliding_margin_symbolic(S.ff_max)
    value = float(expr.subs({S.ff_max: ff_after, S.x: x, S.x_e: x_e, S.K_d: k_d, S.K_e: k_e}))
    expected = feedforward_sliding_margin(ff_after, x, k_d, k_e * (x - x_e))
    assert math.isclose(value, expected, rel_tol=1e-12, abs_tol=1e-9 * (1 + abs(k_e * x) + abs(k_d * x)))
    free = feedforward_sliding_margin_symbolic(S.ff_min, contact=False)
    value = float(free.subs({S.ff_min: ff_after, S.x: x, S.K_d: k_d}))
    assert math.isclose(value, feedforward_sliding_margin(ff_after, x, k_d, 0.0), rel_tol=1e-12, abs_tol=1e-9)


def test_margin_is_exact_on_the_surface() -> None:
    """The damping terms vanish on xdot = 0: the margin does not contain B_d or B_e."""
    expr = feedforward_sliding_margin_symbolic()
    assert not expr.free_symbols & {S.B_d, S.B_e, S.xdot}
    assert sp.expand(expr - (S.ff + S.K_e * S.x_e - (S.K_d + S.K_e) * S.x)) == 0


def _integrate(m1: float, ff1: float, m2: float, ff2: float, b: float, v0: float) -> dict[str, float]:
    """Phase 1 from (0, -v0) to xdot = 0, phase 2 from rest back to x = 0 (x measured from x_e)."""
    opts = {"method": "DOP853", "rtol": 1e-13, "atol": 1e-22, "dense_output": False}

    def stop(t: float, y: np.ndarray) -> float:
        return y[1]

    stop.terminal, stop.direction = True, 1

    def back(t: float, y: np.ndarray) -> float:
        return y[0]

    back.terminal, back.direction = True, 1
    scale = m1 * v0 / ff1 * 10
    one = solve_ivp(lambda t, y: [y[1], (ff1 - b * y[1]) / m1], (0, scale), [0.0, -v0], events=stop, **opts)
    t1, (x1, _) = one.t_events[0][0], one.y_events[0][0]
    two = solve_ivp(
        lambda t, y: [y[1], (ff2 - b * y[1]) / m2], (0, scale * 100), [x1, 0.0], events=back, **opts
    )
    t2, (_, v_imp) = two.t_events[0][0], two.y_events[0][0]
    return {"t_stop": t1, "distance": -x1, "t_return": t2, "impact_velocity": v_imp}


CASES = [  # (m1, ff1, m2, ff2, B_d): the paper's values (B_d = 10) and a strongly damped case
    (10.0, 1000.0, 50.0, 1000.0, 10.0),
    (1.0, 1000.0, 10.0, 1000.0, 10.0),
    (10.0, 2000.0, 10.0, 500.0, 10.0),
    (10.0, 1000.0, 20.0, 300.0, 2000.0),
]


@pytest.mark.parametrize(("m1", "ff1", "m2", "ff2", "b"), CASES)
def test_rebound_closed_form_matches_integration(
    m1: float, ff1: float, m2: float, ff2: float, b: float
) -> None:
    ffp = sp.Symbol("ff_a", positive=True), sp.Symbol("ff_b", positive=True)
    r = rebound(S.m_min, ffp[0], S.m_max, ffp[1])
    values = {S.m_min: m1, S.m_max: m2, ffp[0]: ff1, ffp[1]: ff2, S.B_d: b, S.v0: 0.1}
    numeric = _integrate(m1, ff1, m2, ff2, b, 0.1)
    for name, reference in numeric.items():
        closed = float(sp.N(getattr(r, name).xreplace({k: sp.nsimplify(v) for k, v in values.items()}), 50))
        assert math.isclose(closed, reference, rel_tol=1e-9), (name, closed, reference)


def test_mass_and_feedforward_rebounds_and_their_small_damping_limits() -> None:
    m = mass_rebound()
    assert sp.simplify(m.small_damping_velocity - S.v0 * sp.sqrt(S.m_min / S.m_max)) == 0
    f = feedforward_rebound()
    # ff_min, ff_max are real symbols: compare squares (the rebound needs both positive)
    assert sp.simplify(f.small_damping_velocity**2 - S.v0**2 * S.ff_min / S.ff_max) == 0
    # numerically: B_d -> 0 approaches the limit (evaluated with 60 digits near the branch point)
    vals = {S.m_min: 10, S.m_max: 50, S.ff: 1000, S.v0: sp.Rational(1, 10)}
    limit = float(m.small_damping_velocity.xreplace(vals))
    errors = []
    for b in (sp.Rational(1, 10), sp.Rational(1, 1000)):
        v = float(sp.N(m.impact_velocity.xreplace({**vals, S.B_d: b}), 60))
        errors.append(abs(v - limit) / limit)
        assert v < limit  # damping only dissipates
    assert errors[1] < errors[0] < 1e-3


def test_rebound_with_paper_values() -> None:
    """Fig. 14: m_min = 10, m_max = 50, ff = 1000, B_d = 10, v0 = 0.1: impact ~ 0.1 sqrt(1/5)."""
    r = mass_rebound()
    vals = {S.m_min: 10, S.m_max: 50, S.ff: 1000, S.B_d: 10, S.v0: sp.Rational(1, 10)}
    v = float(sp.N(r.impact_velocity.xreplace(vals), 50))
    assert math.isclose(v, 0.1 * math.sqrt(10 / 50), rel_tol=2e-3)
    assert math.isclose(float(sp.N(r.t_stop.xreplace(vals))), 1e-3, rel_tol=1e-3)


def test_derive_all_covers_the_paper() -> None:
    found = derive_all()
    assert {9, 16, 17, 19, 21, 25, 36, 38, 39, 47, 54, 56, 63, 68, 70} <= set(found)
    assert all(d.number == n for n, d in found.items())

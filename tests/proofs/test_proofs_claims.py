"""Claim verdicts, each backed by an independent numeric check where one exists."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hybrid import AffineFlow
from proofs import TABLES, ClaimVerdict, check_claims, sign_table

EXPECTED = {
    "25-underdamped": "contradicted",
    "39-derivative": "contradicted",
    "opposite-signs": "contradicted",
    "63-lower": "contradicted",
    "69-law": "contradicted",
    "phase1-duration": "contradicted",
    "ffmin-time": "contradicted",
    "8-inertia": "refined",
    "ellipse-axes": "refined",
    "31-distance": "refined",
    "31-any-quadratic": "refined",
    "55-mass-small": "refined",
    "69-smaller": "refined",
    "62-reference": "refined",
}


@pytest.fixture(scope="module")
def claims() -> dict:
    return {c.id: c for c in check_claims()}


def test_claim_verdicts(claims: dict) -> None:
    for cid, claim in claims.items():
        assert claim.verdict.value == EXPECTED.get(cid, "confirmed"), cid
    assert len(claims) >= 35
    assert {"table-1", "table-2", "table-3", "table-4", "table-5", "noise-100k", "noise-1M"} <= set(claims)


def test_claims_are_sorted_and_quoted(claims: dict) -> None:
    ordered = check_claims()
    assert list(ordered) == sorted(ordered, key=lambda c: (c.equations[0], c.id))
    assert all(isinstance(c.verdict, ClaimVerdict) and c.statement and c.note for c in ordered)


def test_25_is_overdamped_numerically() -> None:
    rng = np.random.default_rng(0)
    for _ in range(100):
        b, k = rng.uniform(0.1, 10), rng.uniform(0.1, 10)
        m = rng.uniform(0.01, 0.99) * b**2 / (4 * k)  # inequality (25)
        roots = np.roots([m, b, k])
        assert np.all(np.isreal(roots)) and np.all(roots.real < 0) and roots[0] != roots[1]


def _state_on(flow: AffineFlow, t: float, x: float, v: float) -> tuple[float, float]:
    return flow.state(x, v, t)


@pytest.mark.parametrize("number", [1, 2, 3, 4])
def test_tables_1_to_4_by_simulation(number: int) -> None:
    """Start exactly on the surface, integrate a little back and forth, read the signs."""
    flow = AffineFlow(k=1e4, beta=2.0, u=100.0)  # K/M, B/M, (ff + K_e x_e)/M of an underdamped contact
    if number in (1, 2):  # on S_2: xddot = 0, with the velocity sign the table states
        v = 0.3 if number == 1 else -0.3
        x = (flow.u - flow.beta * v) / flow.k
    else:  # on S_1: xdot = 0 with the acceleration sign the table states
        v, x = 0.0, (0.02 if number == 3 else 0.0)  # beyond (3) or short of (4) the equilibrium u/k
    h = 1e-5
    signs = []
    for t in (-h, h):
        xt, vt = flow.state(x, v, t)
        a = flow.acceleration(xt, vt)
        signs.append((a, vt, a * vt))
    derived = sign_table(number)
    as_sign = {">0": 1, "<0": -1}
    rows = {r[0]: r for r in derived}
    acc = [math.copysign(1, s[0]) for s in signs]
    vel = [math.copysign(1, s[1]) for s in signs]
    prod = [math.copysign(1, s[2]) for s in signs]
    assert acc == [as_sign[rows["Acceleration"][1]], as_sign[rows["Acceleration"][2]]]
    assert vel == [as_sign[rows["Velocity"][1]], as_sign[rows["Velocity"][2]]]
    assert prod == [as_sign[rows[r"\dot{x}\ddot{x}"][1]], as_sign[rows[r"\dot{x}\ddot{x}"][2]]]
    # and the printed values (not the printed row label of tables 3-4) agree
    assert [r[1:] for r in TABLES[number].rows] == [r[1:] for r in derived]


def _rebound_time(m: float, ff1: float, ff2: float, b: float = 10.0, v0: float = 0.1) -> float:
    opts = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-20}

    def stop(t: float, y: np.ndarray) -> float:
        return y[1]

    def back(t: float, y: np.ndarray) -> float:
        return y[0]

    stop.terminal = back.terminal = True
    back.direction = 1
    one = solve_ivp(lambda t, y: [y[1], (ff1 - b * y[1]) / m], (0, 1), [0.0, -v0], events=stop, **opts)
    x1 = one.y_events[0][0][0]
    two = solve_ivp(lambda t, y: [y[1], (ff2 - b * y[1]) / m], (0, 1), [x1, 0.0], events=back, **opts)
    return one.t_events[0][0] + two.t_events[0][0]


def test_phase1_lasts_about_a_millisecond_and_ffmin_lengthens_the_rebound() -> None:
    t1 = 10 / 10 * math.log(1 + 10 * 0.1 / 1000)
    assert math.isclose(t1, 1e-3, rel_tol=1e-3)
    assert _rebound_time(10, 1000, 100) > _rebound_time(10, 1000, 500) > _rebound_time(10, 1000, 1000)


def test_69_readjustment_reverses_the_law_with_the_paper_values() -> None:
    ff_min, peak = 1000.0, 1100.0
    printed = (peak - ff_min) / 2
    midpoint = (peak + ff_min) / 2
    assert printed < ff_min  # law (56) reversed
    assert ff_min <= midpoint < peak  # keeps the law and avoids (63): ff_max < f

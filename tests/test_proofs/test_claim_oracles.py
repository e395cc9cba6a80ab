"""Every claim verdict of :mod:`proofs.symbolic.claims` against an oracle of its own, computed here by another
route: numbers instead of sympy (numpy, scipy's ODE solver, fractions, mpmath), the paper's printed
objects read from :mod:`proofs.symbolic.paper`, never a verdict copied from the output.

Flipping any claim's verdict in :mod:`proofs.symbolic.claims` fails :func:`test_claim_verdict_matches_its_oracle`
for that id; :func:`test_every_claim_id_has_an_oracle` fails when a claim is added without one.
"""

from __future__ import annotations

import math
import random
import re
from collections.abc import Callable
from fractions import Fraction

import mpmath
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from hybrid import AffineFlow
from proofs.symbolic import derivations as dv
from proofs.symbolic.claims import ClaimVerdict, check_claims
from proofs.symbolic.paper import EQUATIONS, QUOTES, TABLES

C, X, R = ClaimVerdict.CONFIRMED, ClaimVerdict.CONTRADICTED, ClaimVerdict.REFINED
ED = ClaimVerdict.EDITORIAL
RNG_SEED = 20261223
PAPER = {"M": 10.0, "B": 10.0, "ff": 1000.0, "Ke": 1.0e5, "Be": 10.0, "v0": 0.1}  # section 3.2.1, section 4


@pytest.fixture(scope="module")
def claims() -> dict:
    return {c.id: c for c in check_claims()}


def _verdict(holds: bool) -> ClaimVerdict:
    return C if holds else X


def _acc(x: float, xd: float, *, M: float, B: float, Kd: float, Ke: float, Be: float, xe: float,
         ff: float) -> float:
    """The contact model, written out: M xddot = ff - (B + B_e) xdot - K_d x - K_e (x - x_e)."""
    return (ff - (B + Be) * xd - Kd * x - Ke * (x - xe)) / M


def _random_contact(rng: np.random.Generator) -> dict:
    return {"M": rng.uniform(0.5, 20), "B": rng.uniform(0.5, 50), "Kd": rng.uniform(0, 1e3),
            "Ke": rng.uniform(1e2, 1e5), "Be": rng.uniform(0, 20), "xe": rng.uniform(-0.1, 0.1),
            "ff": rng.uniform(10, 2000)}


def _decreasing(values: list[float]) -> bool:
    return all(b < a for a, b in zip(values, values[1:], strict=False))


# --- section 2 ---------------------------------------------------------------------------------------------


def _oracle_damped() -> ClaimVerdict:
    """The damping ratio from the numerical roots of M s^2 + B s + K (zeta = -Re s / |s| when complex; for
    real roots the same formula with the geometric mean of the roots)."""
    def zeta(m: float, b: float, k: float) -> float:
        s = np.roots([m, b, k])
        return -float(np.sum(s).real) / (2 * math.sqrt(abs(float(np.prod(s).real))))

    rng, ok = np.random.default_rng(RNG_SEED), True
    for _ in range(50):
        m, b, kd, ke = rng.uniform(0.5, 20), rng.uniform(0.5, 50), rng.uniform(0, 100), rng.uniform(1, 100)
        z, h = zeta(m, b, kd + ke), 1e-4
        ok &= zeta(m, b * (1 + h), kd + ke) > z and zeta(m * (1 + h), b, kd + ke) < z
        ok &= zeta(m, b, kd + ke + h * ke) < z
    return _verdict(ok)


def _final_force(p: dict) -> float:
    """The rest point of the contact model solved numerically, and its force K_e (x - x_e)."""
    x_star = float(np.linalg.solve([[p["Kd"] + p["Ke"]]], [p["ff"] + p["Ke"] * p["xe"]])[0])
    assert abs(_acc(x_star, 0.0, **p)) < 1e-9 * p["ff"] / p["M"]
    return p["Ke"] * (x_star - p["xe"])


def _oracle_kd_zero() -> ClaimVerdict:
    rng, ok = np.random.default_rng(RNG_SEED), True
    for _ in range(50):
        p = {**_random_contact(rng), "Kd": 0.0}
        ok &= math.isclose(_final_force(p), p["ff"], rel_tol=1e-9)  # K_d = 0: the force is ff, any environment
    return _verdict(ok)


def _oracle_tracking() -> ClaimVerdict:
    rng, ok = np.random.default_rng(RNG_SEED + 1), True
    for _ in range(50):
        f_ref = rng.uniform(1, 500)
        p = {**_random_contact(rng), "Kd": 0.0, "ff": f_ref}  # section 2.4 sets K_d = 0 just before
        ok &= math.isclose(_final_force(p), f_ref, rel_tol=1e-9)
    return _verdict(ok)


def _oracle_underdamped() -> ClaimVerdict:
    """Under (25), M_d < B^2 / (4 K), the roots are real, distinct and negative: overdamped."""
    rng, under = np.random.default_rng(RNG_SEED), []
    for _ in range(100):
        b, k = rng.uniform(0.1, 10), rng.uniform(0.1, 10)
        roots = np.roots([rng.uniform(0.01, 0.99) * b**2 / (4 * k), b, k])
        under.append(bool(np.any(np.abs(roots.imag) > 0)))
    return C if all(under) else (X if not any(under) else ClaimVerdict.NOT_CHECKABLE)


# --- section 3.1 -------------------------------------------------------------------------------------------


def _extents(m: float, k: float, v0: float = 1.0) -> tuple[float, float]:
    """The largest |x| and |xdot| on the ellipse of m xddot = -k x through (0, v0), by integration."""
    sol = solve_ivp(lambda t, y: [y[1], -k / m * y[0]], (0, 2 * math.pi * math.sqrt(m / k)), [0.0, v0],
                    rtol=1e-10, atol=1e-12, dense_output=True)
    y = sol.sol(np.linspace(0, sol.t[-1], 4001))
    return float(np.max(np.abs(y[0]))), float(np.max(np.abs(y[1])))


def _oracle_ellipse() -> ClaimVerdict:
    """With x on the horizontal axis, decreasing k makes the ellipse wider and decreasing m (same energy)
    higher: the text has them the other way round, true only with the velocity on the horizontal axis."""
    x1, v1 = _extents(1.0, 4.0)
    x2, v2 = _extents(1.0, 2.0)  # k decreased
    x3, v3 = _extents(0.5, 4.0, v0=math.sqrt(2.0))  # m decreased at the same energy m v0^2 / 2
    wider_in_x = x2 > x1 * (1 + 1e-6) and math.isclose(v2, v1, rel_tol=1e-6)
    higher_in_v = v3 > v1 * (1 + 1e-6) and math.isclose(x3, x1, rel_tol=1e-6)
    return R if wider_in_x and higher_in_v else X


def _oracle_quadrants() -> ClaimVerdict:
    """Integrate the switched oscillator quarter by quarter (m_min, k_max moving away; m_max, k_min back)."""
    rng, ok = np.random.default_rng(RNG_SEED), True
    for _ in range(5):
        m_lo, k_lo = rng.uniform(0.5, 5), rng.uniform(0.5, 5)
        m_hi, k_hi = m_lo * rng.uniform(1.2, 4), k_lo * rng.uniform(1.2, 4)
        state, speeds = np.array([0.0, 1.0]), [1.0]
        for quarter in range(8):
            away = quarter % 2 == 0
            m, k = (m_lo, k_hi) if away else (m_hi, k_lo)

            def axis(t: float, y: np.ndarray, away: bool = away) -> float:
                return y[1] if away else y[0]

            axis.terminal = True
            sol = solve_ivp(lambda t, y, m=m, k=k: [y[1], -k / m * y[0]], (0, 100), state, events=axis,
                            rtol=1e-11, atol=1e-13)
            state = sol.y_events[0][0]
            if not away:
                speeds.append(abs(state[1]))
        ok &= _decreasing(speeds)
    return _verdict(ok)


def _oracle_inertia() -> ClaimVerdict:
    """The printed (8) at random J, D > 0 is minus the Cartesian inertia J^-T D J^-1 (the force for a unit
    acceleration, by virtual work): negative definite, so the statement holds only up to the sign of F."""
    rng, ok = np.random.default_rng(RNG_SEED), True
    for _ in range(20):
        J = rng.normal(size=(2, 2)) + 2 * np.eye(2)
        A = rng.normal(size=(2, 2))
        D = A @ A.T + np.eye(2)
        inv = np.linalg.inv(J)
        m_q = -inv.T @ D @ inv  # (8) as printed: -J^-T D J^-1
        qdd = rng.normal(size=2)
        force = np.linalg.solve(J.T, D @ qdd)  # tau = D qddot = J^T F (the dynamics at rest), Xddot = J qddot
        ok &= bool(np.allclose(-m_q @ (J @ qdd), force)) and bool(np.all(np.linalg.eigvalsh(m_q) < 0))
    return R if ok else X


def _oracle_distance() -> ClaimVerdict:
    """V of (31) (corrected) at random points is half the squared distance, not the distance: refined."""
    v = sp.lambdify(sorted(dv.lyapunov().free_symbols, key=str), dv.lyapunov())
    rng, half_square, distance = np.random.default_rng(RNG_SEED), True, True
    for _ in range(50):
        x, x_inf, xd = rng.uniform(-2, 2, size=3)
        value = v(x, x_inf, xd)
        rho = math.hypot(x - x_inf, xd)
        half_square &= math.isclose(value, rho**2 / 2, rel_tol=1e-12)
        distance &= math.isclose(value, rho, rel_tol=1e-9)
    return C if distance else (R if half_square else X)


def _vdot(p: dict, x: float, xd: float, a: float, b: float) -> float:
    """d/dt of V_w = a xdot^2/2 + b (x - x_inf)^2/2 along the contact model, x_inf its rest point."""
    x_inf = (p["ff"] + p["Ke"] * p["xe"]) / (p["Kd"] + p["Ke"])
    return a * xd * _acc(x, xd, **p) + b * (x - x_inf) * xd


def _oracle_any_quadratic() -> ClaimVerdict:
    """The mass law is the same for every weight (d Vdot/d M has the sign of -xdot xddot); the feedforward's
    effect is not (identically 0 with the physical weights, nonzero with others): refined."""
    rng, mass_same, ff_same = np.random.default_rng(RNG_SEED), True, True
    for _ in range(30):
        p = {**_random_contact(rng), "Be": 0.0}
        x, xd = rng.uniform(-0.05, 0.05), rng.uniform(-1, 1)
        a, b = rng.uniform(0.5, 5), rng.uniform(0.5, 5)
        h = 1e-6 * p["M"]
        d_mass = (_vdot({**p, "M": p["M"] + h}, x, xd, a, b) - _vdot(p, x, xd, a, b)) / h
        mass_same &= math.copysign(1, d_mass) == -math.copysign(1, xd * _acc(x, xd, **p))
        hf = 1e-3
        phys = (_vdot({**p, "ff": p["ff"] + hf}, x, xd, p["M"], p["Kd"] + p["Ke"])
                - _vdot(p, x, xd, p["M"], p["Kd"] + p["Ke"])) / hf
        other = (_vdot({**p, "ff": p["ff"] + hf}, x, xd, a, b) - _vdot(p, x, xd, a, b)) / hf
        ff_same &= abs(phys) < 1e-6 * abs(xd) * (1 + p["Ke"] / p["M"]) and abs(other) < 1e-9
    return C if mass_same and ff_same else (R if mass_same else X)


def _oracle_derivative() -> ClaimVerdict:
    """Along x(t) = sin t: d/dt xdot^2 (finite differences) is -2 sin t cos t, not proportional to xddot."""
    t, h = np.linspace(0.1, 3.0, 30), 1e-6
    rate = (np.cos(t + h) ** 2 - np.cos(t - h) ** 2) / (2 * h)
    ratio = rate / -np.sin(t)
    return _verdict(bool(np.ptp(ratio) < 1e-6))


# --- Tables 1-5 by simulation ------------------------------------------------------------------------------


def _sgn(value: float) -> str:
    return ">0" if value > 0 else "<0"


def _mass(product: float) -> str:
    """Law (39) as the text after it reads it: m_min while the kinetic energy falls (xdot xddot < 0)."""
    return "m_max" if product > 0 else "m_min"


def _simulated_table(number: int) -> tuple[tuple[str, str], ...]:
    """Start on the switching surface, integrate a little back and forth, read the signs."""
    if number == 5:  # free motion from the surface, K_d = 0: away (xdot < 0) then back
        m, b, ff, v0 = PAPER["M"], PAPER["B"], PAPER["ff"], PAPER["v0"]
        rhs = lambda t, y: [y[1], (ff - b * y[1]) / m]  # noqa: E731
        stop = lambda t, y: y[1]  # noqa: E731
        stop.terminal = True
        one = solve_ivp(rhs, (0, 1), [0.0, -v0], events=stop, rtol=1e-11, atol=1e-14, dense_output=True)
        t1 = one.t_events[0][0]
        y1 = one.sol(t1 / 2)
        y2 = solve_ivp(rhs, (0, t1 / 2), [one.y_events[0][0][0], 0.0], rtol=1e-11, atol=1e-14).y[:, -1]
        cols = [(rhs(0, y1)[1], y1[1]), (rhs(0, y2)[1], y2[1])]
        return ((_sgn(cols[0][0]), _sgn(cols[1][0])), (_sgn(cols[0][1]), _sgn(cols[1][1])),
                (_sgn(cols[0][0] * cols[0][1]), _sgn(cols[1][0] * cols[1][1])),
                (_mass(cols[0][0] * cols[0][1]), _mass(cols[1][0] * cols[1][1])))
    flow = AffineFlow(k=1e4, beta=2.0, u=100.0)
    if number in (1, 2):
        v = 0.3 if number == 1 else -0.3
        x = (flow.u - flow.beta * v) / flow.k
    else:
        v, x = 0.0, (0.02 if number == 3 else 0.0)
    signs = []
    for t in (-1e-5, 1e-5):
        xt, vt = flow.state(x, v, t)
        a = flow.acceleration(xt, vt)
        signs.append((a, vt))
    (a0, v0), (a1, v1) = signs
    first, second = ((a0, a1), (v0, v1)) if number in (1, 2) else ((v0, v1), (a0, a1))
    return ((_sgn(first[0]), _sgn(first[1])), (_sgn(second[0]), _sgn(second[1])),
            (_sgn(a0 * v0), _sgn(a1 * v1)), (_mass(a0 * v0), _mass(a1 * v1)))


def _oracle_table(number: int) -> ClaimVerdict:
    printed = tuple(tuple(row[1:]) for row in TABLES[number].rows)
    return _verdict(printed == _simulated_table(number))


def _oracle_tables_summary() -> ClaimVerdict:
    """"m_min when the acceleration changes its sign (Tables 1-2), m_max when the velocity does (3-4)"."""
    after = [_simulated_table(n)[3][1] for n in (1, 2, 3, 4)]
    return _verdict(after == ["m_min", "m_min", "m_max", "m_max"])


def _oracle_opposite() -> ClaimVerdict:
    """With sign S != sign Sdot, S^2/2 along S(t) = S0 + Sdot t (finite step) decreases: "increasing" is false."""
    increasing = [((s + sd * 1e-6) ** 2 - s**2) > 0 for s, sd in ((-1.0, 2.0), (1.0, -2.0), (-0.3, 0.1))]
    return _verdict(all(increasing))


def _oracle_46() -> ClaimVerdict:
    """M_d xddot on the contact model does not change with M_d: the mass cannot change the sign of Sdot_1."""
    rng, ok = np.random.default_rng(RNG_SEED), True
    for _ in range(30):
        p = _random_contact(rng)
        x, xd = rng.uniform(-0.05, 0.05), rng.uniform(-1, 1)
        ok &= math.isclose(p["M"] * _acc(x, xd, **p), 3 * p["M"] * _acc(x, xd, **{**p, "M": 3 * p["M"]}),
                           rel_tol=1e-9, abs_tol=1e-9)
    return _verdict(ok)


def _oracle_48() -> ClaimVerdict:
    """On S_2 (xddot = 0) the jerk, by a finite step of the flow, has the sign of -xdot for every mass."""
    rng, ok = np.random.default_rng(RNG_SEED), True
    for _ in range(20):
        p = _random_contact(rng)
        xd = rng.choice([-1, 1]) * rng.uniform(0.1, 1)
        x = (p["ff"] + p["Ke"] * p["xe"] - (p["B"] + p["Be"]) * xd) / (p["Kd"] + p["Ke"])  # xddot = 0
        for mass in (0.1 * p["M"], p["M"], 10 * p["M"]):
            q, h = {**p, "M": mass}, 1e-7
            jerk = (_acc(x + xd * h, xd, **q) - _acc(x, xd, **q)) / h  # xddot = 0: xdot changes at 2nd order
            ok &= math.copysign(1, jerk) == -math.copysign(1, xd)
    return _verdict(ok)


def _oracle_noise(cid: str, band: float) -> ClaimVerdict:
    """(49) in mpmath: 350e-6 sqrt(1.6 B) g against the printed value, to half a unit of its last digit."""
    printed = re.search(r"(\d+\.\d+)\s*g", QUOTES[cid]).group(1)
    with mpmath.workdps(40):
        value = mpmath.mpf(350) / 10**6 * mpmath.sqrt(mpmath.mpf(16) / 10 * band)
        decimals = len(printed.split(".")[1])
        return _verdict(abs(value - mpmath.mpf(printed)) <= mpmath.mpf(5) / 10 ** (decimals + 1))


def _vdot_paper_v(p: dict, x: float, xd: float) -> float:
    """Vdot of the corrected (31), V = xdot^2/2 + (x - x_inf)^2/2, along the contact model."""
    return _vdot(p, x, xd, 1.0, 1.0)


def _oracle_needs_ke() -> ClaimVerdict:
    """d Vdot / d K_d (51) by finite differences changes with K_e: (52) cannot be evaluated without it."""
    p = {"M": 10.0, "B": 10.0, "Kd": 100.0, "Ke": 1e4, "Be": 0.0, "xe": 0.01, "ff": 1000.0}
    x, xd, h = 0.05, 0.3, 1e-3

    def d_kd(q: dict) -> float:
        return (_vdot_paper_v({**q, "Kd": q["Kd"] + h}, x, xd) - _vdot_paper_v(q, x, xd)) / h

    return _verdict(not math.isclose(d_kd(p), d_kd({**p, "Ke": 2e4}), rel_tol=1e-3))


def _oracle_dissipative() -> ClaimVerdict:
    rng, ok = np.random.default_rng(RNG_SEED), True
    for _ in range(50):
        p = _random_contact(rng)
        x, xd, h = rng.uniform(-0.05, 0.05), rng.uniform(-1, 1), 1e-4
        ok &= _vdot_paper_v({**p, "B": p["B"] + h}, x, xd) - _vdot_paper_v(p, x, xd) <= 1e-12
    return _verdict(ok)


# --- section 3.2.4: the feedforward law at a crossing of xdot = 0 (K_d = 0) --------------------------------


def _crossings(rng: random.Random, count: int = 300) -> list[dict]:
    r = lambda lo, hi: Fraction(rng.randint(lo * 8, hi * 8), 8)  # noqa: E731
    return [{"M": r(1, 20), "Ke": r(1, 1000), "xe": r(-2, 2), "x": r(-2, 2), "p": r(1, 50) / 8}
            for _ in range(count)]


def _margin(c: dict, feed: Fraction) -> Fraction:
    """M_d xddot just after the switch on xdot = 0 with K_d = 0, in fractions: feed - f."""
    return feed + c["Ke"] * c["xe"] - c["Ke"] * c["x"]


def _force(c: dict) -> Fraction:
    return c["Ke"] * (c["x"] - c["xe"])


def _oracle_61() -> ClaimVerdict:
    rng, ok = np.random.default_rng(61), True
    for _ in range(30):
        flow = AffineFlow(k=rng.uniform(10, 1e4), beta=rng.uniform(0.1, 20), u=rng.uniform(-100, 100))
        x0 = rng.uniform(-0.1, 0.1)
        a = flow.acceleration(x0, 0.0)
        before, after = flow.state(x0, 0.0, -1e-6)[1], flow.state(x0, 0.0, 1e-6)[1]
        ok &= math.copysign(1, before) == -math.copysign(1, a) and math.copysign(1, after) == math.copysign(1, a)
    return _verdict(ok)


def _oracle_62_sliding() -> ClaimVerdict:
    """Filippov (both fields point into S) against "Sdot changes its sign", at random crossings of both kinds."""
    rng, same = random.Random(62), True
    for c in _crossings(rng):
        ff_lo, ff_hi = Fraction(rng.randint(0, 4000), 2), Fraction(rng.randint(0, 4000), 2)
        for before, after, sigma in ((ff_lo, ff_hi, 1), (ff_hi, ff_lo, -1)):  # + -> -: ff_min then ff_max
            a_before, a_after = _margin(c, before), _margin(c, after)
            if sigma * a_before >= 0:
                continue  # not a crossing from the side sign(xdot) = sigma
            filippov = sigma * a_after > 0  # the field after the switch points back across S
            same &= filippov == (a_before * a_after < 0)
    return _verdict(same)


def _oracle_lower_than_force(cid: str) -> ClaimVerdict:
    rng = random.Random(63)
    cases = _crossings(rng)
    if cid == "63-lower":  # "sliding happens if ff_max is lower than the force"
        return _verdict(all(_margin(c, _force(c) - c["p"]) > 0 for c in cases))
    if cid == "63-alternative":  # ff_max lower than the force: no sliding at + -> -
        return _verdict(all(not _margin(c, _force(c) - c["p"]) > 0 for c in cases))
    if cid == "fig9-sliding":  # the force below ff_max: sliding at + -> -
        return _verdict(all(_margin(c, _force(c) + c["p"]) > 0 for c in cases))
    return _verdict(all(not _margin(c, _force(c) + c["p"]) < 0 for c in cases))  # 68-avoid: at - -> +


def _oracle_62_reference() -> ClaimVerdict:
    """A higher ff_min moves the - -> + margin away from sliding (< 0), but the printed (62) has no ff_min."""
    rng = random.Random(68)
    advice = all(_margin(c, Fraction(1001)) > _margin(c, Fraction(1000)) for c in _crossings(rng, 50))
    names = {s.name for s in EQUATIONS[62].expression.free_symbols}
    if not advice:
        return X
    return C if "ff_min" in names else R


def _printed_69() -> Callable[[float, float], float]:
    law = EQUATIONS[69].expression
    by_name = {s.name: s for s in law.free_symbols}
    return sp.lambdify((by_name["f"], by_name["ff_min"]), law)


def _oracle_69_smaller() -> ClaimVerdict:
    """The printed (69) at random + -> - crossings (f > ff_min by (61)): below f whenever ff_min >= 0, not
    always: refined."""
    law, rng = _printed_69(), random.Random(69)
    nonneg, always = True, True
    for _ in range(400):
        ff_min = Fraction(rng.randint(-40, 40), 4)
        force = ff_min + Fraction(rng.randint(1, 40), 4)
        below = law(force, ff_min) < force
        always &= below
        if ff_min >= 0:
            nonneg &= below
    return C if always else (R if nonneg else X)


def _oracle_69_law() -> ClaimVerdict:
    """The printed (69) at the paper's ff_min = 1000 and a Fig. 12 peak of 1100 N (a + -> - crossing: the
    margin ff_min - f < 0) is below ff_min: law (56) is reversed."""
    f, ff_min = 1100, 1000
    crossing = ff_min - f < 0
    return X if crossing and _printed_69()(f, ff_min) < ff_min else C


# --- section 4: rebounds integrated numerically (solve_ivp), never by the Lambert W closed form ------------


def _rebound(m1: float, ff1: float, m2: float, ff2: float, b: float = 10.0, v0: float = 0.1) -> dict:
    opts = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-20}

    def stop(t: float, y: np.ndarray) -> float:
        return y[1]

    def back(t: float, y: np.ndarray) -> float:
        return y[0]

    stop.terminal = back.terminal = True
    back.direction = 1
    one = solve_ivp(lambda t, y: [y[1], (ff1 - b * y[1]) / m1], (0, 10), [0.0, -v0], events=stop, **opts)
    x1 = one.y_events[0][0][0]
    two = solve_ivp(lambda t, y: [y[1], (ff2 - b * y[1]) / m2], (0, 10), [x1, 0.0], events=back, **opts)
    return {"t_stop": one.t_events[0][0], "distance": -x1, "time": one.t_events[0][0] + two.t_events[0][0],
            "velocity": two.y_events[0][0][1], "acc_change": abs(one.y_events[0][0][1] + v0) * b / ff1}


def _oracle_phase1() -> ClaimVerdict:
    printed_ms = float(re.search(r"(\d+) milliseconds", QUOTES["phase1-duration"]).group(1))
    t1_ms = _rebound(10.0, 1000.0, 10.0, 1000.0)["t_stop"] * 1e3
    return _verdict(abs(t1_ms - printed_ms) <= 0.1 * printed_ms)


def _oracle_constant_acc() -> ClaimVerdict:
    """(ff - B xdot)/M over phase 1, integrated: the relative change of the acceleration is below 1 %."""
    r = _rebound(PAPER["M"], PAPER["ff"], PAPER["M"], PAPER["ff"])
    return _verdict(r["acc_change"] < 0.01)


def _oracle_mmax() -> ClaimVerdict:
    v = [_rebound(10.0, 1000.0, m, 1000.0)["velocity"] for m in (10.0, 20.0, 50.0, 100.0)]
    return _verdict(_decreasing(v))


def _oracle_mmin() -> ClaimVerdict:
    runs = [_rebound(m, 1000.0, 10.0, 1000.0) for m in (10.0, 5.0, 2.0, 1.0)]
    return _verdict(_decreasing([r["velocity"] for r in runs]) and _decreasing([r["time"] for r in runs]))


def _oracle_ff_brake() -> ClaimVerdict:
    """A higher ff_max stops the robot sooner (shorter distance); a lower return ff a slower impact."""
    distance = [_rebound(10.0, f, 10.0, 1000.0)["distance"] for f in (1000.0, 2000.0, 5000.0)]
    velocity = [_rebound(10.0, 1000.0, 10.0, f)["velocity"] for f in (1000.0, 500.0, 100.0)]
    return _verdict(_decreasing(distance) and _decreasing(velocity))


def _oracle_ffmin_time() -> ClaimVerdict:
    runs = [_rebound(10.0, 1000.0, 10.0, f) for f in (1000.0, 500.0, 200.0, 100.0)]
    return _verdict(_decreasing([r["velocity"] for r in runs]) and _decreasing([r["time"] for r in runs]))


def _oracle_editorial() -> ClaimVerdict:
    """(55) compares a mass with a stiffness: no verdict of the model applies (a label, with its reason)."""
    return ED


ORACLES: dict[str, Callable[[], ClaimVerdict]] = {
    "damped-parameters": _oracle_damped,
    "kd-zero-force": _oracle_kd_zero,
    "21-tracking": _oracle_tracking,
    "25-underdamped": _oracle_underdamped,
    "ellipse-axes": _oracle_ellipse,
    "quadrant-switching": _oracle_quadrants,
    "8-inertia": _oracle_inertia,
    "31-distance": _oracle_distance,
    "31-any-quadratic": _oracle_any_quadratic,
    "39-derivative": _oracle_derivative,
    **{f"table-{n}": (lambda n=n: _oracle_table(n)) for n in (1, 2, 3, 4, 5)},
    "tables-1-4": _oracle_tables_summary,
    "opposite-signs": _oracle_opposite,
    "46-no-sliding": _oracle_46,
    "48-no-sliding": _oracle_48,
    "noise-100k": lambda: _oracle_noise("noise-100k", 1e5),
    "noise-1M": lambda: _oracle_noise("noise-1M", 1e6),
    "52-needs-ke": _oracle_needs_ke,
    "53-dissipative": _oracle_dissipative,
    "55-mass-small": _oracle_editorial,
    "61-sign": _oracle_61,
    "62-sliding": _oracle_62_sliding,
    **{cid: (lambda cid=cid: _oracle_lower_than_force(cid))
       for cid in ("63-lower", "63-alternative", "fig9-sliding", "68-avoid")},
    "62-reference": _oracle_62_reference,
    "69-smaller": _oracle_69_smaller,
    "69-law": _oracle_69_law,
    "phase1-duration": _oracle_phase1,
    "constant-acceleration": _oracle_constant_acc,
    "mmax-velocity": _oracle_mmax,
    "mmin-velocity": _oracle_mmin,
    "ff-brake": _oracle_ff_brake,
    "ffmin-time": _oracle_ffmin_time,
}
"""One independent oracle per claim id."""


def test_every_claim_id_has_an_oracle(claims: dict) -> None:
    """A new claim without an oracle here (or an oracle of a claim that is gone) fails."""
    assert set(ORACLES) == set(claims), (sorted(set(claims) - set(ORACLES)), sorted(set(ORACLES) - set(claims)))


@pytest.mark.parametrize("cid", sorted(ORACLES))
def test_claim_verdict_matches_its_oracle(claims: dict, cid: str) -> None:
    expected = ORACLES[cid]()
    assert claims[cid].verdict is expected, (cid, claims[cid].note)
    if expected is ED:
        assert "practical" in claims[cid].reason and "units" in claims[cid].reason

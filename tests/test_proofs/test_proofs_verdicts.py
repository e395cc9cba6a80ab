"""Each equation verdict against an independent numeric computation.

For every checkable equation the test evaluates, at random float points, (a) the printed
transcription, (b) the derivation, and (c) an oracle computed without sympy from the model
of :mod:`hybrid` (``AffineFlow`` for accelerations and jerks, ``Environment.force``,
numpy for the robot algebra and for finite differences). The derivation must agree with
the oracle everywhere; the printed form must agree iff the verdict is ``verified``.
A wrong transcription or a wrong derivation therefore fails a test.
"""

from __future__ import annotations

import functools
import math
import random
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

import proofs
import proofs.symbolic.verdicts as pv
from hybrid import AffineFlow, Environment
from proofs.symbolic import symbols as S
from proofs.symbolic.compare import Verdict, compare
from proofs.symbolic.derivations import derive_all
from proofs.symbolic.paper import EQUATIONS, Printed
from proofs.symbolic.verdicts import check_equation

NOT_CHECKABLE = set(pv.NOT_CHECKABLE)  # definitions and quotations, with their reasons
PROPERTIES = set(pv.PROPERTIES)  # definitions or design choices with a property attached by the text
RTOL = 1e-8


@functools.cache
def _verdict(number: int) -> pv.EquationVerdict:
    """The unperturbed verdict (tests that perturb the inputs call ``check_equation`` themselves)."""
    return check_equation(number)


def _differs() -> set:
    return {n for n in EQUATIONS if _verdict(n).verdict is Verdict.DIFFERS}


def _close(a: complex, b: complex) -> bool:
    return abs(a - b) <= RTOL * max(1.0, abs(a), abs(b))


# --- numeric evaluation of sympy objects --------------------------------------------------------


def _num(obj: sp.Basic, values: dict) -> object:
    """Evaluate a printed/derived object at ``values`` (floats and numpy arrays)."""
    table = {
        k: (sp.ImmutableMatrix(v) if isinstance(v, np.ndarray) else sp.Float(v, 30))
        for k, v in values.items()
    }
    if isinstance(obj, sp.Tuple):
        return [_num(part, values) for part in obj]
    if isinstance(obj, sp.FiniteSet):
        return sorted(
            (complex(sp.N(e.xreplace(table), 20)) for e in obj.args), key=lambda z: (z.real, z.imag)
        )
    if isinstance(obj, sp.Equality):
        return _num(obj.lhs - obj.rhs, values)
    value = obj.xreplace(table)
    if isinstance(value, sp.MatrixExpr | sp.MatrixBase):
        return np.array(sp.Matrix(value.doit()).evalf(20).tolist(), dtype=complex)
    if isinstance(value, sp.logic.boolalg.Boolean):
        return bool(value)
    return complex(sp.N(value, 20))


def _same(a: object, b: object) -> bool:
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a, dtype=complex), np.asarray(b, dtype=complex)
        return a.shape == b.shape and bool(np.all(np.abs(a - b) <= RTOL * np.maximum(1.0, np.abs(a))))
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    return _close(complex(a), complex(b))


def _agree(value: object, target: object) -> bool:
    """``value`` equals ``target``; a printed chain (list) against one value: every part."""
    if isinstance(value, list) and not isinstance(target, list):
        return all(_same(part, target) for part in value)
    return _same(value, target)


def _is_relation(expr: sp.Basic) -> bool:
    if isinstance(expr, sp.Equality):
        return True
    return isinstance(expr, sp.Tuple) and all(isinstance(part, sp.Equality) for part in expr)


def _is_zero(a: object) -> bool:
    if isinstance(a, list):
        return all(_is_zero(x) for x in a)
    if isinstance(a, np.ndarray):
        return bool(np.all(np.abs(a) <= RTOL * 100))
    return abs(complex(a)) <= RTOL * 100


# --- random points and the independent model ---------------------------------------------------


def _point(rng: random.Random) -> dict:
    p = {
        S.M_d: rng.uniform(0.5, 3),
        S.B_d: rng.uniform(0.5, 3),
        S.K_d: rng.uniform(0.5, 3),
        S.K_e: rng.uniform(5, 50),
        S.B_e: rng.uniform(0.5, 3),
        S.x_e: rng.uniform(-2, 2),
        S.ff: rng.uniform(-3, 3),
        S.x: rng.uniform(-2, 2),
        S.xdot: rng.uniform(-2, 2),
        S.xddot: rng.uniform(-2, 2),
        S.x_inf: rng.uniform(-2, 2),
        S.m: rng.uniform(0.5, 3),
        S.k: rng.uniform(0.5, 3),
        S.E: rng.uniform(0.5, 3),
        S.x_max: rng.uniform(-2, 2),
        S.xdot_max: rng.uniform(-2, 2),
        S.m_min: rng.uniform(0.5, 1),
        S.m_max: rng.uniform(1, 3),
        S.ff_min: rng.uniform(-3, 0),
        S.ff_max: rng.uniform(0, 3),
        S.k_min: rng.uniform(0, 1),
        S.k_max: rng.uniform(1, 3),
        S.v_ref: rng.uniform(0.5, 3),
        S.f: rng.uniform(-3, 3),
        S.M: rng.uniform(0.5, 3),
        S.B: rng.uniform(0.5, 3),
        S.K: rng.uniform(0.5, 3),
        S.X_s: rng.uniform(0.5, 3),
        S.s: rng.uniform(0.5, 3),
        S.X: rng.uniform(-2, 2),
        S.Xdot: rng.uniform(-2, 2),
        S.Xddot: rng.uniform(-2, 2),
        S.X_ref: rng.uniform(-2, 2),
        S.Xdot_ref: rng.uniform(-2, 2),
        S.Xddot_ref: rng.uniform(-2, 2),
        S.F_ext: rng.uniform(-2, 2),
        S.FF: rng.uniform(-2, 2),
        S.F: rng.uniform(-2, 2),
    }
    return p


def _flow(p: dict, *, contact: bool = True, feed: float | None = None, kd: float | None = None) -> AffineFlow:
    m, kd = p[S.M_d], p[S.K_d] if kd is None else kd
    feed = p[S.ff] if feed is None else feed
    if contact:
        return AffineFlow((kd + p[S.K_e]) / m, (p[S.B_d] + p[S.B_e]) / m, (feed + p[S.K_e] * p[S.x_e]) / m)
    return AffineFlow(kd / m, p[S.B_d] / m, feed / m)


def _env(p: dict) -> Environment:
    return Environment(p[S.K_e], p[S.B_e], p[S.x_e])


def _relations(number: int, p: dict) -> dict:
    """Model relations computed by :mod:`hybrid`, for the printed relations and chains."""
    x, v = p[S.x], p[S.xdot]
    if number in (16, 33, 46, 47, 38):
        fl = _flow(p)
        a, j = fl.acceleration(x, v), fl.derivatives(1.0, 0.0, x, v)[2]
        return {S.xddot: a, S.S_dot1: a, S.x3: j, S.S_dot2: j}
    if number == 58:  # on the surface xdot = 0
        a = _flow(p).acceleration(x, 0.0)
        return {S.xdot: 0.0, S.xddot: a, S.S_dot: a}
    if number == 22:
        return {S.xddot: _flow(p, contact=False).acceleration(x, v)}
    if number == 70:
        return {S.K_d: 0.0, S.xddot: _flow(p, contact=False, kd=0.0).acceleration(x, v)}
    if number in (63, 68):
        return {S.f: _env(p).force(x, 0.0)}
    if number == 11:
        first = (
            p[S.M_d] * (p[S.Xddot] - p[S.Xddot_ref])
            + p[S.B_d] * (p[S.Xdot] - p[S.Xdot_ref])
            + p[S.K_d] * (p[S.X] - p[S.X_ref])
        )
        feed = p[S.M_d] * p[S.Xddot_ref] + p[S.B_d] * p[S.Xdot_ref] + p[S.K_d] * p[S.X_ref]
        return {S.F: first, S.FF: feed}
    if number == 12:
        acc = (p[S.F_ext] + p[S.FF] - p[S.B_d] * p[S.Xdot] - p[S.K_d] * p[S.X]) / p[S.M_d]
        return {S.Xddot_d: acc}
    return {}


def _vdot(p: dict, **change: float) -> float:
    """Vdot = xddot xdot + xdot (x - x_inf) with the corrected V, numerically (flow + equilibrium)."""
    q = dict(p)
    q.update({getattr(S, k): val for k, val in change.items()})
    fl = _flow(q)
    x_inf = fl.equilibrium[0]
    x, v = q[S.x], q[S.xdot]
    return fl.acceleration(x, v) * v + v * (x - x_inf)


def _fd(p: dict, name: str) -> float:
    h = 1e-6 * max(1.0, abs(p[getattr(S, name)]))
    up, down = p[getattr(S, name)] + h, p[getattr(S, name)] - h
    return (_vdot(p, **{name: up}) - _vdot(p, **{name: down})) / (2 * h)


def _oracle(number: int, p: dict) -> object | None:
    """The value each equation should have, computed without sympy (None: no oracle)."""
    x, v = p[S.x], p[S.xdot]
    fl = _flow(p)
    m, bt, kt = p[S.M_d], p[S.B_d] + p[S.B_e], p[S.K_d] + p[S.K_e]
    if number == 9:
        z = p[S.M] * p[S.s] + p[S.B] + p[S.K] / p[S.s]
        return z
    if number == 15:
        return -_env(p).force(x, v)
    if number == 17:
        return sorted((complex(r) for r in np.roots([m, bt, kt])), key=lambda z: (z.real, z.imag))
    if number == 18:
        return bt**2 - 4 * m * kt
    if number == 19:
        return fl.equilibrium[0]
    if number == 20:
        return _env(p).force(p[S.x_inf], 0.0)
    if number == 21:
        return _env(p).force(fl.equilibrium[0], 0.0)
    if number == 23:
        free = _flow(p, contact=False)
        no_k = _flow(p, contact=False, kd=0.0)
        return [free.equilibrium[0], no_k.u / no_k.beta]
    if number == 24:
        return p[S.ff] / p[S.v_ref]
    if number == 25:
        return bool(np.all(np.isreal(np.roots([m, bt, kt]))) and bt**2 - 4 * m * kt > 0)
    if number == 31:
        return 0.5 * v**2 + 0.5 * (x - p[S.x_inf]) ** 2
    if number == 32:  # d/dt of the corrected V along the flow, by central differences in time
        h = 1e-6
        x_inf = p[S.x_inf]

        def vv(t: float) -> float:
            xt, vt = fl.state(x, v, t)
            return 0.5 * vt**2 + 0.5 * (xt - x_inf) ** 2

        return (vv(h) - vv(-h)) / (2 * h), {S.xddot: fl.acceleration(x, v)}
    if number == 34:
        return fl.acceleration(x, v)
    if number == 35:
        return fl.acceleration(x, v) * v + v * (x - p[S.x_inf])
    if number == 36:
        return _vdot(p)
    if number in (37, 38):
        return _fd(p, "M_d"), {S.xddot: fl.acceleration(x, v)}
    if number == 51:
        return _fd(p, "K_d")
    if number == 53:
        return _fd(p, "B_d")
    if number == 54:
        return _fd(p, "ff")
    if number == 48:  # jerk at a state on S_2 (xddot = 0) with this velocity
        x_on = (fl.u - fl.beta * v) / fl.k
        return fl.derivatives(1.0, 0.0, x_on, v)[2]
    if number == 61:
        return _flow(p, feed=p[S.ff_min]).acceleration(x, v)
    if number in (62, 66):
        return _flow(p, feed=p[S.ff_max]).acceleration(x, v)
    if number == 67:
        return _flow(p, feed=p[S.ff_min]).acceleration(x, v)
    if number in (63, 68):
        feed = p[S.ff_max] if number == 63 else p[S.ff_min]
        a = _flow(p, feed=feed, kd=0.0).acceleration(x, 0.0)
        return [a, a], {S.K_d: 0.0}
    if number in (60, 65):
        before, after = (p[S.ff_min], p[S.ff_max]) if number == 60 else (p[S.ff_max], p[S.ff_min])
        return [before, after]
    if number == 26:
        return 0.5 * p[S.k] * x**2 + 0.5 * p[S.m] * v**2
    if number == 50:
        return 350e-6 * math.sqrt(1.6 * 10000)
    return None


SCALAR = sorted(
    n for n in EQUATIONS if n not in NOT_CHECKABLE | PROPERTIES and n not in {2, 4, 5, 6, 7, 8, 13, 14}
)


def test_not_checkable_only_with_a_reason_and_no_attached_property() -> None:
    verdicts = {n: _verdict(n) for n in EQUATIONS}
    assert len(verdicts) == 70
    for n, ev in verdicts.items():
        if ev.verdict is Verdict.NOT_CHECKABLE:
            assert n in NOT_CHECKABLE and n not in PROPERTIES and ev.note, n
        if n in PROPERTIES:
            assert ev.verdict is not Verdict.NOT_CHECKABLE, n  # the attached property was decided


# --- notation slips vs mathematical errata --------------------------------------------------------------


def test_every_differing_equation_has_a_computed_category() -> None:
    for n in _differs():
        ev = _verdict(n)
        assert ev.category in (pv.NOTATION_SLIP, pv.MATHEMATICAL), n
        if ev.category == pv.NOTATION_SLIP:
            _, fix = pv.NOTATION[n]
            d = ev.derivation
            assert compare(fix(EQUATIONS[n].expression), d.expression, given=d.given).verdict is Verdict.VERIFIED
            assert ev.note.startswith("Notation slip"), n
    for n in EQUATIONS:
        if _verdict(n).verdict is not Verdict.DIFFERS:
            assert _verdict(n).category is None, n
    assert {n for n in _differs() if _verdict(n).category == pv.NOTATION_SLIP} == set(pv.NOTATION)


@pytest.mark.parametrize("number", sorted(pv.NOTATION))
def test_a_fix_that_does_not_repair_gives_mathematical(number: int, monkeypatch: pytest.MonkeyPatch) -> None:
    description, _ = pv.NOTATION[number]
    monkeypatch.setitem(pv.NOTATION, number, (description, lambda e: e))  # "fix" = the printed form
    assert check_equation(number).category == pv.MATHEMATICAL


# --- properties attached by the text ---------------------------------------------------------------------


@pytest.mark.parametrize(("number", "s_sign", "sd_sign"), [(41, -1, 1), (42, 1, -1), (43, 1, 1), (44, -1, -1)])
def test_surface_cases_numerically(number: int, s_sign: int, sd_sign: int) -> None:
    """|S| along S(t) = S + Sdot t: decreasing for (41), (42), increasing for (43), (44)."""
    rng = random.Random(number)
    towards = s_sign != sd_sign
    assert check_equation(number).verdict is Verdict.VERIFIED
    for _ in range(50):
        s0, sd = s_sign * rng.uniform(0.1, 5), sd_sign * rng.uniform(0.1, 5)
        h = 1e-3 * abs(s0 / sd)
        assert (abs(s0 + sd * h) < abs(s0)) == towards


def test_69_property_counterexample_reproduces_with_fractions() -> None:
    ev = check_equation(69)
    assert ev.verdict is Verdict.DIFFERS and ev.category == pv.MATHEMATICAL
    point = {name: Fraction(int(v.p), int(v.q)) for name, v in ev.outcome.counterexample.point}
    force, ff_min = point["f"], point["ff_min"]
    assert force > 0 and force > ff_min  # a compressive force at a + -> - crossing ((61), K_d = 0)
    assert not (force - ff_min) / 2 < force  # the printed (69) is not below it: (63) can hold


def test_69_property_follows_the_printed_law(monkeypatch: pytest.MonkeyPatch) -> None:
    old = EQUATIONS[69]
    midpoint = Printed(69, (S.f + S.ff_min) / 2, old.latex, old.symbols, old.reason)
    monkeypatch.setitem(EQUATIONS, 69, midpoint)
    assert check_equation(69).verdict is Verdict.VERIFIED


@pytest.mark.parametrize("number", [59, 64])
def test_crossing_properties_follow_the_flow(number: int, monkeypatch: pytest.MonkeyPatch) -> None:
    assert check_equation(number).verdict is Verdict.VERIFIED
    real = proofs.symbolic.claims.model.acceleration
    monkeypatch.setattr(proofs.symbolic.claims.model, "acceleration", lambda **kw: real(**kw) + S.x**2)
    assert check_equation(number).verdict is Verdict.NOT_CHECKABLE


def test_an_undecided_sign_leaves_a_property_not_checkable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(proofs.symbolic.claims, "_decide", lambda expr, sign: None)
    for n in (41, 42, 43, 44):
        assert check_equation(n).verdict is Verdict.NOT_CHECKABLE


@pytest.mark.parametrize("number", SCALAR)
def test_scalar_equation_against_numeric_model(number: int) -> None:
    entry, derivation = EQUATIONS[number], derive_all()[number]
    verdict = check_equation(number).verdict
    rng = random.Random(1000 + number)
    agree = []
    for _ in range(12):
        p = _point(rng)
        oracle = _oracle(number, p)
        extra: dict = {}
        if isinstance(oracle, tuple):
            oracle, extra = oracle
        values = {**p, **_relations(number, p), **extra}
        if number == 50:
            printed, derived = float(entry.expression), float(sp.N(derivation.expression))
        else:
            printed, derived = _num(entry.expression, values), _num(derivation.expression, values)
        if _is_relation(entry.expression):
            assert _is_zero(derived), f"({number}) derived relation fails on the numeric model"
            agree.append(_is_zero(printed))
            continue
        if oracle is not None:
            assert _agree(derived, oracle), f"({number}) derived {derived} != oracle {oracle}"
            agree.append(_agree(printed, oracle))
        else:
            agree.append(_agree(printed, derived))
    if verdict is Verdict.VERIFIED:
        assert all(agree), f"({number}) verified but printed differs numerically"
    else:
        assert verdict is Verdict.DIFFERS and not all(agree), f"({number}) differs but never numerically"


def test_piecewise_cases_19_21_at_zero_stiffness() -> None:
    rng = random.Random(7)
    for number in (19, 21):
        pw = EQUATIONS[number].expression
        derived = derive_all()[number].expression
        for _ in range(5):
            p = {**_point(rng), S.K_d: 0.0}
            oracle = _oracle(number, p)
            assert _same(_num(derived, p), oracle)
            assert _same(_num(pw.args[1].expr, p), oracle)  # the printed K_d = 0 line is right
            p[S.K_d] = rng.uniform(0.5, 3)
            assert not _same(_num(pw.args[0].expr, p), _oracle(number, p))  # the K_d != 0 line is not


def test_switching_laws_choose_the_smaller_vdot() -> None:
    """(39) and (56): the derived laws pick the value with the smaller Vdot; the printed (39) does not."""
    rng = random.Random(3)
    wrong_39 = 0
    for _ in range(200):
        p = _point(rng)
        x, v = p[S.x], p[S.xdot]
        vd = {mass: _vdot(p, M_d=mass) for mass in (p[S.m_min], p[S.m_max])}
        best = min(vd, key=vd.get)
        a = _flow(p).acceleration(x, v)
        values = {**p, S.xddot: a}
        chosen = _num(derive_all()[39].expression, values).real
        assert math.isclose(chosen, best)
        wrong_39 += not math.isclose(_num(EQUATIONS[39].expression, values).real, best)
        vf = {feed: _vdot(p, ff=feed) for feed in (p[S.ff_min], p[S.ff_max])}
        best_ff = min(vf, key=vf.get)
        assert p[S.M_d] < p[S.K_d] + p[S.K_e]
        assert math.isclose(_num(derive_all()[56].expression, values).real, best_ff)
        assert math.isclose(_num(EQUATIONS[56].expression, values).real, best_ff)
    assert wrong_39 > 20


def test_law_52_follows_the_numeric_derivative() -> None:
    rng = random.Random(5)
    for _ in range(50):
        p = _point(rng)
        slope = _fd(p, "K_d")
        expected = p[S.k_max] if slope < 0 else p[S.k_min]
        for law in (EQUATIONS[52].expression, derive_all()[52].expression):
            assert math.isclose(_num(law, p).real, expected)


def test_sign_of_54_and_law_56_reverse_when_the_mass_is_large() -> None:
    """(55): M_d << K_d + K_e is what makes (56) follow from (54); with M_d > K_d + K_e it reverses."""
    p = {**_point(random.Random(1)), S.M_d: 100.0, S.K_d: 0.0, S.K_e: 10.0, S.xdot: 1.0}
    assert _fd(p, "ff") < 0  # increasing ff lowers Vdot although xdot > 0: (56) would choose ff_min


def test_robot_equations_against_numpy() -> None:
    rng = np.random.default_rng(11)
    n = 2

    def rand(*shape: int) -> np.ndarray:
        return rng.uniform(-2, 2, size=shape)

    a = rand(n, n)
    d = a @ a.T + n * np.eye(n)  # positive definite joint inertia
    jm, jd = rand(n, n) + 3 * np.eye(n), rand(n, n)
    tau, fv, h, g, qd = rand(n, 1), rand(n, 1), rand(n, 1), rand(n, 1), rand(n, 1)
    md = rand(n, n) + 3 * np.eye(n)
    bd, kd = rand(n, n), rand(n, n)
    fext, ffv, xv, xdv = rand(n, 1), rand(n, 1), rand(n, 1), rand(n, 1)
    base = {
        S.J: jm,
        S.J_dot: jd,
        S.D: d,
        S.H: h,
        S.G: g,
        S.q_dot: qd,
        S.F_vec: fv,
        S.tau: tau,
        S.M_dmat: md,
        S.B_dmat: bd,
        S.K_dmat: kd,
        S.F_ext_vec: fext,
        S.FF_vec: ffv,
        S.X_vec: xv,
        S.X_dot_vec: xdv,
        S.x_vec: rand(n, 1),
        S.x_dot_vec: rand(n, 1),
    }
    qdd = np.linalg.solve(d, tau - jm.T @ fv - h - g)
    assert _is_zero(_num(EQUATIONS[2].expression, {**base, S.q_ddot: qdd}))
    # (4) with J(t) = J + t Jdot, qdot(t) = qdot + t qddot at t = 0
    q1 = rand(n, 1)
    assert _is_zero(_num(EQUATIONS[4].expression, {**base, S.q_ddot: q1, S.X_ddot_vec: jd @ qd + jm @ q1}))
    xdd = rand(n, 1)
    assert _is_zero(
        _num(
            EQUATIONS[5].expression, {**base, S.X_ddot_vec: xdd, S.q_ddot: np.linalg.solve(jm, xdd - jd @ qd)}
        )
    )
    assert _is_zero(_num(EQUATIONS[6].expression, {**base, S.X_ddot_vec: jm @ qdd + jd @ qd}))
    tau_c = h + g - d @ np.linalg.solve(jm, jd @ qd)
    xdd_7 = jm @ np.linalg.solve(d, tau_c - jm.T @ fv - h - g) + jd @ qd
    assert _is_zero(_num(EQUATIONS[7].expression, {**base, S.X_ddot_vec: xdd_7}))
    m_q = -np.linalg.inv(jm @ np.linalg.inv(d) @ jm.T)
    assert _same(_num(EQUATIONS[8].expression, base), m_q)
    assert np.all(np.linalg.eigvalsh(m_q) < 0)  # the claim on (8): negative definite
    xdd_d = np.linalg.solve(md, fext + ffv - bd @ xdv - kd @ xv)
    qdd_d = np.linalg.solve(jm, xdd_d - jd @ qd)
    parts = _num(EQUATIONS[13].expression, {**base, S.X_ddot_d_vec: xdd_d, S.q_ddot_d: qdd_d})
    assert _is_zero(parts[0]) and not _is_zero(parts[1])  # lower-case x in the second line
    # (14): the printed torque makes the robot of (1) follow the impedance (12)
    tau_14 = _num(EQUATIONS[14].expression.rhs, base).real
    closed = jm @ np.linalg.solve(d, tau_14 - jm.T @ fv - h - g) + jd @ qd
    assert np.allclose(closed, xdd_d)


def test_counterexamples_reproduce_numerically() -> None:
    for number in sorted(_differs()):
        ev = _verdict(number)
        ce = ev.outcome.counterexample
        assert ce is not None, number
        assert abs(complex(sp.N(ce.printed)) - complex(sp.N(ce.derived))) > 1e-12, number
        text = ce.describe()
        assert "printed" in text and "derived" in text


def test_counterexample_point_for_19_by_hand() -> None:
    ce = check_equation(19).outcome.counterexample
    point = {name: value for name, value in ce.point}
    kd, ke, feed, xe = (point[k] for k in ("K_d", "K_e", "ff", "x_e"))
    printed = (feed + (kd + ke) * xe) / (kd + ke)
    derived = (feed + ke * xe) / (kd + ke)
    assert printed == ce.printed and derived == ce.derived and printed != derived


def test_a_wrong_transcription_is_caught() -> None:
    """Mutations of correct entries must turn 'verified' into 'differs'."""
    d34 = derive_all()[34]
    mutated = EQUATIONS[34].expression.xreplace({S.B_e: 2 * S.B_e})
    assert compare(mutated, d34.expression, given=d34.given).verdict is Verdict.DIFFERS
    d16 = derive_all()[16]
    wrong = sp.Eq(S.ff - S.K_e * S.x_e, EQUATIONS[16].expression.rhs)
    assert compare(wrong, d16.expression, given=d16.given).verdict is Verdict.DIFFERS
    law = sp.Piecewise((S.ff_min, S.xdot < 0), (S.ff_max, S.xdot > 0))
    assert compare(law, derive_all()[56].expression).verdict is Verdict.DIFFERS
    assert (
        compare(sp.Rational(44272, 10**6), derive_all()[50].expression, decimals=6).verdict
        is Verdict.VERIFIED
    )
    assert (
        compare(sp.Rational(4428, 10**5), derive_all()[50].expression, decimals=5).verdict is Verdict.DIFFERS
    )


def test_report_api() -> None:
    assert check_equation(31).verdict is Verdict.DIFFERS
    assert set(derive_all()) >= set(range(2, 71)) - NOT_CHECKABLE - PROPERTIES - {49}


# --- the notes are chosen by the verdict ----------------------------------------------------------------


@pytest.mark.parametrize("number", sorted(pv._EXPLAIN))
def test_explanation_is_printed_only_for_the_verdict_it_is_written_for(number: int) -> None:
    from proofs.symbolic.compare import Outcome

    for verdict in Verdict:
        note = pv._note(number, None, Outcome(verdict, "a reason"))
        for written_for, text in pv._EXPLAIN[number].items():
            assert (text in note) == (written_for is verdict), (number, verdict, written_for)


def test_a_verified_equation_that_comes_out_differing_loses_its_verified_prose(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from proofs.symbolic.compare import Counterexample, Outcome

    prose = pv._EXPLAIN[48][Verdict.VERIFIED]
    assert check_equation(48).verdict is Verdict.VERIFIED and prose in check_equation(48).note
    forced = Outcome(Verdict.DIFFERS, "forced", Counterexample((), sp.Integer(1), sp.Integer(0)))
    monkeypatch.setattr(pv, "compare", lambda *args, **kw: forced)
    changed = check_equation(48)
    assert changed.verdict is Verdict.DIFFERS and prose not in changed.note and "Counterexample" in changed.note


def test_the_note_on_50_is_written_from_the_numbers(monkeypatch: pytest.MonkeyPatch) -> None:
    """(49) at 10 kHz in plain floats, against the printed value of (50); a corrected print is 'as printed'."""
    import dataclasses

    value = 350e-6 * math.sqrt(1.6 * 1.0e4)
    entry = EQUATIONS[50]
    printed = f"{float(entry.expression):.{entry.decimals}f}"
    note = check_equation(50).note
    assert f"= {value:.{entry.decimals + 1}f} g" in note and f"the print has {printed}" in note
    digits = f"{value:.{entry.decimals + 1}f}"
    dropped = next(d for i, d in enumerate(digits) if digits[:i] + digits[i + 1:] == printed)
    assert f"with a {dropped} dropped" in note
    fixed = dataclasses.replace(entry, expression=sp.Rational(round(value * 10**6), 10**6))
    monkeypatch.setitem(pv.EQUATIONS, 50, fixed)
    corrected = check_equation(50)
    assert corrected.verdict is Verdict.VERIFIED and "as printed" in corrected.note and "dropped" not in corrected.note

"""Verdicts on the paper's claims: sentences and tables attached to equations.

Verdict words (:class:`ClaimVerdict`):

``confirmed``
    the algebra proves the statement as written;
``contradicted``
    the algebra proves its negation (a counter-case is given);
``refined``
    true only with an extra condition, or true of a corrected statement (both are given);
``not_checkable``
    the algebra cannot decide it (the reason is given, e.g. a sign sympy cannot decide);
``editorial``
    not a mathematical statement (a fact about practice, a recommendation): no verdict of
    the algebra applies; the reason is given, and what the model does decide is in the note.

Every verdict is computed: each ``_claim_*`` function derives it with sympy from
:mod:`proofs.symbolic.derivations`, :mod:`proofs.symbolic.model` and :mod:`proofs.symbolic.rebound`, reading the
printed objects from :mod:`proofs.symbolic.paper` (quotes in :data:`proofs.symbolic.paper.QUOTES`, tables in
:data:`proofs.symbolic.paper.TABLES`, equations in :data:`proofs.symbolic.paper.EQUATIONS`).

Signs are three-state (:func:`_decide`): ``True`` (proved), ``False`` (its negation proved)
or ``None`` (sympy cannot decide). An undecided sign gives ``not_checkable``, never a
confirmation or a contradiction. A claim whose verdict rests on the paper's numerical
values only has ``scope == "paper values"``; ``"general"`` means proved for every admissible
value of the symbols.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from enum import StrEnum

import sympy as sp

from . import derivations as dv
from . import model
from .compare import evaluate, is_zero, sample_point
from .paper import EQUATIONS, QUOTES, TABLES
from .rebound import feedforward_rebound, mass_rebound, phase1, phase2_time
from .robot import explicit_robot
from .symbols import (
    B_d,
    D,
    J,
    K_d,
    K_e,
    M_d,
    f,
    ff,
    ff_max,
    ff_min,
    k,
    k_max,
    k_min,
    m,
    m_max,
    m_min,
    v0,
    x,
    x_e,
    x_inf,
    xddot,
    xdot,
)

__all__ = ["ClaimVerdict", "Claim", "check_claims", "sign_table", "PAPER_VALUES", "GENERAL", "PAPER"]

PAPER_VALUES = {
    "M_d": 10,
    "B_d": 10,
    "K_d": 0,
    "ff": 1000,
    "K_e": 100000,
    "B_e": 10,
    "x_e": 0,
    "v0": sp.Rational(1, 10),
}
"""Simulation values of section 3.2.1 (and section 4: ``v0 = 0.1`` m/s)."""

GENERAL = "general"
"""Scope of a verdict proved for every admissible value of the symbols."""
PAPER = "paper values"
"""Scope of a verdict that rests on the paper's numerical values only."""

UNDECIDED = "sympy could not decide a sign that the verdict needs"


class ClaimVerdict(StrEnum):
    """Verdict on one claim."""

    CONFIRMED = "confirmed"
    CONTRADICTED = "contradicted"
    REFINED = "refined"
    NOT_CHECKABLE = "not_checkable"
    EDITORIAL = "editorial"


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, as checked.

    Attributes
    ----------
    id
        Key of :data:`proofs.symbolic.paper.QUOTES` (or ``table-N``).
    equations
        The equations it is attached to (sorted).
    statement
        The quoted sentence (or the table).
    verdict
        See :class:`ClaimVerdict`.
    derived
        LaTeX of what the algebra gives.
    note
        The argument, in one paragraph.
    scope
        :data:`GENERAL` (proved for all admissible values) or :data:`PAPER` (the verdict rests on
        the paper's numerical values only).
    reason
        Why the verdict is ``not_checkable`` or ``editorial`` (empty otherwise).
    """

    id: str
    equations: tuple[int, ...]
    statement: str
    verdict: ClaimVerdict
    derived: str
    note: str
    scope: str = GENERAL
    reason: str = ""


C, X, R = ClaimVerdict.CONFIRMED, ClaimVerdict.CONTRADICTED, ClaimVerdict.REFINED
NC, ED = ClaimVerdict.NOT_CHECKABLE, ClaimVerdict.EDITORIAL
_L = sp.latex
Answer = bool | None


def _decide(expr: sp.Expr, sign: str) -> Answer:
    """Three-state sign: does sympy prove ``expr`` has ``sign`` (``"positive"``, ``"negative"``,
    ``"nonnegative"``...)? ``True``/``False`` when proved either way, ``None`` when undecided.

    This is the one place where the claims ask sympy for a sign.
    """
    answer = getattr(expr, f"is_{sign}")
    if answer is None:
        answer = getattr(sp.simplify(expr), f"is_{sign}")
    return None if answer is None else bool(answer)


def _pos(expr: sp.Expr) -> Answer:
    return _decide(expr, "positive")


def _neg(expr: sp.Expr) -> Answer:
    return _decide(expr, "negative")


def _all(*answers: Answer) -> Answer:
    """Three-valued AND: ``False`` if any is ``False``, else ``None`` if any is undecided."""
    if any(a is False for a in answers):
        return False
    if any(a is None for a in answers):
        return None
    return True


def _not(answer: Answer) -> Answer:
    return None if answer is None else not answer


def _zero(expr: sp.Expr, seed: int = 0) -> Answer:
    """Three-state identity test: ``True`` if ``expr`` simplifies to 0, ``False`` if it is
    nonzero at a random rational point, ``None`` otherwise."""
    if is_zero(expr):
        return True
    rng = random.Random(seed)
    symbols = {s for s in expr.free_symbols if isinstance(s, sp.Symbol)}
    for _ in range(20):
        value = evaluate(expr, sample_point(symbols, rng))
        if value is not None and value != 0:
            return False
    return None


def _pick(answer: Answer, when_true: ClaimVerdict, when_false: ClaimVerdict) -> ClaimVerdict | None:
    return None if answer is None else (when_true if answer else when_false)


def _claim(
    cid: str,
    eqs: tuple[int, ...],
    verdict: ClaimVerdict | None,
    derived: str,
    note: str,
    *,
    scope: str = GENERAL,
    reason: str = "",
) -> Claim:
    """A :class:`Claim`; ``verdict=None`` (an undecided computation) gives ``not_checkable``."""
    if verdict is None:
        verdict, reason = NC, reason or UNDECIDED
    if verdict in (NC, ED) and not reason:  # pragma: no cover - programming error
        raise ValueError(f"{cid}: a {verdict} verdict needs its reason")
    if verdict not in (NC, ED):
        reason = ""
    return Claim(cid, tuple(sorted(eqs)), QUOTES[cid], verdict, derived, note, scope, reason)


# --- section 2 -------------------------------------------------------------------------------


def _damping_ratio() -> sp.Expr:
    poly = sp.Poly(dv.eq_18().expression, M_d)  # discriminant; zeta^2 = b^2 / (4 M K)
    b2 = poly.coeff_monomial(1)
    kk = -poly.coeff_monomial(M_d) / 4
    return sp.sqrt(sp.factor(b2)) / (2 * sp.sqrt(M_d * sp.factor(kk)))


def _claim_damped() -> Claim:
    z = _damping_ratio()
    ok = _all(_pos(sp.diff(z, B_d)), _neg(sp.diff(z, M_d)), _neg(sp.diff(z, K_d)))
    return _claim(
        "damped-parameters",
        (17, 18),
        _pick(ok, C, X),
        r"\zeta = " + _L(z),
        "The damping ratio of (16) increases with B_d and decreases with M_d and K_d.",
    )


def _claim_kd_zero() -> Claim:
    f_inf = dv.final_force()
    at_zero = sp.simplify(f_inf.subs(K_d, 0))
    ok = _all(_zero(at_zero - ff), _zero(sp.diff(f_inf, K_e).subs(K_d, 0)), _zero(sp.diff(f_inf, x_e).subs(K_d, 0)))
    return _claim(
        "kd-zero-force",
        (21,),
        _pick(ok, C, X),
        r"f_\infty|_{K_d=0} = " + _L(at_zero),
        "With K_d = 0 the final force is ff, independent of K_e and x_e; with K_d > 0 it is "
        "K_e (ff - K_d x_e)/(K_d + K_e), which depends on the environment.",
    )


def _claim_tracking(final_force: sp.Expr | None = None) -> Claim:
    """``ff = F_ref`` gives zero tracking error by (21), with the K_d = 0 that section 2.4 sets just before."""
    f_inf = dv.final_force() if final_force is None else final_force
    f_ref = sp.Symbol("F_ref", real=True)
    error = sp.factor((f_inf - f_ref).subs(ff, f_ref))
    premise = _zero(error.subs(K_d, 0))  # the section's K_d = 0
    without = _zero(error)  # any K_d >= 0
    note = "Zero tracking error with ff = F_ref for every environment needs K_d = 0, which section 2.4 sets in the "
    note += "sentence before; " + (
        "it then holds for every K_e and x_e." if premise else "even then the error is not zero."
    )
    if without is False:
        note += " With K_d > 0 the error is nonzero unless ff = -K_e x_e by coincidence."
    return _claim(
        "21-tracking",
        (21,),
        _pick(premise, C, X),
        r"f_\infty - F_{ref}\big|_{ff = F_{ref}} = " + _L(error),
        note,
    )


def _claim_underdamped() -> Claim:
    """Under (25), the discriminant (18) and the roots (17): overdamped, not underdamped."""
    disc = dv.eq_18().expression
    crit = sp.factor(sp.solve(disc, M_d)[0])
    p = sp.Symbol("p", positive=True)
    under_25 = {M_d: crit / (1 + p)}  # every M_d < crit, (25)
    roots = list(dv.eq_17().expression)
    total = sp.simplify(sum(roots).xreplace(under_25))
    product = sp.simplify((roots[0] * roots[1]).xreplace(under_25))
    over = _all(_pos(disc.xreplace(under_25)), _neg(total), _pos(product))
    verdict = X if over else (C if _neg(disc.xreplace(under_25)) else None)
    return _claim(
        "25-underdamped",
        (18, 25),
        verdict,
        r"M_d < " + _L(crit) + r" \Leftrightarrow (18) > 0:\ s_1 \ne s_2 \text{ real},\ s_{1,2} < 0",
        "Under (25) the discriminant (18) is positive: two distinct real negative roots, an OVERdamped "
        "system. The bullet list of 2.4 and the abstract say overdamped; the sentence before (25) and "
        "the conclusions ('to make the system underdamped') say the opposite.",
    )


# --- section 3.1 -----------------------------------------------------------------------------


def _claim_ellipse() -> Claim:
    e = sp.Symbol("E", positive=True)
    x_axis, v_axis = sp.sqrt(2 * e / k), sp.sqrt(2 * e / m)
    ok = _all(_neg(sp.diff(x_axis, k)), _neg(sp.diff(v_axis, m)))
    return _claim(
        "ellipse-axes",
        (28, 30),
        _pick(ok, R, X),
        r"x_{extreme} = \pm" + _L(x_axis) + r",\ \dot{x}_{extreme} = \pm" + _L(v_axis),
        "Decreasing k enlarges the position semi-axis and decreasing m the velocity semi-axis. With "
        "x on the horizontal axis (the usual phase plane; Fig. 4 starts at (x, xdot) = (0, 0.1)) "
        "decreasing k makes the ellipse WIDER and decreasing m HIGHER: the sentence holds only if the "
        "velocity is on the horizontal axis.",
    )


def _positive_root(roots: Iterable[sp.Expr]) -> sp.Expr | None:
    """The one root proved positive (``None`` when no root, or more than one, is)."""
    found = [r for r in roots if _pos(r)]
    return found[0] if len(found) == 1 else None


def _claim_quadrants() -> Claim:
    v = sp.Symbol("v", positive=True)
    energy = dv.energy()
    k_lo, k_hi = sp.Symbol("k_min", positive=True), sp.Symbol("k_max", positive=True)
    lo = {m: m_min, k: k_hi}  # odd quadrants: moving away from equilibrium
    hi = {m: m_max, k: k_lo}  # even quadrants: returning
    e1 = energy.xreplace(lo).subs({x: 0, xdot: v})
    x_far = _positive_root(sp.solve(sp.Eq(energy.xreplace(lo).subs(xdot, 0), e1), x))
    v_back = None
    if x_far is not None:
        e2 = energy.xreplace(hi).subs({xdot: 0, x: x_far})
        v_back = _positive_root(sp.solve(sp.Eq(energy.xreplace(hi).subs(x, 0), e2), xdot))
    if v_back is None:
        return _claim(
            "quadrant-switching",
            (26, 27, 28, 29, 30),
            None,
            r"\text{undecided}",
            "The crossing points are the positive roots of the energy balance; sympy could not tell them.",
        )
    ratio = sp.simplify(v_back / v)
    ok = _zero(ratio**2 - m_min * k_lo / (m_max * k_hi))
    grow = {m_max: m_min + sp.Symbol("u", positive=True), k_hi: k_lo + sp.Symbol("w", positive=True)}
    contracts = _neg(sp.factor((ratio**2).xreplace(grow) - 1))  # ratio < 1 when m_min < m_max, k_min < k_max
    ratio = ratio.xreplace({k_lo: k_min, k_hi: k_max})
    return _claim(
        "quadrant-switching",
        (26, 27, 28, 29, 30),
        _pick(_all(ok, contracts), C, X),
        r"\frac{\dot{x}_{n+1}}{\dot{x}_n} = " + _L(ratio),
        "Composing the quarter ellipses of (26)-(30): each crossing of an axis is at the previous "
        "crossing of the same axis times sqrt(m_min k_min/(m_max k_max)) < 1 (any switching): the "
        "conservative system becomes dissipative.",
    )


def _claim_inertia() -> Claim:
    e = explicit_robot()
    w = sp.Matrix(sp.symbols("w0 w1", real=True))
    jm, dm = e[J], e[D]
    m_q = -(jm.T.adjugate() / jm.T.det()) * dm * (jm.adjugate() / jm.det())
    y = jm.adjugate() * w / jm.det()
    identity = is_zero(sp.simplify((w.T * m_q * w)[0] + (y.T * dm * y)[0]))
    return _claim(
        "8-inertia",
        (7, 8),
        R if identity else None,
        r"w^T M(q) w = -(J^{-1}w)^T D (J^{-1}w) < 0",
        "M(q) = -J^-T D J^-1 is negative definite (D is positive definite): it is MINUS the Cartesian "
        "inertia J^-T D J^-1. The minus sign comes from (1), which holds for F the force exerted by the "
        "robot; with F acting on the robot (the text's definition) F = +J^-T D J^-1 Xddot.",
        reason="" if identity else "the quadratic-form identity for M(q) did not simplify to 0",
    )


# --- section 3.2 -----------------------------------------------------------------------------


def _claim_distance() -> Claim:
    rho = sp.sqrt((x - x_inf) ** 2 + xdot**2)
    ok = _zero(dv.lyapunov() - rho**2 / 2)
    return _claim(
        "31-distance",
        (31,),
        _pick(ok, R, X),
        r"V = \tfrac{1}{2}\rho^2,\ \rho = " + _L(rho),
        "The corrected V is half the SQUARED distance to (x_inf, 0): a monotone function of it, "
        "which is all the argument needs.",
    )


def _claim_any_quadratic() -> Claim:
    a, b = sp.symbols("a b", positive=True)
    v = a / 2 * xdot**2 + b / 2 * (x - x_inf) ** 2
    vdot = (sp.diff(v, x) * xdot + sp.diff(v, xdot) * model.acceleration()).subs(x_inf, dv.final_position())
    d_mass = sp.factor(sp.diff(vdot, M_d) / (-a * xdot * model.acceleration() / M_d))
    d_ff = sp.factor(sp.diff(vdot, ff))
    physical = sp.simplify(d_ff.subs({a: M_d, b: K_d + K_e}))
    depends = _not(_zero(sp.diff(d_ff / xdot, b)))  # the ff derivative changes with the weights
    ok = _all(_zero(d_mass - 1), _zero(physical), depends)
    return _claim(
        "31-any-quadratic",
        (31, 38, 54),
        _pick(ok, R, X),
        r"V_w = \tfrac{a}{2}\dot{x}^2 + \tfrac{b}{2}(x-x_\infty)^2:\ \frac{\partial \dot{V}_w}{\partial ff} "
        r"= "
        + _L(d_ff),
        "For V_w the mass derivative is -a xdot xddot/M_d: law (39) is the same for all weights. The ff "
        "derivative changes sign with b/a: with the physical weights a = M_d, b = K_d + K_e it is "
        "identically 0 (then Vdot = -(B_d + B_e) xdot^2 whatever ff), so law (56) depends on the choice.",
    )


def _claim_derivative_of_square() -> Claim:
    rate = sp.diff(xdot**2, xdot) * xddot
    same = _zero(rate - xddot)
    return _claim(
        "39-derivative",
        (39,),
        _pick(same, C, X),
        r"\frac{d}{dt}\dot{x}^2 = " + _L(rate),
        "The derivative of xdot^2 (and of the kinetic energy M_d xdot^2/2) is proportional to xdot xddot, "
        "not to xddot: this is why law (39) must use the product, as Tables 1-5 do.",
    )


def _sgn(answer: int | None) -> str:
    return {1: ">0", -1: "<0"}.get(answer, "?")


def _sign_of(expr: sp.Expr) -> int | None:
    """``1`` or ``-1`` when sympy proves the sign of ``expr``, ``None`` when it cannot."""
    if _pos(expr):
        return 1
    if _neg(expr):
        return -1
    return None


def _times(*signs: int | None) -> int | None:
    out = 1
    for s in signs:
        if s is None:
            return None
        out *= s
    return out


def crossing_acceleration(feedforward: sp.Expr = ff) -> tuple[Answer, sp.Expr]:
    """Whether a crossing of ``S = xdot = 0`` forces the sign of ``xddot`` (statement 2 after (59), (64)).

    Returns ``(proved, a)`` with ``a = xddot`` on the surface. ``proved`` is ``True`` when the algebra
    shows that the velocity along the flow from any state ``(x, 0)`` is ``a * phi(t)`` with a fixed
    ``phi(0) = 0``, ``phi'(0) = 1``: then ``xdot`` goes from ``+`` to ``-`` iff ``a < 0`` (and from ``-``
    to ``+`` iff ``a > 0``); ``a = 0`` is a rest point, never a crossing. The steps: the flow is affine in
    ``(x, xdot)``; on the surface the distance to its equilibrium is a state-free multiple of ``a``;
    ``d xdot/dt = a``.
    """
    acc = model.acceleration(feedforward=feedforward)
    a = acc.subs(xdot, 0)
    if sp.Poly(acc, x, xdot).total_degree() > 1:
        return False, a  # not an affine flow: the argument does not apply
    (rest,) = sp.solve(a, x)
    multiple = sp.cancel((x - rest) / a)
    proportional = not (multiple.free_symbols & {x, xdot}) and _zero(multiple) is False
    first = _zero((sp.diff(xdot, x) * xdot + sp.diff(xdot, xdot) * acc).subs(xdot, 0) - a)
    return _all(proportional, first), a


def _crossing_sign(before: int) -> int | None:
    """Sign of ``xddot`` at a crossing of ``xdot = 0`` from the side ``sign(xdot) = before``."""
    proved, _ = crossing_acceleration()
    return -before if proved else None


def sign_table(number: int) -> tuple[tuple[str, str, str], ...]:
    """Tables 1-5 derived: rows ``(label, before, after)`` (Table 5: first, second phase).

    The third row is the sign of ``xdot xddot``; the mass follows the derived law (39). A cell
    is ``"?"`` where sympy cannot decide the sign.

    See Also
    --------
    proofs.check_claims : The claims the tables support.

    Examples
    --------
    >>> from proofs import sign_table
    >>> sign_table(1)[-1]  # Table 1, the mass row
    ('mass', 'm_max', 'm_min')
    """
    law = dv.mass_law()

    def mass(product: int | None) -> str:
        return "?" if product is None else str(law.subs({xdot: product, xddot: 1}))

    if number in (1, 2):  # xddot crosses 0: + -> - (1) or - -> + (2)
        a_before = 1 if number == 1 else -1
        jerk_coeff = sp.simplify(model.jerk_in_acceleration().subs(xddot, 0) / xdot)  # -(K_d+K_e)/M_d
        # on S_2 the jerk, jerk_coeff * xdot, has the sign of the crossing, -a_before
        vel = _times(-a_before, _sign_of(jerk_coeff))
        return (
            ("Acceleration", _sgn(a_before), _sgn(-a_before)),
            ("Velocity", _sgn(vel), _sgn(vel)),
            (r"\dot{x}\ddot{x}", _sgn(_times(vel, a_before)), _sgn(_times(vel, -a_before))),
            ("mass", mass(_times(vel, a_before)), mass(_times(vel, -a_before))),
        )
    if number in (3, 4):  # xdot crosses 0: the sign of xddot follows from the crossing
        v_before = 1 if number == 3 else -1
        acc = _crossing_sign(v_before)
        return (
            ("Velocity", _sgn(v_before), _sgn(-v_before)),
            ("Acceleration", _sgn(acc), _sgn(acc)),
            (r"\dot{x}\ddot{x}", _sgn(_times(v_before, acc)), _sgn(_times(-v_before, acc))),
            ("mass", mass(_times(v_before, acc)), mass(_times(-v_before, acc))),
        )
    if number == 5:  # free motion, K_d = 0, ff > 0: phase 1 xdot < 0; phase 2 0 < xdot < ff/B_d
        a = model.acceleration(contact=False).subs(K_d, 0)
        ffp, u = sp.Symbol("ff", positive=True), sp.Symbol("u", positive=True)
        phase1 = a.subs({ff: ffp, xdot: -u})  # u = |xdot|
        phase2 = a.subs({ff: ffp, xdot: ffp / B_d / (1 + u)})  # any 0 < xdot < ff/B_d
        a1, a2 = _sign_of(phase1), _sign_of(phase2)
        return (
            ("Acceleration", _sgn(a1), _sgn(a2)),
            ("Velocity", "<0", ">0"),
            (r"\dot{x}\ddot{x}", _sgn(_times(-1, a1)), _sgn(a2)),
            ("mass", mass(_times(-1, a1)), mass(a2)),
        )
    raise KeyError(f"table: expected 1..5, got {number}")


def _claim_table(number: int, printed_rows: tuple[tuple[str, str, str], ...] | None = None) -> Claim:
    printed = TABLES[number].rows if printed_rows is None else printed_rows
    derived = sign_table(number)
    undecided = any("?" in row[1:] for row in derived)
    values_ok = all(p[1:] == d[1:] for p, d in zip(printed, derived, strict=True))
    labels_ok = all(p[0] == d[0] for p, d in zip(printed, derived, strict=True))
    note = {
        True: "Every sign and mass as printed." if values_ok else "Signs or masses differ from the print.",
        False: ("Every sign and mass as printed" if values_ok else "Signs or masses differ from the print")
        + "; the third row is labelled xddot in the print but holds the signs of xdot xddot (the acceleration "
        "row above it has other signs).",
    }[labels_ok]
    if number in (1, 2):
        note += " On S_2 the jerk is -(K_d + K_e) xdot/M_d (47), which fixes the sign of the velocity."
    if number in (3, 4):
        note += " On S_1 the velocity along the flow is xddot times a fixed function with slope 1 at the switch."
    if number == 5:
        note += (
            " Phase 1: M xddot = ff - B_d xdot > 0 for xdot < 0, ff > 0; phase 2 from rest: 0 < xdot < "
            "ff/B_d. With the printed (39) (xddot alone) the mass would be m_max in both phases."
        )
    return Claim(
        f"table-{number}",
        (39, 45) if number < 5 else (39, 70),
        f"Table {number}: " + TABLES[number].caption,
        NC if undecided else (C if values_ok else X),
        _table_latex(derived),
        note,
        GENERAL,
        UNDECIDED if undecided else "",
    )


def _table_latex(rows: tuple[tuple[str, str, str], ...]) -> str:
    def cell(value: str) -> str:
        return (
            value.replace(">", "{>}")
            .replace("<", "{<}")
            .replace("m_min", "m_{min}")
            .replace("m_max", "m_{max}")
        )

    def label(name: str) -> str:
        return name if "\\" in name else r"\text{" + name + "}"

    return r";\ ".join(f"{label(r[0])}: {cell(r[1])}, {cell(r[2])}" for r in rows)


def _claim_tables_summary() -> Claim:
    masses = [sign_table(n)[3][2] for n in (1, 2, 3, 4)]
    ok = None if "?" in masses else masses == ["m_min", "m_min", "m_max", "m_max"]
    return _claim(
        "tables-1-4",
        (39, 45),
        _pick(ok, C, X),
        r"S_2: \to m_{min};\ S_1: \to m_{max}",
        "From the derived Tables 1-4.",
    )


def _claim_opposite() -> Claim:
    p, q = sp.symbols("p q", positive=True)
    s_, sd = sp.symbols("S Sdot", real=True)
    rate = sp.diff(s_**2 / 2, s_) * sd  # d/dt of half the squared distance to S = 0
    cases = ({s_: -p, sd: q}, {s_: p, sd: -q})  # (41), (42): opposite signs
    decreasing = _all(*(_neg(rate.xreplace(c)) for c in cases))
    return _claim(
        "opposite-signs",
        (41, 42, 43, 44),
        _pick(decreasing, X, C),
        r"\frac{d}{dt}\tfrac{1}{2}S^2 = S\dot{S} < 0 \text{ when } \operatorname{sign} S "
        r"\ne \operatorname{sign}\dot{S}",
        "With opposite signs S Sdot < 0: the distance to the surface DECREASES (as (41)-(42) and Fig. 7 "
        "say).",
    )


def _claim_no_sliding_s1() -> Claim:
    g = sp.expand(M_d * model.acceleration())
    ok = M_d not in g.free_symbols
    return _claim(
        "46-no-sliding",
        (46,),
        C if ok else None,
        r"\dot{S}_1 = g/M_d,\ g = " + _L(g),
        "g does not depend on M_d, so a positive mass cannot change the sign of Sdot_1.",
        reason="" if ok else "g depends on M_d",
    )


def _claim_no_sliding_s2() -> Claim:
    on = model.jerk_in_acceleration().subs(xddot, 0)
    ok = _neg(on / xdot)
    return _claim(
        "48-no-sliding",
        (47, 48),
        _pick(ok, C, X),
        r"\dot{S}_2|_{\ddot{x}=0} = " + _L(on),
        "Exact on S_2: the sign is -sign(xdot) for every positive mass.",
    )


def _noise_claim(cid: str, band: int, printed: sp.Rational, decimals: int) -> Claim:
    value = dv.noise(sp.Rational(350, 10**6), band)
    ok = abs(sp.N(value, 30) - printed) <= sp.Rational(5, 10 ** (decimals + 1))
    return _claim(
        cid,
        (49,),
        C if ok else X,
        r"N = " + _L(value) + " = " + f"{float(value):.6g}" + r"\,g",
        f"(49) at {band} Hz with N_0 = 350 ug/sqrt(Hz).",
    )


def _claim_needs_ke() -> Claim:
    sigma = dv.eq_51().expression
    depends = _not(_zero(sp.diff(sigma, K_e)))
    return _claim(
        "52-needs-ke",
        (51, 52),
        _pick(depends, C, X),
        r"\partial_{K_e}(51) \ne 0",
        "The switching function (51) depends on K_e (and x_e): it cannot be evaluated without them.",
    )


def _claim_damping() -> Claim:
    d53 = dv.eq_53().expression
    ok = _decide(-d53, "nonnegative")
    return _claim(
        "53-dissipative",
        (53,),
        _pick(ok, C, X),
        r"\frac{\partial \dot{V}}{\partial B_d} = " + _L(d53) + r"\le 0",
        "Never positive: the largest admissible B_d is best everywhere, so there is nothing to switch.",
    )


def _claim_mass_small() -> Claim:
    exact = dv.eq_54().expression
    eps = sp.Symbol("epsilon", positive=True)
    relative = sp.simplify((exact * M_d / xdot).subs(K_e, M_d / eps - K_d))  # (54) = (xdot/M_d) relative
    (needed,) = sp.solve(relative, eps)  # the sign of (54) is that of xdot iff eps < needed
    at_paper = (M_d / (K_d + K_e)).subs({M_d: PAPER_VALUES["M_d"], K_d: 0, K_e: PAPER_VALUES["K_e"]})
    return _claim(
        "55-mass-small",
        (54, 55, 56),
        ED,
        r"\frac{\partial \dot{V}}{\partial ff} = \frac{\dot{x}}{M_d}("
        + _L(relative)
        + r"),\ \epsilon = \frac{M_d}{K_d+K_e};\ \operatorname{sign} = \operatorname{sign}\dot{x} \Leftrightarrow "
        r"\epsilon < "
        + _L(needed)
        + r";\ \epsilon_{paper} = "
        + _L(at_paper),
        f"What the model decides: the sign of (54), all that (56) uses, is that of xdot exactly iff "
        f"M_d/(K_d + K_e) < {needed} in the units in which V adds xdot^2 and (x - x_inf)^2; with the paper's "
        f"values (SI) the ratio is {at_paper}. Equation (55) itself is checked as the leading term.",
        reason="a statement about practical robotic applications (an empirical premise), and it compares a mass "
        "with a stiffness, whose ratio depends on the units: not a consequence of the model",
    )


# --- section 3.2.4: sliding under the feedforward law ----------------------------------------


def _claim_61_sign() -> Claim:
    plus, a = crossing_acceleration(ff_min)  # field before a + -> - switch, (61)
    minus, _ = crossing_acceleration(ff_max)  # before a - -> + switch, (66)
    proved = _all(plus, minus)
    return _claim(
        "61-sign",
        (61, 66),
        C if proved else None,
        r"\dot{x}(t) = \ddot{x}(t_{sw})\,\varphi(t - t_{sw}),\ \varphi(0) = 0,\ \varphi'(0) = 1:\ "
        r"\dot{x}(t_{sw-}) > 0 > \dot{x}(t_{sw+}) \Leftrightarrow \ddot{x}(t_{sw}) < 0",
        "The flow is affine; from a state on xdot = 0 the velocity is xddot(t_sw) times one fixed function "
        f"phi of the elapsed time (on the surface x - x_inf = {sp.sstr(sp.cancel((x - sp.solve(a, x)[0]) / a))} "
        "xddot). So a + -> - crossing needs xddot < 0 and a - -> + crossing xddot > 0 (66); xddot = 0 on the "
        "surface is the rest point, which does not cross.",
        reason="" if proved else "the velocity along the flow is not a multiple of xddot on the surface",
    )


def _side_fields() -> tuple[sp.Expr, sp.Expr]:
    """The feedforwards that the derived law (56) uses on the sides ``xdot > 0`` and ``xdot < 0``."""
    law = dv.feedforward_law()
    return law.subs(xdot, 1), law.subs(xdot, -1)


def _claim_62_sliding(sign_changes: bool = True) -> Claim:
    """Filippov: sliding on ``S = xdot`` iff both fields point into S; at the switch that is a sign change.

    ``sign_changes`` is the printed statement ("sliding iff Sdot changes its sign"); ``False`` checks
    the opposite statement ("iff it keeps its sign") instead.
    """
    p = sp.Symbol("p", positive=True)
    on_side = dict(zip((1, -1), _side_fields(), strict=True))
    answers = []
    for sigma in (1, -1):  # + -> -: (59)-(63); - -> +: (64)-(68)
        a_before = model.acceleration(feedforward=on_side[sigma]).subs(xdot, 0)
        a_after = model.acceleration(feedforward=on_side[-sigma]).subs(xdot, 0)
        # the crossing itself: sigma a_before < 0 (statement 2); write a_before = -sigma p, p > 0
        (x_cross,) = sp.solve(a_before + sigma * p, x)
        filippov = (sigma * a_after).subs(x, x_cross)  # > 0: the field after the switch points back into S
        sign_change = (-a_after * a_before).subs(x, x_cross)  # > 0: Sdot changes sign at the switch
        if not sign_changes:
            sign_change = -sign_change
        answers.append(_pos(sp.cancel(sign_change / filippov)))
    same = _all(*answers)
    return _claim(
        "62-sliding",
        (62, 67),
        _pick(same, C, X),
        r"\text{sliding} \Leftrightarrow \operatorname{sign}\ddot{x}(t_{sw+}) = "
        r"\operatorname{sign}\dot{x}(t_{sw-}) \Leftrightarrow \ddot{x}(t_{sw+})\,\ddot{x}(t_{sw-}) < 0",
        "Filippov sliding on S = xdot = 0: the fields of both sides (law (56): ff_min where xdot > 0, ff_max "
        "where xdot < 0) point into S. At a crossing the field before the switch already does (statement 2), "
        "so sliding iff xddot(t_sw+) has the sign of xdot(t_sw-), i.e. iff Sdot changes sign: > 0 in (62), "
        "< 0 in (67). The two conditions are in a positive ratio on every crossing state.",
    )


def _margin(after: sp.Expr) -> sp.Expr:
    """``M_d xddot(t_sw+)`` on the surface with ``K_d = 0`` (the assumption of (63), (68))."""
    return dv.margin_in_force(after).subs(K_d, 0)


_P = sp.Symbol("p", positive=True)  # a positive gap between a feedforward and the force


def _claim_63_lower() -> Claim:
    margin = _margin(ff_max).subs(ff_max, f - _P)  # + -> -: sliding iff margin > 0
    verdict = X if _neg(margin) else (C if _pos(margin) else None)
    return _claim(
        "63-lower",
        (63,),
        verdict,
        r"ff_{max} = f - p,\ p > 0:\ M_d\ddot{x}(t_{sw+}) = " + _L(margin) + " < 0",
        "Sliding at a + -> - switch iff ff_max > f + K_d x (K_d = 0: ff_max HIGHER than the force): for every "
        "ff_max lower than the force the margin is negative and there is no sliding. The next sentences "
        "('assigning ff_max a value lower than the actual force', and the Fig. 9 discussion) agree with the "
        "algebra; this sentence has the inequality reversed.",
    )


def _claim_63_alt() -> Claim:
    margin = _margin(ff_max).subs(ff_max, f - _P)
    return _claim(
        "63-alternative",
        (63,),
        _pick(_neg(margin), C, X),
        r"ff_{max} = f - p,\ p > 0 \Rightarrow M_d\ddot{x}(t_{sw+}) = " + _L(margin) + " < 0",
        "Proved for every ff_max below the force (K_d = 0, as in (63); in general below f + K_d x): no "
        "sliding.",
    )


def _claim_fig9() -> Claim:
    margin = _margin(ff_max).subs(f, ff_max - _P)
    return _claim(
        "fig9-sliding",
        (63,),
        _pick(_pos(margin), C, X),
        r"f = ff_{max} - p,\ p > 0 \Rightarrow M_d\ddot{x}(t_{sw+}) = " + _L(margin) + r" > 0 \Rightarrow "
        r"\text{sliding}",
        "Proved for every force below ff_max at a + -> - switch (K_d = 0, as in (63)): sliding, consistent "
        "with (63). The simulated force at the third switch of Fig. 9 is in the report.",
    )


def _claim_68_avoid() -> Claim:
    margin = _margin(ff_min).subs(ff_min, f + _P)
    return _claim(
        "68-avoid",
        (67, 68),
        _pick(_pos(margin), C, X),
        r"ff_{min} = f + p,\ p > 0 \Rightarrow M_d\ddot{x}(t_{sw+}) = " + _L(margin) + r" > 0",
        "At a - -> + switch sliding iff the margin is < 0; proved positive for every ff_min above the force "
        "(K_d = 0, as in (68); in general above f + K_d x): no sliding.",
    )


def _claim_62_reference(cited: int = 62) -> Claim:
    """The advice (a higher ff_min) and the equation it cites (62)."""
    advice = _pos(sp.diff(_margin(ff_min), ff_min))  # - -> + margin grows with ff_min: sliding (margin < 0) recedes
    condition_on = {n: ff_min in dv.derive(n).expression.free_symbols for n in (cited, 67, 68)}
    if advice is None:
        verdict = None
    elif not advice:
        verdict = X
    else:
        verdict = C if condition_on[cited] else R
    slope = _L(sp.diff(_margin(ff_min), ff_min))
    where = r"\in" if condition_on[cited] else r"\notin"
    return _claim(
        "62-reference",
        (62, 67, 68),
        verdict,
        r"\frac{\partial}{\partial ff_{min}} M_d\ddot{x}(t_{sw+})\big|_{(68)} = " + slope
        + rf" > 0;\ ff_{{min}} \in (67), (68),\ ff_{{min}} {where} ({cited})",
        "A higher ff_min does move the - -> + switch away from sliding, but the condition on ff_min is "
        f"(67)/(68); ({cited}) is the ff_max condition of the + -> - switch.",
    )


def _crossing_force() -> dict:
    """At a + -> - crossing with K_d = 0, (61) gives ``f > ff_min``: ``f = ff_min + p``, ``p > 0``."""
    (f_cross,) = sp.solve(_margin(ff_min) + _P, f)
    return {f: f_cross}


def _conditions(relation: sp.Basic) -> list[tuple[str, sp.Expr]]:
    """A solved relation (or an ``And`` of them) as ``(op, gap)`` pairs, ``gap op 0`` (``op`` in
    ``">", ">="``). Gaps are expressions, so a substitution never lets sympy decide a sign itself."""
    if relation is sp.true:
        return []
    if isinstance(relation, sp.And):
        return [c for r in relation.args for c in _conditions(r)]
    gap = relation.lhs - relation.rhs
    if gap.has(sp.oo, -sp.oo):
        return []  # f < oo
    table = {
        sp.StrictGreaterThan: (">", gap),
        sp.StrictLessThan: (">", -gap),
        sp.GreaterThan: (">=", gap),
        sp.LessThan: (">=", -gap),
    }
    return [table[type(relation)]]


def _holds(conditions: list[tuple[str, sp.Expr]], at: dict) -> Answer:
    """Three-state: every ``gap op 0`` holds after the substitution ``at`` (sign helper only)."""
    sign = {">": "positive", ">=": "nonnegative"}
    return _all(*(_decide(gap.xreplace(at), sign[op]) for op, gap in conditions))


_GRID = tuple(sp.Rational(n, 2) for n in (-6, -3, -2, -1, 1, 2, 3, 5, 6, 9))


def _counterexample(
    conditions: list[tuple[str, sp.Expr]],
    at: dict,
    symbols: Iterable[sp.Symbol],
    domain: list[tuple[str, sp.Expr]] = (),
) -> dict | None:
    """A point of a small rational grid (its positive part for positive symbols) inside ``domain``
    (conditions ``gap op 0`` that the point must meet) where a condition fails; numbers only."""
    points: list[dict] = [{}]
    for sym in sorted(symbols, key=lambda s: s.name):
        values = [v for v in _GRID if v > 0] if sym.is_positive else list(_GRID)
        points = [{**pt, sym: v} for pt in points for v in values]

    def fails(pt: dict) -> bool:
        gaps = [(op, gap.xreplace(at).xreplace(pt)) for op, gap in conditions]
        return any(g < 0 for _, g in gaps)  # strictly false: a counter-case with some room

    def inside(pt: dict) -> bool:
        return all(((g > 0) if op == ">" else (g >= 0)) for op, g in ((o, e.xreplace(pt)) for o, e in domain))

    return next((pt for pt in points if inside(pt) and fails(pt)), None)


def _claim_69_smaller(printed: sp.Expr | None = None) -> Claim:
    """Is the readjusted ff_max of (69) always below the force at a + -> - switch (so that (63) fails)?"""
    law = EQUATIONS[69].expression if printed is None else printed
    below = sp.solve(sp.StrictLessThan(law, f), f)  # the states where (69) is below the force
    conditions, crossing = _conditions(below), _crossing_force()
    counter = _counterexample(conditions, crossing, {ff_min, _P})
    nonneg = sp.Symbol("ff_min", nonnegative=True)
    if counter is None:
        always = _holds(conditions, crossing)
        verdict: ClaimVerdict | None = C if always else None
        with_condition = None
    else:  # "always" is refuted; is it true with ff_min >= 0?
        with_condition = _holds(conditions, {f: crossing[f].xreplace({ff_min: nonneg}), ff_min: nonneg})
        verdict = _pick(with_condition, R, X)
    pairs = sorted((counter or {}).items(), key=str)
    where = "" if counter is None else f"ff_min = {counter[ff_min]}, f = {crossing[f].xreplace(counter)}"
    shown = r",\ ".join(f"{_L(k)} = {_L(v)}" for k, v in pairs)
    return _claim(
        "69-smaller",
        (61, 63, 69),
        verdict,
        _L(law) + r" < f \Leftrightarrow " + _L(below) + (r";\ \text{fails at } " + shown if shown else ""),
        f"(69) is below the force iff {below}. At a + -> - crossing (61) on xdot = 0 gives f > ff_min (K_d = 0); "
        + (
            "that implies it for every state."
            if counter is None
            else f"that does not imply it (a crossing state where it fails: {where})"
            + ("; it does whenever ff_min >= 0, and then (63) fails: no sliding." if with_condition else ".")
        ),
        reason="" if verdict else "sympy could not decide the condition at a + -> - crossing",
    )


def _claim_69_law(printed: sp.Expr | None = None) -> Claim:
    """Does the readjusted value keep the role of ff_max in (56), i.e. ``ff_max >= ff_min``?"""
    law = EQUATIONS[69].expression if printed is None else printed
    keeps = sp.solve(sp.GreaterThan(law, ff_min), f)
    paper = {f: 1100, ff_min: 1000}  # the paper's ff_min and a force peak of the Fig. 12 run
    is_crossing = bool(_margin(ff_min).xreplace(paper) < 0)  # (61): a + -> - switch happens there
    at_paper = law.xreplace(paper)
    if is_crossing and at_paper < paper[ff_min]:  # a counter-case refutes "keeps the law"
        verdict, scope = X, PAPER
    else:
        general = _decide((law - ff_min).xreplace(_crossing_force()), "nonnegative")
        verdict, scope = _pick(general, C, X), GENERAL
    mid = (f + ff_min) / 2
    crossing = _crossing_force()
    # at a crossing f = ff_min + p, p > 0: the midpoint is p/2 above ff_min and p/2 below f
    between = _all(*(_zero((gap - _P / 2).xreplace(crossing)) for gap in (mid - ff_min, f - mid)))
    paper_values = f"with the paper's ff_min = 1000 and a peak of 1100 it gives {at_paper}"
    if verdict is X:
        told = (f"Below ff_min unless {keeps}, which reverses law (56) (less push while moving away): "
                + (paper_values if scope == PAPER else "proved at every + -> - crossing; " + paper_values) + ".")
    elif verdict is C:
        told = f"At least ff_min at every + -> - crossing ({keeps}): law (56) keeps its sense; {paper_values}."
    else:
        told = f"At least ff_min iff {keeps}; {paper_values}; no sign was proved for every + -> - crossing."
    told += " The midpoint (f + ff_min)/2 (in general (f + K_d x + ff_min)/2) " + {
        True: "lies strictly between ff_min and f at every + -> - crossing.",
        False: "is not halfway between ff_min and f at a + -> - crossing.",
        None: "was not proved to lie between ff_min and f.",
    }[between]
    return _claim(
        "69-law",
        (56, 69),
        verdict,
        _L(law) + r" \ge ff_{min} \Leftrightarrow " + _L(keeps) + r";\ \text{midpoint } " + _L(mid),
        told,
        scope=scope,
        reason="" if verdict else "neither proved for every crossing state nor contradicted at the paper's values",
    )


# --- section 4: the rebound ------------------------------------------------------------------


def _paper(expr: sp.Expr, **extra: float) -> sp.Expr:
    vals = {
        M_d: PAPER_VALUES["M_d"],
        B_d: PAPER_VALUES["B_d"],
        ff: PAPER_VALUES["ff"],
        v0: PAPER_VALUES["v0"],
    }
    vals.update({sp.Symbol(k, positive=True): v for k, v in extra.items()})
    vals.update({sp.Symbol(k, real=True): v for k, v in extra.items()})
    return expr.xreplace(vals)


def _claim_table5() -> Claim:
    return _claim_table(5)


def _claim_phase1(printed_ms: float = 1000) -> Claim:
    t1 = phase1(m_min, sp.Symbol("ff", positive=True))[0]
    value = sp.N(_paper(t1, m_min=10, ff=1000), 15)
    off = abs(value * 1000 - printed_ms) > sp.Rational(1, 10) * printed_ms
    return _claim(
        "phase1-duration",
        (70,),
        X if off else C,
        r"t_1 = " + _L(t1) + f" = {float(value) * 1000:.4f}" + r"\,\text{ms}",
        f"With m_min = 10 kg, B_d = 10 N s/m, ff = 1000 N, v0 = 0.1 m/s (section 3.2.1) phase 1 lasts "
        f"{float(value) * 1000:.4f} ms (about v0 m_min/ff), against the printed {printed_ms:g} ms (10 % tolerance).",
        scope=PAPER,
    )


_ONE_PERCENT = sp.Rational(1, 100)


def _claim_constant_acc(limit: sp.Rational = _ONE_PERCENT) -> Claim:
    ratio = B_d * v0 / ff  # relative change of M xddot = ff - B_d xdot over phase 1
    value = ratio.subs({B_d: PAPER_VALUES["B_d"], v0: PAPER_VALUES["v0"], ff: PAPER_VALUES["ff"]})
    return _claim(
        "constant-acceleration",
        (70,),
        C if value < limit else X,
        r"\frac{B_d v_0}{ff} = " + _L(value),
        f"The acceleration (ff - B_d xdot)/M varies by B_d v0/ff = {float(value) * 100:g} % over a phase with the "
        f"paper's values (confirmed at the paper's values only: below {float(limit) * 100:g} %).",
        scope=PAPER,
    )


def _grows_from_zero(g: sp.Expr, u: sp.Symbol) -> Answer:
    """``g(u) > 0`` for ``u > 0``: ``g(0) = 0`` and ``g' > 0`` (``u`` a positive symbol)."""
    return _all(_zero(sp.limit(g, u, 0, "+")), _pos(sp.diff(g, u)))


def _y_increases() -> Answer:
    """``y = 1 + W0(-exp(-1-c))`` increases with ``c``: ``dc/dy = y/(1-y) > 0`` on ``(0, 1)``."""
    p = sp.Symbol("p", positive=True)
    y = 1 / (1 + p)  # any y in (0, 1)
    c_of_y = -sp.Symbol("y") - sp.log(1 - sp.Symbol("y"))
    slope = sp.diff(c_of_y, sp.Symbol("y")).subs(sp.Symbol("y"), y)
    return _pos(slope)


def _w_parameter(mass: sp.Expr, feed: sp.Expr) -> sp.Expr:
    """``c`` of the return phase over a distance ``d`` (a positive symbol), read off the closed form
    ``t_2 = (m/B)(1 + c + W0(-exp(-1-c)))`` of :func:`proofs.symbolic.rebound.phase2_time`."""
    (w,) = phase2_time(mass, feed).atoms(sp.LambertW)
    return sp.expand_log(sp.log(-1 / w.args[0]), force=True) - 1  # W0(-exp(-1-c))


def _claim_mmax() -> Claim:
    ffp = sp.Symbol("ff", positive=True)
    c = sp.simplify(_w_parameter(m_max, ffp))
    d_free = m_max not in mass_rebound().distance.free_symbols  # phase 1 uses m_min only
    # c decreases with m_max, and v = (ff/B) y increases with c
    ok = _all(d_free, _neg(sp.diff(c, m_max)), _y_increases())
    return _claim(
        "mmax-velocity",
        (70,),
        _pick(ok, C, X),
        r"v = \frac{ff}{B_d}\,(1 + W_0(-e^{-1-c})),\ c = " + _L(c),
        "c decreases with m_max and 1 + W0(-exp(-1-c)) increases with c: the impact velocity decreases "
        "with m_max (small damping: v0 sqrt(m_min/m_max)).",
    )


def _claim_mmin() -> Claim:
    r = mass_rebound()
    per_mass = sp.simplify(r.distance / m_min)  # = (v0/B)(1 - log(1+u)/u), u = B v0/ff
    u = sp.Symbol("u", positive=True)
    proportional = m_min not in per_mass.free_symbols
    positive = _grows_from_zero(u - sp.log(1 + u), u)  # u - log(1 + u) > 0: d > 0
    t1_grows = _pos(sp.diff(r.t_stop.xreplace({ff: sp.Symbol("ff", positive=True)}), m_min))
    ok = _all(proportional, positive, t1_grows, _y_increases())
    return _claim(
        "mmin-velocity",
        (70,),
        _pick(ok, C, X),
        r"d \propto m_{min},\ t_1 \propto m_{min}",
        "d and t1 are proportional to m_min; c grows with d, and so do the impact velocity and the return "
        "time (1 + c + W0 increases with c): decreasing m_min lowers both.",
    )


def _velocity_grows_with_feed() -> Answer:
    """``v = (ff/B) y`` with ``c(y) = -y - log(1 - y) = d B^2/(ff m)``: ``dv/dff > 0`` at fixed ``d``."""
    y, p = sp.Symbol("y", positive=True), sp.Symbol("p", positive=True)
    c_y = -y - sp.log(1 - y)
    h = sp.simplify((y - c_y / sp.diff(c_y, y)) * y)  # B y dv/dff
    return _grows_from_zero(sp.simplify(h.subs(y, p / (1 + p))), p)  # y in (0, 1) <-> p > 0


def _claim_ff_brake() -> Claim:
    ffp = sp.Symbol("ff", positive=True)
    _, dist = phase1(M_d, ffp)
    u = sp.Symbol("u", positive=True)  # u = B v0 / ff
    # d(ff) = (M v0/B) (1 - log(1+u)/u): decreasing in ff iff increasing in u
    shape = 1 - sp.log(1 + u) / u
    numer = sp.simplify(sp.diff(shape, u) * u**2)  # log(1 + u) - u/(1 + u)
    same_form = _zero(dist - M_d * v0 / B_d * shape.subs(u, B_d * v0 / ffp))
    ok = _all(_grows_from_zero(numer, u), _velocity_grows_with_feed(), same_form)
    return _claim(
        "ff-brake",
        (56, 70),
        _pick(ok, C, X),
        r"d = \frac{M_d v_0}{B_d}\Big(1 - \frac{\ln(1+u)}{u}\Big),\ "
        r"u = \frac{B_d v_0}{ff_{max}}",
        "d decreases as ff_max grows; the impact velocity increases with the phase-2 feedforward "
        "(dv/dff has the sign of h(y) = y^2 + (1 - y)(y + log(1 - y)), h(0) = 0, h' = -log(1 - y) > 0).",
    )


def _claim_ffmin_time() -> Claim:
    """"Decreasing ff_min reduces both the impact velocity and the time from contact loss to impact" (Fig. 16).

    Both parts are decided by the algebra (phase 1 does not see ff_min, so ``d`` is fixed): the velocity
    ``v = (ff_min/B) y`` grows with the feedforward at fixed ``d`` (:func:`_velocity_grows_with_feed`); the
    return time ``(M/B)(c + y)`` grows with ``c`` (:func:`_y_increases`), so it falls with ff_min iff ``c``
    grows with ff_min. ``confirmed`` when both fall, ``contradicted`` when either is proved not to, and the
    values printed at ff_min = 500 and 100 must agree with the algebra's direction.
    """
    r = feedforward_rebound()
    ffm = sp.Symbol("ff_min", positive=True)
    c = sp.simplify(_w_parameter(M_d, ffm))
    phase1_free = not ({ff_min} & (r.t_stop.free_symbols | r.distance.free_symbols))
    base = _all(phase1_free, _y_increases())
    c_sign = _sign_of(sp.diff(c, ffm))  # > 0: c (and the time) fall with ff_min
    time_falls = _all(base, None if c_sign is None else c_sign > 0)
    velocity_falls = _all(phase1_free, _velocity_grows_with_feed())
    values = {val: (sp.N(_paper(r.t_stop + r.t_return, ff_max=1000, ff_min=val), 40),
                    sp.N(_paper(r.impact_velocity, ff_max=1000, ff_min=val), 40)) for val in (500, 100)}
    (t_500, v_500), (t_100, v_100) = values[500], values[100]
    at_paper = {"time": bool(t_100 < t_500), "velocity": bool(v_100 < v_500)}
    disagree = [part for part, answer in (("time", time_falls), ("velocity", velocity_falls))
                if answer is not None and answer != at_paper[part]]
    if disagree:
        verdict: ClaimVerdict | None = None
        reason = "the algebra and the Fig. 16 values disagree on the " + " and ".join(disagree)
    else:
        verdict = _pick(_all(time_falls, velocity_falls), C, X)
        reason = "" if verdict else "the dependence on ff_min was not decided"

    def part(name: str, answer: Answer) -> str:
        return {True: f"the {name} falls", False: f"the {name} grows", None: f"the {name} is undecided"}[answer]

    return _claim(
        "ffmin-time",
        (56, 70),
        verdict,
        r"t_2 = \frac{M_d}{B_d}\big(1 + c + W_0(-e^{-1-c})\big),\ c = " + _L(c),
        "Phase 1 does not depend on ff_min; as ff_min decreases "
        f"{part('impact velocity', velocity_falls)} (at fixed distance v grows with the feedforward) and "
        f"{part('return time', time_falls)} (c + 1 + W0 increases with c, and c "
        + {1: "grows", -1: "falls", None: "has an undecided slope"}[c_sign] + " with ff_min). With the Fig. 16 "
        f"values the total time is {float(t_500) * 1e3:.4f} ms for ff_min = 500 and {float(t_100) * 1e3:.4f} ms "
        f"for ff_min = 100, the impact velocity {float(v_500):.5f} and {float(v_100):.5f} m/s.",
        reason=reason,
    )


_CHECKS: tuple[Callable[[], Claim], ...] = (
    _claim_damped,
    _claim_kd_zero,
    _claim_tracking,
    _claim_underdamped,
    _claim_ellipse,
    _claim_quadrants,
    _claim_inertia,
    _claim_distance,
    _claim_any_quadratic,
    _claim_derivative_of_square,
    *(lambda n=n: _claim_table(n) for n in (1, 2, 3, 4)),
    _claim_tables_summary,
    _claim_opposite,
    _claim_no_sliding_s1,
    _claim_no_sliding_s2,
    lambda: _noise_claim("noise-100k", 100_000, sp.Rational(14, 100), 2),
    lambda: _noise_claim("noise-1M", 1_000_000, sp.Rational(44272, 10**5), 5),
    _claim_needs_ke,
    _claim_damping,
    _claim_mass_small,
    _claim_61_sign,
    _claim_62_sliding,
    _claim_63_lower,
    _claim_63_alt,
    _claim_fig9,
    _claim_68_avoid,
    _claim_62_reference,
    _claim_69_smaller,
    _claim_69_law,
    _claim_table5,
    _claim_phase1,
    _claim_constant_acc,
    _claim_mmax,
    _claim_mmin,
    _claim_ff_brake,
    _claim_ffmin_time,
)


N_CLAIMS = len(_CHECKS)
"""How many claims :func:`check_claims` checks."""


def check_claims(progress: Callable[[str], None] | None = None) -> tuple[Claim, ...]:
    """Every claim, sorted by first equation number, then id.

    ``progress``, if given, is called with a label (``"claim 3/39"``) as each check starts.

    See Also
    --------
    proofs.check_all : The claims and the equations.
    proofs.ClaimVerdict : The verdicts.

    Examples
    --------
    >>> from proofs import check_claims
    >>> claims = check_claims()
    >>> claims[0].id, claims[0].verdict.value
    ('8-inertia', 'refined')
    """
    claims = []
    for number, check in enumerate(_CHECKS, 1):
        if progress is not None:
            progress(f"claim {number}/{N_CLAIMS}")
        claims.append(check())
    return tuple(sorted(claims, key=lambda c: (c.equations[0], c.id)))

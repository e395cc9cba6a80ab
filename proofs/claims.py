"""Verdicts on the paper's claims: sentences and tables attached to equations.

Verdict words (:class:`ClaimVerdict`):

``confirmed``
    the algebra proves the statement as written;
``contradicted``
    the algebra proves its negation (a counter-case is given);
``refined``
    true only with an extra condition, or true of a corrected statement (both are given);
``not_checkable``
    the algebra cannot decide it.

Each ``_claim_*`` function computes its verdict with sympy from :mod:`proofs.derivations`,
:mod:`proofs.model` and :mod:`proofs.rebound`; the quoted statements come from
:data:`proofs.paper.QUOTES` and :data:`proofs.paper.TABLES`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import sympy as sp

from . import derivations as dv
from . import model, rebound
from .paper import QUOTES, TABLES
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
    x_inf,
    xddot,
    xdot,
)

__all__ = ["ClaimVerdict", "Claim", "check_claims", "sign_table", "PAPER_VALUES"]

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


class ClaimVerdict(StrEnum):
    """Verdict on one claim."""

    CONFIRMED = "confirmed"
    CONTRADICTED = "contradicted"
    REFINED = "refined"
    NOT_CHECKABLE = "not_checkable"


@dataclass(frozen=True)
class Claim:
    """One checked claim.

    Attributes
    ----------
    id
        Key of :data:`proofs.paper.QUOTES` (or ``table-N``).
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
    """

    id: str
    equations: tuple[int, ...]
    statement: str
    verdict: ClaimVerdict
    derived: str
    note: str


C, X, R = ClaimVerdict.CONFIRMED, ClaimVerdict.CONTRADICTED, ClaimVerdict.REFINED
_L = sp.latex


def _pos(expr: sp.Expr) -> bool:
    return bool(expr.is_positive or sp.simplify(expr).is_positive)


def _neg(expr: sp.Expr) -> bool:
    return bool(expr.is_negative or sp.simplify(expr).is_negative)


def _claim(cid: str, eqs: tuple[int, ...], ok: ClaimVerdict, derived: str, note: str) -> Claim:
    return Claim(cid, tuple(sorted(eqs)), QUOTES[cid], ok, derived, note)


# --- section 2 -------------------------------------------------------------------------------


def _damping_ratio() -> sp.Expr:
    poly = sp.Poly(dv.eq_18().expression, M_d)  # discriminant; zeta^2 = b^2 / (4 M K)
    b2 = poly.coeff_monomial(1)
    kk = -poly.coeff_monomial(M_d) / 4
    return sp.sqrt(sp.factor(b2)) / (2 * sp.sqrt(M_d * sp.factor(kk)))


def _claim_damped() -> Claim:
    z = _damping_ratio()
    ok = _pos(sp.diff(z, B_d)) and _neg(sp.diff(z, M_d)) and _neg(sp.diff(z, K_d))
    return _claim(
        "damped-parameters",
        (17, 18),
        C if ok else X,
        r"\zeta = " + _L(z),
        "The damping ratio of (16) increases with B_d and decreases with M_d and K_d.",
    )


def _claim_kd_zero() -> Claim:
    f_inf = dv.final_force()
    at_zero = sp.simplify(f_inf.subs(K_d, 0))
    ok = at_zero == ff and sp.simplify(sp.diff(f_inf, K_e).subs(K_d, 0)) == 0
    return _claim(
        "kd-zero-force",
        (21,),
        C if ok else X,
        r"f_\infty|_{K_d=0} = " + _L(at_zero),
        "With K_d = 0 the final force is ff, independent of K_e and x_e; with K_d > 0 it is "
        "K_e (ff - K_d x_e)/(K_d + K_e), which depends on the environment.",
    )


def _claim_tracking() -> Claim:
    error = sp.factor(dv.final_force() - ff)
    return _claim(
        "21-tracking",
        (21,),
        C,
        r"f_\infty - ff = " + _L(error),
        "Zero tracking error with ff = F_ref needs K_d = 0 (as section 2.4 also sets) or the "
        "coincidence ff = -K_e x_e; with K_d = 0 it holds for every environment.",
    )


def _claim_underdamped() -> Claim:
    roots = list(dv.eq_17().expression)
    disc = dv.eq_18().expression
    crit = sp.factor(sp.solve(disc, M_d)[0])
    # under (25): discriminant > 0; the roots are real, distinct, with negative sum and positive product
    total, product = sp.simplify(sum(roots)), sp.simplify(roots[0] * roots[1])
    over = _neg(total) and _pos(product) and _neg(sp.diff(disc, M_d))
    return _claim(
        "25-underdamped",
        (18, 25),
        X if over else C,
        r"M_d < " + _L(crit) + r" \Leftrightarrow (18) > 0:\ s_1 \ne s_2 \text{ real},\ s_{1,2} < 0",
        "Under (25) the discriminant (18) is positive: two distinct real negative roots, an OVERdamped "
        "system. The bullet list of 2.4 and the abstract say overdamped; the sentence before (25) and "
        "the conclusions ('to make the system underdamped') say the opposite.",
    )


# --- section 3.1 -----------------------------------------------------------------------------


def _claim_ellipse() -> Claim:
    e = sp.Symbol("E", positive=True)
    x_axis, v_axis = sp.sqrt(2 * e / k), sp.sqrt(2 * e / m)
    ok = _neg(sp.diff(x_axis, k)) and _neg(sp.diff(v_axis, m))
    return _claim(
        "ellipse-axes",
        (28, 30),
        R if ok else X,
        r"x_{extreme} = \pm" + _L(x_axis) + r",\ \dot{x}_{extreme} = \pm" + _L(v_axis),
        "Decreasing k enlarges the position semi-axis and decreasing m the velocity semi-axis. With "
        "x on the horizontal axis (the usual phase plane; Fig. 4 starts at (x, xdot) = (0, 0.1)) "
        "decreasing k makes the ellipse WIDER and decreasing m HIGHER: the sentence holds only if the "
        "velocity is on the horizontal axis.",
    )


def _claim_quadrants() -> Claim:
    v = sp.Symbol("v", positive=True)
    energy = dv.energy()
    k_lo, k_hi = sp.Symbol("k_min", positive=True), sp.Symbol("k_max", positive=True)
    lo = {m: m_min, k: k_hi}  # odd quadrants: moving away from equilibrium
    hi = {m: m_max, k: k_lo}  # even quadrants: returning
    e1 = energy.xreplace(lo).subs({x: 0, xdot: v})
    x_far = sp.solve(sp.Eq(energy.xreplace(lo).subs(xdot, 0), e1), x)
    (x_far,) = [r for r in x_far if _pos(r)]
    e2 = energy.xreplace(hi).subs({xdot: 0, x: x_far})
    v_back = [r for r in sp.solve(sp.Eq(energy.xreplace(hi).subs(x, 0), e2), xdot) if _pos(r)][0]
    ratio = sp.simplify(v_back / v)
    ok = sp.simplify(ratio**2 - m_min * k_lo / (m_max * k_hi)) == 0
    ratio = ratio.xreplace({k_lo: k_min, k_hi: k_max})
    return _claim(
        "quadrant-switching",
        (26, 27, 28, 29, 30),
        C if ok else X,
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
    identity = sp.simplify((w.T * m_q * w)[0] + (y.T * dm * y)[0]) == 0
    return _claim(
        "8-inertia",
        (7, 8),
        R if identity else X,
        r"w^T M(q) w = -(J^{-1}w)^T D (J^{-1}w) < 0",
        "M(q) = -J^-T D J^-1 is negative definite (D is positive definite): it is MINUS the Cartesian "
        "inertia J^-T D J^-1. The minus sign comes from (1), which holds for F the force exerted by the "
        "robot; with F acting on the robot (the text's definition) F = +J^-T D J^-1 Xddot.",
    )


# --- section 3.2 -----------------------------------------------------------------------------


def _claim_distance() -> Claim:
    rho = sp.sqrt((x - x_inf) ** 2 + xdot**2)
    ok = sp.simplify(dv.lyapunov() - rho**2 / 2) == 0
    return _claim(
        "31-distance",
        (31,),
        R if ok else X,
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
    ok = d_mass == 1 and physical == 0
    return _claim(
        "31-any-quadratic",
        (31, 38, 54),
        R if ok else X,
        r"V_w = \tfrac{a}{2}\dot{x}^2 + \tfrac{b}{2}(x-x_\infty)^2:\ \frac{\partial \dot{V}_w}{\partial ff} "
        r"= "
        + _L(d_ff),
        "For V_w the mass derivative is -a xdot xddot/M_d: law (39) is the same for all weights. The ff "
        "derivative changes sign with b/a: with the physical weights a = M_d, b = K_d + K_e it is "
        "identically 0 (then Vdot = -(B_d + B_e) xdot^2 whatever ff), so law (56) depends on the choice.",
    )


def _claim_derivative_of_square() -> Claim:
    rate = sp.diff(xdot**2, xdot) * xddot
    return _claim(
        "39-derivative",
        (39,),
        X if sp.simplify(rate - xddot) != 0 else C,
        r"\frac{d}{dt}\dot{x}^2 = " + _L(rate),
        "The derivative of xdot^2 (and of the kinetic energy M_d xdot^2/2) is proportional to xdot xddot, "
        "not to xddot: this is why law (39) must use the product, as Tables 1-5 do.",
    )


def sign_table(number: int) -> tuple[tuple[str, str, str], ...]:
    """Tables 1-5 derived: rows ``(label, before, after)`` (Table 5: first, second phase).

    The third row is the sign of ``xdot xddot``; the mass follows the derived law (39).
    """
    sgn = {1: ">0", -1: "<0"}
    law = dv.mass_law()

    def mass(product: int) -> str:
        return str(law.subs({xdot: product, xddot: 1}))

    jerk_coeff = sp.simplify(model.jerk_in_acceleration().subs(xddot, 0) / xdot)  # -(K_d+K_e)/M_d < 0
    if number in (1, 2):  # xddot crosses 0: + -> - (1) or - -> + (2)
        a_before = 1 if number == 1 else -1
        # on S_2 the jerk c xdot has the sign of the crossing, -a_before
        vel = -a_before * (-1 if jerk_coeff.is_negative else 1)
        rows = (
            ("Acceleration", sgn[a_before], sgn[-a_before]),
            ("Velocity", sgn[vel], sgn[vel]),
            (r"\dot{x}\ddot{x}", sgn[vel * a_before], sgn[-vel * a_before]),
            ("mass", mass(vel * a_before), mass(-vel * a_before)),
        )
        return rows
    if number in (3, 4):  # xdot crosses 0: + -> - needs xddot < 0, - -> + needs xddot > 0
        v_before = 1 if number == 3 else -1
        acc = -v_before
        return (
            ("Velocity", sgn[v_before], sgn[-v_before]),
            ("Acceleration", sgn[acc], sgn[acc]),
            (r"\dot{x}\ddot{x}", sgn[v_before * acc], sgn[-v_before * acc]),
            ("mass", mass(v_before * acc), mass(-v_before * acc)),
        )
    if number == 5:  # free motion, K_d = 0, ff > 0: phase 1 xdot < 0; phase 2 0 < xdot < ff/B_d
        a = model.acceleration(contact=False).subs(K_d, 0)
        ffp, u = sp.Symbol("ff", positive=True), sp.Symbol("u", positive=True)
        phase1 = a.subs({ff: ffp, xdot: -u})  # u = |xdot|
        phase2 = a.subs({ff: ffp, xdot: ffp / B_d / (1 + u)})  # any 0 < xdot < ff/B_d
        a1, a2 = (1 if _pos(phase1) else -1), (1 if _pos(phase2) else -1)
        return (
            ("Acceleration", sgn[a1], sgn[a2]),
            ("Velocity", "<0", ">0"),
            (r"\dot{x}\ddot{x}", sgn[-a1], sgn[a2]),
            ("mass", mass(-a1), mass(a2)),
        )
    raise KeyError(f"table: expected 1..5, got {number}")


def _claim_table(number: int) -> Claim:
    printed, derived = TABLES[number].rows, sign_table(number)
    values_ok = all(p[1:] == d[1:] for p, d in zip(printed, derived, strict=True))
    labels_ok = all(p[0] == d[0] for p, d in zip(printed, derived, strict=True))
    note = {
        True: "Every sign and mass as printed.",
        False: "Every sign and mass as printed; the third row is labelled xddot in the print but holds the "
        "signs of xdot xddot (the acceleration row above it has other signs).",
    }[labels_ok]
    if number in (1, 2):
        note += " On S_2 the jerk is -(K_d + K_e) xdot/M_d (47), which fixes the sign of the velocity."
    if number == 5:
        note += (
            " Phase 1: M xddot = ff - B_d xdot > 0 for xdot < 0, ff > 0; phase 2 from rest: 0 < xdot < "
            "ff/B_d. With the printed (39) (xddot alone) the mass would be m_max in both phases."
        )
    return Claim(
        f"table-{number}",
        (39, 45) if number < 5 else (39, 70),
        f"Table {number}: " + TABLES[number].caption,
        C if values_ok else X,
        _table_latex(derived),
        note,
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
    ok = all(sign_table(n)[3][2] == "m_min" for n in (1, 2)) and all(
        sign_table(n)[3][2] == "m_max" for n in (3, 4)
    )
    return _claim(
        "tables-1-4",
        (39, 45),
        C if ok else X,
        r"S_2: \to m_{min};\ S_1: \to m_{max}",
        "From the derived Tables 1-4.",
    )


def _claim_opposite() -> Claim:
    s_, sd = sp.symbols("S Sdot", real=True)
    rate = sp.diff(s_**2 / 2, s_) * sd
    neg = rate.subs({s_: 1, sd: -1}) < 0 and rate.subs({s_: -1, sd: 1}) < 0
    return _claim(
        "opposite-signs",
        (41, 42, 43, 44),
        X if neg else C,
        r"\frac{d}{dt}\tfrac{1}{2}S^2 = S\dot{S}",
        "With opposite signs S Sdot < 0: the distance to the surface DECREASES (as (41)-(42) and Fig. 7 "
        "say).",
    )


def _claim_no_sliding_s1() -> Claim:
    g = sp.expand(M_d * model.acceleration())
    ok = M_d not in g.free_symbols
    return _claim(
        "46-no-sliding",
        (46,),
        C if ok else X,
        r"\dot{S}_1 = g/M_d,\ g = " + _L(g),
        "g does not depend on M_d, so a positive mass cannot change the sign of Sdot_1.",
    )


def _claim_no_sliding_s2() -> Claim:
    on = model.jerk_in_acceleration().subs(xddot, 0)
    ok = _neg(on / xdot)
    return _claim(
        "48-no-sliding",
        (47, 48),
        C if ok else X,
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
    ok = sp.simplify(sp.diff(sigma, K_e)) != 0
    return _claim(
        "52-needs-ke",
        (51, 52),
        C if ok else X,
        r"\partial_{K_e}(51) \ne 0",
        "The switching function (51) depends on K_e (and x_e): it cannot be evaluated without them.",
    )


def _claim_damping() -> Claim:
    d53 = dv.eq_53().expression
    ok = (-d53).is_nonnegative
    return _claim(
        "53-dissipative",
        (53,),
        C if ok else X,
        r"\frac{\partial \dot{V}}{\partial B_d} = " + _L(d53) + r"\le 0",
        "Never positive: the largest admissible B_d is best everywhere, so there is nothing to switch.",
    )


def _claim_mass_small() -> Claim:
    eps = sp.Symbol("epsilon", positive=True)
    exact = dv.eq_54().expression
    ratio = sp.simplify((exact * M_d / xdot).subs(K_e, M_d / eps - K_d))
    return _claim(
        "55-mass-small",
        (54, 55, 56),
        R,
        r"\frac{\partial \dot{V}}{\partial ff} = \frac{\dot{x}}{M_d}("
        + _L(ratio)
        + r"),\ \epsilon = \frac{M_d}{K_d+K_e}",
        "Numerically true in SI for the paper's values (10 vs 1e5), but it compares kg with N/m: it "
        "depends on the units in which V adds xdot^2 and (x - x_inf)^2. The sign of (54), all that (56) "
        "uses, is that of xdot exactly iff M_d < K_d + K_e in those units.",
    )


# --- section 3.2.4: sliding under the feedforward law ----------------------------------------


def _claim_61_sign() -> Claim:
    return _claim(
        "61-sign",
        (61, 66),
        C,
        r"\dot{x}(t_{sw-}) > 0 > \dot{x}(t_{sw+}) \Rightarrow \ddot{x}(t_{sw}) \le 0",
        "A + -> - crossing of xdot needs xddot <= 0 (< 0 for a transversal one); (66) likewise > 0.",
    )


def _claim_62_sliding() -> Claim:
    return _claim(
        "62-sliding",
        (62, 67),
        C,
        r"\text{sliding} \Leftrightarrow \operatorname{sign}\ddot{x}(t_{sw+}) = "
        r"\operatorname{sign}\dot{x}(t_{sw-})",
        "After the switch the new field pushes the state back to the side it came from iff xddot(t_sw+) "
        "has the sign of xdot(t_sw-): > 0 in (62), < 0 in (67). Both fields then point into the surface.",
    )


def _claim_63_lower() -> Claim:
    margin = dv.margin_in_force(ff_max)
    # a point with ff_max lower than the force: no sliding (margin < 0)
    point = {ff_max: 1, f: 2, K_d: 0}
    lower_slides = margin.subs(point) > 0
    return _claim(
        "63-lower",
        (63,),
        C if lower_slides else X,
        r"M_d\ddot{x}(t_{sw+}) = " + _L(margin) + " > 0",
        "Sliding at a + -> - switch iff ff_max > f + K_d x (K_d = 0: ff_max HIGHER than the force). The "
        "next sentences ('assigning ff_max a value lower than the actual force', and the Fig. 9 "
        "discussion) agree with the algebra; this sentence has the inequality reversed.",
    )


def _claim_63_alt() -> Claim:
    margin = dv.margin_in_force(ff_max).subs(K_d, 0)
    ok = margin.subs({ff_max: 1, f: 2}) < 0
    return _claim(
        "63-alternative",
        (63,),
        C if ok else X,
        r"ff_{max} < f \Rightarrow M_d\ddot{x}(t_{sw+}) < 0",
        "ff_max below the force (K_d = 0; in general below f + K_d x) gives no sliding.",
    )


def _claim_fig9() -> Claim:
    margin = dv.margin_in_force(ff_max).subs(K_d, 0)
    ok = margin.subs({ff_max: 1200, f: 1100}) > 0
    return _claim(
        "fig9-sliding",
        (63,),
        C if ok else X,
        r"f < ff_{max} \Rightarrow \text{sliding}",
        "Consistent with (63): a force below ff_max at the switch gives sliding.",
    )


def _claim_68_avoid() -> Claim:
    margin = dv.margin_in_force(ff_min)
    ok = margin.subs({ff_min: 3, f: 2, K_d: 0}) > 0
    return _claim(
        "68-avoid",
        (67, 68),
        C if ok else X,
        r"M_d\ddot{x}(t_{sw+}) = " + _L(margin) + r" > 0",
        "At a - -> + switch no sliding iff ff_min > f + K_d x (K_d = 0: ff_min higher than the force).",
    )


def _claim_62_reference() -> Claim:
    return _claim(
        "62-reference",
        (62, 67, 68),
        R,
        r"(67),\ (68)",
        "The condition on ff_min is (67)/(68); (62) is the ff_max condition.",
    )


def _claim_69_smaller() -> Claim:
    printed = (f - ff_min) / 2
    below = sp.solve(sp.StrictLessThan(printed, f), f)
    return _claim(
        "69-smaller",
        (61, 63, 69),
        R,
        r"\frac{f - ff_{min}}{2} < f \Leftrightarrow " + _L(below),
        "Smaller than the force iff f > -ff_min. At a + -> - crossing (61) on xdot = 0 gives f > ff_min "
        "(K_d = 0), so it holds whenever ff_min >= 0; then (63) indeed fails and there is no sliding.",
    )


def _claim_69_law() -> Claim:
    printed = (f - ff_min) / 2
    keeps = sp.solve(sp.GreaterThan(printed, ff_min), f)
    mid = (f + ff_min) / 2
    example = printed.subs({f: 1100, ff_min: 1000})
    return _claim(
        "69-law",
        (56, 69),
        X if example < 1000 else C,
        r"\frac{f - ff_{min}}{2} \ge ff_{min} \Leftrightarrow "
        + _L(keeps)
        + r";\ \text{midpoint } "
        + _L(mid),
        "Below ff_min whenever f < 3 ff_min, which reverses law (56) (less push while moving away): with "
        "the paper's ff_min = 1000 and a peak of 1100 it gives 50. The midpoint (f + ff_min)/2 (in general "
        "(f + K_d x + ff_min)/2) lies strictly between ff_min and f at every + -> - crossing.",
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


def _claim_phase1() -> Claim:
    t1 = rebound.phase1(m_min, sp.Symbol("ff", positive=True))[0]
    value = sp.N(_paper(t1, m_min=10, ff=1000), 15)
    return _claim(
        "phase1-duration",
        (70,),
        X if abs(value - 1) > sp.Rational(1, 10) else C,
        r"t_1 = " + _L(t1) + f" = {float(value) * 1000:.4f}" + r"\,\text{ms}",
        "With m_min = 10 kg, B_d = 10 N s/m, ff = 1000 N, v0 = 0.1 m/s (section 3.2.1) phase 1 lasts "
        "about 1 ms (v0 m_min/ff), not 1000 ms.",
    )


def _claim_constant_acc() -> Claim:
    ratio = B_d * v0 / ff  # relative change of M xddot = ff - B_d xdot over phase 1
    value = ratio.subs({B_d: 10, v0: PAPER_VALUES["v0"], ff: 1000})
    return _claim(
        "constant-acceleration",
        (70,),
        C if value < sp.Rational(1, 100) else X,
        r"\frac{B_d v_0}{ff} = " + _L(value),
        "The acceleration (ff - B_d xdot)/M varies by B_d v0/ff = 0.1 % over a phase.",
    )


def _grows_from_zero(g: sp.Expr, u: sp.Symbol) -> bool:
    """``g(u) > 0`` for ``u > 0``: ``g(0) = 0`` and ``g' > 0`` (``u`` a positive symbol)."""
    return sp.limit(g, u, 0, "+") == 0 and _pos(sp.diff(g, u))


def _y_increases() -> bool:
    """``y = 1 + W0(-exp(-1-c))`` increases with ``c``: ``dc/dy = y/(1-y) > 0`` on ``(0, 1)``."""
    p = sp.Symbol("p", positive=True)
    y = 1 / (1 + p)  # any y in (0, 1)
    c_of_y = -sp.Symbol("y") - sp.log(1 - sp.Symbol("y"))
    slope = sp.diff(c_of_y, sp.Symbol("y")).subs(sp.Symbol("y"), y)
    return _pos(slope)


def _claim_mmax() -> Claim:
    ok = _y_increases()  # c = d B^2/(ff m2) decreases with m2, hence y and v = (ff/B) y
    return _claim(
        "mmax-velocity",
        (70,),
        C if ok else X,
        r"v = \frac{ff}{B_d}\,(1 + W_0(-e^{-1-c})),\ c = "
        r"\frac{d B_d^2}{ff\, m_{max}}",
        "c decreases with m_max and 1 + W0(-exp(-1-c)) increases with c: the impact velocity decreases "
        "with m_max (small damping: v0 sqrt(m_min/m_max)).",
    )


def _claim_mmin() -> Claim:
    r = rebound.mass_rebound()
    per_mass = sp.simplify(r.distance / m_min)  # = (v0/B)(1 - log(1+u)/u), u = B v0/ff
    u = sp.Symbol("u", positive=True)
    proportional = m_min not in per_mass.free_symbols
    positive = _grows_from_zero(u - sp.log(1 + u), u)  # u - log(1 + u) > 0: d > 0
    t1_grows = _pos(sp.diff(r.t_stop.xreplace({ff: sp.Symbol("ff", positive=True)}), m_min))
    ok = proportional and positive and t1_grows and _y_increases()
    return _claim(
        "mmin-velocity",
        (70,),
        C if ok else X,
        r"d \propto m_{min},\ t_1 \propto m_{min}",
        "d and t1 are proportional to m_min; c grows with d, and so do the impact velocity and the return "
        "time (1 + c + W0 increases with c): decreasing m_min lowers both.",
    )


def _claim_ff_brake() -> Claim:
    ffp = sp.Symbol("ff", positive=True)
    _, dist = rebound.phase1(M_d, ffp)
    u = sp.Symbol("u", positive=True)  # u = B v0 / ff
    # d(ff) = (M v0/B) (1 - log(1+u)/u): decreasing in ff iff increasing in u
    shape = 1 - sp.log(1 + u) / u
    numer = sp.simplify(sp.diff(shape, u) * u**2)  # log(1 + u) - u/(1 + u)
    shape_up = _grows_from_zero(numer, u)
    # v = (ff/B) y with c(y) = -y - log(1 - y) = d B^2/(ff m): dv/dff = (y - c/c'(y))/B
    y, p = sp.Symbol("y", positive=True), sp.Symbol("p", positive=True)
    c_y = -y - sp.log(1 - y)
    h = sp.simplify((y - c_y / sp.diff(c_y, y)) * y)  # B y dv/dff
    h_p = sp.simplify(h.subs(y, p / (1 + p)))  # y in (0, 1) <-> p > 0
    v_up = _grows_from_zero(h_p, p)
    ok = shape_up and v_up and sp.simplify(dist - M_d * v0 / B_d * shape.subs(u, B_d * v0 / ffp)) == 0
    return _claim(
        "ff-brake",
        (56, 70),
        C if ok else X,
        r"d = \frac{M_d v_0}{B_d}\Big(1 - \frac{\ln(1+u)}{u}\Big),\ "
        r"u = \frac{B_d v_0}{ff_{max}}",
        "d decreases as ff_max grows; the impact velocity increases with the phase-2 feedforward "
        "(dv/dff has the sign of h(y) = y^2 + (1 - y)(y + log(1 - y)), h(0) = 0, h' = -log(1 - y) > 0).",
    )


def _claim_ffmin_time() -> Claim:
    r = rebound.feedforward_rebound()
    # t2 = (M/B) tau(c) with tau = 1 + c + W0 increasing in c, and c = d B^2/(ff_min M) decreasing in ff_min
    t_small = [sp.N(_paper(r.t_stop + r.t_return, ff_max=1000, ff_min=val), 40) for val in (500, 100)]
    longer = t_small[1] > t_small[0] and _y_increases()
    return _claim(
        "ffmin-time",
        (56, 70),
        X if longer else C,
        r"t_2 = \frac{M_d}{B_d}\big(1 + c + W_0(-e^{-1-c})\big),\ c = \frac{d B_d^2}{ff_{min} M_d}",
        "Phase 1 does not depend on ff_min and the return time grows as ff_min decreases (less force over "
        f"the same distance): with the Fig. 16 values the total time is {float(t_small[0]) * 1e3:.4f} ms "
        f"for ff_min = 500 and {float(t_small[1]) * 1e3:.4f} ms for ff_min = 100. The impact velocity does "
        "decrease.",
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


def check_claims() -> tuple[Claim, ...]:
    """Every claim, sorted by first equation number, then id."""
    claims = [check() for check in _CHECKS]
    return tuple(sorted(claims, key=lambda c: (c.equations[0], c.id)))

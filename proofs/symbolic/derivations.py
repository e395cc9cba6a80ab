"""Derivations FROM THE MODEL of the paper's 1-DOF equations (9), (11)-(58), (60)-(70).

Every function ``eq_N`` derives the sympy object that the paper prints as eq. (N) from
:mod:`proofs.symbolic.model` alone (the impedance (11) and the environment (15)); it never looks at
:mod:`proofs.symbolic.paper`. :func:`derive_all` collects them, together with the multi-DOF algebra
of :mod:`proofs.symbolic.robot` and the rebound of :mod:`proofs.symbolic.rebound`.

Conventions of the derived objects match those of the transcription (see
:mod:`proofs.symbolic.paper`): a value is an expression, a relation an ``Eq`` (or a ``Tuple`` of
them), a switching law a ``Piecewise`` on the sign of its switching function.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import sympy as sp

from . import model
from .derivation import Derivation
from .symbols import (
    FF,
    N_0,
    B,
    B_d,
    E,
    F,
    F_ext,
    K,
    K_d,
    K_e,
    M,
    M_d,
    S_dot,
    S_dot1,
    S_dot2,
    X,
    X_ref,
    X_s,
    Xddot,
    Xddot_d,
    Xddot_ref,
    Xdot,
    Xdot_ref,
    bandwidth,
    eps,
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
    s,
    t,
    v_ref,
    x,
    x3,
    x_e,
    x_inf,
    x_max,
    xddot,
    xdot,
    xdot_max,
)

__all__ = [
    "Derivation",
    "derive_all",
    "derive",
    "feedforward_sliding_margin_symbolic",
    "switching_law",
    "switching_function",
    "final_position",
    "lyapunov_derivative",
]


# ---------------------------------------------------------------------------------------------
# helpers shared by several equations


@functools.cache
def final_position() -> sp.Expr:
    """(19): the equilibrium ``xddot = xdot = 0`` of the contact dynamics, for every K_d >= 0."""
    (x_eq,) = sp.solve(sp.Eq(model.acceleration().subs(xdot, 0), 0), x)
    return sp.factor_terms(x_eq)


def lyapunov() -> sp.Expr:
    """(31) corrected: half the squared Euclidean distance of ``(x, xdot)`` from ``(x_inf, 0)``."""
    return sp.Rational(1, 2) * (x - x_inf) ** 2 + sp.Rational(1, 2) * xdot**2


@functools.cache
def lyapunov_derivative(*, substituted: bool = True) -> sp.Expr:
    """(32) and (36): ``Vdot`` along the flow, with (34) and (19) substituted when asked."""
    v = lyapunov()
    vdot = sp.diff(v, x) * xdot + sp.diff(v, xdot) * xddot  # x_inf is constant between switches
    if not substituted:
        return vdot
    return sp.expand(vdot.subs(xddot, model.acceleration()).subs(x_inf, final_position()))


def switching_law(partial: sp.Expr, low: sp.Expr, high: sp.Expr) -> sp.Piecewise:
    """The law that makes ``Vdot`` as small as possible given ``d Vdot / d p = partial``.

    Where ``partial < 0`` a larger parameter lowers ``Vdot``: choose ``high``; where
    ``partial > 0`` choose ``low``.
    """
    return sp.Piecewise((high, partial < 0), (low, partial > 0))


def switching_function(law: sp.Piecewise) -> sp.Expr:
    """``g`` such that the law's first branch holds where ``g > 0`` (strictly)."""
    cond = law.args[0].cond
    g = cond.lhs - cond.rhs
    return -g if isinstance(cond, sp.StrictLessThan) else g


def feedforward_sliding_margin_symbolic(ff_after: sp.Expr = ff, *, contact: bool = True) -> sp.Expr:
    """``M_d xddot(t_sw+)`` on ``S = xdot = 0`` just after the feedforward becomes ``ff_after``.

    General form of (62)/(63) and (67)/(68), any ``K_d`` and ``x_e``:
    ``ff_after + K_e x_e - (K_d + K_e) x`` in contact, ``ff_after - K_d x`` in free motion,
    i.e. ``ff_after - K_d x - f`` with ``f = K_e (x - x_e)`` (0 in free motion). On the surface
    the damping terms vanish exactly. Sliding iff the sign is that of the side the state came
    from: ``> 0`` at a ``+ -> -`` crossing (63), ``< 0`` at a ``- -> +`` crossing (68).

    See Also
    --------
    hybrid.feedforward_sliding_margin : The same margin, as a float.

    Examples
    --------
    >>> from proofs import feedforward_sliding_margin_symbolic
    >>> feedforward_sliding_margin_symbolic()
    -K_d*x - K_e*x + K_e*x_e + ff
    """
    return sp.expand(M_d * model.acceleration(contact=contact, feedforward=ff_after).subs(xdot, 0))


def margin_in_force(ff_after: sp.Expr) -> sp.Expr:
    """The margin written with the contact force ``f = K_e (x - x_e)``: ``ff_after - K_d x - f``."""
    general = feedforward_sliding_margin_symbolic(ff_after)
    return sp.expand(general.subs(x_e, x - f / K_e))


# ---------------------------------------------------------------------------------------------
# section 2


def eq_9() -> Derivation:
    """Derive (9): the impedance ``Z = M s + B + K/s``.

    The Laplace transform of ``M xddot + B xdot + K x = f`` from rest, divided by ``s X(s)``.
    """
    xf = sp.Function("x")
    motion = M * xf(t).diff(t, 2) + B * xf(t).diff(t) + K * xf(t)  # = f(t)
    rest = {xf(0): 0, sp.Subs(xf(t).diff(t), t, 0): 0}
    lap = sp.laplace_transform(motion, t, s, noconds=True).subs(rest)
    vel = sp.laplace_transform(xf(t).diff(t), t, s, noconds=True).subs(rest)
    transform = sp.LaplaceTransform(xf(t), t, s)
    z = sp.expand(sp.cancel((lap / vel).subs(transform, X_s)))
    return Derivation(
        9, z, note="Laplace transform of M xddot + B xdot + K x = f from rest; Z = f(s)/(s X(s))."
    )


def eq_11() -> Derivation:
    """Derive (11): the feedforward ``FF = M_d Xddot_ref + B_d Xdot_ref + K_d X_ref``.

    The first formulation of (10) expanded, ``F = M_d Xddot + B_d Xdot + K_d X - FF``.
    """
    feed = M_d * Xddot_ref + B_d * Xdot_ref + K_d * X_ref
    first = M_d * (Xddot - Xddot_ref) + B_d * (Xdot - Xdot_ref) + K_d * (X - X_ref)
    return Derivation(
        11,
        sp.Eq(FF, feed),
        given={F: first, FF: feed},
        note="the first formulation of (10) expanded; FF collects the reference terms.",
    )


def eq_12() -> Derivation:
    """Derive (12): the commanded acceleration ``Xddot_d = (F_ext + FF - B_d Xdot - K_d X) / M_d``.

    (11) with ``F = F_ext`` solved for the acceleration.
    """
    (acc,) = sp.solve(sp.Eq(F_ext, M_d * Xddot + B_d * Xdot + K_d * X - FF), Xddot)
    return Derivation(
        12,
        sp.Eq(Xddot_d, acc),
        given={Xddot_d: acc},
        note="(11) with F = F_ext solved for the acceleration (1-DOF form).",
    )


def eq_15() -> Derivation:
    """Derive (15): the environment's reaction on the robot, ``-K_e (x - x_e) - B_e xdot``."""
    return Derivation(
        15,
        model.environment_reaction(),
        note="the model's environment: the reaction on the robot. Later f denotes the force on "
        "the environment, K_e (x - x_e) + B_e xdot, the negative of (15).",
    )


def eq_16() -> Derivation:
    """Derive (16): the contact dynamics ``M_d xddot + (B_d + B_e) xdot + (K_d + K_e) x = ff + K_e x_e``."""
    balance = sp.expand(model.impedance_force() - model.environment_reaction())  # = 0
    lhs = sp.collect(balance + ff + K_e * x_e, [xddot, xdot, x])
    return Derivation(
        16,
        sp.Eq(lhs, ff + K_e * x_e),
        given=model.state_relations(),
        note="(11) with F given by (15); the text cites (3) and (10), it follows from (11) and (15).",
    )


def _char_poly() -> sp.Poly:
    a = model.acceleration()
    # homogeneous part of M_d xddot = M_d a  ->  M_d s^2 + (B_d + B_e) s + (K_d + K_e)
    return sp.Poly(M_d * s**2 - sp.expand(M_d * a).coeff(xdot) * s - sp.expand(M_d * a).coeff(x), s)


def eq_17() -> Derivation:
    """Derive (17): the roots of the characteristic polynomial of (16)."""
    return Derivation(
        17,
        sp.FiniteSet(*sp.solve(_char_poly().as_expr(), s)),
        note="roots of the characteristic polynomial of (16).",
    )


def eq_18() -> Derivation:
    """Derive (18): the discriminant ``(B_d + B_e)^2 - 4 (K_d + K_e) M_d`` of the characteristic polynomial of (16)."""
    return Derivation(
        18,
        sp.factor_terms(sp.discriminant(_char_poly(), s)),
        note="discriminant of the characteristic polynomial of (16).",
    )


def eq_19() -> Derivation:
    """Derive (19): the final position ``x_inf = (ff + K_e x_e) / (K_d + K_e)`` in contact, for every ``K_d >= 0``."""
    return Derivation(
        19,
        final_position(),
        note="equilibrium of (16): x_inf = (ff + K_e x_e)/(K_d + K_e), one formula for every "
        "K_d >= 0 (its K_d = 0 value is the printed second line).",
    )


def eq_20() -> Derivation:
    """Derive (20): the force on the environment at rest at ``x_inf``, ``K_e (x_inf - x_e)``."""
    return Derivation(
        20, model.contact_force().subs({x: x_inf, xdot: 0}), note="force on the environment at rest at x_inf."
    )


@functools.cache
def final_force() -> sp.Expr:
    """(21): the force on the environment at the equilibrium (19)."""
    return sp.factor(model.contact_force().subs({x: final_position(), xdot: 0}))


def eq_21() -> Derivation:
    """Derive (21): the final force ``K_e (ff - K_d x_e) / (K_d + K_e)``, (20) with the derived (19)."""
    return Derivation(21, final_force(), note="(20) with the derived (19): K_e (ff - K_d x_e)/(K_d + K_e).")


def eq_22() -> Derivation:
    """Derive (22): the free-motion dynamics ``M_d xddot + B_d xdot + K_d x = ff``, (11) with ``F = 0``."""
    balance = sp.expand(model.impedance_force())  # F = 0 in free motion
    lhs = sp.collect(balance + ff, [xddot, xdot, x])
    return Derivation(22, sp.Eq(lhs, ff), given=model.state_relations(contact=False), note="(11) with F = 0.")


def eq_23() -> Derivation:
    """Derive (23): the final state in free motion.

    The position ``ff / K_d`` when ``K_d != 0``; the velocity ``ff / B_d`` when ``K_d = 0``.
    """
    a = model.acceleration(contact=False)
    (x_eq,) = sp.solve(sp.Eq(a.subs(xdot, 0), 0), x)
    (v_eq,) = sp.solve(sp.Eq(a.subs(K_d, 0), 0), xdot)
    return Derivation(
        23,
        sp.Tuple(x_eq, v_eq),
        note="free motion: equilibrium for K_d != 0; constant velocity (xddot = 0) for K_d = 0.",
    )


def eq_24() -> Derivation:
    """Derive (24): the damping ``B_d = ff / v_ref`` that makes the final velocity of (23) ``v_ref``."""
    v_eq = eq_23().expression[1]
    (b,) = sp.solve(sp.Eq(v_eq, v_ref), B_d)
    return Derivation(24, b, note="the final velocity of (23) set to v_ref.")


def eq_25() -> Derivation:
    """Derive (25): the overdamping condition ``M_d < (B_d + B_e)^2 / (4 (K_d + K_e))``, i.e. (18) > 0.

    Raises
    ------
    ArithmeticError
        If (18) were not decreasing in ``M_d`` (excluded by the symbols' assumptions).
    """
    disc = eq_18().expression
    slope = sp.diff(disc, M_d)
    if not slope.is_negative:  # pragma: no cover - guarded by the assumptions on K_d, K_e
        raise ArithmeticError("the discriminant (18) must decrease with M_d")
    (critical,) = sp.solve(disc, M_d)
    return Derivation(
        25,
        sp.StrictLessThan(M_d, critical),
        note="(18) is affine in M_d with slope -4(K_d + K_e) < 0, so (18) > 0 iff M_d < "
        "(B_d+B_e)^2/(4(K_d+K_e)): two distinct real negative roots, i.e. OVERdamped.",
    )


# ---------------------------------------------------------------------------------------------
# section 3.1: the ideal oscillator m xddot + k x = 0


def energy() -> sp.Expr:
    """(26): first integral of ``m xddot + k x = 0`` (multiply by xdot and integrate)."""
    e = sp.integrate(m * xdot, xdot) + sp.integrate(k * x, x)
    rate = sp.diff(e, x) * xdot + sp.diff(e, xdot) * (-k * x / m)
    if sp.simplify(rate) != 0:  # pragma: no cover
        raise ArithmeticError("E is not conserved")
    return e


def eq_26() -> Derivation:
    """Derive (26): the energy ``E = k x^2 / 2 + m xdot^2 / 2``, a first integral of ``m xddot + k x = 0``."""
    return Derivation(26, energy(), note="conserved along m xddot + k x = 0.")


def eq_27() -> Derivation:
    """Derive (27): the energy at a turning point (``xdot = 0``), ``k x_max^2 / 2``."""
    return Derivation(27, energy().subs({xdot: 0, x: x_max}), note="(26) at a turning point, xdot = 0.")


def eq_28() -> Derivation:
    """Derive (28): the extreme positions ``+-sqrt(2 E / k)``, (27) solved."""
    return Derivation(28, sp.FiniteSet(*sp.solve(sp.Eq(eq_27().expression, E), x_max)), note="(27) solved.")


def eq_29() -> Derivation:
    """Derive (29): the energy at the equilibrium (``x = 0``), ``m xdot_max^2 / 2``."""
    return Derivation(29, energy().subs({x: 0, xdot: xdot_max}), note="(26) at the equilibrium, x = 0.")


def eq_30() -> Derivation:
    """Derive (30): the extreme velocities ``+-sqrt(2 E / m)``, (29) solved."""
    return Derivation(
        30, sp.FiniteSet(*sp.solve(sp.Eq(eq_29().expression, E), xdot_max)), note="(29) solved."
    )


# ---------------------------------------------------------------------------------------------
# section 3.2: the Lyapunov-like function and the switching laws


def eq_31() -> Derivation:
    """Derive (31), corrected: ``V = (x - x_inf)^2 / 2 + xdot^2 / 2``.

    Half the squared distance from ``(x_inf, 0)``; the print has the term ``(x^2 - x_inf)^2``.
    """
    return Derivation(
        31,
        lyapunov(),
        note="V = half the squared distance from (x_inf, 0) in the phase plane; "
        "the text itself uses the term (x - x_inf)^2, and (32) is its derivative.",
    )


def eq_32() -> Derivation:
    """Derive (32): ``Vdot = xdot xddot + xdot (x - x_inf)``, the derivative of (31) with ``x_inf`` constant."""
    return Derivation(
        32, lyapunov_derivative(substituted=False), note="d/dt of the corrected (31), x_inf constant."
    )


def eq_33() -> Derivation:
    """Derive (33): the contact dynamics, the same relation as (16)."""
    d16 = eq_16()
    return Derivation(33, d16.expression, given=d16.given, note="the contact dynamics (16).")


def eq_34() -> Derivation:
    """Derive (34): the contact acceleration ``xddot(x, xdot)``, (16) solved for ``xddot``."""
    return Derivation(34, model.acceleration(), note="(16) solved for xddot.")


def eq_35() -> Derivation:
    """Derive (35): ``Vdot`` of (32) with the acceleration (34) substituted."""
    v = sp.expand(lyapunov_derivative(substituted=False).subs(xddot, model.acceleration()))
    return Derivation(35, v, note="(34) in (32).")


def eq_36() -> Derivation:
    """Derive (36): ``Vdot`` with the acceleration (34) and the derived final position (19) substituted."""
    return Derivation(
        36,
        lyapunov_derivative(),
        note="the derived (19) in (35); the paper's (36) uses this correct x_inf, not its printed (19).",
    )


def _partial(p: sp.Symbol) -> sp.Expr:
    return sp.expand(sp.diff(lyapunov_derivative(), p))


def _in_acceleration(expr: sp.Expr) -> sp.Expr:
    """Write ``expr(x, xdot)`` as ``c * xddot`` when it is proportional to the acceleration."""
    ratio = sp.factor(sp.cancel(expr / model.acceleration()))
    if ratio.free_symbols & {x, x_e, ff}:  # pragma: no cover
        raise ArithmeticError("not proportional to the acceleration")
    return ratio * xddot


def eq_37() -> Derivation:
    """Derive (37): ``d Vdot / d M_d`` of (36) at a fixed state ``(x, xdot)``."""
    return Derivation(37, _partial(M_d), note="partial derivative of (36) in M_d at fixed state (x, xdot).")


def eq_38() -> Derivation:
    """Derive (38), corrected: (37) written as ``-xdot xddot / M_d`` (the print omits the factor ``xdot``)."""
    return Derivation(
        38,
        _in_acceleration(_partial(M_d)),
        given={xddot: model.acceleration()},
        note="(37) = -xdot xddot / M_d: the factor xdot is missing in the print.",
    )


@functools.cache
def mass_law() -> sp.Piecewise:
    """(39) derived: ``m_min`` where ``xdot xddot < 0``, ``m_max`` where ``xdot xddot > 0``."""
    return switching_law(eq_38().expression, m_min, m_max)


def eq_39() -> Derivation:
    """Derive (39): the mass law that minimises ``Vdot`` by (38).

    ``m_max`` where ``xdot xddot > 0``, ``m_min`` where ``xdot xddot < 0``.
    """
    return Derivation(
        39,
        mass_law(),
        note="minimise Vdot with (38): m_max where xdot xddot > 0 (kinetic "
        "energy increasing), m_min where xdot xddot < 0.",
    )


def eq_45() -> Derivation:
    """Derive (45): the switching surfaces ``S_1 = xdot`` and ``S_2 = xddot`` of law (39)."""
    return Derivation(
        45,
        sp.Tuple(*_surfaces(switching_function(mass_law()))),
        note="zeros of the switching function xdot xddot of the derived (39).",
    )


def eq_46() -> Derivation:
    """Derive (46): ``Sdot_1 = xddot``, the contact acceleration (34)."""
    return Derivation(
        46,
        sp.Tuple(sp.Eq(S_dot1, xddot), sp.Eq(xddot, model.acceleration())),
        given=model.state_relations(),
        note="d/dt of S_1 = xdot is the acceleration (34).",
    )


def eq_47() -> Derivation:
    """Derive (47), corrected: ``Sdot_2`` is the third derivative of ``x``, written with ``xdot`` and ``xddot``."""
    return Derivation(
        47,
        sp.Tuple(sp.Eq(S_dot2, x3), sp.Eq(x3, model.jerk_in_acceleration())),
        given=model.state_relations(),
        note="d/dt of S_2 = xddot is the THIRD derivative; the printed chain says xddot.",
    )


def eq_48() -> Derivation:
    """Derive (48): ``Sdot_2 = -(K_d + K_e) xdot / M_d`` on ``S_2 = 0``, exact there."""
    return Derivation(
        48,
        model.jerk_in_acceleration().subs(xddot, 0),
        note="on S_2 (xddot = 0) the (B/M) xddot term vanishes exactly: Sdot_2 = -(K_d+K_e) xdot/M_d "
        "is exact, not an approximation.",
    )


def eq_49() -> Derivation:
    """Record (49) without a derivation: the datasheet's noise ``N = N_0 sqrt(1.6 B)`` is taken as given."""
    return Derivation(49, None, note="datasheet formula, taken as given for (50).")


def noise(density: sp.Expr, band: sp.Expr) -> sp.Expr:
    """(49) evaluated exactly: ``N_0 sqrt(1.6 B)`` with ``N_0`` in g/sqrt(Hz) and ``B`` in Hz."""
    return (N_0 * sp.sqrt(sp.Rational(16, 10) * bandwidth)).subs({N_0: density, bandwidth: band})


def eq_50() -> Derivation:
    """Derive (50): the r.m.s. noise ``350e-6 sqrt(1.6 * 10000) g = 7 sqrt(10) / 500 g``.

    That is 0.04427 g; the print has 0.04272 g.
    """
    value = noise(sp.Rational(350, 10**6), 10000)
    return Derivation(50, value, note="350e-6 sqrt(16000) = 7 sqrt(10)/500 = 0.0442719 g.")


def eq_51() -> Derivation:
    """Derive (51): ``d Vdot / d K_d`` of (36), the dependence of ``x_inf`` on ``K_d`` included."""
    return Derivation(
        51, _partial(K_d), note="partial derivative of (36) in K_d, x_inf = x_inf(K_d) included."
    )


def eq_52() -> Derivation:
    """Derive (52): the stiffness law that minimises ``Vdot`` by (51).

    ``k_max`` where (51) is negative, ``k_min`` where it is positive.
    """
    return Derivation(52, switching_law(eq_51().expression, k_min, k_max), note="minimise Vdot with (51).")


def eq_53() -> Derivation:
    """Derive (53): ``d Vdot / d B_d = -xdot^2 / M_d`` of (36)."""
    return Derivation(53, _partial(B_d), note="partial derivative of (36) in B_d.")


def eq_54() -> Derivation:
    """Derive (54): ``d Vdot / d ff = xdot / M_d - xdot / (K_d + K_e)`` of (36)."""
    return Derivation(54, _partial(ff), note="partial derivative of (36) in ff (x_inf = x_inf(ff) included).")


def eq_55() -> Derivation:
    """Derive (55): the leading term ``xdot / M_d`` of (54) as ``M_d / (K_d + K_e) -> 0``."""
    exact = eq_54().expression
    scale = xdot / M_d
    relative = sp.simplify((exact / scale).subs(K_e, M_d / eps - K_d))  # = 1 - eps, eps = M_d/(K_d+K_e)
    leading = sp.limit(relative, eps, 0, "+")
    return Derivation(
        55,
        sp.expand(leading * scale),
        note="leading term of (54) = (xdot/M_d)(1 - eps), eps = M_d/(K_d+K_e) -> 0; the sign used "
        "by (56) is exact whenever M_d < K_d + K_e in the units of V.",
    )


@functools.cache
def feedforward_law() -> sp.Piecewise:
    """(56) derived from (55): ``ff_max`` where ``xdot < 0``, ``ff_min`` where ``xdot > 0``."""
    return switching_law(eq_55().expression, ff_min, ff_max)


def eq_56() -> Derivation:
    """Derive (56): the feedforward law that minimises ``Vdot`` by (55).

    ``ff_max`` where ``xdot < 0``, ``ff_min`` where ``xdot > 0``.
    """
    return Derivation(56, feedforward_law(), note="minimise Vdot with (55).")


def _surfaces(g: sp.Expr) -> list[sp.Expr]:
    """The factors of a switching function that depend on the state, ordered xdot, xddot."""
    _, factors = sp.factor_list(sp.numer(sp.together(g)))
    order = [xdot, xddot]
    found = [fac for fac, _ in factors if fac.free_symbols & {x, xdot, xddot}]
    return sorted(found, key=lambda e: (order.index(e) if e in order else len(order), sp.default_sort_key(e)))


def eq_57() -> Derivation:
    """Derive (57): the switching surface ``S = xdot`` of law (56)."""
    return Derivation(
        57,
        _surfaces(switching_function(feedforward_law()))[0],
        note="zero set of the switching function of (56), xdot/M_d, with the positive M_d removed.",
    )


def eq_58() -> Derivation:
    """Derive (58), corrected: ``Sdot = xddot``, the acceleration (34) on ``S = 0``, which is not 0 there."""
    on_surface = model.acceleration().subs(xdot, 0)
    return Derivation(
        58,
        sp.Tuple(sp.Eq(S_dot, xddot), sp.Eq(xddot, on_surface)),
        given={S_dot: on_surface, xddot: on_surface},
        note="Sdot = xddot, which is (34) and not 0 on the surface (else no crossing).",
    )


def _law_at(law: sp.Piecewise, velocity: int) -> sp.Expr:
    return law.subs(xdot, velocity)


def eq_60() -> Derivation:
    """Derive (60): the feedforward of law (56) before and after ``xdot`` changes from + to -: ``(ff_min, ff_max)``."""
    law = feedforward_law()
    return Derivation(
        60, sp.Tuple(_law_at(law, 1), _law_at(law, -1)), note="(56) before (xdot > 0), after (< 0)."
    )


def eq_65() -> Derivation:
    """Derive (65): the feedforward of law (56) before and after ``xdot`` changes from - to +: ``(ff_max, ff_min)``."""
    law = feedforward_law()
    return Derivation(
        65, sp.Tuple(_law_at(law, -1), _law_at(law, 1)), note="(56) before (xdot < 0), after (> 0)."
    )


def _acc_with(feed: sp.Expr, number: int, when: str) -> Derivation:
    return Derivation(number, model.acceleration(feedforward=feed), note=f"(34) with ff = {feed} {when}.")


def _sliding_value(feed: sp.Expr, number: int) -> Derivation:
    general = feedforward_sliding_margin_symbolic(feed) / M_d
    with_force = margin_in_force(feed) / M_d
    return Derivation(
        number,
        sp.Tuple(sp.expand(general.subs(K_d, 0)), sp.expand(with_force.subs(K_d, 0))),
        given={f: K_e * (x - x_e)},
        note="exact on S = xdot = 0 with K_d = 0; general form M_d xddot = ff - K_d x - f.",
    )


def eq_69() -> Derivation:
    """Derive (69) as derived: the readjusted ``ff_max = (f + K_d x + ff_min) / 2``, a design choice.

    It avoids (63) and keeps law (56) (``ff_max >= ff_min``); the print has ``(f - ff_min) / 2``.
    """
    return Derivation(
        69,
        (f + K_d * x + ff_min) / 2,
        note="design choice. The readjusted ff_max avoids (63) iff ff_max < f + K_d x, and keeps law "
        "(56) iff ff_max >= ff_min; at a + -> - crossing (61) gives f + K_d x > ff_min, so the "
        "midpoint (f + K_d x + ff_min)/2 always does both.",
    )


def eq_70() -> Derivation:
    """Derive (70): the free-motion dynamics with ``K_d = 0``, ``M_d xddot + B_d xdot = ff``."""
    lhs = sp.collect(sp.expand(model.impedance_force().subs(K_d, 0)) + ff, [xddot, xdot])
    return Derivation(
        70,
        sp.Eq(lhs, ff),
        given={xddot: model.acceleration(contact=False).subs(K_d, 0)},
        note="(22) with K_d = 0.",
    )


_ONE_DOF: dict[int, Callable[[], Derivation]] = {
    9: eq_9,
    11: eq_11,
    12: eq_12,
    15: eq_15,
    16: eq_16,
    17: eq_17,
    18: eq_18,
    19: eq_19,
    20: eq_20,
    21: eq_21,
    22: eq_22,
    23: eq_23,
    24: eq_24,
    25: eq_25,
    26: eq_26,
    27: eq_27,
    28: eq_28,
    29: eq_29,
    30: eq_30,
    31: eq_31,
    32: eq_32,
    33: eq_33,
    34: eq_34,
    35: eq_35,
    36: eq_36,
    37: eq_37,
    38: eq_38,
    39: eq_39,
    45: eq_45,
    46: eq_46,
    47: eq_47,
    48: eq_48,
    49: eq_49,
    50: eq_50,
    51: eq_51,
    52: eq_52,
    53: eq_53,
    54: eq_54,
    55: eq_55,
    56: eq_56,
    57: eq_57,
    58: eq_58,
    60: eq_60,
    61: lambda: _acc_with(ff_min, 61, "before the + -> - switch"),
    62: lambda: _acc_with(ff_max, 62, "after the + -> - switch"),
    63: lambda: _sliding_value(ff_max, 63),
    65: eq_65,
    66: lambda: _acc_with(ff_max, 66, "before the - -> + switch"),
    67: lambda: _acc_with(ff_min, 67, "after the - -> + switch"),
    68: lambda: _sliding_value(ff_min, 68),
    69: eq_69,
    70: eq_70,
}


def derive(number: int) -> Derivation:
    """The derivation of equation ``number`` (see :func:`derive_all`).

    See Also
    --------
    proofs.derive_all : Every derivation.
    proofs.check_equation : The derivation against the printed equation.

    Examples
    --------
    >>> from proofs import derive
    >>> derivation = derive(39)  # the mass law that (38) gives
    >>> derivation.expression
    Piecewise((m_max, xddot*xdot/M_d > 0), (m_min, xddot*xdot/M_d < 0))
    """
    return derive_all()[number]


_CACHE: dict[int, Derivation] = {}


def derive_all() -> dict[int, Derivation]:
    """Every derivation, keyed by equation number (computed once, then cached).

    Equations (1)-(8), (13), (14) come from :mod:`proofs.symbolic.robot`; the rest from the 1-DOF
    model here. Numbers without a derivation (definitions) are absent.

    See Also
    --------
    proofs.derive : One derivation.
    proofs.check_all : The derivations against the printed equations.

    Examples
    --------
    >>> from proofs import derive_all
    >>> derivations = derive_all()
    >>> derivations[39].number, 39 in derivations
    (39, True)
    """
    if not _CACHE:
        from .robot import derive_robot

        found = {n: make() for n, make in _ONE_DOF.items()}
        found.update(derive_robot())
        _CACHE.update(sorted(found.items()))
    return dict(_CACHE)

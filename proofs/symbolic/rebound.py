"""Section 4: the rebound after a loss of contact, in closed form with the damping.

Free motion with ``K_d = 0`` (eq. 70): ``M xddot + B_d xdot = ff``. The robot leaves the
surface ``x = x_e`` with velocity ``-v0`` (moving away).

* Phase 1 (``xdot < 0``), mass ``m1`` and feedforward ``ff1``: it stops after
  ``t1 = (m1/B) ln(1 + B v0/ff1)`` at the distance
  ``d = m1 v0/B - (ff1 m1/B^2) ln(1 + B v0/ff1)`` from the surface.
* Phase 2 (``xdot > 0``), mass ``m2`` and feedforward ``ff2``, from rest:
  ``x(t) = (ff2/B) t - (ff2 m2/B^2)(1 - exp(-B t/m2))``. With ``c = d B^2/(ff2 m2)`` the
  time to cover ``d`` is ``t2 = (m2/B)(1 + c + W0(-exp(-1 - c)))`` (principal branch of the
  Lambert W function) and the impact velocity is ``v = (ff2/B)(1 + W0(-exp(-1 - c)))``.

With the mass law (Table 5) ``m1 = m_min``, ``m2 = m_max``, ``ff1 = ff2 = ff``; with the
feedforward law (56) ``ff1 = ff_max``, ``ff2 = ff_min``, ``m1 = m2 = M_d``. As ``B -> 0``,
``v -> v0 sqrt(m1 ff2 / (m2 ff1))``.

Numerics: for small ``B`` the argument of ``W0`` is within ``~c`` of the branch point
``-1/e`` and ``1 + W0`` loses about half of the working digits; evaluate the closed form
with high precision (``evalf(n=50)``), as the tests do.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy as sp

from .symbols import B_d, M_d, d, ff, ff_max, ff_min, m_max, m_min, t, v0

__all__ = [
    "Rebound",
    "rebound",
    "phase1",
    "phase2_position",
    "phase2_time",
    "impact_velocity",
    "small_damping_limit",
    "mass_rebound",
    "feedforward_rebound",
]

W = sp.LambertW


@dataclass(frozen=True)
class Rebound:
    """Closed forms of one rebound (all sympy expressions).

    Attributes
    ----------
    t_stop, distance
        Phase 1: time to stop and distance from the surface when stopped.
    t_return
        Phase 2: time from rest back to the surface.
    impact_velocity
        Velocity on re-contact (positive, towards the environment).
    small_damping_velocity
        ``lim_{B_d -> 0}`` of ``impact_velocity``.
    """

    t_stop: sp.Expr
    distance: sp.Expr
    t_return: sp.Expr
    impact_velocity: sp.Expr
    small_damping_velocity: sp.Expr


def _velocity_solution(mass: sp.Expr, feed: sp.Expr, start: sp.Expr) -> sp.Expr:
    v = sp.Function("v")
    ode = sp.Eq(mass * v(t).diff(t) + B_d * v(t), feed)
    return sp.dsolve(ode, v(t), ics={v(0): start}).rhs


def _same(a: sp.Expr, b: sp.Expr) -> bool:
    return sp.simplify(sp.expand_log(a - b, force=True)) == 0


@functools.cache
def phase1(mass: sp.Expr, feed: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """Phase 1 from ``xdot = -v0``: ``(t_stop, distance)`` (closed form, ``feed > 0``).

    Solved with ``dsolve``/``solve``/``integrate`` and returned in the canonical forms
    ``(m/B) log(1 + B v0/ff)`` and ``m v0/B - (ff m/B^2) log(1 + B v0/ff)`` after checking
    that they are equal.

    See Also
    --------
    proofs.impact_velocity : The second phase.
    proofs.rebound : The whole rebound.

    Examples
    --------
    >>> import sympy
    >>> from proofs import phase1
    >>> m, ff = sympy.symbols("m ff", positive=True)
    >>> t_stop, distance = phase1(m, ff)
    >>> t_stop
    m*log(B_d*v_0/ff + 1)/B_d
    """
    vel = _velocity_solution(mass, feed, -v0)
    (t_stop,) = [sol for sol in sp.solve(sp.Eq(vel, 0), t) if sol.is_real is not False]
    tau = sp.Symbol("tau", nonnegative=True)
    travel = -sp.integrate(vel.subs(t, tau), (tau, 0, t_stop))  # vel < 0: away from the surface
    log_term = sp.log(1 + B_d * v0 / feed)
    t_canon = mass / B_d * log_term
    d_canon = mass * v0 / B_d - feed * mass / B_d**2 * log_term
    if not (_same(t_stop, t_canon) and _same(travel, d_canon)):  # pragma: no cover
        raise ArithmeticError("phase 1 closed form mismatch")
    return t_canon, d_canon


@functools.cache
def phase2_position(mass: sp.Expr, feed: sp.Expr) -> sp.Expr:
    """Phase 2 position from rest: ``(ff/B) t - (ff M/B^2)(1 - exp(-B t/M))``."""
    vel = _velocity_solution(mass, feed, 0)
    tau = sp.Symbol("tau", nonnegative=True)
    return sp.simplify(sp.integrate(vel.subs(t, tau), (tau, 0, t)))


def _w_argument(mass: sp.Expr, feed: sp.Expr, distance: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    c = distance * B_d**2 / (feed * mass)
    return c, -sp.exp(-1 - c)


def _on_w(expr: sp.Expr, mass: sp.Expr, feed: sp.Expr, distance: sp.Expr) -> sp.Expr:
    """Simplify ``expr`` with ``W(z) exp(W(z)) = z``: ``exp(-W) = W/z`` for ``z = -exp(-1-c)``."""
    c, z = _w_argument(mass, feed, distance)
    w = sp.Dummy("w")
    out = sp.expand(expr.xreplace({W(z): w}), power_exp=True)
    out = sp.expand(out.xreplace({sp.exp(-w): -w * sp.exp(1 + c)}), power_exp=True)
    return sp.simplify(out).xreplace({w: W(z)})


def phase2_time(mass: sp.Expr, feed: sp.Expr, distance: sp.Expr = d) -> sp.Expr:
    """Time to cover ``distance`` from rest: ``(M/B)(1 + c + W0(-exp(-1-c)))``, ``c = d B^2/(ff M)``.

    Checked by substitution: ``exp(-W(z)) = W(z)/z`` turns ``x(t2) - d`` into 0.
    """
    c, z = _w_argument(mass, feed, distance)
    t2 = mass / B_d * (1 + c + W(z))
    if (
        _on_w(phase2_position(mass, feed).subs(t, t2) - distance, mass, feed, distance) != 0
    ):  # pragma: no cover
        raise ArithmeticError("the Lambert W time does not reach the distance")
    return t2


def impact_velocity(mass: sp.Expr, feed: sp.Expr, distance: sp.Expr = d) -> sp.Expr:
    """Velocity after covering ``distance`` from rest: ``(ff/B)(1 + W0(-exp(-1 - c)))``.

    See Also
    --------
    proofs.phase1 : The first phase of a rebound.
    proofs.rebound : The whole rebound.

    Examples
    --------
    >>> import sympy
    >>> from proofs import impact_velocity
    >>> m, ff = sympy.symbols("m ff", positive=True)
    >>> impact_velocity(m, ff)
    ff*(LambertW(-exp(-B_d**2*d/(ff*m) - 1)) + 1)/B_d
    """
    c, z = _w_argument(mass, feed, distance)
    vel = _velocity_solution(mass, feed, 0).subs(t, phase2_time(mass, feed, distance))
    canon = feed / B_d * (1 + W(z))
    if _on_w(vel - canon, mass, feed, distance) != 0:  # pragma: no cover
        raise ArithmeticError("impact velocity closed form mismatch")
    return canon


@functools.cache
def small_damping_limit(m1: sp.Expr, ff1: sp.Expr, m2: sp.Expr, ff2: sp.Expr) -> sp.Expr:
    """``lim_{B_d -> 0}`` of the impact velocity, without a limit through the branch point.

    With ``y = 1 + W0(-exp(-1-c))``: ``(1 - y) e^y = e^-c``, i.e. ``c = -y - log(1 - y)``, and
    ``v = (ff2/B) y``. Since ``c = d B^2/(ff2 m2)``: ``v = ff2 sqrt(d/(ff2 m2)) * y/sqrt(c(y))``
    and ``y/sqrt(c(y)) -> sqrt(2)`` as ``y -> 0``; ``d -> m1 v0^2 / (2 ff1)`` as ``B -> 0``.
    """
    y = sp.Symbol("y", positive=True)
    ratio = sp.limit(y / sp.sqrt(-y - sp.log(1 - y)), y, 0, "+")
    _, dist = phase1(m1, ff1)
    d0 = sp.limit(dist, B_d, 0, "+")
    return sp.simplify(ff2 * sp.sqrt(d0 / (ff2 * m2)) * ratio)


@functools.cache
def rebound(m1: sp.Expr, ff1: sp.Expr, m2: sp.Expr, ff2: sp.Expr) -> Rebound:
    """The closed forms of one rebound with phase-1 values ``(m1, ff1)`` and phase-2 ``(m2, ff2)``.

    The feedforwards must be positive (they push the robot back to the surface); real
    symbols among them are treated as positive.

    See Also
    --------
    proofs.mass_rebound : The rebound of the mass law (39).
    proofs.feedforward_rebound : The rebound of the feedforward law (56).

    Examples
    --------
    >>> import sympy
    >>> from proofs import rebound
    >>> m, ff = sympy.symbols("m ff", positive=True)
    >>> rebound(m, ff, m, ff).small_damping_velocity  # no switching: the impact speed comes back
    v_0
    """
    free = (sp.Tuple(ff1, ff2).free_symbols) - {
        sym for sym in sp.Tuple(ff1, ff2).free_symbols if sym.is_positive
    }
    pos = {sym: sp.Symbol(sym.name, positive=True) for sym in sorted(free, key=sp.default_sort_key)}
    back = {v: k for k, v in pos.items()}
    a, b = ff1.xreplace(pos), ff2.xreplace(pos)
    t1, dist = phase1(m1, a)
    parts = (
        t1,
        dist,
        phase2_time(m2, b, dist),
        impact_velocity(m2, b, dist),
        small_damping_limit(m1, a, m2, b),
    )
    return Rebound(*(part.xreplace(back) for part in parts))


@functools.cache
def mass_rebound() -> Rebound:
    """Switched mass (Table 5): ``m_min`` moving away, ``m_max`` returning; constant ``ff > 0``.

    See Also
    --------
    proofs.rebound : Any pair of phase values.
    proofs.feedforward_rebound : Law (56).

    Examples
    --------
    >>> from proofs import mass_rebound
    >>> mass_rebound().small_damping_velocity  # the impact speed comes back scaled by sqrt(m_min/m_max)
    sqrt(m_min)*v_0/sqrt(m_max)
    """
    return rebound(m_min, ff, m_max, ff)


@functools.cache
def feedforward_rebound() -> Rebound:
    """Switched feedforward (56): ``ff_max`` moving away, ``ff_min`` returning; constant ``M_d``.

    See Also
    --------
    proofs.rebound : Any pair of phase values.
    proofs.mass_rebound : Law (39).

    Examples
    --------
    >>> from proofs import feedforward_rebound
    >>> sorted(str(s) for s in feedforward_rebound().t_stop.free_symbols)  # phase 1 with ff_max
    ['B_d', 'M_d', 'ff_max', 'v_0']
    """
    return rebound(M_d, ff_max, M_d, ff_min)

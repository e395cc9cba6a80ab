"""The 1-DOF model of :mod:`hybrid` in sympy: the starting point of every derivation.

Only two facts are taken as given (they are the model's conventions, see
:mod:`hybrid.model`); everything else in :mod:`proofs.symbolic.derivations` follows from them:

* the impedance (11): ``F = M_d xddot + B_d xdot + K_d x - ff``, with ``F`` the external
  force on the robot;
* the environment (15): in contact ``F = -K_e (x - x_e) - B_e xdot``; in free motion ``F = 0``.

The contact force on the environment is ``f = -F = K_e (x - x_e) + B_e xdot``.
"""

from __future__ import annotations

import functools

import sympy as sp

from .symbols import B_d, B_e, K_d, K_e, M_d, S_dot, S_dot1, S_dot2, ff, x, x3, x_e, xddot, xdot

__all__ = [
    "impedance_force",
    "environment_reaction",
    "contact_force",
    "acceleration",
    "jerk",
    "jerk_in_acceleration",
    "state_relations",
]


def impedance_force() -> sp.Expr:
    """The external force on the robot that the impedance (11) imposes, 1-DOF."""
    return M_d * xddot + B_d * xdot + K_d * x - ff


def environment_reaction(*, contact: bool = True) -> sp.Expr:
    """The environment's force on the robot: (15) in contact, 0 in free motion."""
    return -K_e * (x - x_e) - B_e * xdot if contact else sp.Integer(0)


def contact_force(*, contact: bool = True) -> sp.Expr:
    """The force on the environment, ``f = -F``: ``K_e (x - x_e) + B_e xdot`` in contact."""
    return -environment_reaction(contact=contact)


@functools.cache
def acceleration(*, contact: bool = True, feedforward: sp.Expr = ff) -> sp.Expr:
    """``xddot(x, xdot)``: the impedance (11) equated to the environment force (15) or 0.

    Parameters
    ----------
    contact
        Contact (eq. 16) or free motion (eq. 22).
    feedforward
        The feedforward of the mode (``ff``, ``ff_min`` or ``ff_max``).
    """
    balance = sp.Eq(impedance_force(), environment_reaction(contact=contact))
    (solution,) = sp.solve(balance, xddot)
    return sp.expand(solution.subs(ff, feedforward))


@functools.cache
def jerk_in_acceleration(*, contact: bool = True) -> sp.Expr:
    """``x3 = d xddot / dt`` along the flow by the chain rule, written with ``xddot``:
    ``(d a / d x) xdot + (d a / d xdot) xddot`` with ``a = acceleration()``."""
    a = acceleration(contact=contact)
    return sp.expand(sp.diff(a, x) * xdot + sp.diff(a, xdot) * xddot)


@functools.cache
def jerk(*, contact: bool = True) -> sp.Expr:
    """``x3(x, xdot)``: :func:`jerk_in_acceleration` with ``xddot`` replaced by the flow."""
    return sp.expand(jerk_in_acceleration(contact=contact).subs(xddot, acceleration(contact=contact)))


def state_relations(*, contact: bool = True) -> dict[sp.Symbol, sp.Expr]:
    """Substitutions that put a printed relation on the model's state space ``(x, xdot)``.

    ``xddot`` and ``Sdot``, ``Sdot_1`` (derivatives of ``S = xdot``) become the acceleration,
    ``x3`` and ``Sdot_2`` (derivative of ``S_2 = xddot``) the jerk.
    """
    a, j = acceleration(contact=contact), jerk(contact=contact)
    return {xddot: a, S_dot: a, S_dot1: a, x3: j, S_dot2: j}

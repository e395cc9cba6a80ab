"""Sliding regimes: the paper's analytic predictions and the Filippov verdict.

Analytic predictions (general form: any K_d, any x_e)
-----------------------------------------------------
On ``S = xdot = 0`` (eq. 57) the damping terms vanish *exactly*, so the acceleration right
after a switch is, with ``f = K_e (x - x_e)`` the contact force (0 in free motion)::

    M_d xddot(t_sw+) = ff_after - K_d x - f.

* (63), ``xdot`` from + to - (ff switches to ff_max): sliding iff ``ff_max - K_d x - f > 0``;
  with K_d = 0 this is ``ff_max > f``: sliding when the feedforward is *higher* than the
  force (the sentence after (63) in the paper says "lower"; the algebra says higher).
* (68), ``xdot`` from - to + (ff switches to ff_min): sliding iff ``ff_min - K_d x - f < 0``.
* (46), mass switch on ``xdot = 0``: ``Sdot_1 = g / M_d`` with ``g`` independent of M_d, so
  a positive mass cannot change its sign: no sliding.
* (47)-(48), mass switch on ``xddot = 0``: on the surface ``Sdot_2 = -(K_d + K_e) xdot / M_d``
  *exactly* (not only approximately, as (48) assumes), whose sign does not depend on M_d.

Filippov verdict
----------------
At a crossing of a switching surface the normal component of the vector field of the mode
before and of the mode the law selects after are compared: both pointing into the surface
is a sliding regime (computed from the vector fields, with higher derivatives when the
first-order normal component vanishes).
"""

from __future__ import annotations

from dataclasses import dataclass

from .automaton import HybridAutomaton, Mode, Selection, Surface, sign_after

__all__ = [
    "feedforward_sliding_margin",
    "predicts_velocity_surface_sliding",
    "predicts_acceleration_surface_sliding",
    "Verdict",
    "switch_verdict",
]


def _sign(x: float) -> int:
    return (x > 0.0) - (x < 0.0)


def feedforward_sliding_margin(ff_after: float, position: float, stiffness_d: float,
                               env_force: float) -> float:
    """``M_d xddot(t_sw+)`` on ``xdot = 0``: ``ff_after - K_d x - f`` (general (63), (68)).

    Parameters
    ----------
    ff_after
        Feedforward after the switch (ff_max for (63), ff_min for (68)).
    position
        x at the switching instant.
    stiffness_d
        K_d after the switch.
    env_force
        ``K_e (x - x_e)`` in contact, 0 in free motion.
    """
    return ff_after - stiffness_d * position - env_force


def predicts_velocity_surface_sliding(side_before: int, margin: float) -> bool:
    """Sliding on ``xdot = 0`` iff the acceleration after the switch (``margin / M_d``)
    pushes back to the side the state came from: (63) for ``side_before = +1``, (68) for -1."""
    return _sign(margin) == side_before


def predicts_acceleration_surface_sliding(total_stiffness: float, velocity: float,
                                          m_before: float, m_after: float) -> bool:
    """Eqs. (47)-(48): ``Sdot_2 ~ -(K_d + K_e) xdot / M_d`` before and after a mass switch;
    sliding would need the two signs to differ, which positive masses never allow."""
    before = _sign(-total_stiffness * velocity / m_before)
    after = _sign(-total_stiffness * velocity / m_after)
    return before != 0 and after == -before


@dataclass(frozen=True)
class Verdict:
    """Both verdicts on one switching instant.

    Attributes
    ----------
    predicted
        The paper's analytic prediction (``None`` where the paper gives none).
    equation
        The equation that made the prediction: ``"(63)"``, ``"(68)"``, ``"(46)"``,
        ``"(47)-(48)"`` or ``None``.
    filippov
        The Filippov verdict from the vector fields.
    nominal_after
        The mode the law selects on the far side of the surface.
    """

    predicted: bool | None
    equation: str | None
    filippov: bool
    nominal_after: Mode | None


def switch_verdict(automaton: HybridAutomaton, before: Mode, surface: Surface, x: float, v: float,
                   side_before: int, on: frozenset, actual: Selection | None = None,
                   base: tuple[float, float] | None = None) -> Verdict:
    """Analytic prediction and Filippov verdict for the law's switch at ``(x, v)``.

    ``side_before`` is the sign of the surface's guard before the instant. ``actual`` is
    the selection already made for the run; when no sliding policy acted in it, its mode is
    the law's own choice and is reused. ``base = (origin, w)`` is the state as the run
    carries it (see :meth:`HybridAutomaton.select`).
    """
    if actual is not None and actual.mode is not None and actual.action is None:
        after: Mode | None = actual.mode
    else:
        name = {Surface.VELOCITY: "v", Surface.ACCELERATION: "a", Surface.STIFFNESS: "psi"}[surface]
        flip = -1 if surface is Surface.STIFFNESS else 1
        forced = {name: -side_before * flip}
        after = automaton.select(before, x, v, on, nominal=True, forced=forced, base=base).mode
    guard = automaton.guard(before, surface)
    filippov = False
    if after is not None:
        flow = automaton.flow(after)
        filippov = sign_after(flow, guard.cx, guard.cv, 0.0, flow.deviation(x, base), v) == side_before
    env = automaton.scenario.environment
    predicted: bool | None = None
    equation: str | None = None
    if after is not None and surface is Surface.VELOCITY:
        f_env = env.stiffness * (x - env.surface) if after.contact else 0.0
        margin = feedforward_sliding_margin(after.feedforward, x, after.stiffness, f_env)
        flow_after = automaton.flow(after)
        if flow_after.k > 0.0 and base is not None:
            # the same number without cancellation: ff - K_d x - f = -(K_d + K_e)(x - x_inf)
            total = after.stiffness + (env.stiffness if after.contact else 0.0)
            margin = -total * flow_after.deviation(x, base)
        if after.feedforward != before.feedforward:
            equation = "(63)" if side_before > 0 else "(68)"
        else:
            equation = "(46)"
        predicted = predicts_velocity_surface_sliding(side_before, margin)
    elif after is not None and surface is Surface.ACCELERATION:
        total = after.stiffness + (env.stiffness if after.contact else 0.0)
        predicted = predicts_acceleration_surface_sliding(total, v, before.mass, after.mass)
        equation = "(47)-(48)"
    return Verdict(predicted, equation, filippov, after)

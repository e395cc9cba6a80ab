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

from . import kernel as K
from .automaton import HybridAutomaton, Mode, Selection, Surface, mode_code, mode_of, surface_bits

EQUATIONS = ("(63)", "(68)", "(46)", "(47)-(48)")
"""The equations of the analytic predictions by their kernel code."""

__all__ = [
    "feedforward_sliding_margin",
    "predicts_velocity_surface_sliding",
    "predicts_acceleration_surface_sliding",
    "Verdict",
    "switch_verdict",
]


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

    See Also
    --------
    hybrid.predicts_velocity_surface_sliding : The prediction from this margin.
    proofs.feedforward_sliding_margin_symbolic : The same expression, derived with sympy.

    Examples
    --------
    >>> from hybrid import feedforward_sliding_margin
    >>> round(feedforward_sliding_margin(1200.0, 0.01, 0.0, 1114.6), 6)  # ff_after - K_d x - f [N]
    85.4
    """
    return K.feedforward_sliding_margin(float(ff_after), float(position), float(stiffness_d), float(env_force))


def predicts_velocity_surface_sliding(side_before: int, margin: float) -> bool:
    """Sliding on ``xdot = 0`` iff the acceleration after the switch (``margin / M_d``)
    pushes back to the side the state came from: (63) for ``side_before = +1``, (68) for -1.

    See Also
    --------
    hybrid.feedforward_sliding_margin : The margin it reads.
    hybrid.switch_verdict : The prediction beside the Filippov verdict.

    Examples
    --------
    >>> from hybrid import predicts_velocity_surface_sliding
    >>> predicts_velocity_surface_sliding(+1, 85.4)  # from xdot > 0, pushed back up: (63) slides
    True
    >>> predicts_velocity_surface_sliding(-1, 85.4)  # from xdot < 0, pushed on: a crossing
    False
    """
    return bool(K.predicts_velocity_surface_sliding(int(side_before), float(margin)))


def predicts_acceleration_surface_sliding(total_stiffness: float, velocity: float,
                                          m_before: float, m_after: float) -> bool:
    """Whether the state slides on the acceleration surface at a mass switch (never, by equations (47)-(48)).

    ``Sdot_2 ~ -(K_d + K_e) xdot / M_d`` before and after a mass switch; sliding would need the
    two signs to differ, which positive masses never allow.

    See Also
    --------
    hybrid.predicts_velocity_surface_sliding : The feedforward law's surface, where sliding happens.
    hybrid.switch_verdict : Both verdicts at a switching instant.

    Examples
    --------
    >>> from hybrid import predicts_acceleration_surface_sliding
    >>> predicts_acceleration_surface_sliding(1.0e5, 0.1, 10.0, 20.0)
    False
    >>> predicts_acceleration_surface_sliding(1.0e5, -0.1, 20.0, 10.0)
    False
    """
    return bool(K.predicts_acceleration_surface_sliding(float(total_stiffness), float(velocity), float(m_before),
                                                        float(m_after)))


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

    See Also
    --------
    hybrid.predicts_velocity_surface_sliding : The analytic prediction, conditions (63)/(68).
    hybrid.feedforward_sliding_margin : The number behind the prediction.
    analysis.sliding_table : Both verdicts for every switching instant of a run.

    Examples
    --------
    >>> from hybrid import EventKind, build_automaton, load_scenario, simulate, switch_verdict
    >>> scenario = load_scenario("example:fig10_allow")
    >>> traj, automaton = simulate(scenario), build_automaton(scenario)
    >>> last = [e for e in traj.events if e.kind is EventKind.SWITCH][-1]
    >>> verdict = switch_verdict(automaton, last.mode_before, last.surface, last.position, last.velocity,
    ...                          -last.direction, frozenset({last.surface}))
    >>> verdict.predicted, verdict.equation, verdict.filippov
    (True, '(63)', True)
    """
    row = automaton.row
    bcode, bff = mode_code(before)
    has_actual = actual is not None and actual.mode is not None
    acode, aff = mode_code(actual.mode) if has_actual else (0, 0.0)
    aact = -1 if not has_actual or actual.action is None else ("skipped", "readjusted").index(actual.action)
    b_origin, b_w = (0.0, float(x)) if base is None else (float(base[0]), float(base[1]))
    bit = 1 << list(Surface).index(surface)
    pred, eq, fil, found, ncode, nff = K.switch_verdict(*row, bcode, bff, bit, float(x), float(v), int(side_before),
                                                        surface_bits(on), has_actual, acode, aff, aact, b_origin, b_w)
    after = mode_of(automaton.scenario, ncode, nff, automaton.mode) if found else None
    return Verdict(None if pred < 0 else bool(pred), None if eq < 0 else EQUATIONS[eq], bool(fil), after)

"""Exact fast-forward of a repeating cycle of linear homogeneous dynamics.

When every mode of a stretch of the run shares one equilibrium (a mass switch: ``x_p = c/K``
does not depend on ``M_d``) and the laws read only the signs of ``xdot`` and ``xddot`` (law 39,
or no switching), the dynamics in the deviation ``z = (x - x_p, xdot)`` is linear, every
switching guard is a line through ``z = 0``, and the law is invariant under ``z -> lambda z``
(``lambda`` of either sign: ``sign(xdot xddot)`` is even). If the run reaches a state
``z_e = lambda z_s`` in the same mode and on the same surface as an earlier event ``s``, the
future from ``z_e`` is therefore exactly the future from ``z_s`` scaled by ``lambda`` and
shifted by ``T = t_e - t_s``; by induction every later cycle is the first one scaled by
``lambda^n`` -- the half-cycle return map of :mod:`hybrid.return_map`, found by the run.

The guards that do not pass through ``z = 0`` (``x = x_e``, ``f = 0``) must not fire in any
later cycle: with ``|lambda| <= 1`` it is enough that they are out of reach during the first
one, by the energy bound ``|w| <= sqrt(E/k)``, ``|v| <= sqrt(E)`` (``E = v^2 + k w^2`` never
increases in a mode with ``beta >= 0``), checked at the start of every segment of the cycle.
"""

from __future__ import annotations

import math
from typing import Any

from .automaton import HybridAutomaton, Surface

__all__ = ["fast_forward"]

_HOMOGENEOUS = (Surface.VELOCITY, Surface.ACCELERATION)


def _reach_ok(auto: HybridAutomaton, segments: list, lo: int) -> bool:
    """Every non-homogeneous guard of every segment from ``lo`` on is out of reach."""
    for seg in segments[lo:]:
        flow = seg.flow
        if flow is None or not flow.relative or flow.beta < 0.0:
            return False
        e2 = seg.v0 * seg.v0 + flow.k * seg.w0 * seg.w0
        for _guard, cx, cv, _, d_rel, homogeneous in auto.root_specs(seg.mode):
            if homogeneous:
                continue
            reach = abs(cx) * math.sqrt(e2 / flow.k) + abs(cv) * math.sqrt(e2)
            if not reach < abs(d_rel) * (1.0 - 1e-9):
                return False
    return True


def fast_forward(auto: HybridAutomaton, events: list, segments: list, start: tuple[int, int, float, float],
                 w: float, v: float, T: float, max_events: int, event_type: Any, segment_type: Any) -> bool:
    """Try to complete the run from the current event by repeating the cycle since ``start``.

    Parameters
    ----------
    start
        ``(event index, segment index, w, v)`` at the earlier event with the same mode after
        it and the same surface.
    w, v
        The state now (deviation coordinates of the current mode).

    Returns
    -------
    bool
        ``True`` when the run was completed up to ``T`` (events and segments appended).
    """
    if auto.scenario.feedforward_law is not None or auto.scenario.stiffness_law is not None:
        return False
    es, ss, ws, vs = start
    cycle_events, cycle_segments = events[es + 1:], segments[ss:]
    if not cycle_segments or len({seg.flow.origin for seg in cycle_segments if seg.flow}) != 1:
        return False
    if any(e.surface not in _HOMOGENEOUS for e in cycle_events):
        return False
    k = cycle_segments[0].flow.k
    # z_e = lambda z_s in the energy metric (w scaled by sqrt(k))
    sw = math.sqrt(k)
    a1, a2, b1, b2 = sw * ws, vs, sw * w, v
    norm2 = a1 * a1 + a2 * a2
    if norm2 == 0.0:
        return False
    lam = (a1 * b1 + a2 * b2) / norm2
    if abs(a1 * b2 - a2 * b1) > 1e-13 * norm2 or not abs(lam) <= 1.0 or lam == 0.0:
        return False
    if not _reach_ok(auto, segments, ss):
        return False
    if len(cycle_events) != len(cycle_segments) or any(
            e.t != seg.t1 for e, seg in zip(cycle_events, cycle_segments, strict=True)):
        return False  # a crossing without an event record inside the cycle: do not guess
    t_s, t_e = cycle_segments[0].t0, cycle_segments[-1].t1
    period = t_e - t_s
    if not period > 0.0:
        return False
    env = auto.scenario.environment
    origin = cycle_segments[0].flow.origin
    m = len(cycle_segments)
    ke, be, xe = env.stiffness, env.damping, env.surface
    # per step j of the cycle: its segment, and the event that ends it with the state just after
    # it (the start of the next segment, of the next cycle for the last one: one more factor lam)
    plan = []
    for j, (seg, e) in enumerate(zip(cycle_segments, cycle_events, strict=True)):
        nxt = cycle_segments[j + 1] if j + 1 < m else cycle_segments[0]
        extra = 1.0 if j + 1 < m else lam
        plan.append((seg.t0, seg.t1, seg.w0, seg.v0, seg.mode, seg.flow, e, extra * nxt.w0, extra * nxt.v0,
                     e.mode_before.contact))
    n = 1
    while True:
        scale, shift = lam**n, n * period
        flip = scale < 0.0
        for t0, t1, w0, v0, mode, flow, e, we, ve, contact in plan:
            t_start, t_end = t0 + shift, t1 + shift
            if t_start >= T:
                return True
            segments.append(segment_type(t_start, min(t_end, T), origin + scale * w0, scale * v0, mode, flow,
                                         scale * w0))
            if t_end > T:
                return True
            pos, vel = origin + scale * we, scale * ve
            force = ke * (pos - xe) + be * vel if contact else 0.0
            events.append(event_type(t_end, e.kind, e.surface, e.mode_before, e.mode_after, pos, vel, force,
                                     -e.direction if flip else e.direction, e.predicted_sliding, e.predicted_by,
                                     e.filippov_sliding, e.action, e.t_error_bound))
            if len(events) > max_events:
                from .errors import EventLimitError

                raise EventLimitError(max_events, e.surface.value, t_end, period)
            if t_end >= T:
                return True
        n += 1

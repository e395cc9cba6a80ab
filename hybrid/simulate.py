"""The exact event-driven simulation of the hybrid automaton.

Within a mode the solution is closed form (:mod:`hybrid.flows`); the next event is the
earliest root of the mode's guards, isolated rigorously (no time step, so no missed or
doubled events); at an event the next mode is the consistent one
(:meth:`HybridAutomaton.select`), and when there is none on ``xdot = 0`` the run continues
on the Filippov sliding dynamics, which on ``xdot = 0`` is a rest point: ``x`` is constant
(``xdot = 0``) and the equivalent feedforward ``ff_eq = K_d x + f`` lies between the two
values of the law.
"""

from __future__ import annotations

import collections
import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .automaton import HybridAutomaton, Mode, Surface, build_automaton, sign_after, sign_before
from .cycles import fast_forward as _fast_forward
from .errors import EventLimitError, HybridModelError, ScenarioError
from .model import Environment
from .records import DEFAULT_MAX_EVENTS, Event, EventKind, Peak, Segment, SlidingMode, State
from .scenario import Scenario
from .sliding import switch_verdict

__all__ = ["simulate", "Trajectory", "automaton_for", "check_magnitudes", "handle_event", "start_sliding",
           "MAX_MAGNITUDE"]

_EPS = float(np.finfo(float).eps)
_ZERO_TOL = 64.0 * _EPS  # as Guard.is_zero_at
_SWITCHING = (Surface.VELOCITY, Surface.ACCELERATION, Surface.STIFFNESS)
@dataclass(frozen=True)
class Trajectory:
    """The result of :func:`simulate`: segments, events, force peaks, sliding, final state.

    ``peaks`` (the local maxima of the contact force, from the closed-form critical points
    of each segment) are computed on first access.
    """

    scenario: Scenario
    segments: tuple[Segment, ...]
    events: tuple[Event, ...]
    sliding: State | None
    final: State

    @functools.cached_property
    def peaks(self) -> tuple[Peak, ...]:
        """Local maxima of the contact force, in time order."""
        return tuple(_peaks(self.scenario.environment, self.segments))

    def sample(self, t: np.ndarray | float) -> dict[str, np.ndarray]:
        """Dense output at times ``t``: position, velocity, acceleration, force, mass, feedforward.

        At an event time the value of the segment that starts there is returned.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = {k: np.full(t.shape, np.nan) for k in
               ("position", "velocity", "acceleration", "force", "mass", "feedforward")}
        env = self.scenario.environment
        starts = np.array([s.t0 for s in self.segments])
        index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.segments) - 1)
        for i in np.unique(index):
            seg = self.segments[i]
            sel = index == i
            tau = t[sel] - seg.t0
            if seg.flow is None:
                assert isinstance(seg.mode, SlidingMode)
                x = np.full(tau.shape, seg.x0)
                v = np.zeros(tau.shape)
                a = np.zeros(tau.shape)
                contact, mass, ff = seg.mode.contact, seg.mode.plus.mass, seg.mode.equivalent_feedforward
            else:
                w, v = seg.flow.advance_many_rel(seg.w0, seg.v0, tau)
                x = seg.flow.origin + w
                a = -seg.flow.k * w - seg.flow.beta * v + (0.0 if seg.flow.relative else seg.flow.u)
                assert isinstance(seg.mode, Mode)
                contact, mass, ff = seg.mode.contact, seg.mode.mass, seg.mode.feedforward
            out["position"][sel], out["velocity"][sel], out["acceleration"][sel] = x, v, a
            out["force"][sel] = env.stiffness * (x - env.surface) + env.damping * v if contact else 0.0
            out["mass"][sel], out["feedforward"][sel] = mass, ff
        return out

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``impswitch simulate`` / ``impswitch sliding``."""
        return {
            "scenario": self.scenario.to_dict(),
            "events": [e.to_dict() for e in self.events],
            "peaks": [{"t": p.t, "force": p.force} for p in self.peaks],
            "sliding": None if self.sliding is None else
            {"t": self.sliding.t, "position": self.sliding.position, "force": self.sliding.force},
            "final": {"t": self.final.t, "position": self.final.position,
                      "velocity": self.final.velocity, "force": self.final.force},
        }


@functools.lru_cache(maxsize=256)
def automaton_for(scenario: Scenario) -> HybridAutomaton:
    """The automaton of ``scenario``, cached: it is a pure function of the frozen scenario, and
    its selection memos then serve every run of the same scenario."""
    return build_automaton(scenario)


MAX_MAGNITUDE = 1e150  # terms whose products with the model's coefficients stay far from overflow


_EPS_T = 2.220446049250313e-16  # the spacing of doubles relative to t


def check_magnitudes(sc: Scenario) -> None:
    """Every term of the dynamics at the start must be representable with room to spare:
    a scenario whose forces or accelerations overflow double precision is bad input."""
    imp, env = sc.impedance, sc.environment
    x, v = sc.initial_position, sc.initial_velocity
    masses = [imp.mass] + ([sc.mass_law.m_min] if sc.mass_law else [])
    terms = {"K_e (x - x_e)": env.stiffness * abs(x - env.surface), "K_d x": imp.stiffness * abs(x),
             "B xdot": (imp.damping + env.damping) * abs(v), "ff": abs(imp.feedforward), "x": abs(x),
             "xdot": abs(v), "K_e x_e": env.stiffness * abs(env.surface)}
    force = sum(terms.values())
    accel = force / min(masses)
    if not (math.isfinite(accel) and force <= MAX_MAGNITUDE and accel <= MAX_MAGNITUDE
            and all(t <= MAX_MAGNITUDE for t in terms.values())):
        worst = max(terms, key=lambda k: terms[k])
        raise ScenarioError("simulation", f"magnitudes whose forces and accelerations stay below "
                            f"{MAX_MAGNITUDE:g} (double precision)", f"{worst} = {terms[worst]:.3g}, "
                            f"acceleration {accel:.3g}")
    # the fastest oscillation must be resolvable: its half period well above the spacing of doubles
    # near the end time (else its zeros cannot be told apart, and grazing contacts are lost)
    k_d = max(imp.stiffness, sc.stiffness_law.k_max if sc.stiffness_law else 0.0)
    w_max = math.sqrt((k_d + env.stiffness) / min(masses))
    resolution = 64.0 * _EPS_T * sc.duration
    if w_max > 0.0 and not math.pi / w_max > resolution:
        raise ScenarioError("environment.stiffness", f"a contact frequency sqrt((K_d + K_e) / M_d) whose half period "
                            f"exceeds {resolution:.3g} s (64 doubles' spacing at t = {sc.duration:g} s)",
                            f"{w_max:.3g} rad/s (half period {math.pi / w_max:.3g} s)")


def _force(auto: HybridAutomaton, contact: bool, x: float, v: float) -> float:
    return auto.scenario.environment.force(x, v) if contact else 0.0


def simulate(system: Scenario | HybridAutomaton, *, max_events: int = DEFAULT_MAX_EVENTS,
             fast_forward: bool = True) -> Trajectory:
    """Simulate a scenario exactly, event by event.

    Parameters
    ----------
    system
        A :class:`~hybrid.Scenario` or the :class:`~hybrid.HybridAutomaton` built from one.
    max_events
        Bound on the number of events; exceeding it raises :class:`EventLimitError`, which
        names the surface where the events accumulate.
    fast_forward
        Complete the run by exact scaling once it repeats a cycle of linear homogeneous
        dynamics (:mod:`hybrid.cycles`); ``False`` computes every event from its predecessor.

    Returns
    -------
    Trajectory

    Notes
    -----
    The state is carried as the deviation ``w`` from the equilibrium of the active mode
    (:class:`~hybrid.AffineFlow`), so that a long decay keeps its relative precision and a
    mass switch (same equilibrium) hands the state over without rounding.
    """
    if isinstance(system, Scenario) and system.sampling is not None:
        from .sampled import simulate_sampled
        return simulate_sampled(system, max_events=max_events)
    if isinstance(max_events, bool) or not isinstance(max_events, int) or max_events < 1:
        raise ValueError(f"max_events: expected an integer >= 1, got {max_events!r}")
    auto = system if isinstance(system, HybridAutomaton) else automaton_for(system)
    sc = auto.scenario
    env = sc.environment
    T = sc.duration
    t, x, v = 0.0, sc.initial_position, sc.initial_velocity
    check_magnitudes(sc)
    segments: list[Segment] = []
    events: list[Event] = []
    on: frozenset = frozenset()
    mode = auto.select(None, x, v, on).mode
    if mode is None:  # caught on xdot = 0 from the start
        sliding_state = start_sliding(auto, None, x, v, 0.0, segments, events, T)
        return _finish(auto, segments, events, sliding_state)
    flow = auto.flow(mode)
    origin, w = flow.origin, x - flow.origin
    sliding_state: State | None = None
    cycles: dict = {}
    x_scale = abs(x)
    while True:
        best: float = T - t
        hits: list = []
        for g, cx, cv, d, d_rel, homogeneous in auto.root_specs(mode):
            h = cx * x + cv * v + d
            on_surface = g.surface in on or abs(h) <= _ZERO_TOL * (abs(cx * x) + abs(cv * v) + abs(d))
            r = flow.first_root_rel(cx, cv, d_rel, w, v, best, homogeneous=homogeneous, on_surface=on_surface)
            if r is None:
                continue
            if r < best - 4.0 * _EPS * (t + best):
                best, hits = r, [g]
            elif r <= best + 4.0 * _EPS * (t + best):
                hits.append(g)
        t_end = t + best if hits else T
        segments.append(Segment(t, t_end, x, v, mode, flow, w))
        w, v = flow.advance_rel(w, v, best)
        x = origin + w
        if not (math.isfinite(x) and math.isfinite(v)):
            raise HybridModelError(f"the state is no longer a finite number at t = {t_end:.9g} s in mode "
                                   f"[{mode.label}]: the magnitudes exceed double precision")
        if not hits:
            break
        t = t_end
        # a-posteriori bound on the root: the rounding of h over its slope (a condition number);
        # a grazing crossing (slope ~ 0) gets an infinite bound: exactness is then not claimed
        x_scale = max(x_scale, abs(x), abs(segments[-1].x0), abs(flow.origin))
        bound = 4.0 * _EPS * t_end
        for g in auto.guards(mode):
            if g not in hits and not g.is_zero_at(x, v):
                continue
            d_rel = g.offset_in(flow)
            slope = abs(flow.derivatives_rel(g.cx, g.cv, w, v)[0])
            seg = segments[-1]  # the rounding of h: the size of its terms over the segment
            terms = max(abs(g.cx * w) + abs(g.cv * v), abs(g.cx * seg.w0) + abs(g.cv * seg.v0)) + abs(d_rel)
            if not g.homogeneous:  # the distance to a surface inherits the rounding of the positions
                terms += abs(g.cx) * x_scale
            bound += 16.0 * _EPS * terms / slope if slope > 0.0 else math.inf
        on = frozenset(g.surface for g in hits)
        if Surface.VELOCITY in on:
            v = 0.0
        if Surface.CONTACT in on:
            x, w = env.surface, env.surface - origin
        n_events = len(events)
        new_mode, sliding_state = handle_event(auto, mode, x, v, (origin, w), t, on, events, segments, T)
        for i in range(n_events, len(events)):
            events[i] = events[i]._replace(t_error_bound=bound)
        if sliding_state is not None:
            break
        assert new_mode is not None
        if fast_forward and len(events) > n_events and len(on) == 1 and new_mode.contact:
            key = (new_mode, next(iter(on)))
            earlier = cycles.get(key)
            flow_new = auto.flow(new_mode)
            w_new = w if flow_new.origin == origin else (origin - flow_new.origin) + w
            if earlier is not None and _fast_forward(auto, events, segments, earlier, w_new, v, T, max_events,
                                                     Event, Segment):
                break
            cycles[key] = (len(events) - 1, len(segments), w_new, v)
        if len(events) > max_events:
            counts = collections.Counter(e.surface.value for e in events[-100:])
            window = t - events[-min(100, len(events))].t
            raise EventLimitError(max_events, counts.most_common(1)[0][0], t, window)
        if new_mode is not mode:  # modes are interned
            mode, flow = new_mode, auto.flow(new_mode)
            if flow.origin != origin:
                w = (origin - flow.origin) + w
                origin = flow.origin
        if t >= T:
            break
    return _finish(auto, segments, events, sliding_state)


def handle_event(auto: HybridAutomaton, before: Mode, x: float, v: float, base: tuple[float, float], t: float,
                 on: frozenset, events: list[Event], segments: list[Segment],
                 T: float) -> tuple[Mode | None, State | None]:
    """Handle the event at ``(t, x, v)`` on the surfaces ``on``: select the next mode (with the
    sliding policies and the (63)/(68)/(46)/(47)-(48) verdicts), append its :class:`Event`.

    Returns
    -------
    tuple
        ``(new mode, None)``, or ``(None, sliding state)`` when a sliding regime starts
        (:func:`start_sliding`); ``T`` is the end of the run.
    """
    sel = auto.select(before, x, v, on, base=base)
    after = sel.mode
    flow_before = auto.flow(before)
    if after is not None and after.contact != before.contact:
        contact_surfaces = [s for s in (Surface.CONTACT, Surface.FORCE) if s in on]
        surface = contact_surfaces[0] if contact_surfaces else next(iter(on))
        kind = EventKind.CONTACT if after.contact else EventKind.SEPARATION
        guard = next((g for g in auto.guards(after) if g.surface is surface), None)
        flow_after = auto.flow(after)
        direction = sign_after(flow_after, guard.cx, guard.cv, 0.0, flow_after.deviation(x, base), v) if guard else 0
        force = _force(auto, after.contact, x, v)
        events.append(Event(t, kind, surface, before, after, x, v, force, direction))
        return after, None
    for surface in _SWITCHING:
        if surface not in on:
            continue
        guard = auto.guard(before, surface)
        side = sign_before(flow_before, guard.cx, guard.cv, 0.0, flow_before.deviation(x, base), v)
        if side == 0:
            continue
        # with a memoised selection the verdict depends on the same signs: memoise it too
        vkey = None if sel.memo_key is None else (sel.memo_key, surface, side)
        verdict = auto.memo.get(vkey) if vkey is not None else None
        if verdict is None:
            verdict = switch_verdict(auto, before, surface, x, v, side, on, sel, base)
            if vkey is not None:
                auto.memo[vkey] = verdict
        law_switches = verdict.nominal_after is not None and verdict.nominal_after != before
        if after is None or law_switches or after != before:
            shown_after = after if after is not None else (verdict.nominal_after or before)
            events.append(Event(t, EventKind.SWITCH, surface, before, shown_after, x, v,
                                _force(auto, before.contact, x, v), -side, verdict.predicted,
                                verdict.equation, verdict.filippov, sel.action))
            break
    if after is not None:
        return after, None
    if Surface.VELOCITY not in on:
        raise HybridModelError(
            f"no consistent mode after the event at t = {t:.12g} s on {sorted(s.value for s in on)} "
            f"from mode [{before.label}], and the state is not on xdot = 0 (no sliding regime)")
    return None, start_sliding(auto, before, x, 0.0, t, segments, events, T)


def start_sliding(auto: HybridAutomaton, before: Mode | None, x: float, v: float, t: float,
                  segments: list[Segment], events: list[Event], T: float) -> State:
    """Start the Filippov sliding regime on ``xdot = 0`` at ``(t, x)``: a rest point with the
    equivalent feedforward between the modes on either side; append the ``sliding_start`` event
    and the segment that lasts to ``T``. Returns the sliding state."""
    env = auto.scenario.environment
    minus = auto.select(before, x, v, frozenset({Surface.VELOCITY}), nominal=True, forced={"v": -1}).mode
    plus = auto.select(before, x, v, frozenset({Surface.VELOCITY}), nominal=True, forced={"v": 1}).mode
    if minus is None or plus is None:
        raise HybridModelError(f"sliding on xdot = 0 at t = {t:.12g} s without two modes either side")
    contact = plus.contact
    f = env.stiffness * (x - env.surface) if contact else 0.0
    ff_eq = plus.stiffness * x + f
    sliding = SlidingMode(Surface.VELOCITY, minus, plus, ff_eq, contact)
    events.append(Event(t, EventKind.SLIDING_START, Surface.VELOCITY, before or plus, sliding, x, 0.0, f, 0))
    segments.append(Segment(t, T, x, 0.0, sliding, None, 0.0))
    return State(t, x, 0.0, f)


def _finish(auto: HybridAutomaton, segments: list[Segment], events: list[Event],
            sliding: State | None) -> Trajectory:
    sc = auto.scenario
    last = segments[-1]
    x, v = last.end_state()
    final = State(sc.duration, x, v, _force(auto, last.mode.contact, x, v))
    return Trajectory(sc, tuple(segments), tuple(events), sliding, final)


def _peaks(env: Environment, segments: tuple[Segment, ...]) -> list[Peak]:
    """Local maxima of the contact force, from the closed-form critical points."""
    cx, cv = env.stiffness, env.damping
    peaks: list[Peak] = []
    prev_slope: float | None = None
    for seg in segments:
        if seg.flow is None or not seg.mode.contact:
            prev_slope = None
            continue
        flow, length = seg.flow, seg.t1 - seg.t0
        start_slope = flow.derivatives_rel(cx, cv, seg.w0, seg.v0)[0]
        if prev_slope is not None and prev_slope > 0.0 > start_slope:
            peaks.append(Peak(seg.t0, env.force(seg.x0, seg.v0)))
        for tc, w, v in flow.maxima_rel(cx, cv, seg.w0, seg.v0, length):
            peaks.append(Peak(seg.t0 + tc, env.force(flow.origin + w, v)))
        we, ve = flow.advance_rel(seg.w0, seg.v0, length)
        prev_slope = flow.derivatives_rel(cx, cv, we, ve)[0]
    return peaks

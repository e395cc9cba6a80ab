"""The exact event-driven simulation of the hybrid automaton.

Within a mode the solution is closed form (:mod:`hybrid.flows`); the next event is the
earliest root of the mode's guards, isolated rigorously (no time step, so no missed or
doubled events); at an event the next mode is the consistent one
(:meth:`HybridAutomaton.select`), and when there is none on ``xdot = 0`` the run continues
on the Filippov sliding dynamics, which on ``xdot = 0`` is a rest point: ``x`` is constant
(``xdot = 0``) and the equivalent feedforward ``ff_eq = K_d x + f`` lies between the two
values of the law.

The run itself is :func:`hybrid.kernel.run_into` (compiled, the one implementation that
:func:`hybrid.simulate_batch` and :func:`hybrid.simulate_grid` run too); this module builds the
records of a :class:`Trajectory` from its arrays, on first access.
"""

from __future__ import annotations

import functools
import os
from typing import Any

import numpy as np

from . import kernel as K
from .automaton import HybridAutomaton, Mode, build_automaton, mode_code, mode_of, surface_bits
from .engine import (
    RunArrays,
    build_events,
    build_segments,
    peaks_of,
    run_scenario,
    settling_of,
    sliding_mode_of,
    status_error,
)
from .records import DEFAULT_MAX_EVENTS, Event, Peak, Segment, SlidingMode, State, check_count
from .rows import scenario_row
from .scenario import Scenario, as_scenario

__all__ = ["simulate", "Trajectory", "automaton_for", "check_magnitudes", "handle_event", "start_sliding",
           "MAX_MAGNITUDE"]

MAX_MAGNITUDE = K.MAX_MAGNITUDE  # terms whose products with the model's coefficients stay far from overflow


class Trajectory:
    """The result of :func:`simulate`: segments, events, force peaks, sliding, final state.

    ``segments``, ``events`` and ``peaks`` (the local maxima of the contact force, from the
    closed-form critical points of each segment) are built from the engine's arrays on first
    access.

    See Also
    --------
    hybrid.simulate : What returns it.
    hybrid.BatchResult : The results of many runs, as arrays.
    hybrid.TrajectoryLike : The interface it shares with the other results.

    Examples
    --------
    >>> import numpy as np
    >>> from hybrid import load_scenario, simulate
    >>> traj = simulate(load_scenario("example:fig10_allow"))
    >>> round(traj.sliding.t, 5), round(traj.sliding.force, 1)  # caught on xdot = 0
    (0.15709, 1114.6)
    >>> [event.kind.value for event in traj.events][:2]
    ['switch', 'switch']
    >>> samples = traj.sample(np.linspace(0.0, 0.5, 3))
    >>> sorted(samples)
    ['acceleration', 'feedforward', 'force', 'mass', 'position', 'velocity']
    >>> samples["force"].round(1)
    array([   0. , 1114.6, 1114.6])
    """

    __slots__ = ("scenario", "_run", "_auto", "sliding", "final", "__dict__")

    def __init__(self, scenario: Scenario, run: RunArrays, automaton: HybridAutomaton) -> None:
        self.scenario = scenario
        self._run = run
        self._auto = automaton
        out = run.out
        self.sliding: State | None = None if np.isnan(out[K.O_SLT]) else State(
            float(out[K.O_SLT]), float(out[K.O_SLX]), 0.0, float(out[K.O_SLF]))
        self.final = State(scenario.duration, float(out[K.O_XT]), float(out[K.O_VT]), float(out[K.O_FT]))

    def __repr__(self) -> str:
        return (f"Trajectory({len(self._run.ev)} events, {len(self._run.sg)} segments, sliding={self.sliding}, "
                f"final={self.final})")

    @functools.cached_property
    def _sliding_mode(self) -> SlidingMode | None:
        return sliding_mode_of(self.scenario, self._run.out, self._auto.mode)

    @functools.cached_property
    def events(self) -> tuple[Event, ...]:
        """The events, in time order."""
        return build_events(self.scenario, self._run.ev, self._sliding_mode, self._auto.mode)

    @functools.cached_property
    def segments(self) -> tuple[Segment, ...]:
        """The pieces of the run in one mode each (a sliding segment last, if any)."""
        return build_segments(self.scenario, self._run.sg, self._sliding_mode, self._auto.mode, self._auto.flow)

    @functools.cached_property
    def peaks(self) -> tuple[Peak, ...]:
        """Local maxima of the contact force, in time order."""
        return peaks_of(self._run)

    def settling_time(self, band: float = 0.05) -> float:
        """The exact settling time: the last time ``|f - f(T)| > band |f(T)|`` (the contact force,
        0 out of contact); 0 if never, NaN if ``f(T) = 0``."""
        return settling_of(self._run, band)

    def sample(self, t: np.ndarray | float) -> dict[str, np.ndarray]:
        """Dense output at times ``t``: position, velocity, acceleration, force, mass, feedforward.

        At an event time the value of the segment that starts there is returned.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = {k: np.full(t.shape, np.nan) for k in
               ("position", "velocity", "acceleration", "force", "mass", "feedforward")}
        env = self.scenario.environment
        segments = self.segments
        starts = self._run.sg[:, K.SG_T0]
        index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(segments) - 1)
        for i in np.unique(index):
            seg = segments[i]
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
    its interned modes and flows then serve every run of the same scenario."""
    return build_automaton(scenario)


def check_magnitudes(sc: Scenario) -> None:
    """Every term of the dynamics at the start must be representable with room to spare:
    a scenario whose forces or accelerations overflow double precision is bad input, and the
    fastest oscillation must be resolvable at the end time (:func:`hybrid.kernel.check_magnitudes`)."""
    p, flags = scenario_row(sc)
    out = np.full(K.NOUT, np.nan)
    status = K.check_magnitudes(p, flags, out)
    if status != K.E_OK:
        raise status_error(status, out, np.empty((0, K.NEV)), 1, sc)


def simulate(system: Scenario | HybridAutomaton | str | os.PathLike[str], *, max_events: int = DEFAULT_MAX_EVENTS,
             fast_forward: bool = True) -> Trajectory:
    """Simulate a scenario exactly, event by event.

    Parameters
    ----------
    system
        A :class:`~hybrid.Scenario`, the :class:`~hybrid.HybridAutomaton` built from one, or a
        scenario file path or ``"example:NAME"`` (read by :func:`hybrid.load_scenario`).
    max_events
        Bound on the number of events; exceeding it raises :class:`EventLimitError`, which
        names the surface where the events accumulate.
    fast_forward
        Complete the run by exact scaling once it repeats a cycle of linear homogeneous
        dynamics (:mod:`hybrid.cycles`); ``False`` computes every event from its predecessor.

    Returns
    -------
    Trajectory

    Raises
    ------
    TypeError
        When ``system`` is none of these.
    ScenarioError
        When the file or example cannot be read or is invalid (:func:`hybrid.load_scenario`).

    Notes
    -----
    The state is carried as the deviation ``w`` from the equilibrium of the active mode
    (:class:`~hybrid.AffineFlow`), so that a long decay keeps its relative precision and a
    mass switch (same equilibrium) hands the state over without rounding.

    See Also
    --------
    hybrid.simulate_grid : Many parameter sets of one scenario, as columns, in parallel.
    hybrid.simulate_batch : A list of scenarios, in parallel.
    hybrid.simulate_sampled : The sampled-data loop.
    hybrid.Trajectory : The result.

    Examples
    --------
    >>> from hybrid import load_scenario, simulate
    >>> traj = simulate(load_scenario("example:paper_mass"))
    >>> first = traj.peaks[0]
    >>> round(first.t, 5), round(first.force, 1)  # the first force peak [s, N]
    (0.03782, 1688.4)
    >>> round(traj.final.force, 1)  # at t = 0.5 s, converging to the feedforward, 1000 N
    1006.8
    >>> traj.sliding is None  # law (39) never slides
    True
    """
    system = as_scenario(system, "system", (HybridAutomaton,))
    if isinstance(system, Scenario) and system.sampling is not None:
        from .sampled import simulate_sampled
        return simulate_sampled(system, max_events=max_events)
    max_events = check_count("max_events", max_events)
    if not isinstance(fast_forward, bool):
        raise ValueError(f"fast_forward: expected True or False, got {fast_forward!r}")
    auto = system if isinstance(system, HybridAutomaton) else automaton_for(system)
    sc = auto.scenario
    return Trajectory(sc, run_scenario(sc, max_events=max_events, fast_forward=fast_forward, row=auto.row), auto)


# -- the kernel's event step, for engines of their own (the arm) ------------------------------------
def handle_event(auto: HybridAutomaton, before: Mode, x: float, v: float, base: tuple[float, float], t: float,
                 on: frozenset, events: list[Event], segments: list[Segment],
                 T: float) -> tuple[Mode | None, State | None]:
    """Handle the event at ``(t, x, v)`` on the surfaces ``on`` (:func:`hybrid.kernel.handle_event`):
    select the next mode (with the sliding policies and the (63)/(68)/(46)/(47)-(48) verdicts),
    append its :class:`Event`.

    Returns
    -------
    tuple
        ``(new mode, None)``, or ``(None, sliding state)`` when a sliding regime starts (its
        segment, lasting to ``T``, is appended to ``segments``).
    """
    sc = auto.scenario
    p, flags = scenario_row(sc)
    p[K.P_T] = T
    out = np.full(K.NOUT, np.nan)
    ev, sg = np.empty((4, K.NEV)), np.empty((2, K.NSG))
    bcode, bff = mode_code(before)
    ne, ns, status, sliding, code, ff = K.handle_event(p, flags, bcode, bff, float(x), float(v), float(base[0]),
                                                       float(base[1]), float(t), surface_bits(on), ev, 0, sg, 0, out)
    if status != K.E_OK:
        raise status_error(status, out, ev[:ne], 1, sc)
    slide = sliding_mode_of(sc, out, auto.mode)
    events.extend(build_events(sc, ev[:ne], slide, auto.mode))
    if sliding:
        segments.extend(build_segments(sc, sg[:ns], slide, auto.mode, auto.flow))
        return None, State(float(out[K.O_SLT]), float(out[K.O_SLX]), 0.0, float(out[K.O_SLF]))
    return mode_of(sc, code, ff, auto.mode), None


def start_sliding(auto: HybridAutomaton, before: Mode | None, x: float, v: float, t: float,
                  segments: list[Segment], events: list[Event], T: float) -> State:
    """Start the Filippov sliding regime on ``xdot = 0`` at ``(t, x)`` (:func:`hybrid.kernel.start_sliding`):
    a rest point with the equivalent feedforward between the modes on either side; append the
    ``sliding_start`` event and the segment that lasts to ``T``. Returns the sliding state."""
    sc = auto.scenario
    p, flags = scenario_row(sc)
    p[K.P_T] = T
    out = np.full(K.NOUT, np.nan)
    ev, sg = np.empty((1, K.NEV)), np.empty((1, K.NSG))
    bcode, bff = mode_code(before) if before is not None else (0, 0.0)
    ne, ns, status = K.start_sliding(p, flags, before is not None, bcode, bff, float(x), float(v), float(t), ev, 0,
                                     sg, 0, out)
    if status != K.E_OK:
        raise status_error(status, out, ev[:ne], 1, sc)
    slide = sliding_mode_of(sc, out, auto.mode)
    events.extend(build_events(sc, ev[:ne], slide, auto.mode))
    segments.extend(build_segments(sc, sg[:ns], slide, auto.mode, auto.flow))
    return State(float(out[K.O_SLT]), float(out[K.O_SLX]), 0.0, float(out[K.O_SLF]))

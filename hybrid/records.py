"""The records of a run: its events, segments, peaks and states, and the sliding mode.

Shared by the exact engine (:mod:`hybrid.simulate`), the sampled-data loop (:mod:`hybrid.sampled`),
the batch engine and the arm; they hold data and know their JSON form, nothing else.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, NamedTuple, Protocol, runtime_checkable

from .automaton import Mode, Surface
from .errors import ScenarioError
from .flows import AffineFlow

__all__ = ["DEFAULT_MAX_EVENTS", "MAX_EVENTS_LIMIT", "Event", "EventKind", "Peak", "Segment", "SlidingMode", "State",
           "TrajectoryLike", "check_band", "check_count"]

DEFAULT_MAX_EVENTS = 100_000
MAX_EVENTS_LIMIT = 2**62
"""The largest count accepted (``max_events``, ``record_every``: the kernels count in 64-bit integers)."""


def check_count(name: str, value: Any) -> int:
    """``value`` as an ``int`` if it is an integer (numpy's included) from 1 to :data:`MAX_EVENTS_LIMIT`
    (``max_events`` of every engine, ``record_every`` of the Monte Carlo); otherwise a
    :class:`~hybrid.ScenarioError` (a :class:`ValueError`) naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 1 <= value <= MAX_EVENTS_LIMIT:
        raise ScenarioError(name, "an integer from 1 to 2**62", repr(value))
    return int(value)


def check_band(name: str, value: Any) -> float:
    """``value`` as a ``float`` if it is a real number (numpy's included) in (0, 1): the relative band
    of a settling time; otherwise a :class:`~hybrid.ScenarioError` (a :class:`ValueError`) naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0.0 < value < 1.0:
        raise ScenarioError(name, "a number in (0, 1)", repr(value))
    return float(value)


class EventKind(StrEnum):
    """The kind of an :class:`Event` (its JSON name is the value).

    ``switch``: a parameter switches on a switching surface; ``contact`` and ``separation``: contact
    begins or is lost; ``sliding_start``: a Filippov sliding regime begins on ``xdot = 0`` and lasts
    to the end of the run, so :func:`simulate` never emits ``sliding_end``.
    """

    SWITCH = "switch"
    CONTACT = "contact"
    SEPARATION = "separation"
    SLIDING_START = "sliding_start"
    SLIDING_END = "sliding_end"


@dataclass(frozen=True)
class SlidingMode:
    """The Filippov sliding regime on ``xdot = 0`` between two modes.

    ``minus`` is the mode the law selects for ``xdot < 0``, ``plus`` for ``xdot > 0``;
    ``equivalent_feedforward`` is the convex combination of their feedforwards that keeps
    ``xddot = 0``.
    """

    surface: Surface
    minus: Mode
    plus: Mode
    equivalent_feedforward: float
    contact: bool

    def to_dict(self) -> dict[str, Any]:
        """The sliding regime as JSON: surface, contact, equivalent feedforward and the two modes."""
        return {"sliding_on": self.surface.value, "contact": self.contact,
                "equivalent_feedforward": self.equivalent_feedforward,
                "mode_minus": self.minus.to_dict(), "mode_plus": self.plus.to_dict()}


class Segment(NamedTuple):
    """A piece of the run in one mode (``flow`` is ``None`` on a sliding segment).

    Immutable records of the run are named tuples: cheap to create in the event loop.
    """

    t0: float
    t1: float
    x0: float
    v0: float
    mode: Mode | SlidingMode
    flow: AffineFlow | None
    w0: float = 0.0  # x0 as a deviation from flow.origin, exact as the run carried it

    def end_state(self) -> tuple[float, float]:
        """``(x, v)`` at ``t1``."""
        if self.flow is None:
            return self.x0, 0.0
        w, v = self.flow.advance_rel(self.w0, self.v0, self.t1 - self.t0)
        return self.flow.origin + w, v


class Event(NamedTuple):
    """One event of the run. ``direction`` is the sign of the surface's guard just after it: ``+1``,
    ``-1``, or ``0`` when the state stays on the surface (a ``sliding_start``); JSON ``"+"``, ``"-"``,
    ``"0"``."""

    t: float
    kind: EventKind
    surface: Surface
    mode_before: Mode | SlidingMode
    mode_after: Mode | SlidingMode
    position: float
    velocity: float
    force: float
    direction: int
    predicted_sliding: bool | None = None
    predicted_by: str | None = None
    filippov_sliding: bool | None = None
    action: str | None = None
    t_error_bound: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The event as JSON (``direction`` as ``"+"``, ``"-"`` or ``"0"``, modes as dicts)."""
        return {
            "t": self.t, "kind": self.kind.value, "surface": self.surface.value,
            "direction": "+" if self.direction > 0 else "-" if self.direction < 0 else "0",
            "mode_before": self.mode_before.to_dict(), "mode_after": self.mode_after.to_dict(),
            "position": self.position, "velocity": self.velocity, "force": self.force,
            "predicted_sliding": self.predicted_sliding, "predicted_by": self.predicted_by,
            "filippov_sliding": self.filippov_sliding, "action": self.action,
            "t_error_bound": self.t_error_bound,
        }


class Peak(NamedTuple):
    """A local maximum of the contact force."""

    t: float
    force: float


class State(NamedTuple):
    """A state of the run with its contact force."""

    t: float
    position: float
    velocity: float
    force: float


@runtime_checkable
class TrajectoryLike(Protocol):
    """What every result of a run offers, whichever engine made it: :class:`hybrid.Trajectory`
    (:func:`hybrid.simulate`), :class:`hybrid.SampledTrajectory` (the sampled-data loop) and a row
    ``result[i]`` of a :class:`hybrid.BatchResult`.

    ``events`` in time order; ``peaks``: the local maxima of the contact force from the one peak
    finder (:func:`hybrid.kernel.segment_peaks`); ``sliding``: the onset of a sliding regime or
    ``None``; ``final``: the state at the end; :meth:`settling_time`: the one exact definition
    (:func:`hybrid.kernel.settling_time`); :meth:`sample`: dense output; :meth:`to_dict`: JSON.
    """

    scenario: Any

    @property
    def events(self) -> tuple[Event, ...]:
        """The events, in time order."""

    @property
    def peaks(self) -> tuple[Peak, ...]:
        """The local maxima of the contact force, in time order."""

    @property
    def sliding(self) -> State | None:
        """The onset of a sliding regime, or ``None``."""

    @property
    def final(self) -> State:
        """The state at the end of the run."""

    def settling_time(self, band: float = 0.05) -> float:
        """The exact settling time for the relative ``band``."""

    def sample(self, t: Any) -> dict[str, Any]:
        """Dense output at the times ``t``."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of the run."""

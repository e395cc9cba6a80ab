"""Exceptions of the hybrid layer.

Every exception subclasses a built-in so that callers can catch ``ValueError`` or
``RuntimeError`` without importing this module. Messages name the field (or surface),
what was expected and what was given, on one line.
"""

from __future__ import annotations

__all__ = ["ScenarioError", "EventLimitError", "HybridModelError", "one_line"]


def one_line(text: str) -> str:
    """``text`` with every control character escaped (a message stays on one line)."""
    if text.isprintable():  # the common case, at C speed: nothing to escape
        return text
    return "".join(ch if ch.isprintable() or ch == " " else ch.encode("unicode_escape").decode("ascii")
                   for ch in text)


class ScenarioError(ValueError):
    """A scenario (or one of its parts) is invalid.

    Parameters
    ----------
    field
        Dotted name of the offending field, e.g. ``"impedance.mass"``.
    expected
        What a valid value looks like.
    given
        What was given (already formatted, or any object: ``repr`` is used).
    hint
        Optional extra sentence (e.g. the closest valid key).
    """

    def __init__(self, field: str, expected: str, given: object, hint: str = "") -> None:
        self.field = field
        self.expected = expected
        self.given = given
        shown = given if isinstance(given, str) else repr(given)
        message = f"{field}: expected {expected}, got {shown}"
        if hint:
            message += f" ({hint})"
        super().__init__(one_line(message))


class EventLimitError(RuntimeError):
    """More events than allowed: a Zeno-like accumulation of switching instants.

    Attributes
    ----------
    surface
        The surface on which most of the last events happened.
    t
        The time of the last event.
    """

    def __init__(self, limit: int, surface: str, t: float, window: float) -> None:
        self.limit = limit
        self.surface = surface
        self.t = t
        super().__init__(
            f"more than {limit} events: events accumulate on surface '{surface}' "
            f"(the last ones within {window:.3g} s before t = {t:.9g} s), a Zeno-like "
            f"accumulation; raise max_events if the run is genuinely that long"
        )


class HybridModelError(RuntimeError):
    """The hybrid automaton cannot continue (no consistent mode and no sliding regime)."""

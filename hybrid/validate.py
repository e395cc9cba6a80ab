"""Small validators shared by the model dataclasses and the TOML loader."""

from __future__ import annotations

import difflib
import math
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import ScenarioError

_LARGEST = sys.float_info.max


@dataclass(frozen=True)
class Kind:
    """What a numeric field accepts: a finite number, optionally bounded below.

    The one predicate of the kind, :meth:`accepts`, is the same expression for a Python float
    and for a float array (``abs``, the comparisons and ``&`` are numpy ufuncs on arrays), so the
    scalar check of a dataclass and the vectorised check of :func:`hybrid.columns.validate_columns`
    evaluate the very same code.

    Parameters
    ----------
    expected
        The words of the message (``"a finite number > 0"``).
    lower
        The bound below (``-inf``: none).
    strict
        ``x > lower`` when true, ``x >= lower`` otherwise.
    """

    expected: str
    lower: float = -math.inf
    strict: bool = False

    def accepts(self, x: Any) -> Any:
        """Whether ``x`` (a float, or a float array: element by element) is finite and within the bound."""
        finite = abs(x) <= _LARGEST  # False for NaN and +-inf
        return finite & (x > self.lower) if self.strict else finite & (x >= self.lower)

    def error(self, field: str, value: object) -> ScenarioError:
        """The error for the number ``value`` (as given) that :meth:`accepts` refuses."""
        return ScenarioError(field, self.expected, value)

    def number(self, field: str, value: object) -> float:
        """Return ``value`` as a float this kind accepts, or raise :class:`ScenarioError` naming ``field``.

        Raises
        ------
        ScenarioError
            On an interval ``[lo, hi]``, a non-number (a bool is not one), an integer beyond double
            precision, or a number :meth:`accepts` refuses.
        """
        if isinstance(value, list) and len(value) == 2:
            raise ScenarioError(field, self.expected, f"the interval {value!r}"[:200],
                                "intervals are accepted by `impswitch certify` only")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(field, self.expected, f"{type(value).__name__} {value!r}"[:200])
        try:
            x = float(value)
        except OverflowError:  # an integer beyond double precision
            raise ScenarioError(field, self.expected, f"an integer of {len(str(abs(value)))} digits") from None
        if not self.accepts(x):
            raise self.error(field, value)
        return x


FINITE = Kind("a finite number")
POSITIVE = Kind("a finite number > 0", 0.0, strict=True)
NONNEGATIVE = Kind("a finite number >= 0", 0.0)


def number(field: str, value: object, *, positive: bool = False, nonnegative: bool = False) -> float:
    """Return ``value`` as a finite float, or raise :class:`ScenarioError` naming ``field``
    (:data:`POSITIVE`, :data:`NONNEGATIVE` or :data:`FINITE`, :meth:`Kind.number`)."""
    kind = POSITIVE if positive else NONNEGATIVE if nonnegative else FINITE
    return kind.number(field, value)


def choice(field: str, value: object, options: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``options`` (strings), else raise."""
    options = tuple(options)
    listed = " | ".join(f'"{o}"' for o in options)
    if not isinstance(value, str) or value not in options:
        shown = value if not isinstance(value, str) else f'"{value[:60]}"'
        raise ScenarioError(field, f"one of {listed}", shown)
    return value


def in_order(lo: Any, hi: Any) -> Any:
    """``lo <= hi``, for floats or element by element for arrays (the predicate of :func:`ordered`)."""
    return lo <= hi


def order_error(field_min: str, lo: float, field_max: str, hi: float) -> ScenarioError:
    """The error of :func:`ordered` for ``lo > hi`` (or a NaN)."""
    return ScenarioError(field_min, f"a value <= {field_max} = {hi!r}", lo)


def ordered(field_min: str, lo: float, field_max: str, hi: float) -> None:
    """Require ``lo <= hi``."""
    if not in_order(lo, hi):
        raise order_error(field_min, lo, field_max, hi)


def read_bounded(path: Path, field: str, what: str, limit: int) -> bytes:
    """The bytes of the file ``path``, at most ``limit`` of them (``/dev/zero`` is not an input).

    Parameters
    ----------
    path
        The file to read.
    field, what
        The field the message names and what the file should be (``"file"``, ``"URDF file"``).
    limit
        The largest size accepted [bytes].

    Raises
    ------
    ScenarioError
        When ``path`` is a directory, cannot be read, or holds more than ``limit`` bytes.
    """
    try:
        if path.is_dir():
            raise IsADirectoryError(21, "Is a directory")
        with path.open("rb") as stream:
            raw = stream.read(limit + 1)
    except OSError as err:
        raise ScenarioError(field, f"a readable {what}", f"'{path}' ({err.strerror})") from err
    if len(raw) > limit:
        raise ScenarioError(field, f"a {what} of at most {limit >> 20} MiB", f"more in '{path}'")
    return raw


def reject_unknown(table: str, given: Mapping[str, Any], allowed: Sequence[str]) -> None:
    """Raise on the first key of ``given`` not in ``allowed``, suggesting the closest valid name.

    Parameters
    ----------
    table
        The dotted name of the table (``"impedance"``, ``"robot.nullspace"``; ``""`` for the top level).
    given
        The table as read.
    allowed
        Its valid keys, in the order the message lists them.

    Raises
    ------
    ScenarioError
        ``table.key: expected one of ..., got an unknown key (did you mean '...'?)``.
    """
    for key in given:
        if key not in allowed:
            name = f"{table}.{key}" if table else key
            close = difflib.get_close_matches(str(key), list(allowed), n=1, cutoff=0.5)
            hint = f"did you mean '{close[0]}'?" if close else ""
            raise ScenarioError(name, "one of " + ", ".join(allowed), "an unknown key", hint)

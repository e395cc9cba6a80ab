"""Small validators shared by the model dataclasses and the TOML loader."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .errors import ScenarioError


def number(field: str, value: object, *, positive: bool = False, nonnegative: bool = False) -> float:
    """Return ``value`` as a finite float, or raise :class:`ScenarioError` naming ``field``."""
    if positive:
        expected = "a finite number > 0"
    elif nonnegative:
        expected = "a finite number >= 0"
    else:
        expected = "a finite number"
    if isinstance(value, list) and len(value) == 2:
        raise ScenarioError(field, expected, f"the interval {value!r}"[:200],
                            "intervals are accepted by `impswitch certify` only")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(field, expected, f"{type(value).__name__} {value!r}"[:200])
    try:
        x = float(value)
    except OverflowError:  # an integer beyond double precision
        raise ScenarioError(field, expected, f"an integer of {len(str(abs(value)))} digits") from None
    if not math.isfinite(x):
        raise ScenarioError(field, expected, value)
    if positive and not x > 0.0:
        raise ScenarioError(field, expected, value)
    if nonnegative and not x >= 0.0:
        raise ScenarioError(field, expected, value)
    return x


def choice(field: str, value: object, options: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``options`` (strings), else raise."""
    options = tuple(options)
    listed = " | ".join(f'"{o}"' for o in options)
    if not isinstance(value, str) or value not in options:
        shown = value if not isinstance(value, str) else f'"{value[:60]}"'
        raise ScenarioError(field, f"one of {listed}", shown)
    return value


def ordered(field_min: str, lo: float, field_max: str, hi: float) -> None:
    """Require ``lo <= hi``."""
    if not lo <= hi:
        raise ScenarioError(field_min, f"a value <= {field_max} = {hi!r}", lo)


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

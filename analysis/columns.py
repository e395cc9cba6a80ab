"""The naming convention of every CSV column that ``impswitch reproduce`` and ``impswitch sweep`` write.

A column name is ``snake_case`` ASCII with the unit as its last part:

- lower-case words (``[a-z0-9]+``) joined by ``_``: the quantity first, then what qualifies it
  (``force_m_min_5_N``: the force of the case ``m_min = 5 kg``);
- then the unit, its SI symbols spelled as usual, case kept (``N``, not ``n``, which would read as
  nano), ``_per_`` for a quotient and ``_`` for a product: ``time_s``, ``force_N``,
  ``velocity_m_per_s``, ``rate_per_s``, ``damping_N_s_per_m``, ``density_ug_per_sqrt_Hz``;
- a decimal point in a qualifier is written ``p`` (``energy_0p5``);
- a dimensionless quantity has no unit part: a normalised one ends in ``_norm`` (Figs. 2-4 and the
  Lyapunov function), a relative one is named as such (``final_force_error``), and the text
  columns of a sweep are ``status`` and ``certified_rate_note``.

Every name matches :data:`COLUMN`; :func:`check_columns` also asks each one for a unit part, a
``_norm`` ending or a place in :data:`UNITLESS`, and the writers call it, so a file never gets a name
outside the convention. ``final_force_error``, ``status`` and ``certified_rate_note`` are named as
interfaces (the metric, the README), and keep their names. The sweep's axis columns are the
``--vary`` keys with ``.`` as ``_`` and the key's unit appended (``switching.feedforward.max`` ->
``switching_feedforward_max_N``); the metric columns are the ``--metric`` names with the unit
appended (``first_peak_N``, ``certified_rate_per_s``).
"""

from __future__ import annotations

import re
from collections.abc import Iterable

__all__ = ["COLUMN", "UNIT_SUFFIX", "UNITLESS", "unit_suffix", "column", "check_columns"]

_SYMBOLS = ("s", "ms", "m", "mm", "kg", "N", "Hz", "ug", "g", "J", "W")
_UNIT = rf"(?:per_)?(?:sqrt_)?(?:{'|'.join(_SYMBOLS)})(?:_(?:per_)?(?:sqrt_)?(?:{'|'.join(_SYMBOLS)}))*"
COLUMN = re.compile(r"^[a-z][a-z0-9]*(?:_(?:[a-z0-9]+|N|Hz|J|W))*$")
"""Every CSV column name matches this (snake_case; the only capitals are those of unit symbols)."""
UNIT_SUFFIX = re.compile(rf"_{_UNIT}$")
"""The unit part that ends the name of a dimensional quantity."""
UNITLESS = frozenset({"final_force_error", "status", "certified_rate_note", "noise_seed"})
"""Names without a unit part (besides those ending in ``_norm``)."""


def unit_suffix(unit: str) -> str:
    """The unit part for ``unit`` as written in the docs: ``"m/s"`` -> ``"m_per_s"``, ``"1/s"`` ->
    ``"per_s"``, ``"N s/m"`` -> ``"N_s_per_m"``, ``"ug/sqrt(Hz)"`` -> ``"ug_per_sqrt_Hz"``; ``""`` for
    ``"1"`` or ``""`` (dimensionless)."""
    unit = unit.strip()
    if unit in ("", "1"):
        return ""
    text = unit.replace("sqrt(", "sqrt ").replace(")", "").replace("/", " per ")
    parts = text.split()
    if parts[0] == "1":
        parts = parts[1:]
    return "_".join(parts)


def column(name: str, unit: str = "") -> str:
    """``name`` (a word, a dotted key or a phrase) as a column: snake_case, the unit appended.

    ``column("switching.feedforward.max", "N")`` is ``"switching_feedforward_max_N"``;
    ``column("energy 0.5", "")`` is ``"energy_0p5"``.
    """
    base = re.sub(r"(?<=\d)\.(?=\d)", "p", name.strip())
    base = re.sub(r"[^0-9A-Za-z]+", "_", base).strip("_").lower()
    suffix = unit_suffix(unit)
    return f"{base}_{suffix}" if suffix else base


def check_columns(names: Iterable[str]) -> list[str]:
    """``names`` as a list, after checking each against the convention.

    Raises
    ------
    ValueError
        On a name that does not match :data:`COLUMN`, or that has neither a unit part nor a
        ``_norm`` ending and is not in :data:`UNITLESS`.
    """
    names = list(names)
    for name in names:
        if not COLUMN.match(name):
            raise ValueError(f"CSV column: expected snake_case with the unit as suffix ({COLUMN.pattern}), "
                             f"got {name!r}")
        if name not in UNITLESS and not name.endswith("_norm") and not UNIT_SUFFIX.search(name):
            raise ValueError(f"CSV column: expected a unit suffix (force_N, time_s, velocity_m_per_s) or "
                             f"_norm, got {name!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"CSV column: expected distinct names, got {names}")
    return names

"""The rules of :mod:`hybrid.rules` evaluated on columns: ``n`` edits of a base scenario validated at once.

:func:`validate_columns` evaluates :data:`hybrid.rules.RULES` on float columns, one numpy expression
per rule, and gives an invalid row the message of the rule it fails first -- the message
:func:`hybrid.scenario_from_dict` raises for that row's document (:func:`hybrid.simulate_grid` and
``impswitch sweep`` validate this way).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import rules
from . import validate as check
from .errors import ScenarioError
from .scenario import Scenario

__all__ = ["Columns", "validate_columns"]


@dataclass(frozen=True)
class Columns:
    """The numeric fields of ``n`` scenarios as columns, which rows are valid and why the others are not.

    Attributes
    ----------
    columns
        Every numeric field of the base scenario (dotted name -> float64 array of length ``n``): the
        given column where varied, the base value elsewhere. ``noise.seed`` too (exact below 2**53).
    valid
        Boolean mask of length ``n``: the row's document is a valid scenario.
    invalid
        The indices of the invalid rows, ascending.
    messages
        For each of ``invalid``, the message of the :class:`~hybrid.ScenarioError` that
        :func:`hybrid.scenario_from_dict` raises for that row's document.
    faults
        For each of ``invalid``, the field the message names.
    """

    columns: Mapping[str, np.ndarray]
    valid: np.ndarray
    invalid: np.ndarray
    messages: tuple[str, ...]
    faults: tuple[str, ...]

    def __len__(self) -> int:
        """The number of rows ``n``."""
        return int(self.valid.shape[0])

    def __getitem__(self, field: str) -> np.ndarray:
        """The column of ``field``."""
        return self.columns[field]

    def message(self, row: int) -> str | None:
        """The message of the invalid row ``row``; ``None`` for a valid one."""
        if self.valid[row]:
            return None
        return self.messages[int(np.searchsorted(self.invalid, row))]


def _leaf(doc: Mapping[str, Any], key: str) -> tuple[bool, Any]:
    """``(found, value)`` of the dotted ``key`` in the nested ``doc``."""
    node: Any = doc
    for name in key.split("."):
        if not isinstance(node, Mapping) or name not in node:
            return False, None
        node = node[name]
    return True, node


def _bad_key(key: object, doc: Mapping[str, Any], present: list[str]) -> ScenarioError:
    """The error for a key of ``values`` that is not a numeric field of the base scenario."""
    listed = ", ".join(present)
    if isinstance(key, str):
        found, value = _leaf(doc, key)
        if found:
            what = "a table" if isinstance(value, Mapping) else f"{type(value).__name__} {value!r}"[:200]
            return ScenarioError(key, f"a numeric field to vary (one of {listed})", f"{what} in the base scenario")
        if key in rules.FIELDS:
            return ScenarioError(key, f"a numeric field of the base scenario (one of {listed})",
                                 "a field the base scenario does not have")
    try:
        check.reject_unknown("", {key: None}, present)
    except ScenarioError as err:
        return err
    raise AssertionError(key)  # pragma: no cover  (reject_unknown raised)


def _columns_in(values: Mapping[str, Any], doc: Mapping[str, Any], present: list[str]) -> dict[str, np.ndarray]:
    """The arrays of ``values``, checked: numeric fields of the base, 1-D, integer or float, one length."""
    if not isinstance(values, Mapping):
        raise ScenarioError("values", "a mapping of dotted keys to arrays", type(values).__name__)
    if not values:
        raise ScenarioError("values", "at least one column", "none")
    out: dict[str, np.ndarray] = {}
    first: str | None = None
    for key, given in values.items():
        if key not in present:
            raise _bad_key(key, doc, present)
        try:
            array = np.asarray(given)
        except (TypeError, ValueError) as err:  # a ragged nesting
            raise ScenarioError(key, "a 1-D array of numbers", f"{type(given).__name__} ({err})"[:200]) from None
        if array.ndim != 1:
            raise ScenarioError(key, "a 1-D array of numbers", f"an array of shape {array.shape}")
        if array.dtype.kind not in "iuf":
            raise ScenarioError(key, "a 1-D array of numbers (integer or float dtype)", f"dtype {array.dtype}")
        if first is None:
            first = key
        elif array.shape[0] != out[first].shape[0]:
            raise ScenarioError(key, f"an array of the length of {first}, {out[first].shape[0]}",
                                f"length {array.shape[0]}")
        out[key] = array
    return out


def validate_columns(base: Scenario, values: Mapping[str, np.ndarray]) -> Columns:
    """Validate ``n`` edits of ``base`` at once: :data:`hybrid.rules.RULES` evaluated on columns.

    Row ``i`` stands for the document ``base.to_dict()`` with each key of ``values`` set to the
    Python scalar ``values[key][i].item()`` (a float for a float array, an int for an integer one).

    Parameters
    ----------
    base
        A valid :class:`~hybrid.Scenario`; its structure (which laws, sampling, noise) is every row's.
    values
        Dotted keys of numeric fields of ``base`` (``"impedance.mass"``, ``"switching.mass.max"``)
        mapped to 1-D integer or float arrays, all of one length ``n``.

    Returns
    -------
    Columns
        Every numeric field of the base as a float64 column, the mask of the valid rows, and for each
        invalid row the message ``str(err)`` of the error ``scenario_from_dict`` raises for its document
        (the first rule, in :data:`hybrid.rules.RULES` order, that it fails).

    Raises
    ------
    ScenarioError
        (a ``ValueError``) One line naming the key: an unknown key (with the closest numeric field),
        one that is not numeric (``environment.contact``) or that the base does not have, an array that
        is not 1-D, not of an integer or float dtype, or not of the length of the first.

    See Also
    --------
    hybrid.simulate_grid : Runs the valid rows of the same columns.
    hybrid.scenario_from_dict : The same rules, for one scenario.

    Examples
    --------
    >>> import numpy as np
    >>> from hybrid import load_scenario, validate_columns
    >>> columns = validate_columns(load_scenario("example:paper_mass"),
    ...                            {"environment.stiffness": np.array([1.0e5, -1.0])})
    >>> columns.valid.tolist()
    [True, False]
    >>> columns.messages
    ('environment.stiffness: expected a finite number >= 0, got -1.0',)
    """
    if not callable(getattr(base, "to_dict", None)) or not hasattr(base, "switching"):
        raise ScenarioError("base", "a Scenario", type(base).__name__)
    doc = base.to_dict()
    base_values: dict[str, Any] = {}
    for field in rules.FIELDS:
        found, value = _leaf(doc, field)
        if found and value is not None:
            base_values[field] = value
    present = list(base_values)
    raw = _columns_in(values, doc, present)
    n = next(iter(raw.values())).shape[0]
    columns = {field: (raw[field].astype(np.float64) if field in raw else np.full(n, float(base_values[field])))
               for field in present}
    valid = np.ones(n, dtype=bool)
    fault = np.full(n, -1, dtype=np.int64)
    with np.errstate(all="ignore"):
        for index, rule in enumerate(rules.RULES):
            if not all(f in columns for f in rule.fields) or not any(f in raw for f in rule.fields):
                continue  # absent from the base, or the base's own values (valid)
            if isinstance(rule, rules.Check):
                ok = rule.holds(columns[rule.field], raw[rule.field])
            else:
                ok = np.asarray(rule.holds(*(columns[f] for f in rule.fields)))
            fault[valid & ~ok] = index
            valid &= ok
    invalid = np.flatnonzero(~valid)
    messages: list[str] = [""] * invalid.size
    faults: list[str] = [""] * invalid.size
    at_fault = fault[invalid]
    for index in np.unique(at_fault).tolist():  # the rules that some row fails first, one gather each
        rule = rules.RULES[index]
        where = np.flatnonzero(at_fault == index)
        rows = invalid[where]
        if isinstance(rule, rules.Check):  # the value as given (an int stays an int), as the document holds it
            args = [raw[rule.field][rows].tolist()]
        else:  # the values as the dataclasses convert them
            args = [columns[f][rows].tolist() for f in rule.fields]
        for k, row_args in zip(where.tolist(), zip(*args, strict=True), strict=True):
            err = rule.error(*row_args)
            messages[k] = str(err)
            faults[k] = err.field
    return Columns(columns, valid, invalid, tuple(messages), tuple(faults))

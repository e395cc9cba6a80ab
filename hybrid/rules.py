"""The validation rules of the numeric fields of a scenario, as data, applied one value or one column at a time.

:data:`RULES` lists every rule on a number of the scenario document (:meth:`hybrid.Scenario.to_dict`),
in the order :func:`hybrid.scenario_from_dict` applies them:

* :class:`Check` -- one field and its :class:`~hybrid.validate.Kind` (``finite``, ``> 0``, ``>= 0``) or
  :class:`Integer` kind (``noise.seed``);
* :class:`Ordered` -- ``lo <= hi`` (``switching.mass.min <= switching.mass.max``, ...);
* :class:`Band` -- the force reference ``impedance.feedforward`` inside ``[ff_min, ff_max]`` under the
  feedforward law (56).

Each rule belongs to the dataclass that applies it (its ``part``): ``Impedance``, ``Environment``,
``MassSwitching``, ``FeedforwardSwitching``, ``StiffnessSwitching``, ``Sampling``,
``AccelerometerNoise``, ``Scenario``. A dataclass validates itself with :func:`apply` (its rules, in
table order); :func:`validate_columns` evaluates the same rules on float columns, one numpy expression
per rule (each rule's predicate is one expression for a float and for an array), and gives an invalid
row the message of the rule it fails first -- the message :func:`hybrid.scenario_from_dict` raises for
that row's document. The non-numeric rules (``environment.contact``, ``switching.feedforward.sliding``,
``noise.axis``, which tables may go together) stay with the dataclasses: a column edits numbers only,
so they hold for every row of a valid base.

``hybrid.simulate.check_magnitudes`` (forces and accelerations far from overflow, a resolvable contact
frequency) is a run-time rule of the simulation, not one of these.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from . import validate as check
from .errors import ScenarioError
from .validate import FINITE, NONNEGATIVE, POSITIVE, Kind

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["Integer", "Check", "Ordered", "Band", "Rule", "RULES", "SEED", "FIELDS", "PARTS", "Columns",
           "apply", "number", "validate_columns"]


@dataclass(frozen=True)
class Integer:
    """An integer field (``noise.seed``): an ``int`` (or numpy integer, not a bool) ``>= lower``.

    Parameters
    ----------
    expected
        The words of the message.
    lower
        The smallest value accepted.
    """

    expected: str = "an integer >= 0"
    lower: int = 0

    def accepts(self, value: Any) -> Any:
        """Whether ``value`` is accepted: a scalar by its type and value; an array (the values of a
        column, each placed in the document as the Python scalar ``.item()``) element by element."""
        if isinstance(value, np.ndarray):
            integral = value.dtype.kind in "iu"
        else:
            integral = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
        if not integral:
            return np.zeros(value.shape, dtype=bool) if isinstance(value, np.ndarray) else False
        return value >= self.lower

    def error(self, field: str, value: object) -> ScenarioError:
        """The error for ``value`` (as given), which :meth:`accepts` refuses."""
        return ScenarioError(field, self.expected, f"{type(value).__name__} {value!r}"[:200])

    def number(self, field: str, value: object) -> int:
        """Return ``value`` as an ``int``, or raise :class:`ScenarioError` naming ``field``."""
        if not self.accepts(value):
            raise self.error(field, value)
        return int(value)  # type: ignore[call-overload]


SEED = Integer()


@dataclass(frozen=True)
class Check:
    """A numeric field and its kind.

    Parameters
    ----------
    field
        The dotted name in the scenario document (``"switching.mass.min"``).
    kind
        What it accepts.
    part
        The dataclass that applies the rule (``"MassSwitching"``).
    attr
        Its attribute there (``"m_min"``).
    optional
        ``None`` is allowed and means absent (``noise.density``).
    """

    field: str
    kind: Kind | Integer
    part: str
    attr: str
    optional: bool = False

    @property
    def fields(self) -> tuple[str, ...]:
        """The fields the rule reads."""
        return (self.field,)

    def holds(self, column: np.ndarray, raw: np.ndarray | None = None) -> np.ndarray:
        """The rows whose value is accepted (``raw``: the column as given, for :class:`Integer`)."""
        if isinstance(self.kind, Integer):
            return np.asarray(self.kind.accepts(column if raw is None else raw))
        return np.asarray(self.kind.accepts(column))

    def error(self, value: object) -> ScenarioError:
        """The error for ``value`` (as given)."""
        return self.kind.error(self.field, value)


@dataclass(frozen=True)
class Ordered:
    """``lo <= hi`` between two fields of one part (:func:`hybrid.validate.ordered`)."""

    lo: str
    hi: str
    part: str

    @property
    def fields(self) -> tuple[str, ...]:
        """The fields the rule reads."""
        return (self.lo, self.hi)

    def holds(self, lo: Any, hi: Any) -> Any:
        """``lo <= hi`` (floats, or arrays element by element)."""
        return check.in_order(lo, hi)

    def error(self, lo: float, hi: float) -> ScenarioError:
        """The error for ``lo > hi`` (as floats)."""
        return check.order_error(self.lo, lo, self.hi, hi)


@dataclass(frozen=True)
class Band:
    """``lo <= value <= hi``: the force reference inside the band of the feedforward law (56).

    ``[impedance].feedforward`` is the force reference (section 2.4, eq. 21); under law (56) it must
    lie in the band ``[ff_min, ff_max]`` that the law switches between, the only forces the switched
    loop can settle at (a sliding regime on ``xdot = 0`` holds any force of the band).
    """

    value: str
    lo: str
    hi: str
    part: str

    @property
    def fields(self) -> tuple[str, ...]:
        """The fields the rule reads."""
        return (self.value, self.lo, self.hi)

    def holds(self, value: Any, lo: Any, hi: Any) -> Any:
        """``lo <= value <= hi`` (floats, or arrays element by element)."""
        return (lo <= value) & (value <= hi)

    def error(self, value: float, lo: float, hi: float) -> ScenarioError:
        """The error for a ``value`` outside ``[lo, hi]`` (as floats)."""
        return ScenarioError(
            self.value,
            f"the force reference inside the band of [switching.feedforward], {lo:.15g} <= feedforward "
            f"<= {hi:.15g} N (law (56) switches between min and max; the feedforward is the reference "
            "a sweep's final_force_error measures against)", value)


Rule = Check | Ordered | Band

PARTS = ("Impedance", "Environment", "MassSwitching", "FeedforwardSwitching", "StiffnessSwitching", "Sampling",
         "AccelerometerNoise", "Scenario")
"""The dataclasses, in the order :func:`hybrid.scenario_from_dict` builds them."""

RULES: tuple[Rule, ...] = (
    Check("impedance.mass", POSITIVE, "Impedance", "mass"),
    Check("impedance.damping", NONNEGATIVE, "Impedance", "damping"),
    Check("impedance.stiffness", NONNEGATIVE, "Impedance", "stiffness"),
    Check("impedance.feedforward", FINITE, "Impedance", "feedforward"),
    Check("environment.stiffness", NONNEGATIVE, "Environment", "stiffness"),
    Check("environment.damping", NONNEGATIVE, "Environment", "damping"),
    Check("environment.surface", FINITE, "Environment", "surface"),
    Check("switching.mass.min", POSITIVE, "MassSwitching", "m_min"),
    Check("switching.mass.max", POSITIVE, "MassSwitching", "m_max"),
    Ordered("switching.mass.min", "switching.mass.max", "MassSwitching"),
    Check("switching.feedforward.min", FINITE, "FeedforwardSwitching", "ff_min"),
    Check("switching.feedforward.max", FINITE, "FeedforwardSwitching", "ff_max"),
    Ordered("switching.feedforward.min", "switching.feedforward.max", "FeedforwardSwitching"),
    Check("switching.stiffness.min", NONNEGATIVE, "StiffnessSwitching", "k_min"),
    Check("switching.stiffness.max", NONNEGATIVE, "StiffnessSwitching", "k_max"),
    Ordered("switching.stiffness.min", "switching.stiffness.max", "StiffnessSwitching"),
    Check("simulation.sample_rate", POSITIVE, "Sampling", "rate"),
    Check("simulation.robot_mass", POSITIVE, "Sampling", "robot_mass"),
    Check("noise.bandwidth", POSITIVE, "AccelerometerNoise", "bandwidth"),
    Check("noise.seed", SEED, "AccelerometerNoise", "seed"),
    Check("noise.density", POSITIVE, "AccelerometerNoise", "density", optional=True),
    Band("impedance.feedforward", "switching.feedforward.min", "switching.feedforward.max", "Scenario"),
    Check("simulation.duration", POSITIVE, "Scenario", "duration"),
    Check("simulation.initial_position", FINITE, "Scenario", "initial_position"),
    Check("simulation.initial_velocity", FINITE, "Scenario", "initial_velocity"),
)
"""Every rule on a number of the scenario, in the order :func:`hybrid.scenario_from_dict` applies them
(the parts in the order of :data:`PARTS`, each part's rules in the order its dataclass checks them)."""

FIELDS: dict[str, Check] = {rule.field: rule for rule in RULES if isinstance(rule, Check)}
"""The numeric fields of the scenario document, each with its check."""

_BY_PART: dict[str, tuple[Rule, ...]] = {part: tuple(r for r in RULES if r.part == part) for part in PARTS}
assert [r.part for r in RULES] == sorted((r.part for r in RULES), key=PARTS.index)  # the table is in part order


def number(field: str, value: object) -> Any:
    """Check ``value`` for the numeric field ``field`` (a key of :data:`FIELDS`); return it converted."""
    rule = FIELDS[field]
    return rule.kind.number(field, value)


def apply(obj: Any, part: str, known: dict[str, Any] | None = None) -> None:
    """Apply the rules of ``part`` to the dataclass ``obj``, in table order; store the converted values.

    Parameters
    ----------
    obj
        A frozen dataclass of the model (its fields are set with ``object.__setattr__``).
    part
        Its name in :data:`PARTS`.
    known
        Values of fields of other parts that a rule of this one reads (the :class:`Band` of
        ``Scenario``); a rule whose fields are not all known is skipped (no feedforward law, no band).
        The converted values of this part are added to it.

    Raises
    ------
    ScenarioError
        The error of the first rule that fails.
    """
    values: dict[str, Any] = {} if known is None else known
    for attr, field, number_or_holds, optional, error in _PLANS[part]:
        if attr:  # a Check: convert, store
            raw = getattr(obj, attr)
            if raw is None and optional:
                continue
            values[field] = value = number_or_holds(field, raw)
            object.__setattr__(obj, attr, value)
            continue
        try:  # a relation between fields
            args = tuple(map(values.__getitem__, field))
        except KeyError:  # a field this object does not have (no feedforward law: no band)
            continue
        if not number_or_holds(*args):
            raise error(*args)


def _plan(rule: Rule) -> tuple[Any, ...]:
    """What :func:`apply` needs of ``rule``, looked up once: ``(attr, field, kind.number, optional, None)``
    for a :class:`Check`, ``("", fields, holds, False, error)`` for a relation."""
    if isinstance(rule, Check):
        return rule.attr, rule.field, rule.kind.number, rule.optional, None
    return "", rule.fields, rule.holds, False, rule.error


_PLANS = {part: tuple(_plan(rule) for rule in rules) for part, rules in _BY_PART.items()}


# -- columns ------------------------------------------------------------------------------------------------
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
        if key in FIELDS:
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
    """Validate ``n`` edits of ``base`` at once: :data:`RULES` evaluated on columns.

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
        (the first rule, in :data:`RULES` order, that it fails).

    Raises
    ------
    ScenarioError
        (a ``ValueError``) One line naming the key: an unknown key (with the closest numeric field),
        one that is not numeric (``environment.contact``) or that the base does not have, an array that
        is not 1-D, not of an integer or float dtype, or not of the length of the first.
    """
    if not callable(getattr(base, "to_dict", None)) or not hasattr(base, "switching"):
        raise ScenarioError("base", "a Scenario", type(base).__name__)
    doc = base.to_dict()
    base_values: dict[str, Any] = {}
    for field in FIELDS:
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
        for index, rule in enumerate(RULES):
            if not all(f in columns for f in rule.fields) or not any(f in raw for f in rule.fields):
                continue  # absent from the base, or the base's own values (valid)
            if isinstance(rule, Check):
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
        rule = RULES[index]
        where = np.flatnonzero(at_fault == index)
        rows = invalid[where]
        if isinstance(rule, Check):  # the value as given (an int stays an int), as the document holds it
            args = [raw[rule.field][rows].tolist()]
        else:  # the values as the dataclasses convert them
            args = [columns[f][rows].tolist() for f in rule.fields]
        for k, row_args in zip(where.tolist(), zip(*args, strict=True), strict=True):
            err = rule.error(*row_args)
            messages[k] = str(err)
            faults[k] = err.field
    return Columns(columns, valid, invalid, tuple(messages), tuple(faults))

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
table order); :func:`hybrid.columns.validate_columns` evaluates the same rules on float columns, one numpy expression
per rule (each rule's predicate is one expression for a float and for an array), and gives an invalid
row the message of the rule it fails first -- the message :func:`hybrid.scenario_from_dict` raises for
that row's document. The non-numeric rules (``environment.contact``, ``switching.feedforward.sliding``,
``noise.axis``, which tables may go together) stay with the dataclasses: a column edits numbers only,
so they hold for every row of a valid base.

``hybrid.simulate.check_magnitudes`` (forces and accelerations far from overflow, a resolvable contact
frequency) is a run-time rule of the simulation, not one of these.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import validate as check
from .errors import ScenarioError
from .validate import FINITE, NONNEGATIVE, POSITIVE, Kind

__all__ = ["Integer", "Check", "Ordered", "Band", "Rule", "RULES", "SEED", "FIELDS", "PARTS", "apply", "number"]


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

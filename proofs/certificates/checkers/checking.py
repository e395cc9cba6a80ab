"""The common toolkit of the exact checkers: rationals, the collector of conditions, the result.

Every certificate kind has its own checker module (:mod:`proofs.certificates.checkers.exact` for the ideal loop's
piecewise-quadratic and band certificates, :mod:`proofs.certificates.checkers.exact_sampled` for the sampled-data loop,
:mod:`proofs.certificates.checkers.exact_energy` for the energy certificates of both laws and of contact loss);
:func:`proofs.certificates.checkers.verify.verify_certificate` dispatches on the document's ``kind``. What they share is
here: strict parsing of a document (:func:`parse_document`), its :data:`FORMAT`
(:func:`check_format`), the bounds every value of a document keeps (:func:`check_bounds`: integers
of at most :data:`MAX_BITS` bits, no infinities, texts of at most :data:`MAX_TEXT` characters),
rationals from the document's ``"p/q"`` strings (:func:`frac`), exact square-root bounds, the
:class:`Collector` of conditions and failures, the comparison of the fields every document states
(:func:`check_common_fields`) and the :class:`ExactCheck` result. Standard library and
:mod:`hybrid.scenario` (numpy) only, so that ``impswitch verify`` needs no solver.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from hybrid.errors import ScenarioError
from hybrid.scenario import EnvironmentBox, Scenario, scenario_box_from_dict

__all__ = ["CertificateFormatError", "Rejected", "frac", "sqrt_bounds", "float_toward_zero", "check_stated_rate",
           "rate_lower_bound",
           "ExactCheck", "Collector", "check_keys", "index_in", "document_model", "json_equal", "close",
           "check_common_fields", "parse_document", "MAX_DIGITS", "MAX_BITS", "MAX_TEXT", "FORMAT", "check_bounds",
           "check_format", "field_error", "safe_float", "integer", "differences", "MAX_VALUES", "min_eigenvalue"]

FORMAT = "impswitch-certificate/1"
"""The format of a certificate document, stated in its ``format`` field; :func:`check_format`
refuses any other value, and a document without one (written before the format was versioned)."""
MAX_BITS = 1100
"""The largest integer of a document, in bits: a JSON integer, or the numerator or the denominator
of a rational ``"p/q"`` as written. The exact value of every double fits (at most 1,075 bits); an
honest 128-sector certificate needs about 220, and its P and multipliers scaled by 1e160 about 750."""
MAX_DIGITS = 4000  # characters of a rational 'p/q' string, checked before its integers are read
MAX_TEXT = 16384
"""The longest text of a document, in characters (the longest honest one is a few hundred)."""
_RATIONAL = re.compile(r"[+-]?[0-9]+(/[0-9]+)?")


class CertificateFormatError(ValueError):
    """The input is not a certificate document at all (``impswitch verify`` exits 2).

    ``value`` is the value that could not be read (set by :func:`frac`, which knows no field), so that
    :func:`field_error` can name its field in the document."""

    value: Any = None


def _unreadable(message: str, value: Any) -> CertificateFormatError:
    err = CertificateFormatError(message)
    err.value = value
    return err


def field_error(doc: Any, err: CertificateFormatError) -> CertificateFormatError:
    """``err`` with the path of the field holding its unreadable value (``lyapunov.alpha: expected ...``).

    The value raised by :func:`frac` is looked up in ``doc`` (the very object, else the first equal text
    or number of the same type, in the order of :func:`check_bounds`); ``err`` itself when it carries no
    value or the value is not found (its message already names the field)."""
    if err.value is None:
        return err
    stack: list[tuple[Any, Any]] = [(None, doc)]
    equal = None
    while stack:
        where, node = stack.pop()
        items = node.items() if isinstance(node, Mapping) else enumerate(node) if isinstance(node, (list, tuple)) \
            else []
        for key, value in items:
            if value is err.value:
                return CertificateFormatError(f"{_path((where, key))}: {err}")
            if equal is None and type(value) is type(err.value) and value == err.value:
                equal = (where, key)
            if isinstance(value, (Mapping, list, tuple)):
                stack.append(((where, key), value))
    return CertificateFormatError(f"{_path(equal)}: {err}") if equal is not None else err


class Rejected(Exception):
    """A failure found while rebuilding: the document is not a valid certificate."""




def frac(value: Any) -> Fraction:
    """A :class:`Fraction` from ``"p/q"``, an int, or a float (its exact binary value).

    Raises
    ------
    CertificateFormatError
        For a number that cannot be read: a string that is not ``p/q`` in digits (an exponent such
        as ``"1e0/1"``, a decimal point), ``q = 0``, an integer of more than :data:`MAX_BITS` bits,
        an infinity (bad input: ``impswitch verify`` exits 2).
    TypeError
        For a value that is not a number at all (a boolean, null, a list): a failure of the document.
    """
    if isinstance(value, Fraction):
        return value
    if isinstance(value, bool):
        raise TypeError("a boolean is not a number")
    if isinstance(value, float) and not math.isfinite(value):
        raise _unreadable(f"expected a finite number, got {value}", value)
    if isinstance(value, int):
        if value.bit_length() > MAX_BITS:
            raise _unreadable(f"expected an integer of at most {MAX_BITS} bits, got one of "
                              f"{value.bit_length()} bits", value)
        return Fraction(value)
    if isinstance(value, float):
        return Fraction(value)
    if isinstance(value, str):
        shown = value[:40] + ("..." if len(value) > 40 else "")
        if len(value) > MAX_DIGITS or not _RATIONAL.fullmatch(value):
            raise _unreadable(f"expected a rational number 'p/q' (digits only, no exponent, at most "
                              f"{MAX_DIGITS} characters), got '{shown}'", value)
        parts = [int(x) for x in value.lstrip("+-").split("/")]
        if max(x.bit_length() for x in parts) > MAX_BITS:
            raise _unreadable(f"expected a rational number 'p/q' with p and q of at most {MAX_BITS} bits, "
                              f"got '{shown}' ({max(x.bit_length() for x in parts)} bits)", value)
        if len(parts) == 2 and parts[1] == 0:
            raise _unreadable(f"expected a rational number 'p/q' with q != 0, got '{shown}'", value)
        return Fraction(value)
    raise TypeError(f"expected a rational number, got {type(value).__name__}")


def safe_float(x: Fraction | int | float) -> float:
    """``float(x)``, or ``+-inf`` beyond double precision (a margin or a message is information:
    it never fails a document)."""
    try:
        return float(x)
    except OverflowError:
        return math.inf if x > 0 else -math.inf


def min_eigenvalue(a: Fraction, b: Fraction, d: Fraction) -> float:
    """The smallest eigenvalue of the symmetric matrix ``[[a, b], [b, d]]``, as a float (information:
    a margin). Without overflow and without cancellation: the eigenvalue of larger magnitude on the
    matrix scaled exactly by a power of two ``2^-k`` (entries of magnitude at most 2), the smaller
    one as ``det / lambda_max`` when the trace is positive; beyond double precision ``+-inf``."""
    a, b, d = Fraction(a), Fraction(b), Fraction(d)
    big = max(abs(a), abs(b), abs(d))
    if big == 0:
        return 0.0
    k = big.numerator.bit_length() - big.denominator.bit_length()
    scale = Fraction(1, 2**k) if k >= 0 else Fraction(2**-k)
    fa, fb, fd = float(a * scale), float(b * scale), float(d * scale)
    half, radius = 0.5 * fa + 0.5 * fd, math.hypot(0.5 * fa - 0.5 * fd, fb)
    if half <= 0:
        return safe_float(Fraction(half - radius) / scale)
    return safe_float((a * d - b * b) / (Fraction(half + radius) / scale))


def check_bounds(doc: Any) -> None:
    """Refuse a document with a value that no certificate has, whatever its field (informational ones
    included): more than :data:`MAX_VALUES` values, an integer of more than :data:`MAX_BITS` bits, a
    float beyond double precision (``1e400`` reads as infinity), a text of more than
    :data:`MAX_TEXT` characters, a value that is not JSON. Iterative (any nesting
    :func:`parse_document` accepts) and linear; a field's path is spelled only for its message.

    Raises
    ------
    CertificateFormatError
        Naming the field, what was expected and what was given.
    """
    stack: list[tuple[Any, Any]] = [(None, doc)]  # (path: None, (parent path, key) or a str, value)
    count = 0
    while stack:
        where, node = stack.pop()
        items = node.items() if isinstance(node, Mapping) else enumerate(node) if isinstance(node, (list, tuple)) \
            else [(None, node)]
        for key, value in items:
            count += 1
            if count > MAX_VALUES:
                raise CertificateFormatError(f"document: expected at most {MAX_VALUES} JSON values (an honest "
                                             "certificate has a few thousand), got more")
            if isinstance(key, str) and len(key) > MAX_TEXT:
                raise CertificateFormatError(f"{_path(where)}: expected field names of at most {MAX_TEXT} characters")
            problem = _out_of_bounds(value)
            if problem:
                raise CertificateFormatError(f"{_path((where, key) if key is not None else where)}: {problem}")
            if isinstance(value, (Mapping, list, tuple)):
                stack.append(((where, key), value))


MAX_VALUES = 250_000
"""The most JSON values (objects, lists, numbers, texts, ...) of a document: an honest 128-sector
certificate has a few thousand, the sampled kind with every possible transition about 40,000."""


def _out_of_bounds(value: Any) -> str | None:
    """What is wrong with one value of a document (its children aside), or ``None``."""
    if isinstance(value, str):
        return None if len(value) <= MAX_TEXT else f"expected a text of at most {MAX_TEXT} characters, got {len(value)}"
    if isinstance(value, bool) or value is None or isinstance(value, (Mapping, list, tuple)):
        return None
    if isinstance(value, int):
        bits = value.bit_length()
        return None if bits <= MAX_BITS else f"expected an integer of at most {MAX_BITS} bits, got one of {bits} bits"
    if isinstance(value, float):
        return None if math.isfinite(value) else (f"expected a finite number, got {value} (a number beyond double "
                                                  "precision, such as 1e400, reads as infinity)")
    return f"expected a JSON value, got {type(value).__name__}"


def _path(where: Any) -> str:
    """``a.b[3].c`` from the nested ``(parent, key)`` pairs of :func:`check_bounds`."""
    keys = []
    while where is not None:
        where, key = where
        keys.append(key)
    out = ""
    for key in reversed(keys):
        out += f"[{key}]" if isinstance(key, int) else (f".{key}" if out else str(key))
    return out or "document"


def check_format(doc: Mapping[str, Any]) -> None:
    """The document's ``format`` must be :data:`FORMAT`; a document without one was written before the
    format was versioned and is refused too (issue it again with ``impswitch certify``).

    Raises
    ------
    CertificateFormatError
        For a missing or unknown format.
    """
    if "format" not in doc:
        raise CertificateFormatError(f"format: expected '{FORMAT}', got no format field (a document written before "
                                     "the format was versioned: issue it again with impswitch certify)")
    if doc["format"] != FORMAT:
        shown = repr(doc["format"])[:60]
        raise CertificateFormatError(f"format: expected '{FORMAT}', got {shown} (a format this version of impswitch "
                                     "cannot read)")




def sqrt_bounds(q: Fraction, digits: int = 20) -> tuple[Fraction, Fraction]:
    """Rationals ``lo <= sqrt(q) <= hi`` with ``(hi - lo) <= 10**-digits sqrt(q)`` (integer square
    root of ``p q 4^k / q^2``, with ``k`` chosen for the relative precision; any magnitude)."""
    if q < 0:
        raise ValueError(f"expected q >= 0, got {q}")
    if q == 0:
        return Fraction(0), Fraction(0)
    n = q.numerator * q.denominator  # sqrt(q) = sqrt(n) / q.denominator
    k = max(0, (2 * digits * 3322 // 1000 + 8 - n.bit_length()) // 2 + 1)
    r = math.isqrt(n << (2 * k))
    return Fraction(r, q.denominator << k), Fraction(r + 1, q.denominator << k)


def float_toward_zero(x: Fraction) -> float:
    """The float nearest to ``x`` that does not exceed it in magnitude (0 stays 0.0, never -0.0)."""
    f = float(x)
    if abs(Fraction(f)) > abs(x):
        f = math.nextafter(f, 0.0)
    return f + 0.0


def check_stated_rate(key: str, stated: Any, bound: Fraction | None, out: Collector) -> None:
    """A stated rate [1/s] is the float rounded toward zero of the rational lower bound ``bound`` that the
    checker rebuilt (:func:`float_toward_zero`), or null where it rebuilt none (no rate is claimed): the
    common ``rate`` of every kind, and the kinds' own float rates (a cell's ``rate``, ``rate_without_noise``)."""
    expected = None if bound is None else float_toward_zero(bound)
    if expected is None:
        ok = stated is None
    else:
        ok = not isinstance(stated, bool) and isinstance(stated, int | float) and stated == expected
    if not ok:
        what = ("null (no rate is claimed)" if expected is None else
                f"{expected!r} (the rebuilt rational lower bound rounded toward zero)")
        out.fail(f"{key}: expected {what}, got {stated!r}")


def float_up(x: Fraction) -> float:
    """The smallest float not below ``x`` (an upper bound stated as a float stays an upper bound)."""
    f = float(x)
    return math.nextafter(f, math.inf) if Fraction(f) < x else f


def rate_lower_bound(alpha_normalized: Fraction, stiffness: Fraction | float, m_min: float | Fraction) -> Fraction:
    """``alpha sqrt(K / m_min)`` [1/s] rounded toward zero: the physical rate that a normalised
    rate ``alpha`` certifies for a contact stiffness ``K = K_d + K_e`` (never a float product)."""
    lo, _ = sqrt_bounds(Fraction(stiffness) / Fraction(m_min))
    return alpha_normalized * lo




# -- the result --------------------------------------------------------------------------------
@dataclass(frozen=True)
class ExactCheck:
    """The outcome of :func:`verify_certificate` / :func:`check_lyapunov`.

    Attributes
    ----------
    ok
        Every rebuilt item agrees with the document and every condition holds exactly.
    checked
        The number of exact conditions evaluated.
    failures
        One sentence per failure, naming the item.
    margins
        The smallest eigenvalue (float, for information) of each kind of condition.
    conditions
        Every condition: ``{"condition", "ok", "margin"}``.
    rate
        The certified physical rate [1/s] (a rational rounded toward zero) of the document's
        own environment box, or ``None``.
    scenario_rate
        The same for the ``scenario`` given to :func:`verify_certificate`, or ``None``.
    covers
        What the certificate is about (:meth:`proofs.certificates.checkers.scope.Scope.to_dict`), once rebuilt.
    valid
        The document itself is a valid certificate (every failure, if any, is that the ``scenario``
        given to :func:`verify_certificate` is not covered: one failure per differing field).
    """

    ok: bool
    checked: int
    failures: tuple[str, ...] = field(default=())
    margins: Mapping[str, float] = field(default_factory=dict)
    conditions: tuple[dict[str, Any], ...] = field(default=(), compare=False)
    rate: Fraction | None = None
    scenario_rate: Fraction | None = None
    covers: Mapping[str, Any] = field(default_factory=dict, compare=False)
    valid: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON: ``verified``, ``certificate_valid``, ``failures``, ``margins``, ``conditions``, ``rate``
        (float toward zero)."""
        def rate(x: Fraction | None) -> Any:
            return None if x is None else {"lower_bound": f"{x.numerator}/{x.denominator}",
                                           "float": float_toward_zero(x)}
        def margin(x: float) -> float | str:  # beyond double precision: recorded as "inf" / "-inf" (JSON)
            return x if math.isfinite(x) else str(x)
        return {"verified": self.ok, "certificate_valid": self.valid, "checked": self.checked,
                "failures": list(self.failures), "margins": {k: margin(v) for k, v in self.margins.items()},
                "rate": rate(self.rate), "scenario_rate": rate(self.scenario_rate),
                "covers": dict(self.covers), "conditions": list(self.conditions)}


class Collector:
    """The conditions an exact checker evaluates and the failures it finds.

    ``failures`` holds one sentence per failure, ``conditions`` every condition as
    ``{"condition", "ok", "margin"}`` and ``margins`` the smallest margin of each kind.
    """

    def __init__(self) -> None:
        self.failures: list[str] = []
        self.conditions: list[dict[str, Any]] = []
        self.margins: dict[str, float] = {}

    def fail(self, text: str) -> None:
        """Record a failure: ``text`` is one sentence naming the item."""
        self.failures.append(text)

    def condition(self, name: str, kind: str, ok: bool, margin: float, failure: str) -> None:
        """Record one exact condition, and its failure when it does not hold.

        Parameters
        ----------
        name
            The condition, as listed in ``conditions``.
        kind
            Its kind: the key of ``margins``, which keeps the smallest margin of each kind.
        ok
            Whether the condition holds exactly.
        margin
            Its margin (a float, for information).
        failure
            The sentence recorded in ``failures`` when ``ok`` is false.
        """
        self.conditions.append({"condition": name, "ok": ok, "margin": margin})
        self.margins[kind] = min(self.margins.get(kind, math.inf), margin)
        if not ok:
            self.failures.append(failure)


def _shown(value: Any, unit: str) -> str:
    """``value`` with its unit for a message: ``none`` for ``None``, a float in its shortest spelling
    that reads back to it (``:g`` when that is exact, else ``repr``)."""
    if value is None:
        return "none"
    if isinstance(value, float):
        text = f"{value:g}" if float(f"{value:g}") == value else repr(value)
    else:
        text = str(value)
    return f"{text} {unit}".rstrip()


def differences(fields: list[tuple[str, Any, Any, str]], out: Collector) -> bool:
    """Record ``SCENARIO: NAME: the certificate's A, SCENARIO's B`` for every ``(NAME, A, B, UNIT)``
    whose values differ (every one, not only the first); whether none does.

    The values are compared exactly (``A != B``, floats by value, never by their printed text); the
    message shows each with enough digits to tell them apart."""
    differ = [(name, a, b, unit) for name, a, b, unit in fields if a != b]
    for name, a, b, unit in differ:
        out.fail(f"SCENARIO: {name}: the certificate's {_shown(a, unit)}, SCENARIO's {_shown(b, unit)}")
    return not differ


def check_keys(what: str, given: Any, expected: set[str], out: Collector) -> bool:
    """Check that ``given`` is an object with exactly the keys ``expected``.

    Parameters
    ----------
    what
        The item's name, for the failure messages.
    given
        The parsed JSON value.
    expected
        The keys it must have.
    out
        Where a non-object, a missing key or an unexpected key is recorded as a failure.

    Returns
    -------
    bool
        ``given`` is an object and no key is missing (so its fields can be read); unexpected keys
        are failures but do not stop the check.
    """
    if not isinstance(given, Mapping):
        out.fail(f"{what}: expected an object, got {type(given).__name__}")
        return False
    missing, extra = sorted(expected - set(given)), sorted(set(given) - expected)
    if missing:
        out.fail(f"{what}: missing {', '.join(missing)}")
    if extra:
        out.fail(f"{what}: unexpected {', '.join(map(str, extra))}")
    return not missing


def integer(value: Any) -> int | None:
    """The integer a count or an index of a document states, or ``None`` if it states none.

    One rule for every kind: a JSON number is read by its value, whatever its spelling (``40``,
    ``40.0`` and ``4e1`` are the count 40); a boolean, a string or a non-integral number is not an
    integer.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        return None
    return int(value)


def index_in(value: Any, n: int) -> int:
    """Return ``value`` when it is an integer index ``0 <= value < n`` (by :func:`integer`'s rule).

    Raises
    ------
    TypeError
        When ``value`` is not such an index.
    """
    k = integer(value)
    if k is None or not 0 <= k < n:
        raise TypeError(f"expected a sector index 0..{n - 1}, got {value!r}")
    return k




# -- the whole document ------------------------------------------------------------------------
def document_model(doc: Mapping[str, Any]) -> tuple[Scenario, EnvironmentBox]:
    """The scenario and box the document says it is about, validated as a scenario file is.

    Raises
    ------
    Rejected
        When the document has no scenario or box, or its scenario's environment is not the box's nominal point.
    CertificateFormatError
        When a field is invalid as it would be in a scenario file (bad input, exit 2), named by its path
        in the document (``scenario.noise.seed``, ``environment_box.stiffness``).
    """
    data = doc.get("scenario")
    box_doc = doc.get("environment_box")
    if not isinstance(data, Mapping) or not isinstance(box_doc, Mapping):
        raise Rejected("expected the 'scenario' and 'environment_box' the certificate is about")
    if set(box_doc) != {"stiffness", "damping"}:
        raise Rejected(f"environment_box: expected the fields damping, stiffness, got {', '.join(map(str, box_doc))}")
    data = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in data.items()}
    env = dict(data.get("environment", {}))
    stated = (env.get("stiffness"), env.get("damping"))
    env["stiffness"], env["damping"] = box_doc.get("stiffness"), box_doc.get("damping")
    data["environment"] = env
    try:
        scenario, box = scenario_box_from_dict(data)
    except ScenarioError as err:  # bad input, as in a scenario file (exit 2), naming the field of the document
        text = str(err)
        for key in ("stiffness", "damping"):  # the environment's values are environment_box's (placed above)
            text = text.replace(f"environment.{key}:", f"environment_box.{key}:", 1) if text.startswith(
                f"environment.{key}:") else text
        where = "" if text.startswith("environment_box.") else "scenario." if text[:1].isalpha() else "scenario: "
        raise CertificateFormatError(where + text) from None
    if stated != box.nominal():
        raise Rejected("scenario.environment: its stiffness and damping are not the nominal point of environment_box")
    return scenario, box




def _typed(node: Any) -> Any:
    """``node`` with each scalar tagged by its JSON type: ``false`` is not ``0``, ``1`` is not ``true``;
    a number is tagged with its exact value, whether written as an integer, a float or a rational
    string ``"p/q"`` (``"2/4"`` is ``"1/2"``, ``100000`` is ``"100000/1"``: one rule, by value)."""
    if isinstance(node, dict):
        return {k: _typed(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_typed(v) for v in node]
    if isinstance(node, str) and len(node) <= MAX_DIGITS and _RATIONAL.fullmatch(node):
        try:
            return ("number", frac(node))
        except CertificateFormatError:
            return ("str", node)
    if isinstance(node, (int, float)) and not isinstance(node, bool) and math.isfinite(node):
        return ("number", Fraction(node))
    return (type(node).__name__ if not isinstance(node, (int, float)) or isinstance(node, bool) else "number", node)


def _same_shape(a: Any, b: Any) -> bool:
    """Whether ``a`` and ``b`` have the same containers (lists of the same lengths, objects of the same
    sizes and keys), before any leaf is compared: a document's field stuffed with thousands of values
    is told apart from the rebuilt one without parsing any of them."""
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        if isinstance(x, (list, tuple)) or isinstance(y, (list, tuple)):
            if not (isinstance(x, (list, tuple)) and isinstance(y, (list, tuple)) and len(x) == len(y)):
                return False
            stack.extend(zip(x, y, strict=True))
        elif isinstance(x, Mapping) or isinstance(y, Mapping):
            if not (isinstance(x, Mapping) and isinstance(y, Mapping) and len(x) == len(y)):
                return False
            stack.extend((v, y[k]) for k, v in x.items() if k in y)  # other keys: compared below
    return True


def json_equal(a: Any, b: Any) -> bool:
    """Equal as JSON values, type included (``false != 0``, ``1 != true``), numbers by value (``1 == 1.0``;
    rationals ``"p/q"`` too: ``"2/4" == "1/2"``). The shapes are compared first (:func:`_same_shape`)."""
    if not _same_shape(a, b):
        return False
    return _typed(json.loads(json.dumps(a))) == _typed(json.loads(json.dumps(b)))


def close(a: Any, b: float | None, rel: float = 1e-12) -> bool:
    """Whether the stated value ``a`` equals the computed ``b`` to the relative precision ``rel``.

    Two ``None`` are equal; otherwise ``a`` must be a finite JSON number (not a boolean) with
    ``|a - b| <= rel max(|b|, 1e-300)``.
    """
    if b is None or a is None:
        return a is None and b is None
    return (isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a)
            and abs(a - b) <= rel * max(abs(b), 1e-300))


def check_common_fields(doc: Mapping[str, Any], keys: set[str], scope: Any, out: Collector) -> None:
    """What every document states about itself must be what the model gives."""
    keys = keys | {"format", "rate", "force_bound", "force_bound_proof"}  # checked by check_format before any
    # checker runs; `rate` and the force bound by verify_certificate
    extra, missing = sorted(set(doc) - keys), sorted(keys - set(doc) - {"generator", "rate"})
    if extra:
        out.fail(f"document: unexpected field(s) {', '.join(map(str, extra))}")
    if missing:
        out.fail(f"document: missing field(s) {', '.join(missing)}")
    if doc.get("status") != "certified":
        out.fail(f"status: the document says {doc.get('status')!r}, a verified certificate is 'certified'")
    if not json_equal(doc.get("covers"), scope.to_dict()):
        out.fail("covers: not what the certificate covers (rebuilt from its scenario and box)")
    if doc.get("covers_contact_loss") is not scope.covers_contact_loss:
        out.fail(f"covers_contact_loss: expected {str(scope.covers_contact_loss).lower()} (rebuilt from the scenario), "
                 f"got {doc.get('covers_contact_loss')!r}")
    if doc.get("scope") != scope.reason:
        out.fail(f"scope: expected {scope.reason!r}, got {doc.get('scope')!r}")






def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    seen: dict[str, Any] = {}
    for key, value in pairs:
        if key in seen:
            raise CertificateFormatError(f"expected each key once in a JSON object, got '{key[:40]}' twice "
                                         "(readers disagree on which one counts)")
        seen[key] = value
    return seen


def parse_document(text: str) -> Any:
    """Parse a certificate's JSON text strictly: no repeated keys, no NaN or Infinity, integers of
    at most 4300 digits, no nesting too deep for the parser, at most :data:`MAX_VALUES` values
    (counted by their commas before parsing, so that a file of millions of tiny values is refused
    at once; :func:`check_bounds` then bounds every value).

    Raises
    ------
    CertificateFormatError
        With one sentence saying what is wrong.
    """
    def constant(name: str) -> Any:
        raise CertificateFormatError(f"expected finite numbers, got {name}")

    if text.count(",") > MAX_VALUES:  # every value after the first of a list or object follows a comma
        raise CertificateFormatError(f"expected at most {MAX_VALUES} JSON values (an honest certificate has a few "
                                     "thousand), got more")

    try:
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=constant)
    except json.JSONDecodeError as err:
        raise CertificateFormatError(f"expected a JSON certificate document, got invalid JSON (line {err.lineno}: "
                                     f"{err.msg})") from err
    except RecursionError as err:
        raise CertificateFormatError("expected a JSON certificate document, got nesting too deep") from err
    except ValueError as err:  # e.g. an integer beyond the conversion limit
        raise CertificateFormatError(f"expected a JSON certificate document, got {err}") from err

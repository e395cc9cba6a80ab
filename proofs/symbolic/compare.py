"""Comparing a printed sympy object with a derived one: exact checks and counterexamples.

The kind of comparison follows from the printed object (see :mod:`proofs.symbolic.paper`):

========================  ===================================================================
printed                   verified iff
========================  ===================================================================
expression                ``simplify((printed - derived).subs(given)) == 0``
``Eq``                    the residual ``lhs - rhs`` vanishes on the model (``given``)
``Tuple``                 every part is verified (parts compared one by one)
``FiniteSet``             a one-to-one match of the elements
inequality                same direction and ``(lhs - rhs)`` of both in a positive ratio
``Piecewise`` (cases)     every printed case equals the derived value in that case
``Piecewise`` (law)       same values, switching functions in a provably positive ratio
number                    equal to the printed number of decimals
========================  ===================================================================

A ``differs`` verdict always carries a counterexample: a point of exact rationals, drawn
with a seeded generator, where the printed and the derived objects evaluate differently.
A question that the algebra cannot decide is answered ``not_checkable``, never guessed.
"""

from __future__ import annotations

import random
from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum

import sympy as sp
from sympy.core.relational import Relational

__all__ = ["Verdict", "Counterexample", "Outcome", "compare", "is_zero", "sample_point", "evaluate"]

_TRIES = 60
_DIGITS = 30


class Verdict(StrEnum):
    """Verdict on one printed equation."""

    VERIFIED = "verified"
    DIFFERS = "differs"
    NOT_CHECKABLE = "not_checkable"


@dataclass(frozen=True)
class Counterexample:
    """A point where printed and derived differ.

    Attributes
    ----------
    point
        ``(symbol name, exact value)`` pairs, sorted by name.
    printed, derived
        The two values there (for a relation: the residual ``lhs - rhs`` on the model).
    part
        1-based index of the part of a printed ``Tuple``, or ``None``.
    """

    point: tuple[tuple[str, sp.Rational], ...]
    printed: sp.Expr
    derived: sp.Expr
    part: int | None = None

    def describe(self) -> str:
        """One line: ``at M_d=3/2, x=-1: printed -2/3, derived 1/3``."""
        if len(self.point) > 10:
            where = f"a seeded random rational instance of its {len(self.point)} symbols"
        else:
            where = ", ".join(f"{name}={value}" for name, value in self.point) or "(no free symbols)"
        part = f" (part {self.part})" if self.part else ""
        return f"at {where}{part}: printed {_show(self.printed)}, derived {_show(self.derived)}"


@dataclass(frozen=True)
class Outcome:
    """The result of :func:`compare`: a verdict and its reason."""

    verdict: Verdict
    reason: str
    counterexample: Counterexample | None = None


def _show(value: sp.Expr) -> str:
    if isinstance(value, sp.Integer) or (isinstance(value, sp.Rational) and value.q < 1000):
        return str(value)
    return f"{float(value):.12g}"


def _matrix(obj: sp.Basic) -> sp.Basic:
    """Evaluate a matrix expression whose symbols are explicit; inverses by the adjugate
    (polynomial entries over a determinant, much cheaper to cancel than elimination)."""
    if isinstance(obj, sp.MatrixBase):
        return sp.Matrix(obj)
    if isinstance(obj, sp.Inverse):
        a = _matrix(obj.arg)
        return a.adjugate() / a.det()
    if isinstance(obj, sp.Transpose):
        return _matrix(obj.arg).T
    if isinstance(obj, sp.MatMul):
        out = sp.Integer(1)
        for factor in obj.args:
            out = out * _matrix(factor)
        return out
    if isinstance(obj, sp.MatAdd):
        parts = [_matrix(term) for term in obj.args]
        total = parts[0]
        for part in parts[1:]:
            total = total + part
        return total
    if isinstance(obj, sp.MatrixExpr):  # pragma: no cover - e.g. a symbol left unreplaced
        return sp.Matrix(obj.doit().as_explicit())
    return obj


def _explicit(obj: sp.Basic) -> sp.Basic:
    if isinstance(obj, sp.MatrixExpr | sp.MatrixBase):
        return _matrix(obj)
    return obj.doit() if hasattr(obj, "doit") else obj


def _apply(obj: sp.Basic, given: Mapping) -> sp.Basic:
    table = {
        key: (sp.ImmutableMatrix(val) if isinstance(val, sp.MatrixBase) else val)
        for key, val in given.items()
    }
    return _explicit(obj.xreplace(table)) if table else _explicit(obj)


def is_zero(obj: sp.Basic) -> bool:
    """Exact zero test: the numerator of ``together`` expands to 0, else ``simplify``;
    matrices entry by entry."""
    if isinstance(obj, sp.MatrixBase):
        return all(is_zero(entry) for entry in obj)
    if obj == 0:
        return True
    if sp.expand(sp.numer(sp.together(obj))) == 0:
        return True
    return sp.simplify(obj) == 0


def _value(rng: random.Random, sym: sp.Symbol) -> sp.Rational:
    num, den = rng.randint(1, 12), rng.randint(1, 4)
    if sym.is_nonnegative:
        return sp.Rational(num, den)
    return sp.Rational(rng.choice((-1, 1)) * num, den)


def sample_point(symbols: set, rng: random.Random, fixed: Mapping | None = None) -> dict:
    """Random exact rationals for ``symbols`` (positive where the assumptions say so)."""
    point = {sym: _value(rng, sym) for sym in sorted(symbols, key=lambda s: s.name)}
    point.update(fixed or {})
    return point


def evaluate(obj: sp.Basic, point: Mapping) -> sp.Expr | None:
    """``obj`` at ``point`` as a number (``None`` if not a finite real number there)."""
    value = _explicit(obj.xreplace(dict(point)))
    if isinstance(value, sp.MatrixBase):
        entries = [evaluate(entry, {}) for entry in value]
        if any(e is None for e in entries):
            return None
        return next((e for e in entries if e != 0), sp.Integer(0))
    value = sp.nsimplify(value) if isinstance(value, sp.Float) else value
    if isinstance(value, sp.Rational):
        return value
    num = sp.N(value, _DIGITS)
    if not num.is_number or num.has(sp.nan, sp.zoo, sp.oo, -sp.oo) or not num.is_real:
        return None
    return num


def _differ(a: sp.Expr, b: sp.Expr) -> bool:
    scale = max(1, abs(sp.N(a, _DIGITS)), abs(sp.N(b, _DIGITS)))
    return abs(sp.N(a - b, _DIGITS)) > sp.Float(10) ** (-20) * scale


def _symbols_of(*objs: sp.Basic) -> set:
    out: set = set()
    for obj in objs:
        out |= {sym for sym in obj.free_symbols if isinstance(sym, sp.Symbol)}
    return out


def _search(
    printed: sp.Basic,
    derived: sp.Basic,
    rng: random.Random,
    fixed: Mapping | None = None,
    part: int | None = None,
) -> Counterexample | None:
    symbols = _symbols_of(printed, derived) - set(fixed or {})
    for _ in range(_TRIES):
        point = sample_point(symbols, rng, fixed)
        p, d = evaluate(printed, point), evaluate(derived, point)
        if p is not None and d is not None and _differ(p, d):
            shown = tuple(sorted(((sym.name, val) for sym, val in point.items()), key=lambda kv: kv[0]))
            return Counterexample(shown, p, d, part)
    return None


def _differs(reason: str, ce: Counterexample | None) -> Outcome:
    if ce is None:
        return Outcome(Verdict.NOT_CHECKABLE, reason + "; no point found where they differ")
    return Outcome(Verdict.DIFFERS, reason, ce)


def _compare_expr(
    printed: sp.Basic, derived: sp.Basic, given: Mapping, rng: random.Random, fixed: Mapping | None = None
) -> Outcome:
    p, d = _apply(printed, given), _apply(derived, given)
    if fixed:
        p, d = p.xreplace(dict(fixed)), d.xreplace(dict(fixed))
    if is_zero(p - d):
        return Outcome(Verdict.VERIFIED, "printed - derived simplifies to 0")
    return _differs("printed - derived does not simplify to 0", _search(p, d, rng, fixed))


def _residual(eq: sp.Equality, given: Mapping) -> sp.Basic:
    return _apply(eq.lhs - eq.rhs, given)


def _compare_relation(printed: sp.Equality, derived: sp.Basic, given: Mapping, rng: random.Random) -> Outcome:
    if is_zero(_explicit(printed.lhs - printed.rhs)):
        return Outcome(Verdict.NOT_CHECKABLE, "the printed relation is a tautology")
    r_printed = _residual(printed, given)
    if isinstance(derived, sp.Equality) and not is_zero(_residual(derived, given)):  # pragma: no cover
        raise ArithmeticError(f"derived relation {derived} does not hold on the model")
    if is_zero(r_printed):
        return Outcome(Verdict.VERIFIED, "the printed relation holds identically on the model")
    zero = sp.zeros(*r_printed.shape) if isinstance(r_printed, sp.MatrixBase) else sp.Integer(0)
    return _differs(
        "the printed relation leaves a nonzero residual on the model", _search(r_printed, zero, rng)
    )


def _normal(rel: Relational) -> tuple[str, sp.Expr]:
    """``(">", g)`` with the relation equivalent to ``g > 0`` (or ``">="`` for non-strict)."""
    g = rel.lhs - rel.rhs
    if isinstance(rel, sp.StrictGreaterThan):
        return ">", g
    if isinstance(rel, sp.StrictLessThan):
        return ">", -g
    if isinstance(rel, sp.GreaterThan):
        return ">=", g
    if isinstance(rel, sp.LessThan):
        return ">=", -g
    raise TypeError(f"relation: expected an inequality, got {rel!r}")


def _same_sign(gp: sp.Expr, gd: sp.Expr, given: Mapping) -> bool | None:
    ratio = sp.simplify(_apply(gp, given) / _apply(gd, given))
    return True if ratio.is_positive else None


def _compare_inequality(
    printed: Relational, derived: Relational, given: Mapping, rng: random.Random
) -> Outcome:
    (op_p, gp), (op_d, gd) = _normal(printed), _normal(derived)
    if op_p == op_d and _same_sign(gp, gd, given):
        return Outcome(Verdict.VERIFIED, "same inequality: (lhs - rhs) of both in a positive ratio")
    truth_p = sp.Piecewise((1, _normal(printed)[1] > 0), (0, True))
    truth_d = sp.Piecewise((1, _normal(derived)[1] > 0), (0, True))
    return _differs("the inequalities are not equivalent", _search(truth_p, truth_d, rng))


def _case_substitution(cond: sp.Basic, previous: list[sp.Basic]) -> dict | None:
    if isinstance(cond, sp.Equality):
        return {cond.lhs: cond.rhs}
    if isinstance(cond, sp.Unequality):
        return {}
    if cond is sp.true and previous and isinstance(previous[-1], sp.Unequality):
        return {previous[-1].lhs: previous[-1].rhs}
    return None


def _is_case_split(pw: sp.Piecewise) -> bool:
    return all(isinstance(c, sp.Equality | sp.Unequality) or c is sp.true for _, c in pw.args)


def _compare_cases(printed: sp.Piecewise, derived: sp.Basic, given: Mapping, rng: random.Random) -> Outcome:
    previous: list[sp.Basic] = []
    for index, (value, cond) in enumerate(printed.args, start=1):
        fixed = _case_substitution(cond, previous)
        previous.append(cond)
        if fixed is None:
            return Outcome(Verdict.NOT_CHECKABLE, f"case {index}: condition {cond} not supported")
        target = derived
        if isinstance(derived, sp.Piecewise):
            target = derived.args[index - 1].expr
        out = _compare_expr(value, target, given, rng, fixed)
        if out.verdict is not Verdict.VERIFIED:
            ce = out.counterexample
            if ce is not None:
                ce = Counterexample(ce.point, ce.printed, ce.derived, index)
            return Outcome(out.verdict, f"case {index} ({cond}): {out.reason}", ce)
    return Outcome(Verdict.VERIFIED, "every printed case equals the derived value in that case")


def _compare_law(printed: sp.Piecewise, derived: sp.Piecewise, given: Mapping, rng: random.Random) -> Outcome:
    if len(printed.args) != len(derived.args):
        return _differs("different number of branches", _search(printed, derived, rng))
    for value, cond in printed.args:
        match = [c for v, c in derived.args if is_zero(_apply(value - v, given))]
        if not match:
            return _differs(f"no derived branch with value {value}", _search(printed, derived, rng))
        (op_p, gp), (op_d, gd) = _normal(cond), _normal(match[0])
        if op_p != op_d or not _same_sign(gp, gd, given):
            return _differs(
                f"the condition of {value} differs ({cond} vs {match[0]})", _search(printed, derived, rng)
            )
    return Outcome(Verdict.VERIFIED, "same values on switching functions of the same sign")


def _compare_set(printed: sp.FiniteSet, derived: sp.FiniteSet, given: Mapping, rng: random.Random) -> Outcome:
    left = list(derived.args)
    for element in printed.args:
        hit = next((i for i, cand in enumerate(left) if is_zero(_apply(element - cand, given))), None)
        if hit is None:
            return _differs(f"printed element {element} is not derived", _search(element, left[0], rng))
        left.pop(hit)
    if left:
        return _differs("derived elements missing from the print", _search(printed.args[0], left[0], rng))
    return Outcome(Verdict.VERIFIED, "the sets match element by element")


def _compare_number(printed: sp.Rational, derived: sp.Expr, decimals: int) -> Outcome:
    value = sp.N(derived, _DIGITS)
    if abs(value - printed) <= sp.Rational(5, 10 ** (decimals + 1)):
        return Outcome(Verdict.VERIFIED, f"equal to {decimals} decimals ({sp.N(derived, decimals + 3)})")
    return Outcome(
        Verdict.DIFFERS,
        f"not equal to {decimals} decimals",
        Counterexample((), printed, sp.N(derived, decimals + 4)),
    )


def compare(
    printed: sp.Basic | None,
    derived: sp.Basic | None,
    *,
    given: Mapping | None = None,
    decimals: int | None = None,
    seed: int = 0,
) -> Outcome:
    """Compare a printed object with a derived one (see the module docstring).

    Parameters
    ----------
    printed, derived
        The two objects; ``None`` gives ``not_checkable``.
    given
        Model relations applied to both before comparing (``xddot -> a(x, xdot)``...).
    decimals
        For a printed number: how many decimals were printed.
    seed
        Seed of the counterexample search (deterministic output).

    See Also
    --------
    proofs.check_equation : Compares a printed equation with its derivation.

    Examples
    --------
    >>> import sympy
    >>> from proofs import compare
    >>> x = sympy.Symbol("x")
    >>> compare(x**2 - 1, (x - 1) * (x + 1)).verdict.value
    'verified'
    >>> outcome = compare(x**2 + 1, (x - 1) * (x + 1))
    >>> outcome.verdict.value, outcome.counterexample.point
    ('differs', (('x', -7/4),))
    """
    given = dict(given or {})
    rng = random.Random(seed)
    if printed is None or derived is None:
        return Outcome(Verdict.NOT_CHECKABLE, "nothing to compare")
    if decimals is not None:
        return _compare_number(printed, derived, decimals)
    if isinstance(printed, sp.Tuple):
        if isinstance(derived, sp.Tuple) and len(derived) == len(printed):
            pairs = list(zip(printed, derived, strict=True))
        elif isinstance(derived, sp.Tuple):
            return Outcome(Verdict.NOT_CHECKABLE, "derived object has another shape")
        else:  # a printed chain a = b = c of one derived object: every part against it
            pairs = [(part, derived) for part in printed]
        outcomes = [compare(p, d, given=given, seed=seed + i) for i, (p, d) in enumerate(pairs)]
        for i, out in enumerate(outcomes, start=1):
            if out.verdict is Verdict.DIFFERS:
                ce = out.counterexample
                ce = Counterexample(ce.point, ce.printed, ce.derived, i) if ce else None
                return Outcome(Verdict.DIFFERS, f"part {i}: {out.reason}", ce)
        if all(out.verdict is Verdict.VERIFIED for out in outcomes):
            return Outcome(Verdict.VERIFIED, "every part verified")
        return Outcome(Verdict.NOT_CHECKABLE, "; ".join(out.reason for out in outcomes))
    if isinstance(printed, sp.Equality):
        return _compare_relation(printed, derived, given, rng)
    if isinstance(printed, Relational):
        return _compare_inequality(printed, derived, given, rng)
    if isinstance(printed, sp.FiniteSet):
        return _compare_set(printed, derived, given, rng)
    if isinstance(printed, sp.Piecewise):
        if _is_case_split(printed):
            return _compare_cases(printed, derived, given, rng)
        return _compare_law(printed, derived, given, rng)
    return _compare_expr(printed, derived, given, rng)

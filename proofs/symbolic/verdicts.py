"""A verdict for every numbered equation: printed (:mod:`proofs.symbolic.paper`) vs derived.

``verified``
    exact symbolic equality (see :mod:`proofs.symbolic.compare`);
``differs``
    the derived form differs, with a numeric counterexample;
``not_checkable``
    a definition or a quotation of the literature, to which the text attaches no checkable
    property (the reason is given).

A differing equation has a ``category``: ``"notation"`` when a symbol-level correction named in
:data:`NOTATION` (the case of a letter, a missing derivative dot, a spurious trailing ``= 0``)
makes the printed form verified, computed by re-running the comparison; ``"mathematical"``
otherwise (a wrong term, sign, factor, exponent or value).

Where the text attaches a checkable property to an equation that is itself a definition or
a design choice ((41)-(44), (59), (64), (69)), the property is checked instead
(:data:`PROPERTIES`): ``verified`` when proved, ``differs`` with a counterexample, and
``not_checkable`` only when the algebra cannot decide it.

Claims attached to equations have their own verdicts, in :mod:`proofs.symbolic.claims`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

from . import claims as _claims
from .claims import Claim, check_claims
from .compare import Counterexample, Outcome, Verdict, compare
from .derivation import Derivation
from .derivations import derive_all
from .paper import EQUATIONS, Printed
from .symbols import S, S_dot, S_dot2, X_dot_vec, X_vec, f, ff_max, ff_min, x3, x_dot_vec, x_vec, xddot

__all__ = [
    "EquationVerdict",
    "Report",
    "check_equation",
    "check_equations",
    "check_all",
    "NOT_CHECKABLE",
    "NOTATION",
    "PROPERTIES",
    "NOTATION_SLIP",
    "MATHEMATICAL",
]

NOTATION_SLIP = "notation"
MATHEMATICAL = "mathematical"

NOT_CHECKABLE: dict[int, str] = {
    1: "the rigid-body dynamics of the robot, taken from the literature; the 1-DOF model starts at (11). "
    "Sign: with F acting on the end effector (the text's definition), virtual work gives tau + J^T F; "
    "the printed -J^T F holds if F is the force the robot exerts, which is what makes (8) negative.",
    3: "definition of the Jacobian (kinematics).",
    10: "six formulations quoted from the literature (definitions).",
    40: "definition of the switching surface; the text attaches no property to it.",
    49: "the ADXL330 datasheet formula: a fact about the sensor, not about the model. The properties the text "
    "attaches to it, the values at 10 kHz (50), 100 kHz and 1 MHz, are checked: (50) and the claims "
    "noise-100k, noise-1M.",
}

V, D = Verdict.VERIFIED, Verdict.DIFFERS

_EXPLAIN: dict[int, dict[Verdict, str]] = {
    41: {V: "A definition; the text attaches 'the system tends towards the surface': d/dt (S^2/2) = S Sdot < 0."},
    42: {V: "A definition; the text attaches 'the system tends towards the surface': d/dt (S^2/2) = S Sdot < 0."},
    43: {V: "A definition; the text attaches 'the system is moving away from the surface': d/dt (S^2/2) > 0."},
    44: {V: "A definition; the text attaches 'the system is moving away from the surface': d/dt (S^2/2) > 0."},
    59: {V: "Defines the crossing direction (+ to -); the text attaches 'xddot < 0, otherwise (59) could not be "
    "satisfied', proved on the model (see the claim 61-sign)."},
    64: {V: "Defines the crossing direction (- to +); the text attaches 'xddot > 0, otherwise (64) could not be "
    "satisfied', proved on the model (see the claim 61-sign)."},
    69: {D: "A design choice; the text attaches 'it is always smaller than the actual force, and condition (63) is "
    "not verified'. At a + -> - crossing (61) on xdot = 0 gives f + K_d x > ff_min; the printed (f - ff_min)/2 "
    "is below f iff f > -ff_min (K_d = 0): true whenever ff_min >= 0, not always. It is also below ff_min "
    "whenever f < 3 ff_min, reversing law (56); the midpoint (f + K_d x + ff_min)/2 always does both. See the "
    "claims on (69)."},
    7: {V: "The minus sign is inherited from the sign of J^T F in (1); see the claim on (8)."},
    8: {V: "Verified as algebra; about its sign (negative definite), see the claim on (8)."},
    13: {D: "The first line is verified; the second line is printed with lower-case x and xdot where (12) and "
        "(14) "
    "use X and Xdot (a typographic slip: with X it is verified)."},
    15: {V: "The reaction on the robot. From (20) on, and in the simulator, f is the force on the environment, "
    "K_e (x - x_e) + B_e xdot, the negative of (15)."},
    16: {V: "Follows from (11) and (15); the text says 'from equations (3) and (10)'."},
    19: {D: "The first printed line adds K_d x_e: equilibrium of (16) is (ff + K_e x_e)/(K_d + K_e) for every "
        "K_d "
    "(the printed second line is its K_d = 0 value). The two differ unless K_d x_e = 0."},
    21: {D: "Derived K_e (ff - K_d x_e)/(K_d + K_e): the sign of K_d x_e is wrong in the print (and the printed "
        "(19) "
    "would give K_e ff/(K_d + K_e), so (21) follows from neither). K_d = 0 line verified."},
    25: {V: "The inequality is right and makes (18) positive, i.e. the system OVERdamped; the sentence before it "
    "says 'underdamped' (see the claims)."},
    31: {D: "Printed (x^2 - x_inf)^2; the text ('the term 1/2 (x - x_inf)^2') and (32), which is the derivative "
        "of "
    "the corrected V, use (x - x_inf)^2."},
    32: {V: "The derivative of the corrected (31) (not of the printed one, whose derivative has 2 x xdot (x^2 - "
        "x_inf))."},
    36: {V: "Uses x_inf = (ff + K_e x_e)/(K_d + K_e), the derived (19), not the printed (19)."},
    38: {D: "Derived -xdot xddot / M_d: the factor xdot is missing in the print."},
    39: {D: "The law that (38) actually gives switches on the sign of xdot xddot (m_min while the kinetic energy "
    "decreases); Tables 1-5 and the text after (39) use the product. With xddot alone, Table 5 would give "
    "m_max in both phases of a rebound."},
    47: {D: "The right side is the third derivative of x; the printed chain calls it xddot (Sdot_2 = xddot = "
        "...), "
    "which is false on the model."},
    48: {V: "Exact, not approximate: on S_2 (xddot = 0) the (B_d + B_e) xddot / M_d term is zero."},
    55: {V: "The leading term of (54) as M_d/(K_d + K_e) -> 0. The comparison M_d << K_d + K_e mixes kg and N/m: "
    "it depends on the (unit-dependent) weights of V. The sign of (54), all that (56) uses, equals the "
    "sign of xdot exactly iff M_d < K_d + K_e in those units."},
    56: {V: "Derived from (55); exact from (54) iff M_d < K_d + K_e in the units of V."},
    58: {D: "Sdot = xddot; the trailing '= 0' is false: on the surface xddot = (ff + K_e x_e - (K_d + K_e) "
        "x)/M_d, "
    "nonzero in general (otherwise the state could not cross the surface)."},
    63: {V: "Exact on xdot = 0 (not only 'near'); general form M_d xddot(t_sw+) = ff_max - K_d x - f with "
    "f = K_e (x - x_e)."},
    68: {V: "Exact on xdot = 0; general form M_d xddot(t_sw+) = ff_min - K_d x - f."},
}
"""What the text means by an equation, and how it fares, for the verdict each sentence is written for:
a note is printed only when the computed verdict is that one (:func:`_note`); any other outcome gets the
derivation's own note and the counterexample. (50) is written from the numbers: :func:`_explain_50`."""


NOTATION: dict[int, tuple[str, Callable[[sp.Basic], sp.Basic]]] = {
    13: (
        "lower-case x, xdot in the second line for X, Xdot",
        lambda e: e.xreplace({x_vec: X_vec, x_dot_vec: X_dot_vec}),
    ),
    47: (
        "a missing dot: the chain Sdot_2 = xddot = ... names the third derivative xddot",
        lambda e: sp.Tuple(sp.Eq(S_dot2, x3), sp.Eq(x3, e[1].rhs)),
    ),
    58: ("a trailing '= 0' (copied from S = xdot = 0 of (57))", lambda e: e[0]),
}
"""Symbol-level corrections of differing equations: ``(description, fix)``. An equation is a
notation slip when ``fix(printed)`` is verified against the derivation (re-checked every run)."""


def _distance_rate(s_sign: int, sd_sign: int) -> sp.Expr:
    p, q = sp.symbols("p q", positive=True)
    return (S * S_dot).xreplace({S: s_sign * p, S_dot: sd_sign * q})  # d/dt (S^2/2) = S Sdot


def _case_property(number: int, s_sign: int, sd_sign: int) -> tuple[Outcome, sp.Basic]:
    towards = s_sign != sd_sign
    rate = _distance_rate(s_sign, sd_sign)
    answer = _claims._neg(rate) if towards else _claims._pos(rate)
    shown = sp.StrictLessThan(S * S_dot, 0) if towards else sp.StrictGreaterThan(S * S_dot, 0)
    what = "decreases" if towards else "increases"
    if answer:
        return Outcome(Verdict.VERIFIED, f"d/dt (S^2/2) = S Sdot: the distance to the surface {what}"), shown
    if answer is False:
        point = (("S", sp.Integer(s_sign)), ("Sdot", sp.Integer(sd_sign)))
        ce = Counterexample(point, rate.xreplace({s: 1 for s in rate.free_symbols}), sp.Integer(0))
        return Outcome(Verdict.DIFFERS, f"the distance to the surface does not {what[:-1]}", ce), shown
    return Outcome(Verdict.NOT_CHECKABLE, _claims.UNDECIDED), shown


def _crossing_property(feedforward: sp.Expr, before: int) -> tuple[Outcome, sp.Basic]:
    proved, _ = _claims.crossing_acceleration(feedforward)
    shown = sp.StrictLessThan(xddot, 0) if before > 0 else sp.StrictGreaterThan(xddot, 0)
    if proved:
        return Outcome(Verdict.VERIFIED, "the velocity along the flow from xdot = 0 is xddot times a fixed function "
                       "with slope 1: the crossing direction fixes the sign of xddot"), shown
    return Outcome(Verdict.NOT_CHECKABLE, "the velocity along the flow is not a multiple of xddot"), shown


def _smaller_property() -> tuple[Outcome, sp.Basic]:
    law = EQUATIONS[69].expression
    below = sp.solve(sp.StrictLessThan(law, f), f)
    conditions, crossing = _claims._conditions(below), _claims._crossing_force()
    in_contact = [(">", crossing[f])]  # a compressive force, f > 0
    shown = sp.StrictLessThan(law, f)
    counter = _claims._counterexample(
        conditions, crossing, {ff_min, _claims._P}, domain=in_contact
    )
    if counter is None:
        always = _claims._holds(conditions, crossing)
        if always:
            return Outcome(Verdict.VERIFIED, "below the force at every + -> - crossing"), shown
        return Outcome(Verdict.NOT_CHECKABLE, _claims.UNDECIDED), shown
    force = crossing[f].xreplace(counter)
    point = (("f", force), ("ff_min", counter[ff_min]))
    ce = Counterexample(point, law.xreplace({f: force, ff_min: counter[ff_min]}), force)
    return Outcome(Verdict.DIFFERS, "at a + -> - crossing with f > 0 the printed ff_max (printed) is not below "
                   "the force (derived), so (63) can hold", ce), shown


PROPERTIES: dict[int, tuple[str, Callable[[], tuple[Outcome, sp.Basic]]]] = {
    41: ("the system tends towards the surface", lambda: _case_property(41, -1, 1)),
    42: ("the system tends towards the surface", lambda: _case_property(42, 1, -1)),
    43: ("the system is moving away from the surface", lambda: _case_property(43, 1, 1)),
    44: ("the system is moving away from the surface", lambda: _case_property(44, -1, -1)),
    59: ("xddot < 0, otherwise the first statement could not be satisfied", lambda: _crossing_property(ff_min, 1)),
    64: ("xddot > 0, otherwise the first statement could not be satisfied", lambda: _crossing_property(ff_max, -1)),
    69: ("it is always smaller than the actual force, and condition (63) is not verified", _smaller_property),
}
"""Checkable properties that the text attaches to equations that are definitions or design choices:
``(the property as stated, check)``; ``check()`` gives the outcome and the relation that was checked."""


@dataclass(frozen=True)
class EquationVerdict:
    """The verdict on one printed equation.

    Attributes
    ----------
    number, verdict, printed, derivation, outcome, note
        The equation, its verdict, the transcription, the derivation (or the checked property),
        the comparison and the explanation.
    category
        For a differing equation: ``"notation"`` or ``"mathematical"`` (see :data:`NOTATION`);
        ``None`` otherwise.
    """

    number: int
    verdict: Verdict
    printed: Printed
    derivation: Derivation | None
    outcome: Outcome
    note: str
    category: str | None = None


@dataclass(frozen=True)
class Report:
    """Every equation verdict (sorted by number) and every claim verdict."""

    equations: tuple[EquationVerdict, ...]
    claims: tuple[Claim, ...]

    def numbers(self, verdict: Verdict, category: str | None = None) -> list[int]:
        """Equation numbers with the given verdict (and, for ``differs``, category)."""
        return [
            v.number
            for v in self.equations
            if v.verdict is verdict and (category is None or v.category == category)
        ]


def _explain_50(outcome: Outcome) -> str:
    """(50) from the numbers: the derived r.m.s. noise and, when the print differs, how its digits differ."""
    derived, entry = derive_all()[50].expression, EQUATIONS[50]
    digits = f"{float(derived):.{entry.decimals + 1}f}"
    printed = f"{float(entry.expression):.{entry.decimals}f}"
    text = f"(49) at N_0 = 350 ug/sqrt(Hz) and B = 10 kHz: {sp.sstr(derived)} = {digits} g"
    if outcome.verdict is Verdict.DIFFERS:
        dropped = [digits[i] for i in range(len(digits)) if digits[:i] + digits[i + 1:] == printed]
        text += f"; the print has {printed}" + (f", these digits with a {dropped[0]} dropped" if dropped else "")
    elif outcome.verdict is Verdict.VERIFIED:
        text += ", as printed"
    return text + ". The values quoted for 100 kHz and 1 MHz are the claims noise-100k and noise-1M."


_COMPUTED: dict[int, Callable[[Outcome], str]] = {50: _explain_50}
"""Notes written from the numbers of the outcome rather than typed in."""


def _note(number: int, derivation: Derivation | None, outcome: Outcome) -> str:
    """The note of an equation: the prose of :data:`_EXPLAIN` written for the computed verdict (or the
    computed note of :data:`_COMPUTED`), else the derivation's note; then the counterexample."""
    if number in _COMPUTED:
        explained = _COMPUTED[number](outcome)
    else:
        explained = NOT_CHECKABLE.get(number) or _EXPLAIN.get(number, {}).get(outcome.verdict, "")
    parts = [explained]
    if not explained and derivation is not None and derivation.note:
        parts.append("Derivation: " + derivation.note)
    if outcome.counterexample is not None:
        parts.append("Counterexample " + outcome.counterexample.describe() + ".")
    return " ".join(p for p in parts if p)


def category(number: int, outcome: Outcome, derivation: Derivation | None) -> str | None:
    """``"notation"`` if the correction of :data:`NOTATION` makes the printed form verified, else
    ``"mathematical"`` (``None`` unless ``outcome`` differs)."""
    if outcome.verdict is not Verdict.DIFFERS:
        return None
    if number not in NOTATION or derivation is None:
        return MATHEMATICAL
    _, fix = NOTATION[number]
    fixed = compare(fix(EQUATIONS[number].expression), derivation.expression, given=derivation.given, seed=number)
    return NOTATION_SLIP if fixed.verdict is Verdict.VERIFIED else MATHEMATICAL


def check_equation(number: int) -> EquationVerdict:
    """The verdict on equation ``number`` (1-70).

    See Also
    --------
    proofs.check_all : Every equation and claim.
    proofs.derive : The derivation alone.

    Examples
    --------
    >>> from proofs import check_equation
    >>> verdict = check_equation(39)
    >>> verdict.verdict.value, verdict.category
    ('differs', 'mathematical')
    >>> verdict.outcome.reason
    'the condition of m_min differs (xddot < 0 vs xddot*xdot/M_d < 0)'
    """
    entry = EQUATIONS[number]
    derivation = derive_all().get(number)
    if number in NOT_CHECKABLE:
        outcome = Outcome(Verdict.NOT_CHECKABLE, NOT_CHECKABLE[number])
    elif number in PROPERTIES:
        stated, check = PROPERTIES[number]
        outcome, relation = check()
        outcome = Outcome(outcome.verdict, f"property '{stated}': {outcome.reason}", outcome.counterexample)
        derivation = Derivation(number, relation, note=f"the property the text attaches: {stated}.")
    elif derivation is None:  # pragma: no cover - every other number has a derivation
        outcome = Outcome(Verdict.NOT_CHECKABLE, "no derivation")
    else:
        outcome = compare(
            entry.expression,
            derivation.expression,
            given=derivation.given,
            decimals=entry.decimals,
            seed=number,
        )
    note = _note(number, derivation, outcome)
    kind = category(number, outcome, derivation)
    if kind == NOTATION_SLIP:
        note = f"Notation slip ({NOTATION[number][0]}); with it corrected the equation is verified. " + note
    return EquationVerdict(number, outcome.verdict, entry, derivation, outcome, note, kind)


def check_equations(progress: Callable[[str], None] | None = None) -> tuple[EquationVerdict, ...]:
    """Verdicts on (1)-(70), in order; ``progress`` (if given) is called with ``"equation (n)"``
    as each one starts.

    See Also
    --------
    proofs.check_equation : One equation.
    proofs.check_all : The equations and the claims.

    Examples
    --------
    >>> from proofs import check_equations
    >>> verdicts = check_equations()  # every equation: about half a minute
    >>> [v.number for v in verdicts] == list(range(1, 71))
    True
    """
    verdicts = []
    for n in sorted(EQUATIONS):
        if progress is not None:
            progress(f"equation ({n})")
        verdicts.append(check_equation(n))
    return tuple(verdicts)


def check_all(progress: Callable[[str], None] | None = None) -> Report:
    """Every equation verdict and every claim verdict (``progress``: see :func:`check_equations`
    and :func:`proofs.symbolic.claims.check_claims`; :data:`N_STEPS` calls in all).

    See Also
    --------
    proofs.check_equation : One equation.
    proofs.write_outputs : The LaTeX document and ``errata.json`` of the report.

    Examples
    --------
    >>> from proofs import Verdict, check_all
    >>> report = check_all()  # every equation and claim: about half a minute
    >>> len(report.equations)
    70
    >>> 39 in report.numbers(Verdict.DIFFERS)
    True
    """
    return Report(check_equations(progress), check_claims(progress))


N_STEPS = len(EQUATIONS) + _claims.N_CLAIMS
"""How many times :func:`check_all` calls its ``progress``."""

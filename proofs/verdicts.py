"""A verdict for every numbered equation: printed (:mod:`proofs.paper`) vs derived.

``verified``
    exact symbolic equality (see :mod:`proofs.compare`);
``differs``
    the derived form differs, with a numeric counterexample;
``not_checkable``
    a definition, a quotation of the literature or a design choice: nothing to derive
    (the reason is given).

Claims attached to equations have their own verdicts, in :mod:`proofs.claims`.
"""

from __future__ import annotations

from dataclasses import dataclass

from .claims import Claim, check_claims
from .compare import Outcome, Verdict, compare
from .derivations import Derivation, derive_all
from .paper import EQUATIONS, Printed

__all__ = ["EquationVerdict", "Report", "check_equation", "check_equations", "check_all", "NOT_CHECKABLE"]

NOT_CHECKABLE: dict[int, str] = {
    1: "the rigid-body dynamics of the robot, taken from the literature; the 1-DOF model starts at (11). "
    "Sign: with F acting on the end effector (the text's definition), virtual work gives tau + J^T F; "
    "the printed -J^T F holds if F is the force the robot exerts, which is what makes (8) negative.",
    3: "definition of the Jacobian (kinematics).",
    10: "six formulations quoted from the literature (definitions).",
    40: "definition of the switching surface.",
    41: "definition of one of four cases (S and Sdot of opposite/equal signs).",
    42: "definition of one of four cases (S and Sdot of opposite/equal signs).",
    43: "definition of one of four cases (S and Sdot of opposite/equal signs).",
    44: "definition of one of four cases (S and Sdot of opposite/equal signs).",
    49: "the ADXL330 datasheet formula: a fact about the sensor, not about the model; (50) and the 100 kHz / "
    "1 MHz figures are recomputed from it.",
    59: "defines the crossing direction (+ to -).",
    64: "defines the crossing direction (- to +).",
    69: "a design choice, not a consequence of the model. What the model says: the readjusted ff_max avoids "
    "sliding (63) iff ff_max < f + K_d x, and keeps law (56) iff ff_max >= ff_min. At a + -> - crossing "
    "(61) on xdot = 0 gives f + K_d x > ff_min, so the midpoint (f + K_d x + ff_min)/2 (K_d = 0: "
    "(f + ff_min)/2) always does both; the printed (f - ff_min)/2 avoids sliding iff f > -ff_min - 2 K_d x "
    "but is below ff_min whenever f < 3 ff_min (K_d = 0), reversing law (56). See the claims on (69).",
}

_EXPLAIN: dict[int, str] = {
    7: "The minus sign is inherited from the sign of J^T F in (1); see the claim on (8).",
    8: "Verified as algebra; about its sign (negative definite), see the claim on (8).",
    13: "The first line is verified; the second line is printed with lower-case x and xdot where (12) and "
        "(14) "
    "use X and Xdot (a typographic slip: with X it is verified).",
    15: "The reaction on the robot. From (20) on, and in the simulator, f is the force on the environment, "
    "K_e (x - x_e) + B_e xdot, the negative of (15).",
    16: "Follows from (11) and (15); the text says 'from equations (3) and (10)'.",
    19: "The first printed line adds K_d x_e: equilibrium of (16) is (ff + K_e x_e)/(K_d + K_e) for every "
        "K_d "
    "(the printed second line is its K_d = 0 value). The two differ unless K_d x_e = 0.",
    21: "Derived K_e (ff - K_d x_e)/(K_d + K_e): the sign of K_d x_e is wrong in the print (and the printed "
        "(19) "
    "would give K_e ff/(K_d + K_e), so (21) follows from neither). K_d = 0 line verified.",
    25: "The inequality is right and makes (18) positive, i.e. the system OVERdamped; the sentence before it "
    "says 'underdamped' (see the claims).",
    31: "Printed (x^2 - x_inf)^2; the text ('the term 1/2 (x - x_inf)^2') and (32), which is the derivative "
        "of "
    "the corrected V, use (x - x_inf)^2.",
    32: "The derivative of the corrected (31) (not of the printed one, whose derivative has 2 x xdot (x^2 - "
        "x_inf)).",
    36: "Uses x_inf = (ff + K_e x_e)/(K_d + K_e), the derived (19), not the printed (19).",
    38: "Derived -xdot xddot / M_d: the factor xdot is missing in the print.",
    39: "The law that (38) actually gives switches on the sign of xdot xddot (m_min while the kinetic energy "
    "decreases); Tables 1-5 and the text after (39) use the product. With xddot alone, Table 5 would give "
    "m_max in both phases of a rebound.",
    47: "The right side is the third derivative of x; the printed chain calls it xddot (Sdot_2 = xddot = "
        "...), "
    "which is false on the model.",
    48: "Exact, not approximate: on S_2 (xddot = 0) the (B_d + B_e) xddot / M_d term is zero.",
    50: "350e-6 sqrt(1.6 * 10000) = 7 sqrt(10)/500 = 0.044272 g: a digit 4 was dropped in the print "
    "(0.04272). The figures quoted for 100 kHz (0.14 g) and 1 MHz (0.44272 g) are right.",
    55: "The leading term of (54) as M_d/(K_d + K_e) -> 0. The comparison M_d << K_d + K_e mixes kg and N/m: "
    "it depends on the (unit-dependent) weights of V. The sign of (54), all that (56) uses, equals the "
    "sign of xdot exactly iff M_d < K_d + K_e in those units.",
    56: "Derived from (55); exact from (54) iff M_d < K_d + K_e in the units of V.",
    58: "Sdot = xddot; the trailing '= 0' is false: on the surface xddot = (ff + K_e x_e - (K_d + K_e) "
        "x)/M_d, "
    "nonzero in general (otherwise the state could not cross the surface).",
    63: "Exact on xdot = 0 (not only 'near'); general form M_d xddot(t_sw+) = ff_max - K_d x - f with "
    "f = K_e (x - x_e).",
    68: "Exact on xdot = 0; general form M_d xddot(t_sw+) = ff_min - K_d x - f.",
}


@dataclass(frozen=True)
class EquationVerdict:
    """The verdict on one printed equation."""

    number: int
    verdict: Verdict
    printed: Printed
    derivation: Derivation | None
    outcome: Outcome
    note: str


@dataclass(frozen=True)
class Report:
    """Every equation verdict (sorted by number) and every claim verdict."""

    equations: tuple[EquationVerdict, ...]
    claims: tuple[Claim, ...]

    def numbers(self, verdict: Verdict) -> list[int]:
        """Equation numbers with the given verdict."""
        return [v.number for v in self.equations if v.verdict is verdict]


def _note(number: int, derivation: Derivation | None, outcome: Outcome) -> str:
    explained = NOT_CHECKABLE.get(number) or _EXPLAIN.get(number, "")
    parts = [explained]
    if not explained and derivation is not None and derivation.note:
        parts.append("Derivation: " + derivation.note)
    if outcome.counterexample is not None:
        parts.append("Counterexample " + outcome.counterexample.describe() + ".")
    return " ".join(p for p in parts if p)


def check_equation(number: int) -> EquationVerdict:
    """The verdict on equation ``number`` (1-70)."""
    entry = EQUATIONS[number]
    derivation = derive_all().get(number)
    if number in NOT_CHECKABLE:
        outcome = Outcome(Verdict.NOT_CHECKABLE, NOT_CHECKABLE[number])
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
    return EquationVerdict(
        number, outcome.verdict, entry, derivation, outcome, _note(number, derivation, outcome)
    )


def check_equations() -> tuple[EquationVerdict, ...]:
    """Verdicts on (1)-(70), in order."""
    return tuple(check_equation(n) for n in sorted(EQUATIONS))


def check_all() -> Report:
    """Every equation verdict and every claim verdict."""
    return Report(check_equations(), check_claims())

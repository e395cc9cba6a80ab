"""The layout of derivations.tex: long formulas cut into lines without changing them, and the
symbols that the notes name in plain text set as math."""

from __future__ import annotations

import re

import pytest

from proofs.symbolic.latex import WIDTH_TAGGED, prose
from proofs.symbolic.texlayout import break_math, display_body, math_width


@pytest.mark.parametrize(
    ("text", "tex"),
    [
        ("f = K_e (x - x_e) + B_e xdot in contact.", r"$f = K_{e} (x - x_{e}) + B_{e} \dot{x}$ in contact."),
        ("virtual work gives tau + J^T F; the printed -J^T F holds",
         r"virtual work gives $\tau + J^{T} F$; the printed $-J^{T} F$ holds"),
        ("at rest at x_inf.", r"at rest at $x_\infty$."),
        ("(see the claim on (8)).", "(see the claim on (8))."),
        ("on S_2 (xddot = 0) the term", r"on $S_{2}$ ($\ddot{x} = 0$) the term"),
        ("Counterexample at K_d=11, ff=9/2 (part 1): printed -71/40, derived 0.",
         r"Counterexample at $K_{d}=11$, $ff=9/2$ (part 1): printed $-71/40$, derived 0."),
        ("M_d << K_d + K_e mixes kg and N/m", r"$M_{d} \ll K_{d} + K_{e}$ mixes kg and N/m"),
        ("a + -> - crossing", r"a $+ \to -$ crossing"),
        ("with weights a = M_d, b = K_d + K_e", r"with weights $a = M_{d}$, $b = K_{d} + K_{e}$"),
        ("With m_min = 10 kg, v0 = 0.1 m/s", r"With $m_{min} = 10 \,\mathrm{kg}$, $v_{0} = 0.1 \,\mathrm{m/s}$"),
        ("the 1-DOF model, Tables 1-5, the text's definition", "the 1-DOF model, Tables 1-5, the text's definition"),
        ("d/dt (S^2/2) = S Sdot < 0.", r"$\tfrac{d}{dt} (S^{2}/2) = S \dot{S} < 0$."),
        ("100 KHz, 0.14g, 50 % of it", r"100 KHz, 0.14g, 50 \% of it"),
    ],
)
def test_prose_sets_formulas_as_math(text: str, tex: str) -> None:
    assert prose(text) == tex


LONG = (r"s_{1,2} = \left\{\frac{- B_{d} - B_{e} - \sqrt{B_{d}^{2} + 2 B_{d} B_{e} + B_{e}^{2} - 4 K_{d} M_{d}"
        r" - 4 K_{e} M_{d}}}{2 M_{d}}, \frac{- B_{d} - B_{e} + \sqrt{B_{d}^{2} + 2 B_{d} B_{e} + B_{e}^{2}"
        r" - 4 K_{d} M_{d} - 4 K_{e} M_{d}}}{2 M_{d}}\right\}")


def test_break_math_cuts_between_tokens_only() -> None:
    pieces = break_math(LONG, WIDTH_TAGGED)
    assert "".join(pieces) == LONG and len(pieces) == 2
    assert pieces[0].endswith(", ")  # at the comma of the set, not inside a fraction
    assert all(math_width(p) <= WIDTH_TAGGED for p in pieces)
    assert break_math("x = 1", 10.0) == ["x = 1"]  # no cut makes it fit: no cut
    assert break_math(r"\frac{a + b + c + d}{e}", 5.0) == [r"\frac{a + b + c + d}{e}"]  # no top-level place


def test_display_body_is_a_balanced_split() -> None:
    body = display_body(LONG, WIDTH_TAGGED)
    assert body.startswith("\\begin{split}") and body.endswith("\\end{split}")
    for line in body.splitlines()[1:-1]:
        tokens = re.findall(r"\\left|\\right", line)
        assert tokens.count(r"\left") == tokens.count(r"\right"), line
    assert display_body("x = 1", WIDTH_TAGGED) == "x = 1"
    operator_first = display_body(" + ".join(f"a_{{{k}}}" for k in range(60)), 100.0)
    assert "&\\qquad {} + a_{" in operator_first  # a continuation line keeps the binary spacing

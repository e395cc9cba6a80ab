"""Rendering: ``derivations.tex`` (and its PDF) and ``errata.json`` from the verdicts.

Rendering is kept apart from the algebra: this module only formats a
:class:`proofs.symbolic.verdicts.Report`. Both outputs are deterministic (same bytes on every run):
no timestamps, fixed orders (equations by number, claims by first equation then id).

The LaTeX needs only the ``article`` class and ``amsmath``. What is printed stays what was
checked: a long derived formula is cut into the lines of an amsmath ``split`` between its
tokens (:func:`proofs.symbolic.texlayout.break_math`: the lines joined are ``to_latex`` of the checked
object), and the symbols that the notes name in plain text (``K_e``, ``xdot``) are set as math
in the PDF only; ``errata.json`` keeps the plain text and the unbroken LaTeX.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import sympy as sp

from . import symbols as _symbols
from .claims import Claim, ClaimVerdict
from .compare import Verdict
from .errors import LatexError
from .symbols import (
    S_dot,
    S_dot1,
    S_dot2,
    X_s,
    Xddot,
    Xddot_d,
    Xddot_ref,
    Xdot,
    Xdot_ref,
    eps,
    f_inf,
    x3,
    x_inf,
    xddot,
    xdot,
    xdot_inf,
    xdot_max,
)
from .texlayout import display_body, escape
from .texlayout import prose as _prose
from .verdicts import MATHEMATICAL, N_STEPS, NOTATION_SLIP, EquationVerdict, Report, check_all

__all__ = [
    "Outputs",
    "to_latex",
    "prose",
    "display",
    "render_tex",
    "render_errata",
    "compile_pdf",
    "write_outputs",
    "output_steps",
    "claim_counts",
]

_NAMES = {
    xdot: r"\dot{x}",
    xddot: r"\ddot{x}",
    x3: r"\dddot{x}",
    x_inf: r"x_\infty",
    f_inf: r"f_\infty",
    xdot_inf: r"\dot{x}_\infty",
    xdot_max: r"\dot{x}_{max}",
    S_dot: r"\dot{S}",
    S_dot1: r"\dot{S}_1",
    S_dot2: r"\dot{S}_2",
    Xdot: r"\dot{X}",
    Xddot: r"\ddot{X}",
    Xddot_d: r"\ddot{X}_d",
    Xdot_ref: r"\dot{X}_{ref}",
    Xddot_ref: r"\ddot{X}_{ref}",
    X_s: "X(s)",
    eps: r"\epsilon",
}


def to_latex(obj: sp.Basic | None) -> str:
    """LaTeX of a derived object: tuples joined by ``\\quad``, ``Eq`` as ``lhs = rhs``.

    See Also
    --------
    proofs.render_tex : The whole LaTeX document.

    Examples
    --------
    >>> import sympy
    >>> from proofs import to_latex
    >>> print(to_latex(sympy.Symbol("m_min") / sympy.Symbol("m_max")))
    \\frac{m_{min}}{m_{max}}
    """
    if obj is None:
        return ""
    if isinstance(obj, sp.Tuple):
        return r",\quad ".join(to_latex(part) for part in obj)
    if isinstance(obj, sp.Equality):
        return f"{to_latex(obj.lhs)} = {to_latex(obj.rhs)}"
    return sp.latex(obj, symbol_names=_NAMES, ln_notation=True)


def _prose_names() -> dict[str, str]:
    """Written names of the symbols of :mod:`proofs.symbolic.symbols` (``x_inf``, ``Sdot_2``) to their LaTeX."""
    names = {}
    for name in _symbols.__all__:
        obj = getattr(_symbols, name)
        if isinstance(obj, sp.Symbol | sp.MatrixSymbol) and re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", obj.name):
            names[obj.name] = to_latex(obj)
    return names


_PROSE_NAMES = _prose_names()


def prose(text: str) -> str:
    """A note or a quoted sentence in LaTeX text mode, its formulas and symbols as math
    (``K_e (x - x_e)`` as ``$K_{e} (x - x_{e})$``); see :func:`proofs.symbolic.texlayout.prose`."""
    return _prose(text, _PROSE_NAMES)


WIDTH_TAGGED = 295.0
"""Width (pt, estimated) of a displayed equation numbered ``(n)``: the text width less the tag."""
WIDTH_PRINTED = 255.0
"""Width of a displayed equation tagged ``(n) printed``."""
WIDTH_UNTAGGED = 325.0
"""Width of an unnumbered display."""


def display(env: str, tex: str, tag: str | None, width: float) -> list[str]:
    """A displayed formula in ``env`` (``equation`` or ``equation*``), ``tag`` (a full ``\\tag``
    command) below it; broken into a ``split`` when wider than ``width`` (see
    :func:`proofs.symbolic.texlayout.display_body`; the lines joined are ``tex``)."""
    return [rf"\begin{{{env}}}", display_body(tex, width), *([tag] if tag else []), rf"\end{{{env}}}"]


_LHS: dict[int, str] = {
    8: "M(q)",
    9: "Z(s)",
    15: "f",
    17: "s_{1,2}",
    18: r"\Delta",
    19: r"x_\infty",
    20: r"f_\infty",
    21: r"f_\infty",
    23: r"(x_\infty,\ \dot{x}_\infty)",
    24: "B_d",
    26: "E",
    27: "E",
    28: r"x_{extreme}",
    29: "E",
    30: r"\dot{x}_{extreme}",
    31: "V",
    32: r"\dot{V}",
    34: r"\ddot{x}",
    35: r"\dot{V}",
    36: r"\dot{V}",
    37: r"\frac{\partial \dot{V}}{\partial M_d}",
    38: r"\frac{\partial \dot{V}}{\partial M_d}",
    39: "M_d",
    45: r"(S_1,\ S_2)",
    48: r"\dot{S}_2\big|_{\ddot{x} = 0}",
    50: "N",
    51: r"\frac{\partial \dot{V}}{\partial K_d}",
    52: "K_d",
    53: r"\frac{\partial \dot{V}}{\partial B_d}",
    54: r"\frac{\partial \dot{V}}{\partial ff}",
    55: r"\frac{\partial \dot{V}}{\partial ff}",
    56: "ff",
    57: "S",
    60: r"(ff(t_{sw-}),\ ff(t_{sw+}))",
    61: r"\ddot{x}(t_{sw-})",
    62: r"\ddot{x}(t_{sw+})",
    63: r"\ddot{x}(t_{sw+})\big|_{\dot{x}=0,\,K_d=0}",
    65: r"(ff(t_{sw-}),\ ff(t_{sw+}))",
    66: r"\ddot{x}(t_{sw-})",
    67: r"\ddot{x}(t_{sw+})",
    68: r"\ddot{x}(t_{sw+})\big|_{\dot{x}=0,\,K_d=0}",
    69: r"ff_{max}",
}
"""Left sides of the derived values (the transcription keeps them in its LaTeX only)."""


def derived_latex(ev: EquationVerdict) -> str:
    """LaTeX of the derived form of an equation, with its left side where it is a value."""
    if ev.derivation is None or ev.derivation.expression is None:
        return ""
    expr = ev.derivation.expression
    body = to_latex(expr)
    if isinstance(expr, sp.Expr) and expr.is_number and not expr.is_Integer:
        body += rf" \approx {float(expr):.6g}"
    lhs = _LHS.get(ev.number)
    return f"{lhs} = {body}" if lhs else body


def _verdict_word(v: str) -> str:
    return escape(v.replace("_", " "))


def _equation_block(ev: EquationVerdict) -> list[str]:
    n = ev.number
    kind = f" ({ev.category})" if ev.category else ""
    lines = [rf"\paragraph{{Equation ({n}): {_verdict_word(ev.verdict.value)}{escape(kind)}.}}"]
    derived = derived_latex(ev)
    if ev.verdict is Verdict.VERIFIED:
        lines += display("equation", derived, rf"\tag{{{n}}}", WIDTH_TAGGED)
    elif ev.verdict is Verdict.DIFFERS:
        lines += [
            r"Derived:",
            *display("equation", derived, rf"\tag{{{n}}}", WIDTH_TAGGED),
            r"As printed:",
            *display("equation*", ev.printed.latex, rf"\tag*{{({n}) printed}}", WIDTH_PRINTED),
        ]
    else:
        lines += [r"As printed:", *display("equation*", ev.printed.latex, rf"\tag*{{({n})}}", WIDTH_TAGGED)]
        if derived:
            lines += [r"What the model gives:", *display("equation*", derived, None, WIDTH_UNTAGGED)]
    lines += [prose(ev.note), ""]
    return lines


def _numbers(report: Report, category: str) -> str:
    return ", ".join(f"({n})" for n in report.numbers(Verdict.DIFFERS, category)) or "none"


def claim_counts(report: Report) -> dict[str, int]:
    """Number of claims per verdict word (every word of :class:`proofs.symbolic.claims.ClaimVerdict`)."""
    return {w.value: sum(c.verdict is w for c in report.claims) for w in ClaimVerdict}


def _claim_word(claim: Claim) -> str:
    word = _verdict_word(claim.verdict.value)
    if claim.scope != "general" and claim.verdict is ClaimVerdict.CONFIRMED:
        word += " at the paper's values only"
    elif claim.scope != "general":
        word += " (at the paper's values)"
    return word


def render_tex(report: Report) -> str:
    """The complete text of ``derivations.tex``, every derivation and verdict.

    See Also
    --------
    proofs.write_outputs : Writes it as ``derivations.tex``.
    proofs.to_latex : The LaTeX of one expression.

    Examples
    --------
    >>> from proofs import Report, check_equation, render_tex
    >>> tex = render_tex(Report(equations=(check_equation(39),), claims=()))  # a report of one equation
    >>> tex.startswith(r"\\documentclass"), tex.rstrip().endswith(r"\\end{document}")
    (True, True)
    """
    counts = {v: len(report.numbers(v)) for v in Verdict}
    notation, mathematical = _numbers(report, NOTATION_SLIP), _numbers(report, MATHEMATICAL)
    n_notation = len(report.numbers(Verdict.DIFFERS, NOTATION_SLIP))
    n_math = len(report.numbers(Verdict.DIFFERS, MATHEMATICAL))
    words = claim_counts(report)
    out = [
        r"\documentclass[a4paper,10pt]{article}",
        r"\usepackage{amsmath}",
        r"\setlength{\parindent}{0pt}",
        r"\setlength{\parskip}{4pt}",
        r"\setlength{\emergencystretch}{3em}",  # long formulas in the notes: stretch lines, not overfill them
        r"\title{Adjusting the parameters of the mechanical impedance: derivations and errata}",
        r"\author{impedance-switching, package \texttt{proofs}}",
        r"\date{}",
        r"\begin{document}",
        r"\maketitle",
        r"\section*{Summary}",
        prose(
            f"Every numbered equation of the paper was derived from the model (impedance (11), environment "
            f"(15), 1-DOF; a generic 2-joint robot for section 2) with sympy and compared with its "
            f"transcription: {counts[Verdict.VERIFIED]} verified, {counts[Verdict.DIFFERS]} differ "
            f"({n_math} mathematical errata, {n_notation} notation slips), "
            f"{counts[Verdict.NOT_CHECKABLE]} not checkable. Mathematical errata: "
        )
        + mathematical
        + escape(". Notation slips (a symbol-level correction makes them verified): ")
        + notation
        + ".",
        "",
        escape(
            "Claims: " + ", ".join(f"{n} {w.replace('_', ' ')}" for w, n in words.items()) + "."
        ),
        "",
        prose(
            "Conventions: x is positive into the environment, whose surface is x_e; F is the external force "
            "on "
            "the robot, f the contact force on the environment, f = K_e (x - x_e) + B_e xdot in contact. "
            "'verified' means an exact symbolic identity; 'differs' comes with a numeric counterexample at "
            "rational parameter values."
        ),
        r"\section*{Equations}",
    ]
    for ev in report.equations:
        out += _equation_block(ev)
    out += [
        r"\section*{Claims}",
        escape(
            "Verdicts: confirmed (proved as written), contradicted (its negation is proved), refined (true "
            "only with an added condition, or in a corrected form), not checkable (the algebra cannot decide "
            "it; the reason is given), editorial (not a mathematical statement; the reason is given). A verdict "
            "marked 'at the paper's values' rests on the paper's numbers only."
        ),
    ]
    for claim in report.claims:
        eqs = ", ".join(f"({n})" for n in claim.equations)
        reason = [prose(f"Reason: {claim.reason}."), ""] if claim.reason else []
        out += [
            rf"\paragraph{{{escape(claim.id)} {eqs}: {_claim_word(claim)}.}}",
            r"\emph{" + prose(claim.statement) + "}",
            "",
            *display("equation*", claim.derived, None, WIDTH_UNTAGGED),
            prose(claim.note),
            "",
            *reason,
        ]
    out += [r"\end{document}", ""]
    return "\n".join(out)


def _number(value: int) -> int:
    return int(value)


def render_errata(report: Report) -> str:
    """The ``errata.json`` text (deterministic, ends with a newline).

    See Also
    --------
    proofs.write_outputs : Writes it as ``errata.json``.
    proofs.check_all : The report it renders.

    Examples
    --------
    >>> import json
    >>> from proofs import Report, check_equation, render_errata
    >>> report = Report(equations=(check_equation(39),), claims=())  # a report of one equation
    >>> errata = json.loads(render_errata(report))
    >>> errata["counts"]["equations"]["differs"], errata["equations"][0]["number"]
    (1, 39)
    """
    equations = []
    for ev in report.equations:
        derived = derived_latex(ev)
        equations.append(
            {
                "number": _number(ev.number),
                "verdict": ev.verdict.value,
                "category": ev.category,
                "printed": ev.printed.latex,
                "derived": derived,
                "note": ev.note,
            }
        )
    claims = [
        {
            "id": c.id,
            "equations": [int(n) for n in c.equations],
            "verdict": c.verdict.value,
            "statement": c.statement,
            "derived": c.derived,
            "note": c.note,
            "scope": c.scope,
            "reason": c.reason,
        }
        for c in report.claims
    ]
    counts = {
        "equations": {
            **{v.value: len(report.numbers(v)) for v in Verdict},
            NOTATION_SLIP: len(report.numbers(Verdict.DIFFERS, NOTATION_SLIP)),
            MATHEMATICAL: len(report.numbers(Verdict.DIFFERS, MATHEMATICAL)),
        },
        "claims": claim_counts(report),
    }
    doc = {"equations": sorted(equations, key=lambda e: e["number"]), "claims": claims, "counts": counts}
    return json.dumps(doc, indent=2, ensure_ascii=True) + "\n"


def _first_error(log: str) -> str:
    return next(
        (line for line in log.splitlines() if line.startswith("!")), "no line starting with '!' in the log"
    )


def compile_pdf(tex: str, target: Path, *, pdflatex: str = "pdflatex", log: Path | None = None) -> Path:
    """Compile ``tex`` twice in a temporary directory and copy the PDF to ``target`` (and the
    log of the second run to ``log``, if given: its ``Overfull \\hbox`` warnings tell which lines
    run off the page).

    Raises
    ------
    LatexError
        If ``pdflatex`` fails; the message holds the first log line starting with ``!``.
    """
    with tempfile.TemporaryDirectory(prefix="derivations-") as tmp:
        src = Path(tmp) / "derivations.tex"
        src.write_text(tex, encoding="utf-8")
        cmd = [pdflatex, "-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape", src.name]
        for _ in range(2):
            done = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, errors="replace", check=False)
            if done.returncode != 0:
                log_path = Path(tmp) / "derivations.log"
                log = log_path.read_text(errors="replace") if log_path.exists() else done.stdout
                raise LatexError(f"pdflatex failed (exit {done.returncode}): {_first_error(log)}")
        shutil.copyfile(Path(tmp) / "derivations.pdf", target)
        if log is not None:
            shutil.copyfile(Path(tmp) / "derivations.log", log)
    return target


@dataclass(frozen=True)
class Outputs:
    """The files that :func:`write_outputs` wrote.

    Attributes
    ----------
    tex, errata
        Paths of ``derivations.tex`` and ``errata.json``.
    pdf
        Path of ``derivations.pdf``, or ``None`` when it was not written.
    pdf_message
        ``"PDF written"``, ``"PDF not requested"`` or ``"pdflatex not found: PDF skipped"``.
    report
        The verdicts that were rendered.
    """

    tex: Path
    errata: Path
    pdf: Path | None
    pdf_message: str
    report: Report


def output_steps(*, pdf: bool = True, report: Report | None = None) -> int:
    """How many times :func:`write_outputs` with these arguments calls its ``progress``.

    See Also
    --------
    proofs.write_outputs : Calls ``progress`` this many times.

    Examples
    --------
    >>> from proofs import output_steps
    >>> output_steps(pdf=True) - output_steps(pdf=False)  # the PDF is one more step
    1
    """
    compiles = pdf and shutil.which("pdflatex") is not None
    return (N_STEPS if report is None else 0) + 1 + compiles


def write_outputs(
    out_dir: str | Path,
    *,
    pdf: bool = True,
    report: Report | None = None,
    progress: Callable[[str], None] | None = None,
) -> Outputs:
    """Write ``derivations.tex``, ``errata.json`` and (with ``pdflatex`` on PATH) ``derivations.pdf``.

    Parameters
    ----------
    out_dir
        Output directory; created if missing.
    pdf
        Compile the PDF when ``pdflatex`` is available. Without ``pdflatex`` the rest is written
        and ``pdf_message`` says so.
    report
        Verdicts to render (default: :func:`proofs.symbolic.verdicts.check_all`).
    progress
        Called with a label as each step starts: every equation and claim (when ``report`` is not
        given), writing the files, compiling the PDF; :func:`output_steps` calls in all.

    Raises
    ------
    NotADirectoryError
        If ``out_dir`` exists and is not a directory.
    LatexError
        If ``pdflatex`` is found but fails.

    See Also
    --------
    proofs.check_all : The report it writes.
    proofs.render_errata : The ``errata.json`` text alone.

    Examples
    --------
    Without ``report`` it runs :func:`check_all` first (about half a minute); here a report of one
    equation:

    >>> from proofs import Report, check_equation, write_outputs
    >>> outputs = write_outputs("derivations", pdf=False, report=Report(equations=(check_equation(39),), claims=()))
    >>> outputs.tex.name, outputs.errata.name, outputs.pdf
    ('derivations.tex', 'errata.json', None)
    >>> outputs.tex.is_file() and outputs.errata.is_file()
    True
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"out_dir: expected a directory, got the file '{out}'")
    out.mkdir(parents=True, exist_ok=True)
    def step(label: str) -> None:
        if progress is not None:
            progress(label)

    report = report if report is not None else check_all(progress)
    step("derivations.tex, errata.json")
    tex = render_tex(report)
    tex_path, errata_path = out / "derivations.tex", out / "errata.json"
    tex_path.write_text(tex, encoding="utf-8")
    errata_path.write_text(render_errata(report), encoding="utf-8")
    pdf_path: Path | None = None
    if not pdf:
        message = "PDF not requested"
    elif shutil.which("pdflatex") is None:
        message = "pdflatex not found: PDF skipped"
    else:
        step("derivations.pdf (pdflatex)")
        pdf_path = compile_pdf(tex, out / "derivations.pdf")
        message = "PDF written"
    return Outputs(tex_path, errata_path, pdf_path, message, report)

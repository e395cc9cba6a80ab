"""``impswitch derive``: the symbolic derivations and errata of :mod:`proofs`.

Wiring (done in :mod:`analysis.cli`)::

    from .derive_cmd import add_derive_parser
    add_derive_parser(sub)

``analysis.cli`` is imported lazily inside the functions, so this module can be imported
by ``analysis.cli`` itself without an import cycle.
"""

from __future__ import annotations

import argparse
import shutil
from typing import Any

from .outputs import DERIVE_FILES, OutputDir, add_overwrite_option

__all__ = ["add_derive_parser", "run_derive"]


def add_derive_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``derive`` subcommand (``--out DIR`` required, ``--no-pdf``, ``--quiet``) to ``subparsers``.

    Parameters
    ----------
    subparsers
        The object returned by ``ArgumentParser.add_subparsers``.

    Returns
    -------
    argparse.ArgumentParser
        The new subparser (its ``func`` default is :func:`run_derive`).
    """
    p = subparsers.add_parser(
        "derive",
        help="derive the paper's equations with sympy; write derivations.tex, "
        "errata.json and derivations.pdf",
    )
    p.add_argument("--out", metavar="DIR", required=True, help="output directory (created if missing)")
    p.add_argument("--no-pdf", action="store_true", help="do not compile derivations.pdf")
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    add_overwrite_option(p)
    p.set_defaults(func=run_derive)
    return p


class _StepBar:
    """A tqdm bar on stderr over the steps of :func:`proofs.write_outputs` (every equation, every
    claim, the files, the PDF); the label of the step under way is shown after the bar.
    ``quiet`` disables it (nothing is written)."""

    def __init__(self, total: int, *, quiet: bool) -> None:
        from .progress import progress_bar

        self.bar = progress_bar(total, "derive", unit="step", enabled=not quiet)
        self.started = False

    def __call__(self, label: str) -> None:
        """A step starts: the previous one is done."""
        if self.started:
            self.bar.update()
        self.started = True
        self.bar.set_postfix_str(label, refresh=False)  # drawn with the next update, after the delay

    def close(self) -> None:
        if self.started:
            self.bar.update()
        self.bar.close()


def run_derive(args: argparse.Namespace) -> int:
    """Write the outputs of :func:`proofs.write_outputs` to ``args.out`` and print a summary.

    Returns
    -------
    int
        0 (the derivation itself is the product; differing equations are findings, not failures).

    Raises
    ------
    analysis.errors.OutputError
        If ``--out`` names an existing file, or a directory whose parent does not exist, or holds a
        file at an output name that is not an unchanged earlier output of ``derive`` (checked before
        the derivation and again before anything is moved into place; see :class:`analysis.outputs.OutputDir`).
    """
    import proofs
    from proofs import Verdict

    out = OutputDir("--out", args.out, "derive", overwrite=getattr(args, "overwrite", False))
    pdf = not args.no_pdf and shutil.which("pdflatex") is not None  # as proofs.write_outputs decides
    out.check(DERIVE_FILES if pdf else DERIVE_FILES[:2])
    bar = _StepBar(proofs.output_steps(pdf=not args.no_pdf), quiet=getattr(args, "quiet", False))
    try:
        with out as stage:
            result = proofs.write_outputs(stage, pdf=not args.no_pdf, progress=bar)
    finally:
        bar.close()
    report = result.report
    counts = {v: len(report.numbers(v)) for v in Verdict}
    differs = ", ".join(f"({n})" for n in report.numbers(Verdict.DIFFERS)) or "none"
    claim_counts: dict[str, int] = {}
    for claim in report.claims:
        claim_counts[claim.verdict.value] = claim_counts.get(claim.verdict.value, 0) + 1
    math_slips = report.numbers(Verdict.DIFFERS, "mathematical")
    notation = report.numbers(Verdict.DIFFERS, "notation")
    print(
        f"equations: {counts[Verdict.VERIFIED]} verified, {counts[Verdict.DIFFERS]} differ "
        f"({len(math_slips)} mathematical, {len(notation)} notation), {counts[Verdict.NOT_CHECKABLE]} not checkable"
    )
    print(f"differing equations: {differs}")
    print("mathematical errata: " + (", ".join(f"({n})" for n in math_slips) or "none")
          + "; notation slips: " + (", ".join(f"({n})" for n in notation) or "none"))
    print("claims: " + ", ".join(f"{n} {word}" for word, n in sorted(claim_counts.items())))
    print(f"wrote {out.path / result.tex.name} and {out.path / result.errata.name}")
    print(f"{result.pdf_message}" + (f": {out.path / result.pdf.name}" if result.pdf is not None else ""))
    return 0

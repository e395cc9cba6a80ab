"""``impswitch derive``: the symbolic derivations and errata of :mod:`proofs`.

Wiring (done in :mod:`analysis.cli`)::

    from .derive_cmd import add_derive_parser
    add_derive_parser(sub)

``analysis.cli`` is imported lazily inside the functions, so this module can be imported
by ``analysis.cli`` itself without an import cycle.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

__all__ = ["add_derive_parser", "run_derive"]


def add_derive_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``derive`` subcommand (``--out DIR`` required, ``--no-pdf``) to ``subparsers``.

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
    p.add_argument("--overwrite", "--force", dest="overwrite", action="store_true",
                   help="write through a symbolic link")
    p.set_defaults(func=run_derive)
    return p


def _check_out(value: str, overwrite: bool = False) -> Path:
    from .outputs import check_output_dir

    return check_output_dir("--out", value, overwrite=overwrite)


def run_derive(args: argparse.Namespace) -> int:
    """Write the outputs of :func:`proofs.write_outputs` to ``args.out`` and print a summary.

    Returns
    -------
    int
        0 (the derivation itself is the product; differing equations are findings, not failures).

    Raises
    ------
    analysis.cli.UsageError
        If ``--out`` names an existing file, or a directory whose parent does not exist.
    """
    import proofs
    from proofs import Verdict

    out = _check_out(args.out, getattr(args, "overwrite", False))
    result = proofs.write_outputs(out, pdf=not args.no_pdf)
    report = result.report
    counts = {v: len(report.numbers(v)) for v in Verdict}
    differs = ", ".join(f"({n})" for n in report.numbers(Verdict.DIFFERS)) or "none"
    claim_counts: dict[str, int] = {}
    for claim in report.claims:
        claim_counts[claim.verdict.value] = claim_counts.get(claim.verdict.value, 0) + 1
    print(
        f"equations: {counts[Verdict.VERIFIED]} verified, {counts[Verdict.DIFFERS]} differ, "
        f"{counts[Verdict.NOT_CHECKABLE]} not checkable"
    )
    print(f"differing equations: {differs}")
    print("claims: " + ", ".join(f"{n} {word}" for word, n in sorted(claim_counts.items())))
    print(f"wrote {result.tex} and {result.errata}")
    print(f"{result.pdf_message}" + (f": {result.pdf}" if result.pdf is not None else ""))
    return 0

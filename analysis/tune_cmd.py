"""``impswitch tune SPEC.toml``: parameters chosen for a spec, screened and certified (:mod:`analysis.tune`).

Wiring (done in :mod:`analysis.cli`)::

    from .tune_cmd import add_tune_parser
    add_tune_parser(sub)
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any

from .outputs import add_overwrite_option

if TYPE_CHECKING:
    from .tune import Candidate, TuneResult

__all__ = ["add_tune_parser", "run_tune", "format_result", "SCENARIO_FILE", "CERTIFICATE_FILE"]

SCENARIO_FILE, CERTIFICATE_FILE = "tuned.toml", "tuned.certificate.json"
"""The files ``--out`` gets when a candidate meets the spec."""


def add_tune_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``tune`` subcommand to ``subparsers``.

    ``impswitch tune SPEC.toml [--out DIR] [--workers N | --dask ADDRESS] [--json OUT|-] [--plot OUT.png]
    [--overwrite] [--quiet]``
    """
    p = subparsers.add_parser(
        "tune", help="choose impedance parameters meeting a spec (force bound, rate, contact loss, final force, "
        "settling) over an environment box: screened by simulation, certified and re-checked; exit 0 met, "
        "1 missed (the closest candidates), 3 not covered")
    p.add_argument("spec", metavar="SPEC.toml", help="the spec file (docs/guide/tune.md), or spec:NAME (shipped)")
    p.add_argument("--out", metavar="DIR", help=f"when the spec is met: write {SCENARIO_FILE} and "
                   f"{CERTIFICATE_FILE} to DIR (created if missing)")
    p.add_argument("--json", metavar="OUT", help="write the result (every certified candidate) to OUT ('-' for stdout)")
    p.add_argument("--plot", metavar="OUT.png", help="write the Pareto figure (certified force bound against "
                   "certified rate) to OUT (.png, .svg or .pdf)")
    executor = p.add_mutually_exclusive_group()
    executor.add_argument("--workers", type=int, metavar="N", help="screen and certify in N local processes")
    executor.add_argument("--dask", metavar="ADDRESS", help="screen and certify on the dask.distributed "
                          "scheduler at ADDRESS")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    add_overwrite_option(p)
    p.set_defaults(func=run_tune)
    return p


def _line(c: Candidate) -> str:
    v = c.values
    mass = f"M = {v['m_min']:.4g}" + (f"..{v['m_max']:.4g}" if v.get("m_max", v["m_min"]) > v["m_min"] else "")
    ff = f"ff = {v['feedforward']:.4g}" if "feedforward" in v else f"ff = {v['ff_min']:.4g}..{v['ff_max']:.4g}"
    fb = "none" if c.force_bound is None else f"{c.force_bound:.5g} N"
    rate = "none" if c.rate is None else f"{c.rate:.4g} 1/s"
    peak = c.screening["peak"]
    verdict = "meets the spec" if c.meets else "misses " + "; ".join(c.misses)
    return (f"  {c.label:11} {mass} kg, B_d = {v['damping']:.4g} N s/m, {ff} N: {c.status} ({c.kind}), "
            f"force bound {fb}, rate {rate}, simulated peak "
            f"{'n/a' if peak is None else f'{peak:.5g} N'}: {verdict}")


def format_result(result: TuneResult) -> str:
    """The candidates, section 2.4's design and the verdict, one line each."""
    lines = [f"screened {result.screened} candidates x {result.grid_points} runs in {result.screen_seconds:.3g} s "
             f"({result.rate_screened:.4g} candidates/s); certified {len(result.candidates)} + "
             f"{'1 (section 2.4)' if result.rules is not None else '0'} in {result.certify_seconds:.3g} s"]
    lines += [_line(c) for c in result.candidates]
    lines.append(_line(result.rules) if result.rules is not None else f"  {result.rules_note}")
    if result.rules is not None:
        lines.append(f"  (section 2.4: {result.rules_note})")
    word = {0: "met", 1: "missed", 3: "not covered"}[result.exit_code]
    lines.append(f"{word}: {result.reason}")
    return "\n".join(lines)


def run_tune(args: argparse.Namespace) -> int:
    """Load the spec, run :func:`analysis.tune.tune`, print the candidates, write the outputs.

    Returns
    -------
    int
        0 met (the scenario and its certificate in ``--out``), 1 missed, 3 not covered.

    Raises
    ------
    analysis.errors.UsageError, analysis.errors.OutputError, hybrid.ScenarioError
        Bad input (exit 2): a field of the spec, ``--workers``, ``--dask``, an output in the way.
    """
    from .errors import UsageError
    from .outputs import OutputDir, figure_format, file_outputs, write_json
    from .tune_spec import load_spec

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: expected an integer >= 1, got {args.workers}")
    if args.dask is not None and not args.dask.strip():
        raise UsageError("--dask: expected a scheduler address such as tcp://127.0.0.1:8786, got ''")
    if args.plot is not None:
        figure_format("--plot", args.plot)
    spec = load_spec(args.spec)
    outs = file_outputs("tune", args, ("--json", args.json), ("--plot", args.plot))
    out = None if args.out is None else OutputDir("--out", args.out, "tune", overwrite=args.overwrite)
    if out is not None:
        out.check([SCENARIO_FILE, CERTIFICATE_FILE])  # fail fast, before the work
    from .tune import tune

    say = None if args.quiet else (lambda line: print(f"impswitch tune: {line}", file=sys.stderr))
    try:
        result = tune(spec, workers=args.workers, dask=args.dask, progress=say)
    except (OSError, TimeoutError) as err:
        if args.dask is None:
            raise
        raise UsageError(f"--dask: expected a reachable dask scheduler, got '{args.dask}' ({err})") from err
    if args.json != "-":
        print(format_result(result))
    with outs:
        if args.json:
            write_json(result.to_dict(), outs.target("--json"))
        if args.plot:
            from .tune_figure import plot_pareto

            plot_pareto(result, outs.target("--plot"))
    if out is not None and result.chosen is not None:
        with out as stage:
            (stage / SCENARIO_FILE).write_text(result.scenario_toml(), encoding="utf-8")
            write_json(result.chosen.document, str(stage / CERTIFICATE_FILE))
        if args.json != "-":
            print(f"wrote {out.path / SCENARIO_FILE} and {out.path / CERTIFICATE_FILE} (check it: impswitch verify "
                  f"{out.path / CERTIFICATE_FILE} {out.path / SCENARIO_FILE})")
    elif out is not None and args.json != "-":
        print(f"nothing written to {out.path}: no candidate meets the spec")
    return result.exit_code

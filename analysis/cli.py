"""``impswitch``: the command line. The only module that knows argv, output files and exit codes.

Exit codes: 0 ok; 1 the check failed (a sliding regime was found, a run could not finish);
2 bad input (one line on stderr naming the field, no traceback).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from hybrid import (
    EventLimitError,
    HybridModelError,
    Scenario,
    ScenarioError,
    load_scenario,
    load_scenario_box,
    simulate,
)
from hybrid.errors import one_line

from .errors import OutputError, UsageError
from .examples_index import example_names, load_example
from .outputs import check_output_dir, check_output_file
from .tables import sliding_table, summary

__all__ = ["main"]

EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage block
        raise UsageError(f"{self.prog}: {message}")


def _scenario(arg: str) -> Scenario:
    if arg.startswith("example:"):
        return load_example(arg.removeprefix("example:"))
    return load_scenario(arg)


def _json_default(obj: Any) -> Any:
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _clean(obj: Any) -> Any:
    """Replace non-finite floats by None so that the output is strict JSON."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    return obj


def _write_json(doc: dict, target: str) -> None:
    text = json.dumps(_clean(doc), indent=2, default=_json_default, allow_nan=False) + "\n"
    if target == "-":
        sys.stdout.write(text)
    else:
        Path(target).write_text(text, encoding="utf-8")


def _out_path(field: str, value: str | None, kind: str = "json", overwrite: bool = False) -> None:
    """Refuse unsafe output paths (see :mod:`analysis.outputs`)."""
    check_output_file(field, value, kind, overwrite=overwrite)


def _add_overwrite(p: argparse.ArgumentParser, *, force_alias: bool = True) -> None:
    names = ("--overwrite", "--force") if force_alias else ("--overwrite",)
    p.add_argument(*names, dest="overwrite", action="store_true",
                   help="replace an existing file that is not an earlier output of this command")


def _cmd_simulate(args: argparse.Namespace) -> int:
    _out_path("--json", args.json, "json", args.overwrite)
    _out_path("--plot", args.plot, "png", args.overwrite)
    scenario = _scenario(args.scenario)
    traj = simulate(scenario)
    if args.json != "-":
        print(summary(traj))
    if args.json:
        _write_json(traj.to_dict(), args.json)
    if args.plot:
        from .plotting import plot_trajectory

        plot_trajectory(traj, args.plot)
    return EXIT_OK


def _cmd_sliding(args: argparse.Namespace) -> int:
    _out_path("--json", args.json, "json", args.overwrite)
    scenario = _scenario(args.scenario)
    traj = simulate(scenario)
    if args.json != "-":
        if scenario.stiffness_law:
            print("note: law (52) needs K_e and is analysis only: a real controller cannot run it")
        print(sliding_table(traj))
        disagree = [e for e in traj.events if e.predicted_sliding is not None
                    and e.predicted_sliding != e.filippov_sliding]
        if disagree:
            print(f"analytic and Filippov verdicts DISAGREE at {len(disagree)} instants")
        else:
            print("analytic and Filippov verdicts agree at every instant")
        print(summary(traj))
    if args.json:
        _write_json(traj.to_dict(), args.json)
    return EXIT_CHECK_FAILED if traj.sliding is not None else EXIT_OK


def _cmd_certify(args: argparse.Namespace) -> int:
    _out_path("--json", args.json, "json", args.overwrite)
    if args.sectors < 4 or args.sectors % 4:
        raise UsageError(f"--sectors: expected a multiple of 4 (>= 4), got {args.sectors}")
    if args.scenario.startswith("example:"):
        from .examples_index import example_path

        scenario, box = load_scenario_box(example_path(args.scenario.removeprefix("example:")))
    else:
        scenario, box = load_scenario_box(args.scenario)
    from proofs import certify

    cert = certify(scenario, box, sectors=args.sectors)
    if args.json != "-":
        print(cert.summary)
    if args.json:
        _write_json(cert.document, args.json)
    return EXIT_OK if cert.certified else EXIT_CHECK_FAILED


def _cmd_reproduce(args: argparse.Namespace) -> int:
    out = check_output_dir("--out", args.out, overwrite=args.overwrite)
    from .report import reproduce

    rep = reproduce(out, quick=args.quick, pdf=not args.no_pdf, noise=_noise_study())
    counts = {v: sum(c.verdict == v for c in rep.claims) for v in ("confirmed", "contradicted", "refined")}
    print(f"claims: {counts['confirmed']} confirmed, {counts['contradicted']} contradicted, "
          f"{counts['refined']} refined; {len(rep.figures)} figures")
    print(f"wrote {out / 'report.html'} and {out / 'report.md'}")
    return EXIT_OK


def _noise_study():
    try:
        from .noise_study import noise_study
    except ImportError:  # the sampled-data engine is not part of this installation
        return None
    return noise_study


def _cmd_examples(args: argparse.Namespace) -> int:
    for name in example_names():
        print(f"example:{name}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="impswitch", description="Impedance control with switched parameters.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("simulate", help="exact event-driven simulation of a scenario")
    p.add_argument("scenario", help="scenario TOML file, or example:NAME")
    p.add_argument("--json", metavar="OUT", help="write the JSON result to OUT ('-' for stdout)")
    p.add_argument("--plot", metavar="OUT.png", help="write a figure")
    _add_overwrite(p)
    p.set_defaults(func=_cmd_simulate)
    p = sub.add_parser("sliding", help="sliding-regime check: exit 1 when a sliding regime occurs")
    p.add_argument("scenario", help="scenario TOML file, or example:NAME")
    p.add_argument("--json", metavar="OUT", help="write the JSON result to OUT ('-' for stdout)")
    _add_overwrite(p)
    p.set_defaults(func=_cmd_sliding)
    from .arm_cmd import add_arm_parser
    from .derive_cmd import add_derive_parser
    from .design_cmd import add_design_parser
    from .sweep_cmd import add_sweep_parser

    add_derive_parser(sub)
    add_design_parser(sub)
    add_arm_parser(sub)
    add_sweep_parser(sub)
    p = sub.add_parser("certify", help="stability certificate by LMI search, exactly re-verified: "
                       "exit 0 certified, 1 not certified")
    p.add_argument("scenario", help="scenario TOML file (environment stiffness/damping may be intervals "
                   "[lo, hi]), or example:NAME")
    p.add_argument("--sectors", type=int, default=32, metavar="N", help="number of sectors (multiple of 4)")
    p.add_argument("--json", metavar="OUT", help="write the certificate to OUT ('-' for stdout)")
    _add_overwrite(p)
    p.set_defaults(func=_cmd_certify)
    p = sub.add_parser("reproduce", help="run every study of the paper and write the report")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory (created if missing)")
    p.add_argument("--quick", action="store_true", help="a fast subset (no PDF, 8 sectors, fewer runs)")
    p.add_argument("--no-pdf", action="store_true", help="do not compile the derivations PDF")
    _add_overwrite(p)
    p.set_defaults(func=_cmd_reproduce)
    p = sub.add_parser("examples", help="list the embedded example scenarios")
    p.set_defaults(func=_cmd_examples)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``impswitch`` with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    try:
        args = build_parser().parse_args(list(sys.argv[1:] if argv is None else argv))
        return int(args.func(args))
    except (UsageError, OutputError, ScenarioError) as err:
        print(one_line(f"impswitch: error: {err}"), file=sys.stderr)
        return EXIT_BAD_INPUT
    except (EventLimitError, HybridModelError) as err:
        print(one_line(f"impswitch: run failed: {err}"), file=sys.stderr)
        return EXIT_CHECK_FAILED
    except OSError as err:
        print(one_line(f"impswitch: error: {err.filename or ''}: {err.strerror}"), file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

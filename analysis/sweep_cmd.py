"""``impswitch sweep``: parameter sweeps over a base scenario (:mod:`analysis.sweep`).

Wiring (done in :mod:`analysis.cli`)::

    from .sweep_cmd import add_sweep_parser
    add_sweep_parser(sub)

``analysis.cli`` is not imported here, so this module can be imported by ``analysis.cli``
itself without an import cycle.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from hybrid.scenario import load_scenario

from .errors import UsageError
from .outputs import OutputDir, add_overwrite_option
from .sweep import CERTIFIED_CHUNK_SIZE, CHUNK_SIZE, DEFAULT_METRICS, METRICS, parse_vary, sweep

__all__ = ["add_sweep_parser", "run_sweep"]


def add_sweep_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``sweep`` subcommand to ``subparsers``.

    ``impswitch sweep BASE.toml --vary KEY=START:STOP:NUM[:log] [--vary ...] [--metric NAME ...]
    [--workers N | --dask ADDRESS] [--chunk-size N] [--sectors N] [--quiet] [--overwrite] --out DIR``

    Parameters
    ----------
    subparsers
        The object returned by ``ArgumentParser.add_subparsers``.

    Returns
    -------
    argparse.ArgumentParser
        The new subparser (its ``func`` default is :func:`run_sweep`).
    """
    p = subparsers.add_parser(
        "sweep",
        help="sweep parameters of a scenario over linear or log-spaced grids with the batched exact engine; write "
        "sweep.csv and one heatmap PNG per metric",
    )
    p.add_argument("scenario", help="base scenario TOML file, or example:NAME")
    p.add_argument("--vary", action="append", metavar="KEY=START:STOP:NUM[:log]", required=True,
                   help="a dotted key of the scenario (e.g. switching.feedforward.max) over "
                   "numpy.linspace(START, STOP, NUM), or with :log over numpy.geomspace(START, STOP, NUM) "
                   "(e.g. environment.stiffness=1e3:1e7:5:log); repeat for more axes (heatmaps over the first two)")
    p.add_argument("--metric", action="append", choices=list(METRICS), metavar="NAME",
                   help=f"a metric to compute, repeatable: {', '.join(METRICS)} "
                   f"(default: {', '.join(DEFAULT_METRICS)})")
    executor = p.add_mutually_exclusive_group()
    executor.add_argument("--workers", type=int, metavar="N", help="run the chunks in N local processes")
    executor.add_argument("--dask", metavar="ADDRESS", help="run the chunks on the dask.distributed scheduler at "
                          "ADDRESS (e.g. tcp://127.0.0.1:8786)")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N",
                   help=f"grid points per chunk (default {CHUNK_SIZE}, {CERTIFIED_CHUNK_SIZE} with certified_rate; "
                   "results do not depend on it)")
    p.add_argument("--sectors", type=int, default=16, metavar="N",
                   help="sectors of the certificates of certified_rate (a multiple of 4; default 16; impswitch "
                   "certify uses 40: more sectors certify a higher rate, and cost more)")
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory (created if missing)")
    add_overwrite_option(p)
    p.set_defaults(func=run_sweep)
    return p


def _scenario(arg: str) -> Any:
    if arg.startswith("example:"):
        from .examples_index import load_example

        return load_example(arg.removeprefix("example:"))
    return load_scenario(arg)


def run_sweep(args: argparse.Namespace) -> int:
    """Run the sweep of ``args``; write ``DIR/sweep.csv`` and ``DIR/<metric>.png``.

    The files are written in a staging directory and moved into ``DIR`` only when each one is new
    or an unchanged earlier output of ``sweep`` (:class:`analysis.outputs.OutputDir`); the names are
    checked before the sweep too.

    Returns
    -------
    int
        0 (rows that are invalid or failed are recorded with their reason, not errors).

    Raises
    ------
    analysis.errors.UsageError
        On a bad ``--vary``, ``--metric``, ``--workers``, ``--chunk-size``, ``--sectors`` or
        ``--dask`` (exit 2), or an unsupported base scenario.
    analysis.errors.OutputError
        If ``--out`` is not a directory, or a file in the way is not an unchanged earlier output of
        ``sweep`` (exit 2; nothing is written).
    hybrid.ScenarioError
        If the base scenario is invalid (exit 2).
    """
    out = OutputDir("--out", args.out, "sweep", overwrite=args.overwrite)
    metrics = tuple(dict.fromkeys(args.metric or DEFAULT_METRICS))
    out.check(["sweep.csv", *(f"{m}.png" for m in metrics)])  # fail fast: again before anything is moved
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: expected an integer >= 1, got {args.workers}")
    if args.chunk_size is not None and args.chunk_size < 1:
        raise UsageError(f"--chunk-size: expected an integer >= 1, got {args.chunk_size}")
    from proofs.certificates.checkers.exact import DEFAULT_SECTORS, MAX_SECTORS

    if args.sectors < 4 or args.sectors % 4 or args.sectors > MAX_SECTORS:
        raise UsageError(f"--sectors: expected a multiple of 4 from 4 to {MAX_SECTORS} (what impswitch verify "
                         f"re-checks), got {args.sectors}")
    if args.dask is not None and not args.dask.strip():
        raise UsageError("--dask: expected a scheduler address such as tcp://127.0.0.1:8786, got ''")
    base = _scenario(args.scenario)
    doc = base.to_dict()
    try:
        axes = [parse_vary(text, doc) for text in args.vary]
    except ValueError as err:
        raise UsageError(str(err)) from err
    try:
        result = sweep(base, axes, metrics=metrics, workers=args.workers, dask=args.dask,
                       chunk_size=args.chunk_size, sectors=args.sectors, progress=not args.quiet,
                       name=args.scenario if args.scenario.startswith("example:") else Path(args.scenario).name)
    except (OSError, TimeoutError) as err:
        if args.dask is None:
            raise
        raise UsageError(f"--dask: expected a reachable dask scheduler, got '{args.dask}' ({err})") from err
    except ValueError as err:
        raise UsageError(f"{args.scenario}: {err}" if str(err).startswith("scenarios[0]") else str(err)) from err
    with out as stage:
        result.write_csv(stage / "sweep.csv")
        result.write_heatmaps(stage)
    counts: dict[str, int] = {}
    for status in result.status:
        word = status.split(":", 1)[0]
        counts[word] = counts.get(word, 0) + 1
    summary = ", ".join(f"{n} {word}" for word, n in sorted(counts.items()))
    print(f"{len(result.status)} parameter sets ({summary}) in {result.seconds:.2f} s")
    if "certified_rate" in metrics:
        compared = ("so certify's rate of the same scenario is higher" if args.sectors < DEFAULT_SECTORS else
                    "as many as certify's" if args.sectors == DEFAULT_SECTORS else
                    "so certify's rate of the same scenario is lower")
        print(f"certified_rate: certificates of {args.sectors} sectors (--sectors); impswitch certify uses "
              f"{DEFAULT_SECTORS} by default, and more sectors certify a higher rate (closer to the exact one): "
              f"{compared}")
    print(f"wrote {out.path / 'sweep.csv'} and {len(metrics)} heatmap(s) in {out.path}")
    return 0

"""Benchmark: the 101 x 51 feedforward sweep of ``impswitch sweep``, serial, 2 local processes, dask.

The grid of Fig. 9 / Fig. 13 (``switching.feedforward.max`` 1000..2000 N x ``switching.feedforward.min``
500..1000 N, law (56) with sliding allowed, from the Fig. 9b scenario), all four default metrics
(first peak, sliding time, exact settling time, final force error), written as ``sweep.csv`` and 4
heatmaps, run through the command-line entry point three ways: serially, with ``--workers 2`` and on a
``dask.distributed.LocalCluster(n_workers=2, processes=True)``. The baseline is the serial run measured
in the same process; the CSV bytes of the three runs must be identical. For reference, the cost of the
same grid by a loop of ``hybrid.simulate`` is extrapolated from 300 points.

Prints one JSON object.

Usage (from the repository root)::

    python benchmarks/bench_sweep.py
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import timed  # noqa: E402

from analysis.sweep import parse_vary, sweep
from analysis.sweep_cmd import add_sweep_parser
from hybrid import Scenario, load_scenario, simulate

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "examples" / "fig09b_ffmax1200.toml"
VARY = ["switching.feedforward.max=1000:2000:101", "switching.feedforward.min=500:1000:51"]


def run(out: Path, *executor: str) -> float:
    parser = argparse.ArgumentParser(prog="impswitch")
    add_sweep_parser(parser.add_subparsers(dest="command", required=True))
    argv = ["sweep", str(BASE), *[a for v in VARY for a in ("--vary", v)], "--quiet", *executor, "--out", str(out)]
    args = parser.parse_args(argv)
    start = time.perf_counter()
    assert args.func(args) == 0
    return time.perf_counter() - start


def loop_estimate(points: int = 300) -> float:
    """Seconds for the whole grid by a loop of ``simulate`` (from ``points`` random grid points)."""
    base = load_scenario(BASE)
    law = base.feedforward_law
    rng = np.random.default_rng(0)
    grid = [(a, b) for a in np.linspace(1000, 2000, 101) for b in np.linspace(500, 1000, 51)]
    sample = [grid[k] for k in rng.choice(len(grid), points, replace=False)]
    start = time.perf_counter()
    for ff_max, ff_min in sample:
        traj = simulate(Scenario(base.impedance, base.environment, (type(law)(ff_min, ff_max, law.sliding),),
                                 base.duration))
        _ = traj.peaks
    return (time.perf_counter() - start) / points * len(grid)


def compute_only(**executor) -> float:
    """The library call alone (grid, scenarios, batched runs, metrics): no CSV, no heatmaps; the
    median of 3 runs with its range."""
    base = load_scenario(BASE)
    doc = base.to_dict()
    axes = [parse_vary(v, doc) for v in VARY]
    return timed(lambda: sweep(base, axes, progress=False, **executor), 3, warmup=0)


def main() -> None:
    from distributed import Client, LocalCluster

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        run(tmp / "warm")  # imports, matplotlib fonts
        serial = run(tmp / "serial")
        workers = run(tmp / "workers", "--workers", "2")
        start = time.perf_counter()
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            cluster_start = time.perf_counter() - start
            dask = run(tmp / "dask", "--dask", cluster.scheduler_address)
            dask_again = run(tmp / "dask2", "--dask", cluster.scheduler_address)
            with Client(cluster.scheduler_address) as client:
                compute_dask = compute_only(dask=client)
        compute_serial, compute_workers = compute_only(), compute_only(workers=2)
        csv = {name: (tmp / name / "sweep.csv").read_bytes() for name in ("serial", "workers", "dask", "dask2")}
        rows = csv["serial"].decode().count("\n") - 1
        statuses = [line.rsplit(",", 1)[-1] for line in csv["serial"].decode().splitlines()[1:]]
    out = {
        "grid": "switching.feedforward.max 1000:2000:101 x switching.feedforward.min 500:1000:51",
        "points": rows,
        "ok_rows": sum(s == "ok" for s in statuses),
        "metrics": ["first_peak", "sliding_time", "settling_time", "final_force_error"],
        "compute_only_serial_s": compute_serial,
        "compute_only_workers_2_s": compute_workers,
        "compute_only_dask_2_s": compute_dask,
        "compute_only_ratio_serial_over_workers_2": compute_serial["median"] / compute_workers["median"],
        "compute_only_ratio_serial_over_dask": compute_serial["median"] / compute_dask["median"],
        "end_to_end": "impswitch sweep ... --out DIR: load, grid, runs, metrics, sweep.csv and 4 heatmap PNGs",
        "serial_s": serial,
        "workers_2_s": workers,
        "dask_localcluster_2_s": dask,
        "dask_localcluster_2_second_run_s": dask_again,
        "dask_cluster_start_s": cluster_start,
        "ratio_serial_over_workers_2": serial / workers,
        "ratio_serial_over_dask": serial / dask,
        "points_per_second_serial": rows / serial,
        "points_per_second_workers_2": rows / workers,
        "identical_csv_bytes": len(set(csv.values())) == 1,
        "loop_of_simulate_estimate_s": loop_estimate(),
        "loop_of_simulate_estimate_note": "hybrid.simulate and its peaks only, no other metric, no output",
        "machine_load_average_1min": os.getloadavg()[0],
    }
    out["ratio_loop_of_simulate_over_compute_only_serial"] = (out["loop_of_simulate_estimate_s"]
                                                              / compute_serial["median"])
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

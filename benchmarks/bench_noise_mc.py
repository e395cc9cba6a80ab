"""The Fig. 8 Monte Carlo: 100 noise seeds x 0.5 s x 1 MHz (ADXL330 z, 1 MHz bandwidth), m 10/20 kg.

Prints one JSON object:

* ``mc_seconds``: the wall time of `noise_monte_carlo` (the compiled stepper, `numba.prange` over the
  seeds), noise generation included, the median of ``--repeat`` warm runs with their range (all runs listed, with the
  process's CPU time), against the target of 2 s on 2 cores (``meets_target``);
* ``noise_seconds_serial``: the noise generation alone, drawn in the Monte Carlo's chunks on one
  thread (the Monte Carlo draws on one thread, overlapped with the kernel), and
  ``noise_seconds_parallel`` on one thread per numba thread;
* ``first_call``: the compile cost, in fresh processes: with an empty `NUMBA_CACHE_DIR` (cold: the
  compilation) and again with that cache filled (warm: loading it), first call minus second call of
  `simulate_sampled` (+ peaks, dense output) and of `noise_monte_carlo`;
* two baselines measured in the same run: ``baseline_numpy``, a hand-written copy of the loop that
  `noise_monte_carlo` was before the compiled stepper (numpy, vectorised over the seeds, the exact
  ZOH step of scipy's expm, in contact only; its first peak is compared), and
  ``baseline_simulate_sampled``, `simulate_sampled` one seed at a time (3 measured, extrapolated);
* the machine's load (the figures are wall times on a possibly shared machine).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.linalg import expm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hybrid import Environment, Impedance, MassSwitching, Scenario  # noqa: E402
from hybrid.noise import AccelerometerNoise  # noqa: E402
from hybrid.sampled import (  # noqa: E402
    MC_BLOCK,
    MC_CHUNK_BLOCKS,
    MC_NOISE_BYTES,
    Sampling,
    noise_monte_carlo,
    simulate_sampled,
)

TARGET_SECONDS = 2.0
SEEDS = 100


def scenario(duration: float = 0.5) -> Scenario:
    """Fig. 8: M_d 10/20 kg, B_d = 10, ff = 1000, K_e = 1e5, B_e = 10, robot 10 kg, 1 MHz, z noise at 1 MHz."""
    base = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                    (MassSwitching(10.0, 20.0),), duration)
    return replace(base, sampling=Sampling(1.0e6, 10.0), noise=AccelerometerNoise("z", 1.0e6, 0))


def first_peaks(t: np.ndarray, force: np.ndarray) -> np.ndarray:
    """The largest force of each run up to 0.06 s (the first peak)."""
    return force[:, t <= 0.06].max(axis=1)


def noise_draws(seeds: list[int], n: int, rms: float, threads: int) -> float:
    """Seconds to draw every seed's stream in the Monte Carlo's chunks, on ``threads`` threads."""
    chunk = MC_BLOCK * max(1, min(MC_CHUNK_BLOCKS, MC_NOISE_BYTES // (2 * 8 * len(seeds) * MC_BLOCK)))
    gens = [np.random.default_rng(s) for s in seeds]
    noise = np.empty((len(seeds), chunk))
    parts = [range(i * len(seeds) // threads, (i + 1) * len(seeds) // threads) for i in range(threads)]

    def draw(rows: range, size: int) -> None:
        for j in rows:
            gens[j].standard_normal(size, out=noise[j, :size])
            noise[j, :size] *= rms

    start = time.perf_counter()
    with ThreadPoolExecutor(threads) as pool:
        for c in range(0, n, chunk):
            for done in [pool.submit(draw, rows, min(n, c + chunk) - c) for rows in parts]:
                done.result()
    return time.perf_counter() - start


def numpy_baseline(sc: Scenario, seeds: list[int], record_every: int) -> tuple[float, np.ndarray, np.ndarray]:
    """The loop of `noise_monte_carlo` before the compiled stepper (in contact only, no interval check):
    numpy over the seeds, law (39), command (12), force (14), the ZOH step ``Phi z + Gamma tau``."""
    start = time.perf_counter()
    env, imp, sm = sc.environment, sc.impedance, sc.sampling
    ke, be, mr, bd = env.stiffness, env.damping, sm.robot_mass, imp.damping
    law = sc.mass_law
    n = round(sc.duration * sm.rate)
    h = 1.0 / sm.rate
    e = expm(np.array([[0.0, h, 0.0], [-ke / mr * h, -be / mr * h, h / mr], [0.0, 0.0, 0.0]]))
    p00, p01, p10, p11, g0, g1 = e[0, 0], e[0, 1], e[1, 0], e[1, 1], e[0, 2], e[1, 2]
    n_s = len(seeds)
    y, v, tau = np.zeros(n_s), np.zeros(n_s), np.zeros(n_s)
    M = np.full(n_s, law.m_min)
    ff = imp.feedforward
    gens = [np.random.default_rng(s) for s in seeds]
    rms = sc.noise.rms
    rec_y, rec_v = np.empty(((n - 1) // record_every + 1, n_s)), np.empty(((n - 1) // record_every + 1, n_s))
    Z = np.empty((MC_BLOCK, n_s))
    for c in range(0, n, MC_BLOCK):
        size = min(n, c + MC_BLOCK) - c
        for j, g in enumerate(gens):
            Z[:size, j] = g.standard_normal(size)
        Z[:size] *= rms
        for j in range(size):
            k = c + j
            f = ke * y + be * v
            am = (tau - f) / mr + Z[j]
            if k:
                prod = v * am
                M = np.where(prod > 0.0, law.m_max, np.where(prod < 0.0, law.m_min, M))
            tau = mr * ((ff - f - bd * v) / M) + f
            if k % record_every == 0:
                rec_y[k // record_every], rec_v[k // record_every] = y, v
            y, v = p00 * y + p01 * v + g0 * tau, p10 * y + p11 * v + g1 * tau
    t = np.arange(0, n, record_every) / sm.rate
    return time.perf_counter() - start, t, (ke * rec_y + be * rec_v).T


def compile_probe() -> None:
    """In this (fresh) process: first and second calls of the sampled entry points, as JSON."""
    sc = scenario(0.01)
    out = {}
    for name, call in (("simulate_sampled", lambda: _simulate_all(sc)),
                       ("noise_monte_carlo", lambda: noise_monte_carlo(sc, [0, 1]))):
        t0 = time.perf_counter()
        call()
        t1 = time.perf_counter()
        call()
        t2 = time.perf_counter()
        out[name] = {"first_s": t1 - t0, "second_s": t2 - t1, "first_call_cost_s": (t1 - t0) - (t2 - t1)}
    print(json.dumps(out))


def _simulate_all(sc: Scenario) -> None:
    tr = simulate_sampled(sc)
    _ = tr.peaks
    tr.sample(tr.sample_times[:10] + 1e-7)


def first_call_costs() -> dict:
    """The compile cost (empty cache) and the cache-load cost (filled cache), each in a fresh process."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(ROOT)}
        for label in ("cold_compile", "warm_cache_load"):
            start = time.perf_counter()
            proc = subprocess.run([sys.executable, __file__, "--compile-probe"], env=env, capture_output=True,
                                  text=True, check=True)
            out[label] = {**json.loads(proc.stdout.strip().splitlines()[-1]),
                          "process_seconds": time.perf_counter() - start}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3,
                        help="warm runs of the Monte Carlo (median and range reported)")
    parser.add_argument("--compile-probe", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.compile_probe:
        compile_probe()
        return
    import numba

    load_before = os.getloadavg()[0]
    sc = scenario()
    seeds = list(range(SEEDS))
    n = 500_000
    first = first_call_costs()
    t0 = time.perf_counter()
    noise_monte_carlo(scenario(0.01), [0, 1])  # this process's first call: the cache load
    in_process_first = time.perf_counter() - t0
    runs, cpus = [], []
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        mc = noise_monte_carlo(sc, seeds, record_every=1000)
        runs.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    best = statistics.median(runs)  # the median (the machine may be shared); the range is reported beside it
    peak_rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # the Monte Carlo's, before the baselines
    threads = numba.get_num_threads()
    noise_par = noise_draws(seeds, n, sc.noise.rms, max(1, min(threads, len(seeds))))
    noise_ser = noise_draws(seeds, n, sc.noise.rms, 1)
    base_s, base_t, base_force = numpy_baseline(sc, seeds, 1000)
    few = 3
    t0 = time.perf_counter()
    for s in range(few):
        simulate_sampled(replace(sc, noise=AccelerometerNoise("z", 1.0e6, s)))
    looped = (time.perf_counter() - t0) / few * len(seeds)
    peaks = first_peaks(mc.t, mc.force)
    base_peaks = first_peaks(base_t, base_force)
    print(json.dumps({
        "case": "Fig. 8: m 10/20 kg, robot 10 kg, 1 MHz sampling, ADXL330 z noise at 1 MHz bandwidth",
        "seeds": len(seeds), "duration_s": 0.5, "samples_per_seed": n,
        "mc_seconds": best, "mc_seconds_min_max": [min(runs), max(runs)],
        "mc_seconds_runs": runs, "ns_per_sample_step": best / (len(seeds) * n) * 1e9,
        "mc_cpu_seconds_runs": cpus, "peak_rss_mb_after_mc": peak_rss_mb,
        "target_seconds": TARGET_SECONDS, "meets_target": best <= TARGET_SECONDS,
        "noise_included_in_mc_seconds": True,
        "noise_seconds_serial": noise_ser, "noise_seconds_parallel": noise_par,
        "first_call": {**first, "this_process_first_call_s": in_process_first,
                       "note": "first_call_cost_s = first call - second call in a fresh process; cold_compile "
                               "with an empty NUMBA_CACHE_DIR, warm_cache_load with the cache it filled"},
        "baseline_numpy": {"what": "hand-written copy of the pre-kernel noise_monte_carlo loop (numpy vectorised "
                                   "over the seeds, scipy expm ZOH step, contact only, no interval checks)",
                           "seconds": base_s, "ratio_over_mc": base_s / best,
                           "first_peak_max_relative_difference": float(np.max(np.abs(base_peaks - peaks) / peaks))},
        "baseline_simulate_sampled": {"what": f"simulate_sampled one seed at a time ({few} measured, extrapolated "
                                              f"to {len(seeds)}; the same kernel, one thread, plus its summaries)",
                                      "seconds_extrapolated": looped, "ratio_over_mc": looped / best},
        "first_peak_mean_N": float(peaks.mean()),
        "numba_threads": threads, "threading_layer": numba.threading_layer(), "cpu_count": os.cpu_count(),
        "machine_load_average_1min": {"before": load_before, "after": os.getloadavg()[0]},
    }, indent=2))


if __name__ == "__main__":
    main()

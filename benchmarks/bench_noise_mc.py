"""The Fig. 8 Monte Carlo: 100 noise seeds x 0.5 s x 1 MHz (ADXL330 z, 1 MHz bandwidth), m 10/20 kg.

Prints one JSON object: the wall time of `noise_monte_carlo` vectorised over the seeds (target
<= 30 s), and as a baseline measured in the same run the time of `simulate_sampled` for a few
seeds, extrapolated to 100 (the ratio is the gain of vectorising over seeds).
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hybrid import Environment, Impedance, MassSwitching, Scenario  # noqa: E402
from hybrid.noise import AccelerometerNoise  # noqa: E402
from hybrid.sampled import Sampling, noise_monte_carlo, simulate_sampled  # noqa: E402


def main() -> None:
    base = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                    (MassSwitching(10.0, 20.0),), 0.5)
    sc = replace(base, sampling=Sampling(1.0e6, 10.0), noise=AccelerometerNoise("z", 1.0e6, 0))
    seeds = list(range(100))
    t0 = time.perf_counter()
    mc = noise_monte_carlo(sc, seeds, record_every=1000)
    vectorised = time.perf_counter() - t0
    few = 3
    t0 = time.perf_counter()
    for s in range(few):
        simulate_sampled(replace(sc, noise=AccelerometerNoise("z", 1.0e6, s)))
    looped = (time.perf_counter() - t0) / few * len(seeds)
    print(json.dumps({
        "case": "Fig. 8: m 10/20 kg, robot 10 kg, 1 MHz sampling, ADXL330 z noise at 1 MHz bandwidth",
        "seeds": len(seeds), "duration_s": 0.5, "samples_per_seed": 500_000,
        "vectorised_seconds": vectorised, "target_seconds": 30.0, "meets_target": vectorised <= 30.0,
        "baseline": f"simulate_sampled one seed at a time ({few} measured, extrapolated to {len(seeds)})",
        "baseline_seconds_extrapolated": looped, "ratio_baseline_over_vectorised": looped / vectorised,
        "first_peak_mean_N": float(mc.force[:, mc.t <= 0.06].max(axis=1).mean()),
        "machine_load_average_1min": os.getloadavg()[0],
    }, indent=2))


if __name__ == "__main__":
    main()

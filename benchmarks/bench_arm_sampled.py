"""The arm as deployed (P15 section 1): the sampled loop of eq. (14) on Panda and UR5 at 1 kHz and 10 kHz.

For each robot (``examples/arm_panda_1khz.toml``, ``examples/arm_ur5_1khz.toml``: law (39), the
accelerometer noise of eq. (49)) and each rate, the Pinocchio run (:func:`hybrid.arm.simulate_arm_sampled`)
against the 1-DOF sampled loop (:func:`hybrid.simulate_sampled`, ``robot_mass = lambda(q0)``): the
first peak's force and time, the forces at the samples, the settling time, the spread of
``lambda(q)`` over the run (the tolerance); MuJoCo at the same controller rate (time step 1e-5 s)
against the Pinocchio run (peak forces); and the wall time of each per simulated second, with the
1-DOF loop as the baseline (ratio in the same run).

    python benchmarks/bench_arm_sampled.py
"""

from __future__ import annotations

import sys
import time
import tomllib
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import seconds, summary, write_results  # noqa: E402

ROBOTS = ("panda", "ur5")
RATES = (1000.0, 10000.0)


def main() -> None:
    from hybrid import example_path, simulate_sampled
    from hybrid.arm import (
        MujocoSettings,
        arm_task_from_dict,
        check_sampled_decoupling,
        compare_mujoco,
        simulate_arm_sampled,
        simulate_mujoco,
    )

    warnings.simplefilter("ignore")
    rows, doc = {}, []
    for robot in ROBOTS:
        for rate in RATES:
            data = tomllib.loads(example_path(f"arm_{robot}_1khz").read_text(encoding="utf-8"))
            data["simulation"]["sample_rate"] = rate
            task = arm_task_from_dict(data)
            T = task.scenario.duration
            start = time.perf_counter()
            ref = simulate_sampled(task.scenario)
            t_ref = time.perf_counter() - start
            run = simulate_arm_sampled(task)
            rep = check_sampled_decoupling(run, reference=ref)
            start = time.perf_counter()
            mj = simulate_mujoco(task, MujocoSettings(timestep=1.0e-5))
            t_mj = time.perf_counter() - start
            cmp = compare_mujoco(run, mj)
            key = f"{robot}_{rate:g}Hz"
            rows[key] = {**rep.to_dict(), "first_peak_force": run.peaks[0].force,
                         "reference_first_peak_force": ref.peaks[0].force, "mujoco_peak_error": cmp.peak_error,
                         "mujoco_peak_tolerance": cmp.peak_tolerance, "mujoco_passed": cmp.passed,
                         "arm_s_per_simulated_s": run.wall_time / T, "mujoco_s_per_simulated_s": t_mj / T,
                         "one_dof_s_per_simulated_s": t_ref / T, "arm_over_one_dof": run.wall_time / t_ref,
                         "arm_wall_s": summary([run.wall_time]), "mujoco_wall_s": summary([t_mj]),
                         "one_dof_wall_s": summary([t_ref])}
            r = rows[key]
            print(f"{key}: first peak {r['first_peak_force']:.5g} N (1-DOF {r['reference_first_peak_force']:.5g}), "
                  f"errors: first peak {r['first_peak_force_error']:.2e}, forces {r['force_error']:.2e} "
                  f"(tolerance {r['tolerance']:.3g}), MuJoCo peaks {r['mujoco_peak_error']:.2e}; "
                  f"{r['arm_s_per_simulated_s']:.3g} s/s", file=sys.stderr)
            label = f"{robot}, {rate / 1000:g} kHz"
            doc += [(f"{label}: first peak, arm / 1-DOF sampled loop [N]",
                     f"{r['first_peak_force']:.5g} / {r['reference_first_peak_force']:.5g}"),
                    (f"{label}: relative difference, first peak; forces at the samples (tolerance: lambda spread)",
                     f"{r['first_peak_force_error']:.2e}; {r['force_error']:.2e} ({r['tolerance']:.3g})"),
                    (f"{label}: first peak time difference; settling time difference",
                     f"{r['first_peak_time_error'] * 1e6:.3g} µs; {r['settling_error'] * 1e6:.3g} µs"),
                    (f"{label}: MuJoCo peaks against the arm (tolerance {r['mujoco_peak_tolerance']:g})",
                     f"{r['mujoco_peak_error']:.2e}"),
                    (f"{label}: wall time of the arm run (Pinocchio, {T:g} s simulated)", seconds(r["arm_wall_s"])),
                    (f"{label}: s per simulated s, arm (Pinocchio) / MuJoCo / 1-DOF loop",
                     f"{r['arm_s_per_simulated_s']:.3g} / {r['mujoco_s_per_simulated_s']:.3g} / "
                     f"{r['one_dof_s_per_simulated_s']:.2g} ({r['arm_over_one_dof']:.3g}x)")]
    write_results("bench_arm_sampled", rows, doc)


if __name__ == "__main__":
    main()

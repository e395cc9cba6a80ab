"""The intervals of the arm's contact axis over ``[robot.region]`` (P15 section 3): their cost and values.

For Panda and UR5 carrying a 0.5 kg payload their controller's model does not know
(``examples/arm_panda_1khz_payload.toml``, ``examples/arm_ur5_1khz_payload.toml``; the box
``q0 +- 0.02 rad``, 3 points per joint): the time of :func:`hybrid.arm.axis_intervals` (each of the
``3^nv`` grid postures and its ``2 nv`` central-difference neighbours: one Jacobian and one CRBA per
model, the rest batched) and of :func:`hybrid.arm.recheck_intervals`, against the baseline of the
robot's own per-posture methods (``axis_ratios``, ``task_space_mass`` twice, an SVD of ``E J``) on
the grid postures alone (no gradients), measured in the same run; and the intervals and margins.

    python benchmarks/bench_arm_region.py
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import ratio, seconds, timed, times, write_results  # noqa: E402

EXAMPLES = {"panda": "arm_panda_1khz_payload", "ur5": "arm_ur5_1khz_payload"}
ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    import numpy as np

    from hybrid.arm import PostureRegion, arm_task_from_dict, axis_intervals, axis_ratios, load_robot, recheck_intervals
    from hybrid.arm.region import _grid

    rows, doc = {}, []
    for robot, example in EXAMPLES.items():
        path = ROOT / "examples" / f"{example}.toml"
        task = arm_task_from_dict(tomllib.loads(path.read_text(encoding="utf-8")), base=path.parent)
        region = PostureRegion(0.02, 3)
        nominal = load_robot(task.robot)
        plant = nominal.plant(task.model_error)
        E, n = task.frame().E, np.array(task.plane.normal)
        grid = _grid(np.array(task.q0), region)

        def baseline(grid=grid, nominal=nominal, plant=plant, E=E, n=n) -> None:
            for q in grid:
                axis_ratios(nominal, plant, q, E)
                plant.task_space_mass(q, n), nominal.task_space_mass(q, n)
                np.linalg.svd(E @ nominal.kinematics(q, np.zeros(nominal.nv)).J, compute_uv=False)

        t_iv = timed(lambda task=task, region=region: axis_intervals(task, region), 3)
        iv = axis_intervals(task, region)
        t_re = timed(lambda iv=iv, task=task: recheck_intervals(iv, task), 3)
        t_base = timed(baseline, 3)
        assert recheck_intervals(iv, task) == []
        rows[robot] = {**iv.to_dict(), "axis_intervals_s": t_iv, "recheck_s": t_re, "baseline_grid_only_s": t_base,
                       "evaluations": iv.samples * (2 * len(task.q0) + 1),
                       "axis_intervals_over_baseline": ratio(t_iv, t_base)}
        r = rows[robot]
        print(f"{robot}: axis_intervals {seconds(t_iv)}, recheck {seconds(t_re)}, baseline {seconds(t_base)}",
              file=sys.stderr)
        label = (f"{robot}, 0.5 kg payload, q0 +- 0.02 rad, 3 points ({iv.samples} postures, "
                 f"{r['evaluations']} evaluations)")
        g = ", ".join
        doc += [(f"{label}: axis_intervals", seconds(t_iv)),
                (f"{robot}: recheck_intervals (recomputation and 64 random postures)", seconds(t_re)),
                (f"{robot}: baseline, the robot's per-posture methods on the {iv.samples} grid postures alone",
                 seconds(t_base)),
                (f"{robot}: axis_intervals / baseline (medians)", times(r["axis_intervals_over_baseline"])),
                (f"{robot}: plant_mass; model_mass [kg]", g(f"[{a:.4g}, {b:.4g}]" for a, b in (iv.plant_mass,
                                                                                           iv.model_mass))),
                (f"{robot}: gain; gamma", g(f"[{a:.4g}, {b:.4g}]" for a, b in (iv.gain, iv.gamma))),
                (f"{robot}: coupling <=; sigma_min(E J) >= [m/rad]", f"{iv.coupling:.4g}; {iv.singular:.4g}"),
                (f"{robot}: margins (plant_mass, model_mass, gain, gamma, coupling, singular)",
                 g(f"{iv.margins[k]:.3g}" for k in ("plant_mass", "model_mass", "gain", "gamma", "coupling",
                                                    "singular")))]
    write_results("bench_arm_region", rows, doc)


if __name__ == "__main__":
    main()

"""The arm's sampled-data loop (P15 section 1): eq. (14) at the sample rate, torque held, on Pinocchio.

Oracles: the 1-DOF sampled loop of :func:`hybrid.simulate_sampled` (closed form between samples,
an independent integrator) with ``robot_mass`` the arm's inertia along the normal; the
continuous arm of :func:`hybrid.arm.simulate_arm` as the rate grows (first order in ``T_s``);
law (39) as the paper states it, applied to the recorded samples.
"""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from analysis.cli import main  # noqa: E402
from hybrid import ScenarioError, example_path, simulate_sampled  # noqa: E402
from hybrid.arm import (  # noqa: E402
    arm_task_from_dict,
    check_sampled_decoupling,
    load_arm_task,
    load_robot,
    simulate_arm,
    simulate_arm_sampled,
)

EXAMPLES = ["arm_planar2_1khz", "arm_panda_1khz", "arm_ur5_1khz"]


@pytest.fixture(scope="module")
def runs() -> dict:
    return {name: simulate_arm_sampled(load_arm_task(f"example:{name}")) for name in EXAMPLES}


@pytest.mark.parametrize("name", EXAMPLES)
def test_the_sampled_arm_is_the_1dof_sampled_loop_along_its_normal(name: str, runs: dict) -> None:
    """First peak and forces at the samples within the spread of the arm's inertia along the normal;
    the acceleration the laws read (``xddot(t_k^-)``, under the torque of the interval before) too."""
    run = runs[name]
    ref = simulate_sampled(run.task.scenario)
    rep = check_sampled_decoupling(run, reference=ref)
    assert rep.passed, rep
    assert rep.lambda_range < 0.01 and rep.force_error <= rep.lambda_range
    assert rep.first_peak_time_error < 0.1 / run.task.scenario.sampling.rate  # a tenth of a sample
    # the acceleration the laws read, at the samples whose torque history is the reference's (the mass
    # chosen at k - 1 and k alike); the two choose differently only where that acceleration is within
    # the agreement of 0 (a sign decided by less than the two loops differ)
    a_scale = float(np.max(np.abs(ref.accelerations[1:])))
    bound = 2 * rep.lambda_range * a_scale
    same = np.ones(len(ref.masses), dtype=bool)
    same[1:] = (run.masses[1:] == ref.masses[1:]) & (run.masses[:-1] == ref.masses[:-1])
    same[0] = False  # k = 0: before the first interval (the 1-DOF loop's torque before the start is 0)
    assert float(np.max(np.abs(run.accelerations[same] - ref.accelerations[same]))) <= bound
    differ = np.flatnonzero(run.masses != ref.masses)
    assert all(abs(ref.accel_measured[k]) <= bound for k in differ), differ
    assert differ.size <= 2
    assert run.touched and len(run.sample_times) == len(ref.sample_times)


def test_the_scenario_carries_the_arms_inertia_along_the_normal() -> None:
    """``robot_mass`` is lambda(q0) = 1 / (n^T J D^-1 J^T n), computed; a file may not give it, and a
    task with another value is refused."""
    task = load_arm_task("example:arm_panda_1khz")
    robot = load_robot(task.robot)
    q0 = np.array(task.q0)
    kin = robot.kinematics(q0, np.zeros(robot.nv))
    D, _ = robot.dynamics(q0, np.zeros(robot.nv))
    Lambda = np.linalg.inv(kin.J @ np.linalg.solve(D, kin.J.T))  # the task-space inertia (3 x 3)
    n = np.array(task.plane.normal)
    assert task.scenario.sampling.robot_mass == pytest.approx(1.0 / (n @ np.linalg.solve(Lambda, n)), rel=1e-12)
    doc = tomllib.loads(example_path("arm_panda_1khz").read_text(encoding="utf-8"))
    doc["simulation"]["robot_mass"] = 4.0
    with pytest.raises(ScenarioError, match=r"^simulation.robot_mass: expected no robot_mass on an arm"):
        arm_task_from_dict(doc)
    sc = task.scenario
    with pytest.raises(ScenarioError, match=r"^simulation.robot_mass: expected the arm's inertia along the normal "
                                            r"at q0, lambda\(q0\) = 3.96497719"):
        dataclasses.replace(task, scenario=dataclasses.replace(
            sc, sampling=dataclasses.replace(sc.sampling, robot_mass=4.0)))


def test_law_39_reads_the_sampled_velocity_and_the_noisy_acceleration(runs: dict) -> None:
    """At every sample k >= 1: M_k = m_max if v_k a_k > 0, m_min if < 0, else M_k-1, with a_k the
    measured acceleration, which is the physical one plus the scenario's noise stream (eq. 49)."""
    run = runs["arm_panda_1khz"]
    sc = run.task.scenario
    noise = sc.noise.samples(len(run.sample_times))
    assert np.array_equal(run.accel_measured, run.accelerations + noise)
    law = sc.mass_law
    for k in range(1, len(run.masses)):
        prod = run.velocities[k] * run.accel_measured[k]
        expected = law.m_max if prod > 0.0 else law.m_min if prod < 0.0 else run.masses[k - 1]
        assert run.masses[k] == expected, k
    quiet = simulate_arm_sampled(dataclasses.replace(run.task, scenario=dataclasses.replace(sc, noise=None)))
    assert not np.array_equal(quiet.masses, run.masses)  # the noise does change the switching


def test_the_sampled_arm_tends_to_the_continuous_arm_at_first_order() -> None:
    """The first force peak of the sampled planar arm against the continuous controller's: the error
    falls at least 2x from 1 kHz to 4 kHz (first order in T_s: 4x)."""
    base = load_arm_task("example:arm_planar2_1khz")
    sc = dataclasses.replace(base.scenario, duration=0.06)
    continuous = simulate_arm(dataclasses.replace(base, scenario=dataclasses.replace(sc, sampling=None))).peaks[0]
    errors = []
    for rate in (1000.0, 4000.0):
        doc = tomllib.loads(example_path("arm_planar2_1khz").read_text(encoding="utf-8"))
        doc["simulation"].update(sample_rate=rate, duration=0.06)
        errors.append(abs(simulate_arm_sampled(arm_task_from_dict(doc)).peaks[0].force - continuous.force))
    assert errors[1] < errors[0] / 2, errors
    assert errors[0] < 0.05 * continuous.force


def test_impswitch_arm_runs_the_sampled_loop_and_says_so(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    out = tmp_path / "arm.json"
    assert main(["arm", "example:arm_planar2_1khz", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "controller of eq. (14) at 1000 Hz, torque held between samples" in text
    assert "1-DOF sampled loop (robot_mass = lambda(q0) = 1.6842 kg)" in text and ": passed" in text
    import json

    doc = json.loads(out.read_text(encoding="utf-8"))
    assert doc["sampled_decoupling"]["passed"] is True
    assert doc["sampling"]["rate"] == 1000.0 and doc["sampling"]["samples"] == 200
    assert main(["arm", "example:arm_planar2_1khz", "--mujoco", "--timestep", "3e-5"]) == 2
    assert capsys.readouterr().err == ("impswitch: error: mujoco.timestep: expected a divisor of the sample period "
                                       "0.001 s (simulation.sample_rate = 1000 Hz), got 3e-05 s\n")


def test_mujoco_at_the_controller_rate_agrees_with_the_sampled_arm(runs: dict) -> None:
    """MuJoCo runs eq. (14) at the samples only (its torque held over 100 steps of 1e-5 s) and the
    laws switch at samples only; its force peaks agree with the Pinocchio run within the tolerance
    of :func:`compare_mujoco` (its soft contact, 20 d)."""
    from hybrid.arm import MujocoSettings, compare_mujoco, simulate_mujoco

    run = runs["arm_planar2_1khz"]
    mj = simulate_mujoco(run.task, MujocoSettings(timestep=1.0e-5))
    ts = run.task.scenario.sampling.period
    assert mj.switch_times and all(abs(t / ts - round(t / ts)) < 1e-6 for t in mj.switch_times)
    cmp = compare_mujoco(run, mj)
    assert cmp.passed and cmp.peak_error < cmp.peak_tolerance and len(cmp.peaks) == 3

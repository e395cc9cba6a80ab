"""The n-DOF controller of eq. (14) on robot models (hybrid.arm): decoupling and MuJoCo checks.

Check 1: the arm's normal axis is the 1-DOF model of hybrid.simulate to 1e-6 relative (section
2.1: eq. 14 linearises and decouples), the tangential axes stay at their reference.
Check 2: the same task in MuJoCo (its own D, H + G, J, Jdot from the same URDF, its own soft
contact) gives the same force peaks within 2e-3 and the same sliding onset within 10 dt + 1e-4 T.

The optional packages (the ``robot`` extra) are skipped when missing, except in CI (CI=true),
where a missing package fails the tests.
"""

from __future__ import annotations

import importlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

from hybrid import Environment, FeedforwardSwitching, Impedance, MassSwitching, Scenario, ScenarioError, simulate

ROOT = Path(__file__).resolve().parents[2]
IN_CI = os.environ.get("CI") == "true"


def _need(name: str):
    """Import ``name``; skip when missing locally, fail when missing in CI."""
    if IN_CI:
        try:
            return importlib.import_module(name)
        except ImportError as err:  # never skip silently in CI
            pytest.fail(f"CI=true but the robot extra is missing ({name}: {err}); install '.[robot]'")
    return pytest.importorskip(name)


def _need_distribution(name: str) -> None:
    import importlib.metadata as md

    try:
        md.distribution(name)
    except md.PackageNotFoundError:
        if IN_CI:
            pytest.fail(f"CI=true but the robot extra is missing ({name}); install '.[robot]'")
        pytest.skip(f"{name} is not installed")


@pytest.fixture
def pin():
    return _need("pinocchio")


@pytest.fixture
def mujoco():
    mj = _need("mujoco")
    try:  # the real MuJoCo, not a placeholder distribution
        mj.MjModel.from_xml_string("<mujoco><worldbody><geom size='0.1'/></worldbody></mujoco>")
    except AttributeError as err:
        pytest.fail(f"the installed 'mujoco' is not MuJoCo: {err}")
    return mj


def mass_case() -> Scenario:
    """Approach at ff / B_d = 0.25 m/s from 2 mm, impact on K_e = 2e4 N/m, mass law (39) 0.5 / 2 kg."""
    return Scenario(Impedance(2.0, 40.0, 0.0, 10.0), Environment(2.0e4, 2.0, 0.0, "unilateral"),
                    (MassSwitching(0.5, 2.0),), 0.25, -0.002, 0.0)


def ff_case() -> Scenario:
    """Fig. 10 scaled by 1/10: at rest on the surface, law (56) 100 / 120 N, sliding at the third peak."""
    return Scenario(Impedance(1.0, 1.0, 0.0, 100.0), Environment(1.0e4, 1.0, 0.0, "linear"),
                    (FeedforwardSwitching(100.0, 120.0, "allow"),), 0.2, 0.0, 0.0)


CASES = {"mass": mass_case, "feedforward": ff_case}


def task_for(robot: str, scenario: Scenario):
    from hybrid.arm import ROBOTS, ArmTask, place_plane

    q0 = ROBOTS[robot].q0
    return ArmTask(scenario, robot, q0, place_plane(robot, q0, (0.0, 0.0, -1.0), scenario))


def check_1(robot: str, case: str):
    from hybrid.arm import check_decoupling, simulate_arm

    sc = CASES[case]()
    arm = simulate_arm(task_for(robot, sc))
    ref = simulate(sc)
    rep = check_decoupling(arm, ref)
    assert rep.events_matched, (rep.events_arm, rep.events_reference)
    assert rep.position_error <= 1e-6 and rep.velocity_error <= 1e-6, rep
    assert rep.event_time_error <= 1e-6 and rep.peak_force_error <= 1e-6, rep
    assert rep.passed
    assert rep.tangential_deviation < 1e-9  # stiff hold, frictionless plane: the tangent does not move
    assert (arm.sliding is None) == (ref.sliding is None)
    if ref.sliding is not None:
        assert abs(arm.sliding.t - ref.sliding.t) <= 1e-6 * sc.duration
    assert abs(arm.final.force - ref.final.force) <= 1e-6 * max(p.force for p in ref.peaks)
    return arm, ref


def check_2(robot: str, case: str, reference):
    from hybrid.arm import MujocoSettings, compare_mujoco, simulate_mujoco

    run = simulate_mujoco(task_for(robot, CASES[case]()), MujocoSettings(timestep=1e-5))
    assert run.inertia_mismatch < 1e-12 and run.bias_mismatch < 1e-12  # the same URDF in both
    assert run.force_law_error < 1e-3  # the calibrated soft contact is eq. (15) up to O(d)
    cmp = compare_mujoco(reference, run)
    assert len(cmp.peaks) == 3
    assert cmp.peak_tolerance == pytest.approx(2e-3) and cmp.peak_error <= cmp.peak_tolerance, cmp.peaks
    for t_ref, _, t_mj, _, _ in cmp.peaks:  # MuJoCo's maximum may sit at the xdot = 0 switch just after
        assert abs(t_mj - t_ref) < 5e-4
    if case == "feedforward":
        assert cmp.sliding_onset_reference is not None and cmp.sliding_onset_mujoco is not None
        assert cmp.sliding_onset_error <= cmp.onset_tolerance
    else:
        assert cmp.sliding_onset_reference is None and cmp.sliding_onset_mujoco is None
    assert cmp.passed
    return run, cmp


@pytest.mark.parametrize("case", sorted(CASES))
def test_planar2_decouples_and_matches_mujoco(pin, mujoco, case: str) -> None:
    arm, ref = check_1("planar2", case)
    check_2("planar2", case, ref)


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_panda_decouples_and_matches_mujoco(pin, mujoco, case: str) -> None:
    _need_distribution("example-robot-data")  # data only: no module to import
    arm, ref = check_1("panda", case)
    check_2("panda", case, ref)


@pytest.mark.slow
def test_ur5_decouples(pin) -> None:
    _need_distribution("example-robot-data")
    check_1("ur5", "feedforward")


def test_jdot_qdot_is_the_derivative_of_the_jacobian(pin) -> None:
    from hybrid.arm import load_robot

    for name in ("planar2",):
        rob = load_robot(name)
        rng = np.random.default_rng(1)
        q, v = np.array(rob.spec.q0), rng.normal(size=rob.nv)
        h = 1e-6
        Jp, Jm = rob.kinematics(q + h * v, v).J, rob.kinematics(q - h * v, v).J
        np.testing.assert_allclose(rob.kinematics(q, v).dJv, (Jp - Jm) @ v / (2 * h), atol=1e-7)


def test_singular_configuration_is_an_error(pin) -> None:
    from hybrid.arm import ArmTask, SingularConfigurationError, place_plane, simulate_arm

    sc = mass_case()
    q0 = (0.2, 0.0)  # stretched: J loses rank
    task = ArmTask(sc, "planar2", q0, place_plane("planar2", q0, (0.0, 0.0, -1.0), sc))
    with pytest.raises(SingularConfigurationError, match=r"sigma_min\(J\) = .* < singular_threshold = 0.001") as err:
        simulate_arm(task)
    assert err.value.sigma_min < err.value.threshold == 1e-3


def _doc(**robot) -> dict:
    base = {"name": "planar2", "q0": [0.2, 1.4], "normal": [0.0, 0.0, -1.0]}
    sc = mass_case().to_dict()
    return {**sc, "robot": {**base, **robot}}


def test_robot_table_validation(pin) -> None:
    from hybrid.arm import arm_task_from_dict

    task = arm_task_from_dict(_doc())
    assert task.plane.normal == (0.0, 0.0, -1.0) and task.scenario.initial_position == -0.002
    with pytest.raises(ScenarioError, match="robot.normall: .*did you mean 'normal'"):
        arm_task_from_dict(_doc(normall=[0, 0, 1]))
    with pytest.raises(ScenarioError, match="robot.tangential.stifness: .*did you mean 'stiffness'"):
        arm_task_from_dict(_doc(tangential={"stifness": 1.0}))
    with pytest.raises(ScenarioError, match="robot.name: .*did you mean 'panda'"):
        arm_task_from_dict(_doc(name="pandas"))
    with pytest.raises(ScenarioError, match="robot.q0: expected a list of 2 numbers"):
        arm_task_from_dict(_doc(q0=[0.1, 0.2, 0.3]))
    with pytest.raises(ScenarioError, match="robot.normal: expected a direction in the span"):
        arm_task_from_dict(_doc(normal=[0.0, 1.0, 0.0]))  # out of the planar arm's x-z plane
    with pytest.raises(ScenarioError, match="robot.point: expected a plane at which"):
        arm_task_from_dict(_doc(point=[0.0, 0.0, 0.0]))  # inconsistent with initial_position
    with pytest.raises(ScenarioError, match="--robot: expected the scenario's robot.name 'planar2'"):
        arm_task_from_dict(_doc(), robot="panda")


def test_point_without_initial_position_takes_it_from_the_geometry(pin) -> None:
    from hybrid.arm import load_arm_task

    task = load_arm_task(ROOT / "examples" / "arm_planar2.toml")
    assert task.scenario.initial_position == pytest.approx(-0.5012 + 0.49916411, abs=1e-8)
    assert task.plane.point == (0.45, 0.0, -0.5012)


def test_cli_arm_writes_json(pin, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from analysis.arm_cmd import add_arm_parser
    from analysis.cli import _Parser

    parser = _Parser(prog="impswitch")
    add_arm_parser(parser.add_subparsers(dest="command", required=True, parser_class=_Parser))
    out = tmp_path / "arm.json"
    args = parser.parse_args(["arm", str(ROOT / "examples" / "arm_planar2.toml"), "--json", str(out)])
    assert args.func(args) == 0
    assert "decoupling vs the 1-DOF model" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert doc["robot"] == "planar2" and doc["decoupling"]["passed"] is True
    assert doc["decoupling"]["position_error"] < 1e-6 and doc["tangential_deviation"] < 1e-9
    assert doc["events"][0]["kind"] == "contact" and doc["peaks"]
    assert doc["final"]["force"] == pytest.approx(10.0, rel=1e-4)
    assert doc["time_per_simulated_second"] > 0.0
    wrong = parser.parse_args(["arm", str(ROOT / "examples" / "arm_planar2.toml"), "--robot", "ur5"])
    with pytest.raises(ScenarioError, match="--robot: expected the scenario's robot.name 'planar2'"):
        wrong.func(wrong)


def test_cli_arm_that_never_touches_the_surface_cannot_decide(pin, tmp_path: Path,
                                                               capsys: pytest.CaptureFixture) -> None:
    """A check that did not happen is not a pass (P10): the plane out of reach in the run's 0.25 s."""
    from analysis.arm_cmd import add_arm_parser
    from analysis.cli import _Parser

    far = tmp_path / "far.toml"
    far.write_text((ROOT / "examples" / "arm_planar2.toml").read_text().replace(
        "point = [0.45, 0.0, -0.5012]", "point = [0.45, 0.0, -0.6]"))
    parser = _Parser(prog="impswitch")
    add_arm_parser(parser.add_subparsers(dest="command", required=True, parser_class=_Parser))
    args = parser.parse_args(["arm", str(far)])
    assert args.func(args) == 3
    assert "cannot decide: the end effector never reached the surface" in capsys.readouterr().out

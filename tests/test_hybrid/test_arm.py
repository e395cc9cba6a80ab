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
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import need_robot_extra

from hybrid import Environment, FeedforwardSwitching, Impedance, MassSwitching, Scenario, ScenarioError, simulate

ROOT = Path(__file__).resolve().parents[2]
IN_CI = os.environ.get("CI") == "true"


_need = need_robot_extra  # skip when missing locally, fail when missing in CI (tests/conftest.py)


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


def test_cli_arm_at_rest_on_the_plane_is_in_contact_from_the_start(pin, tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture) -> None:
    """Starting on the plane (x0 = x_e, as example:arm_panda) there is no contact *event*, but the
    contact phase is all of the run: checked, exit 0, not 3."""
    from analysis.cli import main

    path = tmp_path / "on_plane.toml"
    path.write_text(ON_PLANE)
    assert main(["arm", str(path)]) == 0
    out = capsys.readouterr().out
    assert "sliding from" in out and "cannot decide" not in out


ON_PLANE = """[robot]
name = "planar2"
normal = [0.0, 0.0, -1.0]
[impedance]
mass = 1.0
damping = 1.0
stiffness = 0.0
feedforward = 100.0
[environment]
stiffness = 1.0e4
damping = 1.0
[switching.feedforward]
min = 100.0
max = 120.0
sliding = "allow"
[simulation]
duration = 0.2
initial_position = 0.0
"""


# -- the shipped arm examples and one's own URDF (P10, section 5) -----------------------------------
def _arm_json(tmp_path: Path, *argv: str) -> tuple[int, dict]:
    from analysis.cli import main

    out = tmp_path / "arm.json"
    code = main(["arm", *argv, "--json", str(out)])
    return code, json.loads(out.read_text())


def test_ur5_example_makes_contact_and_slides_as_its_comment_says(pin, tmp_path: Path) -> None:
    """example:arm_ur5: at rest 2 mm above the plane, contact at 6.33 ms at 0.63 m/s, five crossing
    switches of law (56) on xdot = 0, the sixth (a force minimum, (68)) slides at 113.05 N."""
    _need_distribution("example-robot-data")
    code, doc = _arm_json(tmp_path, "example:arm_ur5")
    assert code == 0 and doc["robot"] == "ur5" and doc["decoupling"]["passed"] is True
    kinds = [e["kind"] for e in doc["events"]]
    assert kinds == ["contact"] + ["switch"] * 6 + ["sliding_start"]
    contact = doc["events"][0]
    assert contact["t"] == pytest.approx(6.33e-3, abs=5e-6) and contact["velocity"] == pytest.approx(0.631, abs=1e-3)
    switches = doc["events"][1:7]
    assert all(e["surface"] == "v=0" for e in switches)
    assert [e["filippov_sliding"] for e in switches] == [False] * 5 + [True]
    assert [e["predicted_sliding"] for e in switches] == [False] * 5 + [True]
    assert switches[-1]["predicted_by"] == "(68)" and switches[-1]["direction"] == "+"
    assert [round(p["force"], 1) for p in doc["peaks"]] == [214.7, 169.6, 127.2]
    assert doc["sliding"]["t"] == pytest.approx(0.18918, abs=1e-5)
    assert doc["sliding"]["force"] == pytest.approx(113.05, abs=0.01) == doc["final"]["force"]
    # the q0 of the comment: tool0's z axis straight down, far from a singularity
    from hybrid.arm import load_arm_task, load_robot

    task, rob = load_arm_task("example:arm_ur5"), load_robot("ur5")
    q0 = np.array(task.q0)
    rob.kinematics(q0, np.zeros(rob.nv))
    z_tool = rob.data.oMf[rob.frame_id].rotation[:, 2]
    assert z_tool @ np.array([0.0, 0.0, -1.0]) > 1.0 - 1e-11
    sigma = np.linalg.svd(task.frame().E @ rob.kinematics(q0, np.zeros(rob.nv)).J, compute_uv=False)
    np.testing.assert_allclose(sigma, [0.768, 0.628, 0.290], atol=5e-4)
    assert sigma[0] / sigma[-1] < 2.7


@pytest.mark.slow
def test_ur5_example_matches_mujoco(pin, mujoco, tmp_path: Path) -> None:
    _need_distribution("example-robot-data")
    code, doc = _arm_json(tmp_path, "example:arm_ur5", "--mujoco")
    cmp = doc["mujoco"]["comparison"]
    assert code == 0 and cmp["passed"] is True and len(cmp["peaks"]) == 3
    assert cmp["sliding_onset_mujoco"] == pytest.approx(cmp["sliding_onset_reference"], abs=cmp["onset_tolerance"])
    assert doc["mujoco"]["inertia_mismatch"] < 1e-12 and doc["mujoco"]["bias_mismatch"] < 1e-12


TEMPLATE = ROOT / "examples" / "template_own_robot.toml"


def test_template_own_robot_runs_as_shipped(pin, tmp_path: Path) -> None:
    """The template loads its own URDF (relative to the file), locks the finger, and passes."""
    from hybrid.arm import ROBOTS, load_arm_task, load_robot
    from hybrid.example_files import example_description

    code, doc = _arm_json(tmp_path, "example:template_own_robot")
    assert code == 0 and doc["robot"] == "my_arm" and doc["decoupling"]["passed"] is True
    assert doc["events"][0]["kind"] == "contact" and doc["final"]["force"] == pytest.approx(10.0, rel=1e-4)
    task = load_arm_task("example:template_own_robot")
    assert task.spec.urdf == str((ROOT / "examples" / "template_own_robot.urdf").resolve())
    assert task.spec.locked == ("finger_joint",) and load_robot(task.robot).nv == 3  # the finger is locked
    assert task.robot_name == "my_arm" and "my_arm" not in ROBOTS
    description = example_description("template_own_robot")
    assert description.startswith("Template for your own robot") and len(description) < 250


def test_template_explains_every_key() -> None:
    """Every key of the [robot] table (and of the scenario tables it uses) appears in the template,
    set or commented out, with a comment."""
    from hybrid.arm.task import _ROBOT_KEYS, _SUB_KEYS

    lines = TEMPLATE.read_text().splitlines()
    for key in (*_ROBOT_KEYS, *(k for keys in _SUB_KEYS.values() for k in keys)):
        if key in _SUB_KEYS:
            assert f"[robot.{key}]" in {ln.split("#")[0].strip() for ln in lines}, key
            continue
        hits = [ln for ln in lines if ln.lstrip("# ").startswith(f"{key} =")]
        assert hits and all("#" in ln.lstrip("# ") for ln in hits), key


def _own(tmp_path: Path, *edits: tuple[str, str]) -> Path:
    """The template and its URDF copied to tmp_path/robot/, the TOML lines starting with each
    ``old`` replaced by ``new`` ("" deletes the line)."""
    folder = tmp_path / "robot"
    folder.mkdir(exist_ok=True)
    (folder / "template_own_robot.urdf").write_text((ROOT / "examples" / "template_own_robot.urdf").read_text())
    lines = TEMPLATE.read_text().splitlines()
    for old, new in edits:
        hits = [i for i, ln in enumerate(lines) if ln.startswith(old)]
        assert len(hits) == 1, old
        lines[hits[0]] = new
    path = folder / "my_robot.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_own_urdf_is_found_relative_to_the_scenario_file(pin, tmp_path: Path, monkeypatch) -> None:
    from hybrid.arm import load_arm_task

    path = _own(tmp_path)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    task = load_arm_task(Path("..") / "robot" / "my_robot.toml")
    assert task.spec.urdf == str((tmp_path / "robot" / "template_own_robot.urdf").resolve())
    absolute = _own(tmp_path, ("urdf = ", f'urdf = "{tmp_path / "robot" / "template_own_robot.urdf"}"'))
    assert load_arm_task(absolute).spec.urdf == task.spec.urdf
    assert load_arm_task(path).frame().E.shape == (2, 3)  # task_axes x, z


def _xml(tmp_path: Path, name: str, text: str) -> tuple[str, str]:
    (tmp_path / "robot").mkdir(exist_ok=True)
    (tmp_path / "robot" / name).write_text(text)
    return ("urdf = ", f'urdf = "{name}"')


URDF_TEXT = (ROOT / "examples" / "template_own_robot.urdf").read_text()
OWN_ERRORS = {
    "missing file": ([("urdf = ", 'urdf = "nowhere.urdf"')],
                     r"robot.urdf: expected a readable URDF file, got '.*nowhere"),
    "not a string": ([("urdf = ", "urdf = 3")], "robot.urdf: expected the path of a URDF file"),
    "frame typo": ([("frame = ", 'frame = "tol"')], "robot.frame: .*did you mean 'tool'"),
    "frame missing": ([("frame = ", "")], "robot.frame: expected a value with robot.urdf"),
    "q0 missing": ([("q0 = ", "")], "robot.q0: expected a value with robot.urdf"),
    "q0 length": ([("q0 = ", "q0 = [0.2, 1.0]")], "robot.q0: expected a list of 3 numbers"),
    "finger not locked": ([("locked = ", "")], "robot.q0: expected a list of 4 numbers"),
    "locked typo": ([("locked = ", 'locked = ["fingerjoint"]')], r"robot.locked\[0\]: .*did you mean 'finger_joint'"),
    "locked string": ([("locked = ", 'locked = "finger_joint"')], "robot.locked: expected a list of joint names"),
    "axes skew": ([("task_axes = ", "task_axes = [[1.0, 0.0, 0.0], [0.0, 0.5, 1.0]]")],
                  "robot.task_axes: expected orthonormal"),
    "axes count": ([("task_axes = ", "task_axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1, 0, 0]]")],
                   "robot.task_axes: expected a list of 1 to 3"),
    "axes numbers": ([("task_axes = ", 'task_axes = [[1.0, 0.0, "z"]]')], r"robot.task_axes\[0\]\[2\]: expected"),
    "frame without urdf": ([("urdf = ", ""), ("name = ", 'name = "planar2"'), ("task_axes = ", ""), ("locked = ", "")],
                           "robot.frame: expected no such key without robot.urdf"),
}


@pytest.mark.parametrize("case", sorted(OWN_ERRORS))
def test_own_urdf_errors_are_one_line_naming_the_field(pin, tmp_path: Path, capfd: pytest.CaptureFixture,
                                                        case: str) -> None:
    from analysis.cli import main

    edits, needle = OWN_ERRORS[case]
    assert main(["arm", str(_own(tmp_path, *edits))]) == 2
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert re.search(needle, err), err


@pytest.mark.parametrize("case,text,needle", [
    ("not xml", "<robot", r"robot.urdf: expected a URDF file \(XML\)"),
    ("not urdf", "<robots/>", r"robot.urdf: expected a URDF file \(root element <robot>\), got .*<robots>"),
    ("pinocchio refuses", URDF_TEXT.replace('<joint name="joint2"', '<joint namex="joint2"'),
     "robot.urdf: expected a URDF that Pinocchio loads, got .*unnamed joint"),
    ("continuous joint", URDF_TEXT.replace('name="joint3" type="revolute"', 'name="joint3" type="continuous"'),
     "robot.urdf: expected a URDF of revolute and prismatic joints"),
    ("massless link", re.sub(r'<link name="(link3|finger)">.*?</link>', r'<link name="\1"/>', URDF_TEXT, flags=re.S),
     "robot.urdf: expected a URDF whose joint-space inertia D.q. is positive definite"),  # joint3 moves nothing
])
def test_bad_urdf_files_are_one_line_naming_the_field(pin, tmp_path: Path, capfd: pytest.CaptureFixture,
                                                      case: str, text: str, needle: str) -> None:
    """Including what Pinocchio's URDF parser prints on the C stderr: it goes into the one line."""
    from analysis.cli import main

    assert main(["arm", str(_own(tmp_path, _xml(tmp_path, "bad.urdf", text)))]) == 2
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert re.search(needle, err), err


@pytest.mark.slow
def test_template_own_robot_matches_mujoco(pin, mujoco, tmp_path: Path) -> None:
    code, doc = _arm_json(tmp_path, "example:template_own_robot", "--mujoco")
    assert code == 0 and doc["mujoco"]["comparison"]["passed"] is True
    assert doc["mujoco"]["inertia_mismatch"] < 1e-12  # the locked finger is rigid in both


# -- the sampled loop on the arm (P15; refused before it was simulated, P12 section 7) -------------
def test_arm_refuses_a_robot_mass_it_computes(pin, tmp_path: Path, capfd: pytest.CaptureFixture) -> None:
    """With ``sample_rate`` the arm runs the sampled loop on its own inertia along the normal: a
    ``robot_mass`` in the file would be ignored, so it is bad input (exit 2, one line naming the
    field); without it, the sampled loop and its noise run."""
    from analysis.cli import main
    from hybrid.arm import arm_task_from_dict
    from hybrid.scenario import read_toml

    path = tmp_path / "sampled.toml"
    path.write_text(ON_PLANE + "sample_rate = 1000.0\nrobot_mass = 2.0\n")
    with pytest.raises(ScenarioError, match=r"^simulation.robot_mass: expected no robot_mass on an arm"):
        arm_task_from_dict(read_toml(path))
    assert main(["arm", str(path)]) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "simulation.robot_mass" in err[0] and "Traceback" not in err[0], err
    path.write_text(ON_PLANE + "sample_rate = 1000.0\n[noise]\naxis = \"z\"\nbandwidth = 1000.0\nseed = 0\n")
    task = arm_task_from_dict(read_toml(path))
    assert task.scenario.noise is not None and task.scenario.sampling.rate == 1000.0


def test_arm_plot_is_written_in_the_format_its_extension_names(pin, tmp_path: Path) -> None:
    """``arm --plot out.svg`` wrote PNG bytes named .svg (P12); any other extension is refused early."""
    from analysis.cli import main

    path = tmp_path / "on_plane.toml"
    path.write_text(ON_PLANE)
    assert main(["arm", str(path), "--plot", str(tmp_path / "arm.svg")]) == 0
    assert b"<svg" in (tmp_path / "arm.svg").read_bytes()[:4096]
    assert main(["arm", str(path), "--plot", str(tmp_path / "arm.gif")]) == 2
    assert not (tmp_path / "arm.gif").exists()


def test_the_arm_package_reexports_its_modules() -> None:
    """hybrid.arm (a subpackage since P13) gives every name of its ``__all__`` as the object of the
    module that defines it; every public definition of those modules is in its module's ``__all__``."""
    import ast
    import pkgutil

    import hybrid.arm as arm

    modules = [importlib.import_module(f"hybrid.arm.{m.name}") for m in pkgutil.iter_modules(arm.__path__)]
    assert {m.__name__.rsplit(".", 1)[1] for m in modules} >= {"robots", "task", "controller", "run", "mujoco_run",
                                                                 "checks"}
    owner = {}
    for module in modules:
        tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
        defined = {n.name for n in tree.body if isinstance(n, ast.FunctionDef | ast.ClassDef)}
        defined |= {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
        defined |= {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
        public = {name for name in defined if not name.startswith("_")}
        assert public == set(module.__all__), (module.__name__, public ^ set(module.__all__))
        owner |= dict.fromkeys(module.__all__, module)
    missing = [name for name in arm.__all__ if name not in owner or getattr(arm, name, None) is not getattr(
        owner[name], name)]
    assert not missing, f"hybrid.arm does not re-export {missing}"
    namespace: dict = {}
    exec("from hybrid.arm import *", namespace)  # what a user's star import gets
    assert set(arm.__all__) <= set(namespace)

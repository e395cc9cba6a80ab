"""A model the controller does not know exactly (P15 section 2): ``[robot.model_error]`` on the plant.

Oracles: a uniform inertia scale ``s`` makes the plant's ``D = s D_hat`` (so ``gamma`` and the normal
gain are ``1/s`` and nothing couples); a point payload ``m`` at the end-effector point adds ``m J^T J``
to D, so for a square task Jacobian ``Lambda = Lambda_hat + m I`` in closed form.
"""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest
from conftest import need_robot_extra

need_robot_extra()

from analysis.cli import main  # noqa: E402
from hybrid import ScenarioError, example_path  # noqa: E402
from hybrid.arm import (  # noqa: E402
    ModelError,
    arm_task_from_dict,
    axis_ratios,
    load_arm_task,
    load_robot,
    simulate_arm_sampled,  # noqa: E402
)


def test_a_uniform_inertia_scale_scales_d_and_nothing_else() -> None:
    task = load_arm_task("example:arm_panda_1khz")
    nominal = load_robot(task.robot)
    true = nominal.with_model_error(ModelError(inertia_scale=2.0))
    q, zero = np.array(task.q0), np.zeros(nominal.nv)
    D_hat, D = nominal.dynamics(q, zero)[0], true.dynamics(q, zero)[0]
    assert np.allclose(D, 2.0 * D_hat, rtol=1e-13, atol=1e-15)
    gamma, gain, coupling = axis_ratios(nominal, true, q, task.frame().E)
    assert gamma == pytest.approx(0.5, rel=1e-12) and gain == pytest.approx(0.5, rel=1e-12) and coupling < 1e-12
    assert nominal.dynamics(q, zero)[0] == pytest.approx(D_hat)  # the nominal model is unchanged


def test_a_payload_at_the_end_effector_adds_m_to_the_task_inertia() -> None:
    """Planar arm (2 joints, task axes x and z: a square task Jacobian): Lambda = Lambda_hat + m I."""
    task = load_arm_task("example:arm_planar2_1khz")
    nominal, m = load_robot(task.robot), 0.3
    true = nominal.with_model_error(ModelError(payload=m))
    q, zero, E = np.array(task.q0), np.zeros(nominal.nv), task.frame().E
    J = E @ nominal.kinematics(q, zero).J
    Lambda_hat = np.linalg.inv(J @ np.linalg.solve(nominal.dynamics(q, zero)[0], J.T))
    Lambda = Lambda_hat + m * np.eye(2)
    inv, inv_hat = np.linalg.inv(Lambda), np.linalg.inv(Lambda_hat)
    C = inv @ Lambda_hat
    gamma, gain, coupling = axis_ratios(nominal, true, q, E)
    assert gamma == pytest.approx(inv[0, 0] / inv_hat[0, 0], rel=1e-10)
    assert gain == pytest.approx(C[0, 0], rel=1e-10)
    assert coupling == pytest.approx(abs(C[0, 1]) / np.sqrt(abs(C[0, 0] * C[1, 1])), rel=1e-8)
    total = sum(true.model.inertias[j].mass for j in range(1, true.model.njoints))
    assert total == pytest.approx(sum(nominal.model.inertias[j].mass for j in range(1, nominal.model.njoints)) + m)


def test_the_stated_panda_figures() -> None:
    """hybrid/arm/model_error.py: a 0.4 kg payload on the Panda gives gamma 0.873 and gain 0.912 (4.5 %)."""
    task = load_arm_task("example:arm_panda_1khz")
    nominal = load_robot(task.robot)
    gamma, gain, _ = axis_ratios(nominal, nominal.with_model_error(ModelError(payload=0.4)), np.array(task.q0),
                                 task.frame().E)
    assert round(gamma, 3) == 0.873 and round(gain, 3) == 0.912
    assert round((gain - gamma) / gamma * 100, 1) == 4.5


def test_the_first_peak_rises_with_the_payload_the_controller_does_not_know() -> None:
    """More true inertia along the normal than the controller compensates: a harder impact."""
    task = load_arm_task("example:arm_planar2_1khz")
    lam = task.scenario.sampling.robot_mass
    peaks = [simulate_arm_sampled(dataclasses.replace(task, model_error=ModelError(payload=f * lam))).peaks[0].force
             for f in (0.0, 0.1, 0.2)]
    assert peaks[0] < peaks[1] < peaks[2], peaks


def test_the_model_error_table_is_read_and_checked() -> None:
    doc = tomllib.loads(example_path("arm_panda_1khz_payload").read_text(encoding="utf-8"))
    assert arm_task_from_dict(doc).model_error == ModelError(payload=0.5)
    doc["robot"]["model_error"] = {"payload": -1.0}
    with pytest.raises(ScenarioError, match=r"^robot.model_error.payload: expected a finite number >= 0"):
        arm_task_from_dict(doc)
    doc["robot"]["model_error"] = {"mass": 1.0}
    with pytest.raises(ScenarioError, match=r"^robot.model_error"):
        arm_task_from_dict(doc)


def test_impswitch_arm_reports_the_model_error_and_decides_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["arm", "example:arm_ur5_1khz_payload"]) == 3
    out = capsys.readouterr().out
    assert "model error (payload 0.5 kg, inertia scale 1; the controller keeps the nominal model): gamma" in out
    assert "not a check (model error" in out and "FAILED" not in out
    assert out.rstrip().endswith("decide nothing")
    assert main(["arm", "example:arm_ur5_1khz_payload", "--mujoco"]) == 2  # MuJoCo has the nominal model only
    assert capsys.readouterr().err == ("impswitch: error: --mujoco: expected a task without robot.model_error "
                                       "(MuJoCo runs the nominal model only), got a [robot.model_error] table\n")


def test_the_weight_of_a_payload_is_its_acceleration_along_the_normal() -> None:
    """At rest the bias eq. (14) leaves uncompensated is the payload's weight: ``d_n = m g (Lambda^-1)_nn = m g /
    lambda(q0)`` for a point payload at the flange and the normal pointing down (closed form)."""
    from hybrid.arm import load_arm_task, load_robot, weight_effect

    task = load_arm_task("example:arm_ur5_1khz_payload")
    effect = weight_effect(task)
    lam = load_robot(task.robot).plant(task.model_error).task_space_mass(np.array(task.q0), task.frame().E[0])
    assert effect.acceleration == pytest.approx(task.model_error.payload * 9.81 / lam, rel=1e-9)
    assert weight_effect(dataclasses.replace(task, model_error=None)) is None


@pytest.mark.slow  # a 1.5 s sampled arm run: about 4 s
def test_with_law_39_the_weight_gives_two_rest_forces_and_the_arm_oscillates_between_them() -> None:
    """The two virtual masses of law (39) rest at ``ff + M d_n / g`` (25.2 and 30.4 N for the UR5 with 0.5 kg):
    the noise-free arm does not converge; its force keeps visiting both and its mean is their midpoint."""
    from hybrid.arm import load_arm_task, simulate_arm, weight_effect

    task = load_arm_task("example:arm_ur5_1khz_payload")
    task = dataclasses.replace(task, scenario=dataclasses.replace(task.scenario, noise=None, duration=1.5))
    low, high = weight_effect(task).rest_forces
    assert high - low > 4.0
    run = simulate_arm(task)
    late = run.sample_times > 1.0
    f = run.forces[late]
    assert f.min() < low and f.max() > high  # it never settles to either
    assert f.mean() == pytest.approx(0.5 * (low + high), rel=0.03)
    quiet = dataclasses.replace(task, model_error=None)  # the same loop without the error converges
    f0 = simulate_arm(quiet).forces[late]
    assert f0.max() - f0.min() < 0.02 * (high - low)  # still decaying, at 6.7 1/s

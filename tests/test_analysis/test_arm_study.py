"""The arm's payload study (P15 section 2): its rows against the runs they summarise, and the sliding onset
of the continuous arm against the equivalent 1-DOF loop."""

from __future__ import annotations

import dataclasses

import pytest
from conftest import need_robot_extra

need_robot_extra()

from analysis.arm_study import payload_rows, sliding_rows  # noqa: E402
from hybrid import simulate_sampled  # noqa: E402
from hybrid.arm import ModelError, load_arm_task, simulate_arm_sampled  # noqa: E402


def test_the_payload_rows_are_the_runs() -> None:
    """No payload: gamma and the gain are 1 and the scaled 1-DOF loop is the nominal one; with 20 %
    of lambda the row's first peak is the loaded run's, above the unloaded one, and the loop with
    the masses over the gain (inertia only, no weight) stays within 2 % of the unloaded peak."""
    zero, loaded = payload_rows("panda", (0.0, 0.2))
    task = load_arm_task("example:arm_panda_1khz")
    assert zero["gamma"] == pytest.approx(1.0, abs=1e-12) and zero["gain"] == pytest.approx(1.0, abs=1e-12)
    assert zero["scaled_peak_N"] == pytest.approx(simulate_sampled(task.scenario).peaks[0].force, rel=1e-9)
    run = simulate_arm_sampled(dataclasses.replace(task, model_error=ModelError(
        payload=0.2 * task.scenario.sampling.robot_mass)))
    assert loaded["peak_N"] == run.peaks[0].force and loaded["peak_N"] > 1.3 * zero["peak_N"]
    assert abs(loaded["scaled_peak_N"] - zero["scaled_peak_N"]) < 0.02 * zero["scaled_peak_N"]
    assert loaded["gamma"] < loaded["gain"] < 1.0


def test_the_sliding_onset_of_the_arm_is_its_equivalent_1dof_loops() -> None:
    """Without a payload the continuous arm is the 1-DOF loop exactly (eq. 14): the same onset to 1e-9 s;
    with 20 % of lambda the sliding starts later (the heavier plant answers the command by the gain g < 1),
    and the 1-DOF loop with the masses over g and the weight as feedforward puts it within 1 %; eq. (63)'s
    analytic verdicts agree with the Filippov ones along the 1-DOF runs."""
    zero, loaded = sliding_rows("panda", (0.0, 0.2))
    assert zero["gain"] == 1.0 and zero["acceleration"] == 0.0
    assert zero["onset_s"] == pytest.approx(zero["equivalent_onset_s"], abs=1e-9)
    assert loaded["onset_s"] > zero["onset_s"] + 0.01
    assert loaded["equivalent_onset_s"] == pytest.approx(loaded["onset_s"], rel=0.01)
    assert loaded["acceleration"] > 1.0 and loaded["gain"] < 0.9
    assert zero["analytic_agrees"] is True and loaded["analytic_agrees"] is True  # computed, not vacuous


def test_law_39_has_no_single_equivalent_feedforward() -> None:
    """Each mass of law (39) rests at its own force under the weight: the equivalent loop refuses to fold
    the weight into one feedforward, and scales both masses by the gain for the inertia alone."""
    from analysis.arm_study import equivalent_loop

    sc = load_arm_task("example:arm_panda_1khz").scenario
    with pytest.raises(ValueError, match="law \\(39\\)"):
        equivalent_loop(sc, 0.9, 1.0)
    eq = equivalent_loop(sc, 0.5, 0.0, 5.0)
    assert (eq.mass_law.m_min, eq.mass_law.m_max) == (2 * sc.mass_law.m_min, 2 * sc.mass_law.m_max)
    assert eq.sampling.robot_mass == 5.0 and eq.impedance.feedforward == sc.impedance.feedforward
